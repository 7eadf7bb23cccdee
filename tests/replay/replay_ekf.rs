//! Rosbag replay through ekf_node (robot_localization's bag tests are the model): the IMU+GPS
//! fixture bag played with --clock under a private roscore, /uav/odometry/filtered recorded and
//! compared with (a) the bag's ground truth and (b) the golden run of the same filter library
//! over the same messages offline. Tolerances from run-to-run spread: see TOL_* below.
use snow_ekf::navsat::NavSatConfig;
use snow_ekf::EkfConfig;
use snow_ekf_node::uav::Localiser;
use snow_msgs::msg::{nav_msgs::Odometry, sensor_msgs, tf2_msgs::TFMessage};
use snow_nav_tests::{fixture, read_messages, read_topic, repo_root, Ros};
use std::time::Duration;

/// Node vs offline golden position, final and anywhere (m). Three runs of this test differed
/// from the golden run by at most 4e-4 m (max) and 0 (final); the tolerance leaves room for a message arriving
/// outside the re-order window on a loaded machine.
const TOL_GOLDEN_FINAL: f64 = 0.05;
const TOL_GOLDEN_MAX: f64 = 0.15;
/// Against ground truth after a 5 s warm-up: the node may not do worse than the golden run at
/// the truth's own stamps by more than this (the node's estimates fall at other instants).
const TOL_TRUTH_OVER_GOLDEN: f64 = 0.1;
/// And the golden run itself on this flight (0.42 m horizontal, 0.71 m vertical when written).
const MAX_GOLDEN_H: f64 = 0.6;
const MAX_GOLDEN_V: f64 = 0.9;

fn golden(bag: &std::path::Path) -> Vec<(f64, nalgebra::Vector3<f64>)> {
    let mut f = Localiser::new(EkfConfig::uav(), NavSatConfig::uav());
    let mut out = Vec::new();
    for m in read_messages(bag, Some(&["/uav/imu/data", "/uav/gps/fix"])).unwrap() {
        if m.topic == "/uav/imu/data" {
            let _ = f.on_imu(&m.decode::<sensor_msgs::Imu>().unwrap());
        } else {
            let _ = f.on_fix(&m.decode::<sensor_msgs::NavSatFix>().unwrap());
        }
        f.process();
        if let Some(e) = f.estimate_at(f.time()) {
            out.push((f.time(), e.position));
        }
    }
    out
}

fn at(series: &[(f64, nalgebra::Vector3<f64>)], t: f64) -> Option<nalgebra::Vector3<f64>> {
    let i = series.partition_point(|(s, _)| *s < t - 1e-6);
    series.get(i).filter(|(s, _)| (s - t).abs() < 0.011).map(|(_, p)| *p)
}

