//! Plausibility of incoming messages, shared by every node and by `snow_nav fuzz` (which judges
//! the nodes' outputs with the same checks): finite values, unit quaternions, sizes that agree,
//! magnitudes no vehicle of this project reaches. Each check returns the problem in words that
//! name it ("non-finite", "not a unit quaternion", "implausible", "covariance", "size"), for the
//! node to log and drop the message.
use crate::msg::geometry_msgs::{Point, Pose, Quaternion, Twist, Vector3};
use crate::msg::nav_msgs::{OccupancyGrid, Odometry, Path};
use crate::msg::sensor_msgs::{CameraInfo, Image, Imu, NavSatFix};

/// A quaternion whose norm is further than this from 1 is not a rotation (tf2 rejects such
/// transforms with the same tolerance: TF_DENORMALIZED_QUATERNION).
pub const QUATERNION_TOLERANCE: f64 = 0.01;
/// Positions further than this from the frame's origin are an encoding or unit error (m).
pub const MAX_COORDINATE_M: f64 = 1e6;
/// Linear speeds above this are an encoding or unit error (m/s).
pub const MAX_SPEED_M_S: f64 = 100.0;
/// Angular rates above this are an encoding or unit error (rad/s; 30 rad/s is five turns a second).
pub const MAX_RATE_RAD_S: f64 = 30.0;
/// Variances above this are not a measurement (a "huge" covariance of 1e308 squares to inf).
pub const MAX_VARIANCE: f64 = 1e12;

pub fn finite(what: &str, v: &[f64]) -> Result<(), String> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(format!("non-finite {what} ({} at index {i})", v[i])),
        None => Ok(()),
    }
}

pub fn quaternion(what: &str, q: &Quaternion) -> Result<(), String> {
    finite(what, &[q.x, q.y, q.z, q.w])?;
    let n = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    if (n - 1.0).abs() > QUATERNION_TOLERANCE {
        return Err(format!("{what} is not a unit quaternion (norm {n:.4})"));
    }
    Ok(())
}

pub fn point(what: &str, p: &Point) -> Result<(), String> {
    finite(what, &[p.x, p.y, p.z])?;
    let r = p.x.abs().max(p.y.abs()).max(p.z.abs());
    if r > MAX_COORDINATE_M {
        return Err(format!("implausible {what}: {r:.3e} m from the origin"));
    }
    Ok(())
}

pub fn pose(p: &Pose) -> Result<(), String> {
    point("position", &p.position)?;
    quaternion("orientation", &p.orientation)
}

/// The length of `v` (its largest component where the square would overflow).
fn norm(v: &Vector3) -> f64 {
    let n = (v.x * v.x + v.y * v.y + v.z * v.z).sqrt();
    if n.is_finite() { n } else { v.x.abs().max(v.y.abs()).max(v.z.abs()) }
}

pub fn twist(t: &Twist) -> Result<(), String> {
    finite("velocity", &[t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z])?;
    if norm(&t.linear) > MAX_SPEED_M_S {
        return Err(format!("implausible speed: {:.3e} m/s", norm(&t.linear)));
    }
    if norm(&t.angular) > MAX_RATE_RAD_S {
        return Err(format!("implausible angular rate: {:.3e} rad/s", norm(&t.angular)));
    }
    Ok(())
}

/// A covariance matrix (row-major, n x n): finite, a diagonal of variances in [0, MAX_VARIANCE]
/// (the ROS convention of -1 in the first element for "absent" is the caller's to handle).
pub fn covariance(what: &str, c: &[f64], n: usize) -> Result<(), String> {
    finite(&format!("{what} covariance"), c)?;
    for i in 0..n {
        let v = c[i * n + i];
        if !(0.0..=MAX_VARIANCE).contains(&v) {
            return Err(format!("implausible {what} covariance: variance {v:.3e} on the diagonal"));
        }
    }
    Ok(())
}

pub fn odometry(o: &Odometry) -> Result<(), String> {
    pose(&o.pose.pose)?;
    twist(&o.twist.twist)?;
    covariance("pose", &o.pose.covariance, 6)?;
    covariance("twist", &o.twist.covariance, 6)
}

/// Accelerations beyond this are an encoding or unit error (m/s^2; a 16 g accelerometer reads
/// up to 157).
pub const MAX_ACCELERATION_M_S2: f64 = 1000.0;

