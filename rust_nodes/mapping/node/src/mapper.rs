//! mapper_node's logic: depth + road mask paired by stamp, the camera pose from TF, the tracked
//! UGV left out of the map; the grids and change lists as messages; the labelled OctoMap cloud.
use snow_common::PinholeCamera;
use snow_map::mapper::{semantic, FrameStats};
use snow_map::{Mapper, NodeConfig};
use snow_msgs::convert::{depth_from_msg, mono_from_msg, ImageError};
use snow_msgs::grid::{map_update, occupancy_grid};
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry};
use snow_msgs::msg::sensor_msgs::{CameraInfo, Image, PointCloud2, PointField};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_msgs::msg::std_msgs::Header;
use snow_msgs::sync::{Pairer, StampCheck, StampError, StampGuard};
use snow_msgs::tf::{TfBuffer, TfError};
use std::fmt;

#[derive(Debug, PartialEq)]
pub enum Drop {
    BadImage(&'static str, ImageError),
    NoCameraInfo,
    BadCameraInfo(String),
    Stamp(StampError),
    Tf(TfError),
    /// Not one usable return in the depth image (all NaN, infinite, negative or too far).
    NoValidDepth(String),
    /// Sizes that do not match, non-finite poses (the mapper's own checks).
    Frame(String),
}

impl Drop {
    /// The kind of problem, for rate-limited logging (`snow_msgs::log`).
    pub fn kind(&self) -> &'static str {
        match self {
            Drop::BadImage("depth", e) => ["mapper: depth encoding", "mapper: depth size", "mapper: depth empty"][e.kind_index()],
            Drop::BadImage(_, e) => ["mapper: mask encoding", "mapper: mask size", "mapper: mask empty"][e.kind_index()],
            Drop::NoCameraInfo => "mapper: no camera_info",
            Drop::BadCameraInfo(_) => "mapper: camera_info",
            Drop::Stamp(e) => e.kind(),
            Drop::Tf(_) => "mapper: tf",
            Drop::NoValidDepth(_) => "mapper: no valid depth",
            Drop::Frame(_) => "mapper: frame",
        }
    }
}

impl fmt::Display for Drop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Drop::BadImage(which, e) => write!(f, "dropping frame: {which} image: {e}"),
            Drop::NoCameraInfo => write!(f, "dropping frame: no camera_info yet"),
            Drop::BadCameraInfo(s) => write!(f, "ignoring camera_info: {s}"),
            Drop::Stamp(e) => write!(f, "{e}"),
            Drop::Tf(e) => write!(f, "dropping frame: {e}"),
            Drop::NoValidDepth(s) => write!(f, "dropping frame: {s}"),
            Drop::Frame(s) => write!(f, "dropping frame: {s}"),
        }
    }
}

pub struct MapperNode {
    pub cfg: NodeConfig,
    pub mapper: Mapper,
    pub tf: TfBuffer,
    pub odom_frame: String,
    cam: Option<(PinholeCamera, String)>,
    pairs: Pairer,
    stamps: StampGuard,
    ugv_input: snow_msgs::valid::OdometryInput,
    /// Last UGV track: (x, y, stamp ns).
    ugv: Option<(f64, f64, u64)>,
    /// The last frame integrated had the UGV's disc left out.
    excluding: bool,
    /// Cells forgotten round the UGV when its track (re)started (`ugv_forget_on_track`), in all.
    pub forgotten: usize,
    /// ...and the raised cells right round the tracked UGV (`ugv_forget_body_m`), in all.
    pub forgotten_body: usize,
    /// Stamp of the newest frame in the map.
    pub last_stamp: rosrust::Time,
}

