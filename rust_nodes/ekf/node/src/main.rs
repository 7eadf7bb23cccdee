//! ekf_node: fuses /uav/imu/data and /uav/gps/fix into /uav/odometry/filtered
//! (nav_msgs/Odometry in odom, with covariance) and the TF odom -> uav/base_link.
//! Its work goes on /diagnostics once a second (messages fused, rejected; CPU).
//!
//! Parameters: ~config, a YAML file with robot_localization-like names (default: the package's
//! config/ekf.yaml, which documents every default); fields left out keep their defaults.
use rosrust::{ros_info, ros_warn_throttle};
use snow_ekf::{EkfConfig, Fuser, Rejection};
use snow_ekf_node::{gps_from_msg, gps_note, imu_from_msg, imu_note, odometry, transform};
use snow_msgs::msg::{nav_msgs, sensor_msgs, tf2_msgs};
use std::sync::mpsc;
use std::time::Duration;

enum In {
    Imu(sensor_msgs::Imu),
    Gps(sensor_msgs::NavSatFix),
}

fn log_rejection(r: &Rejection) {
    // rate-limited per kind, so one kind of problem cannot hide another
    match r {
        Rejection::NonFinite { .. } | Rejection::Implausible { .. } | Rejection::Singular { .. } | Rejection::BadQuaternion => snow_msgs::log::error(r.kind(), r),
        Rejection::NoFix | Rejection::Late { .. } | Rejection::Gated { .. } => snow_msgs::log::warn(r.kind(), r),
    }
}

/// A message's stamp against the node's clock: zero, far ahead or stale ones are dropped here
/// (taken as the filter's time they would reset it, or make every good message late).
fn stamp_ok(sensor: &str, h: &snow_msgs::msg::std_msgs::Header) -> bool {
    match snow_msgs::sync::against_clock(h.stamp.nanos().max(0) as u64, snow_msgs::sync::now_ns()) {
        Ok(()) => true,
        Err(e) => {
            snow_msgs::log::error(&format!("ekf: {sensor} {}", e.kind()), format!("{sensor}: {e}"));
            false
        }
    }
}

fn main() {
    snow_msgs::init_logging();
    rosrust::init("ekf_node");
    let path = rosrust::param("~config").and_then(|p| p.get::<String>().ok()).unwrap_or_default();
    let cfg: EkfConfig = if path.is_empty() {
        EkfConfig::default()
    } else {
        match snow_common::config::load_yaml(std::path::Path::new(&path)) {
            Ok(c) => c,
            Err(e) => {
                rosrust::ros_fatal!("cannot load ~config {path}: {e:#}");
                std::process::exit(2);
            }
        }
    };
    if !(cfg.frequency > 0.0) {
        rosrust::ros_fatal!("frequency must be positive, not {}", cfg.frequency);
        std::process::exit(2);
    }
    let odom_pub = rosrust::publish::<nav_msgs::Odometry>("/uav/odometry/filtered", 10).unwrap();
    let tf_pub = rosrust::publish::<tf2_msgs::TFMessage>("/tf", 100).unwrap();
    let (tx, rx) = mpsc::channel::<In>();
    let t1 = tx.clone();
    let _imu = rosrust::subscribe(&cfg.imu0, 200, move |m: sensor_msgs::Imu| {
        let _ = t1.send(In::Imu(m));
    })
    .unwrap();
    let _gps = rosrust::subscribe(&cfg.gps0, 20, move |m: sensor_msgs::NavSatFix| {
        let _ = tx.send(In::Gps(m));
    })
    .unwrap();
    ros_info!("ekf_node: {} + {} -> /uav/odometry/filtered at {} Hz, datum {:?}", cfg.imu0, cfg.gps0, cfg.frequency, cfg.datum);
    let (odom_frame, base_frame) = (cfg.odom_frame.clone(), cfg.base_link_frame.clone());
    let mut fuser = Fuser::new(cfg.clone());
    let period = Duration::from_secs_f64(1.0 / cfg.frequency);
    let mut last_pub = f64::NEG_INFINITY;
    let mut resets = 0;
    let mut stats = snow_msgs::diagnostics::WorkStats::advertised("ekf: IMU and GPS messages");
    while rosrust::is_ok() {
        stats.publish_due();
        let t0 = std::time::Instant::now();
        let (mut taken, mut rejected) = (0u64, 0u64);
        for m in rx.try_iter() {
            taken += 1;
            let r = match m {
                In::Imu(i) if !stamp_ok("IMU", &i.header) => {
                    rejected += 1;
                    continue;
                }
                In::Gps(g) if !stamp_ok("GPS", &g.header) => {
                    rejected += 1;
                    continue;
                }
                In::Imu(i) => {
                    if let Some(n) = imu_note(&i) {
                        snow_msgs::log::warn("ekf: IMU zero covariance", &n);
                    }
                    fuser.push_imu(imu_from_msg(&i))
                }
                In::Gps(g) => {
                    if let Some(n) = gps_note(&g) {
                        snow_msgs::log::warn("ekf: GPS zero covariance", &n);
                    }
                    fuser.push_gps(gps_from_msg(&g))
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
            rosrust::ros_warn!("ekf_node: time jumped back; filter reset, waiting for a GPS fix");
            last_pub = f64::NEG_INFINITY;
        }
        if fuser.initialized() {
            let now = rosrust::now().seconds();
            let stale = fuser.stale(now.max(fuser.time()));
            if !stale.is_empty() && now > 0.0 {
                ros_warn_throttle!(5.0, "ekf_node: no recent data from {} (timeout {} s); predicting", stale.join(", "), cfg.sensor_timeout);
            }
            if fuser.time() > last_pub {
                if let Some(e) = fuser.estimate_at(fuser.time()) {
                    last_pub = fuser.time();
                    let _ = odom_pub.send(odometry(&e, &odom_frame, &base_frame));
                    let _ = tf_pub.send(tf2_msgs::TFMessage { transforms: vec![transform(&e, &odom_frame, &base_frame)] });
                }
            }
        }
        // wall-clock pacing: output follows the data's stamps, and a paused /clock (a bag
        // that ended) must not block shutdown
        std::thread::sleep(period);
    }
}
