//! `snow_nav eval map`: the UAV explores a seeded 200 m x 200 m world by frontiers while the
//! mapper (mapper_node's library) integrates its camera; at the end the semantic grid is scored
//! against the simulator's ground truth. And `snow_nav bench map`.
use anyhow::{bail, Result};
use nalgebra::{Isometry3, Translation3, Vector3};
use serde_json::{json, Value};
use snow_common::{frames, GridSpec, MonoImage, RgbImage};
use snow_map::mapper::{semantic, Mapper, MapperConfig};
use snow_map::{ExploreConfig, Explorer};
use snow_sim::scenario::{CameraOutput, Output, ScenarioConfig, Sim, Stamped};
use snow_sim::world::World;
use std::path::Path;
use std::time::Instant;

use crate::eval_seg::{median, p90};

pub struct MapEval<'a> {
    /// Longest flight (s); the run ends earlier when no frontier is left.
    pub max_flight_s: f64,
    /// Camera pose from the EKF on the simulated IMU/GPS (true) or the truth.
    pub ekf: bool,
    /// Road mask: "unet" (the shipped model), "truth" (the simulator's), "none".
    pub mask: &'a str,
    pub model: &'a Path,
    pub threads: usize,
    /// Frames integrated per second (the camera runs at 10 Hz).
    pub map_rate_hz: f64,
    pub weather: &'a str,
    pub mapper: MapperConfig,
    pub explore: ExploreConfig,
    /// Write the first run's semantic grid next to the truth (PNG).
    pub examples: Option<&'a Path>,
}

/// Truth per grid cell: road (not under a drift deeper than DRIFT_COVER_M at the time the
/// mapper last saw the cell, or at the end where it never did), inside the world.
struct Truth {
    road: Vec<bool>,
    inside: Vec<bool>,
}

/// The road network at the start (drifts present from the start count; the forming ones not yet).
fn road_at_start(world: &World, grid: &GridSpec) -> Vec<bool> {
    (0..grid.len()).map(|k| { let (x, y) = grid.center_of(k); world.contains(x, y) && world.is_road(x, y) }).collect()
}

fn truth(world: &World, grid: &GridSpec, start_road: &[bool], last_seen: &[f32], offset: f64, end_t: f64) -> Truth {
    let mut road = vec![false; grid.len()];
    let mut inside = vec![false; grid.len()];
    for k in 0..grid.len() {
        let (x, y) = grid.center_of(k);
        if world.contains(x, y) {
            inside[k] = true;
            let t = if last_seen[k].is_finite() { last_seen[k] as f64 - offset } else { end_t };
            road[k] = start_road[k] && forming_depth_at(world, x, y, t) < snow_sim::world::DRIFT_COVER_M as f64;
        }
    }
    Truth { road, inside }
}

/// Depth of the drifts that form during the run at (x, y), as it was at time t.
fn forming_depth_at(world: &World, x: f64, y: f64, t: f64) -> f64 {
    world.drifts.iter().filter(|d| !d.is_initial()).map(|d| d.height_at(t) * d.shape(x, y)).sum()
}

/// Depth of all drifts at (x, y) at time t (trees and rocks are not drifts).
fn drift_depth_at(world: &World, x: f64, y: f64, t: f64) -> f64 {
    if world.drift_depth(x, y) <= 0.0 {
        return 0.0;
    }
    world.drifts.iter().map(|d| d.height_at(t) * d.shape(x, y)).sum()
}

/// The camera frames as mapper_node gets them in an evaluation: the pose from the EKF on the
/// simulated IMU/GPS (or the truth) and the road mask from the U-Net (or the truth, or none).
pub struct CameraFeed {
    ekf: bool,
    mask: String,
    fuser: snow_ekf_node::uav::Localiser,
    unet: Option<snow_seg::unet::UNet>,
}

impl CameraFeed {
    pub fn new(sim: &Sim, ekf: bool, mask: &str, model: &Path, threads: usize) -> Result<CameraFeed> {
        let unet = match mask {
            "unet" => Some(snow_seg::unet::UNet::load(model, threads).map_err(anyhow::Error::msg)?),
            "truth" | "none" => None,
            other => bail!("--mask must be unet, truth or none, not '{other}'"),
        };
        Ok(CameraFeed { ekf, mask: mask.into(), fuser: crate::eval_ekf::fuser_for(&sim.cfg, &snow_ekf::EkfConfig::uav()), unet })
    }

