//! What a mission's processes cost: each one's CPU sampled from /proc, the work the nodes report
//! on /diagnostics (read from the bag), both per message and per simulated second beside the
//! benchmarks' run records, and their means over a batch.
use serde_json::{json, Value};
use snow_msgs::diagnostics::WorkFigures;
use snow_msgs::msg::diagnostic_msgs::DiagnosticArray;
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

/// One process's CPU use: (node name, first ticks, last ticks).
pub(crate) struct CpuSampler {
    master: String,
    procs: BTreeMap<u32, (String, u64, u64)>,
    tck: f64,
}

impl CpuSampler {
    pub(crate) fn new(master: &str) -> CpuSampler {
        let tck = Command::new("getconf").arg("CLK_TCK").output().ok().and_then(|o| String::from_utf8_lossy(&o.stdout).trim().parse().ok()).unwrap_or(100.0);
        CpuSampler { master: format!("ROS_MASTER_URI={master}"), procs: BTreeMap::new(), tck }
    }
    fn node_name(pid: u32) -> Option<String> {
        let cmd = std::fs::read(format!("/proc/{pid}/cmdline")).ok()?;
        let args: Vec<String> = cmd.split(|&b| b == 0).map(|a| String::from_utf8_lossy(a).into_owned()).collect();
        if let Some(n) = args.iter().find_map(|a| a.strip_prefix("__name:=")) {
            return Some(n.to_string());
        }
        let exe = args.first()?;
        let base = Path::new(exe).file_name()?.to_string_lossy().into_owned();
        // python entry points (roslaunch, rosmaster, rosout): the script's name
        if base.starts_with("python") {
            return args.get(1).and_then(|s| Path::new(s).file_name()).map(|s| s.to_string_lossy().into_owned());
        }
        Some(base)
    }
    fn ticks(pid: u32) -> Option<u64> {
        let s = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
        let rest = &s[s.rfind(')')? + 2..];
        let f: Vec<&str> = rest.split_whitespace().collect();
        Some(f.get(11)?.parse::<u64>().ok()? + f.get(12)?.parse::<u64>().ok()?)
    }
    pub(crate) fn sample(&mut self) {
        let Ok(dir) = std::fs::read_dir("/proc") else { return };
        for e in dir.flatten() {
            let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else { continue };
            let Some(t) = Self::ticks(pid) else { continue };
            if let Some(p) = self.procs.get_mut(&pid) {
                p.2 = t;
                continue;
            }
            let Ok(env) = std::fs::read(format!("/proc/{pid}/environ")) else { continue };
            if !env.split(|&b| b == 0).any(|v| v == self.master.as_bytes()) {
                continue;
            }
            if let Some(name) = Self::node_name(pid) {
                // first seen now: count from here (a respawned node starts a new pid)
                self.procs.insert(pid, (name, t, t));
            }
        }
    }
    /// Count from now: what each process has used so far (start-up: loading models, making
    /// the world) is left out.
    pub(crate) fn restart(&mut self) {
        self.sample();
        for p in self.procs.values_mut() {
            p.1 = p.2;
        }
    }
    pub(crate) fn find(&self, name: &str) -> Vec<u32> {
        self.procs.iter().filter(|(pid, (n, _, _))| n == name && Path::new(&format!("/proc/{pid}")).exists()).map(|(p, _)| *p).collect()
    }
    /// CPU seconds per node name.
    pub(crate) fn cpu_s(&self) -> BTreeMap<String, f64> {
        let mut m = BTreeMap::new();
        for (name, a, b) in self.procs.values() {
            *m.entry(name.clone()).or_insert(0.0) += (b - a) as f64 / self.tck;
        }
        m
    }
}

