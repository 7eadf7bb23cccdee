//! `snow_nav eval heading`: the tracked UGV heading of a recorded mission against the truth,
//! over time: /ugv/odometry (tracker_node) against /sim/ugv/odometry (the simulator's, for
//! evaluation only), by header stamp. Prints one line per --step seconds and the spans where the
//! tracked heading was turned round (more than 90 deg off), the failure that four of the
//! twelfth session's five failed short-course missions ended in.
use anyhow::{Context, Result};
use serde_json::{json, Value};
use snow_common::frames::wrap_angle;
use snow_msgs::bag::read_messages;
use snow_msgs::grid::yaw_of;
use snow_msgs::msg::nav_msgs::Odometry;
use crate::mission::nearest;
use std::path::Path;

pub struct HeadingOpts<'a> {
    pub bag: &'a Path,
    /// Sim seconds (header stamps).
    pub from: f64,
    pub to: f64,
    /// One printed line per this many seconds (0: none).
    pub step: f64,
}

/// (stamp s, [x, y, yaw, speed m/s]) of an odometry message with a valid orientation.
type Sample = (f64, [f64; 4]);

fn sample(od: &Odometry) -> Option<Sample> {
    let p = &od.pose.pose.position;
    let v = &od.twist.twist.linear;
    yaw_of(&od.pose.pose.orientation).map(|yaw| (od.header.stamp.seconds(), [p.x, p.y, yaw, v.x.hypot(v.y)]))
}

pub fn run(o: &HeadingOpts) -> Result<Value> {
    let msgs = read_messages(o.bag, Some(&["/ugv/odometry", "/sim/ugv/odometry"]))?;
    let (mut tracked, mut truth) = (Vec::new(), Vec::new());
    for m in &msgs {
        let od: Odometry = m.decode()?;
        if let Some(s) = sample(&od) {
            if m.topic == "/ugv/odometry" { tracked.push(s) } else { truth.push(s) }
        }
    }
    anyhow::ensure!(!truth.is_empty(), "the bag has no /sim/ugv/odometry (record_sim records it)");
    tracked.retain(|s| s.0 >= o.from && s.0 <= o.to);
    tracked.sort_by(|a, b| a.0.total_cmp(&b.0));
    truth.sort_by(|a, b| a.0.total_cmp(&b.0));
    tracked.first().context("no /ugv/odometry in that time")?;
    // the truth within 11 ms, as the mission report takes it
    tracked.retain(|s| nearest(&truth, s.0, 0.011).is_some());
    tracked.first().context("no /sim/ugv/odometry within 11 ms of a tracked pose")?;
    let (mut sq, mut worst, mut round_s) = (0.0, 0.0f64, 0.0);
    let mut spans: Vec<[f64; 2]> = Vec::new();
    let mut next_print = o.from.max(tracked[0].0);
    for (k, &(t, s)) in tracked.iter().enumerate() {
        let g = nearest(&truth, t, 0.011).expect("kept above");
        let e = wrap_angle(s[2] - g[2]).to_degrees();
        sq += e * e;
        worst = worst.max(e.abs());
        if e.abs() > 90.0 {
            round_s += tracked.get(k + 1).map_or(0.0, |n| n.0 - t);
            match spans.last_mut() {
                Some(sp) if k > 0 && sp[1] == tracked[k - 1].0 => sp[1] = t,
                _ => spans.push([t, t]),
            }
        }
        if o.step > 0.0 && t >= next_print {
            println!("{:7.1} s  true ({:6.1}, {:6.1}) {:7.1} deg {:4.2} m/s   tracked ({:6.1}, {:6.1}) {:7.1} deg {:4.2} m/s   off {:7.1} deg", t, g[0], g[1], g[2].to_degrees(), g[3], s[0], s[1], s[2].to_degrees(), s[3], e);
            next_print += o.step;
        }
    }
    Ok(json!({
        "bag": o.bag.display().to_string(), "samples": tracked.len(),
        "heading_rms_deg": (sq / tracked.len() as f64).sqrt(), "heading_max_deg": worst,
        "turned_round_s": round_s, "turned_round_spans_s": spans,
    }))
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
        let r = run(&HeadingOpts { bag: &bag, from: 0.0, to: 100.0, step: 0.0 }).unwrap();
        assert_eq!(r["samples"].as_u64(), Some(70));
        assert!((r["heading_max_deg"].as_f64().unwrap() - 180.0).abs() < 0.01, "{r}");
        assert!((r["turned_round_s"].as_f64().unwrap() - 2.0).abs() < 0.15, "{r}");
        let spans = r["turned_round_spans_s"].as_array().unwrap();
        assert_eq!(spans.len(), 1, "{r}");
        assert!((spans[0][0].as_f64().unwrap() - 3.0).abs() < 0.05 && (spans[0][1].as_f64().unwrap() - 4.9).abs() < 0.05, "{r}");
        // only the part asked for
        let late = run(&HeadingOpts { bag: &bag, from: 5.0, to: 100.0, step: 0.0 }).unwrap();
        assert!((late["heading_max_deg"].as_f64().unwrap() - 10.0).abs() < 0.01 && late["turned_round_s"].as_f64() == Some(0.0), "{late}");
        assert!(run(&HeadingOpts { bag: &bag, from: 50.0, to: 100.0, step: 0.0 }).is_err(), "nothing tracked then");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
