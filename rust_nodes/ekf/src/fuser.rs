//! Measurement handling around the filter: validation (NaN/inf, unset or zero covariances,
//! no-fix GPS), navsat-style GPS to ENU about a datum, gravity removal, a short re-order buffer
//! so measurements are fused in stamp order, rejection of late ones, a reset when time jumps
//! back, sensor time-outs, and the estimate at any time (a predicted copy).
use crate::config::EkfConfig;
use crate::filter::{Ekf, State, UpdateOutcome, BAX, STATE};
use crate::idx::*;
use nalgebra::{DMatrix, UnitQuaternion, Vector3};
use snow_common::geodesy::{EnuFrame, Geodetic};
use std::fmt;

/// One IMU sample; a part is None when the message marks it absent (covariance[0] = -1).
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

/// Magnitudes no sensor of a flying or driving robot reports: an encoding or unit error.
/// Accelerations (m/s^2; a 16 g accelerometer reads up to 157), rates (rad/s; a 2000 deg/s
/// gyroscope up to 35), variances (a huge covariance is no measurement), GPS altitude (m).
pub const MAX_ACCELERATION: f64 = 1000.0;
pub const MAX_RATE: f64 = 40.0;
pub const MAX_VARIANCE: f64 = 1e12;
pub const MAX_ALTITUDE: f64 = 1e5;

#[derive(Clone, Debug, PartialEq)]
pub enum Rejection {
    NonFinite { sensor: &'static str, what: &'static str },
    /// A value out of any sensor's range (the limits above).
    Implausible { sensor: &'static str, what: &'static str, value: f64 },
    NoFix,
    /// Older than the filter, or stamped as the sensor's newest message (a repeat).
    Late { sensor: &'static str, stamp: f64, filter_time: f64 },
    Gated { sensor: &'static str, part: &'static str, sigma: f64 },
    Singular { sensor: &'static str, part: &'static str },
    BadQuaternion,
}

impl fmt::Display for Rejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rejection::NonFinite { sensor, what } => write!(f, "dropping {sensor} message: non-finite {what}"),
            Rejection::Implausible { sensor, what, value } => write!(f, "dropping {sensor} message: implausible {what} ({value:.3e})"),
            Rejection::NoFix => write!(f, "dropping GPS message: status says no fix"),
            Rejection::Late { sensor, stamp, filter_time } => {
                write!(f, "dropping {sensor} message stamped {stamp:.3} s: older than the filter, or a repeat of the sensor's newest stamp ({filter_time:.3} s)")
            }
            Rejection::Gated { sensor, part, sigma } => write!(f, "rejecting {sensor} {part}: {sigma:.1} sigma from the estimate"),
            Rejection::Singular { sensor, part } => write!(f, "rejecting {sensor} {part}: singular innovation covariance"),
            Rejection::BadQuaternion => write!(f, "dropping IMU orientation: not a unit quaternion"),
        }
    }
}

impl Rejection {
    /// The kind of problem, for rate-limited logging: a line per kind and sensor.
    pub fn kind(&self) -> &'static str {
        match self {
            Rejection::NonFinite { sensor: "IMU", .. } => "ekf: IMU non-finite",
            Rejection::NonFinite { .. } => "ekf: GPS non-finite",
            Rejection::Implausible { sensor: "IMU", .. } => "ekf: IMU implausible",
            Rejection::Implausible { .. } => "ekf: GPS implausible",
            Rejection::NoFix => "ekf: no fix",
            Rejection::Late { sensor: "IMU", .. } => "ekf: IMU late",
            Rejection::Late { .. } => "ekf: GPS late",
            Rejection::Gated { .. } => "ekf: gated",
            Rejection::Singular { .. } => "ekf: singular",
            Rejection::BadQuaternion => "ekf: quaternion",
        }
    }
}

/// A value's magnitude within `max`, or the rejection naming it.
fn plausible(sensor: &'static str, what: &'static str, v: &[f64], max: f64) -> Result<(), Rejection> {
    match v.iter().find(|x| x.abs() > max) {
        Some(&value) => Err(Rejection::Implausible { sensor, what, value }),
        None => Ok(()),
    }
}

