//! The mission report: report.md (phases, the UGV's drive, errors against the truth, the link,
//! per-node CPU) and the PNG plots, from the report's JSON and the bag's series.
use super::*;

fn phase_line(r: &Value) -> String {
    r["phases"].as_array().map(|v| v.iter().map(|p| format!("{} {:.0} s", p["phase"].as_str().unwrap_or("?"), p["t"].as_f64().unwrap_or(0.0))).collect::<Vec<_>>().join(", ")).unwrap_or_default()
}

pub(super) fn f(v: &Value, d: usize) -> String {
    v.as_f64().map_or("n/a".into(), |x| format!("{x:.d$}"))
}

/// A per-class count list ([control, map, telemetry]) as "a, b, c".
fn per_class(v: &Value) -> String {
    match v.as_array() {
        Some(a) => a.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(", "),
        None => v.to_string(),
    }
}

pub fn write_report(r: &Value, out: &Path) -> Result<()> {
    let mut md = format!(
        "# snow_nav mission: seed {}, {} scenario, {} weather\n\n**{}**: the UGV ended {} m from the goal (tolerance {GOAL_TOLERANCE_M} m){}{}.\n\n",
        r["seed"], r["scenario"].as_str().unwrap_or(""), r["weather"].as_str().unwrap_or(""),
        if r["success"].as_bool() == Some(true) { "Success" } else { "Failure" },
        f(&r["final_distance_m"], 2),
        if r["collided"].as_bool() == Some(true) { ", collided" } else { "" },
        if r["stuck_at_end"].as_bool() == Some(true) { ", stuck" } else { "" },
    );
    md.push_str(&format!("Phases (sim time): {}.\n\n", phase_line(r)));
    md.push_str("| figure | value |\n|---|---|\n");
    for (k, label, d) in [
        ("sim_time_s", "mission time (s, sim)", 1), ("explore_s", "exploring before the UGV left (s)", 1), ("drive_time_s", "UGV driving time (s)", 1),
        ("path_length_m", "UGV path length (m, truth)", 1), ("planned_length_m", "first planned path (m)", 1),
        ("cross_track_rms_m", "cross-track error RMS (m)", 3), ("cross_track_max_m", "cross-track error max (m)", 3),
        ("cross_track_local_rms_m", "cross-track to the local trajectory RMS (m)", 3), ("cross_track_local_max_m", "cross-track to the local trajectory max (m)", 3),
        ("ekf_rms_m", "EKF position error RMS (m)", 3), ("ekf_max_m", "EKF position error max (m)", 3),
        ("track_rms_m", "UGV tracking error RMS (m)", 3), ("track_max_m", "UGV tracking error max (m)", 3),
        ("track_yaw_rms_deg", "UGV tracked heading error RMS (deg)", 1), ("track_yaw_max_deg", "UGV tracked heading error max (deg)", 1),
        ("heading_flipped_s", "UGV tracked heading turned round (> 90 deg off), total (s)", 1), ("heading_flipped_longest_s", "UGV tracked heading turned round, longest spell (s)", 1),
        ("seg_road_iou", "road U-Net IoU on the fly", 3), ("replans", "re-plans", 0), ("direction_changes", "changes of driving direction", 0), ("stalled_s", "standing away from the goal with a plan in force (s)", 1), ("ugv_odometry_max_gap_s", "longest gap in the tracked odometry while driving (s)", 2), ("drifts_formed_on_road", "drifts formed on the road", 0),
        ("real_time_factor", "sim seconds per wall second", 2),
    ] {
        md.push_str(&format!("| {label} | {} |\n", if r[k].is_u64() { r[k].to_string() } else { f(&r[k], d) }));
    }
    if let Some(l) = r["link"].as_object() {
        md.push_str(&format!(
            "\nLink: {} bytes sent (control {}, map {}, telemetry {}) vs {} bytes streaming full grids and everything: {:.1} % saved. Messages lost {}, dropped unsent {} (control, map, telemetry); {} s down.\n",
            l["sent_total_bytes"], l["sent_bytes"]["control"], l["sent_bytes"]["map"], l["sent_bytes"]["telemetry"], l["stream_bytes"],
            100.0 * l["saving"].as_f64().unwrap_or(0.0), per_class(&l["lost_msgs"]), per_class(&l["dropped_msgs"]), l["down_s"]
        ));
    }
    if let Some(c) = r["link_cost"].as_object() {
        md.push_str(&format!(
            "\nThe link's processes ({}): {} CPU ms per message sent, {} cores per simulated second; {} bytes per simulated second on the wire.\n",
            c["processes"].as_array().map(|p| p.iter().filter_map(Value::as_str).collect::<Vec<_>>().join(", ")).unwrap_or_default(),
            f(&c["cpu_ms_per_msg"], 3), f(&c["cpu_cores_per_sim_s"], 4), f(&c["wire_bytes_per_sim_s"], 0)
        ));
    }
    if let Some(c) = r["nodes"].as_object() {
        md.push_str(&format!(
            "\nCPU while the simulator ran ({} s of wall time), by process: cores (CPU s per wall s), CPU s per simulated s, and for the nodes that report their work on /diagnostics the messages they processed, their CPU ms per message and the benchmark's (docs/runs/bench_*.json) beside it. The UAV's stack (all but the simulator, the recorder and pure pursuit): **{} cores per simulated second**.\n\n| process | cores | per sim s | processed | dropped | skipped | ms per message (wall) | CPU ms per message | bench CPU ms | ratio |\n|---|---|---|---|---|---|---|---|---|---|\n",
            f(&r["sim_running_wall_s"], 0), f(&r["uav_stack_cores_per_sim_s"], 3)
        ));
        let mut v: Vec<(&String, &Value)> = c.iter().collect();
        v.sort_by(|a, b| b.1["cpu_s"].as_f64().unwrap_or(0.0).total_cmp(&a.1["cpu_s"].as_f64().unwrap_or(0.0)));
        for (k, x) in v {
            let cores = r["cpu_cores"][k.as_str()].clone();
            md.push_str(&format!(
                "| {k} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                f(&cores, 3), f(&x["cpu_cores_per_sim_s"], 3), f(&x["work_processed"], 0), f(&x["work_dropped"], 0), f(&x["work_skipped"], 0),
                f(&x["work_ms_per_message"], 1), f(&x["work_cpu_ms_per_message"], 1), f(&x["bench_cpu_ms_per_message"], 1), f(&x["cpu_vs_bench"], 2)
            ));
        }
    }
    if let Some(d) = r["died"].as_array().filter(|d| !d.is_empty()) {
        let l: Vec<String> = d.iter().map(|x| format!("{} (exit code {})", x["node"].as_str().unwrap_or("?"), x["exit_code"].as_str().unwrap_or("?"))).collect();
        md.push_str(&format!("\n**Nodes that died on their own** (the run counts as a failure): {}. Their logs are under ros/log/.\n", l.join(", ")));
    }
    if r["killed"].as_array().is_some_and(|k| !k.is_empty()) {
        md.push_str(&format!("\nKilled during the run (respawned by roslaunch): {}\n", r["killed"]));
    }
    if let Some(shots) = r["render"]["screenshots"].as_array() {
        md.push_str("\nrviz (rviz/snow_nav.rviz) rendered from the bag:\n\n");
        for s in shots {
            let p = Path::new(s["png"].as_str().unwrap_or(""));
            md.push_str(&format!("![rviz at {} s](render/{})\n", s["t"], p.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default()));
        }
    }
    md.push_str("\n![map with planned and driven paths](map.png)\n\n![errors over time](errors.png)\n\n![bytes over the link](link.png)\n");
    std::fs::write(out.join("report.md"), md)?;
    Ok(())
}

