//! `snow_nav eval drive`: closed-loop drives in the simulator (slip on): the OMPL planner
//! (planner_node's library) on a costmap made from the simulator's ground truth (as the issue
//! allows: the mapper's costmap rules, the truth's heights), pure pursuit (pure_pursuit_node's
//! library) on the true UGV pose, the UGV from its start to the scenario's goal along the road
//! while drifts form on it, re-planning when they block the path.
use anyhow::{bail, Result};
use serde_json::{json, Value};
use snow_common::GridSpec;
use snow_control::{cross_track, Pursuit, PursuitConfig};
use snow_map::mapper::{inflate, CostConfig};
use snow_plan::{Costmap, Planner, PlannerConfig};
use snow_sim::scenario::{ScenarioConfig, Sim};
use snow_sim::world::{World, ROCK, TREE};
use std::time::Instant;

use crate::eval_seg::{median, p90};

pub struct DriveOpts {
    pub max_time_s: f64,
    /// Follow a timed elastic band over the next teb_window_m of the global path (re-optimised
    /// at 5 Hz) instead of the global path itself.
    pub teb: Option<snow_plan::teb::TebConfig>,
    pub teb_window_m: f64,
    pub planner: PlannerConfig,
    pub pursuit: PursuitConfig,
    pub cost: CostConfig,
    pub resolution: f64,
    /// Write each run's controller trace (seed_N.csv: every 0.1 s) and every path it was given
    /// (seed_N_tT.json) into this folder.
    pub trace: Option<std::path::PathBuf>,
}

/// The base cost of a cell from the truth, by the mapper's rules (road / off-road, raised snow
/// ramping to lethal, trees and rocks lethal).
fn base_cost(w: &World, x: f64, y: f64, c: &CostConfig) -> i8 {
    if !w.contains(x, y) {
        return -1;
    }
    let k = w.cell(y) * w.n + w.cell(x);
    if w.class[k] == TREE || w.class[k] == ROCK {
        return 100;
    }
    let hag = w.drift_depth(x, y);
    let road = w.road_edge_distance(x, y) < 0.0;
    let floor = if road { c.road } else { c.off_road } as f64;
    if hag >= c.lethal_height_m {
        100
    } else if hag > c.raise_start_m {
        (floor + (hag - c.raise_start_m) / (c.lethal_height_m - c.raise_start_m) * (90.0 - floor)).round() as i8
    } else {
        floor as i8
    }
}

/// The inflated costmap over a cell rectangle [x0, x1) x [y0, y1) (with the inflation margin read around it).
fn costmap_region(w: &World, g: &GridSpec, c: &CostConfig, out: &mut [i8], rect: (usize, usize, usize, usize)) -> Vec<u32> {
    let m = (c.inflation_radius_m / g.resolution).ceil() as usize;
    let (x0, y0) = (rect.0.saturating_sub(m), rect.1.saturating_sub(m));
    let (x1, y1) = ((rect.2 + m).min(g.width), (rect.3 + m).min(g.height));
    let (rw, rh) = (x1 - x0, y1 - y0);
    let mut base = vec![0i8; rw * rh];
    for yy in 0..rh {
        for xx in 0..rw {
            let (x, y) = g.center(x0 + xx, y0 + yy);
            base[yy * rw + xx] = base_cost(w, x, y, c);
        }
    }
    let inf = inflate(&base, rw, rh, c, g.resolution);
    let mut changed = Vec::new();
    for yy in 0..rh {
        for xx in 0..rw {
            let (ix, iy) = (x0 + xx, y0 + yy);
            // the margin cells only fed the inflation of the rectangle
            if ix < rect.0 || iy < rect.1 || ix >= rect.2 || iy >= rect.3 {
                continue;
            }
            let k = iy * g.width + ix;
            let v = inf[yy * rw + xx];
            if out[k] != v {
                out[k] = v;
                changed.push(k as u32);
            }
        }
    }
    changed
}