/// The diagonal of a row-major 3x3 covariance within MAX_VARIANCE.
fn plausible_cov(sensor: &'static str, what: &'static str, c: &[f64; 9]) -> Result<(), Rejection> {
    plausible(sensor, what, &[c[0], c[4], c[8]], MAX_VARIANCE)
}

#[derive(Clone, Debug)]
enum Meas {
    Imu(ImuMeasurement),
    Gps(GpsMeasurement),
}

impl Meas {
    fn stamp(&self) -> f64 {
        match self {
            Meas::Imu(m) => m.stamp,
            Meas::Gps(m) => m.stamp,
        }
    }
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
    /// Row-major 6x6: x y z roll pitch yaw, and vx vy vz vroll vpitch vyaw.
    pub pose_covariance: [f64; 36],
    pub twist_covariance: [f64; 36],
}

#[derive(Clone, Debug, Default)]
pub struct Stats {
    pub imu_fused: u64,
    pub gps_fused: u64,
    pub rejected: u64,
    pub resets: u64,
}

pub struct Fuser {
    pub cfg: EkfConfig,
    ekf: Option<Ekf>,
    t: f64,
    queue: Vec<Meas>,
    newest: f64,
    enu: Option<EnuFrame>,
    last_orientation: Option<UnitQuaternion<f64>>,
    /// Stamps of the newest IMU and GPS messages admitted (s).
    newest_imu: f64,
    newest_gps: f64,
    pub last_imu: Option<f64>,
    pub last_gps: Option<f64>,
    pub stats: Stats,
}

fn cov3(c: &[f64; 9], min_var: f64) -> Option<DMatrix<f64>> {
    if c.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut m = DMatrix::from_row_slice(3, 3, c);
    for i in 0..3 {
        if m[(i, i)] < min_var {
            m[(i, i)] = min_var;
        }
    }
    Some((&m + m.transpose()) * 0.5)
}

fn sub(m: &DMatrix<f64>, keep: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(keep.len(), keep.len(), |i, j| m[(keep[i], keep[j])])
}

/// Fuse the three-vector `z` of state variables `base..base + 3`, those of them that `config`
/// selects; `with_bias`: each row also measures the accelerometer bias of its axis.
#[allow(clippy::too_many_arguments)]
fn fuse_subset(
    ekf: &mut Ekf,
    config: &[bool; 15],
    base: usize,
    z: [f64; 3],
    cov: &DMatrix<f64>,
    gate: f64,
    (sensor, part): (&'static str, &'static str),
    with_bias: bool,
) -> Option<Rejection> {
    let keep: Vec<usize> = (0..3).filter(|k| config[base + k]).collect();
    if keep.is_empty() {
        return None;
    }
    let which: Vec<usize> = keep.iter().map(|k| base + k).collect();
    let extra: Vec<(usize, usize, f64)> = if with_bias { keep.iter().enumerate().map(|(row, &k)| (row, BAX + k, 1.0)).collect() } else { Vec::new() };
    let zz: Vec<f64> = keep.iter().map(|&k| z[k]).collect();
    match ekf.update_with(&which, &extra, &zz, &sub(cov, &keep), gate) {
        UpdateOutcome::Accepted => None,
        UpdateOutcome::Gated(sigma) => Some(Rejection::Gated { sensor, part, sigma }),
        UpdateOutcome::Singular => Some(Rejection::Singular { sensor, part }),
    }
}

impl Fuser {
    pub fn new(cfg: EkfConfig) -> Fuser {
        let enu = (cfg.datum.len() == 3).then(|| EnuFrame::new(Geodetic { lat_deg: cfg.datum[0], lon_deg: cfg.datum[1], alt_m: cfg.datum[2] }));
        Fuser { cfg, ekf: None, t: f64::NEG_INFINITY, queue: Vec::new(), newest: f64::NEG_INFINITY, enu, last_orientation: None, newest_imu: f64::NEG_INFINITY, newest_gps: f64::NEG_INFINITY, last_imu: None, last_gps: None, stats: Stats::default() }
    }

    pub fn initialized(&self) -> bool {
        self.ekf.is_some()
    }

    pub fn filter(&self) -> Option<&Ekf> {
        self.ekf.as_ref()
    }

    /// Filter time: the stamp of the last fused measurement.
    pub fn time(&self) -> f64 {
        self.t
    }

