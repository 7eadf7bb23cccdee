//! Measurement handling around the filter, as robot_localization's node does it: every input
//! (odometry, pose, twist, IMU, and this project's NavSatFix) turned into measurements of a
//! subset of the 15 state variables in the world frame (poses) or base_link (twists, IMU
//! rates and accelerations), through the mounting the node looked up; relative and
//! differential poses; the start at the first measurement; validation (NaN/inf, unset or zero
//! covariances, no-fix GPS); gravity removal; a short re-order buffer so measurements are fused
//! in stamp order, rejection of late ones, a reset when time jumps back; sensor time-outs; and
//! the estimate at any time (a predicted copy).
use crate::config::{EkfConfig, SensorKind};
use crate::filter::{Cov, Ekf, State, UpdateOutcome, BAX, STATE};
use crate::idx::*;
use nalgebra::{DMatrix, Isometry3, Matrix3, Matrix6, Rotation3, Translation3, UnitQuaternion, Vector3};
use snow_common::geodesy::{EnuFrame, Geodetic};

pub use crate::measurement::{GpsMeasurement, ImuMeasurement, PoseMeasurement, Rejection, TwistMeasurement, MAX_ACCELERATION, MAX_ALTITUDE, MAX_POSITION, MAX_RATE, MAX_SPEED, MAX_VARIANCE};
use crate::measurement::{plausible, sound};

/// A measurement of some state variables, in the state's frames, ready to fuse.
#[derive(Clone, Debug)]
struct Part {
    part: &'static str,
    which: Vec<usize>,
    z: Vec<f64>,
    r: DMatrix<f64>,
    gate: f64,
}

#[derive(Clone, Debug)]
enum Body {
    /// In base_link (mounting applied), gravity still in the acceleration.
    Imu(ImuMeasurement),
    Gps(GpsMeasurement),
    /// Poses (world frame), twists (base_link), differential poses as twists.
    Parts(Vec<Part>),
}

#[derive(Clone, Debug)]
struct Meas {
    /// Index into `EkfConfig::sensors`.
    sensor: usize,
    stamp: f64,
    body: Body,
}

/// The filter's output at one time.
#[derive(Clone, Debug)]
pub struct Estimate {
    pub stamp: f64,
    pub position: Vector3<f64>,
    pub orientation: UnitQuaternion<f64>,
    /// Body-frame linear and angular velocity.
    pub linear_velocity: Vector3<f64>,
    pub angular_velocity: Vector3<f64>,
    /// Body-frame linear acceleration (gravity removed).
    pub linear_acceleration: Vector3<f64>,
    /// Row-major 6x6: x y z roll pitch yaw, and vx vy vz vroll vpitch vyaw.
    pub pose_covariance: [f64; 36],
    pub twist_covariance: [f64; 36],
    /// Row-major 3x3 of ax ay az (the AccelWithCovariance's linear block).
    pub acceleration_covariance: [f64; 9],
}

#[derive(Clone, Debug, Default)]
pub struct Stats {
    /// Messages fused (a message counts once, whatever parts of it were gated).
    pub fused: u64,
    pub rejected: u64,
    pub resets: u64,
}

/// What the fuser keeps per input.
#[derive(Clone, Debug)]
struct SensorState {
    /// Stamp of the newest message admitted (s).
    newest: f64,
    /// Stamp of the newest message fused (s).
    last: Option<f64>,
    /// `_relative`: the world pose of the first message.
    first: Option<Isometry3<f64>>,
    /// `_differential`: the previous message's stamp and world pose.
    previous: Option<(f64, Isometry3<f64>)>,
    /// The input's interval between messages, smoothed (s).
    period: Option<f64>,
}

impl SensorState {
    fn new() -> SensorState {
        SensorState { newest: f64::NEG_INFINITY, last: None, first: None, previous: None, period: None }
    }
}

pub struct Fuser {
    pub cfg: EkfConfig,
    ekf: Option<Ekf>,
    t: f64,
    queue: Vec<Meas>,
    newest: f64,
    enu: Option<EnuFrame>,
    /// The latest IMU orientation of base_link (for gravity removal by the message's attitude).
    last_orientation: Option<UnitQuaternion<f64>>,
    sensors: Vec<SensorState>,
    /// State variables set by a measurement since the start (`initialize_each_variable`).
    measured: [bool; 15],
    /// The filter was just started: its first measurement sets what it measures.
    starting: bool,
    pub stats: Stats,
}

/// The n x n row-major covariance `c`, symmetric, its diagonal raised to `min_var`.
fn floored(c: &[f64], n: usize, min_var: f64) -> DMatrix<f64> {
    let mut m = DMatrix::from_row_slice(n, n, c);
    for i in 0..n {
        if !(m[(i, i)] >= min_var) {
            m[(i, i)] = min_var;
        }
    }
    (&m + m.transpose()) * 0.5
}

fn sub(m: &DMatrix<f64>, keep: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(keep.len(), keep.len(), |i, j| m[(keep[i], keep[j])])
}

/// R C R^T of a row-major 6x6 covariance, R = diag(rot, rot).
fn rotate6(c: &[f64; 36], rot: &Matrix3<f64>) -> [f64; 36] {
    let mut r = Matrix6::zeros();
    r.fixed_view_mut::<3, 3>(0, 0).copy_from(rot);
    r.fixed_view_mut::<3, 3>(3, 3).copy_from(rot);
    let m = Matrix6::from_row_slice(c);
    let out = r * m * r.transpose();
    let mut a = [0.0; 36];
    for i in 0..6 {
        for j in 0..6 {
            a[i * 6 + j] = out[(i, j)];
        }
    }
    a
}

/// R C R^T of a row-major 3x3 covariance.
fn rotate3(c: &[f64; 9], rot: &Matrix3<f64>) -> [f64; 9] {
    let out = rot * Matrix3::from_row_slice(c) * rot.transpose();
    let mut a = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            a[i * 3 + j] = out[(i, j)];
        }
    }
    a
}

fn is_unit(q: &UnitQuaternion<f64>) -> bool {
    (q.coords.norm() - 1.0).abs() <= 1e-3
}

