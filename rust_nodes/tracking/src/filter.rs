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
mod tests {
    use super::*;

    fn drive(track: &mut Track, t0: f64, t1: f64, start: Vector2<f64>, speed: f64, heading: f64, flip_every: bool) -> Vector2<f64> {
        let mut t = t0;
        let mut k = 0;
        let mut p = start;
        while t < t1 {
            p = start + Vector2::new(heading.cos(), heading.sin()) * speed * (t - t0);
            // the axis comes with its sign lost: alternate the two candidates
            let axis = if flip_every && k % 2 == 1 { wrap_angle(heading + PI) } else { heading };
            let n = Vector2::new(((k * 37) % 11) as f64 / 11.0 - 0.5, ((k * 53) % 13) as f64 / 13.0 - 0.5) * 0.2;
            track.fix(t, p + n, Some(axis), 0.15);
            t += 0.1;
            k += 1;
        }
        p
    }

    #[test]
    fn follows_a_straight_drive_and_resolves_the_heading_from_motion() {
        let mut tr = Track::new(TrackConfig::default());
        let heading = 2.5;
        let end = drive(&mut tr, 0.0, 10.0, Vector2::new(1.0, 2.0), 1.5, heading, true);
        let s = tr.state_at(9.95).unwrap();
        assert!((s.position - end).norm() < 0.15, "{:?} vs {end:?}", s.position);
        assert!((s.velocity.norm() - 1.5).abs() < 0.1, "{:?}", s.velocity);
        let yaw = s.yaw.expect("heading resolved");
        assert!(wrap_angle(yaw - heading).abs() < 0.05, "{yaw} vs {heading}");
    }

    #[test]
    fn reversing_keeps_the_heading() {
        let mut tr = Track::new(TrackConfig::default());
        let end = drive(&mut tr, 0.0, 6.0, Vector2::zeros(), 1.0, 0.4, true);
        // back up along the same axis (heading stays 0.4, motion is 0.4 + pi)
        let mut t = 6.0;
        let mut k = 0;
        while t < 12.0 {
            let p = end - Vector2::new(0.4f64.cos(), 0.4f64.sin()) * 0.8 * (t - 6.0);
            tr.fix(t, p, Some(if k % 2 == 0 { 0.4 } else { 0.4 - PI }), 0.15);
            t += 0.1;
            k += 1;
        }
        let s = tr.state_at(11.95).unwrap();
        assert!(wrap_angle(s.yaw.unwrap() - 0.4).abs() < 0.05, "{:?}", s.yaw);
        assert!(s.velocity.dot(&Vector2::new(0.4f64.cos(), 0.4f64.sin())) < -0.6);
    }

    #[test]
    fn a_front_cue_starts_the_heading_at_once_and_persistent_cues_turn_it_round() {
        let mut tr = Track::new(TrackConfig::default());
        // reversing from the start: motion alone would take the heading backwards
        let mut k = 0;
        let mut t = 0.0;
        while t < 3.0 {
            let p = Vector2::new(-0.8 * t, 0.0);
            tr.fix_full(t, p, Some(0.0), Some(0.0), 0.15);
            t += 0.1;
            k += 1;
        }
        assert!(k > 0);
        let s = tr.state_at(2.95).unwrap();
        assert!(wrap_angle(s.yaw.unwrap()).abs() < 0.05, "{:?}", s.yaw);
        assert!(s.velocity.x < -0.6);
        // one wrong cue does nothing; five in a row turn it round while the UGV moves the way
        // they point (here: on, towards -x)
        tr.fix_full(3.0, Vector2::new(-2.4, 0.0), Some(0.0), Some(PI), 0.15);
        assert!(wrap_angle(tr.state_at(3.0).unwrap().yaw.unwrap()).abs() < 0.05);
        for i in 1..=5 {
            tr.fix_full(3.0 + 0.1 * i as f64, Vector2::new(-2.4 - 0.08 * i as f64, 0.0), Some(0.0), Some(PI), 0.15);
        }
        assert!((wrap_angle(tr.state_at(3.5).unwrap().yaw.unwrap()).abs() - PI).abs() < 0.05);
        // a standing vehicle's steady wrong cue does not turn it, nor one creeping at 0.3 m/s
        // (the velocity of a stuck vehicle's noisy fixes)
        for speed in [0.0, 0.3] {
            let mut st = Track::new(TrackConfig::default());
            for i in 0..40 {
                let p = Vector2::new(1.0 - speed * 0.1 * i as f64 * 0.5f64.cos(), 1.0 - speed * 0.1 * i as f64 * 0.5f64.sin());
                st.fix_full(0.1 * i as f64, p, Some(0.5), Some(if i < 3 { 0.5 } else { 0.5 - PI }), 0.15);
            }
            assert!(wrap_angle(st.state_at(3.9).unwrap().yaw.unwrap() - 0.5).abs() < 0.05, "at {speed} m/s");
        }
    }