    fn admit(&mut self, m: Meas) -> Result<(), Rejection> {
        let s = m.stamp();
        let sensor = if matches!(m, Meas::Imu(_)) { "IMU" } else { "GPS" };
        if !s.is_finite() {
            return Err(Rejection::NonFinite { sensor, what: "stamp" });
        }
        let newest_of_sensor = if matches!(m, Meas::Imu(_)) { self.newest_imu } else { self.newest_gps };
        // far behind the filter or the sensor's last message: time itself went back (the node
        // drops stamps far from its clock before they come here)
        let jump = self.cfg.reset_on_time_jump_back;
        if (self.ekf.is_some() && s < self.t - jump) || s < newest_of_sensor - jump {
            self.reset();
        } else if (self.ekf.is_some() && s < self.t) || s == newest_of_sensor {
            self.stats.rejected += 1;
            return Err(Rejection::Late { sensor, stamp: s, filter_time: self.t.max(newest_of_sensor) });
        }
        if matches!(m, Meas::Imu(_)) {
            self.newest_imu = self.newest_imu.max(s);
        } else {
            self.newest_gps = self.newest_gps.max(s);
        }
        self.newest = self.newest.max(s);
        let pos = self.queue.partition_point(|q| q.stamp() <= s);
        self.queue.insert(pos, m);
        Ok(())
    }

    /// Forget everything (time jumped back): the next GPS fix starts the filter again.
    pub fn reset(&mut self) {
        self.ekf = None;
        self.t = f64::NEG_INFINITY;
        self.queue.clear();
        self.newest = f64::NEG_INFINITY;
        self.newest_imu = f64::NEG_INFINITY;
        self.newest_gps = f64::NEG_INFINITY;
        self.stats.resets += 1;
        if self.cfg.datum.len() != 3 {
            self.enu = None;
        }
    }

    pub fn push_imu(&mut self, m: ImuMeasurement) -> Result<(), Rejection> {
        let bad = |what| Err(Rejection::NonFinite { sensor: "IMU", what });
        if let Some((q, c)) = &m.orientation {
            if q.coords.iter().any(|v| !v.is_finite()) {
                return bad("orientation");
            }
            if c.iter().any(|v| !v.is_finite()) {
                return bad("orientation covariance");
            }
        }
        if let Some((v, c)) = &m.angular_velocity {
            if v.iter().any(|x| !x.is_finite()) {
                return bad("angular velocity");
            }
            if c.iter().any(|x| !x.is_finite()) {
                return bad("angular velocity covariance");
            }
            plausible("IMU", "angular velocity", v.as_slice(), MAX_RATE)?;
            plausible_cov("IMU", "angular velocity covariance", c)?;
        }
        if let Some((v, c)) = &m.linear_acceleration {
            if v.iter().any(|x| !x.is_finite()) {
                return bad("linear acceleration");
            }
            if c.iter().any(|x| !x.is_finite()) {
                return bad("linear acceleration covariance");
            }
            plausible("IMU", "linear acceleration", v.as_slice(), MAX_ACCELERATION)?;
            plausible_cov("IMU", "linear acceleration covariance", c)?;
        }
        if let Some((_, c)) = &m.orientation {
            plausible_cov("IMU", "orientation covariance", c)?;
        }
        self.admit(Meas::Imu(m))
    }

    pub fn push_gps(&mut self, m: GpsMeasurement) -> Result<(), Rejection> {
        if m.status < 0 {
            self.stats.rejected += 1;
            return Err(Rejection::NoFix);
        }
        if ![m.latitude, m.longitude, m.altitude].iter().all(|v| v.is_finite()) {
            return Err(Rejection::NonFinite { sensor: "GPS", what: "position" });
        }
        if m.covariance.iter().any(|v| !v.is_finite()) {
            return Err(Rejection::NonFinite { sensor: "GPS", what: "covariance" });
        }
        plausible("GPS", "latitude", &[m.latitude], 90.0)?;
        plausible("GPS", "longitude", &[m.longitude], 180.0)?;
        plausible("GPS", "altitude", &[m.altitude], MAX_ALTITUDE)?;
        plausible_cov("GPS", "covariance", &m.covariance)?;
        self.admit(Meas::Gps(m))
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
        let n = self.queue.partition_point(|q| q.stamp() <= horizon);
        let ready: Vec<Meas> = self.queue.drain(..n).collect();
        let mut rej = Vec::new();
        for m in ready {
            match m {
                Meas::Imu(i) => self.fuse_imu(&i, &mut rej),
                Meas::Gps(g) => self.fuse_gps(&g, &mut rej),
            }
        }
        self.stats.rejected += rej.len() as u64;
        rej
    }

