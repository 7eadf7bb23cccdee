//! The RGB-D camera: per-pixel ray casting of the height-field world (sphere tracing with a
//! tile-wise Lipschitz bound), Lambert + sky shading with a precomputed sun shadow map,
//! procedural snow texture, the UGV as two boxes, then weather in image space (whiteout,
//! exposure/saturation, falling snow, vignetting, noise) and the depth sensor model.
use crate::noise::{hash01, value};
use crate::weather::Weather;
use crate::world::{World, DRIFT_COVER_M, ROAD, ROCK, TILE, TREE};
use nalgebra::{Isometry3, Point3, Vector3};
use serde::{Deserialize, Serialize};
use snow_common::{DepthImage, MonoImage, PinholeCamera, RgbImage};

/// Depth sensor model: sigma(Z) = a + b Z^2, random dropouts, max range.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct DepthModel {
    pub sigma_a: f64,
    pub sigma_b: f64,
    pub dropout: f64,
    pub max_range: f64,
    /// Fraction of large snowflakes that return a (false) near depth.
    pub flake_returns: f64,
}

impl Default for DepthModel {
    fn default() -> Self {
        DepthModel { sigma_a: 0.01, sigma_b: 0.00015, dropout: 0.01, max_range: 60.0, flake_returns: 0.3 }
    }
}

/// The UGV as the renderer needs it: footprint centre on the ground, heading.
#[derive(Clone, Copy, Debug)]
pub struct UgvShape {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub yaw: f64,
}

/// Chassis and cabin boxes in the UGV's body frame: (min, max) corners and linear colour.
pub const UGV_BOXES: [([f64; 3], [f64; 3], [f32; 3]); 2] = [
    ([-0.9, -0.55, 0.15], [0.9, 0.55, 0.65], [0.80, 0.28, 0.06]),
    ([0.05, -0.48, 0.65], [0.75, 0.48, 1.0], [0.10, 0.10, 0.12]),
];
pub const UGV_LENGTH: f64 = 1.8;
pub const UGV_WIDTH: f64 = 1.1;
pub const UGV_HEIGHT: f64 = 1.0;

/// Axis-aligned pixel box (x0, y0, x1, y1), exclusive max.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PixelBox {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
    /// Fraction of the unclipped box inside the image.
    pub visible: f64,
}

pub struct Frame {
    pub rgb: RgbImage,
    /// Noisy sensor depth (NaN = no return).
    pub depth: DepthImage,
    /// Ground-truth road mask (255 = road).
    pub mask: MonoImage,
    pub ugv_box: Option<PixelBox>,
}

struct ShadowMap {
    key: (u64, i64, i64),
    n: usize,
    res: f64,
    half: f64,
    lit: Vec<f32>,
}

pub struct Renderer {
    pub cam: PinholeCamera,
    pub depth_model: DepthModel,
    shadow: Option<ShadowMap>,
    srgb: Vec<u8>,
}

const LUT: usize = 4096;
const MIN_STEP: f64 = 0.12;
const LIP_CAP: f64 = 0.35;
const HIT_EPS: f64 = 0.015;
const OVER_RELAX: f64 = 1.5;

