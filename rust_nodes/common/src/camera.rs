//! Pinhole camera model in the REP-103 optical convention: z forward, x right, y down, with
//! the lens distortion of sensor_msgs/CameraInfo (OpenCV's model: ROS's plumb_bob and
//! rational_polynomial).
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PinholeCamera {
    pub width: u32,
    pub height: u32,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    /// Lens distortion in OpenCV's order [k1, k2, p1, p2, k3, k4, k5, k6] (plumb_bob: the first
    /// five, the rest 0; rational_polynomial: all eight); all 0: none. A pixel's ray and a
    /// point's pixel go through it (`ray`, `project`).
    #[serde(default)]
    pub distortion: [f64; 8],
}

/// Fixed-point iterations of `PinholeCamera::undistort` at most (OpenCV's undistortPoints uses
/// 5 by default), and the change (normalised image units) below which it stops.
const UNDISTORT_ITERATIONS: usize = 20;
const UNDISTORT_EPS: f64 = 1e-12;

impl PinholeCamera {
    /// Square pixels, principal point at the image centre, horizontal field of view in degrees.
    pub fn from_hfov(width: u32, height: u32, hfov_deg: f64) -> Self {
        let fx = (width as f64 / 2.0) / (hfov_deg.to_radians() / 2.0).tan();
        PinholeCamera { width, height, fx, fy: fx, cx: width as f64 / 2.0, cy: height as f64 / 2.0, distortion: [0.0; 8] }
    }

    /// Row-major 3x3 intrinsic matrix K, as in sensor_msgs/CameraInfo.
    pub fn k(&self) -> [f64; 9] {
        [self.fx, 0.0, self.cx, 0.0, self.fy, self.cy, 0.0, 0.0, 1.0]
    }

    /// Build from a CameraInfo-style K; None if K is not a valid pinhole matrix.
    pub fn from_k(width: u32, height: u32, k: &[f64]) -> Option<Self> {
        if k.len() != 9 || width == 0 || height == 0 {
            return None;
        }
        let (fx, fy, cx, cy) = (k[0], k[4], k[2], k[5]);
        let ok = [fx, fy, cx, cy].iter().all(|v| v.is_finite()) && fx > 0.0 && fy > 0.0;
        ok.then_some(PinholeCamera { width, height, fx, fy, cx, cy, distortion: [0.0; 8] })
    }

    /// The same camera with this lens distortion (`distortion`'s order); None where a
    /// coefficient is not finite.
    pub fn with_distortion(self, d: [f64; 8]) -> Option<Self> {
        d.iter().all(|v| v.is_finite()).then_some(PinholeCamera { distortion: d, ..self })
    }

    pub fn is_distorted(&self) -> bool {
        self.distortion.iter().any(|&c| c != 0.0)
    }

