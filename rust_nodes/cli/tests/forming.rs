//! `snow_nav eval forming` on one world: the mapper (true camera pose and road mask, to keep it
//! quick) under a hovering UAV while a drift forms on the road. By height alone the costmap
//! turns lethal after the truth does; the rise rule (on by default) turns it lethal earlier.
use serde_json::Value;
use std::process::Command;

fn forming(extra: &[&str]) -> Value {
    forming_with("truth", extra)
}

fn forming_with(camera_pose: &str, extra: &[&str]) -> Value {
    let mut args = vec!["eval", "forming", "--seeds", "3..4", "--mask", "truth", "--camera-pose", camera_pose, "--json"];
    args.extend_from_slice(extra);
    let o = Command::new(env!("CARGO_BIN_EXE_snow_nav")).args(&args).output().expect("snow_nav runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn the_costmap_marks_a_forming_drift_and_the_rise_rule_marks_it_sooner() {
    let cfg = std::env::temp_dir().join(format!("snow_nav_forming_{}.yaml", std::process::id()));
    std::fs::write(&cfg, "mapper:\n  cost:\n    rise_lethal_m: 0.0\n").unwrap();
    let base = forming(&["--config", cfg.to_str().unwrap()]);
    let _ = std::fs::remove_file(&cfg);
    let run = &base["runs"][0];
    assert!(run["road_cells"].as_u64().unwrap() > 50, "{run}");
    assert!(run["missed_cells"].as_u64().unwrap() * 10 < run["road_cells"].as_u64().unwrap(), "nearly every cell turns lethal: {run}");
    let first = run["first_delay_s"].as_f64().unwrap();
    assert!((0.0..3.0).contains(&first), "by height, lethal after the truth and within 3 s: {first}");
    // the default: the rise rule on (config/mapper.yaml)
    let rise = forming(&[]);
    let (w0, w1) = (base["warning_median_s"].as_f64().unwrap(), rise["warning_median_s"].as_f64().unwrap());
    assert!(w1 > w0 + 0.5, "the rise rule warns earlier: {w1} s vs {w0} s before the snow can trap the UGV");
    assert!(rise["runs"][0]["first_delay_s"].as_f64().unwrap() < 0.0, "lethal before the truth is at the lethal height");
}

#[test]
fn watching_only_under_the_camera_keeps_the_rise_rules_false_alarms_down() {
    // the UAV flying along the road as it does escorting: with the whole view watched, cells
    // at its edges, first seen far and obliquely, "rise" as the camera comes over them (with
    // the EKF's camera pose: its attitude error is what lifts them; with the true pose none do)
    let cfg = std::env::temp_dir().join(format!("snow_nav_forming_whole_{}.yaml", std::process::id()));
    std::fs::write(&cfg, "mapper:\n  cost:\n    rise_range_m: 0.0\n").unwrap();
    let whole = forming_with("ekf", &["--escort-speed", "1.2", "--config", cfg.to_str().unwrap()]);
    let _ = std::fs::remove_file(&cfg);
    let shipped = forming_with("ekf", &["--escort-speed", "1.2"]);
    let (w, s) = (whole["false_lethal_road_cells"].as_u64().unwrap(), shipped["false_lethal_road_cells"].as_u64().unwrap());
    assert!(w >= 3 * s + 20, "false lethal road cells: {s} watching 10 m, {w} the whole view");
    assert!(shipped["warning_median_s"].as_f64().unwrap() > 0.0, "and the drift still lethal before it can trap the UGV: {shipped}");
}