impl Renderer {
    pub fn new(cam: PinholeCamera) -> Self {
        let srgb = (0..LUT)
            .map(|i| {
                let v = i as f64 / (LUT - 1) as f64;
                let s = if v <= 0.0031308 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 };
                (s * 255.0).round().clamp(0.0, 255.0) as u8
            })
            .collect();
        Renderer { cam, depth_model: DepthModel::default(), shadow: None, srgb }
    }

    fn ensure_shadow(&mut self, world: &World, weather: &Weather) {
        let key = (world.seed, (weather.sun_elevation_deg * 100.0) as i64, (weather.sun_azimuth_deg * 100.0) as i64);
        if self.shadow.as_ref().map(|s| s.key) == Some(key) {
            return;
        }
        let s = weather.sun_dir();
        let res = world.res * 2.0;
        let n = (world.cfg.size_m / res) as usize;
        let half = world.half;
        let tn = world.tile_n;
        let mut dil = vec![f32::MIN; tn * tn];
        for ty in 0..tn {
            for tx in 0..tn {
                let mut m = f32::MIN;
                for dy in -1i32..=1 {
                    for dx in -1i32..=1 {
                        let (a, b) = (tx as i32 + dx, ty as i32 + dy);
                        if a >= 0 && b >= 0 && (a as usize) < tn && (b as usize) < tn {
                            m = m.max(world.tile_max[b as usize * tn + a as usize]);
                        }
                    }
                }
                dil[ty * tn + tx] = m;
            }
        }
        let hlen = (s[0] * s[0] + s[1] * s[1]).sqrt().max(1e-6);
        let (dx, dy, slope) = (s[0] / hlen, s[1] / hlen, s[2] / hlen);
        let tile_m = TILE as f64 * world.res;
        use rayon::prelude::*;
        let mut lit = vec![1f32; n * n];
        lit.par_chunks_mut(n).enumerate().for_each(|(j, row)| {
            for (i, out) in row.iter_mut().enumerate() {
                let (x0, y0) = ((i as f64 + 0.5) * res - half, (j as f64 + 0.5) * res - half);
                let mut z = world.height(x0, y0) + 0.05;
                let (mut x, mut y) = (x0, y0);
                let step = res;
                let mut shade = 1f32;
                for _ in 0..2000 {
                    if !world.contains(x, y) || z > world.z_max as f64 {
                        break;
                    }
                    let tx = (((x + half) / tile_m) as usize).min(tn - 1);
                    let ty = (((y + half) / tile_m) as usize).min(tn - 1);
                    let st = if z > dil[ty * tn + tx] as f64 { tile_m * 0.5 } else { step };
                    x += dx * st;
                    y += dy * st;
                    z += slope * st;
                    if world.height(x, y) > z {
                        shade = 0.0;
                        break;
                    }
                }
                *out = shade;
            }
        });
        self.shadow = Some(ShadowMap { key, n, res, half, lit });
    }

    fn lit(&self, x: f64, y: f64) -> f32 {
        let s = self.shadow.as_ref().unwrap();
        crate::world::bilinear(&s.lit, s.n, (x + s.half) / s.res - 0.5, (y + s.half) / s.res - 0.5) as f32
    }

    /// Cast one ray from `o` along `d` (d scaled so that t is the optical-axis depth).
    pub fn trace(world: &World, o: &Vector3<f64>, d: &Vector3<f64>) -> Option<f64> {
        if d.z >= -1e-6 {
            return None;
        }
        let inv_res = 1.0 / world.res;
        let inv_dz = 1.0 / -d.z;
        let top = world.z_max as f64 + 0.05;
        let mut t = ((o.z - top) * inv_dz).max(0.0);
        let dh = (d.x * d.x + d.y * d.y).sqrt();
        let tile_m = TILE as f64 * world.res;
        let inv_tile = 1.0 / tile_m;
        let tn = world.tile_n;
        let half = world.half;
        // Coarse pass: walk the tiles the ray crosses, skipping each tile whose highest
        // point stays below the ray, until the ray dips below a tile's maximum.
        let step_x = if d.x.abs() > 1e-12 { tile_m / d.x } else { f64::MAX };
        let step_y = if d.y.abs() > 1e-12 { tile_m / d.y } else { f64::MAX };
        loop {
            let (px, py, pz) = (o.x + d.x * t, o.y + d.y * t, o.z + d.z * t);
            if px.abs() >= half || py.abs() >= half {
                return None;
            }
            let fx = (px + half) * inv_tile;
            let fy = (py + half) * inv_tile;
            let (tx, ty) = ((fx as usize).min(tn - 1), (fy as usize).min(tn - 1));
            let tm = world.tile_max[ty * tn + tx] as f64 + 0.02;
            if pz <= tm {
                break;
            }
            let t_down = t + (pz - tm) * inv_dz;
            let ex = if d.x > 0.0 { ((tx + 1) as f64 - fx) * step_x } else if d.x < 0.0 { (tx as f64 - fx) * step_x } else { f64::MAX };
            let ey = if d.y > 0.0 { ((ty + 1) as f64 - fy) * step_y } else if d.y < 0.0 { (ty as f64 - fy) * step_y } else { f64::MAX };
            let t_exit = t + ex.min(ey) + 1e-6;
            if t_down <= t_exit {
                t = t_down;
                break;
            }
            t = t_exit;
        }
        let mut t_prev = t;
        let mut gap_prev = f64::MAX;
        let max_step = if dh > 1e-9 { tile_m * 0.9 / dh } else { f64::MAX };
        for _ in 0..160 {
            let (px, py, pz) = (o.x + d.x * t, o.y + d.y * t, o.z + d.z * t);
            if px.abs() >= half || py.abs() >= half {
                return None;
            }
            let gap = pz - world.height_fast(px, py, inv_res);
            if gap < 0.0 {
                // overshot: secant between the last point above (gap_prev) and this one
                let (mut a, mut b, mut ga, mut gb) = (t_prev, t, gap_prev, gap);
                for _ in 0..3 {
                    let m = a + (b - a) * ga / (ga - gb);
                    let g = o.z + d.z * m - world.height_fast(o.x + d.x * m, o.y + d.y * m, inv_res);
                    if g.abs() < HIT_EPS {
                        return Some(m);
                    }
                    if g > 0.0 { a = m; ga = g } else { b = m; gb = g }
                }
                return Some(a + (b - a) * ga / (ga - gb));
            }
            if gap < HIT_EPS {
                return Some(t);
            }
            let tx = (((px + half) * inv_tile) as usize).min(tn - 1);
            let ty = (((py + half) * inv_tile) as usize).min(tn - 1);
            // Lipschitz bound capped at LIP_CAP: steeper features (trees) are found by overshoot and
            // secant refinement instead of crawling; features thinner than MIN_STEP can be missed.
            let l = (world.tile_lip[ty * tn + tx] as f64).min(LIP_CAP);
            // over-relaxed step (an overshoot is caught by the secant refinement above)
            let step = (OVER_RELAX * gap / (-d.z + l * dh)).max(MIN_STEP).min(max_step);
            gap_prev = gap;
            t_prev = t;
            t += step;
        }
        Some(t)
    }

    /// Project the UGV's boxes: pixel bounding box of the body (clipped), if in front.
    pub fn ugv_box(&self, optical_from_world: &Isometry3<f64>, ugv: &UgvShape) -> Option<PixelBox> {
        let (s, c) = ugv.yaw.sin_cos();
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for (lo, hi, _) in UGV_BOXES.iter() {
            for k in 0..8 {
                let bx = if k & 1 == 0 { lo[0] } else { hi[0] };
                let by = if k & 2 == 0 { lo[1] } else { hi[1] };
                let bz = if k & 4 == 0 { lo[2] } else { hi[2] };
                let w = Point3::new(ugv.x + c * bx - s * by, ugv.y + s * bx + c * by, ugv.z + bz);
                let (u, v) = self.cam.project(&(optical_from_world * w))?;
                x0 = x0.min(u);
                y0 = y0.min(v);
                x1 = x1.max(u);
                y1 = y1.max(v);
            }
        }
        let area = (x1 - x0) * (y1 - y0);
        let (w, h) = (self.cam.width as f64, self.cam.height as f64);
        let (cx0, cy0, cx1, cy1) = (x0.max(0.0), y0.max(0.0), x1.min(w), y1.min(h));
        if cx1 <= cx0 || cy1 <= cy0 || area <= 0.0 {
            return None;
        }
        Some(PixelBox { x0: cx0, y0: cy0, x1: cx1, y1: cy1, visible: (cx1 - cx0) * (cy1 - cy0) / area })
    }

    /// Render one frame from the optical frame pose `world_from_optical`.
    pub fn render(
        &mut self,
        world: &World,
        world_from_optical: &Isometry3<f64>,
        weather: &Weather,
        ugv: Option<&UgvShape>,
        frame_seed: u64,
    ) -> Frame {
        self.ensure_shadow(world, weather);
        let cam = self.cam;
        let (w, h) = (cam.width as usize, cam.height as usize);
        let o = world_from_optical.translation.vector;
        let rot = world_from_optical.rotation.to_rotation_matrix();
        let optical_from_world = world_from_optical.inverse();
        let ugv_box = ugv.and_then(|u| self.ugv_box(&optical_from_world, u));
        let sun = weather.sun_dir();
        let sun = Vector3::new(sun[0], sun[1], sun[2]);
        let fseed = (frame_seed ^ (frame_seed >> 32)) as u32;
        let wseed = world.seed as u32;
        let mut rgb = RgbImage::new(cam.width, cam.height);
        let mut depth = DepthImage::new(cam.width, cam.height);
        let mut mask = MonoImage::new(cam.width, cam.height);
        let sky = [0.86f32, 0.92, 1.0];
        let sunc = [1.0f32, 0.97, 0.92];
        let fog = 0.93f32;
        let dm = self.depth_model.clone();
        let ugv_local = ugv.map(|u| (u, u.yaw.sin_cos()));
        let mut rng = FrameRng(snow_common::seed::splitmix(frame_seed) | 1);
        for j in 0..h {
            for i in 0..w {
                let (u, v) = (i as f64 + 0.5, j as f64 + 0.5);
                let d = rot * cam.ray(u, v);
                let k = j * w + i;
                // UGV first (it stands on the ground, so a hit on it is always nearer)
                let mut hit_ugv = None;
                if let (Some(b), Some((ug, (s, c)))) = (ugv_box, ugv_local) {
                    if u >= b.x0 - 1.0 && u <= b.x1 + 1.0 && v >= b.y0 - 1.0 && v <= b.y1 + 1.0 {
                        hit_ugv = ray_ugv(&o, &d, ug, s, c);
                    }
                }
                let ground_t = Self::trace(world, &o, &d);
                let (t, col, is_road) = match (hit_ugv, ground_t) {
                    (Some((tu, col, n_z)), gt) if gt.map_or(true, |g| tu < g) => {
                        let lit = 0.35 + 0.65 * n_z as f32;
                        (tu, [col[0] * lit, col[1] * lit, col[2] * lit], false)
                    }
                    (_, Some(t)) => {
                        let p = o + d * t;
                        let (c, road) = self.shade(world, &p, &sun, weather, &sky, &sunc, wseed);
                        (t, c, road)
                    }
                    _ => {
                        depth.data[k] = f32::NAN;
                        let c = (self.srgb[(LUT as f32 * fog * 0.9) as usize] as f64 * weather.exposure).min(255.0) as u8;
                        rgb.data[3 * k..3 * k + 3].copy_from_slice(&[c, c, c]);
                        continue;
                    }
                };
                let dist = (t * d.norm()) as f32;
                let ext = (-(weather.whiteout as f32) * dist).exp();
                let mut lin = [0f32; 3];
                let r2 = (((u - cam.cx) / cam.cx).powi(2) + ((v - cam.cy) / cam.cy).powi(2)) as f32;
                let vig = 1.0 - 0.12 * r2;
                for ch in 0..3 {
                    lin[ch] = (col[ch] * ext + fog * (weather.sky as f32 + weather.sun as f32 * 0.3) * (1.0 - ext)) * weather.exposure as f32 * vig;
                }
                let noise = (rng.next_f32() + rng.next_f32() - 1.0) * 2.45 * weather.pixel_noise as f32;
                for ch in 0..3 {
                    let idx = ((lin[ch].max(0.0) * (LUT - 1) as f32) as usize).min(LUT - 1);
                    rgb.data[3 * k + ch] = (self.srgb[idx] as f32 + noise).round().clamp(0.0, 255.0) as u8;
                }
                mask.data[k] = if is_road { 255 } else { 0 };
                // depth sensor
                let z = t;
                let drop = rng.next_f32() < dm.dropout as f32;
                depth.data[k] = if z > dm.max_range || drop {
                    f32::NAN
                } else {
                    let g = (rng.next_f32() + rng.next_f32() + rng.next_f32() - 1.5) * 2.0;
                    (z + g as f64 * (dm.sigma_a + dm.sigma_b * z * z)) as f32
                };
            }
        }
        self.snowfall(&mut rgb, &mut depth, weather, fseed);
        Frame { rgb, depth, mask, ugv_box }
    }

    #[allow(clippy::too_many_arguments)]
    fn shade(&self, world: &World, p: &Vector3<f64>, sun: &Vector3<f64>, weather: &Weather, sky: &[f32; 3], sunc: &[f32; 3], wseed: u32) -> ([f32; 3], bool) {
        let ix = world.cell(p.x).clamp(1, world.n - 2);
        let iy = world.cell(p.y).clamp(1, world.n - 2);
        let k = iy * world.n + ix;
        let sf = &world.surface;
        let inv = 1.0 / (2.0 * world.res);
        let gx = (sf[k + 1] - sf[k - 1]) as f64 * inv;
        let gy = (sf[k + world.n] - sf[k - world.n]) as f64 * inv;
        let n = Vector3::new(-gx, -gy, 1.0).normalize();
        let class = world.class[k];
        let drift = (world.surface[k] - world.ground[k]) as f64;
        let (xf, yf) = (p.x as f32, p.y as f32);
        let mut road = false;
        let albedo: [f32; 3] = match class {
            TREE => {
                let snow = value(wseed ^ 0x53, xf * 2.0, yf * 2.0) + 0.3 * (n.z as f32 - 0.5);
                if snow > 0.15 { [0.78, 0.80, 0.84] } else { [0.05, 0.11, 0.06] }
            }
            ROCK => {
                let snow = value(wseed ^ 0x54, xf * 3.0, yf * 3.0) + 1.5 * (n.z as f32 - 0.75);
                if snow > 0.1 { [0.84, 0.86, 0.89] } else { [0.28, 0.28, 0.30] }
            }
            ROAD if drift < DRIFT_COVER_M as f64 => {
                road = true;
                let a = world.albedo[k];
                [a * 0.99, a * 0.985, a * 0.97]
            }
            // a road buried by a drift that formed during the run looks like powder
            ROAD => {
                let a = crate::world::powder_albedo(wseed, xf, yf);
                [a, a, a]
            }
            _ => {
                let a = world.albedo[k];
                [a, a, a]
            }
        };
        let ndl = n.dot(sun).max(0.0) as f32;
        let lit = if sun.z > 0.0 { self.lit(p.x, p.y) } else { 0.0 };
        let direct = weather.sun as f32 * ndl * lit;
        let diffuse = weather.sky as f32 * (0.55 + 0.45 * n.z as f32);
        let mut c = [0f32; 3];
        for ch in 0..3 {
            c[ch] = albedo[ch] * (direct * sunc[ch] + diffuse * sky[ch]);
        }
        (c, road)
    }

    fn snowfall(&self, rgb: &mut RgbImage, depth: &mut DepthImage, weather: &Weather, fseed: u32) {
        let (w, h) = (rgb.width as i32, rgb.height as i32);
        let count = (weather.snowfall * (w * h) as f64 / 1000.0) as i32;
        let wind = hash01(fseed, 9, 9) * std::f32::consts::TAU;
        for f in 0..count {
            let x = hash01(fseed, f, 11) * w as f32;
            let y = hash01(fseed, f, 12) * h as f32;
            let size = 0.6 + 2.2 * hash01(fseed, f, 13).powi(2);
            let streak = 4.0 * hash01(fseed, f, 14);
            let alpha = 0.45 + 0.5 * hash01(fseed, f, 15);
            let bright = 225.0 + 30.0 * hash01(fseed, f, 16);
            let near = size > 2.0 && hash01(fseed, f, 17) < self.depth_model.flake_returns as f32;
            let flake_depth = 0.8 + 6.0 * hash01(fseed, f, 18);
            let (dx, dy) = (wind.cos(), wind.sin());
            let r = size.ceil() as i32 + 1;
            let steps = streak.ceil() as i32 + 1;
            for s in 0..steps {
                let (sx, sy) = (x + dx * s as f32, y + dy * s as f32);
                for oy in -r..=r {
                    for ox in -r..=r {
                        let (px, py) = (sx as i32 + ox, sy as i32 + oy);
                        if px < 0 || py < 0 || px >= w || py >= h {
                            continue;
                        }
                        let dd = ((px as f32 + 0.5 - sx).powi(2) + (py as f32 + 0.5 - sy).powi(2)).sqrt();
                        let a = alpha * (1.0 - dd / size).clamp(0.0, 1.0);
                        if a <= 0.0 {
                            continue;
                        }
                        let k = (py * w + px) as usize;
                        for ch in 0..3 {
                            let c = &mut rgb.data[3 * k + ch];
                            *c = (*c as f32 * (1.0 - a) + bright * a).round() as u8;
                        }
                        if near && a > 0.3 {
                            depth.data[k] = flake_depth;
                        }
                    }
                }
            }
        }
    }
}

