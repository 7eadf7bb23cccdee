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
        self.sleep_on(|| rosrust::now().nanos(), rosrust::is_ok, std::thread::sleep)
    }

    /// `sleep` on a clock (`now_ns`), a shutdown flag (`ok`) and a wall-clock pause of our own.
    fn sleep_on(&mut self, now_ns: impl Fn() -> i64, ok: impl Fn() -> bool, mut pause: impl FnMut(Duration)) -> bool {
        let now = now_ns();
        let next = match self.next_ns {
            Some(n) if now - n > self.period_ns => {
                self.next_ns = Some(now + self.period_ns);
                return ok();
            }
            Some(n) if n - now <= self.period_ns => n,
            _ => now + self.period_ns,
        };
        while ok() {
            let left = next - now_ns();
            if left <= 0 {
                self.next_ns = Some(next + self.period_ns);
                return true;
            }
            pause(SLICE.min(Duration::from_nanos(left as u64)));
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    /// A clock that the pauses move on (a wall second is a clock second while it `runs`), and
    /// a node asked to stop after `stop_after` pauses.
    struct Sim {
        now: Cell<i64>,
        runs: Cell<bool>,
        pauses: Cell<usize>,
        stop_after: usize,
    }

    impl Sim {
        fn new(now: i64) -> Sim {
            Sim { now: Cell::new(now), runs: Cell::new(true), pauses: Cell::new(0), stop_after: usize::MAX }
        }
        fn tick(&mut self, rate: &mut Rate) -> bool {
            let s = &*self;
            rate.sleep_on(
                || s.now.get(),
                || s.pauses.get() < s.stop_after,
                |d| {
                    s.pauses.set(s.pauses.get() + 1);
                    if s.runs.get() {
                        s.now.set(s.now.get() + d.as_nanos() as i64)
                    }
                },
            )
        }
    }

    const MS: i64 = 1_000_000;

    #[test]
    fn ticks_once_a_period_and_goes_on_at_once_when_behind() {
        let mut r = Rate::new(10.0);
        let mut c = Sim::new(1000 * MS);
        assert!(c.tick(&mut r));
        assert_eq!(c.now.get(), 1100 * MS);
        c.now.set(1150 * MS); // the loop's work took half a period
        assert!(c.tick(&mut r));
        assert_eq!(c.now.get(), 1200 * MS, "the next tick on the period");
        c.now.set(1500 * MS); // three periods of work: on at once, no burst after
        assert!(c.tick(&mut r));
        assert_eq!(c.now.get(), 1500 * MS);
        assert!(c.tick(&mut r));
        assert_eq!(c.now.get(), 1600 * MS);
    }

    #[test]
    fn a_clock_that_jumped_back_waits_one_period_from_the_new_time() {
        let mut r = Rate::new(10.0);
        let mut c = Sim::new(5000 * MS);
        assert!(c.tick(&mut r));
        c.now.set(1000 * MS);
        assert!(c.tick(&mut r));
        assert_eq!(c.now.get(), 1100 * MS);
    }

    #[test]
    fn a_stop_is_seen_while_the_clock_stands_still() {
        let mut r = Rate::new(10.0);
        let mut c = Sim::new(1000 * MS);
        assert!(c.tick(&mut r));
        // the clock stopped (the simulator is gone), then the node is asked to stop: the sleep
        // returns within a slice instead of waiting for a clock that will not come
        c.runs.set(false);
        c.stop_after = c.pauses.get() + 3;
        assert!(!c.tick(&mut r));
        assert_eq!(c.pauses.get(), c.stop_after, "seen at the first look after the stop");
    }
}
