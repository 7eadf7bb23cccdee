//! The bad-input matrix (`snow_nav fuzz`), a node per test: every class of bad input that
//! applies to each of its topics, each followed by good data; every case must pass (the node
//! alive, its output sound, a log line naming the problem, output again within its recovery
//! time). Each test runs its own private roscore.
use std::process::Command;

fn fuzz(node: &str) {
    let fixture = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/fixtures/track_3s.bag");
    let out = Command::new(env!("CARGO_BIN_EXE_snow_nav"))
        .args(["fuzz", "--node", node, "--fixture", fixture, "--json"])
        .output()
        .expect("snow_nav runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let failing: Vec<&serde_json::Value> = r["details"].as_array().unwrap().iter().filter(|c| !(c["alive"] == true && c["finite"] == true && c["logged"] == true && c["recovered"] == true)).collect();
    assert!(r["cases"].as_u64().unwrap() >= 10, "{node}: only {} cases", r["cases"]);
    assert!(failing.is_empty(), "{node}: {} of {} cases fail:\n{}", failing.len(), r["cases"], failing.iter().map(|c| c.to_string()).collect::<Vec<_>>().join("\n"));
}

#[test]
fn ekf_node_logs_drops_and_recovers_from_every_bad_input() {
    fuzz("ekf");
}

#[test]
fn ekf_node_from_a_robot_localization_launch_file_logs_drops_and_recovers_from_every_bad_input() {
    fuzz("ekf_se");
}

#[test]
fn navsat_transform_node_logs_drops_and_recovers_from_every_bad_input() {
    fuzz("navsat");
}

#[test]
fn segmentation_node_logs_drops_and_recovers_from_every_bad_input() {
    fuzz("segmentation");
}

#[test]
fn tracker_node_logs_drops_and_recovers_from_every_bad_input() {
    fuzz("tracker");
}

#[test]
fn mapper_node_logs_drops_and_recovers_from_every_bad_input() {
    fuzz("mapper");
}

#[test]
fn planner_node_logs_drops_and_recovers_from_every_bad_input() {
    fuzz("planner");
}

#[test]
fn pure_pursuit_node_logs_drops_and_recovers_from_every_bad_input() {
    fuzz("pure_pursuit");
}

#[test]
fn teb_node_logs_drops_and_recovers_from_every_bad_input() {
    fuzz("teb");
}

#[test]
fn link_node_logs_drops_and_recovers_from_every_bad_input() {
    fuzz("link");
}

#[test]
fn mission_node_logs_drops_and_recovers_from_every_bad_input() {
    fuzz("mission");
}