/// The 6 variables starting at `base` that `config` selects (and two_d_mode leaves), with
/// their rows of the 6-vector `z` and of its 6x6 covariance.
fn part6(name: &'static str, config: &[bool; 15], cfg_base: usize, base: usize, z: [f64; 6], cov: &DMatrix<f64>, gate: f64, two_d: bool) -> Option<Part> {
    let keep: Vec<usize> = (0..6).filter(|&k| config[cfg_base + k] && !(two_d && EkfConfig::TWO_D_ZERO.contains(&(base + k)))).collect();
    (!keep.is_empty()).then(|| Part { part: name, which: keep.iter().map(|k| base + k).collect(), z: keep.iter().map(|&k| z[k]).collect(), r: sub(cov, &keep), gate })
}

impl Fuser {
    pub fn new(cfg: EkfConfig) -> Fuser {
        let enu = (cfg.datum.len() == 3).then(|| EnuFrame::new(Geodetic { lat_deg: cfg.datum[0], lon_deg: cfg.datum[1], alt_m: cfg.datum[2] }));
        let sensors = vec![SensorState::new(); cfg.sensors.len()];
        Fuser { cfg, ekf: None, t: f64::NEG_INFINITY, queue: Vec::new(), newest: f64::NEG_INFINITY, enu, last_orientation: None, sensors, measured: [false; 15], starting: false, stats: Stats::default() }
    }

    pub fn initialized(&self) -> bool {
        self.ekf.is_some()
    }

    pub fn filter(&self) -> Option<&Ekf> {
        self.ekf.as_ref()
    }

    /// Whether the estimate may be published: every variable of `publish_once_measured`
    /// measured since the start.
    pub fn publishable(&self) -> bool {
        self.ekf.is_some() && (0..15).all(|i| !self.cfg.publish_once_measured[i] || self.measured[i])
    }

    /// Filter time: the stamp of the last fused measurement.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The index in `cfg.sensors` of input `<kind><index>`.
    pub fn sensor_id(&self, kind: SensorKind, index: usize) -> Option<usize> {
        self.cfg.sensors.iter().position(|s| s.kind == kind && s.index == index)
    }

    fn first_of(&self, kind: SensorKind) -> usize {
        self.cfg.sensors.iter().position(|s| s.kind == kind).unwrap_or_else(|| panic!("no {} input configured", kind.prefix()))
    }

    fn name(&self, id: usize) -> String {
        self.cfg.sensors[id].name()
    }

    fn admit(&mut self, m: Meas) -> Result<(), Rejection> {
        let s = m.stamp;
        let sensor = self.name(m.sensor);
        if !s.is_finite() {
            return Err(Rejection::NonFinite { sensor, what: "stamp" });
        }
        let newest_of_sensor = self.sensors[m.sensor].newest;
        // far behind the filter or the sensor's last message: time itself went back (the node
        // drops stamps far from its clock before they come here)
        let jump = self.cfg.reset_on_time_jump_back;
        if (self.ekf.is_some() && s < self.t - jump) || s < newest_of_sensor - jump {
            self.reset();
        } else if (self.ekf.is_some() && s < self.t) || s == newest_of_sensor {
            self.stats.rejected += 1;
            return Err(Rejection::Late { sensor, stamp: s, filter_time: self.t.max(newest_of_sensor) });
        }
        let st = &mut self.sensors[m.sensor];
        if st.newest.is_finite() && s > st.newest {
            let dt = s - st.newest;
            st.period = Some(st.period.map_or(dt, |p| 0.9 * p + 0.1 * dt));
        }
        st.newest = s;
        self.newest = self.newest.max(s);
        let pos = self.queue.partition_point(|q| q.stamp <= s);
        self.queue.insert(pos, m);
        Ok(())
    }

    /// Forget everything (time jumped back): the next measurement starts the filter again.
    pub fn reset(&mut self) {
        self.ekf = None;
        self.t = f64::NEG_INFINITY;
        self.queue.clear();
        self.newest = f64::NEG_INFINITY;
        self.sensors = vec![SensorState::new(); self.cfg.sensors.len()];
        self.measured = [false; 15];
        self.stats.resets += 1;
        if self.cfg.datum.len() != 3 {
            self.enu = None;
        }
    }

    /// robot_localization's set_pose: the filter restarted at `pose` (world frame) with its
    /// covariance, every other variable zero with variance 1e-6; queued measurements and the
    /// relative and differential references are dropped.
    pub fn set_pose(&mut self, pose: &PoseMeasurement) -> Result<(), Rejection> {
        let sensor = "set_pose";
        sound(sensor, "pose", "pose covariance", &[pose.position.x, pose.position.y, pose.position.z], &pose.covariance, MAX_POSITION)?;
        if !is_unit(&pose.orientation) || pose.orientation.coords.iter().any(|v| !v.is_finite()) {
            return Err(Rejection::BadQuaternion { sensor: sensor.into() });
        }
        let mut x = State::zeros();
        let (r, p, y) = pose.orientation.euler_angles();
        x.fixed_rows_mut::<6>(X).copy_from_slice(&[pose.position.x, pose.position.y, pose.position.z, r, p, y]);
        let mut p0 = Cov::identity() * 1e-6;
        let c = floored(&pose.covariance, 6, self.cfg.min_variance);
        for i in 0..6 {
            for j in 0..6 {
                p0[(i, j)] = c[(i, j)];
            }
        }
        let mut ekf = self.new_filter(x);
        ekf.p = p0;
        ekf.force_two_d();
        self.ekf = Some(ekf);
        self.t = pose.stamp;
        self.queue.clear();
        for s in &mut self.sensors {
            s.first = None;
            s.previous = None;
        }
        self.measured = [true; 15];
        self.starting = false;
        Ok(())
    }

    /// An IMU message from the first IMU input, mounted as base_link.
    pub fn push_imu(&mut self, m: ImuMeasurement) -> Result<(), Rejection> {
        let id = self.first_of(SensorKind::Imu);
        self.push_imu_from(id, m, &UnitQuaternion::identity())
    }

