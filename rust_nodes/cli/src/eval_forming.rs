//! `snow_nav eval forming`: how soon the costmap marks a drift that forms on the road. The UAV
//! hovers above the road before each seeded forming drift (where it escorts the UGV), the mapper
//! (mapper_node's library) integrates its camera, and its products are updated at the node's
//! rate. For each road cell under the drift: when the true snow depth reached the costmap's
//! lethal height, and when the costmap first said lethal there; and the road cells lethal
//! where the true snow is shallow (false alarms: the UAV flying along the road at
//! `--escort-speed` shows those of the rise rule). The UGV can only stop in front
//! of a drift that forms ahead of it if that delay is short (docs/mission.md).
use anyhow::{bail, Result};
use nalgebra::Vector3;
use serde_json::{json, Value};
use snow_map::mapper::{cost, semantic, Mapper, MapperConfig};
use snow_sim::scenario::{Output, ScenarioConfig, Sim};

use crate::eval_seg::{median, p90};

pub struct FormingEval<'a> {
    pub scenario: ScenarioConfig,
    /// The UAV hovers this far before the drift's centre along the road (m)...
    pub ahead_m: f64,
    /// ...or, when > 0, flies along the road at this speed (m/s), as it does escorting the UGV,
    /// passing that point when the drift starts to form.
    pub escort_speed: f64,
    /// Camera pose from the EKF on the simulated IMU/GPS (true) or the truth.
    pub ekf: bool,
    /// Road mask: "unet" (the shipped model), "truth", "none".
    pub mask: &'a str,
    pub model: &'a std::path::Path,
    pub threads: usize,
    /// Frames integrated per second.
    pub map_rate_hz: f64,
    /// Grid updates per second (mapper_node's update_rate_hz).
    pub update_rate_hz: f64,
    pub mapper: MapperConfig,
}

