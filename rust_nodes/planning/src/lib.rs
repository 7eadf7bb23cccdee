//! UGV planning (see README.md): OMPL's Reeds-Shepp state space and RRT* (Debian's libompl
//! through a C shim) on the mapper's costmap, the path checks the re-planning needs, and the
//! planner's state (when to re-plan). No ROS here: planner_node is the thin adapter.
pub mod ompl;
pub mod teb;

pub use ompl::{one_way_curve, rs_distance, rs_interpolate, rs_segments, Pose2};
use serde::{Deserialize, Serialize};
use snow_common::GridSpec;

/// The costmap's values (mapper_node's /map/costmap; their home is snow_common::grid::cost).
pub use snow_common::grid::cost::{INSCRIBED, LETHAL};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// Turning radius of the paths (m): the UGV can do 1.96 (wheelbase / tan(max steer)); the
    /// margin is for slip in snow (the controller clamps to the vehicle's own).
    pub turning_radius_m: f64,
    /// Footprint: circle centres along the body (m, body x); each circle's radius is the
    /// costmap's inscribed inflation radius (0.8 m): the simulated UGV collides within 0.8 m of
    /// its centre (the circle at 0), the ones at +-0.45 m cover the 1.8 m long body.
    pub circles_x_m: Vec<f64>,
    /// A circle centre on a cell this costly or more is a collision (99: within the inscribed
    /// radius of a lethal cell).
    pub max_cost: i8,
    pub allow_unknown: bool,
    /// Cost taken for unknown cells when they are allowed.
    pub unknown_cost: f64,
    /// Cost per metre = 1 + cost_weight * cell cost / 100 (road 1 -> 1.1, off-road 40 -> 5).
    pub cost_weight: f64,
    /// Planning time for a new goal, and for a re-plan after a map change (s).
    pub planning_time_s: f64,
    pub replanning_time_s: f64,
    /// Each retry that finds no path doubles the next one's time, from planning_time_s up to
    /// this (s): the UGV stands meanwhile, and the long detours round a drift that blocks the
    /// road were found by a 2 s RRT* only now and then (the short course's seed 5 stood 90 s).
    pub retry_time_max_s: f64,
    /// A re-plan after the map blocked the path that finds nothing keeps the path's clear part
    /// up to this far (m) before the first blocked pose, when that leaves at least 1 m ahead of
    /// the UGV: it drives on while the retries look for a way (it stood at every such block,
    /// blocks 10-30 m ahead on a detour through powder among them, for 2-30 s each). 0: off
    /// (the path is dropped and the UGV stops at once).
    pub blocked_keep_m: f64,
    /// Repair: the map blocks the path this far ahead of the UGV or more (m, along the path):
    /// first only the stretch round the block is planned again, from the path's pose
    /// repair_margin_m before the first blocked pose to one repair_margin_m past the blocked
    /// stretch (the first pose after which the path is clear for repair_margin_m), in the
    /// re-planning time; the path is kept before and after it. Where that finds no way, or the
    /// path so mended is still blocked further on, the whole way is re-planned as before. A
    /// whole re-plan in 0.15 s takes whichever way it finds first: on the short course's seed 14
    /// at 8271763 the route flipped between the gaps either side of a drift for 200 s, with
    /// blocks 1-23 m from the UGV, most of them 5 m or more. 0: off, the default: at 8 m, in the
    /// short course's seed 1 (d027c5c) repairs of 10-15 m stretches came back 22-33 m long, and
    /// repairs of repairs made a 34 m path 78 m with loops; it wants a bound on the stretch
    /// planned against the one it replaces, and a batch, before it is on.
    pub repair_beyond_m: f64,
    pub repair_margin_m: f64,
    /// A repair's new stretch may be at most repair_max_ratio x the length of the stretch it
    /// replaces + repair_max_extra_m (m); a longer one is dropped and the whole way re-planned
    /// (a 0.15 s RRT* round a block came back two or three times as long, and with loops, in
    /// the short course's seed 1 at d027c5c). Round a 2 m drift across a 5 m road, the 13.3 m
    /// stretch's shortest way round with the 3 m turning radius and the clearance is about 15 m,
    /// and 1 s of RRT* found 16.8-22.9 m in five runs (the repair's test): 1.5 x + 4 m lets those
    /// by (24 m) and drops a way round twice as long.
    pub repair_max_ratio: f64,
    pub repair_max_extra_m: f64,
    /// Repairs in a row (no whole plan between) at most; the next block re-plans the whole way
    /// (each repair may lengthen the path: repairs of repairs made a 34 m path 78 m).
    pub repair_max_in_a_row: u32,
    /// RRT* samples (and the path stays) within the box round the start and the goal grown by
    /// this (m), doubled for each retry in a row that found nothing; 0: the whole costmap. On
    /// the costmaps of the short course's seed 5 (a mission bag of the eleventh session), from
    /// the UGV standing at a drift to the goal 25-40 m on, `snow_nav eval plan-at`: 2 s plans
    /// over the whole 220 m map found a way 4 and 1 times in 10, within 10 m 10 and 9 in 10;
    /// 0.15 s re-plans 0 and 4 in 20 (docs/planning.md, "Eleventh session").
    pub sample_margin_m: f64,
    /// A new path keeps this much clearance (m) beyond the footprint's where it can: it is
    /// planned on the map with every cell within this of a collision cell (cost max_cost or
    /// more; centre to centre) costing max_cost - 1 (98) at least, and judged blocked on the map
    /// as it is. Such cells are dear (10.8 per metre, powder 5), not collisions: a gap too narrow
    /// for the clearance is still driven through. A drift's or powder's edge flickers by a cell
    /// between updates (noise about the lethal height): on the short course's seed 14 at
    /// 8271763, where the route flipped between the gaps either side of a drift for 200 s, 17 of
    /// the 34 blocks came with cells 0.8-1.2 m from the path turning 99 -> 100 and back within
    /// 5 s, and where cells under the path's footprint centres turned inscribed, they had cost
    /// 44-80 before (0.9-1.1 m from a lethal cell). (As collisions, with a plan on the map as it
    /// is where that found nothing, in as much time again, the short course's seed 12 stood at
    /// a narrow gap for 200 s: its retries took twice as long and were blocked meanwhile.) 0.4:
    /// the eight cells round each (at 0.25 m). 0: off (as before).
    pub plan_clearance_m: f64,
    pub simplify_time_s: f64,
    /// informed (InformedRRTstar) or rrtstar.
    pub planner: String,
    /// Seed of each plan's random streams, with the map, start, goal and time mixed in (the
    /// same request draws the same samples).
    pub seed: u32,
    /// RRT* iterations of a plan of 1 s (0: as many as the planning time allows); a plan of t
    /// seconds runs this x sqrt(t), as RRT* does in the time (each iteration costs about as
    /// much more as the tree has grown: docs/planning.md, "Repeatable plans"). With a count a
    /// plan is the same on every run for the same request (`ompl::PlanRequest::
    /// max_iterations`); the time then caps it at `COUNTED_TIME_CAP` x the planning time, so a
    /// machine too slow for the count keeps a latency bound and loses the repeatability.
    pub iterations_1s: f64,
    /// Spacing of the path's poses (m).
    pub step_m: f64,
    /// Cells changed within this distance of the path make it be checked again (m).
    pub recheck_margin_m: f64,
    /// RRT* draws this fraction of its samples on cells costing at most road_sample_cost (the
    /// road), the rest uniformly (it stays asymptotically optimal).
    pub road_sample_bias: f64,
    pub road_sample_cost: i8,
    /// Reversing costs this many times more than driving forward; a change of direction costs
    /// cusp_penalty_m (as that many metres of road).
    pub reverse_factor: f64,
    pub cusp_penalty_m: f64,
    /// A re-plan while the UGV moves starts where it can stop on the current path: that far
    /// ahead of it along the path (braking at replan_brake_mps2 after replan_latency_s), and the
    /// new path is the current one up to there, then the new one (a re-plan from the UGV's pose
    /// that began by backing up had the UGV braking a metre past the new path's start). Not past
    /// the first blocked pose, a cusp or a change of direction; 0 brake: from the UGV's pose.
    pub replan_brake_mps2: f64,
    pub replan_latency_s: f64,
    /// The tracked UGV this far (m) from its path where its progress is: re-plan from it (the
    /// path no longer tells where it is going: it was driven off it, or the path changed under
    /// it). 0: off.
    pub offpath_replan_m: f64,
    /// The tracked UGV within this (m) of the goal: neither a map change, nor its place off the
    /// path, nor a retry re-plans (the rest of the path is driven as it is; mission_node's
    /// goal_tolerance_m, within which the mission is done once the UGV stands). Re-costed there,
    /// a goal 0.17 m away got a 7.9 m manoeuvre, and the UGV drove off it as the mission
    /// declared it done (mission seed 6, fourteenth session, with 0.3 m, pure pursuit's
    /// goal_tolerance, here then); a UGV backing up to its goal 0.8 m away got a 6.1 m one, and
    /// drove 2.7 m off it as the mission ended (seed 7, fifteenth session). 0: off.
    pub at_goal_m: f64,
    /// A goal within this (m) of the start: the unknown cells within this + a cell of the start
    /// are passable for that plan, as the footprint's are (`clear_footprint`). It is the disc
    /// the mapper leaves out round the tracked UGV (mapper's `ugv_exclusion_radius_m`), which a
    /// standing UGV never lets it see again: stress seed 4 (twenty-fifth session) stood 1.1 m
    /// short of its goal for 75 s, every retry "goal not clear", the goal's cells unknown. Only
    /// near the goal, so first plans and re-plans on the way are as before. 0: off.
    pub near_goal_unknown_m: f64,
    /// A block (or snow rising, the re-costing rule) on the path within this (m) ahead of where
    /// the re-plan starts (the stop pose of a moving UGV, or its pose), the way it drives: the
    /// new path may not begin that way. The cells ahead of the start, beyond its footprint and
    /// within this + 2 m of it, are lethal for that plan (if it finds nothing, it is planned
    /// as before). Such a block is a drift forming round the UGV's way; from a standing start
    /// Reeds-Shepp turns began 0.9-2.2 m forward into it, and five such re-plans in 2 s crept
    /// the UGV 0.2 m on into snow that rose to stuck depth (mission seed 9, fourteenth session;
    /// 0.2 m further back the drift's full height was under it). 0: off.
    pub retreat_within_m: f64,
    /// Re-costing: a map change that raises the cost under the path, within rising_horizon_m
    /// ahead of the UGV, by rising_replan_cost or more since the path was planned (snow
    /// building up on it, not yet blocking it) re-plans at once, so a drift forming ahead is
    /// driven round while there is room, not when it has become lethal right in front. The
    /// new path is judged on the map it was planned on, so a path that keeps crossing the snow
    /// (no better one) re-plans again only if the snow rises by as much again. 0: off.
    pub rising_replan_cost: i16,
    pub rising_horizon_m: f64,
    /// Such a re-costing re-plan's path is taken only where it costs less than (1 -
    /// rising_keep_margin) times the rest of the current path, both costed on the map now
    /// (`path_cost`); else the current path is kept (it is still clear). A 0.15 s RRT* finds
    /// some way, not the best one: the short course's seed 5 at b412fb8 turned on the spot for
    /// 36 s as re-plans flipped its route between the two sides of a drift, 12 of its 40 of
    /// them re-costings. Negative: always taken, as before.
    pub rising_keep_margin: f64,
    /// Re-connection at a cusp: where the UGV has reached a cusp (or turned back at it) with its
    /// heading off the path's by more than cusp_reconnect_rad, or beside it by more than
    /// cusp_reconnect_m, the stretch after the cusp is replaced by the shortest one-way curve
    /// (OMPL's Dubins curve, driven the way the path goes there) from its pose to a pose of the
    /// path between cusp_reconnect_min_m and cusp_reconnect_max_m beyond the cusp: the nearest
    /// one whose curve is clear and at most 0.5 m + 10 % longer than the stretch it replaces. A
    /// piece that ends with the heading off (a reverse piece of a three-point turn, tracked
    /// loosely) leaves the next arc unreachable with the steering at its limit: the UGV ran up
    /// to 0.7 m wide of it. 0 rad: off.
    pub cusp_reconnect_rad: f64,
    pub cusp_reconnect_m: f64,
    pub cusp_reconnect_min_m: f64,
    pub cusp_reconnect_max_m: f64,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        PlannerConfig {
            turning_radius_m: 3.0,
            circles_x_m: vec![-0.45, 0.0, 0.45],
            max_cost: INSCRIBED,
            allow_unknown: false,
            unknown_cost: 60.0,
            cost_weight: 10.0,
            planning_time_s: 2.0,
            replanning_time_s: 0.15,
            retry_time_max_s: 8.0,
            blocked_keep_m: 3.0,
            repair_beyond_m: 0.0,
            repair_margin_m: 4.0,
            repair_max_ratio: 1.5,
            repair_max_extra_m: 4.0,
            repair_max_in_a_row: 2,
            sample_margin_m: 10.0,
            plan_clearance_m: 0.4,
            simplify_time_s: 0.05,
            planner: "rrtstar".into(),
            seed: 1,
            iterations_1s: 0.0,
            step_m: 0.25,
            recheck_margin_m: 1.5,
            road_sample_bias: 0.7,
            road_sample_cost: 10,
            reverse_factor: 3.0,
            cusp_penalty_m: 10.0,
            replan_brake_mps2: 0.8,
            replan_latency_s: 0.3,
            offpath_replan_m: 2.0,
            at_goal_m: 1.0,
            near_goal_unknown_m: 1.6,
            retreat_within_m: 4.0,
            rising_replan_cost: 25,
            rising_horizon_m: 20.0,
            rising_keep_margin: 0.05,
            cusp_reconnect_rad: 0.05,
            cusp_reconnect_m: 0.1,
            cusp_reconnect_min_m: 2.0,
            cusp_reconnect_max_m: 15.0,
        }
    }
}

