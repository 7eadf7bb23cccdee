//! The UGV's track over time, in odom: a constant-velocity Kalman filter on (x, y, vx, vy) and
//! a constant-rate filter on (yaw, yaw rate).
//!
//! Yaw from one frame is only known modulo pi (the PCA axis). The filter takes, of the two
//! candidates, the one nearest its predicted yaw; before it has a heading (and no front cue) it
//! waits until the UGV clearly moves (above `init_speed`, `Track::moving`) and takes the
//! candidate nearest the direction of motion, or against it where the UGV is commanded to back
//! up (`set_travel`; a car-like UGV starts forward; afterwards reversing at a cusp keeps the
//! heading and turns the velocity round, which continuity follows). Position fixes beyond a Mahalanobis gate are
//! rejected (a false detection). Without fixes it predicts for `lost_after` seconds, then the
//! track is lost and is started afresh by the next fix, if that fix lies within
//! `reacquire_radius_m + reacquire_speed * (time lost)` of where the track was lost (the UGV
//! cannot have gone farther; a detection beyond is a false one on the terrain). With
//! `reacquire_radius_m` <= 0 any fix restarts it.
use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};
use snow_common::frames::wrap_angle;
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct TrackConfig {
    /// Acceleration noise (m/s^2, white) and yaw acceleration noise (rad/s^2).
    pub accel_noise: f64,
    pub yaw_accel_noise: f64,
    /// Measurement standard deviations: position (m) and yaw (rad).
    pub position_sigma: f64,
    pub yaw_sigma: f64,
    /// Position and yaw gates (standard deviations).
    pub gate: f64,
    pub yaw_gate: f64,
    /// Speed (m/s) above which the direction of motion fixes the heading.
    pub init_speed: f64,
    /// Seconds without a fix after which the track is lost.
    pub lost_after: f64,
    /// Consecutive full-heading measurements (front told from back) that disagree with the
    /// track's heading by more than 90 degrees before the heading is turned round.
    pub flip_after: u32,
    /// Speed (m/s) above which the direction of motion may back a front cue against the heading
    /// (the track's displacement over each of the last two seconds, the two within 45 deg of
    /// each other: see `Track::moving`).
    pub flip_speed: f64,
    /// A lost track restarts only within this radius (m) of where it was lost, growing at
    /// `reacquire_speed` (m/s) while lost; <= 0: anywhere.
    pub reacquire_radius_m: f64,
    pub reacquire_speed: f64,
    /// The UGV is car-like: it turns no faster than its speed over its turning radius (m; the
    /// simulated UGV's 1.2 m wheelbase / tan(0.55 rad) = 1.96 m), so the yaw rate estimate is
    /// held within (speed + 2 sigma) / turning_radius_m + yaw_rate_margin (rad/s). Unbounded, a
    /// rate the modulo-pi axes keep agreeing with (-pi/4 per 5 Hz frame) spun the heading of a
    /// standing UGV at -3.9 rad/s for minutes. <= 0: no bound.
    pub turning_radius_m: f64,
    pub yaw_rate_margin: f64,
    /// A lost track restarted within this many seconds (and within reach) starts with the lost
    /// track's heading; 0: the heading starts afresh.
    pub keep_heading_s: f64,
    /// No yaw fused for this long (s): the yaw rate is taken as 0, the heading held (a rate
    /// from a few noisy axes turned a standing UGV's heading by 1.5 rad in 2 s). <= 0: off.
    pub yaw_hold_s: f64,
    /// A car-like UGV moves along its axis (forward or back): while it clearly moves (above
    /// `motion_speed`, judged as for `flip_speed`), an axis more than `motion_gate` (rad) from the
    /// line of motion is not fused, and above twice that speed a heading more than that from it
    /// is put back on it (the candidate nearest the heading, so forward and back are kept; at
    /// the lower speed a stuck UGV's scattered fixes made lines of noise that it was put on). A run of wrong axes turned
    /// a UGV driving at 1.2 m/s by 60 deg in a second against its motion, then round for good
    /// (docs/tracking.md, "The heading where the missions failed"); a heading held while the
    /// UGV turned at 0.45 m/s, then an axis 80 deg off fused through the gate its grown variance
    /// opened, did the same. `motion_speed` <= 0: off.
    pub motion_speed: f64,
    pub motion_gate: f64,
    /// The commanded direction of travel (`Track::set_travel`: forward or backing up, from the
    /// trajectory the UGV is sent) and the track's motion give the heading without the camera:
    /// driving forward it points the way the UGV moves, backing up the other way. Where the UGV
    /// clearly moves (as for `flip_speed`) and the direction was commanded the same throughout
    /// those 2 s, this many fixes in a row with the heading more than 90 deg from that turn it
    /// round. 0: off.
    pub travel_flip_after: u32,
}

