//! planner_node's logic: the costmap mirrored from /map/costmap + /map/updates, the UGV pose
//! from /ugv/odometry, goals, the planner's decisions, /ugv/global_path.
use snow_msgs::grid::{path_msg, yaw_of, GridMirror};
use snow_msgs::msg::geometry_msgs::PoseStamped;
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry, Path};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_msgs::msg::std_msgs::Header;
use snow_common::GridSpec;
use snow_plan::{Costmap, PlanOutcome, Planner, PlannerConfig, Pose2, Reconnect};

/// What became of a retry's path (`PlannerNode::retry_finish`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RetryTaken {
    Taken,
    /// A new goal or a path came meanwhile: the retry's is not needed.
    Superseded,
    /// The map changed meanwhile and blocks it: retry at once.
    BlockedMeanwhile,
}

/// What a UGV pose made the planner do.
#[derive(Clone, Debug)]
pub enum OdomEvent {
    /// The UGV was this far off its path (m): re-planned from it.
    OffPath(f64, PlanOutcome),
    /// The UGV reached a cusp with its heading or place off the path's: the stretch after it
    /// re-connected from its pose (`Reconnect::length_m` None: no clear curve, path kept).
    Cusp(Reconnect),
}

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
    /// When the last re-plan for the UGV being off its path was (odometry stamp, s).
    offpath_at: Option<f64>,
}

impl PlannerNode {
    pub fn new(params: PlannerParams) -> PlannerNode {
        PlannerNode { planner: Planner::new(params.planner.clone()), params, map: GridMirror::default(), ugv: None, stamp: rosrust::Time::default(), offpath_at: None }
    }

    pub fn on_costmap(&mut self, g: &OccupancyGrid) -> Result<(), String> {
        if g.header.frame_id != self.params.node.odom_frame {
            return Err(format!("costmap in frame '{}', not '{}': ignored", g.header.frame_id, self.params.node.odom_frame));
        }
        self.map.full(g, false)
    }

    /// The UGV's tracked pose: its progress along the path; at a cusp reached with the heading
    /// off, the re-connection from it (planner.cusp_reconnect_rad); when it is off the path by
    /// more than planner.offpath_replan_m, a re-plan from it (at most one a second).
    pub fn on_odometry(&mut self, o: &Odometry) -> Result<Option<OdomEvent>, String> {
        if o.header.frame_id != self.params.node.odom_frame {
            return Err(format!("UGV odometry in frame '{}', not '{}': ignored", o.header.frame_id, self.params.node.odom_frame));
        }
        snow_msgs::valid::odometry(o).map_err(|e| format!("UGV odometry ignored: {e}"))?;
        let p = &o.pose.pose.position;
        let yaw = yaw_of(&o.pose.pose.orientation);
        match yaw {
            Some(yaw) if p.x.is_finite() && p.y.is_finite() && o.header.frame_id == self.params.node.odom_frame => {
                self.ugv = Some([p.x, p.y, yaw]);
                self.stamp = o.header.stamp;
                let v = o.twist.twist.linear.x;
                self.planner.speed = if v.is_finite() { v } else { 0.0 };
                self.planner.track([p.x, p.y, yaw]);
                let t = o.header.stamp.seconds();
                let Some(grid) = self.map.spec else { return Ok(None) };
                let map = Costmap { grid, data: &self.map.cost };
                if let Some(r) = self.planner.reconnect_at_cusp(&map) {
                    return Ok(Some(OdomEvent::Cusp(r)));
                }
                if self.offpath_at.is_some_and(|a| (t - a).abs() < 1.0) {
                    return Ok(None);
                }
                let out = self.planner.replan_if_off_path(&map);
                if out.is_some() {
                    self.offpath_at = Some(t);
                }
                Ok(out.map(|(off, out)| OdomEvent::OffPath(off, out)))
            }
            _ => Err("UGV odometry ignored: zero quaternion".into()),
        }
    }

