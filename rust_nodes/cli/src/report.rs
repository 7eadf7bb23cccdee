//! The CLI's jobs that do more than call a library: evaluation tables, the render benchmark,
//! pictures and the bag report.
use anyhow::{bail, Result};
use nalgebra::Vector3;
use serde_json::{json, Value};
use snow_common::{frames, image::hstack, PinholeCamera, RgbImage};
use snow_msgs::bag::read_messages;
use snow_msgs::convert::{depth_from_msg, mono_from_msg, rgb_from_msg};
use snow_msgs::msg::{sensor_msgs::Image, snow_nav_msgs::DriftArray};
use snow_seg::metrics::Confusion;
use snow_seg::otsu::best_polarity_confusion;
use snow_sim::dataset::{frames_for_seeds, DatasetConfig};
use snow_sim::render::Renderer;
use snow_sim::weather::Weather;
use snow_sim::world::{World, WorldConfig};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// RGB | depth | mask of one frame over the main road, for the README.
pub fn picture(seed: u64, weather: &str, w: u32, h: u32) -> Result<RgbImage> {
    let world = World::generate(seed, &WorldConfig::default());
    let wx = Weather::for_condition(weather, seed).map_err(anyhow::Error::msg)?;
    let mut r = Renderer::new(PinholeCamera::from_hfov(w, h, 70.0));
    let (p, hd) = world.roads[0].at(world.roads[0].length() * 0.4);
    let alt = 25.0;
    let pose = frames::pose(Vector3::new(p[0] + 2.0, p[1], world.ground_height(p[0], p[1]) + alt), 0.0, 0.0, hd) * frames::base_to_optical();
    let ugv = snow_sim::render::UgvShape { x: p[0] - 4.0 * hd.cos(), y: p[1] - 4.0 * hd.sin(), z: world.height(p[0], p[1]), yaw: hd };
    let f = r.render(&world, &pose, &wx, Some(&ugv), seed);
    let d = f.depth.colorize(alt as f32 - 10.0, alt as f32 + 6.0);
    Ok(hstack(&[&f.rgb, &d, &RgbImage::from(&f.mask)], 6))
}

pub fn eval_otsu(seeds: &[u64], cfg: &DatasetConfig, quiet: bool) -> Result<Value> {
    let pb = crate::progress(seeds.len() as u64, "rendering held-out frames", quiet);
    let frames = frames_for_seeds(seeds, cfg, &|| pb.inc(1)).map_err(anyhow::Error::msg)?;
    pb.finish_and_clear();
    let mut total = Confusion::default();
    let mut per: BTreeMap<String, (Confusion, usize)> = BTreeMap::new();
    for f in &frames {
        let best = best_polarity_confusion(&f.rgb, &f.mask);
        total.add(&best);
        let e = per.entry(f.meta.weather.clone()).or_default();
        e.0.add(&best);
        e.1 += 1;
    }
    let per_condition: serde_json::Map<String, Value> = per
        .iter()
        .map(|(k, (c, n))| (k.clone(), json!({"otsu_road_iou": c.iou(), "otsu_pixel_accuracy": c.accuracy(), "n_images": n})))
        .collect();
    Ok(json!({
        "otsu_road_iou": total.iou(),
        "otsu_pixel_accuracy": total.accuracy(),
        "otsu_f1": total.f1(),
        "n_images": frames.len(),
        "seeds": format!("{}..{}", seeds.first().unwrap_or(&0), seeds.last().map(|s| s + 1).unwrap_or(0)),
        "weather": cfg.weather,
        "per_condition": per_condition,
    }))
}

pub fn print_otsu_table(r: &Value) {
    println!("Otsu baseline (best polarity per image) vs ground-truth road mask");
    println!("{:<14} {:>8} {:>10} {:>8}", "condition", "images", "road IoU", "acc");
    for (k, v) in r["per_condition"].as_object().unwrap() {
        println!("{:<14} {:>8} {:>10.3} {:>8.3}", k, v["n_images"], v["otsu_road_iou"].as_f64().unwrap(), v["otsu_pixel_accuracy"].as_f64().unwrap());
    }
    println!("{:<14} {:>8} {:>10.3} {:>8.3}", "all", r["n_images"], r["otsu_road_iou"].as_f64().unwrap(), r["otsu_pixel_accuracy"].as_f64().unwrap());
}

