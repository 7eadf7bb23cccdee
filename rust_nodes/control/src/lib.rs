//! UGV control (see README.md): regulated pure pursuit as nav2's RegulatedPurePursuitController
//! does it, for a car-like UGV on a Reeds-Shepp path with cusps, and the watchdog that stops the
//! UGV when its inputs go stale. No ROS here: pure_pursuit_node is the thin adapter.
use serde::{Deserialize, Serialize};

pub type Pose2 = [f64; 3];

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PursuitConfig {
    /// Cruise speed (m/s) and the UGV's limits.
    pub desired_speed: f64,
    pub max_speed: f64,
    pub reverse_speed: f64,
    pub max_yaw_rate: f64,
    /// Lookahead = speed * lookahead_time, clamped to [min_lookahead, max_lookahead] (m).
    pub lookahead_time: f64,
    pub min_lookahead: f64,
    pub max_lookahead: f64,
    /// Below this turning radius of the path ahead the speed is scaled down by radius / this (m).
    pub regulated_min_radius: f64,
    /// Cost of the cell under the UGV above which the speed is scaled down (to 50 % at lethal).
    pub cost_slowdown_from: f64,
    /// Speed is scaled by distance / approach_distance near the goal (and near a cusp), not below
    /// min_approach_speed; the goal is reached within goal_tolerance (m).
    pub approach_distance: f64,
    pub min_approach_speed: f64,
    pub goal_tolerance: f64,
    /// With this > 0 (m/s^2) the speed within approach_distance of the piece's end is instead
    /// what braking at this rate to the end allows, sqrt(2 approach_decel distance): the
    /// linear law's speed falls with the distance, so the UGV's distance decays exponentially
    /// (1.33 s time constant at 1.5 m/s over 2 m) and it creeps the last decimetres at
    /// min_approach_speed. The planner's stop pose assumes its replan_brake_mps2 (0.8). 0 (the
    /// default): the linear law (why: docs/planning.md, "Defaults").
    pub approach_decel: f64,
    /// A cusp is reached within cusp_tolerance (m), or once it is behind (m): tighter than the
    /// goal's, since a piece left short is a heading error the next one starts with (0.3 m
    /// short of the cusp on a 3 m arc is 0.1 rad, and a three-point turn has two cusps).
    pub cusp_tolerance: f64,
    /// Minimum turning radius (m): the curvature command is clamped to its inverse.
    pub turning_radius: f64,
    /// Curvature feed-forward (0 = the plain pure pursuit law, 1 = full): the command is the arc
    /// to the lookahead point plus this times (the path's own curvature at the nearest point
    /// minus the arc that the same lookahead point gives from that point on the path). On the
    /// path it commands the path's curvature, so the UGV does not turn early into a curve
    /// (pure pursuit's corner cutting at every change of curvature); off it, the difference of
    /// the two arcs is pure pursuit's own correction.
    pub curvature_feedforward: f64,
    /// The path's curvature is its heading change over this much of it (m) from the nearest point.
    pub curvature_window: f64,
    /// Collision guard: the UGV stops where its path, from where it is to guard_distance (m)
    /// along it, has a pose on a cell costing guard_cost or more (100: the UGV's centre would be
    /// over an obstacle or lethal snow; 99 would be the body touching it, as the costmap's
    /// inscribed radius is the body's, but the TEB's band may pass that close). The planner
    /// re-plans a blocked path, but the map can change under the UGV faster than that (a drift
    /// forming ahead) and the local trajectory is not the planner's. 0: off. The
    /// distance is what stopping from max speed takes (2.5 m/s at 0.8 m/s^2 after 0.3 s is
    /// 4.7 m; at the 1.5 m/s cruise 2.3 m) plus a margin.
    pub guard_cost: i8,
    pub guard_distance: f64,
    /// Caution: while the path within caution_distance (m) ahead has a pose on a cell where
    /// the map sees snow rising (semantic RISING, mapper cost.rise_caution_m) or on a cell the
    /// guard stops for (the re-plan round it not here yet), the speed is at most
    /// caution_speed (m/s): the rise is seen earlier than it is lethal. The limit holds
    /// caution_hold_s (s) after the path last did so, since a re-plan round the risen snow
    /// takes the path off the rising cells while the UGV is still beside them.
    /// caution_distance 0: off. Why: docs/planning.md, "Defaults".
    pub caution_distance: f64,
    pub caution_speed: f64,
    pub caution_hold_s: f64,
}

