//! `snow_nav eval heading`: the tracked UGV heading of a recorded mission against the truth,
//! over time: /ugv/odometry (tracker_node) against /sim/ugv/odometry (the simulator's, for
//! evaluation only), by header stamp. Prints one line per --step seconds and the spans where the
//! tracked heading was turned round (more than 90 deg off), a failure short-course missions
//! have ended in (docs/tracking.md). With --replay it also runs the
//! track's filter again on the measurements tracker_node fed it (/ugv/tracker/fix) and the
//! commanded direction of travel it read off /ugv/local_trajectory, with the config given (a
//! changed filter tried on a recorded failure), and scores that heading too.
use anyhow::{Context, Result};
use serde_json::{json, Value};
use snow_common::frames::wrap_angle;
use snow_msgs::bag::read_messages;
use snow_msgs::grid::{path_poses, yaw_of};
use snow_msgs::msg::nav_msgs::{Odometry, Path as PathMsg};
use snow_msgs::msg::snow_nav_msgs::UgvFix;
use snow_track::filter::{Track, TrackConfig};
use snow_track::travel::commanded_travel;
use nalgebra::Vector2;
use crate::mission::nearest;
use std::path::Path;

pub struct HeadingOpts<'a> {
    pub bag: &'a Path,
    /// Sim seconds (header stamps).
    pub from: f64,
    pub to: f64,
    /// One printed line per this many seconds (0: none).
    pub step: f64,
    /// Also run the track's filter again, with this config, on the measurements tracker_node
    /// fed it (/ugv/tracker/fix), and score its heading the same way ("replay" in the answer).
    pub replay: Option<TrackConfig>,
}

/// (stamp s, [x, y, yaw, speed m/s]) of an odometry message with a valid orientation.
type Sample = (f64, [f64; 4]);

fn sample(od: &Odometry) -> Option<Sample> {
    let p = &od.pose.pose.position;
    let v = &od.twist.twist.linear;
    yaw_of(&od.pose.pose.orientation).map(|yaw| (od.header.stamp.seconds(), [p.x, p.y, yaw, v.x.hypot(v.y)]))
}

pub fn run(o: &HeadingOpts) -> Result<Value> {
    let msgs = read_messages(o.bag, Some(&["/ugv/odometry", "/sim/ugv/odometry", "/ugv/tracker/fix", "/ugv/local_trajectory"]))?;
    let (mut tracked, mut truth, mut fixes, mut trajectories) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for m in &msgs {
        if m.topic == "/ugv/tracker/fix" {
            fixes.push(m.decode::<UgvFix>()?);
            continue;
        }
        if m.topic == "/ugv/local_trajectory" {
            let p: PathMsg = m.decode()?;
            if let Ok(poses) = path_poses(&p) {
                trajectories.push((p.header.stamp.seconds(), poses));
            }
            continue;
        }
        let od: Odometry = m.decode()?;
        if let Some(s) = sample(&od) {
            if m.topic == "/ugv/odometry" { tracked.push(s) } else { truth.push(s) }
        }
    }
    anyhow::ensure!(!truth.is_empty(), "the bag has no /sim/ugv/odometry (record_sim records it)");
    truth.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut r = score(tracked, &truth, o, "tracked")?;
    if let Some(cfg) = o.replay {
        anyhow::ensure!(!fixes.is_empty(), "the bag has no /ugv/tracker/fix to replay (a mission bag records it; older bags may lack it)");
        trajectories.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (replayed, outcomes) = replay(&fixes, &trajectories, cfg);
        let mut rr = score(replayed, &truth, o, "replayed")?;
        rr["fixes"] = json!(fixes.len());
        rr["outcomes"] = json!(outcomes);
        r["replay"] = rr;
    }
    Ok(r)
}