    /// A goal: plan at once (Err: why not).
    pub fn on_goal(&mut self, g: &PoseStamped) -> Result<PlanOutcome, String> {
        if g.header.frame_id != self.params.node.odom_frame {
            return Err(format!("goal in frame '{}', not '{}': ignored", g.header.frame_id, self.params.node.odom_frame));
        }
        snow_msgs::valid::pose(&g.pose).map_err(|e| format!("goal ignored: {e}"))?;
        let p = &g.pose.position;
        let yaw = yaw_of(&g.pose.orientation).filter(|_| p.x.is_finite() && p.y.is_finite()).ok_or("goal is not finite: ignored")?;
        let from = self.ugv.ok_or("no UGV odometry yet: goal ignored")?;
        let grid = self.map.spec.ok_or("no costmap yet: goal ignored")?;
        Ok(self.planner.set_goal(&Costmap { grid, data: &self.map.cost }, from, [p.x, p.y, yaw]))
    }

    /// This goal is the one being retried (no path yet): planning it again at once, under the
    /// node's lock for the planning time, would only start the retries' lengthening over (the
    /// mission re-sends its goal every 5 s until a path comes).
    pub fn retrying(&self, g: &PoseStamped) -> bool {
        let p = &g.pose.position;
        let same = |q: Pose2| (q[0] - p.x).abs() < 1e-6 && (q[1] - p.y).abs() < 1e-6 && yaw_of(&g.pose.orientation).is_some_and(|y| snow_common::frames::wrap_angle(y - q[2]).abs() < 1e-6);
        g.header.frame_id == self.params.node.odom_frame && self.planner.needs_path() && self.planner.goal.is_some_and(same)
    }

    /// A map update: applied; the path re-checked and re-planned when it is blocked.
    pub fn on_update(&mut self, u: &MapUpdate) -> Result<Option<PlanOutcome>, String> {
        self.map.update(u)?;
        let Some(from) = self.ugv else { return Ok(None) };
        let Some(grid) = self.map.spec else { return Ok(None) };
        Ok(self.planner.on_map_change(&Costmap { grid, data: &self.map.cost }, &u.cells, from))
    }

    /// With a goal and no path (the last re-plan failed), or only the clear part of a blocked
    /// one: plan again, with the full planning time (None: nothing to do).
    pub fn retry(&mut self) -> Option<PlanOutcome> {
        let (mut planner, cost, grid, from) = self.retry_request()?;
        let mut out = planner.retry(&Costmap { grid, data: &cost }, from)?;
        if !matches!(&out.result, Ok(r) if r.exact) {
            self.retry_failed(&planner);
        } else if self.retry_finish(planner) == RetryTaken::BlockedMeanwhile {
            out.result = Err("the path found was blocked by a map update meanwhile".into());
        }
        Some(out)
    }

    /// What a retry needs, copied, so that it can plan without holding the node (map updates
    /// keep coming meanwhile): the planner, the costmap, its grid and the UGV's pose; None
    /// without a goal, or with a path.
    pub fn retry_request(&self) -> Option<(Planner, Vec<i8>, GridSpec, Pose2)> {
        let from = self.ugv?;
        let grid = self.map.spec?;
        if !self.planner.needs_path() {
            return None;
        }
        Some((self.planner.clone(), self.map.cost.clone(), grid, from))
    }

    /// A retry on a copy found no path: the next one plans for longer (`Planner::retry_time_s`),
    /// if nothing changed meanwhile.
    pub fn retry_failed(&mut self, planner: &Planner) {
        if self.planner.goal == planner.goal && self.planner.needs_path() {
            self.planner.failed_retries = planner.failed_retries;
        }
    }

