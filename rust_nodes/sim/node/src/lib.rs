//! The one mapping from snow_sim's outputs to ROS topics and messages, used by `sim_node`
//! (publishing live) and by `snow_nav sim record` (writing a bag directly).
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use snow_common::{frames, stamp::Stamp};
use snow_msgs::msg::{geometry_msgs, nav_msgs, sensor_msgs, snow_nav_msgs};
use snow_msgs::{bag::BagWriter, convert, header};
use snow_sim::scenario::{Output, Sim, Stamped};

pub mod topics {
    pub const CLOCK: &str = "/clock";
    pub const RGB: &str = "/uav/camera/rgb/image_raw";
    pub const DEPTH: &str = "/uav/camera/depth/image_raw";
    pub const RGB_INFO: &str = "/uav/camera/rgb/camera_info";
    pub const DEPTH_INFO: &str = "/uav/camera/depth/camera_info";
    pub const IMU: &str = "/uav/imu/data";
    pub const GPS: &str = "/uav/gps/fix";
    pub const CMD_VEL: &str = "/ugv/cmd_vel";
    pub const UAV_SETPOINT: &str = "/uav/setpoint";
    pub const UAV_WAYPOINTS: &str = "/uav/waypoints";
    pub const MISSION_GOAL: &str = "/mission/goal";
    pub const SIM_UAV: &str = "/sim/uav/odometry";
    pub const SIM_UGV: &str = "/sim/ugv/odometry";
    pub const SIM_UGV_STATUS: &str = "/sim/ugv/status";
    pub const SIM_CAMERA_POSE: &str = "/sim/camera/pose";
    pub const SIM_MASK: &str = "/sim/road_mask";
    pub const SIM_DRIFTS: &str = "/sim/drifts";
}

