//! The message-level logic of mission_node and link_node, testable without a master.
pub mod crossing;

use serde::{Deserialize, Serialize};
use snow_mission::{BehaviourConfig, LinkConfig};
use snow_msgs::grid::GridMirror;
use snow_msgs::msg::geometry_msgs::{Point, Pose, PoseStamped, Quaternion};
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_msgs::msg::std_msgs::Header;

/// config/mission.yaml.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MissionParams {
    pub behaviour: BehaviourConfig,
    /// Take the goal from /mission/goal (the operator's, or the simulator's scenario) and wait
    /// for it; false: behaviour.goal.
    pub goal_from_topic: bool,
    pub odom_frame: String,
    /// Behaviour steps per second.
    pub rate_hz: f64,
    /// Exit this long after the mission is done (s; < 0: keep running). With `required` in the
    /// launch file, that ends the launch.
    pub exit_after_done_s: f64,
}

impl Default for MissionParams {
    fn default() -> Self {
        MissionParams { behaviour: BehaviourConfig::default(), goal_from_topic: true, odom_frame: "odom".into(), rate_hz: 5.0, exit_after_done_s: -1.0 }
    }
}

/// (x, y, z) of an odometry message in `frame`, or why not.
/// The position of odometry taken (`snow_msgs::valid::OdometryInput` checked it).
pub fn odom_position(o: &Odometry) -> [f64; 3] {
    let p = &o.pose.pose.position;
    [p.x, p.y, p.z]
}

/// (x, y, yaw) of odometry taken.
pub fn odom_pose2(o: &Odometry) -> [f64; 3] {
    let p = odom_position(o);
    [p[0], p[1], snow_msgs::grid::yaw_of(&o.pose.pose.orientation).unwrap_or(0.0)]
}

/// (x, y, yaw) of a goal message in `frame`, or why not.
pub fn goal_of(g: &PoseStamped, frame: &str) -> Result<[f64; 3], String> {
    let p = &g.pose.position;
    if g.header.frame_id != frame {
        return Err(format!("goal in frame '{}', not '{frame}': ignored", g.header.frame_id));
    }
    snow_msgs::valid::pose(&g.pose).map_err(|e| format!("goal ignored: {e}"))?;
    match snow_msgs::grid::yaw_of(&g.pose.orientation) {
        Some(yaw) if p.x.is_finite() && p.y.is_finite() => Ok([p.x, p.y, yaw]),
        _ => Err("goal is not finite: ignored".into()),
    }
}

pub fn pose_stamped(x: f64, y: f64, z: f64, yaw: f64, stamp: rosrust::Time, frame: &str) -> PoseStamped {
    let (s, c) = (yaw / 2.0).sin_cos();
    PoseStamped { header: Header { seq: 0, stamp, frame_id: frame.into() }, pose: Pose { position: Point { x, y, z }, orientation: Quaternion { x: 0.0, y: 0.0, z: s, w: c } } }
}

/// The semantic grid as mission_node keeps it (full grids + updates), and whether a point is mapped.
#[derive(Default)]
pub struct MapView {
    pub grid: GridMirror,
}

impl MapView {
    pub fn on_grid(&mut self, g: &OccupancyGrid) -> Result<(), String> {
        self.grid.full(g, true)
    }
    pub fn on_update(&mut self, u: &MapUpdate) -> Result<usize, String> {
        self.grid.update(u)
    }
    /// None outside the grid (or before one came), else whether the cell is observed.
    pub fn known(&self, x: f64, y: f64) -> Option<bool> {
        let spec = self.grid.spec?;
        let k = spec.index(x, y)?;
        Some(self.grid.semantic.get(k).is_some_and(|&v| v >= 0))
    }
}

/// config/link.yaml.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LinkParams {
    pub link: LinkConfig,
    /// UGV-side topics are this prefix + the UAV-side name (/ugv/odometry -> /link/ugv/odometry).
    pub prefix: String,
    /// The link's clock (Hz): sends and deliveries happen on its ticks.
    pub tick_hz: f64,
    /// Heartbeats (control class) per second; the UGV's controller stops without them.
    pub heartbeat_hz: f64,
}

impl Default for LinkParams {
    fn default() -> Self {
        LinkParams { link: LinkConfig::default(), prefix: "/link".into(), tick_hz: 50.0, heartbeat_hz: 5.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_common::GridSpec;
    use snow_msgs::grid::{map_update, occupancy_grid};

    #[test]
    fn odometry_and_map_view_drop_bad_input() {
        let mut o = Odometry::default();
        o.header.frame_id = "odom".into();
        o.pose.pose.orientation.w = 1.0;
        o.pose.pose.position.x = 3.0;
        o.header.stamp = rosrust::Time::from_nanos(5_000_000_000);
        let mut input = snow_msgs::valid::OdometryInput::new("odom");
        assert!(input.check(&o, 0).is_ok());
        assert_eq!(odom_pose2(&o), [3.0, 0.0, 0.0]);
        o.header.stamp = rosrust::Time::from_nanos(6_000_000_000);
        assert!(snow_msgs::valid::OdometryInput::new("map").check(&o, 0).is_err());
        o.pose.pose.orientation.w = 0.0;
        assert!(input.check(&o, 0).is_err(), "zero quaternion");
        o.pose.pose.orientation.w = 1.0;
        o.pose.pose.position.y = f64::NAN;
        assert!(input.check(&o, 0).is_err());
        let mut g = pose_stamped(5.0, 6.0, 0.0, 0.5, rosrust::Time::default(), "odom");
        let q = goal_of(&g, "odom").unwrap();
        assert!((q[0] - 5.0).abs() < 1e-12 && (q[2] - 0.5).abs() < 1e-12);
        assert!(goal_of(&g, "map").is_err());
        g.pose.position.x = f64::NAN;
        assert!(goal_of(&g, "odom").is_err());
        g.pose.position.x = 5.0;
        g.pose.orientation.w = 3.0;
        assert!(goal_of(&g, "odom").unwrap_err().contains("quaternion"));
        let mut v = MapView::default();
        assert_eq!(v.known(0.0, 0.0), None, "no grid yet");
        let spec = GridSpec::square(10.0, 0.5);
        let mut sem = vec![-1i8; spec.len()];
        v.on_grid(&occupancy_grid(&spec, &sem, Header { frame_id: "odom".into(), ..Default::default() })).unwrap();
        assert_eq!(v.known(1.0, 1.0), Some(false));
        assert_eq!(v.known(50.0, 1.0), None);
        let k = spec.index(1.0, 1.0).unwrap();
        sem[k] = 0;
        v.on_update(&map_update(&spec, &[k as u32], &sem, &sem, 1, Header::default())).unwrap();
        assert_eq!(v.known(1.0, 1.0), Some(true));
        let mut bad = map_update(&spec, &[k as u32], &sem, &sem, 2, Header::default());
        bad.width += 1;
        assert!(v.on_update(&bad).is_err(), "an update of another grid");
    }

    #[test]
    fn config_files_document_the_defaults() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../config/");
        snow_common::config::check_documents_defaults::<MissionParams>(&std::path::Path::new(dir).join("mission.yaml"), "snow_nav config mission").unwrap();
        snow_common::config::check_documents_defaults::<LinkParams>(&std::path::Path::new(dir).join("link.yaml"), "snow_nav config link").unwrap();
    }
}
