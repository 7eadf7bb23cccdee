//! The whole system end to end: `snow_nav mission` runs launch/mission.launch (simulator, EKF,
//! U-Net, mapper + explorer, tracker, planner, TEB, mission_node, link, pure pursuit) under a
//! private roscore on a short course (config/sim_short_mission.yaml: about 35 m of road, a
//! drift forming on it), and its report is checked against ground truth. The second test
//! adds faults: a GPS outage, the link down for 6 s and the tracker killed while the UGV drives.
//! The third runs the short course on two hosts (`--two-hosts`: the UAV's and the UGV's halves
//! with a master each, link_bridge on Zenoh through a lossy radio).
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// One mission at a time: each needs the machine's 2 cores to run at real time.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// One mission of at most `duration` sim seconds, `extra` arguments added.
fn mission(name: &str, duration: &str, extra: &[&str]) -> (Value, PathBuf) {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let out = std::env::temp_dir().join(format!("snow_nav_test_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let mut args: Vec<String> = ["mission", "--seed", "3", "--duration", duration, "--json", "--drop-bag"].iter().map(|s| s.to_string()).collect();
    args.push("--out".into());
    args.push(out.display().to_string());
    args.extend(extra.iter().map(|s| s.to_string()));
    let o = Command::new(env!("CARGO_BIN_EXE_snow_nav")).args(&args).current_dir(root()).output().expect("snow_nav runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut shown = r.clone();
    shown.as_object_mut().unwrap().remove("phases");
    eprintln!("{}", serde_json::to_string_pretty(&shown).unwrap());
    // nothing panicked, whatever happened
    let log = std::fs::read_to_string(out.join("roslaunch.log")).unwrap() + &std::fs::read_to_string(out.join("roslaunch.err")).unwrap_or_default();
    assert!(!log.contains("panicked"), "a node panicked: see {}", out.display());
    for f in ["report.json", "report.md", "map.png", "errors.png", "link.png"] {
        assert!(out.join(f).exists(), "{f} written");
    }
    (r, out)
}

fn num(r: &Value, k: &str) -> f64 {
    r[k].as_f64().unwrap_or_else(|| panic!("{k} missing: {}", r[k]))
}

#[test]
fn a_short_mission_runs_end_to_end_on_the_road() {
    let cfg = root().join("config/sim_short_mission.yaml");
    let (r, out) = mission("short", "250", &["--arg", &format!("sim_config:={}", cfg.display())]);
    // Success (at the goal within 1 m, no collision, not stuck) is asserted: this world reached
    // the goal in every short-course batch run of the last seven (docs/runs/batch_short_*), on
    // 2 cores at real time as CI runs it, with --duration 250 as here. A run is not repeatable
    // to the message, so this is a measured rate, not a certainty: a failure here is a run to
    // look at (the report's path is printed), not noise to re-run.
    eprintln!("success {}, final distance {} m, cross-track {} / {} m ({})", r["success"], r["final_distance_m"], r["cross_track_rms_m"], r["cross_track_max_m"], out.display());
    assert_eq!(r["success"], true, "the UGV did not reach the goal: final distance {} m, stuck {}, collided {} ({})", r["final_distance_m"], r["stuck_at_end"], r["collided"], out.display());
    // on the road: this world's batch runs 0.51 m RMS / 1.61 m max at most, all worlds of a
    // 36-run batch 0.69 / 2.69 m at most (docs/runs/batch_short_*)
    assert!(num(&r, "cross_track_rms_m") < 0.8, "cross-track RMS {}", r["cross_track_rms_m"]);
    assert!(num(&r, "cross_track_max_m") < 3.5, "cross-track max {}", r["cross_track_max_m"]);
    // the controller follows what it is given: the UGV to the local trajectory in force was
    // 0.085-0.251 m RMS in 40 short-course batch runs (docs/runs/batch_short_*), 0.112-0.225 in
    // 8 runs of this world with two busy loops beside it; 0.5 is the UGV rocking to and fro at
    // cusps (the failure `direction_changes` counts)
    assert!(num(&r, "cross_track_local_rms_m") < 0.5, "cross-track to the local trajectory RMS {}", r["cross_track_local_rms_m"]);
    let phases: Vec<&str> = r["phases"].as_array().unwrap().iter().map(|p| p["phase"].as_str().unwrap()).collect();
    assert_eq!(phases[..3], ["explore", "return", "escort"], "the UAV explored, came back and escorted");
    assert!(num(&r, "path_length_m") > 5.0, "the UGV drove off towards the goal");
    assert_eq!(r["collided"], false);
    // no node of the stack subscribed to ground truth; the master was asked (the recorder's
    // subscriptions to /sim/ topics show that its answer was read)
    assert_eq!(r["sim_topic_readers"], serde_json::json!([]), "nodes reading /sim/ topics");
    assert!(num(&r, "sim_subscription_checks") >= 1.0 && num(&r, "sim_topics_recorded") >= 3.0, "checks {}, /sim/ topics recorded {}", r["sim_subscription_checks"], r["sim_topics_recorded"]);
    assert!(num(&r, "ekf_rms_m") < 0.6, "EKF RMS {}", r["ekf_rms_m"]);
    assert!(num(&r, "track_rms_m") < 0.6, "track RMS {}", r["track_rms_m"]);
    assert!(num(&r, "seg_road_iou") > 0.6, "U-Net IoU {}", r["seg_road_iou"]);
    // the link carried map updates, not full grids: far fewer bytes than streaming them
    assert!(r["link"]["saving"].as_f64().unwrap() > 0.5, "link {}", r["link"]);
    assert!(r["link_cost"]["processes"] == serde_json::json!(["link"]) && num(&r["link_cost"], "cpu_ms_per_msg") > 0.0, "link cost {}", r["link_cost"]);
    assert!(r["cpu_cores"]["segmentation"].as_f64().unwrap() > 0.05, "CPU per node measured: {}", r["cpu_cores"]);
    // the nodes' work read back from /diagnostics, and the simulator's pace
    for n in ["segmentation", "tracker", "mapper", "ekf"] {
        let w = &r["nodes"][n];
        assert!(w["work_processed"].as_u64().unwrap_or(0) > 0 && w["work_cpu_ms_per_message"].as_f64().is_some_and(|x| x > 0.0), "{n}: {w}");
    }
    assert!(num(&r, "real_time_factor") > 0.3 && num(&r, "uav_stack_cores_per_sim_s") > 0.1, "pace {} , UAV stack {}", r["real_time_factor"], r["uav_stack_cores_per_sim_s"]);
    // graph.dot (what `snow_nav graph` draws): every node of mission.launch, the costmap from
    // the mapper to the planner, the recorder and the ground truth left out, and the TF tree
    let dot = std::fs::read_to_string(out.join("graph.dot")).unwrap();
    for n in ["snow_sim", "ekf", "segmentation", "tracker", "mapper", "explorer", "planner", "teb", "mission", "link", "pure_pursuit"] {
        assert!(dot.contains(&format!("\"n:/{n}\" [")), "graph.dot has no node {n}");
    }
    assert!(dot.contains("\"n:/mapper\" -> \"t:/map/costmap\"") && dot.contains("\"t:/map/costmap\" -> \"n:/planner\""), "graph.dot: the costmap's edges");
    assert!(!dot.contains("record_sim") && !dot.contains("t:/sim/"), "graph.dot shows the recorder or the ground truth");
    assert!(dot.contains("\"f:odom\" -> \"f:uav/base_link\""), "graph.dot: the TF tree");
}

#[test]
fn gps_outage_link_loss_and_a_killed_tracker_stop_the_ugv_safely() {
    let cfg = root().join("config/sim_short_mission_faults.yaml");
    // the UGV drives from about 25 s of sim time (at the goal by about 70 s): the link
    // goes down at 40 s for 6 s, the tracker is killed (and respawned by roslaunch) at 50 s of
    // wall time
    // 80 s of sim time: 30 s on after the tracker is killed (what happens after is not asserted)
    let (r, out) = mission("faults", "80", &["--arg", &format!("sim_config:={}", cfg.display()), "--link-outage", "40:6", "--kill", "tracker@50"]);
    assert!(r["killed"].as_array().is_some_and(|k| !k.is_empty()), "the tracker was killed");
    let log = std::fs::read_to_string(out.join("roslaunch.log")).unwrap();
    assert!(log.contains("[tracker-") && log.matches("process[tracker").count() >= 2, "roslaunch respawned the tracker");
    // the tracked odometry resumes within 2 s of the kill (the longest gap in it while the UGV
    // drives: 0.44 s measured on this run, 0.2 s between frames without a fault)
    let gap = num(&r, "ugv_odometry_max_gap_s");
    assert!(gap < 2.0, "the tracked odometry stopped for {gap:.2} s");
    assert!(r["link_down_samples"].as_u64().unwrap() >= 2, "the link was down (samples from 2 s into the outage)");
    let v = num(&r, "speed_while_link_down_max");
    assert!(v < 0.15, "the UGV stopped while the link was down: {v} m/s");
    if let Some(v) = r["speed_while_untracked_max"].as_f64() {
        assert!(v < 0.15, "the UGV stopped while it was not tracked: {v} m/s");
    }
    // and the mission went on after the faults (reaching the goal after them is reported, not
    // asserted: those runs are not measured in batches)
    eprintln!("success {}, final distance {} m ({})", r["success"], r["final_distance_m"], out.display());
    assert!(num(&r, "path_length_m") > 5.0, "the UGV drove");
    assert_eq!(r["collided"], false);
}

#[test]
fn a_short_mission_on_two_hosts_through_a_lossy_radio() {
    // the UAV's and the UGV's halves on hosts of their own (network namespaces, a roscore each),
    // joined by Zenoh through the radio's relay at the settings issue 35 measures
    let cfg = root().join("config/sim_short_mission.yaml");
    let radio = ["--two-hosts", "--loss", "0.05", "--latency-ms", "50", "--jitter-ms", "20", "--bandwidth-kbps", "2000"];
    let (r, out) = mission("two_hosts", "250", &[&["--arg", &format!("sim_config:={}", cfg.display())][..], &radio[..]].concat());
    eprintln!("success {}, cross-track {} m, control latency p50 {} p99 {} ms ({})", r["success"], r["cross_track_rms_m"], r["control_latency_p50_ms"], r["control_latency_p99_ms"], out.display());
    assert_eq!(r["two_hosts"], true);
    // as the one-host test: this world reached the goal in each two-host run so far
    assert_eq!(r["success"], true, "the UGV did not reach the goal: final distance {} m ({})", r["final_distance_m"], out.display());
    assert!(num(&r, "cross_track_rms_m") < 0.8 && num(&r, "cross_track_max_m") < 3.5, "cross-track {} / {}", r["cross_track_rms_m"], r["cross_track_max_m"]);
    assert_eq!(r["collided"], false);
    // the link: control crossed (the UGV's bridge counted it), nothing malformed, the relay
    // lost segments (the radio's faults were there) and the wire stayed under the cap
    let rx = &r["link_received"];
    assert!(rx["msgs"][0].as_u64().unwrap_or(0) > 300, "control messages received: {rx}");
    assert_eq!(rx["malformed_msgs"], 0, "{rx}");
    let radio = &r["radio"];
    assert!(radio["lost_segments"][0].as_u64().unwrap_or(0) + radio["udp_lost_datagrams"][0].as_u64().unwrap_or(0) > 10, "{radio}");
    let wire = num(&r, "wire_bytes_per_s");
    assert!(wire > 1000.0 && wire < 250e3, "{wire} B/s on the wire");
    // 50 ms each way, +- 20: the median command crosses in under 100 ms
    assert!(num(&r, "control_latency_p50_ms") < 100.0, "control latency p50 {}", r["control_latency_p50_ms"]);
    // the controller follows TEB's trajectory: its latency is the control latency, on the fast
    // lane under the 150 ms asked of it (84 ms measured on this world)
    assert_eq!(r["control_latency_p99_ms"], r["trajectory_latency_p99_ms"]);
    assert!(num(&r, "trajectory_latency_p99_ms") < 150.0, "trajectory latency p99 {}", r["trajectory_latency_p99_ms"]);
    // both bridges' CPU counted, the UGV's under its host's name
    let cost = &r["link_cost"];
    assert_eq!(cost["processes"], serde_json::json!(["link_bridge", "ugv/link_bridge"]), "{cost}");
    assert!(num(cost, "cpu_ms_per_msg") > 0.0 && num(cost, "wire_bytes_per_sim_s") > 1000.0, "{cost}");
    assert!(r["nodes"]["ugv/pure_pursuit"]["cpu_cores_per_sim_s"].as_f64().is_some_and(|c| c > 0.0), "{}", r["nodes"]);
}

/// PIDs of processes whose environment says `ROS_HOME=<ros_home>`: those of one run.
fn processes_with_ros_home(ros_home: &Path) -> Vec<String> {
    let want = format!("ROS_HOME={}", ros_home.display()).into_bytes();
    std::fs::read_dir("/proc")
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().to_str().map(String::from))
        .filter(|p| p.parse::<u32>().is_ok())
        .filter(|p| std::fs::read(format!("/proc/{p}/environ")).is_ok_and(|env| env.split(|&b| b == 0).any(|v| v == want.as_slice())))
        .map(|p| {
            let cmd = std::fs::read(format!("/proc/{p}/cmdline")).unwrap_or_default();
            format!("{p} {}", String::from_utf8_lossy(&cmd).replace('\0', " "))
        })
        .collect()
}

#[test]
fn a_mission_stopped_by_sigterm_leaves_no_process_of_its_run() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let out = std::env::temp_dir().join(format!("snow_nav_test_sigterm_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let out = out.canonicalize().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_snow_nav"))
        .args(["mission", "--seed", "3", "--duration", "120", "--out", &out.display().to_string()])
        .current_dir(root())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("snow_nav runs");
    // mid-mission: every node up (pure_pursuit is the launch's last)
    let t0 = std::time::Instant::now();
    while !std::fs::read_to_string(out.join("roslaunch.log")).unwrap_or_default().contains("process[pure_pursuit") {
        assert!(t0.elapsed().as_secs() < 90, "the mission did not start");
        std::thread::sleep(std::time::Duration::from_millis(500));
    }
    std::thread::sleep(std::time::Duration::from_secs(10));
    let ros_home = out.join("ros");
    assert!(processes_with_ros_home(&ros_home).len() >= 10, "the run's processes are found by their ROS_HOME");
    Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    let t1 = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(t1.elapsed().as_secs() < 30, "snow_nav did not exit within 30 s of SIGTERM");
        std::thread::sleep(std::time::Duration::from_millis(200));
    };
    eprintln!("snow_nav exited {:.1} s after SIGTERM ({status})", t1.elapsed().as_secs_f64());
    assert!(!status.success(), "a stopped mission is not a success");
    std::thread::sleep(std::time::Duration::from_secs(5));
    let left = processes_with_ros_home(&ros_home);
    assert!(left.is_empty(), "left running 5 s after the CLI exited:\n{}", left.join("\n"));
    let _ = std::fs::remove_dir_all(&out);
}
