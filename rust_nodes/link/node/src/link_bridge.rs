//! link_bridge: one robot's end of the UAV-UGV link on Eclipse Zenoh (snow_link), between its
//! own ROS master and the other robot's bridge.
//!
//! role uav: takes every topic of snow_mission::CHANNELS from its master (checked as link_node
//! checks them), holds map updates and telemetry to the budget (full costmaps only when the UGV
//! side asks for one), adds the heartbeat at heartbeat_hz, and puts each message's ROS
//! serialisation on its key expression at its class's priority; /link/stats
//! (snow_nav_msgs/LinkStats) counts what it offered, sent and dropped.
//! role ugv: publishes what arrives under `prefix` (/ugv/odometry -> /link/ugv/odometry;
//! /link/heartbeat as itself) with the same types, after the same checks; drops what is stale,
//! repeated or malformed, with a rate-limited error; asks for a full costmap while it has none
//! or has missed an update; /link/received (snow_nav_msgs/LinkReceived) counts it.
//! Both, where `sim_wires` names endpoints: the simulator's /clock to the UGV host and the UGV's
//! /ugv/cmd_vel back, on a second session outside the radio.
//!
//! Parameters: config/link_bridge.yaml (every field with its default).
use rosrust::{ros_err, ros_info, ros_warn};
use snow_link::config::{zenoh_config, Endpoints};
use snow_link::envelope::{self, Envelope};
use snow_link::{keys, qos, BridgeParams, Receiver, Role, Verdict};
use snow_mission::link::{Link, Packet};
use snow_mission::{channel_of, Class, MapChannel, CHANNELS};
use snow_mission_node::crossing::{self, each_channel, Check, Outbox, Side};
use snow_msgs::msg::geometry_msgs::Twist;
use snow_msgs::msg::rosgraph_msgs::Clock;
use snow_msgs::msg::snow_nav_msgs::{LinkReceived, LinkStats, MapUpdate};
use snow_msgs::msg::std_msgs::{Bool, Header};
use snow_msgs::RosMsg;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use zenoh::Wait;

fn open(ends: &Endpoints, auth: &snow_link::config::Auth, what: &str) -> zenoh::Session {
    let session = zenoh_config(ends, auth).and_then(|c| zenoh::open(c).wait().map_err(|e| e.to_string()));
    match session {
        Ok(s) => {
            ros_info!("link_bridge: {what} session, listening on {:?}, connecting to {:?}", ends.listen, ends.connect);
            s
        }
        Err(e) => {
            ros_err!("link_bridge: cannot open the {what} session: {e}");
            std::process::exit(2);
        }
    }
}

/// Whether the peer's bridge is connected now; logs when that changes (`was`: the last answer).
fn peer_up(session: &zenoh::Session, was: &mut Option<bool>, peer: &str) -> bool {
    let up = session.info().peers_zid().wait().count() > 0;
    if *was != Some(up) {
        if up {
            ros_info!("link_bridge: the {peer}'s bridge is connected");
        } else {
            ros_warn!("link_bridge: no {peer} bridge connected");
        }
        *was = Some(up);
    }
    up
}

fn ros_ns() -> u64 {
    rosrust::now().nanos().max(0) as u64
}

// ---------------------------------------------------------------- UAV side

struct Uav {
    link: Link,
    map: MapChannel,
    seq: Vec<u64>,
}

impl Outbox for Uav {
    fn outbox(&mut self) -> (&mut Link, &mut MapChannel) {
        (&mut self.link, &mut self.map)
    }
}

struct UavSide {
    st: Arc<Mutex<Uav>>,
    kick: mpsc::Sender<()>,
    subs: Vec<rosrust::Subscriber>,
}

impl Side for UavSide {
    fn channel<T: rosrust::Message>(&mut self, i: usize, _latch: bool, check: Check<T>) {
        let (topic, class, _) = CHANNELS[i];
        if topic == "/link/heartbeat" {
            return;
        }
        let (st, kick, check) = (self.st.clone(), Mutex::new(self.kick.clone()), Mutex::new(check));
        let sub = rosrust::subscribe(topic, 20, move |m: T| {
            if crossing::offer("link_bridge", i, &m, &check, &st) && class == Class::Control {
                let _ = kick.lock().unwrap().send(());
            }
        });
        match sub {
            Ok(s) => self.subs.push(s),
            Err(e) => {
                ros_err!("link_bridge: cannot subscribe {topic}: {e}");
            }
        }
    }
}