impl Default for PursuitConfig {
    fn default() -> Self {
        PursuitConfig {
            desired_speed: 1.5,
            max_speed: 2.5,
            reverse_speed: 0.8,
            max_yaw_rate: 1.0,
            lookahead_time: 1.5,
            min_lookahead: 1.2,
            max_lookahead: 4.0,
            regulated_min_radius: 6.0,
            cost_slowdown_from: 50.0,
            approach_distance: 2.0,
            min_approach_speed: 0.15,
            goal_tolerance: 0.3,
            approach_decel: 0.0,
            cusp_tolerance: 0.1,
            turning_radius: 1.96,
            curvature_feedforward: 1.0,
            curvature_window: 0.5,
            guard_cost: 100,
            guard_distance: 2.5,
            caution_distance: 6.0,
            caution_speed: 0.5,
            caution_hold_s: 3.0,
        }
    }
}

/// One command.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command {
    pub linear: f64,
    pub angular: f64,
    /// The goal was reached (the command is zero).
    pub done: bool,
    /// Cross-track distance from the UGV to the path (m).
    pub cross_track: f64,
    /// The piece being followed is driven backwards.
    pub reversing: bool,
}

impl Command {
    /// The command at no more than `speed` (m/s): linear and angular scaled together, so the
    /// arc is the same.
    pub fn limited(self, speed: f64) -> Command {
        let v = self.linear.abs();
        if v <= speed || !(v > 0.0) {
            return self;
        }
        let k = speed.max(0.0) / v;
        Command { linear: self.linear * k, angular: self.angular * k, ..self }
    }
}

/// The pursuit state: the path split at its cusps, the segment being followed.
#[derive(Clone, Debug, Default)]
pub struct Pursuit {
    pub cfg: PursuitConfig,
    segments: Vec<(Vec<Pose2>, bool)>,
    seg: usize,
    idx: usize,
    /// The path as given.
    path: Vec<Pose2>,
}

/// Split a dense path at its cusps into (poses, forward) pieces.
pub fn split_at_cusps(path: &[Pose2]) -> Vec<(Vec<Pose2>, bool)> {
    let dir = |a: &Pose2, b: &Pose2| ((b[0] - a[0]) * a[2].cos() + (b[1] - a[1]) * a[2].sin()) >= 0.0;
    let mut out: Vec<(Vec<Pose2>, bool)> = Vec::new();
    for w in path.windows(2) {
        let f = dir(&w[0], &w[1]);
        match out.last_mut() {
            Some((poses, fw)) if *fw == f => poses.push(w[1]),
            _ => out.push((vec![w[0], w[1]], f)),
        }
    }
    if out.is_empty() && !path.is_empty() {
        out.push((vec![path[0]], true));
    }
    out
}

fn dist(a: &Pose2, b: &Pose2) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

impl Pursuit {
    pub fn new(cfg: PursuitConfig) -> Pursuit {
        Pursuit { cfg, ..Default::default() }
    }

    /// A new path (the planner's, or a TEB trajectory's poses): following restarts at its
    /// start, unless it is the rest of the current one (the same poses from some index on, as
    /// teb_node sends the global path's rest at cusps every cycle): then it goes on where it is,
    /// on the same piece (restarting at the first piece each time had the UGV rock at a cusp,
    /// switching to the next piece and back every 0.2 s).
    pub fn set_path(&mut self, path: &[Pose2]) {
        let old_pos = (self.seg, self.idx);
        let k = (path.len() <= self.path.len() && !path.is_empty() && self.path[self.path.len() - path.len()..] == *path)
            .then(|| self.path.len() - path.len());
        let old_starts = self.piece_starts();
        self.segments = split_at_cusps(path);
        self.path = path.to_vec();
        (self.seg, self.idx) = (0, 0);
        if let Some(k) = k {
            // the old piece that the new path's first piece is the rest of (the later one at a cusp)
            let s0 = old_starts.iter().rposition(|&s| s <= k).unwrap_or(0);
            if old_pos.0 >= s0 && old_pos.0 - s0 < self.segments.len() {
                self.seg = old_pos.0 - s0;
                self.idx = if old_pos.0 == s0 { old_pos.1.saturating_sub(k - old_starts[s0]) } else { old_pos.1 };
                self.idx = self.idx.min(self.segments[self.seg].0.len().saturating_sub(1));
            }
        }
    }

    /// The index in the path of each piece's first pose (pieces share their cusp pose).
    fn piece_starts(&self) -> Vec<usize> {
        let mut at = 0;
        self.segments
            .iter()
            .map(|(poses, _)| {
                let s = at;
                at += poses.len().saturating_sub(1);
                s
            })
            .collect()
    }

    /// Distance along the path (m, from the pose being followed) to its first pose on a cell
    /// costing `guard_cost` or more, if that is within `guard_distance`; `cost_at` gives the
    /// costmap at a point (None: outside the map or unknown, which does not block).
    pub fn blocked_ahead(&self, cost_at: impl Fn(f64, f64) -> Option<i8>) -> Option<f64> {
        let c = &self.cfg;
        if c.guard_cost <= 0 {
            return None;
        }
        self.first_ahead(c.guard_distance, |x, y| cost_at(x, y).is_some_and(|v| v >= c.guard_cost))
    }