impl Default for TrackConfig {
    fn default() -> Self {
        TrackConfig { accel_noise: 1.0, yaw_accel_noise: 0.5, position_sigma: 0.15, yaw_sigma: 0.08, gate: 5.0, yaw_gate: 3.0, init_speed: 0.3, lost_after: 1.0, flip_after: 5, flip_speed: 0.35, reacquire_radius_m: 6.0, reacquire_speed: 2.0, turning_radius_m: 1.96, yaw_rate_margin: 0.2, keep_heading_s: 10.0, yaw_hold_s: 0.5, motion_speed: 0.3, motion_gate: 0.7, travel_flip_after: 3 }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackState {
    pub t: f64,
    pub position: Vector2<f64>,
    pub velocity: Vector2<f64>,
    /// None until the heading is resolved.
    pub yaw: Option<f64>,
    pub yaw_rate: f64,
    /// Position covariance (2x2) and yaw variance.
    pub position_cov: Matrix2<f64>,
    pub yaw_var: f64,
    /// Seconds since the last accepted position fix.
    pub since_fix: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub enum FixOutcome {
    Started,
    Accepted,
    /// Beyond the gate (standard deviations).
    Gated(f64),
    /// A lost track's restart this far (m) from where it was lost: beyond reach.
    TooFar(f64),
    /// Stamp before the filter's time, or not finite.
    Rejected(&'static str),
}

impl FixOutcome {
    /// A word for logs and /ugv/tracker/fix: started, accepted, gated, too_far, rejected.
    pub fn name(&self) -> &'static str {
        match self {
            FixOutcome::Started => "started",
            FixOutcome::Accepted => "accepted",
            FixOutcome::Gated(_) => "gated",
            FixOutcome::TooFar(_) => "too_far",
            FixOutcome::Rejected(_) => "rejected",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Track {
    pub cfg: TrackConfig,
    t: f64,
    x: Vector4<f64>,
    p: Matrix4<f64>,
    yaw: Option<(f64, f64)>,
    yaw_p: Matrix2<f64>,
    last_fix: f64,
    pending_axis: Option<f64>,
    active: bool,
    disagree: u32,
    /// Where and when the last track was last fixed (None: never tracked), and its heading then.
    lost_at: Option<(Vector2<f64>, f64)>,
    lost_yaw: Option<f64>,
    /// When a yaw was last fused (or the heading started).
    last_yaw_fix: f64,
    /// The filtered position after each accepted fix over the last `2 * MOTION_HALF_S` s.
    recent: std::collections::VecDeque<(f64, Vector2<f64>)>,
    /// How far (m) the track has gone from where a yaw was last fused (the farthest filtered
    /// position from there, not the path length: the path of a standing UGV's scattered fixes
    /// grew by 0.2-0.4 m a fix and opened the reach to any axis within two seconds), that
    /// place, and the yaw variance then.
    travelled: f64,
    fused_at: Vector2<f64>,
    fused_var: f64,
    /// The last axis that gate turned away, and how many in a row agreed with it.
    beyond_reach: Option<(f64, u32)>,
    /// The commanded direction of travel over the last `2 * MOTION_HALF_S` s (time s, forward;
    /// None: not known then), and how many fixes in a row the heading was against it.
    travel: std::collections::VecDeque<(f64, Option<bool>)>,
    against_travel: u32,
}

/// The motion of the last 2 s is judged in two halves of this length (s).
const MOTION_HALF_S: f64 = 1.0;
/// Within this (rad) of square to the line of motion a heading is put on the way the UGV moves.
const MOTION_ACROSS: f64 = 0.35;
/// A standing UGV's held heading is left for axes beyond reach only after this many times
/// `flip_after` of them in a row agree (`Track::fuse_yaw`).
const STANDING_ESCAPE: u32 = 4;

impl Track {
    pub fn new(cfg: TrackConfig) -> Track {
        Track { cfg, t: 0.0, x: Vector4::zeros(), p: Matrix4::identity(), yaw: None, yaw_p: Matrix2::identity(), last_fix: 0.0, pending_axis: None, active: false, disagree: 0, lost_at: None, lost_yaw: None, last_yaw_fix: 0.0, recent: Default::default(), travelled: 0.0, fused_at: Vector2::zeros(), fused_var: 0.0, beyond_reach: None, travel: Default::default(), against_travel: 0 }
    }

    pub fn is_active(&self) -> bool {
        self.active
    }

    fn predict_to(&mut self, t: f64) {
        let dt = t - self.t;
        if dt <= 0.0 {
            return;
        }
        let f = Matrix4::new(1.0, 0.0, dt, 0.0, 0.0, 1.0, 0.0, dt, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let q = self.cfg.accel_noise.powi(2);
        let (a, b, c) = (dt.powi(4) / 4.0 * q, dt.powi(3) / 2.0 * q, dt * dt * q);
        let qm = Matrix4::new(a, 0.0, b, 0.0, 0.0, a, 0.0, b, b, 0.0, c, 0.0, 0.0, b, 0.0, c);
        self.x = f * self.x;
        self.p = f * self.p * f.transpose() + qm;
        if let Some((y, r)) = self.yaw {
            let r = if self.yaw_held() { 0.0 } else { self.bounded_rate(r) };
            let fy = Matrix2::new(1.0, dt, 0.0, 1.0);
            let qy = self.cfg.yaw_accel_noise.powi(2);
            let qym = Matrix2::new(dt.powi(4) / 4.0 * qy, dt.powi(3) / 2.0 * qy, dt.powi(3) / 2.0 * qy, dt * dt * qy);
            self.yaw = Some((wrap_angle(y + r * dt), r));
            self.yaw_p = fy * self.yaw_p * fy.transpose() + qym;
        }
        self.t = t;
    }

    /// No yaw fused for `yaw_hold_s` (as of the filter's time).
    fn yaw_held(&self) -> bool {
        self.cfg.yaw_hold_s > 0.0 && self.t - self.last_yaw_fix >= self.cfg.yaw_hold_s
    }

    /// The yaw rate held within what a car-like UGV at the estimated speed can turn
    /// (`TrackConfig::turning_radius_m`).
    fn bounded_rate(&self, r: f64) -> f64 {
        let c = &self.cfg;
        if !(c.turning_radius_m > 0.0) {
            return r;
        }
        let v = Vector2::new(self.x[2], self.x[3]).norm();
        let sigma_v = self.p[(2, 2)].max(self.p[(3, 3)]).sqrt();
        let max = (v + 2.0 * sigma_v) / c.turning_radius_m + c.yaw_rate_margin.max(0.0);
        r.clamp(-max, max)
    }

    /// The direction the UGV is commanded to travel at time `t` (s): forward (true), backing up
    /// (false) or not known (None: no trajectory, the UGV off it, or at a cusp where both
    /// directions are near). Kept for `2 * MOTION_HALF_S`; read by the fixes after it.
    pub fn set_travel(&mut self, t: f64, forward: Option<bool>) {
        if !t.is_finite() {
            return;
        }
        if self.travel.back().is_some_and(|&(tb, _)| t < tb) {
            self.travel.clear();
        }
        self.travel.push_back((t, forward));
        while self.travel.front().is_some_and(|(ti, _)| t - ti > 2.0 * MOTION_HALF_S) {
            self.travel.pop_front();
        }
    }

    /// Fuse a position fix (odom, m) and optionally a yaw modulo pi, at time `t` (s).
    pub fn fix(&mut self, t: f64, pos: Vector2<f64>, yaw_mod_pi: Option<f64>, position_sigma: f64) -> FixOutcome {
        self.fix_full(t, pos, yaw_mod_pi, None, position_sigma)
    }

    /// As `fix`, with the full heading where the measurement could tell front from back: it
    /// starts the heading without waiting for motion, and `flip_after` of them in a row against
    /// the track's heading turn it round.
    pub fn fix_full(&mut self, t: f64, pos: Vector2<f64>, yaw_mod_pi: Option<f64>, yaw_full: Option<f64>, position_sigma: f64) -> FixOutcome {
        let yaw_full = yaw_full.filter(|y| y.is_finite());
        if !t.is_finite() || !pos.iter().all(|v| v.is_finite()) || !(position_sigma > 0.0) {
            return FixOutcome::Rejected("not finite");
        }
        let yaw_mod_pi = yaw_mod_pi.filter(|y| y.is_finite());
        if self.active && t - self.last_fix > self.cfg.lost_after {
            self.active = false;
        }
        let r = Matrix2::identity() * position_sigma.powi(2);
        if !self.active {
            if let Some((p, t0)) = self.lost_at.filter(|_| self.cfg.reacquire_radius_m > 0.0) {
                let d = (pos - p).norm();
                if d > self.cfg.reacquire_radius_m + self.cfg.reacquire_speed.max(0.0) * (t - t0).max(0.0) {
                    return FixOutcome::TooFar(d);
                }
            }
            // a restart within reach keeps the lost track's heading (the axis candidate nearest
            // it): a car-like UGV stopped while untracked has turned little, and the axis alone
            // leaves front and back open until it drives off (the planner and the controller
            // took its pose with the heading half the time turned round)
            let kept = self.lost_yaw.filter(|_| self.lost_at.is_some_and(|(_, t0)| t - t0 < self.cfg.keep_heading_s)).map(|old| yaw_mod_pi.map_or(old, |a| nearest_way(a, old)));
            self.t = t;
            self.last_yaw_fix = t;
            self.x = Vector4::new(pos.x, pos.y, 0.0, 0.0);
            self.p = Matrix4::from_diagonal(&Vector4::new(r[(0, 0)], r[(1, 1)], 4.0, 4.0));
            self.yaw = kept.map(|y| (y, 0.0));
            self.yaw_p = Matrix2::new(self.cfg.yaw_sigma.powi(2) + 0.04, 0.0, 0.0, 0.25);
            self.pending_axis = yaw_mod_pi;
            self.last_fix = t;
            self.lost_at = Some((pos, t));
            self.lost_yaw = kept;
            self.active = true;
            self.disagree = 0;
            self.against_travel = 0;
            self.recent.clear();
            self.recent.push_back((t, pos));
            self.travelled = 0.0;
            self.fused_at = pos;
            // the front cue starts a heading only where none is kept: a UGV standing in snow
            // at a drift's edge showed a steadily wrong cue, and a restart on it turned the
            // heading round for good (it stood; only cues backed by motion turn it back)
            if let Some(y) = yaw_full.filter(|_| kept.is_none()) {
                self.yaw = Some((y, 0.0));
                self.yaw_p = Matrix2::new(self.cfg.yaw_sigma.powi(2), 0.0, 0.0, 0.25);
            }
            self.fused_var = self.yaw_p[(0, 0)];
            return FixOutcome::Started;
        }
        if t < self.t {
            return FixOutcome::Rejected("older than the track");
        }
        self.predict_to(t);
        let h = nalgebra::Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
        let y = pos - h * self.x;
        let s = h * self.p * h.transpose() + r;
        let Some(si) = s.try_inverse() else { return FixOutcome::Rejected("singular") };
        let d = (y.transpose() * si * y)[(0, 0)].sqrt();
        if d > self.cfg.gate {
            return FixOutcome::Gated(d);
        }
        let k = self.p * h.transpose() * si;
        self.x += k * y;
        let ikh = Matrix4::identity() - k * h;
        self.p = ikh * self.p * ikh.transpose() + k * r * k.transpose();
        self.last_fix = t;
        self.lost_at = Some((Vector2::new(self.x[0], self.x[1]), t));
        self.lost_yaw = self.yaw.map(|y| y.0);
        self.travelled = self.travelled.max((Vector2::new(self.x[0], self.x[1]) - self.fused_at).norm());
        self.recent.push_back((t, Vector2::new(self.x[0], self.x[1])));
        while self.recent.front().is_some_and(|(ti, _)| t - ti > 2.0 * MOTION_HALF_S) {
            self.recent.pop_front();
        }
        if let (Some(full), Some((yaw, rate))) = (yaw_full, self.yaw) {
            if wrap_angle(full - yaw).abs() > PI / 2.0 {
                // count only cues the motion backs: the UGV clearly driving the way the cue
                // points (a stuck or half-buried vehicle's cue can be steadily wrong, and its
                // velocity estimate is noise around zero)
                let moving_with_cue = self.moving(self.cfg.flip_speed).is_some_and(|dir| wrap_angle(dir - full).abs() < PI / 4.0);
                if moving_with_cue {
                    self.disagree += 1;
                }
                if self.disagree >= self.cfg.flip_after {
                    self.yaw = Some((wrap_angle(yaw + PI), rate));
                    self.disagree = 0;
                }
            } else {
                self.disagree = 0;
            }
        } else if let (Some(full), None) = (yaw_full, self.yaw) {
            self.last_yaw_fix = t;
            self.yaw = Some((full, 0.0));
            self.yaw_p = Matrix2::new(self.cfg.yaw_sigma.powi(2), 0.0, 0.0, 0.25);
        }
        self.keep_to_motion();
        self.keep_to_travel();
        if let Some(axis) = yaw_mod_pi {
            self.fuse_yaw(axis);
        }
        if self.last_yaw_fix == self.t {
            self.travelled = 0.0;
            self.fused_at = Vector2::new(self.x[0], self.x[1]);
            self.fused_var = self.yaw_p[(0, 0)];
        }
        FixOutcome::Accepted
    }

    /// The direction of motion (rad) while the UGV clearly moves at `speed` (m/s) or more: the
    /// track moved at least `speed * MOTION_HALF_S` in each of the last two halves, the two
    /// within 45 deg of each other; the direction is the last half's. None otherwise. (The
    /// filter's velocity is no such sign: a stuck, half-buried UGV's fixes, scattered by 0.5 m,
    /// gave it 0.5-0.9 m/s in any direction; its 3 sigma, about 0.9 m/s at 5 fixes a second, left
    /// out a UGV driving at 0.5 m/s.)
    fn moving(&self, speed: f64) -> Option<f64> {
        if !(speed > 0.0) {
            return None;
        }
        let &(t2, p2) = self.recent.back()?;
        let at = |t: f64| self.recent.iter().find(|(ti, _)| *ti >= t - 0.05).copied();
        let (t0, p0) = self.recent.front().copied()?;
        if t2 - t0 < 2.0 * MOTION_HALF_S - 0.25 {
            return None;
        }
        let (_, p1) = at(t2 - MOTION_HALF_S)?;
        let (a, b) = (p1 - p0, p2 - p1);
        let min = speed * MOTION_HALF_S;
        if a.norm() < min || b.norm() < min || a.angle(&b) > PI / 4.0 {
            return None;
        }
        Some(b.y.atan2(b.x))
    }

    /// A heading more than `motion_gate` off the line of motion of a UGV clearly moving at twice
    /// `motion_speed` is put back on it: the candidate nearest the heading, but the way it moves
    /// (forward) where the heading is within MOTION_ACROSS of square to the line, which does not
    /// say which is nearer (a heading 76 deg off a line of motion that the track's error had
    /// turned by 60 deg went to the candidate behind, and stayed round for 146 s).
    fn keep_to_motion(&mut self) {
        if let (Some(line), Some((yaw, _))) = (self.moving(2.0 * self.cfg.motion_speed), self.yaw) {
            let off = off_line(yaw, line);
            if off > self.cfg.motion_gate {
                let way = if off > PI / 2.0 - MOTION_ACROSS { line } else { nearest_way(line, yaw) };
                self.yaw = Some((way, 0.0));
                self.yaw_p = Matrix2::new(self.cfg.motion_gate.powi(2) / 4.0, 0.0, 0.0, 0.25);
                self.last_yaw_fix = self.t;
            }
        }
    }

    /// The direction commanded over the whole motion window (`moving`'s 2 s, up to the track's
    /// time), where it was the same and known throughout.
    fn travel_throughout(&self) -> Option<bool> {
        let from = self.recent.front()?.0;
        let mut seen = None;
        // the last command at or before the window's start holds into it
        for &(t, f) in &self.travel {
            if t > self.t {
                break;
            }
            if t <= from {
                seen = Some(f);
                continue;
            }
            match (seen, f) {
                (None, _) => seen = Some(f),
                (Some(a), b) if a == b => {}
                _ => return None,
            }
        }
        let first = self.travel.front()?.0;
        // a window the commands do not reach back to the start of is not known throughout
        if first > from + 0.25 {
            return None;
        }
        seen.flatten()
    }

    /// The heading turned round where `travel_flip_after` fixes in a row put it more than 90
    /// deg from the way the commanded direction and the motion give (`TrackConfig::travel_flip_after`).
    fn keep_to_travel(&mut self) {
        let (Some((yaw, rate)), n) = (self.yaw, self.cfg.travel_flip_after) else { return };
        if n == 0 {
            return;
        }
        let (Some(line), Some(forward)) = (self.moving(self.cfg.flip_speed), self.travel_throughout()) else {
            self.against_travel = 0;
            return;
        };
        let way = if forward { line } else { wrap_angle(line + PI) };
        if wrap_angle(yaw - way).abs() <= PI / 2.0 {
            self.against_travel = 0;
            return;
        }
        self.against_travel += 1;
        if self.against_travel >= n {
            self.yaw = Some((wrap_angle(yaw + PI), rate));
            self.against_travel = 0;
            self.disagree = 0;
        }
    }

    fn fuse_yaw(&mut self, axis: f64) {
        let rv = self.cfg.yaw_sigma.powi(2);
        // an axis across the line of motion is not the UGV's (clutter, a part of it hidden)
        if self.yaw.is_some() && self.moving(self.cfg.motion_speed).is_some_and(|line| off_line(axis, line) > self.cfg.motion_gate) {
            return;
        }
        match self.yaw {
            Some((yaw, rate)) => {
                // the candidate nearest the prediction
                let z = nearest_way(axis, yaw);
                let innov = wrap_angle(z - yaw);
                // a heading held for a while (no yaw fused) has a wide gate: the axis must also
                // be within what a car-like UGV can have turned over the path since, at its
                // turning radius (an axis 70-80 deg off, fused through the grown gate at
                // 0.2-0.7 m/s, turned the heading round)
                // (unless `flip_after` such axes in a row agree with each other: the heading is the
                // one that is wrong, as when it spun on a standing UGV; STANDING_ESCAPE times as
                // many where the UGV is not clearly moving, which cannot have turned at all:
                // five axes 88 deg off, the detector's usual error, turned a standing UGV's
                // right heading by 90 deg in 0.2 s)
                if self.yaw_held() && self.cfg.turning_radius_m > 0.0 {
                    let reach = self.travelled / self.cfg.turning_radius_m + self.cfg.yaw_gate * (self.fused_var + rv).sqrt();
                    if innov.abs() > reach {
                        let n = match self.beyond_reach {
                            Some((a, n)) if off_line(axis, a) < 0.15 => n + 1,
                            _ => 1,
                        };
                        self.beyond_reach = Some((axis, n));
                        let standing = self.moving(self.cfg.flip_speed).is_none();
                        let needed = self.cfg.flip_after.max(1) * if standing { STANDING_ESCAPE } else { 1 };
                        if n < needed {
                            return;
                        }
                    }
                }
                self.beyond_reach = None;
                let s = self.yaw_p[(0, 0)] + rv;
                // a wrong axis (clutter next to the vehicle, a tree over it) must not spin the
                // heading: gated like the position
                if innov * innov / s > self.cfg.yaw_gate * self.cfg.yaw_gate {
                    return;
                }
                let k = self.yaw_p.column(0) / s;
                self.yaw = Some((wrap_angle(yaw + k[0] * innov), self.bounded_rate(rate + k[1] * innov)));
                self.last_yaw_fix = self.t;
                let kh = Matrix2::new(k[0], 0.0, k[1], 0.0);
                let ikh = Matrix2::identity() - kh;
                self.yaw_p = ikh * self.yaw_p * ikh.transpose() + k * k.transpose() * rv;
            }
            None => {
                self.pending_axis = Some(axis);
                // only where the UGV clearly moves (`moving`; the filter's velocity from a
                // restart's first few scattered fixes can point any way), the candidate the
                // commanded direction gives: forward, or against the motion backing up; forward
                // where it is not known (a car-like UGV starts forward)
                if let Some(line) = self.moving(self.cfg.init_speed) {
                    let way = if self.travel_throughout() == Some(false) { wrap_angle(line + PI) } else { line };
                    self.yaw = Some((nearest_way(axis, way), 0.0));
                    self.yaw_p = Matrix2::new(rv, 0.0, 0.0, 0.25);
                    self.last_yaw_fix = self.t;
                }
            }
        }
    }

    /// The state predicted to `t` (not changing the filter), None when no track is active or
    /// it was lost (more than `lost_after` without a fix).
    pub fn state_at(&self, t: f64) -> Option<TrackState> {
        if !self.active || t - self.last_fix > self.cfg.lost_after {
            return None;
        }
        let mut c = self.clone();
        c.predict_to(t);
        Some(TrackState {
            t: c.t.max(t),
            position: Vector2::new(c.x[0], c.x[1]),
            velocity: Vector2::new(c.x[2], c.x[3]),
            yaw: c.yaw.map(|y| y.0),
            yaw_rate: c.yaw.map(|y| y.1).unwrap_or(0.0),
            position_cov: c.p.fixed_view::<2, 2>(0, 0).into_owned(),
            yaw_var: if c.yaw.is_some() { c.yaw_p[(0, 0)] } else { PI * PI },
            since_fix: t - self.last_fix,
        })
    }

    /// The last axis seen before the heading was resolved.
    pub fn pending_axis(&self) -> Option<f64> {
        self.pending_axis
    }
}

/// Of the two headings along the line through `axis` (known modulo pi), the one nearest `to`.
fn nearest_way(axis: f64, to: f64) -> f64 {
    if wrap_angle(axis - to).abs() <= PI / 2.0 {
        axis
    } else {
        wrap_angle(axis + PI)
    }
}

/// How far (rad, 0..pi/2) the line through angle `a` is from the line through `line`.
fn off_line(a: f64, line: f64) -> f64 {
    let d = wrap_angle(a - line).abs();
    d.min(PI - d)
}

#[cfg(test)]
mod tests;
