//! `snow_nav results`: the table of current results (docs/results.md), a row per goal, each
//! figure read from its run record (docs/runs/*.json, written by the commands' `--record`)
//! with the command, the commit and the date it was measured at. Nothing in the table is typed
//! by hand: a figure changes when its record does, and `--check` (a test of the suite) fails
//! where docs/results.md and the records disagree.
use anyhow::{bail, Context, Result};
use serde_json::Value;
use std::fmt::Write;
use std::path::Path;

/// One figure of a row: a JSON pointer into the record (a number, or an array: its length), the factor it is shown at, its
/// decimals and its unit.
struct Field {
    pointer: &'static str,
    scale: f64,
    decimals: usize,
    unit: &'static str,
}

const fn f(pointer: &'static str, decimals: usize, unit: &'static str) -> Field {
    Field { pointer, scale: 1.0, decimals, unit }
}

/// A fraction shown as a percentage.
const fn pct(pointer: &'static str) -> Field {
    Field { pointer, scale: 100.0, decimals: 0, unit: " %" }
}

/// A row of the table: what is measured, the record that holds it (a file of docs/runs), the
/// figures, and the goal it is held against (with "not met" or "blocked" where it is so).
struct Row {
    what: &'static str,
    record: &'static str,
    fields: &'static [Field],
    goal: &'static str,
}

