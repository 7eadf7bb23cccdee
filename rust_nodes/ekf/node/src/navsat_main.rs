//! navsat_transform_node: robot_localization's navsat_transform_node interface on
//! `snow_ekf::navsat`. Subscribes `imu/data` (sensor_msgs/Imu), `odometry/filtered`
//! (nav_msgs/Odometry, the EKF's output in its world frame) and `gps/fix` (sensor_msgs/NavSatFix);
//! publishes `odometry/gps` (nav_msgs/Odometry: each fix in the world frame, for an EKF's
//! `odomN` with x, y (and z) selected), `gps/filtered` (sensor_msgs/NavSatFix, with
//! `publish_filtered_gps`) and, with `broadcast_cartesian_transform`, the TF world_frame -> utm
//! (or local_enu). Relative names: remap them. Parameters (docs/ekf.md): the node's private
//! namespace, robot_localization's names; unknown ones are warned about by name.
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rosrust::ros_info;
use snow_common::geodesy::Geodetic;
use snow_ekf::navsat::{parse, NavSat};
use snow_msgs::msg::{nav_msgs, sensor_msgs, tf2_msgs};
use std::sync::mpsc;
use std::time::Duration;

enum In {
    Imu(sensor_msgs::Imu),
    Odom(nav_msgs::Odometry),
    Fix(sensor_msgs::NavSatFix),
}

fn fatal(msg: impl std::fmt::Display) -> ! {
    rosrust::ros_fatal!("navsat_transform_node: {msg}");
    std::process::exit(2);
}

fn stamp_ok(what: &str, h: &snow_msgs::msg::std_msgs::Header) -> bool {
    match snow_msgs::sync::against_clock(h.stamp.nanos().max(0) as u64, snow_msgs::sync::now_ns()) {
        Ok(()) => true,
        Err(e) => {
            snow_msgs::log::error(&format!("navsat: {what} {}", e.kind()), format!("{what}: {e}"));
            false
        }
    }
}

fn quat(q: &snow_msgs::msg::geometry_msgs::Quaternion) -> Option<UnitQuaternion<f64>> {
    let raw = nalgebra::Quaternion::new(q.w, q.x, q.y, q.z);
    let n = raw.norm();
    (n.is_finite() && (n - 1.0).abs() < 1e-2).then(|| UnitQuaternion::from_quaternion(raw))
}