fn font() {
    use std::sync::Once;
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for p in ["/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"] {
            if let Ok(b) = std::fs::read(p) {
                let _ = plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, Box::leak(b.into_boxed_slice()));
            }
        }
    });
}

type Series<'a> = (&'a str, &'a [(f64, f64)]);

pub(super) fn plots(msgs: &[BagMessage], r: &Value, truth: &[(f64, [f64; 3])], plans: &[&(f64, Vec<[f64; 3]>)], series: &[Series], link: &[(f64, LinkStats)], out: &Path) -> Result<()> {
    use plotters::prelude::*;
    font();
    // the map: the last semantic grid (full grid + later updates), paths on top
    let mut mirror = GridMirror::default();
    for m in msgs {
        if m.topic == "/map/semantic_grid" {
            if let Ok(g) = m.decode::<OccupancyGrid>() {
                let _ = mirror.full(&g, true);
            }
        } else if m.topic == "/map/updates" && mirror.spec.is_some() {
            if let Ok(u) = m.decode::<MapUpdate>() {
                let _ = mirror.update(&u);
            }
        }
    }
    let mut pts: Vec<[f64; 2]> = truth.iter().map(|(_, p)| [p[0], p[1]]).collect();
    for (_, p) in plans {
        pts.extend(p.iter().map(|q| [q[0], q[1]]));
    }
    if let Some(g) = r["goal"].as_array() {
        pts.push([g[0].as_f64().unwrap_or(0.0), g[1].as_f64().unwrap_or(0.0)]);
    }
    if !pts.is_empty() {
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for p in &pts {
            x0 = x0.min(p[0]);
            y0 = y0.min(p[1]);
            x1 = x1.max(p[0]);
            y1 = y1.max(p[1]);
        }
        let pad = 15.0;
        let (cx, cy, half) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0, ((x1 - x0).max(y1 - y0) / 2.0 + pad));
        let file = out.join("map.png");
        let root = BitMapBackend::new(&file, (900, 900)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut ch = ChartBuilder::on(&root)
            .caption(format!("seed {}: semantic map, planned (blue) and driven (red) paths", r["seed"]), ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(45)
            .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)?;
        ch.configure_mesh().x_desc("x (m, odom)").y_desc("y (m)").disable_mesh().draw()?;
        if let Some(spec) = mirror.spec {
            let step = spec.resolution * ((2.0 * half / 900.0 / spec.resolution).ceil().max(1.0));
            let mut cells = Vec::new();
            let mut y = cy - half;
            while y < cy + half {
                let mut x = cx - half;
                while x < cx + half {
                    if let Some(k) = spec.index(x, y) {
                        let v = mirror.semantic[k];
                        if v >= 0 {
                            let c = snow_map::mapper::semantic::colour(v);
                            cells.push(Rectangle::new([(x, y), (x + step, y + step)], RGBColor(c[0], c[1], c[2]).filled()));
                        }
                    }
                    x += step;
                }
                y += step;
            }
            ch.draw_series(cells)?;
        }
        for (i, (_, p)) in plans.iter().enumerate() {
            let last = i + 1 == plans.len();
            let style = if last { BLUE.stroke_width(2) } else { BLUE.mix(0.35).stroke_width(1) };
            ch.draw_series(LineSeries::new(p.iter().map(|q| (q[0], q[1])), style))?;
        }
        ch.draw_series(LineSeries::new(truth.iter().map(|(_, p)| (p[0], p[1])), RED.stroke_width(2)))?;
        if let Some(g) = r["goal"].as_array() {
            let gp = (g[0].as_f64().unwrap_or(0.0), g[1].as_f64().unwrap_or(0.0));
            ch.draw_series(std::iter::once(Circle::new(gp, 8, GREEN.filled())))?;
        }
        if let Some((_, p)) = truth.first() {
            ch.draw_series(std::iter::once(Circle::new((p[0], p[1]), 6, BLACK.filled())))?;
        }
        root.present()?;
    }
    // errors over time
    {
        let file = out.join("errors.png");
        let root = BitMapBackend::new(&file, (900, 240 * series.len() as u32)).into_drawing_area();
        root.fill(&WHITE)?;
        let t0 = truth.first().map_or(0.0, |x| x.0);
        let t1 = truth.last().map_or(1.0, |x| x.0).max(t0 + 1.0);
        for ((name, s), area) in series.iter().zip(root.split_evenly((series.len(), 1))) {
            let ymax = s.iter().map(|x| x.1).fold(0.1, f64::max) * 1.1;
            let mut ch = ChartBuilder::on(&area).caption(*name, ("sans-serif", 16)).margin(8).x_label_area_size(30).y_label_area_size(45).build_cartesian_2d(t0..t1, 0.0..ymax)?;
            ch.configure_mesh().x_desc("sim time (s)").draw()?;
            ch.draw_series(s.iter().map(|&(t, e)| Circle::new((t, e), 1, RED.filled())))?;
        }
        root.present()?;
    }
    // bytes over the link vs streaming everything
    if !link.is_empty() {
        let file = out.join("link.png");
        let root = BitMapBackend::new(&file, (900, 360)).into_drawing_area();
        root.fill(&WHITE)?;
        let (t0, t1) = (link[0].0, link.last().unwrap().0.max(link[0].0 + 1.0));
        let ymax = link.iter().map(|(_, s)| s.stream_bytes.max(s.sent_bytes.iter().sum()) as f64 / 1e6).fold(0.01, f64::max) * 1.1;
        let mut ch = ChartBuilder::on(&root).caption("bytes over the link (MB, cumulative)", ("sans-serif", 18)).margin(8).x_label_area_size(30).y_label_area_size(50).build_cartesian_2d(t0..t1, 0.0..ymax)?;
        ch.configure_mesh().x_desc("sim time (s)").draw()?;
        ch.draw_series(LineSeries::new(link.iter().map(|(t, s)| (*t, s.stream_bytes as f64 / 1e6)), BLACK.stroke_width(2)))?.label("streaming full grids and everything").legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        ch.draw_series(LineSeries::new(link.iter().map(|(t, s)| (*t, s.sent_bytes.iter().sum::<u64>() as f64 / 1e6)), RED.stroke_width(2)))?.label("sent: priority queue, map updates").legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
        ch.draw_series(LineSeries::new(link.iter().map(|(t, s)| (*t, s.sent_bytes[0] as f64 / 1e6)), BLUE))?.label("of which control").legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
        ch.configure_series_labels().position(SeriesLabelPosition::UpperLeft).background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
        root.present()?;
    }
    Ok(())
}
