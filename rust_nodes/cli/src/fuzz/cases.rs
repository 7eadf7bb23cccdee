//! The classes of bad input, per message type: each takes a good message of the topic (fresh,
//! stamped at the clock) and makes the bad ones to send, with the words a log line that names
//! the problem holds (any of them, case-insensitive).
use super::msg::Msg;

/// What the node must do with a case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Expect {
    /// Drop it (or take the part that is sound) and say so in a log line with one of these words.
    Logged(&'static [&'static str]),
    /// Valid, if unusual, input (a big-endian depth image, an empty path cancelling the plan):
    /// taken as it is; no log line needed.
    Accepted,
}

pub struct Case {
    pub class: &'static str,
    pub expect: Expect,
    /// The messages to send, made from a good one stamped `now_ns` and the last good stamp.
    pub make: fn(good: &Msg, now_ns: u64, last_ns: u64) -> Vec<Msg>,
}

const S: u64 = 1_000_000_000;
const STAMP: &[&str] = &["stamp"];
const NONFINITE: &[&str] = &["non-finite", "nan", "inf"];
const QUAT: &[&str] = &["quaternion"];
const COV: &[&str] = &["covariance"];
const IMPLAUSIBLE: &[&str] = &["implausible"];
const SIZE: &[&str] = &["size", "empty"];
const FRAME: &[&str] = &["in frame"];

fn with(good: &Msg, f: impl FnOnce(&mut Msg)) -> Vec<Msg> {
    let mut m = good.clone();
    f(&mut m);
    vec![m]
}

macro_rules! editor {
    ($name:ident, $variant:ident, $ty:ty) => {
        /// The good message with `f` applied to it.
        fn $name(good: &Msg, f: impl FnOnce(&mut $ty)) -> Vec<Msg> {
            with(good, |m| {
                if let Msg::$variant(x) = m {
                    f(x)
                }
            })
        }
    };
}
editor!(image, Image, snow_msgs::msg::sensor_msgs::Image);
editor!(info, Info, snow_msgs::msg::sensor_msgs::CameraInfo);
editor!(imu, Imu, snow_msgs::msg::sensor_msgs::Imu);
editor!(fix, Fix, snow_msgs::msg::sensor_msgs::NavSatFix);
editor!(odom, Odom, snow_msgs::msg::nav_msgs::Odometry);
editor!(pose, Pose, snow_msgs::msg::geometry_msgs::PoseStamped);
editor!(path, Path, snow_msgs::msg::nav_msgs::Path);
editor!(grid, Grid, snow_msgs::msg::nav_msgs::OccupancyGrid);
editor!(update, Update, snow_msgs::msg::snow_nav_msgs::MapUpdate);
editor!(tf, Tf, snow_msgs::msg::tf2_msgs::TFMessage);

/// A 32FC1 depth image of one value everywhere.
fn fill_depth(good: &Msg, v: f32) -> Vec<Msg> {
    image(good, |i| i.data = std::iter::repeat(v.to_le_bytes()).take(i.data.len() / 4).flatten().collect())
}

/// Stamp classes, for every message whose stamp the node uses.
pub fn stamp_cases() -> Vec<Case> {
    vec![
        Case { class: "stamp 0", expect: Expect::Logged(STAMP), make: |g, _, _| with(g, |m| m.set_stamp_ns(0)) },
        Case { class: "stamp 30 s back", expect: Expect::Logged(STAMP), make: |g, now, _| with(g, |m| m.set_stamp_ns(now - 30 * S)) },
        Case { class: "stamp 1e9 s ahead", expect: Expect::Logged(STAMP), make: |g, now, _| with(g, |m| m.set_stamp_ns(now + 1_000_000_000 * S)) },
        Case { class: "stamp repeated", expect: Expect::Logged(STAMP), make: |g, _, last| with(g, |m| m.set_stamp_ns(last)) },
        Case {
            class: "stamps shuffled",
            expect: Expect::Logged(STAMP),
            make: |g, _, last| {
                // three behind the last good one, out of order among themselves
                [3u64, 7, 5].iter().map(|k| {
                    let mut m = g.clone();
                    m.set_stamp_ns(last - k * S / 10);
                    m
                }).collect()
            },
        },
    ]
}

