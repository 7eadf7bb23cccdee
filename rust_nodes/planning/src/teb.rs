//! The timed elastic band (Rösmann et al.; teb_local_planner's formulation): poses s_i = (x, y,
//! theta) with time intervals dT_i between them, start and goal fixed, optimised by
//! Levenberg-Marquardt on the sum of squared, weighted residuals:
//! - time optimality: dT_i;
//! - velocity and yaw-rate limits: penalties on |v_i| above max_vel (max_vel_back when reversing)
//!   and |omega_i| above max_yaw_rate;
//! - acceleration limits: penalties on |a_i| above max_acc;
//! - non-holonomic kinematics (teb's EdgeKinematicsCarlike): the two poses of a segment lie on a
//!   common arc, (cos th_i + cos th_j) dy - (sin th_i + sin th_j) dx = 0, and its radius is not
//!   below the minimum turning radius;
//! - obstacle clearance: each pose at least min_obstacle_dist from the nearest obstacle
//!   (a distance field over the costmap's lethal cells);
//! - dT_i within [dt_min, dt_max].
//! The band is resized between optimisations as teb's autoResize: a pose is inserted where
//! dT > dt_ref + dt_hysteresis and removed where dT < dt_ref - dt_hysteresis.
//! The normal equations are banded (each residual touches at most three consecutive poses), so
//! they are built from the residuals' local Jacobians and solved by a banded Cholesky.
use crate::Pose2;
use serde::{Deserialize, Serialize};
use snow_common::frames::wrap_angle;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TebConfig {
    pub max_vel: f64,
    pub max_vel_back: f64,
    pub max_yaw_rate: f64,
    pub max_acc: f64,
    pub min_turning_radius: f64,
    pub min_obstacle_dist: f64,
    pub dt_ref: f64,
    pub dt_hysteresis: f64,
    pub dt_min: f64,
    pub dt_max: f64,
    pub weight_time: f64,
    pub weight_vel: f64,
    pub weight_acc: f64,
    pub weight_kinematics: f64,
    pub weight_turning_radius: f64,
    pub weight_obstacle: f64,
    pub weight_dt_bounds: f64,
    pub iterations: usize,
    pub max_poses: usize,
}

impl Default for TebConfig {
    fn default() -> Self {
        TebConfig {
            max_vel: 1.5,
            max_vel_back: 0.8,
            max_yaw_rate: 1.0,
            max_acc: 1.0,
            min_turning_radius: 2.0,
            min_obstacle_dist: 0.7,
            dt_ref: 0.3,
            dt_hysteresis: 0.1,
            dt_min: 0.05,
            dt_max: 2.0,
            weight_time: 1.0,
            weight_vel: 20.0,
            weight_acc: 5.0,
            weight_kinematics: 1000.0,
            weight_turning_radius: 50.0,
            weight_obstacle: 1000.0,
            weight_dt_bounds: 100.0,
            iterations: 8,
            max_poses: 200,
        }
    }
}

/// Distance (m) to the nearest obstacle at a point.
pub trait Clearance {
    fn distance(&self, x: f64, y: f64) -> f64;
}

/// Obstacles as points (tests, small scenes).
pub struct PointObstacles(pub Vec<[f64; 2]>);

impl Clearance for PointObstacles {
    fn distance(&self, x: f64, y: f64) -> f64 {
        self.0.iter().map(|o| (o[0] - x).hypot(o[1] - y)).fold(f64::INFINITY, f64::min)
    }
}

/// A distance field over lethal cells of a costmap window (brute force within `reach`).
pub struct DistanceField {
    pub grid: snow_common::GridSpec,
    pub dist: Vec<f32>,
}

impl DistanceField {
    /// Distances up to `reach` m from the cells with cost >= `lethal` (unknown cells are not obstacles).
    pub fn new(grid: snow_common::GridSpec, data: &[i8], lethal: i8, reach: f64) -> DistanceField {
        let (w, h) = (grid.width, grid.height);
        let mut dist = vec![reach as f32; w * h];
        let r = (reach / grid.resolution).ceil() as isize;
        for k in 0..w * h {
            if data[k] < lethal {
                continue;
            }
            let (x, y) = ((k % w) as isize, (k / w) as isize);
            for dy in -r..=r {
                for dx in -r..=r {
                    let (a, b) = (x + dx, y + dy);
                    if a < 0 || b < 0 || a >= w as isize || b >= h as isize {
                        continue;
                    }
                    let d = ((dx * dx + dy * dy) as f64).sqrt() * grid.resolution;
                    let o = &mut dist[b as usize * w + a as usize];
                    if (d as f32) < *o {
                        *o = d as f32;
                    }
                }
            }
        }
        DistanceField { grid, dist }
    }
}

