//! teb_node's logic: the global path, the UGV's odometry and the costmap in; the timed elastic
//! band over the next window of the path out, as a nav_msgs/Path whose poses are stamped with
//! the times the band plans to reach them.
use snow_msgs::grid::{path_poses, yaw_of, GridMirror};
use snow_msgs::msg::geometry_msgs::{Point, Pose, PoseStamped, Quaternion};
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry, Path};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_msgs::msg::std_msgs::Header;
use snow_plan::teb::{local_band, optimize, CostmapClearance, TebConfig, TebStats};
use snow_plan::{Costmap, Pose2};

/// config/teb.yaml.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TebParams {
    pub teb: TebConfig,
    /// Length of global path the band covers (m), re-optimisation rate (Hz), frame.
    pub window_m: f64,
    pub rate_hz: f64,
    pub odom_frame: String,
}

impl Default for TebParams {
    fn default() -> Self {
        TebParams { teb: TebConfig::default(), window_m: 12.0, rate_hz: 5.0, odom_frame: "odom".into() }
    }
}

pub struct TebNode {
    pub params: TebParams,
    pub path: Vec<Pose2>,
    progress: usize,
    pub ugv: Option<Pose2>,
    pub map: GridMirror,
    odom_input: snow_msgs::valid::OdometryInput,
}

impl TebNode {
    pub fn new(params: TebParams) -> TebNode {
        let odom_input = snow_msgs::valid::OdometryInput::new(&params.odom_frame);
        TebNode { params, path: Vec::new(), progress: 0, ugv: None, map: GridMirror::default(), odom_input }
    }
    pub fn on_path(&mut self, p: &Path) -> Result<(), String> {
        if p.header.frame_id != self.params.odom_frame {
            return Err(format!("path in frame '{}', not '{}': ignored", p.header.frame_id, self.params.odom_frame));
        }
        snow_msgs::valid::path(p).map_err(|e| format!("path ignored: {e}"))?;
        self.path = path_poses(p)?;
        self.progress = 0;
        Ok(())
    }
    /// The UGV's odometry at the node's clock `now_ns` (0: order checks only).
    pub fn on_odometry(&mut self, o: &Odometry, now_ns: u64) -> Result<(), String> {
        self.odom_input.check(o, now_ns).map_err(|e| format!("UGV {e}"))?;
        let p = &o.pose.pose.position;
        let yaw = yaw_of(&o.pose.pose.orientation).ok_or("UGV odometry ignored: zero quaternion")?;
        let u = [p.x, p.y, yaw];
        self.ugv = Some(u);
        self.progress = snow_plan::advance(&self.path, self.progress, u, o.twist.twist.linear.x);
        Ok(())
    }
    pub fn on_costmap(&mut self, g: &OccupancyGrid) -> Result<(), String> {
        if g.header.frame_id != self.params.odom_frame {
            return Err(format!("costmap in frame '{}', not '{}': ignored", g.header.frame_id, self.params.odom_frame));
        }
        self.map.full(g, false)
    }
    pub fn on_update(&mut self, u: &MapUpdate) -> Result<(), String> {
        self.map.update(u).map(|_| ())
    }

    /// The local trajectory at `stamp` (None: nothing to follow yet). Near a cusp, at the
    /// goal's last metres or when backing up it is the global path's piece (stamped at the
    /// reverse speed), else the optimised band.
    pub fn step(&mut self, stamp: rosrust::Time) -> Option<(Path, Option<TebStats>)> {
        let pose = self.ugv?;
        let grid = self.map.spec?;
        if self.path.is_empty() {
            return None;
        }
        let rest = &self.path[self.progress..];
        let cfg = &self.params.teb;
        let (poses, times, stats) = match local_band(rest, pose, self.params.window_m, cfg) {
            Some(mut band) => {
                // the UGV's own footprint is not an obstacle (snow_plan::clear_footprint)
                let mut cost = self.map.cost.clone();
                let pc = snow_plan::PlannerConfig::default();
                snow_plan::clear_footprint(&mut cost, &grid, pose, &pc.circles_x_m, pc.max_cost);
                let clear = CostmapClearance { map: Costmap { grid, data: &cost }, lethal: 100, reach: 1.5 };
                let st = optimize(&mut band, &clear, cfg);
                let mut t = vec![0.0];
                for d in &band.dts {
                    t.push(t.last().unwrap() + d);
                }
                (band.poses, t, Some(st))
            }
            None => {
                let mut t = vec![0.0];
                for w in rest.windows(2) {
                    t.push(t.last().unwrap() + (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) / cfg.max_vel_back);
                }
                (rest.to_vec(), t, None)
            }
        };
        let base = stamp.seconds();
        let poses = poses
            .iter()
            .zip(&times)
            .map(|(p, t)| {
                let (s, c) = (p[2] / 2.0).sin_cos();
                PoseStamped {
                    header: Header { seq: 0, stamp: rosrust::Time::from_nanos(((base + t) * 1e9) as i64), frame_id: self.params.odom_frame.clone() },
                    pose: Pose { position: Point { x: p[0], y: p[1], z: 0.0 }, orientation: Quaternion { x: 0.0, y: 0.0, z: s, w: c } },
                }
            })
            .collect();
        Some((Path { header: Header { seq: 0, stamp, frame_id: self.params.odom_frame.clone() }, poses }, stats))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_common::GridSpec;
    use snow_msgs::grid::{occupancy_grid, path_msg};
    #[test]
    fn a_timed_band_follows_the_path_ahead() {
        let mut n = TebNode::new(TebParams::default());
        let g = GridSpec { origin: [-5.0, -10.0], resolution: 0.25, width: 160, height: 80 };
        let mut cost = vec![1i8; g.len()];
        // an obstacle just beside the path at x = 8
        for k in 0..g.len() {
            let (x, y) = g.center_of(k);
            if (x - 8.0).hypot(y - 0.5) < 0.3 {
                cost[k] = 100;
            }
        }
        let h = Header { frame_id: "odom".into(), ..Default::default() };
        assert!(n.step(rosrust::Time::from_nanos(1)).is_none(), "nothing yet");
        n.on_costmap(&occupancy_grid(&g, &cost, h.clone())).unwrap();
        let path: Vec<Pose2> = (0..120).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        n.on_path(&path_msg(&path, h.clone())).unwrap();
        let mut o = Odometry::default();
        o.header = h.clone();
        o.header.stamp = rosrust::Time::from_nanos(1_000_000_000);
        o.pose.pose.orientation.w = 1.0;
        n.on_odometry(&o, 0).unwrap();
        let (p, st) = n.step(rosrust::Time::from_nanos(10_000_000_000)).unwrap();
        assert!(st.is_some(), "a band, not the raw path");
        assert!(p.poses.len() > 10);
        let last = p.poses.last().unwrap();
        assert!(last.pose.position.x > 11.0 && last.pose.position.x < 13.0, "about 12 m of the path");
        // stamps increase from the command time
        assert_eq!(p.poses[0].header.stamp.seconds(), 10.0);
        assert!(p.poses.windows(2).all(|w| w[1].header.stamp > w[0].header.stamp));
        let mut bad = path_msg(&path, h.clone());
        bad.header.frame_id = "map".into();
        assert!(n.on_path(&bad).is_err());
    }

    #[test]
    fn config_file_documents_the_defaults() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../config/teb.yaml");
        snow_common::config::check_documents_defaults::<TebParams>(std::path::Path::new(path), "snow_nav config teb").unwrap();
    }
}
