//! The message-level logic of the segmentation nodes, testable without a master: validate an
//! incoming image, drop what is bad or out of order, run the segmenter, build the mask message
//! with the input's header and size.
use snow_msgs::convert::{mono_to_msg, rgb_from_msg, ImageError};
use snow_msgs::msg::sensor_msgs::Image;
use snow_seg::otsu::{segment, Polarity};
use std::fmt;

#[derive(Debug, PartialEq)]
pub enum Drop {
    BadImage(ImageError),
    /// Stamp older than (or equal to) the last processed one.
    OutOfOrder { stamp_ns: u64, last_ns: u64 },
    /// A stamp of zero (unset) under sim time.
    ZeroStamp,
}

impl fmt::Display for Drop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Drop::BadImage(e) => write!(f, "dropping image: {e}"),
            Drop::OutOfOrder { stamp_ns, last_ns } => {
                write!(f, "dropping image stamped {:.3} s: not newer than the last one ({:.3} s)", *stamp_ns as f64 * 1e-9, *last_ns as f64 * 1e-9)
            }
            Drop::ZeroStamp => write!(f, "dropping image with a zero stamp"),
        }
    }
}

pub struct OtsuFilter {
    pub polarity: Polarity,
    last_ns: Option<u64>,
}

impl OtsuFilter {
    pub fn new(polarity: Polarity) -> Self {
        OtsuFilter { polarity, last_ns: None }
    }

    pub fn process(&mut self, msg: &Image) -> Result<Image, Drop> {
        let ns = msg.header.stamp.nanos() as u64;
        if ns == 0 {
            return Err(Drop::ZeroStamp);
        }
        if let Some(last) = self.last_ns {
            if ns <= last {
                return Err(Drop::OutOfOrder { stamp_ns: ns, last_ns: last });
            }
        }
        let rgb = rgb_from_msg(msg).map_err(Drop::BadImage)?;
        self.last_ns = Some(ns);
        Ok(mono_to_msg(&segment(&rgb, self.polarity), msg.header.clone()))
    }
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
        let mut f = OtsuFilter::new(Polarity::Dark);
        let out = f.process(&img(5, "rgb8", 24)).unwrap();
        assert_eq!((out.width, out.height, out.encoding.as_str()), (4, 2, "mono8"));
        assert_eq!(out.header.stamp, Time { sec: 5, nsec: 0 });
        assert_eq!(out.header.frame_id, "uav/camera_optical");
        assert!(out.data.iter().all(|&v| v == 0 || v == 255));
        assert!(f.process(&img(6, "bgr8", 24)).is_ok(), "bgr8 accepted");
    }

    #[test]
    fn bad_input_is_dropped_and_the_filter_keeps_working() {
        let mut f = OtsuFilter::new(Polarity::Dark);
        assert!(matches!(f.process(&img(5, "mono16", 24)), Err(Drop::BadImage(ImageError::Encoding { .. }))));
        assert!(matches!(f.process(&img(5, "rgb8", 7)), Err(Drop::BadImage(ImageError::Size { .. }))));
        assert_eq!(f.process(&img(0, "rgb8", 24)), Err(Drop::ZeroStamp));
        assert!(f.process(&img(5, "rgb8", 24)).is_ok());
        assert!(matches!(f.process(&img(4, "rgb8", 24)), Err(Drop::OutOfOrder { .. })), "older stamp");
        assert!(matches!(f.process(&img(5, "rgb8", 24)), Err(Drop::OutOfOrder { .. })), "repeated stamp");
        assert!(f.process(&img(9, "rgb8", 24)).is_ok(), "a jump forward is accepted");
        let mut empty = img(10, "rgb8", 0);
        empty.width = 0;
        assert!(matches!(f.process(&empty), Err(Drop::BadImage(ImageError::Empty))));
    }
}