    /// Normalised image coordinates (z = 1) through the lens: where an undistorted (x, y) is
    /// seen.
    pub fn distort(&self, x: f64, y: f64) -> (f64, f64) {
        let [k1, k2, p1, p2, k3, k4, k5, k6] = self.distortion;
        let r2 = x * x + y * y;
        let radial = (1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1.0 + r2 * (k4 + r2 * (k5 + r2 * k6)));
        (x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x), y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y)
    }

    /// The inverse of `distort`, by OpenCV's fixed-point iteration (undistortPoints).
    pub fn undistort(&self, xd: f64, yd: f64) -> (f64, f64) {
        let [k1, k2, p1, p2, k3, k4, k5, k6] = self.distortion;
        let (mut x, mut y) = (xd, yd);
        for _ in 0..UNDISTORT_ITERATIONS {
            let r2 = x * x + y * y;
            let icdist = (1.0 + r2 * (k4 + r2 * (k5 + r2 * k6))) / (1.0 + r2 * (k1 + r2 * (k2 + r2 * k3)));
            let (dx, dy) = (2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x), p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
            let (nx, ny) = ((xd - dx) * icdist, (yd - dy) * icdist);
            let step = (nx - x).abs().max((ny - y).abs());
            (x, y) = (nx, ny);
            if !(step > UNDISTORT_EPS) {
                break;
            }
        }
        (x, y)
    }

    /// Unit-free ray direction (z = 1) through pixel coordinates (u, v) (pixel centres at +0.5),
    /// the lens distortion taken out.
    #[inline]
    pub fn ray(&self, u: f64, v: f64) -> Vector3<f64> {
        let (xd, yd) = ((u - self.cx) / self.fx, (v - self.cy) / self.fy);
        if !self.is_distorted() {
            return Vector3::new(xd, yd, 1.0);
        }
        let (x, y) = self.undistort(xd, yd);
        Vector3::new(x, y, 1.0)
    }

    /// Back-project pixel (u, v) with depth Z (metres along the optical axis).
    #[inline]
    pub fn back_project(&self, u: f64, v: f64, z: f64) -> Point3<f64> {
        Point3::from(self.ray(u, v) * z)
    }

    /// Project a point in the optical frame; None when it is behind the camera.
    #[inline]
    pub fn project(&self, p: &Point3<f64>) -> Option<(f64, f64)> {
        if p.z <= 1e-9 {
            return None;
        }
        if !self.is_distorted() {
            return Some((self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy));
        }
        let (x, y) = self.distort(p.x / p.z, p.y / p.z);
        Some((self.fx * x + self.cx, self.fy * y + self.cy))
    }

    pub fn contains(&self, u: f64, v: f64) -> bool {
        u >= 0.0 && v >= 0.0 && u < self.width as f64 && v < self.height as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn project_back_project_round_trip() {
        let c = PinholeCamera::from_hfov(320, 240, 70.0);
        let p = c.back_project(10.5, 200.25, 23.0);
        let (u, v) = c.project(&p).unwrap();
        assert!((u - 10.5).abs() < 1e-9 && (v - 200.25).abs() < 1e-9);
        assert!((p.z - 23.0).abs() < 1e-12);
        assert!(PinholeCamera::from_k(320, 240, &c.k()).unwrap() == c);
        assert!(PinholeCamera::from_k(320, 240, &[0.0; 9]).is_none());
    }

    /// A 640x480 camera with a focal length of the order of a RealSense D435's colour camera.
    fn d435() -> PinholeCamera {
        PinholeCamera { width: 640, height: 480, fx: 615.0, fy: 615.0, cx: 320.0, cy: 240.0, distortion: [0.0; 8] }
    }

    #[test]
    fn a_distorted_pixel_round_trips_through_its_ray_and_the_corners_move_most() {
        for d in [[0.12, -0.25, 0.001, -0.0008, 0.09, 0.0, 0.0, 0.0], [0.3, -0.1, 0.0005, 0.0002, 0.02, 0.35, -0.05, 0.01]] {
            let c = d435().with_distortion(d).unwrap();
            assert!(c.is_distorted() && !d435().is_distorted());
            for (u, v) in [(0.5, 0.5), (639.5, 479.5), (320.0, 240.0), (100.25, 400.75), (600.0, 20.0)] {
                let p = c.back_project(u, v, 7.0);
                let (pu, pv) = c.project(&p).unwrap();
                assert!((pu - u).abs() < 1e-6 && (pv - v).abs() < 1e-6, "{d:?}: ({u}, {v}) came back as ({pu}, {pv})");
            }
            // the centre is where it was; a corner's ray moves by several pixels' worth
            let (r0, r1) = (d435().ray(320.0, 240.0), c.ray(320.0, 240.0));
            assert!((r0 - r1).norm() < 1e-12);
            let (a, b) = (d435().ray(0.5, 0.5), c.ray(0.5, 0.5));
            assert!((a - b).norm() * 615.0 > 5.0, "{:.2} px", (a - b).norm() * 615.0);
        }
        assert!(d435().with_distortion([f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).is_none());
    }
}