    /// An IMU message from input `id`, whose frame is rotated by `mount` from base_link
    /// (base_link <- IMU): orientation, rates and accelerations taken into base_link, as
    /// robot_localization takes them (the lever arm's accelerations left out).
    pub fn push_imu_from(&mut self, id: usize, mut m: ImuMeasurement, mount: &UnitQuaternion<f64>) -> Result<(), Rejection> {
        let sensor = self.name(id);
        let bad = |what| Err(Rejection::NonFinite { sensor: sensor.clone(), what });
        if let Some((q, c)) = &m.orientation {
            if q.coords.iter().any(|v| !v.is_finite()) {
                return bad("orientation");
            }
            if c.iter().any(|v| !v.is_finite()) {
                return bad("orientation covariance");
            }
            plausible(&sensor, "orientation covariance", &[c[0], c[4], c[8]], MAX_VARIANCE)?;
        }
        if let Some((v, c)) = &m.angular_velocity {
            sound(&sensor, "angular velocity", "angular velocity covariance", v.as_slice(), c, MAX_RATE)?;
        }
        if let Some((v, c)) = &m.linear_acceleration {
            sound(&sensor, "linear acceleration", "linear acceleration covariance", v.as_slice(), c, MAX_ACCELERATION)?;
        }
        if self.cfg.sensors[id].relative {
            // orientation relative to the input's first
            if let Some((q, _)) = m.orientation.as_mut().filter(|(q, _)| is_unit(q)) {
                let first = self.sensors[id].first.get_or_insert(Isometry3::from_parts(Translation3::identity(), *q)).rotation;
                *q = first.inverse() * *q;
            }
        }
        if *mount != UnitQuaternion::identity() {
            let r = mount.to_rotation_matrix().into_inner();
            if let Some((q, c)) = m.orientation.as_mut() {
                // the IMU frame's orientation in the world is base_link's times the mounting
                if is_unit(q) {
                    *q = UnitQuaternion::new_normalize(q.into_inner()) * mount.inverse();
                }
                *c = rotate3(c, &r);
            }
            for part in [m.angular_velocity.as_mut(), m.linear_acceleration.as_mut()].into_iter().flatten() {
                part.0 = mount * part.0;
                part.1 = rotate3(&part.1, &r);
            }
        }
        self.admit(Meas { sensor: id, stamp: m.stamp, body: Body::Imu(m) })
    }

    /// A fix from the first GPS input.
    pub fn push_gps(&mut self, m: GpsMeasurement) -> Result<(), Rejection> {
        let id = self.first_of(SensorKind::Gps);
        self.push_gps_from(id, m)
    }

    pub fn push_gps_from(&mut self, id: usize, m: GpsMeasurement) -> Result<(), Rejection> {
        let sensor = self.name(id);
        if m.status < 0 {
            self.stats.rejected += 1;
            return Err(Rejection::NoFix { sensor });
        }
        if ![m.latitude, m.longitude, m.altitude].iter().all(|v| v.is_finite()) {
            return Err(Rejection::NonFinite { sensor, what: "position" });
        }
        if m.covariance.iter().any(|v| !v.is_finite()) {
            return Err(Rejection::NonFinite { sensor, what: "covariance" });
        }
        plausible(&sensor, "latitude", &[m.latitude], 90.0)?;
        plausible(&sensor, "longitude", &[m.longitude], 180.0)?;
        plausible(&sensor, "altitude", &[m.altitude], MAX_ALTITUDE)?;
        plausible(&sensor, "covariance", &[m.covariance[0], m.covariance[4], m.covariance[8]], MAX_VARIANCE)?;
        self.admit(Meas { sensor: id, stamp: m.stamp, body: Body::Gps(m) })
    }

    /// A pose (a PoseWithCovarianceStamped input, or an odometry's pose) in a frame that
    /// `world_from_frame` takes into the world frame; its parts as the input's config selects:
    /// the pose itself, relative to the input's first (`_relative`), or differentiated into a
    /// velocity (`_differential`: the motion from the previous message in base_link over the
    /// stamps' difference, its covariance the pose's over that time squared).
    fn pose_parts(&mut self, id: usize, m: &PoseMeasurement, world_from_frame: &Isometry3<f64>) -> Result<Vec<Part>, Rejection> {
        let sensor = self.name(id);
        sound(&sensor, "pose", "pose covariance", &[m.position.x, m.position.y, m.position.z], &m.covariance, MAX_POSITION)?;
        if m.orientation.coords.iter().any(|v| !v.is_finite()) {
            return Err(Rejection::NonFinite { sensor, what: "orientation" });
        }
        if !is_unit(&m.orientation) {
            return Err(Rejection::BadQuaternion { sensor });
        }
        let sc = self.cfg.sensors[id].clone();
        if !sc.measures(0..6) {
            return Ok(Vec::new());
        }
        let q = UnitQuaternion::new_normalize(m.orientation.into_inner());
        let mut pose = world_from_frame * Isometry3::from_parts(Translation3::from(m.position), q);
        let mut cov = rotate6(&m.covariance, &world_from_frame.rotation.to_rotation_matrix().into_inner());
        let state = &mut self.sensors[id];
        if sc.relative {
            let first = *state.first.get_or_insert(pose);
            pose = first.inverse() * pose;
            cov = rotate6(&cov, &first.rotation.inverse().to_rotation_matrix().into_inner());
        }
        let two_d = self.cfg.two_d_mode;
        let min_var = self.cfg.min_variance;
        if sc.differential {
            let previous = state.previous.replace((m.stamp, pose));
            let Some((t0, p0)) = previous else { return Ok(Vec::new()) };
            let dt = m.stamp - t0;
            if !(dt > 0.0) {
                return Ok(Vec::new());
            }
            let delta = p0.inverse() * pose;
            let v = delta.translation.vector / dt;
            let w = delta.rotation.scaled_axis() / dt;
            let body = rotate6(&cov, &p0.rotation.inverse().to_rotation_matrix().into_inner());
            let c = floored(&body.map(|x| x / (dt * dt)), 6, min_var);
            return Ok(part6("differential pose", &sc.config, X, VX, [v.x, v.y, v.z, w.x, w.y, w.z], &c, sc.twist_rejection_threshold.min(sc.pose_rejection_threshold), two_d).into_iter().collect());
        }
        let (r, p, y) = pose.rotation.euler_angles();
        let t = pose.translation.vector;
        let c = floored(&cov, 6, min_var);
        Ok(part6("pose", &sc.config, X, X, [t.x, t.y, t.z, r, p, y], &c, sc.pose_rejection_threshold, two_d).into_iter().collect())
    }