fn image_cases(depth: bool) -> Vec<Case> {
    let mut v = vec![
        Case { class: "wrong encoding", expect: Expect::Logged(&["encoding"]), make: |g, _, _| image(g, |i| i.encoding = "yuv422".into()) },
        Case { class: "data shorter than the size", expect: Expect::Logged(SIZE), make: |g, _, _| image(g, |i| i.data.truncate(i.data.len() / 2)) },
        Case { class: "data longer than the size", expect: Expect::Logged(SIZE), make: |g, _, _| image(g, |i| i.data.extend(vec![0; i.step as usize])) },
        Case {
            class: "empty 0x0",
            expect: Expect::Logged(SIZE),
            make: |g, _, _| image(g, |i| (i.width, i.height, i.step, i.data) = (0, 0, 0, Vec::new())),
        },
        Case {
            class: "huge dimensions",
            expect: Expect::Logged(SIZE),
            make: |g, _, _| image(g, |i| (i.width, i.height, i.step) = (100_000, 100_000, 400_000)),
        },
    ];
    if depth {
        v.push(Case {
            class: "big-endian",
            expect: Expect::Accepted,
            make: |g, _, _| {
                image(g, |i| {
                    i.is_bigendian = 1;
                    for c in i.data.chunks_exact_mut(4) {
                        c.reverse();
                    }
                })
            },
        });
        const DEPTH: &[&str] = &["no valid depth"];
        v.push(Case { class: "depth all NaN", expect: Expect::Logged(DEPTH), make: |g, _, _| fill_depth(g, f32::NAN) });
        v.push(Case { class: "depth all +Inf", expect: Expect::Logged(DEPTH), make: |g, _, _| fill_depth(g, f32::INFINITY) });
        v.push(Case { class: "depth all -Inf", expect: Expect::Logged(DEPTH), make: |g, _, _| fill_depth(g, f32::NEG_INFINITY) });
        v.push(Case { class: "depth all negative", expect: Expect::Logged(DEPTH), make: |g, _, _| fill_depth(g, -2.0) });
        v.push(Case { class: "depth all 1e38", expect: Expect::Logged(DEPTH), make: |g, _, _| fill_depth(g, 1e38) });
    } else {
        v.push(Case { class: "big-endian flag on 8-bit data", expect: Expect::Accepted, make: |g, _, _| image(g, |i| i.is_bigendian = 1) });
    }
    v.extend(stamp_cases());
    v
}

