//! `snow_nav eval plan-at`: the global planner on the costmap of a recorded mission at one
//! moment, from the UGV's tracked pose to the mission's goal, many times: how often RRT* finds a
//! way in its time, and how good the ways are. What the planner saw, replayed: the costmap is
//! /map/costmap + /map/updates up to that moment, the start the last /ugv/odometry, the goal
//! the last /ugv/goal (or one given).
use anyhow::{bail, Context, Result};
use serde_json::{json, Value};
use snow_msgs::bag::read_messages;
use snow_msgs::grid::{yaw_of, GridMirror};
use snow_msgs::msg::geometry_msgs::PoseStamped;
use snow_msgs::msg::nav_msgs::{OccupancyGrid, Odometry};
use snow_msgs::msg::snow_nav_msgs::MapUpdate;
use snow_plan::{cusps, plan, reverse_length, Costmap, PlannerConfig, Pose2};
use std::path::Path;

pub struct PlanAtOpts<'a> {
    pub bag: &'a Path,
    /// Seconds from the bag's start.
    pub at: f64,
    pub goal: Option<Pose2>,
    pub tries: usize,
    pub time_s: f64,
    pub cfg: PlannerConfig,
}

pub fn run(o: &PlanAtOpts) -> Result<Value> {
    let msgs = read_messages(o.bag, Some(&["/map/costmap", "/map/updates", "/ugv/odometry", "/ugv/goal"]))?;
    let t0 = msgs.first().context("the bag has none of /map/costmap, /map/updates, /ugv/odometry, /ugv/goal")?.time_ns;
    let (mut map, mut ugv, mut goal) = (GridMirror::default(), None, o.goal);
    for m in msgs.iter().take_while(|m| (m.time_ns - t0) as f64 * 1e-9 <= o.at) {
        match m.topic.as_str() {
            "/map/costmap" => map.full(&m.decode::<OccupancyGrid>()?, false).map_err(anyhow::Error::msg)?,
            // updates before the first grid, or after a gap, are what planner_node drops too
            "/map/updates" => {
                let _ = map.update(&m.decode::<MapUpdate>()?);
            }
            "/ugv/odometry" => {
                let od: Odometry = m.decode()?;
                let p = &od.pose.pose.position;
                if let Some(yaw) = yaw_of(&od.pose.pose.orientation) {
                    ugv = Some([p.x, p.y, yaw]);
                }
            }
            _ if o.goal.is_none() => {
                let g: PoseStamped = m.decode()?;
                goal = yaw_of(&g.pose.orientation).map(|y| [g.pose.position.x, g.pose.position.y, y]);
            }
            _ => {}
        }
    }
    let Some(grid) = map.spec else { bail!("no /map/costmap before {} s", o.at) };
    let from = ugv.with_context(|| format!("no /ugv/odometry before {} s", o.at))?;
    let goal = goal.with_context(|| format!("no /ugv/goal before {} s (give --goal)", o.at))?;
    let costmap = Costmap { grid, data: &map.cost };
    let mut runs = Vec::new();
    for i in 0..o.tries {
        let r = plan(&costmap, from, goal, o.time_s, &o.cfg);
        let v = match r {
            Ok(r) if r.exact => json!({"found": true, "length_m": r.length_m, "reverse_m": reverse_length(&r.poses), "cusps": cusps(&r.poses).len(), "cost": r.cost, "solve_ms": r.solve_ms}),
            Ok(r) => json!({"found": false, "solve_ms": r.solve_ms}),
            Err(e) => json!({"found": false, "error": e}),
        };
        eprintln!("[plan-at] {}/{}: {}", i + 1, o.tries, if v["found"] == true { format!("{:.1} m ({:.1} m backing up, {} cusps), cost {:.1}", v["length_m"].as_f64().unwrap_or(0.0), v["reverse_m"].as_f64().unwrap_or(0.0), v["cusps"], v["cost"].as_f64().unwrap_or(0.0)) } else { "no way".into() });
        runs.push(v);
    }
    let found: Vec<&Value> = runs.iter().filter(|r| r["found"] == true).collect();
    let median = |k: &str| {
        let mut v: Vec<f64> = found.iter().filter_map(|r| r[k].as_f64()).collect();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied()
    };
    Ok(json!({
        "bag": o.bag.display().to_string(), "at_s": o.at, "from": from, "goal": goal,
        "time_s": o.time_s, "sample_margin_m": o.cfg.sample_margin_m, "tries": o.tries,
        "found": found.len(), "length_m_median": median("length_m"), "reverse_m_median": median("reverse_m"), "cost_median": median("cost"),
        "runs": runs,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use snow_common::GridSpec;
    use snow_msgs::bag::BagWriter;
    use snow_msgs::grid::{map_update, occupancy_grid};
    use snow_msgs::msg::std_msgs::Header;

    #[test]
    fn the_costmap_as_it_was_at_that_moment_and_the_ways_found_on_it() {
        let dir = std::env::temp_dir().join(format!("snow_nav_plan_at_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bag = dir.join("m.bag");
        let g = GridSpec { origin: [0.0, 0.0], resolution: 0.25, width: 160, height: 80 };
        let h = || Header { frame_id: "odom".into(), ..Default::default() };
        // a wall across the map at x = 20; at 5 s an update opens it for y in 5..15
        let wall: Vec<i8> = (0..g.len()).map(|k| if (g.center_of(k).0 - 20.0).abs() < 1.0 { 100 } else { 1 }).collect();
        let gap: Vec<u32> = (0..g.len() as u32).filter(|&k| { let (x, y) = g.center_of(k as usize); (x - 20.0).abs() < 1.0 && (5.0..15.0).contains(&y) }).collect();
        let open: Vec<i8> = wall.iter().enumerate().map(|(k, &c)| if gap.contains(&(k as u32)) { 1 } else { c }).collect();
        let mut od = Odometry::default();
        od.header = h();
        od.pose.pose.position.x = 5.0;
        od.pose.pose.position.y = 10.0;
        od.pose.pose.orientation.w = 1.0;
        let goal = PoseStamped { header: h(), pose: od.pose.pose.clone() };
        let mut goal = goal;
        goal.pose.position.x = 35.0;
        let s = 1_000_000_000u64;
        let mut w = BagWriter::create(&bag).unwrap();
        w.write("/map/costmap", s, &occupancy_grid(&g, &wall, h())).unwrap();
        w.write("/ugv/odometry", s, &od).unwrap();
        w.write("/ugv/goal", 2 * s, &goal).unwrap();
        w.write("/map/updates", 6 * s, &map_update(&g, &gap, &open, &open, 1, h())).unwrap();
        w.finish().unwrap();
        let cfg = PlannerConfig { road_sample_bias: 0.0, ..Default::default() };
        let at = |t: f64| run(&PlanAtOpts { bag: &bag, at: t, goal: None, tries: 2, time_s: 0.5, cfg: cfg.clone() }).unwrap();
        let before = at(3.0);
        assert_eq!((before["found"].as_u64(), before["goal"][0].as_f64()), (Some(0), Some(35.0)), "the wall still closed 3 s in (the bag starts at 1 s)");
        let after = at(6.0);
        assert_eq!(after["found"].as_u64(), Some(2), "{after}");
        assert!(after["length_m_median"].as_f64().unwrap() > 29.9);
        assert!(run(&PlanAtOpts { bag: &bag, at: 0.5, goal: None, tries: 1, time_s: 0.1, cfg }).is_err(), "no goal yet 0.5 s in");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
