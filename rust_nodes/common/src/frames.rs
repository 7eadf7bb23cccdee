//! Frame names (REP-105) and the fixed transforms of the UAV's camera mount.
//!
//! `map -> odom -> uav/base_link -> uav/camera_link -> uav/camera_optical`, `odom -> ugv/base_link`.
//! Bodies are FLU (x forward, y left, z up), the world is ENU. The camera looks straight down:
//! `camera_link` is the base pitched +90 deg about y (its x axis points down), and the optical
//! frame is the usual z-forward, x-right, y-down frame below `camera_link`.
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

pub const MAP: &str = "map";
pub const ODOM: &str = "odom";
pub const UAV_BASE: &str = "uav/base_link";
pub const UAV_CAMERA_LINK: &str = "uav/camera_link";
pub const UAV_CAMERA_OPTICAL: &str = "uav/camera_optical";
pub const UAV_IMU: &str = "uav/imu_link";
pub const UAV_GPS: &str = "uav/gps_link";
pub const UGV_BASE: &str = "ugv/base_link";

/// Camera mount: translation of camera_link in uav/base_link (m).
pub const CAMERA_OFFSET: [f64; 3] = [0.10, 0.0, -0.08];

pub fn quat_from_rpy(roll: f64, pitch: f64, yaw: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(roll, pitch, yaw)
}

/// uav/base_link -> uav/camera_link (camera_link x axis along the body's -z: looking down).
pub fn base_to_camera_link() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(CAMERA_OFFSET[0], CAMERA_OFFSET[1], CAMERA_OFFSET[2]),
        quat_from_rpy(0.0, std::f64::consts::FRAC_PI_2, 0.0),
    )
}

/// uav/camera_link -> uav/camera_optical (the standard rpy = (-pi/2, 0, -pi/2)).
pub fn camera_link_to_optical() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        quat_from_rpy(-std::f64::consts::FRAC_PI_2, 0.0, -std::f64::consts::FRAC_PI_2),
    )
}

/// uav/base_link -> uav/camera_optical.
pub fn base_to_optical() -> Isometry3<f64> {
    base_to_camera_link() * camera_link_to_optical()
}

/// Pose of a body in the world from position and roll/pitch/yaw (ENU, FLU).
pub fn pose(p: Vector3<f64>, roll: f64, pitch: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(p), quat_from_rpy(roll, pitch, yaw))
}

/// Wrap an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut r = a.rem_euclid(two_pi);
    if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn optical_axis_points_down_and_image_x_is_body_right() {
        let t = base_to_optical();
        let z = t.rotation * Vector3::z();
        assert!((z - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12, "{z}");
        // image x (right) is the body's -y (right of a FLU body) when looking down
        let x = t.rotation * Vector3::x();
        assert!((x - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12, "{x}");
        // image y (down in the image) is the body's -x (backwards)
        let y = t.rotation * Vector3::y();
        assert!((y - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12, "{y}");
    }
    #[test]
    fn wrap() {
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5) + 0.5).abs() < 1e-12);
        assert!((wrap_angle(7.0) - (7.0 - 2.0 * std::f64::consts::PI)).abs() < 1e-12);
    }
}
