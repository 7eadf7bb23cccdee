//! The cross-track error of a recorded mission, split: the UGV (truth) to the global path in
//! force (the mission report's cross-track) and to the local trajectory in force (what pure
//! pursuit follows). Where the second is small and the first large, the UGV followed the band
//! and the band left the global path (teb_node bending it clear of obstacles or cutting a curve);
//! where both are large, the controller or the tracker's pose put the UGV off what it followed.
//! Evaluation only: reads /sim/ugv/odometry.

use crate::mission::{cross_track_split, decode_all, decode_timed, stats, timed_paths, xy_odom};
use anyhow::{Context, Result};
use serde_json::{json, Value};
use snow_msgs::bag::read_messages;
use snow_msgs::msg::nav_msgs::Odometry;
use snow_msgs::msg::std_msgs::String as RosString;
use std::path::Path;

/// The split over the UGV truth samples stamped within [from, to] (sim s), as JSON.
pub fn run(bag: &Path, from: f64, to: f64) -> Result<Value> {
    let topics = ["/sim/ugv/odometry", "/ugv/global_path", "/ugv/local_trajectory", "/mission/state"];
    let msgs = read_messages(bag, Some(&topics))?;
    let truth: Vec<(f64, [f64; 3])> = decode_all::<Odometry>(&msgs, "/sim/ugv/odometry").iter().map(xy_odom).collect();
    anyhow::ensure!(!truth.is_empty(), "{}: no /sim/ugv/odometry in the bag", bag.display());
    let paths = timed_paths(&msgs, "/ugv/global_path");
    let drive_start = paths.iter().find(|(_, p)| !p.is_empty()).map(|p| p.0).context("no global path in the bag")?;
    let locals = timed_paths(&msgs, "/ugv/local_trajectory");
    let done = decode_timed::<RosString>(&msgs, "/mission/state").into_iter().find(|(_, s)| s.data == "done").map(|(t, _)| t);
    let s = cross_track_split(&truth, &paths, &locals, Some(drive_start), done);
    let within = |v: &[(f64, f64)]| -> Vec<f64> { v.iter().filter(|(t, _)| *t >= from && *t <= to).map(|x| x.1).collect() };
    let (global, local) = (stats(&within(&s.global)), stats(&within(&s.local)));
    Ok(json!({
        "bag": bag.display().to_string(),
        "cross_track_rms_m": global["rms_m"],
        "cross_track_local_rms_m": local["rms_m"],
        "global": global,
        "local": local,
        "global_paths": paths.iter().filter(|(_, p)| !p.is_empty()).count(),
        "local_trajectories": locals.len(),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(y: f64) -> Vec<[f64; 3]> {
        (0..=40).map(|i| [i as f64 * 0.5, y, 0.0]).collect()
    }

    #[test]
    fn the_split_measures_the_ugv_against_the_global_path_and_the_local_trajectory_in_force() {
        // the UGV drives along y = 0.5 at 1 m/s; the global path lies on y = 0, bands on y = 0.4
        // come every 0.2 s from 1.05 to 10.05 s, none after (the last goes stale at 11.05 s)
        let truth: Vec<(f64, [f64; 3])> = (0..=150).map(|i| (i as f64 * 0.1, [i as f64 * 0.1, 0.5, 0.0])).collect();
        let paths = vec![(0.95, straight(0.0))];
        let locals: Vec<(f64, Vec<[f64; 3]>)> = (10..=100).step_by(2).map(|i| (i as f64 * 0.1 + 0.05, straight(0.4))).collect();
        let s = cross_track_split(&truth, &paths, &locals, Some(0.95), Some(14.05));
        // global from the first plan (1.0 s) to the "done" (14.0 s)
        assert_eq!(s.global.len(), 131);
        assert!(s.global.iter().all(|(t, e)| *t >= 0.95 && *t <= 14.05 && (e - 0.5).abs() < 1e-9));
        // local while a band at most LOCAL_IN_FORCE_S old exists: 1.1 to 11.0 s
        assert_eq!(s.local.len(), 100);
        assert!(s.local.iter().all(|(t, e)| *t > 1.05 && *t <= 10.05 + crate::mission::LOCAL_IN_FORCE_S && (e - 0.1).abs() < 1e-9));
    }

    #[test]
    fn a_standing_ugv_and_time_before_the_first_plan_are_not_counted() {
        let mut truth: Vec<(f64, [f64; 3])> = (0..50).map(|i| (i as f64 * 0.1, [0.0, 1.0, 0.0])).collect();
        truth.extend((50..100).map(|i| (i as f64 * 0.1, [(i - 50) as f64 * 0.1, 1.0, 0.0])));
        let paths = vec![(2.0, straight(0.0))];
        let s = cross_track_split(&truth, &paths, &[], Some(2.0), None);
        // standing until 4.9 s; moving from 5.0 s (the sample at 5.0 s is still the first step)
        assert_eq!(s.global.len(), 49);
        assert!(s.global.iter().all(|(t, _)| *t > 5.0));
        assert!(s.local.is_empty());
        // no plan yet: nothing
        assert!(cross_track_split(&truth, &paths, &[], None, None).global.is_empty());
    }

    #[test]
    fn a_bags_ugv_paths_and_bands_are_read_and_one_without_the_truth_is_an_error() {
        let dir = std::env::temp_dir().join(format!("snow_nav_xt_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bag = dir.join("x.bag");
        let mut w = snow_msgs::bag::BagWriter::create(&bag).unwrap();
        let ns = |t: f64| (t * 1e9) as u64;
        let header = |t: f64| snow_msgs::msg::std_msgs::Header { stamp: snow_msgs::Time::from_nanos(ns(t) as i64), frame_id: "odom".into(), ..Default::default() };
        w.write("/ugv/global_path", ns(1.0), &snow_msgs::grid::path_msg(&straight(0.0), header(1.0))).unwrap();
        for i in 10..=120 {
            let t = i as f64 * 0.1;
            if i % 2 == 0 {
                w.write("/ugv/local_trajectory", ns(t), &snow_msgs::grid::path_msg(&straight(0.4), header(t))).unwrap();
            }
            let mut o = Odometry { header: header(t), ..Default::default() };
            o.pose.pose.position.x = t;
            o.pose.pose.position.y = -0.5;
            o.pose.pose.orientation.w = 1.0;
            w.write("/sim/ugv/odometry", ns(t), &o).unwrap();
        }
        w.finish().unwrap();
        let r = run(&bag, f64::NEG_INFINITY, f64::INFINITY).unwrap();
        assert!((r["cross_track_rms_m"].as_f64().unwrap() - 0.5).abs() < 1e-9, "{r}");
        assert!((r["cross_track_local_rms_m"].as_f64().unwrap() - 0.9).abs() < 1e-9, "{r}");
        assert_eq!((r["global_paths"].as_u64(), r["local_trajectories"].as_u64()), (Some(1), Some(56)), "{r}");
        // a window
        let r = run(&bag, 4.95, 6.05).unwrap();
        assert_eq!(r["global"]["n"].as_u64(), Some(11), "{r}");
        let empty = dir.join("e.bag");
        let mut w = snow_msgs::bag::BagWriter::create(&empty).unwrap();
        w.write("/ugv/global_path", 1, &snow_msgs::grid::path_msg(&straight(0.0), header(0.0))).unwrap();
        w.finish().unwrap();
        let e = run(&empty, f64::NEG_INFINITY, f64::INFINITY).unwrap_err().to_string();
        assert!(e.contains("/sim/ugv/odometry"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
