//! otsu_node: the Otsu baseline road segmenter. Subscribes `image` (rgb8, bgr8, rgba8, bgra8; remap it to
//! the camera), publishes `road_mask_otsu` (mono8, 255 = road, the input's header).
//! Parameters: ~polarity "dark" (road is the darker class) or "bright".
use rosrust::{ros_err_throttle, ros_info};
use snow_msgs::msg::sensor_msgs::Image;
use snow_seg_node::{log_drop, OtsuFilter};
use std::sync::Mutex;

fn main() {
    snow_msgs::init_logging();
    rosrust::init("otsu_segmentation");
    let polarity = snow_msgs::param::<String>("~polarity").unwrap_or_else(|| "dark".into());
    let polarity = match polarity.parse() {
        Ok(p) => p,
        Err(e) => {
            rosrust::ros_fatal!("{e}");
            std::process::exit(2);
        }
    };
    let publisher = rosrust::publish::<Image>("road_mask_otsu", 2).unwrap();
    let filter = Mutex::new(OtsuFilter::otsu(polarity));
    // queue of 1: when segmentation is slower than the camera, only the newest frame is kept
    let _sub = rosrust::subscribe("image", 1, move |msg: Image| {
        let mut f = filter.lock().unwrap();
        f.set_clock(snow_msgs::sync::now_ns());
        let r = f.process(&msg);
        drop(f);
        match r {
            Ok(mask) => {
                if let Err(e) = publisher.send(mask) {
                    ros_err_throttle!(5.0, "publish failed: {e}");
                }
            }
            Err(e) => log_drop(&e),
        }
    })
    .unwrap();
    ros_info!("otsu_segmentation: polarity {:?}, listening", polarity);
    rosrust::spin();
}
