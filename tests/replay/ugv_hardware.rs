//! The UGV's controller as a robot's drive takes it: launch/ugv_hardware.launch (commands on
//! `/cmd_vel`, what most UGV drivers subscribe) with a config of the user's whose max speed is
//! lower, under a private roscore, fed by this process as the UAV side would feed it (the local
//! trajectory in odom, the tracked odometry, the track held). The commands must come on /cmd_vel, none on /ugv/cmd_vel,
//! forward along the path and no faster than the config's max speed. Then the same on two
//! computers: the UGV's master with the bridge (`link_listen`), the UAV's bridge on a master of
//! its own, the user/password as a real pair of robots would hold them.
use snow_msgs::msg::{geometry_msgs::Twist, nav_msgs::Odometry, std_msgs::Bool, std_msgs::Header};
use snow_nav_tests::Ros;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The user's config: config/pure_pursuit.yaml with these speeds (m/s).
const MAX_SPEED: f64 = 0.6;

#[test]
fn commands_go_to_the_remapped_cmd_vel_within_the_configured_max_speed() {
    let mut ros = Ros::start().unwrap();
    let dir = std::env::temp_dir().join(format!("snow_nav_cmd_vel_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let stock = std::fs::read_to_string(snow_nav_tests::repo_root().join("config/pure_pursuit.yaml")).unwrap();
    let mut cfg: serde_yaml::Value = serde_yaml::from_str(&stock).unwrap();
    cfg["pursuit"]["max_speed"] = MAX_SPEED.into();
    let file = dir.join("pure_pursuit.yaml");
    std::fs::write(&file, serde_yaml::to_string(&cfg).unwrap()).unwrap();
    let node = ros.launch("ugv", "snow_nav", "ugv_hardware.launch", &[&format!("config:={}", file.display())]).unwrap();
    ros.join_as("cmd_vel_test");
    let (got, stray): (Arc<Mutex<Vec<Twist>>>, Arc<Mutex<usize>>) = Default::default();
    let g = got.clone();
    let _c = rosrust::subscribe("/cmd_vel", 100, move |m: Twist| g.lock().unwrap().push(m)).unwrap();
    let s = stray.clone();
    let _u = rosrust::subscribe("/ugv/cmd_vel", 100, move |_m: Twist| *s.lock().unwrap() += 1).unwrap();
    let mut path_pub = rosrust::publish::<snow_msgs::msg::nav_msgs::Path>("/ugv/local_trajectory", 1).unwrap();
    path_pub.set_latching(true);
    let mut track_pub = rosrust::publish::<Bool>("/ugv/tracking", 1).unwrap();
    track_pub.set_latching(true);
    let odom_pub = rosrust::publish::<Odometry>("/ugv/odometry", 10).unwrap();
    let header = |frame: &str| Header { seq: 0, stamp: rosrust::now(), frame_id: frame.into() };
    let poses: Vec<[f64; 3]> = (0..=40).map(|i| [0.5 * i as f64, 0.0, 0.0]).collect();
    let start = Instant::now();
    // the node subscribes after it starts: publish until it has answered for 3 s
    while start.elapsed() < Duration::from_secs(20) {
        assert!(ros.is_running(node), "pure_pursuit_node died:\n{}", ros.log_tail("ugv"));
        let _ = path_pub.send(snow_msgs::grid::path_msg(&poses, header("odom")));
        let _ = track_pub.send(Bool { data: true });
        let mut o = Odometry { header: header("odom"), child_frame_id: "ugv/base_link".into(), ..Default::default() };
        o.pose.pose.orientation.w = 1.0;
        let _ = odom_pub.send(o);
        std::thread::sleep(Duration::from_millis(50));
        let n_moving = got.lock().unwrap().iter().filter(|t| t.linear.x > 0.05).count();
        if n_moving >= 30 {
            break;
        }
    }
    let cmds = got.lock().unwrap().clone();
    let moving: Vec<&Twist> = cmds.iter().filter(|t| t.linear.x > 0.05).collect();
    assert!(moving.len() >= 30, "forward commands on /cmd_vel: {} of {}", moving.len(), cmds.len());
    let fastest = cmds.iter().map(|t| t.linear.x.abs()).fold(0.0, f64::max);
    assert!(fastest <= MAX_SPEED + 1e-9, "{fastest} m/s above the config's max_speed {MAX_SPEED}");
    assert!(cmds.iter().all(|t| t.linear.x >= 0.0 && t.angular.z.abs() < 0.05), "straight ahead along the path");
    assert_eq!(*stray.lock().unwrap(), 0, "nothing on /ugv/cmd_vel once remapped");
    let _ = std::fs::remove_dir_all(&dir);
}

/// ugv_hardware.launch with `link_listen`: link_bridge (role ugv) on this master, the UAV's
/// bridge (link_bridge.launch role:=uav, as uav_hardware.launch's `link_connect` starts it) on a
/// second master, joined over loopback with user/password; the UAV side's trajectory, tracked
/// odometry and track reach pure pursuit across the link and its commands come on /cmd_vel.
#[test]
fn on_two_masters_through_the_link_commands_go_to_cmd_vel() {
    let mut ugv = Ros::start().unwrap();
    let mut uav = Ros::start().unwrap();
    let port = snow_msgs::roscore::free_port();
    let dict = ugv.dir.join("link_users");
    std::fs::write(&dict, "uav:hardware-test-secret\n").unwrap();
    let pw = uav.dir.join("link_password");
    std::fs::write(&pw, "hardware-test-secret\n").unwrap();
    let node = ugv.launch("ugv", "snow_nav", "ugv_hardware.launch", &[&format!("link_listen:=[tcp/127.0.0.1:{port}]"), &format!("dictionary_file:={}", dict.display())]).unwrap();
    let poses: Vec<String> = (0..25).map(|i| format!("{{header: {{frame_id: odom}}, pose: {{position: {{x: {}}}, orientation: {{w: 1.0}}}}}}", 0.5 * i as f64)).collect();
    let traj = format!("{{header: {{frame_id: odom}}, poses: [{}]}}", poses.join(", "));
    uav.spawn("traj", "rostopic", &["pub", "-r", "10", "/ugv/local_trajectory", "nav_msgs/Path", &traj]).unwrap();
    let odom = "{header: {stamp: now, frame_id: odom}, child_frame_id: ugv/base_link, pose: {pose: {orientation: {w: 1.0}}}}";
    uav.spawn("odom", "rostopic", &["pub", "-s", "-r", "10", "/ugv/odometry", "nav_msgs/Odometry", odom]).unwrap();
    uav.spawn("tracking", "rostopic", &["pub", "-r", "2", "/ugv/tracking", "std_msgs/Bool", "{data: true}"]).unwrap();
    let bridge = uav.launch("bridge", "snow_nav", "link_bridge.launch", &["role:=uav", &format!("connect:=[tcp/127.0.0.1:{port}]"), "user:=uav", &format!("password_file:={}", pw.display())]).unwrap();
    ugv.join_as("ugv_link_test");
    let (got, stray): (Arc<Mutex<Vec<Twist>>>, Arc<Mutex<usize>>) = Default::default();
    let g = got.clone();
    let _c = rosrust::subscribe("/cmd_vel", 100, move |m: Twist| g.lock().unwrap().push(m)).unwrap();
    let s = stray.clone();
    let _u = rosrust::subscribe("/ugv/cmd_vel", 100, move |_m: Twist| *s.lock().unwrap() += 1).unwrap();
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(40) && got.lock().unwrap().iter().filter(|t| t.linear.x > 0.05).count() < 30 {
        assert!(ugv.is_running(node), "ugv_hardware.launch died:\n{}", ugv.log_tail("ugv"));
        assert!(uav.is_running(bridge), "the UAV's bridge died:\n{}", uav.log_tail("bridge"));
        std::thread::sleep(Duration::from_millis(100));
    }
    let moving = got.lock().unwrap().iter().filter(|t| t.linear.x > 0.05).count();
    assert!(moving >= 30, "forward commands on /cmd_vel across the link: {moving}\nUGV:\n{}\nUAV bridge:\n{}", ugv.log_tail("ugv"), uav.log_tail("bridge"));
    assert_eq!(*stray.lock().unwrap(), 0, "nothing on /ugv/cmd_vel once remapped");
    let log = ugv.log_tail("ugv");
    assert!(log.contains("link_bridge: the UAV's bridge is connected"), "the UGV's bridge did not log the UAV's:\n{log}");
}
