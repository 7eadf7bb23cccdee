//! sim_node: runs a snow_sim scenario and publishes the topics of DESIGN.md on sim time.
//!
//! Parameters (private, with defaults): ~seed 1, ~scenario "default", ~weather "clear",
//! ~config "" (YAML file overriding ScenarioConfig fields), ~rate 1.0 (sim seconds per wall
//! second; 0 = as fast as possible), ~duration 0 (s; 0 = the scenario's), ~camera_width,
//! ~camera_height, ~camera_rate (override the config), ~publish_truth true (the /sim/ topics),
//! ~exit_at_end false (exit when the duration is reached, ending a `required` launch).
//! Sets ~pace, [sim s, wall s] since its first step, once a wall second: the pace it has held
//! (`snow_nav mission` reports sim s / wall s as the real-time factor).
//! Subscribes /ugv/cmd_vel (Twist), /uav/setpoint (PoseStamped), /uav/waypoints (Path).
//! Publishes the scenario's goal for the UGV on /mission/goal (PoseStamped in odom, latched).
use nalgebra::Vector3;
use rosrust::{ros_err_throttle, ros_info, ros_warn};
use snow_msgs::msg::{geometry_msgs, nav_msgs, rosgraph_msgs, sensor_msgs, snow_nav_msgs};
use snow_sim::scenario::{ScenarioConfig, Sim};
use snow_sim_node::{point_ok, to_ros, topics, twist_ok, yaw_of, RosOut};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use snow_msgs::param;

enum Cmd {
    Vel(f64, f64),
    Setpoint(Vector3<f64>, Option<f64>),
    Waypoints(Vec<(Vector3<f64>, Option<f64>)>),
}

