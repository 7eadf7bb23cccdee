//! The re-planning rules' tests: plans on the test road with blocks, drifts and cusps.
use crate::test_support;
use snow_common::GridSpec;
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
    let _serial = test_support::one_planner_at_a_time();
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
    let _serial = test_support::one_planner_at_a_time();
    let (g, mut d) = test_support::road_map();
    let (start, goal) = test_support::road_ends();
    // the logic under test, not the speed: time enough for the re-plan on this small map;
    // the whole way re-planned (repairs have their own test)
    let mut p = Planner::new(PlannerConfig { replanning_time_s: 1.0, repair_beyond_m: 0.0, ..test_support::cfg() });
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
    let changed = test_support::lethal_disc(&g, &mut d, p.path[p.path.len() * 2 / 3], 1.5);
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
    let _serial = test_support::one_planner_at_a_time();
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
    let cfg = PlannerConfig { planning_time_s: 0.5, retry_time_max_s: 0.5, road_sample_bias: 0.0, ..test_support::cfg() };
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
    let _serial = test_support::one_planner_at_a_time();
    let (g, mut d) = test_support::road_map();
    let (start, goal) = test_support::road_ends();
    // without the clearance, as when the test was made: its 0.3 s plans beside lethal cells
    // with no inflation failed now and then with it (the logic under test is the block's)
    let cfg = PlannerConfig { planning_time_s: 0.3, retry_time_max_s: 0.3, plan_clearance_m: 0.0, ..test_support::cfg() };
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
    let more = test_support::lethal_disc(&g, &mut d, old[near + 7], 0.3);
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
    let _serial = test_support::one_planner_at_a_time();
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
    let mut p = Planner::new(PlannerConfig { planning_time_s: 3.0, ..test_support::cfg() });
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
    let changed = test_support::lethal_disc(&g, &mut d, mid, 1.0);
    let map = Costmap { grid: g, data: &d };
    assert!(p.first_blocked_ahead(&map).is_some());
    assert_eq!(p.on_map_change(&map, &changed, ugv).map(|o| o.trigger), Some(Trigger::Blocked));
}

/// A lethal disc (a drift) of radius r round `at`: the cells changed.

#[test]
fn a_block_forming_close_ahead_is_backed_away_from_not_driven_at() {
    // a drift forming on the road 4 m ahead of the UGV at 1.4 m/s (docs/planning.md,
    // "Defaults", retreat_within_m); the re-plans from its stop pose, and from its pose once it stood, began
    // with Reeds-Shepp turns 0.9-2.2 m forward into it
    let _serial = test_support::one_planner_at_a_time();
    let (g, d0) = test_support::road_map();
    let (start, goal) = test_support::road_ends();
    // without the clearance (the logic under test is the retreat's; with it the re-plans
    // passed beside the drift now and then instead of backing away, in a whole crate's run)
    let quick = PlannerConfig { planning_time_s: 2.0, replanning_time_s: 2.0, plan_clearance_m: 0.0, ..test_support::cfg() };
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
    let changed = test_support::lethal_disc(&g, &mut d, centre, 1.0);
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
    let _serial = test_support::one_planner_at_a_time();
    let (g, mut d) = test_support::road_map();
    let (start, goal) = test_support::road_ends();
    // the whole way re-planned (a block this far ahead is repaired: its own test)
    let quick = PlannerConfig { planning_time_s: 1.0, replanning_time_s: 1.0, repair_beyond_m: 0.0, ..test_support::cfg() };
    let mut p = Planner::new(quick.clone());
    assert!(p.set_goal(&Costmap { grid: g, data: &d }, start, goal).result.unwrap().exact);
    let old = p.path.clone();
    drive_to(&mut p, &old, old.len() / 3);
    let at = p.progress;
    assert!(at > 0);
    let changed = test_support::lethal_disc(&g, &mut d, old[old.len() * 2 / 3], 1.5);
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
        // the block on this plan's own path (RRT*'s path may pass the first one's block by)
        let mut dq = clear.clone();
        let changed = test_support::lethal_disc(&g, &mut dq, path[path.len() * 2 / 3], 1.5);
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
    let _serial = test_support::one_planner_at_a_time();
    let (g, mut d) = test_support::road_map();
    let (start, goal) = test_support::road_ends();
    // the path found always taken (the rule that keeps the current one unless the new one is
    // cheaper has its own test): a 1 s RRT* along the whole road found one 2 % dearer now and then
    let mut p = Planner::new(PlannerConfig { planning_time_s: 1.0, replanning_time_s: 1.0, rising_keep_margin: -1.0, ..test_support::cfg() });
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
    let mut q = Planner::new(PlannerConfig { planning_time_s: 1.0, rising_replan_cost: 0, ..test_support::cfg() });
    let (_, plain) = test_support::road_map();
    // (a 1 s plan of this road finds no way now and then on a loaded machine; what is tested
    // here is the re-costing off: three tries)
    assert!((0..3).any(|_| q.set_goal(&Costmap { grid: g, data: &plain }, start, goal).result.unwrap().exact), "no way in three plans of 1 s");
    assert!(q.on_map_change(&map, &ch, start).is_none());
}

