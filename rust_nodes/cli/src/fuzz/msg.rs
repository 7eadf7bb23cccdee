//! The messages the bad-input matrix sends and reads: one enum over the input types of the
//! nodes, publishers for it by topic, and the check that an output is sound (finite, sized as
//! it says, unit quaternions) by `snow_msgs::valid`, the checks the nodes use on their input.
use snow_msgs::msg::geometry_msgs::{PoseStamped, Twist};
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry, Path};
use snow_msgs::msg::sensor_msgs::{CameraInfo, Image, Imu, NavSatFix};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_msgs::msg::std_msgs::{Bool, Header};
use snow_msgs::msg::tf2_msgs::TFMessage;
use snow_msgs::valid;
use std::collections::HashMap;
use std::sync::Mutex;

#[derive(Clone, Debug)]
pub enum Msg {
    Image(Image),
    Info(CameraInfo),
    Imu(Imu),
    Fix(NavSatFix),
    Odom(Odometry),
    Pose(PoseStamped),
    Path(Path),
    Grid(OccupancyGrid),
    Update(MapUpdate),
    Tf(TFMessage),
    Bool(Bool),
}

impl Msg {
    /// The header whose stamp says when the data was taken (a TF message's first transform's).
    pub fn header_mut(&mut self) -> Option<&mut Header> {
        match self {
            Msg::Image(m) => Some(&mut m.header),
            Msg::Info(m) => Some(&mut m.header),
            Msg::Imu(m) => Some(&mut m.header),
            Msg::Fix(m) => Some(&mut m.header),
            Msg::Odom(m) => Some(&mut m.header),
            Msg::Pose(m) => Some(&mut m.header),
            Msg::Path(m) => Some(&mut m.header),
            Msg::Grid(m) => Some(&mut m.header),
            Msg::Update(m) => Some(&mut m.header),
            Msg::Tf(m) => m.transforms.first_mut().map(|t| &mut t.header),
            Msg::Bool(_) => None,
        }
    }

    pub fn stamp_ns(&mut self) -> Option<u64> {
        self.header_mut().map(|h| h.stamp.nanos() as u64)
    }

    pub fn set_stamp_ns(&mut self, ns: u64) {
        if let Msg::Tf(m) = self {
            for t in &mut m.transforms {
                t.header.stamp = rosrust::Time::from_nanos(ns as i64);
            }
        } else if let Some(h) = self.header_mut() {
            h.stamp = rosrust::Time::from_nanos(ns as i64);
        }
    }
}

impl Msg {
    /// The message type's description (type, md5sum, definition), for a raw publisher.
    fn description(&self) -> rosrust::RawMessageDescription {
        use rosrust::RawMessageDescription as D;
        match self {
            Msg::Image(_) => D::from_message::<Image>(),
            Msg::Info(_) => D::from_message::<CameraInfo>(),
            Msg::Imu(_) => D::from_message::<Imu>(),
            Msg::Fix(_) => D::from_message::<NavSatFix>(),
            Msg::Odom(_) => D::from_message::<Odometry>(),
            Msg::Pose(_) => D::from_message::<PoseStamped>(),
            Msg::Path(_) => D::from_message::<Path>(),
            Msg::Grid(_) => D::from_message::<OccupancyGrid>(),
            Msg::Update(_) => D::from_message::<MapUpdate>(),
            Msg::Tf(_) => D::from_message::<TFMessage>(),
            Msg::Bool(_) => D::from_message::<Bool>(),
        }
    }

    /// Its ROS serialisation (without the length prefix that `encode_vec` puts first: the
    /// raw publisher adds its own).
    fn encode(&self) -> Vec<u8> {
        use rosrust::RosMsg;
        let mut v = Vec::new();
        let r = match self {
            Msg::Image(m) => m.encode(&mut v),
            Msg::Info(m) => m.encode(&mut v),
            Msg::Imu(m) => m.encode(&mut v),
            Msg::Fix(m) => m.encode(&mut v),
            Msg::Odom(m) => m.encode(&mut v),
            Msg::Pose(m) => m.encode(&mut v),
            Msg::Path(m) => m.encode(&mut v),
            Msg::Grid(m) => m.encode(&mut v),
            Msg::Update(m) => m.encode(&mut v),
            Msg::Tf(m) => m.encode(&mut v),
            Msg::Bool(m) => m.encode(&mut v),
        };
        r.expect("encoding into a vector does not fail");
        v
    }
}