fn main() {
    snow_msgs::init_logging();
    rosrust::init("sim_node");
    let seed = param::<i64>("~seed").unwrap_or(1).max(0) as u64;
    let scenario = param::<String>("~scenario").unwrap_or_else(|| "default".into());
    let mut cfg = match ScenarioConfig::named(&scenario) {
        Ok(c) => c,
        Err(e) => {
            rosrust::ros_fatal!("{e}");
            std::process::exit(2);
        }
    };
    if let Some(path) = param::<String>("~config").filter(|p| !p.is_empty()) {
        match snow_common::config::load_yaml::<ScenarioConfig>(std::path::Path::new(&path)) {
            Ok(c) => cfg = c,
            Err(e) => {
                rosrust::ros_fatal!("cannot load ~config {path}: {e:#}");
                std::process::exit(2);
            }
        }
    }
    if let Some(w) = param::<String>("~weather") {
        cfg.weather = w;
    }
    if let Some(v) = param::<i32>("~camera_width") {
        cfg.camera.width = v.max(16) as u32;
    }
    if let Some(v) = param::<i32>("~camera_height") {
        cfg.camera.height = v.max(16) as u32;
    }
    if let Some(v) = param::<f64>("~camera_rate") {
        cfg.camera.rate_hz = v;
    }
    let duration = param::<f64>("~duration").filter(|d| *d > 0.0).unwrap_or(cfg.duration_s);
    let rate = param::<f64>("~rate").unwrap_or(1.0).max(0.0);
    let with_truth = param::<bool>("~publish_truth").unwrap_or(true);
    let exit_at_end = param::<bool>("~exit_at_end").unwrap_or(false);
    let mut sim = match Sim::new(seed, cfg) {
        Ok(s) => s,
        Err(e) => {
            rosrust::ros_fatal!("{e}");
            std::process::exit(2);
        }
    };
    ros_info!(
        "snow_sim: seed {seed}, scenario {scenario}, weather {}, {:.0} s at {}x real time; camera {}x{} @ {} Hz, IMU {} Hz, GPS {} Hz",
        sim.weather.name, duration, if rate > 0.0 { format!("{rate}") } else { "max".into() },
        sim.cfg.camera.width, sim.cfg.camera.height, sim.cfg.camera.rate_hz, sim.cfg.imu.rate_hz, sim.cfg.gps.rate_hz
    );

    let clock = rosrust::publish::<rosgraph_msgs::Clock>(topics::CLOCK, 10).unwrap();
    let pub_img = |t| rosrust::publish::<sensor_msgs::Image>(t, 4).unwrap();
    let pub_info = |t| rosrust::publish::<sensor_msgs::CameraInfo>(t, 4).unwrap();
    let (rgb, depth, mask) = (pub_img(topics::RGB), pub_img(topics::DEPTH), pub_img(topics::SIM_MASK));
    let (rgb_info, depth_info) = (pub_info(topics::RGB_INFO), pub_info(topics::DEPTH_INFO));
    let imu = rosrust::publish::<sensor_msgs::Imu>(topics::IMU, 200).unwrap();
    let gps = rosrust::publish::<sensor_msgs::NavSatFix>(topics::GPS, 20).unwrap();
    let uav_truth = rosrust::publish::<nav_msgs::Odometry>(topics::SIM_UAV, 100).unwrap();
    let ugv_truth = rosrust::publish::<nav_msgs::Odometry>(topics::SIM_UGV, 100).unwrap();
    let cam_pose = rosrust::publish::<geometry_msgs::PoseStamped>(topics::SIM_CAMERA_POSE, 10).unwrap();
    let status = rosrust::publish::<snow_nav_msgs::UgvStatus>(topics::SIM_UGV_STATUS, 100).unwrap();
    let mut drifts = rosrust::publish::<snow_nav_msgs::DriftArray>(topics::SIM_DRIFTS, 2).unwrap();
    drifts.set_latching(true);
    // the scenario's task for the UGV, as an operator would give it (not ground truth: the goal
    // is what the mission is asked to reach); in odom, which the sim's static map -> odom makes
    // equal to map
    let mut goal_pub = rosrust::publish::<geometry_msgs::PoseStamped>(topics::MISSION_GOAL, 1).unwrap();
    goal_pub.set_latching(true);
    let ([gx, gy], gyaw) = sim.goal;
    let goal_msg = geometry_msgs::PoseStamped {
        header: snow_msgs::header(snow_common::stamp::Stamp::from_secs(sim.cfg.time_offset_s), snow_common::frames::ODOM),
        pose: geometry_msgs::Pose {
            position: geometry_msgs::Point { x: gx, y: gy, z: sim.world.ground_height(gx, gy) },
            orientation: geometry_msgs::Quaternion { x: 0.0, y: 0.0, z: (gyaw / 2.0).sin(), w: (gyaw / 2.0).cos() },
        },
    };
    let _ = goal_pub.send(goal_msg);

    let (tx, rx) = mpsc::channel::<Cmd>();
    let t1 = tx.clone();
    let _s1 = rosrust::subscribe(topics::CMD_VEL, 10, move |m: geometry_msgs::Twist| {
        if let Some((v, w)) = twist_ok(&m) {
            let _ = t1.send(Cmd::Vel(v, w));
        } else {
            ros_err_throttle!(2.0, "dropping /ugv/cmd_vel with non-finite values ({}, {})", m.linear.x, m.angular.z);
        }
    })
    .unwrap();
    let t2 = tx.clone();
    let _s2 = rosrust::subscribe(topics::UAV_SETPOINT, 10, move |m: geometry_msgs::PoseStamped| {
        match point_ok(&m.pose.position) {
            Some(p) => {
                let _ = t2.send(Cmd::Setpoint(p, yaw_of(&m.pose.orientation)));
            }
            None => {
                ros_err_throttle!(2.0, "dropping /uav/setpoint with non-finite position");
            }
        }
    })
    .unwrap();
    let t3 = tx;
    let _s3 = rosrust::subscribe(topics::UAV_WAYPOINTS, 2, move |m: nav_msgs::Path| {
        let pts: Option<Vec<_>> = m.poses.iter().map(|p| point_ok(&p.pose.position).map(|v| (v, yaw_of(&p.pose.orientation)))).collect();
        match pts {
            Some(p) if !p.is_empty() => {
                let _ = t3.send(Cmd::Waypoints(p));
            }
            Some(_) => {
                ros_warn!("empty /uav/waypoints: keeping the current ones");
            }
            None => {
                ros_err_throttle!(2.0, "dropping /uav/waypoints with non-finite positions");
            }
        }
    })
    .unwrap();

    let wall0 = Instant::now();
    let mut finished = false;
    let pace = rosrust::param("~pace");
    let mut pace_at = wall0;
    while rosrust::is_ok() {
        if pace_at.elapsed() >= Duration::from_secs(1) && !finished {
            pace_at = Instant::now();
            if let Some(p) = &pace {
                if let Err(e) = p.set(&vec![sim.time(), wall0.elapsed().as_secs_f64()]) {
                    ros_err_throttle!(30.0, "cannot set ~pace: {e}");
                }
            }
        }
        for c in rx.try_iter() {
            let now = sim.time();
            match c {
                Cmd::Vel(v, w) => {
                    sim.ugv.command(v, w, now);
                }
                Cmd::Setpoint(p, yaw) => sim.uav_setpoint(p, yaw),
                Cmd::Waypoints(w) => sim.uav_waypoints(w),
            }
        }
        if sim.time() >= duration {
            if !finished {
                ros_info!("snow_sim: scenario finished at {:.1} s of sim time{}", sim.time(), if exit_at_end { "; exiting" } else { "; holding the clock" });
                finished = true;
                if let Some(p) = &pace {
                    let _ = p.set(&vec![sim.time(), wall0.elapsed().as_secs_f64()]);
                }
                if exit_at_end {
                    // let subscribers (rosbag record) drain the last messages
                    std::thread::sleep(Duration::from_secs(1));
                    break;
                }
            }
            std::thread::sleep(Duration::from_millis(50));
            continue;
        }
        let steps = sim.step();
        let t_now = sim.time() + sim.cfg.time_offset_s;
        let _ = clock.send(rosgraph_msgs::Clock { clock: snow_msgs::ros_time(snow_common::stamp::Stamp::from_secs(t_now)) });
        for s in &steps {
            for m in to_ros(&sim, s, with_truth) {
                let r = match m {
                    RosOut::Image(t, msg) if t == topics::RGB => rgb.send(msg),
                    RosOut::Image(t, msg) if t == topics::DEPTH => depth.send(msg),
                    RosOut::Image(_, msg) => mask.send(msg),
                    RosOut::CameraInfo(t, msg) if t == topics::RGB_INFO => rgb_info.send(msg),
                    RosOut::CameraInfo(_, msg) => depth_info.send(msg),
                    RosOut::Imu(msg) => imu.send(msg),
                    RosOut::Fix(msg) => gps.send(msg),
                    RosOut::Odom(t, msg) if t == topics::SIM_UAV => uav_truth.send(msg),
                    RosOut::Odom(_, msg) => ugv_truth.send(msg),
                    RosOut::Pose(_, msg) => cam_pose.send(msg),
                    RosOut::Drifts(msg) => drifts.send(msg),
                    RosOut::Status(msg) => status.send(msg),
                };
                if let Err(e) = r {
                    ros_err_throttle!(5.0, "publish failed: {e}");
                }
            }
        }
        if rate > 0.0 {
            let target = wall0 + Duration::from_secs_f64(sim.time() / rate);
            let now = Instant::now();
            if target > now {
                std::thread::sleep(target - now);
            }
        }
    }
}
