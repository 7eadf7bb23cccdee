//! `snow_nav batch`: many missions, a report each, and the aggregate (JSON and batch.md).
use super::*;
use super::report::f;

/// Whether a batch keeps a run's bag: a failed run's always, a successful run's when its tracked
/// heading was off by more than `heading_over_deg` at its worst.
pub(super) fn keeps_bag(r: &Value, heading_over_deg: Option<f64>) -> bool {
    r["success"].as_bool() != Some(true) || heading_over_deg.is_some_and(|d| r["track_yaw_max_deg"].as_f64().is_some_and(|m| m > d))
}

/// Many missions: one report each under out/seed_N, and the aggregate. A successful run's bag
/// is deleted unless its tracked heading was off by more than `keep_heading_over_deg` at worst.
pub fn batch(seeds: &[u64], base: &MissionOpts, keep_heading_over_deg: Option<f64>, quiet: bool) -> Result<Value> {
    let mut runs = Vec::new();
    for (i, &s) in seeds.iter().enumerate() {
        // base.keep_bag: the bags of failed runs are kept to look into (a run's reasons are in
        // its bag alone); a successful run's is dropped
        let o = MissionOpts { seed: s, out: base.out.join(format!("seed_{s}")), quiet, ..base.clone() };
        if !quiet {
            eprintln!("[batch] mission {}/{}: seed {s}", i + 1, seeds.len());
        }
        let mut r = match run(&o) {
            Ok(r) => r,
            Err(e) => json!({"seed": s, "success": false, "error": format!("{e:#}")}),
        };
        if !keeps_bag(&r, keep_heading_over_deg) {
            if let Some(b) = r["bag"].as_str() {
                let _ = std::fs::remove_file(b);
                r["bag"] = Value::Null;
                std::fs::write(o.out.join("report.json"), serde_json::to_string_pretty(&r)?)?;
            }
        }
        if !quiet {
            let died: Vec<&str> = r["died"].as_array().map(|d| d.iter().filter_map(|x| x["node"].as_str()).collect()).unwrap_or_default();
            let why = r["error"].as_str().map(|e| format!(": {e}")).unwrap_or_else(|| if died.is_empty() { String::new() } else { format!(": died: {}", died.join(", ")) });
            eprintln!("[batch] seed {s}: {}{why}", if r["success"].as_bool() == Some(true) { "success" } else { "FAILED" });
        }
        runs.push(r);
    }
    let n = runs.len().max(1) as f64;
    let ok = runs.iter().filter(|r| r["success"].as_bool() == Some(true)).count();
    // pooled RMS over runs (weighted by samples), worst max
    let pooled = |k: &str| {
        let (mut s, mut c) = (0.0, 0.0);
        for r in &runs {
            if let (Some(rms), Some(n)) = (r[k]["rms_m"].as_f64(), r[k]["n"].as_f64()) {
                s += rms * rms * n;
                c += n;
            }
        }
        if c > 0.0 { json!((s / c).sqrt()) } else { Value::Null }
    };
    let worst = |k: &str| runs.iter().filter_map(|r| r[k]["max_m"].as_f64()).fold(None, |a: Option<f64>, x| Some(a.map_or(x, |a| a.max(x))));
    let mut cpu: BTreeMap<String, (f64, usize)> = BTreeMap::new();
    for r in &runs {
        if let Some(c) = r["cpu_cores"].as_object() {
            for (k, v) in c {
                let e = cpu.entry(k.clone()).or_default();
                e.0 += v.as_f64().unwrap_or(0.0);
                e.1 += 1;
            }
        }
    }
    let cpu: serde_json::Map<String, Value> = cpu.into_iter().map(|(k, (s, c))| (k, json!(((s / c as f64) * 1000.0).round() / 1000.0))).collect();
    let mut r = json!({
        "seeds": format!("{}..{}", seeds.first().unwrap_or(&0), seeds.last().map_or(0, |s| s + 1)),
        "n_runs": runs.len(),
        "success_rate": ok as f64 / n,
        "cross_track_rms_m": pooled("cross_track"), "cross_track_max_m": worst("cross_track"),
        "cross_track_local_rms_m": pooled("cross_track_local"), "cross_track_local_max_m": worst("cross_track_local"),
        "ekf_rms_m": pooled("ekf"), "ekf_max_m": worst("ekf"),
        "track_rms_m": pooled("track"), "track_max_m": worst("track"),
        "replans": runs.iter().filter_map(|r| r["replans"].as_f64()).sum::<f64>() / n,
        "direction_changes": runs.iter().filter_map(|r| r["direction_changes"].as_f64()).sum::<f64>() / n,
        // standing away from the goal with a plan in force (mission report's stalled_s)
        "stalled_s": runs.iter().filter_map(|r| r["stalled_s"].as_f64()).sum::<f64>() / n,
        // the tracked heading turned round (> 90 deg off the truth): the worst run's total and
        // longest spell
        "heading_flipped_s_max": runs.iter().filter_map(|r| r["heading_flipped_s"].as_f64()).reduce(f64::max),
        "heading_flipped_longest_s": runs.iter().filter_map(|r| r["heading_flipped_longest_s"].as_f64()).reduce(f64::max),
        "heading_flipped_runs": runs.iter().filter(|r| r["heading_flipped_s"].as_f64().is_some_and(|s| s > 0.0)).count(),
        "stalled_runs": runs.iter().filter(|r| r["stalled_s"].as_f64().is_some_and(|s| s > 0.0)).count(),
        "cpu_cores": cpu,
        "nodes": mean_node_costs(&runs),
        "uav_stack_cores_per_sim_s": mean_of(&runs, |r| r["uav_stack_cores_per_sim_s"].as_f64()),
        "real_time_factor": mean_of(&runs, |r| r["real_time_factor"].as_f64()),
        "real_time_factor_min": runs.iter().filter_map(|r| r["real_time_factor"].as_f64()).reduce(f64::min),
        // the link's processes (mission report's link_cost), means of the runs
        "link_cost": {
            "cpu_ms_per_msg": mean_of(&runs, |r| r["link_cost"]["cpu_ms_per_msg"].as_f64()),
            "cpu_cores_per_sim_s": mean_of(&runs, |r| r["link_cost"]["cpu_cores_per_sim_s"].as_f64()),
            "wire_bytes_per_sim_s": mean_of(&runs, |r| r["link_cost"]["wire_bytes_per_sim_s"].as_f64()),
        },
        "runs": runs,
    });
    // two hosts: the control latency's worst run and median run, the wire's mean
    let two_hosts = runs.iter().any(|x| x["two_hosts"].as_bool() == Some(true));
    r["two_hosts"] = json!(two_hosts);
    if two_hosts {
        for key in ["control_latency_p99_ms", "trajectory_latency_p99_ms", "path_latency_p99_ms"] {
            let mut p99: Vec<f64> = runs.iter().filter_map(|x| x[key].as_f64()).collect();
            p99.sort_by(f64::total_cmp);
            r[format!("{key}_max")] = json!(p99.last());
            r[format!("{key}_median")] = json!(p99.get(p99.len() / 2));
        }
        r["control_latency_p50_ms_mean"] = json!(mean_of(&runs, |x| x["control_latency_p50_ms"].as_f64()));
        r["wire_bytes_per_s"] = json!(mean_of(&runs, |x| x["wire_bytes_per_s"].as_f64()));
        r["radio"] = runs.iter().find_map(|x| x.get("radio").cloned()).unwrap_or(Value::Null);
    }
    std::fs::create_dir_all(&base.out)?;
    std::fs::write(base.out.join("batch.json"), serde_json::to_string_pretty(&r)?)?;
    let mut md = format!(
        "# snow_nav batch: seeds {}\n\nsuccess rate {:.2} ({ok}/{}); cross-track RMS {} m, max {} m (to the local trajectory RMS {} m); EKF RMS {} m; tracking RMS {} m; re-plans per run {:.1}; changes of driving direction per run {:.1}; stalled {:.1} s per run ({} runs); tracked heading turned round in {} runs, longest spell {} s.\n\n| seed | success | final dist (m) | time (s) | cross-track RMS / max (m) | EKF RMS (m) | track RMS (m) | track heading RMS / max (deg) | heading turned round total / longest (s) | replans | direction changes | stalled (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        r["seeds"].as_str().unwrap_or(""), r["success_rate"].as_f64().unwrap_or(0.0), runs.len(), f(&r["cross_track_rms_m"], 3), f(&r["cross_track_max_m"], 3),
        f(&r["cross_track_local_rms_m"], 3), f(&r["ekf_rms_m"], 3), f(&r["track_rms_m"], 3), r["replans"].as_f64().unwrap_or(0.0), r["direction_changes"].as_f64().unwrap_or(0.0),
        r["stalled_s"].as_f64().unwrap_or(0.0), r["stalled_runs"], r["heading_flipped_runs"], f(&r["heading_flipped_longest_s"], 1)
    );
    for x in &runs {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} / {} | {} | {} | {} / {} | {} / {} | {} | {} | {} |\n",
            x["seed"], x["success"], f(&x["final_distance_m"], 2), f(&x["sim_time_s"], 0), f(&x["cross_track_rms_m"], 3), f(&x["cross_track_max_m"], 3),
            f(&x["ekf_rms_m"], 3), f(&x["track_rms_m"], 3), f(&x["track_yaw_rms_deg"], 1), f(&x["track_yaw_max_deg"], 1), f(&x["heading_flipped_s"], 1), f(&x["heading_flipped_longest_s"], 1), x["replans"], x["direction_changes"], f(&x["stalled_s"], 1)
        ));
    }
    if two_hosts {
        md.push_str(&format!(
            "\nTwo hosts, radio {}: control latency p99 {} ms at worst, {} ms in the median run, p50 {} ms (mean of the runs); the global path's p99 {} ms at worst; {} bytes per second on the wire.\n\n",
            r["radio"], f(&r["control_latency_p99_ms_max"], 0), f(&r["control_latency_p99_ms_median"], 0), f(&r["control_latency_p50_ms_mean"], 0), f(&r["path_latency_p99_ms_max"], 0), f(&r["wire_bytes_per_s"], 0)
        ));
    }
    md.push_str(&format!(
        "\nThe link ({}): {} CPU ms per message sent, {} cores per simulated second, {} bytes per simulated second on the wire (means of the runs).\n",
        if two_hosts { "both link_bridges" } else { "link_node" },
        f(&r["link_cost"]["cpu_ms_per_msg"], 3), f(&r["link_cost"]["cpu_cores_per_sim_s"], 4), f(&r["link_cost"]["wire_bytes_per_sim_s"], 0)
    ));
    md.push_str(&format!(
        "\nReal-time factor {} mean (min {}); the UAV's stack {} cores per simulated second (mean of the runs). By node (means of the runs):\n\n| process | CPU per sim s | processed | CPU ms per message | bench CPU ms | ratio |\n|---|---|---|---|---|---|\n",
        f(&r["real_time_factor"], 2), f(&r["real_time_factor_min"], 2), f(&r["uav_stack_cores_per_sim_s"], 3)
    ));
    for (k, x) in r["nodes"].as_object().into_iter().flatten() {
        md.push_str(&format!("| {k} | {} | {} | {} | {} | {} |\n", f(&x["cpu_cores_per_sim_s"], 3), f(&x["work_processed"], 0), f(&x["work_cpu_ms_per_message"], 1), f(&x["bench_cpu_ms_per_message"], 1), f(&x["cpu_vs_bench"], 2)));
    }
    std::fs::write(base.out.join("batch.md"), md)?;
    let _ = std::io::stderr().flush();
    Ok(r)
}