pub fn eval(seeds: &[u64], o: &DriveOpts, quiet: bool) -> Result<Value> {
    if !(o.resolution > 0.0) {
        bail!("resolution must be > 0");
    }
    let pb = crate::progress((seeds.len() as f64 * o.max_time_s) as u64, "driving", quiet);
    let mut runs = Vec::new();
    let (mut all_xt, mut replan_ms, mut teb_ms) = (Vec::new(), Vec::new(), Vec::new());
    for &seed in seeds {
        let sc = ScenarioConfig { duration_s: o.max_time_s + 5.0, ..ScenarioConfig::named("default").map_err(anyhow::Error::msg)? };
        let mut sim = Sim::new(seed, sc).map_err(anyhow::Error::msg)?;
        sim.set_render(false);
        let g = GridSpec::square(sim.world.half + 10.0, o.resolution);
        let mut cost = vec![-1i8; g.len()];
        costmap_region(&sim.world, &g, &o.cost, &mut cost, (0, 0, g.width, g.height));
        let u = sim.ugv.state;
        let start = [u.x, u.y, u.yaw];
        let goal = [sim.goal.0[0], sim.goal.0[1], sim.goal.1];
        let mut planner = Planner::new(o.planner.clone());
        let first = planner.set_goal(&Costmap { grid: g, data: &cost }, start, goal);
        let r0 = first.result.map_err(anyhow::Error::msg)?;
        // no path within the planning time: the UGV stands, the planner tries again every
        // second (as planner_node does)
        let mut first_plan_ms = r0.solve_ms;
        let mut path_length_m = r0.length_m;
        let mut first_plan_tries = 1u32;
        let mut pursuit = Pursuit::new(o.pursuit.clone());
        pursuit.set_path(&planner.path);
        let (mut xt, mut replans, mut reached, mut reason) = (Vec::new(), 0u32, false, "timeout");
        let mut failed_replans = 0u32;
        let mut cusp_reconnects = Vec::new();
        let mut worst = (0.0f64, Value::Null);
        let mut last_len = 0usize;
        let mut trace = match &o.trace {
            Some(dir) => {
                std::fs::create_dir_all(dir)?;
                let mut f = std::fs::File::create(dir.join(format!("seed_{seed}.csv")))?;
                use std::io::Write;
                writeln!(f, "seed,t_s,x,y,yaw,speed,cmd_linear,cmd_angular,cross_track_m,piece,pieces,progress,path_poses")?;
                Some(f)
            }
            None => None,
        };
        let mut next_ctrl = 0.0;
        let mut next_teb = 0.0;
        let mut next_map = 1.0;
        let mut driven = 0.0;
        let mut last = (u.x, u.y);
        // each forming drift, and how far the UGV was from its centre when it began to form
        let forming: Vec<usize> = (0..sim.world.drifts.len()).filter(|&i| !sim.world.drifts[i].is_initial()).collect();
        let mut ugv_at_start: Vec<Option<f64>> = vec![None; forming.len()];
        while sim.time() < o.max_time_s {
            sim.step();
            let t = sim.time();
            let s = sim.ugv.state;
            for (j, &i) in forming.iter().enumerate() {
                let d = &sim.world.drifts[i];
                if ugv_at_start[j].is_none() && t >= d.start_time {
                    ugv_at_start[j] = Some((s.x - d.x).hypot(s.y - d.y));
                }
            }
            driven += (s.x - last.0).hypot(s.y - last.1);
            last = (s.x, s.y);
            if s.collided {
                reason = "collision";
                break;
            }
            if s.stuck {
                reason = "stuck";
                break;
            }
            if t + 1e-9 >= next_map {
                next_map = t + 1.0;
                // the drifts forming now, re-costed where they are
                let mut changed = Vec::new();
                for d in sim.world.drifts.iter().filter(|d| !d.is_initial() && d.height_at(t) > 0.0 && d.height_at(t - 1.0) < d.full_height) {
                    let r = d.r_major + o.cost.inflation_radius_m;
                    let (Some(a), Some(b)) = (g.cell(d.x - r, d.y - r), g.cell(d.x + r, d.y + r)) else { continue };
                    changed.extend(costmap_region(&sim.world, &g, &o.cost, &mut cost, (a.0, a.1, b.0 + 1, b.1 + 1)));
                }
                if planner.needs_path() {
                    // the last re-plan failed (the UGV stands, or drives on to short of the
                    // block on the clear part of its path): try again
                    let first = !planner.goal_planned;
                    let kept = planner.path.len();
                    if let Some(out) = planner.retry(&Costmap { grid: g, data: &cost }, [s.x, s.y, s.yaw]) {
                        let (exact, ms, length) = match &out.result {
                            Ok(r) => (r.exact, r.solve_ms, r.length_m),
                            Err(_) => (false, 0.0, f64::NAN),
                        };
                        if first {
                            first_plan_tries += 1;
                            first_plan_ms += ms;
                            if exact {
                                path_length_m = length;
                            }
                        } else if exact {
                            replans += 1;
                        }
                        if exact || planner.path.len() != kept {
                            pursuit.set_path(&planner.path);
                        }
                    }
                } else if !changed.is_empty() {
                    let t0 = Instant::now();
                    let map = Costmap { grid: g, data: &cost };
                    if let Some(out) = planner.on_map_change(&map, &changed, [s.x, s.y, s.yaw]) {
                        let ms = t0.elapsed().as_secs_f64() * 1e3;
                        if matches!(&out.result, Ok(r) if r.exact) {
                            replan_ms.push(ms);
                            replans += 1;
                        } else {
                            failed_replans += 1;
                        }
                        // the new path, or none (stop) when no path was found
                        pursuit.set_path(&planner.path);
                    }
                }
            }
            if t + 1e-9 >= next_ctrl {
                next_ctrl = t + 0.1;
                let pose = [s.x, s.y, s.yaw];
                planner.speed = s.speed;
                planner.track(pose);
                if let Some(r) = planner.reconnect_at_cusp(&Costmap { grid: g, data: &cost }) {
                    if r.length_m.is_some() {
                        pursuit.set_path(&planner.path);
                    }
                    cusp_reconnects.push(json!({"t_s": t, "heading_err_rad": r.heading_err, "offset_m": r.offset_m, "length_m": r.length_m, "replaced_m": r.replaced_m}));
                }
                if let (Some(tc), false) = (&o.teb, planner.path.is_empty()) {
                    if t + 1e-9 >= next_teb {
                        next_teb = t + 0.2;
                        // the band from the UGV over the next window of the global path
                        let rest = &planner.path[planner.progress..];
                        match snow_plan::teb::local_band(rest, pose, o.teb_window_m, tc) {
                            Some(mut band) => {
                                let clear = snow_plan::teb::CostmapClearance { map: Costmap { grid: g, data: &cost }, lethal: 100, reach: 1.5 };
                                let t0 = Instant::now();
                                snow_plan::teb::optimize(&mut band, &clear, tc);
                                teb_ms.push(t0.elapsed().as_secs_f64() * 1e3);
                                pursuit.set_path(&snow_plan::teb::densify(&band, 0.1));
                            }
                            // near a cusp or the goal, or backing up: the global path's piece itself
                            None => pursuit.set_path(rest),
                        }
                    }
                }
                let here = g.index(s.x, s.y).map(|k| cost[k] as f64);
                if planner.path.is_empty() {
                    sim.ugv.command(0.0, 0.0, t);
                    continue;
                }
                let c = pursuit.command(pose, s.speed, here);
                if c.done && o.teb.is_some() && (s.x - goal[0]).hypot(s.y - goal[1]) > 1.0 {
                    // the end of a band, not the goal: the next band comes at the next tick
                    if let Some(f) = trace.as_mut() {
                        use std::io::Write;
                        writeln!(f, "{seed},{t:.2},{:.3},{:.3},{:.3},{:.3},0,0,NaN,-2,{},{},{}", s.x, s.y, s.yaw, s.speed, pursuit.piece().1, planner.progress, planner.path.len()).ok();
                    }
                    sim.ugv.command(0.0, 0.0, t);
                    next_teb = t;
                    continue;
                }
                if c.done {
                    reached = (s.x - goal[0]).hypot(s.y - goal[1]) < 1.0;
                    reason = if reached { "reached" } else { "stopped away from the goal" };
                    break;
                }
                sim.ugv.command(c.linear, c.angular, t);
                let e = cross_track(&planner.path[planner.progress.saturating_sub(5)..], &pose);
                xt.push(e);
                if let Some(f) = trace.as_mut() {
                    if planner.path.len() != last_len {
                        last_len = planner.path.len();
                        if let Some(dir) = &o.trace {
                            std::fs::write(dir.join(format!("seed_{seed}_t{t:.1}.json")), serde_json::to_string(&planner.path)?)?;
                        }
                    }
                    use std::io::Write;
                    let (pc, np) = pursuit.piece();
                    writeln!(f, "{seed},{t:.2},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{e:.3},{pc},{np},{},{}", s.x, s.y, s.yaw, s.speed, c.linear, c.angular, planner.progress, planner.path.len()).ok();
                }
                if e >= worst.0 {
                    worst = (e, json!({"t_s": t, "x": s.x, "y": s.y, "reversing": c.reversing, "speed_mps": s.speed,
                        "on_road": sim.world.road_edge_distance(s.x, s.y) < 0.0, "drift_depth_m": sim.world.drift_depth(s.x, s.y)}));
                }
            }
            if sim.steps % 100 == 0 {
                pb.inc(1);
            }
        }
        let rms = (xt.iter().map(|e| e * e).sum::<f64>() / xt.len().max(1) as f64).sqrt();
        let max = xt.iter().copied().fold(0.0, f64::max);
        all_xt.extend(xt.iter().copied());
        let drifts: Vec<Value> = forming
            .iter()
            .zip(&ugv_at_start)
            .map(|(&i, at)| {
                let d = &sim.world.drifts[i];
                json!({"x": d.x, "y": d.y, "start_s": d.start_time, "growth_s": d.growth_s, "height_m": d.full_height,
                    "r_major_m": d.r_major, "ugv_distance_at_start_m": at})
            })
            .collect();
        runs.push(json!({
            "seed": seed, "reached": reached, "reason": reason, "time_s": sim.time(),
            "path_length_m": path_length_m, "driven_m": driven, "first_plan_ms": first_plan_ms, "first_plan_tries": first_plan_tries,
            "cross_track_rms_m": rms, "cross_track_max_m": max, "replans": replans, "failed_replans": failed_replans,
            "cross_track_max_at": worst.1, "forming_drifts": drifts, "cusp_reconnects": cusp_reconnects,
        }));
    }
    pb.finish_and_clear();
    let n = runs.len();
    let reached = runs.iter().filter(|r| r["reached"].as_bool() == Some(true)).count();
    let rms = (all_xt.iter().map(|e| e * e).sum::<f64>() / all_xt.len().max(1) as f64).sqrt();
    let max = all_xt.iter().copied().fold(0.0, f64::max);
    Ok(json!({
        "reached_rate": reached as f64 / n.max(1) as f64,
        "cross_track_rms_m": rms, "cross_track_max_m": max,
        "replan_ms": if replan_ms.is_empty() { Value::Null } else { json!(median(&mut replan_ms)) },
        // the spread of the same re-plans (a re-plan from a moving UGV whose stopping place has
        // no path plans twice, from there and then from its pose)
        "replan_ms_p90": if replan_ms.is_empty() { Value::Null } else { json!(p90(&mut replan_ms)) },
        "replan_ms_max": replan_ms.iter().copied().reduce(f64::max),
        "n_replans": replan_ms.len(),
        "teb_ms": if teb_ms.is_empty() { Value::Null } else { json!(median(&mut teb_ms)) },
        "n_runs": n, "runs": runs,
        "local_trajectory": if o.teb.is_some() { "teb" } else { "none (pure pursuit on the global path)" },
    }))
}
