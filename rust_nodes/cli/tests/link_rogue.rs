//! `snow_nav link rogue`: a stranger on the radio, as root, in network namespaces of its own.
//! Without the credentials it reaches no ROS port of either robot (the radio's firewalls) and
//! gets no trajectory through (Zenoh's user/password authentication; the UGV logs the refusals),
//! and the UGV, its controller live on the UAV's heartbeat and odometry, is commanded nowhere.
//! With the credentials the same rogue's trajectories arrive and the UGV is commanded to drive:
//! the scenario can tell the two apart.
use serde_json::Value;
use std::process::Command;

fn rogue(name: &str, extra: &[&str]) -> Value {
    let out = std::env::temp_dir().join(format!("snow_nav_test_rogue_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_snow_nav")).args(["link", "rogue", "--seconds", "8", "--json", "--out", &out.display().to_string()]).args(extra).output().expect("snow_nav runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    eprintln!("{name}: {r}");
    r
}

#[test]
fn a_rogue_without_the_credentials_reaches_nothing_and_moves_nothing_and_with_them_it_would() {
    let r = rogue("without", &[]);
    assert!(r["rogue_messages_sent"].as_u64().unwrap() >= 60, "8 s at 10 Hz: {}", r["rogue_messages_sent"]);
    assert_eq!(r["rogue_messages_accepted"], 0);
    assert_eq!(r["ugv_moved_m"].as_f64(), Some(0.0));
    assert!(r["ros_ports_tried"].as_u64().unwrap() >= 12, "both robots' ports at two addresses each: {}", r["ros_ports_tried"]);
    assert_eq!(r["ros_ports_reached"], serde_json::json!([]), "ROS ports the rogue reached");
    assert_eq!(r["zenoh_endpoint_reached"], true, "the UGV's Zenoh endpoint is open to the radio (and refuses the rogue)");
    assert!(r["ugv_logged_refusals"].as_u64().unwrap() >= 1, "the UGV logs the refused handshakes");
    assert!(r["ugv_cmd_vel_msgs"].as_u64().unwrap() >= 10, "the UGV's controller ran: {}", r["ugv_cmd_vel_msgs"]);

    let r = rogue("with", &["--with-credentials"]);
    let (sent, accepted) = (r["rogue_messages_sent"].as_u64().unwrap(), r["rogue_messages_accepted"].as_u64().unwrap());
    assert!(accepted * 10 >= sent * 8, "with the credentials the rogue's trajectories arrive: {accepted} of {sent}");
    assert!(r["ugv_moved_m"].as_f64().unwrap() > 1.0, "and the UGV is commanded to drive: {} m", r["ugv_moved_m"]);
    assert_eq!(r["ros_ports_reached"], serde_json::json!([]), "the firewall does not care for Zenoh's credentials");
}
