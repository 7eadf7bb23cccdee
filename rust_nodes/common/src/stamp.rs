//! Time stamps as ROS has them (sec, nsec), from and to seconds of sim time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Stamp {
    pub sec: u32,
    pub nsec: u32,
}

impl Stamp {
    pub fn from_secs(t: f64) -> Self {
        let t = t.max(0.0);
        let ns = (t * 1e9).round() as u64;
        Stamp { sec: (ns / 1_000_000_000) as u32, nsec: (ns % 1_000_000_000) as u32 }
    }
    pub fn from_nanos(ns: u64) -> Self {
        Stamp { sec: (ns / 1_000_000_000) as u32, nsec: (ns % 1_000_000_000) as u32 }
    }
    pub fn secs(&self) -> f64 {
        self.sec as f64 + self.nsec as f64 * 1e-9
    }
    pub fn nanos(&self) -> u64 {
        self.sec as u64 * 1_000_000_000 + self.nsec as u64
    }
}
