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

/// The semantic grid's and the costmap's values (their home is snow_common::grid: the UGV's
/// controller reads them too).
pub use snow_common::grid::{cost, semantic};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CostConfig {
    /// Packed road.
    pub road: i8,
    /// Off-road powder.
    pub off_road: i8,
    /// Raised snow starts to cost more from this height above the ground model (m)...
    pub raise_start_m: f64,
    /// ...rising to lethal at this height (m): the UGV gets stuck at 0.5 m of snow.
    pub lethal_height_m: f64,
    /// A cell lethal by its height stays so until its height above the ground falls this far
    /// (m) below lethal_height_m. The flanks of drifts, seen from a moving camera with the
    /// EKF's pose error, hover round the height: their edges moved a cell out and back every
    /// second or two, and the inscribed band 0.8 m out with them, blocking a gap's paths at each
    /// update (docs/mapping.md, "The lethal height's hysteresis"). 0: off.
    pub lethal_hysteresis_m: f64,
    /// Snow whose height above the ground model has risen this much (m) over the cell's
    /// reference is lethal at once, whatever its height: a drift forming is on its way to
    /// blocking the UGV (the simulated one is stuck at 0.5 m, and by the height rule alone the
    /// costmap says lethal about 0.6 s after the snow can already trap it: `snow_nav eval
    /// forming`, docs/mapping.md). The rise counts only where at least half of the eight
    /// neighbours rose by half of it too (one stray return lifts one cell). The reference is
    /// the mean of the cell's first four heights above the ground (grid updates) taken once
    /// the ground fit's window around it is 60 % filled, then follows the height with
    /// `rise_follow_s`; a risen cell is held lethal for `rise_hold_s`; only cells within
    /// `rise_range_m` of the point under the camera are watched. Measured against the ground
    /// model, not the elevation, because odom z is the EKF's and wanders by tenths of a metre
    /// over a mission (cells and ground move together). 0: off. Earlier references (the
    /// lowest height seen; the mean of four, followed only while not rising, over the whole
    /// view) left cells at the edges of the view lethal for good, and the UGV found no path
    /// (docs/mapping.md).
    pub rise_lethal_m: f64,
    /// The rise rule's reference follows the cell's height above the ground with this time
    /// constant (s), rising or not, so that a rise is one of the last seconds: a drift forming
    /// rises steadily and stays ahead of it, while a height that a re-observation from another
    /// place shifted once is followed and the cell freed again.
    pub rise_follow_s: f64,
    /// A cell that rose stays lethal this long (s) after it last did (then its height alone
    /// decides: a formed drift is lethal by it).
    pub rise_hold_s: f64,
    /// The rule watches the cells within this distance (m) of the point under the camera (the
    /// latest frame's): their references are taken and they are judged there only. Cells at
    /// the edges of the view, seen obliquely and far, on a ground fit extrapolated there,
    /// change height as the camera comes over them (`snow_nav eval forming --escort-speed`:
    /// hundreds of road cells risen by 0.15 m per run, 15-21 m from the point under the
    /// camera). Escorting, the UAV holds over the path a few metres ahead of the UGV, where a
    /// drift forming in its way is. 0: the whole view.
    pub rise_range_m: f64,
    /// A drift forming is lethal this far (m) round the cells that rose (while they are held),
    /// where at least `rise_zone_cells` of them lie within 1 m of each other: the rule sees the
    /// crest first, and the crest is not what traps the UGV: a path planned round the first
    /// risen cells passes too close to a drift whose snow will stand 0.5 m deep out to 2-4 m
    /// from them (docs/mapping.md, "The rise zone"). The zone stops `RISE_ZONE_UGV_M` short of the tracked
    /// UGV, so that it is never boxed in by it (the planner finds no way out of a lethal
    /// disc), and it leaves the semantic grid as it is. 0: off.
    pub rise_zone_m: f64,
    pub rise_zone_cells: u32,
    /// Snow risen this much (m; below `rise_lethal_m`), by the rise rule's reference and
    /// neighbours, marks the cell `semantic::RISING` for `rise_hold_s`, its cost unchanged: a
    /// caution that comes before the rise is lethal, on which the UGV's controller slows down
    /// (pure_pursuit's `caution_distance`) and the planner does not re-plan. The drift that
    /// trapped a UGV driving at it at 1.4 m/s began forming 5.4-5.7 m ahead of it, and the
    /// costmap said lethal 2 s later, too late to stop. 0: off.
    pub rise_caution_m: f64,
    /// UGV footprint: the inscribed radius (cells closer than it to a lethal one cost 99, a
    /// collision for the planner's footprint circles: the simulated UGV collides within 0.8 m
    /// of its centre) and the reach of the inflation.
    pub inscribed_radius_m: f64,
    /// Cost decays over this distance from lethal cells (m), as costmap_2d's inflation layer.
    pub inflation_radius_m: f64,
    pub cost_scaling_factor: f64,
}

impl Default for CostConfig {
    fn default() -> Self {
        CostConfig {
            road: 1,
            off_road: 40,
            raise_start_m: 0.15,
            lethal_height_m: 0.45,
            lethal_hysteresis_m: 0.1,
            rise_lethal_m: 0.15,
            rise_follow_s: 4.0,
            rise_hold_s: 2.0,
            rise_range_m: 10.0,
            rise_zone_m: 2.0,
            rise_zone_cells: 6,
            rise_caution_m: 0.07,
            inscribed_radius_m: 0.8,
            inflation_radius_m: 1.8,
            cost_scaling_factor: 3.0,
        }
    }
}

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

