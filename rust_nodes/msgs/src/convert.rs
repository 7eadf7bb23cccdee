//! Conversions between sensor_msgs and snow_common's image and camera types. Every
//! `*_from_msg` validates encoding, sizes and step and returns a clear error instead of panicking.
use crate::msg::sensor_msgs::{CameraInfo, Image};
use crate::msg::std_msgs::Header;
use snow_common::{DepthImage, MonoImage, PinholeCamera, RgbImage};
use std::fmt;

#[derive(Debug, Clone, PartialEq)]
pub enum ImageError {
    Encoding { got: String, expected: &'static str },
    Size { width: u32, height: u32, step: u32, len: usize },
    Empty,
}

impl fmt::Display for ImageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImageError::Encoding { got, expected } => write!(f, "unsupported encoding '{got}' (expected {expected})"),
            ImageError::Size { width, height, step, len } => {
                write!(f, "image size does not match its data: {width}x{height}, step {step}, {len} bytes (step x height expected)")
            }
            ImageError::Empty => write!(f, "empty image (0 width or height)"),
        }
    }
}
impl std::error::Error for ImageError {}

impl ImageError {
    /// The kind of problem, for rate-limited logging (`crate::log`).
    pub fn kind(&self) -> &'static str {
        ["image: encoding", "image: size", "image: empty"][self.kind_index()]
    }
    /// 0 encoding, 1 size, 2 empty: for a node's own kinds per image (rgb, depth, mask).
    pub fn kind_index(&self) -> usize {
        match self {
            ImageError::Encoding { .. } => 0,
            ImageError::Size { .. } => 1,
            ImageError::Empty => 2,
        }
    }
}

fn check(msg: &Image, bpp: u32) -> Result<(), ImageError> {
    if msg.width == 0 || msg.height == 0 {
        return Err(ImageError::Empty);
    }
    let size_err = || ImageError::Size { width: msg.width, height: msg.height, step: msg.step, len: msg.data.len() };
    let row = msg.width.checked_mul(bpp).ok_or_else(size_err)?;
    let need = (msg.step as u64) * (msg.height as u64);
    if msg.step < row || (msg.data.len() as u64) != need {
        return Err(size_err());
    }
    Ok(())
}

/// Rows of `msg` without the step padding.
fn rows(msg: &Image, bpp: u32) -> impl Iterator<Item = &[u8]> {
    let row = (msg.width * bpp) as usize;
    msg.data.chunks(msg.step as usize).take(msg.height as usize).map(move |r| &r[..row])
}

/// rgb8, bgr8, rgba8 or bgra8 -> RGB (the alpha dropped).
pub fn rgb_from_msg(msg: &Image) -> Result<RgbImage, ImageError> {
    let (swap, bpp) = match msg.encoding.as_str() {
        "rgb8" => (false, 3),
        "bgr8" => (true, 3),
        "rgba8" => (false, 4),
        "bgra8" => (true, 4),
        other => return Err(ImageError::Encoding { got: other.to_string(), expected: "rgb8, bgr8, rgba8 or bgra8" }),
    };
    check(msg, bpp)?;
    let mut data = Vec::with_capacity((msg.width * msg.height * 3) as usize);
    for r in rows(msg, bpp) {
        if !swap && bpp == 3 {
            data.extend_from_slice(r);
            continue;
        }
        for p in r.chunks_exact(bpp as usize) {
            data.extend_from_slice(&if swap { [p[2], p[1], p[0]] } else { [p[0], p[1], p[2]] });
        }
    }
    Ok(RgbImage { width: msg.width, height: msg.height, data })
}

/// mono8 -> grey.
pub fn mono_from_msg(msg: &Image) -> Result<MonoImage, ImageError> {
    if msg.encoding != "mono8" && msg.encoding != "8UC1" {
        return Err(ImageError::Encoding { got: msg.encoding.clone(), expected: "mono8" });
    }
    check(msg, 1)?;
    Ok(MonoImage { width: msg.width, height: msg.height, data: rows(msg, 1).flatten().copied().collect() })
}

