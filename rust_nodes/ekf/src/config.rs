//! ekf_node's parameters: robot_localization's ekf_localization_node parameters, with its
//! names and defaults, and this project's additions (each off by default, so that a
//! robot_localization launch file behaves as it did). Parsed from the node's private namespace
//! as the parameter server holds it (`params::parse`); docs/ekf.md lists every parameter.
use crate::idx::*;

/// The kinds of input robot_localization numbers (`odom0`, `pose0`, `twist0`, `imu0`, ...), and
/// this project's NavSatFix input (`gps0`, fused as navsat_transform would turn it into a pose).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SensorKind {
    /// nav_msgs/Odometry: a pose (in header.frame_id) and a twist (in child_frame_id).
    Odom,
    /// geometry_msgs/PoseWithCovarianceStamped.
    Pose,
    /// geometry_msgs/TwistWithCovarianceStamped.
    Twist,
    /// sensor_msgs/Imu: orientation, angular velocity, linear acceleration.
    Imu,
    /// sensor_msgs/NavSatFix, local ENU about `datum` (position only).
    Gps,
}

impl SensorKind {
    pub const ALL: [SensorKind; 5] = [SensorKind::Odom, SensorKind::Pose, SensorKind::Twist, SensorKind::Imu, SensorKind::Gps];
    /// The parameter prefix: `odom`, `pose`, `twist`, `imu`, `gps`.
    pub fn prefix(self) -> &'static str {
        match self {
            SensorKind::Odom => "odom",
            SensorKind::Pose => "pose",
            SensorKind::Twist => "twist",
            SensorKind::Imu => "imu",
            SensorKind::Gps => "gps",
        }
    }
}

/// One numbered input: `<prefix><index>` and its `_config`, `_differential`, ... parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorConfig {
    pub kind: SensorKind,
    pub index: usize,
    /// The topic (the `odom0` parameter's value), resolved as a ROS name by the node.
    pub topic: String,
    /// Which of the 15 state variables it measures (x y z, roll pitch yaw, vx vy vz, vroll
    /// vpitch vyaw, ax ay az); robot_localization's default: none.
    pub config: [bool; 15],
    /// Poses differentiated and fused as velocities (the previous message of the sensor to
    /// this one, over their stamps' difference).
    pub differential: bool,
    /// Poses relative to the sensor's first message.
    pub relative: bool,
    pub queue_size: usize,
    /// Accepted, as robot_localization's: messages are taken as they come.
    pub nodelay: bool,
    /// Mahalanobis gates (standard deviations; f64::MAX = none) of the pose part (pose,
    /// orientation), the twist part (velocities, angular velocity) and the IMU's acceleration.
    /// `poseN_rejection_threshold` and `twistN_rejection_threshold` set the one of their kind.
    pub pose_rejection_threshold: f64,
    pub twist_rejection_threshold: f64,
    pub linear_acceleration_rejection_threshold: f64,
    /// IMUs: subtract gravity from the acceleration.
    pub remove_gravitational_acceleration: bool,
    /// IMUs (this project's): remove gravity with the filter's attitude instead of the
    /// message's own orientation (whose noise then leaks into the acceleration).
    pub gravity_from_estimate: bool,
}

impl SensorConfig {
    /// robot_localization's defaults for a sensor of `kind` on `topic`.
    pub fn new(kind: SensorKind, index: usize, topic: &str) -> SensorConfig {
        SensorConfig {
            kind,
            index,
            topic: topic.into(),
            config: [false; 15],
            differential: false,
            relative: false,
            queue_size: 1,
            nodelay: false,
            pose_rejection_threshold: f64::MAX,
            twist_rejection_threshold: f64::MAX,
            linear_acceleration_rejection_threshold: f64::MAX,
            remove_gravitational_acceleration: false,
            gravity_from_estimate: false,
        }
    }

    /// `odom0`, `imu1`, ...
    pub fn name(&self) -> String {
        format!("{}{}", self.kind.prefix(), self.index)
    }

