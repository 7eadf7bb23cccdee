//! `snow_nav eval seg` and `snow_nav bench seg`: the road U-Net through segmentation_node's own
//! library (message in, mask message out) against the ground-truth masks of held-out frames,
//! with the Otsu baseline on the same frames.
use anyhow::{bail, Result};
use serde_json::{json, Value};
use snow_common::{image::{hstack, vstack}, stamp::Stamp, RgbImage};
use snow_msgs::convert::{mono_from_msg, rgb_to_msg};
use snow_seg::metrics::{BoundaryCounts, Confusion};
use snow_seg::otsu::best_polarity;
use snow_seg::unet::UNet;
use snow_seg_node::SegFilter;
use snow_sim::dataset::{frames_for_seeds, DatasetConfig};
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Default)]
struct Acc {
    unet: Confusion,
    boundary: BoundaryCounts,
    otsu: Confusion,
    n: usize,
}

impl Acc {
    fn json(&self) -> Value {
        json!({
            "pixel_accuracy": self.unet.accuracy(),
            "road_iou": self.unet.iou(),
            "f1": self.unet.f1(),
            "boundary_f1": self.boundary.f1(),
            "otsu_road_iou": self.otsu.iou(),
            "otsu_pixel_accuracy": self.otsu.accuracy(),
            "n_images": self.n,
        })
    }
}

pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

/// 90th percentile (sorts `v`).
pub fn p90(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    v[((v.len() as f64 * 0.9) as usize).min(v.len() - 1)]
}

pub struct SegEval<'a> {
    pub model: &'a Path,
    pub threads: usize,
    pub boundary_tol_px: f64,
    /// Road probability threshold.
    pub threshold: f64,
    /// Write a picture of the first few frames of each condition (RGB | truth | U-Net | Otsu).
    pub examples: Option<&'a Path>,
}

