//! Safe wrappers over Debian's libompl (through cpp/ompl_shim.cpp): Reeds-Shepp curves and the
//! RRT* planner in `ReedsSheppStateSpace`.
use std::ffi::{c_int, c_uint};

extern "C" {
    fn snow_rs_distance(x0: f64, y0: f64, t0: f64, x1: f64, y1: f64, t1: f64, r: f64) -> f64;
    fn snow_rs_segments(x0: f64, y0: f64, t0: f64, x1: f64, y1: f64, t1: f64, r: f64, types: *mut c_int, lengths: *mut f64) -> f64;
    fn snow_rs_interpolate(x0: f64, y0: f64, t0: f64, x1: f64, y1: f64, t1: f64, r: f64, n: c_int, out: *mut f64);
    fn snow_dubins_interpolate(x0: f64, y0: f64, t0: f64, x1: f64, y1: f64, t1: f64, r: f64, n: c_int, out: *mut f64) -> f64;
    fn snow_plan(
        data: *const i8, w: c_int, h: c_int, res: f64, ox: f64, oy: f64, circles: *const f64, n_circles: c_int, max_cost: c_int,
        allow_unknown: c_int, unknown_cost: f64, cost_weight: f64, radius: f64, start: *const f64, goal: *const f64, time_limit: f64,
        simplify_time: f64, planner_kind: c_int, seed: c_uint, step: f64, cheap_cost: c_int, cheap_bias: f64, reverse_factor: f64, cusp_penalty: f64, max_iterations: c_uint, out: *mut f64, cap: c_int,
        stats: *mut f64,
    ) -> c_int;
}

/// An SE(2) pose: x, y (m), yaw (rad).
pub type Pose2 = [f64; 3];

/// OMPL's Reeds-Shepp distance (m) for turning radius `r`.
pub fn rs_distance(a: Pose2, b: Pose2, r: f64) -> f64 {
    unsafe { snow_rs_distance(a[0], a[1], a[2], b[0], b[1], b[2], r) }
}

/// One segment of a Reeds-Shepp path: 'L', 'S', 'R' and its signed length (m; < 0 reverse).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub kind: char,
    pub length: f64,
}

/// OMPL's Reeds-Shepp path (its optimal word) between two poses: the segments and total length.
pub fn rs_segments(a: Pose2, b: Pose2, r: f64) -> (Vec<Segment>, f64) {
    let mut types = [0 as c_int; 5];
    let mut lengths = [0f64; 5];
    let total = unsafe { snow_rs_segments(a[0], a[1], a[2], b[0], b[1], b[2], r, types.as_mut_ptr(), lengths.as_mut_ptr()) };
    let segs = types
        .iter()
        .zip(lengths)
        .filter(|(&t, l)| t != 0 && l.abs() > 1e-12)
        .map(|(&t, l)| Segment { kind: match t { 1 => 'L', 2 => 'S', _ => 'R' }, length: l * r })
        .collect();
    (segs, total)
}

/// n+1 poses evenly spaced along the Reeds-Shepp curve (OMPL's interpolation).
pub fn rs_interpolate(a: Pose2, b: Pose2, r: f64, n: usize) -> Vec<Pose2> {
    let n = n.max(1);
    let mut out = vec![0f64; 3 * (n + 1)];
    unsafe { snow_rs_interpolate(a[0], a[1], a[2], b[0], b[1], b[2], r, n as c_int, out.as_mut_ptr()) };
    out.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
}

/// OMPL's Dubins curve (the shortest one-way curve of turning radius `r`) from `a` to `b`,
/// driven forwards, or backwards when `forward` is false (the Dubins curve between the poses
/// turned round): n+1 evenly spaced poses and its length (m).
pub fn one_way_curve(a: Pose2, b: Pose2, r: f64, forward: bool, n: usize) -> (Vec<Pose2>, f64) {
    let n = n.max(1);
    let flip = if forward { 0.0 } else { std::f64::consts::PI };
    let mut out = vec![0f64; 3 * (n + 1)];
    let length = unsafe { snow_dubins_interpolate(a[0], a[1], a[2] + flip, b[0], b[1], b[2] + flip, r, n as c_int, out.as_mut_ptr()) };
    let poses = out.chunks_exact(3).map(|c| [c[0], c[1], snow_common::frames::wrap_angle(c[2] - flip)]).collect();
    (poses, length)
}