    /// The UGV driving along +x at `v` m/s (negative: backing up, facing +x) from `t0` to `t1`,
    /// from `x0`, at 5 fixes a second, with the axis along x and a front cue `front` (None: no
    /// cue); the commanded direction `travel` set before each fix.
    fn along_x(tr: &mut Track, t0: f64, t1: f64, x0: f64, v: f64, front: Option<f64>, travel: Option<bool>) -> f64 {
        let mut t = t0;
        let mut x = x0;
        while t < t1 - 1e-9 {
            x = x0 + v * (t - t0);
            tr.set_travel(t, travel);
            tr.fix_full(t, Vector2::new(x, 0.02 * ((t * 7.0).sin())), Some(0.0), front, 0.15);
            t += 0.2;
        }
        x
    }

    #[test]
    fn the_commanded_direction_and_the_motion_turn_a_reversed_heading_round() {
        let yaw = |tr: &Track, t: f64| wrap_angle(tr.state_at(t).unwrap().yaw.unwrap());
        // the heading started turned round (a wrong front cue at the start, none after), the UGV
        // driving forward along +x: commanded forward, it is turned back within the motion
        // window and travel_flip_after fixes
        let mut tr = Track::new(TrackConfig::default());
        tr.set_travel(0.0, Some(true));
        tr.fix_full(0.0, Vector2::zeros(), Some(0.0), Some(PI), 0.15);
        assert!((yaw(&tr, 0.0).abs() - PI).abs() < 0.05, "started turned round");
        along_x(&mut tr, 0.2, 4.0, 0.2, 1.0, None, Some(true));
        assert!(yaw(&tr, 3.8).abs() < 0.1, "turned back: {}", yaw(&tr, 3.8));
        // without the command it stays round (the motion alone cannot tell forward from back)
        let mut off = Track::new(TrackConfig::default());
        off.fix_full(0.0, Vector2::zeros(), Some(0.0), Some(PI), 0.15);
        along_x(&mut off, 0.2, 4.0, 0.2, 1.0, None, None);
        assert!((yaw(&off, 3.8).abs() - PI).abs() < 0.1, "no command: kept");
        let mut cfg_off = Track::new(TrackConfig { travel_flip_after: 0, ..Default::default() });
        cfg_off.fix_full(0.0, Vector2::zeros(), Some(0.0), Some(PI), 0.15);
        along_x(&mut cfg_off, 0.2, 4.0, 0.2, 1.0, None, Some(true));
        assert!((yaw(&cfg_off, 3.8).abs() - PI).abs() < 0.1, "travel_flip_after 0: off");
        // backing up (commanded so, moving -x): a right heading (+x) is kept, a wrong one turned
        let mut back = Track::new(TrackConfig::default());
        back.fix_full(0.0, Vector2::zeros(), Some(0.0), Some(0.0), 0.15);
        along_x(&mut back, 0.2, 4.0, -0.16, -0.8, None, Some(false));
        assert!(yaw(&back, 3.8).abs() < 0.1, "backing up: kept {}", yaw(&back, 3.8));
        let mut wrong = Track::new(TrackConfig::default());
        wrong.fix_full(0.0, Vector2::zeros(), Some(0.0), Some(PI), 0.15);
        along_x(&mut wrong, 0.2, 4.0, -0.16, -0.8, None, Some(false));
        assert!(yaw(&wrong, 3.8).abs() < 0.1, "backing up: turned back {}", yaw(&wrong, 3.8));
        // and it is re-checked all along: turned round again later (a wrong restart), it comes back
        let x = along_x(&mut tr, 4.0, 8.0, 4.0, 1.0, None, Some(true));
        tr.yaw = tr.yaw.map(|(y, r)| (wrap_angle(y + PI), r));
        along_x(&mut tr, 8.0, 11.0, x + 0.2, 1.0, None, Some(true));
        assert!(yaw(&tr, 10.8).abs() < 0.1, "turned back again: {}", yaw(&tr, 10.8));
    }

