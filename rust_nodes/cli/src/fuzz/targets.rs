//! The nodes under the matrix: how each is started (as a user starts it: its launch file, or
//! rosrun with its config), what it reads (topic, role, rate), and which output says it works.
//! The good data is one scene: a camera frame of the track fixture (the UGV on the road below
//! the UAV), the UAV at rest where that frame was taken, and the UGV's planning world round the
//! UGV: a free costmap, a straight path and a goal ahead of it.
use super::cases::Role;
use super::msg::{Msg, OutKind};
use anyhow::{Context, Result};
use snow_msgs::msg::geometry_msgs::{Point, Pose, PoseStamped, Quaternion, TransformStamped, Vector3};
use snow_msgs::msg::nav_msgs::{MapMetaData, OccupancyGrid, Odometry, Path};
use snow_msgs::msg::sensor_msgs::{CameraInfo, Image, Imu, NavSatFix};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_msgs::msg::std_msgs::{Bool, Header};
use snow_msgs::msg::tf2_msgs::TFMessage;
use snow_msgs::roscore::Ros;
use std::path::Path as FsPath;

pub const RGB: &str = "/uav/camera/rgb/image_raw";
pub const DEPTH: &str = "/uav/camera/depth/image_raw";
pub const RGB_INFO: &str = "/uav/camera/rgb/camera_info";
pub const DEPTH_INFO: &str = "/uav/camera/depth/camera_info";
pub const MASK: &str = "/uav/road_mask";
/// The camera's topics: sent together, one stamp a frame.
pub const CAMERA: &[&str] = &[RGB, DEPTH, RGB_INFO, DEPTH_INFO, MASK];

/// One topic a node reads: its role (which bad classes apply) and how often good data comes
/// (0: once, latched, as a planner's path or a costmap is published on change).
#[derive(Clone, Copy, Debug)]
pub struct Input {
    pub topic: &'static str,
    pub role: Role,
    pub period_s: f64,
}

const fn input(topic: &'static str, role: Role, period_s: f64) -> Input {
    Input { topic, role, period_s }
}

pub struct Target {
    /// The node's name on the master ("/ekf").
    pub node: &'static str,
    pub inputs: Vec<Input>,
    pub output: (&'static str, OutKind),
    /// How soon after good data comes back the output must (s): the documented recovery.
    pub recovery_s: f64,
    /// A latched input sent again after each case, for a node that answers only to a new
    /// request (the planner: a new goal).
    pub kick: Option<&'static str>,
    /// Classes that do not apply to this node (the link forwards messages in any frame: the
    /// receiver judges the frame).
    pub skip: &'static [&'static str],
    start: fn(&mut Ros, &FsPath) -> Result<()>,
}

impl Target {
    pub fn start(&self, ros: &mut Ros, dir: &FsPath) -> Result<()> {
        (self.start)(ros, dir)
    }
    pub fn name(&self) -> &'static str {
        self.node.trim_start_matches('/')
    }
}

fn launch(ros: &mut Ros, name: &str, file: &str, args: &[&str]) -> Result<()> {
    ros.launch(name, "snow_nav", file, args).map(|_| ())
}

/// rosrun of a node without a launch file of its own, with its config file (in the package's
/// config/) loaded as mission.launch loads it.
fn rosrun(ros: &mut Ros, name: &str, ty: &str, config: &str) -> Result<()> {
    let pkg = ros.run("rospack", &["find", "snow_nav"], std::time::Duration::from_secs(20))?;
    let file = FsPath::new(pkg.trim()).join("config").join(config);
    ros.run("rosparam", &["load", &file.display().to_string(), &format!("/{name}")], std::time::Duration::from_secs(20))?;
    ros.node(name, "snow_nav", ty, &[&format!("__name:={name}")]).map(|_| ())
}

