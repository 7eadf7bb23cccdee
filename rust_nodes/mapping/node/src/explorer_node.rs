//! explorer_node: frontier exploration for the UAV (as explore_lite). Subscribes
//! /map/semantic_grid and /map/updates (mapper_node) and the UAV's `odometry`
//! (/uav/odometry/filtered); at ~node/explore_rate_hz publishes the goal of the cheapest
//! frontier cluster on /uav/setpoint (geometry_msgs/PoseStamped, at the altitude the UAV had when
//! exploration started), the frontiers on /explore/frontiers (visualization_msgs/Marker) and
//! /explore/done (std_msgs/Bool, latched: true once no frontier is left in ~explore/area).
//! A target on /explore/target (geometry_msgs/PoseStamped in odom) turns on directed
//! exploration: frontiers towards it, along the mapped road, come first (snow_map::frontier).
//!
//! Parameters: config/mapper.yaml's `explore` and `node` sections (the same file as mapper_node).
use rosrust::{ros_info, ros_warn_throttle};
use snow_map::NodeConfig;
use snow_map_node::explore::ExplorerNode;
use snow_msgs::msg::geometry_msgs::PoseStamped;
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_msgs::msg::std_msgs::Bool;
use snow_msgs::msg::visualization_msgs::Marker;
use std::sync::{Arc, Mutex};

fn main() {
    snow_msgs::init_logging();
    rosrust::init("explorer");
    let cfg: NodeConfig = snow_msgs::node_params("config/mapper.yaml");
    let node = Arc::new(Mutex::new(ExplorerNode::new(cfg.explore.clone(), &cfg.node.odom_frame)));
    let sp_pub = rosrust::publish::<PoseStamped>("/uav/setpoint", 2).unwrap();
    let mk_pub = rosrust::publish::<Marker>("/explore/frontiers", 1).unwrap();
    let mut done_pub = rosrust::publish::<Bool>("/explore/done", 1).unwrap();
    done_pub.set_latching(true);
    let n1 = node.clone();
    let _g = rosrust::subscribe("/map/semantic_grid", 1, move |m: OccupancyGrid| {
        if let Err(e) = n1.lock().unwrap().on_grid(&m) {
            ros_warn_throttle!(5.0, "explorer: semantic grid ignored: {e}");
        }
    })
    .unwrap();
    let n2 = node.clone();
    let _u = rosrust::subscribe("/map/updates", 20, move |m: MapUpdate| {
        if let Err(e) = n2.lock().unwrap().on_update(&m) {
            ros_warn_throttle!(5.0, "explorer: map update ignored: {e}");
        }
    })
    .unwrap();
    let n3 = node.clone();
    let _o = rosrust::subscribe("odometry", 5, move |m: Odometry| {
        if let Err(e) = n3.lock().unwrap().on_odometry(&m) {
            ros_warn_throttle!(5.0, "explorer: {e}");
        }
    })
    .unwrap();
    let n4 = node.clone();
    let _t = rosrust::subscribe("/explore/target", 1, move |m: PoseStamped| {
        match n4.lock().unwrap().on_target(&m) {
            Ok(()) => {
                ros_info!("explorer: directed to ({:.1}, {:.1})", m.pose.position.x, m.pose.position.y);
            }
            Err(e) => {
                ros_warn_throttle!(5.0, "explorer: {e}");
            }
        }
    })
    .unwrap();
    ros_info!("explorer: area {:?}, min frontier {} cells", cfg.explore.area, cfg.explore.min_frontier_size);
    let _ = done_pub.send(Bool { data: false });
    let mut done = false;
    let mut rate = snow_msgs::rate::Rate::new(cfg.node.explore_rate_hz.max(0.1));
    while rosrust::is_ok() {
        let now = rosrust::now();
        let mut n = node.lock().unwrap();
        let sp = n.step(now.seconds(), now);
        if let Some(sp) = sp {
            let _ = sp_pub.send(sp);
        }
        if n.explorer.done != done {
            done = n.explorer.done;
            let _ = done_pub.send(Bool { data: done });
            if done {
                ros_info!("explorer: no frontier left: exploration done ({} goals blacklisted)", n.explorer.blacklist.len());
            }
        }
        if mk_pub.subscriber_count() > 0 {
            let _ = mk_pub.send(n.markers(now));
        }
        drop(n);
        rate.sleep();
    }
}
