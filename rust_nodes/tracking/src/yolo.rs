//! A detector in YOLOv5's ONNX export convention, so a user's own `export.py --include onnx`
//! model drops in: input `images` [1, 3, S, S] (letterboxed RGB in 0..1, padding grey 114),
//! output [1, N, 5 + nc] with rows cx, cy, w, h (input pixels), objectness, class scores, already
//! sigmoid. Non-maximum suppression is ours (per class, YOLOv5's defaults: confidence 0.25,
//! IoU 0.45, at most 300 detections).
use opencv::core::{Mat, Size, CV_8UC3};
use opencv::imgproc;
use opencv::prelude::*;
use snow_common::RgbImage;
use snow_onnx::ort::session::Session;
use snow_onnx::ort::value::TensorRef;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The shipped UGV detector (models/README.md says how it was trained).
pub fn default_model() -> PathBuf {
    snow_onnx::repo_root().join("models/ugv_yolov5n.onnx")
}

/// A detection in original image pixels (x0, y0, x1, y1; exclusive max like the labels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
    /// objectness x class score
    pub score: f64,
    pub class: usize,
}

impl Detection {
    pub fn centre(&self) -> (f64, f64) {
        ((self.x0 + self.x1) / 2.0, (self.y0 + self.y1) / 2.0)
    }
    pub fn area(&self) -> f64 {
        (self.x1 - self.x0).max(0.0) * (self.y1 - self.y0).max(0.0)
    }
}

pub fn iou(a: &Detection, b: &Detection) -> f64 {
    let w = (a.x1.min(b.x1) - a.x0.max(b.x0)).max(0.0);
    let h = (a.y1.min(b.y1) - a.y0.max(b.y0)).max(0.0);
    let inter = w * h;
    let union = a.area() + b.area() - inter;
    if union > 0.0 { inter / union } else { 0.0 }
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NmsParams {
    pub conf: f64,
    pub iou: f64,
    pub max_det: usize,
}

impl Default for NmsParams {
    fn default() -> Self {
        NmsParams { conf: 0.25, iou: 0.45, max_det: 300 }
    }
}

/// Greedy NMS per class, highest score first.
pub fn nms(mut dets: Vec<Detection>, iou_thr: f64, max_det: usize) -> Vec<Detection> {
    dets.sort_by(|a, b| b.score.total_cmp(&a.score));
    let mut keep: Vec<Detection> = Vec::new();
    for d in dets {
        if keep.len() >= max_det {
            break;
        }
        if keep.iter().all(|k| k.class != d.class || iou(k, &d) <= iou_thr) {
            keep.push(d);
        }
    }
    keep
}

/// YOLOv5's letterbox: scale to fit S x S keeping the aspect ratio, centre, pad with 114.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Letterbox {
    pub size: usize,
    pub scale: f64,
    pub left: usize,
    pub top: usize,
    pub new_w: usize,
    pub new_h: usize,
}

impl Letterbox {
    pub fn new(w: usize, h: usize, size: usize) -> Letterbox {
        let scale = (size as f64 / h as f64).min(size as f64 / w as f64);
        let (new_w, new_h) = (((w as f64 * scale).round() as usize).min(size), ((h as f64 * scale).round() as usize).min(size));
        let (dw, dh) = ((size - new_w) as f64 / 2.0, (size - new_h) as f64 / 2.0);
        // as utils/augmentations.py: top = round(dh - 0.1), left = round(dw - 0.1)
        let (top, left) = ((dh - 0.1).round().max(0.0) as usize, (dw - 0.1).round().max(0.0) as usize);
        Letterbox { size, scale, left, top, new_w, new_h }
    }

    /// Letterbox pixels back to original pixels.
    pub fn to_original(&self, x: f64, y: f64) -> (f64, f64) {
        ((x - self.left as f64) / self.scale, (y - self.top as f64) / self.scale)
    }

    /// The CHW float tensor (RGB, 0..1) of `rgb` letterboxed; resize as cv2.INTER_LINEAR.
    pub fn tensor(&self, rgb: &RgbImage, out: &mut Vec<f32>) -> Result<(), String> {
        let (w, h) = (rgb.width as usize, rgb.height as usize);
        let s = self.size;
        out.clear();
        out.resize(3 * s * s, 114.0 / 255.0);
        let resized;
        let (src, sw): (&[u8], usize) = if self.new_w == w && self.new_h == h {
            (&rgb.data, w)
        } else {
            let m = Mat::new_rows_cols_with_data(h as i32, (w * 3) as i32, &rgb.data).map_err(|e| e.to_string())?;
            let m = m.reshape(3, h as i32).map_err(|e| e.to_string())?;
            let mut r = Mat::default();
            imgproc::resize(&m, &mut r, Size::new(self.new_w as i32, self.new_h as i32), 0.0, 0.0, imgproc::INTER_LINEAR).map_err(|e| e.to_string())?;
            debug_assert_eq!(r.typ(), CV_8UC3);
            resized = r.data_bytes().map_err(|e| e.to_string())?.to_vec();
            (&resized, self.new_w)
        };
        let plane = s * s;
        for y in 0..self.new_h {
            let row = &src[y * sw * 3..(y * sw + self.new_w) * 3];
            let o = (y + self.top) * s + self.left;
            for (x, px) in row.chunks_exact(3).enumerate() {
                for c in 0..3 {
                    out[c * plane + o + x] = px[c] as f32 / 255.0;
                }
            }
        }
        Ok(())
    }
}

