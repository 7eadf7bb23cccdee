//! `snow_nav eval track`: the UGV detector (mAP as YOLOv5's val.py) and the depth pose
//! (Algorithm 1 as the paper and the robust version) on held-out simulator frames, against the
//! frames' ground truth; and `snow_nav bench track`.
use anyhow::{bail, Result};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector2};
use serde_json::{json, Value};
use snow_common::frames::wrap_angle;
use snow_common::PinholeCamera;
use snow_sim::dataset::{frames_for_seeds, DatasetConfig, DatasetFrame};
use snow_track::metrics::ApAccumulator;
use snow_track::pose::{Method, PoseConfig};
use snow_track::{best_detection, observe, Detection, Detector, NmsParams};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use crate::eval_seg::{median, p90};

/// Boxes less than this fraction inside the image are not labelled (as the exported labels).
const MIN_VISIBLE: f64 = 0.4;

pub struct TrackEval<'a> {
    pub model: &'a Path,
    pub threads: usize,
    /// For mAP: the confidence floor of the detections scored (YOLOv5's val uses 0.001).
    pub map_conf: f64,
    pub nms: NmsParams,
    /// Take the pose from the ground-truth box instead of the detector's (the pose alone).
    pub truth_boxes: bool,
    /// The robust method's parameters (tracker_node's `pose`).
    pub pose: PoseConfig,
}

#[derive(Default)]
struct Acc {
    ap: ApAccumulator,
    n: usize,
}

#[derive(Default)]
struct PoseErr {
    pos: Vec<f64>,
    yaw: Vec<f64>,
    failed: usize,
    /// Poses with a full heading (front told from back), and how many of them were right.
    front_told: usize,
    front_right: usize,
}

impl PoseErr {
    fn json(&self) -> Value {
        let rms = |v: &[f64]| if v.is_empty() { f64::NAN } else { (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt() };
        let max = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
        json!({"pos_rms_m": rms(&self.pos), "pos_max_m": max(&self.pos), "yaw_rms_deg": rms(&self.yaw).to_degrees(), "yaw_max_deg": max(&self.yaw).to_degrees(),
               "n_pose": self.pos.len(), "n_yaw": self.yaw.len(), "failed": self.failed,
               "front_told": self.front_told, "front_right": self.front_right})
    }
}

fn truth_box(f: &DatasetFrame) -> (Vec<Detection>, Option<Detection>) {
    match &f.meta.ugv_box {
        Some(b) => {
            let d = Detection { x0: b.x0, y0: b.y0, x1: b.x1, y1: b.y1, score: 1.0, class: 0 };
            if b.visible >= MIN_VISIBLE { (vec![d], None) } else { (vec![], Some(d)) }
        }
        None => (vec![], None),
    }
}

fn camera_pose(f: &DatasetFrame) -> Isometry3<f64> {
    let [x, y, z] = f.meta.camera_position;
    let [qx, qy, qz, qw] = f.meta.camera_orientation;
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_quaternion(Quaternion::new(qw, qx, qy, qz)))
}