    /// Whether it measures any of the state variables `range`.
    pub fn measures(&self, range: std::ops::Range<usize>) -> bool {
        self.config[range].iter().any(|b| *b)
    }
}

/// 15 x 15, row-major.
pub type Matrix15 = Vec<f64>;

/// A diagonal 15 x 15 matrix, row-major.
pub fn diagonal(d: &[f64; 15]) -> Matrix15 {
    let mut m = vec![0.0; 225];
    for i in 0..15 {
        m[i * 15 + i] = d[i];
    }
    m
}

#[derive(Clone, Debug, PartialEq)]
pub struct EkfConfig {
    // --- robot_localization's, with its defaults ---
    /// Output rate of odometry/filtered and the TF (Hz).
    pub frequency: f64,
    /// With no measurement for this long (s) the node publishes the prediction; a sensor silent
    /// for longer is reported. Default 1 / frequency.
    pub sensor_timeout: f64,
    /// Planar: z, roll, pitch and their rates, and az held at zero.
    pub two_d_mode: bool,
    /// Added to the TF's stamp (s).
    pub transform_time_offset: f64,
    /// How long a sensor's transform may be older than its message (s); 0 = the latest.
    pub transform_timeout: f64,
    pub publish_tf: bool,
    /// Also publish accel/filtered (geometry_msgs/AccelWithCovarianceStamped).
    pub publish_acceleration: bool,
    /// Publish the estimate predicted to the node's clock instead of the last measurement's.
    pub predict_to_current_time: bool,
    pub map_frame: String,
    pub odom_frame: String,
    pub base_link_frame: String,
    /// The frame the pose is estimated in: odom_frame (TF odom -> base_link) or map_frame (TF
    /// map -> odom, through the odom -> base_link that another source publishes).
    pub world_frame: String,
    /// Process noise per second, 15 x 15 row-major (15 values: the diagonal).
    pub process_noise_covariance: Matrix15,
    pub initial_estimate_covariance: Matrix15,
    /// Scale the pose block of the process noise by the squared speed, as robot_localization.
    pub dynamic_process_noise_covariance: bool,
    /// Magnitude of gravity (m/s^2), removed from IMUs that ask for it.
    pub gravitational_acceleration: f64,
    pub sensors: Vec<SensorConfig>,
    // --- this project's additions ---
    /// Include the w x v transport term in the body-velocity model (robot_localization: false).
    pub coriolis: bool,
    /// Three accelerometer-bias states after the 15 (not published): IMU acceleration =
    /// acceleration + bias, learnt through the kinematics from position or velocity sensors.
    pub estimate_accel_bias: bool,
    /// Initial variance and random-walk variance per second of each accelerometer bias.
    pub accel_bias_initial_covariance: f64,
    pub accel_bias_process_noise: f64,
    /// Each state variable not yet measured is set by its first measurement (robot_localization
    /// sets only those of the very first message; a GPS fix after an IMU message is then fused
    /// against the initial estimate, which with a tight initial covariance it cannot move).
    pub initialize_each_variable: bool,
    /// The output is published only once each of these variables has been measured (the UAV:
    /// x, y, z, so that nothing downstream sees the zero pose the filter starts from before the
    /// first GPS fix); robot_localization's behaviour, all false: from the first measurement.
    pub publish_once_measured: [bool; 15],
    /// Measurements wait this long (s) and are fused in stamp order; older ones are late.
    pub reorder_window: f64,
    /// Variances below this (zero, unset) are raised to it (robot_localization: 1e-9).
    pub min_variance: f64,
    /// A message stamped this far (s) behind the filter resets it (a bag restarted).
    pub reset_on_time_jump_back: f64,
    /// GPS (`gps0`): the datum [lat deg, lon deg, alt m] of the world frame's origin (empty =
    /// the first fix) and the yaw added to IMU headings to make them ENU (rad).
    pub datum: Vec<f64>,
    pub yaw_offset: f64,
}

