//! The procedural snow world: terrain under snow, a road network of packed snow, trees, rocks
//! and drifts, rasterised on a square grid centred on the map origin (ENU, metres).
use crate::noise::{fbm, hash01, FbmRow};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use snow_common::seed::derive;

/// Surface classes of a cell (the semantic ground truth).
pub const POWDER: u8 = 0;
pub const ROAD: u8 = 1;
pub const TREE: u8 = 2;
pub const ROCK: u8 = 3;

/// A drift counts as covering the road where it is deeper than this (m).
pub const DRIFT_COVER_M: f32 = 0.15;

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct WorldConfig {
    /// Side of the square world (m); the world spans [-size/2, size/2] in x and y.
    pub size_m: f64,
    /// Raster resolution (m per cell).
    pub resolution: f64,
    /// Peak-to-valley scale of the terrain relief (m).
    pub relief_m: f64,
    /// Branch roads leaving the main road (junctions).
    pub branches: (u32, u32),
    /// Tree acceptance probability on a 4 m jittered grid, inside and outside forest patches.
    pub tree_density: (f64, f64),
    /// Rock acceptance probability on a 10 m jittered grid.
    pub rock_density: f64,
    /// Drifts present from the start: (on the road, off the road).
    pub initial_drifts: (u32, u32),
}

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            size_m: 200.0,
            resolution: 0.1,
            relief_m: 6.0,
            branches: (1, 3),
            tree_density: (0.45, 0.025),
            rock_density: 0.10,
            initial_drifts: (2, 4),
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Road {
    /// Centreline sampled every metre (x, y).
    pub points: Vec<[f64; 2]>,
    pub width: f64,
}

impl Road {
    pub fn length(&self) -> f64 {
        self.points.windows(2).map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt()).sum()
    }
    /// Arc length of the centreline point nearest (x, y), sampled every `step` m from the start;
    /// None for an empty road.
    pub fn nearest(&self, x: f64, y: f64, step: f64) -> Option<f64> {
        let (mut best, mut bd) = (None, f64::MAX);
        let len = self.length();
        let mut s = 0.0;
        while s < len {
            let (p, _) = self.at(s);
            let d = (p[0] - x).hypot(p[1] - y);
            if d < bd {
                bd = d;
                best = Some(s);
            }
            s += step;
        }
        best
    }

    /// Point and heading at arc length `s` along the centreline.
    pub fn at(&self, s: f64) -> ([f64; 2], f64) {
        let mut acc = 0.0;
        for w in self.points.windows(2) {
            let l = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
            if acc + l >= s && l > 0.0 {
                let t = (s - acc) / l;
                let p = [w[0][0] + t * (w[1][0] - w[0][0]), w[0][1] + t * (w[1][1] - w[0][1])];
                return (p, (w[1][1] - w[0][1]).atan2(w[1][0] - w[0][0]));
            }
            acc += l;
        }
        let n = self.points.len();
        let (a, b) = (self.points[n - 2], self.points[n - 1]);
        (b, (b[1] - a[1]).atan2(b[0] - a[0]))
    }
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Tree {
    pub x: f64,
    pub y: f64,
    pub radius: f64,
    pub height: f64,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Rock {
    pub x: f64,
    pub y: f64,
    pub radius: f64,
    pub height: f64,
}

/// An elliptical snow mound; `height_at(t)` grows linearly from `start_time` over `growth_s`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Drift {
    pub id: u32,
    pub x: f64,
    pub y: f64,
    pub r_major: f64,
    pub r_minor: f64,
    pub yaw: f64,
    pub full_height: f64,
    pub start_time: f64,
    pub growth_s: f64,
    pub on_road: bool,
}

impl Drift {
    pub fn height_at(&self, t: f64) -> f64 {
        if self.growth_s <= 0.0 {
            return if t >= self.start_time { self.full_height } else { 0.0 };
        }
        self.full_height * ((t - self.start_time) / self.growth_s).clamp(0.0, 1.0)
    }
    pub fn is_initial(&self) -> bool {
        self.start_time <= 0.0 && self.growth_s <= 0.0
    }
    /// Mound profile (1 - r^2)^2 in the drift's elliptical coordinates; 0 outside.
    #[inline]
    pub fn shape(&self, x: f64, y: f64) -> f64 {
        let (dx, dy) = (x - self.x, y - self.y);
        let (s, c) = self.yaw.sin_cos();
        let u = (c * dx + s * dy) / self.r_major;
        let v = (-s * dx + c * dy) / self.r_minor;
        let r2 = u * u + v * v;
        if r2 >= 1.0 { 0.0 } else { (1.0 - r2) * (1.0 - r2) }
    }
}