/// A costmap as the planner sees it (a view of /map/costmap).
#[derive(Clone, Copy, Debug)]
pub struct Costmap<'a> {
    pub grid: GridSpec,
    pub data: &'a [i8],
}

impl Costmap<'_> {
    /// Cost under a point (None outside the grid; -1 unknown).
    pub fn at(&self, x: f64, y: f64) -> Option<i8> {
        self.grid.index(x, y).map(|k| self.data[k])
    }
    /// Is the footprint at this pose clear (the planner's own validity rule)?
    pub fn pose_clear(&self, p: Pose2, cfg: &PlannerConfig) -> bool {
        footprint_centres(p, &cfg.circles_x_m).all(|(x, y)| self.at(x, y).is_some_and(|v| cell_clear(v, cfg)))
    }
    /// The largest cost under the footprint's circle centres (unknown and outside as 0: the
    /// re-costing rule compares costs, pose_clear judges unknown).
    pub fn pose_cost(&self, p: Pose2, cfg: &PlannerConfig) -> i16 {
        footprint_centres(p, &cfg.circles_x_m).map(|(x, y)| self.at(x, y).unwrap_or(0).max(0) as i16).max().unwrap_or(0)
    }
}

/// May a footprint circle's centre lie on a cell of this cost (-1 unknown)? The planner's rule.
pub fn cell_clear(v: i8, cfg: &PlannerConfig) -> bool {
    if v < 0 {
        cfg.allow_unknown
    } else {
        v < cfg.max_cost
    }
}

/// The centres of the footprint's circles (at `circles_x_m` along the body) at a pose.
pub fn footprint_centres(p: Pose2, circles_x_m: &[f64]) -> impl Iterator<Item = (f64, f64)> + '_ {
    let (s, c) = p[2].sin_cos();
    circles_x_m.iter().map(move |&dx| (p[0] + c * dx, p[1] + s * dx))
}

/// The first pose of `path` (from index `from`) whose footprint is not clear.
pub fn first_blocked(path: &[Pose2], from: usize, map: &Costmap, cfg: &PlannerConfig) -> Option<usize> {
    first_blocked_by(path, from, map, cfg, None)
}

/// As `first_blocked`, with the cells round the UGV standing at `ugv` passable, as `plan`
/// clears them for a start (`clear_footprint`): a path planned from a UGV stopped at a drift's
/// edge begins on such cells, and judged on the raw map it was "blocked" by every update near
/// it, re-planned at once in the re-planning time, dropped when that found nothing, planned
/// again by the next retry, and so on (the short course's seed 4 stood for minutes).
pub fn first_blocked_by(path: &[Pose2], from: usize, map: &Costmap, cfg: &PlannerConfig, ugv: Option<Pose2>) -> Option<usize> {
    let blocked = blocked_by(map, cfg, ugv, path.last().copied());
    (from..path.len()).find(|&i| blocked(path[i]))
}

/// `first_blocked_by`'s rule for one pose: blocked on `map`, the cells round the UGV standing at
/// `ugv` passable, and with the path's `goal` within `near_goal_unknown_m` of it the unknown
/// cells of that disc too, as `plan_within` takes them (worked out once, for any number of
/// poses).
fn blocked_by<'a>(map: &'a Costmap, cfg: &'a PlannerConfig, ugv: Option<Pose2>, goal: Option<Pose2>) -> impl Fn(Pose2) -> bool + 'a {
    // the very cells `clear_footprint` clears round it (a point's own distance from a circle's
    // centre is not the test: a cleared cell reaches up to a cell's diagonal beyond the radius)
    let mut passable = ugv.map(|u| footprint_cells(&map.grid, u, &cfg.circles_x_m)).unwrap_or_default();
    // and the unknown cells of plan_within's disc (GridSpec::disc, the same cells it clears)
    if let Some((u, r)) = ugv.zip(goal).and_then(|(u, g)| blind_disc_radius(cfg, &map.grid, u, g).map(|r| (u, r))) {
        passable.extend(map.grid.disc(u[0], u[1], r).map(|(ix, iy)| map.grid.flat(ix, iy)).filter(|&k| map.data[k] < 0));
        passable.sort_unstable();
        passable.dedup();
    }
    move |q: Pose2| {
        // each circle's cell, looked up once: clear, or one of the passable cells
        !footprint_centres(q, &cfg.circles_x_m).all(|(x, y)| map.grid.index(x, y).is_some_and(|k| cell_clear(map.data[k], cfg) || passable.binary_search(&k).is_ok()))
    }
}

/// With the goal within `near_goal_unknown_m` of the UGV (or a plan's start): the radius of the
/// disc round it whose unknown cells are passable (that + a cell); None otherwise or when off.
fn blind_disc_radius(cfg: &PlannerConfig, grid: &GridSpec, ugv: Pose2, goal: Pose2) -> Option<f64> {
    let near = cfg.near_goal_unknown_m;
    (near > 0.0 && (goal[0] - ugv[0]).hypot(goal[1] - ugv[1]) <= near).then(|| near + grid.resolution)
}

/// The step from pose a to pose b is driven forwards (along a's heading), not backing up.
pub fn drives_forward(a: &Pose2, b: &Pose2) -> bool {
    (b[0] - a[0]) * a[2].cos() + (b[1] - a[1]) * a[2].sin() >= 0.0
}

/// Length of a polyline of poses (m).
pub fn path_length(path: &[Pose2]) -> f64 {
    path.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum()
}

/// What driving `path` costs on `map`, as the planner's objective counts it (`cost_weight`,
/// `reverse_factor`, `cusp_penalty_m`): per metre 1 + cost_weight * c / 100, c the footprint's
/// cost (`Costmap::pose_cost`, the mean of a step's two ends; unknown as 0), times
/// reverse_factor backing up, plus cusp_penalty_m per change of direction. For comparing two
/// paths on one map.
pub fn path_cost(path: &[Pose2], map: &Costmap, cfg: &PlannerConfig) -> f64 {
    let costs: Vec<f64> = path.iter().map(|&p| map.pose_cost(p, cfg) as f64).collect();
    let mut total = cusps(path).len() as f64 * cfg.cusp_penalty_m;
    for (i, w) in path.windows(2).enumerate() {
        let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        let per_m = 1.0 + cfg.cost_weight * 0.5 * (costs[i] + costs[i + 1]) / 100.0;
        total += len * per_m * if drives_forward(&w[0], &w[1]) { 1.0 } else { cfg.reverse_factor };
    }
    total
}

/// Length of a polyline of poses driven backing up (m).
pub fn reverse_length(path: &[Pose2]) -> f64 {
    path.windows(2).filter(|w| !drives_forward(&w[0], &w[1])).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).fold(0.0, |a, b| a + b)
}

/// Largest curvature along a dense path (|d yaw| / ds between consecutive poses, 1/m); cusps
/// (reversals, ds ~ 0 with no turn) do not count.
pub fn max_curvature(path: &[Pose2]) -> f64 {
    let c = cusps(path);
    (0..path.len().saturating_sub(1))
        .filter(|&i| !c.iter().any(|&k| k == i || k == i + 1))
        .filter_map(|i| {
            let (a, b) = (path[i], path[i + 1]);
            let ds = (b[0] - a[0]).hypot(b[1] - a[1]);
            let dyaw = snow_common::frames::wrap_angle(b[2] - a[2]).abs();
            (ds > 1e-3).then(|| dyaw / ds)
        })
        .fold(0.0, f64::max)
}

/// Indices where the path reverses (Reeds-Shepp cusps): the motion's direction against the heading flips.
pub fn cusps(path: &[Pose2]) -> Vec<usize> {
    let dir = |a: &Pose2, b: &Pose2| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        (dx * a[2].cos() + dy * a[2].sin()).signum()
    };
    let mut out = Vec::new();
    for i in 1..path.len().saturating_sub(1) {
        if dir(&path[i - 1], &path[i]) * dir(&path[i], &path[i + 1]) < 0.0 {
            out.push(i);
        }
    }
    out
}

/// The UGV stands where it is: the cells under its footprint (its circles, START_CLEARANCE_M
/// round) are taken as passable, as costmap_2d clears the robot's footprint: what is mapped
/// there is the vehicle itself (seen before the tracker had it, so not left out of the map), or
/// a costmap shifted by a few centimetres, or a drift growing round it; none may leave it
/// without a path out. Returns whether any cell changed.
pub const START_CLEARANCE_M: f64 = 0.6;

pub fn clear_footprint(data: &mut [i8], grid: &GridSpec, pose: Pose2, circles_x_m: &[f64], max_cost: i8) -> bool {
    let mut changed = false;
    for k in footprint_cells(grid, pose, circles_x_m) {
        // lethal, inscribed, or unknown (the mapper leaves out the tracked UGV)
        if data[k] >= max_cost || data[k] < 0 {
            data[k] = max_cost - 1;
            changed = true;
        }
    }
    changed
}

/// The cells under the footprint at a pose that `clear_footprint` clears: those
/// whose centres lie within START_CLEARANCE_M + a cell of its circles' centres (`GridSpec::disc`;
/// sorted, each once).
pub fn footprint_cells(grid: &GridSpec, pose: Pose2, circles_x_m: &[f64]) -> Vec<usize> {
    let r = START_CLEARANCE_M + grid.resolution;
    let mut cells: Vec<usize> = footprint_centres(pose, circles_x_m).flat_map(|(cx, cy)| grid.disc(cx, cy, r).map(|(ix, iy)| grid.flat(ix, iy))).collect();
    cells.sort_unstable();
    cells.dedup();
    cells
}

/// The part of `map` within the box round `a` and `b` grown by `margin` (m): its grid and cells;
/// None if the box misses the map (plan on the whole map then).
pub fn crop(map: &Costmap, a: Pose2, b: Pose2, margin: f64) -> Option<(GridSpec, Vec<i8>)> {
    let g = map.grid;
    let r = g.resolution;
    let lo = |v: f64, o: f64, n: usize| (((v - o) / r).floor().max(0.0) as usize).min(n);
    let hi = |v: f64, o: f64, n: usize| (((v - o) / r).ceil().max(0.0) as usize).min(n);
    let (i0, i1) = (lo(a[0].min(b[0]) - margin, g.origin[0], g.width), hi(a[0].max(b[0]) + margin, g.origin[0], g.width));
    let (j0, j1) = (lo(a[1].min(b[1]) - margin, g.origin[1], g.height), hi(a[1].max(b[1]) + margin, g.origin[1], g.height));
    if i1 <= i0 || j1 <= j0 {
        return None;
    }
    let mut d = Vec::with_capacity((i1 - i0) * (j1 - j0));
    for j in j0..j1 {
        d.extend_from_slice(&map.data[j * g.width + i0..j * g.width + i1]);
    }
    let grid = GridSpec { origin: [g.origin[0] + i0 as f64 * r, g.origin[1] + j0 as f64 * r], resolution: r, width: i1 - i0, height: j1 - j0 };
    Some((grid, d))
}

/// Plan on a costmap with the config's planner (the start's footprint cleared first), the cells
/// within the clearance (`plan_clearance_m`) of collision cells dear.
pub fn plan(map: &Costmap, start: Pose2, goal: Pose2, time_s: f64, cfg: &PlannerConfig) -> Result<ompl::PlanResult, String> {
    plan_within(map, start, goal, time_s, cfg.sample_margin_m, cfg)
}

