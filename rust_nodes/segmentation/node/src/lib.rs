//! The message-level logic of the segmentation nodes, testable without a master: validate an
//! incoming image, drop what is bad or out of order, run the segmenter (the U-Net or the Otsu
//! baseline), build the mask message with the input's header and size, and the debug overlay.
use snow_common::{MonoImage, RgbImage};
use snow_msgs::sync::{StampError, StampGuard};
use snow_msgs::convert::{mono_to_msg, rgb_from_msg, rgb_to_msg, ImageError};
use snow_msgs::msg::sensor_msgs::Image;
use snow_seg::otsu::{segment, Polarity};
use snow_seg::unet::{Timing, UNet};
use std::fmt;
use std::time::Instant;

/// segmentation_node's parameters and their defaults (config/segmentation.yaml documents them; a
/// test keeps the two equal).
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SegParams {
    /// ONNX model; empty = models/road_unet.onnx of this checkout.
    pub model: String,
    pub threads: i32,
    /// Road probability threshold.
    pub threshold: f64,
    pub overlay: bool,
}

impl Default for SegParams {
    fn default() -> Self {
        SegParams { model: String::new(), threads: 2, threshold: snow_seg::unet::DEFAULT_MODEL_THRESHOLD, overlay: false }
    }
}

#[derive(Debug, PartialEq)]
pub enum Drop {
    BadImage(ImageError),
    /// A zero stamp, one not newer than the last processed, or one far from the node's clock.
    Stamp(StampError),
    /// The segmenter failed on a valid image (an inference error).
    Segmenter(String),
}

impl Drop {
    /// The kind of problem, for rate-limited logging (`snow_msgs::log`).
    pub fn kind(&self) -> &'static str {
        match self {
            Drop::BadImage(e) => e.kind(),
            Drop::Stamp(e) => e.kind(),
            Drop::Segmenter(_) => "segmenter",
        }
    }
}

impl fmt::Display for Drop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Drop::BadImage(e) => write!(f, "dropping image: {e}"),
            Drop::Stamp(e) => write!(f, "{e}"),
            Drop::Segmenter(e) => write!(f, "dropping image: segmentation failed: {e}"),
        }
    }
}

/// What turns an RGB image into a road mask (255 = road).
pub trait Segmenter {
    /// The mask and the time the model itself took (ms; 0 where there is no model).
    fn segment(&mut self, rgb: &RgbImage) -> Result<(MonoImage, f64), String>;
}

impl Segmenter for UNet {
    fn segment(&mut self, rgb: &RgbImage) -> Result<(MonoImage, f64), String> {
        self.segment_timed(rgb).map(|(m, t)| (m, t.model_ms))
    }
}

pub struct Otsu(pub Polarity);

impl Segmenter for Otsu {
    fn segment(&mut self, rgb: &RgbImage) -> Result<(MonoImage, f64), String> {
        Ok((segment(rgb, self.0), 0.0))
    }
}

/// One processed frame: the mask message, the decoded input (for the overlay) and the timing
/// (model = inference only; total = decode + normalise + inference + threshold + message).
pub struct Output {
    pub mask: Image,
    pub rgb: RgbImage,
    pub timing: Timing,
}

pub struct SegFilter<S> {
    pub segmenter: S,
    stamps: StampGuard,
}

pub type OtsuFilter = SegFilter<Otsu>;

pub use snow_msgs::sync::TIME_JUMP_BACK_NS;

impl OtsuFilter {
    pub fn otsu(polarity: Polarity) -> Self {
        SegFilter::new(Otsu(polarity))
    }
}

impl<S: Segmenter> SegFilter<S> {
    pub fn new(segmenter: S) -> Self {
        SegFilter { segmenter, stamps: StampGuard::default() }
    }

    /// The node's clock (ns; `snow_msgs::sync::now_ns()`), for stamps far from it to be
    /// dropped; offline evaluations leave it at 0 (order checks only).
    pub fn set_clock(&mut self, now_ns: u64) {
        self.stamps.now_ns = now_ns;
    }

    pub fn process(&mut self, msg: &Image) -> Result<Image, Drop> {
        self.process_full(msg).map(|o| o.mask)
    }

    pub fn process_full(&mut self, msg: &Image) -> Result<Output, Drop> {
        let t0 = Instant::now();
        let ns = msg.header.stamp.nanos() as u64;
        // a jump back of more than TIME_JUMP_BACK_NS is a restart of time (a bag played
        // again, a simulator reset), not a late frame: start over from it
        self.stamps.check(ns).map_err(Drop::Stamp)?;
        let rgb = rgb_from_msg(msg).map_err(Drop::BadImage)?;
        let (mask, model_ms) = self.segmenter.segment(&rgb).map_err(Drop::Segmenter)?;
        self.stamps.accept(ns);
        let mask = mono_to_msg(&mask, msg.header.clone());
        Ok(Output { mask, rgb, timing: Timing { model_ms, total_ms: t0.elapsed().as_secs_f64() * 1e3 } })
    }
}

/// Log why a frame was dropped: rate-limited per kind of problem, so that one kind cannot hide
/// another; late frames are a warning, the rest errors.
pub fn log_drop(e: &Drop) {
    match e {
        Drop::Stamp(StampError::OutOfOrder { .. }) => snow_msgs::log::warn(e.kind(), e),
        _ => snow_msgs::log::error(e.kind(), e),
    }
}

