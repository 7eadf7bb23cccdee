//! The UAV's behaviour over a mission (mission_node): what it flies to, and when the UGV is sent.
//!
//! 1. `Explore`: directed frontier exploration towards the UGV's goal (explorer_node with a
//!    target; its setpoints are passed on) until the goal's surroundings are mapped
//!    (`goal_seen_fraction` of the cells within `goal_seen_radius_m`) or `explore_timeout_s`.
//! 2. `Return`: back over the UGV's last tracked position, until the tracker has it again.
//! 3. `Escort`: the goal is sent to the planner (again every `goal_retry_s` until a path comes);
//!    the UAV flies `escort_ahead_m` ahead of the UGV along the global path, so that the camera
//!    sees the UGV and the road it is about to drive (the mapper re-routes on what it sees). If
//!    the track is lost the UAV goes back over the UGV's last position.
//!    While escorting, a UGV that makes no progress along the path (`stall_progress_m` in
//!    `stall_timeout_s`, tracked, away from the goal) is stalled: the goal is sent again, so
//!    that the planner plans anew from where the UGV stands.
//! 4. `Done`: the tracked UGV has stayed within `goal_tolerance_m` of the goal for
//!    `goal_settle_s`; the UAV holds above it.
//!
//! Everything is in odom; times are ROS time in seconds. Nothing here reads ground truth.
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BehaviourConfig {
    /// The UGV's goal in odom: x, y (m), yaw (rad).
    pub goal: [f64; 3],
    /// Exploration ends when this fraction of the cells within this radius of the goal is mapped.
    pub goal_seen_radius_m: f64,
    pub goal_seen_fraction: f64,
    /// ... or after this long exploring (s).
    pub explore_timeout_s: f64,
    /// Escort: how far ahead of the UGV along the path the UAV holds (m).
    pub escort_ahead_m: f64,
    /// Flight altitude above the odom origin while returning and escorting (m); <= 0: the
    /// altitude the UAV had at the start.
    pub altitude_m: f64,
    /// The UAV counts as over the UGV within this horizontal distance (m).
    pub over_radius_m: f64,
    /// /ugv/odometry older than this: the track is lost (s).
    pub track_timeout_s: f64,
    /// Re-send the goal this often until the planner answers with a path (s).
    pub goal_retry_s: f64,
    /// The mission is done when the tracked UGV has been this close to the goal (m) for
    /// goal_settle_s (s) on end, tracked all along (one tracked pose near the goal, a jump of the
    /// track, is not the UGV there: it once ended a mission with the UGV 3.5 m away).
    pub goal_tolerance_m: f64,
    pub goal_settle_s: f64,
    /// ...and moved less than this (m) over that time: standing there, not driving through (a
    /// UGV that drove through the goal at 1 m/s on its path's last manoeuvre was 2 s within 1 m
    /// of it, and the mission ended with it 2.5 m away).
    pub goal_still_m: f64,
    /// Escorting, the UGV must come this much closer to the goal along the path (m) within
    /// stall_timeout_s (s), else the goal is sent again (a re-plan from the UGV); <= 0: off.
    pub stall_progress_m: f64,
    pub stall_timeout_s: f64,
}

impl Default for BehaviourConfig {
    fn default() -> Self {
        BehaviourConfig {
            goal: [0.0, 0.0, 0.0],
            goal_seen_radius_m: 6.0,
            goal_seen_fraction: 0.6,
            explore_timeout_s: 240.0,
            escort_ahead_m: 6.0,
            altitude_m: 0.0,
            over_radius_m: 4.0,
            track_timeout_s: 1.5,
            goal_retry_s: 5.0,
            goal_tolerance_m: 1.0,
            goal_settle_s: 2.0,
            goal_still_m: 0.5,
            stall_progress_m: 1.0,
            stall_timeout_s: 30.0,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    Explore,
    Return,
    Escort,
    Done,
}

impl Phase {
    pub fn name(&self) -> &'static str {
        match self {
            Phase::Explore => "explore",
            Phase::Return => "return",
            Phase::Escort => "escort",
            Phase::Done => "done",
        }
    }
}

/// What the behaviour asks for in one step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Actions {
    /// Setpoint for the UAV (x, y, z, yaw) in odom; None: pass on the explorer's.
    pub setpoint: Option<[f64; 4]>,
    /// Send the goal to the planner now.
    pub send_goal: bool,
    /// The phase changed to this one in this step.
    pub entered: Option<Phase>,
    /// The UGV made no progress along the path for stall_timeout_s: the goal is sent again
    /// (with `send_goal`); the path length it had left (m).
    pub stalled: Option<f64>,
}