fn run_uav(params: &BridgeParams, radio: &zenoh::Session) {
    let st = Arc::new(Mutex::new(Uav { link: Link::new(params.budget_link()), map: MapChannel::new(), seq: vec![0; CHANNELS.len()] }));
    let (kick, woken) = mpsc::channel();
    let mut side = UavSide { st: st.clone(), kick, subs: Vec::new() };
    each_channel(&mut side);
    let publishers: Vec<zenoh::pubsub::Publisher> = (0..CHANNELS.len())
        .map(|i| {
            let q = qos::of_channel(i);
            radio.declare_publisher(keys::key_of(i)).priority(q.priority).congestion_control(q.congestion).reliability(q.reliability).express(q.express).wait().expect("a publisher on a valid key")
        })
        .collect();
    let s1 = st.clone();
    let _need_full = radio
        .declare_subscriber(keys::NEED_FULL)
        .callback(move |_| {
            let mut s = s1.lock().unwrap();
            if !s.map.need_full {
                s.map.need_full = true;
                ros_info!("link_bridge: the UGV side asks for a full costmap");
            }
        })
        .wait()
        .expect("a subscriber on a valid key");
    let stats_pub = rosrust::publish::<LinkStats>("/link/stats", 2).unwrap();
    let heartbeat = channel_of("/link/heartbeat").unwrap();
    let hb_bytes = Bool { data: true }.encode_vec().unwrap();
    let tick = Duration::from_secs_f64(1.0 / params.tick_hz.max(1.0));
    let (mut last_hb, mut last_stats, mut was_up) = (f64::NEG_INFINITY, f64::NEG_INFINITY, None);
    while rosrust::is_ok() {
        let _ = woken.recv_timeout(tick);
        let now = rosrust::now();
        let t = now.seconds();
        if t <= 0.0 {
            continue;
        }
        let mut s = st.lock().unwrap();
        if t - last_hb >= 1.0 / params.heartbeat_hz.max(0.1) {
            s.link.offer(Packet { class: Class::Control, channel: heartbeat, bytes: hb_bytes.clone(), t }, true);
            last_hb = t;
        }
        let out: Vec<(Packet, Envelope)> = s
            .link
            .tick(t)
            .into_iter()
            .map(|p| {
                let seq = s.seq[p.channel];
                s.seq[p.channel] += 1;
                let env = Envelope { seq, ros_ns: (p.t * 1e9).max(0.0) as u64, wall_ns: 0 };
                (p, env)
            })
            .collect();
        drop(s);
        for (p, mut env) in out {
            env.wall_ns = envelope::wall_ns();
            if let Err(e) = publishers[p.channel].put(p.bytes).attachment(env.to_bytes().to_vec()).wait() {
                snow_msgs::log::error("put", format!("link_bridge: cannot send {}: {e}", CHANNELS[p.channel].0));
            }
        }
        if t - last_stats >= 1.0 / params.stats_hz.max(0.01) {
            last_stats = t;
            let up = peer_up(radio, &mut was_up, "UGV");
            let s = st.lock().unwrap();
            let l = &s.link;
            let q = |c: Class| l.queued(c) as u64;
            let _ = stats_pub.send(LinkStats {
                header: Header { seq: 0, stamp: now, frame_id: String::new() },
                up,
                budget_bytes_per_s: l.cfg.budget_bytes_per_s,
                offered_bytes: l.stats.offered_bytes,
                sent_bytes: l.stats.sent_bytes,
                sent_msgs: l.stats.sent_msgs,
                lost_msgs: [0; 3],
                dropped_msgs: l.stats.dropped_msgs,
                queued_msgs: [q(Class::Control), q(Class::Map), q(Class::Telemetry)],
                stream_bytes: s.map.stream_bytes,
            });
        }
    }
    drop(side.subs);
}

// ---------------------------------------------------------------- UGV side

type Deliver = Box<dyn FnMut(&[u8]) -> Result<(), String> + Send>;

struct UgvSide {
    prefix: String,
    deliver: Vec<Option<Deliver>>,
}