    /// Distance along the path to its first pose within `caution_distance` where `caution_at`
    /// says so (snow rising there, or blocked: `PursuitConfig::caution_distance`).
    pub fn caution_ahead(&self, caution_at: impl Fn(f64, f64) -> bool) -> Option<f64> {
        if !(self.cfg.caution_distance > 0.0) {
            return None;
        }
        self.first_ahead(self.cfg.caution_distance, caution_at)
    }

    /// Distance along the path (m, from the pose being followed) to its first pose within
    /// `distance` where `flagged` holds, the poses from the UGV on that are flagged already
    /// left out: it is there, and the path leads it out (the planner clears the UGV's own
    /// footprint the same way).
    fn first_ahead(&self, distance: f64, flagged: impl Fn(f64, f64) -> bool) -> Option<f64> {
        let mut along = 0.0;
        let mut prev: Option<Pose2> = None;
        let mut leaving = true;
        for (si, (poses, _)) in self.segments.iter().enumerate().skip(self.seg) {
            let from = if si == self.seg { self.idx.min(poses.len().saturating_sub(1)) } else { 0 };
            for p in &poses[from..] {
                if let Some(q) = prev {
                    along += dist(&q, p);
                }
                if along > distance {
                    return None;
                }
                let hit = flagged(p[0], p[1]);
                if hit && !leaving {
                    return Some(along);
                }
                leaving &= hit;
                prev = Some(*p);
            }
        }
        None
    }

    /// The piece being followed and how many there are.
    pub fn piece(&self) -> (usize, usize) {
        (self.seg, self.segments.len())
    }

    pub fn has_path(&self) -> bool {
        !self.segments.is_empty()
    }

    /// Distance from a point to the current piece's polyline (m), and the nearest index.
    fn nearest(&self, p: &Pose2) -> (usize, f64) {
        let poses = &self.segments[self.seg].0;
        let mut best = (self.idx, f64::MAX);
        let end = (self.idx + 80).min(poses.len());
        for i in self.idx..end {
            let d = if i + 1 < poses.len() { point_segment(p, &poses[i], &poses[i + 1]) } else { dist(p, &poses[i]) };
            if d < best.1 {
                best = (i, d);
            }
        }
        best
    }

    /// The command for the UGV at `pose` moving at `speed` (m/s, signed), with the cost of the
    /// cell under it (`cost`, None unknown).
    pub fn command(&mut self, pose: Pose2, speed: f64, cost: Option<f64>) -> Command {
        let c = self.cfg.clone();
        if self.segments.is_empty() {
            return Command { done: true, ..Default::default() };
        }
        let (i, xt) = self.nearest(&pose);
        self.idx = i;
        let (poses, forward) = (&self.segments[self.seg].0, self.segments[self.seg].1);
        let end = *poses.last().unwrap();
        let last_piece = self.seg + 1 == self.segments.len();
        let to_end = dist(&pose, &end);
        // the end of a piece: the goal, or a cusp where the UGV stops and changes direction
        let along_end = {
            let (s, co) = end[2].sin_cos();
            let (dx, dy) = (end[0] - pose[0], end[1] - pose[1]);
            (dx * co + dy * s) * if forward { 1.0 } else { -1.0 }
        };
        // reached, or passed (the end is behind). (Also "the nearest pose is one of the piece's
        // last two" once: that skipped short pieces, the metre of backing up in a three-point
        // turn, whose few poses are all last.)
        let tolerance = if last_piece { c.goal_tolerance } else { c.cusp_tolerance };
        if to_end < tolerance || (along_end < 0.0 && to_end < c.max_lookahead) {
            if last_piece {
                return Command { done: true, cross_track: xt, ..Default::default() };
            }
            self.seg += 1;
            self.idx = 0;
            return Command { cross_track: xt, ..Default::default() };
        }
        // lookahead point: the first pose at least L ahead along the piece (or its end)
        let l = (speed.abs() * c.lookahead_time).clamp(c.min_lookahead, c.max_lookahead);
        let mut target = end;
        let mut acc = 0.0;
        for k in i..poses.len().saturating_sub(1) {
            acc += dist(&poses[k], &poses[k + 1]);
            if dist(&pose, &poses[k + 1]) >= l || acc >= 2.0 * l {
                target = poses[k + 1];
                break;
            }
        }
        let kappa_max = 1.0 / c.turning_radius;
        let mut kappa = arc_curvature(&pose, &target, forward);
        if c.curvature_feedforward != 0.0 {
            // the point of the path nearest the UGV, with the path's heading there
            let reference = project(&pose, poses, i);
            let on_path = arc_curvature(&reference, &target, forward);
            let path_kappa = path_curvature(poses, i, c.curvature_window, forward);
            kappa += c.curvature_feedforward * (path_kappa - on_path);
        }
        let kappa = kappa.clamp(-kappa_max, kappa_max);
        // regulated speed: curvature, cost, approach to the piece's end
        let mut v = if forward { c.desired_speed } else { c.reverse_speed };
        let radius = 1.0 / kappa.abs().max(1e-9);
        if radius < c.regulated_min_radius {
            v *= radius / c.regulated_min_radius;
        }
        if let Some(cost) = cost {
            if cost > c.cost_slowdown_from {
                v *= 1.0 - 0.5 * ((cost - c.cost_slowdown_from) / (100.0 - c.cost_slowdown_from)).clamp(0.0, 1.0);
            }
        }
        if to_end < c.approach_distance {
            if c.approach_decel > 0.0 {
                v = v.min((2.0 * c.approach_decel * to_end).sqrt());
            } else {
                v *= to_end / c.approach_distance;
            }
        }
        v = v.max(c.min_approach_speed).min(c.max_speed);
        let signed_v = if forward { v } else { -v };
        // the yaw rate that follows the arc at that speed: w = v kappa (reversing, v < 0: the
        // target's side seen along the motion is the other one, which the sign of v gives)
        let w = (signed_v * kappa).clamp(-c.max_yaw_rate, c.max_yaw_rate);
        Command { linear: signed_v, angular: w, done: false, cross_track: xt, reversing: !forward }
    }
}

