//! Otsu's method (maximum between-class variance of the grey histogram).
use snow_common::{MonoImage, RgbImage};

/// Which side of the threshold is called road.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Polarity {
    /// Road is the darker class (packed, tracked snow is slightly darker than powder).
    Dark,
    Bright,
}

impl std::str::FromStr for Polarity {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "dark" => Ok(Polarity::Dark),
            "bright" => Ok(Polarity::Bright),
            _ => Err(format!("polarity must be 'dark' or 'bright', not '{s}'")),
        }
    }
}

/// Otsu threshold of a grey image: pixels > t form the bright class.
pub fn threshold(grey: &MonoImage) -> u8 {
    let mut hist = [0u64; 256];
    for &v in &grey.data {
        hist[v as usize] += 1;
    }
    let total = grey.data.len() as f64;
    let sum_all: f64 = hist.iter().enumerate().map(|(i, &h)| i as f64 * h as f64).sum();
    let (mut w0, mut sum0, mut best, mut best_t) = (0.0, 0.0, -1.0, 0u8);
    for t in 0..256 {
        w0 += hist[t] as f64;
        if w0 == 0.0 {
            continue;
        }
        let w1 = total - w0;
        if w1 == 0.0 {
            break;
        }
        sum0 += t as f64 * hist[t] as f64;
        let (m0, m1) = (sum0 / w0, (sum_all - sum0) / w1);
        let between = w0 * w1 * (m0 - m1) * (m0 - m1);
        if between > best {
            best = between;
            best_t = t as u8;
        }
    }
    best_t
}

/// Road mask (255 = road) by Otsu on the grey image.
pub fn segment(rgb: &RgbImage, polarity: Polarity) -> MonoImage {
    let grey = rgb.to_grey();
    let t = threshold(&grey);
    let data = grey
        .data
        .iter()
        .map(|&v| {
            let bright = v > t;
            if bright == (polarity == Polarity::Bright) { 255 } else { 0 }
        })
        .collect();
    MonoImage { width: rgb.width, height: rgb.height, data }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn separates_a_bimodal_image() {
        let mut img = RgbImage::new(10, 10);
        for (i, p) in img.data.chunks_exact_mut(3).enumerate() {
            let v = if i % 10 < 4 { 60 } else { 200 };
            p.copy_from_slice(&[v, v, v]);
        }
        let t = threshold(&img.to_grey());
        assert!((60..200).contains(&t));
        let m = segment(&img, Polarity::Dark);
        assert_eq!(m.data.iter().filter(|&&v| v == 255).count(), 40);
        assert_eq!(segment(&img, Polarity::Bright).data.iter().filter(|&&v| v == 255).count(), 60);
    }
}

/// The baseline as evaluated: Otsu with whichever polarity scores the higher road IoU against
/// `truth` on this image (a generous baseline: a real method cannot peek at the truth).
pub fn best_polarity_confusion(rgb: &RgbImage, truth: &MonoImage) -> crate::metrics::Confusion {
    best_polarity(rgb, truth).1
}

/// The mask of the better polarity (dark on a tie) and its confusion against `truth`.
pub fn best_polarity(rgb: &RgbImage, truth: &MonoImage) -> (MonoImage, crate::metrics::Confusion) {
    use crate::metrics::Confusion;
    let (dark, bright) = (segment(rgb, Polarity::Dark), segment(rgb, Polarity::Bright));
    let (a, b) = (Confusion::of(&dark, truth), Confusion::of(&bright, truth));
    if b.iou() > a.iou() { (bright, b) } else { (dark, a) }
}
