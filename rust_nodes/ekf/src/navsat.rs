//! navsat_transform_node's conversions, as robot_localization's: NavSatFix to a position in an
//! EKF's world frame and back, through a Cartesian frame (UTM, or with `use_local_cartesian` a
//! local tangent plane at the datum) and the robot's pose in both frames at one instant: where
//! the first fix (or the `datum`) puts it, headed as the IMU (or the odometry) says, and where
//! the world frame's odometry puts it. UTM is the `geodesy` crate's (Krüger's series); the tests
//! hold it to GeographicLib's GeoConvert and CartConvert.
use crate::params::{boolean, num, numbers, string};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use serde_yaml::Mapping;
use snow_common::geodesy::{EnuFrame, Geodetic};

#[derive(Clone, Debug, PartialEq)]
pub struct NavSatConfig {
    /// Rate of the main loop (Hz).
    pub frequency: f64,
    /// Seconds after the first fix before the transform is computed.
    pub delay: f64,
    /// Added, with `yaw_offset`, to the IMU's yaw to make it ENU (0 facing east), rad.
    pub magnetic_declination_radians: f64,
    pub yaw_offset: f64,
    /// The output's z set to 0.
    pub zero_altitude: bool,
    /// Publish gps/filtered: odometry/filtered back as latitude and longitude.
    pub publish_filtered_gps: bool,
    /// Broadcast world_frame -> utm (or local_enu) on /tf.
    pub broadcast_cartesian_transform: bool,
    /// ... as utm -> world_frame instead.
    pub broadcast_cartesian_transform_as_parent_frame: bool,
    /// The heading from odometry/filtered instead of the IMU (it must be world-referenced).
    pub use_odometry_yaw: bool,
    /// Take the Cartesian origin and heading from `datum` instead of the first fix.
    pub wait_for_datum: bool,
    /// [latitude deg, longitude deg, heading rad (0 = east)] (with `wait_for_datum`), and (this
    /// project's) a fourth value: the altitude of the world frame's origin (m; default 0).
    pub datum: Vec<f64>,
    /// A local tangent plane at the datum (or the first fix) instead of UTM.
    pub use_local_cartesian: bool,
    /// UTM zone forced (this project's parameter; robot_localization's setUTMZone service):
    /// "32N", "33S"; empty = the zone of the first fix (or the datum).
    pub utm_zone: String,
}

impl Default for NavSatConfig {
    fn default() -> Self {
        NavSatConfig {
            frequency: 10.0,
            delay: 0.0,
            magnetic_declination_radians: 0.0,
            yaw_offset: 0.0,
            zero_altitude: false,
            publish_filtered_gps: false,
            broadcast_cartesian_transform: false,
            broadcast_cartesian_transform_as_parent_frame: false,
            use_odometry_yaw: false,
            wait_for_datum: false,
            datum: Vec::new(),
            use_local_cartesian: false,
            utm_zone: String::new(),
        }
    }
}

/// The UAV's configuration, config/navsat.yaml: what ekf.launch loads and the offline
/// evaluations convert fixes with.
pub const UAV_YAML: &str = include_str!("../../../config/navsat.yaml");

impl NavSatConfig {
    /// config/navsat.yaml parsed (without warnings: a test holds it).
    pub fn uav() -> NavSatConfig {
        parse(&serde_yaml::from_str(UAV_YAML).expect("config/navsat.yaml is YAML")).expect("config/navsat.yaml parses").0
    }
}

