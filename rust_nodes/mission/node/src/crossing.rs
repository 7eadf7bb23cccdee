//! What crosses the UAV-UGV link, channel by channel: each channel's message type, whether its
//! UGV-side topic is latched, and what its messages must be to cross (unsound ones are dropped,
//! and logged, before they take the radio's bandwidth or reach the UGV). Shared by link_node and
//! link_bridge.
use snow_mission::link::{Link, Packet};
use snow_mission::{MapChannel, CHANNELS};
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry, Path};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_msgs::msg::std_msgs::{Bool, String as RosString};
use std::sync::{Arc, Mutex};

/// What one end of the link does with channel `i` (of `snow_mission::CHANNELS`), whose
/// messages are of type `T`.
pub trait Side {
    fn channel<T: rosrust::Message>(&mut self, i: usize, latch: bool, check: Check<T>);
}

/// Hand `side` every channel with its message type, latching and checks.
pub fn each_channel(side: &mut impl Side) {
    let (costmap, update) = grid_pair();
    let (mut costmap, mut update) = (Some(costmap), Some(update));
    for (i, (topic, _, _)) in CHANNELS.iter().enumerate() {
        match *topic {
            "/link/heartbeat" | "/ugv/tracking" => side.channel::<Bool>(i, false, any()),
            "/ugv/local_trajectory" => side.channel::<Path>(i, false, Box::new(snow_msgs::valid::path)),
            "/ugv/global_path" => side.channel::<Path>(i, true, Box::new(snow_msgs::valid::path)),
            "/ugv/odometry" | "/uav/odometry/filtered" => side.channel::<Odometry>(i, false, odometry()),
            "/map/updates" => side.channel::<MapUpdate>(i, false, update.take().unwrap()),
            "/map/costmap" => side.channel::<OccupancyGrid>(i, true, costmap.take().unwrap()),
            "/mission/state" => side.channel::<RosString>(i, true, any()),
            other => {
                rosrust::ros_warn!("link: no message type for {other}");
            }
        }
    }
}

/// The UAV side's end of a link (link_node's, link_bridge's): the queue the radio takes its
/// messages from, and the map channel's bookkeeping.
pub trait Outbox {
    fn outbox(&mut self) -> (&mut Link, &mut MapChannel);
}

/// A message `m` of channel `i` taken on the UAV side: checked, serialised and offered to the
/// map channel and the link; one that fails its check or does not encode is dropped and logged
/// (rate-limited, as `node`). Whether it was queued.
pub fn offer<T: rosrust::Message, S: Outbox>(node: &str, i: usize, m: &T, check: &Mutex<Check<T>>, st: &Mutex<S>) -> bool {
    let (topic, class, latest) = CHANNELS[i];
    if let Err(e) = (check.lock().unwrap())(m) {
        snow_msgs::log::warn(topic, format!("{node}: dropping a message of {topic}: {e}"));
        return false;
    }
    let bytes = match m.encode_vec() {
        Ok(b) => b,
        Err(e) => {
            snow_msgs::log::error(topic, format!("{node}: cannot encode a message of {topic}: {e}"));
            return false;
        }
    };
    let t = rosrust::now().seconds();
    let mut s = st.lock().unwrap();
    let (link, map) = s.outbox();
    if !map.offer(topic, bytes.len()) {
        return false;
    }
    link.offer(Packet { class, channel: i, bytes, t }, latest);
    true
}

/// A check on one channel's messages (it may keep state: the last stamp, the grid's size).
pub type Check<T> = Box<dyn FnMut(&T) -> Result<(), String> + Send>;

/// Every message crosses.
pub fn any<T>() -> Check<T> {
    Box::new(|_| Ok(()))
}

/// Odometry: sound, stamped near the clock, newer than the last on its channel.
pub fn odometry() -> Check<Odometry> {
    let mut stamps = snow_msgs::sync::StampGuard::default();
    Box::new(move |o: &Odometry| {
        snow_msgs::valid::odometry(o)?;
        let ns = o.header.stamp.nanos().max(0) as u64;
        stamps.now_ns = snow_msgs::sync::now_ns();
        stamps.check(ns).map_err(|e| e.to_string())?;
        stamps.accept(ns);
        Ok(())
    })
}

/// Full costmaps and their updates: a costmap must be sound, and an update must fit the size of
/// the last costmap that crossed (an update for another grid is dropped).
pub fn grid_pair() -> (Check<OccupancyGrid>, Check<MapUpdate>) {
    let size: Arc<Mutex<Option<(u32, u32)>>> = Arc::default();
    let s = size.clone();
    let full: Check<OccupancyGrid> = Box::new(move |g: &OccupancyGrid| {
        snow_msgs::valid::occupancy_grid(g)?;
        *s.lock().unwrap() = Some((g.info.width, g.info.height));
        Ok(())
    });
    let update: Check<MapUpdate> = Box::new(move |u: &MapUpdate| snow_msgs::grid::check_update(u, *size.lock().unwrap()));
    (full, update)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_channel_has_a_message_type() {
        struct Seen(Vec<(usize, String, bool)>);
        impl Side for Seen {
            fn channel<T: rosrust::Message>(&mut self, i: usize, latch: bool, _check: Check<T>) {
                self.0.push((i, T::msg_type(), latch));
            }
        }
        let mut seen = Seen(Vec::new());
        each_channel(&mut seen);
        assert_eq!(seen.0.iter().map(|c| c.0).collect::<Vec<_>>(), (0..CHANNELS.len()).collect::<Vec<_>>());
        let traj = snow_mission::channel_of("/ugv/global_path").unwrap();
        assert_eq!(seen.0[traj], (traj, "nav_msgs/Path".to_string(), true), "the global path latched");
    }
    use snow_common::GridSpec;
    use snow_msgs::grid::{map_update, occupancy_grid};
    use snow_msgs::msg::std_msgs::Header;

    #[test]
    fn updates_cross_only_for_the_grid_that_crossed() {
        let (mut full, mut update) = grid_pair();
        let spec = GridSpec::square(10.0, 0.5);
        let sem = vec![-1i8; spec.len()];
        let u = map_update(&spec, &[3], &sem, &sem, 1, Header::default());
        assert!(update(&u).is_ok(), "no grid yet: nothing to hold it against");
        full(&occupancy_grid(&spec, &sem, Header { frame_id: "odom".into(), ..Default::default() })).unwrap();
        assert!(update(&u).is_ok());
        let mut small = u.clone();
        small.width -= 1;
        assert!(update(&small).is_err(), "an update of a smaller grid, once one crossed");
        let mut other = u.clone();
        other.width += 1;
        assert!(update(&other).is_err(), "an update of another grid");
        let mut bad = occupancy_grid(&spec, &sem, Header::default());
        bad.data.pop();
        assert!(full(&bad).is_err(), "a grid whose data does not fit its size");
    }
}
