use super::*;
use super::rise::*;
fn cam() -> PinholeCamera {
    PinholeCamera::from_hfov(320, 240, 70.0)
}
fn small() -> MapperConfig {
    MapperConfig { grid_half_m: 30.0, ..Default::default() }
}
#[test]
fn flat_ground_with_a_road_and_a_drift() {
    let mut m = Mapper::new(small()).unwrap();
    let pose = nadir_camera(0.0, 0.0, 25.0);
    let depth = synthetic_depth(&cam(), 25.0, Some((5.0, 4.0, 2.5, 0.8)), &pose);
    // road: the band |y| < 2 m; the mask is taken from where each pixel lands
    let mut mask = MonoImage::new(320, 240);
    for v in 0..240u32 {
        for u in 0..320u32 {
            let p = pose * cam().back_project(u as f64 + 0.5, v as f64 + 0.5, depth.data[(v * 320 + u) as usize] as f64);
            mask.data[(v * 320 + u) as usize] = if p.y.abs() < 2.0 { 255 } else { 0 };
        }
    }
    for i in 0..3 {
        let st = m.integrate(&depth, Some(&mask), &cam(), &pose, i as f64 * 0.1, &[]).unwrap();
        assert_eq!(st.rays, 160 * 120);
        assert_eq!(st.dropped, 0);
    }
    let changed = m.update_products();
    assert!(!changed.is_empty());
    fn at(m: &Mapper, x: f64, y: f64) -> i8 {
        m.semantic[m.grid.index(x, y).unwrap()]
    }
    fn costat(m: &Mapper, x: f64, y: f64) -> i8 {
        m.cost[m.grid.index(x, y).unwrap()]
    }
    assert_eq!(at(&m, -6.0, 0.3), semantic::ROAD);
    assert_eq!(at(&m, -6.0, 6.0), semantic::GROUND);
    assert_eq!(at(&m, 5.0, 4.0), semantic::DRIFT);
    assert_eq!(at(&m, 0.0, 25.0), semantic::UNEXPLORED, "outside the view");
    assert_eq!(costat(&m, -6.0, 0.3), 1);
    assert_eq!(costat(&m, -6.0, 8.0), 40);
    assert_eq!(costat(&m, 5.0, 4.0), cost::LETHAL);
    assert_eq!(costat(&m, 5.0, 4.0 - 2.5 - 0.4), cost::INSCRIBED, "inflated by the UGV's radius");
    assert_eq!(costat(&m, 0.0, 25.0), cost::UNKNOWN);
    let g = m.ground_at(-6.0, 6.0).unwrap();
    assert!(g.abs() < 0.05, "flat ground at 0, got {g}");
    // voxels: the ground voxel is labelled, the drift top too, air is not occupied
    assert_eq!(m.voxel_label([-6.0, 0.3, 0.05]), Some(semantic::ROAD));
    assert_eq!(m.voxel_label([5.0, 4.0, 0.85]), Some(semantic::DRIFT));
    assert_eq!(m.tree.occupied([-6.0, 0.3, 0.8]), Some(false), "free space ray-cast above the ground");
    // nothing new: no change
    assert!(m.update_products().is_empty());
    // the drift grows into an obstacle-high mound: only cells there change
    let depth2 = synthetic_depth(&cam(), 25.0, Some((5.0, 4.0, 2.5, 2.0)), &pose);
    for i in 0..12 {
        m.integrate(&depth2, Some(&mask), &cam(), &pose, 1.0 + i as f64 * 0.1, &[]).unwrap();
    }
    let changed = m.update_products();
    assert_eq!(at(&m, 5.0, 4.0), semantic::OBSTACLE);
    assert!(changed.len() < 2000, "changes stay local: {}", changed.len());
    for &k in &changed {
        let (x, y) = m.grid.center_of(k as usize);
        assert!(((x - 5.0).powi(2) + (y - 4.0).powi(2)).sqrt() < 2.5 + 1.9, "change at ({x}, {y})");
    }
}
#[test]
fn snow_rising_where_it_was_flat_is_lethal_before_it_is_high() {
    let pose = nadir_camera(0.0, 0.0, 25.0);
    let flat = synthetic_depth(&cam(), 25.0, None, &pose);
    // a low, wide drift forming (0.3 m, 3 m round), and a single 0.4 m lump one cell wide
    let (cx, cy) = m_cell_centre(-6.0, -3.0);
    let low = synthetic_depth(&cam(), 25.0, Some((5.0, 4.0, 3.0, 0.3)), &pose);
    let mut lump = low.clone();
    let lumpy = synthetic_depth(&cam(), 25.0, Some((cx, cy, 0.1, 0.4)), &pose);
    for (a, b) in lump.data.iter_mut().zip(&lumpy.data) {
        *a = a.min(*b);
    }
    // `dz`: the camera's height as the EKF has it drifts by this between the two looks
    let run = |rise: f64, dz: f64| {
        let mut m = Mapper::new(MapperConfig { cost: CostConfig { rise_lethal_m: rise, ..Default::default() }, ..small() }).unwrap();
        // the reference heights settle over a few grid updates
        for i in 0..5 {
            m.integrate(&flat, None, &cam(), &pose, i as f64 * 0.2, &[]).unwrap();
            m.update_products();
        }
        let later = nadir_camera(0.0, 0.0, 25.0 + dz);
        for i in 0..12 {
            m.integrate(&lump, None, &cam(), &later, 1.0 + i as f64 * 0.2, &[]).unwrap();
        }
        m.update_products();
        m
    };
    let at = |m: &Mapper, x: f64, y: f64| {
        let k = m.grid.index(x, y).unwrap();
        (m.semantic[k], m.cost[k])
    };
    for dz in [0.0, 0.3, -0.3] {
        let m = run(0.2, dz);
        assert_eq!(at(&m, 5.0, 4.0), (semantic::DRIFT, cost::LETHAL), "the forming drift (odom z off by {dz} m)");
        assert_eq!(at(&m, 5.0 + 1.5, 4.0).1, cost::LETHAL, "its flank, risen 0.2 m (odom z off by {dz} m)");
        let k = m.grid.index(cx, cy).unwrap();
        let w = m.grid.width;
        let rises: Vec<String> = [k - w - 1, k - w, k - w + 1, k - 1, k, k + 1, k + w - 1, k + w, k + w + 1].iter().map(|&i| format!("{:.2}/{:.2}", m.elevation[i] - m.ground[i], m.rise[i].reference)).collect();
        assert!(at(&m, cx, cy).1 < cost::INSCRIBED, "one stray cell is not a drift (odom z off by {dz} m): {:?} {rises:?}", at(&m, cx, cy));
        // the rise is measured against the ground model, so a camera height that wandered
        // lifts nothing (measured against the first elevation, every cell had risen)
        assert!(at(&m, -6.0, 8.0).1 < 50, "flat ground untouched (odom z off by {dz} m): {:?}", at(&m, -6.0, 8.0));
    }
    // without the rule, the same 0.3 m of snow is costly but passable
    let off = run(0.0, 0.0);
    let (_, c) = at(&off, 5.0, 4.0);
    assert!(c > 40 && c < cost::INSCRIBED, "by height alone: {c}");
}

