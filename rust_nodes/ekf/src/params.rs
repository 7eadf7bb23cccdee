//! ekf_node's parameters read as robot_localization reads them: from the node's private
//! namespace (a mapping of names to values, as `rosparam get ~` shows it), the sensors
//! numbered (`odom0`, `imu1`, ...), matrix entries that are numbers, integers or strings
//! (`1e-9` is a string to YAML 1.1). A name this node does not know, or a feature of
//! robot_localization's that it does not implement, is a warning by name; a value of the wrong
//! type is an error.
use crate::config::{diagonal, EkfConfig, SensorConfig, SensorKind};
use serde_yaml::{Mapping, Value};

/// The configuration and the warnings (one line each, naming the parameter).
pub type Parsed = (EkfConfig, Vec<String>);

/// Parse YAML text holding the private namespace's parameters (config/ekf.yaml's layout).
pub fn from_yaml(text: &str) -> Result<Parsed, String> {
    match serde_yaml::from_str::<Value>(text).map_err(|e| e.to_string())? {
        Value::Mapping(m) => parse(&m),
        Value::Null => parse(&Mapping::new()),
        _ => Err("the parameters must be a mapping of names to values".into()),
    }
}

pub(crate) fn num(name: &str, v: &Value) -> Result<f64, String> {
    match v {
        Value::Number(n) => n.as_f64().ok_or_else(|| format!("{name}: not a number")),
        // YAML 1.1 reads 1e-9 (no dot) as a string; robot_localization reads it as a number
        Value::String(s) => s.trim().parse::<f64>().map_err(|_| format!("{name}: {s:?} is not a number")),
        _ => Err(format!("{name}: expected a number, got {v:?}")),
    }
}

pub(crate) fn boolean(name: &str, v: &Value) -> Result<bool, String> {
    match v {
        Value::Bool(b) => Ok(*b),
        _ => Err(format!("{name}: expected true or false, got {v:?}")),
    }
}

pub(crate) fn string(name: &str, v: &Value) -> Result<String, String> {
    match v {
        Value::String(s) => Ok(s.clone()),
        _ => Err(format!("{name}: expected a string, got {v:?}")),
    }
}

fn list<'a>(name: &str, v: &'a Value) -> Result<&'a Vec<Value>, String> {
    match v {
        Value::Sequence(s) => Ok(s),
        _ => Err(format!("{name}: expected a list, got {v:?}")),
    }
}

pub(crate) fn numbers(name: &str, v: &Value) -> Result<Vec<f64>, String> {
    list(name, v)?.iter().enumerate().map(|(i, x)| num(&format!("{name}[{i}]"), x)).collect()
}

/// 225 values, or 15 (the diagonal).
fn matrix(name: &str, v: &Value) -> Result<Vec<f64>, String> {
    let n = numbers(name, v)?;
    match n.len() {
        225 => Ok(n),
        15 => Ok(diagonal(&n.try_into().unwrap())),
        k => Err(format!("{name}: 225 values (15 x 15, row-major) or 15 (the diagonal), not {k}")),
    }
}

fn config15(name: &str, v: &Value) -> Result<[bool; 15], String> {
    let l = list(name, v)?;
    if l.len() != 15 {
        return Err(format!("{name}: 15 booleans (x y z, roll pitch yaw, vx vy vz, vroll vpitch vyaw, ax ay az), not {}", l.len()));
    }
    let mut c = [false; 15];
    for (i, x) in l.iter().enumerate() {
        c[i] = boolean(&format!("{name}[{i}]"), x)?;
    }
    Ok(c)
}

/// robot_localization's parameters this node accepts and does not implement: a warning each
/// when set to anything but the value that means "off".
const NOT_IMPLEMENTED: &[&str] = &[
    "use_control",
    "stamped_control",
    "control_timeout",
    "control_config",
    "acceleration_limits",
    "acceleration_gains",
    "deceleration_limits",
    "deceleration_gains",
    "smooth_lagged_data",
    "history_length",
    "debug",
    "debug_out_file",
    "disabled_at_startup",
    "reset_on_time_jump",
];

/// Accepted and without effect here: diagnostics are always published, corrected
/// publication always permitted.
const ACCEPTED: &[&str] = &["print_diagnostics", "permit_corrected_publication", "silent_tf_failure"];

