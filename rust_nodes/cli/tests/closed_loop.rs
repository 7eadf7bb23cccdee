//! Closed loop in the simulator (slip on): the OMPL planner + the timed elastic band + pure
//! pursuit drive the UGV from
//! its start to the goal along the road (130-190 m away), with drifts scheduled to form on the
//! road mid-run: the UGV must get there (no collision, not stuck) having re-planned around them.
//! Ground-truth pose and costmap, as the issue allows at first (`snow_nav eval drive`).
use std::process::Command;

#[test]
fn planner_teb_and_pure_pursuit_reach_the_goal_around_forming_drifts() {
    // 450 s, not eval drive's default 300 s: the test asks for arrival, not for speed, and in
    // one of these worlds a drift forming ahead at the start takes two three-point turns and
    // 20 m of backing up at 0.8 m/s; that drive took 172-300 s in 4 runs
    let out = Command::new(env!("CARGO_BIN_EXE_snow_nav"))
        .args(["eval", "drive", "--seeds", "3..5", "--local", "teb", "--max-time", "450", "--json"])
        .output()
        .expect("snow_nav runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    eprintln!("{}", serde_json::to_string_pretty(&r).unwrap());
    for run in r["runs"].as_array().unwrap() {
        assert_eq!(run["reason"], "reached", "seed {}: {}", run["seed"], run["reason"]);
        assert!(run["path_length_m"].as_f64().unwrap() > 100.0, "the goal is 100+ m away along the road");
        assert!(run["replans"].as_u64().unwrap() >= 1, "seed {}: a drift formed on the path and forced a new one", run["seed"]);
    }
    assert_eq!(r["reached_rate"].as_f64(), Some(1.0));
    // The figures against the goals come from `snow_nav eval drive` on 20 seeds (docs/planning.md);
    // here RRT* is time-bounded and the machine may be busy (0.03-0.13 m RMS on an idle machine,
    // 0.28-0.51 m with a parallel build), so this only bounds gross failures of tracking.
    assert!(r["cross_track_rms_m"].as_f64().unwrap() <= 0.8, "cross-track RMS {}", r["cross_track_rms_m"]);
    assert!(r["replan_ms"].as_f64().unwrap() < 400.0, "re-plan {} ms", r["replan_ms"]);
    assert!(r["teb_ms"].as_f64().unwrap() < 20.0, "TEB {} ms", r["teb_ms"]);
    assert_eq!(r["local_trajectory"], "teb");
}