/// An IMU message: each part the message does not mark absent (covariance[0] = -1) finite,
/// plausible, its orientation a unit quaternion, its covariance sound.
pub fn imu(m: &Imu) -> Result<(), String> {
    let v = |a: &Vector3| [a.x, a.y, a.z];
    if m.orientation_covariance[0] != -1.0 {
        quaternion("orientation", &m.orientation)?;
        covariance("orientation", &m.orientation_covariance, 3)?;
    }
    if m.angular_velocity_covariance[0] != -1.0 {
        finite("angular velocity", &v(&m.angular_velocity))?;
        if norm(&m.angular_velocity) > MAX_RATE_RAD_S {
            return Err(format!("implausible angular velocity: {:.3e} rad/s", norm(&m.angular_velocity)));
        }
        covariance("angular velocity", &m.angular_velocity_covariance, 3)?;
    }
    if m.linear_acceleration_covariance[0] != -1.0 {
        finite("linear acceleration", &v(&m.linear_acceleration))?;
        if norm(&m.linear_acceleration) > MAX_ACCELERATION_M_S2 {
            return Err(format!("implausible linear acceleration: {:.3e} m/s^2", norm(&m.linear_acceleration)));
        }
        covariance("linear acceleration", &m.linear_acceleration_covariance, 3)?;
    }
    Ok(())
}

/// A GNSS fix: a fix (status >= 0), latitude and longitude on the Earth, a finite altitude
/// within 100 km, a sound covariance.
pub fn fix(m: &NavSatFix) -> Result<(), String> {
    if m.status.status < 0 {
        return Err("status says no fix".into());
    }
    finite("position", &[m.latitude, m.longitude, m.altitude])?;
    if m.latitude.abs() > 90.0 || m.longitude.abs() > 180.0 || m.altitude.abs() > 1e5 {
        return Err(format!("implausible position: latitude {:.3e}, longitude {:.3e}, altitude {:.3e}", m.latitude, m.longitude, m.altitude));
    }
    covariance("position", &m.position_covariance, 3)
}

/// The odometry a node takes from one stream: in its frame, sound (`odometry`), stamped near the
/// node's clock and newer than the last one taken (`crate::sync::StampGuard`).
#[derive(Clone, Debug)]
pub struct OdometryInput {
    pub frame: String,
    stamps: crate::sync::StampGuard,
}

impl OdometryInput {
    pub fn new(frame: &str) -> OdometryInput {
        OdometryInput { frame: frame.into(), stamps: Default::default() }
    }

    /// Take `o` at the node's clock `now_ns` (0: order checks only), or say why not.
    pub fn check(&mut self, o: &Odometry, now_ns: u64) -> Result<(), String> {
        if o.header.frame_id != self.frame {
            return Err(format!("odometry in frame '{}', not '{}': ignored", o.header.frame_id, self.frame));
        }
        odometry(o).map_err(|e| format!("odometry ignored: {e}"))?;
        let ns = o.header.stamp.nanos().max(0) as u64;
        self.stamps.now_ns = now_ns;
        self.stamps.check(ns).map_err(|e| format!("odometry ignored: {e}"))?;
        self.stamps.accept(ns);
        Ok(())
    }
}

pub fn path(p: &Path) -> Result<(), String> {
    for (i, s) in p.poses.iter().enumerate() {
        pose(&s.pose).map_err(|e| format!("path pose {i}: {e}"))?;
    }
    Ok(())
}

/// An image's data agrees with its size: step x height bytes, step at least a row.
pub fn image_size(m: &Image) -> Result<(), String> {
    if m.width == 0 || m.height == 0 {
        return Err(format!("empty image ({}x{})", m.width, m.height));
    }
    let need = m.step as u64 * m.height as u64;
    if m.data.len() as u64 != need || (m.step as u64) < m.width as u64 {
        return Err(format!("image size does not match its data: {}x{}, step {}, {} bytes", m.width, m.height, m.step, m.data.len()));
    }
    Ok(())
}

/// A camera_info a pinhole model can use: a size, finite intrinsics with focal lengths of a
/// real lens (1 to 1e5 pixels), the principal point near the image, finite distortion.
pub fn camera_info(m: &CameraInfo) -> Result<(), String> {
    if m.width == 0 || m.height == 0 {
        return Err(format!("camera_info size {}x{}", m.width, m.height));
    }
    finite("camera_info K", &m.K)?;
    finite("camera_info D (distortion)", &m.D)?;
    let (fx, fy, cx, cy) = (m.K[0], m.K[4], m.K[2], m.K[5]);
    for (name, f) in [("fx", fx), ("fy", fy)] {
        if !(1.0..=1e5).contains(&f) {
            return Err(format!("implausible camera_info focal length {name} = {f:.3e} px"));
        }
    }
    let (w, h) = (m.width as f64, m.height as f64);
    if !(-w..=2.0 * w).contains(&cx) || !(-h..=2.0 * h).contains(&cy) {
        return Err(format!("implausible camera_info principal point ({cx:.1}, {cy:.1}) for {}x{}", m.width, m.height));
    }
    Ok(())
}

