//! The receiving side's bookkeeping: per channel, the sequence numbers seen (a gap after the
//! first is messages lost on the way, an old number a repeat, 0 after more the peer's restart);
//! per class, messages, payload bytes, lost, late (older than the class's `max_age_s` when they
//! arrived: dropped, a stale command is worse than none) and malformed; the latency of the
//! planner's commands (`PLANNER`: the local trajectory and the global path), each apart, and as
//! the control latency that of the one the UGV's controller follows.
use crate::envelope::Envelope;
use serde::Serialize;
use snow_mission::CHANNELS;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    Deliver,
    /// Older than its class's `max_age_s` (s): dropped.
    Late(f64),
    /// A sequence number seen before: dropped.
    Repeated,
}

/// Counts per class: control, map, telemetry.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ReceivedStats {
    pub msgs: [u64; 3],
    pub bytes: [u64; 3],
    pub lost: [u64; 3],
    pub late: [u64; 3],
    pub repeated: [u64; 3],
    /// Samples that did not decode (no envelope, unknown key, bytes of another type).
    pub malformed: u64,
}

pub struct Receiver {
    /// Control, map, telemetry (s).
    pub max_age_s: [f64; 3],
    last_seq: Vec<Option<u64>>,
    pub stats: ReceivedStats,
    /// The planner's commands' latency (ms), per `PLANNER` channel, the first `LATENCY_SAMPLES`.
    latency_ms: [Vec<f64>; PLANNER.len()],
    /// The `PLANNER` channel the UGV's controller follows.
    controller: usize,
}

/// The planner's commands to the UGV: what its controller follows (the local trajectory with
/// TEB, the global path without), and the global path TEB refines.
pub const PLANNER: [&str; 2] = ["/ugv/local_trajectory", "/ugv/global_path"];

/// `topic`'s place in `PLANNER`.
pub fn planner_index(topic: &str) -> Option<usize> {
    PLANNER.iter().position(|t| *t == topic)
}

pub const LATENCY_SAMPLES: usize = 200_000;

impl Receiver {
    /// `controller`: the `PLANNER` channel the UGV's controller follows (< PLANNER.len()).
    pub fn new(max_age_s: [f64; 3], controller: usize) -> Receiver {
        Receiver { max_age_s, last_seq: vec![None; CHANNELS.len()], stats: ReceivedStats::default(), latency_ms: Default::default(), controller: controller.min(PLANNER.len() - 1) }
    }

    /// A sample of `bytes` payload bytes on channel `channel` (< CHANNELS.len()) arrived at ROS
    /// time `now_ros_ns` and wall-clock time `now_wall_ns`: deliver it or not.
    pub fn accept(&mut self, channel: usize, env: &Envelope, bytes: usize, now_ros_ns: u64, now_wall_ns: u64) -> Verdict {
        let class = CHANNELS[channel].1;
        let c = class as usize;
        match self.last_seq[channel] {
            Some(last) if env.seq <= last && env.seq != 0 => {
                self.stats.repeated[c] += 1;
                return Verdict::Repeated;
            }
            Some(last) if env.seq > last + 1 => self.stats.lost[c] += env.seq - last - 1,
            // the first one seen: what went before was sent before this side was there
            _ => {}
        }
        self.last_seq[channel] = Some(env.seq);
        let age_s = now_ros_ns.saturating_sub(env.ros_ns) as f64 * 1e-9;
        if age_s > self.max_age_s[c] {
            self.stats.late[c] += 1;
            return Verdict::Late(age_s);
        }
        self.stats.msgs[c] += 1;
        self.stats.bytes[c] += bytes as u64;
        if let Some(k) = planner_index(CHANNELS[channel].0) {
            if self.latency_ms[k].len() < LATENCY_SAMPLES {
                self.latency_ms[k].push(now_wall_ns.saturating_sub(env.wall_ns) as f64 * 1e-6);
            }
        }
        Verdict::Deliver
    }

    /// The `q` quantile (0..=1) of the control latency (ms): the latency of the channel the
    /// UGV's controller follows; None before any.
    pub fn control_latency_ms(&self, q: f64) -> Option<f64> {
        self.planner_latency_ms(self.controller, q)
    }

    /// The `q` quantile of `PLANNER[k]`'s latency (ms) alone; None before any.
    pub fn planner_latency_ms(&self, k: usize, q: f64) -> Option<f64> {
        quantile(self.latency_ms[k].clone(), q)
    }
}