#[test]
fn a_block_far_ahead_is_planned_round_the_path_kept_before_and_after() {
    let _serial = test_support::one_planner_at_a_time();
    let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 240, height: 80 };
    let road = test_support::straight_road(&g);
    let (start, goal) = ([3.0, 10.0, 0.0], [57.0, 10.0, 0.0]);
    // the length bound loose here (what RRT* finds in 1 s round the drift below came back
    // 16.8-22.9 m for the 13.3 m stretch in five runs); it is checked at the end
    let cfg = PlannerConfig { replanning_time_s: 1.0, repair_beyond_m: 8.0, repair_max_ratio: 3.0, ..test_support::cfg() };
    let planner = |cfg: &PlannerConfig| {
        let mut p = Planner::new(cfg.clone());
        assert!(p.set_goal(&Costmap { grid: g, data: &road }, start, goal).result.unwrap().exact);
        p.track(start);
        p
    };
    // a drift across the road 30 m ahead (2 m round: any path on the 5 m road is blocked)
    let mut d = road.clone();
    let changed = test_support::lethal_disc(&g, &mut d, [33.0, 10.0, 0.0], 2.0);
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
    let changed2 = test_support::lethal_disc(&g, &mut d2, [47.0, 10.0, 0.0], 2.0);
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
    let changed = test_support::lethal_disc(&g, &mut near, [9.0, 10.0, 0.0], 2.0);
    let o = planner(&cfg).on_map_change(&Costmap { grid: g, data: &near }, &changed, start).expect("blocked: re-plan");
    assert!(o.repair.is_none() && o.result.unwrap().exact);
    let changed: Vec<u32> = (0..g.len() as u32).filter(|&k| d[k as usize] != road[k as usize]).collect();
    let o = planner(&PlannerConfig { repair_beyond_m: 0.0, ..cfg.clone() }).on_map_change(&map, &changed, start).expect("blocked: re-plan");
    assert!(o.repair.is_none() && o.result.unwrap().exact);
    // blocked up to the goal (on it): no pose to get back on the path at, the whole way
    let mut at_goal = road.clone();
    let changed = test_support::lethal_disc(&g, &mut at_goal, [57.0, 10.0, 0.0], 2.0);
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
    let _serial = test_support::one_planner_at_a_time();
    let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 240, height: 80 };
    let mut d = test_support::straight_road(&g);
    let (start, goal) = ([3.0, 10.0, 0.0], [57.0, 10.0, 0.0]);
    let line: Vec<Pose2> = (0..=216).map(|i| [3.0 + i as f64 * 0.25, 10.0, 0.0]).collect();
    let mut changed = Vec::new();
    let run = |margin: f64, d: &[i8], changed: &[u32]| {
        let mut p = Planner::new(PlannerConfig { replanning_time_s: 1.0, rising_keep_margin: margin, ..test_support::cfg() });
        p.goal = Some(goal);
        p.goal_planned = true;
        p.path = line.clone();
        p.note_planned_cost(&Costmap { grid: g, data: &test_support::straight_road(&g) });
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
    let cfg = test_support::cfg();
    let c = path_cost(&line, &map, &cfg);
    let span = cfg.circles_x_m.iter().cloned().fold(f64::MIN, f64::max) - cfg.circles_x_m.iter().cloned().fold(f64::MAX, f64::min);
    let want = 54.0 * 1.1 + (2.0 + span) * (9.0 - 1.1);
    assert!((c - want).abs() < 1.5, "{c} vs {want}");
    let back: Vec<Pose2> = line.iter().map(|q| [q[0], q[1], std::f64::consts::PI]).collect();
    assert!(path_cost(&back, &map, &cfg) > c * (cfg.reverse_factor - 0.1), "backing up costs reverse_factor times");
}

