//! pure_pursuit_node's message-level logic, testable without a master: the path, the UGV's
//! odometry, /ugv/tracking and the link heartbeat in; the velocity command and why it is zero out.
use snow_common::grid::semantic;
use snow_control::{Pursuit, PursuitConfig, StopReason, Watchdog};
use snow_msgs::grid::{path_poses, yaw_of, GridMirror};
use snow_msgs::msg::geometry_msgs::{Twist, Vector3};
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry, Path};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;

/// config/pure_pursuit.yaml.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PursuitParams {
    pub pursuit: PursuitConfig,
    pub node: PursuitNodeSettings,
}

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PursuitNodeSettings {
    pub odom_frame: String,
    /// Command rate (Hz).
    pub rate_hz: f64,
    /// The UGV's odometry (and, with need_link, the link's heartbeat) older than this stops the
    /// UGV, within this time of the last message received (s). The path is a plan and holds
    /// until the next one.
    pub timeout_s: f64,
    /// Require the link's heartbeat (/link/heartbeat) as well.
    pub need_link: bool,
}

impl Default for PursuitNodeSettings {
    fn default() -> Self {
        PursuitNodeSettings { odom_frame: "odom".into(), rate_hz: 10.0, timeout_s: 0.5, need_link: false }
    }
}

pub struct ControllerNode {
    pub params: PursuitParams,
    pub pursuit: Pursuit,
    pub watchdog: Watchdog,
    pub map: GridMirror,
    pose: Option<([f64; 3], f64)>,
    odom_input: snow_msgs::valid::OdometryInput,
    pub done: bool,
    /// The caution's speed limit holds until then (s; PursuitConfig::caution_hold_s).
    caution_until: f64,
}

impl ControllerNode {
    pub fn new(params: PursuitParams) -> ControllerNode {
        ControllerNode {
            pursuit: Pursuit::new(params.pursuit.clone()),
            watchdog: Watchdog::new(params.node.timeout_s, 1.0 / params.node.rate_hz.max(1.0), params.node.need_link),
            odom_input: snow_msgs::valid::OdometryInput::new(&params.node.odom_frame),
            params,
            map: GridMirror::default(),
            pose: None,
            done: false,
            caution_until: f64::NEG_INFINITY,
        }
    }

    /// A new path (received at `now`, s); an empty path stops the UGV (goal cancelled).
    pub fn on_path(&mut self, p: &Path, now: f64) -> Result<(), String> {
        if p.header.frame_id != self.params.node.odom_frame {
            return Err(format!("path in frame '{}', not '{}': ignored", p.header.frame_id, self.params.node.odom_frame));
        }
        snow_msgs::valid::path(p).map_err(|e| format!("path ignored: {e}"))?;
        let poses = path_poses(p)?;
        self.pursuit.set_path(&poses);
        self.done = poses.is_empty();
        self.watchdog.path = Some(now);
        Ok(())
    }

    /// The UGV's odometry received at `now` (s, the node's clock): taken when it is sound, in
    /// the odom frame, newer than the last and stamped near the clock.
    pub fn on_odometry(&mut self, o: &Odometry, now: f64) -> Result<(), String> {
        self.odom_input.check(o, (now.max(0.0) * 1e9) as u64).map_err(|e| format!("UGV {e}"))?;
        let p = &o.pose.pose.position;
        let yaw = yaw_of(&o.pose.pose.orientation).ok_or("UGV odometry ignored: zero quaternion")?;
        self.pose = Some(([p.x, p.y, yaw], o.twist.twist.linear.x));
        self.watchdog.odom = Some(now);
        Ok(())
    }

    pub fn on_tracking(&mut self, tracking: bool) {
        self.watchdog.tracking = tracking;
    }
    pub fn on_link(&mut self, now: f64) {
        self.watchdog.link = Some(now);
    }
    pub fn on_costmap(&mut self, g: &OccupancyGrid) -> Result<(), String> {
        if g.header.frame_id != self.params.node.odom_frame {
            return Err(format!("costmap in frame '{}', not '{}': ignored", g.header.frame_id, self.params.node.odom_frame));
        }
        self.map.full(g, false)
    }
    pub fn on_update(&mut self, u: &MapUpdate) -> Result<(), String> {
        self.map.update(u).map(|_| ())
    }

