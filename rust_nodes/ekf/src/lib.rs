//! snow_ekf: a 15-state extended Kalman filter in robot_localization's state order, with its
//! kinematic model and its parameters, fusing any number of odometry, pose, twist and IMU
//! inputs (and NavSatFix, turned into local ENU about a datum as navsat_transform does). No
//! ROS here: `ekf_node` adapts it.
//!
//! State: x y z (world frame), roll pitch yaw, vx vy vz (body), vroll vpitch vyaw (body), ax ay
//! az (body). Each input fuses the subset of the state its `*_config` vector selects. Three
//! accelerometer-bias states follow internally (`estimate_accel_bias`); they are not published.
pub mod bound;
pub mod config;
pub mod filter;
pub mod fuser;
pub mod measurement;
pub mod navsat;
pub mod params;

pub use config::{EkfConfig, SensorConfig, SensorKind};
pub use filter::{Ekf, UpdateOutcome, STATE};
pub use fuser::{Estimate, Fuser, GpsMeasurement, ImuMeasurement, PoseMeasurement, Rejection, TwistMeasurement};

/// State indices, robot_localization's order.
pub mod idx {
    pub const X: usize = 0;
    pub const Y: usize = 1;
    pub const Z: usize = 2;
    pub const ROLL: usize = 3;
    pub const PITCH: usize = 4;
    pub const YAW: usize = 5;
    pub const VX: usize = 6;
    pub const VY: usize = 7;
    pub const VZ: usize = 8;
    pub const VROLL: usize = 9;
    pub const VPITCH: usize = 10;
    pub const VYAW: usize = 11;
    pub const AX: usize = 12;
    pub const AY: usize = 13;
    pub const AZ: usize = 14;
}
