//! Seeded lattice value noise and fractal sums, the texture and relief source of the world.
//! Hash-based (no tables), so evaluation is deterministic and cheap.

#[inline]
fn hash2(seed: u32, x: i32, y: i32) -> u32 {
    let mut h = seed ^ (x as u32).wrapping_mul(0x27d4_eb2d) ^ (y as u32).wrapping_mul(0x1656_67b1);
    h = (h ^ (h >> 15)).wrapping_mul(0x85eb_ca6b);
    h = (h ^ (h >> 13)).wrapping_mul(0xc2b2_ae35);
    h ^ (h >> 16)
}

/// Uniform in [-1, 1] at an integer lattice point.
#[inline]
pub fn lattice(seed: u32, x: i32, y: i32) -> f32 {
    (hash2(seed, x, y) >> 8) as f32 * (2.0 / 16_777_216.0) - 1.0
}

#[inline]
fn smooth(t: f32) -> f32 {
    t * t * (3.0 - 2.0 * t)
}

/// Value noise in [-1, 1], period-free, unit lattice spacing.
#[inline]
pub fn value(seed: u32, x: f32, y: f32) -> f32 {
    let (xf, yf) = (x.floor(), y.floor());
    let (xi, yi) = (xf as i32, yf as i32);
    let (tx, ty) = (smooth(x - xf), smooth(y - yf));
    let a = lattice(seed, xi, yi);
    let b = lattice(seed, xi + 1, yi);
    let c = lattice(seed, xi, yi + 1);
    let d = lattice(seed, xi + 1, yi + 1);
    let ab = a + (b - a) * tx;
    let cd = c + (d - c) * tx;
    ab + (cd - ab) * ty
}

/// Fractal sum of `octaves` value-noise layers, first at `scale` metres, roughly in [-1, 1].
pub fn fbm(seed: u32, x: f32, y: f32, scale: f32, octaves: u32) -> f32 {
    let (mut f, mut amp, mut sum, mut norm) = (1.0 / scale, 1.0, 0.0, 0.0);
    for o in 0..octaves {
        sum += amp * value(seed.wrapping_add(o * 1013), x * f, y * f);
        norm += amp;
        f *= 2.03;
        amp *= 0.5;
    }
    sum / norm
}

/// A uniform in [0, 1) from a few integers (for per-pixel or per-flake randomness).
#[inline]
pub fn hash01(seed: u32, a: i32, b: i32) -> f32 {
    (hash2(seed, a, b) >> 8) as f32 / 16_777_216.0
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn bounded_continuous_deterministic() {
        let mut prev = value(7, 0.0, 0.3);
        for i in 1..2000 {
            let x = i as f32 * 0.01;
            let v = value(7, x, 0.3);
            assert!((-1.0..=1.0).contains(&v));
            assert!((v - prev).abs() < 0.05, "jump at {x}");
            prev = v;
        }
        assert_eq!(fbm(3, 1.5, 2.5, 10.0, 4), fbm(3, 1.5, 2.5, 10.0, 4));
        assert_ne!(value(1, 0.5, 0.5), value(2, 0.5, 0.5));
    }
}
