//! ekf_node: robot_localization's ekf_localization_node interface on the snow_ekf filter. Any
//! number of `odomN` (nav_msgs/Odometry), `poseN` (geometry_msgs/PoseWithCovarianceStamped),
//! `twistN` (geometry_msgs/TwistWithCovarianceStamped) and `imuN` (sensor_msgs/Imu) inputs, and
//! this project's `gps0` (sensor_msgs/NavSatFix), each in its own frame (taken into the world
//! frame or base_link through TF: the mounting's static transforms); publishes
//! `odometry/filtered` (a relative name: remap it), `accel/filtered` when asked, and the TF
//! world_frame -> base_link (or map -> odom); `set_pose` restarts the filter. Its work goes on
//! /diagnostics once a second.
//!
//! Parameters: the node's private namespace, robot_localization's names and defaults
//! (docs/ekf.md; config/ekf.yaml is the UAV's). Unknown names and robot_localization features
//! it does not implement are warned about by name at start-up.
use nalgebra::{Isometry3, UnitQuaternion};
use rosrust::{ros_info, ros_warn_throttle};
use snow_ekf::{EkfConfig, Fuser, Rejection, SensorKind};
use snow_ekf_node::{accel, gps_from_msg, gps_note, imu_from_msg, imu_note, odometry, pose_from_msg, pose_of, same_frame, transform, twist_from_msg};
use snow_msgs::msg::{geometry_msgs, nav_msgs, sensor_msgs, std_msgs::Header, tf2_msgs};
use snow_msgs::tf::TfBuffer;
use std::sync::{mpsc, Arc, Mutex};
use std::time::Duration;

enum In {
    Imu(usize, sensor_msgs::Imu),
    Gps(usize, sensor_msgs::NavSatFix),
    Odom(usize, nav_msgs::Odometry),
    Pose(usize, geometry_msgs::PoseWithCovarianceStamped),
    Twist(usize, geometry_msgs::TwistWithCovarianceStamped),
    SetPose(geometry_msgs::PoseWithCovarianceStamped),
}

fn log_rejection(r: &Rejection) {
    // rate-limited per kind, so one kind of problem cannot hide another
    if r.is_error() {
        snow_msgs::log::error(&r.kind(), r)
    } else {
        snow_msgs::log::warn(&r.kind(), r)
    }
}

/// A message's stamp against the node's clock: zero, far ahead or stale ones are dropped here
/// (taken as the filter's time they would reset it, or make every good message late).
fn stamp_ok(sensor: &str, h: &Header) -> bool {
    match snow_msgs::sync::against_clock(h.stamp.nanos().max(0) as u64, snow_msgs::sync::now_ns()) {
        Ok(()) => true,
        Err(e) => {
            snow_msgs::log::error(&format!("ekf: {sensor} {}", e.kind()), format!("{sensor}: {e}"));
            false
        }
    }
}

fn fatal(msg: impl std::fmt::Display) -> ! {
    rosrust::ros_fatal!("ekf_node: {msg}");
    std::process::exit(2);
}

fn load() -> EkfConfig {
    let params = match snow_msgs::param_yaml("~") {
        Some(Ok(serde_yaml::Value::Mapping(m))) => m,
        Some(Ok(_)) | None => serde_yaml::Mapping::new(),
        Some(Err(e)) => fatal(format!("reading parameters: {e}")),
    };
    match snow_ekf::params::parse(&params) {
        Ok((c, warnings)) => {
            for w in warnings {
                rosrust::ros_warn!("ekf_node: {w}");
            }
            c
        }
        Err(e) => fatal(format!("parameter {e} (docs/ekf.md lists them)")),
    }
}

/// `target <- frame` from the TF buffer at the message's stamp (identity for the node's own
/// frame); None, logged, when TF has no such transform.
fn lookup(tf: &Mutex<TfBuffer>, sensor: &str, target: &str, frame: &str, h: &Header) -> Option<Isometry3<f64>> {
    if same_frame(frame, target) {
        return Some(Isometry3::identity());
    }
    match tf.lock().unwrap().lookup(target, frame, h.stamp.nanos().max(0) as u64) {
        Ok(t) => Some(t),
        Err(e) => {
            snow_msgs::log::error(&format!("ekf: {sensor} tf"), format!("dropping {sensor} message in frame '{frame}': no transform to '{target}' ({e})"));
            None
        }
    }
}

