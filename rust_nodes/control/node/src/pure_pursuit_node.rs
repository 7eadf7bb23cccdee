//! pure_pursuit_node: the UGV's controller. Subscribes the path (`path`, nav_msgs/Path in odom:
//! /ugv/global_path), /ugv/odometry, /ugv/tracking (std_msgs/Bool), /map/costmap and
//! /map/updates (slow down near obstacles) and, with node/need_link, /link/heartbeat
//! (std_msgs/Bool). At node/rate_hz publishes /ugv/cmd_vel (geometry_msgs/Twist): regulated pure
//! pursuit, or zero when the odometry, the path or the link is older than node/timeout_s, the
//! track is lost, or the goal is reached.
//!
//! Parameters: config/pure_pursuit.yaml (every field with its default).
use rosrust::{ros_info, ros_warn_throttle};
use snow_control_node::{ControllerNode, PursuitParams};
use snow_msgs::msg::geometry_msgs::Twist;
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry, Path};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_msgs::msg::std_msgs::Bool;
use std::sync::{Arc, Mutex};

fn now() -> f64 {
    rosrust::now().seconds()
}

fn main() {
    snow_msgs::init_logging();
    rosrust::init("pure_pursuit");
    let params: PursuitParams = snow_msgs::node_params("config/pure_pursuit.yaml");
    let node = Arc::new(Mutex::new(ControllerNode::new(params.clone())));
    let cmd_pub = rosrust::publish::<Twist>("/ugv/cmd_vel", 2).unwrap();
    let n1 = node.clone();
    let _p = rosrust::subscribe("path", 1, move |m: Path| {
        if let Err(e) = n1.lock().unwrap().on_path(&m, now()) {
            snow_msgs::log::warn("pure_pursuit: path", format!("pure_pursuit: {e}"));
        }
    })
    .unwrap();
    let n2 = node.clone();
    let _o = rosrust::subscribe("/ugv/odometry", 5, move |m: Odometry| {
        if let Err(e) = n2.lock().unwrap().on_odometry(&m, now()) {
            snow_msgs::log::warn("pure_pursuit: odometry", format!("pure_pursuit: {e}"));
        }
    })
    .unwrap();
    let n3 = node.clone();
    let _t = rosrust::subscribe("/ugv/tracking", 1, move |m: Bool| n3.lock().unwrap().on_tracking(m.data)).unwrap();
    let n4 = node.clone();
    let _l = rosrust::subscribe("/link/heartbeat", 5, move |_m: Bool| n4.lock().unwrap().on_link(now())).unwrap();
    let n5 = node.clone();
    let _c = rosrust::subscribe("/map/costmap", 1, move |m: OccupancyGrid| {
        if let Err(e) = n5.lock().unwrap().on_costmap(&m) {
            snow_msgs::log::warn("pure_pursuit: costmap", format!("pure_pursuit: costmap: {e}"));
        }
    })
    .unwrap();
    let n6 = node.clone();
    let _u = rosrust::subscribe("/map/updates", 20, move |m: MapUpdate| {
        if let Err(e) = n6.lock().unwrap().on_update(&m) {
            snow_msgs::log::warn("pure_pursuit: map update", format!("pure_pursuit: map update ignored: {e}"));
        }
    })
    .unwrap();
    ros_info!("pure_pursuit: {} Hz, watchdog {} s{}", params.node.rate_hz, params.node.timeout_s, if params.node.need_link { ", link required" } else { "" });
    let mut rate = snow_msgs::rate::Rate::new(params.node.rate_hz.max(1.0));
    let mut last_reason = None;
    let mut was_done = false;
    while rosrust::is_ok() {
        let (cmd, reason) = node.lock().unwrap().step(now());
        let _ = cmd_pub.send(cmd);
        if reason != last_reason {
            match reason {
                Some(r) => {
                    ros_warn_throttle!(1.0, "pure_pursuit: stopping the UGV: {r:?}");
                }
                None => {
                    ros_info!("pure_pursuit: driving");
                }
            }
            last_reason = reason;
        }
        let done = node.lock().unwrap().done;
        if done && !was_done {
            ros_info!("pure_pursuit: end of the path: stopped (the mission's goal only where the plan ends there)");
        }
        was_done = done;
        rate.sleep();
    }
}