    /// A twist in a frame that `base_from_frame` takes into base_link: rotated, and the
    /// frame's own motion from the rotation about base_link taken out.
    fn twist_parts(&self, id: usize, m: &TwistMeasurement, base_from_frame: &Isometry3<f64>) -> Result<Vec<Part>, Rejection> {
        let sensor = self.name(id);
        let v6 = [m.linear.x, m.linear.y, m.linear.z, m.angular.x, m.angular.y, m.angular.z];
        sound(&sensor, "twist", "twist covariance", &v6, &m.covariance, MAX_SPEED)?;
        let sc = &self.cfg.sensors[id];
        if !sc.measures(6..12) {
            return Ok(Vec::new());
        }
        let rot = base_from_frame.rotation;
        let w = rot * m.angular;
        let v = rot * m.linear - w.cross(&base_from_frame.translation.vector);
        let c = floored(&rotate6(&m.covariance, &rot.to_rotation_matrix().into_inner()), 6, self.cfg.min_variance);
        Ok(part6("twist", &sc.config, VX, VX, [v.x, v.y, v.z, w.x, w.y, w.z], &c, sc.twist_rejection_threshold, self.cfg.two_d_mode).into_iter().collect())
    }

    /// A PoseWithCovarianceStamped from input `id`.
    pub fn push_pose_from(&mut self, id: usize, m: PoseMeasurement, world_from_frame: &Isometry3<f64>) -> Result<(), Rejection> {
        let parts = self.pose_parts(id, &m, world_from_frame)?;
        self.admit(Meas { sensor: id, stamp: m.stamp, body: Body::Parts(parts) })
    }

    /// A TwistWithCovarianceStamped from input `id`.
    pub fn push_twist_from(&mut self, id: usize, m: TwistMeasurement, base_from_frame: &Isometry3<f64>) -> Result<(), Rejection> {
        let parts = self.twist_parts(id, &m, base_from_frame)?;
        self.admit(Meas { sensor: id, stamp: m.stamp, body: Body::Parts(parts) })
    }

    /// An Odometry from input `id`: its pose (header frame) and twist (child frame).
    pub fn push_odom_from(&mut self, id: usize, pose: PoseMeasurement, twist: TwistMeasurement, world_from_frame: &Isometry3<f64>, base_from_child: &Isometry3<f64>) -> Result<(), Rejection> {
        // the twist checked first: a bad twist must not move the differential reference
        let mut parts = self.twist_parts(id, &twist, base_from_child)?;
        let mut p = self.pose_parts(id, &pose, world_from_frame)?;
        p.append(&mut parts);
        self.admit(Meas { sensor: id, stamp: pose.stamp, body: Body::Parts(p) })
    }

    /// Fuse what has waited out the re-order window. Returns the rejections.
    pub fn process(&mut self) -> Vec<Rejection> {
        let horizon = self.newest - self.cfg.reorder_window;
        self.process_until(horizon)
    }

    /// Fuse everything queued (end of data).
    pub fn flush(&mut self) -> Vec<Rejection> {
        self.process_until(f64::INFINITY)
    }

    fn process_until(&mut self, horizon: f64) -> Vec<Rejection> {
        let n = self.queue.partition_point(|q| q.stamp <= horizon);
        let ready: Vec<Meas> = self.queue.drain(..n).collect();
        let mut rej = Vec::new();
        for m in ready {
            self.sensors[m.sensor].last = Some(m.stamp);
            self.start_or_advance(m.stamp);
            let before = rej.len();
            match &m.body {
                Body::Imu(i) => self.fuse_imu(m.sensor, i, &mut rej),
                Body::Gps(g) => self.fuse_gps(m.sensor, g, &mut rej),
                Body::Parts(parts) => {
                    for p in parts {
                        rej.extend(self.fuse(m.sensor, p, false));
                    }
                }
            }
            if rej.len() == before {
                self.stats.fused += 1;
            }
        }
        self.stats.rejected += rej.len() as u64;
        rej
    }

    fn new_filter(&self, x0: State) -> Ekf {
        let c = &self.cfg;
        let (mut p0, mut q) = (Cov::zeros(), Cov::zeros());
        for i in 0..15 {
            for j in 0..15 {
                p0[(i, j)] = c.initial_estimate_covariance[i * 15 + j];
                q[(i, j)] = c.process_noise_covariance[i * 15 + j];
            }
        }
        if c.estimate_accel_bias {
            for i in BAX..STATE {
                p0[(i, i)] = c.accel_bias_initial_covariance;
                q[(i, i)] = c.accel_bias_process_noise;
            }
        }
        let mut ekf = Ekf::with_matrices(x0, p0, q);
        ekf.coriolis = c.coriolis;
        ekf.dynamic_noise = c.dynamic_process_noise_covariance;
        ekf.two_d = c.two_d_mode;
        ekf
    }

    /// The filter started at its first measurement (robot_localization's initial state: zero,
    /// with initial_estimate_covariance), or predicted to the measurement's stamp.
    fn start_or_advance(&mut self, stamp: f64) {
        match self.ekf.as_mut() {
            Some(e) => {
                e.predict_over(stamp - self.t);
                self.t = stamp;
            }
            None => {
                let mut e = self.new_filter(State::zeros());
                e.force_two_d();
                self.ekf = Some(e);
                self.t = stamp;
                self.starting = true;
                self.measured = [false; 15];
            }
        }
    }

    /// Fuse one part; `with_bias`: each row also measures the accelerometer bias of its axis.
    /// The filter's first part, and with `initialize_each_variable` a variable's first
    /// measurement, sets the variables it measures (and their covariance) instead.
    fn fuse(&mut self, id: usize, p: &Part, with_bias: bool) -> Option<Rejection> {
        let init_all = std::mem::take(&mut self.starting);
        let each = self.cfg.initialize_each_variable;
        let ekf = self.ekf.as_mut()?;
        let fresh: Vec<usize> = (0..p.which.len()).filter(|&k| init_all || (each && !self.measured[p.which[k]])).collect();
        let rest: Vec<usize> = (0..p.which.len()).filter(|k| !fresh.contains(k)).collect();
        for &k in &fresh {
            let i = p.which[k];
            let bias = if with_bias { ekf.x[BAX + i - AX] } else { 0.0 };
            ekf.x[i] = p.z[k] - bias;
            ekf.p.row_mut(i).fill(0.0);
            ekf.p.column_mut(i).fill(0.0);
        }
        for &k in &fresh {
            for &l in &fresh {
                ekf.p[(p.which[k], p.which[l])] = p.r[(k, l)];
            }
        }
        for &k in &fresh {
            self.measured[p.which[k]] = true;
        }
        ekf.force_two_d();
        if rest.is_empty() {
            return None;
        }
        let which: Vec<usize> = rest.iter().map(|&k| p.which[k]).collect();
        let z: Vec<f64> = rest.iter().map(|&k| p.z[k]).collect();
        let extra: Vec<(usize, usize, f64)> = if with_bias { which.iter().enumerate().map(|(row, &i)| (row, BAX + i - AX, 1.0)).collect() } else { Vec::new() };
        let out = ekf.update_with(&which, &extra, &z, &sub(&p.r, &rest), p.gate);
        for &i in &which {
            self.measured[i] = true;
        }
        match out {
            UpdateOutcome::Accepted => None,
            UpdateOutcome::Gated(sigma) => Some(Rejection::Gated { sensor: self.name(id), part: p.part, sigma }),
            UpdateOutcome::Singular => Some(Rejection::Singular { sensor: self.name(id), part: p.part }),
        }
    }