#[test]
fn a_cell_lethal_by_its_height_stays_so_until_it_is_clearly_lower() {
    // a mound whose top stands at 0.5 m (lethal: 0.45), then 0.4 m (within the hysteresis,
    // 0.1 m, of lethal), then 0.25 m; the rise rule off (it would make the first rise lethal)
    let pose = nadir_camera(0.0, 0.0, 25.0);
    let run = |hyst: f64, heights: &[f64]| {
        let mut m = Mapper::new(MapperConfig { cost: CostConfig { rise_lethal_m: 0.0, lethal_hysteresis_m: hyst, ..Default::default() }, ..small() }).unwrap();
        let k = m.grid.index(5.0, 4.0).unwrap();
        let mut t = 0.0;
        let mut seen = Vec::new();
        for &h in heights {
            let d = synthetic_depth(&cam(), 25.0, Some((5.0, 4.0, 2.5, h)), &pose);
            for _ in 0..20 {
                m.integrate(&d, None, &cam(), &pose, t, &[]).unwrap();
                t += 0.2;
            }
            m.update_products();
            seen.push((m.cost[k], m.height_above_ground(k).unwrap()));
        }
        seen
    };
    let held = run(0.1, &[0.5, 0.4, 0.25]);
    assert_eq!(held[0].0, cost::LETHAL, "{held:?}");
    assert!((held[1].1 - 0.4).abs() < 0.04, "the top came down to 0.4 m: {held:?}");
    assert_eq!(held[1].0, cost::LETHAL, "0.4 m, within the hysteresis: still lethal {held:?}");
    assert!(held[2].0 > 40 && held[2].0 < cost::INSCRIBED, "0.25 m: free again, costly by its height {held:?}");
    // without it, 0.4 m is costly but passable; and 0.4 m that never was lethal is not
    let off = run(0.0, &[0.5, 0.4]);
    assert!(off[0].0 == cost::LETHAL && off[1].0 > 40 && off[1].0 < cost::INSCRIBED, "{off:?}");
    let never = run(0.1, &[0.4]);
    assert!(never[0].0 > 40 && never[0].0 < cost::INSCRIBED, "{never:?}");
    // forgetting the cell drops what it held
    let mut m = Mapper::new(MapperConfig { cost: CostConfig { rise_lethal_m: 0.0, ..Default::default() }, ..small() }).unwrap();
    let d = synthetic_depth(&cam(), 25.0, Some((5.0, 4.0, 2.5, 0.5)), &pose);
    for i in 0..20 {
        m.integrate(&d, None, &cam(), &pose, i as f64 * 0.2, &[]).unwrap();
    }
    m.update_products();
    let k = m.grid.index(5.0, 4.0).unwrap();
    assert!(m.lethal_held[k]);
    assert!(m.forget_raised(5.0, 4.0, 0.5) > 0);
    assert!(!m.lethal_held[k]);
}