fn main() {
    snow_msgs::init_logging();
    rosrust::init("navsat_transform_node");
    let params = match snow_msgs::param_yaml("~") {
        Some(Ok(serde_yaml::Value::Mapping(m))) => m,
        Some(Ok(_)) | None => serde_yaml::Mapping::new(),
        Some(Err(e)) => fatal(format!("reading parameters: {e}")),
    };
    let cfg = match parse(&params) {
        Ok((c, warnings)) => {
            for w in warnings {
                rosrust::ros_warn!("navsat_transform_node: {w}");
            }
            c
        }
        Err(e) => fatal(format!("parameter {e} (docs/ekf.md lists them)")),
    };
    let odom_pub = rosrust::publish::<nav_msgs::Odometry>("odometry/gps", 10).unwrap();
    let fix_pub = cfg.publish_filtered_gps.then(|| rosrust::publish::<sensor_msgs::NavSatFix>("gps/filtered", 10).unwrap());
    let tf_pub = rosrust::publish::<tf2_msgs::TFMessage>("/tf", 10).unwrap();
    let (tx, rx) = mpsc::channel::<In>();
    let (t1, t2) = (tx.clone(), tx.clone());
    let _imu = rosrust::subscribe("imu/data", 10, move |m: sensor_msgs::Imu| drop(t1.send(In::Imu(m)))).unwrap();
    let _odom = rosrust::subscribe("odometry/filtered", 10, move |m: nav_msgs::Odometry| drop(t2.send(In::Odom(m)))).unwrap();
    let _fix = rosrust::subscribe("gps/fix", 10, move |m: sensor_msgs::NavSatFix| drop(tx.send(In::Fix(m)))).unwrap();
    ros_info!("navsat_transform_node: imu/data, odometry/filtered, gps/fix -> odometry/gps ({})", if cfg.use_local_cartesian { "local tangent plane" } else { "UTM" });
    let period = Duration::from_secs_f64(1.0 / cfg.frequency);
    let broadcast = (cfg.broadcast_cartesian_transform, cfg.broadcast_cartesian_transform_as_parent_frame);
    let mut nav = NavSat::new(cfg);
    // the world frame and base_link as odometry/filtered names them
    let mut frames = ("odom".to_string(), "base_link".to_string());
    let mut announced = false;
    while rosrust::is_ok() {
        for m in rx.try_iter() {
            match m {
                In::Imu(i) => match quat(&i.orientation) {
                    Some(q) if stamp_ok("imu", &i.header) => nav.on_imu(q),
                    Some(_) => {}
                    None => snow_msgs::log::error("navsat: imu quaternion", "dropping imu message: orientation not a unit quaternion"),
                },
                In::Odom(o) => {
                    if let Err(e) = snow_msgs::valid::odometry(&o) {
                        snow_msgs::log::error("navsat: odometry invalid", format!("dropping odometry/filtered message: {e}"));
                        continue;
                    }
                    if !stamp_ok("odometry", &o.header) {
                        continue;
                    }
                    frames = (o.header.frame_id.clone(), o.child_frame_id.clone());
                    let Some(pose) = snow_msgs::tf::iso_from_pose(&o.pose.pose) else { continue };
                    nav.on_odometry(pose);
                    if let Some(p) = &fix_pub {
                        let w = pose.translation.vector;
                        if let Some(g) = nav.to_geodetic(&Vector3::new(w.x, w.y, w.z)) {
                            let mut f = sensor_msgs::NavSatFix { header: o.header.clone(), latitude: g.lat_deg, longitude: g.lon_deg, altitude: g.alt_m, ..Default::default() };
                            for i in 0..3 {
                                for j in 0..3 {
                                    f.position_covariance[i * 3 + j] = o.pose.covariance[i * 6 + j];
                                }
                            }
                            f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_KNOWN;
                            f.header.frame_id = frames.1.clone();
                            let _ = p.send(f);
                        }
                    }
                }
                In::Fix(f) => {
                    if f.status.status < 0 {
                        snow_msgs::log::warn("navsat: no fix", "dropping gps/fix message: status says no fix");
                        continue;
                    }
                    if !stamp_ok("gps/fix", &f.header) {
                        continue;
                    }
                    let g = Geodetic { lat_deg: f.latitude, lon_deg: f.longitude, alt_m: f.altitude };
                    match nav.on_fix(f.header.stamp.seconds(), &g, &f.position_covariance) {
                        Ok(Some(w)) => {
                            let mut o = nav_msgs::Odometry { header: f.header.clone(), child_frame_id: frames.1.clone(), ..Default::default() };
                            o.header.frame_id = frames.0.clone();
                            o.pose.pose.position = snow_msgs::msg::geometry_msgs::Point { x: w.position.x, y: w.position.y, z: w.position.z };
                            o.pose.pose.orientation.w = 1.0;
                            for i in 0..3 {
                                for j in 0..3 {
                                    o.pose.covariance[i * 6 + j] = w.covariance[i * 3 + j];
                                }
                            }
                            let _ = odom_pub.send(o);
                        }
                        Ok(None) => {}
                        Err(e) => snow_msgs::log::error("navsat: fix invalid", &e),
                    }
                }
            }
        }
        if let Some((t, cart_frame)) = nav.transform() {
            if !announced {
                announced = true;
                ros_info!("navsat_transform_node: the transform {} <- {cart_frame} is known", frames.0);
            }
            if broadcast.0 {
                let ns = rosrust::now().nanos().max(0) as u64;
                let (parent, child, m): (&str, &str, Isometry3<f64>) = if broadcast.1 { (cart_frame, &frames.0, t.inverse()) } else { (&frames.0, cart_frame, t) };
                let _ = tf_pub.send(tf2_msgs::TFMessage { transforms: vec![snow_msgs::tf::transform_msg(parent, child, ns, &m)] });
            }
        }
        std::thread::sleep(period);
    }
}