    #[test]
    fn a_standing_ugvs_scattered_fixes_after_a_restart_do_not_start_its_heading_turned_round() {
        // a restart on a standing UGV heading 51 deg: the first fixes scattered (the first two
        // at the image's edge, sigma x3, no axis), an apparent motion of 1-3 m/s the other way;
        // the axis from the third, the front cues (all right) from the fifth
        let truth = 51f64.to_radians();
        let fixes = [(0.0, 0.0, 0.45), (0.086, -0.606, 0.45), (-0.16, -0.682, 0.15), (-0.807, -0.775, 0.15)];
        let mut tr = Track::new(TrackConfig::default());
        for (k, &(x, y, sigma)) in fixes.iter().enumerate() {
            tr.fix_full(0.2 * k as f64, Vector2::new(x, y), (k >= 2).then_some(truth), None, sigma);
        }
        let yaw = tr.state_at(0.6).unwrap().yaw;
        assert!(yaw.is_none_or(|y| wrap_angle(y - truth).abs() < 0.2), "started turned round: {yaw:?}");
        for k in 4..40 {
            let jitter = Vector2::new(((k * 37) % 11) as f64 / 11.0 - 0.5, ((k * 53) % 13) as f64 / 13.0 - 0.5) * 0.15;
            tr.fix_full(0.2 * k as f64, Vector2::new(-0.3, -0.7) + jitter, Some(truth), Some(truth), 0.15);
        }
        let y = tr.state_at(7.8).unwrap().yaw.expect("a heading from the front cues");
        assert!(wrap_angle(y - truth).abs() < 0.1, "{} deg", y.to_degrees());
    }

    #[test]
    fn a_command_that_changed_in_the_motion_window_or_a_standing_ugv_turns_nothing() {
        let yaw = |tr: &Track, t: f64| wrap_angle(tr.state_at(t).unwrap().yaw.unwrap());
        // right heading +x, moving +x, but the command says backing up for the last 1.2 s: the
        // pieces changed at a cusp while the UGV still rolls on, so nothing is turned
        let mut tr = Track::new(TrackConfig::default());
        tr.fix_full(0.0, Vector2::zeros(), Some(0.0), Some(0.0), 0.15);
        let x = along_x(&mut tr, 0.2, 3.0, 0.2, 1.0, None, Some(true));
        along_x(&mut tr, 3.0, 4.2, x + 0.2, 1.0, None, Some(false));
        assert!(yaw(&tr, 4.0).abs() < 0.1, "a fresh change of command turns nothing: {}", yaw(&tr, 4.0));
        // a standing UGV (no motion) commanded forward with its heading round: nothing to go by
        let mut st = Track::new(TrackConfig::default());
        st.fix_full(0.0, Vector2::zeros(), Some(0.0), Some(PI), 0.15);
        along_x(&mut st, 0.2, 4.0, 0.0, 0.0, None, Some(true));
        assert!((yaw(&st, 3.8).abs() - PI).abs() < 0.1, "standing: kept");
        // time going back clears the commands
        st.set_travel(1.0, Some(false));
        assert_eq!(st.travel.len(), 1);
        st.set_travel(f64::NAN, Some(true));
        assert_eq!(st.travel.len(), 1, "a non-finite time is ignored");
    }