/// xorshift64* stream for per-pixel sensor noise (the renderer is sequential per frame).
struct FrameRng(u64);

impl FrameRng {
    #[inline(always)]
    fn next_f32(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32) * (1.0 / 16_777_216.0)
    }
}

/// Ray against the UGV's boxes: (t, colour, up-component of the hit normal).
fn ray_ugv(o: &Vector3<f64>, d: &Vector3<f64>, ug: &UgvShape, s: f64, c: f64) -> Option<(f64, [f32; 3], f64)> {
    // into the UGV frame
    let (px, py, pz) = (o.x - ug.x, o.y - ug.y, o.z - ug.z);
    let lo = Vector3::new(c * px + s * py, -s * px + c * py, pz);
    let ld = Vector3::new(c * d.x + s * d.y, -s * d.x + c * d.y, d.z);
    let mut best: Option<(f64, [f32; 3], f64)> = None;
    for (mn, mx, col) in UGV_BOXES.iter() {
        let (mut t0, mut t1, mut axis) = (0.0f64, f64::MAX, 2usize);
        let mut ok = true;
        for a in 0..3 {
            if ld[a].abs() < 1e-12 {
                if lo[a] < mn[a] || lo[a] > mx[a] {
                    ok = false;
                    break;
                }
                continue;
            }
            let (mut ta, mut tb) = ((mn[a] - lo[a]) / ld[a], (mx[a] - lo[a]) / ld[a]);
            if ta > tb {
                std::mem::swap(&mut ta, &mut tb);
            }
            if ta > t0 {
                t0 = ta;
                axis = a;
            }
            t1 = t1.min(tb);
        }
        if ok && t0 <= t1 && best.map_or(true, |b| t0 < b.0) {
            best = Some((t0, *col, if axis == 2 { 1.0 } else { 0.3 }));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::WorldConfig;
    #[test]
    fn nadir_depth_matches_altitude_and_mask_matches_world() {
        let world = World::generate(3, &WorldConfig { resolution: 0.2, ..Default::default() });
        let cam = PinholeCamera::from_hfov(64, 48, 70.0);
        let mut r = Renderer::new(cam);
        r.depth_model.dropout = 0.0;
        r.depth_model.sigma_a = 0.0;
        r.depth_model.sigma_b = 0.0;
        let (p, _) = world.roads[0].at(80.0);
        let ground = world.height(p[0], p[1]);
        let base = snow_common::frames::pose(Vector3::new(p[0], p[1], ground + 25.0), 0.0, 0.0, 0.3);
        let pose = base * snow_common::frames::base_to_optical();
        let f = r.render(&world, &pose, &Weather::default(), None, 1);
        let zc = f.depth.data[24 * 64 + 32] as f64;
        let expect = pose.translation.vector.z - world.height(pose.translation.vector.x, pose.translation.vector.y);
        assert!((zc - expect).abs() < 0.05, "centre depth {zc} vs {expect}");
        // the camera is above the road: the centre pixel is road in the mask
        assert_eq!(f.mask.data[24 * 64 + 32], 255);
        let road_px = f.mask.data.iter().filter(|&&m| m == 255).count();
        assert!(road_px > 64 * 48 / 20 && road_px < 64 * 48 * 3 / 4, "{road_px}");
    }
}
