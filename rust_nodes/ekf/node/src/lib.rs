//! ekf_node's message handling, testable without a master: sensor_msgs -> snow_ekf
//! measurements (ROS conventions: covariance[0] = -1 marks a part as absent) and the estimate
//! -> nav_msgs/Odometry and the odom -> base_link transform.
use nalgebra::UnitQuaternion;
use snow_ekf::{Estimate, GpsMeasurement, ImuMeasurement};
use snow_msgs::msg::{geometry_msgs, nav_msgs, sensor_msgs};
use snow_msgs::header;

use snow_msgs::convert::geom::{from_vec3 as v3, point, quat, vec3};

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

pub fn transform(e: &Estimate, odom_frame: &str, base_frame: &str) -> geometry_msgs::TransformStamped {
    let ns = snow_common::stamp::Stamp::from_secs(e.stamp).nanos() as u64;
    let m = nalgebra::Isometry3::from_parts(nalgebra::Translation3::from(e.position), e.orientation);
    snow_msgs::tf::transform_msg(odom_frame, base_frame, ns, &m)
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
        let mut f = snow_ekf::Fuser::new(snow_ekf::EkfConfig::default());
        // a zero quaternion passes validation as finite but is rejected as not unit when fused
        assert!(f.push_imu(imu_from_msg(&bad)).is_ok());
    }
}
