//! The geometry of a path of poses: length, driving direction, reversing length, curvature,
//! cusps, and the UGV's progress along it.
use crate::Pose2;

/// The step from pose a to pose b is driven forwards (along a's heading), not backing up.
pub fn drives_forward(a: &Pose2, b: &Pose2) -> bool {
    (b[0] - a[0]) * a[2].cos() + (b[1] - a[1]) * a[2].sin() >= 0.0
}

/// Length of a polyline of poses (m).
pub fn path_length(path: &[Pose2]) -> f64 {
    path.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum()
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

/// How near a cusp (m) the UGV must be for its speed alone to say it has turned back there
/// (`advance`). The tracked speed is noisy: at a crawl its sign flips (the tracker gave +-0.5
/// m/s to a UGV braking to a cusp at 0.2 m/s, on a loaded machine), and without this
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