/// Decode YOLOv5's [N, 5 + nc] rows (flattened) into detections in original pixels, clipped to
/// the image, before NMS.
pub fn decode(rows: &[f32], stride: usize, lb: &Letterbox, w: f64, h: f64, conf: f64) -> Vec<Detection> {
    let mut out = Vec::new();
    for r in rows.chunks_exact(stride) {
        let obj = r[4] as f64;
        if obj < conf {
            continue;
        }
        let (class, cls) = r[5..].iter().enumerate().fold((0, 0.0f32), |a, (i, &v)| if v > a.1 { (i, v) } else { a });
        let score = if stride > 5 { obj * cls as f64 } else { obj };
        if score < conf || !score.is_finite() {
            continue;
        }
        let (cx, cy, bw, bh) = (r[0] as f64, r[1] as f64, r[2] as f64, r[3] as f64);
        let (x0, y0) = lb.to_original(cx - bw / 2.0, cy - bh / 2.0);
        let (x1, y1) = lb.to_original(cx + bw / 2.0, cy + bh / 2.0);
        let d = Detection { x0: x0.clamp(0.0, w), y0: y0.clamp(0.0, h), x1: x1.clamp(0.0, w), y1: y1.clamp(0.0, h), score, class };
        if d.area() > 0.0 {
            out.push(d);
        }
    }
    out
}

#[derive(Clone, Copy, Debug, Default)]
pub struct Timing {
    pub model_ms: f64,
    pub total_ms: f64,
}

pub struct Detector {
    session: Session,
    input: String,
    pub size: usize,
    pub classes: usize,
    pub nms: NmsParams,
    buf: Vec<f32>,
}

impl Detector {
    /// Open a YOLOv5-format model; a fixed input size is read from the model, a dynamic one
    /// uses `default_size` (320).
    pub fn load(model: &Path, threads: usize) -> Result<Detector, String> {
        let session = snow_onnx::session(model, threads)?;
        let (input, shape) = snow_onnx::first_input(&session).ok_or_else(|| format!("{}: the model has no input", model.display()))?;
        if shape.len() != 4 || shape[1] != 3 || (shape[2] > 0 && shape[3] > 0 && shape[2] != shape[3]) {
            return Err(format!("{}: input '{input}' has shape {shape:?}, expected YOLOv5's [1, 3, S, S]", model.display()));
        }
        let size = if shape[2] > 0 { shape[2] as usize } else { 320 };
        let out = session.outputs().first().ok_or_else(|| format!("{}: the model has no output", model.display()))?;
        let oshape = out.dtype().tensor_shape().map(|s| s.to_vec()).unwrap_or_default();
        let classes = match oshape.len() {
            3 if oshape[2] > 5 || oshape[2] == -1 => (oshape[2] - 5).max(1) as usize,
            5 => {
                return Err(format!(
                    "{}: output '{}' has shape {oshape:?}: the raw-grid layout (per-level [1, 3, H, W, 5+nc] before decoding) is not supported; export with YOLOv5's export.py --include onnx (the default, decoded [1, N, 5+nc] layout)",
                    model.display(),
                    out.name()
                ))
            }
            _ => return Err(format!("{}: output '{}' has shape {oshape:?}, expected YOLOv5's [1, N, 5 + nc]", model.display(), out.name())),
        };
        Ok(Detector { session, input, size, classes, nms: NmsParams::default(), buf: Vec::new() })
    }

    pub fn detect(&mut self, rgb: &RgbImage) -> Result<Vec<Detection>, String> {
        self.detect_timed(rgb).map(|(d, _)| d)
    }

