//! Key expressions: every channel of `snow_mission::CHANNELS` on `snow/link/<topic>`
//! (/ugv/local_trajectory -> snow/link/ugv/local_trajectory), the UGV side's request for a full
//! costmap, and the simulation's wires (the UGV's clock and wheels), which are not radio traffic.
use snow_mission::CHANNELS;

/// Everything the link carries is under this prefix.
pub const ROOT: &str = "snow/link";
/// UGV -> UAV: the UGV side has no costmap or missed an update; send the next full one.
pub const NEED_FULL: &str = "snow/link/need_full";
/// Simulation only, on their own session: /clock to the UGV host, /ugv/cmd_vel back to the
/// simulator (on a real UGV its controller and its drive share a host).
pub const SIM_CLOCK: &str = "snow/sim/clock";
pub const SIM_CMD_VEL: &str = "snow/sim/ugv/cmd_vel";

/// The key expression of channel `i`.
pub fn key_of(i: usize) -> String {
    format!("{ROOT}{}", CHANNELS[i].0)
}

/// The channel whose key expression this is.
pub fn channel_of_key(key: &str) -> Option<usize> {
    let topic = key.strip_prefix(ROOT)?;
    CHANNELS.iter().position(|c| c.0 == topic)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_channel_has_its_own_key_and_back() {
        for i in 0..CHANNELS.len() {
            let k = key_of(i);
            assert!(zenoh_key_is_valid(&k), "{k}");
            assert_eq!(channel_of_key(&k), Some(i));
        }
        assert_eq!(key_of(snow_mission::channel_of("/ugv/local_trajectory").unwrap()), "snow/link/ugv/local_trajectory");
        assert_eq!(channel_of_key(NEED_FULL), None);
        assert_eq!(channel_of_key("snow/link/ugv/cmd_vel"), None, "not a channel");
        assert_eq!(channel_of_key("other/ugv/odometry"), None);
    }

    fn zenoh_key_is_valid(k: &str) -> bool {
        zenoh::key_expr::KeyExpr::try_from(k.to_string()).is_ok()
    }
}
