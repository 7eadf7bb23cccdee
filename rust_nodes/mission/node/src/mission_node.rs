//! mission_node: the UAV's behaviour over a mission (snow_mission::behaviour): explore towards
//! the UGV's goal, return over the UGV, send the goal to the planner and escort the UGV there.
//!
//! Subscribes /uav/odometry/filtered (ekf_node), /ugv/odometry (tracker_node), /ugv/global_path
//! (planner_node), /map/semantic_grid + /map/updates (mapper_node) and /explore/setpoint
//! (explorer_node's setpoints, remapped there). Publishes /uav/setpoint (passing the explorer's
//! on while exploring), /explore/target (the goal, latched), /ugv/goal (geometry_msgs/PoseStamped)
//! and /mission/state (std_msgs/String, latched: explore, return, escort, done).
//!
//! The goal: /mission/goal (PoseStamped in odom, latched: the operator's, or sim_node's scenario
//! goal) with goal_from_topic, else behaviour.goal; nothing is flown before there is one.
//!
//! Parameters: config/mission.yaml (every field with its default).
use rosrust::{ros_info, ros_warn, ros_warn_throttle};
use snow_mission::{Behaviour, Phase};
use snow_mission_node::{goal_of, odom_pose2, odom_position, pose_stamped, MapView, MissionParams};
use snow_msgs::sync::now_ns;
use snow_msgs::valid::OdometryInput;
use snow_msgs::msg::geometry_msgs::PoseStamped;
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry, Path};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_msgs::msg::std_msgs::String as RosString;
use std::sync::{Arc, Mutex};