    fn advance(&mut self, stamp: f64) {
        if let Some(e) = self.ekf.as_mut() {
            e.predict_over(stamp - self.t);
            self.t = stamp;
        }
    }

    fn fuse_imu(&mut self, m: &ImuMeasurement, rej: &mut Vec<Rejection>) {
        self.last_imu = Some(m.stamp);
        let c = self.cfg.clone();
        let min_var = c.min_variance;
        let q_meas = m.orientation.as_ref().map(|(q, _)| *q);
        if let Some(q) = q_meas {
            self.last_orientation = Some(q);
        }
        if self.ekf.is_none() {
            return;
        }
        self.advance(m.stamp);
        let ekf = self.ekf.as_mut().unwrap();
        if let Some((q, cov)) = &m.orientation {
            if (q.coords.norm() - 1.0).abs() > 1e-3 {
                rej.push(Rejection::BadQuaternion);
            } else if let Some(r) = cov3(cov, min_var) {
                let (roll, pitch, yaw) = q.euler_angles();
                let yaw = snow_common::frames::wrap_angle(yaw + c.yaw_offset);
                rej.extend(fuse_subset(ekf, &c.imu0_config, ROLL, [roll, pitch, yaw], &r, c.imu0_pose_rejection_threshold, ("IMU", "orientation"), false));
            }
        }
        if let Some((w, cov)) = &m.angular_velocity {
            if let Some(r) = cov3(cov, min_var) {
                rej.extend(fuse_subset(ekf, &c.imu0_config, VROLL, [w.x, w.y, w.z], &r, c.imu0_twist_rejection_threshold, ("IMU", "angular velocity"), false));
            }
        }
        if let Some((f, cov)) = &m.linear_acceleration {
            if let Some(r) = cov3(cov, min_var) {
                let mut a = *f;
                if c.imu0_remove_gravitational_acceleration {
                    // with the filter's attitude (just corrected by this message's orientation), or
                    // the message's own as robot_localization does
                    let est = UnitQuaternion::from_euler_angles(ekf.x[ROLL], ekf.x[PITCH], ekf.x[YAW]);
                    let q = if c.imu0_gravity_from_estimate { est } else { q_meas.unwrap_or(est) };
                    a -= q.inverse() * Vector3::new(0.0, 0.0, c.gravity);
                }
                // the accelerometer measures acceleration plus its bias
                let gate = c.imu0_linear_acceleration_rejection_threshold;
                rej.extend(fuse_subset(ekf, &c.imu0_config, AX, [a.x, a.y, a.z], &r, gate, ("IMU", "linear acceleration"), c.estimate_accel_bias));
            }
        }
        self.stats.imu_fused += 1;
    }

    fn fuse_gps(&mut self, m: &GpsMeasurement, rej: &mut Vec<Rejection>) {
        self.last_gps = Some(m.stamp);
        let g = Geodetic { lat_deg: m.latitude, lon_deg: m.longitude, alt_m: m.altitude };
        let enu = *self.enu.get_or_insert_with(|| EnuFrame::new(g));
        let p = enu.to_enu(&g);
        let Some(r) = cov3(&m.covariance, self.cfg.min_variance) else {
            rej.push(Rejection::NonFinite { sensor: "GPS", what: "covariance" });
            return;
        };
        if self.ekf.is_none() {
            let mut x0 = State::zeros();
            x0[X] = p.x;
            x0[Y] = p.y;
            x0[Z] = p.z;
            let (mut p0, mut q0) = ([0.0; STATE], [0.0; STATE]);
            p0[..15].copy_from_slice(&self.cfg.initial_estimate_covariance);
            q0[..15].copy_from_slice(&self.cfg.process_noise_covariance);
            for i in 0..3 {
                p0[i] = r[(i, i)];
            }
            if self.cfg.estimate_accel_bias {
                for i in BAX..STATE {
                    p0[i] = self.cfg.accel_bias_initial_covariance;
                    q0[i] = self.cfg.accel_bias_process_noise;
                }
            }
            if let Some(q) = self.last_orientation {
                let (roll, pitch, yaw) = q.euler_angles();
                x0[ROLL] = roll;
                x0[PITCH] = pitch;
                x0[YAW] = snow_common::frames::wrap_angle(yaw + self.cfg.yaw_offset);
            }
            let mut ekf = Ekf::new(x0, &p0, &q0);
            ekf.coriolis = self.cfg.coriolis;
            self.ekf = Some(ekf);
            self.t = m.stamp;
            self.stats.gps_fused += 1;
            return;
        }
        self.advance(m.stamp);
        let c = &self.cfg;
        let ekf = self.ekf.as_mut().unwrap();
        match fuse_subset(ekf, &c.gps0_config, X, [p.x, p.y, p.z], &r, c.gps0_pose_rejection_threshold, ("GPS", "position"), false) {
            None => self.stats.gps_fused += 1,
            Some(e) => rej.push(e),
        }
    }

