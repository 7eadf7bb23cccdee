//! Rosbag replay through the mapping chain, launched as a user would (static_tf.launch,
//! ekf.launch, segmentation.launch, mapper.launch without the explorer) under a private
//! roscore: the survey fixture (the UAV flies the road, a drift forms on it ahead, RGB-D
//! 160x120 at 1 Hz, IMU, GPS) played with --clock. The grid the mapper publishes (the last full
//! /map/semantic_grid with the /map/updates after it, as a consumer mirrors it) is scored against
//! the simulator's ground truth of the same seed: road IoU over the cells observed, the drift's
//! cells found. The OctoMap written on shutdown is read by Debian's octomap-tools (bt2vrml).
//! Bad input must not stop the node.
use snow_common::GridSpec;
use snow_msgs::grid::GridMirror;
use snow_msgs::msg::nav_msgs::OccupancyGrid;
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_nav_tests::{fixture, read_topic, Ros, BAD_IMAGE_ENCODING};
use snow_sim::scenario::{ScenarioConfig, Sim};
use std::time::Duration;

/// Road IoU over the observed cells: U-Net masks of 160x120 frames, EKF poses; measured 0.816
/// when written (see the eprintln; the EKF node sees the bag in real time, so runs differ).
const MIN_ROAD_IOU: f64 = 0.72;
/// Fraction of the forming drift's cells (deeper than 0.45 m at the end) marked drift or
/// obstacle: 129 of 131 when written.
const MIN_DRIFT_FOUND: f64 = 0.8;