/// Parameters from the node's private namespace, robot_localization's names
/// (`broadcast_utm_transform` and `broadcast_utm_transform_as_parent_frame` are the older names
/// of the cartesian ones); a warning per unknown name.
pub fn parse(params: &Mapping) -> Result<(NavSatConfig, Vec<String>), String> {
    let mut c = NavSatConfig::default();
    let mut warn = Vec::new();
    for (k, v) in params {
        let Some(n) = k.as_str() else { continue };
        match n {
            "frequency" => c.frequency = num(n, v)?,
            "delay" => c.delay = num(n, v)?,
            "magnetic_declination_radians" => c.magnetic_declination_radians = num(n, v)?,
            "yaw_offset" => c.yaw_offset = num(n, v)?,
            "zero_altitude" => c.zero_altitude = boolean(n, v)?,
            "publish_filtered_gps" => c.publish_filtered_gps = boolean(n, v)?,
            "broadcast_cartesian_transform" | "broadcast_utm_transform" => c.broadcast_cartesian_transform = boolean(n, v)?,
            "broadcast_cartesian_transform_as_parent_frame" | "broadcast_utm_transform_as_parent_frame" => c.broadcast_cartesian_transform_as_parent_frame = boolean(n, v)?,
            "use_odometry_yaw" => c.use_odometry_yaw = boolean(n, v)?,
            "wait_for_datum" => c.wait_for_datum = boolean(n, v)?,
            "datum" => c.datum = numbers(n, v)?,
            "use_local_cartesian" => c.use_local_cartesian = boolean(n, v)?,
            "utm_zone" => c.utm_zone = string(n, v)?,
            "transform_timeout" => {
                num(n, v)?;
            }
            _ => warn.push(format!("{n}: unknown parameter; ignored")),
        }
    }
    if !(c.frequency > 0.0) {
        return Err(format!("frequency must be positive, not {}", c.frequency));
    }
    if c.wait_for_datum && !(c.datum.len() == 3 || c.datum.len() == 4) {
        return Err("datum: [latitude, longitude, heading] or [latitude, longitude, heading, altitude] with wait_for_datum (the datum service is not offered)".into());
    }
    if !c.utm_zone.is_empty() {
        parse_zone(&c.utm_zone)?;
    }
    Ok((c, warn))
}

/// "32N" -> (32, north).
pub fn parse_zone(s: &str) -> Result<(u8, bool), String> {
    let t = s.trim().to_ascii_uppercase();
    let (num, hemi) = t.split_at(t.len().saturating_sub(1));
    let zone: u8 = num.parse().map_err(|_| format!("utm_zone: {s:?} is not a zone like 32N or 33S"))?;
    if !(1..=60).contains(&zone) || !(hemi == "N" || hemi == "S") {
        return Err(format!("utm_zone: {s:?} is not a zone like 32N or 33S"));
    }
    Ok((zone, hemi == "N"))
}

/// The standard UTM zone of a position, with the exceptions of southern Norway (32V) and
/// Svalbard (31X-37X), as GeographicLib's standard zone (no UPS: |lat| < 84 / 80).
pub fn utm_zone(lat_deg: f64, lon_deg: f64) -> (u8, bool) {
    let lon = (lon_deg + 180.0).rem_euclid(360.0) - 180.0;
    let mut zone = ((lon + 180.0) / 6.0).floor() as i32 + 1;
    if (56.0..64.0).contains(&lat_deg) && (3.0..12.0).contains(&lon) {
        zone = 32;
    }
    if (72.0..84.0).contains(&lat_deg) && lon >= 0.0 && lon < 42.0 {
        zone = match lon {
            l if l < 9.0 => 31,
            l if l < 21.0 => 33,
            l if l < 33.0 => 35,
            _ => 37,
        };
    }
    (zone.clamp(1, 60) as u8, lat_deg >= 0.0)
}

/// One UTM zone's projection.
pub struct Utm {
    pub zone: u8,
    pub north: bool,
    ctx: geodesy::prelude::Minimal,
    op: geodesy::prelude::OpHandle,
}

impl Utm {
    pub fn new(zone: u8, north: bool) -> Result<Utm, String> {
        use geodesy::prelude::*;
        let mut ctx = Minimal::new();
        let def = format!("utm zone={zone}{}", if north { "" } else { " south" });
        let op = ctx.op(&def).map_err(|e| format!("{def}: {e}"))?;
        Ok(Utm { zone, north, ctx, op })
    }

    /// (easting, northing) in metres.
    pub fn forward(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        use geodesy::prelude::*;
        let mut d = [Coor2D::geo(lat_deg, lon_deg)];
        let _ = self.ctx.apply(self.op, Fwd, &mut d);
        (d[0][0], d[0][1])
    }