fn info_cases() -> Vec<Case> {
    vec![
        Case { class: "fx NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| info(g, |i| i.K[0] = f64::NAN) },
        Case { class: "fx 1e308", expect: Expect::Logged(IMPLAUSIBLE), make: |g, _, _| info(g, |i| i.K[0] = 1e308) },
        Case { class: "fx 0", expect: Expect::Logged(IMPLAUSIBLE), make: |g, _, _| info(g, |i| i.K[0] = 0.0) },
        Case { class: "K all zero", expect: Expect::Logged(IMPLAUSIBLE), make: |g, _, _| info(g, |i| i.K = [0.0; 9]) },
        Case { class: "cx Inf", expect: Expect::Logged(NONFINITE), make: |g, _, _| info(g, |i| i.K[2] = f64::INFINITY) },
        Case { class: "distortion NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| info(g, |i| i.D = vec![f64::NAN; 5]) },
        Case { class: "distortion model not handled", expect: Expect::Logged(&["distortion_model"]), make: |g, _, _| info(g, |i| (i.distortion_model, i.D) = ("equidistant".into(), vec![0.1; 4])) },
        Case { class: "distortion of the wrong length", expect: Expect::Logged(&["coefficients"]), make: |g, _, _| info(g, |i| i.D = vec![0.0; 3]) },
        Case { class: "size 0x0", expect: Expect::Logged(SIZE), make: |g, _, _| info(g, |i| (i.width, i.height) = (0, 0)) },
        Case { class: "size other than the images'", expect: Expect::Logged(SIZE), make: |g, _, _| info(g, |i| (i.width, i.height) = (640, 480)) },
    ]
}

fn imu_cases() -> Vec<Case> {
    let mut v = vec![
        Case { class: "orientation NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| imu(g, |i| i.orientation.x = f64::NAN) },
        Case { class: "orientation Inf", expect: Expect::Logged(NONFINITE), make: |g, _, _| imu(g, |i| i.orientation.w = f64::INFINITY) },
        Case { class: "angular velocity NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| imu(g, |i| i.angular_velocity.z = f64::NAN) },
        Case { class: "angular velocity Inf", expect: Expect::Logged(NONFINITE), make: |g, _, _| imu(g, |i| i.angular_velocity.x = f64::INFINITY) },
        Case { class: "acceleration NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| imu(g, |i| i.linear_acceleration.x = f64::NAN) },
        Case { class: "acceleration -Inf", expect: Expect::Logged(NONFINITE), make: |g, _, _| imu(g, |i| i.linear_acceleration.z = f64::NEG_INFINITY) },
        Case { class: "acceleration 1e308", expect: Expect::Logged(IMPLAUSIBLE), make: |g, _, _| imu(g, |i| i.linear_acceleration.x = 1e308) },
        Case { class: "angular velocity 1e308", expect: Expect::Logged(IMPLAUSIBLE), make: |g, _, _| imu(g, |i| i.angular_velocity.z = 1e308) },
        Case { class: "covariance NaN", expect: Expect::Logged(COV), make: |g, _, _| imu(g, |i| i.angular_velocity_covariance[4] = f64::NAN) },
        Case {
            class: "covariances all zero",
            expect: Expect::Logged(COV),
            make: |g, _, _| imu(g, |i| (i.orientation_covariance, i.angular_velocity_covariance, i.linear_acceleration_covariance) = ([0.0; 9], [0.0; 9], [0.0; 9])),
        },
        Case { class: "covariance 1e308", expect: Expect::Logged(COV), make: |g, _, _| imu(g, |i| i.linear_acceleration_covariance[0] = 1e308) },
        Case { class: "non-unit quaternion", expect: Expect::Logged(QUAT), make: |g, _, _| imu(g, |i| (i.orientation.x, i.orientation.y, i.orientation.z, i.orientation.w) = (0.0, 0.0, 0.5, 0.5)) },
        Case { class: "zero quaternion", expect: Expect::Logged(QUAT), make: |g, _, _| imu(g, |i| (i.orientation.x, i.orientation.y, i.orientation.z, i.orientation.w) = (0.0, 0.0, 0.0, 0.0)) },
    ];
    v.extend(stamp_cases());
    v
}

fn fix_cases() -> Vec<Case> {
    let mut v = vec![
        Case { class: "latitude NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| fix(g, |f| f.latitude = f64::NAN) },
        Case { class: "longitude Inf", expect: Expect::Logged(NONFINITE), make: |g, _, _| fix(g, |f| f.longitude = f64::INFINITY) },
        Case { class: "altitude NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| fix(g, |f| f.altitude = f64::NAN) },
        Case { class: "latitude 1e308", expect: Expect::Logged(IMPLAUSIBLE), make: |g, _, _| fix(g, |f| f.latitude = 1e308) },
        Case { class: "covariance NaN", expect: Expect::Logged(COV), make: |g, _, _| fix(g, |f| f.position_covariance[0] = f64::NAN) },
        Case { class: "covariance all zero", expect: Expect::Logged(COV), make: |g, _, _| fix(g, |f| f.position_covariance = [0.0; 9]) },
        Case { class: "covariance 1e308", expect: Expect::Logged(COV), make: |g, _, _| fix(g, |f| f.position_covariance[8] = 1e308) },
        Case { class: "status no fix", expect: Expect::Logged(&["fix"]), make: |g, _, _| fix(g, |f| f.status.status = -1) },
    ];
    v.extend(stamp_cases());
    v
}

fn odom_cases(stamped: bool) -> Vec<Case> {
    let mut v = vec![
        Case { class: "position NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| odom(g, |o| o.pose.pose.position.x = f64::NAN) },
        Case { class: "position Inf", expect: Expect::Logged(NONFINITE), make: |g, _, _| odom(g, |o| o.pose.pose.position.y = f64::INFINITY) },
        Case { class: "position 1e308", expect: Expect::Logged(IMPLAUSIBLE), make: |g, _, _| odom(g, |o| o.pose.pose.position.x = 1e308) },
        Case { class: "orientation NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| odom(g, |o| o.pose.pose.orientation.z = f64::NAN) },
        Case { class: "non-unit quaternion", expect: Expect::Logged(QUAT), make: |g, _, _| odom(g, |o| o.pose.pose.orientation.w = 0.3) },
        Case { class: "velocity NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| odom(g, |o| o.twist.twist.linear.x = f64::NAN) },
        Case { class: "speed 1e308", expect: Expect::Logged(IMPLAUSIBLE), make: |g, _, _| odom(g, |o| o.twist.twist.linear.x = 1e308) },
        Case { class: "covariance NaN", expect: Expect::Logged(COV), make: |g, _, _| odom(g, |o| o.pose.covariance[0] = f64::NAN) },
        Case { class: "wrong frame", expect: Expect::Logged(FRAME), make: |g, _, _| odom(g, |o| o.header.frame_id = "elsewhere".into()) },
    ];
    if stamped {
        v.extend(stamp_cases());
    }
    v
}

fn pose_cases() -> Vec<Case> {
    vec![
        Case { class: "position NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| pose(g, |p| p.pose.position.x = f64::NAN) },
        Case { class: "position 1e308", expect: Expect::Logged(IMPLAUSIBLE), make: |g, _, _| pose(g, |p| p.pose.position.y = 1e308) },
        Case { class: "non-unit quaternion", expect: Expect::Logged(QUAT), make: |g, _, _| pose(g, |p| (p.pose.orientation.z, p.pose.orientation.w) = (0.9, 0.9)) },
        Case { class: "zero quaternion", expect: Expect::Logged(QUAT), make: |g, _, _| pose(g, |p| p.pose.orientation.w = 0.0) },
        Case { class: "wrong frame", expect: Expect::Logged(FRAME), make: |g, _, _| pose(g, |p| p.header.frame_id = "elsewhere".into()) },
    ]
}

fn path_cases() -> Vec<Case> {
    vec![
        Case { class: "empty (cancel)", expect: Expect::Accepted, make: |g, _, _| path(g, |p| p.poses.clear()) },
        Case { class: "pose NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| path(g, |p| p.poses[1].pose.position.x = f64::NAN) },
        Case { class: "pose 1e308", expect: Expect::Logged(IMPLAUSIBLE), make: |g, _, _| path(g, |p| p.poses[2].pose.position.y = 1e308) },
        Case { class: "non-unit quaternion", expect: Expect::Logged(QUAT), make: |g, _, _| path(g, |p| p.poses[1].pose.orientation.w = 3.0) },
        Case { class: "wrong frame", expect: Expect::Logged(FRAME), make: |g, _, _| path(g, |p| p.header.frame_id = "elsewhere".into()) },
    ]
}

fn grid_cases() -> Vec<Case> {
    vec![
        Case { class: "data shorter than the size", expect: Expect::Logged(SIZE), make: |g, _, _| grid(g, |x| x.data.truncate(10)) },
        Case { class: "data longer than the size", expect: Expect::Logged(SIZE), make: |g, _, _| grid(g, |x| x.data.extend([0; 7])) },
        Case { class: "size 0x0", expect: Expect::Logged(SIZE), make: |g, _, _| grid(g, |x| (x.info.width, x.info.height, x.data) = (0, 0, Vec::new())) },
        Case { class: "huge dimensions", expect: Expect::Logged(SIZE), make: |g, _, _| grid(g, |x| (x.info.width, x.info.height) = (1_000_000, 1_000_000)) },
        Case { class: "resolution 0", expect: Expect::Logged(IMPLAUSIBLE), make: |g, _, _| grid(g, |x| x.info.resolution = 0.0) },
        Case { class: "resolution NaN", expect: Expect::Logged(IMPLAUSIBLE), make: |g, _, _| grid(g, |x| x.info.resolution = f32::NAN) },
        Case { class: "origin NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| grid(g, |x| x.info.origin.position.x = f64::NAN) },
        Case { class: "origin non-unit quaternion", expect: Expect::Logged(QUAT), make: |g, _, _| grid(g, |x| x.info.origin.orientation.w = 0.2) },
        Case { class: "values outside -1..100", expect: Expect::Logged(&["outside", "value"]), make: |g, _, _| grid(g, |x| x.data[5] = 120) },
        Case { class: "wrong frame", expect: Expect::Logged(FRAME), make: |g, _, _| grid(g, |x| x.header.frame_id = "elsewhere".into()) },
    ]
}

fn update_cases() -> Vec<Case> {
    vec![
        Case { class: "cell outside the grid", expect: Expect::Logged(&["outside"]), make: |g, _, _| update(g, |u| (u.cells, u.semantic, u.cost) = (vec![u32::MAX], vec![0], vec![0])) },
        Case { class: "lengths that differ", expect: Expect::Logged(&["cells"]), make: |g, _, _| update(g, |u| (u.cells, u.semantic, u.cost) = (vec![1, 2, 3], vec![0], vec![])) },
        Case { class: "grid size other than the map's", expect: Expect::Logged(&["grid"]), make: |g, _, _| update(g, |u| (u.width, u.height) = (7, 9)) },
        Case { class: "cost outside -1..100", expect: Expect::Logged(&["outside", "value"]), make: |g, _, _| update(g, |u| (u.cells, u.semantic, u.cost) = (vec![3], vec![0], vec![-90])) },
    ]
}

fn tf_cases() -> Vec<Case> {
    vec![
        Case { class: "non-unit quaternion", expect: Expect::Logged(QUAT), make: |g, _, _| tf(g, |t| t.transforms[0].transform.rotation.w = 2.0) },
        Case { class: "translation NaN", expect: Expect::Logged(NONFINITE), make: |g, _, _| tf(g, |t| t.transforms[0].transform.translation.x = f64::NAN) },
        Case { class: "translation 1e308", expect: Expect::Logged(IMPLAUSIBLE), make: |g, _, _| tf(g, |t| t.transforms[0].transform.translation.z = 1e308) },
    ]
}

/// What a topic's messages are to the node, for the classes that apply.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Role {
    Rgb,
    Depth,
    Mask,
    Info,
    Imu,
    Fix,
    /// Odometry whose stamp the node uses (true) or only its pose.
    Odom(bool),
    /// A goal or setpoint (the stamp is not used).
    Pose,
    Path,
    Grid,
    Update,
    Tf,
    /// std_msgs/Bool: no bad values.
    Flag,
}

pub fn cases(role: Role) -> Vec<Case> {
    match role {
        Role::Rgb | Role::Mask => image_cases(false),
        Role::Depth => image_cases(true),
        Role::Info => info_cases(),
        Role::Imu => imu_cases(),
        Role::Fix => fix_cases(),
        Role::Odom(stamped) => odom_cases(stamped),
        Role::Pose => pose_cases(),
        Role::Path => path_cases(),
        Role::Grid => grid_cases(),
        Role::Update => update_cases(),
        Role::Tf => tf_cases(),
        Role::Flag => Vec::new(),
    }
}
