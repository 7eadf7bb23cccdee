//! snow_mission: the parts of the mission that are neither perception nor planning, without ROS:
//! the UAV's behaviour over a mission (`behaviour`: explore towards the goal, return, escort the
//! UGV) and the prioritised UAV-UGV link (`link`). mission_node and link_node
//! (rust_nodes/mission/node) are their thin ROS adapters.
pub mod behaviour;
pub mod link;

pub use behaviour::{Behaviour, BehaviourConfig, Phase};
pub use link::{Class, Link, LinkConfig};