#[derive(Clone, Debug)]
pub struct Behaviour {
    pub cfg: BehaviourConfig,
    pub phase: Phase,
    /// When the current phase began (s; None until the first step).
    pub since: Option<f64>,
    /// The UAV's position (odom).
    pub uav: Option<[f64; 3]>,
    start_z: Option<f64>,
    /// The UGV's last tracked pose (x, y, yaw) and when it was received.
    pub ugv: Option<([f64; 3], f64)>,
    /// The planner's path (x, y, yaw) and whether one arrived since the goal was sent.
    pub path: Vec<[f64; 3]>,
    path_answered: bool,
    goal_sent: Option<f64>,
    /// Fraction of the goal's surroundings mapped (from the semantic grid).
    pub goal_seen: f64,
    /// Since when, and from where, every tracked pose of the UGV has been within the goal
    /// tolerance and within goal_still_m of that first one.
    at_goal_since: Option<(f64, [f64; 2])>,
    /// The least path length left to the goal while escorting (m), and since when.
    progress: Option<(f64, f64)>,
}

impl Behaviour {
    pub fn new(cfg: BehaviourConfig) -> Behaviour {
        Behaviour { cfg, phase: Phase::Explore, since: None, uav: None, start_z: None, ugv: None, path: Vec::new(), path_answered: false, goal_sent: None, goal_seen: 0.0, at_goal_since: None, progress: None }
    }

    pub fn on_uav(&mut self, p: [f64; 3]) {
        self.uav = Some(p);
        self.start_z.get_or_insert(p[2]);
    }

    /// The UGV's pose from the tracker, received at `t`.
    pub fn on_ugv(&mut self, pose: [f64; 3], t: f64) {
        self.ugv = Some((pose, t));
        if (pose[0] - self.cfg.goal[0]).hypot(pose[1] - self.cfg.goal[1]) < self.cfg.goal_tolerance_m {
            let still = self.at_goal_since.is_some_and(|(_, p)| (pose[0] - p[0]).hypot(pose[1] - p[1]) < self.cfg.goal_still_m);
            if !still {
                self.at_goal_since = Some((t, [pose[0], pose[1]]));
            }
        } else {
            self.at_goal_since = None;
        }
    }

    pub fn on_path(&mut self, path: Vec<[f64; 3]>) {
        self.path_answered = self.path_answered || !path.is_empty();
        self.path = path;
    }

    /// The mapped fraction of the goal's surroundings: `known(x, y)` says whether a point is mapped.
    pub fn observe_goal_area(&mut self, step: f64, known: impl Fn(f64, f64) -> Option<bool>) {
        let r = self.cfg.goal_seen_radius_m;
        let (mut n, mut k) = (0usize, 0usize);
        let steps = (r / step).ceil() as i64;
        for i in -steps..=steps {
            for j in -steps..=steps {
                let (dx, dy) = (i as f64 * step, j as f64 * step);
                if dx.hypot(dy) > r {
                    continue;
                }
                n += 1;
                if known(self.cfg.goal[0] + dx, self.cfg.goal[1] + dy) == Some(true) {
                    k += 1;
                }
            }
        }
        self.goal_seen = if n > 0 { k as f64 / n as f64 } else { 0.0 };
    }

    fn altitude(&self) -> f64 {
        if self.cfg.altitude_m > 0.0 {
            self.cfg.altitude_m
        } else {
            self.start_z.unwrap_or(25.0)
        }
    }

    fn tracked(&self, t: f64) -> bool {
        self.ugv.is_some_and(|(_, tu)| t - tu <= self.cfg.track_timeout_s)
    }