#[test]
fn a_rise_is_lethal_for_a_while_and_only_under_the_camera() {
    // snow rises by 0.3 m at two places, one 6 m from the point under the camera, one 14 m
    // (beyond rise_range_m), and then stays: the near one is lethal by the rise at once,
    // and free again (costly by its height) once the reference has followed it and the
    // hold is over; the far one is never lethal
    let pose = nadir_camera(0.0, 0.0, 25.0);
    let flat = synthetic_depth(&cam(), 25.0, None, &pose);
    let near = synthetic_depth(&cam(), 25.0, Some((6.0, 0.0, 2.5, 0.3)), &pose);
    let far = synthetic_depth(&cam(), 25.0, Some((0.0, 14.0, 2.5, 0.3)), &pose);
    let mut risen = near.clone();
    for (a, b) in risen.data.iter_mut().zip(&far.data) {
        *a = a.min(*b);
    }
    let mut m = Mapper::new(small()).unwrap();
    let (near_k, far_k) = (m.grid.index(6.0, 0.0).unwrap(), m.grid.index(0.0, 14.0).unwrap());
    let mut t = 0.0;
    let mut run = |m: &mut Mapper, d: &DepthImage, secs: f64| {
        let (mut near_lethal, mut far_lethal) = (Vec::new(), false);
        let end = t + secs;
        while t < end - 1e-9 {
            m.integrate(d, None, &cam(), &pose, t, &[]).unwrap();
            t += 0.2;
            if (t * 5.0).round() as i64 % 2 == 0 {
                m.update_products();
                near_lethal.push(m.cost[near_k] == cost::LETHAL);
                far_lethal |= m.cost[far_k] == cost::LETHAL;
            }
        }
        (near_lethal, far_lethal)
    };
    let (before, _) = run(&mut m, &flat, 4.0);
    assert!(before.iter().all(|&l| !l), "flat: nothing lethal");
    let (after, far_lethal) = run(&mut m, &risen, 20.0);
    assert!(after[..3].iter().any(|&l| l), "the near rise is lethal within 1.2 s: {after:?}");
    assert!(!far_lethal, "the rise 14 m from under the camera is not judged");
    let freed = after.iter().rposition(|&l| l).unwrap() + 1;
    assert!(freed < after.len() - 5, "the near cell is freed again: {after:?}");
    let hold = (m.cfg.cost.rise_hold_s / 0.4) as usize;
    assert!(freed > hold, "...but not before the hold is over: {after:?}");
    let c = m.cost[near_k];
    assert!(c > 40 && c < cost::INSCRIBED, "then 0.3 m of snow is costly by its height: {c}");
}

