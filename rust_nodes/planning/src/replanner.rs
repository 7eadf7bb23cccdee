//! The planner's state between messages (`Planner`): the goal, the path, the UGV's progress,
//! and the re-planning rules (blocked, off the path, rising cost, repairs, retries, cusps).
use crate::*;

/// Why the planner (re)planned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trigger {
    NewGoal,
    /// The map changed on or near the path and the path is no longer clear.
    Blocked,
    /// The UGV is off its path (`offpath_replan_m`).
    OffPath,
    /// The map changed on the path ahead and its cost rose by `rising_replan_cost` (still clear).
    Rising,
}

/// A re-connection at a cusp (`Planner::reconnect_at_cusp`): how far off the UGV was there and
/// what replaced the stretch after the cusp (None: no clear one-way curve was found; the path
/// was kept).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reconnect {
    /// The UGV's heading minus the path's at the cusp (rad), and its distance from the path's
    /// line there (m).
    pub heading_err: f64,
    pub offset_m: f64,
    /// The one-way (Dubins) curve's length, and the length of the path's stretch it replaced (m).
    pub length_m: Option<f64>,
    pub replaced_m: f64,
}

/// The planner's state between messages: the goal, the current path, how far along the UGV is,
/// and the re-planning rule (the map changed near the path -> check it -> re-plan if blocked).
#[derive(Clone, Debug, Default)]
pub struct Planner {
    pub cfg: PlannerConfig,
    pub goal: Option<Pose2>,
    pub path: Vec<Pose2>,
    /// Index of the path pose nearest the UGV (never moves back).
    pub progress: usize,
    pub replans: u64,
    /// The UGV's speed along its heading (m/s, negative reversing), for re-plans while moving
    /// and the progress at cusps, and its last pose (`track`).
    pub speed: f64,
    pub ugv: Pose2,
    /// The footprint cost of each path pose on the map the path was planned on.
    pub planned_cost: Vec<i16>,
    /// A path was found for the current goal (else retries get the full planning time).
    pub goal_planned: bool,
    /// The cusp pose last checked by `reconnect_at_cusp` (each cusp is looked at once).
    pub cusp_checked: Option<Pose2>,
    /// `ugv` holds a tracked pose (`track` was called).
    pub tracked: bool,
    /// Retries in a row that found no path (`retry_time_max_s`).
    pub failed_retries: u32,
    /// The path is the clear part of a blocked one (`blocked_keep_m`), not a way to the goal:
    /// retries go on as without a path.
    pub partial: bool,
    /// Repairs since the last whole plan (`repair_max_in_a_row`).
    pub repairs_in_a_row: u32,
}

#[derive(Clone, Debug)]
pub struct PlanOutcome {
    pub trigger: Trigger,
    pub result: Result<ompl::PlanResult, String>,
    /// A repair (`repair_beyond_m`): only the stretch round a block far ahead was planned again.
    pub repair: Option<Repair>,
}

/// What a repair (`Planner::repair`) did: how far ahead the block was, and the length of the old
/// path's stretch replaced and of the new one (m, along the paths).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Repair {
    pub block_ahead_m: f64,
    pub replaced_m: f64,
    pub length_m: f64,
}

impl Planner {
    pub fn new(cfg: PlannerConfig) -> Planner {
        Planner { cfg, ..Default::default() }
    }

    /// A new goal: plan from `from` with the full planning time.
    pub fn set_goal(&mut self, map: &Costmap, from: Pose2, goal: Pose2) -> PlanOutcome {
        self.goal = Some(goal);
        self.goal_planned = false;
        self.failed_retries = 0;
        self.partial = false;
        self.replan(map, from, Trigger::NewGoal)
    }

    fn replan(&mut self, map: &Costmap, from: Pose2, trigger: Trigger) -> PlanOutcome {
        let t = if trigger == Trigger::NewGoal { self.cfg.planning_time_s } else { self.cfg.replanning_time_s };
        self.replan_in(map, from, trigger, t, self.cfg.sample_margin_m)
    }