    fn enter(&mut self, p: Phase, t: f64, a: &mut Actions) {
        self.phase = p;
        self.since = Some(t);
        a.entered = Some(p);
    }

    /// One step at time `t`.
    pub fn step(&mut self, t: f64) -> Actions {
        let mut a = Actions::default();
        if self.since.is_none() {
            self.since = Some(t);
            a.entered = Some(self.phase);
        }
        let z = self.altitude();
        let since = self.since.unwrap_or(t);
        match self.phase {
            Phase::Explore => {
                if self.goal_seen >= self.cfg.goal_seen_fraction || t - since > self.cfg.explore_timeout_s {
                    self.enter(Phase::Return, t, &mut a);
                }
            }
            Phase::Return => {
                let over = match (self.ugv, self.uav) {
                    (Some((g, _)), Some(u)) => (g[0] - u[0]).hypot(g[1] - u[1]) < self.cfg.over_radius_m,
                    _ => false,
                };
                if over && self.tracked(t) {
                    self.enter(Phase::Escort, t, &mut a);
                    self.path_answered = false;
                    self.goal_sent = None;
                }
            }
            Phase::Escort => {
                if !self.tracked(t) {
                    self.at_goal_since = None;
                } else if self.at_goal_since.is_some_and(|(s, _)| t - s >= self.cfg.goal_settle_s) {
                    self.enter(Phase::Done, t, &mut a);
                }
            }
            Phase::Done => {}
        }
        match self.phase {
            Phase::Explore => {}
            Phase::Return => {
                // over the UGV's last known position (its start if never tracked: hold)
                a.setpoint = self.ugv.map(|(g, _)| [g[0], g[1], z, g[2]]).or(self.uav.map(|u| [u[0], u[1], z, 0.0]));
            }
            Phase::Escort => {
                if !self.path_answered && self.goal_sent.is_none_or(|s| t - s >= self.cfg.goal_retry_s) {
                    a.send_goal = true;
                    self.goal_sent = Some(t);
                }
                if let Some(left) = self.stalled(t) {
                    a.send_goal = true;
                    a.stalled = Some(left);
                    self.goal_sent = Some(t);
                }
                a.setpoint = match self.ugv {
                    Some((g, _)) if self.tracked(t) && !self.path.is_empty() => {
                        let p = ahead_on_path(&self.path, [g[0], g[1]], self.cfg.escort_ahead_m);
                        Some([p[0], p[1], z, p[2]])
                    }
                    Some((g, _)) => Some([g[0], g[1], z, g[2]]),
                    None => self.uav.map(|u| [u[0], u[1], z, 0.0]),
                };
            }
            Phase::Done => {
                a.setpoint = Some([self.cfg.goal[0], self.cfg.goal[1], z, self.cfg.goal[2]]);
            }
        }
        a
    }
}

impl Behaviour {
    /// The progress watch (escorting): Some(path length left) when the UGV has not come
    /// stall_progress_m closer along the path in stall_timeout_s; the watch starts over then.
    fn stalled(&mut self, t: f64) -> Option<f64> {
        let c = &self.cfg;
        let away = self.ugv.is_some_and(|(g, _)| (g[0] - c.goal[0]).hypot(g[1] - c.goal[1]) > c.goal_tolerance_m);
        if c.stall_progress_m <= 0.0 || self.path.is_empty() || !self.tracked(t) || !away {
            self.progress = None;
            return None;
        }
        let (g, _) = self.ugv?;
        let left = length_left(&self.path, [g[0], g[1]]);
        match self.progress {
            Some((best, _)) if left <= best - c.stall_progress_m => self.progress = Some((left, t)),
            Some((_, since)) if t - since >= c.stall_timeout_s => {
                self.progress = Some((left, t));
                return Some(left);
            }
            Some(_) => {}
            None => self.progress = Some((left, t)),
        }
        None
    }
}

