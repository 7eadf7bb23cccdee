//! `snow_nav eval ...`: each evaluation run, its table or JSON (and run record: `keep`).
use crate::*;

pub fn run(cmd: EvalCmd, keep: &dyn Fn(&serde_json::Value) -> Result<()>) -> Result<()> {
    match cmd {
        EvalCmd::Otsu { set, json } => {
            let seeds = seeds(&set.seeds)?;
            let cfg = dataset_cfg(&set.weather, set.frames_per_seed, &set.camera)?;
            let r = report::eval_otsu(&seeds, &cfg, json)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                report::print_otsu_table(&r);
            }
        }
        EvalCmd::Seg { set, model, threads, boundary_tol_px, threshold, examples, json } => {
            let seeds = seeds(&set.seeds)?;
            let cfg = dataset_cfg(&set.weather, set.frames_per_seed, &set.camera)?;
            let model = model.unwrap_or_else(snow_seg::unet::default_model);
            let threshold = threshold.unwrap_or(snow_seg::unet::DEFAULT_MODEL_THRESHOLD);
            let opt = eval_seg::SegEval { model: &model, threads, boundary_tol_px, threshold, examples: examples.as_deref() };
            let r = eval_seg::eval(&seeds, &cfg, &opt, json)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                eval_seg::print_table(&r);
            }
        }
        EvalCmd::Track { set, model, threads, conf, iou, map_conf, truth_boxes, drive_seeds, drive_duration, camera_pose, drive_weather, examples, tracker_config, json } => {
            let params = match tracker_config {
                Some(p) => snow_common::config::load_yaml::<snow_track_node::TrackerParams>(&p)?,
                None => Default::default(),
            };
            let seeds = seeds(&set.seeds)?;
            let cfg = dataset_cfg(&set.weather, set.frames_per_seed, &set.camera)?;
            let model = model.unwrap_or_else(snow_track::yolo::default_model);
            let opt = eval_track::TrackEval { model: &model, threads, map_conf, nms: snow_track::NmsParams { conf, iou, ..Default::default() }, truth_boxes, pose: params.pose };
            let mut r = eval_track::eval(&seeds, &cfg, &opt, json)?;
            r["still_pose"] = r["pose"].take();
            r.as_object_mut().unwrap().remove("pose");
            if !drive_seeds.is_empty() {
                let ekf = match camera_pose.as_str() {
                    "ekf" => true,
                    "truth" => false,
                    other => bail!("--camera-pose must be ekf or truth, not '{other}'"),
                };
                let d = eval_track::drive(&crate::seeds(&drive_seeds)?, &eval_track::DriveEval { model: &model, threads, duration: drive_duration, ekf, weather: &drive_weather, examples: examples.as_deref(), params: params.clone() }, json)?;
                for k in ["pos_rms_m", "pos_rms_uav_frame_m", "ekf_rms_horizontal_m", "yaw_rms_deg"] {
                    r[k] = d[k].clone();
                }
                r["drive"] = d;
            } else {
                for k in ["pos_rms_m", "pos_rms_uav_frame_m", "ekf_rms_horizontal_m", "yaw_rms_deg"] {
                    r[k] = serde_json::Value::Null;
                }
            }
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                eval_track::print_table(&r);
            }
        }
        EvalCmd::Ekf { seeds: s, duration, warmup, config, json } => {
            let seeds = seeds(&s)?;
            let cfg = match config {
                Some(p) => {
                    let text = anyhow::Context::with_context(std::fs::read_to_string(&p),|| format!("reading {}", p.display()))?;
                    let (c, warnings) = snow_ekf::params::from_yaml(&text).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
                    for w in warnings {
                        eprintln!("{}: {w}", p.display());
                    }
                    c
                }
                None => snow_ekf::EkfConfig::uav(),
            };
            let r = eval_ekf::eval(&seeds, duration, warmup, &cfg, json)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("EKF vs ground truth over {} flights of {} s (after {} s warm-up)", r["n_flights"], duration, warmup);
                println!("{:<22} {:>8} {:>8} {:>8}", "", "x", "y", "z");
                for (name, key) in [("EKF max |error| (m)", "max_abs_error_m"), ("EKF RMS error (m)", "rms_error_m"), ("GPS max |error| (m)", "gps_max_abs_error_m"), ("GPS RMS error (m)", "gps_rms_error_m"), ("optimal RMS bound (m)", "optimal_rms_bound_m")] {
                    let v = &r[key];
                    println!("{:<22} {:>8.3} {:>8.3} {:>8.3}", name, v["x"].as_f64().unwrap(), v["y"].as_f64().unwrap(), v["z"].as_f64().unwrap());
                }
                println!("horizontal RMS: EKF {:.3} m, GPS {:.3} m; 10 s GPS outage: max error {:.3} m (growth {:.3} m)",
                    r["rms_horizontal_m"].as_f64().unwrap(), r["gps_rms_horizontal_m"].as_f64().unwrap(), r["outage_max_error_m"].as_f64().unwrap(), r["outage_error_growth_m"].as_f64().unwrap());
            }
        }
        EvalCmd::Map { seeds: s, max_flight, feed, map_rate, weather, config, examples, json } => {
            let (ekf, model) = feed.resolve()?;
            let FeedArgs { mask, threads, camera_pose, .. } = feed;
            let file: snow_map::NodeConfig = match config {
                Some(p) => snow_common::config::load_yaml(&p)?,
                None => Default::default(),
            };
            let opt = eval_map::MapEval { max_flight_s: max_flight, ekf, mask: &mask, model: &model, threads, map_rate_hz: map_rate, weather: &weather, mapper: file.mapper, explore: file.explore, examples: examples.as_deref() };
            let r = eval_map::eval(&seeds(&s)?, &opt, json)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("mapping with frontier exploration, {} runs (mask {}, camera pose {}, {} frames/s)", r["n_runs"], mask, camera_pose, map_rate);
                for run in r["runs"].as_array().unwrap() {
                    println!("  seed {:>4}: road coverage {:.3}, road IoU {:.3} (world {:.3}), drift recall {:.3}, flight {:.0} s{}",
                        run["seed"], run["road_coverage"].as_f64().unwrap_or(f64::NAN), run["grid_road_iou"].as_f64().unwrap_or(f64::NAN),
                        run["grid_road_iou_world"].as_f64().unwrap_or(f64::NAN), run["drift_recall"].as_f64().unwrap_or(f64::NAN),
                        run["flight_time_s"].as_f64().unwrap_or(f64::NAN), if run["explored"].as_bool() == Some(true) { "" } else { " (not finished)" });
                }
                println!("mean: road coverage {:.3}, road IoU {:.3}, drift recall {:.3}, flight {:.0} s; {:.1} ms/frame integration, {:.1} ms grid update",
                    r["road_coverage"].as_f64().unwrap_or(f64::NAN), r["grid_road_iou"].as_f64().unwrap_or(f64::NAN), r["drift_recall"].as_f64().unwrap_or(f64::NAN),
                    r["flight_time_s"].as_f64().unwrap_or(f64::NAN), r["ms_per_frame"].as_f64().unwrap_or(f64::NAN), r["products_ms"].as_f64().unwrap_or(f64::NAN));
            }
        }
        EvalCmd::Forming { seeds: s, sim_config, ahead, escort_speed, feed, map_rate, update_rate, config, json } => {
            let (ekf, model) = feed.resolve()?;
            let FeedArgs { mask, threads, camera_pose, .. } = feed;
            let file: snow_map::NodeConfig = match config {
                Some(p) => snow_common::config::load_yaml(&p)?,
                None => Default::default(),
            };
            let sim_config = sim_config.unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/sim_short_mission.yaml"));
            let scenario: snow_sim::scenario::ScenarioConfig = snow_common::config::load_yaml(&sim_config)?;
            let opt = eval_forming::FormingEval { scenario, ahead_m: ahead, escort_speed, ekf, mask: &mask, model: &model, threads, map_rate_hz: map_rate, update_rate_hz: update_rate, mapper: file.mapper };
            let r = eval_forming::eval(&seeds(&s)?, &opt, json)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("drifts forming on the road, {} runs (mask {}, camera pose {}, {} frames/s, {} updates/s, UAV {} m before the drift when it forms, flying at {} m/s); {} road cells lethal under shallow snow in all ({} of them beyond the drift's ellipse)", r["n_runs"], mask, camera_pose, map_rate, update_rate, ahead, escort_speed, r["false_lethal_road_cells"], r["false_lethal_off_drift_cells"]);
                for run in r["runs"].as_array().unwrap() {
                    println!("  seed {:>4}: costmap lethal {:.2} s before the snow can trap the UGV; first lethal cell {:.2} s after the truth, cells {:.2} s median / {:.2} s p90 late, height lag {:.2} m, {} of {} cells never lethal, {} road cells lethal under shallow snow",
                        run["seed"], run["warning_s"].as_f64().unwrap_or(f64::NAN), run["first_delay_s"].as_f64().unwrap_or(f64::NAN), run["delay_median_s"].as_f64().unwrap_or(f64::NAN), run["delay_p90_s"].as_f64().unwrap_or(f64::NAN),
                        run["height_lag_median_m"].as_f64().unwrap_or(f64::NAN), run["missed_cells"], run["road_cells"], run["false_lethal_road_cells"]);
                }
                println!("all: costmap lethal {:.2} s median / {:.2} s least before the snow can trap the UGV; first lethal cell {:.2} s median / {:.2} s max late; cells {:.2} s median / {:.2} s p90; height lag {:.2} m (formed: {:.2} m); never lethal {:.3}",
                    r["warning_median_s"].as_f64().unwrap_or(f64::NAN), r["warning_min_s"].as_f64().unwrap_or(f64::NAN), r["first_delay_median_s"].as_f64().unwrap_or(f64::NAN), r["first_delay_max_s"].as_f64().unwrap_or(f64::NAN), r["delay_median_s"].as_f64().unwrap_or(f64::NAN),
                    r["delay_p90_s"].as_f64().unwrap_or(f64::NAN), r["height_lag_median_m"].as_f64().unwrap_or(f64::NAN), r["formed_lag_median_m"].as_f64().unwrap_or(f64::NAN), r["missed_fraction"].as_f64().unwrap_or(f64::NAN));
                println!("     rising or lethal (the controller slows) {:.2} s median / {:.2} s least before the snow can trap the UGV; {} road cells marked rising under shallow snow",
                    r["caution_warning_median_s"].as_f64().unwrap_or(f64::NAN), r["caution_warning_min_s"].as_f64().unwrap_or(f64::NAN), r["false_rising_road_cells"]);
            }
        }
        EvalCmd::PlanAt { bag, at, goal, tries, time, planner_config, margin, json } => {
            let mut cfg = match planner_config {
                Some(p) => snow_common::config::load_yaml::<snow_plan_node::PlannerParams>(&p)?.planner,
                None => Default::default(),
            };
            if let Some(m) = margin {
                cfg.sample_margin_m = m;
            }
            let goal = goal.map(|g| [g[0], g[1], g[2]]);
            let r = eval_plan::run(&eval_plan::PlanAtOpts { bag: &bag, at, goal, tries, time_s: time, cfg })?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                let f = |k: &str| r[k].as_f64().map_or("-".into(), |v| format!("{v:.1}"));
                println!("found a way {} of {} times in {} s (margin {} m); median length {} m ({} m backing up), cost {}", r["found"], r["tries"], time, r["sample_margin_m"], f("length_m_median"), f("reverse_m_median"), f("cost_median"));
            }
        }
        EvalCmd::Flicker(BagWindowArgs { bag, from, to, json }) => {
            let r = eval_flicker::run(&bag, from, to)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                let f = |k: &str| r[k].as_f64().map_or("-".into(), |v| format!("{v:.0}"));
                println!(
                    "{} map updates ({} malformed dropped): lethal crossed {} times in {} cells ({} an update, at most {} in one cell); the inscribed bar {} times in {} cells ({} an update, at most {})",
                    r["updates"], r["bad_updates"], r["lethal_crossings"], r["lethal_cells"], f("lethal_crossings_per_update"), r["lethal_max_per_cell"], r["inscribed_crossings"], r["inscribed_cells"], f("inscribed_crossings_per_update"), r["inscribed_max_per_cell"]
                );
            }
        }
        EvalCmd::CrossTrack(BagWindowArgs { bag, from, to, json }) => {
            let r = eval_cross_track::run(&bag, from, to)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                let f = |v: &serde_json::Value| v.as_f64().map_or("-".into(), |x| format!("{x:.3}"));
                println!(
                    "cross-track to the global path RMS {} m, max {} m ({} samples, {} global paths); to the local trajectory in force RMS {} m, max {} m ({} samples)",
                    f(&r["global"]["rms_m"]), f(&r["global"]["max_m"]), r["global"]["n"], r["global_paths"], f(&r["local"]["rms_m"]), f(&r["local"]["max_m"]), r["local"]["n"]
                );
            }
        }
        EvalCmd::TrackAt { bag, seed, sim_config, at, from, to, step, tracker_config, out, mask_pixels, json } => {
            let scenario = match sim_config {
                Some(p) => snow_common::config::load_yaml(&p)?,
                None => snow_sim::scenario::ScenarioConfig::default(),
            };
            let params = match tracker_config {
                Some(p) => snow_common::config::load_yaml::<snow_track_node::TrackerParams>(&p)?,
                None => Default::default(),
            };
            let mut times = at;
            if let (Some(a), Some(b)) = (from, to) {
                anyhow::ensure!(step > 0.0 && b >= a, "--from/--to/--step: want --to >= --from and --step > 0");
                times.extend((0..=((b - a) / step).floor() as usize).map(|k| a + k as f64 * step));
            }
            anyhow::ensure!(!times.is_empty(), "give --at T[,T...] or --from A --to B");
            let r = eval_track_at::run(&eval_track_at::TrackAtOpts { bag: &bag, seed, scenario, times, params, out: out.as_deref(), mask_pixels })?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                let f = |v: &serde_json::Value| v.as_f64().map_or("     -".into(), |x| format!("{x:6.1}"));
                for row in r["rows"].as_array().into_iter().flatten() {
                    if let Some(e) = row.get("error") {
                        println!("{:7.1} s  {}", row["t"].as_f64().unwrap_or(f64::NAN), e);
                        continue;
                    }
                    let rec = &row["recorded"];
                    println!(
                        "{:7.1} s  true yaw {} deg  box IoU {:4.2}  pos {:4.2} m  axis off {}  front off {}  mask {:4} px ({:3.0} % high, {:3.0} % low)  | recorded: pos {:4.2} m  axis off {}  front off {}",
                        row["t"].as_f64().unwrap_or(f64::NAN), f(&row["truth"]["yaw_deg"]), row["box_iou"].as_f64().unwrap_or(0.0), row["pos_err_m"].as_f64().unwrap_or(f64::NAN),
                        f(&row["axis_err_deg"]), f(&row["front_err_deg"]), row["mask_px"].as_u64().unwrap_or(0), 100.0 * row["mask_high_frac"].as_f64().unwrap_or(0.0), 100.0 * row["mask_low_frac"].as_f64().unwrap_or(0.0),
                        rec["pos_err_m"].as_f64().unwrap_or(f64::NAN), f(&rec["axis_err_deg"]), f(&rec["front_err_deg"])
                    );
                }
                println!("axis error RMS: rendered again {} deg, recorded {} deg, over {} moments", f(&r["axis_err_rms_deg"]), f(&r["recorded_axis_err_rms_deg"]), r["moments"]);
            }
        }
        EvalCmd::Heading { bag, from, to, step, replay, tracker_config, json } => {
            anyhow::ensure!(replay || tracker_config.is_none(), "--tracker-config is for --replay");
            let replay = match (replay, tracker_config) {
                (false, _) => None,
                (true, None) => Some(Default::default()),
                (true, Some(p)) => Some(snow_common::config::load_yaml::<snow_track_node::TrackerParams>(&p)?.track),
            };
            let r = eval_heading::run(&eval_heading::HeadingOpts { bag: &bag, from, to, step: if json { 0.0 } else { step }, replay })?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                let line = |name: &str, r: &serde_json::Value| println!("{name} heading: {:.1} deg RMS, {:.1} max, turned round (> 90 deg off) for {:.1} s: {}", r["heading_rms_deg"].as_f64().unwrap_or(f64::NAN), r["heading_max_deg"].as_f64().unwrap_or(f64::NAN), r["turned_round_s"].as_f64().unwrap_or(0.0), r["turned_round_spans_s"]);
                line("tracked", &r);
                if r.get("replay").is_some() {
                    line("replayed", &r["replay"]);
                }
            }
        }
        EvalCmd::Drive { seeds: s, max_time, resolution, local, pursuit_config, planner_config, trace, json } => {
            let pursuit = match pursuit_config {
                Some(p) => snow_common::config::load_yaml::<snow_control_node::PursuitParams>(&p)?.pursuit,
                None => Default::default(),
            };
            let planner = match planner_config {
                Some(p) => snow_common::config::load_yaml::<snow_plan_node::PlannerParams>(&p)?.planner,
                None => Default::default(),
            };
            let teb = match local.as_str() {
                "teb" => Some(snow_plan::teb::TebConfig::default()),
                "none" => None,
                other => bail!("--local must be teb or none, not '{other}'"),
            };
            let o = eval_drive::DriveOpts { max_time_s: max_time, teb, teb_window_m: 12.0, planner, pursuit, cost: Default::default(), resolution, trace };
            let r = eval_drive::eval(&seeds(&s)?, &o, json)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("closed-loop drives, {} runs (planner + pure pursuit, truth pose and costmap, slip on)", r["n_runs"]);
                for run in r["runs"].as_array().unwrap() {
                    println!("  seed {:>4}: {} in {:.0} s, cross-track RMS {:.3} m max {:.3} m, {} re-plans", run["seed"], run["reason"].as_str().unwrap_or("?"),
                        run["time_s"].as_f64().unwrap_or(f64::NAN), run["cross_track_rms_m"].as_f64().unwrap_or(f64::NAN), run["cross_track_max_m"].as_f64().unwrap_or(f64::NAN), run["replans"]);
                }
                println!("reached {:.0} %, cross-track RMS {:.3} m, max {:.3} m, re-plan {} ms (median)", 100.0 * r["reached_rate"].as_f64().unwrap(),
                    r["cross_track_rms_m"].as_f64().unwrap(), r["cross_track_max_m"].as_f64().unwrap(), r["replan_ms"]);
            }
        }
    }
    Ok(())
}
