//! mapper_node: the semantic map from the UAV. Subscribes `depth` (32FC1 m or 16UC1 mm),
//! `mask` (the road mask, mono8, 255 = road; from segmentation_node), `camera_info`, /tf,
//! /tf_static and /ugv/odometry (the tracked UGV is left out of the map). Publishes
//! /map/semantic_grid and /map/costmap (nav_msgs/OccupancyGrid, latched, every
//! ~node/full_grid_period_s), /map/updates (snow_nav_msgs/MapUpdate: the changed cells, at
//! ~node/update_rate_hz) and /map/octomap_cloud (the occupied voxels coloured by label, when
//! subscribed). Writes the OctoMap as .bt to ~node/save_path on shutdown.
//! Only the newest depth-mask pair is processed when integration is slower than the camera.
//! Its work goes on /diagnostics once a second (frames integrated, dropped, skipped; mean ms;
//! the process's CPU).
//!
//! Parameters: config/mapper.yaml (every field with its default).
use rosrust::{ros_info, ros_info_throttle};
use snow_common::latest::Latest;
use snow_map::NodeConfig;
use snow_map_node::{Drop, MapperNode};
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry};
use snow_msgs::msg::sensor_msgs::{CameraInfo, Image, PointCloud2};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

fn log_drop(e: &Drop) {
    // rate-limited per kind, so that one kind cannot hide another
    match e {
        Drop::NoCameraInfo | Drop::Tf(_) | Drop::Stamp(snow_msgs::sync::StampError::OutOfOrder { .. }) => snow_msgs::log::warn(e.kind(), e),
        _ => snow_msgs::log::error(e.kind(), e),
    }
}