pub struct World {
    pub seed: u64,
    pub cfg: WorldConfig,
    /// cells per side
    pub n: usize,
    pub res: f64,
    pub half: f64,
    /// Ground model: terrain with the road bed and berms, no objects, no drifts.
    pub ground: Vec<f32>,
    /// Ground plus trees, rocks and initial drifts.
    pub static_surface: Vec<f32>,
    /// What the camera sees now: static surface plus the dynamic drifts at the current time.
    pub surface: Vec<f32>,
    pub class: Vec<u8>,
    /// Baked snow albedo of road and powder cells (texture, tyre tracks, glints).
    pub albedo: Vec<f32>,
    /// Distance from the nearest road centreline (m, capped) and that road's index.
    pub road_center: Vec<f32>,
    pub road_id: Vec<u8>,
    pub roads: Vec<Road>,
    pub trees: Vec<Tree>,
    pub rocks: Vec<Rock>,
    pub drifts: Vec<Drift>,
    /// Coarse tiles (TILE cells a side): max surface height and max slope (3x3-dilated).
    pub tile_n: usize,
    pub tile_max: Vec<f32>,
    pub tile_lip: Vec<f32>,
    pub z_max: f32,
    applied_drift_t: f64,
}

pub const TILE: usize = 32;
const ROAD_CAP: f32 = 30.0;

fn catmull_rom(ctrl: &[[f64; 2]], step: f64) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    for i in 0..ctrl.len() - 1 {
        let p0 = ctrl[i.saturating_sub(1)];
        let p1 = ctrl[i];
        let p2 = ctrl[i + 1];
        let p3 = ctrl[(i + 2).min(ctrl.len() - 1)];
        let len = ((p2[0] - p1[0]).powi(2) + (p2[1] - p1[1]).powi(2)).sqrt();
        let n = (len / step).ceil().max(1.0) as usize;
        for k in 0..n {
            let t = k as f64 / n as f64;
            let (t2, t3) = (t * t, t * t * t);
            let f = |a: f64, b: f64, c: f64, d: f64| {
                0.5 * (2.0 * b + (-a + c) * t + (2.0 * a - 5.0 * b + 4.0 * c - d) * t2 + (-a + 3.0 * b - 3.0 * c + d) * t3)
            };
            out.push([f(p0[0], p1[0], p2[0], p3[0]), f(p0[1], p1[1], p2[1], p3[1])]);
        }
    }
    out.push(*ctrl.last().unwrap());
    out
}