/// The track's filter run again on the recorded measurements, in stamp order (a stamp before
/// the last starts a new track, as tracker_node does when time jumps back), each with the
/// commanded direction of travel tracker_node would have read off the trajectories (stamp s,
/// poses; in stamp order) at its defaults: the state after each measurement that has a
/// heading, and how many measurements had each answer.
fn replay(fixes: &[UgvFix], trajectories: &[(f64, Vec<[f64; 3]>)], cfg: TrackConfig) -> (Vec<Sample>, std::collections::BTreeMap<&'static str, usize>) {
    let defaults = snow_track_node::TrackerParams::default();
    let travel = |t: f64, at: Vector2<f64>| {
        let i = trajectories.partition_point(|(s, _)| *s <= t);
        let (s, poses) = trajectories.get(i.checked_sub(1)?)?;
        (t - s <= defaults.travel_max_age_s).then(|| commanded_travel(poses, at, defaults.travel_radius_m)).flatten()
    };
    let mut track = Track::new(cfg);
    let (mut out, mut outcomes, mut last) = (Vec::new(), std::collections::BTreeMap::new(), f64::NEG_INFINITY);
    for f in fixes {
        let t = f.header.stamp.seconds();
        if t < last {
            track = Track::new(cfg);
        }
        last = t;
        let axis = f.has_axis.then_some(f.axis);
        let front = f.has_front.then_some(f.front);
        let at = Vector2::new(f.position.x, f.position.y);
        track.set_travel(t, travel(t, at));
        let o = track.fix_full(t, at, axis, front, f.position_sigma);
        *outcomes.entry(o.name()).or_insert(0) += 1;
        if let Some(s) = track.state_at(t) {
            if let Some(yaw) = s.yaw {
                out.push((t, [s.position.x, s.position.y, yaw, s.velocity.norm()]));
            }
        }
    }
    (out, outcomes)
}

/// `tracked`'s heading against the truth's nearest (within 11 ms, as the mission report takes
/// it), between `o.from` and `o.to`: RMS, max and the spans turned round; a line per `o.step`.
fn score(mut tracked: Vec<Sample>, truth: &[Sample], o: &HeadingOpts, label: &str) -> Result<Value> {
    tracked.retain(|s| s.0 >= o.from && s.0 <= o.to);
    tracked.sort_by(|a, b| a.0.total_cmp(&b.0));
    tracked.first().with_context(|| format!("no {label} pose in that time"))?;
    tracked.retain(|s| nearest(truth, s.0, 0.011).is_some());
    tracked.first().with_context(|| format!("no /sim/ugv/odometry within 11 ms of a {label} pose"))?;
    let (mut sq, mut worst) = (0.0, 0.0f64);
    let mut errors = Vec::with_capacity(tracked.len());
    let mut next_print = o.from.max(tracked[0].0);
    for &(t, s) in &tracked {
        let g = nearest(truth, t, 0.011).expect("kept above");
        let e = wrap_angle(s[2] - g[2]).to_degrees();
        sq += e * e;
        worst = worst.max(e.abs());
        errors.push((t, e));
        if o.step > 0.0 && t >= next_print {
            println!("{:7.1} s  true ({:6.1}, {:6.1}) {:7.1} deg {:4.2} m/s   {label} ({:6.1}, {:6.1}) {:7.1} deg {:4.2} m/s   off {:7.1} deg", t, g[0], g[1], g[2].to_degrees(), g[3], s[0], s[1], s[2].to_degrees(), s[3], e);
            next_print += o.step;
        }
    }
    let spells = turned_round(&errors);
    Ok(json!({
        "bag": o.bag.display().to_string(), "samples": tracked.len(),
        "heading_rms_deg": (sq / tracked.len() as f64).sqrt(), "heading_max_deg": worst,
        "turned_round_s": spells_total_s(&spells), "turned_round_spans_s": spells,
    }))
}

/// The total length (s) of `turned_round`'s spells.
pub(crate) fn spells_total_s(spells: &[[f64; 2]]) -> f64 {
    spells.iter().fold(0.0, |a, s| a + (s[1] - s[0]))
}

/// The longest of `turned_round`'s spells (s; 0 without one).
pub(crate) fn spells_longest_s(spells: &[[f64; 2]]) -> f64 {
    spells.iter().map(|s| s[1] - s[0]).fold(0.0, f64::max)
}