pub fn eval(seeds: &[u64], cfg: &DatasetConfig, opt: &SegEval, quiet: bool) -> Result<Value> {
    if !(opt.threshold > 0.0 && opt.threshold < 1.0) {
        bail!("--threshold must be a probability in (0, 1)");
    }
    let mut unet = UNet::load(opt.model, opt.threads).map_err(anyhow::Error::msg)?;
    unet.set_probability_threshold(opt.threshold);
    let mut filter = SegFilter::new(unet);
    // render first (all cores), then segment one frame at a time, so the timings are clean
    let pb = crate::progress(seeds.len() as u64, "rendering held-out frames", quiet);
    let frames = frames_for_seeds(seeds, cfg, &|| pb.inc(1)).map_err(anyhow::Error::msg)?;
    pb.finish_and_clear();
    if frames.is_empty() {
        bail!("no frames");
    }
    let pb = crate::progress(frames.len() as u64, "segmenting", quiet);
    let (mut all, mut per) = (Acc::default(), BTreeMap::<String, Acc>::new());
    let (mut model_ms, mut e2e_ms) = (Vec::new(), Vec::new());
    let mut shown: BTreeMap<String, Vec<RgbImage>> = BTreeMap::new();
    for (i, f) in frames.iter().enumerate() {
        let msg = rgb_to_msg(&f.rgb, snow_msgs::header(Stamp::from_secs(1.0 + i as f64), "uav/camera_optical"));
        let out = filter.process_full(&msg).map_err(|e| anyhow::anyhow!("frame {i}: {e}"))?;
        model_ms.push(out.timing.model_ms);
        e2e_ms.push(out.timing.total_ms);
        let mask = mono_from_msg(&out.mask).map_err(|e| anyhow::anyhow!("{e}"))?;
        let c = Confusion::of(&mask, &f.mask);
        let b = BoundaryCounts::of(&mask, &f.mask, opt.boundary_tol_px);
        let (otsu, o) = best_polarity(&f.rgb, &f.mask);
        for a in [&mut all, per.entry(f.meta.weather.clone()).or_default()] {
            a.unet.add(&c);
            a.boundary.add(&b);
            a.otsu.add(&o);
            a.n += 1;
        }
        if opt.examples.is_some() {
            let v = shown.entry(f.meta.weather.clone()).or_default();
            if v.is_empty() {
                v.push(hstack(&[&f.rgb, &RgbImage::from(&f.mask), &RgbImage::from(&mask), &RgbImage::from(&otsu)], 4));
            }
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    if let Some(path) = opt.examples {
        let rows: Vec<&RgbImage> = shown.values().flatten().collect();
        vstack(&rows, 4).save_png(path)?;
    }
    let mut r = all.json();
    r["ms_per_frame"] = json!(median(&mut model_ms));
    r["ms_per_frame_e2e"] = json!(median(&mut e2e_ms));
    r["threads"] = json!(opt.threads);
    r["model"] = json!(opt.model.display().to_string());
    r["boundary_tol_px"] = json!(opt.boundary_tol_px);
    r["threshold"] = json!(opt.threshold);
    r["seeds"] = json!(format!("{}..{}", seeds.first().unwrap_or(&0), seeds.last().map(|s| s + 1).unwrap_or(0)));
    r["weather"] = json!(cfg.weather);
    r["per_condition"] = Value::Object(per.iter().map(|(k, a)| (k.clone(), a.json())).collect());
    Ok(r)
}

pub fn print_table(r: &Value) {
    println!("Road U-Net ({}) vs ground truth; Otsu (best polarity per image) on the same frames", r["model"].as_str().unwrap_or(""));
    println!("{:<13} {:>6} {:>9} {:>9} {:>7} {:>11} {:>9}", "condition", "images", "accuracy", "road IoU", "F1", "boundary F1", "Otsu IoU");
    let row = |k: &str, v: &Value| {
        println!("{:<13} {:>6} {:>9.4} {:>9.3} {:>7.3} {:>11.3} {:>9.3}", k, v["n_images"].as_u64().unwrap_or(0), v["pixel_accuracy"].as_f64().unwrap(), v["road_iou"].as_f64().unwrap(),
            v["f1"].as_f64().unwrap(), v["boundary_f1"].as_f64().unwrap(), v["otsu_road_iou"].as_f64().unwrap());
    };
    for (k, v) in r["per_condition"].as_object().unwrap() {
        row(k, v);
    }
    row("all", r);
    println!("median ms per frame on {} threads: model {:.1}, end to end {:.1} (decode, normalise, inference, threshold)",
        r["threads"], r["ms_per_frame"].as_f64().unwrap(), r["ms_per_frame_e2e"].as_f64().unwrap());
}

/// Time segmentation_node's library on `frames` simulator frames (after `warmup` untimed ones):
/// median and 90th percentile, model only and end to end.
pub fn bench(model: &Path, threads: usize, frames: u32, warmup: u32, cfg: &DatasetConfig) -> Result<Value> {
    let unet = UNet::load(model, threads).map_err(anyhow::Error::msg)?;
    let mut filter = SegFilter::new(unet);
    let seeds: Vec<u64> = (0..4).map(|s| 30_000 + s).collect();
    let cfg = DatasetConfig { frames_per_seed: 2, ..cfg.clone() };
    let imgs = frames_for_seeds(&seeds, &cfg, &|| {}).map_err(anyhow::Error::msg)?;
    let (mut m, mut e) = (Vec::new(), Vec::new());
    let mut cpu0 = 0.0;
    for i in 0..(frames + warmup) {
        if i == warmup {
            cpu0 = snow_common::cpu::process_cpu_s();
        }
        let f = &imgs[i as usize % imgs.len()];
        let msg = rgb_to_msg(&f.rgb, snow_msgs::header(Stamp::from_secs(1.0 + i as f64), "uav/camera_optical"));
        let out = filter.process_full(&msg).map_err(|e| anyhow::anyhow!("{e}"))?;
        if i >= warmup {
            m.push(out.timing.model_ms);
            e.push(out.timing.total_ms);
        }
    }
    let cpu_ms = (snow_common::cpu::process_cpu_s() - cpu0) * 1e3 / frames.max(1) as f64;
    let (mm, me) = (median(&mut m), median(&mut e));
    Ok(json!({
        "model": model.display().to_string(),
        "threads": threads,
        "width": cfg.camera.width, "height": cfg.camera.height,
        "frames": frames,
        "ms_per_frame": mm, "ms_per_frame_p90": p90(&mut m),
        "ms_per_frame_e2e": me, "ms_per_frame_e2e_p90": p90(&mut e),
        // CPU of the whole process (every thread) per frame, mean: what a node's CPU per
        // frame in a mission is set beside
        "cpu_ms_per_frame_e2e": cpu_ms,
    }))
}
