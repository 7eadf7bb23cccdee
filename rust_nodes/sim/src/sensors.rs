//! IMU and GPS models.
//!
//! IMU (100 Hz): specific force in the body frame (gravity included: at rest it reads +9.81 on
//! z), body rates, and an orientation estimate as a 9-axis IMU gives it, each with white noise;
//! accelerometer and gyro biases follow random walks. GPS (5-10 Hz): the antenna's position
//! with white noise, a slowly drifting first-order Gauss-Markov bias, occasional multipath
//! outliers, and scheduled outages, reported as WGS-84 about a datum.
use crate::uav::{UavState, GRAVITY};
use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use snow_common::geodesy::{EnuFrame, Geodetic};

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct ImuConfig {
    pub rate_hz: f64,
    /// White noise per sample: accelerometer (m/s^2), gyro (rad/s).
    pub accel_noise: f64,
    pub gyro_noise: f64,
    /// Bias random walks (per sqrt(s)) and initial bias spread.
    pub accel_bias_walk: f64,
    pub gyro_bias_walk: f64,
    pub accel_bias_init: f64,
    pub gyro_bias_init: f64,
    /// Orientation noise: roll/pitch and yaw (rad).
    pub orientation_noise_rp: f64,
    pub orientation_noise_yaw: f64,
    /// Constant yaw offset of the IMU's heading reference (rad), as magnetic declination.
    pub yaw_offset: f64,
}

impl Default for ImuConfig {
    fn default() -> Self {
        ImuConfig {
            rate_hz: 100.0,
            accel_noise: 0.03,
            gyro_noise: 0.002,
            accel_bias_walk: 0.0005,
            gyro_bias_walk: 0.00002,
            accel_bias_init: 0.03,
            gyro_bias_init: 0.001,
            orientation_noise_rp: 0.005,
            orientation_noise_yaw: 0.01,
            yaw_offset: 0.0,
        }
    }
}

#[derive(Clone, Debug)]
pub struct ImuSample {
    pub orientation: UnitQuaternion<f64>,
    pub angular_velocity: Vector3<f64>,
    pub linear_acceleration: Vector3<f64>,
    /// Diagonal variances: orientation (r, p, y), gyro, accel.
    pub var_orientation: [f64; 3],
    pub var_gyro: f64,
    pub var_accel: f64,
}

pub struct Imu {
    pub cfg: ImuConfig,
    rng: ChaCha8Rng,
    pub accel_bias: Vector3<f64>,
    pub gyro_bias: Vector3<f64>,
}

impl Imu {
    pub fn new(cfg: ImuConfig, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let ab = Vector3::new(gauss(&mut rng), gauss(&mut rng), gauss(&mut rng)) * cfg.accel_bias_init;
        let gb = Vector3::new(gauss(&mut rng), gauss(&mut rng), gauss(&mut rng)) * cfg.gyro_bias_init;
        Imu { cfg, rng, accel_bias: ab, gyro_bias: gb }
    }