#[test]
fn snow_rising_less_than_lethal_is_marked_rising_for_a_while_its_cost_unchanged() {
    // 0.15 m of snow rises 6 m from under the camera and stays (the mapped height lags, and
    // the rise over the reference stays between rise_caution_m 0.07 and rise_lethal_m 0.15):
    // the cell is RISING at once, and ground again once the reference has followed it and
    // the hold is over; it costs what it would with the caution off, where it is never RISING
    let pose = nadir_camera(0.0, 0.0, 25.0);
    let flat = synthetic_depth(&cam(), 25.0, None, &pose);
    let risen = synthetic_depth(&cam(), 25.0, Some((6.0, 0.0, 2.5, 0.15)), &pose);
    let run = |caution: f64| {
        let mut m = Mapper::new(MapperConfig { cost: CostConfig { rise_caution_m: caution, ..Default::default() }, ..small() }).unwrap();
        let k = m.grid.index(6.0, 0.0).unwrap();
        let mut seen = Vec::new();
        for i in 0..60 {
            let t = i as f64 * 0.2;
            m.integrate(if t < 4.0 { &flat } else { &risen }, None, &cam(), &pose, t, &[]).unwrap();
            if i % 2 == 1 {
                m.update_products();
                seen.push((t, m.semantic[k], m.cost[k]));
            }
        }
        seen
    };
    let on = run(0.07);
    assert!(on.iter().filter(|s| s.0 < 4.0).all(|s| s.1 == semantic::GROUND), "flat: ground {on:?}");
    let first = on.iter().position(|s| s.1 == semantic::RISING).expect("the rise marked rising");
    assert!(on[first].0 < 4.0 + 1.5, "within 1.5 s of the rise: {on:?}");
    let last = on.iter().rposition(|s| s.1 == semantic::RISING).unwrap();
    assert!(last + 5 < on.len() && on[on.len() - 1].1 == semantic::GROUND, "ground again: {on:?}");
    assert!(on[last].0 - on[first].0 >= m_hold() - 0.5, "held for rise_hold_s: {on:?}");
    let off = run(0.0);
    assert!(off.iter().all(|s| s.1 == semantic::GROUND), "caution off: {off:?}");
    assert!(on.iter().zip(&off).all(|(a, b)| a.2 == b.2), "the costs are the same: {on:?} {off:?}");
    assert!(on.iter().all(|s| s.2 < cost::INSCRIBED), "not lethal: {on:?}");
    fn m_hold() -> f64 {
        CostConfig::default().rise_hold_s
    }
}

#[test]
fn the_rise_rule_does_not_judge_the_cells_round_the_tracked_ugv() {
    // the UGV comes into view 3 m from under the camera; the disc kept out of the returns
    // (its track, 1.6 m) misses the edge of its body (here a 0.3 m high disc of 2.2 m): the
    // ring it leaves has risen 0.3 m, below the lethal height, and is not a drift forming
    let pose = nadir_camera(0.0, 0.0, 25.0);
    let flat = synthetic_depth(&cam(), 25.0, None, &pose);
    let body = synthetic_depth(&cam(), 25.0, Some((3.0, 0.0, 2.2, 0.3)), &pose);
    let mut m = Mapper::new(small()).unwrap();
    let disc = [(3.0, 0.0, 1.6)];
    for i in 0..20 {
        m.integrate(&flat, None, &cam(), &pose, i as f64 * 0.2, &disc).unwrap();
        if i % 2 == 1 {
            m.update_products();
        }
    }
    let mut lethal = 0;
    for i in 20..40 {
        m.integrate(&body, None, &cam(), &pose, i as f64 * 0.2, &disc).unwrap();
        if i % 2 == 1 {
            m.update_products();
            lethal = lethal.max(m.cost.iter().filter(|&&c| c == cost::LETHAL).count());
        }
    }
    let k = m.grid.index(3.0 - 1.9, 0.0).unwrap();
    assert!(m.height_above_ground(k).unwrap() > 0.2, "the ring is mapped, risen: {:?}", m.height_above_ground(k));
    assert_eq!(lethal, 0, "no cell round the UGV is lethal");
}