/// `plan` sampling within the box round start and goal grown by `margin` (m; <= 0: the whole
/// map) instead of the config's `sample_margin_m`.
pub fn plan_within(map: &Costmap, start: Pose2, goal: Pose2, time_s: f64, margin: f64, cfg: &PlannerConfig) -> Result<ompl::PlanResult, String> {
    let mut cleared: Option<Vec<i8>> = None;
    if !map.pose_clear(start, cfg) {
        let mut d = map.data.to_vec();
        clear_footprint(&mut d, &map.grid, start, &cfg.circles_x_m, cfg.max_cost);
        cleared = Some(d);
    }
    if let Some(r) = blind_disc_radius(cfg, &map.grid, start, goal) {
        let d = cleared.get_or_insert_with(|| map.data.to_vec());
        for (ix, iy) in map.grid.disc(start[0], start[1], r) {
            let k = map.grid.flat(ix, iy);
            if d[k] < 0 {
                d[k] = cfg.max_cost - 1;
            }
        }
    }
    let map = match &cleared {
        Some(d) => Costmap { grid: map.grid, data: d },
        None => *map,
    };
    let map = &map;
    if !map.pose_clear(start, cfg) {
        return Err(format!("start ({:.1}, {:.1}) is not clear of the costmap's obstacles", start[0], start[1]));
    }
    if !map.pose_clear(goal, cfg) {
        return Err(format!("goal ({:.1}, {:.1}) is not clear on the costmap", goal[0], goal[1]));
    }
    let cropped = if margin > 0.0 { crop(map, start, goal, margin) } else { None };
    let map = match &cropped {
        Some((grid, d)) => &Costmap { grid: *grid, data: d },
        None => map,
    };
    // the cells within the clearance dear; whether the path kept out of them
    let Some(wide) = with_clearance(map, start, goal, cfg) else {
        // no cell within the clearance of a collision cell (or the clearance off): kept
        let mut r = plan_on(map, start, goal, time_s, cfg);
        if let Ok(p) = &mut r {
            p.clearance_m = cfg.plan_clearance_m.max(0.0);
        }
        return r;
    };
    let mut r = plan_on(&Costmap { grid: map.grid, data: &wide }, start, goal, time_s, cfg);
    if let Ok(p) = &mut r {
        let raised = |x: f64, y: f64| map.grid.index(x, y).is_some_and(|k| wide[k] != map.data[k]);
        let kept = p.poses.iter().all(|&q| footprint_centres(q, &cfg.circles_x_m).all(|(x, y)| !raised(x, y)));
        p.clearance_m = if kept { cfg.plan_clearance_m } else { 0.0 };
    }
    r
}

/// The costmap for a plan with the clearance (`plan_clearance_m`): `map` with every cell within
/// that distance (cell centre to cell centre) of a collision cell (cost max_cost or more)
/// costing max_cost - 1 at least (unknown cells left unknown), except the cells under the
/// footprints at `start` and `goal` (`footprint_cells`), kept as `map` has them. None where the
/// clearance is off or changes no cell.
pub fn with_clearance(map: &Costmap, start: Pose2, goal: Pose2, cfg: &PlannerConfig) -> Option<Vec<i8>> {
    let (r, g) = (cfg.plan_clearance_m, map.grid);
    if !(r > 0.0) || map.data.len() != g.len() {
        return None;
    }
    let n = (r / g.resolution).floor() as i64;
    let offsets: Vec<(i64, i64)> = (-n..=n).flat_map(|j| (-n..=n).map(move |i| (i, j))).filter(|&(i, j)| (i, j) != (0, 0) && (i as f64).hypot(j as f64) * g.resolution <= r).collect();
    if offsets.is_empty() {
        return None;
    }
    let dear = cfg.max_cost - 1;
    let (w, h) = (g.width as i64, g.height as i64);
    let mut out = map.data.to_vec();
    let mut changed = false;
    for (k, &v) in map.data.iter().enumerate() {
        if v < cfg.max_cost {
            continue;
        }
        let (x, y) = ((k % g.width) as i64, (k / g.width) as i64);
        for &(i, j) in &offsets {
            let (xx, yy) = (x + i, y + j);
            if xx >= 0 && yy >= 0 && xx < w && yy < h {
                let kk = (yy * w + xx) as usize;
                if out[kk] >= 0 && out[kk] < dear {
                    out[kk] = dear;
                    changed = true;
                }
            }
        }
    }
    for k in footprint_cells(&g, start, &cfg.circles_x_m).into_iter().chain(footprint_cells(&g, goal, &cfg.circles_x_m)) {
        out[k] = map.data[k];
    }
    changed.then_some(out)
}

/// One RRT* run on `map` as it is (start and goal checked by the caller).
fn plan_on(map: &Costmap, start: Pose2, goal: Pose2, time_s: f64, cfg: &PlannerConfig) -> Result<ompl::PlanResult, String> {
    let circles: Vec<[f64; 2]> = cfg.circles_x_m.iter().map(|&x| [x, 0.0]).collect();
    ompl::plan(&ompl::PlanRequest {
        data: map.data,
        grid: map.grid,
        circles: &circles,
        max_cost: cfg.max_cost,
        allow_unknown: cfg.allow_unknown,
        unknown_cost: cfg.unknown_cost,
        cost_weight: cfg.cost_weight,
        turning_radius: cfg.turning_radius_m,
        start,
        goal,
        // with a count the count decides, and the time caps it at COUNTED_TIME_CAP x
        time_limit_s: if cfg.iterations_1s > 0.0 { time_s * COUNTED_TIME_CAP } else { time_s },
        simplify_time_s: cfg.simplify_time_s,
        informed: cfg.planner == "informed",
        seed: plan_seed(cfg.seed, map, start, goal, time_s),
        step: cfg.step_m,
        cheap_cost: cfg.road_sample_cost,
        cheap_bias: cfg.road_sample_bias,
        reverse_factor: cfg.reverse_factor,
        cusp_penalty: cfg.cusp_penalty_m,
        max_iterations: (time_s.max(0.0).sqrt() * cfg.iterations_1s).round().clamp(0.0, u32::MAX as f64) as u32,
    })
}

/// With counted iterations (`PlannerConfig::iterations_1s`), a plan of t seconds may take up to
/// this x t: a machine that slow keeps the plan's repeatability, one slower loses it.
pub const COUNTED_TIME_CAP: f64 = 3.0;

