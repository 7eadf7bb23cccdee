//! `snow_nav mission` and `snow_nav batch`: run launch/mission.launch under a private roscore,
//! record it, sample each node's CPU, and write the mission report (JSON, Markdown, PNG plots)
//! from the bag, against the simulator's ground truth.
use anyhow::{bail, Context, Result};
use serde_json::{json, Value};
use snow_msgs::bag::{read_messages, BagMessage};
use snow_msgs::grid::{path_poses, GridMirror};
use snow_msgs::msg::geometry_msgs::{PoseStamped, Twist};
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry, Path as PathMsg};
use snow_msgs::msg::sensor_msgs::Image;
use snow_msgs::msg::snow_nav_msgs::{DriftArray, LinkStats, MapUpdate, UgvStatus};
use snow_msgs::msg::std_msgs::String as RosString;
use snow_msgs::msg::diagnostic_msgs::DiagnosticArray;
use crate::costs::{link_cost, mean_node_costs, mean_of, node_costs, node_work, uav_stack_cores, CpuSampler, UGV_HOST};
use crate::master::{free_port, sim_pace, system_state, SystemState};
use snow_seg::metrics::Confusion;
use std::collections::BTreeMap;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::os::unix::process::CommandExt;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod batch;
mod report;

pub use batch::batch;
#[cfg(test)]
use batch::keeps_bag;
pub use report::write_report;
use report::plots;

#[derive(Clone, Debug)]
pub struct MissionOpts {
    pub seed: u64,
    pub scenario: String,
    pub weather: String,
    /// Sim seconds at most.
    pub duration: f64,
    pub rate: f64,
    pub out: PathBuf,
    /// [start, duration] of link outages (sim time).
    pub link_outages: Vec<[f64; 2]>,
    /// (node name, wall seconds after the launch): killed with SIGKILL (the launch respawns it).
    pub kills: Vec<(String, f64)>,
    /// Extra `name:=value` launch arguments.
    pub launch_args: Vec<String>,
    /// Keep the camera images in the bag (large).
    pub full_bag: bool,
    pub keep_bag: bool,
    pub quiet: bool,
    /// Render rviz/snow_nav.rviz from the bag at these times (s from its start) into out/render.
    pub render_at: Vec<f64>,
    /// The UAV and the UGV on hosts of their own, this radio between them (crate::two_hosts).
    pub two_hosts: Option<crate::two_hosts::Radio>,
}

/// Success: within this distance of the goal (truth), never collided, not stuck at the end.
pub const GOAL_TOLERANCE_M: f64 = 1.5;

const HEAVY: &str = "/rosout(.*)|/uav/camera/rgb/image_raw|/uav/camera/depth/image_raw|/uav/road_mask/overlay|/ugv/tracker/debug|/map/octomap_cloud|/road_mask_otsu";

/// The node that records the mission's bag (sim.launch's rosbag record): it may read /sim/.
const RECORDER_NODE: &str = "/record_sim";

fn last_phase(log: &Path) -> Option<String> {
    let f = std::fs::File::open(log).ok()?;
    let mut last = None;
    for l in std::io::BufReader::new(f).lines().map_while(|l| l.ok()) {
        if let Some(i) = l.find("mission: ") {
            let w = l[i + 9..].split_whitespace().next().unwrap_or("");
            if ["explore", "return", "escort", "done"].contains(&w) {
                last = Some(w.to_string());
            }
        }
    }
    last
}

