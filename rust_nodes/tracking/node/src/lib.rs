//! The message-level logic of tracker_node, testable without a master: pair RGB and depth by
//! stamp, check them against camera_info, look the camera up in TF (odom <- uav/camera_optical,
//! through the EKF's odom -> uav/base_link), detect, take the depth pose, feed the track filter,
//! and build /ugv/odometry, the TF odom -> ugv/base_link and the debug image.
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use snow_common::{PinholeCamera, RgbImage};
use snow_msgs::convert::{depth_from_msg, geom, rgb_from_msg, rgb_to_msg, ImageError};
use snow_msgs::msg::geometry_msgs::{Point, Pose, PoseWithCovariance, TransformStamped, Twist, TwistWithCovariance, Vector3 as V3};
use snow_msgs::grid::path_poses;
use snow_msgs::msg::nav_msgs::{Odometry, Path};
use snow_msgs::msg::sensor_msgs::{CameraInfo, Image};
use snow_msgs::msg::snow_nav_msgs::UgvFix;
use snow_msgs::msg::std_msgs::Header;
use snow_msgs::sync::{Pairer, StampCheck, StampError, StampGuard};
use snow_msgs::tf::{TfBuffer, TfError};
use snow_track::filter::{FixOutcome, Track, TrackConfig, TrackState};
use snow_track::pose::{PoseConfig, PoseError};
use snow_track::{best_detection, observe, Detection, Detector, Observation};
use std::fmt;
use std::time::Instant;

/// tracker_node's parameters (config/tracker.yaml documents them; a test keeps both equal).
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackerParams {
    /// ONNX model in YOLOv5's export layout; empty = models/ugv_yolov5n.onnx of this checkout.
    pub model: String,
    pub threads: i32,
    /// Detection confidence and NMS IoU (YOLOv5's defaults).
    pub conf: f64,
    pub iou: f64,
    pub odom_frame: String,
    pub base_link_frame: String,
    /// RGB and depth whose stamps differ by at most this pair up (s).
    pub sync_slop: f64,
    /// Rate of /ugv/odometry between camera frames (prediction), Hz.
    pub frequency: f64,
    pub debug_image: bool,
    /// The commanded direction of travel (`snow_track::travel`) is read off the `trajectory`
    /// topic within this distance (m) of the UGV's fix, from a trajectory stamped at most
    /// `travel_max_age_s` (s) before the frame; the track's filter turns a heading round that
    /// it and the motion contradict (`track.travel_flip_after`).
    pub travel_radius_m: f64,
    pub travel_max_age_s: f64,
    pub pose: PoseConfig,
    pub track: TrackConfig,
}

impl Default for TrackerParams {
    fn default() -> Self {
        TrackerParams {
            model: String::new(),
            threads: 2,
            conf: 0.25,
            iou: 0.45,
            odom_frame: "odom".into(),
            base_link_frame: "ugv/base_link".into(),
            sync_slop: 0.005,
            frequency: 10.0,
            debug_image: true,
            travel_radius_m: 1.5,
            travel_max_age_s: 1.0,
            pose: PoseConfig::default(),
            track: TrackConfig::default(),
        }
    }
}

#[derive(Debug, PartialEq)]
pub enum Drop {
    BadImage(&'static str, ImageError),
    /// RGB and depth (or camera_info) of different sizes.
    SizeMismatch(String),
    /// Not one usable return in the depth image (all NaN, infinite, negative or too far).
    NoValidDepth(String),
    NoCameraInfo,
    BadCameraInfo(String),
    /// A trajectory not taken (wrong frame, unsound pose): the last good one stays.
    BadTrajectory(String),
    /// Zero, late or repeated stamp.
    Stamp(StampError),
    Tf(TfError),
    Detector(String),
}

impl Drop {
    /// The kind of problem, for rate-limited logging (`snow_msgs::log`).
    pub fn kind(&self) -> &'static str {
        match self {
            Drop::BadImage("rgb", e) => ["tracker: rgb encoding", "tracker: rgb size", "tracker: rgb empty"][e.kind_index()],
            Drop::BadImage(_, e) => ["tracker: depth encoding", "tracker: depth size", "tracker: depth empty"][e.kind_index()],
            Drop::SizeMismatch(_) => "tracker: sizes differ",
            Drop::NoValidDepth(_) => "tracker: no valid depth",
            Drop::NoCameraInfo => "tracker: no camera_info",
            Drop::BadCameraInfo(_) => "tracker: camera_info",
            Drop::BadTrajectory(_) => "tracker: trajectory",
            Drop::Stamp(e) => e.kind(),
            Drop::Tf(_) => "tracker: tf",
            Drop::Detector(_) => "tracker: detector",
        }
    }
}

