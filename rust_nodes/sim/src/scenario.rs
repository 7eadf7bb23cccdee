//! Scenarios and the simulation loop. A scenario is a seed plus a config: the world, the
//! weather condition, sensors, where the UGV starts and its goal, and which drifts form on the
//! road during the run (so the planner must re-route). `Sim::step` advances 10 ms and returns
//! what the sensors produced in that step, stamped in sim time.
use crate::render::{DepthModel, Frame, Renderer, UgvShape};
use crate::sensors::{Gps, GpsConfig, GpsFix, Imu, ImuConfig, ImuSample};
use crate::uav::{lawnmower, Goal, Uav, UavConfig, UavState};
use crate::ugv::{Ugv, UgvConfig, UgvState};
use crate::weather::Weather;
use crate::world::{Drift, World, WorldConfig};
use nalgebra::{Isometry3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use snow_common::seed::derive;
use snow_common::{frames, PinholeCamera};

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct CameraConfig {
    pub width: u32,
    pub height: u32,
    pub hfov_deg: f64,
    pub rate_hz: f64,
    /// Lens distortion the images are rendered through and camera_info carries, in OpenCV's
    /// order [k1, k2, p1, p2, k3, k4, k5, k6] (plumb_bob: the first five); zeros: none.
    pub distortion: [f64; 8],
}

impl Default for CameraConfig {
    fn default() -> Self {
        CameraConfig { width: 320, height: 240, hfov_deg: 70.0, rate_hz: 10.0, distortion: [0.0; 8] }
    }
}

impl CameraConfig {
    pub fn pinhole(&self) -> PinholeCamera {
        let cam = PinholeCamera::from_hfov(self.width, self.height, self.hfov_deg);
        cam.with_distortion(self.distortion).unwrap_or(cam)
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct ScenarioConfig {
    /// Scenario name: "default" (drifts form mid-run), "static" (none form), "gps_outage"
    /// (a 10 s GPS outage at 40 s as well).
    pub name: String,
    /// Weather condition: a preset name or "mixed".
    pub weather: String,
    pub duration_s: f64,
    /// Sim time of the first step (s): ROS tools treat time 0 as "unset".
    pub time_offset_s: f64,
    pub world: WorldConfig,
    pub camera: CameraConfig,
    pub depth: DepthModel,
    pub imu: ImuConfig,
    pub gps: GpsConfig,
    pub uav: UavConfig,
    pub ugv: UgvConfig,
    /// Drifts that form on the UGV's route, the window (s) in which they start, growth time.
    pub forming_drifts: u32,
    pub drift_window_s: (f64, f64),
    pub drift_growth_s: (f64, f64),
    /// A forming drift starts when the UGV first comes within this distance (m) of its centre,
    /// if that is before its drawn time in drift_window_s (0: at the drawn time only). With the
    /// window put late, every drift then begins forming this far in front of the UGV, whenever
    /// the mission brings it there: a stress test of the reaction to a drift forming ahead
    /// (config/sim_forming_ahead.yaml) that a drawn time hits only now and then.
    pub drift_trigger_ugv_m: f64,
    /// No tree or rock reaches within this of a drift on the road (its major radius + this, m):
    /// the way round it that the scenario keeps (0: none kept; a drift across the road between
    /// trees can then leave no way to the goal at all).
    pub detour_clearance_m: f64,
    /// Ground-truth publication rate (Hz).
    pub truth_rate_hz: f64,
    /// UGV start and goal as fractions of the main road's length.
    pub ugv_route: (f64, f64),
    /// The "track" scenario's script (for tracking tests without the rest of the stack): the
    /// UGV drives the main road on its own (a pure-pursuit on the truth at 1.5 m/s, reversing
    /// 0.8 m/s from 20 to 26 s, standing from 40 to 44 s; commands on /ugv/cmd_vel are
    /// overridden) and the UAV holds 25 m above it (a setpoint every second).
    pub track_course: bool,
    /// The "survey" scenario's script (for mapping tests): the UAV flies the main road from the
    /// UGV's start at its altitude above the start (a setpoint 30 m ahead every second); the
    /// drifts that form do so early (drift_window_s) so that a short run sees one grow.
    pub road_survey: bool,
}

impl Default for ScenarioConfig {
    fn default() -> Self {
        ScenarioConfig {
            name: "default".into(),
            weather: "clear".into(),
            duration_s: 120.0,
            time_offset_s: 1.0,
            world: WorldConfig::default(),
            camera: CameraConfig::default(),
            depth: DepthModel::default(),
            imu: ImuConfig::default(),
            gps: GpsConfig::default(),
            uav: UavConfig::default(),
            ugv: UgvConfig::default(),
            forming_drifts: 2,
            drift_window_s: (20.0, 90.0),
            drift_growth_s: (8.0, 20.0),
            drift_trigger_ugv_m: 0.0,
            detour_clearance_m: 4.0,
            truth_rate_hz: 50.0,
            ugv_route: (0.15, 0.75),
            track_course: false,
            road_survey: false,
        }
    }
}

impl ScenarioConfig {
    pub fn named(name: &str) -> Result<ScenarioConfig, String> {
        let mut c = ScenarioConfig { name: name.into(), ..Default::default() };
        match name {
            "default" => {}
            "static" => c.forming_drifts = 0,
            "track" => {
                c.forming_drifts = 0;
                c.track_course = true;
            }
            "gps_outage" => c.gps.outages.push((40.0, 10.0)),
            "survey" => {
                c.road_survey = true;
                c.drift_window_s = (2.0, 4.0);
                c.drift_growth_s = (3.0, 5.0);
            }
            _ => return Err(format!("unknown scenario '{name}' (default, static, gps_outage, track, survey)")),
        }
        Ok(c)
    }
}

/// Ground truth at one instant.
#[derive(Clone, Debug)]
pub struct Truth {
    pub uav: UavState,
    pub ugv: UgvState,
}

pub struct CameraOutput {
    pub frame: Frame,
    /// Pose of uav/camera_optical in the map frame at exposure.
    pub world_from_optical: Isometry3<f64>,
}

pub enum Output {
    Imu(ImuSample),
    Gps(GpsFix),
    Camera(Box<CameraOutput>),
    Truth(Truth),
    /// The drifts changed (forming) or a periodic refresh: all drifts with their height now.
    Drifts(Vec<(Drift, f64)>),
}

pub struct Stamped {
    /// Sim time, seconds.
    pub t: f64,
    pub out: Output,
}

pub struct Sim {
    pub cfg: ScenarioConfig,
    pub seed: u64,
    pub world: World,
    pub weather: Weather,
    pub renderer: Renderer,
    pub uav: Uav,
    pub ugv: Ugv,
    pub imu: Imu,
    pub gps: Gps,
    pub goal: ([f64; 2], f64),
    /// Steps of 10 ms taken.
    pub steps: u64,
    pub dt: f64,
    render_enabled: bool,
}

const DT: f64 = 0.01;

impl Sim {
    pub fn new(seed: u64, cfg: ScenarioConfig) -> Result<Sim, String> {
        let weather = Weather::for_condition(&cfg.weather, seed)?;
        let mut world = World::generate(seed, &cfg.world);
        let mut rng = ChaCha8Rng::seed_from_u64(derive(seed, "scenario"));
        let main = world.roads[0].clone();
        let len = main.length();
        let (s0, s1) = (cfg.ugv_route.0 * len, cfg.ugv_route.1 * len);
        let (start, start_yaw) = main.at(s0);
        let goal = main.at(s1);
        for k in 0..cfg.forming_drifts {
            // spread over the route, away from the start
            let frac = (k as f64 + rng.gen_range(0.3..0.7)) / cfg.forming_drifts as f64;
            let (p, h) = main.at(s0 + 20.0 + frac * (s1 - s0 - 30.0));
            let id = world.drifts.len() as u32;
            world.add_drift(Drift {
                id,
                x: p[0],
                y: p[1],
                r_major: rng.gen_range(4.0..6.5),
                r_minor: rng.gen_range(2.5..4.0),
                yaw: h + std::f64::consts::FRAC_PI_2 + rng.gen_range(-0.3..0.3),
                full_height: rng.gen_range(0.8..1.5),
                start_time: rng.gen_range(cfg.drift_window_s.0..cfg.drift_window_s.1),
                growth_s: rng.gen_range(cfg.drift_growth_s.0..cfg.drift_growth_s.1),
                on_road: true,
            });
        }
        if cfg.detour_clearance_m > 0.0 {
            let discs: Vec<[f64; 3]> = world.drifts.iter().filter(|d| d.on_road).map(|d| [d.x, d.y, d.r_major + cfg.detour_clearance_m]).collect();
            world.keep_clear(&discs);
        }
        let g0 = world.height(start[0], start[1]);
        let uav_start = Vector3::new(start[0], start[1], g0 + cfg.uav.altitude_m);
        let mut uav = Uav::new(cfg.uav.clone(), uav_start, start_yaw, derive(seed, "uav"));
        uav.pattern = lawnmower(world.half, cfg.uav.lane_spacing_m, 20.0, cfg.uav.altitude_m, |x, y| world.ground_height(x, y));
        let mut ugv = Ugv::new(cfg.ugv.clone(), start[0], start[1], start_yaw, derive(seed, "ugv"));
        ugv.state.z = world.height(start[0], start[1]);
        let mut renderer = Renderer::new(cfg.camera.pinhole());
        renderer.depth_model = cfg.depth.clone();
        Ok(Sim {
            imu: Imu::new(cfg.imu.clone(), derive(seed, "imu")),
            gps: Gps::new(cfg.gps.clone(), derive(seed, "gps")),
            cfg,
            seed,
            world,
            weather,
            renderer,
            uav,
            ugv,
            goal,
            steps: 0,
            dt: DT,
            render_enabled: true,
        })
    }

    /// Scenario time (s since start, without the offset).
    pub fn time(&self) -> f64 {
        self.steps as f64 * DT
    }

    /// Skip rendering (IMU/GPS-only runs are much faster).
    pub fn set_render(&mut self, on: bool) {
        self.render_enabled = on;
    }

    fn every(&self, rate_hz: f64) -> bool {
        if rate_hz <= 0.0 {
            return false;
        }
        let period = ((1.0 / rate_hz) / DT).round().max(1.0) as u64;
        self.steps % period == 0
    }

    pub fn ugv_shape(&self) -> UgvShape {
        let s = &self.ugv.state;
        UgvShape { x: s.x, y: s.y, z: s.z, yaw: s.yaw }
    }

    pub fn camera_pose(&self) -> Isometry3<f64> {
        let s = &self.uav.state;
        frames::pose(s.p, s.roll, s.pitch, s.yaw) * frames::base_to_optical()
    }

    /// Render what the camera sees now.
    pub fn render_now(&mut self) -> CameraOutput {
        let pose = self.camera_pose();
        let shape = self.ugv_shape();
        let fseed = derive(self.seed, "frame") ^ self.steps;
        let frame = self.renderer.render(&self.world, &pose, &self.weather, Some(&shape), fseed);
        CameraOutput { frame, world_from_optical: pose }
    }

    pub fn drifts_now(&self) -> Vec<(Drift, f64)> {
        let t = self.time();
        self.world.drifts.iter().map(|d| (*d, d.height_at(t))).collect()
    }

    /// Advance one 10 ms step; returns the outputs of this step (stamped at its end).
    pub fn step(&mut self) -> Vec<Stamped> {
        let mut out = Vec::new();
        let t_prev = self.time();
        self.steps += 1;
        let t = self.time();
        let stamp = t + self.cfg.time_offset_s;
        if self.cfg.drift_trigger_ugv_m > 0.0 {
            let (ux, uy, r) = (self.ugv.state.x, self.ugv.state.y, self.cfg.drift_trigger_ugv_m);
            for d in self.world.drifts.iter_mut().filter(|d| !d.is_initial() && d.start_time > t) {
                if (d.x - ux).hypot(d.y - uy) <= r {
                    d.start_time = t;
                }
            }
        }
        let forming_before = self.world.drifts.iter().any(|d| !d.is_initial() && d.height_at(t_prev) != d.height_at(t));
        self.world.set_time(t);
        if self.cfg.track_course {
            self.drive_course(t_prev);
        }
        if self.cfg.road_survey && self.steps % 100 == 1 {
            let road = &self.world.roads[0];
            let u = self.uav.state.p;
            let s = road.nearest(u.x, u.y, 1.0).unwrap_or(0.0);
            let (p, _) = road.at((s + 30.0).min(road.length()));
            let (start, _) = road.at(self.cfg.ugv_route.0 * road.length());
            let z = self.world.height(start[0], start[1]) + self.cfg.uav.altitude_m;
            self.uav_setpoint(Vector3::new(p[0], p[1], z), None);
        }
        self.uav.step(DT);
        self.ugv.step(&self.world, t, DT);
        if self.every(self.cfg.imu.rate_hz) {
            let s = self.imu.sample(&self.uav.state, 1.0 / self.cfg.imu.rate_hz);
            out.push(Stamped { t: stamp, out: Output::Imu(s) });
        }
        if self.every(self.cfg.gps.rate_hz) {
            let p = self.uav.state.p;
            if let Some(f) = self.gps.sample(&p, t, 1.0 / self.cfg.gps.rate_hz) {
                out.push(Stamped { t: stamp, out: Output::Gps(f) });
            }
        }
        if self.every(self.cfg.truth_rate_hz) {
            out.push(Stamped { t: stamp, out: Output::Truth(Truth { uav: self.uav.state.clone(), ugv: self.ugv.state }) });
        }
        if self.every(1.0) || (forming_before && self.every(5.0)) || self.steps == 1 {
            out.push(Stamped { t: stamp, out: Output::Drifts(self.drifts_now()) });
        }
        if self.render_enabled && self.every(self.cfg.camera.rate_hz) {
            let c = self.render_now();
            out.push(Stamped { t: stamp, out: Output::Camera(Box::new(c)) });
        }
        out
    }

    /// The "track" scenario's script (see `ScenarioConfig::track_course`).
    fn drive_course(&mut self, t: f64) {
        let u = self.ugv.state;
        let (v, w) = if (20.0..26.0).contains(&t) {
            (-0.8, 0.0)
        } else if (40.0..44.0).contains(&t) {
            (0.0, 0.0)
        } else {
            let road = &self.world.roads[0];
            let best = road.nearest(u.x, u.y, 1.0).unwrap_or(0.0);
            let (p, _) = road.at((best + 5.0).min(road.length()));
            let alpha = frames::wrap_angle((p[1] - u.y).atan2(p[0] - u.x) - u.yaw);
            (1.5, (2.0 * 1.5 * alpha.sin() / 5.0).clamp(-0.8, 0.8))
        };
        self.ugv.command(v, w, t);
        if self.steps % 100 == 1 {
            let g = self.world.ground_height(u.x, u.y);
            self.uav_setpoint(Vector3::new(u.x, u.y, g + self.cfg.uav.altitude_m), None);
        }
    }

    /// UAV commands from outside (the node's /uav/setpoint and /uav/waypoints).
    pub fn uav_setpoint(&mut self, p: Vector3<f64>, yaw: Option<f64>) {
        self.uav.set_setpoint(Goal { p, yaw });
    }
    pub fn uav_waypoints(&mut self, w: Vec<(Vector3<f64>, Option<f64>)>) {
        self.uav.set_waypoints(w.into_iter().map(|(p, yaw)| Goal { p, yaw }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn rates_and_determinism() {
        let mut cfg = ScenarioConfig { duration_s: 2.0, ..Default::default() };
        cfg.world.resolution = 0.2;
        cfg.camera = CameraConfig { width: 64, height: 48, ..Default::default() };
        let run = |cfg: &ScenarioConfig| {
            let mut sim = Sim::new(4, cfg.clone()).unwrap();
            let (mut imu, mut gps, mut cam, mut ax) = (0, 0, 0, 0.0);
            for _ in 0..200 {
                for s in sim.step() {
                    match s.out {
                        Output::Imu(i) => { imu += 1; ax += i.linear_acceleration.z }
                        Output::Gps(_) => gps += 1,
                        Output::Camera(_) => cam += 1,
                        _ => {}
                    }
                }
            }
            (imu, gps, cam, ax)
        };
        let a = run(&cfg);
        assert_eq!((a.0, a.1, a.2), (200, 10, 20));
        assert_eq!(a, run(&cfg), "same seed, same outputs");
    }
    #[test]
    fn forming_drifts_lie_on_the_route_and_grow() {
        let mut cfg = ScenarioConfig::default();
        cfg.world.resolution = 0.2;
        let sim = Sim::new(8, cfg).unwrap();
        let forming: Vec<_> = sim.world.drifts.iter().filter(|d| !d.is_initial()).collect();
        assert_eq!(forming.len(), 2);
        for d in forming {
            assert!(sim.world.road_edge_distance(d.x, d.y) < 0.0);
            assert!(d.start_time >= 20.0 && d.start_time <= 90.0);
            assert!(d.full_height >= sim.cfg.ugv.stuck_depth, "deep enough to block the UGV");
        }
    }

    #[test]
    fn a_drift_with_a_trigger_starts_forming_when_the_ugv_comes_within_its_distance() {
        let mut cfg = ScenarioConfig::named("default").unwrap();
        cfg.world.resolution = 0.2;
        cfg.forming_drifts = 1;
        cfg.drift_window_s = (500.0, 510.0);
        cfg.drift_trigger_ugv_m = 6.0;
        let mut sim = Sim::new(3, cfg).unwrap();
        sim.set_render(false);
        let id = sim.world.drifts.iter().position(|d| !d.is_initial()).unwrap();
        let d = sim.world.drifts[id];
        assert!(d.start_time >= 500.0);
        let far = (d.x - sim.ugv.state.x).hypot(d.y - sim.ugv.state.y);
        assert!(far > 15.0, "the drift is {far} m from the UGV's start");
        // the UGV stands far from it: nothing forms
        let depth0 = sim.world.drift_depth(d.x, d.y);
        for _ in 0..200 {
            sim.step();
        }
        assert!(sim.world.drifts[id].start_time >= 500.0);
        assert_eq!(sim.world.drift_depth(d.x, d.y), depth0);
        // put it 5.9 m short of the centre, then on the next step the drift starts forming
        let (s, c) = d.yaw.sin_cos();
        sim.ugv.state.x = d.x - 5.9 * s;
        sim.ugv.state.y = d.y + 5.9 * c;
        let t_in = sim.time();
        sim.step();
        let start = sim.world.drifts[id].start_time;
        assert!((start - t_in).abs() <= 0.011, "started at {start}, the UGV came within 6 m at {t_in}");
        let before = sim.world.drift_depth(d.x, d.y);
        for _ in 0..300 {
            sim.step();
        }
        let grown = sim.world.drift_depth(d.x, d.y) - before;
        let want = d.full_height * 3.0 / d.growth_s;
        assert!((grown - want.min(d.full_height)).abs() < 0.05, "grew {grown} m in 3 s, want {want}");
    }
}