#[test]
fn a_crest_rising_makes_the_snow_round_it_lethal_but_not_next_to_the_ugv() {
    // a forming drift's crest (0.3 m high, 0.8 m round, at (5, 0): under the lethal height)
    // rises where the road was flat: the rise rule marks the crest, the zone 2 m round it
    // (the semantic grid as it was); with the UGV tracked 3.8 m from the crest's centre the
    // zone stops 1.6 m short of it; with the zone off, too few risen cells for it, or off
    // the road, only the crest is lethal
    let pose = nadir_camera(0.0, 0.0, 25.0);
    let flat = synthetic_depth(&cam(), 25.0, None, &pose);
    let crest = synthetic_depth(&cam(), 25.0, Some((5.0, 0.0, 0.8, 0.3)), &pose);
    // all road (the zone grows round risen road cells only), or none
    let mut road = MonoImage::new(320, 240);
    road.data.iter_mut().for_each(|v| *v = 255);
    let none = MonoImage::new(320, 240);
    let run_on = |mask: &MonoImage, zone: f64, cells: u32, ugv: &[Exclusion]| {
        let cost = CostConfig { rise_zone_m: zone, rise_zone_cells: cells, ..Default::default() };
        let mut m = Mapper::new(MapperConfig { cost, ..small() }).unwrap();
        for i in 0..30 {
            m.integrate(if i < 20 { &flat } else { &crest }, Some(mask), &cam(), &pose, i as f64 * 0.2, if i < 20 { &[] } else { ugv }).unwrap();
            if i % 2 == 1 {
                m.update_products();
            }
        }
        m
    };
    let run = |zone: f64, cells: u32, ugv: &[Exclusion]| run_on(&road, zone, cells, ugv);
    let at = |m: &Mapper, x: f64, y: f64| {
        let k = m.grid.index(x, y).unwrap();
        (m.semantic[k], m.cost[k])
    };
    let on = run(2.0, 6, &[]);
    assert_eq!(at(&on, 5.0, 0.0).1, cost::LETHAL, "the crest has risen");
    for (x, y) in [(7.4, 0.0), (5.0, 2.5), (5.0, -2.5), (3.3, 1.0)] {
        let (s, c) = at(&on, x, y);
        assert_eq!(c, cost::LETHAL, "({x}, {y}) is in the zone");
        assert!(s != semantic::DRIFT && s != semantic::OBSTACLE, "({x}, {y}) keeps its class: {s}");
    }
    assert!(at(&on, 9.4, 0.0).1 < cost::INSCRIBED, "4.4 m from the crest's centre: {:?}", at(&on, 9.4, 0.0));
    for (mask, zone, cells) in [(&road, 0.0, 6), (&road, 2.0, 10_000), (&none, 2.0, 6)] {
        let off = run_on(mask, zone, cells, &[]);
        let road = mask.data[0] > 0;
        assert_eq!(at(&off, 5.0, 0.0).1, cost::LETHAL, "the crest (zone {zone} m, {cells} cells, road {road})");
        assert!(at(&off, 7.4, 0.0).1 < cost::INSCRIBED, "no zone ({zone} m, {cells} cells, road {road}): {:?}", at(&off, 7.4, 0.0));
    }
    let ugv = [(5.0, -3.8, 1.6)];
    let near = run(2.0, 6, &ugv);
    assert_eq!(at(&near, 5.0, 2.5).1, cost::LETHAL, "the zone away from the UGV");
    assert!(at(&near, 5.0, -2.5).1 < cost::LETHAL, "1.3 m from the UGV: not in the zone ({:?})", at(&near, 5.0, -2.5));
    let lethal_by_ugv = (0..near.grid.len()).filter(|&k| {
        let (x, y) = near.grid.center_of(k);
        (x - 5.0).hypot(y + 3.8) < RISE_ZONE_UGV_M - 0.05 && near.cost[k] == cost::LETHAL
    });
    assert_eq!(lethal_by_ugv.count(), 0, "nothing lethal within 1.6 m of the UGV");
}