/// Render `frames` frames flying along the main road; one thread; the first frame (which
/// also builds the shadow map) is not counted.
pub fn bench_render(seed: u64, weather: &str, frames: u32, w: u32, h: u32) -> Result<Value> {
    if frames < 2 {
        bail!("need at least 2 frames");
    }
    let world = World::generate(seed, &WorldConfig::default());
    let wx = Weather::for_condition(weather, seed).map_err(anyhow::Error::msg)?;
    let mut r = Renderer::new(PinholeCamera::from_hfov(w, h, 70.0));
    let len = world.roads[0].length();
    let mut ms = Vec::new();
    for i in 0..=frames {
        let (p, hd) = world.roads[0].at(len * (0.2 + 0.6 * i as f64 / frames as f64));
        let pose = frames::pose(Vector3::new(p[0], p[1], world.ground_height(p[0], p[1]) + 25.0), 0.03, -0.02, hd) * frames::base_to_optical();
        let ugv = snow_sim::render::UgvShape { x: p[0], y: p[1], z: world.height(p[0], p[1]), yaw: hd };
        let t = Instant::now();
        let f = r.render(&world, &pose, &wx, Some(&ugv), i as u64);
        let dt = t.elapsed().as_secs_f64() * 1e3;
        std::hint::black_box(&f);
        if i > 0 {
            ms.push(dt);
        }
    }
    ms.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let med = ms[ms.len() / 2];
    Ok(json!({
        "render_fps": 1000.0 / med,
        "ms_per_frame_median": med,
        "ms_per_frame_min": ms[0],
        "ms_per_frame_max": ms[ms.len() - 1],
        "frames": frames,
        "width": w,
        "height": h,
        "weather": weather,
        "threads": 1,
    }))
}

