//! planner_node's message-level logic, testable without a master: the costmap mirrored from
//! /map/costmap + /map/updates, the UGV pose from /ugv/odometry, goals (PoseStamped), the
//! planner's decisions, /ugv/global_path.
//!
//! teb_node's logic: `local`.

pub mod local;
pub mod planner;

pub use planner::*;