    /// The command at `now` (s): zero, with the reason, when the watchdog says stop; zero and
    /// `done` at the goal.
    pub fn step(&mut self, now: f64) -> (Twist, Option<StopReason>) {
        let zero = Twist { linear: Vector3::default(), angular: Vector3::default() };
        if let Some(r) = self.watchdog.check(now) {
            return (zero, Some(r));
        }
        let Some((pose, v)) = self.pose else { return (zero, Some(StopReason::NoOdometry)) };
        if self.done || !self.pursuit.has_path() {
            return (zero, None);
        }
        let map = &self.map;
        let cell = |x: f64, y: f64| map.spec.and_then(|g| g.index(x, y));
        let cost_at = |x: f64, y: f64| cell(x, y).map(|k| map.cost[k]).filter(|&c| c >= 0);
        let mut c = self.pursuit.command(pose, v, cost_at(pose[0], pose[1]).map(|c| c as f64));
        if c.done {
            self.done = true;
            return (zero, None);
        }
        if self.pursuit.blocked_ahead(cost_at).is_some() {
            return (zero, Some(StopReason::PathBlocked));
        }
        // snow rising on the path ahead (or the path blocked beyond the guard's reach): slow
        let guard = self.params.pursuit.guard_cost;
        let caution_at = |x: f64, y: f64| cell(x, y).is_some_and(|k| map.semantic[k] == semantic::RISING || (guard > 0 && map.cost[k] >= guard));
        if self.pursuit.caution_ahead(caution_at).is_some() {
            self.caution_until = now + self.params.pursuit.caution_hold_s.max(0.0);
        }
        if now <= self.caution_until {
            c = c.limited(self.params.pursuit.caution_speed);
        }
        (Twist { linear: Vector3 { x: c.linear, y: 0.0, z: 0.0 }, angular: Vector3 { x: 0.0, y: 0.0, z: c.angular } }, None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_msgs::grid::path_msg;
    use snow_msgs::msg::std_msgs::Header;

    fn odom(x: f64, now: f64) -> Odometry {
        let mut o = Odometry::default();
        // 1 ns on: a stamp of 0 is "unset"
        o.header = Header { seq: 0, stamp: rosrust::Time::from_nanos((now * 1e9) as i64 + 1), frame_id: "odom".into() };
        o.pose.pose.position.x = x;
        o.pose.pose.orientation.w = 1.0;
        o
    }

    #[test]
    fn drives_then_stops_when_inputs_go_stale_or_the_track_is_lost() {
        let mut n = ControllerNode::new(PursuitParams::default());
        let poses: Vec<[f64; 3]> = (0..80).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        let path = path_msg(&poses, Header { frame_id: "odom".into(), ..Default::default() });
        assert_eq!(n.step(0.0).1, Some(StopReason::NoOdometry));
        n.on_odometry(&odom(0.0, 0.0), 0.0).unwrap();
        assert_eq!(n.step(0.0).1, Some(StopReason::NoPath));
        n.on_path(&path, 0.0).unwrap();
        let (t, r) = n.step(0.1);
        assert_eq!(r, None);
        assert!(t.linear.x > 0.0);
        // odometry silent for more than 0.5 s: zero within 0.5 s
        let (t, r) = n.step(0.61);
        assert_eq!((t.linear.x, r), (0.0, Some(StopReason::StaleOdometry)));
        n.on_odometry(&odom(0.5, 0.7), 0.7).unwrap();
        n.on_path(&path, 0.7).unwrap();
        assert!(n.step(0.75).0.linear.x > 0.0);
        n.on_tracking(false);
        assert_eq!(n.step(0.8), (Twist::default(), Some(StopReason::TrackLost)));
        n.on_tracking(true);
        assert!(n.step(0.8).0.linear.x > 0.0, "resumes when the track is back");
        // bad input is refused and changes nothing
        let mut bad = odom(f64::NAN, 0.8);
        assert!(n.on_odometry(&bad, 0.8).is_err());
        bad = odom(1.0, 0.8);
        bad.header.frame_id = "map".into();
        assert!(n.on_odometry(&bad, 0.8).is_err());
        let mut bp = path.clone();
        bp.header.frame_id = "map".into();
        assert!(n.on_path(&bp, 0.8).is_err());
        // the goal: zero
        n.on_odometry(&odom(19.9, 0.9), 0.9).unwrap();
        n.on_path(&path, 0.9).unwrap();
        let mut last = n.step(0.9).0;
        for k in 0..5 {
            last = n.step(0.9 + k as f64 * 0.01).0;
        }
        assert_eq!(last.linear.x, 0.0);
        assert!(n.done);
    }

    #[test]
    fn stops_for_lethal_cells_on_the_path_just_ahead_and_goes_on_when_they_clear() {
        use snow_common::GridSpec;
        use snow_msgs::grid::occupancy_grid;
        let mut n = ControllerNode::new(PursuitParams::default());
        let poses: Vec<[f64; 3]> = (0..80).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        let h = Header { frame_id: "odom".into(), ..Default::default() };
        n.on_odometry(&odom(0.0, 0.0), 0.0).unwrap();
        n.on_path(&path_msg(&poses, h.clone()), 0.0).unwrap();
        let g = GridSpec::square(10.0, 0.25);
        let mut cost = vec![1i8; g.len()];
        // snow gone lethal across the path 2 m ahead (the costmap updates before the planner re-plans)
        for k in 0..g.len() {
            let (x, _) = g.center_of(k);
            if (2.0..2.5).contains(&x) {
                cost[k] = 100;
            }
        }
        n.on_costmap(&occupancy_grid(&g, &cost, h.clone())).unwrap();
        assert_eq!(n.step(0.1), (Twist::default(), Some(StopReason::PathBlocked)));
        // cleared (an update of those cells): drives again
        let cells: Vec<u32> = (0..g.len()).filter(|&k| cost[k] == 100).map(|k| k as u32).collect();
        let u = MapUpdate { header: h.clone(), revision: 1, width: g.width as u32, height: g.height as u32, semantic: vec![0; cells.len()], cost: vec![1; cells.len()], cells };
        n.on_update(&u).unwrap();
        let (t, r) = n.step(0.2);
        assert_eq!(r, None);
        assert!(t.linear.x > 0.0);
    }

    #[test]
    fn slows_for_snow_rising_on_the_path_ahead_or_a_block_beyond_the_guard() {
        use snow_common::GridSpec;
        use snow_msgs::grid::occupancy_grid;
        let params = PursuitParams::default();
        let (cruise, caution) = (params.pursuit.desired_speed, params.pursuit.caution_speed);
        let mut n = ControllerNode::new(params);
        let poses: Vec<[f64; 3]> = (0..80).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        let h = Header { frame_id: "odom".into(), ..Default::default() };
        n.on_odometry(&odom(0.0, 0.0), 0.0).unwrap();
        n.on_path(&path_msg(&poses, h.clone()), 0.0).unwrap();
        let g = GridSpec::square(10.0, 0.25);
        n.on_costmap(&occupancy_grid(&g, &vec![1i8; g.len()], h.clone())).unwrap();
        let (t, r) = n.step(0.1);
        assert_eq!(r, None);
        assert!((t.linear.x - cruise).abs() < 1e-9, "clear: cruise {t:?}");
        // the map sees snow rising across the path 4.5 m ahead (its cost unchanged)
        let cells: Vec<u32> = (0..g.len()).filter(|&k| (4.5..5.0).contains(&g.center_of(k).0)).map(|k| k as u32).collect();
        let update = |rev: u64, sem: i8, cost: i8| MapUpdate { header: h.clone(), revision: rev, width: g.width as u32, height: g.height as u32, semantic: vec![sem; cells.len()], cost: vec![cost; cells.len()], cells: cells.clone() };
        n.on_update(&update(1, semantic::RISING, 1)).unwrap();
        let (t, r) = n.step(0.2);
        assert_eq!(r, None, "not stopped");
        assert!(t.linear.x > 0.0 && t.linear.x <= caution + 1e-9, "rising ahead: at most {caution} m/s, {t:?}");
        // it turned lethal there, beyond the guard's 2.5 m: still slow, not stopped
        n.on_update(&update(2, semantic::DRIFT, 100)).unwrap();
        let (t, r) = n.step(0.3);
        assert_eq!(r, None);
        assert!(t.linear.x > 0.0 && t.linear.x <= caution + 1e-9, "blocked 4.5 m ahead: slow, {t:?}");
        // gone: slow for caution_hold_s more, then cruise again
        n.on_update(&update(3, semantic::ROAD, 1)).unwrap();
        let hold = n.params.pursuit.caution_hold_s;
        // (the odometry and the path kept fresh for the watchdog)
        let fresh = |n: &mut ControllerNode, t: f64| {
            n.on_odometry(&odom(0.0, t), t).unwrap();
            n.on_path(&path_msg(&poses, h.clone()), t).unwrap();
        };
        fresh(&mut n, 0.3 + hold - 0.1);
        let (t, _) = n.step(0.3 + hold - 0.1);
        assert!(t.linear.x <= caution + 1e-9, "cleared {:.1} s ago: still slow, {t:?}", hold - 0.1);
        fresh(&mut n, 0.3 + hold + 0.1);
        let (t, _) = n.step(0.3 + hold + 0.1);
        assert!((t.linear.x - cruise).abs() < 1e-9, "cleared {:.1} s ago: cruise {t:?}", hold + 0.1);
        // with caution_distance 0 the rise does not slow it
        let mut off = ControllerNode::new(PursuitParams { pursuit: PursuitConfig { caution_distance: 0.0, ..Default::default() }, ..Default::default() });
        off.on_odometry(&odom(0.0, 0.0), 0.0).unwrap();
        off.on_path(&path_msg(&poses, h.clone()), 0.0).unwrap();
        off.on_costmap(&occupancy_grid(&g, &vec![1i8; g.len()], h.clone())).unwrap();
        off.on_update(&update(1, semantic::RISING, 1)).unwrap();
        assert!((off.step(0.1).0.linear.x - cruise).abs() < 1e-9);
    }

    #[test]
    fn link_watchdog() {
        let mut n = ControllerNode::new(PursuitParams { node: PursuitNodeSettings { need_link: true, ..Default::default() }, ..Default::default() });
        let poses: Vec<[f64; 3]> = (0..80).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        n.on_odometry(&odom(0.0, 0.0), 0.0).unwrap();
        n.on_path(&path_msg(&poses, Header { frame_id: "odom".into(), ..Default::default() }), 0.0).unwrap();
        assert_eq!(n.step(0.1).1, Some(StopReason::LinkDown));
        n.on_link(0.1);
        assert_eq!(n.step(0.2).1, None);
    }

    #[test]
    fn config_file_documents_the_defaults() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../config/pure_pursuit.yaml");
        snow_common::config::check_documents_defaults::<PursuitParams>(std::path::Path::new(path), "snow_nav config pursuit").unwrap();
    }
}
