//! The link between two hosts: network namespaces snow_uav_PID and snow_ugv_PID joined by a veth
//! pair, each with its own roscore on its own address, a link_bridge on each (the UGV's listens
//! with a user/password dictionary, the UAV's connects with its credentials). What the UAV's
//! master has on the link's channels must arrive on the UGV's under /link/..., with the
//! heartbeat, in well under the control budget; and a third host snow_rogue_PID, on the radio
//! with both, must reach none of their ROS ports through the radio's firewalls, and, running the
//! same bridge without the credentials against the UGV's endpoint, get nothing through (the
//! UGV's bridge logs the refused handshakes). With the credentials the same rogue's trajectories
//! do arrive: the test fails then, so it is the authentication that keeps them out.
use snow_link::relay::{self, RelayConfig};
use snow_msgs::msg::nav_msgs::Path;
use snow_msgs::msg::snow_nav_msgs::LinkReceived;
use snow_msgs::msg::std_msgs::Bool;
use snow_msgs::netns::{veth, Netns};
use snow_nav_tests::Ros;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const UAV_IP: &str = "10.77.1.1";
const UGV_IP: &str = "10.77.1.2";
const ROGUE_IP: &str = "10.77.2.1";
const UGV_ROGUE_SIDE_IP: &str = "10.77.2.2";
const ROGUE_UAV_SIDE_IP: &str = "10.77.3.1";
const UAV_ROGUE_SIDE_IP: &str = "10.77.3.2";
const ZENOH_PORT: u16 = 7447;

/// Whether a TCP connection from `from` to `addr` ("ip:port") is made within 0.5 s.
fn reaches(from: &Netns, addr: String) -> bool {
    from.run_in(move || std::net::TcpStream::connect_timeout(&addr.parse().unwrap(), Duration::from_millis(500)).is_ok()).unwrap()
}

/// A path of three poses along x from `x0`, in odom, as rostopic's YAML.
fn path_yaml(x0: f64) -> String {
    let poses: Vec<String> = (0..3).map(|i| format!("{{header: {{frame_id: odom}}, pose: {{position: {{x: {}, y: 0.0, z: 0.0}}, orientation: {{w: 1.0}}}}}}", x0 + i as f64)).collect();
    format!("{{header: {{frame_id: odom}}, poses: [{}]}}", poses.join(", "))
}

fn wait_until(timeout: Duration, mut f: impl FnMut() -> bool) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    f()
}