impl Side for UgvSide {
    fn channel<T: rosrust::Message>(&mut self, i: usize, latch: bool, mut check: Check<T>) {
        let topic = CHANNELS[i].0;
        let out = if topic == "/link/heartbeat" { topic.to_string() } else { format!("{}{topic}", self.prefix) };
        let mut publ = match rosrust::publish::<T>(&out, 10) {
            Ok(p) => p,
            Err(e) => {
                ros_err!("link_bridge: cannot advertise {out}: {e}");
                return;
            }
        };
        publ.set_latching(latch);
        self.deliver[i] = Some(Box::new(move |b: &[u8]| {
            let m = T::decode_slice(b).map_err(|e| format!("does not decode as {}: {e}", T::msg_type()))?;
            check(&m)?;
            publ.send(m).map_err(|e| e.to_string())
        }));
    }
}

struct Ugv {
    receiver: Receiver,
    deliver: Vec<Option<Deliver>>,
    /// `need_full`: no full costmap has arrived, or an update was missed since the last.
    map: MapChannel,
}

fn run_ugv(params: &BridgeParams, radio: &zenoh::Session) {
    let mut side = UgvSide { prefix: params.prefix.clone(), deliver: (0..CHANNELS.len()).map(|_| None).collect() };
    each_channel(&mut side);
    let Some(controller) = snow_link::receive::planner_index(&params.controller_input) else {
        ros_err!("link_bridge: controller_input {:?} is not one of {:?}", params.controller_input, snow_link::receive::PLANNER);
        std::process::exit(2);
    };
    let st = Arc::new(Mutex::new(Ugv { receiver: Receiver::new(params.budget.max_age_s, controller), deliver: side.deliver, map: MapChannel::new() }));
    let (costmap, updates) = (channel_of("/map/costmap").unwrap(), channel_of("/map/updates").unwrap());
    let s1 = st.clone();
    let _sub = radio
        .declare_subscriber(format!("{}/**", keys::ROOT))
        .callback(move |sample| {
            let key = sample.key_expr().as_str();
            if key == keys::NEED_FULL {
                return;
            }
            let mut s = s1.lock().unwrap();
            let bad = |s: &mut Ugv, what: String| {
                s.receiver.stats.malformed += 1;
                snow_msgs::log::error("malformed", format!("link_bridge: dropping a sample on {key}: {what}"));
            };
            let Some(i) = keys::channel_of_key(key) else {
                return bad(&mut s, "not a channel".into());
            };
            let env = match sample.attachment().map(|a| Envelope::from_bytes(&a.to_bytes())) {
                Some(Ok(e)) => e,
                Some(Err(e)) => return bad(&mut s, e),
                None => return bad(&mut s, "no envelope".into()),
            };
            let bytes = sample.payload().to_bytes();
            match s.receiver.accept(i, &env, bytes.len(), ros_ns(), envelope::wall_ns()) {
                Verdict::Deliver => {}
                Verdict::Late(age) => {
                    snow_msgs::log::warn("late", format!("link_bridge: dropping {} {age:.2} s old (max_age_s {})", CHANNELS[i].0, s.receiver.max_age_s[CHANNELS[i].1 as usize]));
                    return;
                }
                Verdict::Repeated => return,
            }
            let Some(deliver) = s.deliver[i].as_mut() else {
                return;
            };
            if let Err(e) = deliver(&bytes) {
                return bad(&mut s, e);
            }
            if i == costmap {
                s.map.need_full = false;
            } else if i == updates {
                if let Ok(u) = MapUpdate::decode_slice(&bytes) {
                    s.map.delivered_update(u.revision);
                }
            }
        })
        .wait()
        .expect("a subscriber on a valid key");
    let received_pub = rosrust::publish::<LinkReceived>("/link/received", 2).unwrap();
    let (mut last_ask, mut last_stats, mut was_up) = (std::time::Instant::now() - Duration::from_secs(10), std::time::Instant::now(), None);
    while rosrust::is_ok() {
        std::thread::sleep(Duration::from_millis(100));
        let up = peer_up(radio, &mut was_up, "UAV");
        let need_full = st.lock().unwrap().map.need_full;
        if up && need_full && last_ask.elapsed() >= Duration::from_secs(1) {
            last_ask = std::time::Instant::now();
            let q = qos::of(Class::Control);
            if let Err(e) = radio.put(keys::NEED_FULL, Vec::<u8>::new()).priority(q.priority).congestion_control(q.congestion).wait() {
                snow_msgs::log::error("put", format!("link_bridge: cannot ask for a full costmap: {e}"));
            }
        }
        if last_stats.elapsed().as_secs_f64() >= 1.0 / params.stats_hz.max(0.01) {
            last_stats = std::time::Instant::now();
            let s = st.lock().unwrap();
            let r = &s.receiver;
            let _ = received_pub.send(LinkReceived {
                header: Header { seq: 0, stamp: rosrust::now(), frame_id: String::new() },
                up,
                msgs: r.stats.msgs,
                bytes: r.stats.bytes,
                lost_msgs: r.stats.lost,
                late_msgs: r.stats.late,
                repeated_msgs: r.stats.repeated,
                malformed_msgs: r.stats.malformed,
                control_latency_p50_ms: r.control_latency_ms(0.5).unwrap_or(f64::NAN),
                control_latency_p99_ms: r.control_latency_ms(0.99).unwrap_or(f64::NAN),
                trajectory_latency_p50_ms: r.planner_latency_ms(0, 0.5).unwrap_or(f64::NAN),
                trajectory_latency_p99_ms: r.planner_latency_ms(0, 0.99).unwrap_or(f64::NAN),
                path_latency_p50_ms: r.planner_latency_ms(1, 0.5).unwrap_or(f64::NAN),
                path_latency_p99_ms: r.planner_latency_ms(1, 0.99).unwrap_or(f64::NAN),
            });
        }
    }
}