fn main() {
    snow_msgs::init_logging();
    rosrust::init("mapper");
    let cfg: NodeConfig = snow_msgs::node_params("config/mapper.yaml");
    let use_mask = cfg.node.use_mask;
    let node = match MapperNode::new(cfg.clone()) {
        Ok(n) => Arc::new(Mutex::new(n)),
        Err(e) => {
            rosrust::ros_fatal!("mapper: {e}");
            std::process::exit(2);
        }
    };
    let mut sem_pub = rosrust::publish::<OccupancyGrid>("/map/semantic_grid", 1).unwrap();
    sem_pub.set_latching(true);
    let mut cost_pub = rosrust::publish::<OccupancyGrid>("/map/costmap", 1).unwrap();
    cost_pub.set_latching(true);
    let upd_pub = rosrust::publish::<MapUpdate>("/map/updates", 20).unwrap();
    let cloud_pub = rosrust::publish::<PointCloud2>("/map/octomap_cloud", 1).unwrap();

    let inbox = Arc::new(Latest::<(Image, Option<Image>)>::new());
    let (n1, i1) = (node.clone(), inbox.clone());
    let _depth = rosrust::subscribe("depth", 2, move |m: Image| {
        if use_mask {
            if let Some((d, k)) = n1.lock().unwrap().push(m, false) {
                i1.put((d, Some(k)));
            }
        } else {
            i1.put((m, None));
        }
    })
    .unwrap();
    let (n2, i2) = (node.clone(), inbox.clone());
    let _mask = rosrust::subscribe("mask", 2, move |m: Image| {
        if use_mask {
            if let Some((d, k)) = n2.lock().unwrap().push(m, true) {
                i2.put((d, Some(k)));
            }
        }
    })
    .unwrap();
    let n3 = node.clone();
    let _info = rosrust::subscribe("camera_info", 1, move |m: CameraInfo| {
        if let Err(e) = n3.lock().unwrap().on_camera_info(&m) {
            log_drop(&e);
        }
    })
    .unwrap();
    let n4 = node.clone();
    let _ugv = rosrust::subscribe("/ugv/odometry", 5, move |m: Odometry| {
        let mut n = n4.lock().unwrap();
        n.set_clock(snow_msgs::sync::now_ns());
        if let Err(e) = n.on_ugv(&m) {
            snow_msgs::log::warn("mapper: UGV odometry", e);
        }
    })
    .unwrap();
    let tf_node = node.clone();
    let _tf = snow_msgs::subscribe_tf(move |m, is_static| tf_node.lock().unwrap().tf.add_message(m, is_static));
    ros_info!("mapper: OctoMap {} m, grid {} m over +-{} m, mask {}, listening", cfg.mapper.resolution, cfg.mapper.grid_resolution, cfg.mapper.grid_half_m, if use_mask { "on" } else { "off" });

    let s = &cfg.node;
    let upd_period = Duration::from_secs_f64(1.0 / s.update_rate_hz.max(0.1));
    let full_period = Duration::from_secs_f64(s.full_grid_period_s.max(0.5));
    let cloud_period = Duration::from_secs_f64(s.cloud_period_s.max(0.5));
    let (mut last_upd, mut last_full, mut last_cloud) = (Instant::now(), Instant::now() - full_period, Instant::now());
    let mut since_prune = 0u64;
    let mut stats = snow_msgs::diagnostics::WorkStats::advertised("mapper: depth frames");
    while rosrust::is_ok() {
        stats.publish_due();
        if let Some(((depth, mask), skipped)) = inbox.take(Duration::from_millis(50)) {
            stats.skipped += skipped;
            let mut n = node.lock().unwrap();
            // the EKF's TF may come a little after the image: wait briefly, lock released
            for _ in 0..10 {
                if n.camera_pose_ready(&depth.header) {
                    break;
                }
                drop(n);
                std::thread::sleep(Duration::from_millis(10));
                n = node.lock().unwrap();
            }
            let (forgotten, body) = (n.forgotten, n.forgotten_body);
            n.set_clock(snow_msgs::sync::now_ns());
            match n.process(&depth, mask.as_ref()) {
                Ok(st) => {
                    if n.forgotten > forgotten {
                        ros_info!("mapper: the UGV's track (re)started: {} raised cells round it forgotten (likely its body, mapped untracked)", n.forgotten - forgotten);
                    }
                    if n.forgotten_body > body {
                        ros_info!("mapper: {} raised cells right round the tracked UGV forgotten (its body, mapped by a frame whose track was off)", n.forgotten_body - body);
                    }
                    since_prune += 1;
                    stats.processed(st.ms);
                    ros_info_throttle!(30.0, "mapper: {} frames, {:.1} ms mean per frame, {} octree nodes", stats.processed, stats.mean_ms(), n.mapper.tree.size());
                }
                Err(e) => {
                    stats.dropped += 1;
                    log_drop(&e);
                }
            }
        }
        if last_upd.elapsed() >= upd_period {
            last_upd = Instant::now();
            let mut n = node.lock().unwrap();
            if let Some(u) = n.update() {
                let _ = upd_pub.send(u);
            }
            if last_full.elapsed() >= full_period && n.mapper.frames > 0 {
                last_full = Instant::now();
                let _ = sem_pub.send(n.semantic_grid());
                let _ = cost_pub.send(n.costmap());
            }
            if s.cloud_period_s > 0.0 && last_cloud.elapsed() >= cloud_period && cloud_pub.subscriber_count() > 0 {
                last_cloud = Instant::now();
                since_prune = 0;
                let c = n.cloud();
                let _ = cloud_pub.send(c);
            } else if since_prune >= 300 {
                since_prune = 0;
                n.maintain();
            }
        }
    }
    let mut n = node.lock().unwrap();
    if !cfg.node.save_path.is_empty() {
        match n.save(std::path::Path::new(&cfg.node.save_path)) {
            Ok(()) => eprintln!("mapper: OctoMap written to {}", cfg.node.save_path),
            Err(e) => eprintln!("mapper: {e}"),
        }
    }
}
