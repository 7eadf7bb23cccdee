//! ROS side of snow_nav's shared code: the message types (rosrust codegen from Debian's `.msg`
//! files and the project's own), conversions between them and `snow_common`'s types, and bag
//! I/O (a rosbag v2.0 writer; reading through the `rosbag` crate with truncation checks).
pub mod bag;
pub mod convert;
pub mod tf;

/// Generated message types, one module per ROS package (`msg::sensor_msgs::Image`, ...).
pub mod msg {
rosrust::rosmsg_include!(
    std_msgs / Header,
    std_msgs / Bool,
    sensor_msgs / Image,
    sensor_msgs / CameraInfo,
    sensor_msgs / Imu,
    sensor_msgs / NavSatFix,
    sensor_msgs / NavSatStatus,
    geometry_msgs / PoseStamped,
    geometry_msgs / PointStamped,
    geometry_msgs / Twist,
    geometry_msgs / TransformStamped,
    nav_msgs / Odometry,
    nav_msgs / Path,
    nav_msgs / OccupancyGrid,
    tf2_msgs / TFMessage,
    rosgraph_msgs / Clock,
    snow_nav_msgs / DriftEvent,
    snow_nav_msgs / DriftArray,
    snow_nav_msgs / UgvStatus
);
}

pub use rosrust::{Message, RosMsg, Time};

pub fn ros_time(s: snow_common::stamp::Stamp) -> Time {
    Time { sec: s.sec, nsec: s.nsec }
}

pub fn header(stamp: snow_common::stamp::Stamp, frame_id: &str) -> msg::std_msgs::Header {
    msg::std_msgs::Header { seq: 0, stamp: ros_time(stamp), frame_id: frame_id.to_string() }
}

/// Route the `log` crate's records (rosrust reports connection failures there) to stderr,
/// warnings and up unless RUST_LOG says otherwise. Call once at node start.
pub fn init_logging() {
    let _ = env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).format_timestamp_millis().try_init();
}

/// A parameter of the parameter server as type `T` (`~name` for a private one); None when it is
/// not set or has another type.
pub fn param<T: serde::de::DeserializeOwned>(name: &str) -> Option<T> {
    rosrust::param(name).and_then(|p| p.get::<T>().ok())
}