/// A plan's seed: `seed` with the map's cells, the start, the goal and the time mixed in, so
/// that the same request draws the same samples and a different one (a retry with more time,
/// a changed map) others.
fn plan_seed(seed: u32, map: &Costmap, start: Pose2, goal: Pose2, time_s: f64) -> u32 {
    use std::hash::{Hash, Hasher};
    // SipHash with fixed keys: the same value on every run
    let mut h = std::collections::hash_map::DefaultHasher::new();
    seed.hash(&mut h);
    map.data.hash(&mut h);
    (map.grid.width, map.grid.height, map.grid.resolution.to_bits(), map.grid.origin[0].to_bits(), map.grid.origin[1].to_bits()).hash(&mut h);
    for v in start.iter().chain(goal.iter()).chain([time_s].iter()) {
        v.to_bits().hash(&mut h);
    }
    let x = h.finish();
    (x ^ (x >> 32)) as u32
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// RRT* plans for a wall-clock time: the tests that plan run one at a time (cargo runs
    /// tests on as many threads as there are cores, and a moving re-plan plans on two threads:
    /// on 2 cores, plans of 1 s that always succeed alone failed now and then).
    pub(crate) fn one_planner_at_a_time() -> std::sync::MutexGuard<'static, ()> {
        static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
        LOCK.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// RRT* iterations of a 1 s plan in the tests: a count, so that a test's plans are the
    /// same on every run and machine (the planning time caps it; a 1 s plan on a 240 x 80 road
    /// ran 203 iterations on the project's machine: docs/planning.md, "Repeatable plans").
    pub(crate) const TEST_ITERATIONS_1S: f64 = 200.0;

    /// The defaults with counted RRT* iterations: every test's plans repeat.
    pub(crate) fn cfg() -> PlannerConfig {
        PlannerConfig { iterations_1s: TEST_ITERATIONS_1S, ..PlannerConfig::default() }
    }

    #[test]
    fn the_same_request_plans_the_same_path_and_another_seed_another() {
        let _serial = tests::one_planner_at_a_time();
        let (g, d) = road_map();
        let map = Costmap { grid: g, data: &d };
        let cfg = cfg();
        let (start, goal) = road_ends();
        let a = plan(&map, start, goal, 0.3, &cfg).unwrap();
        assert!(a.exact);
        assert_eq!(a.iterations, (0.3f64.sqrt() * TEST_ITERATIONS_1S).round() as u64, "the count decided, not the time");
        let b = plan(&map, start, goal, 0.3, &cfg).unwrap();
        assert_eq!(a.poses, b.poses, "the same request, the same path");
        let c = plan(&map, start, goal, 0.3, &PlannerConfig { seed: 2, ..cfg.clone() }).unwrap();
        assert_ne!(a.poses, c.poses, "another seed, another path");
        // a cell on the road between start and goal costing a little more: another path (the
        // map is part of the plan's seed)
        let mut d2 = d.clone();
        let k = (0..g.len()).find(|&k| d[k] == 1 && g.center_of(k).0 > 30.0).unwrap();
        d2[k] = 2;
        let e = plan(&Costmap { grid: g, data: &d2 }, start, goal, 0.3, &cfg).unwrap();
        assert_ne!(a.poses, e.poses);
    }

    #[test]
    fn reeds_shepp_segments_agree_with_ompl_distance() {
        let _serial = tests::one_planner_at_a_time();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let r = 2.0;
        for _ in 0..200 {
            let a = [rng.gen_range(-20.0..20.0), rng.gen_range(-20.0..20.0), rng.gen_range(-3.1..3.1)];
            let b = [rng.gen_range(-20.0..20.0), rng.gen_range(-20.0..20.0), rng.gen_range(-3.1..3.1)];
            let d = rs_distance(a, b, r);
            let (segs, total) = rs_segments(a, b, r);
            let sum: f64 = segs.iter().map(|s| s.length.abs()).sum();
            assert!((sum - d).abs() < 1e-6 && (total - d).abs() < 1e-6, "segments {sum} vs distance {d}");
            assert!(d >= (a[0] - b[0]).hypot(a[1] - b[1]) - 1e-9, "no shorter than the straight line");
            // the interpolated curve: as long as the distance, never tighter than the radius,
            // and it ends where it should
            let n = (d / 0.02).ceil() as usize;
            let pts = rs_interpolate(a, b, r, n);
            let arc = path_length(&pts);
            assert!((arc - d).abs() < 0.01 * d + 0.02, "arc {arc} vs distance {d}");
            assert!(max_curvature(&pts) <= 1.0 / r * 1.02, "curvature {}", max_curvature(&pts));
            let e = pts.last().unwrap();
            assert!((e[0] - b[0]).hypot(e[1] - b[1]) < 1e-6);
            // cusps where the segments change direction
            let flips = segs.windows(2).filter(|w| w[0].length.signum() != w[1].length.signum()).count();
            assert_eq!(cusps(&pts).len(), flips, "{segs:?}");
        }
    }

    /// A 60 x 40 m costmap at 0.25 m: an S-shaped road (cost 1, 5 m wide) through off-road
    /// powder (40), a belt of trees (lethal, inflated) across the off-road above the road.
    pub fn road_map() -> (GridSpec, Vec<i8>) {
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 240, height: 160 };
        let mut d = vec![40i8; g.len()];
        for k in 0..g.len() {
            let (x, y) = g.center_of(k);
            let yc = 20.0 + 8.0 * (x / 60.0 * std::f64::consts::PI * 2.0).sin();
            if (y - yc).abs() < 2.5 {
                d[k] = 1;
            }
            if (x - 30.0).abs() < 1.0 && y > yc + 4.0 {
                d[k] = LETHAL;
            }
        }
        (g, d)
    }

    /// Cells within `r` of `at` made lethal; their indices.
    pub(crate) fn lethal_disc(g: &GridSpec, d: &mut [i8], at: Pose2, r: f64) -> Vec<u32> {
        let mut changed = Vec::new();
        for k in 0..g.len() {
            let (x, y) = g.center_of(k);
            if (x - at[0]).hypot(y - at[1]) < r {
                d[k] = LETHAL;
                changed.push(k as u32);
            }
        }
        changed
    }

    /// `road_map`'s costs on a straight road along y = 10 (cost 1, 5 m wide) through powder (40).
    pub fn straight_road(g: &GridSpec) -> Vec<i8> {
        (0..g.len()).map(|k| if (g.center_of(k).1 - 10.0).abs() < 2.5 { 1 } else { 40 }).collect()
    }

    /// Start and goal on `road_map`'s road, near its two ends, heading along it.
    pub fn road_ends() -> (Pose2, Pose2) {
        let on_road = |x: f64| [x, 20.0 + 8.0 * (x / 60.0 * 6.283).sin(), 0.9];
        (on_road(3.0), on_road(57.0))
    }

    /// Three plans with three seeds, since the result depends on the random draws. A straight
    /// line from start to goal is 24 % on the road.
    #[test]
    fn plans_are_clear_within_the_turning_radius_and_keep_to_the_road() {
        let _serial = tests::one_planner_at_a_time();
        let (g, d) = road_map();
        let map = Costmap { grid: g, data: &d };
        let cfg = tests::cfg();
        let (start, goal) = road_ends();
        let (mut poses, mut road) = (0, 0);
        // three seeds: the same request plans the same path
        for seed in 1..=3 {
            let r = plan(&map, start, goal, 1.0, &PlannerConfig { seed, ..cfg.clone() }).unwrap();
            assert!(r.exact, "no path in 1 s");
            assert!(first_blocked(&r.poses, 0, &map, &cfg).is_none(), "the path collides");
            assert!(max_curvature(&r.poses) <= 1.0 / cfg.turning_radius_m * 1.05, "curvature {}", max_curvature(&r.poses));
            let end = r.poses.last().unwrap();
            assert!((end[0] - goal[0]).hypot(end[1] - goal[1]) < 0.3);
            let on = r.poses.iter().filter(|p| map.at(p[0], p[1]) == Some(1)).count();
            let share = on as f64 / r.poses.len() as f64;
            eprintln!("path {:.1} m, {} poses, {:.0} % on the road, {:.0} ms, {} validity checks", r.length_m, r.poses.len(), share * 100.0, r.solve_ms, r.validity_checks);
            assert!(share > 0.8, "only {:.0} % of a path on the road", share * 100.0);
            (poses, road) = (poses + r.poses.len(), road + on);
        }
        let share = road as f64 / poses as f64;
        assert!(share > 0.9, "only {:.0} % of the three paths on the road", share * 100.0);
    }

    /// The cells taken as passable round the tracked UGV (`first_blocked_by`) are the cells
    /// `clear_footprint` clears for the planner round it: a pose is blocked on the map with the
    /// UGV's exemption exactly where it is blocked on the cleared map. (The exemption was a
    /// point's distance from a circle's centre; a cleared cell reaches beyond it, and a path
    /// planned out of a ring of inscribed cells was blocked at its start now and then.)
    #[test]
    fn the_cells_passable_round_the_ugv_are_the_cells_cleared_for_the_planner() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 40, height: 40 };
        let d = vec![LETHAL; g.len()];
        let map = Costmap { grid: g, data: &d };
        let cfg = tests::cfg();
        for _ in 0..50 {
            let ugv = [rng.gen_range(4.0..6.0), rng.gen_range(4.0..6.0), rng.gen_range(-3.1..3.1)];
            let mut cleared = d.clone();
            clear_footprint(&mut cleared, &g, ugv, &cfg.circles_x_m, cfg.max_cost);
            let cleared_map = Costmap { grid: g, data: &cleared };
            for _ in 0..200 {
                let p = [ugv[0] + rng.gen_range(-1.2..1.2), ugv[1] + rng.gen_range(-1.2..1.2), ugv[2] + rng.gen_range(-0.6..0.6)];
                assert_eq!(first_blocked_by(&[p], 0, &map, &cfg, Some(ugv)), first_blocked(&[p], 0, &cleared_map, &cfg), "UGV {ugv:?}, pose {p:?}");
            }
        }
    }

    /// The path's poses are the poses OMPL checked: none of them is blocked by the planner's own
    /// rule (`first_blocked`), also where short plans hug a lethal disc with no inflation round
    /// it (OMPL checked motions every half cell, the path's poses lay every `step_m` between
    /// those checks, and one in some dozens of such paths had a circle's centre on the corner
    /// of a lethal cell: a re-plan's new path was blocked at once in CI).
    #[test]
    fn every_pose_of_a_plan_is_clear_by_the_planners_rule() {
        let _serial = tests::one_planner_at_a_time();
        let (g, mut d) = road_map();
        let on_road = |x: f64| {
            let w = std::f64::consts::PI * 2.0 / 60.0;
            [x, 20.0 + 8.0 * (x * w).sin(), (8.0 * w * (x * w).cos()).atan()]
        };
        // a lethal disc in the middle of the road at x = 20 and at x = 38, 0.9 m of road each side
        for x in [20.0, 38.0] {
            lethal_disc(&g, &mut d, on_road(x), 1.6);
        }
        let map = Costmap { grid: g, data: &d };
        let cfg = tests::cfg();
        let mut planned = 0;
        for i in 0..120 {
            let x = if i % 2 == 0 { 20.0 } else { 38.0 };
            let (start, goal) = (on_road(x - 6.0), on_road(x + 6.0));
            let r = plan(&map, start, goal, 0.04 + 0.01 * (i % 5) as f64, &PlannerConfig { seed: i, ..cfg.clone() }).unwrap();
            if !r.exact {
                continue;
            }
            planned += 1;
            if let Some(k) = first_blocked(&r.poses, 0, &map, &cfg) {
                let bad: Vec<_> = footprint_centres(r.poses[k], &cfg.circles_x_m).filter(|&(x, y)| !map.at(x, y).is_some_and(|v| cell_clear(v, &cfg))).collect();
                panic!("plan {i}: pose {k} of {} {:?} blocked at {bad:?}", r.poses.len(), r.poses[k]);
            }
        }
        // (short plans on a loaded machine find no path more often: enough of them to test)
        eprintln!("{planned} of 120 short plans found a path");
        assert!(planned >= 40, "only {planned} of 120 short plans found a path");
    }


    /// A long way is driven forwards. RRT* samples headings at random, and on 150 m of road in
    /// a short time it strung together states facing back along the road: a path that turned
    /// round at the start and backed up for 90 m (the full course's first plan, seed 1).
    /// Each state of a path is now faced the way that costs least (`orient_states` in the shim).
    #[test]
    fn a_long_road_is_driven_forwards_not_backing_up() {
        let _serial = tests::one_planner_at_a_time();
        // 160 x 30 m at 0.1 m (as the mapper's): a gently curving road (cost 1, 5 m wide) through powder (40)
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.1, width: 1600, height: 300 };
        let yc = |x: f64| 15.0 + 6.0 * (x / 160.0 * std::f64::consts::PI * 2.0).sin();
        let d: Vec<i8> = (0..g.len()).map(|k| { let (x, y) = g.center_of(k); if (y - yc(x)).abs() < 2.5 { 1 } else { 40 } }).collect();
        let map = Costmap { grid: g, data: &d };
        let cfg = tests::cfg();
        let along = |x: f64| [x, yc(x), (yc(x + 0.01) - yc(x)).atan2(0.01)];
        let (mut total, mut back, mut found) = (0.0, 0.0, 0);
        for seed in 1..=10 {
            let r = plan(&map, along(4.0), along(156.0), 0.5, &PlannerConfig { seed, ..cfg.clone() }).unwrap();
            if !r.exact {
                continue;
            }
            found += 1;
            total += path_length(&r.poses);
            back += reverse_length(&r.poses);
            assert!(first_blocked(&r.poses, 0, &map, &cfg).is_none());
        }
        // (without the change: 47 m of 1231 m in 8 plans, 199 m of 3077 m in 24, 3.8-6.5 %; with
        // it 1.0-11.1 m of 1230-1540 m run alone and 14.0 m of 1258 m, 1.1 %, once in a full
        // suite run, where other tests' plans come first from OMPL's one random stream)
        eprintln!("{found} of 10 plans: {total:.1} m, {back:.1} m of it backing up");
        assert!(found >= 4, "only {found} of 10 plans of the long road found a way in 0.5 s");
        assert!(back < 0.02 * total, "{back:.1} m of {total:.1} m backing up");
    }

    #[test]
    fn a_drift_on_the_path_forces_a_path_around_it() {
        let _serial = tests::one_planner_at_a_time();
        let (g, mut d) = road_map();
        let cfg = tests::cfg();
        let (start, goal) = road_ends();
        let open = d.clone();
        // a drift (lethal, inflated) across the middle of the road's width at x = 30, leaving the
        // road's lower edge and the off-road below it free
        let mut blocked = 0;
        for k in 0..g.len() {
            let (x, y) = g.center_of(k);
            let dd = (x - 30.0).hypot(y - 21.0);
            if dd < 2.5 {
                d[k] = LETHAL;
                blocked += 1;
            } else if dd < 3.1 && d[k] < INSCRIBED {
                d[k] = INSCRIBED;
            }
        }
        assert!(blocked > 0);
        let map = Costmap { grid: g, data: &d };
        // the first path, planned before the drift, through it: RRT*'s 1 s on this 60 m winding
        // road may end short of the goal (in the crate's run, after the other tests' plans had
        // drawn from OMPL's one random stream, it did), or pass below the drift: up to 3 tries
        let first = (0..3).map(|_| plan(&Costmap { grid: g, data: &open }, start, goal, 1.0, &cfg).unwrap()).find(|f| f.exact && first_blocked(&f.poses, 0, &map, &cfg).is_some());
        assert!(first.is_some(), "in 3 tries no first path through where the drift comes");
        let second = plan(&map, start, goal, cfg.replanning_time_s.max(0.5), &cfg).unwrap();
        assert!(second.exact);
        assert!(first_blocked(&second.poses, 0, &map, &cfg).is_none(), "the new path collides");
        assert!(second.poses.iter().all(|p| (p[0] - 30.0).hypot(p[1] - 21.0) > 2.5 + 0.6 - 0.2), "the new path goes through the drift");
    }

    /// `straight_road` (60 x 20 m) with a drift on the road at (30, 10): lethal within `r`,
    /// inscribed within r + 0.8 (the costmap's inflation).
    fn drift_on_road(r: f64) -> (GridSpec, Vec<i8>) {
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 240, height: 80 };
        let mut d = tests::straight_road(&g);
        for k in 0..g.len() {
            let (x, y) = g.center_of(k);
            let dd = (x - 30.0).hypot(y - 10.0);
            if dd < r {
                d[k] = LETHAL;
            } else if dd < r + 0.8 {
                d[k] = INSCRIBED;
            }
        }
        (g, d)
    }

    #[test]
    fn the_clearance_makes_the_cells_next_to_collision_cells_dear_but_not_under_start_and_goal() {
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 80, height: 40 };
        let mut d = vec![40i8; g.len()];
        let wall = g.index(10.1, 5.1).unwrap();
        d[wall] = LETHAL;
        let (start, goal) = ([2.0, 2.0, 0.0], [18.0, 2.0, 0.0]);
        let cfg = tests::cfg();
        let w = with_clearance(&Costmap { grid: g, data: &d }, start, goal, &cfg).expect("a lethal cell: cells made dear");
        let marked: Vec<usize> = (0..g.len()).filter(|&k| w[k] == INSCRIBED - 1).collect();
        // 0.4 m at 0.25 m: the eight cells round it
        assert_eq!(marked.len(), 8, "{marked:?}");
        assert!(marked.iter().all(|&k| g.window(wall, 1).any(|n| n == k)));
        assert_eq!(w[wall], LETHAL);
        // a collision cell under the start's footprint: the cells round it stay as they were there
        d[g.index(2.1, 2.1).unwrap()] = LETHAL;
        let w = with_clearance(&Costmap { grid: g, data: &d }, start, goal, &cfg).unwrap();
        for k in footprint_cells(&g, start, &cfg.circles_x_m) {
            assert_eq!(w[k], d[k], "cell {k} under the start");
        }
        assert!(with_clearance(&Costmap { grid: g, data: &d }, start, goal, &PlannerConfig { plan_clearance_m: 0.0, ..cfg.clone() }).is_none(), "off");
        assert!(with_clearance(&Costmap { grid: g, data: &vec![40i8; g.len()] }, start, goal, &cfg).is_none(), "nothing to keep clear of");
    }

    #[test]
    fn a_path_planned_with_the_clearance_stays_clear_when_the_drift_grows() {
        let _serial = tests::one_planner_at_a_time();
        let cfg = tests::cfg();
        let (g, d) = drift_on_road(2.0);
        let map = Costmap { grid: g, data: &d };
        let (start, goal) = ([3.0, 10.0, 0.0], [57.0, 10.0, 0.0]);
        let p = plan(&map, start, goal, 2.0, &cfg).unwrap();
        assert!(p.exact);
        // the drift 0.2 m wider (its edge a cell on at 0.25 m, wherever it is)
        let (_, grown) = drift_on_road(2.2);
        let grown = Costmap { grid: g, data: &grown };
        let wide = with_clearance(&map, start, goal, &cfg).unwrap();
        let kept = |q: Pose2| footprint_centres(q, &cfg.circles_x_m).all(|(x, y)| g.index(x, y).is_some_and(|k| wide[k] == d[k]));
        // every pose that kept the clearance is clear of the grown drift
        for &q in p.poses.iter().filter(|&&q| kept(q)) {
            assert!(grown.pose_clear(q, &cfg), "a pose that kept the clearance, {q:?}, is blocked by the drift grown 0.2 m");
        }
        // and the plan keeps it nearly everywhere (the cells are dear, not collisions: RRT* in
        // its time may clip them; in the whole crate's run, after the other tests' plans, 11 of
        // 224 poses did, and the test said "clearance_m 0.4" and failed once, in a fresh clone)
        let share = p.poses.iter().filter(|&&q| kept(q)).count() as f64 / p.poses.len() as f64;
        assert!(share >= 0.8, "{:.0} % of the poses kept the clearance", 100.0 * share);
        assert_eq!(p.clearance_m == 0.4, share == 1.0, "clearance_m says whether the path kept it");
    }

    #[test]
    fn a_path_with_nothing_to_keep_clear_of_kept_the_clearance() {
        let _serial = tests::one_planner_at_a_time();
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 240, height: 80 };
        let road = tests::straight_road(&g);
        let map = Costmap { grid: g, data: &road };
        let (start, goal) = ([3.0, 10.0, 0.0], [57.0, 10.0, 0.0]);
        let cfg = tests::cfg();
        // 2 s: in 0.5 s RRT* may find no way along the 54 m road (in the crate's run, after the
        // other tests' plans had drawn from OMPL's one random stream, it found none)
        let p = plan(&map, start, goal, 2.0, &cfg).unwrap();
        assert!(p.exact);
        // planner_node's log said "through the clearance" for such paths
        assert_eq!(p.clearance_m, 0.4);
        let off = plan(&map, start, goal, 2.0, &PlannerConfig { plan_clearance_m: 0.0, ..cfg }).unwrap();
        assert_eq!(off.clearance_m, 0.0);
    }

    #[test]
    fn a_goal_in_the_unknown_disc_round_the_standing_ugv_is_reached() {
        let _serial = tests::one_planner_at_a_time();
        // stress seed 4: the UGV 1.1 m short of its goal (truth; tracked, what the planner
        // starts from, to 0.25 m), the cells within 1.6 m of it unknown (the disc the mapper
        // leaves out round the tracked UGV), the road clear beyond. 1.3 m here: the start's
        // cleared footprint reaches the goal's middle circle at 1.1 m
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 240, height: 80 };
        let mut road = tests::straight_road(&g);
        let blind = |d: &mut [i8], at: [f64; 2]| {
            for (ix, iy) in g.disc(at[0], at[1], 1.6) {
                d[g.flat(ix, iy)] = -1;
            }
        };
        blind(&mut road, [30.0, 10.0]);
        let map = Costmap { grid: g, data: &road };
        let (start, goal) = ([30.0, 10.0, 0.0], [31.3, 10.0, 0.0]);
        let off = PlannerConfig { near_goal_unknown_m: 0.0, ..tests::cfg() };
        let e = plan(&map, start, goal, 1.0, &off).unwrap_err();
        assert!(e.contains("goal") && e.contains("not clear"), "{e}");
        let cfg = tests::cfg();
        assert_eq!(cfg.near_goal_unknown_m, 1.6);
        let p = (0..3).find_map(|_| plan(&map, start, goal, 1.0, &cfg).ok().filter(|p| p.exact)).expect("a way to the goal 1.3 m ahead");
        let end = p.poses.last().unwrap();
        assert!((end[0] - goal[0]).hypot(end[1] - goal[1]) < 0.05, "ends at the goal: {end:?}");
        // and the rule that judges a path blocked (planner_node, on each map update) takes the
        // same cells as passable: the way is not dropped as blocked by its own blind cells
        assert_eq!(first_blocked_by(&p.poses, 0, &map, &cfg, Some(start)), None);
        assert!(first_blocked_by(&p.poses, 0, &map, &off, Some(start)).is_some(), "without the rule the way crosses unknown cells");
        // far from the goal nothing changes: the same blind disc round a start 20 m short of the
        // goal still blocks the goal's own blind disc
        let mut far = tests::straight_road(&g);
        blind(&mut far, [10.0, 10.0]);
        blind(&mut far, [31.0, 10.0]);
        let e = plan(&Costmap { grid: g, data: &far }, [10.0, 10.0, 0.0], goal, 1.0, &cfg).unwrap_err();
        assert!(e.contains("goal") && e.contains("not clear"), "{e}");
    }

    #[test]
    fn a_gap_too_narrow_for_the_clearance_is_driven_through() {
        let _serial = tests::one_planner_at_a_time();
        let cfg = tests::cfg();
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 240, height: 80 };
        // a wall across the map at x 29-31, open 2.1 m about y = 10: inscribed but for the two
        // rows of cells about the centre line (within the clearance, dear)
        let mut d = tests::straight_road(&g);
        let lethal = |x: f64, y: f64| (x - 30.0).abs() <= 1.0 && (y - 10.0).abs() > 1.05;
        let cells: Vec<(f64, f64)> = (0..g.len()).map(|k| g.center_of(k)).filter(|&(x, y)| lethal(x, y)).collect();
        for k in 0..g.len() {
            let (x, y) = g.center_of(k);
            if lethal(x, y) {
                d[k] = LETHAL;
            } else if (x - 30.0).abs() < 2.0 && cells.iter().any(|&(a, b)| (a - x).hypot(b - y) <= 0.8) {
                d[k] = INSCRIBED;
            }
        }
        let map = Costmap { grid: g, data: &d };
        // near the gap: the straight way through it is RRT*'s first try at the goal (from the
        // road's ends, 2 s found it in some processes' random streams, not in others)
        let (start, goal) = ([22.0, 10.0, 0.0], [38.0, 10.0, 0.0]);
        let wide = with_clearance(&map, start, goal, &cfg).unwrap();
        let across = |data: &[i8]| (0..g.height).filter(|&j| data[j * g.width + g.index(30.0, 0.1).unwrap()] < INSCRIBED - 1).count();
        assert_eq!((across(&d), across(&wide)), (2, 0), "cheaper cells than 98 across the gap, without and with the clearance");
        // 3 tries: OMPL's one random stream, drawn by the crate's other tests before this one
        let p = (0..3).map(|_| plan(&map, start, goal, 2.0, &cfg).unwrap()).find(|p| p.exact);
        let p = p.expect("the gap is wide enough for the footprint");
        assert_eq!(p.clearance_m, 0.0);
        assert_eq!(first_blocked(&p.poses, 0, &map, &cfg), None);
    }

    #[test]
    fn bad_requests_are_refused() {
        let _serial = tests::one_planner_at_a_time();
        let (g, d) = road_map();
        let map = Costmap { grid: g, data: &d };
        let cfg = tests::cfg();
        // a start deep in a thicket: its own footprint is cleared (it stands there), but there
        // is no way out
        let mut thicket = d.clone();
        for k in 0..g.len() {
            let (x, y) = g.center_of(k);
            if (x - 10.0).hypot(y - 35.0) < 3.0 {
                thicket[k] = LETHAL;
            }
        }
        let tm = Costmap { grid: g, data: &thicket };
        assert!(!matches!(plan(&tm, [10.0, 35.0, 0.0], [57.0, 20.0, 0.0], 0.2, &cfg), Ok(r) if r.exact), "start in a thicket");
        assert!(plan(&map, [3.0, 20.5, 0.0], [-5.0, 20.0, 0.0], 0.2, &cfg).is_err(), "goal off the map");
        let short = &d[..10];
        let bad = ompl::PlanRequest { data: short, grid: g, circles: &[[0.0, 0.0]], max_cost: 99, allow_unknown: false, unknown_cost: 0.0, cost_weight: 1.0, turning_radius: 2.0, start: [3.0, 20.0, 0.0], goal: [50.0, 20.0, 0.0], time_limit_s: 0.1, simplify_time_s: 0.0, informed: false, seed: 1, step: 0.25, cheap_cost: 10, cheap_bias: 0.0, reverse_factor: 1.0, cusp_penalty: 0.0, max_iterations: 0 };
        assert!(ompl::plan(&bad).is_err());
    }
}