    /// The simulator's outputs of one step into the EKF.
    pub fn on_steps(&mut self, sim: &Sim, steps: &[Stamped]) {
        if self.ekf {
            for s in steps {
                for msg in snow_sim_node::to_ros(sim, s, false) {
                    crate::eval_ekf::feed(&mut self.fuser, &msg);
                }
            }
            self.fuser.process();
        }
    }

    /// The EKF's position now (None: truth poses, or not initialised).
    pub fn position_at(&self, t: f64) -> Option<Vector3<f64>> {
        if self.ekf { self.fuser.estimate_at(t).map(|e| e.position) } else { None }
    }

    /// One frame's camera pose and mask, and the U-Net's time (ms) where it ran; None while the
    /// EKF has no estimate for it.
    pub fn frame(&mut self, t: f64, c: &CameraOutput) -> Result<Option<(Isometry3<f64>, Option<MonoImage>, Option<f64>)>> {
        let pose = if self.ekf {
            match self.fuser.estimate_at(t) {
                Some(e) => Isometry3::from_parts(Translation3::from(e.position), e.orientation) * frames::base_to_optical(),
                None => return Ok(None),
            }
        } else {
            c.world_from_optical
        };
        let (mask, ms) = match (self.mask.as_str(), self.unet.as_mut()) {
            ("truth", _) => (Some(c.frame.mask.clone()), None),
            (_, Some(u)) => {
                let t0 = Instant::now();
                let mk = u.segment(&c.frame.rgb).map_err(anyhow::Error::msg)?;
                (Some(mk), Some(t0.elapsed().as_secs_f64() * 1e3))
            }
            _ => (None, None),
        };
        Ok(Some((pose, mask, ms)))
    }
}