/// What each node reported of its work on /diagnostics, by node (the status name's part before
/// ':'): messages processed, dropped and skipped, its mean ms per message, and the CPU its
/// process used per message, from its first status (before any message: start-up left out)
/// to its last. A node that restarted (its count fell) adds a second run of statuses.
pub(crate) fn node_work(diags: &[DiagnosticArray]) -> Value {
    // per status name: finished runs' sums, and the current run's first and last figures
    let mut runs: BTreeMap<String, (WorkFigures, Option<(WorkFigures, WorkFigures)>)> = BTreeMap::new();
    let add = |sum: &mut WorkFigures, (a, b): (WorkFigures, WorkFigures)| {
        let n = b.processed.saturating_sub(a.processed);
        let ms = if n > 0 { (b.mean_ms * b.processed as f64 - a.mean_ms * a.processed as f64) / n as f64 } else { 0.0 };
        let total = sum.processed + n;
        if total > 0 {
            sum.mean_ms = (sum.mean_ms * sum.processed as f64 + ms * n as f64) / total as f64;
        }
        sum.processed = total;
        sum.dropped += b.dropped.saturating_sub(a.dropped);
        sum.skipped += b.skipped.saturating_sub(a.skipped);
        sum.cpu_s += (b.cpu_s - a.cpu_s).max(0.0);
    };
    for st in diags.iter().flat_map(|d| d.status.iter()) {
        let f = WorkFigures::of(st);
        let e = runs.entry(st.name.clone()).or_default();
        match e.1 {
            Some((first, last)) if f.processed >= last.processed && f.cpu_s >= last.cpu_s => e.1 = Some((first, f)),
            Some(run) => {
                add(&mut e.0, run);
                e.1 = Some((f, f));
            }
            None => e.1 = Some((f, f)),
        }
    }
    let mut out = serde_json::Map::new();
    for (name, (mut sum, cur)) in runs {
        if let Some(run) = cur {
            add(&mut sum, run);
        }
        let node = name.split(':').next().unwrap_or(&name).trim().to_string();
        out.insert(node, json!({
            "status": name,
            "processed": sum.processed, "dropped": sum.dropped, "skipped": sum.skipped,
            "ms_per_message": sum.mean_ms,
            "cpu_s": sum.cpu_s,
            "cpu_ms_per_message": if sum.processed > 0 { Some(sum.cpu_s * 1e3 / sum.processed as f64) } else { None },
        }));
    }
    Value::Object(out)
}

/// The benchmark of each node's work (run records in docs/runs/, `snow_nav bench X --record`):
/// (node, record, its CPU ms per message).
const NODE_BENCHES: [(&str, &str, &str); 3] = [("segmentation", "seg", "cpu_ms_per_frame_e2e"), ("tracker", "track", "cpu_ms_per_frame"), ("mapper", "map", "ms_per_frame_mean")];

/// Processes that are not the UAV's stack: the simulator (the world itself), the recorder and
/// the UGV's controller (on the UGV's computer).
const NOT_UAV_STACK: [&str; 3] = ["snow_sim", "record_sim", "pure_pursuit"];

/// The prefix of the UGV host's processes in a two-host run ("ugv/link_bridge"): not the UAV's
/// stack either.
pub(crate) const UGV_HOST: &str = "ugv/";

/// CPU of the UAV's stack (every process of the run but `NOT_UAV_STACK` and the UGV host's:
/// nodes, masters, static TF publishers) per simulated second.
pub(crate) fn uav_stack_cores(nodes: &Value) -> Value {
    let Some(n) = nodes.as_object() else { return Value::Null };
    let v: Vec<f64> = n.iter().filter(|(k, _)| !NOT_UAV_STACK.contains(&k.as_str()) && !k.starts_with(UGV_HOST)).filter_map(|(_, v)| v["cpu_cores_per_sim_s"].as_f64()).collect();
    if v.is_empty() { Value::Null } else { json!(v.iter().sum::<f64>()) }
}

/// Each node's cost: CPU seconds while the simulator ran (sampled from /proc), per simulated
/// second, what it reported of its work (`node_work`), and the benchmark's CPU ms for the same
/// work beside its own, with the ratio.
pub(crate) fn node_costs(cpu_s: &BTreeMap<String, f64>, work: &Value, sim_s: f64) -> Value {
    let mut out = serde_json::Map::new();
    for (node, s) in cpu_s {
        let mut v = json!({"cpu_s": s, "cpu_cores_per_sim_s": if sim_s > 0.0 { Some(s / sim_s) } else { None }});
        if let Some(w) = work.get(node).and_then(|w| w.as_object()) {
            for (k, x) in w {
                v[format!("work_{k}")] = x.clone();
            }
        }
        if let Some((_, bench, key)) = NODE_BENCHES.iter().find(|(n, _, _)| n == node) {
            if let Some(b) = crate::run_record::read(&crate::run_record::bench_path(bench)) {
                v["bench_cpu_ms_per_message"] = b[*key].clone();
                v["bench_threads"] = b["threads"].clone();
                v["bench_commit"] = b["record"]["commit"].clone();
                if let (Some(mine), Some(theirs)) = (v["work_cpu_ms_per_message"].as_f64(), b[*key].as_f64()) {
                    v["cpu_vs_bench"] = json!(mine / theirs);
                }
            }
        }
        out.insert(node.clone(), v);
    }
    Value::Object(out)
}