// ---------------------------------------------------------------- the simulation's wires

/// `from` on this master -> key on the wires session; key -> `to` on this master.
struct Wires {
    _subs: Vec<rosrust::Subscriber>,
    _zsubs: Vec<zenoh::pubsub::Subscriber<()>>,
}

fn wire_out<T: rosrust::Message>(wires: &zenoh::Session, topic: &'static str, key: &'static str) -> rosrust::Subscriber {
    let q = qos::of(Class::Control);
    let publ = wires.declare_publisher(key).priority(q.priority).congestion_control(q.congestion).express(true).wait().expect("a publisher on a valid key");
    rosrust::subscribe(topic, 10, move |m: T| {
        if let Ok(b) = m.encode_vec() {
            let _ = publ.put(b).wait();
        }
    })
    .unwrap()
}

fn wire_in<T: rosrust::Message>(wires: &zenoh::Session, key: &'static str, topic: &'static str) -> zenoh::pubsub::Subscriber<()> {
    let publ = rosrust::publish::<T>(topic, 10).unwrap();
    wires
        .declare_subscriber(key)
        .callback(move |s| match T::decode_slice(&s.payload().to_bytes()) {
            Ok(m) => {
                let _ = publ.send(m);
            }
            Err(e) => snow_msgs::log::error("wires", format!("link_bridge: dropping a sample on {key}: {e}")),
        })
        .wait()
        .expect("a subscriber on a valid key")
}

fn sim_wires(role: Role, wires: &zenoh::Session) -> Wires {
    match role {
        Role::Uav => Wires { _subs: vec![wire_out::<Clock>(wires, "/clock", keys::SIM_CLOCK)], _zsubs: vec![wire_in::<Twist>(wires, keys::SIM_CMD_VEL, "/ugv/cmd_vel")] },
        Role::Ugv => Wires { _subs: vec![wire_out::<Twist>(wires, "/ugv/cmd_vel", keys::SIM_CMD_VEL)], _zsubs: vec![wire_in::<Clock>(wires, keys::SIM_CLOCK, "/clock")] },
    }
}

fn main() {
    snow_msgs::init_logging();
    // Zenoh's own log (RUST_LOG overrides): warnings, and the handshakes this side refused (a
    // peer without the credentials), which Zenoh logs at debug
    zenoh::init_log_from_env_or("warn,zenoh_transport::unicast::establishment::accept=debug");
    rosrust::init("link_bridge");
    let params: BridgeParams = snow_msgs::node_params("config/link_bridge.yaml");
    let radio = open(&params.zenoh, &params.auth, "radio");
    // the wires are the simulation's, between namespaces its harness made: no authentication
    let wires_session = (!params.sim_wires.listen.is_empty() || !params.sim_wires.connect.is_empty()).then(|| open(&params.sim_wires, &Default::default(), "simulation's wires"));
    let _wires = wires_session.as_ref().map(|w| sim_wires(params.role, w));
    match params.role {
        Role::Uav => run_uav(&params, &radio),
        Role::Ugv => run_ugv(&params, &radio),
    }
}
