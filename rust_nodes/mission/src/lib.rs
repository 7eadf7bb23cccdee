//! snow_mission: the parts of the mission that are neither perception nor planning, without ROS:
//! the UAV's behaviour over a mission (`behaviour`: explore towards the goal, return, escort the
//! UGV), what crosses the UAV-UGV link (`channels`) and the modelled radio link_node runs
//! (`link`). mission_node and link_node
//! (rust_nodes/mission/node) are their thin ROS adapters.
pub mod behaviour;
pub mod channels;
pub mod link;

pub use behaviour::{Behaviour, BehaviourConfig, Phase};
pub use channels::{channel_of, MapChannel, CHANNELS};
pub use link::{Class, Link, LinkConfig};