pub fn eval(seeds: &[u64], cfg: &DatasetConfig, opt: &TrackEval, quiet: bool) -> Result<Value> {
    let mut det = Detector::load(opt.model, opt.threads).map_err(anyhow::Error::msg)?;
    det.nms = NmsParams { conf: opt.map_conf, ..opt.nms };
    let pb = crate::progress(seeds.len() as u64, "rendering held-out frames", quiet);
    let frames = frames_for_seeds(seeds, cfg, &|| pb.inc(1)).map_err(anyhow::Error::msg)?;
    pb.finish_and_clear();
    if frames.is_empty() {
        bail!("no frames");
    }
    let cam = PinholeCamera::from_k(cfg.camera.width, cfg.camera.height, &frames[0].meta.k).ok_or_else(|| anyhow::anyhow!("bad K"))?;
    let methods = [("robust", opt.pose), ("paper", PoseConfig { method: Method::Paper, ..Default::default() })];
    let pb = crate::progress(frames.len() as u64, "detecting", quiet);
    let (mut all, mut per) = (Acc::default(), BTreeMap::<String, Acc>::new());
    let mut pose_err: BTreeMap<&str, PoseErr> = BTreeMap::new();
    let (mut model_ms, mut e2e_ms) = (Vec::new(), Vec::new());
    for f in &frames {
        let t0 = Instant::now();
        let (dets, timing) = det.detect_timed(&f.rgb).map_err(anyhow::Error::msg)?;
        // what the node does: boxes above the operating confidence, the best one, its pose
        let kept: Vec<Detection> = dets.iter().filter(|d| d.score >= opt.nms.conf).copied().collect();
        let (truth, ignore) = truth_box(f);
        let best = if opt.truth_boxes { truth.first().copied() } else { best_detection(&kept) };
        let odom_from_optical = camera_pose(f);
        let obs = best.map(|b| observe(&b, &f.depth, Some(&f.rgb), &cam, &odom_from_optical, &methods[0].1));
        e2e_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        model_ms.push(timing.model_ms);
        // detections on a sliver of the UGV at the edge (not labelled) are neither right nor wrong
        let scored: Vec<Detection> = dets.iter().filter(|d| ignore.is_none_or(|g| snow_track::yolo::iou(d, &g) < 0.3)).copied().collect();
        for a in [&mut all, per.entry(f.meta.weather.clone()).or_default()] {
            a.ap.add_image(&scored, &truth);
            a.n += 1;
        }
        // pose of a correct detection against the truth
        if let (Some(b), Some(g), Some(u)) = (best, truth.first(), f.meta.ugv) {
            if snow_track::yolo::iou(&b, g) >= 0.5 {
                for (i, (name, pc)) in methods.iter().enumerate() {
                    let o = if i == 0 { obs.clone().unwrap() } else { observe(&b, &f.depth, Some(&f.rgb), &cam, &odom_from_optical, pc) };
                    let e = pose_err.entry(name).or_default();
                    match o {
                        Ok(o) => {
                            e.pos.push((o.ground.position.xy() - Vector2::new(u[0], u[1])).norm());
                            if let Some(y) = o.ground.yaw_mod_pi {
                                let d = wrap_angle(y - u[3]).abs();
                                e.yaw.push(d.min(std::f64::consts::PI - d));
                            }
                            if let Some(y) = o.ground.yaw {
                                e.front_right += (wrap_angle(y - u[3]).abs() < std::f64::consts::FRAC_PI_2) as usize;
                                e.front_told += 1;
                            }
                        }
                        Err(_) => e.failed += 1,
                    }
                }
            }
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    let robust = pose_err.get("robust").map(|p| p.json()).unwrap_or(json!({}));
    let (p, r) = all.ap.precision_recall(opt.nms.conf);
    Ok(json!({
        "map50": all.ap.map50(),
        "map50_95": all.ap.map50_95(),
        "precision": p,
        "recall": r,
        "pos_rms_m": robust["pos_rms_m"],
        "yaw_rms_deg": robust["yaw_rms_deg"],
        "pose": Value::Object(pose_err.iter().map(|(k, v)| (k.to_string(), v.json())).collect()),
        "ms_per_frame": median(&mut e2e_ms),
        "ms_per_frame_model": median(&mut model_ms),
        "n_images": all.n,
        "pose_from_truth_boxes": opt.truth_boxes,
        "n_truth": all.ap.n_truth,
        "threads": opt.threads,
        "model": opt.model.display().to_string(),
        "conf": opt.nms.conf, "iou": opt.nms.iou,
        "seeds": format!("{}..{}", seeds.first().unwrap_or(&0), seeds.last().map(|s| s + 1).unwrap_or(0)),
        "weather": cfg.weather,
        "per_condition": Value::Object(per.iter().map(|(k, a)| (k.clone(), json!({"map50": a.ap.map50(), "map50_95": a.ap.map50_95(), "n_images": a.n, "n_truth": a.ap.n_truth}))).collect()),
    }))
}

pub fn print_table(r: &Value) {
    println!("UGV detector ({}) on held-out frames", r["model"].as_str().unwrap_or(""));
    println!("{:<13} {:>6} {:>6} {:>8} {:>12}", "condition", "images", "UGVs", "mAP@0.5", "mAP@0.5:0.95");
    let row = |k: &str, v: &Value| println!("{:<13} {:>6} {:>6} {:>8.3} {:>12.3}", k, v["n_images"].as_u64().unwrap_or(0), v["n_truth"].as_u64().unwrap_or(0), v["map50"].as_f64().unwrap_or(f64::NAN), v["map50_95"].as_f64().unwrap_or(f64::NAN));
    for (k, v) in r["per_condition"].as_object().unwrap() {
        row(k, v);
    }
    row("all", r);
    println!("at confidence {}: precision {:.3}, recall {:.3}", r["conf"], r["precision"].as_f64().unwrap_or(f64::NAN), r["recall"].as_f64().unwrap_or(f64::NAN));
    for (k, v) in r["still_pose"].as_object().unwrap() {
        println!("still frames, pose ({k}): position RMS {:.3} m (max {:.3}), yaw mod 180 RMS {:.1} deg (max {:.1}), {} poses, {} failed, front told in {} ({} right)",
            v["pos_rms_m"].as_f64().unwrap_or(f64::NAN), v["pos_max_m"].as_f64().unwrap_or(f64::NAN), v["yaw_rms_deg"].as_f64().unwrap_or(f64::NAN),
            v["yaw_max_deg"].as_f64().unwrap_or(f64::NAN), v["n_pose"], v["failed"], v["front_told"], v["front_right"]);
    }
    println!("median ms per frame on {} threads: detection + pose {:.1}, model {:.1}", r["threads"], r["ms_per_frame"].as_f64().unwrap(), r["ms_per_frame_model"].as_f64().unwrap());
    if let Some(d) = r.get("drive") {
        println!("tracking runs ({} x {} s, camera pose from {}, its horizontal RMS error {:.3} m on the tracked frames): relative to the UAV (its levelled frame) RMS {:.3} m (max {:.3}); in odom RMS {:.3} m (max {:.3}; bound {:.3}), yaw RMS {:.1} deg (max {:.1}); {} frames, {} detected, {} tracked, {} with heading",
            d["n_runs"], d["duration_s"], d["camera_pose"].as_str().unwrap_or(""), d["ekf_rms_horizontal_m"].as_f64().unwrap_or(f64::NAN),
            d["pos_rms_uav_frame_m"].as_f64().unwrap_or(f64::NAN), d["pos_max_uav_frame_m"].as_f64().unwrap_or(f64::NAN),
            d["pos_rms_m"].as_f64().unwrap_or(f64::NAN), d["pos_max_m"].as_f64().unwrap_or(f64::NAN), d["pos_rms_bound_m"].as_f64().unwrap_or(f64::NAN),
            d["yaw_rms_deg"].as_f64().unwrap_or(f64::NAN), d["yaw_max_deg"].as_f64().unwrap_or(f64::NAN), d["frames"], d["detected"], d["tracked"], d["with_heading"]);
    }
}

/// Tracking runs in the simulator's "track" scenario: the UGV drives the main road (forward, a
/// reverse stretch, a stop), the UAV is held above it (setpoints from the truth: the scenario's
/// stand-in for the escort behaviour of the mission issue), and
/// tracker_node's library gets the camera frames and the TF odom <- uav/base_link from the EKF
/// on the simulated IMU/GPS (`ekf = true`, the whole chain) or from the truth (the tracker alone).
/// Seconds at the start of each run left out of the errors (the EKF converging).
pub const DRIVE_WARMUP_S: f64 = 5.0;

pub struct DriveEval<'a> {
    pub model: &'a Path,
    pub threads: usize,
    pub duration: f64,
    pub ekf: bool,
    pub weather: &'a str,
    /// Write tracker_node's debug image of a few frames of the first run (one strip) here.
    pub examples: Option<&'a Path>,
    /// tracker_node's parameters (its model and threads are the ones above).
    pub params: snow_track_node::TrackerParams,
}

pub fn drive(seeds: &[u64], opt: &DriveEval, quiet: bool) -> Result<Value> {
    use snow_common::frames;
    use snow_msgs::tf::transform_msg;
    use snow_sim::scenario::{Output, ScenarioConfig, Sim};
    use snow_sim_node::{to_ros, RosOut};
    use snow_track_node::Tracker;
    let pb = crate::progress((seeds.len() as f64 * opt.duration) as u64, "tracking", quiet);
    let (mut pos, mut yaw, mut ms) = (Vec::new(), Vec::new(), Vec::new());
    // the tracked position relative to the UAV, in its levelled body frame (the part the
    // tracker controls: taken back through the camera pose it was placed with, against the
    // true relative position), and the camera pose's horizontal error on the same frames
    let (mut pos_uav, mut ekf_h, mut tilt) = (Vec::new(), Vec::new(), Vec::new());
    // the track filter's answer to each measurement (started, accepted, gated, ...)
    let mut outcomes: BTreeMap<&'static str, usize> = BTreeMap::new();
    let (mut frames_n, mut tracked, mut detected) = (0usize, 0usize, 0usize);
    let mut shown: Vec<snow_common::RgbImage> = Vec::new();
    // the camera pose's own horizontal error (the EKF's, or zero with the truth)
    let mut uav_err: Vec<f64> = Vec::new();
    for &seed in seeds {
        let sc = ScenarioConfig { duration_s: opt.duration, weather: opt.weather.into(), ..ScenarioConfig::named("track").map_err(anyhow::Error::msg)? };
        let mut sim = Sim::new(seed, sc).map_err(anyhow::Error::msg)?;
        let det = Detector::load(opt.model, opt.threads).map_err(anyhow::Error::msg)?;
        let mut tr = Tracker::new(det, opt.params.clone());
        let mut fuser = crate::eval_ekf::fuser_for(&sim.cfg, &snow_ekf::EkfConfig::uav());
        tr.tf.add(&transform_msg("uav/base_link", frames::UAV_CAMERA_OPTICAL, 0, &frames::base_to_optical()), true).map_err(|e| anyhow::anyhow!("{e}"))?;
        while sim.time() < opt.duration {
            let steps = sim.step();
            for s in &steps {
                for m in to_ros(&sim, s, false) {
                    if let RosOut::CameraInfo(_, msg) = &m {
                        let _ = tr.on_camera_info(msg);
                    }
                    crate::eval_ekf::feed(&mut fuser, &m);
                }
            }
            fuser.process();
            for s in &steps {
                if let Output::Camera(_) = &s.out {
                    let ns = (s.t * 1e9).round() as u64;
                    let base = if opt.ekf {
                        match fuser.estimate_at(s.t) {
                            Some(e) => Isometry3::from_parts(Translation3::from(e.position), e.orientation),
                            None => continue,
                        }
                    } else {
                        let u = &sim.uav.state;
                        frames::pose(u.p, u.roll, u.pitch, u.yaw)
                    };
                    tr.tf.add(&transform_msg("odom", "uav/base_link", ns, &base), false).map_err(|e| anyhow::anyhow!("{e}"))?;
                    if s.t - sim.cfg.time_offset_s >= DRIVE_WARMUP_S {
                        uav_err.push((base.translation.vector - sim.uav.state.p).xy().norm());
                    }
                    let msgs = to_ros(&sim, s, false);
                    let mut pair = None;
                    for m in msgs {
                        if let RosOut::Image(topic, img) = m {
                            pair = tr.push(img, topic.contains("depth")).or(pair);
                        }
                    }
                    let Some((rgb, depth)) = pair else { continue };
                    let r = tr.process(&rgb, &depth).map_err(|e| anyhow::anyhow!("{e}"))?;
                    if opt.examples.is_some() && seed == seeds[0] && frames_n % 120 == 60 && shown.len() < 4 {
                        let img = snow_track_node::debug_image(&r, rgb.header.clone());
                        shown.push(snow_msgs::convert::rgb_from_msg(&img).map_err(|e| anyhow::anyhow!("{e}"))?);
                    }
                    frames_n += 1;
                    if let Some(f) = &r.fix {
                        *outcomes.entry(f.name()).or_insert(0usize) += 1;
                    }
                    ms.push(r.ms);
                    detected += r.detection.is_some() as usize;
                    if let Some(st) = r.state {
                        tracked += 1;
                        // the EKF's first seconds (converging from the first fix) are left out, as in eval ekf
                        if s.t - sim.cfg.time_offset_s < DRIVE_WARMUP_S {
                            continue;
                        }
                        let u = &sim.ugv.state;
                        pos.push((st.position - Vector2::new(u.x, u.y)).norm());
                        let a = &sim.uav.state;
                        let (est_yaw, est_xy) = (base.rotation.euler_angles().2, base.translation.vector.xy());
                        let rel_est = levelled(st.position - est_xy, est_yaw);
                        let rel_true = levelled(Vector2::new(u.x, u.y) - a.p.xy(), a.yaw);
                        pos_uav.push((rel_est - rel_true).norm());
                        ekf_h.push((est_xy - a.p.xy()).norm());
                        // the camera pose's tilt error (between the estimated and the true body
                        // z axes): it moves the ground point by about the height times it, an
                        // error the levelled frame does not take out
                        let up = nalgebra::Vector3::z();
                        let true_up = frames::pose(a.p, a.roll, a.pitch, a.yaw).rotation * up;
                        tilt.push((base.rotation * up).angle(&true_up));
                        if let Some(y) = st.yaw {
                            yaw.push(wrap_angle(y - u.yaw).abs());
                        }
                    }
                }
            }
            if sim.steps % 100 == 0 {
                pb.inc(1);
            }
        }
    }
    pb.finish_and_clear();
    if let (Some(path), false) = (opt.examples, shown.is_empty()) {
        let refs: Vec<&snow_common::RgbImage> = shown.iter().collect();
        snow_common::image::hstack(&refs, 4).save_png(path)?;
    }
    let rms = |v: &[f64]| if v.is_empty() { f64::NAN } else { (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt() };
    let max = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
    let (ekf_rms_h, pos_rms) = (rms(&ekf_h), rms(&pos));
    Ok(json!({
        "pos_rms_m": pos_rms, "pos_max_m": max(&pos),
        "pos_rms_uav_frame_m": rms(&pos_uav), "pos_max_uav_frame_m": max(&pos_uav),
        // the camera pose's horizontal RMS error on the tracked frames, and what the tracked
        // position in odom may be at most through it (the tracker's own
        // 0.05 m added in quadrature, and 0.01 m)
        "ekf_rms_horizontal_m": ekf_rms_h,
        "ekf_tilt_rms_deg": rms(&tilt).to_degrees(),
        "pos_rms_bound_m": ekf_rms_h.hypot(TRACKER_OWN_RMS_M) + 0.01,
        "yaw_rms_deg": rms(&yaw).to_degrees(), "yaw_max_deg": max(&yaw).to_degrees(),
        "frames": frames_n, "detected": detected, "tracked": tracked, "with_heading": yaw.len(), "fix_outcomes": outcomes,
        "ms_per_frame": median(&mut ms),
        "camera_pose": if opt.ekf { "ekf" } else { "truth" },
        "uav_pos_rms_m": rms(&uav_err),
        "n_runs": seeds.len(), "duration_s": opt.duration, "weather": opt.weather, "warmup_s": DRIVE_WARMUP_S,
    }))
}

/// The tracker's own position error goal (m RMS, relative to the UAV in its levelled frame).
pub const TRACKER_OWN_RMS_M: f64 = 0.05;

/// A horizontal vector in odom (m) in the levelled frame of a body whose yaw is `yaw` (rad).
fn levelled(v: Vector2<f64>, yaw: f64) -> Vector2<f64> {
    let (s, c) = yaw.sin_cos();
    Vector2::new(c * v.x + s * v.y, -s * v.x + c * v.y)
}

/// Time detection + pose per frame (tracker_node's per-frame work without the filter and
/// messages) on `frames` simulator frames with the UGV in view, after `warmup` untimed ones.
pub fn bench(model: &Path, threads: usize, frames: u32, warmup: u32, cfg: &DatasetConfig) -> Result<Value> {
    let mut det = Detector::load(model, threads).map_err(anyhow::Error::msg)?;
    let seeds: Vec<u64> = (0..12).map(|s| 30_000 + s).collect();
    let cfg = DatasetConfig { frames_per_seed: 2, p_ugv: 1.0, ..cfg.clone() };
    let imgs = frames_for_seeds(&seeds, &cfg, &|| {}).map_err(anyhow::Error::msg)?;
    let cam = PinholeCamera::from_k(cfg.camera.width, cfg.camera.height, &imgs[0].meta.k).ok_or_else(|| anyhow::anyhow!("bad K"))?;
    let pc = PoseConfig::default();
    let (mut m, mut e) = (Vec::new(), Vec::new());
    let mut cpu0 = 0.0;
    for i in 0..(frames + warmup) {
        if i == warmup {
            cpu0 = snow_common::cpu::process_cpu_s();
        }
        let f = &imgs[i as usize % imgs.len()];
        let t0 = Instant::now();
        let (dets, timing) = det.detect_timed(&f.rgb).map_err(anyhow::Error::msg)?;
        if let Some(b) = best_detection(&dets) {
            let _ = observe(&b, &f.depth, Some(&f.rgb), &cam, &camera_pose(f), &pc);
        }
        if i >= warmup {
            m.push(timing.model_ms);
            e.push(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    let cpu_ms = (snow_common::cpu::process_cpu_s() - cpu0) * 1e3 / frames.max(1) as f64;
    let (mm, me) = (median(&mut m), median(&mut e));
    Ok(json!({
        "model": model.display().to_string(), "threads": threads,
        "width": cfg.camera.width, "height": cfg.camera.height, "frames": frames,
        "ms_per_frame_model": mm, "ms_per_frame_model_p90": p90(&mut m),
        "ms_per_frame": me, "ms_per_frame_p90": p90(&mut e),
        // CPU of the whole process (every thread) per frame, mean
        "cpu_ms_per_frame": cpu_ms,
    }))
}
