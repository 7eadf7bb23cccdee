//! What the fuser takes in and why it turns a message away: the measurements of each kind of
//! input (in its message's frame, as the node converted it), the magnitudes no sensor reports,
//! and the rejections with their log wording and kind.
use nalgebra::{UnitQuaternion, Vector3};
use std::fmt;

/// One IMU sample in the IMU's frame; a part is None when the message marks it absent
/// (covariance[0] = -1).
#[derive(Clone, Debug)]
pub struct ImuMeasurement {
    pub stamp: f64,
    pub orientation: Option<(UnitQuaternion<f64>, [f64; 9])>,
    pub angular_velocity: Option<(Vector3<f64>, [f64; 9])>,
    pub linear_acceleration: Option<(Vector3<f64>, [f64; 9])>,
}

#[derive(Clone, Debug)]
pub struct GpsMeasurement {
    pub stamp: f64,
    pub latitude: f64,
    pub longitude: f64,
    pub altitude: f64,
    /// ENU position covariance, row-major 3x3 (NavSatFix's position_covariance).
    pub covariance: [f64; 9],
    /// NavSatStatus.status: < 0 means no fix.
    pub status: i8,
}

/// A pose in its message's frame, with its 6x6 covariance (x y z, rotation about x y z).
#[derive(Clone, Debug)]
pub struct PoseMeasurement {
    pub stamp: f64,
    pub position: Vector3<f64>,
    pub orientation: UnitQuaternion<f64>,
    pub covariance: [f64; 36],
}

/// A twist in its message's frame (an odometry's child frame), with its 6x6 covariance.
#[derive(Clone, Debug)]
pub struct TwistMeasurement {
    pub stamp: f64,
    pub linear: Vector3<f64>,
    pub angular: Vector3<f64>,
    pub covariance: [f64; 36],
}

/// Magnitudes no sensor of a flying or driving robot reports: an encoding or unit error.
/// Accelerations (m/s^2; a 16 g accelerometer reads up to 157), rates (rad/s; a 2000 deg/s
/// gyroscope up to 35), speeds (m/s), positions (m), variances (a huge covariance is no
/// measurement), GPS altitude (m).
pub const MAX_ACCELERATION: f64 = 1000.0;
pub const MAX_RATE: f64 = 40.0;
pub const MAX_SPEED: f64 = 1000.0;
pub const MAX_POSITION: f64 = 1e7;
pub const MAX_VARIANCE: f64 = 1e12;
pub const MAX_ALTITUDE: f64 = 1e5;

/// Why a message, or a part of it, was not fused. `sensor` is the input's parameter name
/// (`imu0`, `odom1`, `gps0`).
#[derive(Clone, Debug, PartialEq)]
pub enum Rejection {
    NonFinite { sensor: String, what: &'static str },
    /// A value out of any sensor's range (the limits above).
    Implausible { sensor: String, what: &'static str, value: f64 },
    NoFix { sensor: String },
    /// Older than the filter, or stamped as the sensor's newest message (a repeat).
    Late { sensor: String, stamp: f64, filter_time: f64 },
    Gated { sensor: String, part: &'static str, sigma: f64 },
    Singular { sensor: String, part: &'static str },
    BadQuaternion { sensor: String },
}

impl fmt::Display for Rejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rejection::NonFinite { sensor, what } => write!(f, "dropping {sensor} message: non-finite {what}"),
            Rejection::Implausible { sensor, what, value } => write!(f, "dropping {sensor} message: implausible {what} ({value:.3e})"),
            Rejection::NoFix { sensor } => write!(f, "dropping {sensor} message: status says no fix"),
            Rejection::Late { sensor, stamp, filter_time } => {
                write!(f, "dropping {sensor} message stamped {stamp:.3} s: older than the filter, or a repeat of the sensor's newest stamp ({filter_time:.3} s)")
            }
            Rejection::Gated { sensor, part, sigma } => write!(f, "rejecting {sensor} {part}: {sigma:.1} sigma from the estimate"),
            Rejection::Singular { sensor, part } => write!(f, "rejecting {sensor} {part}: singular innovation covariance"),
            Rejection::BadQuaternion { sensor } => write!(f, "dropping {sensor} orientation: not a unit quaternion"),
        }
    }
}

impl Rejection {
    /// The kind of problem, for rate-limited logging: a line per kind and sensor.
    pub fn kind(&self) -> String {
        let (sensor, class) = match self {
            Rejection::NonFinite { sensor, .. } => (sensor, "non-finite"),
            Rejection::Implausible { sensor, .. } => (sensor, "implausible"),
            Rejection::NoFix { sensor } => (sensor, "no fix"),
            Rejection::Late { sensor, .. } => (sensor, "late"),
            Rejection::Gated { sensor, .. } => (sensor, "gated"),
            Rejection::Singular { sensor, .. } => (sensor, "singular"),
            Rejection::BadQuaternion { sensor } => (sensor, "quaternion"),
        };
        format!("ekf: {sensor} {class}")
    }

    /// A problem of the data (an error), not of its timing or consistency (a warning).
    pub fn is_error(&self) -> bool {
        matches!(self, Rejection::NonFinite { .. } | Rejection::Implausible { .. } | Rejection::Singular { .. } | Rejection::BadQuaternion { .. })
    }
}

/// A value's magnitude within `max`, or the rejection naming it.
pub(crate) fn plausible(sensor: &str, what: &'static str, v: &[f64], max: f64) -> Result<(), Rejection> {
    match v.iter().find(|x| x.abs() > max) {
        Some(&value) => Err(Rejection::Implausible { sensor: sensor.into(), what, value }),
        None => Ok(()),
    }
}

/// Every value finite, every diagonal entry of the n x n row-major covariance within
/// MAX_VARIANCE.
pub(crate) fn sound(sensor: &str, what: &'static str, cov_what: &'static str, v: &[f64], c: &[f64], max: f64) -> Result<(), Rejection> {
    if v.iter().any(|x| !x.is_finite()) {
        return Err(Rejection::NonFinite { sensor: sensor.into(), what });
    }
    if c.iter().any(|x| !x.is_finite()) {
        return Err(Rejection::NonFinite { sensor: sensor.into(), what: cov_what });
    }
    plausible(sensor, what, v, max)?;
    let n = (c.len() as f64).sqrt() as usize;
    let diag: Vec<f64> = (0..n).map(|i| c[i * n + i]).collect();
    plausible(sensor, cov_what, &diag, MAX_VARIANCE)
}