impl Clearance for DistanceField {
    fn distance(&self, x: f64, y: f64) -> f64 {
        match self.grid.index(x, y) {
            Some(k) => self.dist[k] as f64,
            None => 0.0,
        }
    }
}

/// Clearance looked up on a costmap: the nearest cell at least `lethal` within `reach` m
/// (beyond: `reach`); unknown cells are not obstacles.
pub struct CostmapClearance<'a> {
    pub map: crate::Costmap<'a>,
    pub lethal: i8,
    pub reach: f64,
}

impl Clearance for CostmapClearance<'_> {
    fn distance(&self, x: f64, y: f64) -> f64 {
        let g = &self.map.grid;
        let Some((cx, cy)) = g.cell(x, y) else { return 0.0 };
        let r = (self.reach / g.resolution).ceil() as isize;
        let mut best = self.reach;
        for dy in -r..=r {
            for dx in -r..=r {
                let (a, b) = (cx as isize + dx, cy as isize + dy);
                if a < 0 || b < 0 || a >= g.width as isize || b >= g.height as isize {
                    continue;
                }
                if self.map.data[b as usize * g.width + a as usize] >= self.lethal {
                    let (ox, oy) = g.center(a as usize, b as usize);
                    // distance to the cell's nearest edge, not its centre
                    let d = ((ox - x).abs() - g.resolution / 2.0).max(0.0).hypot(((oy - y).abs() - g.resolution / 2.0).max(0.0));
                    best = best.min(d);
                }
            }
        }
        best
    }
}

/// The band: poses and the time intervals between them.
#[derive(Clone, Debug)]
pub struct Band {
    pub poses: Vec<Pose2>,
    pub dts: Vec<f64>,
}

fn seg_dir(a: &Pose2, b: &Pose2) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    if dx * a[2].cos() + dy * a[2].sin() >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

fn penalty_above(v: f64, limit: f64) -> f64 {
    (v - limit).max(0.0)
}

impl Band {
    /// A band through the given poses (e.g. the global path's, thinned), timed at max_vel.
    pub fn from_path(path: &[Pose2], cfg: &TebConfig) -> Band {
        let mut poses: Vec<Pose2> = Vec::new();
        let step = cfg.dt_ref * cfg.max_vel * 0.8;
        for p in path {
            if poses.last().map_or(true, |q: &Pose2| (q[0] - p[0]).hypot(q[1] - p[1]) >= step) {
                poses.push(*p);
            }
        }
        if let (Some(last), Some(end)) = (poses.last().copied(), path.last()) {
            if (last[0] - end[0]).hypot(last[1] - end[1]) > 1e-6 {
                poses.push(*end);
            }
        }
        let dts = poses.windows(2).map(|w| ((w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) / (cfg.max_vel * 0.8)).max(cfg.dt_min)).collect();
        Band { poses, dts }
    }

    pub fn duration(&self) -> f64 {
        self.dts.iter().sum()
    }

    /// teb's autoResize: split long intervals, merge short ones.
    pub fn resize(&mut self, cfg: &TebConfig) {
        let mut i = 0;
        while i < self.dts.len() {
            if self.dts[i] > cfg.dt_ref + cfg.dt_hysteresis && self.poses.len() < cfg.max_poses {
                let (a, b) = (self.poses[i], self.poses[i + 1]);
                let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, a[2] + wrap_angle(b[2] - a[2]) / 2.0];
                self.poses.insert(i + 1, mid);
                let half = self.dts[i] / 2.0;
                self.dts[i] = half;
                self.dts.insert(i + 1, half);
                i += 2;
            } else if self.dts[i] < cfg.dt_ref - cfg.dt_hysteresis && i + 1 < self.dts.len() && self.poses.len() > 3 {
                // remove pose i+1 (never the goal), its interval merged into the next
                self.poses.remove(i + 1);
                let d = self.dts.remove(i);
                self.dts[i] += d;
                i += 1;
            } else {
                i += 1;
            }
        }
    }
}

