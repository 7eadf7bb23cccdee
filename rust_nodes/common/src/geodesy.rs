//! WGS-84 geodetic <-> ECEF <-> local ENU about a datum (what navsat_transform does).
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

const A: f64 = 6_378_137.0;
const F: f64 = 1.0 / 298.257_223_563;
const E2: f64 = F * (2.0 - F);

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Geodetic {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub alt_m: f64,
}

pub fn geodetic_to_ecef(g: &Geodetic) -> Vector3<f64> {
    let (lat, lon) = (g.lat_deg.to_radians(), g.lon_deg.to_radians());
    let n = A / (1.0 - E2 * lat.sin().powi(2)).sqrt();
    Vector3::new(
        (n + g.alt_m) * lat.cos() * lon.cos(),
        (n + g.alt_m) * lat.cos() * lon.sin(),
        (n * (1.0 - E2) + g.alt_m) * lat.sin(),
    )
}

/// Bowring-style iteration; converges to < 1 mm in a few steps anywhere near the surface.
pub fn ecef_to_geodetic(p: &Vector3<f64>) -> Geodetic {
    let lon = p.y.atan2(p.x);
    let r = (p.x * p.x + p.y * p.y).sqrt();
    let mut lat = p.z.atan2(r * (1.0 - E2));
    let mut alt = 0.0;
    for _ in 0..6 {
        let n = A / (1.0 - E2 * lat.sin().powi(2)).sqrt();
        alt = r / lat.cos() - n;
        lat = p.z.atan2(r * (1.0 - E2 * n / (n + alt)));
    }
    Geodetic { lat_deg: lat.to_degrees(), lon_deg: lon.to_degrees(), alt_m: alt }
}

/// A local East-North-Up frame anchored at a datum.
#[derive(Clone, Copy, Debug)]
pub struct EnuFrame {
    pub datum: Geodetic,
    origin: Vector3<f64>,
    r_ecef_to_enu: Matrix3<f64>,
}

impl EnuFrame {
    pub fn new(datum: Geodetic) -> Self {
        let (lat, lon) = (datum.lat_deg.to_radians(), datum.lon_deg.to_radians());
        let (sl, cl, so, co) = (lat.sin(), lat.cos(), lon.sin(), lon.cos());
        let r = Matrix3::new(-so, co, 0.0, -sl * co, -sl * so, cl, cl * co, cl * so, sl);
        EnuFrame { datum, origin: geodetic_to_ecef(&datum), r_ecef_to_enu: r }
    }
    pub fn to_enu(&self, g: &Geodetic) -> Vector3<f64> {
        self.r_ecef_to_enu * (geodetic_to_ecef(g) - self.origin)
    }
    pub fn to_geodetic(&self, enu: &Vector3<f64>) -> Geodetic {
        ecef_to_geodetic(&(self.origin + self.r_ecef_to_enu.transpose() * enu))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn enu_round_trip_and_axes() {
        let f = EnuFrame::new(Geodetic { lat_deg: 46.5, lon_deg: 8.0, alt_m: 2500.0 });
        for p in [Vector3::new(100.0, -50.0, 20.0), Vector3::new(-150.0, 130.0, -3.0)] {
            let g = f.to_geodetic(&p);
            assert!((f.to_enu(&g) - p).norm() < 1e-6);
        }
        // north is +y: one arc-minute of latitude is about 1853 m
        let g = Geodetic { lat_deg: 46.5 + 1.0 / 60.0, lon_deg: 8.0, alt_m: 2500.0 };
        let e = f.to_enu(&g);
        assert!(e.x.abs() < 1e-3 && (e.y - 1853.0).abs() < 5.0, "{e}");
    }
}