    /// (latitude, longitude) in degrees.
    pub fn inverse(&self, easting: f64, northing: f64) -> (f64, f64) {
        use geodesy::prelude::*;
        let mut d = [Coor2D::raw(easting, northing)];
        let _ = self.ctx.apply(self.op, Inv, &mut d);
        (d[0][1].to_degrees(), d[0][0].to_degrees())
    }
}

/// The Cartesian frame fixes are taken through.
pub enum Cartesian {
    /// Easting, northing, altitude.
    Utm(Utm),
    /// East, north, up about a datum.
    Local(EnuFrame),
}

impl Cartesian {
    /// The frame's name on /tf: `utm` or `local_enu`, as robot_localization's.
    pub fn frame_id(&self) -> &'static str {
        match self {
            Cartesian::Utm(_) => "utm",
            Cartesian::Local(_) => "local_enu",
        }
    }

    pub fn to_xyz(&self, g: &Geodetic) -> Vector3<f64> {
        match self {
            Cartesian::Utm(u) => {
                let (e, n) = u.forward(g.lat_deg, g.lon_deg);
                Vector3::new(e, n, g.alt_m)
            }
            Cartesian::Local(f) => f.to_enu(g),
        }
    }

    pub fn to_geodetic(&self, p: &Vector3<f64>) -> Geodetic {
        match self {
            Cartesian::Utm(u) => {
                let (lat, lon) = u.inverse(p.x, p.y);
                Geodetic { lat_deg: lat, lon_deg: lon, alt_m: p.z }
            }
            Cartesian::Local(f) => f.to_geodetic(p),
        }
    }
}

/// A fix in the world frame: position and its row-major 3x3 covariance.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldFix {
    pub stamp: f64,
    pub position: Vector3<f64>,
    pub covariance: [f64; 9],
}

/// The transform's state: what has been heard, and once all is there, world <- Cartesian.
pub struct NavSat {
    pub cfg: NavSatConfig,
    cart: Option<Cartesian>,
    world_from_cart: Option<Isometry3<f64>>,
    /// The IMU's latest orientation (ENU once corrected).
    imu: Option<UnitQuaternion<f64>>,
    /// odometry/filtered's latest pose in the world frame.
    odom: Option<Isometry3<f64>>,
    first_fix: Option<f64>,
}

fn yaw_only(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(0.0, 0.0, q.euler_angles().2)
}

impl NavSat {
    pub fn new(cfg: NavSatConfig) -> NavSat {
        NavSat { cfg, cart: None, world_from_cart: None, imu: None, odom: None, first_fix: None }
    }

    pub fn on_imu(&mut self, q: UnitQuaternion<f64>) {
        self.imu = Some(q);
    }

    pub fn on_odometry(&mut self, world_pose: Isometry3<f64>) {
        self.odom = Some(world_pose);
    }

    /// world <- Cartesian, once computed.
    pub fn transform(&self) -> Option<(Isometry3<f64>, &'static str)> {
        Some((self.world_from_cart?, self.cart.as_ref()?.frame_id()))
    }

    fn cartesian_at(&self, lat: f64, lon: f64, alt: f64) -> Result<Cartesian, String> {
        if self.cfg.use_local_cartesian {
            return Ok(Cartesian::Local(EnuFrame::new(Geodetic { lat_deg: lat, lon_deg: lon, alt_m: alt })));
        }
        let (zone, north) = if self.cfg.utm_zone.is_empty() { utm_zone(lat, lon) } else { parse_zone(&self.cfg.utm_zone)? };
        Ok(Cartesian::Utm(Utm::new(zone, north)?))
    }

    /// The robot's heading in the Cartesian frame (ENU), from the IMU corrected by the
    /// declination and the offset, or from the odometry.
    fn heading(&self) -> Option<UnitQuaternion<f64>> {
        if self.cfg.use_odometry_yaw {
            return self.odom.map(|p| yaw_only(&p.rotation));
        }
        let q = yaw_only(&self.imu?);
        Some(UnitQuaternion::from_euler_angles(0.0, 0.0, self.cfg.magnetic_declination_radians + self.cfg.yaw_offset) * q)
    }

