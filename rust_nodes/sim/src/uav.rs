//! Quadrotor kinematics: a position controller with speed and acceleration limits, attitude
//! from the thrust direction with a first-order lag, yaw toward the direction of travel, and
//! wind gusts (Ornstein-Uhlenbeck acceleration). Takes position setpoints or waypoints; flies
//! a scripted lawn-mower pattern when it has none.
use nalgebra::{UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

pub const GRAVITY: f64 = 9.80665;

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct UavConfig {
    /// Flight altitude above the terrain for the scripted pattern (m), 15-40.
    pub altitude_m: f64,
    pub max_speed: f64,
    pub max_accel: f64,
    pub kp: f64,
    pub kd: f64,
    /// Attitude lag time constant (s).
    pub tilt_tau: f64,
    pub max_yaw_rate: f64,
    /// Gust acceleration std (m/s^2) and correlation time (s).
    pub wind_sigma: f64,
    pub wind_tau: f64,
    /// Spacing of the scripted lawn-mower lanes (m).
    pub lane_spacing_m: f64,
    /// Waypoint acceptance radius (m).
    pub accept_radius_m: f64,
}

impl Default for UavConfig {
    fn default() -> Self {
        UavConfig {
            altitude_m: 25.0,
            max_speed: 5.0,
            max_accel: 2.5,
            kp: 0.8,
            kd: 1.6,
            tilt_tau: 0.15,
            max_yaw_rate: 0.6,
            wind_sigma: 0.25,
            wind_tau: 2.0,
            lane_spacing_m: 25.0,
            accept_radius_m: 2.0,
        }
    }
}

#[derive(Clone, Debug, Default)]
pub struct UavState {
    pub p: Vector3<f64>,
    pub v: Vector3<f64>,
    /// World acceleration over the last step.
    pub a: Vector3<f64>,
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    /// Body angular rate (FLU).
    pub omega: Vector3<f64>,
}

impl UavState {
    pub fn orientation(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_euler_angles(self.roll, self.pitch, self.yaw)
    }
}

/// Where the UAV is told to go: a point and optionally a heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Goal {
    pub p: Vector3<f64>,
    pub yaw: Option<f64>,
}

pub struct Uav {
    pub cfg: UavConfig,
    pub state: UavState,
    wind: Vector3<f64>,
    rng: ChaCha8Rng,
    /// External waypoints (from /uav/waypoints or a setpoint); empty = follow `pattern`.
    pub waypoints: VecDeque<Goal>,
    pub pattern: VecDeque<Goal>,
    hold: Option<Goal>,
}

impl Uav {
    pub fn new(cfg: UavConfig, start: Vector3<f64>, yaw: f64, seed: u64) -> Self {
        let state = UavState { p: start, yaw, ..Default::default() };
        Uav { cfg, state, wind: Vector3::zeros(), rng: ChaCha8Rng::seed_from_u64(seed), waypoints: VecDeque::new(), pattern: VecDeque::new(), hold: None }
    }

    /// Replace the external waypoints with a single setpoint.
    pub fn set_setpoint(&mut self, g: Goal) {
        self.waypoints.clear();
        self.waypoints.push_back(g);
    }

    pub fn set_waypoints(&mut self, gs: impl IntoIterator<Item = Goal>) {
        self.waypoints = gs.into_iter().collect();
    }

    fn target(&mut self) -> Option<Goal> {
        let accept = self.cfg.accept_radius_m;
        let p = self.state.p;
        let external = !self.waypoints.is_empty();
        let list = if external { &mut self.waypoints } else { &mut self.pattern };
        // keep the last external waypoint as a hold point (a setpoint stays held)
        while list.len() > 1 && (list[0].p - p).norm() < accept {
            list.pop_front();
        }
        if !external && list.len() == 1 && (list[0].p - p).norm() < accept {
            self.hold = list.pop_front();
        }
        list.front().copied().or(self.hold)
    }