pub fn eval(seeds: &[u64], opt: &MapEval, quiet: bool) -> Result<Value> {
    if !(opt.map_rate_hz > 0.0) {
        bail!("--map-rate must be > 0");
    }
    let mut runs = Vec::new();
    let (mut ms, mut prod_ms, mut front_ms, mut seg_ms) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let pb = crate::progress((seeds.len() as f64 * opt.max_flight_s) as u64, "exploring", quiet);
    for (ri, &seed) in seeds.iter().enumerate() {
        let sc = ScenarioConfig { duration_s: opt.max_flight_s + 5.0, weather: opt.weather.into(), ..ScenarioConfig::named("default").map_err(anyhow::Error::msg)? };
        let mut sim = Sim::new(seed, sc).map_err(anyhow::Error::msg)?;
        let cam = sim.cfg.camera.pinhole();
        let mut feed = CameraFeed::new(&sim, opt.ekf, opt.mask, opt.model, opt.threads)?;
        let mut m = Mapper::new(opt.mapper.clone()).map_err(anyhow::Error::msg)?;
        let mut ex = Explorer::new(opt.explore.clone());
        let start_road = road_at_start(&sim.world, &m.grid);
        let road_cells: Vec<usize> = (0..m.grid.len()).filter(|&k| start_road[k]).collect();
        let (mut next_map, mut next_plan) = (0.0, 0.0);
        let (mut t95, mut flight_s) = (None, None);
        let mut path: Vec<(f64, f64)> = Vec::new();
        let mut dist = 0.0;
        let mut last_p = sim.uav.state.p;
        let mut hold_z: Option<f64> = None;
        while sim.time() < opt.max_flight_s {
            // render only the frames that will be mapped
            sim.set_render(sim.time() + 0.1 + 1e-9 >= next_map);
            let steps = sim.step();
            feed.on_steps(&sim, &steps);
            let t = sim.time();
            dist += (sim.uav.state.p - last_p).xy().norm();
            last_p = sim.uav.state.p;
            for s in &steps {
                let Output::Camera(c) = &s.out else { continue };
                if t + 1e-9 < next_map {
                    continue;
                }
                next_map = t + 1.0 / opt.map_rate_hz;
                let Some((pose, mask, seg)) = feed.frame(s.t, c)? else { continue };
                seg_ms.extend(seg);
                let st = m.integrate(&c.frame.depth, mask.as_ref(), &cam, &pose, s.t, &[]).map_err(anyhow::Error::msg)?;
                ms.push(st.ms);
            }
            if t + 1e-9 >= next_plan {
                next_plan = t + 1.0;
                let t0 = Instant::now();
                m.update_products();
                prod_ms.push(t0.elapsed().as_secs_f64() * 1e3);
                let seen = road_cells.iter().filter(|&&k| m.semantic[k] != semantic::UNEXPLORED).count();
                if t95.is_none() && seen as f64 >= 0.95 * road_cells.len() as f64 {
                    t95 = Some(t);
                }
                let me = feed.position_at(sim.time() + sim.cfg.time_offset_s);
                let p = me.unwrap_or(sim.uav.state.p);
                path.push((p.x, p.y));
                let t1 = Instant::now();
                match ex.update(&m.semantic, &m.grid, (p.x, p.y), t) {
                    Some(g) => {
                        // explorer_node holds the altitude the UAV had when exploration started
                        let z = *hold_z.get_or_insert(p.z);
                        sim.uav_setpoint(Vector3::new(g.0, g.1, z), None);
                    }
                    None if ex.done => {
                        flight_s = Some(t);
                        front_ms.push(t1.elapsed().as_secs_f64() * 1e3);
                        break;
                    }
                    None => {}
                }
                front_ms.push(t1.elapsed().as_secs_f64() * 1e3);
                pb.inc(1);
            }
        }
        m.update_products();
        let end_t = sim.time();
        let tr = truth(&sim.world, &m.grid, &start_road, &m.last_seen, sim.cfg.time_offset_s, end_t);
        // scores over the world
        let (mut inter, mut uni, mut inter_w, mut uni_w) = (0usize, 0usize, 0usize, 0usize);
        let (mut seen_road, mut drift_n, mut drift_hit, mut drift_marked, mut drift_marked_ok) = (0usize, 0usize, 0usize, 0usize, 0usize);
        let mut observed = 0usize;
        let mut missed = [0usize; 3]; // road taken for: ground, drift, obstacle
        let inside_n = tr.inside.iter().filter(|&&b| b).count();
        for k in 0..m.grid.len() {
            if !tr.inside[k] {
                continue;
            }
            let s = m.semantic[k];
            let obs = s != semantic::UNEXPLORED;
            let pr = s == semantic::ROAD;
            let gt = tr.road[k];
            observed += obs as usize;
            if obs && gt && !pr {
                match s {
                    semantic::GROUND => missed[0] += 1,
                    semantic::DRIFT => missed[1] += 1,
                    _ => missed[2] += 1,
                }
            }
            if obs {
                inter += (pr && gt) as usize;
                uni += (pr || gt) as usize;
                seen_road += start_road[k] as usize;
            }
            inter_w += (pr && gt) as usize;
            uni_w += (pr || gt) as usize;
            let raised = s == semantic::DRIFT || s == semantic::OBSTACLE;
            if obs {
                let (x, y) = m.grid.center_of(k);
                let depth_then = drift_depth_at(&sim.world, x, y, m.last_seen[k] as f64 - sim.cfg.time_offset_s);
                if depth_then > opt.mapper.drift_height_m + 0.1 {
                    drift_n += 1;
                    drift_hit += raised as usize;
                }
                if s == semantic::DRIFT {
                    drift_marked += 1;
                    // raised snow, or the flank of a tree or rock (their footprint + a cell)
                    let w = &sim.world;
                    let on_object = w.trees.iter().any(|t| (t.x - x).hypot(t.y - y) < t.radius + 0.25)
                        || w.rocks.iter().any(|o| (o.x - x).hypot(o.y - y) < o.radius + 0.25);
                    drift_marked_ok += (depth_then > 0.15 || on_object) as usize;
                }
            }
        }
        let ratio = |a: usize, b: usize| if b == 0 { f64::NAN } else { a as f64 / b as f64 };
        if ri == 0 {
            if let Some(p) = opt.examples {
                picture(&m, &tr, &path, p)?;
            }
        }
        runs.push(json!({
            "seed": seed,
            "road_coverage": ratio(seen_road, road_cells.len()),
            "grid_road_iou": ratio(inter, uni),
            "grid_road_iou_world": ratio(inter_w, uni_w),
            "drift_recall": ratio(drift_hit, drift_n), "drift_cells": drift_n,
            "drift_precision": ratio(drift_marked_ok, drift_marked),
            "area_observed": ratio(observed, inside_n),
            "flight_time_s": flight_s.unwrap_or(end_t), "explored": flight_s.is_some(),
            "time_to_95_road_s": t95, "distance_m": dist,
            "frames": m.frames, "octree_nodes": m.tree.size(), "octree_mb": m.tree.memory_bytes() as f64 / 1e6,
            "blacklisted": ex.blacklist.len(),
            "road_missed_as": {"ground": missed[0], "drift": missed[1], "obstacle": missed[2]},
            "road_false_cells": uni - inter - missed.iter().sum::<usize>(),
        }));
    }
    pb.finish_and_clear();
    let mean = |key: &str| {
        let v: Vec<f64> = runs.iter().filter_map(|r| r[key].as_f64()).filter(|x| x.is_finite()).collect();
        if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 }
    };
    let worst = |key: &str| runs.iter().filter_map(|r| r[key].as_f64()).fold(f64::NAN, f64::min);
    Ok(json!({
        "road_coverage": mean("road_coverage"), "road_coverage_min": worst("road_coverage"),
        "grid_road_iou": mean("grid_road_iou"), "grid_road_iou_min": worst("grid_road_iou"),
        "grid_road_iou_world": mean("grid_road_iou_world"),
        "drift_recall": mean("drift_recall"), "drift_precision": mean("drift_precision"),
        "flight_time_s": mean("flight_time_s"), "time_to_95_road_s": mean("time_to_95_road_s"),
        "area_observed": mean("area_observed"),
        "ms_per_frame": median(&mut ms), "ms_per_frame_p90": p90(&mut ms),
        "products_ms": median(&mut prod_ms), "products_ms_p90": p90(&mut prod_ms),
        "frontier_ms": median(&mut front_ms), "segmentation_ms": if seg_ms.is_empty() { Value::Null } else { json!(median(&mut seg_ms)) },
        "n_runs": runs.len(), "mask": opt.mask, "camera_pose": if opt.ekf { "ekf" } else { "truth" },
        "weather": opt.weather, "map_rate_hz": opt.map_rate_hz, "resolution": opt.mapper.grid_resolution,
        "decimation": opt.mapper.decimation, "free_tail_m": opt.mapper.free_tail_m,
        "runs": runs,
    }))
}