/// A terminal line without its colour escapes (ESC [ ... m).
fn strip_ansi(l: &str) -> String {
    let mut out = String::new();
    let mut it = l.chars().peekable();
    while let Some(c) = it.next() {
        if c == '\u{1b}' && it.peek() == Some(&'[') {
            for d in it.by_ref() {
                if d.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// The nodes roslaunch said died ("[planner-12] process has died [pid 4711, exit code 1, ...]"),
/// as (node name without roslaunch's "-N", exit code as roslaunch wrote it).
fn deaths(roslaunch_output: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for line in roslaunch_output.lines().map(strip_ansi) {
        let Some(at) = line.find("] process has died [") else { continue };
        let Some(open) = line[..at].rfind('[') else { continue };
        let proc_name = &line[open + 1..at];
        let node = proc_name.rsplit_once('-').filter(|(_, n)| n.chars().all(|c| c.is_ascii_digit())).map_or(proc_name, |(a, _)| a);
        let rest = &line[at..];
        let code = rest.split("exit code ").nth(1).map(|c| c.split([',', ']']).next().unwrap_or("").trim().to_string()).unwrap_or_default();
        out.push((node.to_string(), code));
    }
    out
}

use crate::shutdown::stop_group as stop;

/// Run one mission and write its report into `o.out`; returns the report.
pub fn run(o: &MissionOpts) -> Result<Value> {
    std::fs::create_dir_all(&o.out)?;
    // absolute: the nodes (rosbag record among them) run in ROS_HOME, so a relative bag path
    // landed in out/ros/out/... and the report found no bag
    let abs = std::fs::canonicalize(&o.out)?;
    let o = &MissionOpts { out: abs, ..o.clone() };
    let mut hosts = match &o.two_hosts {
        Some(radio) => {
            // the outages in sim s, on the radio's relay in wall s from the simulator's clock 0
            // at the run's rate
            let wall: Vec<[f64; 2]> = o.link_outages.iter().map(|[s, d]| [s / o.rate.max(1e-3), d / o.rate.max(1e-3)]).collect();
            let mut h = crate::two_hosts::TwoHosts::start(&o.out, radio, &wall, o.seed)?;
            // from here on this thread (and what it starts) is on the UAV's host
            h.enter_uav()?;
            Some(h)
        }
        None => None,
    };
    let ip = if hosts.is_some() { crate::two_hosts::UAV_IP } else { "127.0.0.1" };
    let port = free_port()?;
    let master = format!("http://{ip}:{port}");
    let ros_home = o.out.join("ros");
    let log = |name: &str| -> Result<std::fs::File> { Ok(std::fs::File::create(o.out.join(name))?) };
    let mut core = Command::new("roscore")
        .process_group(0)
        .args(["-p", &port.to_string()])
        .env("ROS_MASTER_URI", &master)
        .env("ROS_IP", ip)
        .env("ROS_HOME", &ros_home)
        .stdout(log("roscore.log")?)
        .stderr(Stdio::null())
        .spawn()
        .context("roscore (run the README's set-up first)")?;
    let t0 = Instant::now();
    loop {
        let ok = Command::new("rosparam").arg("list").env("ROS_MASTER_URI", &master).env("ROS_IP", ip).stdout(Stdio::null()).stderr(Stdio::null()).status().map(|s| s.success()).unwrap_or(false);
        if ok {
            break;
        }
        if t0.elapsed() > Duration::from_secs(30) {
            stop(&mut core, Duration::from_secs(5));
            bail!("roscore on port {port} did not come up");
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    let bag = o.out.join("mission.bag");
    let _ = std::fs::remove_file(&bag);
    let outages = serde_json::to_string(&o.link_outages)?;
    // a node that does not stop on SIGINT gets SIGTERM after 2 s and SIGKILL 1 s later
    let mut args = vec![
        "--sigint-timeout=2".to_string(),
        "--sigterm-timeout=1".into(),
        "snow_nav".into(),
        "mission.launch".into(),
        format!("seed:={}", o.seed),
        format!("scenario:={}", o.scenario),
        format!("weather:={}", o.weather),
        format!("duration:={}", o.duration),
        format!("rate:={}", o.rate),
        "record:=true".into(),
        format!("bag:={}", bag.display()),
        format!("octomap:={}", o.out.join("map.bt").display()),
        format!("link_outages:={outages}"),
    ];
    if !o.full_bag {
        args.push(format!("record_exclude:={HEAVY}"));
    }
    if let Some(h) = &hosts {
        args.extend(h.uav_launch_args());
    }
    args.extend(o.launch_args.iter().cloned());
    let mut launch = Command::new("roslaunch")
        .process_group(0)
        .args(&args)
        .env("ROS_MASTER_URI", &master)
        .env("ROS_IP", ip)
        .env("ROS_HOME", &ros_home)
        .stdout(log("roslaunch.log")?)
        .stderr(log("roslaunch.err")?)
        .spawn()
        .context("roslaunch")?;
    let mut cpu = CpuSampler::new(&master);
    // two hosts: the UGV's processes too (its bridge, pure pursuit, its master), as "ugv/NAME"
    let mut ugv_cpu = hosts.as_ref().map(|h| CpuSampler::new(&h.ugv.master));
    let start = Instant::now();
    let limit = Duration::from_secs_f64(o.duration / o.rate.max(0.05) * 1.5 + 120.0);
    let mut kills = o.kills.clone();
    let mut killed = Vec::new();
    let mut last_print = Instant::now() - Duration::from_secs(60);
    // who reads the ground truth (/sim/...): asked of the master every 20 s from 20 s in
    let (mut sim_readers, mut sim_recorded, mut sim_checks, mut next_check) = (std::collections::BTreeSet::<String>::new(), std::collections::BTreeSet::<String>::new(), 0u32, 20.0);
    // the nodes and topics seen over the checks, for graph.dot
    let mut graph = SystemState::default();
    // the simulator's pace; CPU is counted from its first step (start-up left out)
    let (mut pace, mut running_since, mut next_pace) = (None::<(f64, f64)>, None::<Instant>, 0.0);
    let status = loop {
        if let Some(s) = launch.try_wait()? {
            break Some(s);
        }
        cpu.sample();
        if let Some(c) = &mut ugv_cpu {
            c.sample();
        }
        let el = start.elapsed().as_secs_f64();
        if el >= next_pace {
            next_pace = el + if running_since.is_some() { 2.0 } else { 0.0 };
            if let Some(p) = sim_pace(&master) {
                if running_since.is_none() {
                    cpu.restart();
                    if let Some(c) = &mut ugv_cpu {
                        c.restart();
                    }
                    running_since = Some(Instant::now() - Duration::from_secs_f64(p.1));
                    if let Some(h) = hosts.as_ref().filter(|_| !o.link_outages.is_empty()) {
                        h.start_outages(sim_zero(&master, p, o.rate));
                    }
                }
                pace = Some(p);
            }
        }
        if el >= next_check {
            next_check = el + 20.0;
            match system_state(&master) {
                Ok(state) => {
                    sim_checks += 1;
                    for (topic, nodes) in state.subscribers.iter().filter(|(t, _)| t.starts_with("/sim/")) {
                        for n in nodes {
                            if n == RECORDER_NODE {
                                sim_recorded.insert(topic.clone());
                            } else {
                                sim_readers.insert(format!("{n} ({topic})"));
                            }
                        }
                    }
                    graph.merge(state);
                }
                Err(e) => eprintln!("[mission] seed {}: could not ask the master who subscribes: {e:#}", o.seed),
            }
        }
        kills.retain(|(name, at)| {
            if el < *at {
                return true;
            }
            for pid in cpu.find(name) {
                let _ = Command::new("kill").args(["-KILL", &pid.to_string()]).status();
                killed.push(json!({"node": name, "wall_s": el, "pid": pid}));
            }
            false
        });
        if !o.quiet && last_print.elapsed() > Duration::from_secs(15) {
            eprintln!("[mission] seed {}: {:.0} s wall, phase {}", o.seed, el, last_phase(&o.out.join("roslaunch.log")).unwrap_or_else(|| "starting".into()));
            last_print = Instant::now();
        }
        if let Some(sig) = crate::shutdown::requested() {
            eprintln!("[mission] seed {}: {}: stopping the launch and the roscore", o.seed, crate::shutdown::name(sig));
            stop(&mut launch, Duration::from_secs(6));
            stop(&mut core, Duration::from_secs(3));
            let left = crate::shutdown::kill_rest_of_run(&ros_home);
            if left > 0 {
                eprintln!("[mission] seed {}: {left} processes of the run were still up: killed", o.seed);
            }
            bail!("stopped by {}", crate::shutdown::name(sig));
        }
        if start.elapsed() > limit {
            eprintln!("[mission] seed {}: over {:.0} s of wall time: stopping the launch", o.seed, limit.as_secs_f64());
            stop(&mut launch, Duration::from_secs(20));
            break None;
        }
        std::thread::sleep(Duration::from_millis(500));
    };
    let wall_s = start.elapsed().as_secs_f64();
    let running_s = running_since.map_or(wall_s, |t| t.elapsed().as_secs_f64());
    pace = sim_pace(&master).or(pace);
    let two_hosts = hosts.as_mut().map(|h| h.finish());
    stop(&mut core, Duration::from_secs(10));
    drop(hosts);
    crate::shutdown::kill_rest_of_run(&ros_home);
    // rosbag record writes the .bag when it stops; a killed one leaves .bag.active
    let active = bag.with_extension("bag.active");
    if !bag.exists() && active.exists() {
        let _ = Command::new("rosbag").args(["reindex"]).arg(&active).status();
        let _ = std::fs::rename(&active, &bag);
    }
    if !bag.exists() {
        // what roslaunch said last (a launch that never started: the README's set-up and
        // env.sh not sourced, a bad --arg)
        let err = std::fs::read_to_string(o.out.join("roslaunch.err")).unwrap_or_default();
        let said: Vec<String> = err.lines().map(strip_ansi).filter(|l| !l.trim().is_empty()).collect();
        let tail = said[said.len().saturating_sub(2)..].join(" / ");
        bail!("no bag was recorded (see {}){}", o.out.join("roslaunch.log").display(), if tail.is_empty() { String::new() } else { format!(": roslaunch said: {tail}") });
    }
    let mut cpu_s = cpu.cpu_s();
    for (n, s) in ugv_cpu.map(|c| c.cpu_s()).unwrap_or_default() {
        cpu_s.insert(format!("{UGV_HOST}{n}"), s);
    }
    // two hosts: the link is down in the relay's outages (the bridges' sessions outlive a short
    // one); one host: when link_node says so
    let radio_outages = if o.two_hosts.is_some() { o.link_outages.clone() } else { Vec::new() };
    let mut r = analyse(&bag, &o.out, o.seed, &radio_outages)?;
    let sim_s = r["sim_time_s"].as_f64().unwrap_or(0.0);
    // the real-time factor: the simulator's own pace while it ran (sim s / wall s from its
    // first step), else the whole run's (start-up and shut-down included)
    let rtf = match pace {
        Some((s, w)) if w > 0.0 => s / w,
        _ if wall_s > 0.0 => sim_s / wall_s,
        _ => 0.0,
    };
    // cores per node: CPU seconds per wall second while the simulator ran
    let cores: serde_json::Map<String, Value> = cpu_s.iter().map(|(n, s)| (n.clone(), json!((s / running_s * 1000.0).round() / 1000.0))).collect();
    r["cpu_cores"] = Value::Object(cores);
    r["cpu_cores_total"] = json!(cpu_s.values().sum::<f64>() / running_s);
    r["wall_time_s"] = json!(wall_s);
    r["sim_running_wall_s"] = json!(running_s);
    r["real_time_factor"] = json!(rtf);
    // per simulated second: the sim seconds the simulator stepped while CPU was counted
    let cpu_sim_s = pace.map_or(rtf * running_s, |p| p.0);
    r["nodes"] = node_costs(&cpu_s, &r["node_work"], cpu_sim_s);
    r["uav_stack_cores_per_sim_s"] = uav_stack_cores(&r["nodes"]);
    r["launch_exit"] = json!(status.map(|s| s.code()).flatten());
    r["seed"] = json!(o.seed);
    r["scenario"] = json!(o.scenario);
    r["weather"] = json!(o.weather);
    r["link_outages"] = json!(o.link_outages);
    r["two_hosts"] = json!(false);
    if let Some(Value::Object(m)) = two_hosts {
        for (k, v) in m {
            r[k] = v;
        }
    }
    r["link_cost"] = link_cost(&r, &cpu_s, cpu_sim_s);
    r["killed"] = json!(killed);
    // nodes of the stack subscribed to ground truth (none may be; the recorder is left out)
    r["sim_topic_readers"] = json!(sim_readers);
    r["sim_subscription_checks"] = json!(sim_checks);
    r["sim_topics_recorded"] = json!(sim_recorded.len());
    // nodes that died on their own (not killed by the run's --kill faults): the mission fails,
    // loudly, whatever became of the UGV (a node dead at the start left runs "out of time")
    let said = [o.out.join("roslaunch.log"), o.out.join("roslaunch.err")].iter().map(|p| std::fs::read_to_string(p).unwrap_or_default()).collect::<Vec<_>>().join("\n");
    let mut kills_left: Vec<String> = killed.iter().filter_map(|k| k["node"].as_str().map(String::from)).collect();
    let mut died = Vec::new();
    for (node, code) in deaths(&said) {
        if let Some(i) = kills_left.iter().position(|k| *k == node) {
            kills_left.remove(i);
            continue;
        }
        eprintln!("[mission] seed {}: node {node} died (exit code {code})", o.seed);
        died.push(json!({"node": node, "exit_code": code}));
    }
    if !died.is_empty() {
        r["success"] = json!(false);
    }
    r["died"] = json!(died);
    if !o.render_at.is_empty() {
        let cfg = std::env::current_dir()?.join("rviz/snow_nav.rviz");
        match crate::render::render(&crate::render::RenderOpts { bag: Some(bag.clone()), config: cfg, at: o.render_at.clone(), window_s: 6.0, out: o.out.join("render"), size: (1400, 900) }) {
            Ok(v) => r["render"] = v,
            Err(e) => eprintln!("[mission] render failed: {e:#}"),
        }
    }
    write_report(&r, &o.out)?;
    let frames = read_messages(&bag, Some(&["/tf", "/tf_static"])).map(|m| crate::graph::frames_of(&m)).unwrap_or_default();
    std::fs::write(o.out.join("graph.dot"), crate::graph::dot(&graph, &frames))?;
    if !o.keep_bag {
        std::fs::remove_file(&bag)?;
        r["bag"] = Value::Null;
    }
    std::fs::write(o.out.join("report.json"), serde_json::to_string_pretty(&r)?)?;
    Ok(r)
}

pub(crate) fn decode_all<T: snow_msgs::Message>(msgs: &[BagMessage], topic: &str) -> Vec<T> {
    decode_timed(msgs, topic).into_iter().map(|(_, m)| m).collect()
}

/// The messages of `topic` that decode, with the time (s) the bag received each.
pub(crate) fn decode_timed<T: snow_msgs::Message>(msgs: &[BagMessage], topic: &str) -> Vec<(f64, T)> {
    msgs.iter().filter(|m| m.topic == topic).filter_map(|m| m.decode::<T>().ok().map(|d| (m.time_ns as f64 * 1e-9, d))).collect()
}

pub(crate) fn xy_odom(o: &Odometry) -> (f64, [f64; 3]) {
    let p = &o.pose.pose.position;
    (o.header.stamp.seconds(), [p.x, p.y, p.z])
}

/// The truth sample nearest t (within tol s).
pub(crate) fn nearest<'a, T>(v: &'a [(f64, T)], t: f64, tol: f64) -> Option<&'a T> {
    nearest_sample(v, t, tol).map(|(_, x)| x)
}

/// The sample of `v` (sorted by its stamps) nearest t within tol s, with its stamp.
pub(crate) fn nearest_sample<T>(v: &[(f64, T)], t: f64, tol: f64) -> Option<&(f64, T)> {
    let i = v.partition_point(|(s, _)| *s < t);
    [i.saturating_sub(1), i].iter().filter_map(|&k| v.get(k)).filter(|(s, _)| (s - t).abs() <= tol).min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
}

pub(crate) fn stats(v: &[f64]) -> Value {
    if v.is_empty() {
        return json!({"n": 0, "rms_m": null, "max_m": null});
    }
    let rms = (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt();
    json!({"n": v.len(), "rms_m": rms, "max_m": v.iter().copied().fold(0.0, f64::max)})
}

/// A path topic's messages with their bag times (s); an undecodable path is an empty one.
pub(crate) fn timed_paths(msgs: &[BagMessage], topic: &str) -> Vec<(f64, Vec<[f64; 3]>)> {
    decode_timed::<PathMsg>(msgs, topic).into_iter().map(|(t, p)| (t, path_poses(&p).unwrap_or_default())).collect()
}

/// A local trajectory older than this (s) is not the one in force (teb_node publishes at 5 Hz,
/// pure pursuit stops on inputs 0.5 s old).
pub(crate) const LOCAL_IN_FORCE_S: f64 = 1.0;

/// The cross-track error while the UGV drives (after the first plan, until "done", moving
/// faster than 0.05 m/s), each sample (truth time, metres): `global` to the global path in
/// force (the report's cross-track), `local` to the local trajectory in force (what pure
/// pursuit follows: the band, or the global path's piece near cusps; the controller's and the
/// tracker's share of the cross-track, the rest being the band's own departure from the path).
pub(crate) struct CrossTrackSplit {
    pub global: Vec<(f64, f64)>,
    pub local: Vec<(f64, f64)>,
}

/// The path of `paths` (in bag order) in force at t: the last at or before it.
fn in_force(paths: &[(f64, Vec<[f64; 3]>)], t: f64) -> Option<&(f64, Vec<[f64; 3]>)> {
    paths.iter().rev().find(|(pt, _)| *pt <= t)
}

/// Whether t (s) falls in the drive: from the first plan (`drive_start`; none, no drive)
/// until "done" (open-ended where the mission never said it).
fn in_drive(t: f64, drive_start: Option<f64>, done: Option<f64>) -> bool {
    drive_start.is_some_and(|d| t >= d) && done.is_none_or(|d| t <= d)
}

/// A standing UGV is stalled when it stands at least this long (s): shorter stands are the
/// planned stops of driving (a cusp, a re-plan's wait).
pub const STALL_MIN_S: f64 = 5.0;
/// Standing: slower than this (m/s, from the truth over 0.5 s).
const STANDING_M_S: f64 = 0.05;

/// Time (s) the UGV stood for STALL_MIN_S or longer more than GOAL_TOLERANCE_M from `goal`
/// while a global path was in force during the drive, outside the stops that are asked for
/// (`excused`: the link down, the track lost).
pub(crate) fn stalled_s(ugv_truth: &[(f64, [f64; 3])], goal: [f64; 2], paths: &[(f64, Vec<[f64; 3]>)], drive_start: Option<f64>, done: Option<f64>, excused: impl Fn(f64) -> bool) -> f64 {
    let (mut total, mut since) = (0.0, None::<f64>);
    let close = |since: &mut Option<f64>, t: f64, total: &mut f64| {
        if let Some(a) = since.take() {
            if t - a >= STALL_MIN_S {
                *total += t - a;
            }
        }
    };
    for (i, &(t, p)) in ugv_truth.iter().enumerate() {
        let back = ugv_truth[..i].iter().rev().find(|(s, _)| t - s >= 0.5);
        let standing = back.is_some_and(|(s, q)| (p[0] - q[0]).hypot(p[1] - q[1]) / (t - s) < STANDING_M_S);
        let planned = in_force(paths, t).is_some_and(|(_, path)| !path.is_empty());
        let away = (p[0] - goal[0]).hypot(p[1] - goal[1]) > GOAL_TOLERANCE_M;
        if standing && planned && away && in_drive(t, drive_start, done) && !excused(t) {
            since.get_or_insert(t);
        } else {
            close(&mut since, t, &mut total);
        }
    }
    if let Some(&(t, _)) = ugv_truth.last() {
        close(&mut since, t, &mut total);
    }
    total
}

pub(crate) fn cross_track_split(ugv_truth: &[(f64, [f64; 3])], paths: &[(f64, Vec<[f64; 3]>)], locals: &[(f64, Vec<[f64; 3]>)], drive_start: Option<f64>, done: Option<f64>) -> CrossTrackSplit {
    let mut out = CrossTrackSplit { global: Vec::new(), local: Vec::new() };
    for w in ugv_truth.windows(2) {
        let (t, p) = (w[1].0, w[1].1);
        if !in_drive(t, drive_start, done) {
            continue;
        }
        let moving = (w[1].1[0] - w[0].1[0]).hypot(w[1].1[1] - w[0].1[1]) / (w[1].0 - w[0].0).max(1e-3) > 0.05;
        let Some((_, path)) = in_force(paths, t) else { continue };
        if path.is_empty() || !moving {
            continue;
        }
        let q = [p[0], p[1], 0.0];
        out.global.push((t, snow_control::cross_track(path, &q)));
        if let Some((lt, local)) = in_force(locals, t) {
            if !local.is_empty() && t - lt <= LOCAL_IN_FORCE_S {
                out.local.push((t, snow_control::cross_track(local, &q)));
            }
        }
    }
    out
}

/// How often the commanded direction changed (forward to backing up or back), over
/// (time s, linear m/s) commands: a speed within 0.02 m/s of zero (a stop) does not count as
/// either. A Reeds-Shepp path's cusps account for a few; dozens are the UGV rocking to and fro
/// (19-46 of them in 6 of 19 runs of one world on a loaded machine, before the progress's
/// cusp limit, snow_plan::path).
pub(crate) fn direction_changes(cmds: &[(f64, f64)]) -> usize {
    let mut last = 0i8;
    let mut n = 0;
    for &(_, v) in cmds {
        let s = if v > 0.02 { 1 } else if v < -0.02 { -1 } else { 0 };
        if s != 0 {
            if last != 0 && s != last {
                n += 1;
            }
            last = s;
        }
    }
    n
}

/// When the simulator's clock was at 0, as near as its pace shows it: the pace is set once a
/// second, so the next setting after `first` is waited for (at most 1.5 s) and taken as now.
fn sim_zero(master: &str, first: (f64, f64), rate: f64) -> Instant {
    let t0 = Instant::now();
    let mut p = first;
    while p == first && t0.elapsed() < Duration::from_millis(1500) {
        std::thread::sleep(Duration::from_millis(20));
        p = sim_pace(master).unwrap_or(p);
    }
    Instant::now().checked_sub(Duration::from_secs_f64(p.0.max(0.0) / rate.max(1e-3))).unwrap_or(t0)
}

/// The mission's figures from its bag (ground truth from /sim/: evaluation only). The link was
/// down where /link/stats says so, and in `radio_outages` ([start, duration], sim s) where given.
pub fn analyse(bag: &Path, out: &Path, seed: u64, radio_outages: &[[f64; 2]]) -> Result<Value> {
    let topics = [
        "/mission/goal", "/mission/state", "/sim/ugv/odometry", "/sim/ugv/status", "/sim/uav/odometry", "/uav/odometry/filtered", "/ugv/odometry",
        "/ugv/global_path", "/ugv/local_trajectory", "/sim/road_mask", "/uav/road_mask", "/link/stats", "/map/semantic_grid", "/map/updates", "/sim/drifts", "/ugv/cmd_vel", "/ugv/tracking",
        snow_msgs::diagnostics::TOPIC,
    ];
    let msgs = read_messages(bag, Some(&topics))?;
    let goal = decode_all::<PoseStamped>(&msgs, "/mission/goal").into_iter().next().context("no /mission/goal in the bag")?;
    let g = [goal.pose.position.x, goal.pose.position.y];
    // phases
    let phases: Vec<(f64, String)> = decode_timed::<RosString>(&msgs, "/mission/state").into_iter().map(|(t, s)| (t, s.data)).collect();
    let phase_t = |name: &str| phases.iter().find(|(_, p)| p == name).map(|(t, _)| *t);
    let ugv_truth_odom = decode_all::<Odometry>(&msgs, "/sim/ugv/odometry");
    let ugv_tracked = decode_all::<Odometry>(&msgs, "/ugv/odometry");
    let ugv_truth: Vec<(f64, [f64; 3])> = ugv_truth_odom.iter().map(xy_odom).collect();
    let status: Vec<(f64, UgvStatus)> = decode_all::<UgvStatus>(&msgs, "/sim/ugv/status").into_iter().map(|s| (s.header.stamp.seconds(), s)).collect();
    let (t_first, t_last) = (ugv_truth.first().map_or(0.0, |x| x.0), ugv_truth.last().map_or(0.0, |x| x.0));
    let end = ugv_truth.last().map(|x| x.1).context("no UGV ground truth in the bag")?;
    let final_dist = (end[0] - g[0]).hypot(end[1] - g[1]);
    let collided = status.iter().any(|(_, s)| s.collided);
    let stuck_end = status.last().is_some_and(|(_, s)| s.stuck);
    let stuck_ever = status.iter().any(|(_, s)| s.stuck);
    let done = phase_t("done");
    let success = final_dist <= GOAL_TOLERANCE_M && !collided && !stuck_end;
    let path_len: f64 = ugv_truth.windows(2).map(|w| (w[1].1[0] - w[0].1[0]).hypot(w[1].1[1] - w[0].1[1])).sum();
    // global paths over time
    let paths = timed_paths(&msgs, "/ugv/global_path");
    let plans: Vec<&(f64, Vec<[f64; 3]>)> = paths.iter().filter(|(_, p)| !p.is_empty()).collect();
    let replans = plans.len().saturating_sub(1);
    let escort = phase_t("escort");
    let drive_start = plans.first().map(|p| p.0);
    let locals = timed_paths(&msgs, "/ugv/local_trajectory");
    let xts = cross_track_split(&ugv_truth, &paths, &locals, drive_start, done);
    let xt: Vec<f64> = xts.global.iter().map(|x| x.1).collect();
    let xt_local: Vec<f64> = xts.local.iter().map(|x| x.1).collect();
    let xt_series = xts.global;
    // EKF and tracker against the truth
    let uav_truth: Vec<(f64, [f64; 3])> = decode_all::<Odometry>(&msgs, "/sim/uav/odometry").iter().map(xy_odom).collect();
    let mut ekf = Vec::new();
    let mut ekf_series = Vec::new();
    for o in decode_all::<Odometry>(&msgs, "/uav/odometry/filtered").iter().map(xy_odom) {
        if o.0 - t_first < 5.0 {
            continue;
        }
        if let Some(q) = nearest(&uav_truth, o.0, 0.011) {
            let e = ((o.1[0] - q[0]).powi(2) + (o.1[1] - q[1]).powi(2) + (o.1[2] - q[2]).powi(2)).sqrt();
            ekf.push(e);
            ekf_series.push((o.0, e));
        }
    }
    let mut track = Vec::new();
    let mut track_series = Vec::new();
    for o in ugv_tracked.iter().map(xy_odom) {
        if let Some(q) = nearest(&ugv_truth, o.0, 0.011) {
            let e = (o.1[0] - q[0]).hypot(o.1[1] - q[1]);
            track.push(e);
            track_series.push((o.0, e));
        }
    }
    // the tracked heading against the truth (deg): what the planner starts from and the
    // controller steers by
    let yaw_of = |o: &Odometry| (o.header.stamp.seconds(), snow_msgs::grid::yaw_of(&o.pose.pose.orientation).unwrap_or(f64::NAN));
    let yaw_truth: Vec<(f64, f64)> = ugv_truth_odom.iter().map(yaw_of).collect();
    let yaw_errors: Vec<(f64, f64)> = ugv_tracked
        .iter()
        .map(yaw_of)
        .filter_map(|(t, y)| nearest(&yaw_truth, t, 0.011).map(|q| (t, snow_common::frames::wrap_angle(y - q).to_degrees())))
        .filter(|e| e.1.is_finite())
        .collect();
    let track_yaw: Vec<f64> = yaw_errors.iter().map(|e| e.1.abs()).collect();
    let flipped = crate::eval_heading::turned_round(&yaw_errors);
    // segmentation on the fly: the node's masks against the truth, by stamp
    let truth_masks: BTreeMap<u64, Image> = decode_all::<Image>(&msgs, "/sim/road_mask").into_iter().map(|i| (i.header.stamp.nanos() as u64, i)).collect();
    let mut seg = Confusion::default();
    let mut n_seg = 0;
    for im in decode_all::<Image>(&msgs, "/uav/road_mask") {
        if let Some(t) = truth_masks.get(&(im.header.stamp.nanos() as u64)) {
            if let (Ok(p), Ok(t)) = (snow_msgs::convert::mono_from_msg(&im), snow_msgs::convert::mono_from_msg(t)) {
                if (p.width, p.height) == (t.width, t.height) {
                    seg.add(&Confusion::of(&p, &t));
                    n_seg += 1;
                }
            }
        }
    }
    // the link
    let link: Vec<(f64, LinkStats)> = decode_all::<LinkStats>(&msgs, "/link/stats").into_iter().map(|s| (s.header.stamp.seconds(), s)).collect();
    let link_json = link.last().map(|(_, s)| {
        json!({
            "sent_bytes": {"control": s.sent_bytes[0], "map": s.sent_bytes[1], "telemetry": s.sent_bytes[2]},
            "sent_total_bytes": s.sent_bytes.iter().sum::<u64>(),
            "sent_msgs": s.sent_msgs,
            "stream_bytes": s.stream_bytes,
            "saving": if s.stream_bytes > 0 { 1.0 - s.sent_bytes.iter().sum::<u64>() as f64 / s.stream_bytes as f64 } else { 0.0 },
            "lost_msgs": s.lost_msgs, "dropped_msgs": s.dropped_msgs, "budget_bytes_per_s": s.budget_bytes_per_s,
            "down_s": link.iter().filter(|(_, x)| !x.up).count(),
        })
    });
    // the UGV's speed (truth) while the link was down (from 2 s into an outage) and while the
    // track was lost (from 2 s after the loss): the controller's watchdog stops it within 0.5 s
    // and the simulated vehicle brakes at 1 m/s^2, so it stands 2 s after either
    let speed_at = |t: f64| -> Option<f64> {
        let i = ugv_truth.partition_point(|(s, _)| *s < t);
        let (a, b) = (ugv_truth.get(i.checked_sub(5)?)?, ugv_truth.get(i)?);
        Some((b.1[0] - a.1[0]).hypot(b.1[1] - a.1[1]) / (b.0 - a.0).max(1e-3))
    };
    let mut down_speed: Option<f64> = None;
    let mut down_samples = 0;
    let mut down_at = |t: f64| {
        if let Some(v) = speed_at(t) {
            down_speed = Some(down_speed.map_or(v, |d: f64| d.max(v)));
            down_samples += 1;
        }
    };
    for w in link.windows(3) {
        if w.iter().all(|x| !x.1.up) {
            down_at(w[2].0);
        }
    }
    // the relay's outages, sampled as link_node's stats are (a second apart)
    for &[start, dur] in radio_outages {
        let mut t = start + 2.0;
        while t < start + dur {
            down_at(t);
            t += 1.0;
        }
    }
    let tracking: Vec<(f64, bool)> = decode_timed::<snow_msgs::msg::std_msgs::Bool>(&msgs, "/ugv/tracking").into_iter().map(|(t, b)| (t, b.data)).collect();
    let mut lost_speed: Option<f64> = None;
    for (i, (t, ok)) in tracking.iter().enumerate() {
        if *ok {
            continue;
        }
        let until = tracking.get(i + 1).map_or(t_last, |x| x.0);
        let mut u = t + 2.0;
        while u < until {
            if let Some(v) = speed_at(u) {
                lost_speed = Some(lost_speed.map_or(v, |d: f64| d.max(v)));
            }
            u += 0.5;
        }
    }
    let link_down = |t: f64| link.iter().rev().find(|(s, _)| *s <= t).is_some_and(|(_, x)| !x.up);
    let untracked = |t: f64| tracking.iter().rev().find(|(s, _)| *s <= t).is_some_and(|(_, ok)| !ok);
    let stalled = stalled_s(&ugv_truth, g, &paths, drive_start, done, |t| link_down(t) || untracked(t));
    // the longest gap in the tracker's odometry during the drive (a respawned tracker's
    // start-up shows here)
    let odom_t: Vec<f64> = ugv_tracked.iter().map(|o| o.header.stamp.seconds()).filter(|&t| in_drive(t, drive_start, done)).collect();
    let odom_gap = odom_t.windows(2).map(|w| w[1] - w[0]).fold(0.0f64, f64::max);
    let cmds: Vec<(f64, f64)> = decode_timed::<Twist>(&msgs, "/ugv/cmd_vel").into_iter().map(|(t, c)| (t, c.linear.x)).collect();
    let driving: Vec<(f64, f64)> = cmds.iter().copied().filter(|&(t, _)| in_drive(t, drive_start, done)).collect();
    let drifts = decode_all::<DriftArray>(&msgs, "/sim/drifts").pop();
    let formed = drifts.as_ref().map_or(0, |d| d.drifts.iter().filter(|e| e.on_road && e.state >= 2).count());
    let (xt_stats, ekf_stats, track_stats) = (stats(&xt), stats(&ekf), stats(&track));
    let xt_local_stats = stats(&xt_local);
    let yaw_stats = stats(&track_yaw);
    let r = json!({
        "bag": bag.display().to_string(),
        "seed": seed,
        "success": success,
        "reached_goal": final_dist <= GOAL_TOLERANCE_M,
        "final_distance_m": final_dist,
        "collided": collided, "stuck_at_end": stuck_end, "stuck_ever": stuck_ever,
        "mission_done": done.is_some(),
        "goal": [g[0], g[1]],
        "phases": phases.iter().map(|(t, p)| json!({"t": t, "phase": p})).collect::<Vec<_>>(),
        "sim_time_s": t_last - t_first,
        "explore_s": escort.map(|e| e - t_first),
        "drive_time_s": match (drive_start, done) { (Some(a), Some(b)) => Some(b - a), _ => None },
        "path_length_m": path_len,
        "planned_length_m": plans.first().map(|(_, p)| snow_plan::path_length(p)),
        "cross_track": xt_stats, "cross_track_rms_m": xt_stats["rms_m"], "cross_track_max_m": xt_stats["max_m"],
        "cross_track_local": xt_local_stats, "cross_track_local_rms_m": xt_local_stats["rms_m"], "cross_track_local_max_m": xt_local_stats["max_m"],
        "ekf": ekf_stats, "ekf_rms_m": ekf_stats["rms_m"], "ekf_max_m": ekf_stats["max_m"],
        "track": track_stats, "track_rms_m": track_stats["rms_m"], "track_max_m": track_stats["max_m"],
        "track_yaw_rms_deg": yaw_stats["rms_m"], "track_yaw_max_deg": yaw_stats["max_m"],
        "seg_frames": n_seg, "seg_road_iou": if n_seg > 0 { Some(seg.iou()) } else { None },
        "replans": replans,
        "drifts_formed_on_road": formed,
        "link": link_json,
        "cmd_vel_msgs": cmds.len(),
        "direction_changes": direction_changes(&driving),
        "link_down_samples": down_samples,
        "speed_while_link_down_max": down_speed,
        "speed_while_untracked_max": lost_speed,
        "node_work": node_work(&decode_all::<DiagnosticArray>(&msgs, snow_msgs::diagnostics::TOPIC)),
    });
    let mut r = r;
    r["stalled_s"] = json!(stalled);
    r["heading_flipped_s"] = json!(crate::eval_heading::spells_total_s(&flipped));
    r["heading_flipped_longest_s"] = json!(crate::eval_heading::spells_longest_s(&flipped));
    r["heading_flipped_spells_s"] = json!(flipped);
    r["ugv_odometry_max_gap_s"] = json!(odom_gap);
    // the figures must not be lost to a plotting problem (a missing font, say)
    if let Err(e) = plots(&msgs, &r, &ugv_truth, &plans, &[("cross-track (m)", &xt_series), ("EKF position error (m)", &ekf_series), ("UGV track error (m)", &track_series)], &link, out) {
        eprintln!("[mission] plots not written: {e:#}");
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_nearest_sample_is_the_nearer_of_the_two_either_side_within_the_tolerance() {
        let v = [(1.0, 'a'), (2.0, 'b'), (3.0, 'c')];
        assert_eq!(super::nearest_sample(&v, 1.4, 0.5), Some(&(1.0, 'a')), "the one before, nearer than the first after");
        assert_eq!(super::nearest_sample(&v, 1.6, 0.5), Some(&(2.0, 'b')));
        assert_eq!(super::nearest_sample(&v, 0.7, 0.5), Some(&(1.0, 'a')), "before the first");
        assert_eq!(super::nearest_sample(&v, 3.2, 0.5), Some(&(3.0, 'c')), "after the last");
        assert_eq!(super::nearest_sample(&v, 3.6, 0.5), None, "beyond the tolerance");
        assert_eq!(super::nearest_sample::<char>(&[], 1.0, 0.5), None);
        assert_eq!(super::nearest(&v, 2.1, 0.2), Some(&'b'));
    }

    #[test]
    fn a_ugv_standing_away_from_its_goal_with_a_plan_in_force_is_stalled_and_planned_stops_are_not() {
        // 10 Hz truth: drives 0..10 s at 1 m/s, stands 10..30 s at x = 10, drives on
        let truth: Vec<(f64, [f64; 3])> = (0..500).map(|i| {
            let t = i as f64 * 0.1;
            let x = if t < 10.0 { t } else if t < 30.0 { 10.0 } else { 10.0 + (t - 30.0) };
            (t, [x, 0.0, 0.0])
        }).collect();
        let paths = vec![(0.0, vec![[0.0, 0.0, 0.0], [40.0, 0.0, 0.0]])];
        let s = super::stalled_s(&truth, [40.0, 0.0], &paths, Some(0.0), None, |_| false);
        assert!((s - 20.0).abs() < 0.7, "{s}");
        assert_eq!(super::stalled_s(&truth, [40.0, 0.0], &paths, Some(0.0), None, |t| (10.0..30.0).contains(&t)), 0.0, "the link down: asked for");
        assert_eq!(super::stalled_s(&truth, [10.0, 0.5], &paths, Some(0.0), None, |_| false), 0.0, "at the goal");
        assert_eq!(super::stalled_s(&truth, [40.0, 0.0], &[], Some(0.0), None, |_| false), 0.0, "no plan");
        let short: Vec<(f64, [f64; 3])> = truth.iter().map(|&(t, p)| (t, if (10.0..30.0).contains(&t) && t > 13.0 { [10.0 + (t - 13.0), 0.0, 0.0] } else { p })).collect();
        assert_eq!(super::stalled_s(&short, [40.0, 0.0], &paths, Some(0.0), None, |_| false), 0.0, "a 3 s stop is a planned one");
    }

    #[test]
    fn direction_changes_count_forward_to_backing_up_and_back_not_stops() {
        let c = |v: &[f64]| super::direction_changes(&v.iter().enumerate().map(|(i, &x)| (i as f64 * 0.1, x)).collect::<Vec<_>>());
        assert_eq!(c(&[]), 0);
        assert_eq!(c(&[0.0, 0.5, 1.5, 1.5, 0.3]), 0, "driving on");
        assert_eq!(c(&[1.0, 0.0, 0.0, -0.8, -0.8, 0.0, 0.01, 1.0]), 2, "a three-point turn's two cusps, through stops");
        assert_eq!(c(&[0.15, -0.15, 0.15, -0.15, 0.15]), 4, "rocking");
        assert_eq!(c(&[0.5, -0.015, 0.5]), 0, "creeping within 0.02 m/s of zero is a stop");
    }

    #[test]
    fn a_batch_keeps_failed_runs_bags_and_those_whose_heading_turned() {
        let run = |ok: bool, yaw: f64| serde_json::json!({"success": ok, "track_yaw_max_deg": yaw});
        assert!(super::keeps_bag(&run(false, 5.0), None));
        assert!(!super::keeps_bag(&run(true, 179.0), None), "no threshold: successful runs' bags go");
        assert!(super::keeps_bag(&run(true, 179.0), Some(90.0)));
        assert!(!super::keeps_bag(&run(true, 40.0), Some(90.0)));
        assert!(!super::keeps_bag(&serde_json::json!({"success": true}), Some(90.0)), "no heading measured");
    }

    #[test]
    fn roslaunch_errors_lose_their_colours() {
        assert_eq!(super::strip_ansi("\u{1b}[31mRLException: [mission.launch] is neither a launch file\u{1b}[0m"), "RLException: [mission.launch] is neither a launch file");
        assert_eq!(super::strip_ansi("plain"), "plain");
    }

    #[test]
    fn nodes_that_died_are_read_from_roslaunchs_output() {
        let said = "started core service [/rosout]\n\u{1b}[31m[planner-12] process has died [pid 4711, exit code 1, cmd /x/planner_node __name:=planner].\nlog file: /tmp/planner-12*.log\u{1b}[0m\n\
                    [tracker-9] process has died [pid 99, exit code -9, cmd /x/tracker_node].\n\
                    REQUIRED process [snow_sim-1] has died!\nprocess has finished cleanly\n";
        assert_eq!(super::deaths(said), vec![("planner".to_string(), "1".to_string()), ("tracker".to_string(), "-9".to_string())]);
        assert!(super::deaths("all fine\n").is_empty());
    }

    #[test]
    fn the_markdown_report_writes_counts_as_numbers() {
        let r = serde_json::json!({
            "seed": 5, "success": false, "failure": "out of time",
            "link": {"sent_total_bytes": 10, "sent_bytes": {"control": 1, "map": 8, "telemetry": 1}, "stream_bytes": 100, "saving": 0.9,
                     "lost_msgs": [0, 2, 0], "dropped_msgs": [519, 0, 382], "down_s": 0},
        });
        let dir = std::env::temp_dir().join(format!("snow_nav_report_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        super::write_report(&r, &dir).unwrap();
        let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        assert!(md.contains("Messages lost 0, 2, 0, dropped unsent 519, 0, 382 (control, map, telemetry)"), "{md}");
        assert!(!md.contains("Array") && !md.contains("Number("), "{md}");
    }
}