    /// Re-plan with planning time `t` (s), sampling within `margin` (m) round start and goal.
    fn replan_in(&mut self, map: &Costmap, from: Pose2, trigger: Trigger, t: f64, margin: f64) -> PlanOutcome {
        let goal = self.goal.expect("replan without a goal");
        // a goal an obstacle came too near: the nearest clear pose within goal_tolerance_m
        let goal = reachable_goal(map, goal, &self.cfg).unwrap_or(goal);
        // moving: from where the UGV can stop on the current path, that path kept up to there
        let lead = if matches!(trigger, Trigger::Blocked | Trigger::Rising) { self.lead_in(from) } else { None };
        // a block close ahead of the start, the way the UGV goes: not that way first
        let start = lead.as_ref().map_or(from, |(_, s)| *s);
        let closed = if matches!(trigger, Trigger::Blocked | Trigger::Rising) { self.closed_ahead(map, start, trigger) } else { None };
        let start_map = closed.as_ref().map(|d| Costmap { grid: map.grid, data: d });
        let start_map = start_map.as_ref().unwrap_or(map);
        // and from its pose at the same time, on a second thread, for when no path starts there
        // (one after the other, such a re-plan took 330-385 ms, twice the planning time)
        let cfg = &self.cfg;
        let (mut result, from_pose) = match &lead {
            Some((_, start)) => std::thread::scope(|s| {
                let h = s.spawn(|| plan_within(map, from, goal, t, margin, cfg));
                let r = plan_within(start_map, *start, goal, t, margin, cfg);
                (r, Some(h.join().expect("the planning thread panicked")))
            }),
            None => {
                let r = plan_within(start_map, from, goal, t, margin, cfg);
                // nothing with the way ahead closed: as before
                let found = matches!(&r, Ok(p) if p.exact);
                (if closed.is_some() && !found { plan_within(map, from, goal, t, margin, cfg) } else { r }, None)
            }
        };
        let mut prefix: Vec<Pose2> = Vec::new();
        if let (Some((lead, stop)), Some(from_pose)) = (lead, from_pose) {
            if matches!(&result, Ok(r) if r.exact) {
                prefix = lead;
            } else {
                result = from_pose;
                // a path from the pose that begins against the motion, or turns back before
                // the UGV can stop: it brakes to where it stops first whatever the path says,
                // then comes back (it ran past such a path's start by up to 1.1 m, off it); the
                // path says so
                if let Ok(r) = &result {
                    let braking = path_length(&lead) + (stop[0] - lead[lead.len() - 1][0]).hypot(stop[1] - lead[lead.len() - 1][1]);
                    let turns_back = r.poses.len() > 1
                        && (drives_forward(&r.poses[0], &r.poses[1]) != (self.speed > 0.0)
                            || cusps(&r.poses).first().is_some_and(|&c| path_length(&r.poses[..=c]) < braking));
                    if r.exact && turns_back {
                        prefix = lead.clone();
                        prefix.push(stop);
                        prefix.extend(lead.iter().skip(1).rev());
                    }
                }
            }
        }
        if let Ok(r) = &mut result {
            if r.exact && !prefix.is_empty() {
                prefix.extend_from_slice(&r.poses);
                r.length_m += path_length(&prefix[..prefix.len() - r.poses.len() + 1]);
                r.poses = std::mem::take(&mut prefix);
            }
        }
        // re-costing: only a cheaper way than the current one, which is still clear
        if trigger == Trigger::Rising && self.cfg.rising_keep_margin >= 0.0 && self.progress < self.path.len() {
            if let Ok(r) = &result {
                let (new, old) = (path_cost(&r.poses, map, &self.cfg), path_cost(&self.path[self.progress..], map, &self.cfg));
                if r.exact && new >= (1.0 - self.cfg.rising_keep_margin) * old {
                    result = Err(format!("the path found costs {new:.1}, the current one's rest {old:.1}: not cheaper by {:.0} %", 100.0 * self.cfg.rising_keep_margin));
                }
            }
        }
        match &mut result {
            Ok(r) if r.exact => {
                self.path = r.poses.clone();
                self.note_planned_cost(map);
                self.progress = 0;
                self.goal_planned = true;
                self.failed_retries = 0;
                self.partial = false;
                self.repairs_in_a_row = 0;
                if trigger != Trigger::NewGoal {
                    self.replans += 1;
                }
            }
            // re-costing found nothing better in its time: the old path is still clear, kept,
            // judged from now on against this map (so it is not re-planned again at once)
            _ if trigger == Trigger::Rising => self.note_planned_cost(map),
            // blocked far enough ahead: drive on up to short of the block meanwhile
            _ if trigger == Trigger::Blocked && self.keep_clear_part(map) => {}
            // no path: none is published, the controller stops (the old one is blocked)
            _ => {
                self.path.clear();
                self.partial = false;
            }
        }
        PlanOutcome { trigger, result, repair: None }
    }

