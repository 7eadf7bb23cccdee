//! The ground model under the snow: a locally quadratic surface fitted to the observed
//! elevation by asymmetric iteratively re-weighted least squares, so that what stands above it
//! (drifts, rocks, trees, the UGV) is down-weighted and the fit follows the lower envelope. A
//! quadratic, unlike a morphological opening or a smoothing, carries the terrain's curvature
//! without bias (a hilltop stays a hilltop), which is what tells a 0.3 m drift from a hill.
//!
//! Works on a coarse grid (cells of `coarse` m): per coarse cell the mean observed elevation and
//! a weight; each fit uses the (2R+1)^2 coarse cells around, with moments summed separably.
use nalgebra::{Matrix6, Vector6};

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GroundConfig {
    /// Coarse cell edge (m).
    pub coarse_m: f64,
    /// Half-width of the fitting window (m): wider than the widest drift's half-width.
    pub window_m: f64,
    /// Re-weighting rounds.
    pub iterations: usize,
    /// A coarse cell more than this above the fit counts as "not ground" (m).
    pub above_m: f64,
    /// Weight left to cells above the fit.
    pub above_weight: f64,
    /// Extra weight of road cells as ground samples (packed road lies on the ground: a road on
    /// an embankment or in a cut is followed, not taken for a drift), never down-weighted.
    pub road_weight: f64,
}

impl Default for GroundConfig {
    fn default() -> Self {
        GroundConfig { coarse_m: 1.0, window_m: 9.0, iterations: 6, above_m: 0.12, above_weight: 0.02, road_weight: 10.0 }
    }
}

/// Fit the ground over a coarse grid (w x h, row-major): `z` mean elevation, `w0` weight (0 =
/// unobserved), `road` the fraction of the cell seen as road (trusted ground). Returns the
/// ground height at every coarse cell (NaN where the window holds too little data).
pub fn fit(z: &[f32], w0: &[f32], road: &[f32], w: usize, h: usize, cfg: &GroundConfig) -> Vec<f32> {
    let w0: Vec<f32> = w0.iter().zip(road).map(|(&a, &r)| a * (1.0 + cfg.road_weight as f32 * r)).collect();
    let r = ((cfg.window_m / cfg.coarse_m).round() as isize).max(1);
    let mut wt: Vec<f64> = w0.iter().map(|&v| v as f64).collect();
    let mut g = vec![f32::NAN; w * h];
    for it in 0..=cfg.iterations {
        g = fit_once(z, &wt, w, h, r);
        if it == cfg.iterations {
            break;
        }
        for k in 0..w * h {
            if w0[k] > 0.0 && g[k].is_finite() && road[k] < 0.5 {
                let res = (z[k] - g[k]) as f64;
                wt[k] = w0[k] as f64 * if res > cfg.above_m { cfg.above_weight } else { 1.0 };
            }
        }
    }
    g
}

