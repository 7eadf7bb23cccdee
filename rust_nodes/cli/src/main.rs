//! snow_nav: the one command line for offline jobs (simulate, export, record, evaluate,
//! benchmark, fixtures). Evaluations print a table, or with --json one JSON object on stdout.
use anyhow::{bail, Context, Result};
use args::*;
use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use snow_common::seed::parse_range;
use snow_sim::dataset::{frames_for_seeds, DatasetConfig};
use std::path::{Path, PathBuf};

mod eval_drive;
mod eval_ekf;
mod eval_cross_track;
mod eval_flicker;
mod eval_forming;
mod eval_heading;
mod eval_map;
mod eval_plan;
mod eval_seg;
mod eval_track;
mod eval_track_at;
mod args;
mod fuzz;
mod cmd_bench;
mod cmd_eval;
mod cmd_sim;
mod costs;
mod graph;
mod link_rogue;
mod master;
mod mission;
mod render;
mod report;
mod results;
mod run_record;
mod shutdown;
mod two_hosts;

pub fn progress(n: u64, what: &str, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(n);
    pb.set_style(ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})").unwrap().progress_chars("=> "));
    pb.set_message(what.to_string());
    pb
}

fn seeds(s: &str) -> Result<Vec<u64>> {
    parse_range(s).map_err(anyhow::Error::msg)
}

fn dataset_cfg(weather: &str, fps: u32, cam: &CameraArgs) -> Result<DatasetConfig> {
    if cam.width < 16 || cam.height < 16 {
        bail!("camera must be at least 16x16");
    }
    let mut c = DatasetConfig { weather: weather.into(), frames_per_seed: fps, ..Default::default() };
    c.camera.width = cam.width;
    c.camera.height = cam.height;
    Ok(c)
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    shutdown::install();
    if cli.record.is_some() && matches!(cli.cmd, Cmd::Sim(_) | Cmd::Graph { .. } | Cmd::Fixtures { .. } | Cmd::Config { .. } | Cmd::Results { .. }) {
        bail!("--record: this command has no JSON result to record");
    }
    let recorded = std::cell::Cell::new(false);
    // the command's result, also as a run record where --record asks for one
    let keep = |r: &serde_json::Value| -> Result<()> {
        if let Some(p) = &cli.record {
            run_record::write(p, r)?;
            eprintln!("[record] {}", p.display());
        }
        recorded.set(true);
        Ok(())
    };
    match cli.cmd {
        Cmd::Sim(c) => cmd_sim::run(c)?,
        Cmd::Eval(c) => cmd_eval::run(c, &keep)?,
        Cmd::Bench(c) => cmd_bench::run(c, &keep)?,
        Cmd::Mission { seed, m, out, json } => {
            let r = mission::run(&m.opts(seed, &out, json, true)?)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                eprintln!("[mission] {}: report in {}/report.md", if r["success"].as_bool() == Some(true) { "success" } else { "FAILED" }, out.display());
            }
        }
        Cmd::Batch { seeds: s, m, out, keep_bag_heading_over, json } => {
            let seeds = seeds(&s)?;
            let r = mission::batch(&seeds, &m.opts(0, &out, json, true)?, keep_bag_heading_over, json)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                eprintln!("[batch] success rate {:.2}; {}/batch.md", r["success_rate"].as_f64().unwrap_or(0.0), out.display());
            }
        }
        Cmd::Render { bag, config, at, window, out, json } => {
            let r = render::render(&render::RenderOpts { bag, config, at, window_s: window, out: out.clone(), size: (1400, 900) })?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                for s in r["screenshots"].as_array().unwrap() {
                    eprintln!("[render] {} ({} colours)", s["png"].as_str().unwrap_or(""), s["colours"]);
                }
            }
        }
        Cmd::Graph { out, from } => {
            let dir = match from {
                Some(d) => d,
                None => graph_mission()?,
            };
            graph::draw(&dir.join("graph.dot"), &out)?;
            eprintln!("[graph] {} (and {})", out.display(), out.with_extension("dot").display());
        }
        Cmd::Fuzz { nodes, fixture, json, quiet } => {
            let r = fuzz::run(&fuzz::FuzzOpts { nodes, fixture, quiet })?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                for f in r["failing"].as_array().into_iter().flatten() {
                    eprintln!("[fuzz] failing: {}", f.as_str().unwrap_or(""));
                }
                eprintln!(
                    "[fuzz] {} cases: {} survived, {} finite, {} logged, {} recovered; {} passed",
                    r["cases"], r["survived"], r["finite"], r["logged"], r["recovered"], r["passed"]
                );
            }
        }
        Cmd::Link(LinkCmd::Rogue { with_credentials, seconds, out, json }) => {
            let r = link_rogue::run(&link_rogue::RogueOpts { with_credentials, seconds, out: out.clone() })?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                eprintln!(
                    "[link] the rogue sent {} trajectories, {} accepted; the UGV was commanded {:.2} m; ROS ports reached {}; {}/rogue.json",
                    r["rogue_messages_sent"], r["rogue_messages_accepted"], r["ugv_moved_m"].as_f64().unwrap_or(f64::NAN), r["ros_ports_reached"], out.display()
                );
            }
        }
        Cmd::Link(LinkCmd::RoguePeer { connect, user, password, seconds }) => println!("{}", link_rogue::peer(&connect, &user, &password, seconds)?),
        Cmd::Fixtures { dir, check } => fixtures(&dir, check)?,
        Cmd::Config { what, scenario } => print_config(&what, &scenario)?,
        Cmd::Results { runs, out, readme, check } => results::write(&runs, &out, &readme, check)?,
    }
    if cli.record.is_some() && !recorded.get() {
        bail!("--record: this command has no JSON result to record");
    }
    Ok(())
}