/// How near a cusp (m) the UGV must be for its speed alone to say it has turned back there
/// (`advance`). The tracked speed is noisy: at a crawl its sign flips (the tracker gave +-0.5
/// m/s to a UGV braking to a cusp at 0.2 m/s, mission seed 3 under load), and without this
/// limit the progress jumped past cusps 0.7-2.8 m ahead, onto the way back, while the UGV still
/// drove there: teb_node then sent the next piece, the controller turned round, the planner saw
/// the UGV off its path, and the UGV rocked to and fro (19-46 changes of direction in a run
/// instead of 0-2). The controller turns at a cusp within its cusp_tolerance (0.1 m) or once it
/// has passed it, where the nearest pose is the cusp's already.
pub const TURN_BACK_REACH_M: f64 = 0.5;

/// Progress along a path: the index of the pose nearest `ugv` among the next 40 from `from`
/// (never moving back), and not past the next cusp while the UGV still moves the way it was
/// going (`speed`: m/s along its heading, negative reversing): at a cusp the path comes back
/// along itself, and the way back is as near as the way there, so the progress waits at the
/// cusp until the UGV has reached it (the cusp is the nearest pose) or has turned back within
/// `TURN_BACK_REACH_M` of it.
pub fn advance(path: &[Pose2], from: usize, ugv: Pose2, speed: f64) -> usize {
    let mut end = (from + 40).min(path.len());
    if from < path.len() {
        if let Some(&c) = cusps(&path[from..end]).first() {
            let c = from + c;
            let forward_after = drives_forward(&path[c], &path[c + 1]);
            let near = (path[c][0] - ugv[0]).hypot(path[c][1] - ugv[1]) <= TURN_BACK_REACH_M;
            let turned_back = near && speed.abs() > 0.05 && (speed > 0.0) == forward_after;
            if !turned_back {
                end = c + 1;
            }
        }
    }
    let d = |p: &Pose2| (p[0] - ugv[0]).hypot(p[1] - ugv[1]);
    (from..end).map(|i| (i, d(&path[i]))).min_by(|a, b| a.1.total_cmp(&b.1)).map_or(from, |(i, _)| i)
}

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
mod planner_tests {
    use super::*;

    /// Track the UGV along `path` from the planner's progress to pose `to`, one pose at a time,
    /// with the speed's sign that of the way it drives there, so that the progress goes on past
    /// a cusp as it does in the node (a short RRT* on a loaded machine may leave one in a path
    /// on the open road). The planner's speed is as before afterwards.
    fn drive_to(p: &mut Planner, path: &[Pose2], to: usize) {
        let v = p.speed;
        for k in p.progress..=to {
            if k + 1 < path.len() {
                p.speed = if drives_forward(&path[k], &path[k + 1]) { 1.0 } else { -1.0 };
            }
            p.track(path[k]);
        }
        p.speed = v;
    }
    #[test]
    fn progress_waits_at_a_cusp() {
        let _serial = tests::one_planner_at_a_time();
        // forward 5 m along y = 0, then backwards 5 m along a line 0.3 m beside it (heading kept)
        let mut path: Vec<Pose2> = (0..=20).map(|i| [i as f64 * 0.25, 0.0, 0.0]).collect();
        path.extend((1..=20).map(|i| [5.0 - i as f64 * 0.25, 0.3 * (i as f64 / 20.0).min(1.0), 0.0]));
        assert_eq!(cusps(&path), vec![20]);
        // 1 m before the cusp the way back is nearer than the way there would be ahead: the
        // progress still stays on the way there
        let at = advance(&path, 0, [4.0, 0.25, 0.0], 1.0);
        assert!(at <= 20, "progress jumped past the cusp to {at}");
        assert!((path[at][0] - 4.0).abs() < 0.3, "{at}");
        // at the cusp it goes on, onto the way back
        let at = advance(&path, 16, [5.0, 0.0, 0.0], 0.0);
        assert_eq!(at, 20);
        let back = advance(&path, 20, [3.0, 0.2, 0.0], -0.5);
        assert!(back > 20 && (path[back][0] - 3.0).abs() < 0.3, "{back}");
        // turned back 0.4 m short of the cusp (backing up): the progress follows it onto the way back
        let short = advance(&path, 12, [4.6, 0.05, 0.0], -0.5);
        assert!(short > 20 && (path[short][0] - 4.6).abs() < 0.3, "{short}");
        // standing or still going forward short of it: it waits
        assert!(advance(&path, 12, [4.6, 0.05, 0.0], 0.0) <= 20);
        assert!(advance(&path, 12, [4.6, 0.05, 0.0], 0.8) <= 20);
        // "backing up" 1.5 m short of it (the tracked speed's sign at a crawl is noise): it
        // waits, on the way there
        let far = advance(&path, 12, [3.5, 0.2, 0.0], -0.5);
        assert!(far <= 20 && (path[far][0] - 3.5).abs() < 0.3, "{far}");
    }

    #[test]
    fn the_planner_replans_only_when_a_change_blocks_its_path() {
        let _serial = tests::one_planner_at_a_time();
        let (g, mut d) = tests::road_map();
        let (start, goal) = tests::road_ends();
        // the logic under test, not the speed: time enough for the re-plan on this small map;
        // the whole way re-planned (repairs have their own test)
        let mut p = Planner::new(PlannerConfig { replanning_time_s: 1.0, repair_beyond_m: 0.0, ..tests::cfg() });
        let o = p.set_goal(&Costmap { grid: g, data: &d }, start, goal);
        assert!(o.result.unwrap().exact);
        assert!(!p.path.is_empty());
        // a change far from the path: nothing
        let far = g.index(55.0, 2.0).unwrap();
        d[far] = LETHAL;
        assert!(p.on_map_change(&Costmap { grid: g, data: &d }, &[far as u32], start).is_none());
        // progress along the path
        let mid = p.path[p.path.len() / 3];
        p.track(p.path[10]);
        p.track(mid);
        assert!(p.progress > 0);
        // a drift onto the path ahead: re-planned from the UGV's pose, around it
        let changed = tests::lethal_disc(&g, &mut d, p.path[p.path.len() * 2 / 3], 1.5);
        let map = Costmap { grid: g, data: &d };
        let o = p.on_map_change(&map, &changed, mid).expect("the path is blocked: re-plan");
        assert_eq!(o.trigger, Trigger::Blocked);
        let r = o.result.unwrap();
        assert!(r.exact, "no new path");
        assert_eq!(p.replans, 1);
        assert!(p.path_clear(&map));
        assert!((p.path[0][0] - mid[0]).hypot(p.path[0][1] - mid[1]) < 1e-6, "re-planned from the UGV's pose");
    }