/// Curvature of the arc from `pose` (tangent to its heading, or to its reverse when reversing)
/// through `target`, as the yaw change per signed metre driven (w = v kappa).
fn arc_curvature(pose: &Pose2, target: &Pose2, forward: bool) -> f64 {
    let (s, co) = pose[2].sin_cos();
    let (dx, dy) = (target[0] - pose[0], target[1] - pose[1]);
    let (mut x, y) = (dx * co + dy * s, -dx * s + dy * co);
    if !forward {
        x = -x;
    }
    2.0 * y / (x * x + y * y).max(1e-6)
}

/// The projection of `p` on the piece's segment `i` -> `i + 1`, with the heading interpolated.
fn project(p: &Pose2, poses: &[Pose2], i: usize) -> Pose2 {
    if i + 1 >= poses.len() {
        return poses[poses.len() - 1];
    }
    let (a, b) = (&poses[i], &poses[i + 1]);
    let t = segment_param(p, a, b);
    let dh = snow_common::frames::wrap_angle(b[2] - a[2]);
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), snow_common::frames::wrap_angle(a[2] + t * dh)]
}

/// The piece's curvature from pose `i` over the next `window` metres (yaw change per signed
/// metre: negative distance when the piece is driven backwards); 0 at the piece's end.
fn path_curvature(poses: &[Pose2], i: usize, window: f64, forward: bool) -> f64 {
    let (mut acc, mut dyaw) = (0.0, 0.0);
    for k in i..poses.len().saturating_sub(1) {
        acc += dist(&poses[k], &poses[k + 1]);
        dyaw += snow_common::frames::wrap_angle(poses[k + 1][2] - poses[k][2]);
        if acc >= window {
            break;
        }
    }
    if acc < 1e-6 {
        return 0.0;
    }
    dyaw / if forward { acc } else { -acc }
}

