//! Parameters with robot_localization-like names (see config/ekf.yaml for the documented
//! defaults).
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EkfConfig {
    /// Output rate of /uav/odometry/filtered and the TF (Hz).
    pub frequency: f64,
    /// A sensor silent for longer than this is reported stale (s); the filter keeps predicting.
    pub sensor_timeout: f64,
    pub odom_frame: String,
    pub base_link_frame: String,
    pub imu0: String,
    /// Which state variables the IMU measures (x y z, r p y, vx vy vz, vr vp vy, ax ay az).
    pub imu0_config: [bool; 15],
    pub imu0_remove_gravitational_acceleration: bool,
    /// Remove gravity with the filter's (smoothed) attitude instead of the IMU message's own
    /// (robot_localization uses the message's; its noise then leaks into the acceleration).
    pub imu0_gravity_from_estimate: bool,
    /// Mahalanobis thresholds (in standard deviations) per IMU part; inf = no gating.
    pub imu0_pose_rejection_threshold: f64,
    pub imu0_twist_rejection_threshold: f64,
    pub imu0_linear_acceleration_rejection_threshold: f64,
    pub gps0: String,
    pub gps0_config: [bool; 15],
    /// Gating of GPS fixes (standard deviations): rejects multipath outliers.
    pub gps0_pose_rejection_threshold: f64,
    /// Datum [lat deg, lon deg, alt m] of the odom frame's origin; empty = the first fix.
    pub datum: Vec<f64>,
    /// Added to the IMU's heading to make it ENU (navsat_transform's yaw_offset plus the
    /// magnetic declination), rad.
    pub yaw_offset: f64,
    /// Diagonal of the process noise (per second), robot_localization's order.
    pub process_noise_covariance: [f64; 15],
    /// Diagonal of the initial covariance (not robot_localization's 1e-9: the start is unknown).
    pub initial_estimate_covariance: [f64; 15],
    /// Measurements are held this long (s) and fused in stamp order; older ones are rejected.
    pub reorder_window: f64,
    /// Variances below this (zero, unset) are raised to it.
    pub min_variance: f64,
    /// A measurement stamped this much before the filter's time (s) resets the filter (a bag
    /// restarted, the clock jumped back).
    pub reset_on_time_jump_back: f64,
    pub gravity: f64,
    /// Estimate accelerometer biases (3 states after robot_localization's 15, not published):
    /// without them the filter cannot average GPS over long windows.
    pub estimate_accel_bias: bool,
    /// Initial variance and random-walk variance per second of each accelerometer bias.
    pub accel_bias_initial_covariance: f64,
    pub accel_bias_process_noise: f64,
    /// Include the w x v term in the body-frame velocity model (robot_localization: false).
    pub coriolis: bool,
}

impl Default for EkfConfig {
    fn default() -> Self {
        let f = false;
        let t = true;
        EkfConfig {
            frequency: 30.0,
            sensor_timeout: 0.1,
            odom_frame: "odom".into(),
            base_link_frame: "uav/base_link".into(),
            imu0: "/uav/imu/data".into(),
            imu0_config: [f, f, f, t, t, t, f, f, f, t, t, t, t, t, t],
            imu0_remove_gravitational_acceleration: true,
            imu0_gravity_from_estimate: true,
            imu0_pose_rejection_threshold: f64::INFINITY,
            imu0_twist_rejection_threshold: f64::INFINITY,
            imu0_linear_acceleration_rejection_threshold: f64::INFINITY,
            gps0: "/uav/gps/fix".into(),
            gps0_config: [t, t, t, f, f, f, f, f, f, f, f, f, f, f, f],
            gps0_pose_rejection_threshold: 4.0,
            datum: vec![46.55, 8.05, 2400.0],
            yaw_offset: 0.0,
            process_noise_covariance: [
                0.0, 0.0, 0.0, 1e-4, 1e-4, 1e-4, 1e-5, 1e-5, 1e-5, 0.02, 0.02, 0.02, 4.0, 4.0, 4.0,
            ],
            initial_estimate_covariance: [
                1.0, 1.0, 1.0, 0.1, 0.1, 0.3, 1.0, 1.0, 1.0, 0.1, 0.1, 0.1, 1.0, 1.0, 1.0,
            ],
            reorder_window: 0.02,
            min_variance: 1e-6,
            reset_on_time_jump_back: 1.0,
            gravity: 9.80665,
            estimate_accel_bias: true,
            accel_bias_initial_covariance: 2.5e-3,
            accel_bias_process_noise: 1e-6,
            coriolis: true,
        }
    }
}