    /// Compute world <- Cartesian if everything is there: at the datum (its heading, the world
    /// origin), or at this fix (the IMU's heading, the odometry's pose with roll and pitch left
    /// out, as robot_localization).
    fn try_transform(&mut self, g: &Geodetic, stamp: f64) -> Result<(), String> {
        if self.cfg.wait_for_datum {
            let d = &self.cfg.datum;
            let alt = d.get(3).copied().unwrap_or(0.0);
            let cart = self.cartesian_at(d[0], d[1], alt)?;
            let mut p = cart.to_xyz(&Geodetic { lat_deg: d[0], lon_deg: d[1], alt_m: alt });
            if self.cfg.zero_altitude {
                p.z = 0.0;
            }
            let pose = Isometry3::from_parts(Translation3::from(p), UnitQuaternion::from_euler_angles(0.0, 0.0, d[2]));
            self.world_from_cart = Some(pose.inverse());
            self.cart = Some(cart);
            return Ok(());
        }
        let first = *self.first_fix.get_or_insert(stamp);
        let (Some(heading), Some(odom)) = (self.heading(), self.odom) else { return Ok(()) };
        if stamp - first < self.cfg.delay {
            return Ok(());
        }
        let cart = self.cartesian_at(g.lat_deg, g.lon_deg, g.alt_m)?;
        let mut p = cart.to_xyz(g);
        if self.cfg.zero_altitude {
            p.z = 0.0;
        }
        let cart_pose = Isometry3::from_parts(Translation3::from(p), heading);
        let mut world_pose = Isometry3::from_parts(odom.translation, yaw_only(&odom.rotation));
        if self.cfg.zero_altitude {
            world_pose.translation.z = 0.0;
        }
        self.world_from_cart = Some(world_pose * cart_pose.inverse());
        self.cart = Some(cart);
        Ok(())
    }

    /// A fix (status >= 0, finite) in the world frame: None until the transform is known.
    pub fn on_fix(&mut self, stamp: f64, g: &Geodetic, covariance: &[f64; 9]) -> Result<Option<WorldFix>, String> {
        if ![g.lat_deg, g.lon_deg, g.alt_m].iter().all(|v| v.is_finite()) || g.lat_deg.abs() > 90.0 || covariance.iter().any(|v| !v.is_finite()) {
            return Err("dropping fix: non-finite or impossible position or covariance".into());
        }
        if self.world_from_cart.is_none() {
            self.try_transform(g, stamp)?;
        }
        let (Some(t), Some(cart)) = (self.world_from_cart, self.cart.as_ref()) else { return Ok(None) };
        let mut p = t * nalgebra::Point3::from(cart.to_xyz(g));
        if self.cfg.zero_altitude {
            p.z = 0.0;
        }
        let r = t.rotation.to_rotation_matrix().into_inner();
        let c = r * Matrix3::from_row_slice(covariance) * r.transpose();
        let mut cov = [0.0; 9];
        for i in 0..3 {
            for j in 0..3 {
                cov[i * 3 + j] = c[(i, j)];
            }
        }
        Ok(Some(WorldFix { stamp, position: p.coords, covariance: cov }))
    }

    /// A position in the world frame (odometry/filtered) as latitude, longitude, altitude.
    pub fn to_geodetic(&self, world: &Vector3<f64>) -> Option<Geodetic> {
        let (t, cart) = (self.world_from_cart?, self.cart.as_ref()?);
        Some(cart.to_geodetic(&(t.inverse() * nalgebra::Point3::from(*world)).coords))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// GeographicLib's answer to `program args` for `input`, its words (Debian's
    /// geographiclib-tools, installed by scripts/setup.sh).
    fn geographiclib_words(program: &str, args: &[&str], input: &str) -> Vec<String> {
        use std::io::Write;
        let mut child = std::process::Command::new(program)
            .args(args)
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("{program}: {e} (install geographiclib-tools: scripts/setup.sh)"));
        child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
        let out = child.wait_with_output().unwrap();
        String::from_utf8(out.stdout).unwrap().split_whitespace().map(String::from).collect()
    }

