//! explorer_node's logic: the grid mirrored from the mapper, the UAV's position from the EKF,
//! a goal from `snow_map::Explorer`, the setpoint and the frontier markers as messages.
use snow_map::frontier::{frontiers, Explorer};
use snow_map::ExploreConfig;
use snow_msgs::grid::GridMirror;
use snow_msgs::msg::geometry_msgs::{Point, Pose, PoseStamped, Quaternion, Vector3};
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_msgs::msg::std_msgs::{ColorRGBA, Header};
use snow_msgs::msg::visualization_msgs::Marker;

pub struct ExplorerNode {
    pub explorer: Explorer,
    pub grid: GridMirror,
    pub odom_frame: String,
    /// UAV position (odom) and the altitude held while exploring (the first odometry's z).
    pub uav: Option<(f64, f64, f64)>,
    pub hold_z: Option<f64>,
}

impl ExplorerNode {
    pub fn new(cfg: ExploreConfig, odom_frame: &str) -> ExplorerNode {
        ExplorerNode { explorer: Explorer::new(cfg), grid: GridMirror::default(), odom_frame: odom_frame.into(), uav: None, hold_z: None }
    }
    pub fn on_grid(&mut self, g: &OccupancyGrid) -> Result<(), String> {
        self.grid.full(g, true)
    }
    pub fn on_update(&mut self, u: &MapUpdate) -> Result<usize, String> {
        self.grid.update(u)
    }
    pub fn on_odometry(&mut self, o: &Odometry) -> Result<(), String> {
        let p = &o.pose.pose.position;
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return Err("UAV odometry is not finite: ignored".into());
        }
        self.uav = Some((p.x, p.y, p.z));
        self.hold_z.get_or_insert(p.z);
        Ok(())
    }
    /// Directed exploration's target (/explore/target, in odom): frontiers towards it, along
    /// the road, are preferred.
    pub fn on_target(&mut self, t: &PoseStamped) -> Result<(), String> {
        let p = &t.pose.position;
        if t.header.frame_id != self.odom_frame {
            return Err(format!("target in '{}', not '{}': ignored", t.header.frame_id, self.odom_frame));
        }
        if !(p.x.is_finite() && p.y.is_finite()) {
            return Err("target is not finite: ignored".into());
        }
        self.explorer.target = Some((p.x, p.y));
        Ok(())
    }
    /// The next setpoint at time t (s), None while there is no grid or pose yet, or when
    /// exploration is over (`explorer.done`).
    pub fn step(&mut self, t: f64, stamp: rosrust::Time) -> Option<PoseStamped> {
        let spec = self.grid.spec?;
        let (x, y, _) = self.uav?;
        let g = self.explorer.update(&self.grid.semantic, &spec, (x, y), t)?;
        Some(PoseStamped {
            header: Header { seq: 0, stamp, frame_id: self.odom_frame.clone() },
            pose: Pose { position: Point { x: g.0, y: g.1, z: self.hold_z.unwrap_or(0.0) }, orientation: Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 } },
        })
    }
    /// The frontier clusters' goals as spheres (size ~ cluster size), the chosen one red.
    pub fn markers(&self, stamp: rosrust::Time) -> Marker {
        let mut m = Marker {
            header: Header { seq: 0, stamp, frame_id: self.odom_frame.clone() },
            ns: "frontiers".into(),
            id: 0,
            type_: Marker::SPHERE_LIST as i32,
            action: Marker::ADD as i32,
            pose: Pose { orientation: Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }, ..Default::default() },
            scale: Vector3 { x: 2.0, y: 2.0, z: 2.0 },
            color: ColorRGBA { r: 0.1, g: 0.8, b: 0.2, a: 0.9 },
            ..Default::default()
        };
        let (Some(spec), Some((x, y, z))) = (self.grid.spec, self.uav) else { return m };
        for f in frontiers(&self.grid.semantic, &spec, self.explorer.cfg.area, (x, y), self.explorer.target, &self.explorer.cfg) {
            let chosen = self.explorer.goal == Some(f.goal);
            m.points.push(Point { x: f.goal.0, y: f.goal.1, z });
            m.colors.push(if chosen { ColorRGBA { r: 1.0, g: 0.1, b: 0.1, a: 1.0 } } else { ColorRGBA { r: 0.1, g: 0.8, b: 0.2, a: 0.9 } });
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_common::GridSpec;
    use snow_map::mapper::semantic;
    use snow_msgs::grid::{map_update, occupancy_grid};
    #[test]
    fn goals_follow_the_grid_and_end() {
        let spec = GridSpec::square(20.0, 0.5);
        let mut sem = vec![semantic::UNEXPLORED; spec.len()];
        let cfg = ExploreConfig { area: [-20.0, -20.0, 20.0, 20.0], min_frontier_size: 5, ..Default::default() };
        let mut n = ExplorerNode::new(cfg, "odom");
        assert!(n.step(0.0, rosrust::Time::default()).is_none(), "no grid, no pose");
        let mut o = Odometry::default();
        o.pose.pose.position = Point { x: -10.0, y: 0.0, z: 30.0 };
        n.on_odometry(&o).unwrap();
        for k in 0..spec.len() {
            if spec.center_of(k).0 < 0.0 {
                sem[k] = semantic::GROUND;
            }
        }
        n.on_grid(&occupancy_grid(&spec, &sem, Header::default())).unwrap();
        let sp = n.step(0.0, rosrust::Time::default()).unwrap();
        assert!(sp.pose.position.x > -0.5 && sp.pose.position.x < 1.0);
        assert_eq!(sp.pose.position.z, 30.0, "altitude held");
        assert_eq!(n.markers(rosrust::Time::default()).points.len(), 1);
        // the rest is mapped (by an update): done
        let all: Vec<u32> = (0..spec.len() as u32).collect();
        let full = vec![semantic::GROUND; spec.len()];
        n.on_update(&map_update(&spec, &all, &full, &full, 1, Header::default())).unwrap();
        assert!(n.step(1.0, rosrust::Time::default()).is_none());
        assert!(n.explorer.done);
        o.pose.pose.position.x = f64::NAN;
        assert!(n.on_odometry(&o).is_err());
        // a target: in odom and finite, or dropped
        let mut t = PoseStamped { header: Header { frame_id: "map".into(), ..Default::default() }, ..Default::default() };
        assert!(n.on_target(&t).is_err());
        t.header.frame_id = "odom".into();
        t.pose.position.x = f64::INFINITY;
        assert!(n.on_target(&t).is_err());
        assert_eq!(n.explorer.target, None);
        t.pose.position.x = 12.0;
        n.on_target(&t).unwrap();
        assert_eq!(n.explorer.target, Some((12.0, 0.0)));
    }
}
