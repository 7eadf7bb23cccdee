//! `snow_nav sim ...`: datasets, bags and pictures from the simulator.
use crate::*;

pub fn run(cmd: SimCmd) -> Result<()> {
    match cmd {
        SimCmd::Export { seeds: s, weather, frames_per_seed, camera, out } => {
            let seeds = seeds(&s)?;
            let cfg = dataset_cfg(&weather, frames_per_seed, &camera)?;
            let pb = progress(seeds.len() as u64, "exporting seeds", false);
            let frames = frames_for_seeds(&seeds, &cfg, &|| pb.inc(1)).map_err(anyhow::Error::msg)?;
            pb.finish_and_clear();
            for d in ["images", "depth", "masks", "labels"] {
                std::fs::create_dir_all(out.join(d))?;
            }
            let mut meta = String::new();
            for f in &frames {
                let name = format!("s{:06}_f{:02}", f.meta.seed, f.meta.index);
                f.rgb.save_png(&out.join("images").join(format!("{name}.png")))?;
                f.depth.save_png_mm(&out.join("depth").join(format!("{name}.png")))?;
                f.mask.save_png(&out.join("masks").join(format!("{name}.png")))?;
                std::fs::write(out.join("labels").join(format!("{name}.txt")), f.yolo_label())?;
                meta.push_str(&serde_json::to_string(&json!({"name": name, "meta": f.meta}))?);
                meta.push('\n');
            }
            std::fs::write(out.join("meta.jsonl"), meta)?;
            let abs = std::fs::canonicalize(&out)?;
            std::fs::write(out.join("data.yaml"), format!("# YOLOv5 dataset (snow_nav sim export --seeds {s} --weather {weather})\npath: {}\ntrain: images\nval: images\nnames:\n  0: ugv\n", abs.display()))?;
            eprintln!("wrote {} frames to {}", frames.len(), out.display());
        }
        SimCmd::Record { seed, scenario, weather, duration, camera_rate, camera, no_camera, no_truth, out } => {
            let mut cfg = snow_sim::scenario::ScenarioConfig::named(&scenario).map_err(anyhow::Error::msg)?;
            cfg.weather = weather;
            cfg.camera.width = camera.width;
            cfg.camera.height = camera.height;
            cfg.camera.rate_hz = camera_rate;
            let mut sim = snow_sim::scenario::Sim::new(seed, cfg).map_err(anyhow::Error::msg)?;
            sim.set_render(!no_camera);
            let mut bag = snow_msgs::bag::BagWriter::create(&out)?;
            let pb = progress((duration * 10.0).round() as u64, "recording", false);
            let n = snow_sim_node::record(&mut sim, &mut bag, duration, !no_truth, &mut |t| pb.set_position((t * 10.0) as u64))?;
            bag.finish()?;
            pb.finish_and_clear();
            eprintln!("wrote {n} messages ({duration} s of sim time) to {}", out.display());
        }
        SimCmd::Picture { seed, weather, camera, out } => {
            let img = report::picture(seed, &weather, camera.width, camera.height)?;
            img.save_png(&out)?;
            eprintln!("wrote {}", out.display());
        }
        SimCmd::Config { scenario } => print_config("sim", &scenario)?,
        SimCmd::Report { bag, out, json } => report::bag_report(&bag, &out, json)?,
    }
    Ok(())
}