/// The goals of the issues, in the order of the paper's pipeline.
const ROWS: &[Row] = &[
    Row { what: "Otsu road IoU, 300 held-out images", record: "eval_otsu.json", fields: &[f("/otsu_road_iou", 3, "")], goal: "< 0.6 (the classical method fails)" },
    Row {
        what: "Road U-Net: pixel accuracy, road IoU, 300 held-out images",
        record: "eval_seg.json",
        fields: &[f("/pixel_accuracy", 4, ""), f("/road_iou", 3, "")],
        goal: "0.98, 0.90: not met",
    },
    Row { what: "Road U-Net, ms per 320x240 frame end to end, 2 threads", record: "bench_seg_2threads.json", fields: &[f("/ms_per_frame_e2e", 1, " ms")], goal: "<= 30 ms" },
    Row { what: "... 1 thread (as mission.launch runs it)", record: "bench_seg.json", fields: &[f("/ms_per_frame_e2e", 1, " ms")], goal: "" },
    Row {
        what: "UGV detector mAP@0.5, mAP@0.5:0.95, held-out frames",
        record: "eval_track.json",
        fields: &[f("/map50", 3, ""), f("/map50_95", 3, "")],
        goal: "0.995, 0.85: the second not met",
    },
    Row {
        what: "UGV tracking with the EKF's camera pose: position in odom (bound through the EKF), yaw RMS",
        record: "eval_track.json",
        fields: &[f("/pos_rms_m", 3, " m"), f("/drive/pos_rms_bound_m", 3, " m"), f("/yaw_rms_deg", 2, " deg")],
        goal: "<= the bound (hypot(EKF horizontal RMS, 0.05) + 0.01), 3 deg",
    },
    Row {
        what: "UGV position relative to the UAV, in its levelled frame, RMS: the EKF's camera pose",
        record: "eval_track.json",
        fields: &[f("/pos_rms_uav_frame_m", 3, " m")],
        goal: "0.05 m: not met through the EKF's tilt error (docs/tracking.md)",
    },
    Row { what: "... with the true camera pose (the tracker alone)", record: "eval_track_truth.json", fields: &[f("/pos_rms_uav_frame_m", 3, " m")], goal: "0.05 m" },
    Row { what: "UGV detection + depth pose, ms per frame end to end, 2 threads", record: "bench_track_2threads.json", fields: &[f("/ms_per_frame", 1, " ms")], goal: "<= 25 ms" },
    Row { what: "... 1 thread (as mission.launch runs it)", record: "bench_track.json", fields: &[f("/ms_per_frame", 1, " ms")], goal: "" },
    Row {
        what: "Mapping with exploration: road coverage, road IoU, drift recall",
        record: "eval_map.json",
        fields: &[f("/road_coverage", 3, ""), f("/grid_road_iou", 3, ""), f("/drift_recall", 3, "")],
        goal: ">= 0.95, >= 0.90",
    },
    Row { what: "One depth frame into the map, one core", record: "bench_map.json", fields: &[f("/ms_per_frame", 1, " ms"), f("/insert_point_cloud_full_ms", 0, " ms (liboctomap's insertPointCloud)")], goal: "<= 50 ms" },
    Row {
        what: "EKF: horizontal RMS; max abs error x, y, z",
        record: "eval_ekf.json",
        fields: &[f("/rms_horizontal_m", 3, " m"), f("/max_abs_error_m/x", 2, " m"), f("/max_abs_error_m/y", 2, " m"), f("/max_abs_error_m/z", 2, " m")],
        goal: "0.25 m max: blocked, see rust_nodes/ekf/README.md",
    },
    Row {
        what: "Closed-loop drives: reached, cross-track RMS, max, re-plan median",
        record: "eval_drive.json",
        fields: &[pct("/reached_rate"), f("/cross_track_rms_m", 3, " m"), f("/cross_track_max_m", 3, " m"), f("/replan_ms", 0, " ms")],
        goal: "0.15 m, 0.4 m, 200 ms",
    },
    Row { what: "One TEB optimisation, 50 poses", record: "bench_teb.json", fields: &[f("/teb_ms", 2, " ms")], goal: "< 10 ms" },
    Row {
        what: "Whole missions, short course, camera 5 Hz: success, worlds, cross-track RMS, the UAV's stack in cores per simulated s",
        record: "batch_short_1-20.json",
        fields: &[pct("/success_rate"), f("/n_runs", 0, " worlds"), f("/cross_track_rms_m", 3, " m"), f("/uav_stack_cores_per_sim_s", 2, "")],
        goal: ">= 95 %; 0.6 cores at 10 Hz: not met",
    },
    Row {
        what: "Whole missions on two hosts, the radio at 5 % loss, 50 +- 20 ms, 250 kB/s: success, worlds, cross-track RMS, control latency p99 (the local trajectory) in the worst run, the global path's",
        record: "batch_short_two_hosts_b54ab28_330-349.json",
        fields: &[pct("/success_rate"), f("/n_runs", 0, " worlds"), f("/cross_track_rms_m", 3, " m"), f("/control_latency_p99_ms_max", 0, " ms"), f("/path_latency_p99_ms_max", 0, " ms")],
        goal: ">= 95 %; within 1.1x one host's; <= 150 ms",
    },
    Row { what: "... the same worlds on one host", record: "batch_short_one_host_b54ab28_330-349.json", fields: &[pct("/success_rate"), f("/n_runs", 0, " worlds"), f("/cross_track_rms_m", 3, " m")], goal: "" },
    Row {
        what: "A stranger on the radio without the credentials: the robots' ports reached, trajectories that reached the UGV, metres it was commanded",
        record: "link_rogue.json",
        fields: &[f("/ros_ports_reached", 0, ""), f("/rogue_messages_accepted", 0, ""), f("/ugv_moved_m", 1, " m")],
        goal: "0, 0, 0 m",
    },
    Row {
        what: "The link's processes, CPU ms per message sent, bytes per sim s on the wire: both link_bridges (two hosts, the radio as above)",
        record: "bench_link_two_hosts.json",
        fields: &[f("/link_cost/cpu_ms_per_msg", 3, " ms"), f("/link_cost/wire_bytes_per_sim_s", 0, " B/s")],
        goal: "",
    },
    Row { what: "... link_node (one host, the same worlds)", record: "bench_link_one_host.json", fields: &[f("/link_cost/cpu_ms_per_msg", 3, " ms"), f("/link_cost/wire_bytes_per_sim_s", 0, " B/s")], goal: "" },
    Row {
        what: "The radio link's bytes saved against streaming full grids (the batch's first world)",
        record: "batch_short_1-20.json",
        fields: &[pct("/runs/0/link/saving")],
        goal: "",
    },
];

/// The figures of `row` in `rec`, or what is missing.
fn figures(row: &Row, rec: &Value) -> Result<String> {
    let mut out = Vec::new();
    for fld in row.fields {
        // an array counts as its length (the ports a rogue reached, say)
        let v = rec.pointer(fld.pointer).and_then(|v| v.as_f64().or_else(|| v.as_array().map(|a| a.len() as f64))).with_context(|| format!("{} has no number at {}", row.record, fld.pointer))?;
        out.push(format!("{:.*}{}", fld.decimals, v * fld.scale, fld.unit));
    }
    Ok(out.join(", "))
}