    /// The map for a re-plan from `start` with the way ahead closed (`retreat_within_m`): a copy
    /// with the start's footprint cleared (as `plan_within` would) and the cells ahead of it,
    /// beyond its footprint's front (or rear, backing up) circle and within retreat_within_m +
    /// 2 m, lethal. None where the path's block (`Blocked`) or rise (`Rising`) is not within
    /// retreat_within_m of the start, ahead of it the way the UGV goes.
    fn closed_ahead(&self, map: &Costmap, start: Pose2, trigger: Trigger) -> Option<Vec<i8>> {
        let c = &self.cfg;
        if !(c.retreat_within_m > 0.0) || self.progress + 1 >= self.path.len() {
            return None;
        }
        let at = if trigger == Trigger::Blocked { self.first_blocked_ahead(map) } else { self.rising_ahead(map) }?;
        // the way it goes: its motion's, or standing, its path's where it is
        let forward = if self.speed.abs() > 0.05 { self.speed > 0.0 } else { drives_forward(&self.path[self.progress], &self.path[self.progress + 1]) };
        let way = if forward { 1.0 } else { -1.0 };
        let (s, co) = start[2].sin_cos();
        let along = |x: f64, y: f64| way * ((x - start[0]) * co + (y - start[1]) * s);
        let b = self.path[at];
        let d = (b[0] - start[0]).hypot(b[1] - start[1]);
        if d > c.retreat_within_m || along(b[0], b[1]) <= 0.0 {
            return None;
        }
        let g = map.grid;
        let mut data = map.data.to_vec();
        clear_footprint(&mut data, &g, start, &c.circles_x_m, c.max_cost);
        let front = c.circles_x_m.iter().map(|&x| way * x).fold(0.0, f64::max) + g.resolution;
        for (ix, iy) in g.disc(start[0], start[1], c.retreat_within_m + 2.0) {
            let (x, y) = g.center(ix, iy);
            if along(x, y) > front {
                data[g.flat(ix, iy)] = LETHAL;
            }
        }
        Some(data)
    }

    /// The path blocked and no new one found: keep it up to `blocked_keep_m` before its first
    /// blocked pose ahead, if that leaves 1 m or more ahead of the UGV (a path already cut,
    /// still clear, is kept as it is). Whether it was kept.
    fn keep_clear_part(&mut self, map: &Costmap) -> bool {
        let keep = self.cfg.blocked_keep_m;
        if !(keep > 0.0) || self.path.len() < 2 || self.progress >= self.path.len() {
            return false;
        }
        let Some(blocked) = self.first_blocked_ahead(map) else { return self.partial };
        let limit = path_length(&self.path[self.progress..=blocked.max(self.progress)]) - keep;
        // the last pose within `limit` of the progress along the path, and how far along it is
        let (mut end, mut along) = (self.progress, 0.0);
        while end + 1 < blocked {
            let step = path_length(&self.path[end..=end + 1]);
            if along + step > limit {
                break;
            }
            along += step;
            end += 1;
        }
        if along < 1.0 {
            return false;
        }
        self.path.truncate(end + 1);
        self.planned_cost.truncate(end + 1);
        self.partial = true;
        true
    }

