//! planner_node's message-level logic, testable without a master: the costmap mirrored from
//! /map/costmap + /map/updates, the UGV pose from /ugv/odometry, goals (PoseStamped), the
//! planner's decisions, /ugv/global_path.
use snow_msgs::grid::{path_msg, yaw_of, GridMirror};
use snow_msgs::msg::geometry_msgs::PoseStamped;
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry, Path};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_msgs::msg::std_msgs::Header;
use snow_plan::{Costmap, PlanOutcome, Planner, PlannerConfig, Pose2};

/// config/planner.yaml.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerParams {
    pub planner: PlannerConfig,
    pub node: PlannerNodeSettings,
}

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerNodeSettings {
    /// Frame of the costmap, the odometry, goals and the path.
    pub odom_frame: String,
}

impl Default for PlannerNodeSettings {
    fn default() -> Self {
        PlannerNodeSettings { odom_frame: "odom".into() }
    }
}

pub struct PlannerNode {
    pub params: PlannerParams,
    pub planner: Planner,
    pub map: GridMirror,
    pub ugv: Option<Pose2>,
    pub stamp: rosrust::Time,
}

impl PlannerNode {
    pub fn new(params: PlannerParams) -> PlannerNode {
        PlannerNode { planner: Planner::new(params.planner.clone()), params, map: GridMirror::default(), ugv: None, stamp: rosrust::Time::default() }
    }

    pub fn on_costmap(&mut self, g: &OccupancyGrid) -> Result<(), String> {
        if g.header.frame_id != self.params.node.odom_frame {
            return Err(format!("costmap in '{}', not '{}': ignored", g.header.frame_id, self.params.node.odom_frame));
        }
        self.map.full(g, false)
    }

    pub fn on_odometry(&mut self, o: &Odometry) -> Result<(), String> {
        let p = &o.pose.pose.position;
        let yaw = yaw_of(&o.pose.pose.orientation);
        match yaw {
            Some(yaw) if p.x.is_finite() && p.y.is_finite() && o.header.frame_id == self.params.node.odom_frame => {
                self.ugv = Some([p.x, p.y, yaw]);
                self.stamp = o.header.stamp;
                self.planner.track([p.x, p.y, yaw]);
                Ok(())
            }
            Some(_) if o.header.frame_id != self.params.node.odom_frame => Err(format!("UGV odometry in '{}': ignored", o.header.frame_id)),
            _ => Err("UGV odometry is not finite: ignored".into()),
        }
    }

    /// A goal: plan at once (Err: why not).
    pub fn on_goal(&mut self, g: &PoseStamped) -> Result<PlanOutcome, String> {
        if g.header.frame_id != self.params.node.odom_frame {
            return Err(format!("goal in '{}', not '{}': ignored", g.header.frame_id, self.params.node.odom_frame));
        }
        let p = &g.pose.position;
        let yaw = yaw_of(&g.pose.orientation).filter(|_| p.x.is_finite() && p.y.is_finite()).ok_or("goal is not finite: ignored")?;
        let from = self.ugv.ok_or("no UGV odometry yet: goal ignored")?;
        let grid = self.map.spec.ok_or("no costmap yet: goal ignored")?;
        Ok(self.planner.set_goal(&Costmap { grid, data: &self.map.cost }, from, [p.x, p.y, yaw]))
    }

    /// A map update: applied; the path re-checked and re-planned when it is blocked.
    pub fn on_update(&mut self, u: &MapUpdate) -> Result<Option<PlanOutcome>, String> {
        self.map.update(u)?;
        let Some(from) = self.ugv else { return Ok(None) };
        let Some(grid) = self.map.spec else { return Ok(None) };
        Ok(self.planner.on_map_change(&Costmap { grid, data: &self.map.cost }, &u.cells, from))
    }

    pub fn path(&self) -> Path {
        path_msg(&self.planner.path, Header { seq: 0, stamp: self.stamp, frame_id: self.params.node.odom_frame.clone() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_common::GridSpec;
    use snow_msgs::grid::{map_update, occupancy_grid};
    use snow_msgs::msg::geometry_msgs::{Point, Pose, Quaternion};

    fn header(frame: &str) -> Header {
        Header { seq: 0, stamp: rosrust::Time::from_nanos(1_000_000_000), frame_id: frame.into() }
    }
    fn pose(x: f64, y: f64) -> Pose {
        Pose { position: Point { x, y, z: 0.0 }, orientation: Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 } }
    }

    #[test]
    fn goal_path_update_replan_and_bad_input() {
        // a straight 4 m wide road along y = 0 through costly powder, 60 m long
        let g = GridSpec { origin: [-5.0, -10.0], resolution: 0.25, width: 280, height: 80 };
        let cost: Vec<i8> = (0..g.len()).map(|k| if g.center_of(k).1.abs() < 2.0 { 1 } else { 40 }).collect();
        let mut n = PlannerNode::new(PlannerParams::default());
        let goal = PoseStamped { header: header("odom"), pose: pose(55.0, 0.0) };
        assert!(n.on_goal(&goal).is_err(), "no odometry, no costmap yet");
        let mut o = Odometry::default();
        o.header = header("odom");
        o.pose.pose = pose(0.0, 0.0);
        n.on_odometry(&o).unwrap();
        assert!(n.on_goal(&goal).unwrap_err().contains("costmap"));
        let mut cm = occupancy_grid(&g, &cost, header("map"));
        assert!(n.on_costmap(&cm).is_err(), "costmap in the wrong frame");
        cm.header.frame_id = "odom".into();
        n.on_costmap(&cm).unwrap();
        let out = n.on_goal(&goal).unwrap();
        assert!(out.result.unwrap().exact);
        let p = n.path();
        assert!(p.poses.len() > 100 && p.header.frame_id == "odom");
        // a drift across the road ahead (lethal, with an inscribed ring) comes as an update
        let mut cost2 = cost.clone();
        let mut cells = Vec::new();
        for k in 0..g.len() {
            let (x, y) = g.center_of(k);
            let d = (x - 30.0).hypot(y);
            if d < 3.2 {
                cost2[k] = if d < 2.6 { 100 } else { 99 };
                cells.push(k as u32);
            }
        }
        let out = n.on_update(&map_update(&g, &cells, &cost2, &cost2, 1, header("odom"))).unwrap().expect("blocked: re-plan");
        assert!(out.result.unwrap().exact);
        assert!(n.planner.path.iter().all(|q| (q[0] - 30.0).hypot(q[1]) > 2.6), "the new path avoids the drift");
        // bad input
        let mut bad = goal.clone();
        bad.pose.position.x = f64::NAN;
        assert!(n.on_goal(&bad).is_err());
        bad = goal.clone();
        bad.header.frame_id = "map".into();
        assert!(n.on_goal(&bad).is_err());
        let mut bo = o.clone();
        bo.pose.pose.orientation = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 0.0 };
        assert!(n.on_odometry(&bo).is_err());
        let mut bu = map_update(&g, &[1], &cost2, &cost2, 2, header("odom"));
        bu.cells[0] = u32::MAX;
        assert!(n.on_update(&bu).is_err());
    }

    #[test]
    fn config_file_documents_the_defaults() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../config/planner.yaml");
        snow_common::config::check_documents_defaults::<PlannerParams>(std::path::Path::new(path), "snow_nav config planner").unwrap();
    }
}