/// Topics, counts and rates of a bag, a picture of its first camera frame, the road IoU of
/// segmentation_node's /uav/road_mask and of the Otsu baseline against /sim/road_mask.
pub fn bag_report(bag: &Path, out: &Path, json_out: bool) -> Result<()> {
    std::fs::create_dir_all(out)?;
    let msgs = read_messages(bag, None)?;
    let mut topics: BTreeMap<String, (String, usize, u64, u64)> = BTreeMap::new();
    for m in &msgs {
        let e = topics.entry(m.topic.clone()).or_insert((m.msg_type.clone(), 0, u64::MAX, 0));
        e.1 += 1;
        e.2 = e.2.min(m.time_ns);
        e.3 = e.3.max(m.time_ns);
    }
    let mut masks: BTreeMap<u64, Image> = BTreeMap::new();
    for m in msgs.iter().filter(|m| m.topic == "/sim/road_mask") {
        let im: Image = m.decode()?;
        masks.insert(im.header.stamp.nanos() as u64, im);
    }
    // segmentation_node's masks, where it ran (matched to the truth by stamp)
    let mut unet = Confusion::default();
    let mut n_unet = 0;
    for m in msgs.iter().filter(|m| m.topic == "/uav/road_mask") {
        let im: Image = m.decode()?;
        if let Some(t) = masks.get(&(im.header.stamp.nanos() as u64)) {
            let (p, t) = (mono_from_msg(&im)?, mono_from_msg(t)?);
            if (p.width, p.height) == (t.width, t.height) {
                unet.add(&Confusion::of(&p, &t));
                n_unet += 1;
            }
        }
    }
    let mut otsu = Confusion::default();
    let mut n_frames = 0;
    let mut picture = None;
    for m in msgs.iter().filter(|m| m.topic == "/uav/camera/rgb/image_raw") {
        let im: Image = m.decode()?;
        let st = im.header.stamp.nanos() as u64;
        let rgb = rgb_from_msg(&im)?;
        if let Some(mask) = masks.get(&st) {
            let truth = mono_from_msg(mask)?;
            let best = best_polarity_confusion(&rgb, &truth);
            otsu.add(&best);
            n_frames += 1;
            if picture.is_none() {
                // only the picture needs a depth image: decode until the matching one
                let d = msgs
                    .iter()
                    .filter(|m| m.topic == "/uav/camera/depth/image_raw")
                    .filter_map(|m| m.decode::<Image>().ok())
                    .find(|i| i.header.stamp.nanos() as u64 == st);
                if let Some(d) = d {
                    let depth = depth_from_msg(&d)?;
                    let mut v: Vec<f32> = depth.data.iter().copied().filter(|x| x.is_finite() && *x > 0.0).collect();
                    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
                    let med = v.get(v.len() / 2).copied().unwrap_or(25.0);
                    let dc = depth.colorize(med - 10.0, med + 6.0);
                    picture = Some(hstack(&[&rgb, &dc, &RgbImage::from(&truth)], 6));
                }
            }
        }
    }
    if let Some(p) = &picture {
        p.save_png(&out.join("frame.png"))?;
    }
    let drifts = msgs
        .iter()
        .filter(|m| m.topic == "/sim/drifts")
        .last()
        .map(|m| m.decode::<DriftArray>())
        .transpose()?;
    let forming = drifts.as_ref().map_or(0, |d| d.drifts.iter().filter(|e| e.state >= 2).count());
    // the EKF against ground truth, where the bag has both (nearest truth within 10 ms)
    let odom = |topic: &str| -> Vec<(f64, Vector3<f64>)> {
        msgs.iter()
            .filter(|m| m.topic == topic)
            .filter_map(|m| m.decode::<snow_msgs::msg::nav_msgs::Odometry>().ok())
            .map(|o| (o.header.stamp.seconds(), Vector3::new(o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z)))
            .collect()
    };
    let (est, truth) = (odom("/uav/odometry/filtered"), odom("/sim/uav/odometry"));
    let ekf = if est.is_empty() || truth.is_empty() {
        Value::Null
    } else {
        let t0 = est[0].0;
        let errs: Vec<Vector3<f64>> = est
            .iter()
            .filter(|(t, _)| t - t0 >= 5.0)
            .filter_map(|(t, p)| {
                let i = truth.partition_point(|(s, _)| s < t);
                [i.saturating_sub(1), i].iter().filter_map(|&k| truth.get(k)).find(|(s, _)| (s - t).abs() < 0.01).map(|(_, q)| p - q)
            })
            .collect();
        let n = errs.len().max(1) as f64;
        json!({
            "n": errs.len(),
            "max_abs_error_m": {"x": errs.iter().map(|e| e.x.abs()).fold(0.0, f64::max), "y": errs.iter().map(|e| e.y.abs()).fold(0.0, f64::max), "z": errs.iter().map(|e| e.z.abs()).fold(0.0, f64::max)},
            "rms_horizontal_m": (errs.iter().map(|e| e.x * e.x + e.y * e.y).sum::<f64>() / n).sqrt(),
        })
    };
    // tracker_node's UGV odometry against the truth (nearest truth within 60 ms: 20 Hz truth)
    let (ugv_est, ugv_truth) = (odom("/ugv/odometry"), odom("/sim/ugv/odometry"));
    let track = if ugv_est.is_empty() || ugv_truth.is_empty() {
        Value::Null
    } else {
        let errs: Vec<f64> = ugv_est
            .iter()
            .filter_map(|(t, p)| {
                let i = ugv_truth.partition_point(|(s, _)| s < t);
                [i.saturating_sub(1), i].iter().filter_map(|&k| ugv_truth.get(k)).filter(|(s, _)| (s - t).abs() < 0.06).map(|(_, q)| (p - q).xy().norm()).reduce(f64::min)
            })
            .collect();
        let n = errs.len().max(1) as f64;
        json!({"n": errs.len(), "rms_m": (errs.iter().map(|e| e * e).sum::<f64>() / n).sqrt(), "max_m": errs.iter().copied().fold(0.0, f64::max)})
    };
    let topic_json: serde_json::Map<String, Value> = topics
        .iter()
        .map(|(t, (ty, n, a, b))| {
            let span = (*b as f64 - *a as f64) * 1e-9;
            let rate = if *n > 1 && span > 0.0 { (*n - 1) as f64 / span } else { 0.0 };
            (t.clone(), json!({"type": ty, "count": n, "rate_hz": rate}))
        })
        .collect();
    let r = json!({
        "bag": bag.display().to_string(),
        "messages": msgs.len(),
        "topics": topic_json,
        "camera_frames": n_frames,
        "otsu_road_iou": if n_frames > 0 { Some(otsu.iou()) } else { None },
        "unet_frames": n_unet,
        "unet_road_iou": if n_unet > 0 { Some(unet.iou()) } else { None },
        "unet_pixel_accuracy": if n_unet > 0 { Some(unet.accuracy()) } else { None },
        "drifts_total": drifts.as_ref().map_or(0, |d| d.drifts.len()),
        "drifts_formed_during_run": forming,
        "ekf": ekf,
        "track": track,
    });
    std::fs::write(out.join("report.json"), serde_json::to_string_pretty(&r)?)?;
    let mut md = String::from("# snow_nav simulator run\n\n");
    md.push_str(&format!("Bag: `{}` ({} messages)\n\n| topic | type | messages | rate (Hz, sim time) |\n|---|---|---|---|\n", bag.display(), msgs.len()));
    for (t, v) in &topic_json {
        md.push_str(&format!("| {} | {} | {} | {:.2} |\n", t, v["type"].as_str().unwrap(), v["count"], v["rate_hz"].as_f64().unwrap()));
    }
    md.push_str(&format!(
        "\nCamera frames: {n_frames}. Road U-Net (segmentation_node, /uav/road_mask) on {n_unet} of them: road IoU {}, pixel accuracy {}. Otsu baseline road IoU (best polarity per frame): {}.\n\nDrifts: {} in the scenario, {} formed on the road during the run.\n\n",
        r["unet_road_iou"].as_f64().map_or("n/a".into(), |v| format!("{v:.3}")),
        r["unet_pixel_accuracy"].as_f64().map_or("n/a".into(), |v| format!("{v:.4}")),
        r["otsu_road_iou"].as_f64().map_or("n/a".into(), |v| format!("{v:.3}")),
        r["drifts_total"], forming
    ));
    if !r["ekf"].is_null() {
        let e = &r["ekf"];
        md.push_str(&format!(
            "EKF (/uav/odometry/filtered) vs ground truth, after 5 s: horizontal RMS {:.3} m; max |error| x {:.3}, y {:.3}, z {:.3} m ({} samples).\n\n",
            e["rms_horizontal_m"].as_f64().unwrap_or(f64::NAN), e["max_abs_error_m"]["x"].as_f64().unwrap_or(f64::NAN),
            e["max_abs_error_m"]["y"].as_f64().unwrap_or(f64::NAN), e["max_abs_error_m"]["z"].as_f64().unwrap_or(f64::NAN), e["n"]
        ));
    }
    if !r["track"].is_null() {
        let e = &r["track"];
        md.push_str(&format!(
            "UGV tracking (tracker_node, /ugv/odometry) vs ground truth: horizontal RMS {:.3} m, max {:.3} m ({} estimates).\n\n",
            e["rms_m"].as_f64().unwrap_or(f64::NAN), e["max_m"].as_f64().unwrap_or(f64::NAN), e["n"]
        ));
    } else {
        md.push_str("UGV tracking: no /ugv/odometry in the bag (the UGV was not seen, or the tracker did not run).\n\n");
    }
    if picture.is_some() {
        md.push_str("![first frame: RGB, depth, ground-truth road mask](frame.png)\n");
    }
    std::fs::write(out.join("report.md"), md)?;
    if json_out {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        eprintln!("wrote {}/report.md, report.json{}", out.display(), if picture.is_some() { ", frame.png" } else { "" });
    }
    Ok(())
}