#[test]
fn the_link_crosses_between_two_hosts_and_a_rogue_without_credentials_gets_nothing_through() {
    let tag = std::process::id();
    let uav_ns = Netns::create(&format!("snow_uav_{tag}")).unwrap();
    let ugv_ns = Netns::create(&format!("snow_ugv_{tag}")).unwrap();
    let rogue_ns = Netns::create(&format!("snow_rogue_{tag}")).unwrap();
    veth(&uav_ns, &format!("ua{tag}"), &format!("{UAV_IP}/24"), &ugv_ns, &format!("ug{tag}"), &format!("{UGV_IP}/24")).unwrap();
    veth(&rogue_ns, &format!("ro{tag}"), &format!("{ROGUE_IP}/24"), &ugv_ns, &format!("ur{tag}"), &format!("{UGV_ROGUE_SIDE_IP}/24")).unwrap();
    veth(&rogue_ns, &format!("rv{tag}"), &format!("{ROGUE_UAV_SIDE_IP}/24"), &uav_ns, &format!("uv{tag}"), &format!("{UAV_ROGUE_SIDE_IP}/24")).unwrap();
    // the rogue reaches both robots' radio addresses, each through an interface of its own
    rogue_ns.ip(&["route", "add", UGV_IP, "via", UGV_ROGUE_SIDE_IP]).unwrap();
    rogue_ns.ip(&["route", "add", UAV_IP, "via", UAV_ROGUE_SIDE_IP]).unwrap();

    // this test's own thread (and the node rosrust makes of it) lives on the UGV's host
    ugv_ns.enter().unwrap();
    let mut ugv = Ros::start_in(&ugv_ns, UGV_IP).unwrap();
    let mut uav = Ros::start_in(&uav_ns, UAV_IP).unwrap();
    // without a firewall the rogue reaches the masters; with it, only the UGV's Zenoh endpoint
    // comes in over the radio (the UAV's bridge connects out)
    assert!(reaches(&rogue_ns, format!("{UGV_IP}:{}", ugv.port)), "the UGV's master before the firewall");
    ugv_ns.firewall(&[&format!("ug{tag}"), &format!("ur{tag}")], &[ZENOH_PORT]).unwrap();
    uav_ns.firewall(&[&format!("ua{tag}"), &format!("uv{tag}")], &[]).unwrap();
    let dict = ugv.dir.join("link_users");
    std::fs::write(&dict, "uav:snow-test-secret\n").unwrap();
    let endpoint = format!("[tcp/{UGV_IP}:7447]");
    let ugv_bridge = ugv.launch("bridge", "snow_nav", "link_bridge.launch", &["role:=ugv", &format!("listen:={endpoint}"), &format!("dictionary_file:={}", dict.display())]).unwrap();
    let uav_bridge = uav.launch("bridge", "snow_nav", "link_bridge.launch", &["role:=uav", &format!("connect:={endpoint}"), "user:=uav", "password:=snow-test-secret"]).unwrap();

    ugv.join_as("two_hosts_test");
    let (beats, paths, received): (Arc<Mutex<usize>>, Arc<Mutex<Vec<Path>>>, Arc<Mutex<Option<LinkReceived>>>) = Default::default();
    let b = beats.clone();
    let _hb = rosrust::subscribe("/link/heartbeat", 20, move |_: Bool| *b.lock().unwrap() += 1).unwrap();
    let p = paths.clone();
    let _tr = rosrust::subscribe("/link/ugv/local_trajectory", 20, move |m: Path| p.lock().unwrap().push(m)).unwrap();
    let r = received.clone();
    let _rx = rosrust::subscribe("/link/received", 5, move |m: LinkReceived| *r.lock().unwrap() = Some(m)).unwrap();

    // the heartbeat, made by the UAV's bridge, arrives on the UGV's master
    assert!(wait_until(Duration::from_secs(30), || *beats.lock().unwrap() >= 10), "heartbeats: {}\nUGV bridge:\n{}\nUAV bridge:\n{}", beats.lock().unwrap(), ugv.log_tail("bridge"), uav.log_tail("bridge"));
    // a trajectory published on the UAV's master crosses with its poses
    let publisher = uav.spawn("traj", "rostopic", &["pub", "-r", "5", "/ugv/local_trajectory", "nav_msgs/Path", &path_yaml(1.0)]).unwrap();
    assert!(wait_until(Duration::from_secs(30), || paths.lock().unwrap().len() >= 5), "trajectories: {}\n{}", paths.lock().unwrap().len(), uav.log_tail("bridge"));
    {
        let got = paths.lock().unwrap();
        let xs: Vec<f64> = got[0].poses.iter().map(|s| s.pose.position.x).collect();
        assert_eq!(xs, vec![1.0, 2.0, 3.0]);
        assert_eq!(got[0].header.frame_id, "odom");
    }
    uav.stop(publisher);
    assert!(wait_until(Duration::from_secs(5), || received.lock().unwrap().as_ref().is_some_and(|r| r.msgs[0] >= 15)));
    let stats = received.lock().unwrap().clone().unwrap();
    assert!(stats.up);
    assert_eq!(stats.lost_msgs, [0; 3], "nothing lost on a link without faults");
    assert_eq!(stats.malformed_msgs, 0);
    assert!(stats.control_latency_p99_ms < 150.0, "control latency p99 {} ms", stats.control_latency_p99_ms);

    // the rogue: the same software, its own master, no credentials, the UGV's endpoint
    let mut rogue = Ros::start_in(&rogue_ns, ROGUE_IP).unwrap();
    let rogue_bridge = rogue.launch("bridge", "snow_nav", "link_bridge.launch", &["role:=uav", &format!("connect:={endpoint}")]).unwrap();
    let _rogue_traj = rogue.spawn("traj", "rostopic", &["pub", "-r", "5", "/ugv/local_trajectory", "nav_msgs/Path", &path_yaml(99.0)]).unwrap();
    let before = paths.lock().unwrap().len();
    let t0 = Instant::now();
    // every TCP port of both hosts (masters, rosout and the nodes' XML-RPC and TCPROS servers,
    // roscpp's on every address), at each of their addresses the rogue can route to
    let mut tried = 0;
    for (ns, addrs) in [(&ugv_ns, [UGV_IP, UGV_ROGUE_SIDE_IP]), (&uav_ns, [UAV_IP, UAV_ROGUE_SIDE_IP])] {
        let ports = ns.listening_tcp_ports().unwrap();
        assert!(ports.len() >= 6, "{}: {ports:?}", ns.name);
        for port in ports {
            for addr in addrs {
                let open = reaches(&rogue_ns, format!("{addr}:{port}"));
                let expected = std::ptr::eq(ns, &ugv_ns) && port == ZENOH_PORT && addr == UGV_IP;
                assert_eq!(open, expected, "the rogue and {addr}:{port} ({})", ns.name);
                tried += 1;
            }
        }
    }
    println!("the rogue reached none of {tried} ROS ports of the two hosts");
    std::thread::sleep(Duration::from_secs(8).saturating_sub(t0.elapsed()));
    assert!(rogue.is_running(rogue_bridge), "the rogue's bridge ran (and was refused):\n{}", rogue.log_tail("bridge"));
    let rogue_paths = paths.lock().unwrap()[before..].iter().filter(|p| p.poses.first().is_some_and(|s| s.pose.position.x == 99.0)).count();
    assert_eq!(rogue_paths, 0, "the rogue's trajectories reached the UGV's master");
    assert!(ugv.is_running(ugv_bridge) && uav.is_running(uav_bridge), "both bridges still run");
    let ugv_log = std::fs::read_to_string(ugv.dir.join("bridge.log")).unwrap();
    assert!(ugv_log.contains("UsrPwd extension"), "the UGV side logs the refused handshakes:\n{}", ugv.log_tail("bridge"));
    // the UAV's link still holds
    let n = *beats.lock().unwrap();
    assert!(wait_until(Duration::from_secs(5), || *beats.lock().unwrap() >= n + 5), "heartbeats stopped after the rogue");
    drop(rogue);
    drop(uav);
    drop(ugv);
}