    /// There is no way to the goal yet: no path, or only the clear part of a blocked one.
    pub fn needs_path(&self) -> bool {
        self.goal.is_some() && (self.path.is_empty() || self.partial)
    }

    /// Where the UGV, moving at `speed`, will have stopped (braking at replan_brake_mps2 after
    /// replan_latency_s), and the poses that lead there: along its current path when it is on
    /// it where its progress says, going its way, with no cusp or end before; else straight
    /// along its heading. None when it (nearly) stands or braking is off. Blocked poses do not
    /// shorten it: a drift forming right ahead, the UGV brakes into its edge either way, and a
    /// path from where it stops is one it can follow (one from its pose it would overshoot);
    /// when no path starts there the re-plan falls back to the UGV's pose (and a path from there
    /// that turns back before the UGV can stop gets the way to the stop and back first).
    fn lead_in(&self, from: Pose2) -> Option<(Vec<Pose2>, Pose2)> {
        let c = &self.cfg;
        let v = self.speed;
        if !(c.replan_brake_mps2 > 0.0) || v.abs() < 0.3 {
            return None;
        }
        let want = v * v / (2.0 * c.replan_brake_mps2) + v.abs() * c.replan_latency_s;
        let p = &self.path;
        let forward_at = |i: usize| drives_forward(&p[i], &p[i + 1]);
        let on_path = self.progress + 2 < p.len()
            && (p[self.progress][0] - from[0]).hypot(p[self.progress][1] - from[1]) < 1.0
            && forward_at(self.progress) == (v > 0.0);
        if on_path {
            let (mut acc, mut j) = (0.0, self.progress);
            while acc < want && j + 2 < p.len() && forward_at(j + 1) == (v > 0.0) {
                acc += (p[j + 1][0] - p[j][0]).hypot(p[j + 1][1] - p[j][1]);
                j += 1;
            }
            if acc >= want {
                return Some((p[self.progress..j].to_vec(), p[j]));
            }
        }
        // straight on along the heading, at the path's pose spacing
        let n = (want / c.step_m.max(0.05)).ceil().max(1.0) as usize;
        let (s, co) = from[2].sin_cos();
        let dir = v.signum();
        let poses: Vec<Pose2> = (0..=n)
            .map(|k| {
                let d = dir * want * k as f64 / n as f64;
                [from[0] + co * d, from[1] + s * d, from[2]]
            })
            .collect();
        let (last, lead) = poses.split_last().unwrap();
        Some((lead.to_vec(), *last))
    }

    /// How far the UGV (as last tracked) is from its path where its progress is; None without
    /// a goal or a path.
    pub fn off_path(&self) -> Option<f64> {
        let q = self.path.get(self.progress).filter(|_| self.goal.is_some())?;
        Some((q[0] - self.ugv[0]).hypot(q[1] - self.ugv[1]))
    }

    /// Re-plan from the UGV's pose if it is off its path by more than `offpath_replan_m`; with
    /// how far off it was.
    pub fn replan_if_off_path(&mut self, map: &Costmap) -> Option<(f64, PlanOutcome)> {
        let m = self.cfg.offpath_replan_m;
        let d = self.off_path().filter(|&d| m > 0.0 && d > m && !self.at_goal())?;
        Some((d, self.replan(map, self.ugv, Trigger::OffPath)))
    }

    /// The tracked UGV is within `at_goal_m` of the goal.
    pub fn at_goal(&self) -> bool {
        let m = self.cfg.at_goal_m;
        m > 0.0 && self.tracked && self.goal.is_some_and(|g| (g[0] - self.ugv[0]).hypot(g[1] - self.ugv[1]) <= m)
    }