/// The nodes, in the order they are run.
pub fn all() -> Vec<Target> {
    use Role::*;
    vec![
        Target {
            node: "/ekf",
            // GPS comes as navsat_transform's odometry/gps (its fixes: the navsat target)
            inputs: vec![input("/uav/imu/data", Imu, 0.01), input("/uav/odometry/gps", Odom(true), 0.2)],
            output: ("/uav/odometry/filtered", OutKind::Odometry),
            recovery_s: 1.0,
            kick: None,
            skip: &[],
            // with the sensor mounts: the IMU's messages are in uav/imu_link
            start: |ros, _| {
                launch(ros, "static_tf", "static_tf.launch", &[])?;
                launch(ros, "ekf", "ekf.launch", &[])
            },
        },
        Target {
            // ekf_node from a robot_localization launch file: wheel odometry and a rotated IMU
            node: "/ekf_se",
            inputs: vec![input("/wheel/odometry", Odom(true), 0.02), input("/imu/data", Imu, 0.02)],
            output: ("/odometry/filtered", OutKind::Odometry),
            recovery_s: 1.0,
            kick: None,
            // its odometry fuses only the twist, in the child frame: the header's frame is not
            // used (the ekf target's odometry/gps, a pose, has the wrong-frame case)
            skip: &["wrong frame"],
            start: |ros, _| launch(ros, "ekf_se", "ekf_robot_localization_example.launch", &[]),
        },
        Target {
            node: "/navsat",
            inputs: vec![input("/uav/imu/data", Imu, 0.01), input("/uav/odometry/filtered", Odom(true), 0.033), input("/uav/gps/fix", Fix, 0.2)],
            output: ("/uav/odometry/gps", OutKind::Odometry),
            recovery_s: 1.0,
            kick: None,
            // navsat_transform takes its world frame from odometry/filtered's header, and of
            // the IMU only its orientation (no covariance)
            skip: &["wrong frame", "covariances all zero"],
            start: |ros, _| {
                let pkg = ros.run("rospack", &["find", "snow_nav"], std::time::Duration::from_secs(20))?;
                let file = FsPath::new(pkg.trim()).join("config").join("navsat.yaml");
                ros.run("rosparam", &["load", &file.display().to_string(), "/navsat"], std::time::Duration::from_secs(20))?;
                let remaps = ["__name:=navsat", "imu/data:=/uav/imu/data", "gps/fix:=/uav/gps/fix", "odometry/filtered:=/uav/odometry/filtered", "odometry/gps:=/uav/odometry/gps"];
                ros.node("navsat", "snow_nav", "navsat_transform_node", &remaps).map(|_| ())
            },
        },
        Target {
            node: "/segmentation",
            inputs: vec![input(RGB, Rgb, 0.2)],
            output: (MASK, OutKind::Mask),
            recovery_s: 1.0,
            kick: None,
            skip: &[],
            start: |ros, _| launch(ros, "segmentation", "segmentation.launch", &["threads:=1"]),
        },
        Target {
            node: "/tracker",
            inputs: vec![input(RGB, Rgb, 0.2), input(DEPTH, Depth, 0.2), input(RGB_INFO, Info, 0.2), input("/tf", Tf, 0.02), input("/ugv/local_trajectory", Path, 0.2)],
            output: ("/ugv/odometry", OutKind::Odometry),
            recovery_s: 1.0,
            kick: None,
            skip: &[],
            start: |ros, _| {
                launch(ros, "static_tf", "static_tf.launch", &[])?;
                launch(ros, "tracker", "tracker.launch", &["threads:=1"])
            },
        },
        Target {
            node: "/mapper",
            inputs: vec![input(DEPTH, Depth, 0.2), input(MASK, Mask, 0.2), input(RGB_INFO, Info, 0.2), input("/tf", Tf, 0.02), input("/ugv/odometry", Odom(true), 0.1)],
            // the mapper's outputs change only where the map does: its count of frames
            // integrated (on /diagnostics, once a second) says it works
            output: ("/diagnostics", OutKind::Diagnostics("mapper")),
            recovery_s: 2.5,
            kick: None,
            skip: &[],
            start: |ros, _| {
                launch(ros, "static_tf", "static_tf.launch", &[])?;
                launch(ros, "mapper", "mapper.launch", &["explore:=false"])
            },
        },
        Target {
            node: "/planner",
            inputs: vec![input("/map/costmap", Grid, 0.0), input("/map/updates", Update, 0.5), input("/ugv/odometry", Odom(false), 0.1), input("/ugv/goal", Pose, 0.0)],
            output: ("/ugv/global_path", OutKind::Path),
            // a new goal's plan: counted (200 RRT* iterations in 1 s, as eval drive counts
            // them), ended by the count or by the time cap of 3 s on a busy machine
            recovery_s: 4.0,
            kick: Some("/ugv/goal"),
            skip: &[],
            start: |ros, dir| {
                let mut p = snow_plan_node::PlannerParams::default();
                p.planner.planning_time_s = 1.0;
                p.planner.iterations_1s = 200.0;
                let cfg = dir.join("planner.yaml");
                std::fs::write(&cfg, serde_yaml::to_string(&p)?)?;
                launch(ros, "planner", "planner.launch", &[&format!("config:={}", cfg.display())])
            },
        },
        Target {
            node: "/pure_pursuit",
            inputs: vec![
                input("/ugv/global_path", Path, 0.0),
                input("/ugv/odometry", Odom(true), 0.05),
                input("/ugv/tracking", Flag, 0.0),
                input("/map/costmap", Grid, 0.0),
                input("/map/updates", Update, 0.5),
            ],
            output: ("/ugv/cmd_vel", OutKind::Twist),
            recovery_s: 1.0,
            kick: None,
            skip: &[],
            start: |ros, _| launch(ros, "pure_pursuit", "pure_pursuit.launch", &[]),
        },
        Target {
            node: "/teb",
            inputs: vec![input("/ugv/global_path", Path, 0.0), input("/ugv/odometry", Odom(true), 0.05), input("/map/costmap", Grid, 0.0), input("/map/updates", Update, 0.5)],
            output: ("/ugv/local_trajectory", OutKind::Path),
            recovery_s: 1.0,
            kick: None,
            skip: &[],
            start: |ros, _| launch(ros, "teb", "teb.launch", &[]),
        },
        Target {
            node: "/link",
            inputs: vec![
                input("/ugv/odometry", Odom(true), 0.05),
                input("/ugv/global_path", Path, 0.0),
                input("/ugv/local_trajectory", Path, 0.5),
                input("/ugv/tracking", Flag, 0.0),
                input("/map/costmap", Grid, 0.0),
                input("/map/updates", Update, 0.5),
                input("/uav/odometry/filtered", Odom(true), 0.1),
            ],
            output: ("/link/ugv/odometry", OutKind::Odometry),
            recovery_s: 1.0,
            kick: None,
            skip: &["wrong frame"],
            start: |ros, _| rosrun(ros, "link", "link_node", "link.yaml"),
        },
        Target {
            node: "/mission",
            inputs: vec![
                input("/uav/odometry/filtered", Odom(true), 0.1),
                input("/ugv/odometry", Odom(true), 0.1),
                input("/ugv/global_path", Path, 0.0),
                input("/map/semantic_grid", Grid, 0.0),
                input("/map/updates", Update, 0.5),
                input("/mission/goal", Pose, 0.0),
                input("/explore/setpoint", Pose, 0.5),
            ],
            // exploring, it passes the explorer's setpoints on to the UAV
            output: ("/uav/setpoint", OutKind::Pose),
            recovery_s: 1.0,
            kick: None,
            skip: &[],
            start: |ros, _| rosrun(ros, "mission", "mission_node", "mission.yaml"),
        },
    ]
}