/// Semantic grid | truth, with the UAV's track, one pixel per cell.
fn picture(m: &Mapper, tr: &Truth, path: &[(f64, f64)], out: &Path) -> Result<()> {
    let g = &m.grid;
    let (w, h) = (g.width as u32, g.height as u32);
    let mut a = RgbImage::new(w, h);
    let mut b = RgbImage::new(w, h);
    for k in 0..g.len() {
        let (ix, iy) = (k % g.width, k / g.width);
        let o = ((h as usize - 1 - iy) * g.width + ix) * 3; // north up
        let c = semantic::colour(m.semantic[k]);
        a.data[o..o + 3].copy_from_slice(&c);
        let t = if !tr.inside[k] { [40, 40, 40] } else if tr.road[k] { semantic::colour(semantic::ROAD) } else { semantic::colour(semantic::GROUND) };
        b.data[o..o + 3].copy_from_slice(&t);
    }
    for &(x, y) in path {
        if let Some((ix, iy)) = g.cell(x, y) {
            for d in 0..2usize {
                let o = ((h as usize - 1 - iy) * g.width + (ix + d).min(g.width - 1)) * 3;
                a.data[o..o + 3].copy_from_slice(&[220, 30, 200]);
            }
        }
    }
    snow_common::image::hstack(&[&a, &b], 6).save_png(out)
}