/// A short mission on the short course for `snow_nav graph`: long enough for the master to be
/// asked twice (every 20 s), with every node up; its output directory.
fn graph_mission() -> Result<PathBuf> {
    let out = std::env::temp_dir().join(format!("snow_nav_graph_{}", std::process::id()));
    let course = std::env::current_dir()?.join("config/sim_short_mission.yaml");
    let o = mission::MissionOpts {
        seed: 3,
        scenario: "default".into(),
        weather: "clear".into(),
        duration: 45.0,
        rate: 1.0,
        out: out.clone(),
        link_outages: Vec::new(),
        kills: Vec::new(),
        launch_args: vec![format!("sim_config:={}", course.display())],
        full_bag: false,
        keep_bag: false,
        quiet: false,
        render_at: Vec::new(),
        two_hosts: None,
    };
    mission::run(&o)?;
    Ok(out)
}

/// A component's defaults as YAML (`snow_nav config sim|ekf`, and `snow_nav sim config`).
fn print_config(what: &str, scenario: &str) -> Result<()> {
    let yaml = match what {
        "sim" => serde_yaml::to_string(&snow_sim::scenario::ScenarioConfig::named(scenario).map_err(anyhow::Error::msg)?)?,
        // robot_localization's defaults, by its parameter names (no input: those are numbered)
        "ekf" => serde_yaml::to_string(&snow_ekf::params::to_params(&snow_ekf::EkfConfig::default()))?,
        "mapper" => serde_yaml::to_string(&snow_map::NodeConfig::default())?,
        "planner" => serde_yaml::to_string(&snow_plan_node::PlannerParams::default())?,
        "pursuit" => serde_yaml::to_string(&snow_control_node::PursuitParams::default())?,
        "teb" => serde_yaml::to_string(&snow_plan_node::local::TebParams::default())?,
        "mission" => serde_yaml::to_string(&snow_mission_node::MissionParams::default())?,
        "link" => serde_yaml::to_string(&snow_mission_node::LinkParams::default())?,
        "link_bridge" => serde_yaml::to_string(&snow_link::BridgeParams::default())?,
        other => bail!("no configuration '{other}' (sim, ekf, mapper, planner, pursuit, teb, mission, link, link_bridge)"),
    };
    print!("{yaml}");
    Ok(())
}

fn fixtures(dir: &Path, check: bool) -> Result<()> {
    let tmp = std::env::temp_dir().join(format!("snow_nav_fixtures_{}", std::process::id()));
    let target = if check { tmp.clone() } else { dir.to_path_buf() };
    std::fs::create_dir_all(&target)?;
    let mut bad = 0;
    for f in snow_sim_node::FIXTURES {
        let path = target.join(f.file);
        let n = f.write(&path).with_context(|| format!("writing {}", path.display()))?;
        let size = std::fs::metadata(&path)?.len();
        eprintln!("{}: {n} messages, {:.2} MB ({})", f.file, size as f64 / 1e6, f.what);
        if size > 5_000_000 {
            bail!("{} is {size} bytes: fixtures must stay under 5 MB", f.file);
        }
        if check {
            match snow_sim_node::FixtureSpec::first_difference(&dir.join(f.file), &path)? {
                (_, Some(d)) => {
                    eprintln!("{}: DIFFERS from the committed bag: {d}", f.file);
                    bad += 1;
                }
                (n, None) => eprintln!("{}: identical to the committed bag ({n} messages)", f.file),
            }
        }
    }
    if check {
        std::fs::remove_dir_all(&tmp).ok();
        if bad > 0 {
            bail!("{bad} fixture(s) differ: run `snow_nav fixtures` and commit them if the change is intended");
        }
    }
    Ok(())
}
