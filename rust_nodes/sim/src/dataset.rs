//! Still-frame datasets for training and evaluation: per seed, a world and weather, and
//! `frames_per_seed` camera views (15-40 m above the terrain, over the road more often than
//! not) with the UGV somewhere near the road in most of them. Each frame has RGB, depth, the
//! ground-truth road mask, the UGV's pixel box (YOLO format) and the poses.
use crate::render::{PixelBox, Renderer, UgvShape};
use crate::scenario::CameraConfig;
use crate::weather::Weather;
use crate::world::{World, WorldConfig};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use snow_common::seed::derive;
use snow_common::{frames, DepthImage, MonoImage, RgbImage};

/// Seeds of the paper-sized training set (95 images: one per seed).
pub const TRAIN_SEEDS: std::ops::Range<u64> = 0..95;
/// Seeds of the default held-out test set (never used in training): 75 seeds x 4 frames = 300
/// images, the weather cycling through `TEST_CONDITIONS`.
pub const TEST_SEEDS: std::ops::Range<u64> = 10_000..10_075;
pub const TEST_FRAMES_PER_SEED: u32 = 4;
/// Held-out conditions, harder than training's "mixed" (heavier snowfall, low sun).
pub const TEST_CONDITIONS: &[&str] = &["mixed", "heavy_snow", "low_sun", "overexposed", "snowfall"];

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct DatasetConfig {
    pub camera: CameraConfig,
    pub world: WorldConfig,
    pub frames_per_seed: u32,
    /// Weather condition: a preset, "mixed", or "test" (cycle through TEST_CONDITIONS by seed).
    pub weather: String,
    /// Probability that a view is centred near a road, and that the UGV is placed in it.
    pub p_over_road: f64,
    pub p_ugv: f64,
    pub altitude_m: (f64, f64),
}

impl Default for DatasetConfig {
    fn default() -> Self {
        DatasetConfig {
            camera: CameraConfig::default(),
            world: WorldConfig::default(),
            frames_per_seed: 1,
            weather: "mixed".into(),
            p_over_road: 0.8,
            p_ugv: 0.8,
            altitude_m: (15.0, 40.0),
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FrameMeta {
    pub seed: u64,
    pub index: u32,
    pub weather: String,
    /// uav/camera_optical in map: translation and quaternion (x, y, z, w).
    pub camera_position: [f64; 3],
    pub camera_orientation: [f64; 4],
    pub altitude_agl_m: f64,
    pub k: [f64; 9],
    pub ugv: Option<[f64; 4]>,
    pub ugv_box: Option<PixelBox>,
}

pub struct DatasetFrame {
    pub meta: FrameMeta,
    pub rgb: RgbImage,
    pub depth: DepthImage,
    pub mask: MonoImage,
}

impl DatasetFrame {
    /// YOLO label line(s): "class cx cy w h", normalised; the UGV is class 0. Boxes less than
    /// 40% inside the image are left out (as a labeller would skip a sliver at the edge).
    pub fn yolo_label(&self) -> String {
        match &self.meta.ugv_box {
            Some(b) if b.visible >= 0.4 => {
                let (w, h) = (self.rgb.width as f64, self.rgb.height as f64);
                format!("0 {:.6} {:.6} {:.6} {:.6}\n", (b.x0 + b.x1) / 2.0 / w, (b.y0 + b.y1) / 2.0 / h, (b.x1 - b.x0) / w, (b.y1 - b.y0) / h)
            }
            _ => String::new(),
        }
    }
}

pub fn condition_for(weather: &str, seed: u64) -> String {
    if weather == "test" {
        TEST_CONDITIONS[(seed % TEST_CONDITIONS.len() as u64) as usize].to_string()
    } else {
        weather.to_string()
    }
}

/// Render the frames of one seed.
pub fn frames_for_seed(seed: u64, cfg: &DatasetConfig) -> Result<Vec<DatasetFrame>, String> {
    let cond = condition_for(&cfg.weather, seed);
    let weather = Weather::for_condition(&cond, seed)?;
    let world = World::generate(seed, &cfg.world);
    let mut renderer = Renderer::new(cfg.camera.pinhole());
    let mut rng = ChaCha8Rng::seed_from_u64(derive(seed, "dataset"));
    let mut out = Vec::new();
    for index in 0..cfg.frames_per_seed {
        let margin = 30.0;
        let (cx, cy) = if rng.gen_bool(cfg.p_over_road) {
            let r = &world.roads[rng.gen_range(0..world.roads.len())];
            let (p, _) = r.at(r.length() * rng.gen_range(0.05..0.95));
            (p[0] + rng.gen_range(-10.0..10.0), p[1] + rng.gen_range(-10.0..10.0))
        } else {
            (rng.gen_range(-1.0..1.0) * (world.half - margin), rng.gen_range(-1.0..1.0) * (world.half - margin))
        };
        let (cx, cy) = (cx.clamp(-world.half + margin, world.half - margin), cy.clamp(-world.half + margin, world.half - margin));
        let alt = rng.gen_range(cfg.altitude_m.0..cfg.altitude_m.1);
        let yaw = rng.gen_range(-std::f64::consts::PI..std::f64::consts::PI);
        let (roll, pitch) = (rng.gen_range(-0.08..0.08), rng.gen_range(-0.08..0.08));
        let ground = world.ground_height(cx, cy);
        let base = frames::pose(Vector3::new(cx, cy, ground + alt), roll, pitch, yaw);
        let pose = base * frames::base_to_optical();
        let ugv = if rng.gen_bool(cfg.p_ugv) {
            // on a road near the view centre, any heading along it
            let r = &world.roads[rng.gen_range(0..world.roads.len())];
            let best = r.nearest(cx, cy, 2.0).map(|s| r.at(s)).unwrap_or(([0.0, 0.0], 0.0));
            let ((p, h), flip) = (best, rng.gen_bool(0.5));
            let along = rng.gen_range(-12.0..12.0);
            let (x, y) = (p[0] + along * h.cos(), p[1] + along * h.sin());
            let yaw = h + if flip { std::f64::consts::PI } else { 0.0 } + rng.gen_range(-0.3..0.3);
            Some(UgvShape { x, y, z: world.height(x, y), yaw })
        } else {
            None
        };
        let fseed = derive(seed, "dataset_frame") ^ index as u64;
        let f = renderer.render(&world, &pose, &weather, ugv.as_ref(), fseed);
        let q = pose.rotation;
        out.push(DatasetFrame {
            meta: FrameMeta {
                seed,
                index,
                weather: cond.clone(),
                camera_position: [pose.translation.x, pose.translation.y, pose.translation.z],
                camera_orientation: [q.i, q.j, q.k, q.w],
                altitude_agl_m: alt,
                k: cfg.camera.pinhole().k(),
                ugv: ugv.map(|u| [u.x, u.y, u.z, u.yaw]),
                ugv_box: f.ugv_box,
            },
            rgb: f.rgb,
            depth: f.depth,
            mask: f.mask,
        });
    }
    Ok(out)
}

/// Frames for many seeds, in parallel over seeds, results in seed order; `progress` is called
/// once per finished seed.
pub fn frames_for_seeds(seeds: &[u64], cfg: &DatasetConfig, progress: &(dyn Fn() + Sync)) -> Result<Vec<DatasetFrame>, String> {
    let per: Vec<Result<Vec<DatasetFrame>, String>> = seeds
        .par_iter()
        .map(|&s| {
            let r = frames_for_seed(s, cfg);
            progress();
            r
        })
        .collect();
    let mut out = Vec::new();
    for r in per {
        out.extend(r?);
    }
    Ok(out)
}
