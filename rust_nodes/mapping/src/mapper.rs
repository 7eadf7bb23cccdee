//! The mapper: one RGB-D frame's depth (and the road mask on it) into the OctoMap (liboctomap,
//! log-odds, free space ray-cast) and into the 2D layers the grids are made of: elevation of
//! the surface, road evidence, last time seen. From those, on demand, the ground model, the
//! semantic grid and the costmap, and the list of cells that changed.
//!
//! Semantic label of a voxel: the label of its column (road evidence of the cell) where the
//! voxel is the surface, obstacle where it stands above the ground model by more than
//! `obstacle_height_m`, drift between `drift_height_m` and that (`Mapper::voxel_label`).
use crate::ground::{self, GroundConfig};
use crate::octree::{OcTree, ScanStats, SensorModel};
use nalgebra::{Isometry3, Point3};
use serde::{Deserialize, Serialize};
use snow_common::{DepthImage, GridSpec, MonoImage, PinholeCamera};
use std::time::Instant;

mod costmap;
mod rise;
#[cfg(test)]
mod tests;

pub use costmap::{inflate, CostConfig};
use rise::{RiseCell, RiseWindow};

/// The semantic grid's and the costmap's values (their home is snow_common::grid: the UGV's
/// controller reads them too).
pub use snow_common::grid::{cost, semantic};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MapperConfig {
    /// OctoMap voxel edge (m).
    pub resolution: f64,
    pub sensor_model: SensorModel,
    /// Returns beyond this range are dropped (m).
    pub max_range_m: f64,
    /// Returns nearer than this are dropped (m): snowflakes close to the lens; set it below
    /// the flight height minus the tallest obstacle.
    pub min_range_m: f64,
    /// Free space is ray-cast over the last free_tail_m of each ray (m; <= 0: the whole ray).
    pub free_tail_m: f64,
    /// OctoMap's lazy evaluation: inner nodes are brought up to date only before the tree is
    /// written or published (`Mapper::finish_tree`), not on every voxel update.
    pub lazy_eval: bool,
    /// Use every n-th pixel in both directions (2: 160 x 120 rays from 320 x 240).
    pub decimation: usize,
    /// The 2D grids: square of this half-width about the odom origin, at grid_resolution.
    pub grid_half_m: f64,
    pub grid_resolution: f64,
    /// Elevation is a running mean of the hits, never weighting a new hit less than this
    /// (so a drift forming under the map shows within a few frames).
    pub elevation_alpha_min: f64,
    /// Road evidence per hit (log-odds) from the mask: + for road, - for not road (the same
    /// size: with the road model of 2026-12-21 it gave the better map, docs/mapping.md), and
    /// the clamp.
    pub road_log_odds_hit: f64,
    pub road_log_odds_miss: f64,
    pub road_log_odds_clamp: f64,
    /// A cell counts as observed after this many hits.
    pub min_hits: u16,
    pub drift_height_m: f64,
    pub obstacle_height_m: f64,
    pub ground: GroundConfig,
    pub cost: CostConfig,
}

impl Default for MapperConfig {
    fn default() -> Self {
        MapperConfig {
            resolution: 0.25,
            sensor_model: SensorModel::default(),
            max_range_m: 60.0,
            min_range_m: 8.0,
            free_tail_m: 1.2,
            lazy_eval: true,
            decimation: 2,
            grid_half_m: 110.0,
            grid_resolution: 0.25,
            elevation_alpha_min: 0.15,
            road_log_odds_hit: 0.4,
            road_log_odds_miss: 0.4,
            road_log_odds_clamp: 3.0,
            min_hits: 2,
            drift_height_m: 0.3,
            obstacle_height_m: 1.5,
            ground: GroundConfig::default(),
            cost: CostConfig::default(),
        }
    }
}

/// What one frame did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameStats {
    pub rays: usize,
    pub dropped: usize,
    pub scan: ScanStats,
    /// Whole integration, and the OctoMap part of it (ms).
    pub ms: f64,
    pub octree_ms: f64,
}

/// A disc (x, y, radius) in odom whose returns are left out (the UGV, from its track).
pub type Exclusion = (f64, f64, f64);

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Rect {
    x0: usize,
    y0: usize,
    x1: usize,
    y1: usize,
}