    /// The three variables from `base` that `config` selects (and two_d_mode leaves).
    fn part3(&self, name: &'static str, config: &[bool; 15], base: usize, z: Vector3<f64>, cov: &[f64; 9], gate: f64) -> Option<Part> {
        let keep: Vec<usize> = (0..3).filter(|&k| config[base + k] && !(self.cfg.two_d_mode && EkfConfig::TWO_D_ZERO.contains(&(base + k)))).collect();
        let r = floored(cov, 3, self.cfg.min_variance);
        (!keep.is_empty()).then(|| Part { part: name, which: keep.iter().map(|k| base + k).collect(), z: keep.iter().map(|&k| z[k]).collect(), r: sub(&r, &keep), gate })
    }

    fn fuse_imu(&mut self, id: usize, m: &ImuMeasurement, rej: &mut Vec<Rejection>) {
        // the input's settings copied out (not the whole config: this runs for every message)
        let sc = &self.cfg.sensors[id];
        let (config, gates, remove_gravity, gravity_from_estimate) =
            (sc.config, [sc.pose_rejection_threshold, sc.twist_rejection_threshold, sc.linear_acceleration_rejection_threshold], sc.remove_gravitational_acceleration, sc.gravity_from_estimate);
        let q_meas = m.orientation.as_ref().filter(|(q, _)| is_unit(q)).map(|(q, _)| *q);
        if let Some(q) = q_meas {
            self.last_orientation = Some(q);
        }
        if let Some((q, cov)) = &m.orientation {
            if !is_unit(q) {
                rej.push(Rejection::BadQuaternion { sensor: self.name(id) });
            } else {
                let (roll, pitch, yaw) = q.euler_angles();
                let yaw = snow_common::frames::wrap_angle(yaw + self.cfg.yaw_offset);
                if let Some(p) = self.part3("orientation", &config, ROLL, Vector3::new(roll, pitch, yaw), cov, gates[0]) {
                    rej.extend(self.fuse(id, &p, false));
                }
            }
        }
        if let Some((w, cov)) = &m.angular_velocity {
            if let Some(p) = self.part3("angular velocity", &config, VROLL, *w, cov, gates[1]) {
                rej.extend(self.fuse(id, &p, false));
            }
        }
        if let Some((f, cov)) = &m.linear_acceleration {
            let mut a = *f;
            if remove_gravity {
                // with the filter's attitude (just corrected by this message's orientation), or
                // the message's own as robot_localization does
                let Some(ekf) = self.ekf.as_ref() else { return };
                let est = UnitQuaternion::from_euler_angles(ekf.x[ROLL], ekf.x[PITCH], ekf.x[YAW]);
                let q = if gravity_from_estimate { est } else { q_meas.unwrap_or(est) };
                a -= q.inverse() * Vector3::new(0.0, 0.0, self.cfg.gravitational_acceleration);
            }
            // the accelerometer measures acceleration plus its bias
            if let Some(p) = self.part3("linear acceleration", &config, AX, a, cov, gates[2]) {
                rej.extend(self.fuse(id, &p, self.cfg.estimate_accel_bias));
            }
        }
    }

    fn fuse_gps(&mut self, id: usize, m: &GpsMeasurement, rej: &mut Vec<Rejection>) {
        let g = Geodetic { lat_deg: m.latitude, lon_deg: m.longitude, alt_m: m.altitude };
        let enu = *self.enu.get_or_insert_with(|| EnuFrame::new(g));
        let p = enu.to_enu(&g);
        let (config, gate) = (self.cfg.sensors[id].config, self.cfg.sensors[id].pose_rejection_threshold);
        if let Some(part) = self.part3("position", &config, X, p, &m.covariance, gate) {
            rej.extend(self.fuse(id, &part, false));
        }
    }

    /// Inputs silent at time `now` for longer than `sensor_timeout`, or than three of their own
    /// intervals (a 5 Hz GPS is not late after 0.1 s), by parameter name.
    pub fn stale(&self, now: f64) -> Vec<String> {
        let mut v = Vec::new();
        for (s, st) in self.cfg.sensors.iter().zip(&self.sensors) {
            let timeout = self.cfg.sensor_timeout.max(3.0 * st.period.unwrap_or(0.0));
            if st.last.map_or(true, |t| now - t > timeout) {
                v.push(s.name());
            }
        }
        v
    }