    pub fn sample(&mut self, s: &UavState, dt: f64) -> ImuSample {
        let c = &self.cfg;
        let r = &mut self.rng;
        for i in 0..3 {
            self.accel_bias[i] += c.accel_bias_walk * dt.sqrt() * gauss(r);
            self.gyro_bias[i] += c.gyro_bias_walk * dt.sqrt() * gauss(r);
        }
        let q = s.orientation();
        let f_world = s.a + Vector3::new(0.0, 0.0, GRAVITY);
        let f_body = q.inverse() * f_world;
        let acc = f_body + self.accel_bias + Vector3::new(gauss(r), gauss(r), gauss(r)) * c.accel_noise;
        let gyro = s.omega + self.gyro_bias + Vector3::new(gauss(r), gauss(r), gauss(r)) * c.gyro_noise;
        let (roll, pitch, yaw) = q.euler_angles();
        let orientation = UnitQuaternion::from_euler_angles(
            roll + c.orientation_noise_rp * gauss(r),
            pitch + c.orientation_noise_rp * gauss(r),
            yaw + c.yaw_offset + c.orientation_noise_yaw * gauss(r),
        );
        ImuSample {
            orientation,
            angular_velocity: gyro,
            linear_acceleration: acc,
            var_orientation: [c.orientation_noise_rp.powi(2), c.orientation_noise_rp.powi(2), c.orientation_noise_yaw.powi(2)],
            var_gyro: c.gyro_noise.powi(2),
            var_accel: c.accel_noise.powi(2),
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct GpsConfig {
    pub rate_hz: f64,
    /// White noise std: horizontal, vertical (m).
    pub sigma_h: f64,
    pub sigma_v: f64,
    /// Gauss-Markov bias: std (horizontal, vertical) and correlation time (s).
    pub bias_sigma_h: f64,
    pub bias_sigma_v: f64,
    pub bias_tau: f64,
    /// Probability of a multipath outlier per fix, and its horizontal size range (m).
    pub outlier_prob: f64,
    pub outlier_m: (f64, f64),
    /// Outages: (start, duration) in seconds of scenario time; no fixes are published.
    pub outages: Vec<(f64, f64)>,
    pub datum: Geodetic,
}

impl Default for GpsConfig {
    fn default() -> Self {
        GpsConfig {
            rate_hz: 5.0,
            sigma_h: 0.3,
            sigma_v: 0.5,
            bias_sigma_h: 0.05,
            bias_sigma_v: 0.10,
            bias_tau: 300.0,
            outlier_prob: 0.01,
            outlier_m: (3.0, 10.0),
            outages: Vec::new(),
            datum: Geodetic { lat_deg: 46.55, lon_deg: 8.05, alt_m: 2400.0 },
        }
    }
}

#[derive(Clone, Debug)]
pub struct GpsFix {
    pub position: Geodetic,
    /// Reported ENU variances (x, y, z).
    pub var: [f64; 3],
    /// True if this fix is a multipath outlier (ground truth, not in the message).
    pub outlier: bool,
}

pub struct Gps {
    pub cfg: GpsConfig,
    enu: EnuFrame,
    rng: ChaCha8Rng,
    bias: Vector3<f64>,
}

impl Gps {
    pub fn new(cfg: GpsConfig, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let bias = Vector3::new(gauss(&mut rng) * cfg.bias_sigma_h, gauss(&mut rng) * cfg.bias_sigma_h, gauss(&mut rng) * cfg.bias_sigma_v);
        Gps { enu: EnuFrame::new(cfg.datum), cfg, rng, bias }
    }

    pub fn in_outage(&self, t: f64) -> bool {
        self.cfg.outages.iter().any(|&(s, d)| t >= s && t < s + d)
    }

    /// A fix of the true ENU position `p` at scenario time `t`, or None during an outage.
    pub fn sample(&mut self, p: &Vector3<f64>, t: f64, dt: f64) -> Option<GpsFix> {
        let c = &self.cfg;
        let r = &mut self.rng;
        let k = (-dt / c.bias_tau).exp();
        let sh = c.bias_sigma_h * (1.0 - k * k).sqrt();
        let sv = c.bias_sigma_v * (1.0 - k * k).sqrt();
        self.bias = Vector3::new(self.bias.x * k + sh * gauss(r), self.bias.y * k + sh * gauss(r), self.bias.z * k + sv * gauss(r));
        let mut e = p + self.bias + Vector3::new(c.sigma_h * gauss(r), c.sigma_h * gauss(r), c.sigma_v * gauss(r));
        let outlier = r.gen_bool(c.outlier_prob);
        if outlier {
            let a = r.gen_range(0.0..std::f64::consts::TAU);
            let m = r.gen_range(c.outlier_m.0..c.outlier_m.1);
            e += Vector3::new(m * a.cos(), m * a.sin(), m * 0.5 * gauss(r));
        }
        if self.in_outage(t) {
            return None;
        }
        Some(GpsFix { position: self.enu.to_geodetic(&e), var: [c.sigma_h.powi(2), c.sigma_h.powi(2), c.sigma_v.powi(2)], outlier })
    }

    pub fn enu(&self) -> &EnuFrame {
        &self.enu
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn imu_at_rest_reads_gravity_up() {
        let mut imu = Imu::new(ImuConfig::default(), 3);
        let s = UavState::default();
        let mut mean = Vector3::zeros();
        for _ in 0..1000 {
            mean += imu.sample(&s, 0.01).linear_acceleration / 1000.0;
        }
        assert!((mean.z - GRAVITY).abs() < 0.15 && mean.x.abs() < 0.15, "{mean}");
    }
    #[test]
    fn gps_noise_matches_config_and_outages_drop_fixes() {
        let mut cfg = GpsConfig { outlier_prob: 0.0, bias_sigma_h: 0.0, bias_sigma_v: 0.0, ..Default::default() };
        cfg.outages.push((10.0, 5.0));
        let mut g = Gps::new(cfg, 9);
        let p = Vector3::new(12.0, -40.0, 30.0);
        let (mut sx, mut sz, mut n, mut dropped) = (0.0, 0.0, 0, 0);
        for i in 0..2000 {
            let t = i as f64 * 0.2;
            match g.sample(&p, t, 0.2) {
                Some(f) => {
                    let e = g.enu().to_enu(&f.position) - p;
                    sx += e.x * e.x;
                    sz += e.z * e.z;
                    n += 1;
                }
                None => dropped += 1,
            }
        }
        assert_eq!(dropped, 25);
        let (sx, sz) = ((sx / n as f64).sqrt(), (sz / n as f64).sqrt());
        assert!((sx - 0.3).abs() < 0.03 && (sz - 0.5).abs() < 0.05, "{sx} {sz}");
    }
}
