//! Rosbag replay through tracker_node with the EKF and the static camera mounts, launched as a
//! user would (static_tf.launch, ekf.launch, tracker.launch) under a private roscore: the track
//! fixture bag (UGV on the road, UAV above it, RGB-D 320x240 at 2 Hz, IMU, GPS) played with
//! --clock; /ugv/odometry recorded and checked against the bag's ground truth
//! (/sim/ugv/odometry, read by this test only). Bad input must not stop the node.
use snow_msgs::msg::{nav_msgs::Odometry, sensor_msgs::Image, snow_nav_msgs::UgvFix, std_msgs::Bool};
use snow_nav_tests::{fixture, read_topic, Ros, BAD_IMAGE_ENCODING};
use std::time::Duration;

/// Horizontal error against the truth at each camera frame (m). The chain starts with the EKF
/// seconds after its first fix (its own 3D error in the first seconds of the tracking runs was
/// 0.2-0.45 m); measured
/// on this bag: max 0.33, 0.42 and 0.45 m, yaw 5.1-5.2 deg in three runs when written (the
/// eprintln below prints them; the EKF node sees the bag in real time, so runs differ).
const MAX_POS_ERR: f64 = 0.7;
/// Heading error (deg): the front is told from the cabin's height from the first frame.
const MAX_YAW_ERR_DEG: f64 = 15.0;

fn yaw(q: &snow_msgs::msg::geometry_msgs::Quaternion) -> f64 {
    (2.0 * (q.w * q.z + q.x * q.y)).atan2(1.0 - 2.0 * (q.y * q.y + q.z * q.z))
}

/// A 2x2 image message (valid rgb8, or 32FC1 zeros) stamped 1 s.
const RGB_2X2: &str = "{header: {stamp: {secs: 1, nsecs: 0}, frame_id: 'uav/camera_optical'}, height: 2, width: 2, encoding: 'rgb8', step: 6, data: [1,2,3,4,5,6,7,8,9,10,11,12]}";
const DEPTH_2X2: &str = "{header: {stamp: {secs: 1, nsecs: 0}, frame_id: 'uav/camera_optical'}, height: 2, width: 2, encoding: '32FC1', step: 8, data: [0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0]}";