/// The good scene.
pub struct World {
    rgb: Image,
    depth: Image,
    info: CameraInfo,
    mask: Image,
    uav: Pose,
    ugv: Pose,
    fix: NavSatFix,
    imu: Imu,
}

fn stamped(mut h: Header, ns: u64) -> Header {
    h.stamp = rosrust::Time::from_nanos(ns as i64);
    h
}

fn header(frame: &str, ns: u64) -> Header {
    stamped(Header { seq: 0, stamp: Default::default(), frame_id: frame.into() }, ns)
}

fn yaw_of(q: &Quaternion) -> f64 {
    (2.0 * (q.w * q.z + q.x * q.y)).atan2(1.0 - 2.0 * (q.y * q.y + q.z * q.z))
}

fn yaw_quat(yaw: f64) -> Quaternion {
    Quaternion { x: 0.0, y: 0.0, z: (yaw / 2.0).sin(), w: (yaw / 2.0).cos() }
}

/// Grid of the planning world: 60 m square at 0.25 m round the UGV.
const GRID_N: u32 = 240;
const GRID_RES: f32 = 0.25;

impl World {
    /// The frame of the track fixture nearest its middle, and the poses at its stamp.
    pub fn load(bag: &FsPath) -> Result<World> {
        let frames: Vec<(u64, Image)> = snow_msgs::bag::read_topic(bag, RGB)?;
        anyhow::ensure!(!frames.is_empty(), "no camera frames in {}", bag.display());
        let (_, rgb) = frames[frames.len() / 2].clone();
        let at = rgb.header.stamp.nanos();
        let nearest = |topic: &str| -> Result<snow_msgs::bag::BagMessage> {
            let v = snow_msgs::bag::read_messages(bag, Some(&[topic])).with_context(|| format!("{topic} in {}", bag.display()))?;
            v.into_iter().min_by_key(|m| (m.time_ns as i64 - at).abs()).with_context(|| format!("no {topic} in {}", bag.display()))
        };
        let depth: Image = nearest(DEPTH)?.decode()?;
        let info: CameraInfo = nearest(RGB_INFO)?.decode()?;
        let mask: Image = nearest("/sim/road_mask")?.decode()?;
        let uav: Odometry = nearest("/sim/uav/odometry")?.decode()?;
        let ugv: Odometry = nearest("/sim/ugv/odometry")?.decode()?;
        let fix: NavSatFix = nearest("/uav/gps/fix")?.decode()?;
        let imu: Imu = nearest("/uav/imu/data")?.decode()?;
        Ok(World { rgb, depth, info, mask, uav: uav.pose.pose, ugv: ugv.pose.pose, fix, imu })
    }