/// The rise rule (`CostConfig::rise_lethal_m`): grid updates averaged into a cell's reference
/// height, and the least filled fraction of the ground fit's window for a reference to be taken.
const RISE_SAMPLES: u8 = 4;
const RISE_SUPPORT: f32 = 0.6;
/// ...and how far beyond a disc kept out of the returns (the tracked UGV, whose body the disc
/// misses by the track's error and lag) no cell is judged: there the UGV itself "rises" (in
/// the short mission, before this, the cells round the UGV setting off turned lethal and
/// blocked its path for 28 s).
const RISE_UGV_MARGIN_M: f64 = 1.0;
/// The rise zone (`CostConfig::rise_zone_m`) ends this far (m) from the tracked UGV's centre:
/// its footprint circles (0.45 m from the centre) with the inscribed radius (0.8 m) clear.
pub const RISE_ZONE_UGV_M: f64 = 1.6;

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
    /// The rise rule's reference: the cell's usual height above the ground model (what a
    /// forming drift rises from), from `rise_n` grid updates (RISE_SAMPLES: settled).
    pub rise_ref: Vec<f32>,
    pub rise_n: Vec<u8>,
    /// Until when (s) the rise rule holds the cell lethal (NaN: it never rose).
    pub rise_until: Vec<f32>,
    /// Until when (s) the cell is in a rise zone (`CostConfig::rise_zone_m`; NaN: never).
    pub zone_until: Vec<f32>,
    /// Until when (s) the cell is marked rising (`CostConfig::rise_caution_m`; NaN: never).
    pub caution_until: Vec<f32>,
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
            rise_ref: vec![f32::NAN; n],
            rise_n: vec![0; n],
            rise_until: vec![f32::NAN; n],
            zone_until: vec![f32::NAN; n],
            caution_until: vec![f32::NAN; n],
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
                return Err(format!("road mask {}x{} does not match depth {}x{}", m.width, m.height, w, h));
            }
        }
        if (cam.width, cam.height) != (depth.width, depth.height) {
            return Err(format!("camera_info {}x{} does not match depth {}x{}", cam.width, cam.height, w, h));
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
            let k = iy * g.width + ix;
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
            self.rise_ref[k] = f32::NAN;
            self.rise_n[k] = 0;
            self.rise_until[k] = f32::NAN;
            self.zone_until[k] = f32::NAN;
            self.caution_until[k] = f32::NAN;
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
            let v = self.coarse_ground[cy as usize * g.width + cx as usize];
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
                        let k = fy * fw + fx;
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
                self.coarse_ground[gy * cw + gx] = g[(gy - data.y0) * dw + (gx - data.x0)];
            }
        }
        // fine cells whose ground changed, and around them the inflation reach
        let infl = (c.cost.inflation_radius_m / c.grid_resolution).ceil() as usize;
        let fine = Rect { x0: band.x0 * fpc, y0: band.y0 * fpc, x1: (band.x1 * fpc).min(fw), y1: (band.y1 * fpc).min(self.grid.height) };
        let outer = grow(fine, infl, fw, self.grid.height);
        let (ow, oh) = (outer.x1 - outer.x0, outer.y1 - outer.y0);
        let mut sem = vec![semantic::UNEXPLORED; ow * oh];
        let mut base = vec![cost::UNKNOWN; ow * oh];
        // the rise rule's support: the fraction of the ground fit's window (coarse cells) that
        // holds data, by a summed-area table over the data rectangle
        let by = c.cost.rise_lethal_m as f32;
        let support = (by > 0.0).then(|| {
            let mut sat = vec![0u32; (dw + 1) * (dh + 1)];
            for y in 0..dh {
                for x in 0..dw {
                    sat[(y + 1) * (dw + 1) + x + 1] = (w0[y * dw + x] > 0.0) as u32 + sat[y * (dw + 1) + x + 1] + sat[(y + 1) * (dw + 1) + x] - sat[y * (dw + 1) + x];
                }
            }
            move |gx: usize, gy: usize| {
                let (x, y) = (gx - data.x0, gy - data.y0);
                let (x0, y0, x1, y1) = (x.saturating_sub(r), y.saturating_sub(r), (x + r + 1).min(dw), (y + r + 1).min(dh));
                let n = sat[y1 * (dw + 1) + x1] + sat[y0 * (dw + 1) + x0] - sat[y0 * (dw + 1) + x1] - sat[y1 * (dw + 1) + x0];
                n as f32 / ((2 * r + 1) * (2 * r + 1)) as f32
            }
        });
        // the ground first: the rise rule reads the neighbours' heights above it
        for iy in fine.y0..fine.y1 {
            for ix in fine.x0..fine.x1 {
                let k = iy * fw + ix;
                let (x, y) = self.grid.center(ix, iy);
                self.ground[k] = self.ground_at(x, y).map(|v| v as f32).unwrap_or(f32::NAN);
            }
        }
        if let Some(sup) = support.as_ref() {
            let now = self.now;
            let (range, nadir, excluded) = (c.cost.rise_range_m, self.nadir, self.excluded.clone());
            let caution = if c.cost.rise_caution_m < c.cost.rise_lethal_m { c.cost.rise_caution_m } else { 0.0 };
            let watched = |g: &GridSpec, ix: usize, iy: usize| {
                let (x, y) = g.center(ix, iy);
                (range <= 0.0 || (x - nadir[0]).hypot(y - nadir[1]) <= range)
                    && !excluded.iter().any(|&(ex, ey, r)| (x - ex).hypot(y - ey) < r + RISE_UGV_MARGIN_M)
            };
            // risen cells (against the references as they were), held lethal for rise_hold_s
            for iy in (fine.y0..fine.y1).filter(|_| now.is_finite()) {
                for ix in fine.x0..fine.x1 {
                    let k = iy * fw + ix;
                    if !watched(&self.grid, ix, iy) {
                        continue;
                    }
                    let until = (now + c.cost.rise_hold_s) as f32;
                    if self.rising(k, by as f64) {
                        self.rise_until[k] = until;
                    } else if caution > 0.0 && self.rising(k, caution) {
                        self.caution_until[k] = until;
                    }
                }
            }
            if c.cost.rise_zone_m > 0.0 && now.is_finite() {
                self.mark_rise_zone(fine, outer);
            }
            // then the references: the mean of the first RISE_SAMPLES heights once the ground
            // under the cell is fitted on a well-filled window (at the edge of what has been
            // seen the fit is extrapolated), then following with rise_follow_s
            let dt = if self.rise_updated.is_finite() && now.is_finite() { (now - self.rise_updated).clamp(0.0, 10.0) } else { 0.0 };
            let follow = if c.cost.rise_follow_s > 0.0 { 1.0 - (-dt / c.cost.rise_follow_s).exp() } else { 1.0 } as f32;
            self.rise_updated = now;
            for iy in fine.y0..fine.y1 {
                for ix in fine.x0..fine.x1 {
                    let k = iy * fw + ix;
                    let Some(h) = self.height_above_ground(k) else { continue };
                    if sup(ix / fpc, iy / fpc) < RISE_SUPPORT || !watched(&self.grid, ix, iy) {
                        continue;
                    }
                    let h = h as f32;
                    let n = self.rise_n[k];
                    if n < RISE_SAMPLES {
                        let r0 = if n == 0 { 0.0 } else { self.rise_ref[k] };
                        self.rise_ref[k] = (r0 * n as f32 + h) / (n as f32 + 1.0);
                        self.rise_n[k] = n + 1;
                    } else {
                        self.rise_ref[k] += follow * (h - self.rise_ref[k]);
                    }
                }
            }
        }
        for oy in 0..oh {
            for ox in 0..ow {
                let (ix, iy) = (outer.x0 + ox, outer.y0 + oy);
                let k = iy * fw + ix;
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
                let k = iy * fw + ix;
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

    /// Whether cell k is lethal by its height over the ground `gnd` now: at lethal_height_m or
    /// above, or held so (`lethal_held`) and not lethal_hysteresis_m below it.
    fn lethal_by_height(&self, k: usize, gnd: Option<f64>) -> bool {
        let cc = &self.cfg.cost;
        if self.hits[k] < self.cfg.min_hits {
            return false;
        }
        let Some(g) = gnd else { return false };
        let hag = self.elevation[k] as f64 - g;
        hag >= cc.lethal_height_m || (self.lethal_held[k] && hag > cc.lethal_height_m - cc.lethal_hysteresis_m.max(0.0))
    }

    /// The cell's semantic class and base cost; lethal by its height as `lethal_held` says
    /// (`lethal_by_height`, brought up to date with each grid update).
    fn classify(&self, k: usize, gnd: Option<f64>) -> (i8, i8) {
        let c = &self.cfg;
        if self.hits[k] < c.min_hits {
            return (semantic::UNEXPLORED, cost::UNKNOWN);
        }
        let hag = gnd.map(|g| self.elevation[k] as f64 - g).unwrap_or(0.0);
        let road = self.road_log_odds[k] > 0.0;
        let s = if hag > c.obstacle_height_m {
            semantic::OBSTACLE
        } else if hag > c.drift_height_m {
            semantic::DRIFT
        } else if road {
            semantic::ROAD
        } else {
            semantic::GROUND
        };
        let cc = &c.cost;
        let floor = if road { cc.road } else { cc.off_road } as f64;
        if cc.rise_lethal_m > 0.0 && self.rise_until[k] as f64 > self.now {
            return (if s == semantic::OBSTACLE { s } else { semantic::DRIFT }, cost::LETHAL);
        }
        if cc.rise_lethal_m > 0.0 && cc.rise_zone_m > 0.0 && self.zone_until[k] as f64 > self.now {
            return (s, cost::LETHAL);
        }
        let s = if cc.rise_caution_m > 0.0 && self.caution_until[k] as f64 > self.now && (s == semantic::ROAD || s == semantic::GROUND) { semantic::RISING } else { s };
        let b = if self.lethal_held[k] {
            cost::LETHAL
        } else if hag > cc.raise_start_m {
            let t = (hag - cc.raise_start_m) / (cc.lethal_height_m - cc.raise_start_m);
            (floor + t * (90.0 - floor)).round() as i8
        } else {
            floor as i8
        };
        (s, b)
    }

    /// The rise zone (`CostConfig::rise_zone_m`): round each cell of `fine` held risen with at
    /// least `rise_zone_cells` such cells within 1 m, the cells of `outer` within rise_zone_m
    /// (and RISE_ZONE_UGV_M short of the tracked UGV) are in the zone as long as it is held.
    fn mark_rise_zone(&mut self, fine: Rect, outer: Rect) {
        let c = &self.cfg.cost;
        let (now, res, w) = (self.now, self.cfg.grid_resolution, self.grid.width);
        let held = |k: usize| self.rise_until[k] as f64 > now;
        let near = (1.0 / res).round() as usize;
        let mut seeds = Vec::new();
        for iy in fine.y0..fine.y1 {
            for ix in fine.x0..fine.x1 {
                let k = iy * w + ix;
                if !held(k) {
                    continue;
                }
                // snow that was flat rising on the road, not the edge of an obstacle or of snow
                // beside the road (a tree's edge cells, or a drift's flank first seen from
                // elsewhere, change height as the camera moves: with such clusters
                // seeding it, a zone lay on the road in 156 of the 346 grid updates before any
                // drift formed, `snow_nav eval forming --escort-speed 1.2`, six worlds)
                if !(self.rise_ref[k] < c.raise_start_m as f32) || !(self.road_log_odds[k] > 0.0) {
                    continue;
                }
                let n = self.grid.window(k, near).filter(|&j| held(j)).count();
                let obstacle = self.grid.window(k, near).any(|j| self.semantic[j] == semantic::OBSTACLE);
                if n >= c.rise_zone_cells as usize && !obstacle {
                    seeds.push((ix, iy, self.rise_until[k]));
                }
            }
        }
        for (ix, iy, until) in seeds {
            let (sx, sy) = self.grid.center(ix, iy);
            // not within RISE_ZONE_UGV_M of the tracked UGV
            let r = self.excluded.iter().fold(c.rise_zone_m, |r, &(ex, ey, _)| r.min((sx - ex).hypot(sy - ey) - RISE_ZONE_UGV_M));
            for (xx, yy) in self.grid.disc(sx, sy, r).filter(|&(xx, yy)| xx >= outer.x0 && xx < outer.x1 && yy >= outer.y0 && yy < outer.y1) {
                let k = yy * w + xx;
                if !(self.zone_until[k] >= until) {
                    self.zone_until[k] = until;
                }
            }
        }
    }

    /// The cell's height above the ground has risen by at least `by` over its reference, and
    /// so has (by half of it) at least half of its eight neighbours.
    fn rising(&self, k: usize, by: f64) -> bool {
        let rise = |i: usize| match self.height_above_ground(i) {
            Some(h) if self.rise_n[i] >= RISE_SAMPLES => h - self.rise_ref[i] as f64,
            _ => f64::NAN,
        };
        if !(rise(k) >= by) {
            return false;
        }
        self.grid.window(k, 1).filter(|&j| j != k && rise(j) >= 0.5 * by).count() >= 4
    }

    /// The base (uninflated) cost of a cell as it stands (for cells outside an update's band).
    fn base_cost_of(&self, k: usize) -> i8 {
        let g = self.ground[k];
        self.classify(k, g.is_finite().then_some(g as f64)).1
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

/// costmap_2d's inflation: lethal cells stay 100, cells within the inscribed radius of one get
/// 99, then cost decays as 98 exp(-k (d - inscribed)) out to the inflation radius; a cell keeps
/// its own cost where that is higher. Unknown cells stay unknown.
pub fn inflate(base: &[i8], w: usize, h: usize, c: &CostConfig, res: f64) -> Vec<i8> {
    let mut out = base.to_vec();
    let rad = (c.inflation_radius_m / res).ceil() as isize;
    let mut kernel = Vec::new();
    for dy in -rad..=rad {
        for dx in -rad..=rad {
            let d = ((dx * dx + dy * dy) as f64).sqrt() * res;
            if d > c.inflation_radius_m || (dx == 0 && dy == 0) {
                continue;
            }
            let v = if d <= c.inscribed_radius_m {
                cost::INSCRIBED
            } else {
                (98.0 * (-c.cost_scaling_factor * (d - c.inscribed_radius_m)).exp()).round() as i8
            };
            kernel.push((dx, dy, v));
        }
    }
    for y in 0..h {
        for x in 0..w {
            if base[y * w + x] != cost::LETHAL {
                continue;
            }
            for &(dx, dy, v) in &kernel {
                let (xx, yy) = (x as isize + dx, y as isize + dy);
                if xx < 0 || yy < 0 || xx >= w as isize || yy >= h as isize {
                    continue;
                }
                let o = &mut out[yy as usize * w + xx as usize];
                if *o != cost::UNKNOWN && *o < v {
                    *o = v;
                }
            }
        }
    }
    out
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

#[cfg(test)]
mod tests {
    use super::*;
    fn cam() -> PinholeCamera {
        PinholeCamera::from_hfov(320, 240, 70.0)
    }
    fn small() -> MapperConfig {
        MapperConfig { grid_half_m: 30.0, ..Default::default() }
    }
    #[test]
    fn flat_ground_with_a_road_and_a_drift() {
        let mut m = Mapper::new(small()).unwrap();
        let pose = nadir_camera(0.0, 0.0, 25.0);
        let depth = synthetic_depth(&cam(), 25.0, Some((5.0, 4.0, 2.5, 0.8)), &pose);
        // road: the band |y| < 2 m; the mask is taken from where each pixel lands
        let mut mask = MonoImage::new(320, 240);
        for v in 0..240u32 {
            for u in 0..320u32 {
                let p = pose * cam().back_project(u as f64 + 0.5, v as f64 + 0.5, depth.data[(v * 320 + u) as usize] as f64);
                mask.data[(v * 320 + u) as usize] = if p.y.abs() < 2.0 { 255 } else { 0 };
            }
        }
        for i in 0..3 {
            let st = m.integrate(&depth, Some(&mask), &cam(), &pose, i as f64 * 0.1, &[]).unwrap();
            assert_eq!(st.rays, 160 * 120);
            assert_eq!(st.dropped, 0);
        }
        let changed = m.update_products();
        assert!(!changed.is_empty());
        fn at(m: &Mapper, x: f64, y: f64) -> i8 {
            m.semantic[m.grid.index(x, y).unwrap()]
        }
        fn costat(m: &Mapper, x: f64, y: f64) -> i8 {
            m.cost[m.grid.index(x, y).unwrap()]
        }
        assert_eq!(at(&m, -6.0, 0.3), semantic::ROAD);
        assert_eq!(at(&m, -6.0, 6.0), semantic::GROUND);
        assert_eq!(at(&m, 5.0, 4.0), semantic::DRIFT);
        assert_eq!(at(&m, 0.0, 25.0), semantic::UNEXPLORED, "outside the view");
        assert_eq!(costat(&m, -6.0, 0.3), 1);
        assert_eq!(costat(&m, -6.0, 8.0), 40);
        assert_eq!(costat(&m, 5.0, 4.0), cost::LETHAL);
        assert_eq!(costat(&m, 5.0, 4.0 - 2.5 - 0.4), cost::INSCRIBED, "inflated by the UGV's radius");
        assert_eq!(costat(&m, 0.0, 25.0), cost::UNKNOWN);
        let g = m.ground_at(-6.0, 6.0).unwrap();
        assert!(g.abs() < 0.05, "flat ground at 0, got {g}");
        // voxels: the ground voxel is labelled, the drift top too, air is not occupied
        assert_eq!(m.voxel_label([-6.0, 0.3, 0.05]), Some(semantic::ROAD));
        assert_eq!(m.voxel_label([5.0, 4.0, 0.85]), Some(semantic::DRIFT));
        assert_eq!(m.tree.occupied([-6.0, 0.3, 0.8]), Some(false), "free space ray-cast above the ground");
        // nothing new: no change
        assert!(m.update_products().is_empty());
        // the drift grows into an obstacle-high mound: only cells there change
        let depth2 = synthetic_depth(&cam(), 25.0, Some((5.0, 4.0, 2.5, 2.0)), &pose);
        for i in 0..12 {
            m.integrate(&depth2, Some(&mask), &cam(), &pose, 1.0 + i as f64 * 0.1, &[]).unwrap();
        }
        let changed = m.update_products();
        assert_eq!(at(&m, 5.0, 4.0), semantic::OBSTACLE);
        assert!(changed.len() < 2000, "changes stay local: {}", changed.len());
        for &k in &changed {
            let (x, y) = m.grid.center_of(k as usize);
            assert!(((x - 5.0).powi(2) + (y - 4.0).powi(2)).sqrt() < 2.5 + 1.9, "change at ({x}, {y})");
        }
    }
    #[test]
    fn snow_rising_where_it_was_flat_is_lethal_before_it_is_high() {
        let pose = nadir_camera(0.0, 0.0, 25.0);
        let flat = synthetic_depth(&cam(), 25.0, None, &pose);
        // a low, wide drift forming (0.3 m, 3 m round), and a single 0.4 m lump one cell wide
        let (cx, cy) = m_cell_centre(-6.0, -3.0);
        let low = synthetic_depth(&cam(), 25.0, Some((5.0, 4.0, 3.0, 0.3)), &pose);
        let mut lump = low.clone();
        let lumpy = synthetic_depth(&cam(), 25.0, Some((cx, cy, 0.1, 0.4)), &pose);
        for (a, b) in lump.data.iter_mut().zip(&lumpy.data) {
            *a = a.min(*b);
        }
        // `dz`: the camera's height as the EKF has it drifts by this between the two looks
        let run = |rise: f64, dz: f64| {
            let mut m = Mapper::new(MapperConfig { cost: CostConfig { rise_lethal_m: rise, ..Default::default() }, ..small() }).unwrap();
            // the reference heights settle over a few grid updates
            for i in 0..5 {
                m.integrate(&flat, None, &cam(), &pose, i as f64 * 0.2, &[]).unwrap();
                m.update_products();
            }
            let later = nadir_camera(0.0, 0.0, 25.0 + dz);
            for i in 0..12 {
                m.integrate(&lump, None, &cam(), &later, 1.0 + i as f64 * 0.2, &[]).unwrap();
            }
            m.update_products();
            m
        };
        let at = |m: &Mapper, x: f64, y: f64| {
            let k = m.grid.index(x, y).unwrap();
            (m.semantic[k], m.cost[k])
        };
        for dz in [0.0, 0.3, -0.3] {
            let m = run(0.2, dz);
            assert_eq!(at(&m, 5.0, 4.0), (semantic::DRIFT, cost::LETHAL), "the forming drift (odom z off by {dz} m)");
            assert_eq!(at(&m, 5.0 + 1.5, 4.0).1, cost::LETHAL, "its flank, risen 0.2 m (odom z off by {dz} m)");
            let k = m.grid.index(cx, cy).unwrap();
            let w = m.grid.width;
            let rises: Vec<String> = [k - w - 1, k - w, k - w + 1, k - 1, k, k + 1, k + w - 1, k + w, k + w + 1].iter().map(|&i| format!("{:.2}/{:.2}", m.elevation[i] - m.ground[i], m.rise_ref[i])).collect();
            assert!(at(&m, cx, cy).1 < cost::INSCRIBED, "one stray cell is not a drift (odom z off by {dz} m): {:?} {rises:?}", at(&m, cx, cy));
            // the rise is measured against the ground model, so a camera height that wandered
            // lifts nothing (measured against the first elevation, every cell had risen)
            assert!(at(&m, -6.0, 8.0).1 < 50, "flat ground untouched (odom z off by {dz} m): {:?}", at(&m, -6.0, 8.0));
        }
        // without the rule, the same 0.3 m of snow is costly but passable
        let off = run(0.0, 0.0);
        let (_, c) = at(&off, 5.0, 4.0);
        assert!(c > 40 && c < cost::INSCRIBED, "by height alone: {c}");
    }

    #[test]
    fn a_cell_lethal_by_its_height_stays_so_until_it_is_clearly_lower() {
        // a mound whose top stands at 0.5 m (lethal: 0.45), then 0.4 m (within the hysteresis,
        // 0.1 m, of lethal), then 0.25 m; the rise rule off (it would make the first rise lethal)
        let pose = nadir_camera(0.0, 0.0, 25.0);
        let run = |hyst: f64, heights: &[f64]| {
            let mut m = Mapper::new(MapperConfig { cost: CostConfig { rise_lethal_m: 0.0, lethal_hysteresis_m: hyst, ..Default::default() }, ..small() }).unwrap();
            let k = m.grid.index(5.0, 4.0).unwrap();
            let mut t = 0.0;
            let mut seen = Vec::new();
            for &h in heights {
                let d = synthetic_depth(&cam(), 25.0, Some((5.0, 4.0, 2.5, h)), &pose);
                for _ in 0..20 {
                    m.integrate(&d, None, &cam(), &pose, t, &[]).unwrap();
                    t += 0.2;
                }
                m.update_products();
                seen.push((m.cost[k], m.height_above_ground(k).unwrap()));
            }
            seen
        };
        let held = run(0.1, &[0.5, 0.4, 0.25]);
        assert_eq!(held[0].0, cost::LETHAL, "{held:?}");
        assert!((held[1].1 - 0.4).abs() < 0.04, "the top came down to 0.4 m: {held:?}");
        assert_eq!(held[1].0, cost::LETHAL, "0.4 m, within the hysteresis: still lethal {held:?}");
        assert!(held[2].0 > 40 && held[2].0 < cost::INSCRIBED, "0.25 m: free again, costly by its height {held:?}");
        // without it, 0.4 m is costly but passable; and 0.4 m that never was lethal is not
        let off = run(0.0, &[0.5, 0.4]);
        assert!(off[0].0 == cost::LETHAL && off[1].0 > 40 && off[1].0 < cost::INSCRIBED, "{off:?}");
        let never = run(0.1, &[0.4]);
        assert!(never[0].0 > 40 && never[0].0 < cost::INSCRIBED, "{never:?}");
        // forgetting the cell drops what it held
        let mut m = Mapper::new(MapperConfig { cost: CostConfig { rise_lethal_m: 0.0, ..Default::default() }, ..small() }).unwrap();
        let d = synthetic_depth(&cam(), 25.0, Some((5.0, 4.0, 2.5, 0.5)), &pose);
        for i in 0..20 {
            m.integrate(&d, None, &cam(), &pose, i as f64 * 0.2, &[]).unwrap();
        }
        m.update_products();
        let k = m.grid.index(5.0, 4.0).unwrap();
        assert!(m.lethal_held[k]);
        assert!(m.forget_raised(5.0, 4.0, 0.5) > 0);
        assert!(!m.lethal_held[k]);
    }

    #[test]
    fn a_rise_is_lethal_for_a_while_and_only_under_the_camera() {
        // snow rises by 0.3 m at two places, one 6 m from the point under the camera, one 14 m
        // (beyond rise_range_m), and then stays: the near one is lethal by the rise at once,
        // and free again (costly by its height) once the reference has followed it and the
        // hold is over; the far one is never lethal
        let pose = nadir_camera(0.0, 0.0, 25.0);
        let flat = synthetic_depth(&cam(), 25.0, None, &pose);
        let near = synthetic_depth(&cam(), 25.0, Some((6.0, 0.0, 2.5, 0.3)), &pose);
        let far = synthetic_depth(&cam(), 25.0, Some((0.0, 14.0, 2.5, 0.3)), &pose);
        let mut risen = near.clone();
        for (a, b) in risen.data.iter_mut().zip(&far.data) {
            *a = a.min(*b);
        }
        let mut m = Mapper::new(small()).unwrap();
        let (near_k, far_k) = (m.grid.index(6.0, 0.0).unwrap(), m.grid.index(0.0, 14.0).unwrap());
        let mut t = 0.0;
        let mut run = |m: &mut Mapper, d: &DepthImage, secs: f64| {
            let (mut near_lethal, mut far_lethal) = (Vec::new(), false);
            let end = t + secs;
            while t < end - 1e-9 {
                m.integrate(d, None, &cam(), &pose, t, &[]).unwrap();
                t += 0.2;
                if (t * 5.0).round() as i64 % 2 == 0 {
                    m.update_products();
                    near_lethal.push(m.cost[near_k] == cost::LETHAL);
                    far_lethal |= m.cost[far_k] == cost::LETHAL;
                }
            }
            (near_lethal, far_lethal)
        };
        let (before, _) = run(&mut m, &flat, 4.0);
        assert!(before.iter().all(|&l| !l), "flat: nothing lethal");
        let (after, far_lethal) = run(&mut m, &risen, 20.0);
        assert!(after[..3].iter().any(|&l| l), "the near rise is lethal within 1.2 s: {after:?}");
        assert!(!far_lethal, "the rise 14 m from under the camera is not judged");
        let freed = after.iter().rposition(|&l| l).unwrap() + 1;
        assert!(freed < after.len() - 5, "the near cell is freed again: {after:?}");
        let hold = (m.cfg.cost.rise_hold_s / 0.4) as usize;
        assert!(freed > hold, "...but not before the hold is over: {after:?}");
        let c = m.cost[near_k];
        assert!(c > 40 && c < cost::INSCRIBED, "then 0.3 m of snow is costly by its height: {c}");
    }

    #[test]
    fn snow_rising_less_than_lethal_is_marked_rising_for_a_while_its_cost_unchanged() {
        // 0.15 m of snow rises 6 m from under the camera and stays (the mapped height lags, and
        // the rise over the reference stays between rise_caution_m 0.07 and rise_lethal_m 0.15):
        // the cell is RISING at once, and ground again once the reference has followed it and
        // the hold is over; it costs what it would with the caution off, where it is never RISING
        let pose = nadir_camera(0.0, 0.0, 25.0);
        let flat = synthetic_depth(&cam(), 25.0, None, &pose);
        let risen = synthetic_depth(&cam(), 25.0, Some((6.0, 0.0, 2.5, 0.15)), &pose);
        let run = |caution: f64| {
            let mut m = Mapper::new(MapperConfig { cost: CostConfig { rise_caution_m: caution, ..Default::default() }, ..small() }).unwrap();
            let k = m.grid.index(6.0, 0.0).unwrap();
            let mut seen = Vec::new();
            for i in 0..60 {
                let t = i as f64 * 0.2;
                m.integrate(if t < 4.0 { &flat } else { &risen }, None, &cam(), &pose, t, &[]).unwrap();
                if i % 2 == 1 {
                    m.update_products();
                    seen.push((t, m.semantic[k], m.cost[k]));
                }
            }
            seen
        };
        let on = run(0.07);
        assert!(on.iter().filter(|s| s.0 < 4.0).all(|s| s.1 == semantic::GROUND), "flat: ground {on:?}");
        let first = on.iter().position(|s| s.1 == semantic::RISING).expect("the rise marked rising");
        assert!(on[first].0 < 4.0 + 1.5, "within 1.5 s of the rise: {on:?}");
        let last = on.iter().rposition(|s| s.1 == semantic::RISING).unwrap();
        assert!(last + 5 < on.len() && on[on.len() - 1].1 == semantic::GROUND, "ground again: {on:?}");
        assert!(on[last].0 - on[first].0 >= m_hold() - 0.5, "held for rise_hold_s: {on:?}");
        let off = run(0.0);
        assert!(off.iter().all(|s| s.1 == semantic::GROUND), "caution off: {off:?}");
        assert!(on.iter().zip(&off).all(|(a, b)| a.2 == b.2), "the costs are the same: {on:?} {off:?}");
        assert!(on.iter().all(|s| s.2 < cost::INSCRIBED), "not lethal: {on:?}");
        fn m_hold() -> f64 {
            CostConfig::default().rise_hold_s
        }
    }

    #[test]
    fn the_rise_rule_does_not_judge_the_cells_round_the_tracked_ugv() {
        // the UGV comes into view 3 m from under the camera; the disc kept out of the returns
        // (its track, 1.6 m) misses the edge of its body (here a 0.3 m high disc of 2.2 m): the
        // ring it leaves has risen 0.3 m, below the lethal height, and is not a drift forming
        let pose = nadir_camera(0.0, 0.0, 25.0);
        let flat = synthetic_depth(&cam(), 25.0, None, &pose);
        let body = synthetic_depth(&cam(), 25.0, Some((3.0, 0.0, 2.2, 0.3)), &pose);
        let mut m = Mapper::new(small()).unwrap();
        let disc = [(3.0, 0.0, 1.6)];
        for i in 0..20 {
            m.integrate(&flat, None, &cam(), &pose, i as f64 * 0.2, &disc).unwrap();
            if i % 2 == 1 {
                m.update_products();
            }
        }
        let mut lethal = 0;
        for i in 20..40 {
            m.integrate(&body, None, &cam(), &pose, i as f64 * 0.2, &disc).unwrap();
            if i % 2 == 1 {
                m.update_products();
                lethal = lethal.max(m.cost.iter().filter(|&&c| c == cost::LETHAL).count());
            }
        }
        let k = m.grid.index(3.0 - 1.9, 0.0).unwrap();
        assert!(m.height_above_ground(k).unwrap() > 0.2, "the ring is mapped, risen: {:?}", m.height_above_ground(k));
        assert_eq!(lethal, 0, "no cell round the UGV is lethal");
    }

    #[test]
    fn a_crest_rising_makes_the_snow_round_it_lethal_but_not_next_to_the_ugv() {
        // a forming drift's crest (0.3 m high, 0.8 m round, at (5, 0): under the lethal height)
        // rises where the road was flat: the rise rule marks the crest, the zone 2 m round it
        // (the semantic grid as it was); with the UGV tracked 3.8 m from the crest's centre the
        // zone stops 1.6 m short of it; with the zone off, too few risen cells for it, or off
        // the road, only the crest is lethal
        let pose = nadir_camera(0.0, 0.0, 25.0);
        let flat = synthetic_depth(&cam(), 25.0, None, &pose);
        let crest = synthetic_depth(&cam(), 25.0, Some((5.0, 0.0, 0.8, 0.3)), &pose);
        // all road (the zone grows round risen road cells only), or none
        let mut road = MonoImage::new(320, 240);
        road.data.iter_mut().for_each(|v| *v = 255);
        let none = MonoImage::new(320, 240);
        let run_on = |mask: &MonoImage, zone: f64, cells: u32, ugv: &[Exclusion]| {
            let cost = CostConfig { rise_zone_m: zone, rise_zone_cells: cells, ..Default::default() };
            let mut m = Mapper::new(MapperConfig { cost, ..small() }).unwrap();
            for i in 0..30 {
                m.integrate(if i < 20 { &flat } else { &crest }, Some(mask), &cam(), &pose, i as f64 * 0.2, if i < 20 { &[] } else { ugv }).unwrap();
                if i % 2 == 1 {
                    m.update_products();
                }
            }
            m
        };
        let run = |zone: f64, cells: u32, ugv: &[Exclusion]| run_on(&road, zone, cells, ugv);
        let at = |m: &Mapper, x: f64, y: f64| {
            let k = m.grid.index(x, y).unwrap();
            (m.semantic[k], m.cost[k])
        };
        let on = run(2.0, 6, &[]);
        assert_eq!(at(&on, 5.0, 0.0).1, cost::LETHAL, "the crest has risen");
        for (x, y) in [(7.4, 0.0), (5.0, 2.5), (5.0, -2.5), (3.3, 1.0)] {
            let (s, c) = at(&on, x, y);
            assert_eq!(c, cost::LETHAL, "({x}, {y}) is in the zone");
            assert!(s != semantic::DRIFT && s != semantic::OBSTACLE, "({x}, {y}) keeps its class: {s}");
        }
        assert!(at(&on, 9.4, 0.0).1 < cost::INSCRIBED, "4.4 m from the crest's centre: {:?}", at(&on, 9.4, 0.0));
        for (mask, zone, cells) in [(&road, 0.0, 6), (&road, 2.0, 10_000), (&none, 2.0, 6)] {
            let off = run_on(mask, zone, cells, &[]);
            let road = mask.data[0] > 0;
            assert_eq!(at(&off, 5.0, 0.0).1, cost::LETHAL, "the crest (zone {zone} m, {cells} cells, road {road})");
            assert!(at(&off, 7.4, 0.0).1 < cost::INSCRIBED, "no zone ({zone} m, {cells} cells, road {road}): {:?}", at(&off, 7.4, 0.0));
        }
        let ugv = [(5.0, -3.8, 1.6)];
        let near = run(2.0, 6, &ugv);
        assert_eq!(at(&near, 5.0, 2.5).1, cost::LETHAL, "the zone away from the UGV");
        assert!(at(&near, 5.0, -2.5).1 < cost::LETHAL, "1.3 m from the UGV: not in the zone ({:?})", at(&near, 5.0, -2.5));
        let lethal_by_ugv = (0..near.grid.len()).filter(|&k| {
            let (x, y) = near.grid.center_of(k);
            (x - 5.0).hypot(y + 3.8) < RISE_ZONE_UGV_M - 0.05 && near.cost[k] == cost::LETHAL
        });
        assert_eq!(lethal_by_ugv.count(), 0, "nothing lethal within 1.6 m of the UGV");
    }

    /// Two flat-topped mounds (x, y, radius, height) under a nadir camera at 25 m, six frames
    /// mapped and the grids updated.
    fn two_mounds_mapped(a: (f64, f64, f64, f64), b: (f64, f64, f64, f64)) -> Mapper {
        let pose = nadir_camera(0.0, 0.0, 25.0);
        let mut both = synthetic_depth(&cam(), 25.0, Some(a), &pose);
        let other = synthetic_depth(&cam(), 25.0, Some(b), &pose);
        for (p, q) in both.data.iter_mut().zip(&other.data) {
            *p = p.min(*q);
        }
        let mut m = Mapper::new(small()).unwrap();
        for i in 0..6 {
            m.integrate(&both, None, &cam(), &pose, i as f64 * 0.2, &[]).unwrap();
        }
        m.update_products();
        m
    }

    #[test]
    fn forgetting_round_the_ugv_drops_its_raised_cells_and_keeps_flat_ground_and_what_is_beyond() {
        // a 1 m high body of 0.8 m radius at (3, 0), mapped untracked, then forgotten within
        // 1.6 m of where it stands: its cells go back to never seen (no lethal ring, no
        // inflation from it), the flat ground round it within the disc stays known, and a second
        // body 5 m further on, outside the disc, stays lethal
        let mut m = two_mounds_mapped((3.0, 0.0, 0.8, 1.0), (8.0, 0.0, 0.8, 1.0));
        let at = |m: &Mapper, x: f64, y: f64| m.cost[m.grid.index(x, y).unwrap()];
        assert_eq!(at(&m, 3.0, 0.0), cost::LETHAL, "the body is mapped");
        assert_eq!(at(&m, 3.0, 1.3), cost::INSCRIBED, "and inflated round it");
        let lethal_near = |m: &Mapper| (0..m.grid.len()).filter(|&k| { let (x, y) = m.grid.center_of(k); (x - 3.0).hypot(y) < 2.4 && m.cost[k] >= cost::INSCRIBED }).count();
        assert!(lethal_near(&m) > 50);
        let n = m.forget_raised(3.0, 0.0, 1.6);
        assert!(n >= 20 && n <= 45, "the body's cells (0.8 m radius at 0.25 m: ~32): {n}");
        m.update_products();
        assert_eq!(at(&m, 3.0, 0.0), cost::UNKNOWN, "under the UGV: not seen");
        assert_eq!(lethal_near(&m), 0, "no ring round it");
        let k = m.grid.index(3.0, 1.4).unwrap();
        assert!(m.hits[k] >= m.cfg.min_hits && m.cost[k] >= 0 && m.cost[k] < cost::INSCRIBED, "flat ground in the disc stays known: {}", m.cost[k]);
        assert_eq!(at(&m, 8.0, 0.0), cost::LETHAL, "beyond the disc nothing is forgotten");
        assert_eq!(m.forget_raised(3.0, 0.0, 1.6), 0, "nothing raised is left to forget");
        assert_eq!(m.forget_raised(f64::NAN, 0.0, 1.6), 0);
    }

    #[test]
    fn forgetting_under_a_height_keeps_what_is_taller() {
        // a 1 m body at (3, 0) and a 2.5 m tree at (-3, 0), both mapped: forgetting up to the
        // obstacle height round each drops the body and keeps the tree, its edge (whose mapped
        // heights are the mean of ground and crown) too
        let mut m = two_mounds_mapped((3.0, 0.0, 0.8, 1.0), (-3.0, 0.0, 0.8, 2.5));
        let at = |m: &Mapper, x: f64, y: f64| m.cost[m.grid.index(x, y).unwrap()];
        let top = m.cfg.obstacle_height_m;
        assert_eq!((at(&m, 3.0, 0.0), at(&m, -3.0, 0.0)), (cost::LETHAL, cost::LETHAL));
        assert!(m.forget_raised_under(3.0, 0.0, 1.3, top) >= 20);
        assert_eq!(m.forget_raised_under(-3.0, 0.0, 1.3, top), 0, "the tree and its edge stay");
        m.update_products();
        assert_eq!(at(&m, 3.0, 0.0), cost::UNKNOWN);
        assert_eq!(at(&m, -3.0, 0.0), cost::LETHAL);
        let k = m.grid.index(3.0, 1.2).unwrap();
        assert!(m.hits[k] >= m.cfg.min_hits && m.cost[k] < cost::INSCRIBED, "flat ground round the body stays known: {}", m.cost[k]);
    }

    #[test]
    fn the_rise_rule_leaves_noisy_flat_ground_alone() {
        // 60 frames of flat ground, each with its own error as a pose error gives (an offset and a
        // tilt, 5 cm each at the image's edges) and 2 cm per pixel, the grids updated every other
        // one: no cell may rise by the default rule's 0.15 m (the offset and the tilt move the
        // cells and the fitted ground together; the rest is averaged in the cell and its
        // reference)
        let pose = nadir_camera(0.0, 0.0, 25.0);
        let flat = synthetic_depth(&cam(), 25.0, None, &pose);
        let mut m = Mapper::new(small()).unwrap();
        assert_eq!(m.cfg.cost.rise_lethal_m, 0.15);
        let mut seed = 12345u64;
        let mut noise = || {
            // a sum of four uniforms, scaled to about 5 cm standard deviation
            (0..4).map(|_| {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (seed >> 33) as f32 / (1u64 << 31) as f32 - 0.5
            }).sum::<f32>() * 0.087
        };
        let mut lethal_max = 0;
        for i in 0..60 {
            let mut d = flat.clone();
            let (a0, ax, ay) = (noise(), noise(), noise());
            let (dw, w, h) = (d.width as usize, d.width as f32, d.height as f32);
            for (j, v) in d.data.iter_mut().enumerate() {
                let (u, vv) = ((j % dw) as f32 / w - 0.5, (j / dw) as f32 / h - 0.5);
                *v += a0 + 2.0 * (ax * u + ay * vv) + 0.4 * noise();
            }
            m.integrate(&d, None, &cam(), &pose, i as f64 * 0.2, &[]).unwrap();
            if i % 2 == 1 {
                m.update_products();
                lethal_max = lethal_max.max(m.cost.iter().filter(|&&c| c == cost::LETHAL).count());
            }
        }
        assert!(m.rise_n.iter().filter(|&&n| n >= RISE_SAMPLES).count() > 5000, "references settled");
        assert_eq!(lethal_max, 0, "no lethal cell on flat ground");
    }

    fn m_cell_centre(x: f64, y: f64) -> (f64, f64) {
        let g = GridSpec::square(small().grid_half_m, small().grid_resolution);
        g.center_of(g.index(x, y).unwrap())
    }

    #[test]
    fn bad_frames_are_refused_and_near_returns_dropped() {
        let mut m = Mapper::new(small()).unwrap();
        let pose = nadir_camera(0.0, 0.0, 25.0);
        let mut depth = synthetic_depth(&cam(), 25.0, None, &pose);
        let short = DepthImage { data: vec![1.0; 10], ..depth.clone() };
        assert!(m.integrate(&short, None, &cam(), &pose, 0.0, &[]).is_err());
        let mask = MonoImage::new(100, 100);
        assert!(m.integrate(&depth, Some(&mask), &cam(), &pose, 0.0, &[]).is_err());
        assert!(m.integrate(&depth, None, &PinholeCamera::from_hfov(64, 48, 70.0), &pose, 0.0, &[]).is_err());
        assert!(m.integrate(&depth, None, &cam(), &pose, f64::NAN, &[]).is_err());
        assert_eq!(m.frames, 0);
        // NaN, inf, 0 and flake returns near the lens are dropped
        depth.data[0] = f32::NAN;
        depth.data[322] = f32::INFINITY;
        depth.data[644] = 0.0;
        for k in 2000..2600 {
            depth.data[k] = 2.0;
        }
        let st = m.integrate(&depth, None, &cam(), &pose, 0.0, &[]).unwrap();
        assert!(st.dropped >= 150, "dropped {}", st.dropped);
        assert!(m.tree.occupied([0.0, 0.0, 23.0]) != Some(true));
        // the UGV's disc is left out
        let st2 = m.integrate(&depth, None, &cam(), &pose, 0.1, &[(0.0, 0.0, 1.5)]).unwrap();
        assert!(st2.dropped > st.dropped + 100);
    }
    #[test]
    fn inflation_as_costmap_2d() {
        let (w, h) = (21, 21);
        let mut base = vec![1i8; w * h];
        base[10 * w + 10] = cost::LETHAL;
        base[0] = cost::UNKNOWN;
        let c = CostConfig::default();
        let out = inflate(&base, w, h, &c, 0.25);
        assert_eq!(out[10 * w + 10], 100);
        assert_eq!(out[10 * w + 13], 99); // 0.75 m < inscribed 0.8
        let d = 5.0 * 0.25;
        let expect = (98.0 * (-3.0f64 * (d - 0.8)).exp()).round() as i8;
        assert_eq!(out[10 * w + 15], expect);
        assert_eq!(out[10 * w + 20], 1, "beyond the inflation radius (1.8 m)");
        assert_eq!(out[0], cost::UNKNOWN);
    }
}
