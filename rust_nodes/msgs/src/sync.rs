//! Stamp policies shared by the camera nodes: the order guard (zero stamps, late frames, time
//! restarting) and the pairing of two image streams by stamp (RGB + depth, depth + mask).
use crate::msg::sensor_msgs::Image;
use std::collections::VecDeque;

/// Stamps further back than this (2 s) from the last frame are a restart of time (a bag played
/// again, a simulator reset), not a late frame.
pub const TIME_JUMP_BACK_NS: u64 = 2_000_000_000;
/// Data stamped further ahead of the node's clock than this (2 s) is dropped: a stamp in the
/// future is a broken clock or a corrupt header, and taken as the newest time it would make
/// every good message after it look late.
pub const MAX_AHEAD_NS: u64 = 2_000_000_000;
/// Data stamped further behind the node's clock than this (5 s) is dropped as stale. A clock
/// that jumps back with the data (a bag played again) keeps the two together, so this is not
/// a restart of time.
pub const MAX_AGE_NS: u64 = 5_000_000_000;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StampCheck {
    /// Newer than the last: go on.
    InOrder,
    /// Far behind the last: time restarted; the caller resets its history, then goes on.
    Restarted,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StampError {
    Zero,
    OutOfOrder { stamp_ns: u64, last_ns: u64 },
    /// More than MAX_AHEAD_NS ahead of the node's clock.
    Ahead { stamp_ns: u64, now_ns: u64 },
    /// More than MAX_AGE_NS behind the node's clock.
    Stale { stamp_ns: u64, now_ns: u64 },
}

impl StampError {
    /// A short name of the kind, for rate-limited logging (`crate::log`).
    pub fn kind(&self) -> &'static str {
        match self {
            StampError::Zero => "stamp: zero",
            StampError::OutOfOrder { .. } => "stamp: out of order",
            StampError::Ahead { .. } => "stamp: ahead",
            StampError::Stale { .. } => "stamp: stale",
        }
    }
}

/// A message stamped `stamp_ns` against the node's clock `now_ns` (rosrust::now(); 0 while a
/// simulated clock has not started, when only a zero stamp is an error).
pub fn against_clock(stamp_ns: u64, now_ns: u64) -> Result<(), StampError> {
    if stamp_ns == 0 {
        return Err(StampError::Zero);
    }
    if now_ns == 0 {
        return Ok(());
    }
    if stamp_ns > now_ns.saturating_add(MAX_AHEAD_NS) {
        return Err(StampError::Ahead { stamp_ns, now_ns });
    }
    if stamp_ns.saturating_add(MAX_AGE_NS) < now_ns {
        return Err(StampError::Stale { stamp_ns, now_ns });
    }
    Ok(())
}

/// rosrust's clock in nanoseconds (0 before a simulated clock's first message).
pub fn now_ns() -> u64 {
    rosrust::now().nanos().max(0) as u64
}

impl std::fmt::Display for StampError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StampError::Zero => write!(f, "dropping a message with a zero stamp"),
            StampError::OutOfOrder { stamp_ns, last_ns } => {
                write!(f, "dropping a message stamped {:.3} s: not newer than the last one ({:.3} s)", *stamp_ns as f64 * 1e-9, *last_ns as f64 * 1e-9)
            }
            StampError::Ahead { stamp_ns, now_ns } => {
                write!(f, "dropping a message stamped {:.3} s: {:.3} s ahead of the clock", *stamp_ns as f64 * 1e-9, (stamp_ns - now_ns) as f64 * 1e-9)
            }
            StampError::Stale { stamp_ns, now_ns } => {
                write!(f, "dropping a message stamped {:.3} s: stale, {:.3} s behind the clock", *stamp_ns as f64 * 1e-9, (now_ns - stamp_ns) as f64 * 1e-9)
            }
        }
    }
}

/// The last accepted stamp of a stream, and the node's clock to judge new ones by.
#[derive(Clone, Copy, Debug, Default)]
pub struct StampGuard {
    pub last_ns: Option<u64>,
    /// The node's clock (ns; set before each check by the node: `now_ns()`). 0, as offline
    /// evaluations leave it, checks the order alone.
    pub now_ns: u64,
}