/// The processes that carry the link: link_node on one host (both ends and the radio's model in
/// one), the two link_bridges on two.
const LINK_PROCESSES: [&str; 3] = ["link", "link_bridge", "ugv/link_bridge"];

/// What the link costs in mission `r` (its report, with `link` and, on two hosts, `radio`):
/// `processes`, their CPU s (`cpu_s`, sampled while `sim_s` simulated seconds passed) per
/// simulated second and per message the UAV's side sent (`link.sent_msgs`, all classes), and
/// the bytes on the wire per simulated second of the whole run: on one host what link_node
/// counted as sent (framing included), on two what the radio's relays carried (both links,
/// both ways: Zenoh's framing, TCP and UDP payload).
pub(crate) fn link_cost(r: &Value, cpu_s: &BTreeMap<String, f64>, sim_s: f64) -> Value {
    let procs: Vec<&str> = LINK_PROCESSES.iter().copied().filter(|p| cpu_s.contains_key(*p)).collect();
    let cpu: f64 = procs.iter().map(|p| cpu_s[*p]).sum();
    let msgs: Option<u64> = r["link"]["sent_msgs"].as_array().map(|a| a.iter().filter_map(Value::as_u64).sum());
    let sum = |v: &Value| v.as_array().map(|a| a.iter().filter_map(Value::as_u64).sum::<u64>());
    let wire = if r["two_hosts"].as_bool() == Some(true) {
        sum(&r["radio"]["wire_bytes"]).zip(sum(&r["radio"]["udp_bytes"])).map(|(a, b)| a + b)
    } else {
        r["link"]["sent_total_bytes"].as_u64()
    };
    let run_sim_s = r["sim_time_s"].as_f64().filter(|s| *s > 0.0);
    json!({
        "processes": procs,
        "cpu_s": cpu,
        "cpu_cores_per_sim_s": (sim_s > 0.0).then(|| cpu / sim_s),
        "sent_msgs": msgs,
        "cpu_ms_per_msg": msgs.filter(|m| *m > 0).map(|m| cpu * 1e3 / m as f64),
        "wire_bytes_per_sim_s": wire.zip(run_sim_s).map(|(w, s)| w as f64 / s),
    })
}

