//! GPS fused the standard way: launch/ekf_navsat_example.launch (navsat_transform_node ->
//! odometry/gps -> ekf_node's odom0, beside an IMU) under a private roscore, fed by this process
//! as a GPS receiver and an IMU would feed it: a vehicle heading 0.5 rad from east (the IMU's
//! yaw, ENU) driving north at 1 m/s, fixes at 5 Hz in UTM zone 32. The EKF's world frame takes
//! the first fix at its start: after 10 s it must be 10 m north of it; gps/filtered must give
//! the fixes back; the world -> utm transform must be broadcast.
use nalgebra::UnitQuaternion;
use snow_common::geodesy::Geodetic;
use snow_ekf::navsat::Utm;
use snow_msgs::msg::{geometry_msgs, nav_msgs::Odometry, sensor_msgs::{Imu, NavSatFix}, std_msgs::Header, tf2_msgs::TFMessage};
use snow_nav_tests::Ros;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

fn header(frame: &str, t: rosrust::Time) -> Header {
    Header { seq: 0, stamp: t, frame_id: frame.into() }
}

#[test]
fn navsat_transform_and_ekf_follow_a_drive_north() {
    let mut ros = Ros::start().unwrap();
    let launch = ros.launch("ekf_navsat", "snow_nav", "ekf_navsat_example.launch", &[]).unwrap();
    ros.join_as("ekf_navsat_test");
    let last: Arc<Mutex<Option<Odometry>>> = Default::default();
    let filtered: Arc<Mutex<Option<NavSatFix>>> = Default::default();
    let utm_tf: Arc<Mutex<bool>> = Default::default();
    let (l, f, u) = (last.clone(), filtered.clone(), utm_tf.clone());
    let _o = rosrust::subscribe("/odometry/filtered", 10, move |m: Odometry| *l.lock().unwrap() = Some(m)).unwrap();
    let _f = rosrust::subscribe("/gps/filtered", 10, move |m: NavSatFix| *f.lock().unwrap() = Some(m)).unwrap();
    let _t = rosrust::subscribe("/tf", 10, move |m: TFMessage| {
        if m.transforms.iter().any(|t| t.header.frame_id == "odom" && t.child_frame_id == "utm") {
            *u.lock().unwrap() = true;
        }
    })
    .unwrap();
    let imu_pub = rosrust::publish::<Imu>("/imu/data", 50).unwrap();
    let fix_pub = rosrust::publish::<NavSatFix>("/gps/fix", 10).unwrap();
    for (topic, node) in [("/imu/data", "/ekf_se"), ("/imu/data", "/navsat_transform"), ("/gps/fix", "/navsat_transform"), ("/odometry/gps", "/ekf_se")] {
        if let Err(e) = ros.wait_for(topic, false, Some(node), Duration::from_secs(30)) {
            panic!("{e}: {}", ros.log_tail("ekf_navsat"));
        }
    }
    std::thread::sleep(Duration::from_secs(1));
    let utm = Utm::new(32, true).unwrap();
    let (e0, n0) = utm.forward(46.55, 8.05);
    let q = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.5);
    let c3 = [1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4];
    let gravity = q.inverse() * nalgebra::Vector3::new(0.0, 0.0, 9.80665);
    let start = rosrust::now();
    let t0 = Instant::now();
    let mut k = 0u64;
    let mut truth = Geodetic { lat_deg: 46.55, lon_deg: 8.05, alt_m: 2400.0 };
    while t0.elapsed() < Duration::from_secs(10) {
        let now = rosrust::now();
        let t = (now - start).seconds();
        let imu = Imu {
            header: header("base_link", now),
            orientation: geometry_msgs::Quaternion { x: q.i, y: q.j, z: q.k, w: q.w },
            orientation_covariance: c3,
            angular_velocity_covariance: c3,
            linear_acceleration: geometry_msgs::Vector3 { x: gravity.x, y: gravity.y, z: gravity.z },
            linear_acceleration_covariance: c3,
            ..Default::default()
        };
        imu_pub.send(imu).unwrap();
        if k % 10 == 0 {
            let (lat, lon) = utm.inverse(e0, n0 + t);
            truth = Geodetic { lat_deg: lat, lon_deg: lon, alt_m: 2400.0 };
            let mut fix = NavSatFix { header: header("base_link", now), latitude: lat, longitude: lon, altitude: 2400.0, ..Default::default() };
            fix.position_covariance = [0.01, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.01];
            fix.position_covariance_type = NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
            fix_pub.send(fix).unwrap();
        }
        k += 1;
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    assert!(ros.is_running(launch), "the launch exited: {}", ros.log_tail("ekf_navsat"));
    let o = last.lock().unwrap().clone().expect("no odometry/filtered");
    let p = &o.pose.pose.position;
    let t_end = (o.header.stamp - start).seconds();
    eprintln!("ekf_navsat: at {t_end:.2} s ({:.3}, {:.3}, {:.3})", p.x, p.y, p.z);
    // the world frame's axes are ENU (the IMU's heading is the odometry's), its origin where
    // the EKF was at the first fix (at rest, at its start)
    assert!(p.x.abs() < 0.3 && (p.y - t_end).abs() < 0.5 && p.z.abs() < 0.3, "({}, {}, {}) after {t_end} s north at 1 m/s", p.x, p.y, p.z);
    let g = filtered.lock().unwrap().clone().expect("no gps/filtered");
    let (ge, gn) = utm.forward(g.latitude, g.longitude);
    let (te, tn) = utm.forward(truth.lat_deg, truth.lon_deg);
    assert!((ge - te).hypot(gn - tn) < 0.6, "gps/filtered {:.2} m from the last fix", (ge - te).hypot(gn - tn));
    assert!(*utm_tf.lock().unwrap(), "odom -> utm not broadcast");
}