    #[test]
    fn a_wrong_axis_is_gated_not_followed() {
        let mut tr = Track::new(TrackConfig::default());
        drive(&mut tr, 0.0, 5.0, Vector2::zeros(), 1.5, 0.2, true);
        let before = tr.state_at(4.95).unwrap().yaw.unwrap();
        // a few frames of a wrong axis, 60 degrees off
        for i in 0..4 {
            let t = 5.0 + 0.1 * i as f64;
            tr.fix(t, Vector2::new(1.5 * t * 0.2f64.cos(), 1.5 * t * 0.2f64.sin()), Some(0.2 + 1.05), 0.15);
        }
        let after = tr.state_at(5.3).unwrap();
        assert!(wrap_angle(after.yaw.unwrap() - before).abs() < 0.05, "{before} -> {:?}", after.yaw);
        assert!(after.yaw_rate.abs() < 0.1);
    }

    #[test]
    fn standing_still_leaves_the_heading_unresolved() {
        let mut tr = Track::new(TrackConfig::default());
        drive(&mut tr, 0.0, 5.0, Vector2::new(3.0, 3.0), 0.0, 1.0, true);
        let s = tr.state_at(5.0).unwrap();
        assert!(s.yaw.is_none() && s.yaw_var > 9.0);
        assert!(tr.pending_axis().is_some());
    }