fn main() {
    snow_msgs::init_logging();
    rosrust::init("ekf_node");
    let cfg = load();
    let odom_pub = rosrust::publish::<nav_msgs::Odometry>("odometry/filtered", 10).unwrap();
    let accel_pub = cfg.publish_acceleration.then(|| rosrust::publish::<geometry_msgs::AccelWithCovarianceStamped>("accel/filtered", 10).unwrap());
    let tf_pub = rosrust::publish::<tf2_msgs::TFMessage>("/tf", 100).unwrap();
    let tf = Arc::new(Mutex::new(TfBuffer::new()));
    let t2 = tf.clone();
    let _tf_subs = snow_msgs::subscribe_tf(move |m, is_static| t2.lock().unwrap().add_message(m, is_static));
    let (tx, rx) = mpsc::channel::<In>();
    let mut subs = Vec::new();
    for (id, s) in cfg.sensors.iter().enumerate() {
        let tx = tx.clone();
        let q = s.queue_size;
        let sub = match s.kind {
            SensorKind::Imu => rosrust::subscribe(&s.topic, q, move |m: sensor_msgs::Imu| drop(tx.send(In::Imu(id, m)))),
            SensorKind::Gps => rosrust::subscribe(&s.topic, q, move |m: sensor_msgs::NavSatFix| drop(tx.send(In::Gps(id, m)))),
            SensorKind::Odom => rosrust::subscribe(&s.topic, q, move |m: nav_msgs::Odometry| drop(tx.send(In::Odom(id, m)))),
            SensorKind::Pose => rosrust::subscribe(&s.topic, q, move |m: geometry_msgs::PoseWithCovarianceStamped| drop(tx.send(In::Pose(id, m)))),
            SensorKind::Twist => rosrust::subscribe(&s.topic, q, move |m: geometry_msgs::TwistWithCovarianceStamped| drop(tx.send(In::Twist(id, m)))),
        };
        subs.push(sub.unwrap_or_else(|e| fatal(format!("{}: cannot subscribe {}: {e}", s.name(), s.topic))));
    }
    let set_tx = tx.clone();
    let _set_pose = rosrust::subscribe("set_pose", 2, move |m: geometry_msgs::PoseWithCovarianceStamped| drop(set_tx.send(In::SetPose(m)))).unwrap();
    drop(tx);
    let inputs: Vec<String> = cfg.sensors.iter().map(|s| format!("{} {}", s.name(), s.topic)).collect();
    ros_info!("ekf_node: {} -> odometry/filtered in {} at {} Hz", inputs.join(", "), cfg.world_frame, cfg.frequency);
    let (world, base, odom) = (cfg.world_frame.clone(), cfg.base_link_frame.clone(), cfg.odom_frame.clone());
    let names: Vec<String> = cfg.sensors.iter().map(|s| s.name()).collect();
    let mut fuser = Fuser::new(cfg.clone());
    let period = Duration::from_secs_f64(1.0 / cfg.frequency);
    let mut last_pub = f64::NEG_INFINITY;
    let mut resets = 0;
    let mut stats = snow_msgs::diagnostics::WorkStats::advertised("ekf: input messages");
    while rosrust::is_ok() {
        stats.publish_due();
        let t0 = std::time::Instant::now();
        let (mut taken, mut rejected) = (0u64, 0u64);
        for m in rx.try_iter() {
            taken += 1;
            let r = match m {
                In::Imu(id, i) => {
                    if !stamp_ok(&names[id], &i.header) {
                        rejected += 1;
                        continue;
                    }
                    if let Some(n) = imu_note(&i) {
                        snow_msgs::log::warn(&format!("ekf: {} zero covariance", names[id]), format!("{}: {n}", names[id]));
                    }
                    let Some(mount) = lookup(&tf, &names[id], &base, &i.header.frame_id, &i.header) else {
                        rejected += 1;
                        continue;
                    };
                    fuser.push_imu_from(id, imu_from_msg(&i), &mount.rotation)
                }
                In::Gps(id, g) => {
                    if !stamp_ok(&names[id], &g.header) {
                        rejected += 1;
                        continue;
                    }
                    if let Some(n) = gps_note(&g) {
                        snow_msgs::log::warn(&format!("ekf: {} zero covariance", names[id]), format!("{}: {n}", names[id]));
                    }
                    fuser.push_gps_from(id, gps_from_msg(&g))
                }
                In::Odom(id, o) => {
                    let h = &o.header;
                    // a part the input does not fuse needs no transform (navsat_transform's
                    // odometry/gps is a position: its child frame is not looked up)
                    let s = &cfg.sensors[id];
                    let frame = |measured: bool, target: &str, frame: &str| if measured { lookup(&tf, &names[id], target, frame, h) } else { Some(Isometry3::identity()) };
                    let frames = stamp_ok(&names[id], h).then(|| (frame(s.measures(0..6), &world, &h.frame_id), frame(s.measures(6..12), &base, &o.child_frame_id)));
                    let Some((Some(w), Some(b))) = frames else {
                        rejected += 1;
                        continue;
                    };
                    let t = h.stamp.seconds();
                    fuser.push_odom_from(id, pose_from_msg(&o.pose, t), twist_from_msg(&o.twist, t), &w, &b)
                }
                In::Pose(id, p) => {
                    let h = &p.header;
                    let Some(w) = stamp_ok(&names[id], h).then(|| lookup(&tf, &names[id], &world, &h.frame_id, h)).flatten() else {
                        rejected += 1;
                        continue;
                    };
                    fuser.push_pose_from(id, pose_from_msg(&p.pose, h.stamp.seconds()), &w)
                }
                In::Twist(id, tw) => {
                    let h = &tw.header;
                    let Some(b) = stamp_ok(&names[id], h).then(|| lookup(&tf, &names[id], &base, &h.frame_id, h)).flatten() else {
                        rejected += 1;
                        continue;
                    };
                    fuser.push_twist_from(id, twist_from_msg(&tw.twist, h.stamp.seconds()), &b)
                }
                In::SetPose(p) => {
                    let h = &p.header;
                    let Some(w) = stamp_ok("set_pose", h).then(|| lookup(&tf, "set_pose", &world, &h.frame_id, h)).flatten() else {
                        rejected += 1;
                        continue;
                    };
                    let mut m = pose_from_msg(&p.pose, h.stamp.seconds());
                    let moved = w * Isometry3::from_parts(m.position.into(), UnitQuaternion::new_normalize(m.orientation.into_inner()));
                    (m.position, m.orientation) = (moved.translation.vector, moved.rotation);
                    let r = fuser.set_pose(&m);
                    if r.is_ok() {
                        ros_info!("ekf_node: set_pose: the filter restarted at ({:.3}, {:.3}, {:.3})", m.position.x, m.position.y, m.position.z);
                        last_pub = f64::NEG_INFINITY;
                    }
                    r
                }
            };
            if let Err(e) = r {
                rejected += 1;
                log_rejection(&e);
            }
        }
        for r in fuser.process() {
            log_rejection(&r);
        }
        // the batch's time shared out over the messages it took
        let ms = t0.elapsed().as_secs_f64() * 1e3 / taken.max(1) as f64;
        stats.processed_many(taken - rejected, ms * (taken - rejected) as f64);
        stats.dropped += rejected;
        if fuser.stats.resets != resets {
            resets = fuser.stats.resets;
            rosrust::ros_warn!("ekf_node: time jumped back; filter reset, starting again at the next measurement");
            last_pub = f64::NEG_INFINITY;
        }
        if fuser.publishable() {
            let now = rosrust::now().seconds();
            let stale = fuser.stale(now.max(fuser.time()));
            if !stale.is_empty() && now > 0.0 {
                ros_warn_throttle!(5.0, "ekf_node: no recent data from {} (timeout {} s); predicting", stale.join(", "), cfg.sensor_timeout);
            }
            // new data: the estimate at its stamp (or at the clock, predict_to_current_time).
            // Unlike robot_localization, no prediction is published when no data came for
            // sensor_timeout: a simulator or bag that publishes in bursts would get estimates
            // stamped ahead of its data (docs/ekf.md)
            let at = (fuser.time() > last_pub).then(|| if cfg.predict_to_current_time { now.max(fuser.time()) } else { fuser.time() });
            if let Some(e) = at.and_then(|t| fuser.estimate_at(t)) {
                last_pub = e.stamp;
                let _ = odom_pub.send(odometry(&e, &world, &base));
                if let Some(p) = &accel_pub {
                    let _ = p.send(accel(&e, &base));
                }
                if cfg.publish_tf {
                    publish_tf(&tf_pub, &tf, &cfg, &e, (&world, &odom, &base));
                }
            }
        }
        // wall-clock pacing: output follows the data's stamps, and a paused /clock (a bag
        // that ended) must not block shutdown
        std::thread::sleep(period);
    }
}

/// world -> base_link, or with world = map, map -> odom through the odom -> base_link that
/// another source (an odom-frame filter) publishes, as robot_localization does.
fn publish_tf(pubr: &rosrust::Publisher<tf2_msgs::TFMessage>, tf: &Mutex<TfBuffer>, cfg: &EkfConfig, e: &snow_ekf::Estimate, (world, odom, base): (&str, &str, &str)) {
    let world_from_base = pose_of(e);
    let t = if world == odom {
        transform(e, world, base, &world_from_base, cfg.transform_time_offset)
    } else {
        let ns = snow_common::stamp::Stamp::from_secs(e.stamp).nanos().max(0) as u64;
        let odom_from_base = match tf.lock().unwrap().lookup(odom, base, ns) {
            Ok(t) => t,
            Err(err) => {
                snow_msgs::log::warn("ekf: map tf", format!("not publishing {world} -> {odom}: no {odom} -> {base} ({err})"));
                return;
            }
        };
        transform(e, world, odom, &(world_from_base * odom_from_base.inverse()), cfg.transform_time_offset)
    };
    let _ = pubr.send(tf2_msgs::TFMessage { transforms: vec![t] });
}
