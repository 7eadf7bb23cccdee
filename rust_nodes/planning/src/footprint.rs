//! The costmap as the planner sees it: the UGV's footprint circles on it, the planner's rule for
//! a clear pose, blocked poses of a path, the cells cleared round a standing UGV, a path's cost.
use crate::*;
use snow_common::GridSpec;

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
/// again by the next retry, and so on: the UGV stood for minutes.
pub fn first_blocked_by(path: &[Pose2], from: usize, map: &Costmap, cfg: &PlannerConfig, ugv: Option<Pose2>) -> Option<usize> {
    let blocked = blocked_by(map, cfg, ugv, path.last().copied());
    (from..path.len()).find(|&i| blocked(path[i]))
}

/// `first_blocked_by`'s rule for one pose: blocked on `map`, the cells round the UGV standing at
/// `ugv` passable, and with the path's `goal` within `near_goal_unknown_m` of it the unknown
/// cells of that disc too, as `plan_within` takes them (worked out once, for any number of
/// poses).
pub(crate) fn blocked_by<'a>(map: &'a Costmap, cfg: &'a PlannerConfig, ugv: Option<Pose2>, goal: Option<Pose2>) -> impl Fn(Pose2) -> bool + 'a {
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
pub(crate) fn blind_disc_radius(cfg: &PlannerConfig, grid: &GridSpec, ugv: Pose2, goal: Pose2) -> Option<f64> {
    let near = cfg.near_goal_unknown_m;
    (near > 0.0 && (goal[0] - ugv[0]).hypot(goal[1] - ugv[1]) <= near).then(|| near + grid.resolution)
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