#[inline]
fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl World {
    pub fn generate(seed: u64, cfg: &WorldConfig) -> World {
        let mut rng = ChaCha8Rng::seed_from_u64(derive(seed, "world"));
        let res = cfg.resolution;
        let n = (cfg.size_m / res).round() as usize;
        let half = cfg.size_m / 2.0;
        let nseed = derive(seed, "terrain") as u32;

        // --- roads ---------------------------------------------------------------------
        let mut roads = Vec::new();
        let m = half * 1.05;
        let horizontal = rng.gen_bool(0.5);
        let nctrl = 6;
        let mut ctrl = Vec::new();
        let off0 = rng.gen_range(-0.4..0.4) * half;
        for i in 0..nctrl {
            let a = -m + 2.0 * m * i as f64 / (nctrl - 1) as f64;
            let b = (off0 + rng.gen_range(-0.3..0.3) * half).clamp(-0.7 * half, 0.7 * half);
            ctrl.push(if horizontal { [a, b] } else { [b, a] });
        }
        roads.push(Road { points: catmull_rom(&ctrl, 1.0), width: rng.gen_range(4.0..6.0) });
        let nb = rng.gen_range(cfg.branches.0..=cfg.branches.1);
        for _ in 0..nb {
            let main = &roads[0];
            let (p, heading) = main.at(main.length() * rng.gen_range(0.2..0.8));
            let side = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
            let mut dir = heading + side * rng.gen_range(1.0..2.0);
            let mut pts = vec![p];
            let mut cur = p;
            let seg = 25.0;
            for _ in 0..12 {
                dir += rng.gen_range(-0.35..0.35);
                cur = [cur[0] + seg * dir.cos(), cur[1] + seg * dir.sin()];
                pts.push(cur);
                if cur[0].abs() > m || cur[1].abs() > m {
                    break;
                }
            }
            roads.push(Road { points: catmull_rom(&pts, 1.0), width: rng.gen_range(3.0..4.5) });
        }

        // --- road distance field --------------------------------------------------------
        let mut road_center = vec![ROAD_CAP; n * n];
        let mut road_id = vec![0u8; n * n];
        for (ri, road) in roads.iter().enumerate() {
            let reach = road.width / 2.0 + 6.0;
            for w in road.points.windows(2) {
                let (a, b) = (w[0], w[1]);
                let (ix0, ix1) = (((a[0].min(b[0]) - reach + half) / res).floor(), ((a[0].max(b[0]) + reach + half) / res).ceil());
                let (iy0, iy1) = (((a[1].min(b[1]) - reach + half) / res).floor(), ((a[1].max(b[1]) + reach + half) / res).ceil());
                let (ab0, ab1) = (b[0] - a[0], b[1] - a[1]);
                let l2 = (ab0 * ab0 + ab1 * ab1).max(1e-12);
                for iy in (iy0.max(0.0) as usize)..(iy1.min(n as f64) as usize) {
                    let y = (iy as f64 + 0.5) * res - half;
                    for ix in (ix0.max(0.0) as usize)..(ix1.min(n as f64) as usize) {
                        let x = (ix as f64 + 0.5) * res - half;
                        let t = (((x - a[0]) * ab0 + (y - a[1]) * ab1) / l2).clamp(0.0, 1.0);
                        let d = ((x - a[0] - t * ab0).powi(2) + (y - a[1] - t * ab1).powi(2)).sqrt() as f32;
                        let k = iy * n + ix;
                        // the road whose edge is nearest wins, so junctions keep each road's width
                        let edge_new = d - road.width as f32 / 2.0;
                        let edge_old = road_center[k] - roads[road_id[k] as usize].width as f32 / 2.0;
                        if edge_new < edge_old {
                            road_center[k] = d;
                            road_id[k] = ri as u8;
                        }
                    }
                }
            }
        }

        // --- ground ---------------------------------------------------------------------
        let relief = cfg.relief_m as f32;
        let half_widths: Vec<f32> = roads.iter().map(|r| r.width as f32 / 2.0).collect();
        let mut ground = vec![0f32; n * n];
        let mut class = vec![POWDER; n * n];
        ground.par_chunks_mut(n).zip(class.par_chunks_mut(n)).enumerate().for_each(|(iy, (row, crow))| {
            let y = ((iy as f64 + 0.5) * res - half) as f32;
            let (mut low_row, mut full_row) = (FbmRow::new(nseed, y, 90.0, 2), FbmRow::new(nseed ^ 0x55, y, 22.0, 3));
            let (mut berm_row, mut rough_row) = (FbmRow::new(nseed ^ 0x77, y, 15.0, 2), FbmRow::new(nseed ^ 0x99, y, 1.2, 3));
            for ix in 0..n {
                let x = ((ix as f64 + 0.5) * res - half) as f32;
                let k = iy * n + ix;
                let low = relief * low_row.at(x);
                let full = low + 0.25 * relief * full_row.at(x);
                let hw = half_widths[road_id[k] as usize];
                let e = (road_center[k] - hw) as f64; // signed distance to the road edge
                let w = 1.0 - smoothstep(0.0, 4.0, e) as f32;
                let mut h = full + (low - full) * w;
                // packed road bed a few cm low, plough berms just outside the edge
                if e < 0.0 {
                    h -= 0.05 * smoothstep(0.0, 0.6, -e) as f32;
                    crow[ix] = ROAD;
                }
                let berm = (-((e - 0.9) / 0.6).powi(2)).exp() as f32;
                let berm_amp = 0.10 + 0.15 * (0.5 + 0.5 * berm_row.at(x));
                h += berm * berm_amp;
                // powder micro-relief and wind ripples; the road is smoother
                let rough = if e < 0.0 { 0.008 } else { 0.035 };
                h += rough * rough_row.at(x);
                row[ix] = h;
            }
        });

        // --- objects --------------------------------------------------------------------
        let forest_seed = derive(seed, "forest") as u32;
        let clear_of_road = |x: f64, y: f64, r: f64| -> bool {
            let ix = (((x + half) / res) as isize).clamp(0, n as isize - 1) as usize;
            let iy = (((y + half) / res) as isize).clamp(0, n as isize - 1) as usize;
            let k = iy * n + ix;
            (road_center[k] as f64) > half_widths[road_id[k] as usize] as f64 + r + 2.0
        };
        let mut trees = Vec::new();
        jittered_grid(&mut rng, cfg.size_m, 4.0, |rng, x, y| {
            let forest = fbm(forest_seed, x as f32, y as f32, 45.0, 3) > 0.12;
            let p = if forest { cfg.tree_density.0 } else { cfg.tree_density.1 };
            let radius = rng.gen_range(1.2..2.6);
            let height = radius * rng.gen_range(2.2..3.4);
            if rng.gen_bool(p) && clear_of_road(x, y, radius) {
                trees.push(Tree { x, y, radius, height });
            }
        });
        let mut rocks = Vec::new();
        jittered_grid(&mut rng, cfg.size_m, 10.0, |rng, x, y| {
            let radius = rng.gen_range(0.5..1.4);
            let height = radius * rng.gen_range(0.5..0.9);
            if rng.gen_bool(cfg.rock_density) && clear_of_road(x, y, radius) {
                rocks.push(Rock { x, y, radius, height });
            }
        });
        let mut drifts = Vec::new();
        for k in 0..(cfg.initial_drifts.0 + cfg.initial_drifts.1) {
            let on_road = k < cfg.initial_drifts.0;
            let (x, y, yaw) = if on_road {
                let r = &roads[rng.gen_range(0..roads.len())];
                let (p, h) = r.at(r.length() * rng.gen_range(0.1..0.9));
                (p[0], p[1], h + std::f64::consts::FRAC_PI_2 + rng.gen_range(-0.4..0.4))
            } else {
                (rng.gen_range(-0.85..0.85) * half, rng.gen_range(-0.85..0.85) * half, rng.gen_range(0.0..std::f64::consts::PI))
            };
            drifts.push(Drift {
                id: k,
                x,
                y,
                r_major: rng.gen_range(3.5..6.5),
                r_minor: rng.gen_range(2.0..3.5),
                yaw,
                full_height: rng.gen_range(0.4..1.2),
                start_time: 0.0,
                growth_s: 0.0,
                on_road,
            });
        }

        let mut w = World {
            seed,
            cfg: cfg.clone(),
            n,
            res,
            half,
            static_surface: ground.clone(),
            surface: Vec::new(),
            ground,
            albedo: Vec::new(),
            class,
            road_center,
            road_id,
            roads,
            trees,
            rocks,
            drifts,
            tile_n: n.div_ceil(TILE),
            tile_max: Vec::new(),
            tile_lip: Vec::new(),
            z_max: 0.0,
            applied_drift_t: 0.0,
        };
        w.stamp_objects();
        w.bake_albedo();
        w.surface = w.static_surface.clone();
        w.update_tiles(0, 0, n, n);
        w
    }

    fn stamp_objects(&mut self) {
        for t in self.trees.clone() {
            // a cone
            self.stamp_obstacle(t.x, t.y, t.radius, TREE, |dist2| {
                let d = dist2.sqrt();
                (d < t.radius).then(|| t.height * (1.0 - d / t.radius))
            });
        }
        for r in self.rocks.clone() {
            // a half ellipsoid
            self.stamp_obstacle(r.x, r.y, r.radius, ROCK, |dist2| {
                let d2 = dist2 / (r.radius * r.radius);
                (d2 < 1.0).then(|| r.height * (1.0 - d2).sqrt())
            });
        }
        let drifts: Vec<Drift> = self.drifts.iter().filter(|d| d.is_initial()).copied().collect();
        for d in &drifts {
            self.for_cells(d.x, d.y, d.r_major, |w, k, x, y| {
                w.static_surface[k] += (d.full_height * d.shape(x, y)) as f32;
            });
        }
    }

    /// Within radius `r` of (cx, cy), raise the static surface to ground + `profile(squared
    /// distance)` (None = outside the shape) where that is higher, marking those cells `class`.
    fn stamp_obstacle(&mut self, cx: f64, cy: f64, r: f64, class: u8, profile: impl Fn(f64) -> Option<f64>) {
        self.for_cells(cx, cy, r, |w, k, x, y| {
            if let Some(h) = profile((x - cx).powi(2) + (y - cy).powi(2)) {
                let top = w.ground[k] as f64 + h;
                if top > w.static_surface[k] as f64 {
                    w.static_surface[k] = top as f32;
                    w.class[k] = class;
                }
            }
        });
    }

    /// Texture of the snow surface, one value per cell: powder has more grain, ripples and
    /// glints; the packed road is smoother, a few percent darker, with faint tyre tracks.
    fn bake_albedo(&mut self) {
        let (n, res, half) = (self.n, self.res, self.half);
        let wseed = self.seed as u32;
        let mut albedo = vec![0f32; n * n];
        let class = &self.class;
        let road_center = &self.road_center;
        albedo.par_chunks_mut(n).enumerate().for_each(|(iy, row)| {
            let y = ((iy as f64 + 0.5) * res - half) as f32;
            let mut large_row = FbmRow::new(wseed ^ ALBEDO_LARGE, y, ALBEDO_LARGE_SCALE_M, 2);
            for (ix, a) in row.iter_mut().enumerate() {
                let x = ((ix as f64 + 0.5) * res - half) as f32;
                let k = iy * n + ix;
                let large = large_row.at(x);
                *a = if class[k] == ROAD {
                    road_albedo_with(wseed, x, y, road_center[k], large)
                } else {
                    powder_albedo_with(wseed, x, y, large)
                };
            }
        });
        self.albedo = albedo;
    }

    /// Visit the cells within `r` of (cx, cy): closure gets (world, index, x, y).
    fn for_cells(&mut self, cx: f64, cy: f64, r: f64, mut f: impl FnMut(&mut World, usize, f64, f64)) {
        let (x0, x1) = (self.cell(cx - r), self.cell(cx + r));
        let (y0, y1) = (self.cell(cy - r), self.cell(cy + r));
        for iy in y0..=y1 {
            for ix in x0..=x1 {
                let (x, y) = self.cell_center(ix, iy);
                f(self, iy * self.n + ix, x, y);
            }
        }
    }

    #[inline]
    pub fn cell(&self, c: f64) -> usize {
        (((c + self.half) / self.res).floor() as isize).clamp(0, self.n as isize - 1) as usize
    }

    #[inline]
    pub fn cell_center(&self, ix: usize, iy: usize) -> (f64, f64) {
        ((ix as f64 + 0.5) * self.res - self.half, (iy as f64 + 0.5) * self.res - self.half)
    }

    pub fn contains(&self, x: f64, y: f64) -> bool {
        x.abs() < self.half && y.abs() < self.half
    }

    /// Recompute the coarse tiles over a cell rectangle [x0, x1) x [y0, y1).
    fn update_tiles(&mut self, x0: usize, y0: usize, x1: usize, y1: usize) {
        let tn = self.tile_n;
        if self.tile_max.is_empty() {
            self.tile_max = vec![f32::MIN; tn * tn];
            self.tile_lip = vec![0.0; tn * tn];
        }
        let (tx0, ty0) = (x0 / TILE, y0 / TILE);
        let (tx1, ty1) = ((x1.max(1) - 1) / TILE, (y1.max(1) - 1) / TILE);
        let n = self.n;
        let mut raw_lip = vec![0f32; tn * tn];
        for ty in ty0.saturating_sub(1)..=(ty1 + 1).min(tn - 1) {
            for tx in tx0.saturating_sub(1)..=(tx1 + 1).min(tn - 1) {
                let (mut mx, mut lip) = (f32::MIN, 0f32);
                for iy in ty * TILE..((ty + 1) * TILE).min(n) {
                    for ix in tx * TILE..((tx + 1) * TILE).min(n) {
                        let k = iy * n + ix;
                        let h = self.surface[k];
                        mx = mx.max(h);
                        if ix + 1 < n {
                            lip = lip.max((self.surface[k + 1] - h).abs());
                        }
                        if iy + 1 < n {
                            lip = lip.max((self.surface[k + n] - h).abs());
                        }
                    }
                }
                self.tile_max[ty * tn + tx] = mx;
                raw_lip[ty * tn + tx] = lip / self.res as f32 * 1.5 + 0.05;
            }
        }
        for ty in ty0..=ty1.min(tn - 1) {
            for tx in tx0..=tx1.min(tn - 1) {
                let mut l = 0f32;
                for dy in -1i32..=1 {
                    for dx in -1i32..=1 {
                        let (a, b) = (tx as i32 + dx, ty as i32 + dy);
                        if a >= 0 && b >= 0 && (a as usize) < tn && (b as usize) < tn {
                            let k = b as usize * tn + a as usize;
                            let v = if raw_lip[k] > 0.0 { raw_lip[k] } else { self.tile_lip[k] };
                            l = l.max(v);
                        }
                    }
                }
                self.tile_lip[ty * tn + tx] = l;
            }
        }
        self.z_max = self.tile_max.iter().copied().fold(f32::MIN, f32::max);
    }

    /// Add a drift that will form later (from a scenario).
    /// Take out the trees and rocks that reach into any of the discs `[x, y, r]`, and re-stamp
    /// the surface: the scenario keeps a way round every drift on the road (a drift across the
    /// road with trees close on both sides would leave no way to the goal at all). Returns how
    /// many objects were taken out. Dynamic drifts keep their height at the time last applied.
    pub fn keep_clear(&mut self, discs: &[[f64; 3]]) -> usize {
        let reaches = |x: f64, y: f64, r: f64| discs.iter().any(|d| (x - d[0]).hypot(y - d[1]) < d[2] + r);
        let before = self.trees.len() + self.rocks.len();
        self.trees.retain(|t| !reaches(t.x, t.y, t.radius));
        self.rocks.retain(|o| !reaches(o.x, o.y, o.radius));
        let removed = before - self.trees.len() - self.rocks.len();
        if removed == 0 {
            return 0;
        }
        for c in self.class.iter_mut() {
            if *c == TREE || *c == ROCK {
                *c = POWDER;
            }
        }
        self.static_surface = self.ground.clone();
        self.stamp_objects();
        self.surface = self.static_surface.clone();
        let t = self.applied_drift_t;
        let dynamic: Vec<Drift> = self.drifts.iter().filter(|d| !d.is_initial() && d.height_at(t) > 0.0).copied().collect();
        for d in &dynamic {
            self.for_cells(d.x, d.y, d.r_major, |w, k, x, y| {
                w.surface[k] += (d.height_at(t) * d.shape(x, y)) as f32;
            });
        }
        let n = self.n;
        self.update_tiles(0, 0, n, n);
        removed
    }

    /// The shortest way (m, 4-connected cells) for a disc of radius `body_r` from `from` to `to` over cells of `step` (m),
    /// clear of trees and rocks (their whole footprint, as the costmap sees them) and of snow
    /// `max_depth` deep or more, with the dynamic drifts at their full height? None: no way at all (the scenario's check that a mission
    /// can be done, rust_nodes/sim/tests/feasible.rs).
    pub fn route_length(&self, from: [f64; 2], to: [f64; 2], body_r: f64, max_depth: f64, step: f64) -> Option<f64> {
        let m = (2.0 * self.half / step).floor() as usize;
        let idx = |x: f64, y: f64| -> Option<usize> {
            let (i, j) = (((x + self.half) / step).floor(), ((y + self.half) / step).floor());
            (i >= 0.0 && j >= 0.0 && (i as usize) < m && (j as usize) < m).then(|| j as usize * m + i as usize)
        };
        let centre = |k: usize| ((k % m) as f64 * step + step / 2.0 - self.half, (k / m) as f64 * step + step / 2.0 - self.half);
        let mut blocked = vec![false; m * m];
        let block_disc = |x: f64, y: f64, r: f64, blocked: &mut Vec<bool>| {
            let n = (r / step).ceil() as isize + 1;
            let Some(k0) = idx(x, y) else { return };
            let (i0, j0) = ((k0 % m) as isize, (k0 / m) as isize);
            for j in (j0 - n).max(0)..=(j0 + n).min(m as isize - 1) {
                for i in (i0 - n).max(0)..=(i0 + n).min(m as isize - 1) {
                    let k = j as usize * m + i as usize;
                    let (cx, cy) = centre(k);
                    if (cx - x).hypot(cy - y) < r {
                        blocked[k] = true;
                    }
                }
            }
        };
        for t in &self.trees {
            block_disc(t.x, t.y, t.radius + body_r, &mut blocked);
        }
        for o in &self.rocks {
            block_disc(o.x, o.y, o.radius + body_r, &mut blocked);
        }
        let dynamic: Vec<&Drift> = self.drifts.iter().filter(|d| !d.is_initial()).collect();
        for k in 0..m * m {
            let (x, y) = centre(k);
            let c = self.cell(y) * self.n + self.cell(x);
            let mut depth = (self.static_surface[c] - self.ground[c]) as f64;
            if self.class[c] == TREE || self.class[c] == ROCK {
                continue;
            }
            depth += dynamic.iter().map(|d| d.full_height * d.shape(x, y)).sum::<f64>();
            if depth >= max_depth {
                block_disc(x, y, body_r, &mut blocked);
            }
        }
        let (Some(a), Some(b)) = (idx(from[0], from[1]), idx(to[0], to[1])) else { return None };
        let mut dist = vec![u32::MAX; m * m];
        let mut queue = std::collections::VecDeque::from([a]);
        dist[a] = 0;
        while let Some(k) = queue.pop_front() {
            if k == b {
                return Some(dist[k] as f64 * step);
            }
            let (i, j) = ((k % m) as isize, (k / m) as isize);
            for (di, dj) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
                let (p, q) = (i + di, j + dj);
                if p < 0 || q < 0 || p >= m as isize || q >= m as isize {
                    continue;
                }
                let n = q as usize * m + p as usize;
                if dist[n] == u32::MAX && (!blocked[n] || n == b) {
                    dist[n] = dist[k] + 1;
                    queue.push_back(n);
                }
            }
        }
        None
    }

    pub fn add_drift(&mut self, d: Drift) {
        self.drifts.push(d);
    }

    /// Bring the surface to time `t`: re-stamp every dynamic drift whose height changed.
    pub fn set_time(&mut self, t: f64) {
        let prev = self.applied_drift_t;
        let dynamic: Vec<Drift> = self.drifts.iter().filter(|d| !d.is_initial()).copied().collect();
        for d in dynamic {
            if (d.height_at(t) - d.height_at(prev)).abs() < 1e-6 {
                continue;
            }
            let (x0, x1) = (self.cell(d.x - d.r_major), self.cell(d.x + d.r_major));
            let (y0, y1) = (self.cell(d.y - d.r_major), self.cell(d.y + d.r_major));
            for iy in y0..=y1 {
                for ix in x0..=x1 {
                    let (x, y) = self.cell_center(ix, iy);
                    let k = iy * self.n + ix;
                    let mut h = self.static_surface[k] as f64;
                    for o in self.drifts.iter().filter(|o| !o.is_initial()) {
                        h += o.height_at(t) * o.shape(x, y);
                    }
                    self.surface[k] = h as f32;
                }
            }
            self.update_tiles(x0, y0, x1 + 1, y1 + 1);
        }
        self.applied_drift_t = t;
    }

    /// Bilinear surface height at (x, y) (clamped at the border).
    #[inline]
    pub fn height(&self, x: f64, y: f64) -> f64 {
        self.height_fast(x, y, 1.0 / self.res)
    }

    /// Surface height with a precomputed 1/resolution (the renderer's inner loop).
    #[inline(always)]
    pub fn height_fast(&self, x: f64, y: f64, inv_res: f64) -> f64 {
        bilinear(&self.surface, self.n, (x + self.half) * inv_res - 0.5, (y + self.half) * inv_res - 0.5)
    }

    #[inline]
    pub fn ground_height(&self, x: f64, y: f64) -> f64 {
        bilinear(&self.ground, self.n, (x + self.half) / self.res - 0.5, (y + self.half) / self.res - 0.5)
    }

    /// Snow above the ground model at (x, y) that is not an object: drift depth (m).
    pub fn drift_depth(&self, x: f64, y: f64) -> f64 {
        let k = self.cell(y) * self.n + self.cell(x);
        if self.class[k] == TREE || self.class[k] == ROCK {
            return 0.0;
        }
        (self.surface[k] - self.ground[k]).max(0.0) as f64
    }

    /// Signed distance to the nearest road edge (negative on the road).
    pub fn road_edge_distance(&self, x: f64, y: f64) -> f64 {
        let k = self.cell(y) * self.n + self.cell(x);
        (self.road_center[k] - self.roads[self.road_id[k] as usize].width as f32 / 2.0) as f64
    }

    /// Semantic class at (x, y) now: road under a drift deeper than DRIFT_COVER_M is not road.
    pub fn is_road(&self, x: f64, y: f64) -> bool {
        let k = self.cell(y) * self.n + self.cell(x);
        self.class[k] == ROAD && self.surface[k] - self.ground[k] < DRIFT_COVER_M
    }

    /// Is the disc of radius r at (x, y) touching a tree or rock?
    pub fn hits_obstacle(&self, x: f64, y: f64, r: f64) -> bool {
        self.trees.iter().any(|t| (t.x - x).hypot(t.y - y) < t.radius * 0.6 + r)
            || self.rocks.iter().any(|o| (o.x - x).hypot(o.y - y) < o.radius * 0.8 + r)
    }
}

