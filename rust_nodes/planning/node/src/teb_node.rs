//! teb_node: the UGV's local trajectory. Subscribes /ugv/global_path (planner_node),
//! /ugv/odometry, /map/costmap and /map/updates; at `rate_hz` optimises a timed elastic band
//! from the UGV over the next `window_m` of the path (snow_plan::teb) and publishes
//! /ugv/local_trajectory (nav_msgs/Path in odom, each pose stamped with the time the band plans
//! to be there). Near cusps and when backing up it passes the global path's piece on.
//!
//! Parameters: config/teb.yaml (every field with its default).
use rosrust::{ros_info, ros_info_throttle};
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry, Path};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_plan_node::local::{TebNode, TebParams};
use std::sync::{Arc, Mutex};
use std::time::Instant;

fn main() {
    snow_msgs::init_logging();
    rosrust::init("teb");
    let params: TebParams = snow_msgs::node_params("config/teb.yaml");
    let node = Arc::new(Mutex::new(TebNode::new(params.clone())));
    let traj_pub = rosrust::publish::<Path>("/ugv/local_trajectory", 2).unwrap();
    let n1 = node.clone();
    let _p = rosrust::subscribe("/ugv/global_path", 1, move |m: Path| {
        if let Err(e) = n1.lock().unwrap().on_path(&m) {
            snow_msgs::log::warn("teb: path", format!("teb: {e}"));
        }
    })
    .unwrap();
    let n2 = node.clone();
    let _o = rosrust::subscribe("/ugv/odometry", 5, move |m: Odometry| {
        if let Err(e) = n2.lock().unwrap().on_odometry(&m, snow_msgs::sync::now_ns()) {
            snow_msgs::log::warn("teb: odometry", format!("teb: {e}"));
        }
    })
    .unwrap();
    let n3 = node.clone();
    let _c = rosrust::subscribe("/map/costmap", 1, move |m: OccupancyGrid| {
        if let Err(e) = n3.lock().unwrap().on_costmap(&m) {
            snow_msgs::log::warn("teb: costmap", format!("teb: costmap: {e}"));
        }
    })
    .unwrap();
    let n4 = node.clone();
    let _u = rosrust::subscribe("/map/updates", 20, move |m: MapUpdate| {
        if let Err(e) = n4.lock().unwrap().on_update(&m) {
            snow_msgs::log::warn("teb: map update", format!("teb: map update ignored: {e}"));
        }
    })
    .unwrap();
    ros_info!("teb: {} m window at {} Hz", params.window_m, params.rate_hz);
    let mut rate = snow_msgs::rate::Rate::new(params.rate_hz.max(0.5));
    let (mut n_opt, mut ms_sum) = (0u64, 0.0);
    while rosrust::is_ok() {
        let t0 = Instant::now();
        let out = node.lock().unwrap().step(rosrust::now());
        if let Some((traj, stats)) = out {
            if stats.is_some() {
                n_opt += 1;
                ms_sum += t0.elapsed().as_secs_f64() * 1e3;
                ros_info_throttle!(30.0, "teb: {n_opt} optimisations, {:.2} ms mean", ms_sum / n_opt as f64);
            }
            let _ = traj_pub.send(traj);
        }
        rate.sleep();
    }
}
