//! ekf_node's message handling, testable without a master: sensor_msgs, nav_msgs and
//! geometry_msgs -> snow_ekf measurements (ROS conventions: covariance[0] = -1 marks an IMU part
//! as absent) and the estimate -> nav_msgs/Odometry, the world -> base_link (or map -> odom)
//! transform and the acceleration.
use nalgebra::{Isometry3, UnitQuaternion};
use snow_ekf::{Estimate, GpsMeasurement, ImuMeasurement, PoseMeasurement, TwistMeasurement};
use snow_msgs::msg::{geometry_msgs, nav_msgs, sensor_msgs};
use snow_msgs::header;

use snow_msgs::convert::geom::{from_vec3 as v3, point, quat, vec3};

pub mod uav;

pub fn imu_from_msg(m: &sensor_msgs::Imu) -> ImuMeasurement {
    let q = &m.orientation;
    let orientation = (m.orientation_covariance[0] != -1.0).then(|| {
        // normalise what is nearly unit; the fuser rejects what is far from it
        let raw = nalgebra::Quaternion::new(q.w, q.x, q.y, q.z);
        let n = raw.norm();
        let uq = if (n - 1.0).abs() < 1e-3 && n.is_finite() { UnitQuaternion::from_quaternion(raw) } else { UnitQuaternion::new_unchecked(raw) };
        (uq, m.orientation_covariance)
    });
    ImuMeasurement {
        stamp: m.header.stamp.seconds(),
        orientation,
        angular_velocity: (m.angular_velocity_covariance[0] != -1.0).then(|| (v3(&m.angular_velocity), m.angular_velocity_covariance)),
        linear_acceleration: (m.linear_acceleration_covariance[0] != -1.0).then(|| (v3(&m.linear_acceleration), m.linear_acceleration_covariance)),
    }
}

/// What is odd in an IMU message that is taken anyway: a part whose covariance is all zeros
/// ("unknown" in sensor_msgs/Imu's words) is fused with the filter's floor variance instead.
pub fn imu_note(m: &sensor_msgs::Imu) -> Option<String> {
    let zero: Vec<&str> = [("orientation", &m.orientation_covariance), ("angular velocity", &m.angular_velocity_covariance), ("linear acceleration", &m.linear_acceleration_covariance)]
        .iter()
        .filter(|(_, c)| c[0] != -1.0 && c.iter().all(|v| *v == 0.0))
        .map(|(n, _)| *n)
        .collect();
    (!zero.is_empty()).then(|| format!("IMU {} covariance all zero (unknown): fused with the floor variance (min_variance)", zero.join(", ")))
}

/// The same for a GPS fix's position covariance.
pub fn gps_note(m: &sensor_msgs::NavSatFix) -> Option<String> {
    (m.position_covariance.iter().all(|v| *v == 0.0)).then(|| "GPS position covariance all zero (unknown): fused with the floor variance (min_variance)".to_string())
}

pub fn gps_from_msg(m: &sensor_msgs::NavSatFix) -> GpsMeasurement {
    GpsMeasurement {
        stamp: m.header.stamp.seconds(),
        latitude: m.latitude,
        longitude: m.longitude,
        altitude: m.altitude,
        covariance: m.position_covariance,
        status: m.status.status,
    }
}

/// A pose with covariance as a measurement at `stamp` (s); the quaternion taken as it is (the
/// fuser rejects one far from unit).
pub fn pose_from_msg(p: &geometry_msgs::PoseWithCovariance, stamp: f64) -> PoseMeasurement {
    let q = &p.pose.orientation;
    PoseMeasurement { stamp, position: v3p(&p.pose.position), orientation: UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)), covariance: p.covariance }
}

pub fn twist_from_msg(t: &geometry_msgs::TwistWithCovariance, stamp: f64) -> TwistMeasurement {
    TwistMeasurement { stamp, linear: v3(&t.twist.linear), angular: v3(&t.twist.angular), covariance: t.covariance }
}

fn v3p(p: &geometry_msgs::Point) -> nalgebra::Vector3<f64> {
    nalgebra::Vector3::new(p.x, p.y, p.z)
}

/// Whether `frame` is `own` (an empty frame_id is taken as the node's own frame).
pub fn same_frame(frame: &str, own: &str) -> bool {
    let f = frame.trim_start_matches('/');
    f.is_empty() || f == own.trim_start_matches('/')
}

pub fn odometry(e: &Estimate, odom_frame: &str, base_frame: &str) -> nav_msgs::Odometry {
    let st = snow_common::stamp::Stamp::from_secs(e.stamp);
    nav_msgs::Odometry {
        header: header(st, odom_frame),
        child_frame_id: base_frame.into(),
        pose: geometry_msgs::PoseWithCovariance {
            pose: geometry_msgs::Pose {
                position: point(&e.position),
                orientation: quat(&e.orientation),
            },
            covariance: e.pose_covariance,
        },
        twist: geometry_msgs::TwistWithCovariance {
            twist: geometry_msgs::Twist {
                linear: vec3(&e.linear_velocity),
                angular: vec3(&e.angular_velocity),
            },
            covariance: e.twist_covariance,
        },
    }
}

/// The estimate as world_frame -> base_link.
pub fn pose_of(e: &Estimate) -> Isometry3<f64> {
    Isometry3::from_parts(nalgebra::Translation3::from(e.position), e.orientation)
}

/// The transform `parent -> child` of `m`, stamped at the estimate's time plus `offset_s`
/// (transform_time_offset).
pub fn transform(e: &Estimate, parent: &str, child: &str, m: &Isometry3<f64>, offset_s: f64) -> geometry_msgs::TransformStamped {
    let ns = snow_common::stamp::Stamp::from_secs(e.stamp + offset_s).nanos() as u64;
    snow_msgs::tf::transform_msg(parent, child, ns, m)
}

/// accel/filtered: the body-frame linear acceleration, gravity removed, with its covariance;
/// the angular part is not estimated (zero, covariance zero).
pub fn accel(e: &Estimate, base_frame: &str) -> geometry_msgs::AccelWithCovarianceStamped {
    let st = snow_common::stamp::Stamp::from_secs(e.stamp);
    let mut covariance = [0.0; 36];
    for i in 0..3 {
        for j in 0..3 {
            covariance[i * 6 + j] = e.acceleration_covariance[i * 3 + j];
        }
    }
    geometry_msgs::AccelWithCovarianceStamped {
        header: header(st, base_frame),
        accel: geometry_msgs::AccelWithCovariance { accel: geometry_msgs::Accel { linear: vec3(&e.linear_acceleration), angular: geometry_msgs::Vector3::default() }, covariance },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn absent_parts_follow_the_ros_convention() {
        let mut m = sensor_msgs::Imu::default();
        m.orientation.w = 1.0;
        m.orientation_covariance[0] = -1.0;
        m.angular_velocity_covariance = [1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4];
        let i = imu_from_msg(&m);
        assert!(i.orientation.is_none());
        assert!(i.angular_velocity.is_some());
        // an all-zero covariance is "unknown", not "absent": kept (the fuser floors it)
        assert!(i.linear_acceleration.is_some());
        let mut bad = sensor_msgs::Imu::default();
        bad.orientation = geometry_msgs::Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
        let mut f = snow_ekf::Fuser::new(snow_ekf::EkfConfig::uav());
        // a zero quaternion passes validation as finite but is rejected as not unit when fused
        assert!(f.push_imu(imu_from_msg(&bad)).is_ok());
    }
}
