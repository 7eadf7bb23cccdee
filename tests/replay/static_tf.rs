//! The static transforms in launch/include/static_tf.launch are the ones the Rust code uses
//! (snow_common::frames), so the simulator renders from where TF says the camera is.
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use snow_common::frames;
use snow_nav_tests::repo_root;

fn launch_tf(parent: &str, child: &str) -> Isometry3<f64> {
    let text = std::fs::read_to_string(repo_root().join("launch/include/static_tf.launch")).unwrap();
    let args = text
        .split("args=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap().split_whitespace().collect::<Vec<_>>())
        .find(|a| a.len() == 8 && a[6] == parent && a[7] == child)
        .unwrap_or_else(|| panic!("no static transform {parent} -> {child}"));
    let v: Vec<f64> = args[..6].iter().map(|x| x.parse().unwrap()).collect();
    // static_transform_publisher: x y z yaw pitch roll
    Isometry3::from_parts(Translation3::new(v[0], v[1], v[2]), UnitQuaternion::from_euler_angles(v[5], v[4], v[3]))
}

#[test]
fn launch_file_matches_frames_rs() {
    let a = launch_tf(frames::UAV_BASE, frames::UAV_CAMERA_LINK);
    let b = frames::base_to_camera_link();
    assert!((a.translation.vector - b.translation.vector).norm() < 1e-9);
    assert!(a.rotation.angle_to(&b.rotation) < 1e-9);
    let a = launch_tf(frames::UAV_CAMERA_LINK, frames::UAV_CAMERA_OPTICAL);
    assert!(a.rotation.angle_to(&frames::camera_link_to_optical().rotation) < 1e-9);
    let odom = launch_tf(frames::MAP, frames::ODOM);
    assert!(odom.translation.vector.norm() < 1e-12 && odom.rotation.angle() < 1e-12);
}
