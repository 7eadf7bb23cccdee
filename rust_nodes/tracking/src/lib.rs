//! snow_track: the UGV seen from the UAV. A detector in YOLOv5's ONNX convention (`yolo`), the
//! paper's depth pose, Algorithm 1, with its gaps fixed (`pose`), and a track filter over time
//! (`filter`). No ROS here: `tracker_node` adapts it.
pub mod filter;
pub mod metrics;
pub mod pose;
pub mod yolo;

pub use yolo::{Detection, Detector, NmsParams};