/// Two flat-topped mounds (x, y, radius, height) under a nadir camera at 25 m, six frames
/// mapped and the grids updated.
fn two_mounds_mapped(a: (f64, f64, f64, f64), b: (f64, f64, f64, f64)) -> Mapper {
    let pose = nadir_camera(0.0, 0.0, 25.0);
    let mut both = synthetic_depth(&cam(), 25.0, Some(a), &pose);
    let other = synthetic_depth(&cam(), 25.0, Some(b), &pose);
    for (p, q) in both.data.iter_mut().zip(&other.data) {
        *p = p.min(*q);
    }
    let mut m = Mapper::new(small()).unwrap();
    for i in 0..6 {
        m.integrate(&both, None, &cam(), &pose, i as f64 * 0.2, &[]).unwrap();
    }
    m.update_products();
    m
}

#[test]
fn forgetting_round_the_ugv_drops_its_raised_cells_and_keeps_flat_ground_and_what_is_beyond() {
    // a 1 m high body of 0.8 m radius at (3, 0), mapped untracked, then forgotten within
    // 1.6 m of where it stands: its cells go back to never seen (no lethal ring, no
    // inflation from it), the flat ground round it within the disc stays known, and a second
    // body 5 m further on, outside the disc, stays lethal
    let mut m = two_mounds_mapped((3.0, 0.0, 0.8, 1.0), (8.0, 0.0, 0.8, 1.0));
    let at = |m: &Mapper, x: f64, y: f64| m.cost[m.grid.index(x, y).unwrap()];
    assert_eq!(at(&m, 3.0, 0.0), cost::LETHAL, "the body is mapped");
    assert_eq!(at(&m, 3.0, 1.3), cost::INSCRIBED, "and inflated round it");
    let lethal_near = |m: &Mapper| (0..m.grid.len()).filter(|&k| { let (x, y) = m.grid.center_of(k); (x - 3.0).hypot(y) < 2.4 && m.cost[k] >= cost::INSCRIBED }).count();
    assert!(lethal_near(&m) > 50);
    let n = m.forget_raised(3.0, 0.0, 1.6);
    assert!(n >= 20 && n <= 45, "the body's cells (0.8 m radius at 0.25 m: ~32): {n}");
    m.update_products();
    assert_eq!(at(&m, 3.0, 0.0), cost::UNKNOWN, "under the UGV: not seen");
    assert_eq!(lethal_near(&m), 0, "no ring round it");
    let k = m.grid.index(3.0, 1.4).unwrap();
    assert!(m.hits[k] >= m.cfg.min_hits && m.cost[k] >= 0 && m.cost[k] < cost::INSCRIBED, "flat ground in the disc stays known: {}", m.cost[k]);
    assert_eq!(at(&m, 8.0, 0.0), cost::LETHAL, "beyond the disc nothing is forgotten");
    assert_eq!(m.forget_raised(3.0, 0.0, 1.6), 0, "nothing raised is left to forget");
    assert_eq!(m.forget_raised(f64::NAN, 0.0, 1.6), 0);
}

