//! ekf_node as a drop-in for robot_localization's ekf_localization_node: the example launch
//! file (launch/ekf_robot_localization_example.launch, a robot_localization launch file with
//! only the node's package and type changed) run as it is, under a private roscore, fed by
//! this process as a robot's drivers would feed it: wheel odometry (forward and yaw rate in
//! base_link) and an IMU mounted upside down and turned a quarter (imu_link, through the
//! launch file's static transform), on a 5 m-radius arc at 1 m/s. The node's
//! odometry/filtered must follow the arc; set_pose must move it.
use nalgebra::{UnitQuaternion, Vector3};
use snow_msgs::msg::{geometry_msgs, nav_msgs::Odometry, rosgraph_msgs::Log, sensor_msgs::Imu, std_msgs::Header};
use snow_nav_tests::Ros;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Forward speed (m/s) and yaw rate (rad/s) of the drive.
const SPEED: f64 = 1.0;
const YAW_RATE: f64 = 0.2;

/// The pose on the arc after `t` s: (x, y, yaw).
fn arc(t: f64) -> (f64, f64, f64) {
    let yaw = YAW_RATE * t;
    (SPEED / YAW_RATE * yaw.sin(), SPEED / YAW_RATE * (1.0 - yaw.cos()), yaw)
}

fn header(frame: &str, t: rosrust::Time) -> Header {
    Header { seq: 0, stamp: t, frame_id: frame.into() }
}

fn diag(v: f64, n: usize) -> Vec<f64> {
    (0..n * n).map(|k| if k % (n + 1) == 0 { v } else { 0.0 }).collect()
}

#[test]
fn a_robot_localization_launch_file_runs_as_it_is_and_follows_the_drive() {
    let mut ros = Ros::start().unwrap();
    let node = ros.launch("ekf", "snow_nav", "ekf_robot_localization_example.launch", &[]).unwrap();
    ros.join_as("ekf_drop_in_test");
    let logs: Arc<Mutex<Vec<(String, String)>>> = Default::default();
    let l = logs.clone();
    let _rosout = rosrust::subscribe("/rosout", 1000, move |m: Log| l.lock().unwrap().push((m.name, m.msg))).unwrap();
    let last: Arc<Mutex<Option<Odometry>>> = Default::default();
    let o = last.clone();
    let _out = rosrust::subscribe("/odometry/filtered", 10, move |m: Odometry| *o.lock().unwrap() = Some(m)).unwrap();
    let odom_pub = rosrust::publish::<Odometry>("/wheel/odometry", 10).unwrap();
    let imu_pub = rosrust::publish::<Imu>("/imu/data", 10).unwrap();
    let set_pose = rosrust::publish::<geometry_msgs::PoseWithCovarianceStamped>("/set_pose", 1).unwrap();
    for topic in ["/wheel/odometry", "/imu/data", "/set_pose"] {
        if let Err(e) = ros.wait_for(topic, false, Some("/ekf_se"), Duration::from_secs(30)) {
            panic!("{e}: {}", ros.log_tail("ekf"));
        }
    }
    std::thread::sleep(Duration::from_secs(1));
    // base_link <- imu_link, as the launch file's static transform (yaw pi/2, roll pi)
    let mount = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, std::f64::consts::FRAC_PI_2);
    let c3: [f64; 9] = diag(1e-4, 3).try_into().unwrap();
    let start = rosrust::now();
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(10) {
        let now = rosrust::now();
        let t = (now - start).seconds();
        let (_, _, yaw) = arc(t);
        let mut odom = Odometry { header: header("odom", now), child_frame_id: "base_link".into(), ..Default::default() };
        odom.twist.twist.linear.x = SPEED;
        odom.twist.twist.angular.z = YAW_RATE;
        odom.twist.covariance = diag(1e-4, 6).try_into().unwrap();
        odom.pose.covariance = diag(1e3, 6).try_into().unwrap();
        odom.pose.pose.orientation.w = 1.0;
        odom_pub.send(odom).unwrap();
        // what the rotated IMU reports: its own frame's orientation, and rates in its axes
        let base = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw);
        let q = base * mount;
        let w = mount.inverse() * Vector3::new(0.0, 0.0, YAW_RATE);
        let f = q.inverse() * Vector3::new(0.0, 0.0, 9.80665);
        let imu = Imu {
            header: header("imu_link", now),
            orientation: geometry_msgs::Quaternion { x: q.i, y: q.j, z: q.k, w: q.w },
            orientation_covariance: c3,
            angular_velocity: geometry_msgs::Vector3 { x: w.x, y: w.y, z: w.z },
            angular_velocity_covariance: c3,
            linear_acceleration: geometry_msgs::Vector3 { x: f.x, y: f.y, z: f.z },
            linear_acceleration_covariance: c3,
        };
        imu_pub.send(imu).unwrap();
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    assert!(ros.is_running(node), "ekf_node exited: {}", ros.log_tail("ekf"));
    let e = last.lock().unwrap().clone().expect("no odometry/filtered");
    assert_eq!((e.header.frame_id.as_str(), e.child_frame_id.as_str()), ("odom", "base_link"));
    let (x, y, yaw) = arc((e.header.stamp - start).seconds());
    let p = &e.pose.pose.position;
    let q = &e.pose.pose.orientation;
    let eyaw = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)).euler_angles().2;
    eprintln!("ekf_drop_in: estimate ({:.3}, {:.3}, yaw {eyaw:.3}) vs the arc ({x:.3}, {y:.3}, yaw {yaw:.3})", p.x, p.y);
    // dead reckoning of exact rates: what is left is the time stamps' and the start's error
    assert!((p.x - x).hypot(p.y - y) < 0.2, "({}, {}) vs ({x}, {y})", p.x, p.y);
    assert!(snow_common::frames::wrap_angle(eyaw - yaw).abs() < 0.05, "yaw {eyaw} vs {yaw}");
    assert!(p.z == 0.0, "two_d_mode: z {}", p.z);
    // set_pose: the estimate starts again where it is told
    let mut sp = geometry_msgs::PoseWithCovarianceStamped { header: header("odom", rosrust::now()), ..Default::default() };
    sp.pose.pose.position.x = 50.0;
    sp.pose.pose.orientation.w = 1.0;
    sp.pose.covariance = diag(1e-2, 6).try_into().unwrap();
    set_pose.send(sp).unwrap();
    let t1 = Instant::now();
    let moved = loop {
        let p = last.lock().unwrap().as_ref().map(|o| o.pose.pose.position.x);
        if p.is_some_and(|x| (x - 50.0).abs() < 0.5) || t1.elapsed() > Duration::from_secs(3) {
            break p;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(moved.is_some_and(|x| (x - 50.0).abs() < 0.5), "after set_pose: x {moved:?}");
    let logs = logs.lock().unwrap();
    let bad: Vec<&(String, String)> = logs.iter().filter(|(n, m)| n.contains("ekf_se") && (m.contains("unknown parameter") || m.contains("not implemented") || m.contains("dropping"))).collect();
    assert!(bad.is_empty(), "the launch file is robot_localization's as its users write it: {bad:?}");
}
