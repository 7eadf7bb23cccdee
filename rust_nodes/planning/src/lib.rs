//! UGV planning (see README.md): OMPL's Reeds-Shepp state space and RRT* (Debian's libompl
//! through a C shim) on the mapper's costmap, the path checks the re-planning needs, and the
//! planner's state (when to re-plan). No ROS here: planner_node is the thin adapter.
pub mod config;
pub mod footprint;
pub mod ompl;
pub mod path;
pub mod plan;
pub mod replanner;
pub mod teb;
#[cfg(test)]
pub(crate) mod test_support;

pub use config::PlannerConfig;
pub use footprint::*;
pub use ompl::{one_way_curve, rs_distance, rs_interpolate, rs_segments, Pose2};
pub use path::*;
pub use plan::*;
pub use replanner::*;

/// The costmap's values (mapper_node's /map/costmap; their home is snow_common::grid::cost).
pub use snow_common::grid::cost::{INSCRIBED, LETHAL};