#[test]
fn forgetting_under_a_height_keeps_what_is_taller() {
    // a 1 m body at (3, 0) and a 2.5 m tree at (-3, 0), both mapped: forgetting up to the
    // obstacle height round each drops the body and keeps the tree, its edge (whose mapped
    // heights are the mean of ground and crown) too
    let mut m = two_mounds_mapped((3.0, 0.0, 0.8, 1.0), (-3.0, 0.0, 0.8, 2.5));
    let at = |m: &Mapper, x: f64, y: f64| m.cost[m.grid.index(x, y).unwrap()];
    let top = m.cfg.obstacle_height_m;
    assert_eq!((at(&m, 3.0, 0.0), at(&m, -3.0, 0.0)), (cost::LETHAL, cost::LETHAL));
    assert!(m.forget_raised_under(3.0, 0.0, 1.3, top) >= 20);
    assert_eq!(m.forget_raised_under(-3.0, 0.0, 1.3, top), 0, "the tree and its edge stay");
    m.update_products();
    assert_eq!(at(&m, 3.0, 0.0), cost::UNKNOWN);
    assert_eq!(at(&m, -3.0, 0.0), cost::LETHAL);
    let k = m.grid.index(3.0, 1.2).unwrap();
    assert!(m.hits[k] >= m.cfg.min_hits && m.cost[k] < cost::INSCRIBED, "flat ground round the body stays known: {}", m.cost[k]);
}

#[test]
fn the_rise_rule_leaves_noisy_flat_ground_alone() {
    // 60 frames of flat ground, each with its own error as a pose error gives (an offset and a
    // tilt, 5 cm each at the image's edges) and 2 cm per pixel, the grids updated every other
    // one: no cell may rise by the default rule's 0.15 m (the offset and the tilt move the
    // cells and the fitted ground together; the rest is averaged in the cell and its
    // reference)
    let pose = nadir_camera(0.0, 0.0, 25.0);
    let flat = synthetic_depth(&cam(), 25.0, None, &pose);
    let mut m = Mapper::new(small()).unwrap();
    assert_eq!(m.cfg.cost.rise_lethal_m, 0.15);
    let mut seed = 12345u64;
    let mut noise = || {
        // a sum of four uniforms, scaled to about 5 cm standard deviation
        (0..4).map(|_| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 33) as f32 / (1u64 << 31) as f32 - 0.5
        }).sum::<f32>() * 0.087
    };
    let mut lethal_max = 0;
    for i in 0..60 {
        let mut d = flat.clone();
        let (a0, ax, ay) = (noise(), noise(), noise());
        let (dw, w, h) = (d.width as usize, d.width as f32, d.height as f32);
        for (j, v) in d.data.iter_mut().enumerate() {
            let (u, vv) = ((j % dw) as f32 / w - 0.5, (j / dw) as f32 / h - 0.5);
            *v += a0 + 2.0 * (ax * u + ay * vv) + 0.4 * noise();
        }
        m.integrate(&d, None, &cam(), &pose, i as f64 * 0.2, &[]).unwrap();
        if i % 2 == 1 {
            m.update_products();
            lethal_max = lethal_max.max(m.cost.iter().filter(|&&c| c == cost::LETHAL).count());
        }
    }
    assert!(m.rise.iter().filter(|c| c.samples >= RISE_SAMPLES).count() > 5000, "references settled");
    assert_eq!(lethal_max, 0, "no lethal cell on flat ground");
}

fn m_cell_centre(x: f64, y: f64) -> (f64, f64) {
    let g = GridSpec::square(small().grid_half_m, small().grid_resolution);
    g.center_of(g.index(x, y).unwrap())
}

