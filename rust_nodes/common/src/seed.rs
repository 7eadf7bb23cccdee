//! Seeds: every random thing in snow_nav takes one. `derive` splits a run's seed into
//! independent streams (world, weather, each sensor) so that changing one part of a scenario
//! does not reshuffle the others.

/// SplitMix64 of (seed, stream): a well-mixed 64-bit seed for a sub-generator.
pub fn derive(seed: u64, stream: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in stream.bytes() {
        h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
    }
    splitmix(seed ^ splitmix(h))
}

pub fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Parse a seed range "A..B" (inclusive-exclusive, as Rust ranges), "A..=B" or a single "A".
pub fn parse_range(s: &str) -> Result<Vec<u64>, String> {
    let s = s.trim();
    let parse = |t: &str| t.trim().parse::<u64>().map_err(|e| format!("bad seed '{t}': {e}"));
    if let Some((a, b)) = s.split_once("..=") {
        let (a, b) = (parse(a)?, parse(b)?);
        if b < a { return Err(format!("empty seed range {s}")); }
        Ok((a..=b).collect())
    } else if let Some((a, b)) = s.split_once("..") {
        let (a, b) = (parse(a)?, parse(b)?);
        if b <= a { return Err(format!("empty seed range {s}")); }
        Ok((a..b).collect())
    } else {
        Ok(vec![parse(s)?])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn ranges() {
        assert_eq!(parse_range("3..6").unwrap(), vec![3, 4, 5]);
        assert_eq!(parse_range("3..=4").unwrap(), vec![3, 4]);
        assert_eq!(parse_range("7").unwrap(), vec![7]);
        assert!(parse_range("5..5").is_err());
        assert!(parse_range("x..5").is_err());
        assert_ne!(derive(1, "imu"), derive(1, "gps"));
        assert_eq!(derive(1, "imu"), derive(1, "imu"));
    }
}