/// What one optimisation did.
#[derive(Clone, Copy, Debug, Default)]
pub struct TebStats {
    pub iterations: usize,
    pub cost_before: f64,
    pub cost_after: f64,
    pub poses: usize,
}

/// Residuals of segment i (poses i, i+1, interval i) and, when i > 0, of the acceleration
/// over poses i-1..i+1; appended to `out` as (residual value).
fn segment_residuals(p: &[Pose2], dt: &[f64], i: usize, cfg: &TebConfig, out: &mut Vec<f64>) {
    let (a, b) = (p[i], p[i + 1]);
    let t = dt[i].max(1e-3);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let d = (dx * dx + dy * dy).sqrt();
    let dir = seg_dir(&a, &b);
    let v = dir * d / t;
    let dth = wrap_angle(b[2] - a[2]);
    let w = dth / t;
    out.push(cfg.weight_time.sqrt() * t);
    let vmax = if v >= 0.0 { cfg.max_vel } else { cfg.max_vel_back };
    out.push(cfg.weight_vel.sqrt() * penalty_above(v.abs(), vmax));
    out.push(cfg.weight_vel.sqrt() * penalty_above(w.abs(), cfg.max_yaw_rate));
    // non-holonomic: both poses on one arc
    let h = (a[2].cos() + b[2].cos()) * dy - (a[2].sin() + b[2].sin()) * dx;
    out.push(cfg.weight_kinematics.sqrt() * h);
    // turning radius (teb: radius = d / (2 sin(dth / 2)), ~ d / dth)
    let r = if dth.abs() > 1e-6 { d / (2.0 * (dth.abs() / 2.0).sin()) } else { f64::INFINITY };
    out.push(cfg.weight_turning_radius.sqrt() * penalty_above(cfg.min_turning_radius, r.min(1e6)));
    out.push(cfg.weight_dt_bounds.sqrt() * (penalty_above(cfg.dt_min, dt[i]) + penalty_above(dt[i], cfg.dt_max)));
    if i > 0 {
        let (z, t0) = (p[i - 1], dt[i - 1].max(1e-3));
        let d0 = (a[0] - z[0]).hypot(a[1] - z[1]);
        let v0 = seg_dir(&z, &a) * d0 / t0;
        let acc = 2.0 * (v - v0) / (t + t0);
        out.push(cfg.weight_acc.sqrt() * penalty_above(acc.abs(), cfg.max_acc));
    }
}

fn pose_residual(p: &Pose2, obs: &dyn Clearance, cfg: &TebConfig) -> f64 {
    cfg.weight_obstacle.sqrt() * penalty_above(cfg.min_obstacle_dist + 0.1, obs.distance(p[0], p[1]))
}

fn total_cost(p: &[Pose2], dt: &[f64], obs: &dyn Clearance, cfg: &TebConfig) -> f64 {
    let mut r = Vec::new();
    for i in 0..dt.len() {
        segment_residuals(p, dt, i, cfg, &mut r);
    }
    let mut c: f64 = r.iter().map(|x| x * x).sum();
    for q in &p[1..p.len() - 1] {
        c += pose_residual(q, obs, cfg).powi(2);
    }
    c
}