/// 32FC1 metres (or 16UC1 millimetres, as OpenNI drivers publish) -> metres.
pub fn depth_from_msg(msg: &Image) -> Result<DepthImage, ImageError> {
    let big = msg.is_bigendian != 0;
    let data: Vec<f32> = match msg.encoding.as_str() {
        "32FC1" => {
            check(msg, 4)?;
            rows(msg, 4)
                .flat_map(|r| r.chunks_exact(4))
                .map(|b| {
                    let b = [b[0], b[1], b[2], b[3]];
                    if big { f32::from_be_bytes(b) } else { f32::from_le_bytes(b) }
                })
                .collect()
        }
        "16UC1" => {
            check(msg, 2)?;
            rows(msg, 2)
                .flat_map(|r| r.chunks_exact(2))
                .map(|b| {
                    let v = if big { u16::from_be_bytes([b[0], b[1]]) } else { u16::from_le_bytes([b[0], b[1]]) };
                    v as f32 * 1e-3
                })
                .collect()
        }
        other => return Err(ImageError::Encoding { got: other.to_string(), expected: "32FC1 or 16UC1" }),
    };
    Ok(DepthImage { width: msg.width, height: msg.height, data })
}

pub fn rgb_to_msg(img: &RgbImage, header: Header) -> Image {
    Image { header, height: img.height, width: img.width, encoding: "rgb8".into(), is_bigendian: 0, step: img.width * 3, data: img.data.clone() }
}

pub fn mono_to_msg(img: &MonoImage, header: Header) -> Image {
    Image { header, height: img.height, width: img.width, encoding: "mono8".into(), is_bigendian: 0, step: img.width, data: img.data.clone() }
}

pub fn depth_to_msg(img: &DepthImage, header: Header) -> Image {
    let data = img.data.iter().flat_map(|v| v.to_le_bytes()).collect();
    Image { header, height: img.height, width: img.width, encoding: "32FC1".into(), is_bigendian: 0, step: img.width * 4, data }
}

/// CameraInfo of an ideal pinhole (no distortion; plumb_bob with zero coefficients).
pub fn camera_info(cam: &PinholeCamera, header: Header) -> CameraInfo {
    let k = cam.k();
    // plumb_bob where the rational terms are zero, as camera drivers publish it
    let rational = cam.distortion[5..].iter().any(|&c| c != 0.0);
    CameraInfo {
        header,
        height: cam.height,
        width: cam.width,
        distortion_model: if rational { "rational_polynomial" } else { "plumb_bob" }.into(),
        D: cam.distortion[..if rational { 8 } else { 5 }].to_vec(),
        K: k,
        R: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        P: [k[0], 0.0, k[2], 0.0, 0.0, k[4], k[5], 0.0, 0.0, 0.0, 1.0, 0.0],
        ..Default::default()
    }
}