impl Rect {
    /// The least rectangle holding `r` (if any) and cell (ix, iy).
    fn cover(r: Option<Rect>, ix: usize, iy: usize) -> Rect {
        match r {
            None => Rect { x0: ix, y0: iy, x1: ix + 1, y1: iy + 1 },
            Some(q) => Rect { x0: q.x0.min(ix), y0: q.y0.min(iy), x1: q.x1.max(ix + 1), y1: q.y1.max(iy + 1) },
        }
    }
}

pub struct Mapper {
    pub cfg: MapperConfig,
    pub tree: OcTree,
    pub grid: GridSpec,
    /// Surface elevation (m, odom z), NaN where never hit.
    pub elevation: Vec<f32>,
    pub hits: Vec<u16>,
    pub road_log_odds: Vec<f32>,
    /// Stamp (s) of the last hit in the cell (NaN: never).
    pub last_seen: Vec<f32>,
    /// The rise rule's state of each cell (rise.rs).
    pub rise: Vec<RiseCell>,
    /// The cell is lethal by its height (`CostConfig::lethal_hysteresis_m`).
    pub lethal_held: Vec<bool>,
    /// The latest frame's stamp (s), and the stamp at the last grid update (what the rise
    /// rule's reference follows over).
    pub now: f64,
    rise_updated: f64,
    /// The point under the latest frame's camera (odom x, y), and the discs its returns were
    /// kept out of (the tracked UGV).
    nadir: [f64; 2],
    excluded: Vec<Exclusion>,
    /// Ground model at the cells (NaN where not known yet).
    pub ground: Vec<f32>,
    pub semantic: Vec<i8>,
    pub cost: Vec<i8>,
    coarse: GridSpec,
    coarse_ground: Vec<f32>,
    dirty: Option<Rect>,
    points: Vec<[f64; 3]>,
    cells: Vec<(u32, f32, bool)>,
    /// Frames integrated.
    pub frames: u64,
    /// Revision of the grids: +1 on every update_products that changed a cell.
    pub revision: u64,
}

impl Mapper {
    pub fn new(cfg: MapperConfig) -> Result<Mapper, String> {
        if cfg.decimation == 0 || !(cfg.grid_resolution > 0.0) || !(cfg.grid_half_m > 0.0) {
            return Err("decimation, grid_resolution and grid_half_m must be > 0".into());
        }
        let tree = OcTree::new(cfg.resolution, &cfg.sensor_model)?;
        let grid = GridSpec::square(cfg.grid_half_m, cfg.grid_resolution);
        let coarse = GridSpec::square(cfg.grid_half_m, cfg.ground.coarse_m);
        let n = grid.len();
        Ok(Mapper {
            tree,
            elevation: vec![f32::NAN; n],
            hits: vec![0; n],
            road_log_odds: vec![0.0; n],
            last_seen: vec![f32::NAN; n],
            rise: vec![RiseCell::NONE; n],
            lethal_held: vec![false; n],
            now: f64::NAN,
            rise_updated: f64::NAN,
            nadir: [f64::NAN; 2],
            excluded: Vec::new(),
            ground: vec![f32::NAN; n],
            semantic: vec![semantic::UNEXPLORED; n],
            cost: vec![cost::UNKNOWN; n],
            coarse_ground: vec![f32::NAN; coarse.len()],
            coarse,
            grid,
            dirty: None,
            points: Vec::new(),
            cells: Vec::new(),
            frames: 0,
            revision: 0,
            cfg,
        })
    }

