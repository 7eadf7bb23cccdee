//! snow_link: the UAV-UGV radio link on Eclipse Zenoh, without ROS. link_bridge
//! (rust_nodes/link/node) is its thin ROS adapter, one on each robot.
//!
//! What crosses is snow_mission's `CHANNELS`, each as its ROS serialisation (the bytes a bag
//! holds) on its own key expression (`keys`), at the Zenoh priority and congestion control of its
//! class (`qos`: control > map updates > telemetry), with a small envelope in the sample's
//! attachment (`envelope`: sequence number, send time) from which the receiving side counts what
//! was lost and late and measures latency (`receive`). Zenoh does the priorities on the wire,
//! reliability and fragmentation; what it does not do stays here: the bandwidth budget for map
//! updates and telemetry, "latest only", dropping stale messages, the byte accounting.
//! `config` makes the Zenoh configuration: endpoints, no scouting, user/password. `relay` is the
//! radio's faults for the harnesses (loss, latency, jitter, bandwidth, outages), not part of
//! either robot's stack.
pub mod config;
pub mod envelope;
pub mod keys;
pub mod qos;
pub mod receive;
pub mod relay;

pub use config::{BridgeParams, Role};
pub use envelope::Envelope;
pub use receive::{Receiver, Verdict};
