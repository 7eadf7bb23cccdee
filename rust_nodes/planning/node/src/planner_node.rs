//! planner_node: the global planner of the UGV. Subscribes /map/costmap and /map/updates
//! (mapper_node), /ugv/odometry (tracker_node), goals on /move_base_simple/goal (rviz's 2D Nav
//! Goal) and /ugv/goal (geometry_msgs/PoseStamped in odom). Plans with OMPL's RRT* in the
//! Reeds-Shepp state space (planner.planning_time_s) and publishes /ugv/global_path
//! (nav_msgs/Path, latched); when an update touches the rest of the path and blocks it, or
//! raises its cost ahead by planner.rising_replan_cost, it re-plans at once from the UGV's pose
//! (planner.replanning_time_s) and logs the latency from the update's arrival to the new path;
//! where the UGV reaches a cusp with its heading off the path's (planner.cusp_reconnect_rad),
//! the stretch after the cusp is re-connected from its pose by a one-way (Dubins) curve.
//!
//! Parameters: config/planner.yaml (every field with its default).
use rosrust::{ros_info, ros_info_throttle, ros_warn, ros_warn_throttle};
use snow_msgs::msg::geometry_msgs::PoseStamped;
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry, Path};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_plan_node::{OdomEvent, PlannerNode, PlannerParams, RetryTaken};
use std::sync::{Arc, Mutex};
use std::time::Instant;