pub fn powder_albedo(wseed: u32, x: f32, y: f32) -> f32 {
    powder_albedo_with(wseed, x, y, fbm(wseed ^ ALBEDO_LARGE, x, y, ALBEDO_LARGE_SCALE_M, 2))
}

/// The albedos' large-scale variation: `fbm(wseed ^ ALBEDO_LARGE, x, y, ALBEDO_LARGE_SCALE_M, 2)`.
const ALBEDO_LARGE: u32 = 0x52;
const ALBEDO_LARGE_SCALE_M: f32 = 9.0;

/// [`powder_albedo`] given its large-scale term.
fn powder_albedo_with(wseed: u32, x: f32, y: f32, large: f32) -> f32 {
    let fine = crate::noise::value(wseed ^ 0x51, x * 7.0, y * 7.0);
    let ripple = crate::noise::value(wseed ^ 0x56, x * 1.3 + y * 0.4, y * 1.3 - x * 0.2);
    let a = 0.91 + 0.035 * large + 0.03 * fine + 0.012 * ripple;
    if hash01(wseed ^ 0x57, (x * 30.0) as i32, (y * 30.0) as i32) > 0.992 { 1.2 } else { a }
}

/// The packed road's albedo at (x, y), `center_dist` metres from its centre line, given the
/// large-scale term (as [`powder_albedo_with`]).
fn road_albedo_with(wseed: u32, x: f32, y: f32, center_dist: f32, large: f32) -> f32 {
    let fine = crate::noise::value(wseed ^ 0x51, x * 7.0, y * 7.0);
    let track = (-((center_dist - 0.8) / 0.14).powi(2)).exp() * (0.5 + 0.5 * fbm(wseed ^ 0x55, x, y, 6.0, 2)).max(0.0);
    0.885 + 0.025 * large + 0.010 * fine - 0.035 * track
}