#[test]
fn at_the_goal_nothing_re_plans() {
    // snow rose round the goal as the UGV stood 0.17 m from it (docs/planning.md,
    // "Defaults", at_goal_m); the re-costing re-planned a 7.9 m manoeuvre and the UGV drove off the goal
    let _serial = test_support::one_planner_at_a_time();
    let (g, mut d) = test_support::road_map();
    let (start, goal) = test_support::road_ends();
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
    let cfg = PlannerConfig { planning_time_s: 1.0, replanning_time_s: 1.0, ..test_support::cfg() };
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
    let _serial = test_support::one_planner_at_a_time();
    let (g, d) = test_support::road_map();
    let (start, goal) = test_support::road_ends();
    // a wall across the whole map: no path
    let mut wall = d.clone();
    for k in 0..g.len() {
        if (g.center_of(k).0 - 20.0).abs() < 1.0 {
            wall[k] = LETHAL;
        }
    }
    let mut p = Planner::new(PlannerConfig { planning_time_s: 1.0, replanning_time_s: 0.05, ..test_support::cfg() });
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
    let mut p = Planner::new(PlannerConfig { planning_time_s: 0.1, retry_time_max_s: 0.35, ..test_support::cfg() });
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
    let _serial = test_support::one_planner_at_a_time();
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
    let cfg = PlannerConfig { replanning_time_s: 1.0, replan_latency_s: 2.0, ..test_support::cfg() };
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
    let mut p = Planner::new(test_support::cfg());
    p.goal = path.last().copied();
    p.path = path.to_vec();
    p.progress = 18;
    p.speed = 0.0;
    p.track(ugv);
    p
}

#[test]
fn a_cusp_reached_with_the_heading_off_is_reconnected_from_the_ugvs_pose() {
    let _serial = test_support::one_planner_at_a_time();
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
    let _serial = test_support::one_planner_at_a_time();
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

/// A goal with an obstacle the map found 1 m from it (one lethal cell, inflated): planned to
/// the nearest clear pose within goal_tolerance_m instead, and with the tolerance off not at all.
#[test]
fn a_goal_an_obstacle_came_too_near_is_planned_to_the_nearest_clear_pose_within_the_tolerance() {
    let _serial = test_support::one_planner_at_a_time();
    let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 240, height: 80 };
    let mut d = test_support::straight_road(&g);
    // one obstacle cell, inflated as the mapper inflates it (inscribed within 0.8 m)
    let rock = [41.0, 10.0];
    for k in 0..g.len() {
        let (x, y) = g.center_of(k);
        let r = (x - rock[0]).hypot(y - rock[1]);
        if r < 0.13 {
            d[k] = LETHAL;
        } else if r <= 0.8 {
            d[k] = INSCRIBED;
        }
    }
    let (start, goal) = ([10.0, 10.0, 0.0], [40.0, 10.0, 0.0]);
    let map = Costmap { grid: g, data: &d };
    let cfg = test_support::cfg();
    assert!(!map.pose_clear(goal, &cfg), "the goal's front circle is 0.55 m from the obstacle");
    let to = reachable_goal(&map, goal, &cfg).expect("a clear pose within 0.5 m");
    assert!(map.pose_clear(to, &cfg) && to[2] == goal[2]);
    let moved = (to[0] - goal[0]).hypot(to[1] - goal[1]);
    assert!(moved > 0.0 && moved <= cfg.goal_tolerance_m + 1e-9, "moved {moved}");
    let mut p = Planner::new(cfg.clone());
    let r = p.set_goal(&map, start, goal).result.expect("a path to the nearest clear pose");
    let end = *r.poses.last().unwrap();
    assert!((end[0] - goal[0]).hypot(end[1] - goal[1]) <= cfg.goal_tolerance_m + 0.05, "ends {end:?}, the goal {goal:?}");
    let mut off = Planner::new(PlannerConfig { goal_tolerance_m: 0.0, ..cfg });
    let e = off.set_goal(&map, start, goal).result.unwrap_err();
    assert!(e.contains("not clear"), "{e}");
    // an obstacle on the goal itself: nothing within the tolerance is clear
    let mut on = d.clone();
    test_support::lethal_disc(&g, &mut on, goal, 1.5);
    assert_eq!(reachable_goal(&Costmap { grid: g, data: &on }, goal, &test_support::cfg()), None);
}