#[test]
fn imu_gps_bag_through_ekf_node() {
    let bag = fixture("imu_gps_40s.bag");
    let config = repo_root().join("config/ekf.yaml");
    let mut ros = Ros::start().unwrap();
    ros.set_param("/use_sim_time", "true").unwrap();
    // the IMU's mounting, as a user publishes it (the bag's IMU messages are in uav/imu_link)
    ros.node("imu_tf", "tf2_ros", "static_transform_publisher", &["0", "0", "0", "0", "0", "0", "uav/base_link", "uav/imu_link"]).unwrap();
    // navsat_transform_node and ekf_node as the mission starts them
    let node = ros.launch("ekf", "snow_nav", "ekf.launch", &[&format!("config:={}", config.display())]).unwrap();

    let out = ros.dir.join("ekf.bag");
    ros.record(&out, &["/uav/odometry/filtered", "/tf"]).unwrap();
    for (topic, node) in [("/uav/gps/fix", "/navsat"), ("/uav/odometry/gps", "/ekf"), ("/uav/imu/data", "/ekf")] {
        if let Err(e) = ros.wait_for(topic, false, Some(node), Duration::from_secs(60)) {
            panic!("{e}: {}", ros.log_tail("ekf"));
        }
    }
    ros.wait_for("/uav/odometry/filtered", true, None, Duration::from_secs(30)).unwrap();
    std::thread::sleep(Duration::from_secs(2));
    ros.play(&bag, &["-r", "2"]).unwrap();
    std::thread::sleep(Duration::from_secs(2));
    assert!(ros.is_running(node) && ros.node_pid("/ekf").is_some() && ros.node_pid("/navsat").is_some(), "a node exited: {}", ros.log_tail("ekf"));
    let rec = ros.record_pid();
    ros.stop(rec);

    let est: Vec<(u64, Odometry)> = read_topic(&out, "/uav/odometry/filtered").unwrap();
    let tf: Vec<(u64, TFMessage)> = read_topic(&out, "/tf").unwrap();
    let truth: Vec<(u64, Odometry)> = read_topic(&bag, "/sim/uav/odometry").unwrap();
    // 30 Hz of wall time with the bag at 2x: about 15 per second of bag time
    assert!(est.len() > 400, "only {} estimates in 40 s", est.len());
    assert!(!tf.is_empty() && tf[0].1.transforms[0].child_frame_id == "uav/base_link" && tf[0].1.transforms[0].header.frame_id == "odom");
    let e0 = &est[0].1;
    assert_eq!((e0.header.frame_id.as_str(), e0.child_frame_id.as_str()), ("odom", "uav/base_link"));
    assert!(est.iter().all(|(_, o)| o.pose.covariance.iter().all(|v| v.is_finite()) && o.pose.covariance[0] > 0.0));
    // stamps strictly increase
    assert!(est.windows(2).all(|w| w[1].1.header.stamp.seconds() > w[0].1.header.stamp.seconds()));

    let p = |o: &Odometry| nalgebra::Vector3::new(o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z);
    let gold = golden(&bag);
    let (mut max_gold, mut max_h, mut max_v, mut n_cmp) = (0.0f64, 0.0f64, 0.0f64, 0);
    let t0 = est[0].1.header.stamp.seconds();
    for (_, o) in &est {
        let t = o.header.stamp.seconds();
        if let Some(g) = at(&gold, t) {
            max_gold = max_gold.max((p(o) - g).norm());
        }
        if t - t0 < 5.0 {
            continue;
        }
        // truth is at 10 Hz: interpolate it linearly at the estimate's stamp
        let k = truth.partition_point(|(_, tr)| tr.header.stamp.seconds() <= t);
        if k > 0 && k < truth.len() {
            let (a, b) = (&truth[k - 1].1, &truth[k].1);
            let (ta, tb) = (a.header.stamp.seconds(), b.header.stamp.seconds());
            let w = (t - ta) / (tb - ta);
            let d = p(o) - (p(a) * (1.0 - w) + p(b) * w);
            max_h = max_h.max(d.x.hypot(d.y));
            max_v = max_v.max(d.z.abs());
            n_cmp += 1;
        }
    }
    let last = &est[est.len() - 1].1;
    let final_gold = (p(last) - gold[gold.len() - 1].1).norm();
    eprintln!("ekf_node replay: {} estimates, vs golden: final {final_gold:.4} m, max {max_gold:.4} m; vs truth ({n_cmp} points): max horizontal {max_h:.3} m, max vertical {max_v:.3} m", est.len());
    assert!(n_cmp > 300, "only {n_cmp} estimates compared with truth");
    assert!(final_gold < TOL_GOLDEN_FINAL, "final position {final_gold} m from the golden run");
    assert!(max_gold < TOL_GOLDEN_MAX, "{max_gold} m from the golden run");
    let (mut gh, mut gv) = (0.0f64, 0.0f64);
    for (_, tr) in &truth {
        let t = tr.header.stamp.seconds();
        if t - t0 < 5.0 {
            continue;
        }
        if let Some(g) = at(&gold, t) {
            let d = g - p(tr);
            gh = gh.max(d.x.hypot(d.y));
            gv = gv.max(d.z.abs());
        }
    }
    eprintln!("golden run vs truth: max horizontal {gh:.3} m, max vertical {gv:.3} m");
    assert!(gh < MAX_GOLDEN_H && gv < MAX_GOLDEN_V, "the filter got worse on this flight: {gh} m, {gv} m");
    assert!(max_h < gh + TOL_TRUTH_OVER_GOLDEN && max_v < gv + TOL_TRUTH_OVER_GOLDEN, "node vs truth: {max_h} m horizontal, {max_v} m vertical");
}