fn main() {
    snow_msgs::init_logging();
    rosrust::init("planner");
    let params: PlannerParams = snow_msgs::node_params("config/planner.yaml");
    let node = Arc::new(Mutex::new(PlannerNode::new(params.clone())));
    let mut path_pub = rosrust::publish::<Path>("/ugv/global_path", 1).unwrap();
    path_pub.set_latching(true);
    let path_pub = Arc::new(path_pub);
    let n1 = node.clone();
    let _c = rosrust::subscribe("/map/costmap", 1, move |m: OccupancyGrid| {
        if let Err(e) = n1.lock().unwrap().on_costmap(&m) {
            snow_msgs::log::warn("planner: costmap", format!("planner: costmap: {e}"));
        }
    })
    .unwrap();
    let (n2, p2) = (node.clone(), path_pub.clone());
    let _u = rosrust::subscribe("/map/updates", 20, move |m: MapUpdate| {
        let t0 = Instant::now();
        let mut n = n2.lock().unwrap();
        match n.on_update(&m) {
            Ok(Some(out)) => match out.result {
                Ok(r) if r.exact => {
                    let _ = p2.send(n.path());
                    if let Some(rp) = out.repair {
                        ros_info!(
                            "planner: the map blocked the path {:.1} m ahead: the {:.1} m round the block re-planned ({:.1} m) in {:.0} ms after the update (planner {:.0} ms){}",
                            rp.block_ahead_m,
                            rp.replaced_m,
                            rp.length_m,
                            t0.elapsed().as_secs_f64() * 1e3,
                            r.solve_ms,
                            narrow(&r, &n)
                        );
                    } else {
                        let why = if out.trigger == snow_plan::Trigger::Rising { "snow rose on the path" } else { "the map blocked the path" };
                        ros_info!("planner: {why}: new path {:.1} m in {:.0} ms after the update (planner {:.0} ms){}", r.length_m, t0.elapsed().as_secs_f64() * 1e3, r.solve_ms, narrow(&r, &n));
                    }
                }
                Err(e) if out.trigger == snow_plan::Trigger::Rising => {
                    ros_info!("planner: snow rose on the path; {e}: the current one kept");
                }
                _ if out.trigger == snow_plan::Trigger::Rising => {
                    ros_info!("planner: snow rose on the path; no better path found in {} s, the current one kept", n.params.planner.replanning_time_s);
                }
                Ok(_) if n.planner.partial => {
                    // the UGV drives on to short of the block while the retries look for a way
                    let _ = p2.send(n.path());
                    let ahead = snow_plan::path_length(&n.planner.path[n.planner.progress.min(n.planner.path.len() - 1)..]);
                    ros_warn!("planner: the map blocked the path and no new path was found in {} s; the clear {ahead:.1} m ahead kept, retrying every second", n.params.planner.replanning_time_s);
                }
                Ok(_) => {
                    // the old path is blocked: an empty one stops the controller until a retry finds one
                    let _ = p2.send(n.path());
                    ros_warn!("planner: the map blocked the path and no new path was found in {} s; retrying every second", n.params.planner.replanning_time_s);
                }
                Err(e) => {
                    let _ = p2.send(n.path());
                    ros_warn!("planner: re-plan failed: {e}; retrying every second");
                }
            },
            Ok(None) => {}
            Err(e) => {
                snow_msgs::log::warn("planner: map update", format!("planner: map update ignored: {e}"));
            }
        }
    })
    .unwrap();
    let (n3, p3) = (node.clone(), path_pub.clone());
    let _o = rosrust::subscribe("/ugv/odometry", 5, move |m: Odometry| {
        let mut n = n3.lock().unwrap();
        match n.on_odometry(&m) {
            Ok(Some(OdomEvent::OffPath(off, out))) => {
                let _ = p3.send(n.path());
                match out.result {
                    Ok(r) if r.exact => {
                        ros_info!("planner: the UGV is {off:.1} m off its path: new path {:.1} m from it ({:.0} ms){}", r.length_m, r.solve_ms, narrow(&r, &n));
                    }
                    _ => {
                        ros_warn!("planner: the UGV is {off:.1} m off its path and no new path was found; retrying every second");
                    }
                }
            }
            Ok(Some(OdomEvent::Cusp(r))) => match r.length_m {
                Some(l) => {
                    let _ = p3.send(n.path());
                    ros_info!("planner: at a cusp {:.2} rad / {:.2} m off the path: the next {:.1} m re-connected from the UGV ({l:.1} m)", r.heading_err, r.offset_m, r.replaced_m);
                }
                None => {
                    ros_info!("planner: at a cusp {:.2} rad / {:.2} m off the path: no clear re-connection, the path kept", r.heading_err, r.offset_m);
                }
            },
            Ok(None) => {}
            Err(e) => {
                snow_msgs::log::warn("planner: odometry", format!("planner: {e}"));
            }
        }
    })
    .unwrap();
    let goal_cb = |node: Arc<Mutex<PlannerNode>>, pub_: Arc<rosrust::Publisher<Path>>| {
        move |g: PoseStamped| {
            let mut n = node.lock().unwrap();
            if n.retrying(&g) {
                ros_info_throttle!(10.0, "planner: goal ({:.1}, {:.1}) again: no path yet, the retries go on (next for {} s)", g.pose.position.x, g.pose.position.y, n.planner.retry_time_s());
                return;
            }
            match n.on_goal(&g) {
                Ok(out) => match out.result {
                    Ok(r) if r.exact => {
                        let _ = pub_.send(n.path());
                        ros_info!("planner: goal ({:.1}, {:.1}): path {:.1} m, cost {:.1}, {:.0} ms{}", g.pose.position.x, g.pose.position.y, r.length_m, r.cost, r.solve_ms, narrow(&r, &n));
                    }
                    Ok(_) => {
                        ros_warn!("planner: no path to ({:.1}, {:.1}) in {} s", g.pose.position.x, g.pose.position.y, n.params.planner.planning_time_s);
                    }
                    Err(e) => {
                        snow_msgs::log::error("planner: plan", format!("planner: {e}"));
                    }
                },
                Err(e) => {
                    snow_msgs::log::error("planner: goal", format!("planner: {e}"));
                }
            }
        }
    };
    let _g1 = rosrust::subscribe("/move_base_simple/goal", 1, goal_cb(node.clone(), path_pub.clone())).unwrap();
    let _g2 = rosrust::subscribe("/ugv/goal", 1, goal_cb(node.clone(), path_pub.clone())).unwrap();
    ros_info!("planner: Reeds-Shepp radius {} m, RRT* {} s ({} s to re-plan), listening", params.planner.turning_radius_m, params.planner.planning_time_s, params.planner.replanning_time_s);
    // a goal without a path (a re-plan failed): try again every second (wall time: a sim clock
    // that has stopped must not keep the node from shutting down; in slices, so that a stop is
    // seen at once)
    let mut again = false;
    while rosrust::is_ok() {
        if !std::mem::take(&mut again) {
            for _ in 0..20 {
                if !rosrust::is_ok() {
                    break;
                }
                std::thread::sleep(std::time::Duration::from_millis(50));
            }
        }
        // plan on a copy, so that map updates are not held up for the planning time
        let Some((mut planner, cost, grid, from)) = node.lock().unwrap().retry_request() else { continue };
        let t_used = planner.retry_time_s();
        let Some(out) = planner.retry(&snow_plan::Costmap { grid, data: &cost }, from) else { continue };
        match out.result {
            Ok(r) if r.exact => {
                let mut n = node.lock().unwrap();
                match n.retry_finish(planner) {
                    RetryTaken::Taken => {
                        let _ = path_pub.send(n.path());
                        ros_info!("planner: retry: new path {:.1} m ({:.0} ms){}", r.length_m, r.solve_ms, narrow(&r, &n));
                    }
                    RetryTaken::BlockedMeanwhile => {
                        ros_info!("planner: retry: the path found ({:.1} m) was blocked by a map update meanwhile; again at once", r.length_m);
                        again = true;
                    }
                    RetryTaken::Superseded => {}
                }
            }
            Err(e) => {
                node.lock().unwrap().retry_failed(&planner);
                ros_warn_throttle!(5.0, "planner: retry failed: {e}");
            }
            Ok(_) => {
                let t = planner.retry_time_s();
                node.lock().unwrap().retry_failed(&planner);
                ros_warn_throttle!(10.0, "planner: retry: no path from ({:.1}, {:.1}) in {} s; the UGV stands, retrying every second, next for {t} s", from[0], from[1], t_used);
            }
        }
    }
}

/// A note for a path's log line where it goes through the clearance (cells dear for being near a collision cell).
fn narrow(r: &snow_plan::ompl::PlanResult, n: &PlannerNode) -> &'static str {
    if n.params.planner.plan_clearance_m > 0.0 && r.clearance_m <= 0.0 {
        ", through the clearance"
    } else {
        ""
    }
}