fn main() {
    snow_msgs::init_logging();
    rosrust::init("mission");
    let params: MissionParams = snow_msgs::node_params("config/mission.yaml");
    let frame = params.odom_frame.clone();
    let b = Arc::new(Mutex::new(Behaviour::new(params.behaviour.clone())));
    let map = Arc::new(Mutex::new(MapView::default()));
    let phase = Arc::new(Mutex::new(Phase::Explore));
    let sp_pub = Arc::new(rosrust::publish::<PoseStamped>("/uav/setpoint", 2).unwrap());
    let goal_pub = rosrust::publish::<PoseStamped>("/ugv/goal", 1).unwrap();
    let mut target_pub = rosrust::publish::<PoseStamped>("/explore/target", 1).unwrap();
    target_pub.set_latching(true);
    let mut state_pub = rosrust::publish::<RosString>("/mission/state", 1).unwrap();
    state_pub.set_latching(true);

    let (b1, in1) = (b.clone(), Mutex::new(OdometryInput::new(&frame)));
    let _u = rosrust::subscribe("/uav/odometry/filtered", 5, move |m: Odometry| match in1.lock().unwrap().check(&m, now_ns()).map(|_| odom_position(&m)) {
        Ok(p) => b1.lock().unwrap().on_uav(p),
        Err(e) => snow_msgs::log::warn("mission: UAV odometry", format!("mission: UAV {e}")),
    })
    .unwrap();
    let (b2, in2) = (b.clone(), Mutex::new(OdometryInput::new(&frame)));
    let _g = rosrust::subscribe("/ugv/odometry", 5, move |m: Odometry| match in2.lock().unwrap().check(&m, now_ns()).map(|_| odom_pose2(&m)) {
        Ok(p) => b2.lock().unwrap().on_ugv(p, rosrust::now().seconds()),
        Err(e) => snow_msgs::log::warn("mission: UGV odometry", format!("mission: UGV {e}")),
    })
    .unwrap();
    let (b3, f3) = (b.clone(), frame.clone());
    let _p = rosrust::subscribe("/ugv/global_path", 1, move |m: Path| {
        if m.header.frame_id != f3 {
            snow_msgs::log::warn("mission: path", format!("mission: path in frame '{}', not '{f3}': ignored", m.header.frame_id));
            return;
        }
        match snow_msgs::valid::path(&m).and_then(|_| snow_msgs::grid::path_poses(&m)) {
            Ok(p) => b3.lock().unwrap().on_path(p),
            Err(e) => snow_msgs::log::warn("mission: path", format!("mission: path ignored: {e}")),
        }
    })
    .unwrap();
    let (m1, f5) = (map.clone(), frame.clone());
    let _s = rosrust::subscribe("/map/semantic_grid", 1, move |g: OccupancyGrid| {
        if g.header.frame_id != f5 {
            snow_msgs::log::warn("mission: semantic grid", format!("mission: semantic grid in frame '{}', not '{f5}': ignored", g.header.frame_id));
        } else if let Err(e) = m1.lock().unwrap().on_grid(&g) {
            snow_msgs::log::warn("mission: semantic grid", format!("mission: semantic grid ignored: {e}"));
        }
    })
    .unwrap();
    let m2 = map.clone();
    let _m = rosrust::subscribe("/map/updates", 20, move |u: MapUpdate| {
        if let Err(e) = m2.lock().unwrap().on_update(&u) {
            snow_msgs::log::warn("mission: map update", format!("mission: map update ignored: {e}"));
        }
    })
    .unwrap();
    let goal = Arc::new(Mutex::new((!params.goal_from_topic).then_some(params.behaviour.goal)));
    let (gl, f4) = (goal.clone(), frame.clone());
    let _goal_sub = rosrust::subscribe("/mission/goal", 1, move |m: PoseStamped| match goal_of(&m, &f4) {
        Ok(g) => {
            ros_info!("mission: goal ({:.1}, {:.1}, yaw {:.2}) from /mission/goal", g[0], g[1], g[2]);
            *gl.lock().unwrap() = Some(g);
        }
        Err(e) => snow_msgs::log::warn("mission: goal", format!("mission: /mission/goal: {e}")),
    })
    .unwrap();
    let (ph, sp1) = (phase.clone(), sp_pub.clone());
    let f6 = frame.clone();
    let _e = rosrust::subscribe("/explore/setpoint", 2, move |m: PoseStamped| {
        if let Err(e) = goal_of(&m, &f6) {
            snow_msgs::log::warn("mission: explore setpoint", format!("mission: explorer's setpoint: {}", e.replacen("goal", "setpoint", 1)));
            return;
        }
        if *ph.lock().unwrap() == Phase::Explore {
            let _ = sp1.send(m);
        }
    })
    .unwrap();

    let mut rate = snow_msgs::rate::Rate::new(params.rate_hz.max(0.5));
    let mut target_sent: Option<[f64; 3]> = None;
    let mut done_at = None;
    while rosrust::is_ok() {
        let now = rosrust::now();
        let t = now.seconds();
        if t <= 0.0 {
            rate.sleep();
            continue;
        }
        let Some(g) = *goal.lock().unwrap() else {
            ros_warn_throttle!(10.0, "mission: waiting for a goal on /mission/goal");
            rate.sleep();
            continue;
        };
        if target_sent != Some(g) {
            b.lock().unwrap().cfg.goal = g;
            if target_pub.send(pose_stamped(g[0], g[1], 0.0, g[2], now, &frame)).is_ok() {
                target_sent = Some(g);
            }
        }
        let mut bh = b.lock().unwrap();
        if bh.phase == Phase::Explore {
            let m = map.lock().unwrap();
            let step = m.grid.spec.map_or(0.25, |s| s.resolution);
            bh.observe_goal_area(step, |x, y| m.known(x, y));
        }
        let a = bh.step(t);
        if let Some(p) = a.entered {
            *phase.lock().unwrap() = p;
            let _ = state_pub.send(RosString { data: p.name().into() });
            ros_info!("mission: {} at {:.1} s (goal area {:.0} % mapped)", p.name(), t, 100.0 * bh.goal_seen);
            if p == Phase::Done {
                done_at = Some(t);
            }
        }
        if a.send_goal {
            let _ = goal_pub.send(pose_stamped(g[0], g[1], 0.0, g[2], now, &frame));
            match a.stalled {
                Some(left) => {
                    ros_warn!("mission: the UGV made no progress along its path for {} s ({left:.1} m left): the goal sent again, to re-plan from where it stands", bh.cfg.stall_timeout_s);
                }
                None => {
                    ros_info!("mission: goal sent to the planner");
                }
            }
        }
        if let Some(s) = a.setpoint {
            let _ = sp_pub.send(pose_stamped(s[0], s[1], s[2], s[3], now, &frame));
        }
        drop(bh);
        if let Some(d) = done_at {
            if params.exit_after_done_s >= 0.0 && t - d >= params.exit_after_done_s {
                ros_info!("mission: done; exiting");
                break;
            }
        }
        rate.sleep();
    }
}