    /// Integrate one frame: depth (metres along the optical axis, 0/NaN = none), the road mask
    /// on the same pixels (255 = road; None: no semantic evidence), the intrinsics, the camera
    /// pose in odom and the stamp (s). Returns an error (and changes nothing) on a size mismatch.
    pub fn integrate(
        &mut self, depth: &DepthImage, mask: Option<&MonoImage>, cam: &PinholeCamera, odom_from_optical: &Isometry3<f64>,
        stamp: f64, exclude: &[Exclusion],
    ) -> Result<FrameStats, String> {
        let t0 = Instant::now();
        let (w, h) = (depth.width as usize, depth.height as usize);
        if depth.data.len() != w * h {
            return Err(format!("depth has {} values for {}x{}", depth.data.len(), w, h));
        }
        if let Some(m) = mask {
            if (m.width, m.height) != (depth.width, depth.height) || m.data.len() != w * h {
                return Err(format!("sizes differ: road mask {}x{}, depth {}x{}", m.width, m.height, w, h));
            }
        }
        if (cam.width, cam.height) != (depth.width, depth.height) {
            return Err(format!("sizes differ: camera_info {}x{}, depth {}x{}", cam.width, cam.height, w, h));
        }
        if !stamp.is_finite() || !odom_from_optical.translation.vector.iter().all(|v| v.is_finite()) {
            return Err("camera pose or stamp is not finite".into());
        }
        let c = &self.cfg;
        let origin = odom_from_optical.translation.vector;
        self.points.clear();
        self.cells.clear();
        let mut stats = FrameStats::default();
        let s = c.decimation;
        for v in (s / 2..h).step_by(s) {
            for u in (s / 2..w).step_by(s) {
                let z = depth.data[v * w + u];
                stats.rays += 1;
                if !(z.is_finite() && z > 0.0) {
                    stats.dropped += 1;
                    continue;
                }
                let po = cam.back_project(u as f64 + 0.5, v as f64 + 0.5, z as f64);
                let range = po.coords.norm();
                if range < c.min_range_m || range > c.max_range_m {
                    stats.dropped += 1;
                    continue;
                }
                let p = odom_from_optical * po;
                if exclude.iter().any(|&(ex, ey, r)| (p.x - ex).powi(2) + (p.y - ey).powi(2) < r * r) {
                    stats.dropped += 1;
                    continue;
                }
                self.points.push([p.x, p.y, p.z]);
                if let Some(i) = self.grid.index(p.x, p.y) {
                    let road = mask.is_some_and(|m| m.data[v * w + u] >= 128);
                    self.cells.push((i as u32, p.z as f32, road));
                }
            }
        }
        let t1 = Instant::now();
        stats.scan = self.tree.insert_scan(&self.points, [origin.x, origin.y, origin.z], c.max_range_m, c.free_tail_m, c.lazy_eval);
        stats.octree_ms = t1.elapsed().as_secs_f64() * 1e3;
        let (lo, lm) = (c.road_log_odds_hit as f32, c.road_log_odds_miss as f32);
        let clamp = c.road_log_odds_clamp as f32;
        let amin = c.elevation_alpha_min as f32;
        let has_mask = mask.is_some();
        let mut rect = self.dirty;
        for &(i, z, road) in &self.cells {
            let i = i as usize;
            let n = self.hits[i];
            if n == 0 || self.elevation[i].is_nan() {
                self.elevation[i] = z;
            } else {
                let a = (1.0 / (n as f32 + 1.0)).max(amin);
                self.elevation[i] += a * (z - self.elevation[i]);
            }
            self.hits[i] = n.saturating_add(1);
            if has_mask {
                let r = &mut self.road_log_odds[i];
                *r = (*r + if road { lo } else { -lm }).clamp(-clamp, clamp);
            }
            self.last_seen[i] = stamp as f32;
            rect = Some(Rect::cover(rect, i % self.grid.width, i / self.grid.width));
        }
        self.dirty = rect;
        self.frames += 1;
        if !(self.now >= stamp) {
            self.now = stamp;
            self.nadir = [origin[0], origin[1]];
            self.excluded = exclude.to_vec();
        }
        stats.ms = t0.elapsed().as_secs_f64() * 1e3;
        Ok(stats)
    }

    /// Forget the raised cells within `r` of (x, y): those observed (`min_hits`) more than the
    /// cost's `raise_start_m` above the ground model, or above unknown ground, go back to never
    /// seen (elevation, hits, road evidence and the rise rule's state), and the grids are
    /// recomputed there by the next `update_products`. For a track of the UGV that (re)starts:
    /// what was mapped round it while it was not tracked (before its first track, while the
    /// track was lost or stale) is likely its own body, and inside the exclusion disc it would
    /// never be seen again (a lethal ring the UGV cannot leave).
    /// Flat ground stays known. Returns how many cells were forgotten.
    pub fn forget_raised(&mut self, x: f64, y: f64, r: f64) -> usize {
        let above = self.cfg.cost.raise_start_m;
        self.forget_where(x, y, r, |m, k| m.height_above_ground(k).is_none_or(|h| h > above))
    }