    fn ahead(&self, d: f64, side: f64) -> (f64, f64, f64) {
        let yaw = yaw_of(&self.ugv.orientation);
        let p = &self.ugv.position;
        (p.x + d * yaw.cos() - side * yaw.sin(), p.y + d * yaw.sin() + side * yaw.cos(), yaw)
    }

    fn grid(&self, ns: u64) -> OccupancyGrid {
        let p = &self.ugv.position;
        let half = GRID_N as f64 * GRID_RES as f64 / 2.0;
        let origin = Pose { position: Point { x: p.x - half, y: p.y - half, z: 0.0 }, orientation: yaw_quat(0.0) };
        OccupancyGrid {
            header: header("odom", ns),
            info: MapMetaData { map_load_time: Default::default(), resolution: GRID_RES, width: GRID_N, height: GRID_N, origin },
            data: vec![0; (GRID_N * GRID_N) as usize],
        }
    }

    fn path(&self, ns: u64) -> Path {
        let poses = (0..=60)
            .map(|i| {
                let (x, y, yaw) = self.ahead(i as f64 * 0.5, 0.0);
                PoseStamped { header: header("odom", ns), pose: Pose { position: Point { x, y, z: 0.0 }, orientation: yaw_quat(yaw) } }
            })
            .collect();
        Path { header: header("odom", ns), poses }
    }

    fn odometry(&self, pose: &Pose, child: &str, ns: u64) -> Odometry {
        let mut o = Odometry { header: header("odom", ns), child_frame_id: child.into(), ..Default::default() };
        o.pose.pose = pose.clone();
        for i in 0..6 {
            o.pose.covariance[i * 7] = 0.01;
            o.twist.covariance[i * 7] = 0.01;
        }
        o
    }

