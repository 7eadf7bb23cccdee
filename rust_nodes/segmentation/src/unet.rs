//! The road U-Net (training/seg/), run by ONNX Runtime: normalise the RGB image exactly as
//! training did (each channel to mean 0 / std 1 over the image), pad to a multiple of 16 by
//! reflection, infer, crop, threshold the logit at 0 (probability 0.5).
use snow_common::{MonoImage, RgbImage};
use snow_onnx::ort::session::Session;
use snow_onnx::ort::value::TensorRef;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The shipped model (models/README.md says how it was trained).
pub fn default_model() -> PathBuf {
    snow_onnx::repo_root().join("models/road_unet.onnx")
}

/// The shipped model's road probability threshold, chosen on the monitoring set (seeds
/// 20000..20011, never the test seeds) as the one of 0.15, 0.25, 0.35, 0.5, 0.65 with the best road IoU.
pub const DEFAULT_MODEL_THRESHOLD: f64 = 0.35;

pub struct UNet {
    session: Session,
    input: String,
    /// Logit threshold (0 = probability 0.5).
    pub threshold: f32,
    buf: Vec<f32>,
}

/// Per-call timing: model = ONNX Runtime's run only, total = normalise + run + threshold.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timing {
    pub model_ms: f64,
    pub total_ms: f64,
}

/// Channel mean/std normalisation into CHW, padded by reflection to (pw, ph). Mirrors
/// `normalise` in training/seg/unet.py (float32, population std, std floored at 1e-3).
pub fn normalise(rgb: &RgbImage, pw: usize, ph: usize, out: &mut Vec<f32>) {
    let (w, h) = (rgb.width as usize, rgb.height as usize);
    let n = (w * h) as f64;
    let (mut sum, mut sq) = ([0f64; 3], [0f64; 3]);
    for px in rgb.data.chunks_exact(3) {
        for c in 0..3 {
            let v = px[c] as f64 / 255.0;
            sum[c] += v;
            sq[c] += v * v;
        }
    }
    let mut scale = [0f32; 3];
    let mut offset = [0f32; 3];
    for c in 0..3 {
        let mean = sum[c] / n;
        let std = (sq[c] / n - mean * mean).max(0.0).sqrt().max(1e-3);
        scale[c] = (1.0 / (255.0 * std)) as f32;
        offset[c] = (-mean / std) as f32;
    }
    out.clear();
    out.resize(3 * pw * ph, 0.0);
    let reflect = |i: usize, n: usize| if i < n { i } else { 2 * n - 2 - i };
    for y in 0..ph {
        let sy = reflect(y, h);
        for x in 0..pw {
            let sx = reflect(x, w);
            let p = &rgb.data[(sy * w + sx) * 3..(sy * w + sx) * 3 + 3];
            for c in 0..3 {
                out[c * pw * ph + y * pw + x] = p[c] as f32 * scale[c] + offset[c];
            }
        }
    }
}

impl UNet {
    pub fn load(model: &Path, threads: usize) -> Result<UNet, String> {
        let session = snow_onnx::session(model, threads)?;
        let (input, shape) = snow_onnx::first_input(&session).ok_or_else(|| format!("{}: the model has no input", model.display()))?;
        if shape.len() != 4 || shape[1] != 3 {
            return Err(format!("{}: input '{input}' has shape {shape:?}, expected [1, 3, H, W] (an RGB segmentation model)", model.display()));
        }
        Ok(UNet { session, input, threshold: 0.0, buf: Vec::new() })
    }

    /// Road where the probability exceeds `p` (0 < p < 1).
    pub fn set_probability_threshold(&mut self, p: f64) {
        self.threshold = (p / (1.0 - p)).ln() as f32;
    }

    /// Road mask (255 = road) of the image's size.
    pub fn segment(&mut self, rgb: &RgbImage) -> Result<MonoImage, String> {
        self.segment_timed(rgb).map(|(m, _)| m)
    }

    pub fn segment_timed(&mut self, rgb: &RgbImage) -> Result<(MonoImage, Timing), String> {
        let t0 = Instant::now();
        let (w, h) = (rgb.width as usize, rgb.height as usize);
        if w < 2 || h < 2 || rgb.data.len() != w * h * 3 {
            return Err(format!("image {}x{} with {} bytes: expected at least 2x2 and width*height*3 bytes", w, h, rgb.data.len()));
        }
        let (pw, ph) = (w.div_ceil(16) * 16, h.div_ceil(16) * 16);
        if pw >= 2 * w || ph >= 2 * h {
            return Err(format!("image {w}x{h} is too small for the U-Net (at least 16x16 after reflection padding)"));
        }
        normalise(rgb, pw, ph, &mut self.buf);
        let t1 = Instant::now();
        let tensor = TensorRef::from_array_view(([1usize, 3, ph, pw], &self.buf[..])).map_err(|e| format!("input tensor: {e}"))?;
        let outputs = self.session.run(snow_onnx::ort::inputs![self.input.as_str() => tensor]).map_err(|e| format!("inference: {e}"))?;
        let t2 = Instant::now();
        let (shape, logits) = outputs[0].try_extract_tensor::<f32>().map_err(|e| format!("output: {e}"))?;
        if shape.len() != 4 || shape[2] as usize != ph || shape[3] as usize != pw || shape[1] != 1 {
            return Err(format!("output shape {:?}, expected [1, 1, {ph}, {pw}]", &shape[..]));
        }
        let mut data = Vec::with_capacity(w * h);
        for y in 0..h {
            data.extend(logits[y * pw..y * pw + w].iter().map(|&l| if l > self.threshold { 255u8 } else { 0 }));
        }
        let mask = MonoImage { width: w as u32, height: h as u32, data };
        let model_ms = (t2 - t1).as_secs_f64() * 1e3;
        Ok((mask, Timing { model_ms, total_ms: t0.elapsed().as_secs_f64() * 1e3 }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalise_gives_zero_mean_unit_std_and_reflects() {
        let rgb = RgbImage { width: 3, height: 2, data: (0..18).map(|i| (i * 13) as u8).collect() };
        let mut out = Vec::new();
        normalise(&rgb, 4, 3, &mut out);
        assert_eq!(out.len(), 3 * 4 * 3);
        for c in 0..3 {
            let plane = &out[c * 12..(c + 1) * 12];
            // the unpadded part has mean 0 and std 1
            let v: Vec<f32> = (0..2).flat_map(|y| (0..3).map(move |x| (y, x))).map(|(y, x)| plane[y * 4 + x]).collect();
            let m = v.iter().sum::<f32>() / 6.0;
            let s = (v.iter().map(|a| (a - m) * (a - m)).sum::<f32>() / 6.0).sqrt();
            assert!(m.abs() < 1e-5 && (s - 1.0).abs() < 1e-4, "channel {c}: mean {m} std {s}");
            // column 3 reflects column 1, row 2 reflects row 0
            assert_eq!(plane[3], plane[1]);
            assert_eq!(plane[2 * 4 + 1], plane[1]);
        }
    }

    #[test]
    fn a_flat_image_does_not_divide_by_zero() {
        let rgb = RgbImage { width: 16, height: 16, data: vec![200; 16 * 16 * 3] };
        let mut out = Vec::new();
        normalise(&rgb, 16, 16, &mut out);
        assert!(out.iter().all(|v| v.is_finite() && v.abs() < 1e-3));
    }
}
