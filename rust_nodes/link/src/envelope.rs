//! The envelope each sample carries in its attachment: 24 bytes, little-endian: the channel's
//! sequence number (from 0, one per message sent on it), the sender's ROS time and its wall-clock
//! time at sending (ns since the Unix epoch). The receiver counts gaps in the sequence as lost,
//! compares the ROS time with its own for the message's age (the robots' clocks must agree, as
//! ROS across machines already needs), and the wall-clock times for the latency.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Envelope {
    pub seq: u64,
    pub ros_ns: u64,
    pub wall_ns: u64,
}

pub const LEN: usize = 24;

impl Envelope {
    pub fn to_bytes(&self) -> [u8; LEN] {
        let mut b = [0u8; LEN];
        b[0..8].copy_from_slice(&self.seq.to_le_bytes());
        b[8..16].copy_from_slice(&self.ros_ns.to_le_bytes());
        b[16..24].copy_from_slice(&self.wall_ns.to_le_bytes());
        b
    }

    pub fn from_bytes(b: &[u8]) -> Result<Envelope, String> {
        if b.len() != LEN {
            return Err(format!("an envelope of {} bytes, not {LEN}", b.len()));
        }
        let u = |i: usize| u64::from_le_bytes(b[i..i + 8].try_into().unwrap());
        Ok(Envelope { seq: u(0), ros_ns: u(8), wall_ns: u(16) })
    }
}

/// Wall-clock time now (ns since the Unix epoch).
pub fn wall_ns() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_wrong_lengths() {
        let e = Envelope { seq: 7, ros_ns: 12_345_000_000, wall_ns: u64::MAX - 3 };
        assert_eq!(Envelope::from_bytes(&e.to_bytes()), Ok(e));
        assert!(Envelope::from_bytes(&[]).is_err());
        assert!(Envelope::from_bytes(&e.to_bytes()[..23]).is_err());
        assert!(Envelope::from_bytes(&[0; 25]).is_err());
    }
}