impl fmt::Display for Drop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Drop::BadImage(which, e) => write!(f, "dropping frame: {which} image: {e}"),
            Drop::SizeMismatch(s) => write!(f, "dropping frame: sizes differ: {s}"),
            Drop::NoValidDepth(s) => write!(f, "dropping frame: {s}"),
            Drop::NoCameraInfo => write!(f, "dropping frame: no camera_info yet"),
            Drop::BadCameraInfo(s) => write!(f, "ignoring camera_info: {s}"),
            Drop::BadTrajectory(s) => write!(f, "ignoring trajectory: {s}"),
            Drop::Stamp(e) => write!(f, "{e}"),
            Drop::Tf(e) => write!(f, "dropping frame: {e}"),
            Drop::Detector(e) => write!(f, "dropping frame: detector failed: {e}"),
        }
    }
}

/// What one frame gave.
#[derive(Debug)]
pub struct FrameResult {
    pub stamp_ns: u64,
    pub detection: Option<Detection>,
    pub observation: Option<Result<Observation, PoseError>>,
    pub fix: Option<FixOutcome>,
    /// What the filter was fed (with `fix`): /ugv/tracker/fix.
    pub fed: Option<Fed>,
    /// The track at the frame's stamp (None: no track, or lost).
    pub state: Option<TrackState>,
    pub rgb: RgbImage,
    /// The camera it was seen with: its pose in odom at the frame's stamp, its intrinsics.
    pub odom_from_optical: Isometry3<f64>,
    pub camera: PinholeCamera,
    pub ms: f64,
}

/// One measurement as the track's filter took it (`Track::fix_full`'s arguments), and the box's
/// confidence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fed {
    pub t: f64,
    pub position: Vector3<f64>,
    pub position_sigma: f64,
    pub axis: Option<f64>,
    pub front: Option<f64>,
    pub score: f64,
    /// The commanded direction of travel there (`Track::set_travel`): forward, backing up, or
    /// not known.
    pub travel: Option<bool>,
}

pub struct Tracker {
    pub params: TrackerParams,
    pub detector: Detector,
    pub tf: TfBuffer,
    pub track: Track,
    cam: Option<(PinholeCamera, String)>,
    pairs: Pairer,
    stamps: StampGuard,
    /// Ground height under the UGV at the last fix (odom z).
    ground_z: f64,
    /// The last trajectory sent to the UGV: its stamp (s) and poses in odom.
    trajectory: Option<(f64, Vec<[f64; 3]>)>,
}

fn stamp_ns(h: &Header) -> u64 {
    h.stamp.nanos() as u64
}

impl Tracker {
    pub fn new(detector: Detector, params: TrackerParams) -> Tracker {
        let mut detector = detector;
        detector.nms.conf = params.conf;
        detector.nms.iou = params.iou;
        Tracker { track: Track::new(params.track), pairs: Pairer::new(params.sync_slop), params, detector, tf: TfBuffer::new(), cam: None, stamps: StampGuard::default(), ground_z: 0.0, trajectory: None }
    }

    /// The node's clock (ns; `snow_msgs::sync::now_ns()`), for frames stamped far from it to be
    /// dropped; offline evaluations leave it at 0 (order checks only).
    pub fn set_clock(&mut self, now_ns: u64) {
        self.stamps.now_ns = now_ns;
    }