/// Visit a jittered grid of `g`-metre cells over the world: for each cell, a point drawn
/// uniformly in its inner 80%, handed to `f` with the generator for further draws.
fn jittered_grid(rng: &mut ChaCha8Rng, size_m: f64, g: f64, mut f: impl FnMut(&mut ChaCha8Rng, f64, f64)) {
    let half = size_m / 2.0;
    let cells = (size_m / g) as i32;
    for j in 0..cells {
        for i in 0..cells {
            let x = -half + (i as f64 + rng.gen_range(0.1..0.9)) * g;
            let y = -half + (j as f64 + rng.gen_range(0.1..0.9)) * g;
            f(rng, x, y);
        }
    }
}

#[inline(always)]
pub fn bilinear(g: &[f32], n: usize, fx: f64, fy: f64) -> f64 {
    let fx = fx.clamp(0.0, (n - 1) as f64 - 1e-9);
    let fy = fy.clamp(0.0, (n - 1) as f64 - 1e-9);
    let (ix, iy) = (fx as usize, fy as usize);
    let (tx, ty) = (fx - ix as f64, fy - iy as f64);
    let k = iy * n + ix;
    let (a, b, c, d) = (g[k] as f64, g[k + 1] as f64, g[k + n] as f64, g[k + n + 1] as f64);
    let ab = a + (b - a) * tx;
    let cd = c + (d - c) * tx;
    ab + (cd - ab) * ty
}

