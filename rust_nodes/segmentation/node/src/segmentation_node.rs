//! segmentation_node: the road U-Net (ONNX Runtime). Subscribes `image` (rgb8, bgr8, rgba8 or bgra8; remap it
//! to /uav/camera/rgb/image_raw), publishes `road_mask` (mono8, 255 = road, the input's size and
//! header) and, with ~overlay, `road_mask/overlay` (rgb8: the road tinted over the camera image).
//! When inference is slower than the camera only the newest frame is kept: the callback only
//! stores the message, one worker segments the newest and counts the ones it skipped.
//!
//! Parameters (defaults in config/segmentation.yaml):
//!   ~model      path of the ONNX model (default: models/road_unet.onnx of this checkout)
//!   ~threads    ONNX Runtime intra-op threads (2)
//!   ~threshold  road probability threshold (0.35, chosen for the shipped model)
//!   ~overlay    publish the debug overlay (false)
//! Publishes its work on /diagnostics once a second (frames processed, dropped, skipped; mean
//! ms; the process's CPU).
use rosrust::{ros_err_throttle, ros_info, ros_info_throttle};
use snow_common::latest::Latest;
use snow_msgs::msg::sensor_msgs::Image;
use snow_msgs::param;
use snow_seg::unet::{default_model, UNet};
use snow_seg_node::{log_drop, overlay, SegFilter, SegParams};
use std::sync::Arc;
use std::time::Duration;

fn main() {
    snow_msgs::init_logging();
    rosrust::init("segmentation");
    let d = SegParams::default();
    let model = param::<String>("~model").unwrap_or(d.model);
    let model = if model.is_empty() { default_model().display().to_string() } else { model };
    let threads = param::<i32>("~threads").unwrap_or(d.threads).max(1) as usize;
    let threshold = param::<f64>("~threshold").unwrap_or(d.threshold);
    let want_overlay = param::<bool>("~overlay").unwrap_or(d.overlay);
    if !(threshold > 0.0 && threshold < 1.0) {
        rosrust::ros_fatal!("~threshold must be a probability in (0, 1), got {threshold}");
        std::process::exit(2);
    }
    let mut unet = match UNet::load(std::path::Path::new(&model), threads) {
        Ok(u) => u,
        Err(e) => {
            rosrust::ros_fatal!("cannot load the road model: {e}");
            std::process::exit(2);
        }
    };
    // one warm-up run, so that the first camera frame does not pay ONNX Runtime's set-up
    let _ = unet.segment(&snow_common::RgbImage { width: 320, height: 240, data: vec![128; 320 * 240 * 3] });
    unet.set_probability_threshold(threshold);
    let mut filter = SegFilter::new(unet);
    let mask_pub = rosrust::publish::<Image>("road_mask", 2).unwrap();
    let overlay_pub = if want_overlay { Some(rosrust::publish::<Image>("road_mask/overlay", 2).unwrap()) } else { None };

    let inbox = Arc::new(Latest::<Image>::new());
    let cb_inbox = inbox.clone();
    let _sub = rosrust::subscribe("image", 1, move |msg: Image| cb_inbox.put(msg)).unwrap();
    ros_info!("segmentation: model {model}, {threads} threads, threshold {threshold}, overlay {want_overlay}; listening");

    let mut stats = snow_msgs::diagnostics::WorkStats::advertised("segmentation: camera frames");
    while rosrust::is_ok() {
        stats.publish_due();
        let Some((msg, skipped)) = inbox.take(Duration::from_millis(200)) else { continue };
        stats.skipped += skipped;
        filter.set_clock(snow_msgs::sync::now_ns());
        match filter.process_full(&msg) {
            Ok(out) => {
                stats.processed(out.timing.total_ms);
                if let Some(p) = &overlay_pub {
                    if p.subscriber_count() > 0 {
                        if let Err(e) = p.send(overlay(&out.rgb, &out.mask)) {
                            ros_err_throttle!(5.0, "overlay publish failed: {e}");
                        }
                    }
                }
                if let Err(e) = mask_pub.send(out.mask) {
                    ros_err_throttle!(5.0, "publish failed: {e}");
                }
                ros_info_throttle!(30.0, "segmentation: {} frames, {:.1} ms mean end to end, {} skipped (newest frame kept)", stats.processed, stats.mean_ms(), stats.skipped);
            }
            Err(e) => {
                stats.dropped += 1;
                log_drop(&e);
            }
        }
    }
}