/// `odom12_config` -> (Odom, 12, "_config"); `imu0` -> (Imu, 0, "").
fn sensor_name(name: &str) -> Option<(SensorKind, usize, &str)> {
    for kind in SensorKind::ALL {
        let Some(rest) = name.strip_prefix(kind.prefix()) else { continue };
        let digits = rest.chars().take_while(|c| c.is_ascii_digit()).count();
        if digits == 0 {
            continue;
        }
        let index = rest[..digits].parse().ok()?;
        return Some((kind, index, &rest[digits..]));
    }
    None
}

pub fn parse(params: &Mapping) -> Result<Parsed, String> {
    let mut c = EkfConfig::default();
    let mut warn = Vec::new();
    let (mut timeout_set, mut world_set) = (false, false);
    let mut sensors: Vec<SensorConfig> = Vec::new();
    // sub-parameters seen, to report those whose sensor has no topic
    let mut orphans: Vec<(SensorKind, usize, String)> = Vec::new();
    let mut names: Vec<(&str, &Value)> = params.iter().filter_map(|(k, v)| k.as_str().map(|k| (k, v))).collect();
    // the topic parameters first, so that each sub-parameter finds its sensor
    names.sort_by_key(|(k, _)| (sensor_name(k).map_or(true, |(_, _, s)| !s.is_empty()), *k));
    for (name, v) in names {
        let n = name;
        match name {
            "frequency" => c.frequency = num(n, v)?,
            "sensor_timeout" => {
                c.sensor_timeout = num(n, v)?;
                timeout_set = true;
            }
            "two_d_mode" => c.two_d_mode = boolean(n, v)?,
            "transform_time_offset" => c.transform_time_offset = num(n, v)?,
            "transform_timeout" => c.transform_timeout = num(n, v)?,
            "publish_tf" => c.publish_tf = boolean(n, v)?,
            "publish_acceleration" => c.publish_acceleration = boolean(n, v)?,
            "predict_to_current_time" => c.predict_to_current_time = boolean(n, v)?,
            "map_frame" => c.map_frame = string(n, v)?,
            "odom_frame" => c.odom_frame = string(n, v)?,
            "base_link_frame" => c.base_link_frame = string(n, v)?,
            "world_frame" => {
                c.world_frame = string(n, v)?;
                world_set = true;
            }
            "process_noise_covariance" => c.process_noise_covariance = matrix(n, v)?,
            "initial_estimate_covariance" => c.initial_estimate_covariance = matrix(n, v)?,
            "dynamic_process_noise_covariance" => c.dynamic_process_noise_covariance = boolean(n, v)?,
            "gravitational_acceleration" => c.gravitational_acceleration = num(n, v)?,
            "coriolis" => c.coriolis = boolean(n, v)?,
            "estimate_accel_bias" => c.estimate_accel_bias = boolean(n, v)?,
            "accel_bias_initial_covariance" => c.accel_bias_initial_covariance = num(n, v)?,
            "accel_bias_process_noise" => c.accel_bias_process_noise = num(n, v)?,
            "initialize_each_variable" => c.initialize_each_variable = boolean(n, v)?,
            "reorder_window" => c.reorder_window = num(n, v)?,
            "publish_once_measured" => c.publish_once_measured = config15(n, v)?,
            "min_variance" => c.min_variance = num(n, v)?,
            "reset_on_time_jump_back" => c.reset_on_time_jump_back = num(n, v)?,
            "datum" => c.datum = numbers(n, v)?,
            "yaw_offset" => c.yaw_offset = num(n, v)?,
            _ if ACCEPTED.contains(&name) => {}
            _ if NOT_IMPLEMENTED.contains(&name) => {
                let off = matches!(v, Value::Bool(false)) || matches!(v, Value::Number(x) if x.as_f64() == Some(0.0));
                if !off {
                    warn.push(format!("{name}: robot_localization's, not implemented by this node; ignored"));
                }
            }
            _ => match sensor_name(name) {
                Some((kind, index, "")) => sensors.push(SensorConfig::new(kind, index, &string(n, v)?)),
                Some((kind, index, sub)) => match sensors.iter_mut().find(|s| s.kind == kind && s.index == index) {
                    Some(s) => {
                        if let Some(w) = sensor_param(s, sub, n, v)? {
                            warn.push(w);
                        }
                    }
                    None => orphans.push((kind, index, name.to_string())),
                },
                None => warn.push(format!("{name}: unknown parameter; ignored")),
            },
        }
    }
    for (kind, index, name) in orphans {
        warn.push(format!("{name}: no {}{index} topic is set; ignored", kind.prefix()));
    }
    for s in &sensors {
        if !s.config.iter().any(|b| *b) {
            warn.push(format!("{}: {}_config selects no state variable; it fuses nothing", s.name(), s.name()));
        }
    }
    sensors.sort_by_key(|s| (s.kind.prefix(), s.index));
    c.sensors = sensors;
    if !timeout_set {
        c.sensor_timeout = 1.0 / c.frequency;
    }
    if !world_set {
        c.world_frame = c.odom_frame.clone();
    }
    c.check()?;
    Ok((c, warn))
}