/// Per seed: the first forming drift's road cells, the delay from truth-lethal to map-lethal.
pub fn eval(seeds: &[u64], opt: &FormingEval, quiet: bool) -> Result<Value> {
    if !(opt.map_rate_hz > 0.0 && opt.update_rate_hz > 0.0) {
        bail!("--map-rate and --update-rate must be > 0");
    }
    let mut runs = Vec::new();
    let (mut all_delay, mut all_first, mut all_lag, mut all_warn, mut all_end) = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut all_caution = Vec::new();
    let pb = crate::progress(seeds.len() as u64, "forming drifts", quiet);
    for &seed in seeds {
        let mut sim = Sim::new(seed, opt.scenario.clone()).map_err(anyhow::Error::msg)?;
        let Some(d) = sim.world.drifts.iter().find(|d| !d.is_initial()).cloned() else {
            bail!("seed {seed}: the scenario has no forming drift (forming_drifts: 0?)");
        };
        let end = d.start_time + d.growth_s + 3.0;
        let cam = sim.cfg.camera.pinhole();
        let mut feed = crate::eval_map::CameraFeed::new(&sim, opt.ekf, opt.mask, opt.model, opt.threads)?;
        let mut m = Mapper::new(opt.mapper.clone()).map_err(anyhow::Error::msg)?;
        // over the road before the drift at the mission's altitude: hovering, or flying along it
        let main = sim.world.roads[0].clone();
        let s_d = main.nearest(d.x, d.y, 0.25).unwrap_or(0.0);
        let uav_at = |sim: &mut Sim, t: f64| {
            let s = s_d - opt.ahead_m + opt.escort_speed * (t - d.start_time);
            let (p, _) = main.at(s.clamp(0.0, main.length()));
            let z = sim.world.height(p[0], p[1]) + sim.cfg.uav.altitude_m;
            sim.uav_setpoint(Vector3::new(p[0], p[1], z), None);
        };
        uav_at(&mut sim, 0.0);
        // road cells lethal while the true snow there is shallow (none of the drifts' doing):
        // what a rule that marks too much costs the planner
        let mut false_cells = std::collections::HashSet::new();
        let mut false_max = 0usize;
        // ...and of those, the cells beyond the forming drift's ellipse, where no snow of it ever
        // comes (a rise zone round its crest, mapper cost.rise_zone_m, covers its edge early)
        let mut false_off = std::collections::HashSet::new();
        // ...and the road cells marked rising (mapper cost.rise_caution_m) while shallow: what
        // slows the UGV for nothing
        let mut false_rising = std::collections::HashSet::new();
        // the road cells under the drift when fully formed, deeper than lethal then
        let lethal_h = opt.mapper.cost.lethal_height_m;
        let cells: Vec<usize> = (0..m.grid.len())
            .filter(|&k| {
                let (x, y) = m.grid.center_of(k);
                sim.world.contains(x, y) && sim.world.is_road(x, y) && d.full_height * d.shape(x, y) >= lethal_h + 0.05
            })
            .collect();
        let t_true: Vec<f64> = cells
            .iter()
            .map(|&k| {
                let (x, y) = m.grid.center_of(k);
                d.start_time + d.growth_s * (lethal_h / (d.full_height * d.shape(x, y))).min(1.0)
            })
            .collect();
        let mut t_map: Vec<Option<f64>> = vec![None; cells.len()];
        let mut lag: Vec<Option<f64>> = vec![None; cells.len()];
        let (mut next_map, mut next_upd) = (0.0, 0.0);
        // the first update with one of those cells rising or lethal (what slows the UGV)
        let mut first_caution: Option<f64> = None;
        while sim.time() < end {
            sim.set_render(sim.time() + 0.1 + 1e-9 >= next_map);
            let steps = sim.step();
            feed.on_steps(&sim, &steps);
            let t = sim.time();
            for s in &steps {
                let Output::Camera(c) = &s.out else { continue };
                if t + 1e-9 < next_map {
                    continue;
                }
                next_map = t + 1.0 / opt.map_rate_hz;
                let Some((pose, mask, _)) = feed.frame(s.t, c)? else { continue };
                m.integrate(&c.frame.depth, mask.as_ref(), &cam, &pose, s.t, &[]).map_err(anyhow::Error::msg)?;
            }
            if t + 1e-9 >= next_upd {
                next_upd = t + 1.0 / opt.update_rate_hz;
                m.update_products();
                if opt.escort_speed > 0.0 {
                    uav_at(&mut sim, t);
                }
                let shallow_road = |k: usize| {
                        let (x, y) = m.grid.center_of(k);
                        // a road cell, not the UGV standing at its start, and shallow there and
                        // within 1 m round (the mapped flank of a drift is the blur of its
                        // cells, not a false alarm)
                        sim.world.contains(x, y)
                            && sim.world.is_road(x, y)
                            && (x - sim.ugv.state.x).hypot(y - sim.ugv.state.y) >= 2.0
                            && (0..9).all(|i| {
                                let a = i as f64 * std::f64::consts::FRAC_PI_4;
                                let r = if i == 8 { 0.0 } else { 1.0 };
                                sim.world.drift_depth(x + r * a.cos(), y + r * a.sin()) < 0.1
                            })
                };
                // one pass over the grid for both
                let mut now_false = Vec::new();
                for k in 0..m.cost.len() {
                    let (lethal, rising) = (m.cost[k] == cost::LETHAL, m.semantic[k] == semantic::RISING);
                    if (lethal || rising) && shallow_road(k) {
                        if lethal {
                            now_false.push(k);
                        }
                        if rising {
                            false_rising.insert(k);
                        }
                    }
                }
                false_max = false_max.max(now_false.len());
                false_off.extend(now_false.iter().copied().filter(|&k| {
                    let (x, y) = m.grid.center_of(k);
                    d.shape(x, y) <= 0.0
                }));
                false_cells.extend(now_false);
                if t < d.start_time {
                    continue;
                }
                for (i, &k) in cells.iter().enumerate() {
                    if t_map[i].is_none() && m.cost[k] == cost::LETHAL {
                        t_map[i] = Some(t);
                    }
                    if first_caution.is_none() && (m.cost[k] == cost::LETHAL || m.semantic[k] == semantic::RISING) {
                        first_caution = Some(t);
                    }
                    // how far the mapped height above ground is behind the truth when the truth
                    // turns lethal (the first update after)
                    if lag[i].is_none() && t >= t_true[i] {
                        let (x, y) = m.grid.center_of(k);
                        lag[i] = m.height_above_ground(k).map(|h| d.height_at(t) * d.shape(x, y) - h);
                    }
                }
            }
        }
        // at the end (formed): how much shallower the map has the snow than it is
        let end_lags: Vec<f64> = cells
            .iter()
            .filter_map(|&k| {
                let (x, y) = m.grid.center_of(k);
                m.height_above_ground(k).map(|h| d.full_height * d.shape(x, y) - h)
            })
            .collect();
        let mut el = end_lags.clone();
        let delays: Vec<f64> = t_map.iter().zip(&t_true).filter_map(|(m, t)| m.map(|m| m - t)).collect();
        let missed = t_map.iter().filter(|m| m.is_none()).count();
        let first_true = t_true.iter().cloned().fold(f64::INFINITY, f64::min);
        let first_map = t_map.iter().flatten().cloned().fold(f64::INFINITY, f64::min);
        let lags: Vec<f64> = lag.iter().flatten().cloned().collect();
        let first = first_map - first_true;
        // the first moment the snow anywhere on the road is deep enough to trap the UGV, and how
        // long before it the costmap said lethal somewhere on the road (negative: after)
        let stuck = sim.cfg.ugv.stuck_depth;
        let first_stuck = cells
            .iter()
            .map(|&k| {
                let (x, y) = m.grid.center_of(k);
                let full = d.full_height * d.shape(x, y);
                if full >= stuck { d.start_time + d.growth_s * stuck / full } else { f64::INFINITY }
            })
            .fold(f64::INFINITY, f64::min);
        let warning = first_stuck - first_map;
        if warning.is_finite() {
            all_warn.push(warning);
        }
        let caution_warning = first_caution.map(|t| first_stuck - t).filter(|w| w.is_finite());
        all_caution.extend(caution_warning);
        if first.is_finite() {
            all_first.push(first);
        }
        all_delay.extend(&delays);
        all_lag.extend(&lags);
        let (mut dm, mut lm) = (delays.clone(), lags.clone());
        runs.push(json!({
            "seed": seed, "road_cells": cells.len(), "missed_cells": missed,
            "start_time_s": d.start_time, "growth_s": d.growth_s, "full_height_m": d.full_height,
            "first_lethal_true_s": first_true, "first_lethal_map_s": first_map.is_finite().then_some(first_map), "first_delay_s": first.is_finite().then_some(first),
            "first_stuck_true_s": first_stuck, "warning_s": warning.is_finite().then_some(warning),
            "first_caution_map_s": first_caution, "caution_warning_s": caution_warning,
            "delay_median_s": median(&mut dm), "delay_p90_s": p90(&mut dm), "height_lag_median_m": median(&mut lm),
            "formed_lag_median_m": median(&mut el),
            "false_lethal_road_cells": false_cells.len(), "false_lethal_road_max": false_max,
            "false_lethal_off_drift_cells": false_off.len(), "false_rising_road_cells": false_rising.len(),
        }));
        all_end.extend(&end_lags);
        pb.inc(1);
    }
    pb.finish_and_clear();
    let missed: u64 = runs.iter().map(|r| r["missed_cells"].as_u64().unwrap_or(0)).sum();
    let cells: u64 = runs.iter().map(|r| r["road_cells"].as_u64().unwrap_or(0)).sum();
    Ok(json!({
        "n_runs": runs.len(), "ahead_m": opt.ahead_m, "escort_speed": opt.escort_speed,
        "false_lethal_road_cells": runs.iter().map(|r| r["false_lethal_road_cells"].as_u64().unwrap_or(0)).sum::<u64>(),
        "false_lethal_off_drift_cells": runs.iter().map(|r| r["false_lethal_off_drift_cells"].as_u64().unwrap_or(0)).sum::<u64>(), "mask": opt.mask, "camera_pose": if opt.ekf { "ekf" } else { "truth" },
        "map_rate_hz": opt.map_rate_hz, "update_rate_hz": opt.update_rate_hz, "lethal_height_m": opt.mapper.cost.lethal_height_m,
        "first_delay_median_s": median(&mut all_first.clone()),
        "warning_median_s": median(&mut all_warn.clone()), "warning_min_s": all_warn.iter().cloned().fold(f64::NAN, f64::min),
        "caution_warning_median_s": median(&mut all_caution.clone()), "caution_warning_min_s": all_caution.iter().cloned().fold(f64::NAN, f64::min),
        "false_rising_road_cells": runs.iter().map(|r| r["false_rising_road_cells"].as_u64().unwrap_or(0)).sum::<u64>(), "first_delay_max_s": all_first.iter().cloned().fold(f64::NAN, f64::max),
        "delay_median_s": median(&mut all_delay.clone()), "delay_p90_s": p90(&mut all_delay.clone()),
        "height_lag_median_m": median(&mut all_lag.clone()), "formed_lag_median_m": median(&mut all_end.clone()), "missed_fraction": if cells > 0 { missed as f64 / cells as f64 } else { f64::NAN },
        "runs": runs,
    }))
}