/// Optimise the band in place (start and goal poses fixed): Levenberg-Marquardt with numeric
/// local Jacobians on the banded normal equations.
pub fn optimize(band: &mut Band, obs: &dyn Clearance, cfg: &TebConfig) -> TebStats {
    let n = band.poses.len();
    let mut st = TebStats { poses: n, ..Default::default() };
    if n < 3 {
        return st;
    }
    // variables: for free pose k = 1..n-2: x, y, th; then every dT_i (i = 0..n-2), ordered
    // per index so that the system is banded: block i = [x_i, y_i, th_i, dT_i] (pose part empty
    // for i = 0), dT_{n-2} alone at the end
    let nv = 4 * (n - 2) + 1;
    let var = |pose: usize, c: usize| -> Option<usize> { (pose >= 1 && pose <= n - 2).then(|| 4 * pose + c - 4 + 1) };
    let dtv = |i: usize| -> usize { if i == 0 { 0 } else { 4 * i } };
    let bw = 12usize; // half bandwidth
    let mut lambda = 1e-1;
    st.cost_before = total_cost(&band.poses, &band.dts, obs, cfg);
    let mut cost = st.cost_before;
    let eps: f64 = 1e-6;
    for _it in 0..cfg.iterations {
        st.iterations += 1;
        let mut jtj = vec![0f64; nv * (2 * bw + 1)];
        let mut jtr = vec![0f64; nv];
        let at = |r: usize, c: usize| -> usize { r * (2 * bw + 1) + (c + bw - r) };
        // local residual groups: segment i (with acceleration) and pose i (obstacle)
        let mut r0 = Vec::with_capacity(8);
        let mut r1 = Vec::with_capacity(8);
        for i in 0..n - 1 {
            // variables this group touches
            let mut vs: Vec<(usize, usize, usize)> = Vec::new(); // (var index, kind: 0 pose 1 dt, pose/dt idx * 3 + comp)
            for pose in [i.wrapping_sub(1), i, i + 1] {
                if pose < n {
                    for c in 0..3 {
                        if let Some(v) = var(pose, c) {
                            vs.push((v, 0, pose * 3 + c));
                        }
                    }
                }
            }
            for d in [i.wrapping_sub(1), i] {
                if d < n - 1 {
                    vs.push((dtv(d), 1, d));
                }
            }
            r0.clear();
            segment_residuals(&band.poses, &band.dts, i, cfg, &mut r0);
            let m = r0.len();
            let mut jac = vec![0f64; m * vs.len()];
            for (j, &(_, kind, idx)) in vs.iter().enumerate() {
                let (orig, h);
                if kind == 0 {
                    orig = band.poses[idx / 3][idx % 3];
                    h = eps.max(orig.abs() * eps);
                    band.poses[idx / 3][idx % 3] = orig + h;
                } else {
                    orig = band.dts[idx];
                    h = eps.max(orig.abs() * eps);
                    band.dts[idx] = orig + h;
                }
                r1.clear();
                segment_residuals(&band.poses, &band.dts, i, cfg, &mut r1);
                if kind == 0 {
                    band.poses[idx / 3][idx % 3] = orig;
                } else {
                    band.dts[idx] = orig;
                }
                for q in 0..m {
                    jac[q * vs.len() + j] = (r1[q] - r0[q]) / h;
                }
            }
            for q in 0..m {
                for (ja, &(va, _, _)) in vs.iter().enumerate() {
                    let ga = jac[q * vs.len() + ja];
                    if ga == 0.0 {
                        continue;
                    }
                    jtr[va] += ga * r0[q];
                    for (jb, &(vb, _, _)) in vs.iter().enumerate() {
                        let gb = jac[q * vs.len() + jb];
                        if gb != 0.0 && vb >= va && vb - va <= bw {
                            jtj[at(va, vb)] += ga * gb;
                        }
                    }
                }
            }
        }
        for k in 1..n - 1 {
            let r = pose_residual(&band.poses[k], obs, cfg);
            if r == 0.0 {
                continue;
            }
            let mut g = [0f64; 2];
            for c in 0..2 {
                let orig = band.poses[k][c];
                band.poses[k][c] = orig + 1e-4;
                g[c] = (pose_residual(&band.poses[k], obs, cfg) - r) / 1e-4;
                band.poses[k][c] = orig;
            }
            let (vx, vy) = (var(k, 0).unwrap(), var(k, 1).unwrap());
            jtr[vx] += g[0] * r;
            jtr[vy] += g[1] * r;
            jtj[at(vx, vx)] += g[0] * g[0];
            jtj[at(vx, vy)] += g[0] * g[1];
            jtj[at(vy, vy)] += g[1] * g[1];
        }
        // LM: try steps with growing damping until the cost drops
        let mut improved = false;
        for _ in 0..6 {
            let mut a = jtj.clone();
            for v in 0..nv {
                let d = a[at(v, v)];
                // Marquardt's scaling, with a floor: directions no residual constrains (along a
                // straight band) must not take huge steps from numerical noise
                a[at(v, v)] = d + lambda * d.max(1.0);
            }
            let Some(step) = band_solve(&mut a, &jtr, nv, bw) else {
                lambda *= 10.0;
                continue;
            };
            let mut trial = band.clone();
            for k in 1..n - 1 {
                for c in 0..3 {
                    trial.poses[k][c] -= step[var(k, c).unwrap()];
                }
                trial.poses[k][2] = wrap_angle(trial.poses[k][2]);
            }
            for i in 0..n - 1 {
                trial.dts[i] = (trial.dts[i] - step[dtv(i)]).max(cfg.dt_min * 0.5);
            }
            let c = total_cost(&trial.poses, &trial.dts, obs, cfg);
            if c < cost {
                *band = trial;
                cost = c;
                lambda = (lambda / 3.0).max(1e-7);
                improved = true;
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    st.cost_after = cost;
    st
}

/// Solve (A) x = b for a symmetric positive definite banded A (upper band stored row-wise,
/// half bandwidth bw) by Cholesky; None when not positive definite.
fn band_solve(a: &mut [f64], b: &[f64], n: usize, bw: usize) -> Option<Vec<f64>> {
    let w = 2 * bw + 1;
    let at = |r: usize, c: usize| -> usize { r * w + (c + bw - r) };
    // A = U^T U, U upper banded, stored in the upper band of a
    for i in 0..n {
        let mut s = a[at(i, i)];
        for k in i.saturating_sub(bw)..i {
            s -= a[at(k, i)] * a[at(k, i)];
        }
        if !(s > 1e-12) {
            return None;
        }
        let uii = s.sqrt();
        a[at(i, i)] = uii;
        for j in i + 1..(i + bw + 1).min(n) {
            let mut s = a[at(i, j)];
            for k in j.saturating_sub(bw)..i {
                if j - k <= bw {
                    s -= a[at(k, i)] * a[at(k, j)];
                }
            }
            a[at(i, j)] = s / uii;
        }
    }
    // U^T y = b, then U x = y
    let mut y = vec![0f64; n];
    for i in 0..n {
        let mut s = b[i];
        for k in i.saturating_sub(bw)..i {
            s -= a[at(k, i)] * y[k];
        }
        y[i] = s / a[at(i, i)];
    }
    let mut x = vec![0f64; n];
    for i in (0..n).rev() {
        let mut s = y[i];
        for j in i + 1..(i + bw + 1).min(n) {
            s -= a[at(i, j)] * x[j];
        }
        x[i] = s / a[at(i, i)];
    }
    Some(x)
}

/// The band starts at the UGV and goes on from the first pose of the path at least this far
/// ahead of it along its heading (m), found within `BAND_JOIN_WITHIN_M` of the path. The rest of
/// the path starts at the pose nearest the UGV, and with the UGV beside the path, its heading
/// turned away (or the tracked pose jumping, 0.25 m RMS from the air), the next poses can lie
/// behind it: a band from the UGV back to them began with a step backwards (up to 1.2 m),
/// which the controller drove as a piece of its own, backing up at a crawl on a path that
/// only goes forward, and again at the next band (14 changes of direction in 10 s on a
/// forward path).
pub const BAND_FIRST_AHEAD_M: f64 = 0.1;
pub const BAND_JOIN_WITHIN_M: f64 = 2.0;

/// The band the UGV follows next: from its pose over the next `window_m` of the rest of the
/// global path, up to the path's next cusp (the band is optimised for one direction), joining
/// the path at its first pose ahead of the UGV (`BAND_FIRST_AHEAD_M`). None near a cusp or the
/// goal (less than 2 m left), when the path backs up first, or when none of its poses within
/// `BAND_JOIN_WITHIN_M` is ahead of the UGV: then the global path's piece itself is followed.
pub fn local_band(rest: &[Pose2], pose: Pose2, window_m: f64, cfg: &TebConfig) -> Option<Band> {
    if rest.len() < 2 {
        return None;
    }
    if !crate::drives_forward(&rest[0], &rest[1]) {
        return None;
    }
    let cusp = crate::cusps(rest).first().copied().unwrap_or(rest.len() - 1);
    let (s, c) = pose[2].sin_cos();
    let ahead = |p: &Pose2| (p[0] - pose[0]) * c + (p[1] - pose[1]) * s;
    let mut along = 0.0;
    let first = (1..=cusp).find(|&i| {
        along += (rest[i][0] - rest[i - 1][0]).hypot(rest[i][1] - rest[i - 1][1]);
        along > BAND_JOIN_WITHIN_M || ahead(&rest[i]) >= BAND_FIRST_AHEAD_M
    })?;
    if along > BAND_JOIN_WITHIN_M {
        return None;
    }
    let mut win = vec![pose];
    let mut acc = 0.0;
    for w in rest[first - 1..=cusp].windows(2) {
        acc += (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        win.push(w[1]);
        if acc >= window_m {
            break;
        }
    }
    if win.len() < 3 || acc < 2.0 {
        return None;
    }
    let mut band = Band::from_path(&win, cfg);
    band.resize(cfg);
    Some(band)
}

/// Poses every `step` m along a band (linear between its poses), for the controller.
pub fn densify(band: &Band, step: f64) -> Vec<Pose2> {
    let mut dense = Vec::new();
    for w in band.poses.windows(2) {
        let k = ((w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) / step).ceil().max(1.0) as usize;
        for j in 0..k {
            let f = j as f64 / k as f64;
            dense.push([w[0][0] + f * (w[1][0] - w[0][0]), w[0][1] + f * (w[1][1] - w[0][1]), w[0][2] + f * wrap_angle(w[1][2] - w[0][2])]);
        }
    }
    if let Some(l) = band.poses.last() {
        dense.push(*l);
    }
    dense
}

/// A 50-pose band along `length` m of straight road with an obstacle beside it (the
/// benchmark's problem).
pub fn bench_band(cfg: &TebConfig) -> (Band, PointObstacles) {
    let path: Vec<Pose2> = (0..=200).map(|i| [i as f64 * 0.1, 0.0, 0.0]).collect();
    let mut b = Band::from_path(&path, cfg);
    for _ in 0..3 {
        b.resize(cfg);
    }
    let mut poses = b.poses.clone();
    // exactly 50 poses
    while poses.len() > 50 {
        poses.remove(poses.len() / 2);
    }
    let dts = poses.windows(2).map(|w| (w[1][0] - w[0][0]) / (cfg.max_vel * 0.8)).collect();
    (Band { poses, dts }, PointObstacles(vec![[10.0, 0.3], [14.0, -0.5]]))
}

/// Per-segment checks of a band: (max |nonholonomic residual| (m), min turning radius (m),
/// max |v| (m/s), max |omega| (rad/s), min clearance (m), min dT, max dT).
pub fn check(band: &Band, obs: &dyn Clearance) -> (f64, f64, f64, f64, f64, f64, f64) {
    let (mut h, mut rmin, mut vmax, mut wmax) = (0.0f64, f64::INFINITY, 0.0f64, 0.0f64);
    for (i, w) in band.poses.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let d = dx.hypot(dy);
        h = h.max(((a[2].cos() + b[2].cos()) * dy - (a[2].sin() + b[2].sin()) * dx).abs());
        let dth = wrap_angle(b[2] - a[2]);
        if dth.abs() > 1e-3 {
            rmin = rmin.min(d / (2.0 * (dth.abs() / 2.0).sin()));
        }
        vmax = vmax.max(d / band.dts[i]);
        wmax = wmax.max(dth.abs() / band.dts[i]);
    }
    let clear = band.poses.iter().map(|p| obs.distance(p[0], p[1])).fold(f64::INFINITY, f64::min);
    let dmin = band.dts.iter().copied().fold(f64::INFINITY, f64::min);
    let dmax = band.dts.iter().copied().fold(0.0, f64::max);
    (h, rmin, vmax, wmax, clear, dmin, dmax)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight_band(cfg: &TebConfig) -> Band {
        let path: Vec<Pose2> = (0..=60).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        Band::from_path(&path, cfg)
    }

    #[test]
    fn an_obstacle_beside_the_band_pushes_it_clear_within_the_limits() {
        let cfg = TebConfig::default();
        let mut band = straight_band(&cfg);
        let obs = PointObstacles(vec![[7.5, 0.2]]);
        let mut st = TebStats::default();
        for _ in 0..12 {
            st = optimize(&mut band, &obs, &cfg);
            band.resize(&cfg);
        }
        let (h, rmin, vmax, wmax, clear, dmin, dmax) = check(&band, &obs);
        eprintln!("{} poses, cost {:.2} -> {:.2}: h {h:.3} rmin {rmin:.2} v {vmax:.2} w {wmax:.2} clear {clear:.2} dT {dmin:.2}..{dmax:.2}, {:.1} s", band.poses.len(), st.cost_before, st.cost_after, band.duration());
        assert!(clear >= cfg.min_obstacle_dist - 0.1, "clearance {clear}");
        assert!(h < 0.05, "non-holonomic residual {h}");
        assert!(rmin >= cfg.min_turning_radius * 0.9, "turning radius {rmin}");
        assert!(vmax <= cfg.max_vel * 1.1 && wmax <= cfg.max_yaw_rate * 1.1, "v {vmax} w {wmax}");
        assert!(dmin >= cfg.dt_min * 0.9 && dmax <= cfg.dt_max);
        assert_eq!(band.poses[0], [0.0, 0.0, 0.0], "start fixed");
        assert_eq!(*band.poses.last().unwrap(), [15.0, 0.0, 0.0], "goal fixed");
    }

    #[test]
    fn the_band_joins_the_path_ahead_of_the_ugv() {
        let cfg = TebConfig::default();
        let path: Vec<Pose2> = (0..=60).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        let ahead = |pose: Pose2, q: Pose2| (q[0] - pose[0]) * pose[2].cos() + (q[1] - pose[1]) * pose[2].sin();
        // the rest of the path from its pose nearest the UGV (x = 1)
        let rest = &path[4..];
        // on the path: the band goes on forward
        let b = local_band(rest, [1.05, 0.0, 0.0], 12.0, &cfg).unwrap();
        assert!(ahead(b.poses[0], b.poses[1]) > 0.0 && b.poses[1][0] > 1.05, "{:?}", &b.poses[..2]);
        // 1 m beside the path, its heading turned 45 deg away from it: the path's next poses
        // are behind the UGV (a band to them would start backwards); it joins the path at the
        // first pose at least 0.1 m ahead, at x = 2.25, and starts forward
        let pose = [1.0, 1.0, 45f64.to_radians()];
        assert!(ahead(pose, rest[1]) < 0.0 && ahead(pose, rest[4]) < BAND_FIRST_AHEAD_M && ahead(pose, rest[5]) >= BAND_FIRST_AHEAD_M);
        let b = local_band(rest, pose, 12.0, &cfg).unwrap();
        assert_eq!(b.poses[0], pose, "the band starts at the UGV");
        assert!(ahead(pose, b.poses[1]) > 0.0, "the band starts forward: {:?}", &b.poses[..3]);
        assert!(b.poses[1..].iter().all(|&p| ahead(pose, p) > 0.0), "no pose of the band behind the UGV: {:?}", &b.poses[..4]);
        // facing away from the path: no pose within 2 m of it is ahead; no band (the path's
        // piece is followed)
        assert!(local_band(rest, [1.0, 1.0, 150f64.to_radians()], 12.0, &cfg).is_none());
    }

    #[test]
    fn time_optimal_on_a_free_straight_line() {
        let cfg = TebConfig::default();
        let mut band = straight_band(&cfg);
        let obs = PointObstacles(vec![]);
        for _ in 0..6 {
            optimize(&mut band, &obs, &cfg);
            band.resize(&cfg);
        }
        // 15 m at 1.5 m/s, plus the acceleration from and to the band's ends' speeds
        let t = band.duration();
        assert!(t > 9.5 && t < 13.0, "duration {t}");
        let (_, _, vmax, ..) = check(&band, &obs);
        assert!(vmax <= cfg.max_vel * 1.1, "v {vmax}");
    }

    #[test]
    fn resizing_keeps_intervals_near_dt_ref() {
        let cfg = TebConfig::default();
        let path: Vec<Pose2> = (0..=10).map(|i| [i as f64 * 2.0, 0.0, 0.0]).collect();
        let mut band = Band::from_path(&path, &cfg);
        let before = band.poses.len();
        for _ in 0..5 {
            band.resize(&cfg);
        }
        assert!(band.poses.len() > before);
        assert!(band.dts.iter().all(|&d| d <= cfg.dt_ref + cfg.dt_hysteresis + 1e-9), "{:?}", band.dts);
    }

    #[test]
    fn banded_cholesky_solves() {
        let n = 10;
        let bw = 2;
        let w = 2 * bw + 1;
        let mut a = vec![0f64; n * w];
        let at = |r: usize, c: usize| r * w + (c + bw - r);
        for i in 0..n {
            a[at(i, i)] = 4.0;
            if i + 1 < n {
                a[at(i, i + 1)] = 1.0;
            }
            if i + 2 < n {
                a[at(i, i + 2)] = 0.5;
            }
        }
        let x_true: Vec<f64> = (0..n).map(|i| i as f64 - 3.0).collect();
        let mut b = vec![0f64; n];
        for i in 0..n {
            for j in 0..n {
                let (r, c) = (i.min(j), i.max(j));
                if c - r <= bw {
                    b[i] += a[at(r, c)] * x_true[j];
                }
            }
        }
        let x = band_solve(&mut a, &b, n, bw).unwrap();
        for i in 0..n {
            assert!((x[i] - x_true[i]).abs() < 1e-9);
        }
    }
}
