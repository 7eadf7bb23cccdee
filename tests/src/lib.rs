//! Integration-test harness: the private roscore of `snow_msgs::roscore` (re-exported), the
//! fixture bags, and bad images every image node must log and drop.
use std::path::{Path, PathBuf};

pub use snow_msgs::bag::{read_messages, read_topic, BagMessage};
pub use snow_msgs::roscore::*;

/// The repository root (this crate lives in `tests/`).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

pub fn fixture(name: &str) -> PathBuf {
    repo_root().join("tests/fixtures").join(name)
}

/// Bad sensor_msgs/Image messages (rostopic YAML) that every image node must log and drop:
/// a wrong encoding, a data length that does not match the size, a zero stamp.
pub const BAD_IMAGE_ENCODING: &str = "{header: {stamp: {secs: 1, nsecs: 0}}, height: 2, width: 2, encoding: 'mono16', step: 4, data: [0,0,0,0,0,0,0,0]}";
pub const BAD_IMAGE_SIZE: &str = "{header: {stamp: {secs: 1, nsecs: 0}}, height: 2, width: 2, encoding: 'rgb8', step: 6, data: [1,2,3]}";
pub const BAD_IMAGE_ZERO_STAMP: &str = "{header: {stamp: {secs: 0, nsecs: 0}}, height: 16, width: 1, encoding: 'rgb8', step: 3, data: [1,2,3,1,2,3,1,2,3,1,2,3,1,2,3,1,2,3,1,2,3,1,2,3,1,2,3,1,2,3,1,2,3,1,2,3,1,2,3,1,2,3,1,2,3,1,2,3]}";