    /// Take a retry's planner (`Planner::retry` on the copy) if nothing changed meanwhile (same
    /// goal, still no path) and its path is clear on the map as it is now: planned for 2 s on a
    /// copy, it was often blocked by an update that came meanwhile, and taken, then dropped at
    /// the next update by a re-plan in the re-planning time that found nothing.
    pub fn retry_finish(&mut self, mut planner: Planner) -> RetryTaken {
        if self.planner.goal != planner.goal || !self.planner.needs_path() {
            return RetryTaken::Superseded;
        }
        let Some(grid) = self.map.spec else { return RetryTaken::Superseded };
        // the UGV as tracked now (it stands, but the track moves)
        if self.planner.tracked {
            planner.track(self.planner.ugv);
        }
        if !planner.path_clear(&Costmap { grid, data: &self.map.cost }) {
            return RetryTaken::BlockedMeanwhile;
        }
        self.planner = planner;
        RetryTaken::Taken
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

    /// The logic under test, not the speed: every plan (planning, re-planning) of 200 RRT*
    /// iterations (about 1 s alone), counted, under a time cap of 30 s that a loaded machine
    /// does not reach, so that every run plans the same paths (`PlannerConfig::iterations_1s`,
    /// `COUNTED_TIME_CAP`).
    fn counted() -> PlannerParams {
        let mut params = PlannerParams::default();
        params.planner.planning_time_s = 10.0;
        params.planner.replanning_time_s = 10.0;
        params.planner.iterations_1s = 200.0 / 10f64.sqrt();
        params
    }

    #[test]
    fn goal_path_update_replan_and_bad_input() {
        // a straight 4 m wide road along y = 0 through costly powder, 60 m long
        let g = GridSpec { origin: [-5.0, -10.0], resolution: 0.25, width: 280, height: 80 };
        let cost: Vec<i8> = (0..g.len()).map(|k| if g.center_of(k).1.abs() < 2.0 { 1 } else { 40 }).collect();
        let mut n = PlannerNode::new(counted());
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
        // the whole corridor blocked ahead: no path to the goal (the old one is kept up to 3 m
        // short of the block, planner.blocked_keep_m), retries fail until the blockage goes,
        // then one succeeds
        let mut wall = cost2.clone();
        let mut wcells = Vec::new();
        for k in 0..g.len() {
            let (x, _) = g.center_of(k);
            if (x - 40.0).abs() < 1.0 {
                wall[k] = 100;
                wcells.push(k as u32);
            }
        }
        let out = n.on_update(&map_update(&g, &wcells, &wall, &wall, 2, header("odom"))).unwrap().expect("blocked: re-plan");
        assert!(!matches!(out.result, Ok(ref r) if r.exact));
        assert!(n.planner.partial && n.path().poses.last().is_some_and(|q| q.pose.position.x < 40.0 - 3.0), "the clear part, short of the block");
        assert!(!matches!(n.retry().unwrap().result, Ok(ref r) if r.exact));
        n.on_update(&map_update(&g, &wcells, &cost2, &cost2, 3, header("odom"))).unwrap();
        assert!(matches!(n.retry().unwrap().result, Ok(ref r) if r.exact), "the way is open again");
        assert!(!n.path().poses.is_empty());
        assert!(n.retry().is_none(), "a path: nothing to retry");
        // the UGV tracked 3 m beside its path (driven off it): a re-plan from where it is, once
        // a second at most; on the path, none
        o.pose.pose = pose(1.0, 0.3);
        assert!(n.on_odometry(&o).unwrap().is_none(), "on its path");
        o.pose.pose = pose(1.0, 3.0);
        o.header.stamp = rosrust::Time::from_nanos(2_000_000_000);
        let Some(OdomEvent::OffPath(off, out)) = n.on_odometry(&o).unwrap() else { panic!("off its path: re-plan") };
        assert!((off - 3.0).abs() < 0.5, "{off}");
        assert_eq!(out.trigger, snow_plan::Trigger::OffPath);
        assert!(out.result.unwrap().exact);
        let first = n.planner.path[0];
        assert!((first[0] - 1.0).hypot(first[1] - 3.0) < 0.5, "from the UGV: {first:?}");
        assert!(n.planner.off_path().unwrap() < 0.5);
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
        let mut bu = map_update(&g, &[1], &cost2, &cost2, 4, header("odom"));
        bu.cells[0] = u32::MAX;
        assert!(n.on_update(&bu).is_err());
    }

    #[test]
    fn a_cusp_reached_with_the_heading_off_publishes_a_path_reconnected_from_the_ugv() {
        let g = GridSpec { origin: [-5.0, -10.0], resolution: 0.25, width: 280, height: 80 };
        let cost: Vec<i8> = (0..g.len()).map(|k| if g.center_of(k).1.abs() < 3.0 { 1 } else { 40 }).collect();
        let mut n = PlannerNode::new(counted());
        n.on_costmap(&occupancy_grid(&g, &cost, header("odom"))).unwrap();
        // forward 5 m along the road to a cusp at x = 5, then backing up straight 10 m
        let mut path: Vec<Pose2> = (0..=20).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        path.extend((1..=40).map(|i| [5.0 - i as f64 * 0.25, 0.0, 0.0]));
        n.planner.goal = path.last().copied();
        n.planner.path = path.clone();
        let mut o = Odometry::default();
        o.header = header("odom");
        for x in [3.0, 4.0, 4.75] {
            o.pose.pose = pose(x, 0.0);
            o.twist.twist.linear.x = 0.5;
            assert!(n.on_odometry(&o).unwrap().is_none(), "on the way to the cusp");
        }
        // standing at the cusp 0.06 m beside the path, 0.12 rad off
        o.pose.pose = pose(4.98, 0.06);
        o.pose.pose.orientation = Quaternion { x: 0.0, y: 0.0, z: (0.06f64).sin(), w: (0.06f64).cos() };
        o.twist.twist.linear.x = 0.0;
        let Some(OdomEvent::Cusp(r)) = n.on_odometry(&o).unwrap() else { panic!("at the cusp, off: re-connect") };
        assert!((r.heading_err - 0.12).abs() < 1e-6, "{r:?}");
        assert!(r.length_m.is_some(), "{r:?}");
        let p = n.path();
        assert!((p.poses[0].pose.position.x - 4.98).abs() < 1e-9 && (p.poses[0].pose.position.y - 0.06).abs() < 1e-9);
        assert!(snow_plan::cusps(&n.planner.path).is_empty(), "backs up all the way");
        assert_eq!(n.planner.path.last(), path.last());
        // the next odometry at the same place: nothing more
        assert!(n.on_odometry(&o).unwrap().is_none());
    }

    /// A 70 m x 20 m costmap with a road along y = 0 (cost 1 within `half_width`, 40 beside it)
    /// and a planner node with it and the UGV at the origin.
    fn corridor(half_width: f64) -> (GridSpec, Vec<i8>, PlannerNode) {
        let g = GridSpec { origin: [-5.0, -10.0], resolution: 0.25, width: 280, height: 80 };
        let cost: Vec<i8> = (0..g.len()).map(|k| if g.center_of(k).1.abs() < half_width { 1 } else { 40 }).collect();
        let mut n = PlannerNode::new(counted());
        let mut o = Odometry::default();
        o.header = header("odom");
        o.pose.pose = pose(0.0, 0.0);
        n.on_odometry(&o).unwrap();
        n.on_costmap(&occupancy_grid(&g, &cost, header("odom"))).unwrap();
        (g, cost, n)
    }

    #[test]
    fn snow_rising_on_the_road_ahead_replans_and_a_failed_recost_keeps_the_path() {
        let (g, cost, mut n) = corridor(2.0);
        assert!(n.on_goal(&PoseStamped { header: header("odom"), pose: pose(55.0, 0.0) }).unwrap().result.unwrap().exact);
        // snow building up across the road 10 m ahead: 1 -> 70, passable, not blocking
        let (mut risen, mut cells) = (cost.clone(), Vec::new());
        for k in 0..g.len() {
            if (g.center_of(k).0 - 10.0).abs() < 1.5 {
                risen[k] = risen[k].max(70);
                cells.push(k as u32);
            }
        }
        let out = n.on_update(&map_update(&g, &cells, &risen, &risen, 1, header("odom"))).unwrap().expect("snow rose on the path: re-plan");
        assert_eq!(out.trigger, snow_plan::Trigger::Rising);
        // no way round (the band is as costly everywhere): whatever the re-plan gave, a path is
        // kept, and the same map again re-plans no more
        assert!(!n.path().poses.is_empty());
        assert!(n.on_update(&map_update(&g, &cells, &risen, &risen, 2, header("odom"))).unwrap().is_none());
    }

    #[test]
    fn a_retry_path_blocked_by_an_update_meanwhile_is_not_taken() {
        let g = GridSpec { origin: [-5.0, -10.0], resolution: 0.25, width: 280, height: 80 };
        let cost: Vec<i8> = (0..g.len()).map(|k| if g.center_of(k).1.abs() < 3.0 { 1 } else { 40 }).collect();
        let mut n = PlannerNode::new(counted());
        let mut o = Odometry::default();
        o.header = header("odom");
        o.pose.pose = pose(0.0, 0.0);
        n.on_odometry(&o).unwrap();
        // the whole corridor blocked at x = 30: the goal gets no path
        let mut wall = cost.clone();
        for k in 0..g.len() {
            if (g.center_of(k).0 - 30.0).abs() < 1.0 {
                wall[k] = 100;
            }
        }
        n.on_costmap(&occupancy_grid(&g, &wall, header("odom"))).unwrap();
        assert!(!n.on_goal(&PoseStamped { header: header("odom"), pose: pose(55.0, 0.0) }).unwrap().result.unwrap().exact);
        assert!(n.retrying(&PoseStamped { header: header("odom"), pose: pose(55.0, 0.0) }), "the same goal again: left to the retries");
        assert!(!n.retrying(&PoseStamped { header: header("odom"), pose: pose(50.0, 0.0) }), "another goal is planned");
        // the wall goes; a retry plans on a copy, and meanwhile snow crosses the road at x = 15
        n.on_update(&map_update(&g, &(0..g.len() as u32).collect::<Vec<_>>(), &cost, &cost, 1, header("odom"))).unwrap();
        let (mut planner, copy, grid, from) = n.retry_request().expect("no path: a retry");
        assert!(planner.retry(&Costmap { grid, data: &copy }, from).unwrap().result.unwrap().exact);
        let (mut snow, mut cells) = (cost.clone(), Vec::new());
        for k in 0..g.len() {
            if (g.center_of(k).0 - 15.0).abs() < 1.0 {
                snow[k] = 100;
                cells.push(k as u32);
            }
        }
        n.on_update(&map_update(&g, &cells, &snow, &snow, 2, header("odom"))).unwrap();
        assert_eq!(n.retry_finish(planner.clone()), RetryTaken::BlockedMeanwhile);
        assert!(n.path().poses.is_empty(), "not taken: the UGV keeps standing");
        // the snow goes again: the same path is taken
        n.on_update(&map_update(&g, &cells, &cost, &cost, 3, header("odom"))).unwrap();
        assert_eq!(n.retry_finish(planner), RetryTaken::Taken);
        assert!(!n.path().poses.is_empty());
        assert!(n.retry().is_none(), "a path: nothing to retry");
    }

    #[test]
    fn a_path_blocked_far_ahead_is_kept_short_of_the_block_while_the_retries_go_on() {
        let (g, cost, mut n) = corridor(3.0);
        let goal = PoseStamped { header: header("odom"), pose: pose(55.0, 0.0) };
        assert!(n.on_goal(&goal).unwrap().result.unwrap().exact);
        // snow across the whole map at x = 30: no way round
        let (mut wall, mut cells) = (cost.clone(), Vec::new());
        for k in 0..g.len() {
            if (g.center_of(k).0 - 30.0).abs() < 1.0 {
                wall[k] = 100;
                cells.push(k as u32);
            }
        }
        let out = n.on_update(&map_update(&g, &cells, &wall, &wall, 1, header("odom"))).unwrap().expect("blocked: re-plan");
        assert!(!out.result.unwrap().exact);
        let path = n.path();
        let end = path.poses.last().expect("the clear part is kept").pose.position.x;
        assert!(end > 24.0 && end < 27.5, "kept up to x = {end:.2}, 3 m before the block's footprint");
        assert!(n.planner.partial && n.retrying(&goal), "the mission's re-sent goal leaves it to the retries");
        // a retry on a copy while the UGV drives on: nothing yet
        let (mut planner, copy, grid, from) = n.retry_request().expect("only a part: a retry");
        assert!(!planner.retry(&Costmap { grid, data: &copy }, from).unwrap().result.unwrap().exact);
        n.retry_failed(&planner);
        assert_eq!(n.planner.failed_retries, 1);
        assert_eq!(n.path().poses.len(), path.poses.len(), "the part is still driven");
        // the snow goes: the next retry's whole path is taken
        n.on_update(&map_update(&g, &cells, &cost, &cost, 2, header("odom"))).unwrap();
        let (mut planner, copy, grid, from) = n.retry_request().unwrap();
        assert!(planner.retry(&Costmap { grid, data: &copy }, from).unwrap().result.unwrap().exact);
        assert_eq!(n.retry_finish(planner), RetryTaken::Taken);
        assert!(!n.planner.partial && n.retry_request().is_none());
        let end = n.path().poses.last().unwrap().pose.position.x;
        assert!((end - 55.0).abs() < 0.1, "to the goal: {end}");
    }

    #[test]
    fn config_file_documents_the_defaults() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../config/planner.yaml");
        snow_common::config::check_documents_defaults::<PlannerParams>(std::path::Path::new(path), "snow_nav config planner").unwrap();
    }
}
