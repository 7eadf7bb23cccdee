//! The simulator live: `roslaunch snow_nav sim.launch` under a private roscore, recorded with
//! rosbag record; sensor rates in sim time, the UGV driven by /ugv/cmd_vel (a NaN command is
//! dropped), the static TF of the launch file.
use snow_msgs::msg::{nav_msgs::Odometry, sensor_msgs, tf2_msgs::TFMessage};
use snow_nav_tests::{read_topic, Ros};
use std::time::Duration;

fn rate(stamps: &[f64]) -> f64 {
    (stamps.len() - 1) as f64 / (stamps[stamps.len() - 1] - stamps[0])
}

#[test]
fn sim_launch_rates_and_cmd_vel() {
    let mut ros = Ros::start().unwrap();
    let launch = ros.launch("sim", "snow_nav", "sim.launch", &["seed:=5", "rate:=1.5"]).unwrap();
    ros.wait_for("/uav/imu/data", true, None, Duration::from_secs(60)).unwrap();
    let out = ros.dir.join("sim.bag");
    ros.record(&out, &["/uav/imu/data", "/uav/gps/fix", "/uav/camera/rgb/image_raw", "/uav/camera/rgb/camera_info", "/sim/ugv/odometry", "/tf_static"]).unwrap();
    std::thread::sleep(Duration::from_secs(2));
    // a NaN command must be dropped, then real commands drive the UGV forward
    ros.publish_once("/ugv/cmd_vel", "geometry_msgs/Twist", "{linear: {x: .nan}, angular: {z: 0.0}}").unwrap();
    let drive = ros.spawn("drive", "rostopic", &["pub", "-r", "10", "/ugv/cmd_vel", "geometry_msgs/Twist", "{linear: {x: 1.0}, angular: {z: 0.0}}"]).unwrap();
    std::thread::sleep(Duration::from_secs(6));
    ros.stop(drive);
    std::thread::sleep(Duration::from_secs(1));
    let rec = ros.record_pid();
    ros.stop(rec);
    assert!(ros.is_running(launch), "sim.launch died: {}", ros.log_tail("sim"));
    let log = ros.log_tail("sim");
    assert!(log.contains("dropping /ugv/cmd_vel with non-finite values"), "no error for the NaN command:\n{log}");

    let stamps = |v: Vec<(u64, f64)>| v.into_iter().map(|x| x.1).collect::<Vec<f64>>();
    let imu: Vec<(u64, sensor_msgs::Imu)> = read_topic(&out, "/uav/imu/data").unwrap();
    let gps: Vec<(u64, sensor_msgs::NavSatFix)> = read_topic(&out, "/uav/gps/fix").unwrap();
    let rgb: Vec<(u64, sensor_msgs::Image)> = read_topic(&out, "/uav/camera/rgb/image_raw").unwrap();
    let info: Vec<(u64, sensor_msgs::CameraInfo)> = read_topic(&out, "/uav/camera/rgb/camera_info").unwrap();
    assert!(imu.len() > 300 && rgb.len() > 30, "imu {} rgb {}", imu.len(), rgb.len());
    let imu_t = stamps(imu.iter().map(|(t, m)| (*t, m.header.stamp.seconds())).collect());
    let gps_t = stamps(gps.iter().map(|(t, m)| (*t, m.header.stamp.seconds())).collect());
    let rgb_t = stamps(rgb.iter().map(|(t, m)| (*t, m.header.stamp.seconds())).collect());
    let (ri, rg, rc) = (rate(&imu_t), rate(&gps_t), rate(&rgb_t));
    eprintln!("rates in sim time: imu {ri:.2} Hz, gps {rg:.2} Hz, camera {rc:.2} Hz");
    assert!((ri - 100.0).abs() < 1.0 && (rg - 5.0).abs() < 0.2 && (rc - 10.0).abs() < 0.3);
    // gravity on the IMU, K on camera_info, the image as documented
    let az: f64 = imu.iter().map(|(_, m)| m.linear_acceleration.z).sum::<f64>() / imu.len() as f64;
    assert!((az - 9.8).abs() < 0.5, "mean az {az}");
    assert_eq!((rgb[0].1.width, rgb[0].1.height, rgb[0].1.encoding.as_str()), (320, 240, "rgb8"));
    assert!((info[0].1.K[2] - 160.0).abs() < 1e-9 && info[0].1.K[0] > 100.0);
    // the UGV moved forward under /ugv/cmd_vel (1 m/s for about 6 s wall = 9 s sim)
    let ugv: Vec<(u64, Odometry)> = read_topic(&out, "/sim/ugv/odometry").unwrap();
    let (a, b) = (&ugv[0].1.pose.pose.position, &ugv[ugv.len() - 1].1.pose.pose.position);
    let moved = (b.x - a.x).hypot(b.y - a.y);
    assert!(moved > 3.0, "UGV moved only {moved:.2} m");
    // static TF from the launch file
    let tf: Vec<(u64, TFMessage)> = read_topic(&out, "/tf_static").unwrap();
    let children: Vec<String> = tf.iter().flat_map(|(_, m)| m.transforms.iter().map(|t| t.child_frame_id.clone())).collect();
    for f in ["odom", "uav/camera_link", "uav/camera_optical", "uav/imu_link", "uav/gps_link"] {
        assert!(children.iter().any(|c| c == f), "no static transform to {f}: {children:?}");
    }
}
