//! `snow_nav eval track-at`: the tracker's view at moments of a recorded mission, rendered again.
//! A mission bag holds no camera frames (they would make it gigabytes), so the frame is made
//! anew: the world regenerated from the mission's seed and scenario, the drifts as /sim/drifts
//! had them, the camera where /sim/camera/pose had it and the UGV where /sim/ugv/odometry had it
//! (the simulator's truth, read here for evaluation only). Its noise (depth, snowfall) is drawn
//! afresh, so it is that moment's scene, not its exact frame. The detector and the depth pose of
//! tracker_node's library (with tracker_node's parameters) run on it, the camera placed at its
//! true pose; each moment gives the measurement against the truth, beside what tracker_node fed
//! its filter then (/ugv/tracker/fix), the heights above the ground of the vehicle mask's pixels
//! (what the mask took in), and optionally PNGs: the frame twice its size and a close-up, the
//! mask's pixels tinted by height (magenta: body height, cyan: above it, yellow: at the ground;
//! dark grey: left out of the heading, `snow_track::pose::not_vehicle`), the detector's
//! box (green), the true box (white), the true heading (blue, 2 m) and the measured axis (red,
//! through the measured position; a red dot at the front where it was told).
use anyhow::{Context, Result};
use nalgebra::{Isometry3, Point3};
use serde_json::{json, Value};
use snow_common::frames::wrap_angle;
use snow_msgs::bag::read_messages;
use snow_msgs::grid::yaw_of;
use snow_msgs::msg::geometry_msgs::PoseStamped;
use snow_msgs::msg::nav_msgs::Odometry;
use snow_msgs::msg::snow_nav_msgs::{DriftArray, UgvFix};
use snow_msgs::tf::iso_from_pose;
use snow_sim::render::UgvShape;
use snow_sim::scenario::{ScenarioConfig, Sim};
use snow_track::{best_detection, observe, Detector, Observation};
use snow_track_node::TrackerParams;
use std::f64::consts::PI;
use std::path::Path;

use crate::mission::{nearest, nearest_sample};

/// Mask pixels this far (m) or more above the ground under the UGV are above its body (the
/// simulator's UGV is at most 1.0 m high); below `LOW_M` they are the ground.
const HIGH_M: f64 = 1.3;
const LOW_M: f64 = 0.1;

pub struct TrackAtOpts<'a> {
    pub bag: &'a Path,
    /// The mission's world seed and scenario (as sim_node had them).
    pub seed: u64,
    pub scenario: ScenarioConfig,
    /// Sim seconds (header stamps, with the scenario's time offset).
    pub times: Vec<f64>,
    pub params: TrackerParams,
    /// Write two PNGs a moment here (the frame, and the UGV's surroundings close up).
    pub out: Option<&'a Path>,
    /// List each mask pixel (u, v, height above the ground, colour) in the answer.
    pub mask_pixels: bool,
}

/// The axis error modulo pi (rad, in [0, pi/2]).
fn axis_err(a: f64, truth: f64) -> f64 {
    let d = wrap_angle(a - truth).abs();
    d.min(PI - d)
}