/// A publisher per topic. They publish the messages' bytes as they are (rosrust's typed
/// publishers fill a zero stamp with the clock's time, and a zero stamp is one of the cases).
#[derive(Default)]
pub struct Pubs {
    map: Mutex<HashMap<String, rosrust::Publisher<rosrust::RawMessage>>>,
}

impl Pubs {
    /// Advertise `topic` for messages like `m` (latched: the last one goes to late subscribers,
    /// as a latched costmap, path or goal does).
    pub fn advertise(&self, topic: &str, m: &Msg, latched: bool) -> anyhow::Result<()> {
        let mut p = rosrust::publish_with_description::<rosrust::RawMessage>(topic, 200, m.description()).map_err(|e| anyhow::anyhow!("advertising {topic}: {e}"))?;
        p.set_latching(latched);
        self.map.lock().unwrap().insert(topic.to_string(), p);
        Ok(())
    }

    /// Send `m` on `topic` (advertised before, with a message of the same type).
    pub fn send(&self, topic: &str, m: Msg) {
        let g = self.map.lock().unwrap();
        if let Some(p) = g.get(topic) {
            let _ = p.send(rosrust::RawMessage(m.encode()));
        }
    }

    pub fn clear(&self) {
        self.map.lock().unwrap().clear();
    }
}

/// What a node put out: when it came, the data's stamp where it has one, whether it is sound,
/// and whether it is "active" (a velocity command that moves the UGV; a status that counts
/// processed messages up).
#[derive(Clone, Debug)]
pub struct Output {
    pub at: std::time::Instant,
    pub stamp_ns: Option<u64>,
    pub problem: Option<String>,
    pub active: bool,
}

/// The kinds of output the matrix reads, and how each is judged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OutKind {
    Odometry,
    Mask,
    Path,
    Pose,
    /// geometry_msgs/Twist: active when it drives (|linear.x| above 1 cm/s).
    Twist,
    /// /diagnostics of the node whose status name starts with the given prefix: active when
    /// its processed count went up.
    Diagnostics(&'static str),
}

pub type Outputs = std::sync::Arc<Mutex<Vec<Output>>>;

fn push(out: &Outputs, stamp_ns: Option<u64>, problem: Option<String>, active: bool) {
    out.lock().unwrap().push(Output { at: std::time::Instant::now(), stamp_ns, problem, active });
}

/// Subscribe `topic` as `kind`, every message judged into `out`.
pub fn watch(topic: &str, kind: OutKind, out: Outputs) -> anyhow::Result<rosrust::Subscriber> {
    let e = |e: rosrust::error::Error| anyhow::anyhow!("subscribing {topic}: {e}");
    Ok(match kind {
        OutKind::Odometry => rosrust::subscribe(topic, 100, move |m: Odometry| push(&out, Some(m.header.stamp.nanos() as u64), valid::odometry(&m).err(), true)).map_err(e)?,
        OutKind::Mask => rosrust::subscribe(topic, 100, move |m: Image| push(&out, Some(m.header.stamp.nanos() as u64), valid::image_size(&m).err(), true)).map_err(e)?,
        // a plan's stamp is that of the odometry it started from: judged by when it came
        OutKind::Path => rosrust::subscribe(topic, 100, move |m: Path| push(&out, None, valid::path(&m).err(), !m.poses.is_empty())).map_err(e)?,
        OutKind::Pose => rosrust::subscribe(topic, 100, move |m: PoseStamped| push(&out, Some(m.header.stamp.nanos() as u64), valid::pose(&m.pose).err(), true)).map_err(e)?,
        OutKind::Twist => rosrust::subscribe(topic, 100, move |m: Twist| {
            let active = m.linear.x.abs() > 0.01;
            push(&out, None, valid::twist(&m).err(), active)
        })
        .map_err(e)?,
        OutKind::Diagnostics(prefix) => {
            let last = Mutex::new(None::<u64>);
            rosrust::subscribe(topic, 100, move |m: snow_msgs::msg::diagnostic_msgs::DiagnosticArray| {
                let mut last = last.lock().unwrap();
                for s in m.status.iter().filter(|s| s.name.starts_with(prefix)) {
                    let n = s.values.iter().find(|kv| kv.key == snow_msgs::diagnostics::PROCESSED).and_then(|kv| kv.value.parse::<u64>().ok());
                    let active = matches!((*last, n), (Some(a), Some(b)) if b > a);
                    *last = n.or(*last);
                    push(&out, None, None, active);
                }
            })
            .map_err(e)?
        }
    })
}