    /// As `forget_raised`, only the cells over known ground, at most `top_m` above it and with
    /// no obstacle cell within two cells: the UGV's body (about 1 m), not a tree beside it (whose
    /// edge cells are the mean of ground and crown).
    pub fn forget_raised_under(&mut self, x: f64, y: f64, r: f64, top_m: f64) -> usize {
        let above = self.cfg.cost.raise_start_m;
        self.forget_where(x, y, r, |m, k| {
            m.height_above_ground(k).is_some_and(|h| h > above && h <= top_m) && !m.grid.window(k, 2).any(|j| m.semantic[j] == semantic::OBSTACLE)
        })
    }

    /// Forget the observed cells within `r` of (x, y) that `forget` says (given the map and the
    /// cell's index).
    fn forget_where(&mut self, x: f64, y: f64, r: f64, forget: impl Fn(&Mapper, usize) -> bool) -> usize {
        let g = self.grid;
        let mut rect = self.dirty;
        let mut forgotten = 0;
        for (ix, iy) in g.disc(x, y, r) {
            let k = g.flat(ix, iy);
            if self.hits[k] < self.cfg.min_hits || self.elevation[k].is_nan() {
                continue;
            }
            if !forget(self, k) {
                continue;
            }
            self.elevation[k] = f32::NAN;
            self.hits[k] = 0;
            self.road_log_odds[k] = 0.0;
            self.last_seen[k] = f32::NAN;
            self.rise[k] = RiseCell::NONE;
            self.lethal_held[k] = false;
            forgotten += 1;
            rect = Some(Rect::cover(rect, ix, iy));
        }
        self.dirty = rect;
        forgotten
    }

    /// Bring the tree's inner nodes up to date (after lazy updates) and prune it: before writing
    /// the .bt or publishing the tree.
    pub fn finish_tree(&mut self) {
        if self.cfg.lazy_eval {
            self.tree.update_inner_occupancy();
        }
        self.tree.prune();
    }