pub fn run(o: &TrackAtOpts) -> Result<Value> {
    let msgs = read_messages(o.bag, Some(&["/sim/camera/pose", "/sim/ugv/odometry", "/sim/drifts", "/ugv/tracker/fix"]))?;
    let (mut cams, mut ugvs, mut drifts, mut fixes) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for m in &msgs {
        match m.topic.as_str() {
            "/sim/camera/pose" => {
                let p: PoseStamped = m.decode()?;
                if let Some(iso) = iso_from_pose(&p.pose) {
                    cams.push((p.header.stamp.seconds(), iso));
                }
            }
            "/sim/ugv/odometry" => {
                let od: Odometry = m.decode()?;
                let q = &od.pose.pose;
                if let Some(yaw) = yaw_of(&q.orientation) {
                    ugvs.push((od.header.stamp.seconds(), UgvShape { x: q.position.x, y: q.position.y, z: q.position.z, yaw }));
                }
            }
            "/sim/drifts" => {
                let d: DriftArray = m.decode()?;
                drifts.push((d.header.stamp.seconds(), d));
            }
            _ => {
                let f: UgvFix = m.decode()?;
                fixes.push((f.header.stamp.seconds(), f));
            }
        }
    }
    anyhow::ensure!(!cams.is_empty() && !ugvs.is_empty(), "the bag has no /sim/camera/pose or /sim/ugv/odometry (record_sim records them)");
    cams.sort_by(|a, b| a.0.total_cmp(&b.0));
    ugvs.sort_by(|a, b| a.0.total_cmp(&b.0));
    drifts.sort_by(|a, b| a.0.total_cmp(&b.0));
    fixes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut sim = Sim::new(o.seed, o.scenario.clone()).map_err(anyhow::Error::msg)?;
    let offset = sim.cfg.time_offset_s;
    let model = if o.params.model.is_empty() { snow_track::yolo::default_model() } else { o.params.model.clone().into() };
    let mut det = Detector::load(&model, o.params.threads.max(1) as usize).map_err(anyhow::Error::msg)?;
    det.nms.conf = o.params.conf;
    det.nms.iou = o.params.iou;
    let cam = sim.renderer.cam;
    if let Some(dir) = o.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let mut rows = Vec::new();
    for &t in &o.times {
        // the frame's moment: the camera pose nearest t (published with each frame)
        let Some(&(tc, pose)) = nearest_sample(&cams, t, 0.5) else {
            rows.push(json!({"t": t, "error": "no camera pose within 0.5 s"}));
            continue;
        };
        let Some(&ugv) = nearest(&ugvs, tc, 0.05) else {
            rows.push(json!({"t": t, "error": "no UGV truth within 0.05 s of the frame"}));
            continue;
        };
        // the drifts as they were (a trigger may have moved their start)
        if let Some((_, d)) = drifts.iter().take_while(|d| d.0 <= tc).last() {
            for e in &d.drifts {
                if let Some(w) = sim.world.drifts.iter_mut().find(|w| w.id == e.id && !w.is_initial()) {
                    w.start_time = e.start_time - offset;
                }
            }
        }
        sim.world.set_time(tc - offset);
        let frame = sim.renderer.render(&sim.world, &pose, &sim.weather, Some(&ugv), o.seed ^ (tc * 1e3) as u64);
        let dets = det.detect(&frame.rgb).map_err(anyhow::Error::msg)?;
        let best = best_detection(&dets);
        let obs = best.map(|b| observe(&b, &frame.depth, Some(&frame.rgb), &cam, &pose, &o.params.pose));
        // how deep the UGV stands in the snow: its chassis is 0.15-0.65 m above its base, the cabin
        // up to 1.0 m (snow_sim::render::UGV_BOXES)
        let buried = sim.world.height(ugv.x, ugv.y) - ugv.z;
        let mut row = json!({"t": tc, "truth": {"x": ugv.x, "y": ugv.y, "yaw_deg": ugv.yaw.to_degrees(), "buried_m": buried}, "true_box": frame.ugv_box.is_some()});
        if let (Some(b), Some(g)) = (best, frame.ugv_box) {
            let gd = snow_track::Detection { x0: g.x0, y0: g.y0, x1: g.x1, y1: g.y1, score: 1.0, class: 0 };
            row["box_iou"] = json!(snow_track::yolo::iou(&b, &gd));
            row["score"] = json!(b.score);
        }
        let (mut heights, mut left_out) = (Vec::new(), Vec::new());
        match &obs {
            Some(Ok(ob)) => {
                // the mask pixels with a depth, their heights above the ground under the UGV
                heights = snow_track::pose::mask_heights(&ob.image, &cam, &pose, ob.ground.position.z).into_iter().filter(|h| !h.is_nan()).collect();
                left_out = snow_track::pose::not_vehicle(&ob.image, &cam, &pose, ob.ground.position.z, &o.params.pose);
                row["left_out_frac"] = json!(left_out.iter().filter(|x| **x).count() as f64 / left_out.len().max(1) as f64);
                let n = heights.len().max(1) as f64;
                row["pos_err_m"] = json!(((ob.ground.position.x - ugv.x).hypot(ob.ground.position.y - ugv.y)));
                row["axis_err_deg"] = json!(ob.ground.yaw_mod_pi.map(|a| axis_err(a, ugv.yaw).to_degrees()));
                row["front_err_deg"] = json!(ob.ground.yaw.map(|a| wrap_angle(a - ugv.yaw).abs().to_degrees()));
                row["mask_px"] = json!(ob.image.mask_px);
                row["mask_high_frac"] = json!(heights.iter().filter(|h| **h >= HIGH_M).count() as f64 / n);
                row["mask_low_frac"] = json!(heights.iter().filter(|h| **h < LOW_M).count() as f64 / n);
                row["touches_edge"] = json!(ob.image.touches_edge);
                if o.mask_pixels {
                    // each mask pixel with a depth: u, v (px), height above the ground (m), r, g, b
                    let pts: Vec<_> = ob.image.mask_points.iter().zip(&ob.image.mask_depths).filter(|(_, d)| d.is_finite() && **d > 0.0).map(|(p, _)| p).zip(&heights).map(|(&(u, v), h)| {
                        let k = ((v as usize) * frame.rgb.width as usize + u as usize) * 3;
                        json!([u, v, (h * 100.0).round() / 100.0, frame.rgb.data[k], frame.rgb.data[k + 1], frame.rgb.data[k + 2]])
                    }).collect();
                    row["mask_pixels"] = json!(pts);
                    row["ground_z"] = json!(ob.ground.position.z);
                }
            }
            Some(Err(e)) => row["pose_error"] = json!(e.to_string()),
            None => row["detected"] = json!(false),
        }
        if let Some(f) = nearest(&fixes, tc, 0.05) {
            row["recorded"] = json!({
                "pos_err_m": (f.position.x - ugv.x).hypot(f.position.y - ugv.y),
                "axis_err_deg": f.has_axis.then(|| axis_err(f.axis, ugv.yaw).to_degrees()),
                "front_err_deg": f.has_front.then(|| wrap_angle(f.front - ugv.yaw).abs().to_degrees()),
                "outcome": f.outcome,
            });
        }
        if let Some(dir) = o.out {
            let [whole, near] = pictures(&frame, best.as_ref(), obs.as_ref().and_then(|r| r.as_ref().ok()), &heights, &left_out, &ugv, &cam, &pose);
            let path = dir.join(format!("track_at_{tc:.1}.png"));
            whole.save_png(&path)?;
            near.save_png(&dir.join(format!("track_at_{tc:.1}_near.png")))?;
            row["png"] = json!(path.display().to_string());
        }
        rows.push(row);
    }
    let errs = |key: &str, rec: bool| -> Vec<f64> {
        rows.iter().filter_map(|r| if rec { r.get("recorded").and_then(|x| x[key].as_f64()) } else { r[key].as_f64() }).collect()
    };
    let rms = |v: &[f64]| if v.is_empty() { Value::Null } else { json!((v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()) };
    let high = errs("mask_high_frac", false);
    let high_mean = if high.is_empty() { Value::Null } else { json!(high.iter().sum::<f64>() / high.len() as f64) };
    Ok(json!({
        "bag": o.bag.display().to_string(),
        "seed": o.seed,
        "moments": rows.len(),
        "axis_err_rms_deg": rms(&errs("axis_err_deg", false)),
        "recorded_axis_err_rms_deg": rms(&errs("axis_err_deg", true)),
        "mask_high_frac_mean": high_mean,
        "rows": rows,
    }))
}

/// A view of the frame: the pixels from (x0, y0) on, `k` times their size.
struct View {
    x0: f64,
    y0: f64,
    k: f64,
}

impl View {
    fn at(&self, (u, v): (f64, f64)) -> (f64, f64) {
        ((u - self.x0) * self.k, (v - self.y0) * self.k)
    }
}

/// The PNGs of a moment (see the module documentation): the whole frame twice its size, and the
/// 48 x 48 px round the UGV's box (or the true UGV) eight times its size.
#[allow(clippy::too_many_arguments)]
fn pictures(frame: &snow_sim::render::Frame, best: Option<&snow_track::Detection>, ob: Option<&Observation>, heights: &[f64], left_out: &[bool], ugv: &UgvShape, cam: &snow_common::PinholeCamera, odom_from_optical: &Isometry3<f64>) -> [snow_common::RgbImage; 2] {
    let inv = odom_from_optical.inverse();
    let px = |x: f64, y: f64, z: f64| cam.project(&(inv * Point3::new(x, y, z)));
    let centre = best.map(|b| b.centre()).or_else(|| px(ugv.x, ugv.y, ugv.z)).unwrap_or((cam.cx, cam.cy));
    let (cx, cy) = ((centre.0 - 24.0).round(), (centre.1 - 24.0).round());
    let views = [(View { x0: 0.0, y0: 0.0, k: 2.0 }, frame.rgb.upscaled(2)), (View { x0: cx, y0: cy, k: 8.0 }, frame.rgb.crop(cx as i64, cy as i64, 48, 48).upscaled(8))];
    views.map(|(view, mut img)| {
        let k = view.k;
        let ln = |img: &mut snow_common::RgbImage, a: Option<(f64, f64)>, b: Option<(f64, f64)>, c: [u8; 3]| {
            if let (Some(a), Some(b)) = (a, b) {
                img.line(view.at(a), view.at(b), c);
            }
        };
        let bx = |img: &mut snow_common::RgbImage, (x0, y0, x1, y1): (f64, f64, f64, f64), c: [u8; 3]| {
            let (a, b) = (view.at((x0, y0)), view.at((x1, y1)));
            img.rect(a.0 as i64, a.1 as i64, b.0 as i64, b.1 as i64, c);
        };
        if let Some(ob) = ob {
            let with_depth = ob.image.mask_points.iter().zip(&ob.image.mask_depths).zip(left_out).filter(|((_, d), _)| d.is_finite() && **d > 0.0).map(|((p, _), out)| (p, *out));
            for ((&(u, v), out), &h) in with_depth.zip(heights) {
                let c = if out { [70, 70, 70] } else if h >= HIGH_M { [0, 230, 230] } else if h < LOW_M { [240, 220, 0] } else { [230, 0, 230] };
                // the pixel's inner part, so the image shows through at its edge
                let a = view.at((u - 0.5, v - 0.5));
                let m = (k / 4.0).floor() as i64;
                for dy in m..(k as i64 - m).max(m + 1) {
                    for dx in m..(k as i64 - m).max(m + 1) {
                        img.put(a.0 as i64 + dx, a.1 as i64 + dy, c);
                    }
                }
            }
        }
        if let Some(g) = frame.ugv_box {
            bx(&mut img, (g.x0, g.y0, g.x1, g.y1), [255, 255, 255]);
        }
        if let Some(b) = best {
            bx(&mut img, (b.x0, b.y0, b.x1, b.y1), [0, 230, 0]);
        }
        let (s, c) = ugv.yaw.sin_cos();
        ln(&mut img, px(ugv.x, ugv.y, ugv.z + 0.5), px(ugv.x + 2.0 * c, ugv.y + 2.0 * s, ugv.z + 0.5), [0, 90, 255]);
        if let Some(ob) = ob {
            let p = ob.ground.position;
            if let Some(a) = ob.ground.yaw_mod_pi {
                let (s, c) = a.sin_cos();
                ln(&mut img, px(p.x - 1.5 * c, p.y - 1.5 * s, p.z + 0.5), px(p.x + 1.5 * c, p.y + 1.5 * s, p.z + 0.5), [255, 0, 0]);
            }
            if let Some((u, v)) = ob.ground.yaw.and_then(|f| px(p.x + 1.5 * f.cos(), p.y + 1.5 * f.sin(), p.z + 0.5)) {
                bx(&mut img, (u - 4.0 / k, v - 4.0 / k, u + 4.0 / k, v + 4.0 / k), [255, 0, 0]);
            }
        }
        img
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_msgs::bag::BagWriter;

    #[test]
    fn a_moment_of_a_recording_is_rendered_again_and_measured() {
        // three seconds of the default scenario recorded with its truth (the UAV takes off above
        // the UGV); no tracker ran, so nothing was recorded to compare with
        let dir = std::env::temp_dir().join(format!("snow_nav_track_at_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bag = dir.join("m.bag");
        let scenario = ScenarioConfig::default();
        let mut sim = Sim::new(1, scenario.clone()).unwrap();
        let mut w = BagWriter::create(&bag).unwrap();
        snow_sim_node::record(&mut sim, &mut w, 3.0, true, &mut |_| {}).unwrap();
        w.finish().unwrap();
        let t = scenario.time_offset_s + 2.5;
        let out = dir.join("png");
        let o = TrackAtOpts { bag: &bag, seed: 1, scenario, times: vec![t, t + 100.0], params: TrackerParams::default(), out: Some(&out), mask_pixels: true };
        let r = run(&o).unwrap();
        let row = &r["rows"][0];
        assert!((row["t"].as_f64().unwrap() - t).abs() < 0.11, "{row}");
        assert!(row["box_iou"].as_f64().unwrap() > 0.5, "the UGV is found where it was: {row}");
        assert!(row["pos_err_m"].as_f64().unwrap() < 0.5, "{row}");
        assert!(row["axis_err_deg"].as_f64().unwrap() < 10.0, "{row}");
        assert!(row["recorded"].is_null(), "no tracker ran: {row}");
        let pixels = row["mask_pixels"].as_array().unwrap();
        assert!(pixels.len() > 10 && pixels.len() as u64 <= row["mask_px"].as_u64().unwrap(), "{row}");
        assert!(pixels.iter().all(|p| p.as_array().unwrap().len() == 6));
        // after the recording: no camera pose, said so, no panic
        assert!(r["rows"][1]["error"].as_str().unwrap().contains("no camera pose"), "{r}");
        // the pictures: the frame twice its size and the close-up, not blank
        let whole = std::fs::read(out.join(format!("track_at_{:.1}.png", row["t"].as_f64().unwrap()))).unwrap();
        let near = std::fs::read(out.join(format!("track_at_{:.1}_near.png", row["t"].as_f64().unwrap()))).unwrap();
        for png in [&whole, &near] {
            let dec = png::Decoder::new(std::io::Cursor::new(png));
            let mut rd = dec.read_info().unwrap();
            let mut buf = vec![0; rd.output_buffer_size()];
            let info = rd.next_frame(&mut buf).unwrap();
            let px = &buf[..info.buffer_size()];
            assert!(px.iter().max().unwrap() - px.iter().min().unwrap() > 100, "a picture with something in it");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
