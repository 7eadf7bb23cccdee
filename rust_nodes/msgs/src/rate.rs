//! A node's loop rate on the ROS clock (the simulator's /clock under use_sim_time) that does not
//! keep the node from stopping. `rosrust::rate`'s sleep waits on that clock alone, so a node
//! whose clock stopped (the simulator or the bag gone before it) never got back to its loop's
//! `rosrust::is_ok()` and outlived SIGINT and SIGTERM until it was killed. `Rate::sleep` waits in
//! short wall-clock slices and returns as soon as the node is asked to stop.
use std::time::Duration;

/// The longest wall-clock slice a sleep waits before it looks at the clock and the shutdown
/// flag again: the most a tick is late, and how soon a stop is seen.
const SLICE: Duration = Duration::from_millis(5);

pub struct Rate {
    period_ns: i64,
    next_ns: Option<i64>,
}

impl Rate {
    /// Ticks `hz` times a second of ROS time (hz > 0; smaller values are taken as 1e-3).
    pub fn new(hz: f64) -> Rate {
        Rate { period_ns: (1e9 / hz.max(1e-3)) as i64, next_ns: None }
    }

    /// Sleep until the next tick; false when the node is shutting down (end the loop). A loop
    /// that fell behind by more than a period goes on at once and counts its ticks from now (no
    /// burst of ticks to catch up), and one whose clock jumped back (a bag looped) waits one
    /// period from the new time.
    pub fn sleep(&mut self) -> bool {
        let now = rosrust::now().nanos();
        let next = match self.next_ns {
            Some(n) if now - n > self.period_ns => {
                self.next_ns = Some(now + self.period_ns);
                return rosrust::is_ok();
            }
            Some(n) if n - now <= self.period_ns => n,
            _ => now + self.period_ns,
        };
        while rosrust::is_ok() {
            let left = next - rosrust::now().nanos();
            if left <= 0 {
                self.next_ns = Some(next + self.period_ns);
                return true;
            }
            std::thread::sleep(SLICE.min(Duration::from_nanos(left as u64)));
        }
        false
    }
}