impl StampGuard {
    /// Is a frame stamped `ns` to be processed at the clock `self.now_ns`? (Does not record
    /// it: call `accept` once it was.)
    pub fn check(&mut self, ns: u64) -> Result<StampCheck, StampError> {
        against_clock(ns, self.now_ns)?;
        match self.last_ns {
            Some(last) if ns <= last => {
                if last - ns <= TIME_JUMP_BACK_NS {
                    Err(StampError::OutOfOrder { stamp_ns: ns, last_ns: last })
                } else {
                    self.last_ns = None;
                    Ok(StampCheck::Restarted)
                }
            }
            _ => Ok(StampCheck::InOrder),
        }
    }
    pub fn accept(&mut self, ns: u64) {
        self.last_ns = Some(ns);
    }
}

/// Two image streams paired by stamp (within `slop_ns`); only the newest pair is kept.
#[derive(Debug, Default)]
pub struct Pairer {
    pub slop_ns: i64,
    a: VecDeque<Image>,
    b: VecDeque<Image>,
}

impl Pairer {
    pub fn new(slop_s: f64) -> Pairer {
        Pairer { slop_ns: (slop_s * 1e9) as i64, ..Default::default() }
    }
    /// Queue an image of the first (`second = false`) or second stream; returns the newest pair
    /// whose stamps match (older unmatched images are discarded: only the newest frame is worth
    /// processing).
    pub fn push(&mut self, msg: Image, second: bool) -> Option<(Image, Image)> {
        let q = if second { &mut self.b } else { &mut self.a };
        q.push_back(msg);
        while q.len() > 8 {
            q.pop_front();
        }
        let ns = |m: &Image| m.header.stamp.nanos();
        let mut best: Option<(usize, usize)> = None;
        for (i, r) in self.a.iter().enumerate() {
            for (j, d) in self.b.iter().enumerate() {
                if (ns(r) - ns(d)).abs() <= self.slop_ns {
                    best = Some((i, j));
                }
            }
        }
        let (i, j) = best?;
        let r = self.a.drain(..=i).last().unwrap();
        let d = self.b.drain(..=j).last().unwrap();
        Some((r, d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    fn img(ns: u64) -> Image {
        let mut m = Image::default();
        m.header.stamp = rosrust::Time::from_nanos(ns as i64);
        m
    }
    #[test]
    fn guard_orders_stamps_and_sees_restarts() {
        let mut g = StampGuard::default();
        assert_eq!(g.check(0), Err(StampError::Zero));
        assert_eq!(g.check(5_000_000_000), Ok(StampCheck::InOrder));
        g.accept(5_000_000_000);
        assert!(matches!(g.check(5_000_000_000), Err(StampError::OutOfOrder { .. })));
        assert!(matches!(g.check(4_000_000_000), Err(StampError::OutOfOrder { .. })));
        assert_eq!(g.check(6_000_000_000), Ok(StampCheck::InOrder));
        assert_eq!(g.check(1_000_000_000), Ok(StampCheck::Restarted));
        assert_eq!(g.last_ns, None);
    }
    #[test]
    fn stamps_far_from_the_clock_are_dropped_and_a_clock_that_jumps_back_with_the_data_is_not() {
        let s = 1_000_000_000u64;
        let mut g = StampGuard { now_ns: 100 * s, ..Default::default() };
        assert_eq!(g.check(100 * s), Ok(StampCheck::InOrder));
        g.accept(100 * s);
        assert_eq!(g.check(70 * s), Err(StampError::Stale { stamp_ns: 70 * s, now_ns: 100 * s }));
        assert!(matches!(g.check(1_000_000_100 * s), Err(StampError::Ahead { .. })));
        assert_eq!(g.last_ns, Some(100 * s), "neither moved the guard");
        assert_eq!(g.check(101 * s), Ok(StampCheck::InOrder));
        // the bag played again: clock and data back at 1 s together
        g.now_ns = s;
        assert_eq!(g.check(s + 1), Ok(StampCheck::Restarted));
    }
    #[test]
    fn pairer_pairs_the_newest_match() {
        let mut p = Pairer::new(0.005);
        assert!(p.push(img(100_000_000), false).is_none());
        assert!(p.push(img(200_000_000), false).is_none());
        let (a, b) = p.push(img(201_000_000), true).unwrap();
        assert_eq!((a.header.stamp.nanos(), b.header.stamp.nanos()), (200_000_000, 201_000_000));
        assert!(p.push(img(100_000_000), true).is_none(), "the older frame was discarded");
        assert!(p.push(img(300_000_000), true).is_none());
        assert!(p.push(img(310_000_000), false).is_none(), "10 ms apart: no pair");
    }
}