/// What the planner is given besides the costmap.
#[derive(Clone, Debug)]
pub struct PlanRequest<'a> {
    pub data: &'a [i8],
    pub grid: snow_common::GridSpec,
    /// Footprint circles' centres in the body frame (their radius is the costmap's inflation
    /// inscribed radius: a centre on a cell below `max_cost` is clear).
    pub circles: &'a [[f64; 2]],
    pub max_cost: i8,
    pub allow_unknown: bool,
    pub unknown_cost: f64,
    pub cost_weight: f64,
    pub turning_radius: f64,
    pub start: Pose2,
    pub goal: Pose2,
    pub time_limit_s: f64,
    pub simplify_time_s: f64,
    pub informed: bool,
    pub seed: u32,
    /// Spacing of the poses returned (m).
    pub step: f64,
    /// RRT* samples cells of at most this cost (the road) with probability `cheap_bias`.
    pub cheap_cost: i8,
    pub cheap_bias: f64,
    /// Reversing costs this many times more; each change of direction within a motion adds
    /// cusp_penalty (m of road).
    pub reverse_factor: f64,
    pub cusp_penalty: f64,
    /// RRT* iterations at most (0: as many as `time_limit_s` allows). With a count, every draw
    /// seeded by `seed` and the shortcut rounds counted, the same request gives the same path
    /// on every run and machine that finishes the count within `time_limit_s` (RRT*, not
    /// `informed`, whose sampler has a stream of its own).
    pub max_iterations: u32,
}

#[derive(Clone, Debug, Default)]
pub struct PlanResult {
    /// Poses every `step` along the solution (empty: no exact solution in time).
    pub poses: Vec<Pose2>,
    pub solve_ms: f64,
    pub length_m: f64,
    pub cost: f64,
    pub exact: bool,
    pub validity_checks: u64,
    /// RRT* iterations run.
    pub iterations: u64,
    /// The clearance beyond the footprint's that the path kept (m): `plan_clearance_m` where no
    /// footprint centre of it lies on a cell the clearance made dear, else 0 (and 0 with the
    /// clearance off).
    pub clearance_m: f64,
}

pub fn plan(r: &PlanRequest) -> Result<PlanResult, String> {
    let g = &r.grid;
    if r.data.len() != g.len() {
        return Err(format!("costmap has {} cells for {}x{}", r.data.len(), g.width, g.height));
    }
    if !(r.turning_radius > 0.0 && r.time_limit_s > 0.0 && r.step > 0.0) {
        return Err("turning radius, planning time and step must be > 0".into());
    }
    if !r.start.iter().chain(r.goal.iter()).all(|v| v.is_finite()) {
        return Err("start or goal is not finite".into());
    }
    let circles: Vec<f64> = r.circles.iter().flat_map(|c| [c[0], c[1]]).collect();
    let cap = 200_000usize;
    let mut out = vec![0f64; 3 * cap];
    let mut stats = [0f64; 6];
    let n = unsafe {
        snow_plan(
            r.data.as_ptr(),
            g.width as c_int,
            g.height as c_int,
            g.resolution,
            g.origin[0],
            g.origin[1],
            circles.as_ptr(),
            r.circles.len() as c_int,
            r.max_cost as c_int,
            r.allow_unknown as c_int,
            r.unknown_cost,
            r.cost_weight,
            r.turning_radius,
            r.start.as_ptr(),
            r.goal.as_ptr(),
            r.time_limit_s,
            r.simplify_time_s,
            r.informed as c_int,
            r.seed as c_uint,
            r.step,
            r.cheap_cost as c_int,
            r.cheap_bias,
            r.reverse_factor,
            r.cusp_penalty,
            r.max_iterations as c_uint,
            out.as_mut_ptr(),
            cap as c_int,
            stats.as_mut_ptr(),
        )
    } as usize;
    Ok(PlanResult {
        poses: out[..3 * n].chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        solve_ms: stats[0],
        length_m: stats[1],
        cost: stats[2],
        exact: stats[3] > 0.5,
        validity_checks: stats[4] as u64,
        iterations: stats[5] as u64,
        clearance_m: 0.0,
    })
}