/// Predict + IMU update cycles per second on one core, with a GPS fix every 20 cycles through
/// navsat_transform (the UAV's localisation as ekf.launch wires it, messages in).
pub fn bench_ekf(cycles: u32) -> Result<Value> {
    use snow_msgs::msg::{geometry_msgs, sensor_msgs};
    let datum = snow_common::geodesy::Geodetic { lat_deg: 46.55, lon_deg: 8.05, alt_m: 2400.0 };
    let mut f = snow_ekf_node::uav::Localiser::uav(&datum);
    let enu = snow_common::geodesy::EnuFrame::new(datum);
    let c = [1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4];
    let stamp = |t: f64| snow_msgs::msg::std_msgs::Header { seq: 0, stamp: rosrust::Time::from_nanos((t * 1e9) as i64), frame_id: "uav/base_link".into() };
    let t0 = Instant::now();
    for k in 0..cycles {
        let t = 1.0 + k as f64 * 0.01;
        let s = (t * 0.3).sin();
        let q = nalgebra::UnitQuaternion::from_euler_angles(0.01 * s, -0.01 * s, 0.2 * t);
        let _ = f.on_imu(&sensor_msgs::Imu {
            header: stamp(t),
            orientation: geometry_msgs::Quaternion { x: q.i, y: q.j, z: q.k, w: q.w },
            orientation_covariance: c,
            angular_velocity: geometry_msgs::Vector3 { x: 0.0, y: 0.0, z: 0.2 },
            angular_velocity_covariance: c,
            linear_acceleration: geometry_msgs::Vector3 { x: 0.3 * s, y: 0.0, z: 9.8 },
            linear_acceleration_covariance: c,
        });
        if k % 20 == 0 {
            let g = enu.to_geodetic(&Vector3::new(s, t * 0.1, 25.0));
            let mut fix = sensor_msgs::NavSatFix { header: stamp(t), latitude: g.lat_deg, longitude: g.lon_deg, altitude: g.alt_m, ..Default::default() };
            fix.position_covariance = [0.09, 0.0, 0.0, 0.0, 0.09, 0.0, 0.0, 0.0, 0.25];
            let _ = f.on_fix(&fix);
        }
        f.process();
    }
    f.flush();
    let secs = t0.elapsed().as_secs_f64();
    std::hint::black_box(f.estimate_at(f.time()));
    Ok(json!({"cycles_per_s": cycles as f64 / secs, "cycles": cycles, "us_per_cycle": secs * 1e6 / cycles as f64, "threads": 1}))
}