#[test]
fn survey_bag_through_the_mapper() {
    let mut ros = Ros::start().unwrap();
    ros.set_param("/use_sim_time", "true").unwrap();
    let bt = ros.dir.join("map.bt");
    let bt_arg = format!("save_path:={}", bt.display());
    let _tf = ros.launch("static_tf", "snow_nav", "static_tf.launch", &[]).unwrap();
    let _ekf = ros.launch("ekf", "snow_nav", "ekf.launch", &[]).unwrap();
    let _seg = ros.launch("segmentation", "snow_nav", "segmentation.launch", &["threads:=1"]).unwrap();
    let node = ros.launch("mapper", "snow_nav", "mapper.launch", &["explore:=false", &bt_arg]).unwrap();
    let out = ros.dir.join("out.bag");
    ros.record(&out, &["/map/semantic_grid", "/map/costmap", "/map/updates"]).unwrap();
    ros.wait_for("/uav/camera/depth/image_raw", false, Some("/mapper"), Duration::from_secs(60)).unwrap();
    ros.wait_for("/uav/road_mask", true, Some("/mapper"), Duration::from_secs(60)).unwrap();
    ros.wait_for("/map/updates", true, None, Duration::from_secs(30)).unwrap();
    std::thread::sleep(Duration::from_secs(2));
    let bag = fixture("survey_14s.bag");
    ros.play(&bag, &[]).unwrap();
    // let the last frames through, a grid update and a full grid go out (every 5 s)
    std::thread::sleep(Duration::from_secs(7));
    // bad input after the bag (stamped 1 s after its end: data far from the clock is dropped for
    // its stamp): a depth image in the wrong encoding, one stamped zero
    ros.publish_once("/uav/camera/depth/image_raw", "sensor_msgs/Image", &BAD_IMAGE_ENCODING.replace("secs: 1,", "secs: 16,")).unwrap();
    ros.publish_once("/uav/road_mask", "sensor_msgs/Image", &BAD_IMAGE_ENCODING.replace("secs: 1,", "secs: 16,").replace("'mono16'", "'mono8'").replace("step: 4", "step: 2").replace("[0,0,0,0,0,0,0,0]", "[0,0,0,0]")).unwrap();
    std::thread::sleep(Duration::from_millis(800));
    assert!(ros.is_running(node), "mapper_node exited: {}", ros.log_tail("mapper"));
    let log = ros.log_tail("mapper");
    assert!(log.contains("depth image: unsupported encoding 'mono16'"), "no clear error for the bad depth encoding:\n{log}");
    let rec = ros.record_pid();
    ros.stop(rec);
    ros.stop(node);
    let log = ros.log_tail("mapper");
    assert!(log.contains("OctoMap written to"), "no .bt written on shutdown:\n{log}");

    // the consumer's view: the last full grid, then the updates after it
    let grids: Vec<(u64, OccupancyGrid)> = read_topic(&out, "/map/semantic_grid").unwrap();
    let costs: Vec<(u64, OccupancyGrid)> = read_topic(&out, "/map/costmap").unwrap();
    let updates: Vec<(u64, MapUpdate)> = read_topic(&out, "/map/updates").unwrap();
    assert!(!grids.is_empty() && !costs.is_empty() && !updates.is_empty(), "grids {}, costmaps {}, updates {}", grids.len(), costs.len(), updates.len());
    // the first full grid brought up to date by the updates equals the last full grid
    let (t_first, first) = &grids[0];
    let (t_last, last) = grids.last().unwrap();
    let mut mirror = GridMirror::default();
    mirror.full(first, true).unwrap();
    mirror.full(&costs[0].1, false).unwrap();
    let mut applied = 0;
    for (t, u) in &updates {
        if t > t_first && t <= t_last {
            applied += mirror.update(u).unwrap();
        }
    }
    let differ = mirror.semantic.iter().zip(&last.data).filter(|(a, b)| a != b).count();
    eprintln!("{} full grids; {applied} cells updated between the first and the last; {differ} cells differ", grids.len());
    assert!(grids.len() >= 2 && applied > 0, "the run should span two full grids with updates between");
    assert!(differ * 1000 <= last.data.len(), "first grid + updates != last grid in {differ} cells");
    mirror.full(last, true).unwrap();
    mirror.full(&costs.last().unwrap().1, false).unwrap();
    let spec: GridSpec = mirror.spec.unwrap();
    assert_eq!(last.header.frame_id, "odom");

    // ground truth of the same seed and scenario, at the bag's end
    let sim = Sim::new(24, ScenarioConfig::named("survey").unwrap()).unwrap();
    let mut world = sim.world;
    world.set_time(14.0);
    let (mut inter, mut uni, mut observed) = (0usize, 0usize, 0usize);
    let (mut drift_n, mut drift_found) = (0usize, 0usize);
    for k in 0..spec.len() {
        let s = mirror.semantic[k];
        if s < 0 {
            continue;
        }
        observed += 1;
        let (x, y) = spec.center_of(k);
        let road = world.is_road(x, y);
        inter += (s == 0 && road) as usize;
        uni += (s == 0 || road) as usize;
        if world.drift_depth(x, y) > 0.45 {
            drift_n += 1;
            drift_found += (s == 70 || s == 100) as usize;
            // the costmap stops the UGV there
            assert!(mirror.cost[k] >= 90 || mirror.cost[k] < 0 || world.drift_depth(x, y) < 0.5, "drift cell ({x:.1}, {y:.1}) costs {}", mirror.cost[k]);
        }
    }
    let iou = inter as f64 / uni.max(1) as f64;
    let found = drift_found as f64 / drift_n.max(1) as f64;
    eprintln!("mapper on the replayed bag: {observed} cells observed, road IoU {iou:.3}, drift cells found {drift_found} of {drift_n} ({found:.2}); {} updates", updates.len());
    assert!(observed > 10_000, "only {observed} cells observed");
    assert!(iou >= MIN_ROAD_IOU, "road IoU {iou:.3}");
    assert!(drift_n > 50, "the fixture should see the forming drift ({drift_n} drift cells)");
    assert!(found >= MIN_DRIFT_FOUND, "drift cells found {found:.2}");

    // the .bt file: Debian's octomap-tools read it (bt2vrml writes one box per occupied voxel)
    let tree = snow_map::octree::OcTree::read_bt(&bt).unwrap();
    let occupied = tree.leaves(true).len();
    let msg = ros.run("bt2vrml", &[bt.to_str().unwrap()], Duration::from_secs(60)).unwrap();
    let wrl = std::fs::read_to_string(format!("{}.wrl", bt.display())).unwrap_or_else(|e| panic!("bt2vrml wrote nothing ({e}): {msg}"));
    let boxes = wrl.matches("Box").count();
    eprintln!("octomap-tools bt2vrml: {boxes} boxes; our reader: {occupied} occupied leaves");
    assert!(occupied > 1000);
    assert_eq!(boxes, occupied, "bt2vrml and the mapper disagree on the file");
}
