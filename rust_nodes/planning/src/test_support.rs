//! Fixtures shared by the planner's tests: maps, starts and goals, the test configuration.
use crate::*;
use snow_common::GridSpec;

/// RRT* plans for a wall-clock time: the tests that plan run one at a time (cargo runs
/// tests on as many threads as there are cores, and a moving re-plan plans on two threads:
/// on 2 cores, plans of 1 s that always succeed alone failed now and then).
pub fn one_planner_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

/// RRT* iterations of a 1 s plan in the tests: a count, so that a test's plans are the
/// same on every run and machine (the planning time caps it; a 1 s plan on a 240 x 80 road
/// ran 203 iterations on the project's machine: docs/planning.md, "Repeatable plans").
pub const TEST_ITERATIONS_1S: f64 = 200.0;

/// The defaults with counted RRT* iterations: every test's plans repeat.
pub fn cfg() -> PlannerConfig {
    PlannerConfig { iterations_1s: TEST_ITERATIONS_1S, ..PlannerConfig::default() }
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
pub fn lethal_disc(g: &GridSpec, d: &mut [i8], at: Pose2, r: f64) -> Vec<u32> {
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
