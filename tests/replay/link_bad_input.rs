//! link_bridge's UGV side under bad samples from the radio: an authenticated peer (this test's
//! own Zenoh session, on loopback) sends, among good trajectories, truncated bytes, another
//! type's bytes, a sample without its envelope or with a short one, a key that is no channel,
//! and a trajectory with a NaN pose. Each is dropped and counted as malformed with a
//! rate-limited error; the good ones before and after are published; the bridge keeps running.
use snow_link::config::{zenoh_config, Auth, Endpoints};
use snow_link::envelope::{wall_ns, Envelope};
use snow_msgs::msg::nav_msgs::Path;
use snow_msgs::msg::snow_nav_msgs::LinkReceived;
use snow_msgs::msg::std_msgs::{Bool, Header};
use snow_msgs::RosMsg;
use snow_nav_tests::Ros;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use zenoh::Wait;

fn path(x: f64) -> Path {
    let poses: Vec<[f64; 3]> = (0..3).map(|i| [x + i as f64, 0.0, 0.0]).collect();
    snow_msgs::grid::path_msg(&poses, Header { frame_id: "odom".into(), ..Default::default() })
}

#[test]
fn malformed_samples_are_dropped_and_counted_and_the_good_ones_still_cross() {
    let mut ros = Ros::start().unwrap();
    let port = snow_msgs::roscore::free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let bridge = ros.launch("bridge", "snow_nav", "link_bridge.launch", &["role:=ugv", &format!("listen:=[{endpoint}]")]).unwrap();
    ros.join_as("link_bad_input_test");
    let (paths, received): (Arc<Mutex<Vec<Path>>>, Arc<Mutex<Option<LinkReceived>>>) = Default::default();
    let p = paths.clone();
    let _tr = rosrust::subscribe("/link/ugv/local_trajectory", 20, move |m: Path| p.lock().unwrap().push(m)).unwrap();
    let r = received.clone();
    let _rx = rosrust::subscribe("/link/received", 5, move |m: LinkReceived| *r.lock().unwrap() = Some(m)).unwrap();
    ros.wait_for("/link/received", true, None, Duration::from_secs(30)).unwrap();

    let ends = Endpoints { listen: vec![], connect: vec![endpoint.clone()] };
    let session = zenoh::open(zenoh_config(&ends, &Auth::default()).unwrap()).wait().unwrap();
    let key = "snow/link/ugv/local_trajectory";
    let mut seq = 0u64;
    let put = |key: &str, bytes: Vec<u8>, attachment: Option<Vec<u8>>| {
        let mut b = session.put(key, bytes);
        if let Some(a) = attachment {
            b = b.attachment(a);
        }
        b.wait().unwrap();
        std::thread::sleep(Duration::from_millis(100));
    };
    let mut env = || {
        seq += 1;
        Some(Envelope { seq, ros_ns: rosrust::now().nanos() as u64, wall_ns: wall_ns() }.to_bytes().to_vec())
    };
    // the peer's session may take a moment to be routed: a good one until it arrives
    let t0 = Instant::now();
    while paths.lock().unwrap().is_empty() {
        assert!(t0.elapsed() < Duration::from_secs(30), "no good trajectory crossed\n{}", ros.log_tail("bridge"));
        put(key, path(1.0).encode_vec().unwrap(), env());
    }
    let good = path(1.0).encode_vec().unwrap();
    put(key, good[..good.len() / 2].to_vec(), env()); // truncated
    put(key, Bool { data: true }.encode_vec().unwrap(), env()); // another type's bytes
    put(key, good.clone(), None); // no envelope
    put(key, good.clone(), Some(vec![1, 2, 3, 4, 5])); // a short envelope
    put("snow/link/ugv/cmd_vel", good.clone(), env()); // no such channel
    let mut nan = path(1.0);
    nan.poses[1].pose.position.y = f64::NAN;
    put(key, nan.encode_vec().unwrap(), env()); // fails the channel's checks
    let n_before = paths.lock().unwrap().len();
    put(key, path(5.0).encode_vec().unwrap(), env());
    let t0 = Instant::now();
    while paths.lock().unwrap().len() == n_before {
        assert!(t0.elapsed() < Duration::from_secs(10), "the good trajectory after the bad ones did not cross");
        std::thread::sleep(Duration::from_millis(50));
    }
    assert_eq!(paths.lock().unwrap().last().unwrap().poses[0].pose.position.x, 5.0);
    assert!(paths.lock().unwrap().iter().all(|p| p.poses.iter().all(|s| s.pose.position.y.is_finite())), "a NaN pose was published");
    let t0 = Instant::now();
    let stats = loop {
        let s = received.lock().unwrap().clone();
        if let Some(s) = s.filter(|s| s.malformed_msgs >= 6) {
            break s;
        }
        assert!(t0.elapsed() < Duration::from_secs(10), "malformed count: {:?}", received.lock().unwrap().as_ref().map(|s| s.malformed_msgs));
        std::thread::sleep(Duration::from_millis(100));
    };
    assert_eq!(stats.malformed_msgs, 6);
    assert!(ros.is_running(bridge), "the bridge died");
    let log = std::fs::read_to_string(ros.dir.join("bridge.log")).unwrap();
    assert!(log.contains("link_bridge: dropping a sample on snow/link/ugv/local_trajectory"), "no error logged:\n{}", ros.log_tail("bridge"));
    let lines = log.lines().filter(|l| l.contains("link_bridge: dropping a sample")).count();
    assert!(lines < 6, "{lines} lines for 6 bad samples in a second: not rate-limited");
}