    /// Sensors silent for longer than `sensor_timeout` at time `now`.
    pub fn stale(&self, now: f64) -> Vec<&'static str> {
        let mut v = Vec::new();
        if self.last_imu.map_or(true, |t| now - t > self.cfg.sensor_timeout) {
            v.push("IMU");
        }
        if self.last_gps.map_or(true, |t| now - t > self.cfg.sensor_timeout.max(1.0)) {
            v.push("GPS");
        }
        v
    }

    /// The estimate predicted to `t` (the filter itself is not changed); None before the first fix.
    pub fn estimate_at(&self, t: f64) -> Option<Estimate> {
        let mut e = self.ekf.clone()?;
        e.predict_over(t - self.t);
        let x = &e.x;
        let mut pc = [0.0; 36];
        let mut tc = [0.0; 36];
        for i in 0..6 {
            for j in 0..6 {
                pc[i * 6 + j] = e.p[(i, j)];
                tc[i * 6 + j] = e.p[(VX + i, VX + j)];
            }
        }
        Some(Estimate {
            stamp: t.max(self.t),
            position: Vector3::new(x[X], x[Y], x[Z]),
            orientation: UnitQuaternion::from_euler_angles(x[ROLL], x[PITCH], x[YAW]),
            linear_velocity: Vector3::new(x[VX], x[VY], x[VZ]),
            angular_velocity: Vector3::new(x[VROLL], x[VPITCH], x[VYAW]),
            pose_covariance: pc,
            twist_covariance: tc,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn starts_at_the_first_fix_and_holds_still() {
        let mut f = Fuser::new(EkfConfig::default());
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
        let mut f = Fuser::new(EkfConfig::default());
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
        assert_eq!(f.push_gps(g), Err(Rejection::NoFix));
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
        assert!(matches!(r.as_slice(), [Rejection::Gated { sensor: "GPS", .. }]), "{r:?}");
    }

    #[test]
    fn out_of_order_within_the_window_is_reordered_and_a_jump_back_resets() {
        let mut f = Fuser::new(EkfConfig { reorder_window: 0.05, ..Default::default() });
        let g = gps(&f, 1.0, Vector3::zeros());
        f.push_gps(g).unwrap();
        f.push_imu(imu(1.02)).unwrap();
        f.push_imu(imu(1.04)).unwrap();
        f.push_imu(imu(1.03)).unwrap(); // arrives late but inside the window
        assert!(f.process().is_empty());
        assert!(f.flush().is_empty());
        assert!((f.time() - 1.04).abs() < 1e-12);
        assert_eq!(f.stats.imu_fused, 3);
        // the bag restarts: time jumps back by more than reset_on_time_jump_back
        f.push_imu(imu(0.01)).unwrap();
        assert_eq!(f.stats.resets, 1);
        assert!(!f.initialized());
    }

    #[test]
    fn stale_sensors_are_reported() {
        let mut f = Fuser::new(EkfConfig::default());
        let g = gps(&f, 1.0, Vector3::zeros());
        f.push_gps(g).unwrap();
        f.push_imu(imu(1.0)).unwrap();
        f.flush();
        assert!(f.stale(1.05).is_empty());
        assert_eq!(f.stale(1.5), vec!["IMU"]);
        assert_eq!(f.stale(3.0), vec!["IMU", "GPS"]);
    }
}