#[test]
fn bad_frames_are_refused_and_near_returns_dropped() {
    let mut m = Mapper::new(small()).unwrap();
    let pose = nadir_camera(0.0, 0.0, 25.0);
    let mut depth = synthetic_depth(&cam(), 25.0, None, &pose);
    let short = DepthImage { data: vec![1.0; 10], ..depth.clone() };
    assert!(m.integrate(&short, None, &cam(), &pose, 0.0, &[]).is_err());
    let mask = MonoImage::new(100, 100);
    assert!(m.integrate(&depth, Some(&mask), &cam(), &pose, 0.0, &[]).is_err());
    assert!(m.integrate(&depth, None, &PinholeCamera::from_hfov(64, 48, 70.0), &pose, 0.0, &[]).is_err());
    assert!(m.integrate(&depth, None, &cam(), &pose, f64::NAN, &[]).is_err());
    assert_eq!(m.frames, 0);
    // NaN, inf, 0 and flake returns near the lens are dropped
    depth.data[0] = f32::NAN;
    depth.data[322] = f32::INFINITY;
    depth.data[644] = 0.0;
    for k in 2000..2600 {
        depth.data[k] = 2.0;
    }
    let st = m.integrate(&depth, None, &cam(), &pose, 0.0, &[]).unwrap();
    assert!(st.dropped >= 150, "dropped {}", st.dropped);
    assert!(m.tree.occupied([0.0, 0.0, 23.0]) != Some(true));
    // the UGV's disc is left out
    let st2 = m.integrate(&depth, None, &cam(), &pose, 0.1, &[(0.0, 0.0, 1.5)]).unwrap();
    assert!(st2.dropped > st.dropped + 100);
}
#[test]
fn inflation_as_costmap_2d() {
    let (w, h) = (21, 21);
    let mut base = vec![1i8; w * h];
    base[10 * w + 10] = cost::LETHAL;
    base[0] = cost::UNKNOWN;
    let c = CostConfig::default();
    let out = inflate(&base, w, h, &c, 0.25);
    assert_eq!(out[10 * w + 10], 100);
    assert_eq!(out[10 * w + 13], 99); // 0.75 m < inscribed 0.8
    let d = 5.0 * 0.25;
    let expect = (98.0 * (-3.0f64 * (d - 0.8)).exp()).round() as i8;
    assert_eq!(out[10 * w + 15], expect);
    assert_eq!(out[10 * w + 20], 1, "beyond the inflation radius (1.8 m)");
    assert_eq!(out[0], cost::UNKNOWN);
}

/// A camera whose lens distorts (plumb_bob, of the order of a RealSense colour camera's at its
/// corners), a road 9-12 m to the side of the UAV, near the image's edge: the mapper that takes
/// the distortion from camera_info puts the road where it is; one that ignores it (K only)
/// moves it by more than a grid cell.
#[test]
fn ignoring_the_lens_distortion_moves_the_mapped_road_by_more_than_a_cell() {
    let lens = cam().with_distortion([-0.12, 0.04, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
    let pose = nadir_camera(0.0, 0.0, 25.0);
    let depth = synthetic_depth(&lens, 25.0, None, &pose);
    let (y0, y1) = (9.0, 12.0);
    let mut mask = MonoImage::new(320, 240);
    for v in 0..240u32 {
        for u in 0..320u32 {
            let p = pose * lens.back_project(u as f64 + 0.5, v as f64 + 0.5, depth.data[(v * 320 + u) as usize] as f64);
            mask.data[(v * 320 + u) as usize] = if (y0..y1).contains(&p.y) { 255 } else { 0 };
        }
    }
    // where the mapped road's edges are, across x = -12..12 m: the first and last road cell of
    // each column (their centres), against the truth's band, five frames integrated
    let road_centre_error = |c: &PinholeCamera| {
        let mut m = Mapper::new(small()).unwrap();
        for k in 0..5 {
            m.integrate(&depth, Some(&mask), c, &pose, k as f64 * 0.2, &[]).unwrap();
        }
        m.update_products();
        let res = m.grid.resolution;
        let mut worst = 0.0f64;
        for i in 0..=96 {
            let x = -12.0 + 0.25 * i as f64;
            let ys: Vec<f64> = (0..80).map(|j| 2.0 + res * (j as f64 + 0.5)).filter(|&y| m.semantic[m.grid.index(x, y).unwrap()] == semantic::ROAD).collect();
            assert!(!ys.is_empty(), "no road mapped at x = {x}");
            let (lo, hi) = (ys[0] - res / 2.0, ys[ys.len() - 1] + res / 2.0);
            worst = worst.max((lo - y0).abs()).max((hi - y1).abs());
        }
        worst
    };
    let cell = small().grid_resolution;
    let honoured = road_centre_error(&lens);
    let ignored = road_centre_error(&PinholeCamera { distortion: [0.0; 8], ..lens });
    assert!(honoured <= cell, "with the distortion the road's edges are {honoured:.3} m off");
    assert!(ignored > cell, "ignoring it the road's edges move only {ignored:.3} m");
    eprintln!("road edges off by {honoured:.3} m with the distortion, {ignored:.3} m without");
}
