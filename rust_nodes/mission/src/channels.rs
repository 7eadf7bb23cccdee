//! What crosses the UAV-UGV link, in which class, and the map channel's bookkeeping (full
//! costmaps only when the UGV side needs one); shared by link_node (the modelled radio) and
//! link_bridge (Zenoh).
use crate::Class;

/// What crosses the link, in which class, and whether only the newest queued message matters.
/// The UGV drives on the first group alone; map updates let its controller slow near obstacles.
pub const CHANNELS: &[(&str, Class, bool)] = &[
    ("/link/heartbeat", Class::Control, true),
    ("/ugv/local_trajectory", Class::Control, true),
    ("/ugv/global_path", Class::Control, true),
    ("/ugv/odometry", Class::Control, true),
    ("/ugv/tracking", Class::Control, true),
    ("/map/updates", Class::Map, false),
    ("/map/costmap", Class::Map, true),
    ("/uav/odometry/filtered", Class::Telemetry, true),
    ("/mission/state", Class::Telemetry, true),
];

pub fn channel_of(topic: &str) -> Option<usize> {
    CHANNELS.iter().position(|c| c.0 == topic)
}

/// The map channel's bookkeeping: full costmaps go over the link only when the UGV side has none
/// or has missed an update (a revision gap); the rest of the time the updates carry the changes.
/// `stream_bytes` counts what streaming full grids at every update would have cost.
#[derive(Default, Debug)]
pub struct MapChannel {
    /// The UGV side needs a full costmap.
    pub need_full: bool,
    delivered_revision: Option<u64>,
    /// Bytes of one full semantic + cost grid pair (from the last full costmap seen).
    pub full_pair_bytes: u64,
    pub sent_full: u64,
    /// What streaming everything would have cost: full semantic + cost grids at every map
    /// update, and every message of the other channels (bytes).
    pub stream_bytes: u64,
}

impl MapChannel {
    pub fn new() -> MapChannel {
        MapChannel { need_full: true, ..Default::default() }
    }
    /// A full costmap offered on the UAV side: whether to send it.
    pub fn offer_full(&mut self, bytes: usize) -> bool {
        self.full_pair_bytes = 2 * bytes as u64;
        if self.need_full {
            self.need_full = false;
            self.sent_full += 1;
            return true;
        }
        false
    }
    /// A message of `bytes` bytes on `topic` offered on the UAV side: whether it goes (a full
    /// costmap only when needed, everything else always), counting what streaming full grids at
    /// every update would have cost in `stream_bytes`.
    pub fn offer(&mut self, topic: &str, bytes: usize) -> bool {
        match topic {
            "/map/costmap" => return self.offer_full(bytes),
            "/map/updates" => self.stream_bytes += if self.full_pair_bytes > 0 { self.full_pair_bytes } else { bytes as u64 },
            _ => self.stream_bytes += bytes as u64,
        }
        true
    }
    /// An update delivered on the UGV side.
    pub fn delivered_update(&mut self, revision: u64) {
        if let Some(r) = self.delivered_revision {
            if revision != r + 1 {
                self.need_full = true;
            }
        }
        self.delivered_revision = Some(revision);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_costmaps_only_when_the_ugv_side_needs_one() {
        let mut m = MapChannel::new();
        assert!(m.offer_full(1000), "the first one");
        assert!(!m.offer_full(1000), "then the updates carry the changes");
        m.delivered_update(1);
        m.delivered_update(2);
        assert!(!m.offer_full(1000));
        m.delivered_update(4);
        assert!(m.need_full, "revision 3 was lost");
        assert!(m.offer_full(1000));
        assert_eq!((m.sent_full, m.full_pair_bytes), (2, 2000));
        assert!(m.offer("/map/updates", 50) && m.offer("/ugv/odometry", 70));
        assert!(!m.offer("/map/costmap", 1000), "no full grid needed");
        assert_eq!(m.stream_bytes, 2000 + 70, "an update counts as a full pair streamed");
        assert!(channel_of("/map/updates").is_some() && channel_of("/sim/ugv/odometry").is_none());
    }
}