/// One message ready to publish or to write to a bag.
pub enum RosOut {
    Image(&'static str, sensor_msgs::Image),
    CameraInfo(&'static str, sensor_msgs::CameraInfo),
    Imu(sensor_msgs::Imu),
    Fix(sensor_msgs::NavSatFix),
    Odom(&'static str, nav_msgs::Odometry),
    Pose(&'static str, geometry_msgs::PoseStamped),
    Drifts(snow_nav_msgs::DriftArray),
    Status(snow_nav_msgs::UgvStatus),
}

impl RosOut {
    pub fn topic(&self) -> &'static str {
        match self {
            RosOut::Image(t, _) | RosOut::CameraInfo(t, _) | RosOut::Odom(t, _) | RosOut::Pose(t, _) => t,
            RosOut::Imu(_) => topics::IMU,
            RosOut::Fix(_) => topics::GPS,
            RosOut::Drifts(_) => topics::SIM_DRIFTS,
            RosOut::Status(_) => topics::SIM_UGV_STATUS,
        }
    }

    pub fn write(&self, bag: &mut BagWriter, time_ns: u64) -> anyhow::Result<()> {
        let t = self.topic();
        match self {
            RosOut::Image(_, m) => bag.write(t, time_ns, m),
            RosOut::CameraInfo(_, m) => bag.write(t, time_ns, m),
            RosOut::Imu(m) => bag.write(t, time_ns, m),
            RosOut::Fix(m) => bag.write(t, time_ns, m),
            RosOut::Odom(_, m) => bag.write(t, time_ns, m),
            RosOut::Pose(_, m) => bag.write(t, time_ns, m),
            RosOut::Drifts(m) => bag.write_latched(t, time_ns, m),
            RosOut::Status(m) => bag.write(t, time_ns, m),
        }
    }
}

use snow_msgs::convert::geom::{point, quat, vec3};
fn diag3(v: [f64; 3]) -> [f64; 9] {
    [v[0], 0.0, 0.0, 0.0, v[1], 0.0, 0.0, 0.0, v[2]]
}

pub fn pose_msg(p: &Isometry3<f64>) -> geometry_msgs::Pose {
    geometry_msgs::Pose { position: point(&p.translation.vector), orientation: quat(&p.rotation) }
}

/// Convert one step's outputs. `with_truth` = include the /sim/ ground truth topics.
pub fn to_ros(sim: &Sim, s: &Stamped, with_truth: bool) -> Vec<RosOut> {
    let st = Stamp::from_secs(s.t);
    let mut out = Vec::new();
    match &s.out {
        Output::Imu(i) => {
            let [vr, vp, vy] = i.var_orientation;
            out.push(RosOut::Imu(sensor_msgs::Imu {
                header: header(st, frames::UAV_IMU),
                orientation: quat(&i.orientation),
                orientation_covariance: diag3([vr, vp, vy]),
                angular_velocity: vec3(&i.angular_velocity),
                angular_velocity_covariance: diag3([i.var_gyro; 3]),
                linear_acceleration: vec3(&i.linear_acceleration),
                linear_acceleration_covariance: diag3([i.var_accel; 3]),
            }));
        }
        Output::Gps(f) => {
            out.push(RosOut::Fix(sensor_msgs::NavSatFix {
                header: header(st, frames::UAV_GPS),
                status: sensor_msgs::NavSatStatus { status: sensor_msgs::NavSatStatus::STATUS_FIX, service: sensor_msgs::NavSatStatus::SERVICE_GPS },
                latitude: f.position.lat_deg,
                longitude: f.position.lon_deg,
                altitude: f.position.alt_m,
                position_covariance: diag3(f.var),
                position_covariance_type: sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN,
            }));
        }
        Output::Camera(c) => {
            let h = header(st, frames::UAV_CAMERA_OPTICAL);
            out.push(RosOut::Image(topics::RGB, convert::rgb_to_msg(&c.frame.rgb, h.clone())));
            out.push(RosOut::Image(topics::DEPTH, convert::depth_to_msg(&c.frame.depth, h.clone())));
            let info = convert::camera_info(&sim.renderer.cam, h.clone());
            out.push(RosOut::CameraInfo(topics::RGB_INFO, info.clone()));
            out.push(RosOut::CameraInfo(topics::DEPTH_INFO, info));
            if with_truth {
                out.push(RosOut::Image(topics::SIM_MASK, convert::mono_to_msg(&c.frame.mask, h)));
                out.push(RosOut::Pose(topics::SIM_CAMERA_POSE, geometry_msgs::PoseStamped { header: header(st, frames::MAP), pose: pose_msg(&c.world_from_optical) }));
            }
        }
        Output::Truth(t) if with_truth => {
            let u = &t.uav;
            let body = frames::pose(u.p, u.roll, u.pitch, u.yaw);
            let v_body = body.rotation.inverse() * u.v;
            out.push(RosOut::Odom(topics::SIM_UAV, nav_msgs::Odometry {
                header: header(st, frames::MAP),
                child_frame_id: frames::UAV_BASE.into(),
                pose: geometry_msgs::PoseWithCovariance { pose: pose_msg(&body), covariance: [0.0; 36] },
                twist: geometry_msgs::TwistWithCovariance {
                    twist: geometry_msgs::Twist { linear: vec3(&v_body), angular: vec3(&u.omega) },
                    covariance: [0.0; 36],
                },
            }));
            let g = &t.ugv;
            let gp = frames::pose(Vector3::new(g.x, g.y, g.z), 0.0, 0.0, g.yaw);
            out.push(RosOut::Odom(topics::SIM_UGV, nav_msgs::Odometry {
                header: header(st, frames::MAP),
                child_frame_id: frames::UGV_BASE.into(),
                pose: geometry_msgs::PoseWithCovariance { pose: pose_msg(&gp), covariance: [0.0; 36] },
                twist: geometry_msgs::TwistWithCovariance {
                    twist: geometry_msgs::Twist {
                        linear: geometry_msgs::Vector3 { x: g.speed, y: g.lateral_speed, z: 0.0 },
                        angular: geometry_msgs::Vector3 { x: 0.0, y: 0.0, z: g.yaw_rate },
                    },
                    covariance: [0.0; 36],
                },
            }));
            out.push(RosOut::Status(snow_nav_msgs::UgvStatus {
                header: header(st, frames::MAP),
                stuck: g.stuck,
                collided: g.collided,
                on_road: sim.world.road_edge_distance(g.x, g.y) < 0.0,
                drift_depth: sim.world.drift_depth(g.x, g.y) as f32,
                wheel_speed: g.wheel_speed as f32,
                ground_speed: g.speed as f32,
            }));
        }
        Output::Drifts(ds) if with_truth => {
            let t = s.t - sim.cfg.time_offset_s;
            let drifts = ds
                .iter()
                .map(|(d, h)| {
                    let state = if d.is_initial() {
                        snow_nav_msgs::DriftEvent::STATE_PRESENT
                    } else if t < d.start_time {
                        snow_nav_msgs::DriftEvent::STATE_SCHEDULED
                    } else if *h < d.full_height {
                        snow_nav_msgs::DriftEvent::STATE_FORMING
                    } else {
                        snow_nav_msgs::DriftEvent::STATE_FORMED
                    };
                    snow_nav_msgs::DriftEvent {
                        id: d.id,
                        center: geometry_msgs::Point { x: d.x, y: d.y, z: sim.world.ground_height(d.x, d.y) },
                        radius_major: d.r_major as f32,
                        radius_minor: d.r_minor as f32,
                        yaw: d.yaw as f32,
                        full_height: d.full_height as f32,
                        current_height: *h as f32,
                        start_time: d.start_time + sim.cfg.time_offset_s,
                        growth_duration: d.growth_s,
                        on_road: d.on_road,
                        state,
                    }
                })
                .collect();
            out.push(RosOut::Drifts(snow_nav_msgs::DriftArray { header: header(st, frames::MAP), drifts }));
        }
        _ => {}
    }
    out
}

/// Record a scenario straight to a bag (no master): every topic of `to_ros` at its stamp.
/// `progress` gets the scenario time after each step.
pub fn record(sim: &mut Sim, bag: &mut BagWriter, duration_s: f64, with_truth: bool, progress: &mut dyn FnMut(f64)) -> anyhow::Result<u64> {
    let mut n = 0;
    while sim.time() < duration_s - 1e-9 {
        for s in sim.step() {
            let ns = Stamp::from_secs(s.t).nanos();
            for m in to_ros(sim, &s, with_truth) {
                m.write(bag, ns)?;
                n += 1;
            }
        }
        progress(sim.time());
    }
    Ok(n)
}

/// Yaw of a quaternion message, or None when it is not a usable rotation (zero, NaN).
pub fn yaw_of(q: &geometry_msgs::Quaternion) -> Option<f64> {
    let n = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    if !n.is_finite() || n < 1e-6 {
        return None;
    }
    let uq = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z));
    Some(uq.euler_angles().2)
}

/// A position from a message, or None if any coordinate is NaN or infinite.
pub fn point_ok(p: &geometry_msgs::Point) -> Option<Vector3<f64>> {
    let v = Vector3::new(p.x, p.y, p.z);
    v.iter().all(|c| c.is_finite()).then_some(v)
}

/// (linear.x, angular.z) of a velocity command, or None if either is not finite.
pub fn twist_ok(t: &geometry_msgs::Twist) -> Option<(f64, f64)> {
    (t.linear.x.is_finite() && t.angular.z.is_finite()).then_some((t.linear.x, t.angular.z))
}

#[cfg(test)]
mod input_tests {
    use super::*;
    #[test]
    fn bad_commands_are_rejected() {
        let mut t = geometry_msgs::Twist::default();
        t.linear.x = 1.0;
        assert_eq!(twist_ok(&t), Some((1.0, 0.0)));
        t.angular.z = f64::NAN;
        assert_eq!(twist_ok(&t), None);
        t.angular.z = f64::INFINITY;
        assert_eq!(twist_ok(&t), None);
        assert!(point_ok(&geometry_msgs::Point { x: 1.0, y: f64::NAN, z: 0.0 }).is_none());
        assert!(point_ok(&geometry_msgs::Point { x: 1.0, y: 2.0, z: 3.0 }).is_some());
        // an all-zero quaternion (a common "unset" value) gives no heading, not NaN
        assert_eq!(yaw_of(&geometry_msgs::Quaternion::default()), None);
        assert_eq!(yaw_of(&geometry_msgs::Quaternion { x: 0.0, y: 0.0, z: f64::NAN, w: 1.0 }), None);
        let s = (0.5f64).sin();
        let yaw = yaw_of(&geometry_msgs::Quaternion { x: 0.0, y: 0.0, z: s, w: (0.5f64).cos() }).unwrap();
        assert!((yaw - 1.0).abs() < 1e-12);
        // non-normalised but valid: normalised, not rejected
        let yaw = yaw_of(&geometry_msgs::Quaternion { x: 0.0, y: 0.0, z: 2.0 * s, w: 2.0 * (0.5f64).cos() }).unwrap();
        assert!((yaw - 1.0).abs() < 1e-12);
    }
}

/// The fixture bags of `tests/fixtures`, regenerated by `snow_nav fixtures`.
pub struct FixtureSpec {
    pub file: &'static str,
    pub seed: u64,
    pub scenario: &'static str,
    pub weather: &'static str,
    pub duration_s: f64,
    /// (width, height, rate); None = no camera.
    pub camera: Option<(u32, u32, f64)>,
    pub truth_rate_hz: f64,
    pub what: &'static str,
}

pub const FIXTURES: &[FixtureSpec] = &[
    FixtureSpec {
        file: "imu_gps_40s.bag",
        seed: 21,
        scenario: "default",
        weather: "clear",
        duration_s: 40.0,
        camera: None,
        truth_rate_hz: 10.0,
        what: "IMU 100 Hz, GPS 5 Hz and ground truth (10 Hz) of a 40 s flight: for the EKF",
    },
    FixtureSpec {
        file: "camera_10s.bag",
        seed: 22,
        scenario: "default",
        weather: "snowfall",
        duration_s: 10.0,
        camera: Some((160, 120, 2.0)),
        truth_rate_hz: 10.0,
        what: "10 s with RGB-D at 160x120, 2 Hz, in falling snow, plus IMU, GPS and truth: for perception",
    },
    FixtureSpec {
        file: "track_3s.bag",
        seed: 23,
        scenario: "track",
        weather: "clear",
        duration_s: 3.0,
        camera: Some((320, 240, 2.0)),
        truth_rate_hz: 10.0,
        what: "3 s of the track scenario (UGV on the road, UAV above it), RGB-D 320x240 at 2 Hz, IMU, GPS, truth: for the tracker",
    },
    FixtureSpec {
        file: "survey_14s.bag",
        seed: 24,
        scenario: "survey",
        weather: "clear",
        duration_s: 14.0,
        camera: Some((160, 120, 1.0)),
        truth_rate_hz: 5.0,
        what: "14 s of the survey scenario (UAV along the road, a drift forming ahead), RGB-D 160x120 at 1 Hz, IMU, GPS, truth: for the mapper",
    },
];

impl FixtureSpec {
    pub fn scenario_config(&self) -> snow_sim::scenario::ScenarioConfig {
        let mut c = snow_sim::scenario::ScenarioConfig::named(self.scenario).expect("fixture scenario");
        c.weather = self.weather.into();
        c.duration_s = self.duration_s;
        c.truth_rate_hz = self.truth_rate_hz;
        if let Some((w, h, r)) = self.camera {
            c.camera.width = w;
            c.camera.height = h;
            c.camera.rate_hz = r;
        }
        c
    }