/// The camera of a CameraInfo: its size, K, and D by its distortion_model (plumb_bob: 5
/// coefficients, rational_polynomial: 8, in OpenCV's order; an empty D or model: none). Err for
/// a K that is not a pinhole camera, a D of another length, or another model (equidistant:
/// fisheye lenses are not handled).
pub fn camera_from_info(m: &CameraInfo) -> Result<PinholeCamera, String> {
    let cam = PinholeCamera::from_k(m.width, m.height, &m.K).ok_or_else(|| format!("K {:?} with {}x{} is not a pinhole camera", m.K, m.width, m.height))?;
    let n = match m.distortion_model.as_str() {
        _ if m.D.is_empty() => 0,
        "plumb_bob" => 5,
        "rational_polynomial" => 8,
        other => return Err(format!("distortion_model '{other}' is not handled (plumb_bob, rational_polynomial)")),
    };
    if m.D.len() != n {
        return Err(format!("distortion_model '{}' takes {n} coefficients in D, not {}", m.distortion_model, m.D.len()));
    }
    let mut d = [0.0; 8];
    d[..n].copy_from_slice(&m.D);
    cam.with_distortion(d).ok_or_else(|| format!("D {:?} is not finite", m.D))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_info_round_trips_its_distortion_and_unknown_models_are_errors() {
        let plain = PinholeCamera::from_hfov(640, 480, 69.4);
        let pb = plain.with_distortion([0.1, -0.2, 0.001, 0.002, 0.05, 0.0, 0.0, 0.0]).unwrap();
        let rp = plain.with_distortion([0.1, -0.2, 0.001, 0.002, 0.05, 0.3, -0.1, 0.02]).unwrap();
        for (cam, model, n) in [(plain, "plumb_bob", 5), (pb, "plumb_bob", 5), (rp, "rational_polynomial", 8)] {
            let m = camera_info(&cam, Header::default());
            assert_eq!((m.distortion_model.as_str(), m.D.len()), (model, n));
            assert_eq!(camera_from_info(&m).unwrap(), cam);
        }
        let mut m = camera_info(&pb, Header::default());
        m.D.clear();
        assert!(!camera_from_info(&m).unwrap().is_distorted(), "empty D: none");
        let mut m = camera_info(&pb, Header::default());
        m.distortion_model = "equidistant".into();
        m.D.truncate(4);
        assert!(camera_from_info(&m).unwrap_err().contains("equidistant"));
        let mut m = camera_info(&pb, Header::default());
        m.D.push(0.0);
        assert!(camera_from_info(&m).unwrap_err().contains("6"));
    }

    #[test]
    fn rgb_bgr_round_trip_and_bad_input() {
        let mut img = RgbImage::new(4, 2);
        img.data.iter_mut().enumerate().for_each(|(i, b)| *b = i as u8);
        let m = rgb_to_msg(&img, Header::default());
        assert_eq!(rgb_from_msg(&m).unwrap(), img);
        let mut b = m.clone();
        b.encoding = "bgr8".into();
        let back = rgb_from_msg(&b).unwrap();
        assert_eq!(&back.data[..3], &[2, 1, 0]);
        let mut bad = m.clone();
        bad.encoding = "yuv422".into();
        assert!(matches!(rgb_from_msg(&bad), Err(ImageError::Encoding { .. })));
        // four bytes a pixel (RealSense's and many drivers' bgra8), a row padded to 20 bytes:
        // the alpha dropped, the padding skipped
        for (enc, order) in [("rgba8", [0usize, 1, 2]), ("bgra8", [2, 1, 0])] {
            let mut data = Vec::new();
            for row in img.data.chunks(12) {
                for p in row.chunks(3) {
                    data.extend(order.iter().map(|&k| p[k]));
                    data.push(255);
                }
                data.extend([9, 9, 9, 9]);
            }
            let four = Image { encoding: enc.into(), step: 20, data, ..m.clone() };
            assert_eq!(rgb_from_msg(&four).unwrap(), img, "{enc}");
            let short = Image { step: 12, ..four };
            assert!(matches!(rgb_from_msg(&short), Err(ImageError::Size { .. })), "{enc}: a step shorter than 4 bytes a pixel");
        }
        let mut short = m.clone();
        short.data.truncate(5);
        assert!(matches!(rgb_from_msg(&short), Err(ImageError::Size { .. })));
        let mut empty = m.clone();
        empty.width = 0;
        assert_eq!(rgb_from_msg(&empty), Err(ImageError::Empty));
        let mut huge = m;
        huge.width = u32::MAX;
        assert!(rgb_from_msg(&huge).is_err());
    }
    #[test]
    fn padded_rows_and_depth() {
        let m = Image { width: 2, height: 2, step: 8, encoding: "rgb8".into(), data: (0..16).collect(), ..Default::default() };
        assert_eq!(rgb_from_msg(&m).unwrap().data, vec![0, 1, 2, 3, 4, 5, 8, 9, 10, 11, 12, 13]);
        let d = DepthImage { width: 2, height: 1, data: vec![1.5, f32::NAN] };
        let back = depth_from_msg(&depth_to_msg(&d, Header::default())).unwrap();
        assert_eq!(back.data[0], 1.5);
        assert!(back.data[1].is_nan());
        let mm = Image { width: 1, height: 1, step: 2, encoding: "16UC1".into(), data: 1500u16.to_le_bytes().to_vec(), ..Default::default() };
        assert!((depth_from_msg(&mm).unwrap().data[0] - 1.5).abs() < 1e-6);
    }
}

/// geometry_msgs <-> nalgebra (one home for these small conversions).
pub mod geom {
    use crate::msg::geometry_msgs::{Point, Quaternion, Vector3 as V3};
    use nalgebra::{UnitQuaternion, Vector3};

    pub fn quat(q: &UnitQuaternion<f64>) -> Quaternion {
        Quaternion { x: q.i, y: q.j, z: q.k, w: q.w }
    }
    pub fn point(v: &Vector3<f64>) -> Point {
        Point { x: v.x, y: v.y, z: v.z }
    }
    pub fn vec3(v: &Vector3<f64>) -> V3 {
        V3 { x: v.x, y: v.y, z: v.z }
    }
    pub fn from_vec3(v: &V3) -> Vector3<f64> {
        Vector3::new(v.x, v.y, v.z)
    }
}