/// robot_localization's default process noise diagonal.
pub const RL_PROCESS_NOISE: [f64; 15] = [0.05, 0.05, 0.06, 0.03, 0.03, 0.06, 0.025, 0.025, 0.04, 0.01, 0.01, 0.02, 0.01, 0.01, 0.015];

impl Default for EkfConfig {
    /// robot_localization's defaults, no sensor, this project's additions off.
    fn default() -> Self {
        EkfConfig {
            frequency: 30.0,
            sensor_timeout: 1.0 / 30.0,
            two_d_mode: false,
            transform_time_offset: 0.0,
            transform_timeout: 0.0,
            publish_tf: true,
            publish_acceleration: false,
            predict_to_current_time: false,
            map_frame: "map".into(),
            odom_frame: "odom".into(),
            base_link_frame: "base_link".into(),
            world_frame: "odom".into(),
            process_noise_covariance: diagonal(&RL_PROCESS_NOISE),
            initial_estimate_covariance: diagonal(&[1e-9; 15]),
            dynamic_process_noise_covariance: false,
            gravitational_acceleration: 9.80665,
            sensors: Vec::new(),
            coriolis: false,
            estimate_accel_bias: false,
            accel_bias_initial_covariance: 2.5e-3,
            accel_bias_process_noise: 1e-6,
            initialize_each_variable: false,
            publish_once_measured: [false; 15],
            reorder_window: 0.0,
            min_variance: 1e-9,
            reset_on_time_jump_back: 1.0,
            datum: Vec::new(),
            yaw_offset: 0.0,
        }
    }
}

/// The UAV's configuration, config/ekf.yaml: what the launch files load and `snow_nav eval ekf`
/// flies with (one file, so the two cannot differ).
pub const UAV_YAML: &str = include_str!("../../../config/ekf.yaml");

impl EkfConfig {
    /// config/ekf.yaml parsed (it parses without warnings: a test holds it).
    pub fn uav() -> EkfConfig {
        crate::params::from_yaml(UAV_YAML).expect("config/ekf.yaml parses").0
    }

    pub fn sensor(&self, kind: SensorKind, index: usize) -> Option<&SensorConfig> {
        self.sensors.iter().find(|s| s.kind == kind && s.index == index)
    }

    /// The variables two_d_mode holds at zero.
    pub const TWO_D_ZERO: [usize; 7] = [Z, ROLL, PITCH, VZ, VROLL, VPITCH, AZ];

    /// What is wrong with the values (not the names) that the node cannot run with.
    pub fn check(&self) -> Result<(), String> {
        if !(self.frequency > 0.0 && self.frequency.is_finite()) {
            return Err(format!("frequency must be positive, not {}", self.frequency));
        }
        if !(self.sensor_timeout > 0.0) {
            return Err(format!("sensor_timeout must be positive, not {}", self.sensor_timeout));
        }
        for (name, m) in [("process_noise_covariance", &self.process_noise_covariance), ("initial_estimate_covariance", &self.initial_estimate_covariance)] {
            if m.len() != 225 || m.iter().any(|v| !v.is_finite()) || (0..15).any(|i| m[i * 15 + i] < 0.0) {
                return Err(format!("{name}: 225 finite values with a non-negative diagonal"));
            }
        }
        if self.world_frame != self.odom_frame && self.world_frame != self.map_frame {
            return Err(format!("world_frame {} must be odom_frame ({}) or map_frame ({})", self.world_frame, self.odom_frame, self.map_frame));
        }
        if !self.datum.is_empty() && self.datum.len() != 3 {
            return Err(format!("datum: [latitude, longitude, altitude] or [], not {} values", self.datum.len()));
        }
        if self.sensors.is_empty() {
            return Err("no input: set odom0, pose0, twist0, imu0 or gps0".into());
        }
        Ok(())
    }
}
