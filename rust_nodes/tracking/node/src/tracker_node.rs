//! tracker_node: the UGV seen from the UAV. Subscribes `rgb` (rgb8, bgr8, rgba8, bgra8), `depth` (32FC1 m or
//! 16UC1 mm) and `camera_info` (remap them to /uav/camera/...), `trajectory` (nav_msgs/Path:
//! the one the UGV is sent, /ugv/local_trajectory, whose direction of travel helps hold the
//! heading), /tf and /tf_static; pairs RGB
//! and depth by stamp, detects the UGV (YOLOv5-format ONNX model), takes its pose from the depth
//! (Algorithm 1, robust version), puts it in odom through TF and filters it over time.
//! Publishes `/ugv/odometry` (nav_msgs/Odometry in odom, child ugv/base_link; after each frame
//! and, predicted at ~frequency, while frames stop coming), the TF odom -> ugv/base_link,
//! `/ugv/tracking`
//! (std_msgs/Bool, latched: false when the track is lost, for the controller to stop the UGV)
//! `/ugv/tracker/fix` (snow_nav_msgs/UgvFix: each measurement the track's filter was fed and
//! its answer, recorded so that the filter can be run again on a mission's bag: `snow_nav eval
//! heading --replay`) and, with ~debug_image, `/ugv/tracker/debug` (the box and heading over the
//! camera image).
//! Only the newest frame pair is processed when detection is slower than the camera. Its work
//! goes on /diagnostics once a second (frame pairs processed, dropped, skipped; mean ms; CPU).
//!
//! Parameters: config/tracker.yaml (every field with its default).
use rosrust::{ros_info, ros_info_throttle, ros_warn_throttle};
use snow_common::latest::Latest;
use snow_msgs::msg::nav_msgs::{Odometry, Path};
use snow_msgs::msg::sensor_msgs::{CameraInfo, Image};
use snow_msgs::msg::snow_nav_msgs::UgvFix;
use snow_msgs::msg::std_msgs::Bool;
use snow_msgs::msg::tf2_msgs::TFMessage;
use snow_track::yolo::default_model;
use snow_track::Detector;
use snow_track_node::{debug_image, fix_message, Drop, Tracker, TrackerParams};
use std::sync::{Arc, Mutex};
use std::time::Duration;

fn log_drop(e: &Drop) {
    // rate-limited per kind, so that one kind cannot hide another
    match e {
        Drop::NoCameraInfo | Drop::Tf(_) | Drop::Stamp(snow_msgs::sync::StampError::OutOfOrder { .. }) => snow_msgs::log::warn(e.kind(), e),
        _ => snow_msgs::log::error(e.kind(), e),
    }
}

fn params() -> Result<TrackerParams, String> {
    // the whole private namespace as one struct: the same serde definition as config/tracker.yaml
    // (unknown keys are errors, missing ones keep their defaults)
    match snow_msgs::param_tree::<TrackerParams>("~") {
        Some(r) => r.map_err(|e| format!("parameters ({e}); see config/tracker.yaml")),
        None => Ok(TrackerParams::default()),
    }
}

