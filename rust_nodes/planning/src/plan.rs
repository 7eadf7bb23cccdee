//! One plan: OMPL's RRT* in the Reeds-Shepp space on a costmap (the only caller of the OMPL
//! wrapper), the start's footprint cleared, the clearance, the sampling box, the plan's seed.
use crate::*;

/// Plan on a costmap with the config's planner (the start's footprint cleared first), the cells
/// within the clearance (`plan_clearance_m`) of collision cells dear.
pub fn plan(map: &Costmap, start: Pose2, goal: Pose2, time_s: f64, cfg: &PlannerConfig) -> Result<ompl::PlanResult, String> {
    plan_within(map, start, goal, time_s, cfg.sample_margin_m, cfg)
}

/// The goal to plan to: `goal` where its footprint is clear, else the nearest pose with its
/// heading within `goal_tolerance_m` whose footprint is (cell-centre steps, nearest first);
/// None where there is none.
pub fn reachable_goal(map: &Costmap, goal: Pose2, cfg: &PlannerConfig) -> Option<Pose2> {
    if map.pose_clear(goal, cfg) {
        return Some(goal);
    }
    let (r, res) = (cfg.goal_tolerance_m, map.grid.resolution);
    if !(r > 0.0 && res > 0.0) {
        return None;
    }
    let n = (r / res).ceil() as i64;
    let mut offsets: Vec<(f64, f64, f64)> = (-n..=n)
        .flat_map(|i| (-n..=n).map(move |j| (i as f64 * res, j as f64 * res)))
        .map(|(dx, dy)| (dx.hypot(dy), dx, dy))
        .filter(|&(d, _, _)| d > 0.0 && d <= r + 1e-9)
        .collect();
    offsets.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.total_cmp(&b.2)));
    offsets.into_iter().map(|(_, dx, dy)| [goal[0] + dx, goal[1] + dy, goal[2]]).find(|&p| map.pose_clear(p, cfg))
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
mod tests {
    use super::*;
    use crate::test_support::{self, *};
    use snow_common::GridSpec;
    use rand::{Rng, SeedableRng};


    #[test]
    fn the_same_request_plans_the_same_path_and_another_seed_another() {
        let _serial = test_support::one_planner_at_a_time();
        let (g, d) = road_map();
        let map = Costmap { grid: g, data: &d };
        let cfg = cfg();
        let (start, goal) = road_ends();
        // 1 s plans: the count, not the time cap (3 s), ends them on a busy machine too
        let a = plan(&map, start, goal, 1.0, &cfg).unwrap();
        assert!(a.exact);
        assert_eq!(a.iterations, TEST_ITERATIONS_1S.round() as u64, "the count decided, not the time");
        let b = plan(&map, start, goal, 1.0, &cfg).unwrap();
        assert_eq!(a.poses, b.poses, "the same request, the same path");
        let c = plan(&map, start, goal, 1.0, &PlannerConfig { seed: 2, ..cfg.clone() }).unwrap();
        assert_ne!(a.poses, c.poses, "another seed, another path");
        // a cell on the road between start and goal costing a little more: another path (the
        // map is part of the plan's seed)
        let mut d2 = d.clone();
        let k = (0..g.len()).find(|&k| d[k] == 1 && g.center_of(k).0 > 30.0).unwrap();
        d2[k] = 2;
        let e = plan(&Costmap { grid: g, data: &d2 }, start, goal, 1.0, &cfg).unwrap();
        assert_ne!(a.poses, e.poses);
    }