/// The mean of a figure over the runs that have it.
pub(crate) fn mean_of(runs: &[Value], get: impl Fn(&Value) -> Option<f64>) -> Option<f64> {
    let v: Vec<f64> = runs.iter().filter_map(get).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Per node, the mean over the runs of its CPU per simulated second and per message, and the
/// messages it processed.
pub(crate) fn mean_node_costs(runs: &[Value]) -> Value {
    let names: std::collections::BTreeSet<String> = runs.iter().filter_map(|r| r["nodes"].as_object()).flat_map(|n| n.keys().cloned()).collect();
    let mut out = serde_json::Map::new();
    for n in names {
        let node = |r: &Value, k: &str| r["nodes"][n.as_str()][k].as_f64();
        out.insert(n.clone(), json!({
            "cpu_cores_per_sim_s": mean_of(runs, |r| node(r, "cpu_cores_per_sim_s")),
            "work_processed": mean_of(runs, |r| node(r, "work_processed")),
            "work_cpu_ms_per_message": mean_of(runs, |r| node(r, "work_cpu_ms_per_message")),
            "bench_cpu_ms_per_message": mean_of(runs, |r| node(r, "bench_cpu_ms_per_message")),
            "cpu_vs_bench": mean_of(runs, |r| node(r, "cpu_vs_bench")),
        }));
    }
    Value::Object(out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn node_work_sums_a_restarted_nodes_runs_and_leaves_start_up_out() {
        use snow_msgs::diagnostics::WorkStats;
        let status = |w: &WorkStats, cpu: f64| w.message(snow_msgs::Time { sec: 1, nsec: 0 }, cpu);
        let mut w = WorkStats::new("tracker: camera frame pairs");
        // first status before any frame: 2 s of CPU loading the model
        let mut msgs = vec![status(&w, 2.0)];
        for _ in 0..10 {
            w.processed(20.0);
        }
        w.dropped += 1;
        msgs.push(status(&w, 2.5));
        // killed and respawned: counts start again
        let mut w2 = WorkStats::new("tracker: camera frame pairs");
        msgs.push(status(&w2, 1.0));
        for _ in 0..30 {
            w2.processed(40.0);
        }
        msgs.push(status(&w2, 2.5));
        let v = super::node_work(&msgs);
        let t = &v["tracker"];
        assert_eq!(t["processed"], 40);
        assert_eq!(t["dropped"], 1);
        assert!((t["cpu_s"].as_f64().unwrap() - 2.0).abs() < 1e-9, "0.5 s + 1.5 s after the first statuses: {t}");
        assert!((t["cpu_ms_per_message"].as_f64().unwrap() - 50.0).abs() < 1e-9, "{t}");
        assert!((t["ms_per_message"].as_f64().unwrap() - 35.0).abs() < 1e-6, "(10 x 20 + 30 x 40) / 40: {t}");
        assert_eq!(super::node_work(&[]), serde_json::json!({}));
    }

    #[test]
    fn the_uav_stack_leaves_out_the_simulator_recorder_and_ugv() {
        let nodes = serde_json::json!({
            "snow_sim": {"cpu_cores_per_sim_s": 0.3}, "record_sim": {"cpu_cores_per_sim_s": 0.1}, "pure_pursuit": {"cpu_cores_per_sim_s": 0.01},
            "segmentation": {"cpu_cores_per_sim_s": 0.25}, "tracker": {"cpu_cores_per_sim_s": 0.15}, "rosmaster": {"cpu_cores_per_sim_s": 0.01},
            "ugv/link_bridge": {"cpu_cores_per_sim_s": 0.02}, "ugv/rosmaster": {"cpu_cores_per_sim_s": 0.01},
        });
        assert!((super::uav_stack_cores(&nodes).as_f64().unwrap() - 0.41).abs() < 1e-9);
    }

    #[test]
    fn the_links_cost_is_its_processes_cpu_per_message_and_its_wire() {
        use serde_json::json;
        let cpu: std::collections::BTreeMap<String, f64> = [("link", 2.0), ("link_bridge", 3.0), ("ugv/link_bridge", 1.0), ("mapper", 50.0)].into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        let one = json!({"two_hosts": false, "sim_time_s": 100.0, "link": {"sent_msgs": [600, 300, 100], "sent_total_bytes": 5000}});
        let c = super::link_cost(&one, &cpu.iter().filter(|(k, _)| !k.contains("bridge")).map(|(k, v)| (k.clone(), *v)).collect(), 50.0);
        assert_eq!(c["processes"], json!(["link"]));
        assert_eq!((c["cpu_ms_per_msg"].as_f64(), c["cpu_cores_per_sim_s"].as_f64(), c["wire_bytes_per_sim_s"].as_f64()), (Some(2.0), Some(0.04), Some(50.0)));
        // two hosts: both bridges, and the relays' bytes (TCP both ways, UDP both ways)
        let two = json!({"two_hosts": true, "sim_time_s": 100.0, "link": {"sent_msgs": [2000, 0, 0], "sent_total_bytes": 1}, "radio": {"wire_bytes": [7000, 1000], "udp_bytes": [1500, 500]}});
        let c = super::link_cost(&two, &cpu.iter().filter(|(k, _)| k.as_str() != "link").map(|(k, v)| (k.clone(), *v)).collect(), 50.0);
        assert_eq!(c["processes"], json!(["link_bridge", "ugv/link_bridge"]));
        assert_eq!((c["cpu_ms_per_msg"].as_f64(), c["wire_bytes_per_sim_s"].as_f64()), (Some(2.0), Some(100.0)));
        // no messages (the link never came up): no figure per message
        let none = json!({"two_hosts": false, "sim_time_s": 0.0, "link": {"sent_msgs": [0, 0, 0]}});
        assert_eq!((super::link_cost(&none, &cpu, 0.0)["cpu_ms_per_msg"].clone(), super::link_cost(&none, &cpu, 0.0)["wire_bytes_per_sim_s"].clone()), (json!(null), json!(null)));
    }
}