    /// The estimate predicted to `t` (the filter itself is not changed); None before the first
    /// measurement.
    pub fn estimate_at(&self, t: f64) -> Option<Estimate> {
        let mut e = self.ekf.clone()?;
        e.predict_over(t - self.t);
        let x = &e.x;
        let mut pc = [0.0; 36];
        let mut tc = [0.0; 36];
        let mut ac = [0.0; 9];
        for i in 0..6 {
            for j in 0..6 {
                pc[i * 6 + j] = e.p[(i, j)];
                tc[i * 6 + j] = e.p[(VX + i, VX + j)];
            }
        }
        for i in 0..3 {
            for j in 0..3 {
                ac[i * 3 + j] = e.p[(AX + i, AX + j)];
            }
        }
        Some(Estimate {
            stamp: t.max(self.t),
            position: Vector3::new(x[X], x[Y], x[Z]),
            orientation: UnitQuaternion::from_rotation_matrix(&Rotation3::from_euler_angles(x[ROLL], x[PITCH], x[YAW])),
            linear_velocity: Vector3::new(x[VX], x[VY], x[VZ]),
            angular_velocity: Vector3::new(x[VROLL], x[VPITCH], x[VYAW]),
            linear_acceleration: Vector3::new(x[AX], x[AY], x[AZ]),
            pose_covariance: pc,
            twist_covariance: tc,
            acceleration_covariance: ac,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{SensorConfig, SensorKind};

    fn imu(t: f64) -> ImuMeasurement {
        let c = [1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4];
        ImuMeasurement {
            stamp: t,
            orientation: Some((UnitQuaternion::identity(), c)),
            angular_velocity: Some((Vector3::zeros(), c)),
            linear_acceleration: Some((Vector3::new(0.0, 0.0, 9.80665), c)),
        }
    }

    fn gps(f: &Fuser, t: f64, p: Vector3<f64>) -> GpsMeasurement {
        let enu = EnuFrame::new(Geodetic { lat_deg: f.cfg.datum[0], lon_deg: f.cfg.datum[1], alt_m: f.cfg.datum[2] });
        let g = enu.to_geodetic(&p);
        GpsMeasurement { stamp: t, latitude: g.lat_deg, longitude: g.lon_deg, altitude: g.alt_m, covariance: [0.09, 0.0, 0.0, 0.0, 0.09, 0.0, 0.0, 0.0, 0.25], status: 0 }
    }

    /// The UAV's configuration with this project's gps0 input (NavSatFix, ENU about the
    /// simulator's datum) in place of navsat_transform's odometry/gps.
    fn gps_uav() -> EkfConfig {
        let mut c = EkfConfig::uav();
        c.sensors.retain(|s| s.kind != SensorKind::Odom);
        c.sensors.insert(0, SensorConfig { config: config(&[X, Y, Z]), pose_rejection_threshold: 4.0, ..SensorConfig::new(SensorKind::Gps, 0, "/uav/gps/fix") });
        c.datum = vec![46.55, 8.05, 2400.0];
        c
    }

    fn config(bits: &[usize]) -> [bool; 15] {
        let mut c = [false; 15];
        for &b in bits {
            c[b] = true;
        }
        c
    }

    /// robot_localization's defaults with these inputs.
    fn rl(sensors: Vec<SensorConfig>) -> EkfConfig {
        EkfConfig { sensors, ..EkfConfig::default() }
    }

    fn sensor(kind: SensorKind, bits: &[usize]) -> SensorConfig {
        SensorConfig { config: config(bits), ..SensorConfig::new(kind, 0, "t") }
    }

    fn diag6(v: f64) -> [f64; 36] {
        let mut c = [0.0; 36];
        for i in 0..6 {
            c[i * 6 + i] = v;
        }
        c
    }

    fn twist(t: f64, vx: f64, wz: f64) -> TwistMeasurement {
        TwistMeasurement { stamp: t, linear: Vector3::new(vx, 0.0, 0.0), angular: Vector3::new(0.0, 0.0, wz), covariance: diag6(1e-4) }
    }

    fn pose(t: f64, x: f64, y: f64, yaw: f64) -> PoseMeasurement {
        PoseMeasurement { stamp: t, position: Vector3::new(x, y, 0.0), orientation: UnitQuaternion::from_euler_angles(0.0, 0.0, yaw), covariance: diag6(1e-4) }
    }

    #[test]
    fn starts_at_the_first_fix_and_holds_still() {
        let mut f = Fuser::new(gps_uav());
        assert!(f.estimate_at(0.0).is_none());
        for k in 0..1000 {
            let t = 1.0 + k as f64 * 0.01;
            f.push_imu(imu(t)).unwrap();
            if k % 20 == 0 {
                let g = gps(&f, t, Vector3::new(10.0, -5.0, 30.0));
                f.push_gps(g).unwrap();
            }
            assert!(f.process().is_empty());
        }
        f.flush();
        let e = f.estimate_at(f.time()).unwrap();
        assert!((e.position - Vector3::new(10.0, -5.0, 30.0)).norm() < 1e-3, "{}", e.position);
        assert!(e.linear_velocity.norm() < 1e-3);
    }

    #[test]
    fn bad_and_late_input_is_rejected_without_corrupting_the_state() {
        let mut f = Fuser::new(gps_uav());
        let g = gps(&f, 1.0, Vector3::new(1.0, 2.0, 3.0));
        f.push_gps(g).unwrap();
        for k in 1..100 {
            f.push_imu(imu(1.0 + k as f64 * 0.01)).unwrap();
        }
        f.flush();
        let before = f.estimate_at(f.time()).unwrap();
        let mut nan = imu(2.0);
        nan.linear_acceleration.as_mut().unwrap().0.x = f64::NAN;
        assert!(matches!(f.push_imu(nan), Err(Rejection::NonFinite { .. })));
        let mut inf_cov = imu(2.0);
        inf_cov.angular_velocity.as_mut().unwrap().1[0] = f64::INFINITY;
        assert!(f.push_imu(inf_cov).is_err());
        let mut g = gps(&f, 2.0, Vector3::new(1.0, 2.0, 3.0));
        g.status = -1;
        assert_eq!(f.push_gps(g), Err(Rejection::NoFix { sensor: "gps0".into() }));
        let mut g = gps(&f, 2.0, Vector3::new(1.0, 2.0, 3.0));
        g.latitude = f64::NAN;
        assert!(f.push_gps(g).is_err());
        // late: older than the filter, within the reset window
        assert!(matches!(f.push_imu(imu(1.5)), Err(Rejection::Late { .. })));
        // all-zero covariance is raised to min_variance, not a division by zero
        let mut z = gps(&f, 2.0, Vector3::new(1.0, 2.0, 3.0));
        z.covariance = [0.0; 9];
        f.push_gps(z).unwrap();
        assert!(f.flush().is_empty());
        let after = f.estimate_at(f.time()).unwrap();
        assert!((after.position - before.position).norm() < 0.05);
        assert!(after.pose_covariance.iter().all(|v| v.is_finite()));
        // a multipath outlier 20 m off is gated
        let o = gps(&f, 2.2, Vector3::new(21.0, 2.0, 3.0));
        f.push_gps(o).unwrap();
        let r = f.flush();
        assert!(matches!(r.as_slice(), [Rejection::Gated { sensor, .. }] if sensor == "gps0"), "{r:?}");
        // a pose with a non-unit quaternion, a twist with NaN: dropped, named
        let mut c = rl(vec![sensor(SensorKind::Pose, &[X, Y, YAW])]);
        c.sensors.push(SensorConfig { config: config(&[VX]), ..SensorConfig::new(SensorKind::Twist, 0, "t") });
        let mut f = Fuser::new(c);
        let mut p = pose(1.0, 0.0, 0.0, 0.0);
        p.orientation = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(0.5, 0.0, 0.0, 0.0));
        assert_eq!(f.push_pose_from(0, p, &Isometry3::identity()), Err(Rejection::BadQuaternion { sensor: "pose0".into() }));
        assert!(matches!(f.push_twist_from(1, twist(1.0, f64::NAN, 0.0), &Isometry3::identity()), Err(Rejection::NonFinite { sensor, .. }) if sensor == "twist0"));
        assert!(!f.initialized());
    }

    #[test]
    fn out_of_order_within_the_window_is_reordered_and_a_jump_back_resets() {
        let mut f = Fuser::new(EkfConfig { reorder_window: 0.05, ..gps_uav() });
        let g = gps(&f, 1.0, Vector3::zeros());
        f.push_gps(g).unwrap();
        f.push_imu(imu(1.02)).unwrap();
        f.push_imu(imu(1.04)).unwrap();
        f.push_imu(imu(1.03)).unwrap(); // arrives late but inside the window
        assert!(f.process().is_empty());
        assert!(f.flush().is_empty());
        assert!((f.time() - 1.04).abs() < 1e-12);
        assert_eq!(f.stats.fused, 4);
        // the bag restarts: time jumps back by more than reset_on_time_jump_back
        f.push_imu(imu(0.01)).unwrap();
        assert_eq!(f.stats.resets, 1);
        assert!(!f.initialized());
    }

    #[test]
    fn stale_sensors_are_reported() {
        let mut f = Fuser::new(EkfConfig { sensors: vec![sensor(SensorKind::Gps, &[X, Y, Z]), sensor(SensorKind::Imu, &[YAW])], ..gps_uav() });
        for k in 0..=5 {
            let g = gps(&f, 0.0 + 0.2 * k as f64, Vector3::zeros());
            f.push_gps(g).unwrap();
        }
        f.push_imu(imu(1.0)).unwrap();
        f.flush();
        assert!(f.stale(1.05).is_empty());
        assert_eq!(f.stale(1.5), vec!["imu0"], "a 5 Hz GPS is late after three intervals, 0.6 s");
        assert_eq!(f.stale(3.0), vec!["gps0", "imu0"]);
    }

    #[test]
    fn the_first_measurement_of_any_input_starts_the_filter_from_robot_localizations_initial_state() {
        let mut f = Fuser::new(rl(vec![sensor(SensorKind::Odom, &[X, Y, YAW, VX])]));
        let o = pose(2.0, 3.0, -1.0, 0.5);
        f.push_odom_from(0, o, twist(2.0, 0.4, 0.0), &Isometry3::identity(), &Isometry3::identity()).unwrap();
        f.flush();
        let x = &f.filter().unwrap().x;
        assert_eq!((x[X], x[Y]), (3.0, -1.0), "the first part (the pose) sets what it measures");
        assert!(x[VX] > 0.0 && x[VX] < 1e-5, "the twist is fused, against an initial variance of 1e-9: {}", x[VX]);
        assert!((x[YAW] - 0.5).abs() < 1e-12 && x[Z] == 0.0 && x[ROLL] == 0.0);
        assert!(f.filter().unwrap().p[(Z, Z)] == 1e-9, "unmeasured: initial_estimate_covariance");
        assert!(f.publishable());
        let mut g = Fuser::new(EkfConfig { publish_once_measured: config(&[X, Y, Z]), ..rl(vec![sensor(SensorKind::Imu, &[YAW]), sensor(SensorKind::Pose, &[X, Y, Z])]) });
        g.push_imu(imu(1.0)).unwrap();
        g.flush();
        assert!(g.initialized() && !g.publishable(), "started by the IMU, no position yet");
        g.push_pose_from(1, pose(1.1, 1.0, 2.0, 0.0), &Isometry3::identity()).unwrap();
        g.flush();
        assert!(g.publishable());
        // set_pose restarts it where it is told
        f.set_pose(&pose(3.0, -7.0, 2.0, 1.0)).unwrap();
        let e = f.estimate_at(3.0).unwrap();
        assert!((e.position - Vector3::new(-7.0, 2.0, 0.0)).norm() < 1e-12 && e.linear_velocity.norm() == 0.0);
    }

    /// A planar drive: forward at 1 m/s, turning at 0.2 rad/s, for 20 s (an arc of radius 5).
    fn arc(t: f64) -> (f64, f64, f64) {
        let yaw = 0.2 * t;
        (5.0 * yaw.sin(), 5.0 * (1.0 - yaw.cos()), yaw)
    }

    #[test]
    fn wheel_odometry_and_an_imu_reproduce_dead_reckoning() {
        // robot_localization's typical planar set-up: odometry's vx and vyaw, the IMU's yaw and
        // yaw rate, two_d_mode
        let mut c = rl(vec![sensor(SensorKind::Odom, &[VX, VY, VYAW]), sensor(SensorKind::Imu, &[YAW, VYAW])]);
        c.two_d_mode = true;
        let mut f = Fuser::new(c);
        for k in 0..=1000 {
            let t = k as f64 * 0.02;
            let (_, _, yaw) = arc(t);
            let mut o = pose(t, 0.0, 0.0, 0.0);
            o.covariance = diag6(1e3);
            f.push_odom_from(0, o, twist(t, 1.0, 0.2), &Isometry3::identity(), &Isometry3::identity()).unwrap();
            let c3 = [1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4];
            let m = ImuMeasurement { stamp: t + 0.01, orientation: Some((UnitQuaternion::from_euler_angles(0.0, 0.0, yaw + 0.002), c3)), angular_velocity: Some((Vector3::new(0.0, 0.0, 0.2), c3)), linear_acceleration: None };
            f.push_imu_from(1, m, &UnitQuaternion::identity()).unwrap();
            assert!(f.process().is_empty());
        }
        f.flush();
        let e = f.estimate_at(20.0).unwrap();
        let (x, y, yaw) = arc(20.0);
        assert!((e.position.x - x).hypot(e.position.y - y) < 0.05, "{} vs ({x}, {y})", e.position);
        let (_, _, ey) = e.orientation.euler_angles();
        assert!(snow_common::frames::wrap_angle(ey - yaw).abs() < 0.01);
    }

    #[test]
    fn differential_poses_integrate_and_relative_poses_start_at_zero() {
        // a pose source (visual odometry) whose frame is offset and rotated from the world:
        // differentiated, only its motion counts
        let mut c = rl(vec![SensorConfig { differential: true, ..sensor(SensorKind::Pose, &[X, Y, YAW]) }]);
        c.two_d_mode = true;
        c.initial_estimate_covariance = crate::config::diagonal(&[1.0; 15]);
        let mut f = Fuser::new(c);
        let offset = Isometry3::new(Vector3::new(100.0, -40.0, 0.0), Vector3::new(0.0, 0.0, 1.0));
        for k in 0..=1000 {
            let t = k as f64 * 0.02;
            let (x, y, yaw) = arc(t);
            let p = offset * Isometry3::new(Vector3::new(x, y, 0.0), Vector3::new(0.0, 0.0, yaw));
            let (_, _, pyaw) = p.rotation.euler_angles();
            f.push_pose_from(0, pose(t, p.translation.x, p.translation.y, pyaw), &offset.inverse()).unwrap();
            f.process();
        }
        f.flush();
        let e = f.estimate_at(20.0).unwrap();
        let (x, y, _) = arc(20.0);
        assert!((e.position.x - x).hypot(e.position.y - y) < 0.2, "{} vs ({x}, {y})", e.position);
        // relative: the first pose is the origin
        let mut f = Fuser::new(rl(vec![SensorConfig { relative: true, ..sensor(SensorKind::Pose, &[X, Y, YAW]) }]));
        f.push_pose_from(0, pose(1.0, 10.0, 5.0, 1.0), &Isometry3::identity()).unwrap();
        f.push_pose_from(0, pose(1.1, 10.0 + 0.1 * 1f64.cos(), 5.0 + 0.1 * 1f64.sin(), 1.0), &Isometry3::identity()).unwrap();
        f.flush();
        let x = &f.filter().unwrap().x;
        assert!(x[X].abs() < 0.11 && x[Y].abs() < 1e-3 && x[YAW].abs() < 1e-6, "{} {} {}", x[X], x[Y], x[YAW]);
    }

    #[test]
    fn two_d_mode_holds_height_roll_and_pitch_at_zero() {
        let mut c = rl(vec![sensor(SensorKind::Pose, &[X, Y, Z, ROLL, PITCH, YAW]), sensor(SensorKind::Imu, &[ROLL, PITCH, YAW, VROLL, VPITCH, VYAW, AX, AY, AZ])]);
        c.two_d_mode = true;
        c.sensors[1].remove_gravitational_acceleration = true;
        let mut f = Fuser::new(c);
        for k in 0..200 {
            let t = k as f64 * 0.01;
            let q = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
            f.push_pose_from(0, PoseMeasurement { stamp: t, position: Vector3::new(1.0, 2.0, 3.0), orientation: q, covariance: diag6(1e-3) }, &Isometry3::identity()).unwrap();
            let c3 = [1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4];
            let m = ImuMeasurement { stamp: t + 0.005, orientation: Some((q, c3)), angular_velocity: Some((Vector3::new(0.5, 0.5, 0.0), c3)), linear_acceleration: Some((q.inverse() * Vector3::new(0.0, 0.0, 9.80665), c3)) };
            f.push_imu_from(1, m, &UnitQuaternion::identity()).unwrap();
            f.process();
        }
        f.flush();
        let x = &f.filter().unwrap().x;
        for i in EkfConfig::TWO_D_ZERO {
            assert_eq!(x[i], 0.0, "state {i}");
        }
        assert!((x[X] - 1.0).abs() < 1e-3 && (x[YAW] - 0.3).abs() < 1e-2, "{}", x.transpose());
    }

    #[test]
    fn an_imu_mounted_rotated_gives_the_estimate_of_an_aligned_one() {
        let mut c = rl(vec![sensor(SensorKind::Imu, &[ROLL, PITCH, YAW, VROLL, VPITCH, VYAW, AX, AY, AZ]), sensor(SensorKind::Twist, &[VX, VY, VZ])]);
        c.sensors[0].remove_gravitational_acceleration = true;
        c.initial_estimate_covariance = crate::config::diagonal(&[1.0; 15]);
        // base_link <- IMU: upside down and turned a quarter (a common mounting)
        let mount = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, std::f64::consts::FRAC_PI_2);
        let (mut aligned, mut rotated) = (Fuser::new(c.clone()), Fuser::new(c));
        let c3 = [1e-4, 1e-5, 0.0, 1e-5, 2e-4, 0.0, 0.0, 0.0, 3e-4];
        for k in 0..300 {
            let t = k as f64 * 0.01;
            let q = UnitQuaternion::from_euler_angles(0.05, -0.1, 0.2 + 0.1 * t);
            let w = Vector3::new(0.0, 0.0, 0.1);
            let f = q.inverse() * Vector3::new(0.0, 0.0, 9.80665) + Vector3::new(0.3, 0.0, 0.0);
            let base = ImuMeasurement { stamp: t, orientation: Some((q, c3)), angular_velocity: Some((w, c3)), linear_acceleration: Some((f, c3)) };
            // what the rotated IMU reports: its frame's orientation, rates and force in its axes
            let r = mount.to_rotation_matrix().into_inner().transpose();
            let imu = ImuMeasurement {
                stamp: t,
                orientation: Some((q * mount, rotate3(&c3, &r))),
                angular_velocity: Some((mount.inverse() * w, rotate3(&c3, &r))),
                linear_acceleration: Some((mount.inverse() * f, rotate3(&c3, &r))),
            };
            aligned.push_imu_from(0, base, &UnitQuaternion::identity()).unwrap();
            rotated.push_imu_from(0, imu, &mount).unwrap();
            let tw = TwistMeasurement { stamp: t + 0.005, linear: Vector3::new(0.3 * t, 0.0, 0.0), angular: Vector3::zeros(), covariance: diag6(1e-2) };
            aligned.push_twist_from(1, tw.clone(), &Isometry3::identity()).unwrap();
            rotated.push_twist_from(1, tw, &Isometry3::identity()).unwrap();
            assert!(aligned.process().is_empty() && rotated.process().is_empty());
        }
        aligned.flush();
        rotated.flush();
        let (a, b) = (aligned.filter().unwrap(), rotated.filter().unwrap());
        assert!((a.x - b.x).abs().max() < 1e-6, "{}\n{}", a.x.transpose(), b.x.transpose());
        assert!((a.p - b.p).abs().max() < 1e-6);
        assert!((a.x[VX] - 0.9).abs() < 0.05, "{}", a.x[VX]);
    }
}