/// One `<sensor>_<sub>` parameter; Some(warning) for one that is accepted without effect.
fn sensor_param(s: &mut SensorConfig, sub: &str, n: &str, v: &Value) -> Result<Option<String>, String> {
    use SensorKind::*;
    let kind = s.kind;
    match (kind, sub) {
        (_, "_config") => s.config = config15(n, v)?,
        (_, "_queue_size") => s.queue_size = (num(n, v)?.max(1.0)) as usize,
        (_, "_nodelay") => s.nodelay = boolean(n, v)?,
        (Odom | Pose, "_differential") => s.differential = boolean(n, v)?,
        (Imu, "_differential") => {
            if boolean(n, v)? {
                return Ok(Some(format!("{n}: a differential IMU orientation is not implemented by this node; fused as absolute")));
            }
        }
        (Odom | Pose | Imu, "_relative") => s.relative = boolean(n, v)?,
        (Twist, "_differential" | "_relative") => {
            boolean(n, v)?;
            return Ok(Some(format!("{n}: a twist has no pose to differentiate or make relative; ignored")));
        }
        (Odom | Imu | Gps, "_pose_rejection_threshold") => s.pose_rejection_threshold = num(n, v)?,
        (Odom | Imu, "_twist_rejection_threshold") => s.twist_rejection_threshold = num(n, v)?,
        (Pose, "_rejection_threshold") => s.pose_rejection_threshold = num(n, v)?,
        (Twist, "_rejection_threshold") => s.twist_rejection_threshold = num(n, v)?,
        (Imu, "_linear_acceleration_rejection_threshold") => s.linear_acceleration_rejection_threshold = num(n, v)?,
        (Imu, "_remove_gravitational_acceleration") => s.remove_gravitational_acceleration = boolean(n, v)?,
        (Imu, "_gravity_from_estimate") => s.gravity_from_estimate = boolean(n, v)?,
        (Odom | Pose, "_pose_use_child_frame") => return Ok(Some(format!("{n}: robot_localization's, not implemented by this node; ignored"))),
        _ => return Ok(Some(format!("{n}: unknown parameter for a {} input; ignored", kind.prefix()))),
    }
    Ok(None)
}

