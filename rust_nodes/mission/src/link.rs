//! The UAV-UGV radio link as link_node runs it: an explicit priority queue (control before map
//! updates before telemetry, as the paper's message-queue architecture), a token-bucket
//! bandwidth budget, random loss, latency, scheduled and commanded outages.
//!
//! Strict priority: a lower class is sent only when every higher class's queue is empty, and a
//! message that does not fit the budget waits (it is not overtaken). "Latest only" channels
//! (poses, paths, telemetry) keep one queued message, the newest; map updates are deltas and keep
//! them all. Messages older than their class's `max_age_s` are dropped unsent: a stale command is
//! worse than none (the UGV's watchdog stops it instead). Messages larger than `mtu_bytes` go
//! as fragments, so a full grid cannot hold a command back for seconds; a lost fragment loses
//! its message. Seeded: one seed, one run.
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::{HashMap, VecDeque};

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Class {
    Control = 0,
    Map = 1,
    Telemetry = 2,
}

impl Class {
    pub const ALL: [Class; 3] = [Class::Control, Class::Map, Class::Telemetry];
    pub fn name(&self) -> &'static str {
        match self {
            Class::Control => "control",
            Class::Map => "map",
            Class::Telemetry => "telemetry",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LinkConfig {
    /// Bandwidth budget (bytes/s) and the token bucket's depth (bytes).
    pub budget_bytes_per_s: f64,
    pub burst_bytes: f64,
    /// Framing per message (bytes, counted against the budget).
    pub overhead_bytes: usize,
    /// Probability that a sent message is lost.
    pub loss: f64,
    /// One-way latency (s).
    pub latency_s: f64,
    /// Scheduled outages: [start, duration] in ROS time (s).
    pub outages: Vec<[f64; 2]>,
    /// Largest fragment (bytes).
    pub mtu_bytes: usize,
    /// Queued messages (fragments) per class at most (the oldest go first).
    pub queue_limit: usize,
    /// Messages older than this are dropped unsent: control, map, telemetry (s).
    pub max_age_s: [f64; 3],
    pub seed: u64,
}

impl Default for LinkConfig {
    fn default() -> Self {
        LinkConfig {
            budget_bytes_per_s: 250_000.0,
            burst_bytes: 64_000.0,
            overhead_bytes: 32,
            loss: 0.0,
            latency_s: 0.02,
            outages: Vec::new(),
            mtu_bytes: 8_000,
            queue_limit: 400,
            max_age_s: [0.5, 30.0, 2.0],
            seed: 1,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Packet {
    pub class: Class,
    /// Which topic (the node's index).
    pub channel: usize,
    pub bytes: Vec<u8>,
    /// When it was offered (s).
    pub t: f64,
}

/// One piece of a fragmented message: (message number, index, count).
type Frag = (u64, u32, u32);

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Stats {
    /// Per class: offered to the link, sent (bytes and messages, framing included in bytes), lost
    /// on the way, dropped unsent (stale or queue overflow).
    pub offered_bytes: [u64; 3],
    pub sent_bytes: [u64; 3],
    pub sent_msgs: [u64; 3],
    pub lost_msgs: [u64; 3],
    pub dropped_msgs: [u64; 3],
}

pub struct Link {
    pub cfg: LinkConfig,
    queues: [VecDeque<(Packet, Option<Frag>)>; 3],
    in_flight: VecDeque<(f64, Packet, Option<Frag>)>,
    next_id: u64,
    /// The far end's partly received messages: number -> pieces.
    partial: HashMap<u64, Vec<Option<Vec<u8>>>>,
    tokens: f64,
    last_t: Option<f64>,
    rng: ChaCha8Rng,
    /// Commanded down (on top of the schedule).
    pub forced_down: bool,
    pub stats: Stats,
}

impl Link {
    pub fn new(cfg: LinkConfig) -> Link {
        Link {
            rng: ChaCha8Rng::seed_from_u64(cfg.seed),
            tokens: cfg.burst_bytes,
            cfg,
            queues: Default::default(),
            in_flight: VecDeque::new(),
            next_id: 0,
            partial: HashMap::new(),
            last_t: None,
            forced_down: false,
            stats: Stats::default(),
        }
    }

    pub fn is_up(&self, t: f64) -> bool {
        !self.forced_down && !self.cfg.outages.iter().any(|o| t >= o[0] && t < o[0] + o[1])
    }

    pub fn queued(&self, c: Class) -> usize {
        self.queues[c as usize].len()
    }

    /// Offer a message; `latest_only`: it replaces a queued one of the same channel.
    pub fn offer(&mut self, p: Packet, latest_only: bool) {
        let c = p.class as usize;
        self.stats.offered_bytes[c] += p.bytes.len() as u64;
        let q = &mut self.queues[c];
        if latest_only {
            let before = q.len();
            q.retain(|x| x.0.channel != p.channel);
            self.stats.dropped_msgs[c] += (before - q.len()) as u64;
        }
        let mtu = self.cfg.mtu_bytes.max(1);
        if p.bytes.len() <= mtu {
            q.push_back((p, None));
        } else {
            let id = self.next_id;
            self.next_id += 1;
            let n = p.bytes.len().div_ceil(mtu) as u32;
            for (i, chunk) in p.bytes.chunks(mtu).enumerate() {
                q.push_back((Packet { bytes: chunk.to_vec(), ..p.clone() }, Some((id, i as u32, n))));
            }
        }
        while q.len() > self.cfg.queue_limit.max(1) {
            q.pop_front();
            self.stats.dropped_msgs[c] += 1;
        }
    }

    /// Advance to time `t`: send what the budget allows, in priority order; returns what arrives
    /// on the other side by `t`.
    pub fn tick(&mut self, t: f64) -> Vec<Packet> {
        let dt = self.last_t.map_or(0.0, |l| (t - l).max(0.0));
        self.last_t = Some(t);
        self.tokens = (self.tokens + dt * self.cfg.budget_bytes_per_s).min(self.cfg.burst_bytes);
        for c in Class::ALL {
            let age = self.cfg.max_age_s[c as usize];
            let q = &mut self.queues[c as usize];
            let before = q.len();
            q.retain(|p| t - p.0.t <= age);
            self.stats.dropped_msgs[c as usize] += (before - q.len()) as u64;
        }
        if self.is_up(t) {
            'send: for c in Class::ALL {
                let ci = c as usize;
                while let Some((p, _)) = self.queues[ci].front() {
                    let size = (p.bytes.len() + self.cfg.overhead_bytes) as f64;
                    // a message larger than the bucket goes when the bucket is full
                    if self.tokens < size.min(self.cfg.burst_bytes) {
                        break 'send;
                    }
                    self.tokens -= size;
                    let (p, frag) = self.queues[ci].pop_front().unwrap();
                    self.stats.sent_bytes[ci] += size as u64;
                    if frag.is_none_or(|f| f.1 + 1 == f.2) {
                        self.stats.sent_msgs[ci] += 1;
                    }
                    if self.rng.gen::<f64>() < self.cfg.loss {
                        self.stats.lost_msgs[ci] += 1;
                    } else {
                        self.in_flight.push_back((t + self.cfg.latency_s, p, frag));
                    }
                }
            }
        }
        let mut out = Vec::new();
        while self.in_flight.front().is_some_and(|(due, _, _)| *due <= t) {
            let (_, p, frag) = self.in_flight.pop_front().unwrap();
            let Some((id, i, n)) = frag else {
                out.push(p);
                continue;
            };
            let parts = self.partial.entry(id).or_insert_with(|| vec![None; n as usize]);
            parts[i as usize] = Some(p.bytes.clone());
            if parts.iter().all(|x| x.is_some()) {
                let bytes = self.partial.remove(&id).unwrap().into_iter().flatten().flatten().collect();
                out.push(Packet { bytes, ..p });
            }
        }
        // pieces of messages that lost a fragment: forget them after a while
        if self.partial.len() > 64 {
            let keep = self.next_id.saturating_sub(64);
            self.partial.retain(|id, _| *id >= keep);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pkt(class: Class, channel: usize, n: usize, t: f64) -> Packet {
        Packet { class, channel, bytes: vec![0; n], t }
    }

    #[test]
    fn control_goes_first_and_the_budget_holds() {
        // 10 kB/s, 2 kB bucket, no framing
        let mut l = Link::new(LinkConfig { budget_bytes_per_s: 10_000.0, burst_bytes: 2_000.0, overhead_bytes: 0, latency_s: 0.0, ..Default::default() });
        for i in 0..20 {
            l.offer(pkt(Class::Telemetry, 2, 500, 0.0), false);
            l.offer(pkt(Class::Map, 1, 500, 0.0), false);
            if i < 4 {
                l.offer(pkt(Class::Control, 0, 100, 0.0), false);
            }
        }
        let first = l.tick(0.0);
        // the bucket (2000 B): the 4 control messages (400 B), then 3 map updates (1500 B)
        assert_eq!(first.iter().filter(|p| p.class == Class::Control).count(), 4);
        assert_eq!(first.iter().filter(|p| p.class == Class::Map).count(), 3);
        assert!(first.iter().all(|p| p.class != Class::Telemetry), "telemetry waits for the map");
        // over 1 s of 10 ms ticks: about 10 kB more, no more
        let mut got = first.len();
        let mut bytes = first.iter().map(|p| p.bytes.len()).sum::<usize>();
        for k in 1..=100 {
            let d = l.tick(k as f64 * 0.01);
            got += d.len();
            bytes += d.iter().map(|p| p.bytes.len()).sum::<usize>();
        }
        assert!(bytes <= 2_000 + 10_000 && bytes >= 11_000, "{bytes} bytes");
        assert!(got > 20);
        assert_eq!(l.stats.sent_bytes.iter().sum::<u64>() as usize, bytes);
        // telemetry got through only after the map queue emptied (20 map updates by ~1 s)
        assert_eq!(l.queued(Class::Map), 0);
    }

    #[test]
    fn large_messages_go_in_fragments_between_commands() {
        // 1 kB fragments, 2 kB/s: a 10 kB grid takes 5 s, a command offered meanwhile goes next
        let mut l = Link::new(LinkConfig { budget_bytes_per_s: 2_000.0, burst_bytes: 2_000.0, overhead_bytes: 0, mtu_bytes: 1_000, latency_s: 0.0, ..Default::default() });
        let grid: Vec<u8> = (0..10_000u32).map(|i| (i % 251) as u8).collect();
        l.offer(Packet { class: Class::Map, channel: 1, bytes: grid.clone(), t: 0.0 }, true);
        assert!(l.tick(0.0).is_empty(), "two fragments sent, not the whole");
        l.offer(pkt(Class::Control, 0, 100, 0.5), true);
        let d = l.tick(1.0);
        assert_eq!(d.len(), 1);
        assert_eq!(d[0].class, Class::Control, "the command overtakes the rest of the grid");
        let mut whole = None;
        for k in 2..=10 {
            for p in l.tick(k as f64) {
                whole = Some(p);
            }
        }
        let whole = whole.expect("reassembled");
        assert_eq!(whole.bytes, grid);
        assert_eq!(l.stats.sent_msgs[Class::Map as usize], 1);
    }

    #[test]
    fn latest_only_stale_outage_loss_and_latency() {
        let mut l = Link::new(LinkConfig { outages: vec![[10.0, 2.0]], latency_s: 0.05, ..Default::default() });
        // a newer pose replaces the queued one
        l.offer(pkt(Class::Control, 0, 10, 9.99), true);
        l.offer(pkt(Class::Control, 0, 10, 10.0), true);
        assert_eq!(l.queued(Class::Control), 1);
        // down from 10 to 12 s: nothing sent; the control message goes stale (0.5 s) and is
        // dropped; a map update waits (30 s)
        l.offer(pkt(Class::Map, 1, 10, 10.0), false);
        assert!(!l.is_up(10.5) && l.is_up(12.0));
        for k in 0..20 {
            assert!(l.tick(10.0 + k as f64 * 0.1).is_empty());
        }
        assert_eq!(l.queued(Class::Control), 0);
        assert_eq!(l.stats.dropped_msgs[Class::Control as usize], 2, "one replaced, one stale");
        assert_eq!(l.queued(Class::Map), 1);
        assert!(l.tick(12.0).is_empty(), "sent at 12.0, arrives 50 ms later");
        assert_eq!(l.tick(12.06).len(), 1);
        // commanded down
        l.forced_down = true;
        l.offer(pkt(Class::Map, 1, 10, 13.0), false);
        assert!(l.tick(13.0).is_empty() && l.tick(13.2).is_empty());
        l.forced_down = false;
        assert!(l.tick(13.3).is_empty(), "sent when the link is back");
        assert_eq!(l.tick(13.36).len(), 1);
        // loss: about the configured fraction, reproducibly
        let run = |seed| {
            let mut l = Link::new(LinkConfig { loss: 0.3, latency_s: 0.0, seed, ..Default::default() });
            let mut n = 0;
            for k in 0..1000 {
                l.offer(pkt(Class::Telemetry, 2, 10, k as f64 * 0.01), false);
                n += l.tick(k as f64 * 0.01).len();
            }
            (n, l.stats.lost_msgs[2])
        };
        let (n, lost) = run(7);
        assert_eq!(n as u64 + lost, 1000);
        assert!((250..350).contains(&lost), "{lost} lost");
        assert_eq!(run(7), (n, lost), "same seed, same run");
    }
}