fn main() {
    snow_msgs::init_logging();
    rosrust::init("tracker");
    let p = match params() {
        Ok(p) => p,
        Err(e) => {
            rosrust::ros_fatal!("{e}");
            std::process::exit(2);
        }
    };
    let model = if p.model.is_empty() { default_model() } else { p.model.clone().into() };
    let mut det = match Detector::load(&model, p.threads.max(1) as usize) {
        Ok(d) => d,
        Err(e) => {
            rosrust::ros_fatal!("cannot load the UGV detector: {e}");
            std::process::exit(2);
        }
    };
    let _ = det.detect(&snow_common::RgbImage { width: 320, height: 240, data: vec![128; 320 * 240 * 3] });
    let tracker = Arc::new(Mutex::new(Tracker::new(det, p.clone())));
    let odom_pub = rosrust::publish::<Odometry>("/ugv/odometry", 10).unwrap();
    let tf_pub = rosrust::publish::<TFMessage>("/tf", 10).unwrap();
    let fix_pub = rosrust::publish::<UgvFix>("/ugv/tracker/fix", 10).unwrap();
    let mut status_pub = rosrust::publish::<Bool>("/ugv/tracking", 1).unwrap();
    status_pub.set_latching(true);
    let debug_pub = if p.debug_image { Some(rosrust::publish::<Image>("/ugv/tracker/debug", 2).unwrap()) } else { None };

    let inbox = Arc::new(Latest::<(Image, Image)>::new());
    let t1 = tracker.clone();
    let i1 = inbox.clone();
    let _rgb = rosrust::subscribe("rgb", 2, move |m: Image| {
        if let Some(pair) = t1.lock().unwrap().push(m, false) {
            i1.put(pair);
        }
    })
    .unwrap();
    let t2 = tracker.clone();
    let i2 = inbox.clone();
    let _depth = rosrust::subscribe("depth", 2, move |m: Image| {
        if let Some(pair) = t2.lock().unwrap().push(m, true) {
            i2.put(pair);
        }
    })
    .unwrap();
    let t3 = tracker.clone();
    let _info = rosrust::subscribe("camera_info", 1, move |m: CameraInfo| {
        if let Err(e) = t3.lock().unwrap().on_camera_info(&m) {
            log_drop(&e);
        }
    })
    .unwrap();
    let t4 = tracker.clone();
    let _trajectory = rosrust::subscribe("trajectory", 2, move |m: Path| {
        if let Err(e) = t4.lock().unwrap().on_trajectory(&m) {
            log_drop(&e);
        }
    })
    .unwrap();
    let tf_node = tracker.clone();
    let _tf = snow_msgs::subscribe_tf(move |m, is_static| tf_node.lock().unwrap().tf.add_message(m, is_static));
    ros_info!("tracker: model {}, {} threads, conf {}, listening", model.display(), p.threads, p.conf);

    let period = Duration::from_secs_f64(1.0 / p.frequency.max(0.5));
    let mut tracking = None::<bool>;
    let (mut fixes, mut last_out) = (0u64, 0u64);
    let mut stats = snow_msgs::diagnostics::WorkStats::advertised("tracker: camera frame pairs");
    while rosrust::is_ok() {
        stats.publish_due();
        let got = inbox.take(period);
        let mut tr = tracker.lock().unwrap();
        let now = rosrust::now();
        let now_ns = now.nanos() as u64;
        match got {
            Some(((rgb, depth), skipped)) => {
                stats.skipped += skipped;
                // TF of the EKF may come a little after the image: wait for it briefly (up to
                // 100 ms, the lock released so that /tf can come in), then process once
                for _ in 0..10 {
                    if tr.camera_pose_ready(&rgb.header) {
                        break;
                    }
                    drop(tr);
                    std::thread::sleep(Duration::from_millis(10));
                    tr = tracker.lock().unwrap();
                }
                tr.set_clock(snow_msgs::sync::now_ns());
                match tr.process(&rgb, &depth) {
                    Ok(r) => {
                        stats.processed(r.ms);
                        if matches!(r.fix, Some(snow_track::filter::FixOutcome::Accepted | snow_track::filter::FixOutcome::Started)) {
                            fixes += 1;
                        }
                        if let Some(m) = fix_message(&r, rgb.header.stamp, &tr.params.odom_frame) {
                            let _ = fix_pub.send(m);
                        }
                        if let Some(s) = r.state {
                            let o = tr.odometry(&s, rgb.header.stamp);
                            let _ = tf_pub.send(TFMessage { transforms: vec![tr.transform(&o)] });
                            let _ = odom_pub.send(o);
                            last_out = r.stamp_ns;
                        }
                        if let Some(dp) = &debug_pub {
                            if dp.subscriber_count() > 0 {
                                let _ = dp.send(debug_image(&r, rgb.header.clone()));
                            }
                        }
                        ros_info_throttle!(30.0, "tracker: {} frames, {fixes} fixes, {:.1} ms mean per frame", stats.processed, stats.mean_ms());
                    }
                    Err(e) => {
                        stats.dropped += 1;
                        log_drop(&e);
                    }
                }
            }
            None => {}
        }
        // no frame for longer than 1.5 periods (camera stalled, frames dropped): the
        // prediction, while the track holds; never stamped before the last output
        let state = tr.predict(now_ns);
        if let Some(s) = state {
            if now_ns > last_out + period.as_nanos() as u64 * 3 / 2 {
                let o = tr.odometry(&s, now);
                let _ = tf_pub.send(TFMessage { transforms: vec![tr.transform(&o)] });
                let _ = odom_pub.send(o);
                last_out = now_ns;
            }
        }
        let is_tracking = state.is_some();
        if tracking != Some(is_tracking) {
            if !is_tracking && tracking.is_some() {
                ros_warn_throttle!(1.0, "tracker: UGV track lost");
            }
            let _ = status_pub.send(Bool { data: is_tracking });
            tracking = Some(is_tracking);
        }
    }
}
