//! navsat_transform_node: robot_localization's navsat_transform_node interface on
//! `snow_ekf::navsat`. Subscribes `imu/data` (sensor_msgs/Imu), `odometry/filtered`
//! (nav_msgs/Odometry, the EKF's output in its world frame) and `gps/fix` (sensor_msgs/NavSatFix);
//! publishes `odometry/gps` (nav_msgs/Odometry: each fix in the world frame, for an EKF's
//! `odomN` with x, y (and z) selected), `gps/filtered` (sensor_msgs/NavSatFix, with
//! `publish_filtered_gps`) and, with `broadcast_cartesian_transform`, the TF world_frame -> utm
//! (or local_enu). Relative names: remap them. Parameters (docs/ekf.md): the node's private
//! namespace, robot_localization's names; unknown ones are warned about by name.
use nalgebra::{Isometry3, UnitQuaternion};
use rosrust::ros_info;
use snow_common::geodesy::Geodetic;
use snow_ekf::navsat::{parse, NavSat};
use snow_msgs::msg::{geometry_msgs::Point, nav_msgs, sensor_msgs, std_msgs::Header, tf2_msgs};
use snow_msgs::sync::StampGuard;
use std::sync::{Arc, Mutex};
use std::time::Duration;

fn fatal(msg: impl std::fmt::Display) -> ! {
    rosrust::ros_fatal!("navsat_transform_node: {msg}");
    std::process::exit(2);
}

/// What the callbacks share: the transform, the publishers, the frames odometry/filtered
/// names, and a stamp guard per input.
struct Node {
    nav: NavSat,
    odom_pub: rosrust::Publisher<nav_msgs::Odometry>,
    fix_pub: Option<rosrust::Publisher<sensor_msgs::NavSatFix>>,
    /// The world frame and base_link as odometry/filtered names them.
    frames: (String, String),
    stamps: [StampGuard; 3],
}

impl Node {
    /// The message's stamp judged against the clock and the input's last one; false (logged) to
    /// drop it.
    fn stamp_ok(&mut self, input: usize, topic: &str, h: &Header) -> bool {
        let g = &mut self.stamps[input];
        g.now_ns = snow_msgs::sync::now_ns();
        let ns = h.stamp.nanos().max(0) as u64;
        match g.check(ns) {
            Ok(_) => {
                g.accept(ns);
                true
            }
            Err(e) => {
                snow_msgs::log::error(&format!("navsat: {topic} {}", e.kind()), format!("{topic}: {e}"));
                false
            }
        }
    }