    pub fn on_camera_info(&mut self, m: &CameraInfo) -> Result<(), Drop> {
        snow_msgs::valid::camera_info(m).map_err(Drop::BadCameraInfo)?;
        let cam = snow_msgs::convert::camera_from_info(m).map_err(Drop::BadCameraInfo)?;
        self.cam = Some((cam, m.header.frame_id.clone()));
        Ok(())
    }

    /// The trajectory the UGV is sent (teb_node's /ugv/local_trajectory, in the odom frame; an
    /// empty one: nothing commanded).
    pub fn on_trajectory(&mut self, m: &Path) -> Result<(), Drop> {
        if m.header.frame_id != self.params.odom_frame {
            return Err(Drop::BadTrajectory(format!("in frame '{}', not '{}'", m.header.frame_id, self.params.odom_frame)));
        }
        snow_msgs::valid::path(m).map_err(Drop::BadTrajectory)?;
        let poses = path_poses(m).map_err(Drop::BadTrajectory)?;
        self.trajectory = Some((m.header.stamp.seconds(), poses));
        Ok(())
    }

    /// The commanded direction of travel at `at` (odom, m) for a frame at `t` (s), from the
    /// last trajectory if it is recent enough.
    fn travel_at(&self, t: f64, at: nalgebra::Vector2<f64>) -> Option<bool> {
        let (ts, poses) = self.trajectory.as_ref()?;
        let age = t - ts;
        if !(age >= -self.params.travel_max_age_s && age <= self.params.travel_max_age_s) {
            return None;
        }
        snow_track::travel::commanded_travel(poses, at, self.params.travel_radius_m)
    }

    /// Queue an image; returns the newest RGB-depth pair whose stamps match (older unmatched
    /// ones are discarded: only the newest frame is worth processing).
    pub fn push(&mut self, msg: Image, is_depth: bool) -> Option<(Image, Image)> {
        self.pairs.push(msg, is_depth)
    }

    pub fn process(&mut self, rgb_msg: &Image, depth_msg: &Image) -> Result<FrameResult, Drop> {
        let t0 = Instant::now();
        let ns = stamp_ns(&rgb_msg.header);
        match self.stamps.check(ns) {
            Err(e) => return Err(Drop::Stamp(e)),
            Ok(StampCheck::Restarted) => {
                // time restarted: forget the track and TF history
                self.track = Track::new(self.params.track);
                self.tf.clear_dynamic();
            }
            Ok(StampCheck::InOrder) => {}
        }
        let (cam, cam_frame) = self.cam.clone().ok_or(Drop::NoCameraInfo)?;
        let rgb = rgb_from_msg(rgb_msg).map_err(|e| Drop::BadImage("rgb", e))?;
        let depth = depth_from_msg(depth_msg).map_err(|e| Drop::BadImage("depth", e))?;
        if (rgb.width, rgb.height) != (depth.width, depth.height) || (rgb.width, rgb.height) != (cam.width, cam.height) {
            return Err(Drop::SizeMismatch(format!("rgb {}x{}, depth {}x{}, camera_info {}x{}", rgb.width, rgb.height, depth.width, depth.height, cam.width, cam.height)));
        }
        snow_msgs::valid::depth_returns(&depth.data).map_err(Drop::NoValidDepth)?;
        let odom_from_optical = self.camera_pose(&rgb_msg.header, &cam_frame)?;
        let dets = self.detector.detect(&rgb).map_err(Drop::Detector)?;
        self.stamps.accept(ns);
        let t = ns as f64 * 1e-9;
        let detection = best_detection(&dets);
        let observation = detection.map(|d| observe(&d, &depth, Some(&rgb), &cam, &odom_from_optical, &self.params.pose));
        let mut fed = None;
        let fix = match &observation {
            Some(Ok(o)) => {
                // a box cut by the image edge locates the vehicle less well
                let sigma = self.params.track.position_sigma * if o.image.touches_edge { 3.0 } else { 1.0 };
                let (yaw, full) = if o.image.touches_edge { (None, None) } else { (o.ground.yaw_mod_pi, o.ground.yaw) };
                let travel = self.travel_at(t, o.ground.position.xy());
                fed = Some(Fed { t, position: o.ground.position, position_sigma: sigma, axis: yaw, front: full, score: o.det.score as f64, travel });
                self.track.set_travel(t, travel);
                let f = self.track.fix_full(t, o.ground.position.xy(), yaw, full, sigma);
                if matches!(f, FixOutcome::Accepted | FixOutcome::Started) {
                    self.ground_z = o.ground.position.z;
                }
                Some(f)
            }
            _ => None,
        };
        let state = self.track.state_at(t);
        Ok(FrameResult { stamp_ns: ns, detection, observation, fix, fed, state, rgb, odom_from_optical, camera: cam, ms: t0.elapsed().as_secs_f64() * 1e3 })
    }