/// Depths beyond this are no return of any depth camera (m).
pub const MAX_DEPTH_M: f32 = 1000.0;

/// A depth image (metres) with at least one usable return (finite, positive, within
/// MAX_DEPTH_M); the count of them, or what the pixels were instead.
pub fn depth_returns(d: &[f32]) -> Result<usize, String> {
    let (mut ok, mut nan, mut inf, mut neg, mut far) = (0usize, 0usize, 0usize, 0usize, 0usize);
    for &v in d {
        if v.is_nan() {
            nan += 1;
        } else if v.is_infinite() {
            inf += 1;
        } else if v <= 0.0 {
            neg += 1;
        } else if v > MAX_DEPTH_M {
            far += 1;
        } else {
            ok += 1;
        }
    }
    if ok == 0 {
        return Err(format!("no valid depth in the image: {nan} NaN, {inf} infinite, {neg} zero or negative, {far} beyond {MAX_DEPTH_M} m"));
    }
    Ok(ok)
}

/// An occupancy grid: a size, data of width x height cells in -1..=100, a positive finite
/// resolution and a finite origin with a unit quaternion.
pub fn occupancy_grid(g: &OccupancyGrid) -> Result<(), String> {
    let i = &g.info;
    if i.width == 0 || i.height == 0 {
        return Err(format!("empty grid ({}x{})", i.width, i.height));
    }
    if g.data.len() as u64 != i.width as u64 * i.height as u64 {
        return Err(format!("grid size does not match its data: {}x{} and {} cells", i.width, i.height, g.data.len()));
    }
    if !(i.resolution.is_finite() && i.resolution > 1e-4 && i.resolution < 1e3) {
        return Err(format!("implausible grid resolution {} m", i.resolution));
    }
    point("grid origin", &i.origin.position)?;
    quaternion("grid origin", &i.origin.orientation)?;
    if let Some(v) = g.data.iter().find(|&&v| v < -1 || v > 100) {
        return Err(format!("grid value {v} outside -1..=100"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn each_check_names_its_problem() {
        let mut o = Odometry::default();
        o.pose.pose.orientation.w = 1.0;
        assert!(odometry(&o).is_ok());
        o.pose.pose.position.x = f64::NAN;
        assert!(odometry(&o).unwrap_err().contains("non-finite"));
        o.pose.pose.position.x = 0.0;
        o.pose.pose.orientation.w = 0.5;
        assert!(odometry(&o).unwrap_err().contains("not a unit quaternion"));
        o.pose.pose.orientation.w = 1.0;
        o.twist.twist.linear.x = 1e308;
        assert!(odometry(&o).unwrap_err().contains("implausible speed"));
        o.twist.twist.linear.x = 0.0;
        o.pose.covariance[0] = 1e308;
        assert!(odometry(&o).unwrap_err().contains("covariance"));
        let mut input = OdometryInput::new("odom");
        o.pose.covariance[0] = 0.0;
        o.header.frame_id = "odom".into();
        o.header.stamp = rosrust::Time::from_nanos(100_000_000_000);
        assert!(input.check(&o, 100_000_000_000).is_ok());
        assert!(input.check(&o, 100_000_000_000).unwrap_err().contains("stamp"), "repeated");
        o.header.stamp = rosrust::Time::from_nanos(1);
        assert!(input.check(&o, 100_000_000_000).unwrap_err().contains("stale"));
        o.header.frame_id = "map".into();
        assert!(input.check(&o, 100_000_000_000).unwrap_err().contains("frame"));
        let mut info = CameraInfo { width: 320, height: 240, K: [200.0, 0.0, 160.0, 0.0, 200.0, 120.0, 0.0, 0.0, 1.0], ..Default::default() };
        assert!(camera_info(&info).is_ok());
        info.K[0] = 1e308;
        assert!(camera_info(&info).unwrap_err().contains("focal length"));
        let img = Image { width: 2, height: 2, step: 6, data: vec![0; 13], ..Default::default() };
        assert!(image_size(&img).unwrap_err().contains("size"), "a byte too many");
        assert!(depth_returns(&[f32::NAN, 2.0]).is_ok());
        assert!(depth_returns(&[f32::NAN, f32::INFINITY, -1.0, 1e38]).unwrap_err().contains("no valid depth"));
        let mut g = OccupancyGrid::default();
        g.info.width = 2;
        g.info.height = 1;
        g.info.resolution = 0.25;
        g.info.origin.orientation.w = 1.0;
        g.data = vec![0, 100];
        assert!(occupancy_grid(&g).is_ok());
        g.data = vec![0];
        assert!(occupancy_grid(&g).unwrap_err().contains("size"));
    }
}
