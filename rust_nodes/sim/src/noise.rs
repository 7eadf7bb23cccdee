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

/// [`fbm`] along a row of fixed `y`, bit for bit the same values: each octave keeps its four
/// lattice corners while `x` stays in one lattice cell (their hashes are most of fbm's cost
/// when neighbouring samples are closer than the lattice spacing, as in the world's grids).
pub struct FbmRow {
    octaves: Vec<RowOctave>,
    norm: f32,
}

struct RowOctave {
    seed: u32,
    f: f32,
    amp: f32,
    yi: i32,
    ty: f32,
    /// the lattice column of `corners`, None before the first sample
    xi: Option<i32>,
    /// lattice values at (xi, yi), (xi + 1, yi), (xi, yi + 1), (xi + 1, yi + 1)
    corners: [f32; 4],
}

impl FbmRow {
    /// The row at `y` of `fbm(seed, _, y, scale, octaves)`.
    pub fn new(seed: u32, y: f32, scale: f32, octaves: u32) -> Self {
        let (mut f, mut amp, mut norm) = (1.0 / scale, 1.0f32, 0.0f32);
        let mut v = Vec::with_capacity(octaves as usize);
        for o in 0..octaves {
            let ys = y * f;
            let yf = ys.floor();
            v.push(RowOctave { seed: seed.wrapping_add(o * 1013), f, amp, yi: yf as i32, ty: smooth(ys - yf), xi: None, corners: [0.0; 4] });
            norm += amp;
            f *= 2.03;
            amp *= 0.5;
        }
        FbmRow { octaves: v, norm }
    }

    /// `fbm(seed, x, y, scale, octaves)` of the row.
    pub fn at(&mut self, x: f32) -> f32 {
        let mut sum = 0.0f32;
        for o in &mut self.octaves {
            let xs = x * o.f;
            let xf = xs.floor();
            let xi = xf as i32;
            if o.xi != Some(xi) {
                o.corners = [lattice(o.seed, xi, o.yi), lattice(o.seed, xi + 1, o.yi), lattice(o.seed, xi, o.yi + 1), lattice(o.seed, xi + 1, o.yi + 1)];
                o.xi = Some(xi);
            }
            let tx = smooth(xs - xf);
            let [a, b, c, d] = o.corners;
            let ab = a + (b - a) * tx;
            let cd = c + (d - c) * tx;
            sum += o.amp * (ab + (cd - ab) * o.ty);
        }
        sum / self.norm
    }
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

    #[test]
    fn a_rows_fbm_is_fbm_bit_for_bit() {
        for (seed, scale, octaves) in [(3u32, 90.0f32, 2u32), (0x55, 22.0, 3), (0x99, 1.2, 3), (7, 0.05, 4)] {
            for iy in [-1000i32, -3, 0, 1, 777] {
                let y = (iy as f64 * 0.1 + 0.05) as f32;
                let mut row = FbmRow::new(seed, y, scale, octaves);
                // forwards across cells, then a jump back (the cache follows any order)
                for ix in (-1000..1000).chain([5, -700, 5]) {
                    let x = ((ix as f64 + 0.5) * 0.1 - 100.0) as f32;
                    assert_eq!(row.at(x).to_bits(), fbm(seed, x, y, scale, octaves).to_bits(), "seed {seed} scale {scale} at ({x}, {y})");
                }
            }
        }
    }
}