/// The UGV's controller across the link, through the radio's relay: it drives while the link is
/// up, stops within 0.5 s (its watchdog's `timeout_s` after the last heartbeat) of a 10 s
/// outage's start, and drives on when the link returns.
#[test]
fn the_ugv_stops_when_the_link_goes_down_and_drives_on_when_it_returns() {
    const DOWN_AT_S: f64 = 12.0;
    const DOWN_FOR_S: f64 = 10.0;
    let tag = std::process::id();
    let uav_ns = Netns::create(&format!("snow_uav_{tag}")).unwrap();
    let ugv_ns = Netns::create(&format!("snow_ugv_{tag}")).unwrap();
    veth(&uav_ns, &format!("ua{tag}"), &format!("{UAV_IP}/24"), &ugv_ns, &format!("ug{tag}"), &format!("{UGV_IP}/24")).unwrap();
    ugv_ns.enter().unwrap();
    let mut ugv = Ros::start_in(&ugv_ns, UGV_IP).unwrap();
    let mut uav = Ros::start_in(&uav_ns, UAV_IP).unwrap();
    let dict = ugv.dir.join("link_users");
    std::fs::write(&dict, "uav:snow-test-secret\n").unwrap();
    let pursuit = ugv.launch("ugv", "snow_nav", "ugv.launch", &[&format!("listen:=[tcp/{UGV_IP}:7447]"), &format!("dictionary_file:={}", dict.display())]).unwrap();
    ugv.join_as("two_hosts_outage_test");
    let cmds: Arc<Mutex<Vec<(Instant, f64)>>> = Default::default();
    let c = cmds.clone();
    let _cmd = rosrust::subscribe("/ugv/cmd_vel", 100, move |m: snow_msgs::msg::geometry_msgs::Twist| c.lock().unwrap().push((Instant::now(), m.linear.x))).unwrap();

    // the UAV side: what the planner and the tracker would send, at 10 Hz
    let poses: Vec<String> = (0..25).map(|i| format!("{{header: {{frame_id: odom}}, pose: {{position: {{x: {i}.0}}, orientation: {{w: 1.0}}}}}}")).collect();
    let traj = format!("{{header: {{frame_id: odom}}, poses: [{}]}}", poses.join(", "));
    uav.spawn("traj", "rostopic", &["pub", "-r", "10", "/ugv/local_trajectory", "nav_msgs/Path", &traj]).unwrap();
    let odom = "{header: {stamp: now, frame_id: odom}, child_frame_id: ugv/base_link, pose: {pose: {orientation: {w: 1.0}}}}";
    uav.spawn("odom", "rostopic", &["pub", "-s", "-r", "10", "/ugv/odometry", "nav_msgs/Odometry", odom]).unwrap();
    uav.spawn("tracking", "rostopic", &["pub", "-r", "2", "/ugv/tracking", "std_msgs/Bool", "{data: true}"]).unwrap();
    // the radio: 50 +- 20 ms, 250 kB/s, down for 10 s after 12 s
    let cfg = RelayConfig { latency_ms: 50.0, jitter_ms: 20.0, bandwidth_kbps: 2000.0, outages: vec![[DOWN_AT_S, DOWN_FOR_S]], ..Default::default() };
    let upstream: std::net::SocketAddr = format!("{UGV_IP}:7447").parse().unwrap();
    let relay = uav_ns.run_in(|| relay::start(std::net::TcpListener::bind("127.0.0.1:0").unwrap(), upstream, cfg).unwrap()).unwrap();
    let _bridge = uav.launch("bridge", "snow_nav", "link_bridge.launch", &["role:=uav", &format!("connect:=[tcp/{}]", relay.addr), "user:=uav", "password:=snow-test-secret"]).unwrap();

    let down = relay.started + Duration::from_secs_f64(DOWN_AT_S);
    let up = down + Duration::from_secs_f64(DOWN_FOR_S);
    std::thread::sleep((up + Duration::from_secs(8)).saturating_duration_since(Instant::now()));
    assert!(ugv.is_running(pursuit), "ugv.launch died:\n{}", ugv.log_tail("ugv"));
    let cmds = cmds.lock().unwrap().clone();
    let moving = |v: f64| v > 0.05;
    let before: Vec<f64> = cmds.iter().filter(|(t, _)| *t < down && *t + Duration::from_secs(2) > down).map(|c| c.1).collect();
    assert!(!before.is_empty() && before.iter().all(|&v| moving(v)), "driving in the 2 s before the outage: {before:?}\nUGV:\n{}\nUAV bridge:\n{}", ugv.log_tail("ugv"), uav.log_tail("bridge"));
    let stopped = cmds.iter().find(|(t, v)| *t >= down && !moving(*v)).expect("a stop after the link went down").0;
    let stop_s = stopped.duration_since(down).as_secs_f64();
    assert!(stop_s <= 0.6, "stopped {stop_s:.2} s after the link went down");
    let moved_while_down = cmds.iter().filter(|(t, v)| *t > stopped && *t < up && moving(*v)).count();
    assert_eq!(moved_while_down, 0, "commands to drive while the link was down");
    let resumed = cmds.iter().find(|(t, v)| *t >= up && moving(*v)).map(|c| c.0.duration_since(up).as_secs_f64());
    let resumed = resumed.unwrap_or_else(|| panic!("no drive after the link returned\nUGV:\n{}", ugv.log_tail("ugv")));
    assert!(resumed < 5.0, "drove on {resumed:.2} s after the link returned");
    println!("stopped {stop_s:.3} s after the link went down, drove on {resumed:.3} s after it returned");
}