/// A table cell: pipes and line breaks would end it.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The table of the records in `runs`, a row per goal (Markdown); each record linked as
/// `links` + its file name.
pub fn table(runs: &Path, links: &str) -> Result<String> {
    let mut md = String::from("| what | figure | goal | command | commit | date | record |\n|---|---|---|---|---|---|---|\n");
    for row in ROWS {
        let path = runs.join(row.record);
        let rec: Value = serde_json::from_str(&std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?).with_context(|| format!("{} is not JSON", path.display()))?;
        let meta = &rec["record"];
        let text = |k: &str| meta[k].as_str().unwrap_or("").to_string();
        let command = text("command");
        // the command as a user types it: the binary by its name
        let command = command.split_once(' ').map_or(command.clone(), |(bin, rest)| if bin.ends_with("snow_nav") { format!("snow_nav {rest}") } else { command.clone() });
        let date = text("date").split('T').next().unwrap_or("").to_string();
        let _ = writeln!(
            md,
            "| {} | {} | {} | `{}` | {} | {} | [{}]({links}{}) |",
            cell(row.what),
            cell(&figures(row, &rec)?),
            cell(row.goal),
            cell(&command),
            cell(&text("commit")),
            date,
            row.record,
            row.record
        );
    }
    Ok(md)
}

/// The README's block between these markers is the table too (its links from the top).
const README_BEGIN: &str = "<!-- snow_nav results: begin -->\n";
const README_END: &str = "<!-- snow_nav results: end -->";

/// docs/results.md as the records in `runs` give it.
pub fn render(runs: &Path) -> Result<String> {
    Ok(format!(
        "# Current results\n\n\
         Generated by `snow_nav results` from the run records in [runs/](runs/) (each written by the\n\
         command shown, with `--record`); do not edit by hand. Held-out seeds only: seeds from 10000\n\
         for images, worlds no tuning used for missions.\n\n{}",
        table(runs, "runs/")?
    ))
}

/// `readme` with its results block replaced by the table (links to docs/runs/).
pub fn readme_with_table(readme: &str, runs: &Path) -> Result<String> {
    let (Some(a), Some(b)) = (readme.find(README_BEGIN), readme.find(README_END)) else {
        bail!("the README has no block between '{}' and '{}'", README_BEGIN.trim(), README_END);
    };
    anyhow::ensure!(a < b, "the README's results markers are out of order");
    Ok(format!("{}{}{}", &readme[..a + README_BEGIN.len()], table(runs, "docs/runs/")?, &readme[b..]))
}

/// Write `out` and the README's block (`readme`) from the records in `runs`, or with `check`
/// fail where either differs.
pub fn write(runs: &Path, out: &Path, readme: &Path, check: bool) -> Result<()> {
    let md = render(runs)?;
    let have_readme = std::fs::read_to_string(readme).with_context(|| format!("reading {}", readme.display()))?;
    let new_readme = readme_with_table(&have_readme, runs)?;
    if check {
        let have = std::fs::read_to_string(out).with_context(|| format!("reading {}", out.display()))?;
        if have != md || have_readme != new_readme {
            bail!("{} or {} is stale against the records in {}: run `snow_nav results`", out.display(), readme.display(), runs.display());
        }
        eprintln!("[results] {} and {} are current", out.display(), readme.display());
    } else {
        std::fs::write(out, md).with_context(|| format!("writing {}", out.display()))?;
        std::fs::write(readme, new_readme).with_context(|| format!("writing {}", readme.display()))?;
        eprintln!("[results] {}, {}", out.display(), readme.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    #[test]
    fn docs_results_md_is_what_the_run_records_give() {
        let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs");
        super::write(&docs.join("runs"), &docs.join("results.md"), &docs.join("../README.md"), true).unwrap();
    }

    #[test]
    fn a_row_reads_its_figures_and_says_what_is_missing() {
        let row = &super::ROWS[1];
        let rec = serde_json::json!({"pixel_accuracy": 0.97571, "road_iou": 0.8304});
        assert_eq!(super::figures(row, &rec).unwrap(), "0.9757, 0.830");
        let err = super::figures(row, &serde_json::json!({"road_iou": 0.8})).unwrap_err().to_string();
        assert!(err.contains("/pixel_accuracy"), "{err}");
        // an array: its length
        let rogue = super::ROWS.iter().find(|r| r.record == "link_rogue.json").unwrap();
        let rec = serde_json::json!({"ros_ports_reached": ["10.79.1.2:11311"], "rogue_messages_accepted": 0, "ugv_moved_m": 0.04});
        assert_eq!(super::figures(rogue, &rec).unwrap(), "1, 0, 0.0 m");
        assert_eq!(super::cell("a | b\nc"), "a \\| b c");
        assert!(super::readme_with_table("no markers", Path::new("/nonexistent")).is_err());
    }
}