#[test]
fn track_bag_through_tracker_node() {
    let mut ros = Ros::start().unwrap();
    ros.set_param("/use_sim_time", "true").unwrap();
    let _tf = ros.launch("static_tf", "snow_nav", "static_tf.launch", &[]).unwrap();
    let _ekf = ros.launch("ekf", "snow_nav", "ekf.launch", &[]).unwrap();
    let node = ros.launch("tracker", "snow_nav", "tracker.launch", &[]).unwrap();
    let out = ros.dir.join("out.bag");
    ros.record(&out, &["/ugv/odometry", "/ugv/tracking", "/ugv/tracker/debug", "/ugv/tracker/fix"]).unwrap();
    ros.wait_for("/uav/camera/depth/image_raw", false, Some("/tracker"), Duration::from_secs(60)).unwrap();
    ros.wait_for("/ugv/odometry", true, None, Duration::from_secs(30)).unwrap();
    std::thread::sleep(Duration::from_secs(2));

    // before any camera_info: a frame is dropped with a clear message
    ros.publish_once("/uav/camera/depth/image_raw", "sensor_msgs/Image", DEPTH_2X2).unwrap();
    ros.publish_once("/uav/camera/rgb/image_raw", "sensor_msgs/Image", RGB_2X2).unwrap();
    let bag = fixture("track_3s.bag");
    ros.play(&bag, &[]).unwrap();
    std::thread::sleep(Duration::from_secs(2));
    // after: a depth image in the wrong encoding, and a frame of the wrong size, stamped later
    // (stamped 1 s after the bag's end: data far from the clock is dropped for its stamp)
    let later = |s: &str| s.replace("secs: 1,", "secs: 5,");
    ros.publish_once("/uav/camera/depth/image_raw", "sensor_msgs/Image", &later(BAD_IMAGE_ENCODING).replace("frame_id", "frame_id")).unwrap();
    ros.publish_once("/uav/camera/rgb/image_raw", "sensor_msgs/Image", &later(RGB_2X2)).unwrap();
    ros.publish_once("/uav/camera/depth/image_raw", "sensor_msgs/Image", &later(DEPTH_2X2).replace("nsecs: 0", "nsecs: 500000000")).unwrap();
    ros.publish_once("/uav/camera/rgb/image_raw", "sensor_msgs/Image", &later(RGB_2X2).replace("nsecs: 0", "nsecs: 500000000")).unwrap();
    std::thread::sleep(Duration::from_millis(800));
    assert!(ros.is_running(node), "tracker_node exited: {}", ros.log_tail("tracker"));
    let rec = ros.record_pid();
    ros.stop(rec);
    let log = ros.log_tail("tracker");
    assert!(log.contains("no camera_info yet"), "no clear message for the frame before camera_info:\n{log}");
    assert!(log.contains("depth image: unsupported encoding 'mono16'"), "no clear error for the bad depth encoding:\n{log}");
    assert!(log.contains("rgb 2x2, depth 2x2, camera_info 320x240"), "no clear error for the wrong size:\n{log}");

    let frames: Vec<(u64, Image)> = read_topic(&bag, "/uav/camera/rgb/image_raw").unwrap();
    let truth: Vec<(u64, Odometry)> = read_topic(&bag, "/sim/ugv/odometry").unwrap();
    let odom: Vec<(u64, Odometry)> = read_topic(&out, "/ugv/odometry").unwrap();
    let tracking: Vec<(u64, Bool)> = read_topic(&out, "/ugv/tracking").unwrap();
    let debug: Vec<(u64, Image)> = read_topic(&out, "/ugv/tracker/debug").unwrap();
    assert!(tracking.iter().any(|(_, b)| b.data), "never reported tracking");
    assert!(!debug.is_empty() && debug[0].1.width == 320, "no debug image");
    // what the filter was fed, a message per frame with the UGV in view, stamped as the frame
    // (what `snow_nav eval heading --replay` runs the filter on again)
    let fixes: Vec<(u64, UgvFix)> = read_topic(&out, "/ugv/tracker/fix").unwrap();
    assert!(fixes.len() + 1 >= frames.len(), "{} fix messages for {} frames", fixes.len(), frames.len());
    assert_eq!(fixes[0].1.outcome, "started");
    for (_, f) in &fixes {
        assert!(f.header.frame_id == "odom" && frames.iter().any(|(_, i)| i.header.stamp == f.header.stamp), "{f:?}");
        assert!(["started", "accepted"].contains(&f.outcome.as_str()) && f.position_sigma > 0.0 && f.score >= 0.25, "{f:?}");
    }
    // the odometry at each camera frame's stamp (published right after the frame)
    let mut checked = 0;
    let (mut worst_p, mut worst_y) = (0.0f64, 0.0f64);
    for (_, f) in &frames {
        let Some((_, o)) = odom.iter().find(|(_, o)| o.header.stamp == f.header.stamp) else { continue };
        assert_eq!((o.header.frame_id.as_str(), o.child_frame_id.as_str()), ("odom", "ugv/base_link"));
        let t = f.header.stamp.nanos();
        let (_, g) = truth.iter().min_by_key(|(_, g)| (g.header.stamp.nanos() - t).abs()).unwrap();
        let (p, q) = (&o.pose.pose.position, &g.pose.pose.position);
        let e = (p.x - q.x).hypot(p.y - q.y);
        let dy = snow_common::frames::wrap_angle(yaw(&o.pose.pose.orientation) - yaw(&g.pose.pose.orientation)).abs().to_degrees();
        worst_p = worst_p.max(e);
        worst_y = worst_y.max(dy);
        checked += 1;
    }
    eprintln!("tracker_node on the replayed bag: {checked} of {} frames with odometry, max position error {worst_p:.3} m, max yaw error {worst_y:.1} deg", frames.len());
    assert!(checked + 1 >= frames.len(), "odometry for {checked} of {} frames (the first may come before the EKF)", frames.len());
    assert!(worst_p <= MAX_POS_ERR, "position error {worst_p:.3} m");
    assert!(worst_y <= MAX_YAW_ERR_DEG, "yaw error {worst_y:.1} deg");
}
