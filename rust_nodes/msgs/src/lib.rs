//! ROS side of snow_nav's shared code: the message types (rosrust codegen from Debian's `.msg`
//! files and the project's own), conversions between them and `snow_common`'s types, and bag
//! I/O (a rosbag v2.0 writer; reading through the `rosbag` crate with truncation checks).
pub mod bag;
pub mod convert;
pub mod diagnostics;
pub mod grid;
pub mod log;
pub mod netns;
pub mod rate;
pub mod roscore;
pub mod sync;
pub mod valid;
pub mod tf;

/// Generated message types, one module per ROS package (`msg::sensor_msgs::Image`, ...).
pub mod msg {
rosrust::rosmsg_include!(
    std_msgs / Header,
    std_msgs / Bool,
    std_msgs / String,
    sensor_msgs / Image,
    sensor_msgs / CameraInfo,
    sensor_msgs / Imu,
    sensor_msgs / NavSatFix,
    sensor_msgs / NavSatStatus,
    sensor_msgs / PointCloud2,
    sensor_msgs / PointField,
    geometry_msgs / PoseStamped,
    geometry_msgs / PointStamped,
    geometry_msgs / Twist,
    geometry_msgs / TransformStamped,
    geometry_msgs / PoseWithCovarianceStamped,
    geometry_msgs / TwistWithCovarianceStamped,
    geometry_msgs / AccelWithCovarianceStamped,
    nav_msgs / Odometry,
    nav_msgs / Path,
    nav_msgs / OccupancyGrid,
    nav_msgs / MapMetaData,
    tf2_msgs / TFMessage,
    visualization_msgs / Marker,
    visualization_msgs / MarkerArray,
    rosgraph_msgs / Clock,
    rosgraph_msgs / Log,
    diagnostic_msgs / DiagnosticArray,
    diagnostic_msgs / DiagnosticStatus,
    diagnostic_msgs / KeyValue,
    snow_nav_msgs / DriftEvent,
    snow_nav_msgs / DriftArray,
    snow_nav_msgs / UgvStatus,
    snow_nav_msgs / MapUpdate,
    snow_nav_msgs / LinkStats,
    snow_nav_msgs / LinkReceived,
    snow_nav_msgs / UgvFix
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

/// A parameter (or a whole namespace of them, as a struct) of the parameter server as type `T`,
/// through serde_json, so that nested structs, enums as strings and `#[serde(default)]` work as
/// they do from YAML (rosrust's own deserializer does not take enums). None when not set;
/// Err with serde's message when it does not fit `T`.
pub fn param_tree<T: serde::de::DeserializeOwned>(name: &str) -> Option<Result<T, String>> {
    let p = rosrust::param(name)?;
    if !p.exists().unwrap_or(false) {
        return None;
    }
    let raw = match p.get_raw() {
        Ok(v) => v,
        Err(e) => return Some(Err(format!("{name}: {e}"))),
    };
    Some(serde_json::from_value(xml_to_json(&raw)).map_err(|e| format!("{name}: {e}")))
}

/// A node's private parameters as one config struct (`param_tree("~")`), or the defaults when
/// none are set; on a bad parameter it logs a fatal message naming the config file and exits.
pub fn node_params<T: serde::de::DeserializeOwned + Default>(config_file: &str) -> T {
    match param_tree::<T>("~") {
        Some(Ok(p)) => p,
        Some(Err(e)) => {
            rosrust::ros_fatal!("parameters ({e}); see {config_file}");
            std::process::exit(2);
        }
        None => T::default(),
    }
}

/// Subscribe /tf and /tf_static, handing each message (and whether it is static) to `add`,
/// which returns the problems to log (rate-limited).
pub fn subscribe_tf<F>(add: F) -> Vec<rosrust::Subscriber>
where
    F: Fn(&msg::tf2_msgs::TFMessage, bool) -> Vec<tf::TfError> + Send + Sync + Clone + 'static,
{
    [("/tf", false), ("/tf_static", true)]
        .into_iter()
        .map(|(topic, is_static)| {
            let add = add.clone();
            rosrust::subscribe(topic, 100, move |m: msg::tf2_msgs::TFMessage| {
                for e in add(&m, is_static) {
                    log::warn("tf: invalid", e);
                }
            })
            .expect("subscribe /tf")
        })
        .collect()
}

/// An XML-RPC value as YAML: as `xml_to_json`, but a double keeps inf and NaN (a Mahalanobis
/// gate of `.inf` is a number to robot_localization's parameters, JSON has no such number).
pub fn xml_to_yaml(v: &xml_rpc::Value) -> serde_yaml::Value {
    use serde_yaml::Value as Y;
    use xml_rpc::Value as X;
    match v {
        X::Int(i) => Y::Number((*i as i64).into()),
        X::Bool(b) => Y::Bool(*b),
        X::String(s) | X::DateTime(s) => Y::String(s.clone()),
        X::Double(d) => Y::Number((*d).into()),
        X::Base64(b) => Y::Sequence(b.iter().map(|&x| Y::Number((x as u64).into())).collect()),
        X::Array(a) => Y::Sequence(a.iter().map(xml_to_yaml).collect()),
        X::Struct(m) => Y::Mapping(m.iter().map(|(k, v)| (Y::String(k.clone()), xml_to_yaml(v))).collect()),
    }
}

/// A parameter, or a namespace of them, as YAML (`xml_to_yaml`); None when not set.
pub fn param_yaml(name: &str) -> Option<Result<serde_yaml::Value, String>> {
    let p = rosrust::param(name)?;
    if !p.exists().unwrap_or(false) {
        return None;
    }
    Some(p.get_raw().map(|v| xml_to_yaml(&v)).map_err(|e| format!("{name}: {e}")))
}

/// An XML-RPC value as JSON (integers and doubles as numbers, structs as objects).
pub fn xml_to_json(v: &xml_rpc::Value) -> serde_json::Value {
    use xml_rpc::Value as X;
    match v {
        X::Int(i) => (*i).into(),
        X::Bool(b) => (*b).into(),
        X::String(s) | X::DateTime(s) => s.clone().into(),
        X::Double(d) => serde_json::Number::from_f64(*d).map(serde_json::Value::Number).unwrap_or(serde_json::Value::Null),
        X::Base64(b) => b.iter().map(|&x| serde_json::Value::from(x)).collect(),
        X::Array(a) => a.iter().map(xml_to_json).collect(),
        X::Struct(m) => m.iter().map(|(k, v)| (k.clone(), xml_to_json(v))).collect::<serde_json::Map<_, _>>().into(),
    }
}

/// A parameter of the parameter server as type `T` (`~name` for a private one); None when it is
/// not set or has another type.
pub fn param<T: serde::de::DeserializeOwned>(name: &str) -> Option<T> {
    rosrust::param(name).and_then(|p| p.get::<T>().ok())
}
