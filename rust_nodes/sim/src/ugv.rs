//! The UGV: a car-like kinematic bicycle (1.2 m wheelbase) driven only by geometry_msgs/Twist
//! (linear.x, angular.z), with snow slip that depends on the surface under it: little on the
//! packed road, more in powder, much more in drifts, and stuck in deep drifts. It stops when
//! commands go stale, and it stops (and reports a collision) when it hits a tree or rock.
use crate::world::World;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct UgvConfig {
    pub wheelbase: f64,
    pub max_steer: f64,
    pub max_speed: f64,
    pub max_accel: f64,
    /// Commands older than this are treated as zero (s).
    pub cmd_timeout: f64,
    /// Longitudinal slip fraction on road, powder, and per metre of drift depth.
    pub slip_road: f64,
    pub slip_powder: f64,
    pub slip_per_drift_m: f64,
    /// Lateral slip (yaw-rate loss) fraction on road and powder.
    pub lateral_road: f64,
    pub lateral_powder: f64,
    /// Drift depth at which the UGV gets stuck (m).
    pub stuck_depth: f64,
    /// Random slip variation (fraction).
    pub slip_noise: f64,
    /// Collision radius of the footprint (m).
    pub radius: f64,
}

impl Default for UgvConfig {
    fn default() -> Self {
        UgvConfig {
            wheelbase: 1.2,
            max_steer: 0.55,
            max_speed: 2.5,
            max_accel: 1.0,
            cmd_timeout: 0.5,
            slip_road: 0.04,
            slip_powder: 0.18,
            slip_per_drift_m: 0.6,
            lateral_road: 0.03,
            lateral_powder: 0.12,
            stuck_depth: 0.5,
            slip_noise: 0.3,
            radius: 0.8,
        }
    }
}

impl UgvConfig {
    pub fn min_turning_radius(&self) -> f64 {
        self.wheelbase / self.max_steer.tan()
    }
}

#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct UgvState {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub yaw: f64,
    /// Wheel speed (commanded, after limits) and true ground speed along the body x.
    pub wheel_speed: f64,
    pub speed: f64,
    pub yaw_rate: f64,
    /// Lateral (body y) velocity from slip.
    pub lateral_speed: f64,
    pub steer: f64,
    pub stuck: bool,
    pub collided: bool,
}

pub struct Ugv {
    pub cfg: UgvConfig,
    pub state: UgvState,
    cmd: (f64, f64),
    cmd_time: f64,
    rng: ChaCha8Rng,
}

impl Ugv {
    pub fn new(cfg: UgvConfig, x: f64, y: f64, yaw: f64, seed: u64) -> Self {
        Ugv { cfg, state: UgvState { x, y, yaw, ..Default::default() }, cmd: (0.0, 0.0), cmd_time: f64::NEG_INFINITY, rng: ChaCha8Rng::seed_from_u64(seed) }
    }

    /// A velocity command (m/s, rad/s) received at time t. Non-finite commands are ignored.
    pub fn command(&mut self, linear: f64, angular: f64, t: f64) -> bool {
        if !linear.is_finite() || !angular.is_finite() {
            return false;
        }
        self.cmd = (linear, angular);
        self.cmd_time = t;
        true
    }

    pub fn step(&mut self, world: &World, t: f64, dt: f64) {
        let c = self.cfg.clone();
        let s = &mut self.state;
        let (mut v_cmd, w_cmd) = if t - self.cmd_time <= c.cmd_timeout { self.cmd } else { (0.0, 0.0) };
        v_cmd = v_cmd.clamp(-c.max_speed, c.max_speed);
        // steering angle that gives the commanded yaw rate at the commanded speed
        let steer = if v_cmd.abs() > 0.05 { (w_cmd * c.wheelbase / v_cmd).atan() } else { 0.0 };
        s.steer = steer.clamp(-c.max_steer, c.max_steer);
        let dv = (v_cmd - s.wheel_speed).clamp(-c.max_accel * dt, c.max_accel * dt);
        s.wheel_speed += dv;
        if s.collided {
            s.wheel_speed = 0.0;
        }
        let depth = world.drift_depth(s.x, s.y);
        let on_road = world.road_edge_distance(s.x, s.y) < 0.0;
        s.stuck = depth >= c.stuck_depth;
        let noise: f64 = StandardNormal.sample(&mut self.rng);
        let (base, lat) = if on_road { (c.slip_road, c.lateral_road) } else { (c.slip_powder, c.lateral_powder) };
        let slip = ((base + c.slip_per_drift_m * depth) * (1.0 + c.slip_noise * noise)).clamp(0.0, 1.0);
        s.speed = if s.stuck { 0.0 } else { s.wheel_speed * (1.0 - slip) };
        let lat_loss = (lat + c.slip_per_drift_m * depth * 0.5).clamp(0.0, 0.9);
        s.yaw_rate = s.speed / c.wheelbase * s.steer.tan() * (1.0 - lat_loss);
        // sideways slide proportional to the lost yaw rate (the car skids outward)
        s.lateral_speed = -lat_loss * s.speed * s.steer.sin() * 0.5;
        let (sy, cy) = s.yaw.sin_cos();
        let nx = s.x + (cy * s.speed - sy * s.lateral_speed) * dt;
        let ny = s.y + (sy * s.speed + cy * s.lateral_speed) * dt;
        if world.hits_obstacle(nx, ny, c.radius) || !world.contains(nx, ny) {
            s.collided = true;
            s.speed = 0.0;
            s.yaw_rate = 0.0;
        } else {
            s.x = nx;
            s.y = ny;
            s.yaw = snow_common::frames::wrap_angle(s.yaw + s.yaw_rate * dt);
        }
        s.z = world.height(s.x, s.y).min(world.ground_height(s.x, s.y) + depth);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Drift, WorldConfig};
    #[test]
    fn drives_turns_slips_and_gets_stuck() {
        let mut w = World::generate(11, &WorldConfig { resolution: 0.2, ..Default::default() });
        let (p, h) = w.roads[0].at(40.0);
        let mut u = Ugv::new(UgvConfig { slip_noise: 0.0, ..Default::default() }, p[0], p[1], h, 1);
        for i in 0..300 {
            let t = i as f64 * 0.01;
            u.command(1.0, 0.0, t);
            u.step(&w, t, 0.01);
        }
        let d = (u.state.x - p[0]).hypot(u.state.y - p[1]);
        assert!(d > 1.5 && d < 3.0, "moved {d}");
        assert!(u.state.speed < u.state.wheel_speed, "slip loses speed");
        // stale command: stops
        for i in 300..500 {
            u.step(&w, i as f64 * 0.01, 0.01);
        }
        assert!(u.state.wheel_speed.abs() < 1e-9);
        // a deep drift under it: stuck
        let (x, y) = (u.state.x, u.state.y);
        w.add_drift(Drift { id: 1, x, y, r_major: 4.0, r_minor: 4.0, yaw: 0.0, full_height: 1.2, start_time: 0.0, growth_s: 1.0, on_road: true });
        w.set_time(10.0);
        for i in 0..200 {
            let t = 10.0 + i as f64 * 0.01;
            u.command(1.0, 0.0, t);
            u.step(&w, t, 0.01);
        }
        assert!(u.state.stuck);
        assert!((u.state.x - x).hypot(u.state.y - y) < 1e-9);
        assert!(!u.command(f64::NAN, 0.0, 12.0));
    }
    #[test]
    fn turning_radius_respected() {
        let c = UgvConfig::default();
        assert!((c.min_turning_radius() - 1.2 / 0.55f64.tan()).abs() < 1e-12);
    }
}
