//! launch/uav_hardware.launch as a user with a MAVROS drone and a RealSense brings it up: the
//! drivers' topic names (its defaults), the sensors' frames and mountings by args, the datum by
//! arg; the survey fixture played with its topics renamed to the drivers' (`rosbag play`'s
//! remapping). The whole UAV side must run on those names alone: the EKF's odometry follows the
//! flight, the road masks come, the map is made; no node reads the simulator's names; the
//! mission's setpoints reach MAVROS's setpoint topic; with `link_connect` (two computers) the
//! UAV's link_bridge takes the link's channels (tests/replay/ugv_hardware.rs drives the UGV
//! through it). (Only the names: the messages stay the simulator's, 32FC1 depth at 160x120.)
use snow_msgs::msg::geometry_msgs::PoseStamped;
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry};
use snow_msgs::msg::sensor_msgs::Image;
use snow_nav_tests::{fixture, read_topic, Ros};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// The bag's topics and the drivers' names for them (the launch file's defaults).
const RENAMED: &[(&str, &str)] = &[
    ("/uav/imu/data", "/mavros/imu/data"),
    ("/uav/gps/fix", "/mavros/global_position/raw/fix"),
    ("/uav/camera/rgb/image_raw", "/camera/color/image_raw"),
    ("/uav/camera/depth/image_raw", "/camera/aligned_depth_to_color/image_raw"),
    ("/uav/camera/rgb/camera_info", "/camera/color/camera_info"),
];

/// The EKF's last position against the bag's truth (m): ekf.launch's replay test finds 0.4 m
/// horizontal on its flight; this one is 14 s from a standing start.
const MAX_FINAL_ERROR_M: f64 = 1.5;

#[test]
fn the_uav_stack_runs_on_the_drivers_topic_names_by_launch_arguments_alone() {
    let mut ros = Ros::start().unwrap();
    ros.set_param("/use_sim_time", "true").unwrap();
    // the bag's frames: its IMU's, its camera's (and no driver to publish the optical frame); a
    // UGV bridge that is not there yet (the UAV's keeps trying)
    let link = format!("link_connect:=[tcp/127.0.0.1:{}]", snow_msgs::roscore::free_port());
    let node = ros
        .launch(
            "uav",
            "snow_nav",
            "uav_hardware.launch",
            &["datum:=[46.55, 8.05, 0.0, 2400.0]", "imu_frame:=uav/imu_link", "camera_frame:=uav/camera_link", "camera_optical_frame:=uav/camera_optical", "model_threads:=1", &link],
        )
        .unwrap();
    let out = ros.dir.join("out.bag");
    ros.record(&out, &["/uav/odometry/filtered", "/uav/road_mask", "/map/costmap"]).unwrap();
    for (topic, node) in [
        ("/mavros/imu/data", "/ekf"),
        ("/mavros/global_position/raw/fix", "/navsat"),
        ("/camera/color/image_raw", "/segmentation"),
        ("/camera/color/image_raw", "/tracker"),
        ("/camera/aligned_depth_to_color/image_raw", "/mapper"),
        ("/camera/color/camera_info", "/mapper"),
        ("/ugv/local_trajectory", "/link_bridge"),
        ("/ugv/odometry", "/link_bridge"),
    ] {
        if let Err(e) = ros.wait_for(topic, false, Some(node), Duration::from_secs(60)) {
            panic!("{node} does not read {topic}: {e}\n{}", ros.log_tail("uav"));
        }
    }
    // nothing reads the simulator's names
    let state = ros.xmlrpc("getSystemState", &["/uav_hardware_test"]).unwrap();
    for (sim, _) in RENAMED {
        assert!(!state.contains(&format!(">{sim}<")), "something uses {sim}: {state}");
    }
    ros.join_as("uav_hardware_test");
    let relayed: Arc<Mutex<Vec<PoseStamped>>> = Default::default();
    let r = relayed.clone();
    let _sp = rosrust::subscribe("/mavros/setpoint_position/local", 10, move |m: PoseStamped| r.lock().unwrap().push(m)).unwrap();
    std::thread::sleep(Duration::from_secs(2));
    let mut args: Vec<String> = vec!["--topics".into()];
    args.extend(RENAMED.iter().map(|(a, _)| a.to_string()));
    args.extend(RENAMED.iter().map(|(a, b)| format!("{a}:={b}")));
    let args: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    ros.play(&fixture("survey_14s.bag"), &args).unwrap();
    std::thread::sleep(Duration::from_secs(3));
    assert!(ros.is_running(node), "the stack exited: {}", ros.log_tail("uav"));
    let rec = ros.record_pid();
    ros.stop(rec);

    let odom: Vec<(u64, Odometry)> = read_topic(&out, "/uav/odometry/filtered").unwrap();
    let masks: Vec<(u64, Image)> = read_topic(&out, "/uav/road_mask").unwrap();
    let costs: Vec<(u64, OccupancyGrid)> = read_topic(&out, "/map/costmap").unwrap();
    assert!(odom.len() > 100, "EKF odometry: {} messages", odom.len());
    assert!(masks.len() >= 10, "road masks: {} of the bag's 14 frames", masks.len());
    assert!(!costs.is_empty(), "no costmap");
    // the EKF followed the flight: its last estimate against the bag's truth at that stamp
    let truth: Vec<(u64, Odometry)> = read_topic(&fixture("survey_14s.bag"), "/sim/uav/odometry").unwrap();
    let last = &odom.last().unwrap().1;
    let t = last.header.stamp.nanos() as i64;
    let g = &truth.iter().min_by_key(|(_, o)| (o.header.stamp.nanos() as i64 - t).abs()).unwrap().1;
    let (p, q) = (&last.pose.pose.position, &g.pose.pose.position);
    let err = ((p.x - q.x).powi(2) + (p.y - q.y).powi(2) + (p.z - q.z).powi(2)).sqrt();
    assert!(err < MAX_FINAL_ERROR_M, "EKF {err:.2} m off the truth at the end ({:.1}, {:.1}, {:.1} vs {:.1}, {:.1}, {:.1})", p.x, p.y, p.z, q.x, q.y, q.z);
    // the mission's setpoints reach MAVROS's topic (the explorer's goals go out as the UAV
    // explores; without a goal the mission sends its own, here one of this test's)
    let mut sp = rosrust::publish::<PoseStamped>("/uav/setpoint", 2).unwrap();
    sp.set_latching(true);
    let mut m = PoseStamped::default();
    m.header.frame_id = "odom".into();
    (m.pose.position.x, m.pose.position.z, m.pose.orientation.w) = (12.5, 25.0, 1.0);
    for _ in 0..50 {
        let _ = sp.send(m.clone());
        std::thread::sleep(Duration::from_millis(100));
        if relayed.lock().unwrap().iter().any(|s| s.pose.position.x == 12.5) {
            break;
        }
    }
    assert!(relayed.lock().unwrap().iter().any(|s| s.pose.position.x == 12.5 && s.header.frame_id == "odom"), "no setpoint relayed to /mavros/setpoint_position/local");
    // the clock stopped with the bag: nodes sleeping on it must not outlive the harness
    let needle = format!("__log:={}/", ros.dir.display());
    drop(ros);
    let left: Vec<String> = std::fs::read_dir("/proc")
        .unwrap()
        .flatten()
        .filter_map(|e| std::fs::read(e.path().join("cmdline")).ok())
        .map(|c| String::from_utf8_lossy(&c).replace('\0', " "))
        .filter(|c| c.contains(&needle))
        .collect();
    assert!(left.is_empty(), "processes of this test left running: {left:?}");
}