    #[test]
    fn outliers_are_gated_bad_fixes_rejected_and_the_track_is_lost_then_restarted() {
        let mut tr = Track::new(TrackConfig::default());
        drive(&mut tr, 0.0, 3.0, Vector2::zeros(), 1.0, 0.0, false);
        assert!(matches!(tr.fix(3.05, Vector2::new(20.0, 0.0), None, 0.15), FixOutcome::Gated(_)));
        assert_eq!(tr.fix(f64::NAN, Vector2::zeros(), None, 0.15), FixOutcome::Rejected("not finite"));
        assert_eq!(tr.fix(3.1, Vector2::new(f64::INFINITY, 0.0), None, 0.15), FixOutcome::Rejected("not finite"));
        assert_eq!(tr.fix(1.0, Vector2::new(1.0, 0.0), None, 0.15), FixOutcome::Rejected("older than the track"));
        // predicted for up to lost_after, then lost
        let p = tr.state_at(3.5).expect("still predicting");
        assert!((p.position.x - 3.4).abs() < 0.2, "{:?}", p.position);
        assert!(tr.state_at(4.2).is_none());
        // a fix after the loss starts a new track there, if the UGV can have got there: lost
        // near x = 3 at t = 3, at t = 5 it is within 6 + 2 * 2 = 10 m
        assert!(matches!(tr.fix(5.0, Vector2::new(-8.0, 2.0), None, 0.15), FixOutcome::TooFar(d) if d > 10.0));
        assert_eq!(tr.fix(5.0, Vector2::new(-5.0, 2.0), None, 0.15), FixOutcome::Started);
        assert!((tr.state_at(5.0).unwrap().position - Vector2::new(-5.0, 2.0)).norm() < 1e-9);
        // without the reach limit, anywhere
        let mut tr = Track::new(TrackConfig { reacquire_radius_m: 0.0, ..Default::default() });
        drive(&mut tr, 0.0, 3.0, Vector2::zeros(), 1.0, 0.0, false);
        assert_eq!(tr.fix(5.0, Vector2::new(-70.0, 2.0), None, 0.15), FixOutcome::Started);
    }
    #[test]
    fn a_spinning_heading_estimate_comes_back_to_the_standing_ugvs() {
        // a standing UGV (heading 3.0) whose yaw rate estimate has run away to -3.9 rad/s (seen
        // in a mission: about -pi/4 per 5 Hz frame, a rate the axis measurements, known only
        // modulo pi, go on agreeing with): the car-like UGV cannot turn faster than its speed
        // over its turning radius, so the rate is bounded and the heading locks back on
        let mut tr = Track::new(TrackConfig::default());
        let p = Vector2::new(-44.0, 9.4);
        tr.fix_full(0.0, p, Some(3.0), Some(3.0), 0.15);
        for i in 1..10 {
            tr.fix_full(0.2 * i as f64, p, Some(3.0 - PI), Some(3.0), 0.15);
        }
        tr.yaw = Some((1.0, -3.9));
        let mut worst_late = 0.0f64;
        for i in 10..60 {
            let t = 0.2 * i as f64;
            let axis = if i % 2 == 0 { 3.0 } else { 3.0 - PI };
            tr.fix_full(t, p + Vector2::new(0.01 * (i % 3) as f64, 0.0), Some(axis), None, 0.15);
            let s = tr.state_at(t).unwrap();
            if i >= 35 {
                let e = wrap_angle(s.yaw.unwrap() - 3.0);
                worst_late = worst_late.max(e.abs().min(PI - e.abs()));
            }
        }
        let s = tr.state_at(11.8).unwrap();
        assert!(worst_late < 0.1, "the axis is back within 0.1 rad after 5 s: worst {worst_late}");
        assert!(s.yaw_rate.abs() < 0.3, "{}", s.yaw_rate);
    }
    #[test]
    fn a_track_restarted_near_where_it_was_lost_keeps_its_heading() {
        let mut tr = Track::new(TrackConfig::default());
        let end = drive(&mut tr, 0.0, 4.0, Vector2::zeros(), 1.0, 1.0, true);
        assert!(wrap_angle(tr.state_at(3.95).unwrap().yaw.unwrap() - 1.0).abs() < 0.05);
        // not seen for 3 s (stopped meanwhile), then seen standing with the axis turned round
        assert!(tr.state_at(6.0).is_none());
        assert_eq!(tr.fix(7.0, end + Vector2::new(0.3, 0.2), Some(1.05 - PI), 0.15), FixOutcome::Started);
        let s = tr.state_at(7.0).unwrap();
        assert!(wrap_angle(s.yaw.expect("kept") - 1.05).abs() < 1e-9, "{:?}", s.yaw);
        // without an axis: the old heading itself; lost for longer than keep_heading_s: afresh
        let mut tr2 = Track::new(TrackConfig::default());
        let end = drive(&mut tr2, 0.0, 4.0, Vector2::zeros(), 1.0, 1.0, true);
        tr2.fix(6.0, end, None, 0.15);
        assert!(wrap_angle(tr2.state_at(6.0).unwrap().yaw.unwrap() - 1.0).abs() < 0.05);
        // a front cue at the restart pointing backwards (a half-buried UGV's) does not turn it
        let mut tr4 = Track::new(TrackConfig::default());
        let end = drive(&mut tr4, 0.0, 4.0, Vector2::zeros(), 1.0, 1.0, true);
        assert_eq!(tr4.fix_full(6.0, end, Some(1.0), Some(1.0 - PI), 0.15), FixOutcome::Started);
        assert!(wrap_angle(tr4.state_at(6.0).unwrap().yaw.unwrap() - 1.0).abs() < 1e-9);
        let mut tr3 = Track::new(TrackConfig { keep_heading_s: 2.0, ..Default::default() });
        let end = drive(&mut tr3, 0.0, 4.0, Vector2::zeros(), 1.0, 1.0, true);
        tr3.fix(7.0, end, Some(1.0), 0.15);
        assert!(tr3.state_at(7.0).unwrap().yaw.is_none());
    }
    #[test]
    fn axes_turning_away_from_the_line_of_motion_do_not_turn_the_heading_of_a_driving_ugv() {
        // driving at 1.2 m/s, heading 1.6 rad, a run of axes
        // each a little on from the last (each within the yaw gate of the heading they had
        // pulled on, the rate following them) took the heading 60 deg off the motion in a
        // second, and then round
        let heading: f64 = 1.6;
        let dir = Vector2::new(heading.cos(), heading.sin());
        let run = |cfg: TrackConfig| {
            let mut tr = Track::new(cfg);
            let end = drive(&mut tr, 0.0, 5.0, Vector2::zeros(), 1.2, heading, false);
            let mut worst = 0.0f64;
            for i in 0..30 {
                let t = 5.0 + 0.1 * i as f64;
                let axis = if i < 15 { heading + 0.06 * (i + 1) as f64 } else { heading };
                tr.fix(t, end + dir * 1.2 * (t - 5.0), Some(axis), 0.15);
                worst = worst.max(wrap_angle(tr.state_at(t).unwrap().yaw.unwrap() - heading).abs());
            }
            (worst, wrap_angle(tr.state_at(7.9).unwrap().yaw.unwrap() - heading).abs())
        };
        let (worst, end) = run(TrackConfig::default());
        assert!(worst < 0.75, "kept within the motion gate of the motion: {worst} rad off at worst");
        assert!(end < 0.1, "back on the heading once the axes are: {end} rad off");
        // without the motion check the same axes take it off and it stays off
        let (worst_off, _) = run(TrackConfig { motion_speed: 0.0, ..Default::default() });
        assert!(worst_off > 1.0, "the case is one the check is needed for: {worst_off} rad");
    }