    pub fn detect_timed(&mut self, rgb: &RgbImage) -> Result<(Vec<Detection>, Timing), String> {
        let t0 = Instant::now();
        let (w, h) = (rgb.width as usize, rgb.height as usize);
        if w < 2 || h < 2 || rgb.data.len() != w * h * 3 {
            return Err(format!("image {}x{} with {} bytes: expected at least 2x2 and width*height*3 bytes", w, h, rgb.data.len()));
        }
        let lb = Letterbox::new(w, h, self.size);
        lb.tensor(rgb, &mut self.buf)?;
        let s = self.size;
        let t1 = Instant::now();
        let tensor = TensorRef::from_array_view(([1usize, 3, s, s], &self.buf[..])).map_err(|e| format!("input tensor: {e}"))?;
        let outputs = self.session.run(snow_onnx::ort::inputs![self.input.as_str() => tensor]).map_err(|e| format!("inference: {e}"))?;
        let t2 = Instant::now();
        let (shape, rows) = outputs[0].try_extract_tensor::<f32>().map_err(|e| format!("output: {e}"))?;
        if shape.len() != 3 || shape[2] < 5 {
            return Err(format!("output shape {:?}, expected [1, N, 5 + nc]", &shape[..]));
        }
        let dets = decode(rows, shape[2] as usize, &lb, w as f64, h as f64, self.nms.conf);
        let dets = nms(dets, self.nms.iou, self.nms.max_det);
        Ok((dets, Timing { model_ms: (t2 - t1).as_secs_f64() * 1e3, total_ms: t0.elapsed().as_secs_f64() * 1e3 }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn det(x0: f64, y0: f64, x1: f64, y1: f64, score: f64, class: usize) -> Detection {
        Detection { x0, y0, x1, y1, score, class }
    }

    #[test]
    fn letterbox_of_320x240_pads_40_rows_and_maps_back() {
        let lb = Letterbox::new(320, 240, 320);
        assert_eq!((lb.scale, lb.left, lb.top, lb.new_w, lb.new_h), (1.0, 0, 40, 320, 240));
        assert_eq!(lb.to_original(100.0, 140.0), (100.0, 100.0));
        let lb = Letterbox::new(640, 480, 320);
        assert_eq!((lb.scale, lb.left, lb.top, lb.new_w, lb.new_h), (0.5, 0, 40, 320, 240));
        assert_eq!(lb.to_original(100.0, 140.0), (200.0, 200.0));
    }

    #[test]
    fn letterbox_tensor_pads_grey_and_keeps_pixels() {
        let mut rgb = RgbImage::new(4, 2);
        rgb.data[0..3].copy_from_slice(&[255, 0, 51]);
        let lb = Letterbox::new(4, 2, 4);
        let mut t = Vec::new();
        lb.tensor(&rgb, &mut t).unwrap();
        assert_eq!(t.len(), 48);
        // row 0 is padding, the image starts at row 1
        assert!((t[0] - 114.0 / 255.0).abs() < 1e-6);
        assert_eq!((t[4], t[16 + 4], t[32 + 4]), (1.0, 0.0, 0.2));
        // downscaled by OpenCV
        let big = RgbImage { width: 8, height: 4, data: vec![200; 8 * 4 * 3] };
        lb.tensor(&big, &mut t).unwrap_or_else(|e| panic!("{e}"));
        let lb2 = Letterbox::new(8, 4, 4);
        lb2.tensor(&big, &mut t).unwrap();
        assert!((t[4] - 200.0 / 255.0).abs() < 1e-6, "{}", t[4]);
    }

    #[test]
    fn decode_scores_are_objectness_times_class_and_map_to_the_image() {
        let lb = Letterbox::new(320, 240, 320);
        // cx cy w h obj cls0 cls1
        let rows = [
            100.0, 140.0, 20.0, 10.0, 0.9, 0.9, 0.1, // kept: score 0.81, class 0
            50.0, 60.0, 10.0, 10.0, 0.5, 0.2, 0.4, // 0.2 < 0.25: dropped
            5.0, 45.0, 20.0, 20.0, 0.8, 0.1, 0.9, // kept, clipped at x = 0 and y = 0
        ];
        let d = decode(&rows, 7, &lb, 320.0, 240.0, 0.25);
        assert_eq!(d.len(), 2);
        assert!((d[0].score - 0.81).abs() < 1e-6 && d[0].class == 0);
        assert_eq!((d[0].x0, d[0].y0, d[0].x1, d[0].y1), (90.0, 95.0, 110.0, 105.0));
        assert_eq!((d[1].x0, d[1].y0, d[1].class), (0.0, 0.0, 1));
        // non-finite rows never become detections
        let bad = [f32::NAN, 1.0, 1.0, 1.0, 0.9, 0.9, 0.9];
        assert!(decode(&bad, 7, &lb, 320.0, 240.0, 0.25).is_empty());
    }

    #[test]
    fn nms_suppresses_overlaps_within_a_class_only() {
        let d = vec![
            det(0.0, 0.0, 10.0, 10.0, 0.8, 0),
            det(1.0, 0.0, 11.0, 10.0, 0.9, 0), // IoU 0.82 with the first: the first goes
            det(1.0, 0.0, 11.0, 10.0, 0.7, 1), // other class: kept
            det(20.0, 20.0, 30.0, 30.0, 0.3, 0),
        ];
        let k = nms(d, 0.45, 300);
        assert_eq!(k.len(), 3);
        assert_eq!(k[0].score, 0.9);
        assert!(k.iter().all(|x| x.score != 0.8));
        assert_eq!(nms(vec![det(0.0, 0.0, 1.0, 1.0, 0.5, 0); 5], 0.45, 300).len(), 1);
        let many: Vec<Detection> = (0..10).map(|i| det(20.0 * i as f64, 0.0, 20.0 * i as f64 + 5.0, 5.0, 0.5, 0)).collect();
        assert_eq!(nms(many, 0.45, 4).len(), 4);
    }
}