    #[test]
    fn rrt_samples_round_start_and_goal_and_the_box_grows_with_failed_retries() {
        let _serial = tests::one_planner_at_a_time();
        // 80 m x 80 m of road-cheap snow, a wall at x = 20 from y = 0 to 45: the only way from
        // (10, 10) to (30, 10) goes round its end, 35 m beyond the start-goal box
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.5, width: 160, height: 160 };
        let d: Vec<i8> = (0..g.len()).map(|k| {
            let (x, y) = g.center_of(k);
            if (x - 20.0).abs() < 1.5 && y < 45.0 { LETHAL } else { 1 }
        }).collect();
        let map = Costmap { grid: g, data: &d };
        // the crop keeps each cell where it is
        let (cg, cd) = crop(&map, [10.0, 10.0, 0.0], [30.0, 10.0, 0.0], 10.0).unwrap();
        assert_eq!((cg.origin, cg.width, cg.height), ([0.0, 0.0], 80, 40));
        for (x, y) in [(0.2, 0.2), (19.0, 5.0), (20.0, 19.9), (39.9, 19.9)] {
            assert_eq!(cd[cg.index(x, y).unwrap()], d[g.index(x, y).unwrap()], "({x}, {y})");
        }
        assert!(cg.index(10.0, 25.0).is_none(), "beyond the margin");
        assert!(crop(&map, [500.0, 500.0, 0.0], [600.0, 500.0, 0.0], 10.0).is_none(), "a box off the map: none (the whole map is planned on)");
        let cfg = PlannerConfig { planning_time_s: 0.5, retry_time_max_s: 0.5, road_sample_bias: 0.0, ..tests::cfg() };
        let (start, goal) = ([10.0, 10.0, 0.0], [30.0, 10.0, 0.0]);
        let mut p = Planner::new(cfg.clone());
        assert!(!p.set_goal(&map, start, goal).result.unwrap().exact, "within 10 m of the box there is no way");
        let mut tries = 0;
        while !p.retry(&map, start).unwrap().result.unwrap().exact {
            tries += 1;
            assert!(tries < 4, "the box grows 20, 40, 80 m: found by now");
        }
        assert!(p.path.iter().any(|q| q[1] > 45.0), "round the wall's end");
        assert_eq!(p.cfg.sample_margin_m, 10.0, "the configured margin is kept");
        // over the whole map (0) it is found at once
        let mut q = Planner::new(PlannerConfig { sample_margin_m: 0.0, planning_time_s: 2.0, ..cfg });
        assert!(q.set_goal(&map, start, goal).result.unwrap().exact);
    }

    #[test]
    fn blocked_with_no_way_round_the_ugv_drives_on_to_short_of_the_block() {
        let _serial = tests::one_planner_at_a_time();
        let (g, mut d) = tests::road_map();
        let (start, goal) = tests::road_ends();
        // without the clearance, as when the test was made: its 0.3 s plans beside lethal cells
        // with no inflation failed now and then with it (the logic under test is the block's)
        let cfg = PlannerConfig { planning_time_s: 0.3, retry_time_max_s: 0.3, plan_clearance_m: 0.0, ..tests::cfg() };
        let mut p = Planner::new(cfg.clone());
        assert!((0..3).any(|_| p.set_goal(&Costmap { grid: g, data: &d }, start, goal).result.is_ok_and(|r| r.exact)), "no first path in 3 tries");
        let old = p.path.clone();
        drive_to(&mut p, &old, old.len() / 4);
        let at = p.progress;
        // snow across the whole map at x = 40: no way to the goal at all
        let open = d.clone();
        let mut changed = Vec::new();
        for k in 0..g.len() {
            if (g.center_of(k).0 - 40.0).abs() < 1.0 {
                d[k] = LETHAL;
                changed.push(k as u32);
            }
        }
        let map = Costmap { grid: g, data: &d };
        let blocked = first_blocked(&old, at, &map, &cfg).unwrap();
        let to_block = path_length(&old[at..=blocked]);
        let o = p.on_map_change(&map, &changed, old[at]).expect("blocked: re-plan");
        assert!(!o.result.unwrap().exact);
        assert!(p.partial && p.needs_path(), "only the clear part: the retries go on");
        let ahead = path_length(&p.path[p.progress..]);
        assert!((ahead - (to_block - 3.0)).abs() < 0.3, "kept {ahead:.2} m of {to_block:.2} m to the block");
        assert_eq!(&p.path[..], &old[..p.path.len()], "the old path's first part");
        assert!(p.path_clear(&map));
        // a retry that finds nothing keeps it as it is
        let n = p.path.len();
        assert!(!p.retry(&map, p.path[p.progress]).unwrap().result.unwrap().exact);
        assert_eq!((p.path.len(), p.partial), (n, true));
        // the UGV drove on to 5 m before the block, and snow falls 1.75 m ahead of it: nothing
        // worth keeping (under 1 m), the path is dropped and the UGV stops
        let near = (at..old.len()).find(|&i| path_length(&old[at..=i]) >= to_block - 5.0).unwrap();
        drive_to(&mut p, &old, near);
        assert_eq!(p.progress, near);
        let more = tests::lethal_disc(&g, &mut d, old[near + 7], 0.3);
        let map = Costmap { grid: g, data: &d };
        p.on_map_change(&map, &more, old[near]).expect("blocked again");
        assert!(p.path.is_empty() && !p.partial && p.needs_path());
        // the snow goes: a retry finds the way, a whole path again (given the time for it)
        (p.cfg.planning_time_s, p.cfg.retry_time_max_s) = (1.0, 1.0);
        let map = Costmap { grid: g, data: &open };
        assert!(p.retry(&map, old[near]).unwrap().result.unwrap().exact);
        assert!(!p.partial && !p.needs_path());
        // off: the blocked path is dropped at once
        // (its first plan given 1 s and 3 tries: on this winding 60 m road RRT* finds no way in
        // 0.3 s, or even 1 s, now and then; in the crate's run, after the other tests' plans had
        // drawn from OMPL's one random stream, a 1 s plan here found nothing)
        let mut q = Planner::new(PlannerConfig { blocked_keep_m: 0.0, planning_time_s: 1.0, ..cfg });
        assert!((0..3).any(|_| q.set_goal(&Costmap { grid: g, data: &open }, start, goal).result.is_ok_and(|r| r.exact)), "no first path in 3 tries");
        let map = Costmap { grid: g, data: &d };
        q.on_map_change(&map, &changed, start);
        assert!(q.path.is_empty() && !q.partial);
    }

    #[test]
    fn a_path_from_a_ugv_standing_at_a_drifts_edge_is_not_blocked_by_the_cells_under_it() {
        let _serial = tests::one_planner_at_a_time();
        // the UGV stands with its front circle in a drift's inscribed ring (it braked into the
        // edge), the way out backs up and round
        let (g, mut d) = open_map();
        let ugv: Pose2 = [10.0, 15.0, 0.0];
        for k in 0..g.len() {
            let (x, y) = g.center_of(k);
            let r = (x - 12.2).hypot(y - 15.0);
            if r < 1.2 {
                d[k] = LETHAL;
            } else if r < 2.0 {
                d[k] = INSCRIBED;
            }
        }
        // 3 s: RRT* stops on time, and in 1 s on a loaded machine (the whole suite) its path once
        // passed the ring beyond the cells cleared round the UGV
        let mut p = Planner::new(PlannerConfig { planning_time_s: 3.0, ..tests::cfg() });
        p.track(ugv);
        let map = Costmap { grid: g, data: &d };
        assert!(!map.pose_clear(ugv, &p.cfg), "the UGV's footprint is on the ring");
        assert!(p.set_goal(&map, ugv, [25.0, 15.0, 0.0]).result.unwrap().exact);
        assert!(first_blocked(&p.path, 0, &map, &p.cfg) == Some(0), "on the raw map the path's start is blocked");
        assert!(p.path_clear(&map), "with the cells round the standing UGV passable it is not");
        // an update near the path that blocks nothing: no re-plan (it was re-planned at every update)
        let k = g.index(9.0, 16.5).unwrap();
        d[k] = 30;
        let map = Costmap { grid: g, data: &d };
        assert!(p.on_map_change(&map, &[k as u32], ugv).is_none());
        assert_eq!(p.replans, 0);
        // snow on the path beyond the UGV's footprint still blocks it
        let mid = p.path[p.path.len() / 2];
        let changed = tests::lethal_disc(&g, &mut d, mid, 1.0);
        let map = Costmap { grid: g, data: &d };
        assert!(p.first_blocked_ahead(&map).is_some());
        assert_eq!(p.on_map_change(&map, &changed, ugv).map(|o| o.trigger), Some(Trigger::Blocked));
    }

    /// A lethal disc (a drift) of radius r round `at`: the cells changed.

    #[test]
    fn a_block_forming_close_ahead_is_backed_away_from_not_driven_at() {
        // mission seed 9 (fourteenth session): a drift forming on the road 4 m ahead of the UGV
        // at 1.4 m/s; the re-plans from its stop pose, and from its pose once it stood, began
        // with Reeds-Shepp turns 0.9-2.2 m forward into it
        let _serial = tests::one_planner_at_a_time();
        let (g, d0) = tests::road_map();
        let (start, goal) = tests::road_ends();
        // without the clearance (the logic under test is the retreat's; with it the re-plans
        // passed beside the drift now and then instead of backing away, in a whole crate's run)
        let quick = PlannerConfig { planning_time_s: 2.0, replanning_time_s: 2.0, plan_clearance_m: 0.0, ..tests::cfg() };
        let mut p0 = Planner::new(quick.clone());
        assert!(p0.set_goal(&Costmap { grid: g, data: &d0 }, start, goal).result.unwrap().exact);
        let old = p0.path.clone();
        // the UGV a third of the way, the drift (1 m round) 4.5 m further on along the path and
        // 0.7 m to its left: room to pass it on the right
        let at = old.len() / 3;
        let ahead = (at..old.len()).find(|&i| path_length(&old[at..=i]) >= 4.5).unwrap();
        let (s, c) = old[ahead][2].sin_cos();
        let centre = [old[ahead][0] - s * 0.7, old[ahead][1] + c * 0.7, 0.0];
        let mut d = d0.clone();
        let changed = tests::lethal_disc(&g, &mut d, centre, 1.0);
        let map = Costmap { grid: g, data: &d };
        // a planner on the old path with the UGV at `at`, moving at `speed`
        let planner = |cfg: &PlannerConfig, speed: f64| {
            let mut p = Planner::new(cfg.clone());
            p.set_goal(&Costmap { grid: g, data: &d0 }, start, goal);
            p.path = old.clone();
            p.note_planned_cost(&Costmap { grid: g, data: &d0 });
            drive_to(&mut p, &old, at);
            p.speed = speed;
            p
        };
        // the first move of the new path after the kept lead-in (if any), and the path
        let first_move = |cfg: &PlannerConfig, speed: f64| {
            let mut p = planner(cfg, speed);
            let o = p.on_map_change(&map, &changed, old[at]).expect("blocked: re-plan");
            assert!(o.result.unwrap().exact);
            let kept = p.path.iter().zip(&old[at..]).take_while(|(a, b)| a == b).count();
            let k = kept.saturating_sub(1);
            (drives_forward(&p.path[k], &p.path[k + 1]), p.path.clone())
        };
        for speed in [1.4, 0.0] {
            let (forward, path) = first_move(&quick, speed);
            assert!(!forward, "at {speed} m/s: the new path drives on towards the block 4.5 m ahead: {:?}", &path[..6]);
            // without the rule RRT* passes it on the right (in one of three seeds at least: what
            // it finds there is its draw, not a rule)
            let off = |seed| first_move(&PlannerConfig { retreat_within_m: 0.0, seed, ..quick.clone() }, speed);
            let passes = (1..=3).find(|&seed| off(seed).0);
            assert!(passes.is_some(), "at {speed} m/s, retreat_within_m 0: no seed of three drove on");
        }
        // the way ahead closed: beyond the front circle, not under the footprint, not behind
        let p = planner(&quick, 0.0);
        let closed = p.closed_ahead(&map, old[at], Trigger::Blocked).expect("2 m ahead: closed");
        let m = Costmap { grid: g, data: &closed };
        let (s, c) = old[at][2].sin_cos();
        let at_along = |x: f64| m.at(old[at][0] + c * x, old[at][1] + s * x).unwrap();
        assert_eq!((at_along(1.1), at_along(2.0)), (LETHAL, LETHAL));
        assert!(m.pose_clear(old[at], &quick) && at_along(-1.1) < LETHAL && at_along(-3.0) < LETHAL);
        // not where the block is farther than retreat_within_m, nor with it 0, nor for a UGV
        // backing away from it
        assert!(planner(&PlannerConfig { retreat_within_m: 1.5, ..quick.clone() }, 0.0).closed_ahead(&map, old[at], Trigger::Blocked).is_none());
        assert!(planner(&PlannerConfig { retreat_within_m: 0.0, ..quick.clone() }, 0.0).closed_ahead(&map, old[at], Trigger::Blocked).is_none());
        assert!(planner(&quick, -0.5).closed_ahead(&map, old[at], Trigger::Blocked).is_none());
    }

    #[test]
    fn a_replan_while_moving_keeps_the_way_to_where_the_ugv_can_stop() {
        let _serial = tests::one_planner_at_a_time();
        let (g, mut d) = tests::road_map();
        let (start, goal) = tests::road_ends();
        // the whole way re-planned (a block this far ahead is repaired: its own test)
        let quick = PlannerConfig { planning_time_s: 1.0, replanning_time_s: 1.0, repair_beyond_m: 0.0, ..tests::cfg() };
        let mut p = Planner::new(quick.clone());
        assert!(p.set_goal(&Costmap { grid: g, data: &d }, start, goal).result.unwrap().exact);
        let old = p.path.clone();
        drive_to(&mut p, &old, old.len() / 3);
        let at = p.progress;
        assert!(at > 0);
        let changed = tests::lethal_disc(&g, &mut d, old[old.len() * 2 / 3], 1.5);
        let map = Costmap { grid: g, data: &d };
        p.speed = 1.5;
        let o = p.on_map_change(&map, &changed, old[at]).expect("blocked: re-plan");
        assert!(o.result.unwrap().exact);
        // 1.5 m/s: 1.5^2 / (2 0.8) + 1.5 0.3 = 1.86 m of the old path kept
        let kept = p.path.iter().zip(&old[at..]).take_while(|(a, b)| a == b).count();
        let kept_m = path_length(&old[at..at + kept]);
        assert!(kept_m > 1.8 && kept_m < 2.5, "kept {kept_m:.2} m of the old path");
        assert!(p.path_clear(&map));
        // reversing against the path (or standing): from the UGV's pose itself
        for v in [-1.5, 0.1] {
            let mut q = Planner::new(quick.clone());
            let clear: Vec<i8> = d.iter().map(|&c| if c == LETHAL { 1 } else { c }).collect();
            q.set_goal(&Costmap { grid: g, data: &clear }, start, goal);
            let path = q.path.clone();
            drive_to(&mut q, &path, path.len() / 3);
            let from = q.path[q.progress];
            let second = q.path[q.progress + 1];
            q.speed = v;
            // the block on this plan's own path (RRT*'s path may pass the first one's block by:
            // the fresh-clone suite at 694086f failed so)
            let mut dq = clear.clone();
            let changed = tests::lethal_disc(&g, &mut dq, path[path.len() * 2 / 3], 1.5);
            let map = Costmap { grid: g, data: &dq };
            let o = q.on_map_change(&map, &changed, from).expect("blocked: re-plan");
            assert!(o.result.unwrap().exact);
            assert!(q.path[0] == from && q.path[1] != second, "v {v}: kept the old path");
            if v < 0.0 {
                // moving against its path: it stops straight back along its heading first
                // (1.5^2 / (2 0.8) + 1.5 0.3 = 1.86 m), the new path starts there (and may
                // back up further before it turns: RRT* in its time is not exactly optimal)
                let (s, c) = from[2].sin_cos();
                let on_line = |p: &Pose2| ((p[0] - from[0]) * -s + (p[1] - from[1]) * c).abs() < 1e-6 && p[2] == from[2];
                let m = q.path.iter().take_while(|p| on_line(p)).count();
                let back = path_length(&q.path[..m]);
                assert!(back > 1.86 - 0.3, "backed {back:.2} m straight");
                assert!(!drives_forward(&q.path[0], &q.path[1]), "backing up first");
                assert!(cusps(&q.path).first().is_some_and(|&k| k + 1 >= m), "a cusp within the straight stretch");
            }
        }
    }

    #[test]
    fn snow_rising_on_the_path_ahead_replans_before_it_blocks() {
        let _serial = tests::one_planner_at_a_time();
        let (g, mut d) = tests::road_map();
        let (start, goal) = tests::road_ends();
        // the path found always taken (the rule that keeps the current one unless the new one is
        // cheaper has its own test): a 1 s RRT* along the whole road found one 2 % dearer now and then
        let mut p = Planner::new(PlannerConfig { planning_time_s: 1.0, replanning_time_s: 1.0, rising_keep_margin: -1.0, ..tests::cfg() });
        assert!((0..3).any(|_| p.set_goal(&Costmap { grid: g, data: &d }, start, goal).result.unwrap().exact), "no way in three plans of 1 s");
        let old = p.path.clone();
        // raise the cells round a path pose `ahead_m` along it to `cost` (not lethal)
        let raise = |d: &mut Vec<i8>, ahead_m: f64, cost: i8| -> Vec<u32> {
            let mut acc = 0.0;
            let i = (1..old.len()).find(|&i| {
                acc += (old[i][0] - old[i - 1][0]).hypot(old[i][1] - old[i - 1][1]);
                acc >= ahead_m
            });
            let at = old[i.unwrap()];
            let mut changed = Vec::new();
            for k in 0..g.len() {
                let (x, y) = g.center_of(k);
                if (x - at[0]).hypot(y - at[1]) < 1.0 && d[k] < cost {
                    d[k] = cost;
                    changed.push(k as u32);
                }
            }
            changed
        };
        // a small rise (road 1 -> 20) 10 m ahead: the path is kept
        let mut small = d.clone();
        let ch = raise(&mut small, 10.0, 20);
        assert!(p.on_map_change(&Costmap { grid: g, data: &small }, &ch, start).is_none());
        // snow building up past the horizon (25 m ahead, horizon 20 m): kept too
        let mut far = d.clone();
        let ch = raise(&mut far, 25.0, 80);
        assert!(p.on_map_change(&Costmap { grid: g, data: &far }, &ch, start).is_none());
        // 1 -> 80 (raised snow, still passable) 10 m ahead: re-planned at once, not blocked yet
        let ch = raise(&mut d, 10.0, 80);
        let map = Costmap { grid: g, data: &d };
        assert!(p.path_clear(&map));
        assert_eq!(p.rising_ahead(&map).map(|i| i > 0), Some(true));
        let o = p.on_map_change(&map, &ch, start).expect("snow rose on the path: re-plan");
        assert_eq!(o.trigger, Trigger::Rising);
        assert!(o.result.as_ref().map_or_else(|e| panic!("{e}"), |r| r.exact));
        // the new path is judged against the map it was planned on: the same map again is no
        // reason to re-plan (whether or not the new path still crosses the raised snow)
        assert!(p.rising_ahead(&map).is_none());
        assert!(p.on_map_change(&map, &ch, start).is_none());
        // off: no re-plan
        let mut q = Planner::new(PlannerConfig { planning_time_s: 1.0, rising_replan_cost: 0, ..tests::cfg() });
        let (_, plain) = tests::road_map();
        // (a 1 s plan of this road finds no way now and then on a loaded machine: a fresh-clone
        // suite failed so once, at ea353bc; what is tested here is the re-costing off: three tries)
        assert!((0..3).any(|_| q.set_goal(&Costmap { grid: g, data: &plain }, start, goal).result.unwrap().exact), "no way in three plans of 1 s");
        assert!(q.on_map_change(&map, &ch, start).is_none());
    }

    #[test]
    fn a_block_far_ahead_is_planned_round_the_path_kept_before_and_after() {
        let _serial = tests::one_planner_at_a_time();
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 240, height: 80 };
        let road = tests::straight_road(&g);
        let (start, goal) = ([3.0, 10.0, 0.0], [57.0, 10.0, 0.0]);
        // the length bound loose here (what RRT* finds in 1 s round the drift below came back
        // 16.8-22.9 m for the 13.3 m stretch in five runs); it is checked at the end
        let cfg = PlannerConfig { replanning_time_s: 1.0, repair_beyond_m: 8.0, repair_max_ratio: 3.0, ..tests::cfg() };
        let planner = |cfg: &PlannerConfig| {
            let mut p = Planner::new(cfg.clone());
            assert!(p.set_goal(&Costmap { grid: g, data: &road }, start, goal).result.unwrap().exact);
            p.track(start);
            p
        };
        // a drift across the road 30 m ahead (2 m round: any path on the 5 m road is blocked)
        let mut d = road.clone();
        let changed = tests::lethal_disc(&g, &mut d, [33.0, 10.0, 0.0], 2.0);
        let map = Costmap { grid: g, data: &d };
        let mut p = planner(&cfg);
        let old = p.path.clone();
        let first = p.first_blocked_ahead(&map).expect("the drift blocks the path");
        let o = p.on_map_change(&map, &changed, start).expect("blocked: re-plan");
        assert_eq!(o.trigger, Trigger::Blocked);
        let r = o.repair.expect("a block 27 m ahead: repaired");
        assert!(o.result.unwrap().exact);
        assert!((r.block_ahead_m - path_length(&old[..=first])).abs() < 1e-9 && r.block_ahead_m > 24.0, "{r:?}");
        assert!(p.path_clear(&map) && p.replans == 1);
        // the old path up to 4 m before the block, and from 4 m past it, as it was
        let same_start = p.path.iter().zip(&old).take_while(|(a, b)| a == b).count();
        let same_end = p.path.iter().rev().zip(old.iter().rev()).take_while(|(a, b)| a == b).count();
        assert!(path_length(&old[..same_start]) > r.block_ahead_m - 4.0 - 0.5, "kept {same_start} poses before");
        let last_blocked = (0..old.len()).rev().find(|&i| !map.pose_clear(old[i], &cfg)).unwrap();
        assert!(path_length(&old[last_blocked..]) - path_length(&old[old.len() - same_end..]) < 4.0 + 0.5, "kept {same_end} poses after");
        assert!((r.replaced_m - path_length(&old[same_start - 1..=old.len() - same_end])).abs() < 0.3, "{r:?}");
        assert!(r.length_m <= cfg.repair_max_ratio * r.replaced_m + cfg.repair_max_extra_m, "{r:?}");
        assert_eq!(p.repairs_in_a_row, 1);
        // a second drift further on, with one repair in a row at most: the whole way
        let mut d2 = d.clone();
        let changed2 = tests::lethal_disc(&g, &mut d2, [47.0, 10.0, 0.0], 2.0);
        let mut p2 = p.clone();
        p2.cfg.repair_max_in_a_row = 1;
        let o = p2.on_map_change(&Costmap { grid: g, data: &d2 }, &changed2, start).expect("blocked again: re-plan");
        assert!(o.repair.is_none() && o.result.unwrap().exact && p2.repairs_in_a_row == 0, "{:?}", o.repair);
        // and with two, a second repair
        let o = p.on_map_change(&Costmap { grid: g, data: &d2 }, &changed2, start).expect("blocked again: re-plan");
        assert!(o.repair.is_some() && p.repairs_in_a_row == 2, "{:?}", o.result.map(|r| r.length_m));
        // a way round longer than repair_max_ratio x the stretch + repair_max_extra_m (here: any
        // longer than the straight stretch it replaces): the whole way re-planned
        let o = planner(&PlannerConfig { repair_max_ratio: 1.0, repair_max_extra_m: 0.0, ..cfg.clone() }).on_map_change(&map, &changed, start).expect("blocked: re-plan");
        assert!(o.repair.is_none() && o.result.unwrap().exact, "a detour round the drift is longer than the road's straight stretch");
        // a block within repair_beyond_m (8 m), or repairs off: the whole way, as before
        let mut near = road.clone();
        let changed = tests::lethal_disc(&g, &mut near, [9.0, 10.0, 0.0], 2.0);
        let o = planner(&cfg).on_map_change(&Costmap { grid: g, data: &near }, &changed, start).expect("blocked: re-plan");
        assert!(o.repair.is_none() && o.result.unwrap().exact);
        let changed: Vec<u32> = (0..g.len() as u32).filter(|&k| d[k as usize] != road[k as usize]).collect();
        let o = planner(&PlannerConfig { repair_beyond_m: 0.0, ..cfg.clone() }).on_map_change(&map, &changed, start).expect("blocked: re-plan");
        assert!(o.repair.is_none() && o.result.unwrap().exact);
        // blocked up to the goal (on it): no pose to get back on the path at, the whole way
        let mut at_goal = road.clone();
        let changed = tests::lethal_disc(&g, &mut at_goal, [57.0, 10.0, 0.0], 2.0);
        let o = planner(&cfg).on_map_change(&Costmap { grid: g, data: &at_goal }, &changed, start).expect("blocked: re-plan");
        assert!(o.repair.is_none());
    }

    #[test]
    fn a_re_costing_keeps_the_path_unless_it_finds_a_cheaper_one() {
        // a straight road (cost 1, 5 m wide) through powder (40); the current path is its
        // centre line, the cheapest way there is; then snow rises right across the map 15 m
        // ahead (80, passable): every way crosses it, none is cheaper, the path is kept (and
        // judged against this map from now on); with the margin negative (as before) the path
        // found is taken
        let _serial = tests::one_planner_at_a_time();
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 240, height: 80 };
        let mut d = tests::straight_road(&g);
        let (start, goal) = ([3.0, 10.0, 0.0], [57.0, 10.0, 0.0]);
        let line: Vec<Pose2> = (0..=216).map(|i| [3.0 + i as f64 * 0.25, 10.0, 0.0]).collect();
        let mut changed = Vec::new();
        let run = |margin: f64, d: &[i8], changed: &[u32]| {
            let mut p = Planner::new(PlannerConfig { replanning_time_s: 1.0, rising_keep_margin: margin, ..tests::cfg() });
            p.goal = Some(goal);
            p.goal_planned = true;
            p.path = line.clone();
            p.note_planned_cost(&Costmap { grid: g, data: &tests::straight_road(&g) });
            p.track(start);
            let map = Costmap { grid: g, data: d };
            let o = p.on_map_change(&map, changed, start).expect("snow rose on the path: re-plan");
            assert_eq!(o.trigger, Trigger::Rising);
            (o, p)
        };
        for k in 0..g.len() {
            if (g.center_of(k).0 - 18.0).abs() < 1.0 {
                d[k] = 80;
                changed.push(k as u32);
            }
        }
        let (o, p) = run(0.05, &d, &changed);
        let map = Costmap { grid: g, data: &d };
        assert!(o.result.is_err(), "not cheaper: {:?}", o.result.map(|r| (r.length_m, path_cost(&r.poses, &map, &p.cfg))));
        assert_eq!(p.path, line, "the current path kept");
        assert_eq!(p.replans, 0);
        assert!(p.rising_ahead(&map).is_none(), "judged against this map now");
        let (o, p) = run(-1.0, &d, &changed);
        assert!(o.result.unwrap().exact);
        assert_ne!(p.path, line, "margin off: the path found taken");
        // the cost: road 1.1 per metre, the band 9 over its 2 m and the footprint's length
        let cfg = tests::cfg();
        let c = path_cost(&line, &map, &cfg);
        let span = cfg.circles_x_m.iter().cloned().fold(f64::MIN, f64::max) - cfg.circles_x_m.iter().cloned().fold(f64::MAX, f64::min);
        let want = 54.0 * 1.1 + (2.0 + span) * (9.0 - 1.1);
        assert!((c - want).abs() < 1.5, "{c} vs {want}");
        let back: Vec<Pose2> = line.iter().map(|q| [q[0], q[1], std::f64::consts::PI]).collect();
        assert!(path_cost(&back, &map, &cfg) > c * (cfg.reverse_factor - 0.1), "backing up costs reverse_factor times");
    }

    #[test]
    fn at_the_goal_nothing_re_plans() {
        // mission seed 6 (fourteenth session): snow rose round the goal as the UGV stood 0.17 m
        // from it; the re-costing re-planned a 7.9 m manoeuvre and the UGV drove off the goal
        let _serial = tests::one_planner_at_a_time();
        let (g, mut d) = tests::road_map();
        let (start, goal) = tests::road_ends();
        let run = |cfg: PlannerConfig, d: &mut Vec<i8>, off: f64| {
            let mut p = Planner::new(cfg);
            assert!(p.set_goal(&Costmap { grid: g, data: d }, start, goal).result.unwrap().exact);
            let end = p.path.len() - 1;
            let at = [goal[0] - off * goal[2].cos(), goal[1] - off * goal[2].sin(), goal[2]];
            p.track(at);
            p.progress = end;
            // the cells round the goal rise (passable, 1 -> 80)
            let mut changed = Vec::new();
            for k in 0..g.len() {
                let (x, y) = g.center_of(k);
                if (x - goal[0]).hypot(y - goal[1]) < 1.5 && d[k] < 80 {
                    d[k] = 80;
                    changed.push(k as u32);
                }
            }
            let out = p.on_map_change(&Costmap { grid: g, data: d }, &changed, at).map(|o| o.trigger);
            let retry = { p.path.clear(); p.retry(&Costmap { grid: g, data: d }, at).is_some() };
            (out, retry)
        };
        let cfg = PlannerConfig { planning_time_s: 1.0, replanning_time_s: 1.0, ..tests::cfg() };
        for off in [0.17, 0.8] {
            let mut d0 = d.clone();
            assert_eq!(run(cfg.clone(), &mut d0, off), (None, false), "{off} m from the goal: no re-plan, no retry");
        }
        let off = run(PlannerConfig { at_goal_m: 0.0, ..cfg }, &mut d, 0.17);
        assert_eq!(off.0, Some(Trigger::Rising), "the case is one the rule is needed for");
        assert!(off.1, "and without it a retry plans");
    }

    #[test]
    fn a_failed_first_plan_is_retried_with_the_full_planning_time() {
        let _serial = tests::one_planner_at_a_time();
        let (g, d) = tests::road_map();
        let (start, goal) = tests::road_ends();
        // a wall across the whole map: no path
        let mut wall = d.clone();
        for k in 0..g.len() {
            if (g.center_of(k).0 - 20.0).abs() < 1.0 {
                wall[k] = LETHAL;
            }
        }
        let mut p = Planner::new(PlannerConfig { planning_time_s: 1.0, replanning_time_s: 0.05, ..tests::cfg() });
        assert!(!p.set_goal(&Costmap { grid: g, data: &wall }, start, goal).result.unwrap().exact);
        assert!(p.path.is_empty() && !p.goal_planned);
        // the wall gone: the retry is a first plan (full time), not a re-plan
        let o = p.retry(&Costmap { grid: g, data: &d }, start).expect("no path: retried");
        assert_eq!(o.trigger, Trigger::NewGoal);
        assert!(o.result.unwrap().exact && p.goal_planned && p.replans == 0);
        // with a path, a later failure's retry is a re-plan, also with the full planning time
        // (RRT* uses all of it), not the re-planning time
        p.path.clear();
        let o = p.retry(&Costmap { grid: g, data: &d }, start).expect("retried");
        assert_eq!(o.trigger, Trigger::Blocked);
        let r = o.result.unwrap();
        assert!(r.exact && p.replans == 1 && !p.path.is_empty());
        // the full time's iterations (200 for 1 s in the tests), not the re-planning time's (45)
        assert!(r.iterations > 100, "planned {} iterations in {} ms: the re-planning time (50 ms), not the full 1 s", r.iterations, r.solve_ms);
        // retries that find nothing double the next one's time, up to retry_time_max_s; a path
        // found starts again from planning_time_s
        let mut p = Planner::new(PlannerConfig { planning_time_s: 0.1, retry_time_max_s: 0.35, ..tests::cfg() });
        p.set_goal(&Costmap { grid: g, data: &wall }, start, goal);
        let mut times = Vec::new();
        for _ in 0..4 {
            times.push(p.retry_time_s());
            let o = p.retry(&Costmap { grid: g, data: &wall }, start).expect("no path: retried");
            assert!(!o.result.unwrap().exact);
        }
        assert_eq!(times, [0.1, 0.2, 0.35, 0.35]);
        assert!(p.retry(&Costmap { grid: g, data: &d }, start).unwrap().result.unwrap().exact);
        assert_eq!(p.retry_time_s(), 0.1);
    }

    #[test]
    fn a_path_from_a_moving_ugvs_pose_that_begins_against_its_motion_brakes_first() {
        let _serial = tests::one_planner_at_a_time();
        // an open 40 x 20 m map, a wall across it from x = 11 on; the UGV at x = 10 heading
        // +x at 1.5 m/s on a path into the wall that the map now blocks, its goal behind it
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 160, height: 80 };
        let mut d = vec![1i8; g.len()];
        let mut changed = Vec::new();
        for k in 0..g.len() {
            if g.center_of(k).0 > 11.0 {
                d[k] = LETHAL;
                changed.push(k as u32);
            }
        }
        let map = Costmap { grid: g, data: &d };
        // 2 s to react: it stops 1.5^2 / (2 0.8) + 1.5 2 = 4.4 m on, inside the wall, where
        // no path starts (its own footprint cleared is an island in it)
        let cfg = PlannerConfig { replanning_time_s: 1.0, replan_latency_s: 2.0, ..tests::cfg() };
        let mut p = Planner::new(cfg);
        p.goal = Some([2.0, 10.0, 0.0]);
        p.path = (0..=100).map(|i| [5.0 + i as f64 * 0.25, 10.0, 0.0]).collect();
        p.goal_planned = true;
        p.speed = 1.5;
        let from = [10.0, 10.0, 0.0];
        p.track(from);
        let o = p.on_map_change(&map, &changed, from).expect("blocked: re-plan");
        assert_eq!(o.trigger, Trigger::Blocked);
        assert!(o.result.unwrap().exact);
        // the path: on 4.4 m to where the UGV stops, back to where it was, then the new path
        // (backing up to the goal)
        assert_eq!(p.path[0], from);
        assert!(drives_forward(&p.path[0], &p.path[1]));
        let c = cusps(&p.path);
        assert!(!c.is_empty(), "no cusp");
        let stop = p.path[c[0]];
        assert!((stop[0] - 14.4).abs() < 0.3 && (stop[1] - 10.0).abs() < 1e-9, "stops at {stop:?}");
        let back = p.path.iter().skip(c[0]).position(|q| *q == from).expect("comes back to where it was") + c[0];
        assert!(p.path[back..].len() > 10, "then the new path");
        assert!(!drives_forward(&p.path[back - 1], &p.path[back]), "backing up to where it was");
        let end = p.path.last().unwrap();
        assert!((end[0] - 2.0).hypot(end[1] - 10.0) < 0.5);
    }

    /// Forward 5 m along y = 10 to a cusp at (10, 10, 0), then backing up round a 3 m arc
    /// (a quarter turn) and 5 m straight on backwards: a piece of a three-point turn.
    fn cusp_path() -> Vec<Pose2> {
        let mut path: Vec<Pose2> = (0..=20).map(|i| [5.0 + i as f64 * 0.25, 10.0, 0.0]).collect();
        let n = (3.0 * std::f64::consts::FRAC_PI_2 / 0.25).round() as usize;
        for i in 1..=n {
            let th = -std::f64::consts::FRAC_PI_2 * i as f64 / n as f64;
            path.push([10.0 + 3.0 * th.sin(), 13.0 - 3.0 * th.cos(), th]);
        }
        path.extend((1..=20).map(|i| [7.0, 13.0 + i as f64 * 0.25, -std::f64::consts::FRAC_PI_2]));
        path
    }

    fn open_map() -> (GridSpec, Vec<i8>) {
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 120, height: 120 };
        (g, vec![1i8; g.len()])
    }

    fn at_cusp(path: &[Pose2], ugv: Pose2) -> Planner {
        let mut p = Planner::new(tests::cfg());
        p.goal = path.last().copied();
        p.path = path.to_vec();
        p.progress = 18;
        p.speed = 0.0;
        p.track(ugv);
        p
    }

    #[test]
    fn a_cusp_reached_with_the_heading_off_is_reconnected_from_the_ugvs_pose() {
        let _serial = tests::one_planner_at_a_time();
        let path = cusp_path();
        assert_eq!(cusps(&path), vec![20]);
        let (g, d) = open_map();
        let map = Costmap { grid: g, data: &d };
        // the forward piece ended 0.05 m beside the path, 0.15 rad off its heading
        let ugv = [9.98, 10.05, 0.15];
        let mut p = at_cusp(&path, ugv);
        let r = p.reconnect_at_cusp(&map).expect("at the cusp, off");
        assert!((r.heading_err - 0.15).abs() < 1e-9 && (r.offset_m - 0.05).abs() < 0.01, "{r:?}");
        let length = r.length_m.expect("a clear curve");
        assert!(r.replaced_m >= 2.0 && r.replaced_m <= 15.0, "{r:?}");
        assert!(length <= 0.5 + 1.1 * r.replaced_m, "{r:?}");
        // the new path starts at the UGV, backs up all the way (no cusp), within the turning
        // radius, and joins the old path where the curve ends
        assert_eq!(p.path[0], ugv);
        assert_eq!(p.progress, 0);
        assert!(cusps(&p.path).is_empty(), "{:?}", cusps(&p.path));
        assert!(!drives_forward(&p.path[0], &p.path[1]));
        assert!(max_curvature(&p.path) <= 1.0 / 3.0 * 1.05, "curvature {}", max_curvature(&p.path));
        let tail = path.iter().rev().zip(p.path.iter().rev()).take_while(|(a, b)| a == b).count();
        let joined = path.len() - tail;
        assert!(tail >= 2 && joined > 20 && (path_length(&path[20..=joined]) - r.replaced_m).abs() < 1e-9, "joined at {joined}");
        let gap = (1..p.path.len()).map(|i| (p.path[i][0] - p.path[i - 1][0]).hypot(p.path[i][1] - p.path[i - 1][1])).fold(0.0, f64::max);
        assert!(gap <= 0.26, "poses {gap:.2} m apart");
        assert!(p.path_clear(&map));
        // the same cusp is not looked at again, and the new path has none
        assert!(p.reconnect_at_cusp(&map).is_none());
    }

    #[test]
    fn a_cusp_reached_on_the_path_or_not_yet_reached_keeps_the_path() {
        let _serial = tests::one_planner_at_a_time();
        let path = cusp_path();
        let (g, d) = open_map();
        let map = Costmap { grid: g, data: &d };
        // at the cusp, 0.02 rad and 0.03 m off: within the tolerances
        let mut p = at_cusp(&path, [10.0, 10.03, 0.02]);
        assert!(p.reconnect_at_cusp(&map).is_none());
        assert_eq!(p.path, path);
        // 0.6 m short of the cusp, still driving on: not yet
        let mut p = at_cusp(&path, [9.4, 10.05, 0.2]);
        p.speed = 0.2;
        assert!(p.reconnect_at_cusp(&map).is_none());
        assert_eq!(p.path, path);
        // turned back 0.3 m short of it: re-connected from there
        let mut p = at_cusp(&path, [9.7, 10.05, 0.2]);
        p.speed = -0.1;
        p.track([9.7, 10.05, 0.2]);
        assert!(p.reconnect_at_cusp(&map).is_some_and(|r| r.length_m.is_some()));
        // off: nothing
        let mut p = at_cusp(&path, [9.98, 10.05, 0.15]);
        p.cfg.cusp_reconnect_rad = 0.0;
        assert!(p.reconnect_at_cusp(&map).is_none());
        // nowhere clear to go: reported, the path kept
        let blocked = vec![LETHAL; g.len()];
        let mut p = at_cusp(&path, [9.98, 10.05, 0.15]);
        let r = p.reconnect_at_cusp(&Costmap { grid: g, data: &blocked }).expect("looked at");
        assert_eq!(r.length_m, None);
        assert_eq!(p.path, path);
    }
}