    pub fn step(&mut self, dt: f64) {
        let c = self.cfg.clone();
        let target = self.target();
        let s = &mut self.state;
        let (a_cmd, yaw_target) = match target {
            Some(g) => {
                let e = g.p - s.p;
                let mut v_des = e * c.kp;
                if v_des.norm() > c.max_speed {
                    v_des *= c.max_speed / v_des.norm();
                }
                let mut a = (v_des - s.v) * c.kd;
                if a.norm() > c.max_accel {
                    a *= c.max_accel / a.norm();
                }
                let horiz = Vector3::new(e.x, e.y, 0.0);
                let yt = g.yaw.or_else(|| (horiz.norm() > 3.0).then(|| e.y.atan2(e.x)));
                (a, yt)
            }
            None => ((-s.v) * c.kd, None),
        };
        // wind gusts: OU process on acceleration
        let k = (-dt / c.wind_tau).exp();
        let q = c.wind_sigma * (1.0 - k * k).sqrt();
        for i in 0..3 {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            self.wind[i] = self.wind[i] * k + q * n * if i == 2 { 0.4 } else { 1.0 };
        }
        let a = a_cmd + self.wind;
        let q_prev = s.orientation();
        s.v += a * dt;
        s.p += s.v * dt;
        s.a = a;
        // yaw toward target at a limited rate
        if let Some(yt) = yaw_target {
            let e = snow_common::frames::wrap_angle(yt - s.yaw);
            s.yaw = snow_common::frames::wrap_angle(s.yaw + e.clamp(-c.max_yaw_rate * dt, c.max_yaw_rate * dt));
        }
        // attitude from the thrust direction (specific force) in the yaw frame
        let f = a + Vector3::new(0.0, 0.0, GRAVITY);
        let (sy, cy) = s.yaw.sin_cos();
        let fx = cy * f.x + sy * f.y;
        let fy = -sy * f.x + cy * f.y;
        let pitch_des = fx.atan2(f.z);
        let roll_des = (-fy).atan2((fx * fx + f.z * f.z).sqrt());
        let alpha = 1.0 - (-dt / c.tilt_tau).exp();
        s.roll += alpha * (roll_des - s.roll);
        s.pitch += alpha * (pitch_des - s.pitch);
        let dq = q_prev.inverse() * s.orientation();
        s.omega = dq.scaled_axis() / dt;
    }
}

/// The scripted default: lanes across the world at `altitude` above the terrain.
pub fn lawnmower(half: f64, spacing: f64, margin: f64, altitude: f64, ground: impl Fn(f64, f64) -> f64) -> VecDeque<Goal> {
    let mut out = VecDeque::new();
    let lo = -half + margin;
    let hi = half - margin;
    let lanes = ((hi - lo) / spacing).floor() as usize + 1;
    for l in 0..lanes {
        let y = lo + l as f64 * spacing;
        let xs: Vec<f64> = (0..=10).map(|i| lo + (hi - lo) * i as f64 / 10.0).collect();
        let xs: Vec<f64> = if l % 2 == 0 { xs } else { xs.into_iter().rev().collect() };
        for x in xs {
            out.push_back(Goal { p: Vector3::new(x, y, ground(x, y) + altitude), yaw: None });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn reaches_setpoint_and_hovers_level() {
        let mut u = Uav::new(UavConfig { wind_sigma: 0.0, ..Default::default() }, Vector3::new(0.0, 0.0, 20.0), 0.0, 1);
        u.set_setpoint(Goal { p: Vector3::new(30.0, -10.0, 25.0), yaw: Some(1.0) });
        for _ in 0..6000 {
            u.step(0.01);
        }
        assert!((u.state.p - Vector3::new(30.0, -10.0, 25.0)).norm() < 0.1, "{}", u.state.p);
        assert!(u.state.roll.abs() < 0.01 && u.state.pitch.abs() < 0.01);
        assert!((u.state.yaw - 1.0).abs() < 0.01);
    }
    #[test]
    fn tilts_forward_to_accelerate_forward() {
        let mut u = Uav::new(UavConfig { wind_sigma: 0.0, ..Default::default() }, Vector3::zeros(), 0.0, 1);
        u.set_setpoint(Goal { p: Vector3::new(50.0, 0.0, 0.0), yaw: Some(0.0) });
        for _ in 0..50 {
            u.step(0.01);
        }
        // REP-103: positive pitch is nose down, which accelerates a quadrotor along +x
        assert!(u.state.pitch > 0.05, "{}", u.state.pitch);
        assert!(u.state.omega.y > 0.0);
    }
    #[test]
    fn gyro_rate_integrates_to_the_attitude_change() {
        let mut u = Uav::new(UavConfig { wind_sigma: 0.0, ..Default::default() }, Vector3::zeros(), 0.0, 1);
        u.set_setpoint(Goal { p: Vector3::new(0.0, 0.0, 0.0), yaw: Some(1.0) });
        let mut q = u.state.orientation();
        for _ in 0..300 {
            u.step(0.01);
            q *= UnitQuaternion::from_scaled_axis(u.state.omega * 0.01);
        }
        assert!((u.state.yaw - 1.0).abs() < 0.05, "{}", u.state.yaw);
        assert!(q.angle_to(&u.state.orientation()) < 1e-6, "body rates must integrate to the attitude");
    }
}