    /// The camera's pose in odom at a frame's stamp (its frame_id, or camera_info's when empty).
    fn camera_pose(&self, h: &Header, cam_frame: &str) -> Result<Isometry3<f64>, Drop> {
        let frame = if h.frame_id.is_empty() { cam_frame } else { h.frame_id.as_str() };
        self.tf.lookup(&self.params.odom_frame, frame, stamp_ns(h)).map_err(Drop::Tf)
    }

    /// Whether TF can place a frame stamped `h` yet (the EKF's transform may come a little after
    /// the image); false also before camera_info.
    pub fn camera_pose_ready(&self, h: &Header) -> bool {
        self.cam.as_ref().is_some_and(|(_, f)| self.camera_pose(h, f).is_ok())
    }

    /// The track predicted to `t_ns` (for the output timer); None when lost.
    pub fn predict(&self, t_ns: u64) -> Option<TrackState> {
        self.track.state_at(t_ns as f64 * 1e-9)
    }

    pub fn odometry(&self, s: &TrackState, stamp: rosrust::Time) -> Odometry {
        let yaw = s.yaw.or(self.track.pending_axis()).unwrap_or(0.0);
        let q = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw);
        let mut pc = [0.0; 36];
        pc[0] = s.position_cov[(0, 0)];
        pc[1] = s.position_cov[(0, 1)];
        pc[6] = s.position_cov[(1, 0)];
        pc[7] = s.position_cov[(1, 1)];
        pc[14] = 0.1; // z: the ground under it, not tracked
        pc[21] = 1e3; // roll, pitch: not observed
        pc[28] = 1e3;
        pc[35] = s.yaw_var;
        // twist in the child frame (REP-105): velocity rotated into the UGV's heading
        let v_body = q.inverse() * Vector3::new(s.velocity.x, s.velocity.y, 0.0);
        let mut tc = [0.0; 36];
        tc[0] = 0.05;
        tc[7] = 0.05;
        tc[35] = 0.05;
        Odometry {
            header: Header { seq: 0, stamp, frame_id: self.params.odom_frame.clone() },
            child_frame_id: self.params.base_link_frame.clone(),
            pose: PoseWithCovariance { pose: Pose { position: geom::point(&Vector3::new(s.position.x, s.position.y, self.ground_z())), orientation: geom::quat(&q) }, covariance: pc },
            twist: TwistWithCovariance { twist: Twist { linear: geom::vec3(&v_body), angular: V3 { x: 0.0, y: 0.0, z: s.yaw_rate } }, covariance: tc },
        }
    }

    fn ground_z(&self) -> f64 {
        self.ground_z
    }

    /// The TF odom -> ugv/base_link of an odometry message.
    pub fn transform(&self, odom: &Odometry) -> TransformStamped {
        let (p, q) = (&odom.pose.pose.position, &odom.pose.pose.orientation);
        let m = Isometry3::from_parts(nalgebra::Translation3::new(p.x, p.y, p.z), UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)));
        snow_msgs::tf::transform_msg(&odom.header.frame_id, &odom.child_frame_id, odom.header.stamp.nanos() as u64, &m)
    }
}