    /// Height of the ground model at a point (bilinear over the coarse fit), None where unknown.
    pub fn ground_at(&self, x: f64, y: f64) -> Option<f64> {
        let g = &self.coarse;
        let fx = (x - g.origin[0]) / g.resolution - 0.5;
        let fy = (y - g.origin[1]) / g.resolution - 0.5;
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - x0, fy - y0);
        let (mut acc, mut wsum) = (0.0, 0.0);
        for (dx, dy, wgt) in [(0, 0, (1.0 - tx) * (1.0 - ty)), (1, 0, tx * (1.0 - ty)), (0, 1, (1.0 - tx) * ty), (1, 1, tx * ty)] {
            let (cx, cy) = (x0 as isize + dx, y0 as isize + dy);
            if cx < 0 || cy < 0 || cx as usize >= g.width || cy as usize >= g.height {
                continue;
            }
            let v = self.coarse_ground[g.flat(cx as usize, cy as usize)];
            if v.is_finite() && wgt > 0.0 {
                acc += wgt * v as f64;
                wsum += wgt;
            }
        }
        (wsum > 1e-9).then(|| acc / wsum)
    }

    /// Recompute the ground model, semantic grid and costmap where frames landed since the last
    /// call; returns the indices of the cells whose semantic or cost value changed.
    pub fn update_products(&mut self) -> Vec<u32> {
        let Some(d) = self.dirty.take() else { return Vec::new() };
        let c = self.cfg.clone();
        let fpc = (c.ground.coarse_m / c.grid_resolution).round().max(1.0) as usize; // fine cells per coarse
        let r = (c.ground.window_m / c.ground.coarse_m).round() as usize;
        let (cw, ch) = (self.coarse.width, self.coarse.height);
        // coarse cells touched, the band whose fit changes (+r), and the data it needs (+2r)
        let touched = Rect { x0: d.x0 / fpc, y0: d.y0 / fpc, x1: (d.x1 + fpc - 1) / fpc, y1: (d.y1 + fpc - 1) / fpc };
        let grow = |q: Rect, m: usize, w: usize, h: usize| Rect {
            x0: q.x0.saturating_sub(m),
            y0: q.y0.saturating_sub(m),
            x1: (q.x1 + m).min(w),
            y1: (q.y1 + m).min(h),
        };
        let band = grow(touched, r, cw, ch);
        let data = grow(touched, 2 * r, cw, ch);
        let (dw, dh) = (data.x1 - data.x0, data.y1 - data.y0);
        let mut z = vec![0f32; dw * dh];
        let mut w0 = vec![0f32; dw * dh];
        let mut road = vec![0f32; dw * dh];
        let fw = self.grid.width;
        for cy in 0..dh {
            for cx in 0..dw {
                let (gx, gy) = (data.x0 + cx, data.y0 + cy);
                let (mut s, mut n, mut nr) = (0f64, 0usize, 0usize);
                for fy in gy * fpc..((gy + 1) * fpc).min(self.grid.height) {
                    for fx in gx * fpc..((gx + 1) * fpc).min(fw) {
                        let k = self.grid.flat(fx, fy);
                        if self.hits[k] >= c.min_hits {
                            s += self.elevation[k] as f64;
                            n += 1;
                            nr += (self.road_log_odds[k] > 0.0) as usize;
                        }
                    }
                }
                if n > 0 {
                    z[cy * dw + cx] = (s / n as f64) as f32;
                    w0[cy * dw + cx] = n as f32 / (fpc * fpc) as f32;
                    road[cy * dw + cx] = nr as f32 / n as f32;
                }
            }
        }
        let g = ground::fit(&z, &w0, &road, dw, dh, &c.ground);
        for gy in band.y0..band.y1 {
            for gx in band.x0..band.x1 {
                self.coarse_ground[self.coarse.flat(gx, gy)] = g[(gy - data.y0) * dw + (gx - data.x0)];
            }
        }
        // fine cells whose ground changed, and around them the inflation reach
        let infl = (c.cost.inflation_radius_m / c.grid_resolution).ceil() as usize;
        let fine = Rect { x0: band.x0 * fpc, y0: band.y0 * fpc, x1: (band.x1 * fpc).min(fw), y1: (band.y1 * fpc).min(self.grid.height) };
        let outer = grow(fine, infl, fw, self.grid.height);
        let (ow, oh) = (outer.x1 - outer.x0, outer.y1 - outer.y0);
        let mut sem = vec![semantic::UNEXPLORED; ow * oh];
        let mut base = vec![cost::UNKNOWN; ow * oh];
        // the ground first: the rise rule reads the neighbours' heights above it
        for iy in fine.y0..fine.y1 {
            for ix in fine.x0..fine.x1 {
                let k = self.grid.flat(ix, iy);
                let (x, y) = self.grid.center(ix, iy);
                self.ground[k] = self.ground_at(x, y).map(|v| v as f32).unwrap_or(f32::NAN);
            }
        }
        // the rise rule (rise.rs): risen and rising cells, the zone, then the references
        if c.cost.rise_lethal_m as f32 > 0.0 {
            self.update_rise(&c, fine, outer, RiseWindow { fill: &w0, data, dw, dh, r, fpc });
        }
        for oy in 0..oh {
            for ox in 0..ow {
                let (ix, iy) = (outer.x0 + ox, outer.y0 + oy);
                let k = self.grid.flat(ix, iy);
                let in_fine = ix >= fine.x0 && ix < fine.x1 && iy >= fine.y0 && iy < fine.y1;
                if !in_fine {
                    // outside the band nothing changed: keep what is there
                    sem[oy * ow + ox] = self.semantic[k];
                    base[oy * ow + ox] = self.base_cost_of(k);
                    continue;
                }
                let g = self.ground[k];
                let gnd = g.is_finite().then_some(g as f64);
                self.lethal_held[k] = self.lethal_by_height(k, gnd);
                let (s, b) = self.classify(k, gnd);
                sem[oy * ow + ox] = s;
                base[oy * ow + ox] = b;
            }
        }
        let mut changed = Vec::new();
        let inflated = inflate(&base, ow, oh, &c.cost, c.grid_resolution);
        for oy in 0..oh {
            for ox in 0..ow {
                let (ix, iy) = (outer.x0 + ox, outer.y0 + oy);
                let k = self.grid.flat(ix, iy);
                let (s, cst) = (sem[oy * ow + ox], inflated[oy * ow + ox]);
                if s != self.semantic[k] || cst != self.cost[k] {
                    self.semantic[k] = s;
                    self.cost[k] = cst;
                    changed.push(k as u32);
                }
            }
        }
        if !changed.is_empty() {
            self.revision += 1;
        }
        changed
    }

    /// Height above the ground model at cell k (None where unknown).
    pub fn height_above_ground(&self, k: usize) -> Option<f64> {
        let g = self.ground[k];
        (self.hits[k] >= self.cfg.min_hits && g.is_finite()).then(|| (self.elevation[k] - g) as f64)
    }

    /// Semantic label of the voxel holding `p`: None where the tree does not hold it occupied.
    pub fn voxel_label(&self, p: [f64; 3]) -> Option<i8> {
        if self.tree.occupied(p) != Some(true) {
            return None;
        }
        let k = self.grid.index(p[0], p[1])?;
        let g = self.ground[k];
        let hag = if g.is_finite() { p[2] - g as f64 } else { 0.0 };
        Some(if hag > self.cfg.obstacle_height_m {
            semantic::OBSTACLE
        } else if hag > self.cfg.drift_height_m {
            semantic::DRIFT
        } else if self.road_log_odds[k] > 0.0 {
            semantic::ROAD
        } else {
            semantic::GROUND
        })
    }

    /// Occupied voxels with their labels (for the labelled cloud of rviz).
    pub fn labelled_voxels(&self) -> Vec<([f64; 3], i8)> {
        self.tree
            .leaves(true)
            .into_iter()
            .filter_map(|l| self.voxel_label([l.x, l.y, l.z]).map(|s| ([l.x, l.y, l.z], s)))
            .collect()
    }

    /// The observed fraction of the grid inside the square [-half, half]^2.
    pub fn observed_fraction(&self, half: f64) -> f64 {
        let (mut n, mut seen) = (0usize, 0usize);
        for k in 0..self.grid.len() {
            let (x, y) = self.grid.center_of(k);
            if x.abs() < half && y.abs() < half {
                n += 1;
                seen += (self.semantic[k] != semantic::UNEXPLORED) as usize;
            }
        }
        seen as f64 / n.max(1) as f64
    }
}