/// A sample's heading counts for at most this long (s) towards a spell: the tracker publishes
/// at 5-10 Hz while it tracks, so a longer gap is a lost track, whose heading nobody steered by.
const SAMPLE_HOLD_MAX_S: f64 = 1.0;

/// The spells in which a tracked heading was turned round, from its errors against the truth
/// (stamp s, error deg) in stamp order: [start, end] (s) of each run of consecutive samples
/// more than 90 deg off, each sample counting until the next one (at most SAMPLE_HOLD_MAX_S;
/// the last sample counts nothing). Their lengths sum to the mission report's
/// `heading_flipped_s`, the longest is its `heading_flipped_longest_s`.
pub(crate) fn turned_round(errors: &[(f64, f64)]) -> Vec<[f64; 2]> {
    let mut spells: Vec<[f64; 2]> = Vec::new();
    let mut open = false;
    for (k, &(t, e)) in errors.iter().enumerate() {
        if !(e.abs() > 90.0) {
            open = false;
            continue;
        }
        let end = errors.get(k + 1).map_or(t, |n| n.0.min(t + SAMPLE_HOLD_MAX_S));
        match spells.last_mut() {
            Some(sp) if open && sp[1] >= t => sp[1] = end,
            _ => spells.push([t, end]),
        }
        open = true;
    }
    spells
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_msgs::bag::BagWriter;
    use snow_msgs::msg::std_msgs::Header;

    fn od(t: f64, yaw: f64) -> Odometry {
        let mut o = Odometry::default();
        o.header = Header { frame_id: "odom".into(), stamp: snow_msgs::Time::from_nanos((t * 1e9).round() as i64), ..Default::default() };
        o.pose.pose.orientation.z = (yaw / 2.0).sin();
        o.pose.pose.orientation.w = (yaw / 2.0).cos();
        o.twist.twist.linear.x = 1.0;
        o
    }

    #[test]
    fn the_spans_where_the_tracked_heading_was_turned_round() {
        let dir = std::env::temp_dir().join(format!("snow_nav_heading_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bag = dir.join("m.bag");
        let mut w = BagWriter::create(&bag).unwrap();
        // truth at 1.0 rad throughout; tracked right, then turned round from 3 s to 5 s, then
        // 10 deg off
        for i in 10..80 {
            let t = 0.1 * i as f64;
            let ns = (t * 1e9) as u64;
            w.write("/sim/ugv/odometry", ns, &od(t, 1.0)).unwrap();
            let tracked = if (3.0..5.0).contains(&t) { 1.0 + std::f64::consts::PI } else if t >= 5.0 { 1.0 + 10f64.to_radians() } else { 1.0 };
            w.write("/ugv/odometry", ns + 1_000_000, &od(t, tracked)).unwrap();
        }
        w.finish().unwrap();
        let r = run(&HeadingOpts { bag: &bag, from: 0.0, to: 100.0, step: 0.0, replay: None }).unwrap();
        assert_eq!(r["samples"].as_u64(), Some(70));
        assert!((r["heading_max_deg"].as_f64().unwrap() - 180.0).abs() < 0.01, "{r}");
        assert!((r["turned_round_s"].as_f64().unwrap() - 2.0).abs() < 0.15, "{r}");
        let spans = r["turned_round_spans_s"].as_array().unwrap();
        assert_eq!(spans.len(), 1, "{r}");
        assert!((spans[0][0].as_f64().unwrap() - 3.0).abs() < 0.05 && (spans[0][1].as_f64().unwrap() - 5.0).abs() < 0.05, "{r}");
        // only the part asked for
        let late = run(&HeadingOpts { bag: &bag, from: 5.0, to: 100.0, step: 0.0, replay: None }).unwrap();
        assert!((late["heading_max_deg"].as_f64().unwrap() - 10.0).abs() < 0.01 && late["turned_round_s"].as_f64() == Some(0.0), "{late}");
        assert!(run(&HeadingOpts { bag: &bag, from: 50.0, to: 100.0, step: 0.0, replay: None }).is_err(), "nothing tracked then");
        assert!(run(&HeadingOpts { bag: &bag, from: 0.0, to: 100.0, step: 0.0, replay: Some(TrackConfig::default()) }).is_err(), "no fixes to replay");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_spell_lasts_until_the_next_sample_and_a_gap_counts_at_most_a_second() {
        // 10 Hz: right, round 1.0-2.0 s, right, round from 3.0 s with a 4 s gap after 3.5 s
        let mut e: Vec<(f64, f64)> = (0..40).map(|i| {
            let t = 0.1 * i as f64;
            (t, if (1.0..1.95).contains(&t) || t >= 2.95 { -170.0 } else { 5.0 })
        }).collect();
        e.retain(|&(t, _)| t < 3.55);
        e.push((7.5, 175.0));
        e.push((7.6, 0.0));
        let s = turned_round(&e);
        assert_eq!(s.len(), 3, "{s:?}");
        assert!((s[0][0] - 1.0).abs() < 1e-9 && (s[0][1] - 2.0).abs() < 1e-9, "{s:?}");
        // 3.0..3.5, then the gap counts 1 s (to 4.5); after it a new spell, 7.5..7.6
        assert!((s[1][0] - 3.0).abs() < 1e-9 && (s[1][1] - 4.5).abs() < 1e-9, "{s:?}");
        assert!((s[2][0] - 7.5).abs() < 1e-9 && (s[2][1] - 7.6).abs() < 1e-9, "{s:?}");
        assert!(turned_round(&[]).is_empty() && turned_round(&[(1.0, f64::NAN)]).is_empty());
    }

    fn fix(t: f64, x: f64, y: f64, axis: f64) -> UgvFix {
        let mut f = UgvFix::default();
        f.header = Header { frame_id: "odom".into(), stamp: snow_msgs::Time::from_nanos((t * 1e9).round() as i64), ..Default::default() };
        (f.position.x, f.position.y, f.position_sigma) = (x, y, 0.15);
        (f.has_axis, f.axis, f.outcome) = (true, axis, "accepted".into());
        f
    }

    #[test]
    fn the_filter_is_run_again_on_the_recorded_fixes() {
        let dir = std::env::temp_dir().join(format!("snow_nav_replay_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bag = dir.join("m.bag");
        let mut w = BagWriter::create(&bag).unwrap();
        // the UGV drives at 1 m/s along heading 1.0; its axis comes with the sign lost (every
        // other one turned round); the recorded track was turned round throughout
        let heading: f64 = 1.0;
        for i in 0..80 {
            let t = 0.2 * i as f64;
            let ns = (t * 1e9) as u64;
            let (x, y) = (heading.cos() * t, heading.sin() * t);
            w.write("/sim/ugv/odometry", ns, &od(t, heading)).unwrap();
            w.write("/ugv/odometry", ns + 1_000_000, &od(t, heading + std::f64::consts::PI)).unwrap();
            let axis = if i % 2 == 1 { heading - std::f64::consts::PI } else { heading };
            w.write("/ugv/tracker/fix", ns + 1_000_000, &fix(t, x, y, axis)).unwrap();
        }
        // a fix with no finite position: the filter refuses it, the replay goes on
        let mut bad = fix(16.1, f64::NAN, 0.0, 0.0);
        bad.has_axis = false;
        w.write("/ugv/tracker/fix", 16_100_000_000, &bad).unwrap();
        w.finish().unwrap();
        let r = run(&HeadingOpts { bag: &bag, from: 0.0, to: 100.0, step: 0.0, replay: Some(TrackConfig::default()) }).unwrap();
        assert!((r["heading_max_deg"].as_f64().unwrap() - 180.0).abs() < 0.01, "the recorded track: {r}");
        let rr = &r["replay"];
        assert_eq!(rr["fixes"].as_u64(), Some(81), "{r}");
        assert_eq!((rr["outcomes"]["started"].as_u64(), rr["outcomes"]["rejected"].as_u64()), (Some(1), Some(1)), "{r}");
        // the heading is resolved from the motion once the UGV has driven a little, and right
        assert!(rr["samples"].as_u64().unwrap() > 60, "{r}");
        assert!(rr["heading_max_deg"].as_f64().unwrap() < 5.0 && rr["turned_round_s"].as_f64() == Some(0.0), "{r}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