    #[test]
    fn a_heading_square_to_the_motion_is_put_on_the_way_the_ugv_drives() {
        // driving at 0.5-0.9 m/s, the heading 76 deg off a
        // line of motion (the track's error had turned it), nearer its back end than its front
        let heading: f64 = 1.6;
        let dir = Vector2::new(heading.cos(), heading.sin());
        for off in [1.75, -1.75] {
            let mut tr = Track::new(TrackConfig::default());
            let end = drive(&mut tr, 0.0, 4.0, Vector2::zeros(), 0.8, heading, false);
            tr.yaw = Some((wrap_angle(heading + off), 0.0));
            for i in 1..=10 {
                let t = 4.0 + 0.1 * i as f64;
                tr.fix(t, end + dir * 0.8 * (t - 4.0), None, 0.15);
            }
            let yaw = tr.state_at(5.0).unwrap().yaw.unwrap();
            assert!(wrap_angle(yaw - heading).abs() < 0.3, "put on the way it drives, not behind ({off} rad off): {yaw}");
        }
    }

    #[test]
    fn a_heading_held_through_a_slow_turn_is_not_taken_off_by_an_axis_across_the_motion() {
        // turning at 0.45 m/s from -0.35 to -0.8 rad with no axis for 1.4 s (the heading
        // held at -0.35, its variance growing), then an axis at 1.4 rad
        let mut tr = Track::new(TrackConfig::default());
        let mut p = drive(&mut tr, 0.0, 4.0, Vector2::zeros(), 0.45, -0.35, false);
        let mut worst = 0.0f64;
        for i in 0..25 {
            let t = 4.0 + 0.2 * i as f64;
            let heading = (-0.35 - 0.06 * i as f64).max(-0.8);
            p += Vector2::new(heading.cos(), heading.sin()) * 0.45 * 0.2;
            let axis = match i {
                0..=6 => None,
                7..=9 => Some(1.4),
                _ => Some(heading),
            };
            tr.fix(t, p, axis, 0.15);
            worst = worst.max(wrap_angle(tr.state_at(t).unwrap().yaw.unwrap() - heading).abs());
        }
        assert!(worst < 0.8, "{worst} rad off at worst");
        assert!(wrap_angle(tr.state_at(8.8).unwrap().yaw.unwrap() + 0.8).abs() < 0.1, "{:?}", tr.state_at(8.8).unwrap().yaw);
    }