/// The path's length (m) from its point nearest `p` to its end.
pub fn length_left(path: &[[f64; 3]], p: [f64; 2]) -> f64 {
    let near = path
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1[0] - p[0]).hypot(a.1[1] - p[1]).total_cmp(&(b.1[0] - p[0]).hypot(b.1[1] - p[1])))
        .map_or(0, |(i, _)| i);
    path[near..].windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum()
}

/// The point `ahead` metres along `path` (arc length) from the path point nearest `p`, with the
/// path's heading there; the path's end if it is shorter.
pub fn ahead_on_path(path: &[[f64; 3]], p: [f64; 2], ahead: f64) -> [f64; 3] {
    let near = path
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1[0] - p[0]).hypot(a.1[1] - p[1]).total_cmp(&(b.1[0] - p[0]).hypot(b.1[1] - p[1])))
        .map(|(i, _)| i)
        .unwrap_or(0);
    let mut left = ahead;
    for w in path[near..].windows(2) {
        let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        if d >= left {
            let f = if d > 0.0 { left / d } else { 0.0 };
            return [w[0][0] + f * (w[1][0] - w[0][0]), w[0][1] + f * (w[1][1] - w[0][1]), w[1][2]];
        }
        left -= d;
    }
    *path.last().unwrap_or(&[p[0], p[1], 0.0])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> BehaviourConfig {
        BehaviourConfig { goal: [50.0, 0.0, 0.0], ..Default::default() }
    }

    #[test]
    fn a_ugv_making_no_progress_along_the_path_gets_its_goal_sent_again() {
        let mut b = Behaviour::new(BehaviourConfig { stall_timeout_s: 10.0, ..cfg() });
        b.phase = Phase::Escort;
        b.since = Some(0.0);
        b.on_path((0..=50).map(|i| [i as f64, 0.0, 0.0]).collect());
        // it drives for 20 s, then stands at x = 20
        let mut sent = Vec::new();
        for k in 0..600 {
            let t = k as f64 * 0.1;
            b.on_ugv([t.min(20.0), 0.0, 0.0], t);
            let a = b.step(t);
            if a.stalled.is_some() {
                assert!(a.send_goal);
                sent.push((t, a.stalled.unwrap()));
            }
        }
        // the last metre of progress ended at 19.6 s (x = 19.6 of the path's 1 m points: 30 m
        // left from x = 20); then every 10 s of standing
        assert_eq!(sent.len(), 4, "{sent:?}");
        assert!((sent[0].0 - 29.6).abs() < 0.15 && (sent[0].1 - 30.0).abs() < 1e-9, "{sent:?}");
        assert!(sent.windows(2).all(|w| (w[1].0 - w[0].0 - 10.0).abs() < 0.15), "{sent:?}");
        // not while it is not tracked, nor at the goal, nor with the watch off
        let mut off = Behaviour::new(BehaviourConfig { stall_progress_m: 0.0, ..cfg() });
        off.phase = Phase::Escort;
        off.on_path(b.path.clone());
        off.on_ugv([20.0, 0.0, 0.0], 0.0);
        assert!((0..400).all(|k| { off.on_ugv([20.0, 0.0, 0.0], k as f64 * 0.1); off.step(k as f64 * 0.1).stalled.is_none() }));
    }

    #[test]
    fn explore_return_escort_done() {
        let mut b = Behaviour::new(cfg());
        b.on_uav([0.0, 0.0, 25.0]);
        b.on_ugv([0.0, 0.0, 0.0], 0.0);
        let a = b.step(0.0);
        assert_eq!((b.phase, a.entered, a.setpoint), (Phase::Explore, Some(Phase::Explore), None), "exploring: the explorer's setpoints");
        // the UAV flies off, the goal area gets mapped
        b.on_uav([45.0, 2.0, 25.0]);
        b.observe_goal_area(0.25, |x, _| Some(x < 50.0));
        assert!(b.goal_seen > 0.4 && b.goal_seen < 0.6, "{}", b.goal_seen);
        assert_eq!(b.step(10.0).entered, None);
        b.observe_goal_area(0.25, |_, _| Some(true));
        let a = b.step(11.0);
        assert_eq!(a.entered, Some(Phase::Return));
        assert_eq!(a.setpoint, Some([0.0, 0.0, 25.0, 0.0]), "back over the UGV's last position");
        // over it, but the track is old: wait for the tracker
        b.on_uav([1.0, 1.0, 25.0]);
        assert_eq!(b.step(30.0).entered, None);
        b.on_ugv([0.2, 0.0, 0.0], 30.0);
        let a = b.step(30.1);
        assert_eq!(a.entered, Some(Phase::Escort));
        assert!(a.send_goal, "the goal goes to the planner");
        assert!(!b.step(31.0).send_goal && b.step(35.2).send_goal, "re-sent until a path comes");
        let path: Vec<[f64; 3]> = (0..=200).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        b.on_path(path);
        b.on_ugv([10.0, 0.1, 0.0], 40.0);
        let a = b.step(40.1);
        assert!(!a.send_goal && !b.step(50.0).send_goal);
        let sp = a.setpoint.unwrap();
        assert!((sp[0] - 16.0).abs() < 0.3 && sp[1].abs() < 1e-9 && sp[2] == 25.0, "6 m ahead on the path: {sp:?}");
        // the track is lost: back over the UGV's last position
        let sp = b.step(42.0).setpoint.unwrap();
        assert!((sp[0] - 10.0).abs() < 1e-9);
        // at the goal: done once it has stayed there, tracked, for goal_settle_s (2 s)
        b.on_ugv([49.5, 0.2, 0.0], 90.0);
        assert_eq!(b.step(90.0).entered, None);
        b.on_ugv([49.6, 0.2, 0.0], 91.0);
        assert_eq!(b.step(91.0).entered, None);
        // a tracked pose off the goal in between starts the wait again
        b.on_ugv([45.0, 0.0, 0.0], 91.5);
        assert_eq!(b.step(91.5).entered, None);
        b.on_ugv([49.6, 0.2, 0.0], 92.0);
        assert_eq!(b.step(93.5).entered, None, "1.5 s since it came back");
        b.on_ugv([49.6, 0.2, 0.0], 94.0);
        assert_eq!(b.step(94.0).entered, Some(Phase::Done));
        // driving through the goal is not being there: 2 s within 1 m of it, moving on
        let mut c = Behaviour::new(cfg());
        c.phase = Phase::Escort;
        c.on_uav([50.0, 0.0, 25.0]);
        for i in 0..=20 {
            let t = 100.0 + 0.1 * i as f64;
            c.on_ugv([49.0 + 0.1 * i as f64, 0.0, 0.0], t);
            assert_eq!(c.phase, Phase::Escort);
            assert_ne!(c.step(t).entered, Some(Phase::Done), "driving through at 1 m/s, at {t} s");
        }
        // and standing there after is
        c.on_ugv([50.9, 0.0, 0.0], 102.1);
        c.on_ugv([50.9, 0.1, 0.0], 104.2);
        assert_eq!(c.step(104.2).entered, Some(Phase::Done));
        assert_eq!(b.step(95.0).setpoint, Some([50.0, 0.0, 25.0, 0.0]));
    }

    #[test]
    fn exploration_times_out_and_the_path_end_is_the_farthest_escort_point() {
        let mut b = Behaviour::new(BehaviourConfig { explore_timeout_s: 5.0, altitude_m: 30.0, ..cfg() });
        b.step(100.0);
        assert_eq!(b.step(104.0).entered, None);
        let a = b.step(105.5);
        assert_eq!(a.entered, Some(Phase::Return));
        assert_eq!(a.setpoint, None, "no UAV or UGV pose yet: nothing to fly to");
        let path = vec![[0.0, 0.0, 0.0], [3.0, 0.0, 0.5]];
        assert_eq!(ahead_on_path(&path, [0.0, 0.0], 10.0), [3.0, 0.0, 0.5]);
        assert_eq!(ahead_on_path(&[], [1.0, 2.0], 10.0), [1.0, 2.0, 0.0]);
        // unknown cells (outside the grid) do not count as mapped
        b.observe_goal_area(0.5, |_, _| None);
        assert_eq!(b.goal_seen, 0.0);
    }
}
