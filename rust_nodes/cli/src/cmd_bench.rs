//! `snow_nav bench ...`: each benchmark run, its line or JSON (and run record: `keep`).
use crate::*;

pub fn run(cmd: BenchCmd, keep: &dyn Fn(&serde_json::Value) -> Result<()>) -> Result<()> {
    match cmd {
        BenchCmd::Track(BenchModelArgs { model, threads, frames, warmup, camera, json }) => {
            let cfg = dataset_cfg("mixed", 1, &camera)?;
            let model = model.unwrap_or_else(snow_track::yolo::default_model);
            let r = eval_track::bench(&model, threads, frames, warmup, &cfg)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("tracking {}x{} on {} threads ({}): median {:.1} ms detection + pose (p90 {:.1}), model {:.1} ms (p90 {:.1}), {} frames",
                    camera.width, camera.height, threads, model.display(), r["ms_per_frame"].as_f64().unwrap(), r["ms_per_frame_p90"].as_f64().unwrap(),
                    r["ms_per_frame_model"].as_f64().unwrap(), r["ms_per_frame_model_p90"].as_f64().unwrap(), frames);
            }
        }
        BenchCmd::Seg(BenchModelArgs { model, threads, frames, warmup, camera, json }) => {
            let cfg = dataset_cfg("mixed", 1, &camera)?;
            let model = model.unwrap_or_else(snow_seg::unet::default_model);
            let r = eval_seg::bench(&model, threads, frames, warmup, &cfg)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("segmentation {}x{} on {} threads ({}): median {:.1} ms end to end (p90 {:.1}), model {:.1} ms (p90 {:.1}), {} frames",
                    camera.width, camera.height, threads, model.display(), r["ms_per_frame_e2e"].as_f64().unwrap(), r["ms_per_frame_e2e_p90"].as_f64().unwrap(),
                    r["ms_per_frame"].as_f64().unwrap(), r["ms_per_frame_p90"].as_f64().unwrap(), frames);
            }
        }
        BenchCmd::Map { frames, seed, spacing, config, json } => {
            let file: snow_map::NodeConfig = match config {
                Some(p) => snow_common::config::load_yaml(&p)?,
                None => Default::default(),
            };
            let r = eval_map::bench(frames, &file.mapper, seed, spacing)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("one {}x{} depth frame into the map, one core, median of {} frames:", r["width"], r["height"], frames);
                println!("  mapper (decimation {}, {} rays, free space over the last {} m): {:.1} ms (p90 {:.1})", r["decimation"], r["rays_ours"], r["free_tail_m"], r["ms_per_frame"].as_f64().unwrap(), r["ms_per_frame_p90"].as_f64().unwrap());
                println!("  liboctomap insertPointCloud, full cloud ({} rays): {:.1} ms; discretized: {:.1} ms; decimated cloud: {:.1} ms",
                    r["rays_full"], r["insert_point_cloud_full_ms"].as_f64().unwrap(), r["insert_point_cloud_full_discretized_ms"].as_f64().unwrap(), r["insert_point_cloud_decimated_ms"].as_f64().unwrap());
            }
        }
        BenchCmd::Teb { runs, json } => {
            let cfg = snow_plan::teb::TebConfig::default();
            let (band0, obs) = snow_plan::teb::bench_band(&cfg);
            let mut ms = Vec::new();
            let mut last = None;
            for _ in 0..runs.max(1) {
                let mut b = band0.clone();
                let t0 = std::time::Instant::now();
                let st = snow_plan::teb::optimize(&mut b, &obs, &cfg);
                ms.push(t0.elapsed().as_secs_f64() * 1e3);
                last = Some((st, b));
            }
            let (st, b) = last.unwrap();
            let (h, rmin, vmax, wmax, clear, ..) = snow_plan::teb::check(&b, &obs);
            let r = json!({"poses": st.poses, "iterations": st.iterations, "runs": runs, "teb_ms": eval_seg::median(&mut ms), "teb_ms_p90": eval_seg::p90(&mut ms),
                "cost_before": st.cost_before, "cost_after": st.cost_after, "max_nonholonomic_m": h, "min_radius_m": rmin, "max_vel": vmax, "max_yaw_rate": wmax, "min_clearance_m": clear});
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("TEB: one optimisation of a {}-pose band ({} LM iterations): median {:.2} ms (p90 {:.2}) over {} runs; cost {:.2} -> {:.2}, clearance {:.2} m, min radius {:.2} m",
                    st.poses, st.iterations, r["teb_ms"].as_f64().unwrap(), r["teb_ms_p90"].as_f64().unwrap(), runs, st.cost_before, st.cost_after, clear, rmin);
            }
        }
        BenchCmd::Ekf { cycles, json } => {
            let r = report::bench_ekf(cycles)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("EKF: {:.0} predict+update cycles/s on one core ({} cycles)", r["cycles_per_s"].as_f64().unwrap(), cycles);
            }
        }
        BenchCmd::Render { seed, weather, frames, camera, json } => {
            let r = report::bench_render(seed, &weather, frames, camera.width, camera.height)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("render {}x{} ({}): {:.1} frames/s on one core, median {:.2} ms/frame over {} frames",
                    camera.width, camera.height, weather, r["render_fps"].as_f64().unwrap(), r["ms_per_frame_median"].as_f64().unwrap(), frames);
            }
        }
    }
    Ok(())
}