    #[test]
    fn a_stuck_ugvs_scattered_fixes_neither_turn_nor_reset_its_heading() {
        // stuck in a drift for 200 s, its fixes scattered by up to
        // 0.6 m; the filter's velocity reached 0.9 m/s in any direction. A steady wrong front
        // cue and axes 0.3 rad off either way must not turn the heading round or put it on a
        // line of noise
        let run = |cfg: TrackConfig| {
            let mut tr = Track::new(cfg);
            let p = Vector2::new(-3.8, 41.6);
            tr.fix_full(0.0, p, Some(0.06), Some(0.06), 0.15);
            let mut rng = 12345u64;
            let mut u = || {
                rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            let mut worst = 0.0f64;
            for i in 1..1000 {
                let t = 0.2 * i as f64;
                let n = Vector2::new(u(), u()) * 1.0;
                let axis = 0.06 + 0.6 * u();
                tr.fix_full(t, p + n, Some(axis), Some(0.06 - PI), 0.15);
                if let Some(s) = tr.state_at(t) {
                    worst = worst.max(wrap_angle(s.yaw.unwrap() - 0.06).abs());
                }
            }
            worst
        };
        let worst = run(TrackConfig::default());
        // the axes' own scatter (0.3 rad either way) is all there is: no more than without the
        // motion checks and with cues never turning it
        let plain = run(TrackConfig { motion_speed: 0.0, flip_speed: 100.0, ..Default::default() });
        assert!(worst < 0.6 && worst <= plain + 0.02, "{worst} rad off at worst ({plain} without the motion checks)");
    }

    #[test]
    fn after_a_hold_an_axis_beyond_what_the_ugv_can_have_turned_is_not_fused() {
        // slowing from 0.7 to 0.2 m/s, heading 1.5 rad, no axis for
        // 2.4 s (the heading held, its variance growing), then axes 80 deg off came through the
        // grown gate and the heading went round
        let heading: f64 = 1.5;
        let dir = Vector2::new(heading.cos(), heading.sin());
        let run = |cfg: TrackConfig| {
            let mut tr = Track::new(cfg);
            let mut p = drive(&mut tr, 0.0, 4.0, Vector2::zeros(), 0.7, heading, false);
            let mut worst = 0.0f64;
            for i in 0..30 {
                let t = 4.0 + 0.2 * i as f64;
                p += dir * 0.2 * 0.2;
                let axis = match i {
                    0..=11 => None,
                    12..=14 => Some(heading + 1.4),
                    _ => Some(heading),
                };
                tr.fix(t, p, axis, 0.15);
                worst = worst.max(wrap_angle(tr.state_at(t).unwrap().yaw.unwrap() - heading).abs());
            }
            worst
        };
        let worst = run(TrackConfig::default());
        assert!(worst < 0.2, "{worst} rad off at worst");
        // without the turning radius (no bound on the rate, no reach) the same axes turn it round
        let ungated = run(TrackConfig { turning_radius_m: 0.0, ..Default::default() });
        assert!(ungated > 1.0, "the case is one the gate is needed for: {ungated} rad");
    }

    #[test]
    fn a_standing_ugvs_heading_is_not_turned_by_a_second_of_axes_square_to_it() {
        // the UGV drove at 0.4 m/s and stopped, its heading
        // held (no axis fused) for 1.8 s, then five axes 88 deg off in a row went through the
        // "beyond reach" escape and turned the heading 90 deg in 0.2 s; the UGV had not moved
        let heading: f64 = 2.35;
        let mut tr = Track::new(TrackConfig::default());
        let p = drive(&mut tr, 0.0, 4.0, Vector2::zeros(), 0.4, heading, true);
        let mut worst = 0.0f64;
        for i in 0..40 {
            let t = 4.0 + 0.2 * i as f64;
            let axis = match i {
                0..=8 => None,
                9..=18 => Some(heading - 1.53),
                _ => Some(heading),
            };
            let n = Vector2::new(((i * 37) % 11) as f64 / 11.0 - 0.5, ((i * 53) % 13) as f64 / 13.0 - 0.5) * 0.1;
            tr.fix(t, p + n, axis, 0.15);
            worst = worst.max(wrap_angle(tr.state_at(t).unwrap().yaw.unwrap() - heading).abs());
        }
        assert!(worst < 0.2, "two seconds of axes 88 deg off turned the standing UGV's heading by {worst} rad");
    }

    #[test]
    fn a_new_track_on_a_standing_ugv_with_scattered_fixes_is_not_turned_by_axes_off_it() {
        // a pattern seen in a mission (its cause not pinned): 1.3 s after
        // the track started on the standing UGV, its filtered positions wandering 0.75 m in
        // 0.6 s, the heading turned 83 deg in 0.2 s, and the next right axes took it on round.
        // The path length of scattered positions opens the "beyond reach" gate (0.2-0.4 m a fix
        // over the turning radius); with it this test's heading went 70 deg off, then round
        let heading: f64 = 1.9;
        let p = Vector2::new(3.0, 4.0);
        for (off, scatter) in [(1.22, 0.5), (1.05, 0.35), (1.4, 0.35)] {
            let mut tr = Track::new(TrackConfig::default());
            let mut worst = 0.0f64;
            for i in 0..40 {
                let t = 0.2 * i as f64;
                let n = Vector2::new(((i * 37) % 11) as f64 / 11.0 - 0.5, ((i * 53) % 13) as f64 / 13.0 - 0.5) * 2.0 * scatter;
                // the front cue starts it; three right axes, three frames without one, eight
                // axes `off`, then right ones again
                let axis = match i {
                    0..=2 => Some(heading),
                    3..=5 => None,
                    6..=13 => Some(heading + off),
                    _ => Some(heading),
                };
                tr.fix_full(t, p + n, axis, if i == 0 { Some(heading) } else { None }, 0.15);
                worst = worst.max(wrap_angle(tr.state_at(t).unwrap().yaw.unwrap() - heading).abs());
            }
            assert!(worst < 0.2, "axes {off} rad off, fixes scattered by {scatter} m: the standing UGV's heading turned by {worst} rad");
        }
    }

    #[test]
    fn a_heading_turned_round_comes_back_when_a_slowly_driving_ugv_shows_its_front() {
        // after such a flip the UGV drove on at 0.3-0.5 m/s (the controller slows for the
        // heading it believes is turned round) with the cue against the heading throughout
        let heading: f64 = 0.3;
        let dir = Vector2::new(heading.cos(), heading.sin());
        let mut tr = Track::new(TrackConfig::default());
        let end = drive(&mut tr, 0.0, 5.0, Vector2::zeros(), 0.45, heading, false);
        tr.yaw = Some((heading + PI, 0.0));
        for i in 0..20 {
            let t = 5.0 + 0.1 * i as f64;
            tr.fix_full(t, end + dir * 0.45 * (t - 5.0), Some(heading), Some(heading), 0.15);
        }
        assert!(wrap_angle(tr.state_at(6.9).unwrap().yaw.unwrap() - heading).abs() < 0.1, "{:?}", tr.state_at(6.9).unwrap().yaw);
    }

    #[test]
    fn without_yaw_fixes_the_heading_is_held_not_turned_on() {
        let mut tr = Track::new(TrackConfig::default());
        let p = Vector2::new(5.0, 5.0);
        tr.fix_full(0.0, p, Some(0.2), Some(0.2), 0.15);
        tr.fix_full(0.2, p, Some(0.2), None, 0.15);
        // a rate picked up from noise, then 2 s of fixes without an axis (the box at the edge)
        tr.yaw = Some((0.2, 0.7));
        for i in 2..12 {
            tr.fix_full(0.2 * i as f64, p, None, None, 0.15);
        }
        let s = tr.state_at(2.2).unwrap();
        // held from the first prediction that starts 0.5 s after the last yaw (0.2 s steps)
        assert!(wrap_angle(s.yaw.unwrap() - 0.2).abs() < 0.7 * (0.5 + 0.2) + 0.02, "held after 0.5 s: {:?}", s.yaw);
        assert_eq!(s.yaw_rate, 0.0);
    }
}