/// The debug image: the detection box (green: tracked, yellow: heading not resolved yet, red:
/// the box gave no pose) and the heading as a line from the box centre.
/// /ugv/tracker/fix for a frame whose measurement went to the filter (None otherwise), in the
/// odom frame, stamped as the frame. Non-finite angles (none reach the filter) go out as absent.
pub fn fix_message(r: &FrameResult, stamp: rosrust::Time, odom_frame: &str) -> Option<UgvFix> {
    let (fed, outcome) = (r.fed?, r.fix.as_ref()?);
    let axis = fed.axis.filter(|a| a.is_finite());
    let front = fed.front.filter(|a| a.is_finite());
    Some(UgvFix {
        header: Header { seq: 0, stamp, frame_id: odom_frame.into() },
        position: Point { x: fed.position.x, y: fed.position.y, z: fed.position.z },
        position_sigma: fed.position_sigma,
        has_axis: axis.is_some(),
        axis: axis.unwrap_or(0.0),
        has_front: front.is_some(),
        front: front.unwrap_or(0.0),
        score: fed.score as f32,
        outcome: outcome.name().into(),
    })
}

pub fn debug_image(r: &FrameResult, header: Header) -> Image {
    let mut img = r.rgb.clone();
    if let Some(d) = &r.detection {
        let ok = matches!(r.observation, Some(Ok(_)));
        let colour = match (ok, r.state.and_then(|s| s.yaw)) {
            (false, _) => [255, 0, 0],
            (true, None) => [255, 220, 0],
            (true, Some(_)) => [0, 230, 0],
        };
        img.rect(d.x0.floor() as i64, d.y0.floor() as i64, d.x1.ceil() as i64 - 1, d.y1.ceil() as i64 - 1, colour);
        if let Some(s) = r.state {
            let (m, cam) = (&r.odom_from_optical, &r.camera);
            if let Some(yaw) = s.yaw {
                // heading: project a point 2 m ahead of the tracked position
                let inv = m.inverse();
                let a = inv * nalgebra::Point3::new(s.position.x, s.position.y, 0.5);
                let b = inv * nalgebra::Point3::new(s.position.x + 2.0 * yaw.cos(), s.position.y + 2.0 * yaw.sin(), 0.5);
                if let (Some(pa), Some(pb)) = (cam.project(&a), cam.project(&b)) {
                    img.line(pa, pb, [0, 120, 255]);
                }
            }
        }
    }
    rgb_to_msg(&img, header)
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_msgs::convert::{camera_info, depth_to_msg};
    use snow_msgs::tf::transform_msg;

    fn header(ns: u64) -> Header {
        Header { seq: 0, stamp: rosrust::Time { sec: (ns / 1_000_000_000) as u32, nsec: (ns % 1_000_000_000) as u32 }, frame_id: "uav/camera_optical".into() }
    }

    fn tracker() -> Tracker {
        let det = Detector::load(&snow_track::yolo::default_model(), 1).unwrap();
        Tracker::new(det, TrackerParams::default())
    }

    fn frame(ns: u64, w: u32, h: u32) -> (Image, Image) {
        let rgb = RgbImage { width: w, height: h, data: vec![235; (w * h * 3) as usize] };
        let depth = snow_common::DepthImage { width: w, height: h, data: vec![25.0; (w * h) as usize] };
        (rgb_to_msg(&rgb, header(ns)), depth_to_msg(&depth, header(ns)))
    }

    fn with_camera_and_tf(t: &mut Tracker) {
        let cam = PinholeCamera::from_hfov(32, 24, 70.0);
        t.on_camera_info(&camera_info(&cam, header(1))).unwrap();
        let down = Isometry3::from_parts(nalgebra::Translation3::new(0.0, 0.0, 25.0), UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0));
        t.tf.add(&transform_msg("uav/base_link", "uav/camera_optical", 0, &Isometry3::identity()), true).unwrap();
        for k in 0..=40 {
            t.tf.add(&transform_msg("odom", "uav/base_link", k * 250_000_000, &down), false).unwrap();
        }
    }

    #[test]
    fn rgb_and_depth_pair_by_stamp_newest_first() {
        let mut t = tracker();
        let (r1, d1) = frame(1_000_000_000, 32, 24);
        let (r2, d2) = frame(1_100_000_000, 32, 24);
        assert!(t.push(r1, false).is_none());
        assert!(t.push(r2, false).is_none());
        // depth of the first frame: that pair comes out
        let (r, d) = t.push(d1, true).unwrap();
        assert_eq!((r.header.stamp, d.header.stamp), (header(1_000_000_000).stamp, header(1_000_000_000).stamp));
        let (r, _) = t.push(d2, true).unwrap();
        assert_eq!(r.header.stamp, header(1_100_000_000).stamp);
        // a depth image 3 ms off still pairs (sync_slop 5 ms), 20 ms off does not
        let (r3, _) = frame(2_000_000_000, 32, 24);
        let (_, d3) = frame(2_003_000_000, 32, 24);
        assert!(t.push(r3, false).is_none());
        assert!(t.push(d3, true).is_some());
        let (r4, _) = frame(3_000_000_000, 32, 24);
        let (_, d4) = frame(3_020_000_000, 32, 24);
        t.push(r4, false);
        assert!(t.push(d4, true).is_none());
    }

    #[test]
    fn bad_frames_are_dropped_with_the_reason_and_the_tracker_keeps_working() {
        let mut t = tracker();
        let (r, d) = frame(1_000_000_000, 32, 24);
        assert_eq!(t.process(&r, &d).unwrap_err(), Drop::NoCameraInfo);
        let mut info = camera_info(&PinholeCamera::from_hfov(32, 24, 70.0), header(1));
        info.K = [0.0; 9];
        assert!(matches!(t.on_camera_info(&info), Err(Drop::BadCameraInfo(_))));
        with_camera_and_tf(&mut t);
        // wrong depth encoding, wrong sizes, zero stamp
        let mut bad = d.clone();
        bad.encoding = "mono16".into();
        assert!(matches!(t.process(&r, &bad), Err(Drop::BadImage("depth", ImageError::Encoding { .. }))));
        let mut short = r.clone();
        short.data.truncate(10);
        assert!(matches!(t.process(&short, &d), Err(Drop::BadImage("rgb", _))));
        let (r_big, d_big) = frame(1_000_000_000, 64, 48);
        assert!(matches!(t.process(&r_big, &d_big), Err(Drop::SizeMismatch(_))));
        let (r0, d0) = frame(0, 32, 24);
        assert_eq!(t.process(&r0, &d0).unwrap_err(), Drop::Stamp(StampError::Zero));
        // TF: far outside the EKF's history
        let (r_late, d_late) = frame(60_000_000_000, 32, 24);
        assert!(matches!(t.process(&r_late, &d_late), Err(Drop::Tf(_))));
        // a good frame (snow only: nothing detected), then one older: out of order
        let res = t.process(&r, &d).unwrap();
        assert!(res.detection.is_none() && res.state.is_none());
        let (r_old, d_old) = frame(900_000_000, 32, 24);
        assert!(matches!(t.process(&r_old, &d_old), Err(Drop::Stamp(StampError::OutOfOrder { .. }))));
        let (r_next, d_next) = frame(1_500_000_000, 32, 24);
        assert!(t.process(&r_next, &d_next).is_ok());
    }

    #[test]
    fn a_jump_back_restarts_the_tracker() {
        let mut t = tracker();
        with_camera_and_tf(&mut t);
        let (r, d) = frame(9_000_000_000, 32, 24);
        assert!(t.process(&r, &d).is_ok());
        // a bag played again: 8 s back; the TF history is gone with the restart
        let (r0, d0) = frame(1_000_000_000, 32, 24);
        assert!(matches!(t.process(&r0, &d0), Err(Drop::Tf(_))));
        with_camera_and_tf(&mut t);
        assert!(t.process(&r0, &d0).is_ok());
    }

    #[test]
    fn what_the_filter_was_fed_goes_out_as_a_fix_message() {
        let mut t = tracker();
        with_camera_and_tf(&mut t);
        // snow only: no box, nothing fed, no message
        let (r, d) = frame(1_000_000_000, 32, 24);
        let mut res = t.process(&r, &d).unwrap();
        assert!(res.fed.is_none() && fix_message(&res, r.header.stamp, "odom").is_none());
        // a fed measurement: its values and the filter's answer; a non-finite angle goes out
        // as absent (the filter ignores it too)
        res.fed = Some(Fed { t: 1.0, position: Vector3::new(3.0, -4.0, 0.5), position_sigma: 0.45, axis: Some(0.3), front: Some(f64::NAN), score: 0.8, travel: None });
        res.fix = Some(FixOutcome::Gated(7.5));
        let m = fix_message(&res, r.header.stamp, "odom").unwrap();
        assert_eq!((m.header.frame_id.as_str(), m.header.stamp), ("odom", r.header.stamp));
        assert_eq!((m.position.x, m.position.y, m.position.z, m.position_sigma), (3.0, -4.0, 0.5, 0.45));
        assert_eq!((m.has_axis, m.axis, m.has_front, m.outcome.as_str()), (true, 0.3, false, "gated"));
        assert!((m.score - 0.8).abs() < 1e-6);
        res.fed = Some(Fed { axis: None, front: Some(-2.0), ..res.fed.unwrap() });
        let m = fix_message(&res, r.header.stamp, "odom").unwrap();
        assert_eq!((m.has_axis, m.has_front, m.front), (false, true, -2.0));
    }

    #[test]
    fn the_commanded_direction_comes_from_a_recent_sound_trajectory_in_odom() {
        let mut t = tracker();
        let at = nalgebra::Vector2::new(2.0, 0.1);
        assert_eq!(t.travel_at(10.0, at), None, "no trajectory yet");
        // forward along +x, stamped at 10 s
        let poses: Vec<[f64; 3]> = (0..20).map(|i| [0.25 * i as f64, 0.0, 0.0]).collect();
        let mut h = header(10_000_000_000);
        h.frame_id = "odom".into();
        let path = snow_msgs::grid::path_msg(&poses, h.clone());
        t.on_trajectory(&path).unwrap();
        assert_eq!(t.travel_at(10.5, at), Some(true));
        assert_eq!(t.travel_at(11.5, at), None, "older than travel_max_age_s");
        assert_eq!(t.travel_at(10.5, nalgebra::Vector2::new(2.0, 3.0)), None, "off the trajectory");
        // backing up (the same poses, the order reversed)
        let back: Vec<[f64; 3]> = poses.iter().rev().copied().collect();
        t.on_trajectory(&snow_msgs::grid::path_msg(&back, h.clone())).unwrap();
        assert_eq!(t.travel_at(10.5, at), Some(false));
        // a wrong frame or an unsound pose is not taken; the last good one stays
        let mut wrong = snow_msgs::grid::path_msg(&poses, h.clone());
        wrong.header.frame_id = "map".into();
        assert!(matches!(t.on_trajectory(&wrong), Err(Drop::BadTrajectory(_))));
        let mut nan = snow_msgs::grid::path_msg(&poses, h.clone());
        nan.poses[3].pose.position.x = f64::NAN;
        let e = t.on_trajectory(&nan).unwrap_err();
        assert_eq!(e.kind(), "tracker: trajectory");
        assert!(e.to_string().starts_with("ignoring trajectory"), "{e}");
        assert_eq!(t.travel_at(10.5, at), Some(false), "kept");
        // an empty one: nothing commanded
        t.on_trajectory(&snow_msgs::grid::path_msg(&[], h)).unwrap();
        assert_eq!(t.travel_at(10.5, at), None);
    }

    #[test]
    fn config_file_documents_the_defaults() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../config/tracker.yaml");
        snow_common::config::check_documents_defaults::<TrackerParams>(std::path::Path::new(path), "the defaults of TrackerParams in rust_nodes/tracking/node/src/lib.rs").unwrap();
    }
}