fn quantile(mut v: Vec<f64>, q: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let k = ((v.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    Some(v[k])
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_mission::channel_of;

    fn env(seq: u64, ros_s: f64, wall_ms: u64) -> Envelope {
        Envelope { seq, ros_ns: (ros_s * 1e9) as u64, wall_ns: wall_ms * 1_000_000 }
    }

    #[test]
    fn gaps_are_lost_repeats_dropped_stale_commands_dropped() {
        let traj = channel_of("/ugv/local_trajectory").unwrap();
        let map = channel_of("/map/updates").unwrap();
        let mut r = Receiver::new([0.5, 30.0, 2.0], 0);
        let now = |s: f64| (s * 1e9) as u64;
        assert_eq!(r.accept(traj, &env(0, 10.0, 1000), 100, now(10.01), 1_020 * 1_000_000), Verdict::Deliver);
        assert_eq!(r.accept(traj, &env(1, 10.1, 1100), 100, now(10.12), 1_140 * 1_000_000), Verdict::Deliver);
        // 2 and 3 lost
        assert_eq!(r.accept(traj, &env(4, 10.4, 1400), 100, now(10.42), 1_430 * 1_000_000), Verdict::Deliver);
        assert_eq!(r.stats.lost[0], 2);
        assert_eq!(r.accept(traj, &env(4, 10.4, 1400), 100, now(10.5), 1_500 * 1_000_000), Verdict::Repeated);
        assert_eq!(r.accept(traj, &env(3, 10.3, 1300), 100, now(10.5), 1_500 * 1_000_000), Verdict::Repeated, "out of order");
        // a command 0.8 s old is dropped; a map update of the same age is not
        match r.accept(traj, &env(5, 11.0, 2000), 100, now(11.8), 2_800 * 1_000_000) {
            Verdict::Late(age) => assert!((age - 0.8).abs() < 1e-6),
            v => panic!("{v:?}"),
        }
        assert_eq!(r.accept(map, &env(0, 11.0, 2000), 500, now(11.8), 2_800 * 1_000_000), Verdict::Deliver);
        // the sender restarted: its numbers begin again at 0
        assert_eq!(r.accept(traj, &env(0, 12.0, 3000), 100, now(12.0), 3_010 * 1_000_000), Verdict::Deliver);
        assert_eq!(r.stats.msgs, [4, 1, 0]);
        assert_eq!(r.stats.bytes, [400, 500, 0]);
        assert_eq!((r.stats.late[0], r.stats.repeated[0]), (1, 2));
        // latencies 20, 40, 30, 10 ms (the late one not counted)
        assert_eq!(r.control_latency_ms(0.0), Some(10.0));
        assert_eq!(r.control_latency_ms(1.0), Some(40.0));
        assert!((r.control_latency_ms(0.5).unwrap() - 30.0).abs() < 1e-9 || (r.control_latency_ms(0.5).unwrap() - 20.0).abs() < 1e-9);
        // a first message that is not number 0: the ones before it went before this side was there
        let mut r = Receiver::new([0.5, 30.0, 2.0], 0);
        r.accept(map, &env(3, 1.0, 0), 10, now(1.0), 0);
        r.accept(map, &env(5, 1.1, 0), 10, now(1.1), 0);
        assert_eq!(r.stats.lost[1], 1);
        assert_eq!(Receiver::new([1.0; 3], 0).control_latency_ms(0.99), None);
        // each planner channel's own
        let path = channel_of("/ugv/global_path").unwrap();
        for (controller, expected) in [("/ugv/local_trajectory", 10.0), ("/ugv/global_path", 300.0)] {
            let mut r = Receiver::new([1.0; 3], planner_index(controller).unwrap());
            r.accept(traj, &env(0, 1.0, 1000), 10, now(1.0), 1_010 * 1_000_000);
            r.accept(path, &env(0, 1.0, 1000), 10, now(1.0), 1_300 * 1_000_000);
            assert_eq!((r.planner_latency_ms(0, 0.99), r.planner_latency_ms(1, 0.99)), (Some(10.0), Some(300.0)));
            assert_eq!(r.control_latency_ms(1.0), Some(expected), "the controller's input: {controller}");
        }
        assert_eq!(planner_index("/ugv/odometry"), None);
    }
}