/// One weighted quadratic fit per cell: c0 + c1 dx + c2 dy + c3 dx^2 + c4 dx dy + c5 dy^2
/// over the window, evaluated at the cell (c0). Moments in local coordinates, summed
/// separably: first along rows (powers of dx), then along columns (powers of dy).
fn fit_once(z: &[f32], wt: &[f64], w: usize, h: usize, r: isize) -> Vec<f32> {
    // row pass: for each cell, S[a] = sum_dx w dx^a (a = 0..4), T[a] = sum_dx w z dx^a (a = 0..2)
    let mut s = vec![[0f64; 8]; w * h];
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0f64; 8];
            for dx in -r..=r {
                let xx = x as isize + dx;
                if xx < 0 || xx >= w as isize {
                    continue;
                }
                let k = y * w + xx as usize;
                let ww = wt[k];
                if ww <= 0.0 {
                    continue;
                }
                let d = dx as f64;
                let zz = z[k] as f64;
                let (d2, d3) = (d * d, d * d * d);
                acc[0] += ww;
                acc[1] += ww * d;
                acc[2] += ww * d2;
                acc[3] += ww * d3;
                acc[4] += ww * d2 * d2;
                acc[5] += ww * zz;
                acc[6] += ww * zz * d;
                acc[7] += ww * zz * d2;
            }
            s[y * w + x] = acc;
        }
    }
    let mut out = vec![f32::NAN; w * h];
    for y in 0..h {
        for x in 0..w {
            // m[a][b] = sum w dx^a dy^b (a + b <= 4); t[a][b] = sum w z dx^a dy^b (a + b <= 2)
            let mut m = [[0f64; 5]; 5];
            let mut t = [[0f64; 3]; 3];
            for dy in -r..=r {
                let yy = y as isize + dy;
                if yy < 0 || yy >= h as isize {
                    continue;
                }
                let a = &s[yy as usize * w + x];
                if a[0] <= 0.0 {
                    continue;
                }
                let e = dy as f64;
                let pw = [1.0, e, e * e, e * e * e, e * e * e * e];
                for i in 0..5 {
                    for j in 0..(5 - i) {
                        m[i][j] += a[i] * pw[j];
                    }
                }
                for i in 0..3 {
                    for j in 0..(3 - i) {
                        t[i][j] += a[5 + i] * pw[j];
                    }
                }
            }
            if m[0][0] < 6.0 {
                continue;
            }
            // basis: 1, dx, dy, dx^2, dx dy, dy^2 as (a, b) powers
            const B: [(usize, usize); 6] = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)];
            let mut a = Matrix6::<f64>::zeros();
            let mut rhs = Vector6::<f64>::zeros();
            for (p, &(ai, bi)) in B.iter().enumerate() {
                for (q, &(aj, bj)) in B.iter().enumerate() {
                    a[(p, q)] = m[ai + aj][bi + bj];
                }
                rhs[p] = t[ai][bi];
            }
            // a little ridge on the curvature terms keeps sparse windows well posed
            let ridge = 1e-3 * m[0][0] * (r * r) as f64;
            for p in 3..6 {
                a[(p, p)] += ridge;
            }
            let c0 = match a.cholesky() {
                Some(ch) => ch.solve(&rhs)[0],
                None => t[0][0] / m[0][0],
            };
            out[y * w + x] = c0 as f32;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    fn surface(w: usize, h: usize, f: impl Fn(f64, f64) -> f64) -> Vec<f32> {
        (0..w * h).map(|k| f((k % w) as f64, (k / w) as f64) as f32).collect()
    }
    #[test]
    fn a_curved_hill_is_kept_and_a_drift_on_it_is_not_ground() {
        let (w, h) = (60, 60);
        // a hill of curvature like the simulator's terrain, with a 1.2 m drift mound on its flank
        let hill = |x: f64, y: f64| 3.0 - 0.01 * ((x - 30.0).powi(2) + (y - 30.0).powi(2));
        let drift = |x: f64, y: f64| {
            let r2 = ((x - 22.0) / 6.0).powi(2) + ((y - 30.0) / 3.5).powi(2);
            if r2 < 1.0 { 1.2 * (1.0 - r2).powi(2) } else { 0.0 }
        };
        let z = surface(w, h, |x, y| hill(x, y) + drift(x, y));
        let w0 = vec![1f32; w * h];
        let g = fit(&z, &w0, &vec![0f32; w * h], w, h, &GroundConfig::default());
        let mut worst: f64 = 0.0;
        for y in 5..55 {
            for x in 5..55 {
                worst = worst.max((g[y * w + x] as f64 - hill(x as f64, y as f64)).abs());
            }
        }
        assert!(worst < 0.12, "ground error {worst}");
        // the drift's crest stands out by about its height
        let crest = z[30 * w + 22] - g[30 * w + 22];
        assert!((crest - 1.2).abs() < 0.15, "crest {crest}");
    }
    #[test]
    fn unobserved_cells_have_no_ground_and_sparse_data_is_fitted() {
        let (w, h) = (30, 30);
        let z = surface(w, h, |x, y| 0.1 * x + 0.05 * y);
        let mut w0 = vec![0f32; w * h];
        for k in 0..w * h {
            if (k % w) < 15 && k % 3 == 0 {
                w0[k] = 1.0;
            }
        }
        let g = fit(&z, &w0, &vec![0f32; w * h], w, h, &GroundConfig::default());
        assert!(g[15 * w + 29].is_nan(), "nothing observed within the window");
        assert!((g[15 * w + 10] - z[15 * w + 10]).abs() < 0.02);
    }
    #[test]
    fn a_road_on_an_embankment_is_ground() {
        // a 4 m wide road 1 m above the fields beside it
        let (w, h) = (40, 40);
        let on_road = |x: f64| (x - 20.0).abs() < 2.0;
        let z = surface(w, h, |x, _| if on_road(x) { 1.0 } else if (x - 20.0).abs() < 4.0 { 1.0 - ((x - 20.0).abs() - 2.0) / 2.0 } else { 0.0 });
        let road: Vec<f32> = (0..w * h).map(|k| if on_road((k % w) as f64) { 1.0 } else { 0.0 }).collect();
        let g = fit(&z, &vec![1f32; w * h], &road, w, h, &GroundConfig::default());
        let k = 20 * w + 20;
        assert!((z[k] - g[k]).abs() < 0.2, "road {} above the ground model", z[k] - g[k]);
        let g0 = fit(&z, &vec![1f32; w * h], &vec![0f32; w * h], w, h, &GroundConfig::default());
        assert!(z[k] - g0[k] > 0.3, "without the road's weight it would look raised");
    }
}
