//! snow_track: the UGV seen from the UAV. A detector in YOLOv5's ONNX convention (`yolo`), the
//! paper's depth pose, Algorithm 1, with its gaps fixed (`pose`), a track filter over time
//! (`filter`) and the commanded direction of travel that helps it hold the heading (`travel`).
//! No ROS here: `tracker_node` adapts it.
pub mod filter;
pub mod metrics;
pub mod pose;
pub mod travel;
pub mod yolo;

pub use yolo::{Detection, Detector, NmsParams};

use nalgebra::Isometry3;
use pose::{GroundPose, ImagePose, PoseConfig, PoseError};
use snow_common::{DepthImage, PinholeCamera, RgbImage};

/// The class the UGV detector reports for the UGV.
pub const UGV_CLASS: usize = 0;

/// One frame's measurement of the UGV: the box it came from, Algorithm 1's result in the
/// image, and the pose on the ground in odom.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    pub det: Detection,
    pub image: ImagePose,
    pub ground: GroundPose,
}

/// The most confident UGV box (there is one UGV).
pub fn best_detection(dets: &[Detection]) -> Option<Detection> {
    dets.iter().filter(|d| d.class == UGV_CLASS).max_by(|a, b| a.score.total_cmp(&b.score)).copied()
}

/// Pose of the UGV in `det` from the depth image, put on the ground in odom.
pub fn observe(det: &Detection, depth: &DepthImage, rgb: Option<&RgbImage>, cam: &PinholeCamera, odom_from_optical: &Isometry3<f64>, cfg: &PoseConfig) -> Result<Observation, PoseError> {
    let image = pose::image_pose_rgbd(depth, rgb, cam, det, cfg)?;
    let ground = pose::locate(&image, cam, odom_from_optical, cfg);
    Ok(Observation { det: *det, image, ground })
}