/// One 320x240 depth frame integrated: the mapper's own (decimated, free space over the last
/// free_tail_m) and liboctomap's insertPointCloud on the full cloud and on the decimated one,
/// each into a map that already holds the area (the steady state of a flight).
pub fn bench(frames: u32, cfg: &MapperConfig, seed: u64, spacing_s: f64) -> Result<Value> {
    use snow_map::octree::OcTree;
    let sc = ScenarioConfig::named("default").map_err(anyhow::Error::msg)?;
    let mut sim = Sim::new(seed, sc).map_err(anyhow::Error::msg)?;
    let cam = sim.cfg.camera.pinhole();
    // frames along the UAV's scripted lanes, `spacing_s` apart (0.1: every camera frame)
    let every = ((spacing_s / 0.1).round() as u64).max(1);
    let mut shots = Vec::new();
    let mut k = 0u64;
    while shots.len() < 60 {
        for s in sim.step() {
            if let Output::Camera(c) = s.out {
                k += 1;
                if k % every == 0 {
                    shots.push((c.frame.depth.clone(), c.frame.mask.clone(), c.world_from_optical, s.t));
                }
            }
        }
    }
    let cloud = |d: &snow_common::DepthImage, pose: &Isometry3<f64>, step: usize| -> Vec<[f64; 3]> {
        let mut v = Vec::new();
        for y in (step / 2..d.height as usize).step_by(step) {
            for x in (step / 2..d.width as usize).step_by(step) {
                let z = d.data[y * d.width as usize + x];
                if z.is_finite() && z > 0.0 {
                    let po = cam.back_project(x as f64 + 0.5, y as f64 + 0.5, z as f64);
                    let r = po.coords.norm();
                    if r >= cfg.min_range_m && r <= cfg.max_range_m {
                        let p = pose * po;
                        v.push([p.x, p.y, p.z]);
                    }
                }
            }
        }
        v
    };
    let mut m = Mapper::new(cfg.clone()).map_err(anyhow::Error::msg)?;
    let mut full = OcTree::new(cfg.resolution, &cfg.sensor_model).map_err(anyhow::Error::msg)?;
    let mut dec = OcTree::new(cfg.resolution, &cfg.sensor_model).map_err(anyhow::Error::msg)?;
    let (mut t_ours, mut t_full, mut t_dec, mut t_full_disc) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut rays_full, mut rays_dec) = (0usize, 0usize);
    let (mut t_oct, mut voxels) = (Vec::new(), Vec::new());
    for i in 0..frames as usize {
        let (d, mk, pose, t) = &shots[i % shots.len()];
        let st = m.integrate(d, Some(mk), &cam, pose, *t, &[]).map_err(anyhow::Error::msg)?;
        t_ours.push(st.ms);
        t_oct.push(st.octree_ms);
        voxels.push(st.scan.updated_voxels as f64);
        let o = pose.translation.vector;
        let cf = cloud(d, pose, 1);
        let cd = cloud(d, pose, cfg.decimation);
        rays_full = cf.len();
        rays_dec = cd.len();
        let t0 = Instant::now();
        full.insert_point_cloud(&cf, [o.x, o.y, o.z], cfg.max_range_m, false, false);
        t_full.push(t0.elapsed().as_secs_f64() * 1e3);
        let t0 = Instant::now();
        dec.insert_point_cloud(&cd, [o.x, o.y, o.z], cfg.max_range_m, false, false);
        t_dec.push(t0.elapsed().as_secs_f64() * 1e3);
        if i < 10 {
            let mut tmp = OcTree::new(cfg.resolution, &cfg.sensor_model).map_err(anyhow::Error::msg)?;
            let t0 = Instant::now();
            tmp.insert_point_cloud(&cf, [o.x, o.y, o.z], cfg.max_range_m, false, true);
            t_full_disc.push(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    let t0 = Instant::now();
    let changed = m.update_products();
    let prod = t0.elapsed().as_secs_f64() * 1e3;
    Ok(json!({
        "frames": frames, "frame_spacing_s": every as f64 * 0.1, "width": cam.width, "height": cam.height, "threads": 1,
        "decimation": cfg.decimation, "free_tail_m": cfg.free_tail_m, "resolution": cfg.resolution,
        "rays_ours": rays_dec, "rays_full": rays_full,
        // the mean is what a node's CPU per frame over a mission is set beside (one thread:
        // wall time is CPU time)
        "ms_per_frame_mean": t_ours.iter().sum::<f64>() / t_ours.len().max(1) as f64,
        "ms_per_frame": median(&mut t_ours), "ms_per_frame_p90": p90(&mut t_ours),
        "octree_ms": median(&mut t_oct), "voxels_updated": median(&mut voxels),
        "insert_point_cloud_full_ms": median(&mut t_full),
        "insert_point_cloud_full_discretized_ms": median(&mut t_full_disc),
        "insert_point_cloud_decimated_ms": median(&mut t_dec),
        "products_ms_after_run": prod, "changed_cells_after_run": changed.len(),
    }))
}
