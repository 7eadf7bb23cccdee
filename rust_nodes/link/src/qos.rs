//! The paper's classes as Zenoh's quality of service. Control at the highest data priorities,
//! sent at once (`express`): the heartbeat and the local trajectory at `RealTime` and best effort
//! (`fast_lane`: streams whose next message replaces a lost one, so a lost one is not worth a
//! retransmission that would hold the rest back; Zenoh sends them on a best-effort UDP link
//! where there is one), the rest of control (the global path, published on change; the UGV's
//! estimated odometry and track state) at `InteractiveHigh`, reliable, blocking rather than
//! dropped under congestion; map updates at `Data`, reliable, blocking (a lost delta costs a full
//! costmap); telemetry at `DataLow`, dropped when the link is congested. Over TCP every reliable
//! sample is delivered in order, or the session closes.
use snow_mission::{Class, CHANNELS};
use zenoh::qos::{CongestionControl, Priority, Reliability};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Qos {
    pub priority: Priority,
    pub congestion: CongestionControl,
    pub reliability: Reliability,
    /// Sent without waiting to be batched with others.
    pub express: bool,
}

/// The channels whose next message replaces a lost one, on the best-effort link.
pub const FAST_LANE: [&str; 2] = ["/link/heartbeat", "/ugv/local_trajectory"];

/// The class's quality of service for reliable messages (what the fast lane is not).
pub fn of(class: Class) -> Qos {
    let reliable = Reliability::Reliable;
    match class {
        Class::Control => Qos { priority: Priority::InteractiveHigh, congestion: CongestionControl::Block, reliability: reliable, express: true },
        Class::Map => Qos { priority: Priority::Data, congestion: CongestionControl::Block, reliability: reliable, express: false },
        Class::Telemetry => Qos { priority: Priority::DataLow, congestion: CongestionControl::Drop, reliability: reliable, express: false },
    }
}

/// Channel `i`'s quality of service.
pub fn of_channel(i: usize) -> Qos {
    let (topic, class, _) = CHANNELS[i];
    if FAST_LANE.contains(&topic) {
        return Qos { priority: Priority::RealTime, congestion: CongestionControl::Drop, reliability: Reliability::BestEffort, express: true };
    }
    of(class)
}

/// The Zenoh endpoint metadata of the fast lane's link and of the reliable one, appended to
/// an endpoint ("udp/10.0.0.2:7447" + FAST_LANE_LINK): Zenoh sends a message on the link whose
/// reliability and priorities match it.
pub const FAST_LANE_LINK: &str = "?prio=1-1;rel=0";
pub const RELIABLE_LINK: &str = "?prio=2-7;rel=1";

/// The class a received sample's priority says it was sent in.
pub fn class_of(p: Priority) -> Class {
    match p {
        Priority::RealTime | Priority::InteractiveHigh | Priority::InteractiveLow => Class::Control,
        Priority::DataHigh | Priority::Data => Class::Map,
        Priority::DataLow | Priority::Background => Class::Telemetry,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_above_map_above_telemetry() {
        // Zenoh's priorities: a smaller number goes first
        let p = |c| of(c).priority as u8;
        assert!(p(Class::Control) < p(Class::Map) && p(Class::Map) < p(Class::Telemetry));
        let traj = snow_mission::channel_of("/ugv/local_trajectory").unwrap();
        assert_eq!(of_channel(traj).priority, Priority::RealTime, "the highest a message may have");
        assert_eq!(of_channel(traj).reliability, Reliability::BestEffort);
        let path = snow_mission::channel_of("/ugv/global_path").unwrap();
        assert_eq!(of_channel(path).reliability, Reliability::Reliable, "published on change: must arrive");
        assert!((of_channel(path).priority as u8) < p(Class::Map));
        assert_eq!(of(Class::Telemetry).congestion, CongestionControl::Drop);
        assert_eq!(of(Class::Control).congestion, CongestionControl::Block);
        for c in Class::ALL {
            assert_eq!(class_of(of(c).priority), c);
        }
        for i in 0..CHANNELS.len() {
            assert_eq!(class_of(of_channel(i).priority), CHANNELS[i].1, "{}", CHANNELS[i].0);
        }
    }
}
