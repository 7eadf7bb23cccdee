//! Pinhole camera model in the REP-103 optical convention: z forward, x right, y down.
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
}

impl PinholeCamera {
    /// Square pixels, principal point at the image centre, horizontal field of view in degrees.
    pub fn from_hfov(width: u32, height: u32, hfov_deg: f64) -> Self {
        let fx = (width as f64 / 2.0) / (hfov_deg.to_radians() / 2.0).tan();
        PinholeCamera { width, height, fx, fy: fx, cx: width as f64 / 2.0, cy: height as f64 / 2.0 }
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
        ok.then_some(PinholeCamera { width, height, fx, fy, cx, cy })
    }

    /// Unit-free ray direction (z = 1) through pixel coordinates (u, v) (pixel centres at +0.5).
    #[inline]
    pub fn ray(&self, u: f64, v: f64) -> Vector3<f64> {
        Vector3::new((u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0)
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
        Some((self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy))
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
}
