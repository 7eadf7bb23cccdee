//! link_node: the radio link between the UAV side (where perception, mapping and planning run)
//! and the UGV side (its controller), with snow_mission::link's priority queue (control > map
//! updates > telemetry), bandwidth budget, loss, latency and outages.
//!
//! Every topic of snow_mission::CHANNELS is taken on the UAV side and re-published on the
//! UGV side as `prefix` + its name (/ugv/odometry -> /link/ugv/odometry) when the link delivers
//! it; /link/heartbeat (std_msgs/Bool) arrives at heartbeat_hz while the link is up. Full
//! costmaps cross only when the UGV side has none or missed an update. /link/set_up
//! (std_msgs/Bool) takes the link down (false) and up again; /link/stats
//! (snow_nav_msgs/LinkStats) counts bytes per class at 1 Hz.
//!
//! Parameters: config/link.yaml (every field with its default).
use rosrust::{ros_err_throttle, ros_info, ros_warn};
use snow_mission::link::{Link, Packet};
use snow_mission::{channel_of, Class, MapChannel, CHANNELS};
use snow_mission_node::crossing::{self, each_channel, Check, Outbox, Side};
use snow_mission_node::LinkParams;
use snow_msgs::msg::snow_nav_msgs::{LinkStats, MapUpdate};
use snow_msgs::msg::std_msgs::{Bool, Header};
use snow_msgs::RosMsg;
use std::sync::{Arc, Mutex};

struct State {
    link: Link,
    map: MapChannel,
}

impl Outbox for State {
    fn outbox(&mut self) -> (&mut Link, &mut MapChannel) {
        (&mut self.link, &mut self.map)
    }
}

type Deliver = Box<dyn Fn(&[u8]) + Send + Sync>;

/// link_node's end of each channel: subscribed on the UAV side, published on the UGV side.
struct Ends {
    st: Arc<Mutex<State>>,
    prefix: String,
    subs: Vec<rosrust::Subscriber>,
    /// By channel.
    deliver: Vec<Option<Deliver>>,
}

impl Side for Ends {
    /// Subscribe channel `i` on the UAV side and make its UGV-side publisher.
    fn channel<T: rosrust::Message>(&mut self, i: usize, latch: bool, check: Check<T>) {
        let check = Mutex::new(check);
        let topic = CHANNELS[i].0;
        let out = if topic == "/link/heartbeat" { topic.to_string() } else { format!("{}{topic}", self.prefix) };
        let mut publ = rosrust::publish::<T>(&out, 10).unwrap();
        publ.set_latching(latch);
        let st = self.st.clone();
        if topic != "/link/heartbeat" {
            let sub = rosrust::subscribe(topic, 20, move |m: T| {
                crossing::offer("link", i, &m, &check, &st);
            })
            .unwrap();
            self.subs.push(sub);
        }
        self.deliver[i] = Some(Box::new(move |b: &[u8]| match T::decode_slice(b) {
            Ok(m) => {
                let _ = publ.send(m);
            }
            Err(e) => {
                ros_err_throttle!(5.0, "link: a delivered message of {} does not decode: {e}", CHANNELS[i].0);
            }
        }));
    }
}

fn main() {
    snow_msgs::init_logging();
    rosrust::init("link");
    let params: LinkParams = snow_msgs::node_params("config/link.yaml");
    let st = Arc::new(Mutex::new(State { link: Link::new(params.link.clone()), map: MapChannel::new() }));
    let mut ends = Ends { st: st.clone(), prefix: params.prefix.clone(), subs: Vec::new(), deliver: (0..CHANNELS.len()).map(|_| None).collect() };
    each_channel(&mut ends);
    let updates = channel_of("/map/updates").unwrap();
    let heartbeat = channel_of("/link/heartbeat").unwrap();
    let s1 = st.clone();
    let _up = rosrust::subscribe("/link/set_up", 2, move |m: Bool| {
        let mut s = s1.lock().unwrap();
        if s.link.forced_down == m.data {
            s.link.forced_down = !m.data;
            ros_warn!("link: commanded {}", if m.data { "up" } else { "down" });
        }
    })
    .unwrap();
    let stats_pub = rosrust::publish::<LinkStats>("/link/stats", 2).unwrap();
    ros_info!(
        "link: {:.0} kB/s, loss {:.1} %, latency {:.0} ms, {} scheduled outages; UGV side under {}",
        params.link.budget_bytes_per_s / 1e3, params.link.loss * 100.0, params.link.latency_s * 1e3, params.link.outages.len(), params.prefix
    );
    let mut rate = snow_msgs::rate::Rate::new(params.tick_hz.max(1.0));
    let (mut last_hb, mut last_stats, mut was_up) = (f64::NEG_INFINITY, f64::NEG_INFINITY, true);
    let hb_bytes = Bool { data: true }.encode_vec().unwrap();
    while rosrust::is_ok() {
        let now = rosrust::now();
        let t = now.seconds();
        if t <= 0.0 {
            rate.sleep();
            continue;
        }
        let mut s = st.lock().unwrap();
        if t - last_hb >= 1.0 / params.heartbeat_hz.max(0.1) {
            s.link.offer(Packet { class: Class::Control, channel: heartbeat, bytes: hb_bytes.clone(), t }, true);
            last_hb = t;
        }
        let up = s.link.is_up(t);
        if up != was_up {
            if up {
                ros_info!("link: up again at {t:.1} s");
            } else {
                ros_warn!("link: down at {t:.1} s");
            }
            was_up = up;
        }
        for pkt in s.link.tick(t) {
            if pkt.channel == updates {
                if let Ok(u) = MapUpdate::decode_slice(&pkt.bytes) {
                    s.map.delivered_update(u.revision);
                }
            }
            if let Some(d) = &ends.deliver[pkt.channel] {
                d(&pkt.bytes);
            }
        }
        if t - last_stats >= 1.0 {
            last_stats = t;
            let l = &s.link;
            let q = |c: Class| l.queued(c) as u64;
            let msg = LinkStats {
                header: Header { seq: 0, stamp: now, frame_id: String::new() },
                up,
                budget_bytes_per_s: l.cfg.budget_bytes_per_s,
                offered_bytes: l.stats.offered_bytes,
                sent_bytes: l.stats.sent_bytes,
                sent_msgs: l.stats.sent_msgs,
                lost_msgs: l.stats.lost_msgs,
                dropped_msgs: l.stats.dropped_msgs,
                queued_msgs: [q(Class::Control), q(Class::Map), q(Class::Telemetry)],
                stream_bytes: s.map.stream_bytes,
            };
            let _ = stats_pub.send(msg);
        }
        drop(s);
        rate.sleep();
    }
    drop(ends.subs);
}