    /// The numbers of it.
    fn geographiclib(program: &str, args: &[&str], input: &str) -> Vec<f64> {
        geographiclib_words(program, args, input).iter().filter_map(|w| w.parse().ok()).collect()
    }

    #[test]
    fn utm_agrees_with_geographiclib_to_a_centimetre_in_both_hemispheres_and_across_zone_edges() {
        // several latitudes, both hemispheres, a zone's edges (5.999 and 6.001 deg east), the
        // Norway exception, far from the central meridian in a forced zone
        let points = [(46.55, 8.05), (0.5, -78.5), (-33.9, 18.4), (-54.8, -68.3), (70.0, 23.0), (10.0, 5.999), (10.0, 6.001), (60.0, 5.0), (-12.0, 130.9)];
        for (lat, lon) in points {
            let (zone, north) = utm_zone(lat, lon);
            // GeoConvert -u prints "32n 427171.7307 5155597.5578"
            let words = geographiclib_words("GeoConvert", &["-u", "-p", "4"], &format!("{lat} {lon}\n"));
            assert_eq!(parse_zone(&words[0]).unwrap(), (zone, north), "zone of ({lat}, {lon})");
            let g: Vec<f64> = words[1..].iter().map(|w| w.parse().unwrap()).collect();
            let u = Utm::new(zone, north).unwrap();
            let (e, n) = u.forward(lat, lon);
            assert!((e - g[0]).abs() < 0.01 && (n - g[1]).abs() < 0.01, "({lat}, {lon}): {e}, {n} vs {g:?}");
            let (la, lo) = u.inverse(e, n);
            assert!((la - lat).abs() < 1e-9 && (lo - lon).abs() < 1e-9);
        }
        // a zone forced one away from the point's own (3.5 degrees from its central meridian)
        let g = geographiclib("GeoConvert", &["-u", "-z", "33s", "-p", "4"], "-33.9 18.4\n");
        let (e, n) = Utm::new(33, false).unwrap().forward(-33.9, 18.4);
        assert!((e - g[0]).abs() < 0.01 && (n - g[1]).abs() < 0.01, "forced 33S: {e}, {n} vs {g:?}");
    }

    #[test]
    fn the_local_tangent_plane_agrees_with_geographiclibs_local_cartesian() {
        for (lat0, lon0, h0) in [(46.55, 8.05, 2400.0), (-33.9, 18.4, 10.0), (64.1, -21.9, 50.0)] {
            let f = EnuFrame::new(Geodetic { lat_deg: lat0, lon_deg: lon0, alt_m: h0 });
            for (dlat, dlon, dh) in [(0.001, 0.002, 30.0), (-0.01, 0.005, -5.0), (0.02, -0.03, 200.0)] {
                let g = Geodetic { lat_deg: lat0 + dlat, lon_deg: lon0 + dlon, alt_m: h0 + dh };
                let r = geographiclib("CartConvert", &["-l", &lat0.to_string(), &lon0.to_string(), &h0.to_string()], &format!("{} {} {}\n", g.lat_deg, g.lon_deg, g.alt_m));
                let p = f.to_enu(&g);
                assert!((p - Vector3::new(r[0], r[1], r[2])).norm() < 0.01, "{p} vs {r:?}");
            }
        }
    }