/// Where the point of segment a -> b nearest `p` lies along it (0 at a, 1 at b).
fn segment_param(p: &Pose2, a: &Pose2, b: &Pose2) -> f64 {
    let (vx, vy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = vx * vx + vy * vy;
    if l2 < 1e-12 { 0.0 } else { (((p[0] - a[0]) * vx + (p[1] - a[1]) * vy) / l2).clamp(0.0, 1.0) }
}

fn point_segment(p: &Pose2, a: &Pose2, b: &Pose2) -> f64 {
    let t = segment_param(p, a, b);
    let (vx, vy) = (b[0] - a[0], b[1] - a[1]);
    (p[0] - a[0] - t * vx).hypot(p[1] - a[1] - t * vy)
}

/// Cross-track distance from a point to a whole path polyline (m).
pub fn cross_track(path: &[Pose2], p: &Pose2) -> f64 {
    if path.len() == 1 {
        return dist(p, &path[0]);
    }
    path.windows(2).map(|w| point_segment(p, &w[0], &w[1])).fold(f64::INFINITY, f64::min)
}

/// The safety watchdog: the command is zero when an input that streams is stale (the UGV's
/// odometry, the link's heartbeat: older than `timeout`), there is no path yet, or the track is
/// reported lost. A path is a plan, published on change (latched): it holds until the next one
/// however old it is.
#[derive(Clone, Debug)]
pub struct Watchdog {
    pub timeout: f64,
    /// The time between two checks (s; the command period): an input is judged stale when it
    /// will be older than `timeout` by the next check, so that the stop comes within `timeout`
    /// of the last message received, not up to a period after.
    pub period: f64,
    /// Last time (s) each input was heard: odometry, trajectory/path, link heartbeat.
    pub odom: Option<f64>,
    pub path: Option<f64>,
    pub link: Option<f64>,
    /// The link is required (a heartbeat topic exists); without it only odometry counts.
    pub need_link: bool,
    pub tracking: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    NoOdometry,
    StaleOdometry,
    NoPath,
    LinkDown,
    TrackLost,
    /// The path just ahead crosses an obstacle or lethal snow on the costmap (the collision guard).
    PathBlocked,
}

impl Watchdog {
    pub fn new(timeout: f64, period: f64, need_link: bool) -> Watchdog {
        Watchdog { timeout, period, odom: None, path: None, link: None, need_link, tracking: true }
    }
    /// None: drive; Some(reason): stop.
    pub fn check(&self, now: f64) -> Option<StopReason> {
        let stale = |t: Option<f64>| t.map(|t| now + self.period - t > self.timeout);
        match stale(self.odom) {
            None => return Some(StopReason::NoOdometry),
            Some(true) => return Some(StopReason::StaleOdometry),
            _ => {}
        }
        if !self.tracking {
            return Some(StopReason::TrackLost);
        }
        if self.path.is_none() {
            return Some(StopReason::NoPath);
        }
        if self.need_link && stale(self.link) != Some(false) {
            return Some(StopReason::LinkDown);
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_common::frames::wrap_angle;

    /// Drive a kinematic car (min radius 1.96 m) with the controller along a path.
    fn drive(path: &[Pose2], start: Pose2, steps: usize) -> (Pose2, f64, f64, bool) {
        drive_with(PursuitConfig::default(), path, start, steps)
    }

    fn drive_with(cfg: PursuitConfig, path: &[Pose2], start: Pose2, steps: usize) -> (Pose2, f64, f64, bool) {
        let mut p = Pursuit::new(cfg);
        p.set_path(path);
        let (mut s, mut v) = (start, 0.0);
        let (mut sum2, mut n, mut worst) = (0.0f64, 0.0f64, 0.0f64);
        let dt = 0.05;
        for _ in 0..steps {
            let c = p.command(s, v, Some(1.0));
            if c.done {
                return (s, (sum2 / n.max(1.0)).sqrt(), worst, true);
            }
            // acceleration limit 1 m/s^2, yaw rate from the bicycle's steering limit
            v += (c.linear - v).clamp(-dt, dt);
            let w = if c.linear.abs() > 1e-6 { c.angular / c.linear * v } else { 0.0 };
            let w = w.clamp(-v.abs() / 1.96, v.abs() / 1.96);
            s = [s[0] + v * s[2].cos() * dt, s[1] + v * s[2].sin() * dt, wrap_angle(s[2] + w * dt)];
            let e = cross_track(path, &s);
            sum2 += e * e;
            n += 1.0;
            worst = worst.max(e);
        }
        (s, (sum2 / n).sqrt(), worst, false)
    }

    /// Forward 6 m along x, a cusp, back 4 m along the same line (heading unchanged).
    fn cusp_path() -> Vec<Pose2> {
        let mut path: Vec<Pose2> = (0..=24).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        path.extend((1..=16).map(|i| [6.0 - i as f64 * 0.25, 0.0, 0.0]));
        path
    }

    fn arc_path() -> Vec<Pose2> {
        // straight 10 m, then a 8 m radius left turn of 90 degrees, then straight 10 m
        let mut v = Vec::new();
        for i in 0..=40 {
            v.push([i as f64 * 0.25, 0.0, 0.0]);
        }
        for i in 1..=50 {
            let a = i as f64 / 50.0 * std::f64::consts::FRAC_PI_2;
            v.push([10.0 + 8.0 * a.sin(), 8.0 - 8.0 * a.cos(), a]);
        }
        for i in 1..=40 {
            v.push([18.0, 8.0 + i as f64 * 0.25, std::f64::consts::FRAC_PI_2]);
        }
        v
    }

    #[test]
    fn follows_a_curved_path_and_stops_at_the_goal() {
        let path = arc_path();
        let (end, rms, max, done) = drive(&path, [0.0, 0.3, 0.0], 2000);
        assert!(done, "did not reach the goal");
        assert!(dist(&end, path.last().unwrap()) < 0.35);
        assert!(rms < 0.15 && max < 0.4, "cross-track rms {rms:.3} max {max:.3}");
    }

    /// Straight 10 m, a 90 degree turn of `r` metres, straight 10 m (poses every 0.25 m).
    fn turn_path(r: f64) -> Vec<Pose2> {
        let mut v: Vec<Pose2> = (0..=40).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        let n = (r * std::f64::consts::FRAC_PI_2 / 0.25).ceil() as usize;
        for i in 1..=n {
            let a = i as f64 / n as f64 * std::f64::consts::FRAC_PI_2;
            v.push([10.0 + r * a.sin(), r - r * a.cos(), a]);
        }
        v.extend((1..=40).map(|i| [10.0 + r, r + i as f64 * 0.25, std::f64::consts::FRAC_PI_2]));
        v
    }

    #[test]
    fn curvature_feedforward_stops_the_corner_cutting() {
        // the planner's 3 m arcs: plain pure pursuit turns in early and cuts the corner
        let path = turn_path(3.0);
        let plain = PursuitConfig { curvature_feedforward: 0.0, ..Default::default() };
        let (_, rms0, max0, done0) = drive_with(plain, &path, path[0], 3000);
        let (_, rms1, max1, done1) = drive(&path, path[0], 3000);
        assert!(done0 && done1);
        assert!(max1 < 0.1 && rms1 < 0.04, "with feed-forward: rms {rms1:.3} max {max1:.3}");
        assert!(max0 > 2.0 * max1, "plain {max0:.3} vs feed-forward {max1:.3} (rms {rms0:.3} / {rms1:.3})");
        // in reverse too
        let mut back = path.clone();
        back.reverse();
        let (_, _, maxb, doneb) = drive(&back, back[0], 4000);
        assert!(doneb && maxb < 0.15, "reversing max {maxb:.3}");
        // and it still pulls the UGV onto the path from 0.5 m off
        let (end, _, _, done) = drive(&path, [0.0, 0.5, 0.0], 3000);
        assert!(done && dist(&end, path.last().unwrap()) < 0.35);
    }

    #[test]
    fn a_short_piece_between_two_cusps_is_driven() {
        // forward 5 m, back 0.8 m (two poses), forward 6 m along the x axis
        let mut path: Vec<Pose2> = (0..=20).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        path.extend([[4.6, 0.0, 0.0], [4.2, 0.0, 0.0]]);
        path.extend((1..=24).map(|i| [4.2 + i as f64 * 0.25, 0.0, 0.0]));
        assert_eq!(split_at_cusps(&path).len(), 3);
        let mut p = Pursuit::new(PursuitConfig::default());
        p.set_path(&path);
        let (mut s, mut v, mut backed, mut least) = ([0.0, 0.0, 0.0], 0.0f64, false, f64::MAX);
        for _ in 0..3000 {
            let c = p.command(s, v, None);
            if c.done {
                break;
            }
            backed |= c.linear < 0.0;
            if backed {
                least = least.min(s[0]);
            }
            v += (c.linear - v).clamp(-0.05, 0.05);
            s = [s[0] + v * s[2].cos() * 0.05, s[1] + v * s[2].sin() * 0.05, s[2]];
        }
        assert!(backed && least < 4.55, "the 0.8 m reverse piece was skipped (back to x = {least:.2})");
        assert!((s[0] - 10.2).abs() < 0.4, "ended at {s:?}");
    }

    #[test]
    fn the_rest_of_the_path_again_keeps_the_piece() {
        // forward 5 m then back 4 m; at the cusp the UGV has switched to the reverse piece
        let mut path: Vec<Pose2> = (0..=20).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        path.extend((1..=16).map(|i| [5.0 - i as f64 * 0.25, 0.0, 0.0]));
        let mut p = Pursuit::new(PursuitConfig::default());
        p.set_path(&path);
        for k in 0..=19 {
            p.command(path[k], 0.5, None);
        }
        p.command([4.95, 0.0, 0.0], 0.1, None);
        assert_eq!(p.piece(), (1, 2), "switched to the reverse piece");
        // the rest of the same path from a pose before the cusp: still reversing
        p.set_path(&path[19..]);
        assert_eq!(p.piece(), (1, 2));
        let c = p.command([4.95, 0.0, 0.0], 0.0, None);
        assert!(c.linear < 0.0, "went back to the forward piece: {c:?}");
        // the rest from the cusp on, and again the very same rest: the reverse piece
        p.set_path(&path[20..]);
        assert_eq!(p.piece(), (0, 1));
        p.set_path(&path[20..]);
        assert!(p.command([4.9, 0.0, 0.0], -0.2, None).linear < 0.0);
        // another path: from its start
        let other: Vec<Pose2> = (0..=20).map(|i| [i as f64 * 0.25, 1.0, 0.0]).collect();
        p.set_path(&other);
        assert_eq!(p.piece(), (0, 1));
        assert!(p.command([0.0, 1.0, 0.0], 0.0, None).linear > 0.0);
    }

    #[test]
    fn the_guard_stops_for_an_obstacle_just_ahead_on_the_path() {
        // a straight path along x; an obstacle (or lethal snow) where `lethal` says
        let path: Vec<Pose2> = (0..80).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        let at = |lethal: (f64, f64)| move |x: f64, _y: f64| Some(if x >= lethal.0 && x < lethal.1 { 100i8 } else { 1 });
        let mut p = Pursuit::new(PursuitConfig::default());
        p.set_path(&path);
        p.command([0.0, 0.0, 0.0], 1.5, None);
        let d = p.blocked_ahead(at((2.0, 2.5))).expect("2 m ahead: within the guard's 2.5 m");
        assert!((d - 2.0).abs() < 0.01, "{d}");
        assert_eq!(p.blocked_ahead(at((4.0, 5.0))), None, "4 m ahead: the planner's to re-plan");
        assert_eq!(p.blocked_ahead(|_, _| None), None, "unknown cells do not block");
        // the UGV on a lethal cell (its own footprint, the snow under it) is led out by the path
        assert_eq!(p.blocked_ahead(at((-1.0, 0.6))), None);
        // further along the path the pose followed moves on, and so does the guard's window
        p.command([3.0, 0.0, 0.0], 1.5, None);
        assert_eq!(p.blocked_ahead(at((2.0, 2.5))), None, "behind the UGV");
        assert!(p.blocked_ahead(at((5.0, 5.5))).is_some());
        let mut off = Pursuit::new(PursuitConfig { guard_cost: 0, ..Default::default() });
        off.set_path(&path);
        off.command([0.0, 0.0, 0.0], 1.5, None);
        assert_eq!(off.blocked_ahead(at((2.0, 2.5))), None, "guard_cost 0: off");
    }

    #[test]
    fn caution_looks_further_than_the_guard_and_limits_the_speed_on_the_same_arc() {
        let path: Vec<Pose2> = (0..80).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        let rising = |from: f64, to: f64| move |x: f64, _y: f64| x >= from && x < to;
        let mut p = Pursuit::new(PursuitConfig::default());
        p.set_path(&path);
        p.command([0.0, 0.0, 0.0], 1.5, None);
        let d = p.caution_ahead(rising(5.0, 6.0)).expect("5 m ahead: within caution_distance 6 m");
        assert!((d - 5.0).abs() < 0.01, "{d}");
        assert_eq!(p.caution_ahead(rising(7.0, 8.0)), None, "7 m ahead: not yet");
        assert_eq!(p.caution_ahead(rising(-1.0, 0.6)), None, "what the UGV stands on, the path leads out of");
        let mut off = Pursuit::new(PursuitConfig { caution_distance: 0.0, ..Default::default() });
        off.set_path(&path);
        off.command([0.0, 0.0, 0.0], 1.5, None);
        assert_eq!(off.caution_ahead(rising(5.0, 6.0)), None, "caution_distance 0: off");
        // the limit keeps the arc: angular / linear unchanged
        let c = Command { linear: 1.5, angular: 0.3, ..Default::default() };
        let l = c.limited(0.5);
        assert!((l.linear - 0.5).abs() < 1e-12 && (l.angular - 0.1).abs() < 1e-12, "{l:?}");
        let r = Command { linear: -0.8, angular: 0.2, reversing: true, ..Default::default() }.limited(0.5);
        assert!((r.linear + 0.5).abs() < 1e-12 && (r.angular - 0.125).abs() < 1e-12 && r.reversing, "{r:?}");
        assert_eq!(Command { linear: 0.3, ..Default::default() }.limited(0.5).linear, 0.3, "slower already");
    }

    #[test]
    fn a_cusp_is_driven_to_closer_than_the_goal() {
        // forward 6 m along x, a cusp, back 4 m: the pursuit turns to the reverse piece only
        // within cusp_tolerance of the cusp (or past it), not within the goal's 0.3 m
        let path = cusp_path();
        let cfg = PursuitConfig::default();
        assert!(cfg.cusp_tolerance < cfg.goal_tolerance);
        let mut p = Pursuit::new(cfg.clone());
        p.set_path(&path);
        let c = p.command([5.8, 0.0, 0.0], 0.1, None);
        assert!(c.linear > 0.0 && p.piece().0 == 0, "0.2 m short of the cusp it drives on: {c:?}");
        p.command([5.95, 0.0, 0.0], 0.1, None);
        assert_eq!(p.piece().0, 1, "within 0.1 m: the reverse piece");
        // laterally off, past the cusp's line: the reverse piece too
        let mut p = Pursuit::new(cfg.clone());
        p.set_path(&path);
        p.command([6.05, 0.3, 0.0], 0.1, None);
        assert_eq!(p.piece().0, 1);
        // the goal: within 0.3 m
        let mut p = Pursuit::new(cfg);
        p.set_path(&path[..=24]);
        assert!(p.command([5.8, 0.0, 0.0], 0.1, None).done);
    }

    #[test]
    fn the_ugv_brakes_to_a_cusp_not_creeps() {
        // forward 6 m along x to a cusp, then back: from 1.5 m/s at 2 m before the cusp the
        // UGV (1 m/s^2) is at the cusp in about the time braking at approach_decel takes
        // (2 m at 0.8 m/s^2 from 1.5 m/s: 1.9 s), not the linear law's exponential creep
        let path = cusp_path();
        let time_to_cusp = |cfg: PursuitConfig| {
            let mut p = Pursuit::new(cfg);
            p.set_path(&path);
            let (mut x, mut v, dt) = (4.0, 1.5, 0.05);
            let mut t = 0.0;
            while p.piece().0 == 0 && t < 20.0 {
                let c = p.command([x, 0.0, 0.0], v, Some(1.0));
                v += (c.linear - v).clamp(-dt, dt);
                x += v * dt;
                t += dt;
            }
            (t, x - 6.0)
        };
        let (t, over) = time_to_cusp(PursuitConfig { approach_decel: 0.8, ..Default::default() });
        assert!(t < 2.6 && over.abs() < 0.2, "braked to the cusp in {t:.2} s, {over:.2} m past it");
        let (t_lin, _) = time_to_cusp(PursuitConfig::default());
        assert!(t_lin > t + 1.0, "the linear law: {t_lin:.2} s, braking: {t:.2} s");
    }

    #[test]
    fn reverses_at_a_cusp() {
        // forward 6 m along x, then back 4 m (a cusp), heading unchanged
        let path = cusp_path();
        assert_eq!(split_at_cusps(&path).len(), 2);
        let mut p = Pursuit::new(PursuitConfig::default());
        p.set_path(&path);
        let c = p.command([0.0, 0.0, 0.0], 0.0, None);
        assert!(c.linear > 0.0);
        let (end, _, _, done) = drive(&path, [0.0, 0.0, 0.0], 2000);
        assert!(done);
        assert!((end[0] - 2.0).abs() < 0.4, "ended at {:?}", end);
        // reversing command on the second piece
        let mut p = Pursuit::new(PursuitConfig::default());
        p.set_path(&path);
        p.command([6.0, 0.0, 0.0], 0.0, None);
        let c = p.command([5.9, 0.0, 0.0], 0.0, None);
        assert!(c.linear < 0.0, "should back up: {c:?}");
    }

    #[test]
    fn follows_a_curved_path_in_reverse() {
        // the arc path driven backwards: the same poses (headings unchanged), the order reversed
        let mut path = arc_path();
        path.reverse();
        let start = path[0];
        let (end, rms, max, done) = drive(&path, [start[0] + 0.2, start[1], start[2]], 3000);
        assert!(done, "did not reach the goal");
        assert!(dist(&end, path.last().unwrap()) < 0.4);
        assert!(rms < 0.2 && max < 0.5, "reverse cross-track rms {rms:.3} max {max:.3}");
    }

    #[test]
    fn slows_for_curvature_cost_and_the_goal() {
        let path = arc_path();
        let mut p = Pursuit::new(PursuitConfig::default());
        p.set_path(&path);
        let straight = p.command([2.0, 0.0, 0.0], 1.5, Some(1.0)).linear;
        let costly = p.command([2.0, 0.0, 0.0], 1.5, Some(95.0)).linear;
        assert!(costly < straight * 0.7, "{costly} vs {straight}");
        let mut p = Pursuit::new(PursuitConfig::default());
        p.set_path(&path);
        p.command([9.0, 0.0, 0.0], 1.5, Some(1.0));
        let turning = p.command([12.0, 0.6, 0.5], 1.5, Some(1.0)).linear;
        assert!(turning < straight, "{turning} vs {straight}");
        let mut p = Pursuit::new(PursuitConfig::default());
        p.set_path(&path);
        for k in 0..path.len() - 3 {
            p.command(path[k], 1.0, None);
        }
        let near_goal = p.command(path[path.len() - 3], 1.0, None).linear;
        assert!(near_goal < 0.5, "{near_goal}");
    }

    #[test]
    fn watchdog_stops_on_stale_or_lost_inputs() {
        let mut w = Watchdog::new(0.5, 0.1, true);
        assert_eq!(w.check(0.0), Some(StopReason::NoOdometry));
        w.odom = Some(1.0);
        assert_eq!(w.check(1.0), Some(StopReason::NoPath));
        w.path = Some(1.0);
        assert_eq!(w.check(1.0), Some(StopReason::LinkDown));
        w.link = Some(1.0);
        assert_eq!(w.check(1.2), None);
        // checked every 0.1 s: the check at 1.45 s stops it, as the next (1.55 s) is too late
        assert_eq!(w.check(1.35), None);
        assert_eq!(w.check(1.45), Some(StopReason::StaleOdometry));
        w.odom = Some(1.6);
        assert_eq!(w.check(1.6), Some(StopReason::LinkDown), "a path, however old, holds; the heartbeat does not");
        (w.odom, w.link) = (Some(60.0), Some(60.0));
        assert_eq!(w.check(60.0), None, "the path received at 1 s still holds at 60 s");
        w.tracking = false;
        assert_eq!(w.check(60.0), Some(StopReason::TrackLost));
        let mut nl = Watchdog::new(0.5, 0.1, false);
        nl.odom = Some(0.0);
        nl.path = Some(0.0);
        assert_eq!(nl.check(0.3), None);
    }
}