impl MapperNode {
    pub fn new(cfg: NodeConfig) -> Result<MapperNode, String> {
        let odom_frame = cfg.node.odom_frame.clone();
        let ugv_input = snow_msgs::valid::OdometryInput::new(&odom_frame);
        Ok(MapperNode {
            mapper: Mapper::new(cfg.mapper.clone())?,
            pairs: Pairer::new(cfg.node.sync_slop_s),
            cfg,
            tf: TfBuffer::new(),
            odom_frame,
            cam: None,
            stamps: StampGuard::default(),
            ugv_input,
            ugv: None,
            excluding: false,
            forgotten: 0,
            forgotten_body: 0,
            last_stamp: rosrust::Time::default(),
        })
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

    /// The tracked UGV, whose returns are left out of the map (a moving vehicle is not terrain).
    pub fn on_ugv(&mut self, m: &Odometry) -> Result<(), String> {
        self.ugv_input.check(m, self.stamps.now_ns).map_err(|e| format!("UGV {e}"))?;
        let p = &m.pose.pose.position;
        self.ugv = Some((p.x, p.y, m.header.stamp.nanos() as u64));
        Ok(())
    }

    /// Queue a depth image (`is_mask = false`) or a road mask; the newest matching pair.
    pub fn push(&mut self, msg: Image, is_mask: bool) -> Option<(Image, Image)> {
        self.pairs.push(msg, is_mask)
    }

    /// Integrate one frame (the mask may be left out: occupancy and height only).
    pub fn process(&mut self, depth_msg: &Image, mask_msg: Option<&Image>) -> Result<FrameStats, Drop> {
        let ns = depth_msg.header.stamp.nanos() as u64;
        match self.stamps.check(ns).map_err(Drop::Stamp)? {
            StampCheck::Restarted => {
                // a bag played again: the map stays (same odom), the TF history goes
                self.tf.clear_dynamic();
                self.ugv = None;
            }
            StampCheck::InOrder => {}
        }
        let (cam, cam_frame) = self.cam.clone().ok_or(Drop::NoCameraInfo)?;
        let depth = depth_from_msg(depth_msg).map_err(|e| Drop::BadImage("depth", e))?;
        snow_msgs::valid::depth_returns(&depth.data).map_err(Drop::NoValidDepth)?;
        let mask = match mask_msg {
            Some(m) => Some(mono_from_msg(m).map_err(|e| Drop::BadImage("mask", e))?),
            None => None,
        };
        let frame = if depth_msg.header.frame_id.is_empty() { cam_frame.as_str() } else { depth_msg.header.frame_id.as_str() };
        let pose = self.tf.lookup(&self.odom_frame, frame, ns).map_err(Drop::Tf)?;
        let n = &self.cfg.node;
        let exclude: Vec<(f64, f64, f64)> = match self.ugv {
            Some((x, y, t)) if n.ugv_exclusion_radius_m > 0.0 && (ns as f64 - t as f64).abs() * 1e-9 <= n.ugv_track_timeout_s => vec![(x, y, n.ugv_exclusion_radius_m)],
            _ => vec![],
        };
        if n.ugv_forget_on_track && !self.excluding {
            // the track (re)starts: what was mapped round it meanwhile is likely its body
            for &(x, y, r) in &exclude {
                self.forgotten += self.mapper.forget_raised(x, y, r);
            }
        }
        if n.ugv_forget_body_m > 0.0 {
            // tracked: nothing but its body stands right round it (mapped by a frame whose
            // track was off, the disc would keep it from being seen again)
            let top = self.mapper.cfg.obstacle_height_m;
            for &(x, y, _) in &exclude {
                self.forgotten_body += self.mapper.forget_raised_under(x, y, n.ugv_forget_body_m, top);
            }
        }
        let st = self.mapper.integrate(&depth, mask.as_ref(), &cam, &pose, ns as f64 * 1e-9, &exclude).map_err(Drop::Frame)?;
        self.excluding = !exclude.is_empty();
        self.stamps.accept(ns);
        self.last_stamp = depth_msg.header.stamp;
        Ok(st)
    }

    /// Whether the camera's pose at this stamp can be looked up yet.
    pub fn camera_pose_ready(&self, h: &Header) -> bool {
        let Some((_, f)) = &self.cam else { return true };
        let frame = if h.frame_id.is_empty() { f.as_str() } else { h.frame_id.as_str() };
        !matches!(self.tf.lookup(&self.odom_frame, frame, h.stamp.nanos() as u64), Err(TfError::Extrapolation { .. }))
    }

    fn header(&self) -> Header {
        Header { seq: 0, stamp: self.last_stamp, frame_id: self.odom_frame.clone() }
    }

    /// Recompute the grids where frames landed; the change list as /map/updates (None: nothing
    /// changed).
    pub fn update(&mut self) -> Option<MapUpdate> {
        let changed = self.mapper.update_products();
        if changed.is_empty() {
            return None;
        }
        let m = &self.mapper;
        Some(map_update(&m.grid, &changed, &m.semantic, &m.cost, m.revision, self.header()))
    }

    pub fn semantic_grid(&self) -> OccupancyGrid {
        occupancy_grid(&self.mapper.grid, &self.mapper.semantic, self.header())
    }
    pub fn costmap(&self) -> OccupancyGrid {
        occupancy_grid(&self.mapper.grid, &self.mapper.cost, self.header())
    }

    /// The occupied voxels with their labels' colours (PointCloud2: x, y, z, rgb as float32),
    /// the tree brought up to date first.
    pub fn cloud(&mut self) -> PointCloud2 {
        self.mapper.finish_tree();
        let vox = self.mapper.labelled_voxels();
        let mut data = Vec::with_capacity(vox.len() * 16);
        for (p, s) in &vox {
            let c = semantic::colour(*s);
            let rgb = f32::from_bits(((c[0] as u32) << 16) | ((c[1] as u32) << 8) | c[2] as u32);
            for v in [p[0] as f32, p[1] as f32, p[2] as f32, rgb] {
                data.extend_from_slice(&v.to_le_bytes());
            }
        }
        let field = |name: &str, offset: u32| PointField { name: name.into(), offset, datatype: PointField::FLOAT32, count: 1 };
        PointCloud2 {
            header: self.header(),
            height: 1,
            width: vox.len() as u32,
            fields: vec![field("x", 0), field("y", 4), field("z", 8), field("rgb", 12)],
            is_bigendian: false,
            point_step: 16,
            row_step: 16 * vox.len() as u32,
            data,
            is_dense: true,
        }
    }

    /// Write the OctoMap (.bt).
    pub fn save(&mut self, path: &std::path::Path) -> Result<(), String> {
        self.mapper.finish_tree();
        self.mapper.tree.write_bt(path)
    }

    /// Bound the tree's memory: prune it (every few hundred frames; pruning drops the leaf cache).
    pub fn maintain(&mut self) {
        self.mapper.finish_tree();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_common::{frames, DepthImage, MonoImage};
    use snow_map::mapper::{nadir_camera, synthetic_depth};
    use snow_msgs::convert::{camera_info, depth_to_msg, mono_to_msg};
    use snow_msgs::tf::transform_msg;

    fn cfg() -> NodeConfig {
        let mut c = NodeConfig::default();
        c.mapper.grid_half_m = 30.0;
        c
    }
    fn hdr(ns: u64, frame: &str) -> Header {
        Header { seq: 0, stamp: rosrust::Time::from_nanos(ns as i64), frame_id: frame.into() }
    }
    fn setup() -> (MapperNode, PinholeCamera, DepthImage) {
        let mut n = MapperNode::new(cfg()).unwrap();
        let cam = PinholeCamera::from_hfov(320, 240, 70.0);
        n.on_camera_info(&camera_info(&cam, hdr(0, frames::UAV_CAMERA_OPTICAL))).unwrap();
        let pose = nadir_camera(0.0, 0.0, 25.0);
        n.tf.add(&transform_msg("odom", frames::UAV_CAMERA_OPTICAL, 0, &pose), true).unwrap();
        let d = synthetic_depth(&cam, 25.0, Some((4.0, 3.0, 2.0, 1.0)), &pose);
        (n, cam, d)
    }

    #[test]
    fn frames_make_grids_updates_and_a_cloud() {
        let (mut n, _cam, d) = setup();
        let mask = MonoImage { width: 320, height: 240, data: vec![255; 320 * 240] };
        for i in 1..4u64 {
            let dm = depth_to_msg(&d, hdr(i * 100_000_000, frames::UAV_CAMERA_OPTICAL));
            let mm = mono_to_msg(&mask, hdr(i * 100_000_000, frames::UAV_CAMERA_OPTICAL));
            assert!(n.push(dm, false).is_none());
            let (a, b) = n.push(mm, true).unwrap();
            n.process(&a, Some(&b)).unwrap();
        }
        let u = n.update().unwrap();
        assert_eq!(u.revision, 1);
        assert!(u.cells.len() > 1000 && u.cells.len() == u.semantic.len() && u.cells.len() == u.cost.len());
        let g = n.semantic_grid();
        let k = n.mapper.grid.index(-5.0, -5.0).unwrap();
        assert_eq!(g.data[k], semantic::ROAD);
        assert_eq!(g.header.frame_id, "odom");
        assert_eq!(n.costmap().data[n.mapper.grid.index(4.0, 3.0).unwrap()], 100);
        assert!(n.update().is_none(), "nothing new");
        let c = n.cloud();
        assert!(c.width > 1000);
        assert_eq!(c.data.len(), c.width as usize * 16);
        let dir = std::env::temp_dir().join(format!("mapper_node_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        n.save(&dir.join("m.bt")).unwrap();
        assert!(snow_map::octree::OcTree::read_bt(&dir.join("m.bt")).unwrap().leaf_count() > 100);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_input_is_dropped_with_its_reason() {
        let (mut n, _cam, d) = setup();
        let ok = depth_to_msg(&d, hdr(1_000_000_000, frames::UAV_CAMERA_OPTICAL));
        // zero stamp
        let z = depth_to_msg(&d, hdr(0, frames::UAV_CAMERA_OPTICAL));
        assert_eq!(n.process(&z, None).unwrap_err(), Drop::Stamp(StampError::Zero));
        // wrong encoding, truncated data
        let mut enc = ok.clone();
        enc.encoding = "rgb8".into();
        assert!(matches!(n.process(&enc, None), Err(Drop::BadImage("depth", _))));
        let mut short = ok.clone();
        short.data.truncate(100);
        assert!(matches!(n.process(&short, None), Err(Drop::BadImage("depth", _))));
        // an empty image
        let mut empty = ok.clone();
        empty.width = 0;
        empty.height = 0;
        empty.step = 0;
        empty.data.clear();
        assert!(matches!(n.process(&empty, None), Err(Drop::BadImage("depth", _))));
        // mask of the wrong encoding or size
        let mut m = mono_to_msg(&MonoImage::new(320, 240), hdr(1_000_000_000, frames::UAV_CAMERA_OPTICAL));
        m.encoding = "rgb8".into();
        assert!(matches!(n.process(&ok, Some(&m)), Err(Drop::BadImage("mask", _))));
        let small = mono_to_msg(&MonoImage::new(100, 80), hdr(1_000_000_000, frames::UAV_CAMERA_OPTICAL));
        assert!(matches!(n.process(&ok, Some(&small)), Err(Drop::Frame(_))));
        // unknown frame: TF error
        let other = depth_to_msg(&d, hdr(1_000_000_000, "elsewhere"));
        assert!(matches!(n.process(&other, None), Err(Drop::Tf(_))));
        // NaN depth everywhere: no valid return, dropped
        let nan = DepthImage { data: vec![f32::NAN; 320 * 240], ..d.clone() };
        assert!(matches!(n.process(&depth_to_msg(&nan, hdr(1_000_000_000, frames::UAV_CAMERA_OPTICAL)), None), Err(Drop::NoValidDepth(_))));
        // a repeated or older stamp: out of order; far older: a restart, accepted
        n.process(&ok, None).unwrap();
        assert!(matches!(n.process(&ok, None), Err(Drop::Stamp(StampError::OutOfOrder { .. }))));
        n.process(&depth_to_msg(&d, hdr(5_000_000_000, frames::UAV_CAMERA_OPTICAL)), None).unwrap();
        n.process(&depth_to_msg(&d, hdr(1_500_000_000, frames::UAV_CAMERA_OPTICAL)), None).unwrap();
        // camera_info that is not a camera
        let mut ci = camera_info(&PinholeCamera::from_hfov(320, 240, 70.0), hdr(0, "x"));
        ci.K[0] = f64::NAN;
        assert!(matches!(n.on_camera_info(&ci), Err(Drop::BadCameraInfo(_))));
        // UGV odometry: NaN or another frame is ignored
        let mut o = Odometry::default();
        o.header.frame_id = "odom".into();
        o.pose.pose.position.x = f64::NAN;
        assert!(n.on_ugv(&o).is_err());
        o.pose.pose.position.x = 1.0;
        o.header.frame_id = "map".into();
        assert!(n.on_ugv(&o).is_err());
    }

    #[test]
    fn no_camera_info_no_frame() {
        let mut n = MapperNode::new(cfg()).unwrap();
        let cam = PinholeCamera::from_hfov(320, 240, 70.0);
        let d = synthetic_depth(&cam, 25.0, None, &nadir_camera(0.0, 0.0, 25.0));
        assert_eq!(n.process(&depth_to_msg(&d, hdr(1, "c")), None).unwrap_err(), Drop::NoCameraInfo);
    }

    #[test]
    fn the_tracked_ugv_is_left_out() {
        let (mut n, _cam, _) = setup();
        let cam = PinholeCamera::from_hfov(320, 240, 70.0);
        // a 1 m box where the UGV is
        let d = synthetic_depth(&cam, 25.0, Some((2.0, 2.0, 1.0, 1.0)), &nadir_camera(0.0, 0.0, 25.0));
        let mut o = Odometry::default();
        o.pose.pose.orientation.w = 1.0;
        o.header = hdr(1_000_000_000, "odom");
        o.pose.pose.position.x = 2.0;
        o.pose.pose.position.y = 2.0;
        n.on_ugv(&o).unwrap();
        for i in 0..3u64 {
            n.process(&depth_to_msg(&d, hdr(1_000_000_000 + i * 100_000_000, frames::UAV_CAMERA_OPTICAL)), None).unwrap();
        }
        n.update();
        let k = n.mapper.grid.index(2.0, 2.0).unwrap();
        assert_eq!(n.mapper.semantic[k], semantic::UNEXPLORED, "no returns kept under the UGV");
        assert_ne!(n.mapper.cost[k], 100);
    }

    #[test]
    fn the_ugvs_body_mapped_while_untracked_is_forgotten_when_its_track_starts_and_restarts() {
        // the body mapped while the track was lost became a lethal ring that the exclusion disc then kept from ever being seen again
        let run = |forget: bool| {
            let mut c = cfg();
            c.node.ugv_forget_on_track = forget;
            c.node.ugv_forget_body_m = 0.0;
            let mut n = MapperNode::new(c).unwrap();
            let cam = PinholeCamera::from_hfov(320, 240, 70.0);
            n.on_camera_info(&camera_info(&cam, hdr(0, frames::UAV_CAMERA_OPTICAL))).unwrap();
            let pose = nadir_camera(0.0, 0.0, 25.0);
            n.tf.add(&transform_msg("odom", frames::UAV_CAMERA_OPTICAL, 0, &pose), true).unwrap();
            let d = synthetic_depth(&cam, 25.0, Some((2.0, 2.0, 0.8, 1.0)), &pose);
            let k = n.mapper.grid.index(2.0, 2.0).unwrap();
            let frame = |n: &mut MapperNode, s: f64| {
                n.process(&depth_to_msg(&d, hdr((s * 1e9) as u64, frames::UAV_CAMERA_OPTICAL)), None).unwrap();
                n.update();
            };
            let track = |n: &mut MapperNode, s: f64| {
                let mut o = Odometry::default();
                o.pose.pose.orientation.w = 1.0;
                o.header = hdr((s * 1e9) as u64, "odom");
                o.pose.pose.position.x = 2.0;
                o.pose.pose.position.y = 2.0;
                n.on_ugv(&o).unwrap();
            };
            // before the first track: mapped
            for i in 1..5 {
                frame(&mut n, i as f64 * 0.2);
            }
            assert_eq!(n.mapper.cost[k], 100, "untracked, the body is mapped");
            // the track starts
            let mut out = vec![];
            for i in 5..10 {
                track(&mut n, i as f64 * 0.2);
                frame(&mut n, i as f64 * 0.2);
            }
            out.push(n.mapper.cost[k]);
            // lost for 3 s (the UAV still sees it), then back
            for i in 10..25 {
                frame(&mut n, i as f64 * 0.2);
            }
            assert_eq!(n.mapper.cost[k], 100, "lost, it is mapped again");
            for i in 25..30 {
                track(&mut n, i as f64 * 0.2);
                frame(&mut n, i as f64 * 0.2);
            }
            out.push(n.mapper.cost[k]);
            (out, n.forgotten)
        };
        let (cost, forgotten) = run(true);
        assert_eq!(cost, vec![-1, -1], "forgotten when the track starts and when it is back");
        assert!(forgotten >= 40, "{forgotten}");
        let (cost, forgotten) = run(false);
        assert_eq!((cost, forgotten), (vec![100, 100], 0), "without: the body stays in the map");
    }

    #[test]
    fn the_ugvs_body_mapped_by_a_frame_whose_track_was_off_is_forgotten() {
        // the track 1.85 m off for one frame, the body mapped then, and the exclusion disc kept those cells from ever being seen again
        let run = |body_m: f64| {
            let mut c = cfg();
            c.node.ugv_forget_body_m = body_m;
            let mut n = MapperNode::new(c).unwrap();
            let cam = PinholeCamera::from_hfov(320, 240, 70.0);
            n.on_camera_info(&camera_info(&cam, hdr(0, frames::UAV_CAMERA_OPTICAL))).unwrap();
            let pose = nadir_camera(0.0, 0.0, 25.0);
            n.tf.add(&transform_msg("odom", frames::UAV_CAMERA_OPTICAL, 0, &pose), true).unwrap();
            let flat = synthetic_depth(&cam, 25.0, None, &pose);
            let body = synthetic_depth(&cam, 25.0, Some((2.0, 2.0, 0.8, 1.0)), &pose);
            let k = n.mapper.grid.index(2.0, 2.0).unwrap();
            let step = |n: &mut MapperNode, s: f64, at: (f64, f64), d: &DepthImage| {
                let mut o = Odometry::default();
                o.pose.pose.orientation.w = 1.0;
                o.header = hdr((s * 1e9) as u64, "odom");
                o.pose.pose.position.x = at.0;
                o.pose.pose.position.y = at.1;
                n.on_ugv(&o).unwrap();
                n.process(&depth_to_msg(d, hdr((s * 1e9) as u64, frames::UAV_CAMERA_OPTICAL)), None).unwrap();
                n.update();
            };
            // the ground seen before the UGV came, then the UGV there, tracked
            for i in 1..5 {
                step(&mut n, i as f64 * 0.2, (-20.0, -20.0), &flat);
            }
            // frames whose track was 1.85 m off: the body mapped
            for i in 5..13 {
                step(&mut n, i as f64 * 0.2, (2.0 + 1.85, 2.0), &body);
            }
            let mapped = n.mapper.cost[k];
            for i in 13..17 {
                step(&mut n, i as f64 * 0.2, (2.0, 2.0), &body);
            }
            (mapped, n.mapper.cost[k], n.forgotten_body)
        };
        let (mapped, after, forgotten) = run(1.3);
        assert_eq!(mapped, 100, "the body is mapped while the track is off");
        assert_eq!(after, -1, "forgotten once the track is on it again");
        assert!(forgotten >= 20, "{forgotten}");
        assert_eq!(run(0.0), (100, 100, 0), "without: the body stays in the map");
    }
}

#[cfg(test)]
mod config_file {
    #[test]
    fn config_file_documents_the_defaults() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../config/mapper.yaml");
        snow_common::config::check_documents_defaults::<snow_map::NodeConfig>(std::path::Path::new(path), "snow_nav config mapper").unwrap();
    }
}