    #[test]
    fn reeds_shepp_segments_agree_with_ompl_distance() {
        let _serial = test_support::one_planner_at_a_time();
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

    /// Three plans with three seeds, since the result depends on the random draws. A straight
    /// line from start to goal is 24 % on the road.
    #[test]
    fn plans_are_clear_within_the_turning_radius_and_keep_to_the_road() {
        let _serial = test_support::one_planner_at_a_time();
        let (g, d) = road_map();
        let map = Costmap { grid: g, data: &d };
        let cfg = test_support::cfg();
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
        let cfg = test_support::cfg();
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
        let _serial = test_support::one_planner_at_a_time();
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
        let cfg = test_support::cfg();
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
    /// round at the start and backed up for 90 m (a full-course first plan).
    /// Each state of a path is now faced the way that costs least (`orient_states` in the shim).
    #[test]
    fn a_long_road_is_driven_forwards_not_backing_up() {
        let _serial = test_support::one_planner_at_a_time();
        // 160 x 30 m at 0.1 m (as the mapper's): a gently curving road (cost 1, 5 m wide) through powder (40)
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.1, width: 1600, height: 300 };
        let yc = |x: f64| 15.0 + 6.0 * (x / 160.0 * std::f64::consts::PI * 2.0).sin();
        let d: Vec<i8> = (0..g.len()).map(|k| { let (x, y) = g.center_of(k); if (y - yc(x)).abs() < 2.5 { 1 } else { 40 } }).collect();
        let map = Costmap { grid: g, data: &d };
        let cfg = test_support::cfg();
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
        let _serial = test_support::one_planner_at_a_time();
        let (g, mut d) = road_map();
        let cfg = test_support::cfg();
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
        let mut d = test_support::straight_road(&g);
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
        let cfg = test_support::cfg();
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
        let _serial = test_support::one_planner_at_a_time();
        let cfg = test_support::cfg();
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
        let _serial = test_support::one_planner_at_a_time();
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 240, height: 80 };
        let road = test_support::straight_road(&g);
        let map = Costmap { grid: g, data: &road };
        let (start, goal) = ([3.0, 10.0, 0.0], [57.0, 10.0, 0.0]);
        let cfg = test_support::cfg();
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
        let _serial = test_support::one_planner_at_a_time();
        // the UGV 1.1 m short of its goal (truth; tracked, what the planner
        // starts from, to 0.25 m), the cells within 1.6 m of it unknown (the disc the mapper
        // leaves out round the tracked UGV), the road clear beyond. 1.3 m here: the start's
        // cleared footprint reaches the goal's middle circle at 1.1 m
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 240, height: 80 };
        let mut road = test_support::straight_road(&g);
        let blind = |d: &mut [i8], at: [f64; 2]| {
            for (ix, iy) in g.disc(at[0], at[1], 1.6) {
                d[g.flat(ix, iy)] = -1;
            }
        };
        blind(&mut road, [30.0, 10.0]);
        let map = Costmap { grid: g, data: &road };
        let (start, goal) = ([30.0, 10.0, 0.0], [31.3, 10.0, 0.0]);
        let off = PlannerConfig { near_goal_unknown_m: 0.0, ..test_support::cfg() };
        let e = plan(&map, start, goal, 1.0, &off).unwrap_err();
        assert!(e.contains("goal") && e.contains("not clear"), "{e}");
        let cfg = test_support::cfg();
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
        let mut far = test_support::straight_road(&g);
        blind(&mut far, [10.0, 10.0]);
        blind(&mut far, [31.0, 10.0]);
        let e = plan(&Costmap { grid: g, data: &far }, [10.0, 10.0, 0.0], goal, 1.0, &cfg).unwrap_err();
        assert!(e.contains("goal") && e.contains("not clear"), "{e}");
    }

    #[test]
    fn a_gap_too_narrow_for_the_clearance_is_driven_through() {
        let _serial = test_support::one_planner_at_a_time();
        let cfg = test_support::cfg();
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 240, height: 80 };
        // a wall across the map at x 29-31, open 2.1 m about y = 10: inscribed but for the two
        // rows of cells about the centre line (within the clearance, dear)
        let mut d = test_support::straight_road(&g);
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
        let _serial = test_support::one_planner_at_a_time();
        let (g, d) = road_map();
        let map = Costmap { grid: g, data: &d };
        let cfg = test_support::cfg();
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