    /// With a goal and no path (the last plan or re-plan failed; or only the clear part of a
    /// blocked one, `partial`), try again from `from` with the full planning time: the
    /// controller has stopped the UGV (or drives it on to short of the block), there is no latency to keep (with
    /// the re-planning time, a UGV stopped at a drift's edge, its only way out a long one backing
    /// up, stood for 146 s). The trigger is `NewGoal` while the goal never had a path, else
    /// `Blocked` (a re-plan).
    pub fn retry(&mut self, map: &Costmap, from: Pose2) -> Option<PlanOutcome> {
        let trigger = if self.goal_planned { Trigger::Blocked } else { Trigger::NewGoal };
        let t = self.retry_time_s();
        // the sampling box grows with the retries that found nothing
        let margin = self.cfg.sample_margin_m * 2f64.powi(self.failed_retries.min(8) as i32);
        let out = (self.needs_path() && !self.at_goal()).then(|| self.replan_in(map, from, trigger, t, margin))?;
        if !matches!(&out.result, Ok(r) if r.exact) {
            self.failed_retries += 1;
        }
        Some(out)
    }

    /// The next retry's planning time: planning_time_s doubled for each retry in a row that
    /// found nothing, at most retry_time_max_s.
    pub fn retry_time_s(&self) -> f64 {
        let c = &self.cfg;
        (c.planning_time_s * 2f64.powi(self.failed_retries.min(16) as i32)).min(c.retry_time_max_s.max(c.planning_time_s))
    }

    /// Advance the progress index to the pose nearest the UGV (within the next 40 poses, not
    /// past a cusp it has not reached; set `speed` first).
    pub fn track(&mut self, ugv: Pose2) {
        self.ugv = ugv;
        self.tracked = true;
        self.progress = advance(&self.path, self.progress, ugv, self.speed);
    }

    /// Cells changed (indices into the map's grid): if any lies within recheck_margin_m of the
    /// rest of the path, check the path and re-plan at once from `from` when it is blocked.
    /// None: nothing to do.
    pub fn on_map_change(&mut self, map: &Costmap, changed: &[u32], from: Pose2) -> Option<PlanOutcome> {
        if self.goal.is_none() || self.path.is_empty() || self.at_goal() {
            return None;
        }
        let m = self.cfg.recheck_margin_m;
        let rest = &self.path[self.progress..];
        // bounding box of the rest of the path, grown by the margin, to discard far changes fast
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for p in rest {
            x0 = x0.min(p[0]);
            y0 = y0.min(p[1]);
            x1 = x1.max(p[0]);
            y1 = y1.max(p[1]);
        }
        let near = changed.iter().any(|&k| {
            let (x, y) = map.grid.center_of(k as usize);
            x >= x0 - m && x <= x1 + m && y >= y0 - m && y <= y1 + m && rest.iter().any(|p| (p[0] - x).hypot(p[1] - y) <= m)
        });
        if !near {
            return None;
        }
        if self.first_blocked_ahead(map).is_some() {
            return Some(self.repair(map).unwrap_or_else(|| self.replan(map, from, Trigger::Blocked)));
        }
        if self.rising_ahead(map).is_some() {
            return Some(self.replan(map, from, Trigger::Rising));
        }
        None
    }

    /// Remember the path's footprint costs on `map`: what the re-costing rule compares against.
    fn note_planned_cost(&mut self, map: &Costmap) {
        self.planned_cost = self.path.iter().map(|&p| map.pose_cost(p, &self.cfg)).collect();
    }

    /// The first pose within `rising_horizon_m` ahead of the progress whose footprint cost has
    /// risen by `rising_replan_cost` or more since the path was planned.
    pub fn rising_ahead(&self, map: &Costmap) -> Option<usize> {
        let c = &self.cfg;
        if c.rising_replan_cost <= 0 || self.planned_cost.len() != self.path.len() {
            return None;
        }
        let mut along = 0.0;
        for i in self.progress..self.path.len() {
            if i > self.progress {
                let (a, b) = (self.path[i - 1], self.path[i]);
                along += (b[0] - a[0]).hypot(b[1] - a[1]);
            }
            if along > c.rising_horizon_m {
                break;
            }
            if map.pose_cost(self.path[i], c) - self.planned_cost[i] >= c.rising_replan_cost {
                return Some(i);
            }
        }
        None
    }