#[cfg(test)]
mod tests {
    use super::*;
    fn small() -> World {
        World::generate(5, &WorldConfig { size_m: 200.0, resolution: 0.2, ..Default::default() })
    }

    #[test]
    fn keep_clear_takes_out_the_objects_in_the_discs_and_restamps() {
        let mut w = small();
        let t = w.trees[w.trees.len() / 2].clone();
        let (n_trees, n_rocks) = (w.trees.len(), w.rocks.len());
        let k = w.cell(t.y) * w.n + w.cell(t.x);
        assert_eq!(w.class[k], TREE);
        assert!(w.height(t.x, t.y) > w.ground_height(t.x, t.y) + 1.0);
        // a disc 3 m off the tree's centre that reaches into it
        let removed = w.keep_clear(&[[t.x + 3.0, t.y, 3.0 - t.radius + 0.1]]);
        assert!(removed >= 1 && w.trees.len() + w.rocks.len() == n_trees + n_rocks - removed);
        assert!(!w.trees.iter().any(|o| o.x == t.x && o.y == t.y));
        assert_eq!(w.class[k], POWDER);
        assert!((w.height(t.x, t.y) - w.ground_height(t.x, t.y)).abs() < 0.05, "the cone is gone");
        assert!(!w.hits_obstacle(t.x, t.y, 0.5));
        // the other objects are still there, stamped
        let o = w.trees.iter().find(|o| (o.x - t.x).hypot(o.y - t.y) > 20.0).unwrap();
        assert!(w.height(o.x, o.y) > w.ground_height(o.x, o.y) + 1.0);
        assert_eq!(w.keep_clear(&[[t.x, t.y, 0.01]]), 0, "nothing left there to take out");
    }