/// A camera pose looking straight down from `height` above (x, y) (optical z = -z of odom),
/// image x along odom x: for tests and benchmarks.
pub fn nadir_camera(x: f64, y: f64, height: f64) -> Isometry3<f64> {
    use nalgebra::{Rotation3, Translation3, UnitQuaternion, Vector3};
    // optical x = odom x, optical y = odom -y, optical z = odom -z
    let r = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0));
    Isometry3::from_parts(Translation3::from(Vector3::new(x, y, height)), UnitQuaternion::from_rotation_matrix(&r))
}

/// Depth of a flat ground at z = 0 seen by `nadir_camera` at `height`, with a box of `bump`
/// metres over a disc (for tests and benchmarks).
pub fn synthetic_depth(cam: &PinholeCamera, height: f64, bump: Option<(f64, f64, f64, f64)>, pose: &Isometry3<f64>) -> DepthImage {
    let mut d = DepthImage::new(cam.width, cam.height);
    for v in 0..cam.height {
        for u in 0..cam.width {
            let ray = cam.ray(u as f64 + 0.5, v as f64 + 0.5);
            let mut z = height;
            if let Some((bx, by, r, bh)) = bump {
                let p = pose * Point3::from(ray * (height - bh));
                if (p.x - bx).powi(2) + (p.y - by).powi(2) < r * r {
                    z = height - bh;
                }
            }
            d.data[(v * cam.width + u) as usize] = z as f32;
        }
    }
    d
}
