//! Semantic mapping from the UAV (see README.md): the road mask on the depth cloud into an
//! OctoMap (Debian's liboctomap through a C shim), the 2D layers and grids made from it, and
//! frontier exploration. No ROS here: mapper_node and explorer_node are the thin adapters.
pub mod frontier;
pub mod ground;
pub mod mapper;
pub mod octree;

pub use frontier::{ExploreConfig, Explorer};
pub use mapper::{Mapper, MapperConfig};
use serde::{Deserialize, Serialize};

/// config/mapper.yaml: the mapper, the explorer, and the nodes' own settings.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NodeConfig {
    pub mapper: MapperConfig,
    pub explore: ExploreConfig,
    pub node: NodeSettings,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NodeSettings {
    /// The map's frame (the EKF's odom).
    pub odom_frame: String,
    /// Pair depth with the road mask (false: depth alone, no road evidence).
    pub use_mask: bool,
    /// Grids recomputed and changes published at this rate (Hz).
    pub update_rate_hz: f64,
    /// Whole grids (/map/semantic_grid, /map/costmap) are re-published this often (s); between
    /// them only /map/updates carries the changed cells.
    pub full_grid_period_s: f64,
    /// The labelled OctoMap cloud for rviz, this often (s; 0 = never).
    pub cloud_period_s: f64,
    /// Returns within this radius of the tracked UGV (/ugv/odometry) are left out (m; 0 = off).
    pub ugv_exclusion_radius_m: f64,
    /// Tracks older than this are not used for the exclusion (s).
    pub ugv_track_timeout_s: f64,
    /// When the exclusion (re)starts (the first track, or a track again after none for
    /// `ugv_track_timeout_s`), forget the raised cells in its disc (`Mapper::forget_raised`):
    /// what was mapped there untracked is likely the UGV's own body.
    pub ugv_forget_on_track: bool,
    /// While the UGV is tracked, every frame forgets the raised cells within this radius (m) of
    /// it that stand at most `obstacle_height_m` above the ground (`Mapper::forget_raised_under`):
    /// nothing but its body stands there (the simulated UGV collides within 0.8 m of its centre;
    /// its body reaches 1.25 m along its axis). A body mapped by one frame whose track was off
    /// would otherwise stay, the exclusion disc keeping those cells from ever being seen again,
    /// and box the UGV in. Trees, taller, stay. 0: off.
    pub ugv_forget_body_m: f64,
    /// Depth and mask are paired by stamp within this (s).
    pub sync_slop_s: f64,
    /// The OctoMap is written here (.bt) on shutdown ("" = never).
    pub save_path: String,
    /// Explorer: a new goal is chosen at this rate (Hz).
    pub explore_rate_hz: f64,
}

impl Default for NodeSettings {
    fn default() -> Self {
        NodeSettings {
            odom_frame: "odom".into(),
            use_mask: true,
            update_rate_hz: 2.0,
            full_grid_period_s: 5.0,
            cloud_period_s: 10.0,
            ugv_exclusion_radius_m: 1.6,
            ugv_track_timeout_s: 1.0,
            ugv_forget_on_track: true,
            ugv_forget_body_m: 1.3,
            sync_slop_s: 0.005,
            save_path: String::new(),
            explore_rate_hz: 1.0,
        }
    }
}