    #[test]
    fn a_fix_lands_where_the_odometry_puts_the_robot_and_filtered_positions_go_back() {
        // the robot at (3, 4) in odom, yawed 0.3 rad there; the IMU says it faces 1.0 rad from
        // east: the world frame is turned by -0.7 from ENU
        let mut n = NavSat::new(NavSatConfig::default());
        n.on_imu(UnitQuaternion::from_euler_angles(0.02, -0.01, 1.0));
        n.on_odometry(Isometry3::new(Vector3::new(3.0, 4.0, 1.0), Vector3::new(0.0, 0.0, 0.3)));
        let g0 = Geodetic { lat_deg: 46.55, lon_deg: 8.05, alt_m: 2400.0 };
        let c = [0.09, 0.0, 0.0, 0.0, 0.09, 0.0, 0.0, 0.0, 0.25];
        let f0 = n.on_fix(1.0, &g0, &c).unwrap().unwrap();
        assert!((f0.position - Vector3::new(3.0, 4.0, 1.0)).norm() < 1e-6, "{}", f0.position);
        // 10 m east of the first fix: 10 m along ENU x, i.e. -0.7 rad turned in the world frame
        let utm = Utm::new(32, true).unwrap();
        let (e, nn) = utm.forward(g0.lat_deg, g0.lon_deg);
        let (lat, lon) = utm.inverse(e + 10.0, nn);
        let f1 = n.on_fix(2.0, &Geodetic { lat_deg: lat, lon_deg: lon, alt_m: 2400.0 }, &c).unwrap().unwrap();
        let expect = Vector3::new(3.0 + 10.0 * (-0.7f64).cos(), 4.0 + 10.0 * (-0.7f64).sin(), 1.0);
        assert!((f1.position - expect).norm() < 1e-6, "{} vs {expect}", f1.position);
        // the covariance turned with it (isotropic horizontally: unchanged)
        assert!((f1.covariance[0] - 0.09).abs() < 1e-12 && (f1.covariance[8] - 0.25).abs() < 1e-12);
        // back: gps/filtered
        let back = n.to_geodetic(&expect).unwrap();
        assert!((back.lat_deg - lat).abs() < 1e-9 && (back.lon_deg - lon).abs() < 1e-9 && (back.alt_m - 2400.0).abs() < 1e-6);
        // bad fixes are errors, and no transform without a heading
        assert!(n.on_fix(3.0, &Geodetic { lat_deg: f64::NAN, ..g0 }, &c).is_err());
        let mut m = NavSat::new(NavSatConfig::default());
        m.on_odometry(Isometry3::identity());
        assert_eq!(m.on_fix(1.0, &g0, &c).unwrap(), None, "no IMU yet");
    }

    #[test]
    fn a_datum_fixes_the_world_origin_and_its_heading() {
        let cfg = NavSatConfig { wait_for_datum: true, datum: vec![46.55, 8.05, 0.0, 2400.0], use_local_cartesian: true, ..Default::default() };
        let mut n = NavSat::new(cfg);
        let g = Geodetic { lat_deg: 46.55 + 1.0 / 60.0, lon_deg: 8.05, alt_m: 2412.0 };
        let f = n.on_fix(1.0, &g, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]).unwrap().expect("no IMU or odometry needed with a datum");
        // the same local ENU as snow_common::geodesy's about that datum (what gps0 fuses)
        let enu = EnuFrame::new(Geodetic { lat_deg: 46.55, lon_deg: 8.05, alt_m: 2400.0 }).to_enu(&g);
        assert!((f.position - enu).norm() < 1e-9 && (f.position.y - 1853.0).abs() < 5.0 && (f.position.z - 12.0).abs() < 0.5, "{}", f.position);
        let (cfg, w) = parse(&serde_yaml::from_str("frequency: 30\ndelay: 3.0\nmagnetic_declination_radians: 0\nbroadcast_utm_transform: true\nutm_zone: 32N\nfoo: 1\n").unwrap()).unwrap();
        assert!(cfg.broadcast_cartesian_transform && cfg.delay == 3.0 && cfg.utm_zone == "32N");
        assert_eq!(w, vec!["foo: unknown parameter; ignored".to_string()]);
        assert!(parse(&serde_yaml::from_str("utm_zone: 61Q\n").unwrap()).is_err());
        let (uav, w) = parse(&serde_yaml::from_str(UAV_YAML).unwrap()).unwrap();
        assert!(w.is_empty() && uav.wait_for_datum && uav.datum.len() == 4, "config/navsat.yaml: {w:?}");
    }
}