    /// The good message of `topic` at `ns`; `seq` counts the messages sent there (an update's
    /// revision, the goal's side).
    pub fn good(&self, topic: &str, ns: u64, seq: u64) -> Msg {
        match topic {
            RGB => Msg::Image(Image { header: stamped(self.rgb.header.clone(), ns), ..self.rgb.clone() }),
            DEPTH => Msg::Image(Image { header: stamped(self.depth.header.clone(), ns), ..self.depth.clone() }),
            MASK => Msg::Image(Image { header: stamped(self.mask.header.clone(), ns), ..self.mask.clone() }),
            RGB_INFO | DEPTH_INFO => Msg::Info(CameraInfo { header: stamped(self.info.header.clone(), ns), ..self.info.clone() }),
            "/uav/imu/data" => {
                // at rest: no rates, the specific force of gravity in the body frame
                let q = &self.uav.orientation;
                let r = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z));
                let f = r.inverse() * nalgebra::Vector3::new(0.0, 0.0, 9.80665);
                Msg::Imu(Imu {
                    header: stamped(self.imu.header.clone(), ns),
                    orientation: q.clone(),
                    angular_velocity: Vector3::default(),
                    linear_acceleration: Vector3 { x: f.x, y: f.y, z: f.z },
                    ..self.imu.clone()
                })
            }
            "/uav/gps/fix" => Msg::Fix(NavSatFix { header: stamped(self.fix.header.clone(), ns), ..self.fix.clone() }),
            "/tf" => {
                let p = &self.uav.position;
                Msg::Tf(TFMessage {
                    transforms: vec![TransformStamped {
                        header: header("odom", ns),
                        child_frame_id: "uav/base_link".into(),
                        transform: snow_msgs::msg::geometry_msgs::Transform { translation: Vector3 { x: p.x, y: p.y, z: p.z }, rotation: self.uav.orientation.clone() },
                    }],
                })
            }
            "/imu/data" => {
                // at rest, level, facing east, the IMU mounted as the example launch file's
                // static transform says (base_link <- imu_link: yaw pi/2, roll pi)
                let mount = nalgebra::UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, std::f64::consts::FRAC_PI_2);
                let f = mount.inverse() * nalgebra::Vector3::new(0.0, 0.0, 9.80665);
                let c = [1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4];
                Msg::Imu(Imu {
                    header: header("imu_link", ns),
                    orientation: Quaternion { x: mount.i, y: mount.j, z: mount.k, w: mount.w },
                    orientation_covariance: c,
                    angular_velocity_covariance: c,
                    linear_acceleration: Vector3 { x: f.x, y: f.y, z: f.z },
                    linear_acceleration_covariance: c,
                    ..Default::default()
                })
            }
            "/wheel/odometry" => {
                let p = Pose { position: Point { x: 0.0, y: 0.0, z: 0.0 }, orientation: yaw_quat(0.0) };
                Msg::Odom(self.odometry(&p, "base_link", ns))
            }
            "/ugv/odometry" => Msg::Odom(self.odometry(&self.ugv, "ugv/base_link", ns)),
            "/uav/odometry/filtered" | "/uav/odometry/gps" => Msg::Odom(self.odometry(&self.uav, "uav/base_link", ns)),
            "/map/costmap" | "/map/semantic_grid" => Msg::Grid(self.grid(ns)),
            "/map/updates" => Msg::Update(MapUpdate { header: header("odom", ns), revision: seq + 1, width: GRID_N, height: GRID_N, cells: vec![0], semantic: vec![0], cost: vec![0] }),
            "/ugv/global_path" | "/ugv/local_trajectory" => Msg::Path(self.path(ns)),
            "/ugv/goal" | "/mission/goal" => {
                let (x, y, yaw) = self.ahead(25.0, if seq % 2 == 0 { 0.0 } else { 2.0 });
                Msg::Pose(PoseStamped { header: header("odom", ns), pose: Pose { position: Point { x, y, z: 0.0 }, orientation: yaw_quat(yaw) } })
            }
            "/explore/setpoint" => {
                let mut p = self.uav.clone();
                p.position.x += 1.0;
                p.orientation = yaw_quat(yaw_of(&p.orientation));
                Msg::Pose(PoseStamped { header: header("odom", ns), pose: p })
            }
            "/ugv/tracking" => Msg::Bool(Bool { data: true }),
            other => panic!("no good data for {other}"),
        }
    }
}