/// The configuration as parameters (robot_localization's names), for `snow_nav config ekf`;
/// `parse` gives it back.
pub fn to_params(c: &EkfConfig) -> Mapping {
    let mut m = Mapping::new();
    let mut put = |k: &str, v: Value| {
        m.insert(Value::String(k.into()), v);
    };
    let f = |x: f64| Value::Number(x.into());
    let s = |x: &str| Value::String(x.into());
    let mat = |v: &[f64]| Value::Sequence(v.iter().map(|x| Value::Number((*x).into())).collect());
    put("frequency", f(c.frequency));
    put("sensor_timeout", f(c.sensor_timeout));
    put("two_d_mode", Value::Bool(c.two_d_mode));
    put("transform_time_offset", f(c.transform_time_offset));
    put("transform_timeout", f(c.transform_timeout));
    put("publish_tf", Value::Bool(c.publish_tf));
    put("publish_acceleration", Value::Bool(c.publish_acceleration));
    put("predict_to_current_time", Value::Bool(c.predict_to_current_time));
    put("map_frame", s(&c.map_frame));
    put("odom_frame", s(&c.odom_frame));
    put("base_link_frame", s(&c.base_link_frame));
    put("world_frame", s(&c.world_frame));
    put("process_noise_covariance", mat(&c.process_noise_covariance));
    put("initial_estimate_covariance", mat(&c.initial_estimate_covariance));
    put("dynamic_process_noise_covariance", Value::Bool(c.dynamic_process_noise_covariance));
    put("gravitational_acceleration", f(c.gravitational_acceleration));
    for x in &c.sensors {
        let p = x.name();
        put(&p, s(&x.topic));
        put(&format!("{p}_config"), Value::Sequence(x.config.iter().map(|b| Value::Bool(*b)).collect()));
        put(&format!("{p}_queue_size"), Value::Number((x.queue_size as u64).into()));
        put(&format!("{p}_nodelay"), Value::Bool(x.nodelay));
        match x.kind {
            SensorKind::Odom | SensorKind::Pose | SensorKind::Imu => {
                if x.kind != SensorKind::Imu {
                    put(&format!("{p}_differential"), Value::Bool(x.differential));
                }
                put(&format!("{p}_relative"), Value::Bool(x.relative));
            }
            _ => {}
        }
        match x.kind {
            SensorKind::Pose => put(&format!("{p}_rejection_threshold"), f(x.pose_rejection_threshold)),
            SensorKind::Twist => put(&format!("{p}_rejection_threshold"), f(x.twist_rejection_threshold)),
            SensorKind::Gps => put(&format!("{p}_pose_rejection_threshold"), f(x.pose_rejection_threshold)),
            SensorKind::Odom | SensorKind::Imu => {
                put(&format!("{p}_pose_rejection_threshold"), f(x.pose_rejection_threshold));
                put(&format!("{p}_twist_rejection_threshold"), f(x.twist_rejection_threshold));
            }
        }
        if x.kind == SensorKind::Imu {
            put(&format!("{p}_linear_acceleration_rejection_threshold"), f(x.linear_acceleration_rejection_threshold));
            put(&format!("{p}_remove_gravitational_acceleration"), Value::Bool(x.remove_gravitational_acceleration));
            put(&format!("{p}_gravity_from_estimate"), Value::Bool(x.gravity_from_estimate));
        }
    }
    put("coriolis", Value::Bool(c.coriolis));
    put("estimate_accel_bias", Value::Bool(c.estimate_accel_bias));
    put("accel_bias_initial_covariance", f(c.accel_bias_initial_covariance));
    put("accel_bias_process_noise", f(c.accel_bias_process_noise));
    put("initialize_each_variable", Value::Bool(c.initialize_each_variable));
    put("publish_once_measured", Value::Sequence(c.publish_once_measured.iter().map(|b| Value::Bool(*b)).collect()));
    put("reorder_window", f(c.reorder_window));
    put("min_variance", f(c.min_variance));
    put("reset_on_time_jump_back", f(c.reset_on_time_jump_back));
    put("datum", mat(&c.datum));
    put("yaw_offset", f(c.yaw_offset));
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robot_localizations_template_starts_with_a_warning_for_each_feature_left_out() {
        // the shape of robot_localization's ekf_template.yaml: two odometries, a pose, a
        // twist, an IMU, control parameters; matrix entries 0 (integers) and 1e-9 (strings)
        let text = r#"
frequency: 30
sensor_timeout: 0.1
two_d_mode: false
print_diagnostics: true
debug: false
map_frame: map
odom_frame: odom
base_link_frame: base_link
world_frame: odom
use_control: true
control_config: [true, false, false, false, false, true]
odom0: example/odom
odom0_config: [true, true, false, false, false, false, false, false, false, false, false, true, false, false, false]
odom0_differential: false
odom0_relative: false
odom0_queue_size: 2
odom0_pose_rejection_threshold: 5
odom0_twist_rejection_threshold: 1
odom1: example/another_odom
odom1_config: [false, false, true, false, false, false, false, false, false, false, false, true, false, false, false]
odom1_relative: true
pose0: example/pose
pose0_config: [true, true, false, false, false, false, false, false, false, false, false, false, false, false, false]
pose0_differential: true
pose0_rejection_threshold: 2
twist0: example/twist
twist0_config: [false, false, false, false, false, false, true, true, true, false, false, false, false, false, false]
twist0_rejection_threshold: 2
imu0: example/imu
imu0_config: [false, false, false, true, true, true, false, false, false, true, true, true, true, true, true]
imu0_linear_acceleration_rejection_threshold: 0.8
imu0_remove_gravitational_acceleration: true
imu0_frobnicate: true
two_d_mod: true
process_noise_covariance: [0.05, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.015]
initial_estimate_covariance: [1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9]
"#;
        let (c, w) = from_yaml(text).unwrap();
        assert_eq!(c.sensors.len(), 5);
        let o0 = c.sensor(SensorKind::Odom, 0).unwrap();
        assert_eq!((o0.topic.as_str(), o0.queue_size, o0.pose_rejection_threshold, o0.twist_rejection_threshold), ("example/odom", 2, 5.0, 1.0));
        assert!(c.sensor(SensorKind::Odom, 1).unwrap().relative);
        let p0 = c.sensor(SensorKind::Pose, 0).unwrap();
        assert!(p0.differential && p0.pose_rejection_threshold == 2.0);
        assert_eq!(c.sensor(SensorKind::Twist, 0).unwrap().twist_rejection_threshold, 2.0);
        let i0 = c.sensor(SensorKind::Imu, 0).unwrap();
        assert!(i0.remove_gravitational_acceleration && i0.linear_acceleration_rejection_threshold == 0.8);
        assert_eq!(i0.pose_rejection_threshold, f64::MAX, "left out: robot_localization's default");
        assert_eq!(c.sensor_timeout, 0.1);
        assert_eq!(c.initial_estimate_covariance[16], 1e-9, "a string in YAML 1.1, a number here");
        assert_eq!(c.process_noise_covariance[0], 0.05);
        assert_eq!(c.process_noise_covariance[14 * 15 + 14], 0.015);
        let joined = w.join("\n");
        for name in ["use_control", "control_config", "imu0_frobnicate", "two_d_mod"] {
            assert!(joined.contains(name), "{name} not reported: {joined}");
        }
        assert!(!joined.contains("debug"), "debug: false is off, no warning: {joined}");
        assert_eq!(w.len(), 4, "{joined}");
    }

    #[test]
    fn left_out_parameters_take_robot_localizations_defaults() {
        let (c, w) = from_yaml("frequency: 50\nimu0: imu/data\nimu0_config: [false, false, false, true, true, true, false, false, false, false, false, false, false, false, false]\n").unwrap();
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(c.sensor_timeout, 1.0 / 50.0, "1 / frequency");
        assert_eq!(c.world_frame, "odom");
        assert_eq!(c.base_link_frame, "base_link");
        assert_eq!(c.process_noise_covariance, diagonal(&crate::config::RL_PROCESS_NOISE));
        assert!(!c.coriolis && !c.estimate_accel_bias && !c.initialize_each_variable, "this project's additions are off");
        let i = c.sensor(SensorKind::Imu, 0).unwrap();
        assert!(!i.remove_gravitational_acceleration && !i.differential && i.queue_size == 1);
    }

    #[test]
    fn wrong_types_and_sizes_are_errors_naming_the_parameter() {
        for (text, name) in [
            ("imu0: 3\n", "imu0"),
            ("odom0: o\nodom0_config: [true, false]\n", "odom0_config"),
            ("odom0: o\nprocess_noise_covariance: [1, 2, 3]\n", "process_noise_covariance"),
            ("odom0: o\nfrequency: fast\n", "frequency"),
            ("odom0: o\ntwo_d_mode: 1\n", "two_d_mode"),
            ("frequency: 30\n", "no input"),
            ("odom0: o\nworld_frame: earth\n", "world_frame"),
        ] {
            let e = from_yaml(text).unwrap_err();
            assert!(e.contains(name), "{text:?}: {e}");
        }
    }

    #[test]
    fn the_uav_configuration_parses_without_warnings_and_round_trips() {
        let (c, w) = from_yaml(crate::config::UAV_YAML).unwrap();
        assert!(w.is_empty(), "config/ekf.yaml: {w:?}");
        assert!(c.sensor(SensorKind::Imu, 0).is_some() && c.sensor(SensorKind::Odom, 0).is_some_and(|o| o.topic == "/uav/odometry/gps"));
        let (back, w) = parse(&to_params(&c)).unwrap();
        assert!(w.is_empty(), "{w:?}");
        assert_eq!(back, c);
    }
}
