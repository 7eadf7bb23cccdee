//! The message-level logic of mapper_node and explorer_node, testable without a master.
//!
//! mapper_node: depth (32FC1 m / 16UC1 mm) + road mask (mono8) paired by stamp, camera_info,
//! the camera pose from TF (odom <- camera frame), the tracked UGV (/ugv/odometry) left out of
//! the map; the grids and change lists as messages; the labelled OctoMap cloud; the .bt file.

pub mod explore;
pub mod mapper;

pub use mapper::*;