/// The debug overlay: road pixels tinted magenta (half and half), the rest as the camera saw it.
pub fn overlay(rgb: &RgbImage, mask: &Image) -> Image {
    let mut out = rgb.clone();
    for (px, &m) in out.data.chunks_exact_mut(3).zip(&mask.data) {
        if m >= 128 {
            px[0] = ((px[0] as u16 + 255) / 2) as u8;
            px[1] /= 2;
            px[2] = ((px[2] as u16 + 255) / 2) as u8;
        }
    }
    rgb_to_msg(&out, mask.header.clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_msgs::msg::std_msgs::Header;
    use snow_msgs::Time;

    fn img(sec: u32, enc: &str, len: usize) -> Image {
        Image {
            header: Header { seq: 0, stamp: Time { sec, nsec: 0 }, frame_id: "uav/camera_optical".into() },
            width: 4,
            height: 2,
            encoding: enc.into(),
            step: 12,
            data: (0..len).map(|i| (i * 10) as u8).collect(),
            is_bigendian: 0,
        }
    }

    #[test]
    fn mask_keeps_header_and_size() {
        let mut f = OtsuFilter::otsu(Polarity::Dark);
        let out = f.process(&img(5, "rgb8", 24)).unwrap();
        assert_eq!((out.width, out.height, out.encoding.as_str()), (4, 2, "mono8"));
        assert_eq!(out.header.stamp, Time { sec: 5, nsec: 0 });
        assert_eq!(out.header.frame_id, "uav/camera_optical");
        assert!(out.data.iter().all(|&v| v == 0 || v == 255));
        assert!(f.process(&img(6, "bgr8", 24)).is_ok(), "bgr8 accepted");
    }

    #[test]
    fn bad_input_is_dropped_and_the_filter_keeps_working() {
        let mut f = OtsuFilter::otsu(Polarity::Dark);
        assert!(matches!(f.process(&img(5, "mono16", 24)), Err(Drop::BadImage(ImageError::Encoding { .. }))));
        assert!(matches!(f.process(&img(5, "rgb8", 7)), Err(Drop::BadImage(ImageError::Size { .. }))));
        assert_eq!(f.process(&img(0, "rgb8", 24)), Err(Drop::Stamp(StampError::Zero)));
        assert!(f.process(&img(5, "rgb8", 24)).is_ok());
        assert!(matches!(f.process(&img(4, "rgb8", 24)), Err(Drop::Stamp(StampError::OutOfOrder { .. }))), "older stamp");
        assert!(matches!(f.process(&img(5, "rgb8", 24)), Err(Drop::Stamp(StampError::OutOfOrder { .. }))), "repeated stamp");
        assert!(f.process(&img(9, "rgb8", 24)).is_ok(), "a jump forward is accepted");
        assert!(matches!(f.process(&img(8, "rgb8", 24)), Err(Drop::Stamp(StampError::OutOfOrder { .. }))), "1 s late: out of order");
        assert!(f.process(&img(6, "rgb8", 24)).is_ok(), "3 s back: time restarted, accepted");
        assert!(f.process(&img(7, "rgb8", 24)).is_ok(), "and it goes on from there");
        assert!(matches!(f.process(&img(11, "rgb8", 25)), Err(Drop::BadImage(ImageError::Size { .. }))), "a byte too many");
        let mut empty = img(10, "rgb8", 0);
        empty.width = 0;
        assert!(matches!(f.process(&empty), Err(Drop::BadImage(ImageError::Empty))));
    }

    #[test]
    fn config_file_documents_the_defaults() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../config/segmentation.yaml");
        let file: SegParams = snow_common::config::load_yaml(std::path::Path::new(path)).unwrap();
        assert_eq!(file, SegParams::default(), "config/segmentation.yaml is out of date");
    }

    #[test]
    fn overlay_tints_the_road_only() {
        let m = Image { data: vec![255, 0, 0, 0, 0, 0, 0, 255], encoding: "mono8".into(), step: 4, ..img(1, "mono8", 8) };
        let rgb = RgbImage { width: 4, height: 2, data: vec![100; 24] };
        let o = overlay(&rgb, &m);
        assert_eq!((o.width, o.height, o.encoding.as_str()), (4, 2, "rgb8"));
        assert_eq!(&o.data[0..3], &[177, 50, 177]);
        assert_eq!(&o.data[3..6], &[100, 100, 100]);
        assert_eq!(&o.data[21..24], &[177, 50, 177]);
    }

    struct Failing;
    impl Segmenter for Failing {
        fn segment(&mut self, _: &RgbImage) -> Result<(MonoImage, f64), String> {
            Err("boom".into())
        }
    }

    #[test]
    fn a_segmenter_error_is_a_drop_not_a_panic() {
        let mut f = SegFilter::new(Failing);
        assert_eq!(f.process(&img(5, "rgb8", 24)).unwrap_err(), Drop::Segmenter("boom".into()));
        // a failed frame does not advance the stamp: the same frame may be tried again
        assert_eq!(f.process(&img(5, "rgb8", 24)).unwrap_err(), Drop::Segmenter("boom".into()));
    }
}