    /// At a cusp of the path that the UGV has reached (within 0.2 m of it, or turned back at it,
    /// nearly standing): if its heading or its place is off the path's there (`cusp_reconnect_rad`,
    /// `cusp_reconnect_m`), the stretch after the cusp is replaced by a one-way curve from the
    /// UGV's pose to a pose of the path further on (see `PlannerConfig::cusp_reconnect_rad`), and
    /// the progress restarts on it. None: not at an unchecked cusp, or on the path there. Call
    /// after `track`.
    pub fn reconnect_at_cusp(&mut self, map: &Costmap) -> Option<Reconnect> {
        let c = self.cfg.clone();
        let (p, ugv, v) = (&self.path, self.ugv, self.speed);
        if !(c.cusp_reconnect_rad > 0.0) || self.goal.is_none() || p.len() < 3 || v.abs() > 0.3 {
            return None;
        }
        let lo = self.progress.saturating_sub(2);
        let hi = (self.progress + 4).min(p.len());
        let cusp = lo + *cusps(&p[lo..hi]).first()?;
        if self.cusp_checked == Some(p[cusp]) {
            return None;
        }
        let forward_after = drives_forward(&p[cusp], &p[cusp + 1]);
        let to_cusp = (p[cusp][0] - ugv[0]).hypot(p[cusp][1] - ugv[1]);
        let turned_back = self.progress >= cusp && v.abs() > 0.02 && (v > 0.0) == forward_after;
        if to_cusp > 0.2 && !(turned_back && to_cusp < TURN_BACK_REACH_M) {
            return None;
        }
        self.cusp_checked = Some(p[cusp]);
        let heading_err = snow_common::frames::wrap_angle(ugv[2] - p[cusp][2]);
        let (s, co) = p[cusp][2].sin_cos();
        let offset_m = (-(ugv[0] - p[cusp][0]) * s + (ugv[1] - p[cusp][1]) * co).abs();
        if heading_err.abs() <= c.cusp_reconnect_rad && offset_m <= c.cusp_reconnect_m {
            return None;
        }
        // the stretch after the cusp, up to the next cusp or the path's end
        let end = cusps(&p[cusp..]).first().map_or(p.len() - 1, |&k| cusp + k);
        let mut out = Reconnect { heading_err, offset_m, length_m: None, replaced_m: 0.0 };
        let mut along = 0.0;
        for j in cusp + 1..=end {
            along += (p[j][0] - p[j - 1][0]).hypot(p[j][1] - p[j - 1][1]);
            if along < c.cusp_reconnect_min_m && j < end {
                continue;
            }
            if along > c.cusp_reconnect_max_m {
                break;
            }
            let length = one_way_curve(ugv, p[j], c.turning_radius_m, forward_after, 1).1;
            if length > 0.5 + 1.1 * along {
                continue;
            }
            let n = (length / c.step_m.max(0.05)).ceil().max(1.0) as usize;
            let mut curve = one_way_curve(ugv, p[j], c.turning_radius_m, forward_after, n).0;
            // its ends exactly (the headings come back from OMPL turned round and back)
            (curve[0], curve[n]) = (ugv, p[j]);
            // where the UGV stands may be costly already (the planner clears its footprint)
            let Some(first) = curve.iter().position(|&q| map.pose_clear(q, &c)) else { continue };
            if curve[first..].iter().any(|&q| !map.pose_clear(q, &c)) {
                continue;
            }
            let mut path = curve;
            path.extend_from_slice(&p[j + 1..]);
            self.path = path;
            self.note_planned_cost(map);
            self.progress = 0;
            out.length_m = Some(length);
            out.replaced_m = along;
            break;
        }
        Some(out)
    }

