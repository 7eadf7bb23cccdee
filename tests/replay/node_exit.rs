//! Every node of the stack exits within 2 s of SIGTERM or SIGINT, with its master up and with
//! its master already gone (a robot's computer shutting down, a harness stopped from outside):
//! a node that does not holds its ports and a core until it is killed. Each node is started as a
//! user starts it (its launch file, or rosrun with its config as mission.launch loads it), all of
//! them on one private master, signalled at once; each is timed by its own PID.
use snow_nav_tests::{repo_root, Ros};
use std::time::{Duration, Instant};

/// The longest a node may take to exit after the signal (s).
const EXIT_WITHIN_S: f64 = 2.0;

/// The nodes by their names on the master, and what starts them.
const LAUNCHED: &[(&str, &[&str], &[&str])] = &[
    ("sim.launch", &["rate:=1.0", "duration:=600"], &["/snow_sim"]),
    ("ekf.launch", &[], &["/ekf", "/navsat"]),
    ("segmentation.launch", &["threads:=1"], &["/segmentation"]),
    ("tracker.launch", &["threads:=1"], &["/tracker"]),
    ("mapper.launch", &[], &["/mapper", "/explorer"]),
    ("planner.launch", &[], &["/planner"]),
    ("teb.launch", &[], &["/teb"]),
    ("pure_pursuit.launch", &[], &["/pure_pursuit"]),
    ("otsu.launch", &[], &["/otsu_segmentation"]),
];
/// Nodes without a launch file of their own: (name, type, config file).
const RUN: &[(&str, &str, &str)] = &[("mission", "mission_node", "mission.yaml"), ("link", "link_node", "link.yaml")];

/// Start every node on `ros`; their PIDs by name, once each has registered.
fn start_all(ros: &mut Ros) -> Vec<(String, u32)> {
    for (file, args, _) in LAUNCHED {
        ros.launch(file, "snow_nav", file, args).unwrap();
    }
    let endpoint = format!("listen:=[tcp/127.0.0.1:{}]", snow_msgs::roscore::free_port());
    ros.launch("link_bridge", "snow_nav", "link_bridge.launch", &["role:=ugv", &endpoint]).unwrap();
    for (name, ty, config) in RUN {
        let file = repo_root().join("config").join(config);
        ros.run("rosparam", &["load", &file.display().to_string(), &format!("/{name}")], Duration::from_secs(20)).unwrap();
        ros.node(name, "snow_nav", ty, &[&format!("__name:={name}")]).unwrap();
    }
    let mut names: Vec<String> = LAUNCHED.iter().flat_map(|(_, _, n)| n.iter().map(|s| s.to_string())).collect();
    names.push("/link_bridge".into());
    names.extend(RUN.iter().map(|(n, _, _)| format!("/{n}")));
    let t0 = Instant::now();
    names
        .into_iter()
        .map(|name| loop {
            if let Some(pid) = ros.node_pid(&name) {
                break (name, pid);
            }
            assert!(t0.elapsed() < Duration::from_secs(90), "{name} did not come up");
            std::thread::sleep(Duration::from_millis(200));
        })
        .collect()
}

/// Gone or a zombie (exited, not yet reaped by its roslaunch).
fn exited(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Err(_) => true,
        Ok(stat) => stat.rsplit_once(')').and_then(|(_, rest)| rest.split_whitespace().next()).map_or(true, |s| s == "Z" || s == "X"),
    }
}

/// Signal every node at once; each one's time to exit (s), None where it outlived `limit`.
fn signal_and_time(nodes: &[(String, u32)], signal: i32, limit: Duration) -> Vec<(String, Option<f64>)> {
    let t0 = Instant::now();
    for (_, pid) in nodes {
        unsafe { libc::kill(*pid as i32, signal) };
    }
    let mut times: Vec<Option<f64>> = vec![None; nodes.len()];
    while t0.elapsed() < limit && times.iter().any(|t| t.is_none()) {
        for (i, (_, pid)) in nodes.iter().enumerate() {
            if times[i].is_none() && exited(*pid) {
                times[i] = Some(t0.elapsed().as_secs_f64());
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    nodes.iter().map(|(n, _)| n.clone()).zip(times).collect()
}

fn check(what: &str, times: &[(String, Option<f64>)]) {
    println!("{what}: {times:?}");
    let slow: Vec<String> = times.iter().filter(|(_, t)| t.map_or(true, |t| t > EXIT_WITHIN_S)).map(|(n, t)| format!("{n} ({})", t.map_or("still running".into(), |t| format!("{t:.2} s")))).collect();
    assert!(slow.is_empty(), "{what}: not gone within {EXIT_WITHIN_S} s: {slow:?}");
}

#[test]
fn every_node_exits_within_2_s_of_sigterm() {
    let mut ros = Ros::start().unwrap();
    let nodes = start_all(&mut ros);
    std::thread::sleep(Duration::from_secs(2));
    check("SIGTERM, master up", &signal_and_time(&nodes, libc::SIGTERM, Duration::from_secs(6)));
}

#[test]
fn every_node_exits_within_2_s_of_sigint_with_its_master_gone() {
    let mut ros = Ros::start().unwrap();
    let nodes = start_all(&mut ros);
    std::thread::sleep(Duration::from_secs(2));
    ros.stop_master();
    std::thread::sleep(Duration::from_secs(1));
    check("SIGINT, master gone", &signal_and_time(&nodes, libc::SIGINT, Duration::from_secs(6)));
}