    fn imu(&mut self, m: &sensor_msgs::Imu) {
        if let Err(e) = snow_msgs::valid::imu(m) {
            return snow_msgs::log::error("navsat: imu invalid", format!("dropping imu/data message: {e}"));
        }
        if !self.stamp_ok(0, "imu/data", &m.header) || m.orientation_covariance[0] == -1.0 {
            return;
        }
        let q = &m.orientation;
        self.nav.on_imu(UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)));
    }

    fn odometry(&mut self, o: &nav_msgs::Odometry) {
        if let Err(e) = snow_msgs::valid::odometry(o) {
            return snow_msgs::log::error("navsat: odometry invalid", format!("dropping odometry/filtered message: {e}"));
        }
        if !self.stamp_ok(1, "odometry/filtered", &o.header) {
            return;
        }
        self.frames = (o.header.frame_id.clone(), o.child_frame_id.clone());
        let Some(pose) = snow_msgs::tf::iso_from_pose(&o.pose.pose) else { return };
        self.nav.on_odometry(pose);
        let Some(p) = &self.fix_pub else { return };
        let Some(g) = self.nav.to_geodetic(&pose.translation.vector) else { return };
        let mut f = sensor_msgs::NavSatFix { header: o.header.clone(), latitude: g.lat_deg, longitude: g.lon_deg, altitude: g.alt_m, ..Default::default() };
        f.header.frame_id = o.child_frame_id.clone();
        for i in 0..3 {
            for j in 0..3 {
                f.position_covariance[i * 3 + j] = o.pose.covariance[i * 6 + j];
            }
        }
        f.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_KNOWN;
        let _ = p.send(f);
    }

    fn fix(&mut self, f: &sensor_msgs::NavSatFix) {
        if let Err(e) = snow_msgs::valid::fix(f) {
            return snow_msgs::log::error("navsat: fix invalid", format!("dropping gps/fix message: {e}"));
        }
        if !self.stamp_ok(2, "gps/fix", &f.header) {
            return;
        }
        if f.position_covariance.iter().all(|v| *v == 0.0) {
            snow_msgs::log::warn("navsat: fix zero covariance", "gps/fix: position covariance all zero (unknown): passed on as it is (ekf_node raises it to its min_variance)");
        }
        let g = Geodetic { lat_deg: f.latitude, lon_deg: f.longitude, alt_m: f.altitude };
        match self.nav.on_fix(f.header.stamp.seconds(), &g, &f.position_covariance) {
            Ok(Some(w)) => {
                let mut o = nav_msgs::Odometry { header: f.header.clone(), child_frame_id: self.frames.1.clone(), ..Default::default() };
                o.header.frame_id = self.frames.0.clone();
                o.pose.pose.position = Point { x: w.position.x, y: w.position.y, z: w.position.z };
                o.pose.pose.orientation.w = 1.0;
                for i in 0..3 {
                    for j in 0..3 {
                        o.pose.covariance[i * 6 + j] = w.covariance[i * 3 + j];
                    }
                }
                let _ = self.odom_pub.send(o);
            }
            Ok(None) => {}
            Err(e) => snow_msgs::log::error("navsat: fix invalid", &e),
        }
    }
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
    let period = Duration::from_secs_f64(1.0 / cfg.frequency);
    let broadcast = (cfg.broadcast_cartesian_transform, cfg.broadcast_cartesian_transform_as_parent_frame);
    let local = cfg.use_local_cartesian;
    let node = Arc::new(Mutex::new(Node {
        odom_pub: rosrust::publish("odometry/gps", 10).unwrap(),
        fix_pub: cfg.publish_filtered_gps.then(|| rosrust::publish("gps/filtered", 10).unwrap()),
        nav: NavSat::new(cfg),
        frames: ("odom".into(), "base_link".into()),
        stamps: Default::default(),
    }));
    let tf_pub = rosrust::publish::<tf2_msgs::TFMessage>("/tf", 10).unwrap();
    // each message handled as it comes: a fix waits for no loop (ekf_node's re-order window is
    // 20 ms)
    let (a, b, c) = (node.clone(), node.clone(), node.clone());
    let _imu = rosrust::subscribe("imu/data", 10, move |m: sensor_msgs::Imu| a.lock().unwrap().imu(&m)).unwrap();
    let _odom = rosrust::subscribe("odometry/filtered", 10, move |m: nav_msgs::Odometry| b.lock().unwrap().odometry(&m)).unwrap();
    let _fix = rosrust::subscribe("gps/fix", 10, move |m: sensor_msgs::NavSatFix| c.lock().unwrap().fix(&m)).unwrap();
    ros_info!("navsat_transform_node: imu/data, odometry/filtered, gps/fix -> odometry/gps ({})", if local { "local tangent plane" } else { "UTM" });
    let mut announced = false;
    while rosrust::is_ok() {
        let known = {
            let n = node.lock().unwrap();
            n.nav.transform().map(|(t, cart)| (t, cart, n.frames.0.clone()))
        };
        if let Some((t, cart_frame, world)) = known {
            if !announced {
                announced = true;
                ros_info!("navsat_transform_node: the transform {world} <- {cart_frame} is known");
            }
            if broadcast.0 {
                let ns = rosrust::now().nanos().max(0) as u64;
                let (parent, child, m): (&str, &str, Isometry3<f64>) = if broadcast.1 { (cart_frame, &world, t.inverse()) } else { (&world, cart_frame, t) };
                let _ = tf_pub.send(tf2_msgs::TFMessage { transforms: vec![snow_msgs::tf::transform_msg(parent, child, ns, &m)] });
            }
        }
        std::thread::sleep(period);
    }
}