    /// Compare a committed bag with a freshly written one, message by message (topic, type,
    /// time, bytes): the committed bag's message count and the first difference, if any.
    pub fn first_difference(committed: &std::path::Path, fresh: &std::path::Path) -> anyhow::Result<(usize, Option<String>)> {
        let (a, b) = (snow_msgs::bag::read_messages(committed, None)?, snow_msgs::bag::read_messages(fresh, None)?);
        let diff = match a.iter().zip(&b).position(|(x, y)| x != y) {
            Some(i) => Some(format!("message {i} on {} at {} ns differs", a[i].topic, a[i].time_ns)),
            None if a.len() != b.len() => Some(format!("{} messages committed, {} regenerated", a.len(), b.len())),
            None => None,
        };
        Ok((a.len(), diff))
    }

    /// Write this fixture to `path`; returns the number of messages.
    pub fn write(&self, path: &std::path::Path) -> anyhow::Result<u64> {
        let mut sim = Sim::new(self.seed, self.scenario_config()).map_err(anyhow::Error::msg)?;
        sim.set_render(self.camera.is_some());
        let mut bag = BagWriter::create(path)?;
        let n = record(&mut sim, &mut bag, self.duration_s, true, &mut |_| {})?;
        bag.finish()?;
        Ok(n)
    }
}