    #[test]
    fn a_route_goes_round_objects_and_deep_snow_or_there_is_none() {
        let mut w = small();
        let road = w.roads[0].clone();
        let (a, b) = (road.at(40.0).0, road.at(70.0).0);
        let free = w.route_length(a, b, 0.8, 0.45, 0.25).expect("along the road");
        assert!(free >= 30.0 * 0.95 && free <= 30.0 * 1.5, "{free}");
        // a drift across the road 60 m wide and 2 m high: no way past it within the world
        let (p, h) = road.at(55.0);
        w.add_drift(Drift { id: 99, x: p[0], y: p[1], r_major: 400.0, r_minor: 3.0, yaw: h + std::f64::consts::FRAC_PI_2, full_height: 2.0, start_time: 10.0, growth_s: 5.0, on_road: true });
        assert_eq!(w.route_length(a, b, 0.8, 0.45, 0.25), None);
    }
    #[test]
    fn world_is_deterministic_and_has_roads_with_junctions_and_obstacles() {
        let (a, b) = (small(), small());
        assert_eq!(a.surface, b.surface);
        assert!(a.roads.len() >= 2, "main road plus at least one branch");
        for r in &a.roads {
            assert!((3.0..=6.0).contains(&r.width));
            assert!(r.length() > 50.0);
        }
        assert!(a.trees.len() > 50, "{} trees", a.trees.len());
        assert!(!a.rocks.is_empty());
        let road_frac = a.class.iter().filter(|&&c| c == ROAD).count() as f64 / a.class.len() as f64;
        assert!((0.02..0.25).contains(&road_frac), "{road_frac}");
        // no tree stands on a road
        for t in &a.trees {
            assert!(a.road_edge_distance(t.x, t.y) > t.radius);
        }
    }
    #[test]
    fn drifts_form_over_time() {
        let mut w = small();
        let (p, h) = w.roads[0].at(60.0);
        w.add_drift(Drift { id: 99, x: p[0], y: p[1], r_major: 5.0, r_minor: 3.0, yaw: h + 1.57, full_height: 1.0, start_time: 10.0, growth_s: 10.0, on_road: true });
        w.set_time(5.0);
        assert!(w.drift_depth(p[0], p[1]) < 0.05);
        assert!(w.is_road(p[0], p[1]));
        w.set_time(15.0);
        assert!((w.drift_depth(p[0], p[1]) - 0.5).abs() < 0.1);
        w.set_time(30.0);
        assert!((w.drift_depth(p[0], p[1]) - 1.0).abs() < 0.1);
        assert!(!w.is_road(p[0], p[1]), "a deep drift covers the road");
        assert!(w.z_max as f64 >= w.height(p[0], p[1]));
    }
}