    /// The path blocked `repair_beyond_m` or more ahead: plan again only the stretch round the
    /// block, from the pose `repair_margin_m` before its first blocked pose to the pose that far
    /// past the blocked stretch (after which the path is clear for that far), in the re-planning
    /// time, and keep the path before and after it. None (nothing changed) where the block is
    /// nearer, the path is only the clear part of a blocked one, no way round is found, the way
    /// found is longer than `repair_max_ratio` x the stretch + `repair_max_extra_m`, the path
    /// mended is still blocked further on, or `repair_max_in_a_row` repairs came since the last
    /// whole plan.
    fn repair(&mut self, map: &Costmap) -> Option<PlanOutcome> {
        let (result, repair) = self.repaired(map)?;
        self.path = result.poses.clone();
        self.note_planned_cost(map);
        self.progress = 0;
        self.replans += 1;
        self.failed_retries = 0;
        self.repairs_in_a_row += 1;
        Some(PlanOutcome { trigger: Trigger::Blocked, result: Ok(result), repair: Some(repair) })
    }

    /// `repair`'s new path (the whole of it, from the progress on) and what it did; the planner
    /// as it was.
    fn repaired(&self, map: &Costmap) -> Option<(ompl::PlanResult, Repair)> {
        let c = &self.cfg;
        if !(c.repair_beyond_m > 0.0) || self.partial || self.progress >= self.path.len() || self.repairs_in_a_row >= c.repair_max_in_a_row {
            return None;
        }
        let first = self.first_blocked_ahead(map)?;
        let p = &self.path;
        let ahead = path_length(&p[self.progress..=first]);
        if ahead < c.repair_beyond_m {
            return None;
        }
        let blocked = blocked_by(map, c, self.tracked.then_some(self.ugv), p.last().copied());
        // leave the path repair_margin_m before the block (it is repair_beyond_m ahead: past
        // where a moving UGV can stop, so the path up to there is driven as it is)
        let leave = (self.progress..first).rev().find(|&i| path_length(&p[i..=first]) >= c.repair_margin_m)?;
        // back on it where it has been clear for repair_margin_m past the blocked stretch
        let (mut clear_from, mut back) = (None, None);
        for i in first + 1..p.len() {
            if blocked(p[i]) {
                clear_from = None;
                continue;
            }
            let from = *clear_from.get_or_insert(i);
            if path_length(&p[from..=i]) >= c.repair_margin_m || i + 1 == p.len() {
                back = Some(i);
                break;
            }
        }
        let back = back?;
        let local = plan_within(map, p[leave], p[back], c.replanning_time_s, c.sample_margin_m, c).ok().filter(|r| r.exact)?;
        let (replaced_m, length_m) = (path_length(&p[leave..=back]), path_length(&local.poses));
        if !(length_m <= c.repair_max_ratio * replaced_m + c.repair_max_extra_m) {
            return None;
        }
        let mut path = p[self.progress..leave].to_vec();
        path.extend_from_slice(&local.poses);
        path.extend_from_slice(&p[back + 1..]);
        if path.iter().any(|&q| blocked(q)) {
            return None;
        }
        let repair = Repair { block_ahead_m: ahead, replaced_m, length_m };
        Some((ompl::PlanResult { length_m: path_length(&path), cost: path_cost(&path, map, c), poses: path, ..local }, repair))
    }

    /// The rest of the path is clear on this map.
    pub fn path_clear(&self, map: &Costmap) -> bool {
        self.first_blocked_ahead(map).is_none()
    }

    /// The first blocked pose of the rest of the path, the cells round the tracked UGV taken as
    /// passable (`first_blocked_by`).
    pub fn first_blocked_ahead(&self, map: &Costmap) -> Option<usize> {
        first_blocked_by(&self.path, self.progress, map, &self.cfg, self.tracked.then_some(self.ugv))
    }
}

#[cfg(test)]
mod tests;
