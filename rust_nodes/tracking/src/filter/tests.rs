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
