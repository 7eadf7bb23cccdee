//! Stamp policies shared by the camera nodes: the order guard (zero stamps, late frames, time
//! restarting) and the pairing of two image streams by stamp (RGB + depth, depth + mask).
use crate::msg::sensor_msgs::Image;
use std::collections::VecDeque;

/// Stamps further back than this (2 s) from the last frame are a restart of time (a bag played
/// again, a simulator reset), not a late frame.
pub const TIME_JUMP_BACK_NS: u64 = 2_000_000_000;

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
}

impl std::fmt::Display for StampError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StampError::Zero => write!(f, "dropping frame with a zero stamp"),
            StampError::OutOfOrder { stamp_ns, last_ns } => {
                write!(f, "dropping frame stamped {:.3} s: not newer than the last one ({:.3} s)", *stamp_ns as f64 * 1e-9, *last_ns as f64 * 1e-9)
            }
        }
    }
}

/// The last accepted stamp of a stream.
#[derive(Clone, Copy, Debug, Default)]
pub struct StampGuard {
    pub last_ns: Option<u64>,
}

impl StampGuard {
    /// Is a frame stamped `ns` to be processed? (Does not record it: call `accept` once it was.)
    pub fn check(&mut self, ns: u64) -> Result<StampCheck, StampError> {
        if ns == 0 {
            return Err(StampError::Zero);
        }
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
