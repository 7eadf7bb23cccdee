//! snow_nav: the one command line for offline jobs (simulate, export, record, evaluate,
//! benchmark, fixtures). Evaluations print a table, or with --json one JSON object on stdout.
use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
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
mod costs;
mod graph;
mod master;
mod mission;
mod render;
mod report;
mod results;
mod run_record;

#[derive(Parser)]
#[command(name = "snow_nav", version, about = "snow_nav offline jobs: simulator, datasets, bags, evaluation, benchmarks")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
    /// Also write the command's result as a run record: its JSON with the command line, the
    /// commit, the machine and the date (docs/runs/*.json, which `snow_nav results` reads).
    /// For the commands with a JSON result (eval, bench, mission, batch, render).
    #[arg(long, global = true, value_name = "FILE")]
    record: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Cmd {
    /// The simulator: export datasets, record bags, pictures, its default config.
    #[command(subcommand)]
    Sim(SimCmd),
    /// Evaluations on held-out seeds.
    #[command(subcommand)]
    Eval(EvalCmd),
    /// Benchmarks.
    #[command(subcommand)]
    Bench(BenchCmd),
    /// Print a component's default configuration as YAML: sim (scenario), ekf, mapper, planner, pursuit, teb, mission, link.
    Config {
        what: String,
        #[arg(long, default_value = "default")]
        scenario: String,
    },
    /// Run the whole mission (launch/mission.launch) under a private roscore, headless, recorded,
    /// and write its report (report.json, report.md, map.png, errors.png, link.png) to --out.
    Mission {
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[command(flatten)]
        m: MissionArgs,
        #[arg(long, default_value = "out/mission")]
        out: PathBuf,
        /// Print the report as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Missions over many seeds (one report each under --out/seed_N) and their aggregate
    /// (batch.json, batch.md).
    Batch {
        #[arg(long, default_value = "1..21")]
        seeds: String,
        #[command(flatten)]
        m: MissionArgs,
        #[arg(long, default_value = "out/batch")]
        out: PathBuf,
        /// Keep the bag of a successful run too when its tracked UGV heading was off by more
        /// than this (deg, at its worst): to look into with `snow_nav eval heading`.
        #[arg(long)]
        keep_bag_heading_over: Option<f64>,
        #[arg(long)]
        json: bool,
    },
    /// rviz under Xvfb with a config, against a bag or a live mission, and PNG screenshots.
    Render {
        /// The bag (played a few seconds up to each time); without it, the live master of
        /// ROS_MASTER_URI.
        #[arg(long)]
        bag: Option<PathBuf>,
        #[arg(long, default_value = "rviz/snow_nav.rviz")]
        config: PathBuf,
        /// Times: seconds from the bag's start, or wall seconds from now (live). Comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "10")]
        at: Vec<f64>,
        /// Seconds of bag played before each time.
        #[arg(long, default_value_t = 6.0)]
        window: f64,
        #[arg(long, default_value = "out/render")]
        out: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// The node / topic / frame diagram of launch/mission.launch as it runs (the master's
    /// system state and the TF tree of a short mission), drawn by Graphviz as SVG, its DOT beside.
    Graph {
        #[arg(long, default_value = "docs/images/graph.svg")]
        out: PathBuf,
        /// Draw a mission's graph.dot (in its --out directory) instead of running one.
        #[arg(long)]
        from: Option<PathBuf>,
    },
    /// The table of current results: a row per goal, its figure read from the run records
    /// (docs/runs/*.json: the eval, bench and batch commands' --record), with the command, the
    /// commit and the date it was measured at, written to docs/results.md (or --check it).
    Results {
        #[arg(long, default_value = "docs/runs")]
        runs: PathBuf,
        #[arg(long, default_value = "docs/results.md")]
        out: PathBuf,
        /// Fail where the file is not what the records give, instead of writing it.
        #[arg(long)]
        check: bool,
    },
    /// Regenerate the fixture bags of tests/fixtures (or --check them).
    Fixtures {
        #[arg(long, default_value = "tests/fixtures")]
        dir: PathBuf,
        /// Regenerate into a temporary directory and compare message by message.
        #[arg(long)]
        check: bool,
    },
}

#[derive(Args, Clone)]
struct MissionArgs {
    #[arg(long, default_value = "default")]
    scenario: String,
    #[arg(long, default_value = "clear")]
    weather: String,
    /// Sim seconds at most (the mission ends when the UGV is at the goal).
    #[arg(long, default_value_t = 400.0)]
    duration: f64,
    /// Sim seconds per wall second.
    #[arg(long, default_value_t = 1.0)]
    rate: f64,
    /// Link outages START:DURATION (sim s), repeatable.
    #[arg(long = "link-outage", value_parser = parse_pair)]
    link_outages: Vec<(f64, f64)>,
    /// Kill a node NAME@SECONDS (wall time after the launch); the launch respawns it. Repeatable.
    #[arg(long = "kill")]
    kills: Vec<String>,
    /// Extra roslaunch arguments name:=value, repeatable.
    #[arg(long = "arg")]
    launch_args: Vec<String>,
    /// Keep the camera images in the bag (large).
    #[arg(long)]
    full_bag: bool,
    /// Delete the bag after the report (batch: the bags of failed runs are kept without it, the
    /// successful runs' always deleted).
    #[arg(long)]
    drop_bag: bool,
    /// Render rviz/snow_nav.rviz from the bag at these times (s from its start, comma-separated)
    /// into OUT/render, shown in the report.
    #[arg(long, value_delimiter = ',')]
    render_at: Vec<f64>,
}

fn parse_pair(s: &str) -> std::result::Result<(f64, f64), String> {
    let (a, b) = s.split_once(':').ok_or("expected START:DURATION")?;
    Ok((a.parse().map_err(|e| format!("{e}"))?, b.parse().map_err(|e| format!("{e}"))?))
}

impl MissionArgs {
    fn opts(&self, seed: u64, out: &Path, quiet: bool, keep_bag: bool) -> Result<mission::MissionOpts> {
        let kills = self
            .kills
            .iter()
            .map(|k| {
                let (n, t) = k.split_once('@').context("--kill NAME@SECONDS")?;
                Ok((n.to_string(), t.parse::<f64>()?))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(mission::MissionOpts {
            seed,
            scenario: self.scenario.clone(),
            weather: self.weather.clone(),
            duration: self.duration,
            rate: self.rate,
            out: out.to_path_buf(),
            link_outages: self.link_outages.iter().map(|&(a, b)| [a, b]).collect(),
            kills,
            launch_args: self.launch_args.clone(),
            full_bag: self.full_bag,
            keep_bag: keep_bag && !self.drop_bag,
            quiet,
            render_at: self.render_at.clone(),
        })
    }
}

#[derive(Args, Clone)]
struct CameraArgs {
    #[arg(long, default_value_t = 320)]
    width: u32,
    #[arg(long, default_value_t = 240)]
    height: u32,
}

/// A held-out image set: seeds, conditions, frames per seed, camera size.
#[derive(Args, Clone)]
struct HeldOutArgs {
    #[arg(long, default_value = "10000..10075")]
    seeds: String,
    /// test (the held-out cycle of conditions), mixed, or a preset.
    #[arg(long, default_value = "test")]
    weather: String,
    #[arg(long, default_value_t = 4)]
    frames_per_seed: u32,
    #[command(flatten)]
    camera: CameraArgs,
}

#[derive(Subcommand)]
enum SimCmd {
    /// Export a dataset: images/ (RGB PNG), depth/ (16-bit PNG, mm), masks/ (road = 255),
    /// labels/ (UGV boxes, YOLO txt), meta.jsonl (poses, K, weather) and data.yaml.
    Export {
        #[arg(long, default_value = "0..95")]
        seeds: String,
        /// mixed (training distribution), test (held-out cycle), or a preset.
        #[arg(long, default_value = "mixed")]
        weather: String,
        #[arg(long, default_value_t = 1)]
        frames_per_seed: u32,
        #[command(flatten)]
        camera: CameraArgs,
        #[arg(long)]
        out: PathBuf,
    },
    /// Run a scenario and write every topic straight to a rosbag (no master needed).
    Record {
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long, default_value = "default")]
        scenario: String,
        #[arg(long, default_value = "clear")]
        weather: String,
        #[arg(long, default_value_t = 20.0)]
        duration: f64,
        #[arg(long, default_value_t = 10.0)]
        camera_rate: f64,
        #[command(flatten)]
        camera: CameraArgs,
        /// IMU, GPS and truth only.
        #[arg(long)]
        no_camera: bool,
        /// Leave out the /sim/ ground-truth topics.
        #[arg(long)]
        no_truth: bool,
        #[arg(long)]
        out: PathBuf,
    },
    /// One frame's RGB, depth and road mask side by side as a PNG.
    Picture {
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long, default_value = "clear")]
        weather: String,
        #[command(flatten)]
        camera: CameraArgs,
        #[arg(long)]
        out: PathBuf,
    },
    /// Print the default scenario configuration (YAML; the documented defaults).
    Config {
        #[arg(long, default_value = "default")]
        scenario: String,
    },
    /// Summarise a recorded bag: topics, counts, rates, a picture, Otsu on the fly.
    Report {
        #[arg(long)]
        bag: PathBuf,
        #[arg(long)]
        out: PathBuf,
        #[arg(long)]
        json: bool,
    },
}


/// How the evaluated mapper gets its camera frames (eval map, eval forming).
#[derive(Args, Clone)]
struct FeedArgs {
    /// Road mask: unet (the shipped model), truth (the simulator's) or none.
    #[arg(long, default_value = "unet")]
    mask: String,
    /// ONNX model for --mask unet (default: models/road_unet.onnx).
    #[arg(long)]
    model: Option<PathBuf>,
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Camera pose: ekf (the EKF on the simulated IMU/GPS) or truth.
    #[arg(long, default_value = "ekf")]
    camera_pose: String,
}

impl FeedArgs {
    /// EKF poses (true) or true ones, and the model.
    fn resolve(&self) -> Result<(bool, PathBuf)> {
        let ekf = match self.camera_pose.as_str() {
            "ekf" => true,
            "truth" => false,
            other => bail!("--camera-pose must be ekf or truth, not '{other}'"),
        };
        Ok((ekf, self.model.clone().unwrap_or_else(snow_seg::unet::default_model)))
    }
}

#[derive(Subcommand)]
enum EvalCmd {
    /// Otsu thresholding of the grey image against the ground-truth road mask.
    Otsu {
        #[command(flatten)]
        set: HeldOutArgs,
        #[arg(long)]
        json: bool,
    },
    /// The road U-Net (segmentation_node's library) against the ground-truth road masks, per
    /// condition, with the Otsu baseline on the same frames.
    Seg {
        #[command(flatten)]
        set: HeldOutArgs,
        /// ONNX model (default: models/road_unet.onnx).
        #[arg(long)]
        model: Option<PathBuf>,
        /// ONNX Runtime threads.
        #[arg(long, default_value_t = 2)]
        threads: usize,
        /// Boundary F1 match distance (pixels).
        #[arg(long, default_value_t = 3.0)]
        boundary_tol_px: f64,
        /// Road probability threshold (default: the shipped model's, as segmentation_node's).
        #[arg(long)]
        threshold: Option<f64>,
        /// Write a PNG of one frame per condition: RGB | truth | U-Net | Otsu.
        #[arg(long)]
        examples: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// The UGV detector (mAP@0.5, mAP@0.5:0.95 as YOLOv5's val.py) and the depth pose
    /// (Algorithm 1: robust and as the paper) on held-out frames against ground truth.
    Track {
        #[command(flatten)]
        set: HeldOutArgs,
        /// ONNX model in YOLOv5's export layout (default: models/ugv_yolov5n.onnx).
        #[arg(long)]
        model: Option<PathBuf>,
        #[arg(long, default_value_t = 2)]
        threads: usize,
        /// Confidence and NMS IoU of the detections the pose uses (YOLOv5's detect defaults).
        #[arg(long, default_value_t = 0.25)]
        conf: f64,
        #[arg(long, default_value_t = 0.45)]
        iou: f64,
        /// Confidence floor of the detections scored for mAP (YOLOv5's val.py: 0.001).
        #[arg(long, default_value_t = 0.001)]
        map_conf: f64,
        /// Take the pose from the ground-truth boxes (the pose alone, without the detector).
        #[arg(long)]
        truth_boxes: bool,
        /// Closed-loop tracking runs (one per seed; "" = none): pos_rms_m and yaw_rms_deg come
        /// from them, the still frames' pose errors are under "still_pose".
        #[arg(long, default_value = "1..4")]
        drive_seeds: String,
        #[arg(long, default_value_t = 60.0)]
        drive_duration: f64,
        /// Where the tracker's TF odom <- uav/base_link comes from in the runs: ekf (the whole
        /// chain, as in the mission) or truth (the tracker alone).
        #[arg(long, default_value = "ekf")]
        camera_pose: String,
        #[arg(long, default_value = "mixed")]
        drive_weather: String,
        /// Write tracker_node's debug image (box, heading) of four frames of the first run.
        #[arg(long)]
        examples: Option<PathBuf>,
        /// tracker_node's parameter file (as config/tracker.yaml): its `pose` for the still
        /// frames' robust method, all of it for the runs; default: the built-in defaults.
        #[arg(long)]
        tracker_config: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Mapping with frontier exploration: the UAV explores each seeded 200 m x 200 m world, the
    /// mapper integrates its camera; the semantic grid is scored against the ground truth.
    Map {
        #[arg(long, default_value = "1..4")]
        seeds: String,
        /// Longest flight (s); a run ends when no frontier is left.
        #[arg(long, default_value_t = 1200.0)]
        max_flight: f64,
        #[command(flatten)]
        feed: FeedArgs,
        /// Frames integrated per second (the camera gives 10).
        #[arg(long, default_value_t = 2.0)]
        map_rate: f64,
        #[arg(long, default_value = "clear")]
        weather: String,
        /// Mapper parameters (YAML as mapper_node's); default: config/mapper.yaml's values.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Write the first run's semantic grid beside the truth (PNG).
        #[arg(long)]
        examples: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// Drifts forming on the road: the UAV hovers above the road before each seeded forming
    /// drift, the mapper integrates its camera; per road cell under the drift, the delay from the
    /// true snow reaching the lethal height to the costmap marking it lethal.
    Forming {
        #[arg(long, default_value = "1..11")]
        seeds: String,
        /// Scenario YAML (as sim_node's ~config); default: config/sim_short_mission.yaml.
        #[arg(long)]
        sim_config: Option<PathBuf>,
        /// The UAV hovers this far before the drift's centre along the road (m).
        #[arg(long, default_value_t = 8.0)]
        ahead: f64,
        /// Instead of hovering, the UAV flies along the road at this speed (m/s, as escorting
        /// the UGV), --ahead m before the drift's centre when it starts to form.
        #[arg(long, default_value_t = 0.0)]
        escort_speed: f64,
        #[command(flatten)]
        feed: FeedArgs,
        /// Frames integrated per second (the mission's mapper gets about 5).
        #[arg(long, default_value_t = 5.0)]
        map_rate: f64,
        /// Grid updates per second (mapper_node's node.update_rate_hz).
        #[arg(long, default_value_t = 2.0)]
        update_rate: f64,
        /// Mapper parameters (YAML as mapper_node's); default: config/mapper.yaml's values.
        #[arg(long)]
        config: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// The global planner on a recorded mission's costmap at one moment (/map/costmap +
    /// /map/updates up to then), from the UGV's tracked pose to the goal, --tries times: how
    /// often RRT* finds a way in --time s (`snow_nav mission` keeps its bag; a batch keeps the
    /// failed runs').
    PlanAt {
        #[arg(long)]
        bag: PathBuf,
        /// Seconds from the bag's start.
        #[arg(long)]
        at: f64,
        /// Goal x,y,yaw (odom); default: the last /ugv/goal before --at.
        #[arg(long, value_delimiter = ',', num_args = 3, allow_negative_numbers = true)]
        goal: Option<Vec<f64>>,
        #[arg(long, default_value_t = 10)]
        tries: usize,
        /// RRT* time per plan (s).
        #[arg(long, default_value_t = 2.0)]
        time: f64,
        /// planner_node's parameter file (as config/planner.yaml); the defaults without it.
        #[arg(long)]
        planner_config: Option<PathBuf>,
        /// Override planner.sample_margin_m (0: the whole costmap).
        #[arg(long, allow_negative_numbers = true)]
        margin: Option<f64>,
        #[arg(long)]
        json: bool,
    },
    /// The tracked UGV heading of a recorded mission against the truth (/ugv/odometry against
    /// /sim/ugv/odometry): a line per --step s, and the spans where it was turned round (more
    /// than 90 deg off).
    Heading {
        #[arg(long)]
        bag: PathBuf,
        /// Sim seconds (header stamps).
        #[arg(long, default_value_t = 0.0)]
        from: f64,
        #[arg(long, default_value_t = 1e9)]
        to: f64,
        /// One line per this many seconds (0: the summary only).
        #[arg(long, default_value_t = 1.0)]
        step: f64,
        /// Also run the track's filter again on the measurements tracker_node fed it
        /// (/ugv/tracker/fix), with --tracker-config's `track` section (default: the built-in
        /// defaults, those of config/tracker.yaml), and score that heading too.
        #[arg(long)]
        replay: bool,
        #[arg(long)]
        tracker_config: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// How much a recorded mission's costmap flickered: the cells of /map/updates whose cost
    /// crossed lethal (100) or the inscribed bar (99) either way, a map update and a cell
    /// (a cell's first value in the updates is where it starts).
    Flicker(BagWindowArgs),
    /// The cross-track error of a recorded mission, split: the UGV (truth) to the global path in
    /// force (the report's cross-track) and to the local trajectory in force (what pure pursuit
    /// follows). A small second beside a large first: the band left the global path.
    CrossTrack(BagWindowArgs),
    /// The tracker's view at moments of a recorded mission, rendered again (mission bags hold no
    /// camera frames): the world from --seed and --sim-config, the drifts, camera and UGV as the
    /// bag's /sim/ topics had them; the detector and depth pose (tracker_node's library) against
    /// the truth, beside what tracker_node measured then (/ugv/tracker/fix), the heights of the
    /// vehicle mask's pixels, and with --out a PNG a moment.
    TrackAt {
        #[arg(long)]
        bag: PathBuf,
        /// The mission's world seed.
        #[arg(long)]
        seed: u64,
        /// The mission's scenario YAML (sim_node's ~config); default: the default scenario.
        #[arg(long)]
        sim_config: Option<PathBuf>,
        /// Sim seconds (header stamps), comma-separated...
        #[arg(long, value_delimiter = ',')]
        at: Vec<f64>,
        /// ...or from --from to --to every --step s.
        #[arg(long)]
        from: Option<f64>,
        #[arg(long)]
        to: Option<f64>,
        #[arg(long, default_value_t = 1.0)]
        step: f64,
        /// tracker_node's parameter file; default: config/tracker.yaml's values.
        #[arg(long)]
        tracker_config: Option<PathBuf>,
        /// Write two PNGs of each moment here: the frame, and the UGV's surroundings close up.
        #[arg(long)]
        out: Option<PathBuf>,
        /// With --json: list each mask pixel (u, v, height above the ground, r, g, b).
        #[arg(long)]
        mask_pixels: bool,
        #[arg(long)]
        json: bool,
    },
    /// Closed-loop drives (slip on): the OMPL Reeds-Shepp planner on a costmap from the ground
    /// truth, pure pursuit on the true UGV pose, start to goal along the road while drifts form
    /// on it (re-planning when they block the path).
    Drive {
        #[arg(long, default_value = "1..4")]
        seeds: String,
        /// Longest drive (s).
        #[arg(long, default_value_t = 300.0)]
        max_time: f64,
        /// Costmap resolution (m).
        #[arg(long, default_value_t = 0.25)]
        resolution: f64,
        /// Local trajectory: none (pure pursuit on the global path) or teb (a timed elastic band
        /// over the next 12 m of it, re-optimised at 5 Hz, followed by pure pursuit).
        #[arg(long, default_value = "none")]
        local: String,
        /// pure_pursuit_node's parameter file (as config/pure_pursuit.yaml) for the controller;
        /// the defaults without it.
        #[arg(long)]
        pursuit_config: Option<std::path::PathBuf>,
        /// planner_node's parameter file (as config/planner.yaml) for the planner (its `seed`
        /// sets OMPL's random stream: runs differ anyway, RRT* stops on time); the defaults
        /// without it.
        #[arg(long)]
        planner_config: Option<std::path::PathBuf>,
        /// Folder for each run's controller trace (seed_N.csv, every 0.1 s: pose, speed,
        /// command, cross-track, piece, progress) and the paths it followed (seed_N_tT.json).
        #[arg(long)]
        trace: Option<std::path::PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// The EKF on simulated flights (IMU 100 Hz + GPS 5 Hz, default noise) against ground truth;
    /// each seed also flies the gps_outage scenario (10 s without GPS at 40 s).
    Ekf {
        #[arg(long, default_value = "1..4")]
        seeds: String,
        #[arg(long, default_value_t = 120.0)]
        duration: f64,
        /// Seconds after the first fix left out of the statistics (convergence).
        #[arg(long, default_value_t = 5.0)]
        warmup: f64,
        /// EKF parameters (YAML, as ekf_node's); default: config/ekf.yaml's values.
        #[arg(long)]
        config: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
}

/// A recorded mission's bag and a window of it.
#[derive(Args)]
struct BagWindowArgs {
    #[arg(long)]
    bag: PathBuf,
    /// From (sim s: the messages' stamps)...
    #[arg(long, default_value_t = f64::NEG_INFINITY)]
    from: f64,
    /// ...to.
    #[arg(long, default_value_t = f64::INFINITY)]
    to: f64,
    #[arg(long)]
    json: bool,
}

/// A model benchmark's options: which model, threads, how many frames.
#[derive(Args)]
struct BenchModelArgs {
    /// ONNX model (default: the shipped one).
    #[arg(long)]
    model: Option<PathBuf>,
    #[arg(long, default_value_t = 2)]
    threads: usize,
    #[arg(long, default_value_t = 200)]
    frames: u32,
    #[arg(long, default_value_t = 10)]
    warmup: u32,
    #[command(flatten)]
    camera: CameraArgs,
    #[arg(long)]
    json: bool,
}

#[derive(Subcommand)]
enum BenchCmd {
    /// EKF predict+update cycles per second on one core (one IMU update per cycle, GPS at 5 Hz).
    Ekf {
        #[arg(long, default_value_t = 200_000)]
        cycles: u32,
        #[arg(long)]
        json: bool,
    },
    /// Road segmentation per frame through segmentation_node's library (decode, normalise,
    /// inference, threshold, mask message): median and p90 ms, model only and end to end.
    /// (--model default: models/road_unet.onnx)
    Seg(BenchModelArgs),
    /// UGV detection + depth pose per frame (tracker_node's per-frame work): median and p90 ms,
    /// model only and end to end. (--model default: models/ugv_yolov5n.onnx)
    Track(BenchModelArgs),
    /// One 320x240 depth frame into the map on one core: the mapper's integration (decimated,
    /// ray-cast) beside liboctomap's own insertPointCloud on the full and the decimated cloud.
    Map {
        #[arg(long, default_value_t = 60)]
        frames: u32,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Time between the frames (s): 0.1 is every frame of the 10 Hz camera (mapper_node),
        /// 0.5 what `eval map` integrates.
        #[arg(long, default_value_t = 0.1)]
        spacing: f64,
        #[arg(long)]
        config: Option<PathBuf>,
        #[arg(long)]
        json: bool,
    },
    /// One optimisation of a 50-pose timed elastic band (20 m of road, two obstacles beside it),
    /// one core: median ms over the runs (each from the same initial band).
    Teb {
        #[arg(long, default_value_t = 200)]
        runs: u32,
        #[arg(long)]
        json: bool,
    },
    /// RGB-D rendering speed on one core (frames per second).
    Render {
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long, default_value = "clear")]
        weather: String,
        #[arg(long, default_value_t = 60)]
        frames: u32,
        #[command(flatten)]
        camera: CameraArgs,
        #[arg(long)]
        json: bool,
    },
}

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
        Cmd::Sim(SimCmd::Export { seeds: s, weather, frames_per_seed, camera, out }) => {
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
        Cmd::Sim(SimCmd::Record { seed, scenario, weather, duration, camera_rate, camera, no_camera, no_truth, out }) => {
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
        Cmd::Sim(SimCmd::Picture { seed, weather, camera, out }) => {
            let img = report::picture(seed, &weather, camera.width, camera.height)?;
            img.save_png(&out)?;
            eprintln!("wrote {}", out.display());
        }
        Cmd::Sim(SimCmd::Config { scenario }) => print_config("sim", &scenario)?,
        Cmd::Sim(SimCmd::Report { bag, out, json }) => report::bag_report(&bag, &out, json)?,
        Cmd::Eval(EvalCmd::Otsu { set, json }) => {
            let seeds = seeds(&set.seeds)?;
            let cfg = dataset_cfg(&set.weather, set.frames_per_seed, &set.camera)?;
            let r = report::eval_otsu(&seeds, &cfg, json)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                report::print_otsu_table(&r);
            }
        }
        Cmd::Eval(EvalCmd::Seg { set, model, threads, boundary_tol_px, threshold, examples, json }) => {
            let seeds = seeds(&set.seeds)?;
            let cfg = dataset_cfg(&set.weather, set.frames_per_seed, &set.camera)?;
            let model = model.unwrap_or_else(snow_seg::unet::default_model);
            let threshold = threshold.unwrap_or(snow_seg::unet::DEFAULT_MODEL_THRESHOLD);
            let opt = eval_seg::SegEval { model: &model, threads, boundary_tol_px, threshold, examples: examples.as_deref() };
            let r = eval_seg::eval(&seeds, &cfg, &opt, json)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                eval_seg::print_table(&r);
            }
        }
        Cmd::Eval(EvalCmd::Track { set, model, threads, conf, iou, map_conf, truth_boxes, drive_seeds, drive_duration, camera_pose, drive_weather, examples, tracker_config, json }) => {
            let params = match tracker_config {
                Some(p) => snow_common::config::load_yaml::<snow_track_node::TrackerParams>(&p)?,
                None => Default::default(),
            };
            let seeds = seeds(&set.seeds)?;
            let cfg = dataset_cfg(&set.weather, set.frames_per_seed, &set.camera)?;
            let model = model.unwrap_or_else(snow_track::yolo::default_model);
            let opt = eval_track::TrackEval { model: &model, threads, map_conf, nms: snow_track::NmsParams { conf, iou, ..Default::default() }, truth_boxes, pose: params.pose };
            let mut r = eval_track::eval(&seeds, &cfg, &opt, json)?;
            r["still_pose"] = r["pose"].take();
            r.as_object_mut().unwrap().remove("pose");
            if !drive_seeds.is_empty() {
                let ekf = match camera_pose.as_str() {
                    "ekf" => true,
                    "truth" => false,
                    other => bail!("--camera-pose must be ekf or truth, not '{other}'"),
                };
                let d = eval_track::drive(&self::seeds(&drive_seeds)?, &eval_track::DriveEval { model: &model, threads, duration: drive_duration, ekf, weather: &drive_weather, examples: examples.as_deref(), params: params.clone() }, json)?;
                r["pos_rms_m"] = d["pos_rms_m"].clone();
                r["yaw_rms_deg"] = d["yaw_rms_deg"].clone();
                r["drive"] = d;
            } else {
                r["pos_rms_m"] = serde_json::Value::Null;
                r["yaw_rms_deg"] = serde_json::Value::Null;
            }
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                eval_track::print_table(&r);
            }
        }
        Cmd::Bench(BenchCmd::Track(BenchModelArgs { model, threads, frames, warmup, camera, json })) => {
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
        Cmd::Bench(BenchCmd::Seg(BenchModelArgs { model, threads, frames, warmup, camera, json })) => {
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
        Cmd::Eval(EvalCmd::Ekf { seeds: s, duration, warmup, config, json }) => {
            let seeds = seeds(&s)?;
            let cfg: snow_ekf::EkfConfig = match config {
                Some(p) => snow_common::config::load_yaml(&p)?,
                None => Default::default(),
            };
            let r = eval_ekf::eval(&seeds, duration, warmup, &cfg, json)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("EKF vs ground truth over {} flights of {} s (after {} s warm-up)", r["n_flights"], duration, warmup);
                println!("{:<22} {:>8} {:>8} {:>8}", "", "x", "y", "z");
                for (name, key) in [("EKF max |error| (m)", "max_abs_error_m"), ("EKF RMS error (m)", "rms_error_m"), ("GPS max |error| (m)", "gps_max_abs_error_m"), ("GPS RMS error (m)", "gps_rms_error_m"), ("optimal RMS bound (m)", "optimal_rms_bound_m")] {
                    let v = &r[key];
                    println!("{:<22} {:>8.3} {:>8.3} {:>8.3}", name, v["x"].as_f64().unwrap(), v["y"].as_f64().unwrap(), v["z"].as_f64().unwrap());
                }
                println!("horizontal RMS: EKF {:.3} m, GPS {:.3} m; 10 s GPS outage: max error {:.3} m (growth {:.3} m)",
                    r["rms_horizontal_m"].as_f64().unwrap(), r["gps_rms_horizontal_m"].as_f64().unwrap(), r["outage_max_error_m"].as_f64().unwrap(), r["outage_error_growth_m"].as_f64().unwrap());
            }
        }
        Cmd::Eval(EvalCmd::Map { seeds: s, max_flight, feed, map_rate, weather, config, examples, json }) => {
            let (ekf, model) = feed.resolve()?;
            let FeedArgs { mask, threads, camera_pose, .. } = feed;
            let file: snow_map::NodeConfig = match config {
                Some(p) => snow_common::config::load_yaml(&p)?,
                None => Default::default(),
            };
            let opt = eval_map::MapEval { max_flight_s: max_flight, ekf, mask: &mask, model: &model, threads, map_rate_hz: map_rate, weather: &weather, mapper: file.mapper, explore: file.explore, examples: examples.as_deref() };
            let r = eval_map::eval(&seeds(&s)?, &opt, json)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("mapping with frontier exploration, {} runs (mask {}, camera pose {}, {} frames/s)", r["n_runs"], mask, camera_pose, map_rate);
                for run in r["runs"].as_array().unwrap() {
                    println!("  seed {:>4}: road coverage {:.3}, road IoU {:.3} (world {:.3}), drift recall {:.3}, flight {:.0} s{}",
                        run["seed"], run["road_coverage"].as_f64().unwrap_or(f64::NAN), run["grid_road_iou"].as_f64().unwrap_or(f64::NAN),
                        run["grid_road_iou_world"].as_f64().unwrap_or(f64::NAN), run["drift_recall"].as_f64().unwrap_or(f64::NAN),
                        run["flight_time_s"].as_f64().unwrap_or(f64::NAN), if run["explored"].as_bool() == Some(true) { "" } else { " (not finished)" });
                }
                println!("mean: road coverage {:.3}, road IoU {:.3}, drift recall {:.3}, flight {:.0} s; {:.1} ms/frame integration, {:.1} ms grid update",
                    r["road_coverage"].as_f64().unwrap_or(f64::NAN), r["grid_road_iou"].as_f64().unwrap_or(f64::NAN), r["drift_recall"].as_f64().unwrap_or(f64::NAN),
                    r["flight_time_s"].as_f64().unwrap_or(f64::NAN), r["ms_per_frame"].as_f64().unwrap_or(f64::NAN), r["products_ms"].as_f64().unwrap_or(f64::NAN));
            }
        }
        Cmd::Eval(EvalCmd::Forming { seeds: s, sim_config, ahead, escort_speed, feed, map_rate, update_rate, config, json }) => {
            let (ekf, model) = feed.resolve()?;
            let FeedArgs { mask, threads, camera_pose, .. } = feed;
            let file: snow_map::NodeConfig = match config {
                Some(p) => snow_common::config::load_yaml(&p)?,
                None => Default::default(),
            };
            let sim_config = sim_config.unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/sim_short_mission.yaml"));
            let scenario: snow_sim::scenario::ScenarioConfig = snow_common::config::load_yaml(&sim_config)?;
            let opt = eval_forming::FormingEval { scenario, ahead_m: ahead, escort_speed, ekf, mask: &mask, model: &model, threads, map_rate_hz: map_rate, update_rate_hz: update_rate, mapper: file.mapper };
            let r = eval_forming::eval(&seeds(&s)?, &opt, json)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("drifts forming on the road, {} runs (mask {}, camera pose {}, {} frames/s, {} updates/s, UAV {} m before the drift when it forms, flying at {} m/s); {} road cells lethal under shallow snow in all ({} of them beyond the drift's ellipse)", r["n_runs"], mask, camera_pose, map_rate, update_rate, ahead, escort_speed, r["false_lethal_road_cells"], r["false_lethal_off_drift_cells"]);
                for run in r["runs"].as_array().unwrap() {
                    println!("  seed {:>4}: costmap lethal {:.2} s before the snow can trap the UGV; first lethal cell {:.2} s after the truth, cells {:.2} s median / {:.2} s p90 late, height lag {:.2} m, {} of {} cells never lethal, {} road cells lethal under shallow snow",
                        run["seed"], run["warning_s"].as_f64().unwrap_or(f64::NAN), run["first_delay_s"].as_f64().unwrap_or(f64::NAN), run["delay_median_s"].as_f64().unwrap_or(f64::NAN), run["delay_p90_s"].as_f64().unwrap_or(f64::NAN),
                        run["height_lag_median_m"].as_f64().unwrap_or(f64::NAN), run["missed_cells"], run["road_cells"], run["false_lethal_road_cells"]);
                }
                println!("all: costmap lethal {:.2} s median / {:.2} s least before the snow can trap the UGV; first lethal cell {:.2} s median / {:.2} s max late; cells {:.2} s median / {:.2} s p90; height lag {:.2} m (formed: {:.2} m); never lethal {:.3}",
                    r["warning_median_s"].as_f64().unwrap_or(f64::NAN), r["warning_min_s"].as_f64().unwrap_or(f64::NAN), r["first_delay_median_s"].as_f64().unwrap_or(f64::NAN), r["first_delay_max_s"].as_f64().unwrap_or(f64::NAN), r["delay_median_s"].as_f64().unwrap_or(f64::NAN),
                    r["delay_p90_s"].as_f64().unwrap_or(f64::NAN), r["height_lag_median_m"].as_f64().unwrap_or(f64::NAN), r["formed_lag_median_m"].as_f64().unwrap_or(f64::NAN), r["missed_fraction"].as_f64().unwrap_or(f64::NAN));
                println!("     rising or lethal (the controller slows) {:.2} s median / {:.2} s least before the snow can trap the UGV; {} road cells marked rising under shallow snow",
                    r["caution_warning_median_s"].as_f64().unwrap_or(f64::NAN), r["caution_warning_min_s"].as_f64().unwrap_or(f64::NAN), r["false_rising_road_cells"]);
            }
        }
        Cmd::Eval(EvalCmd::PlanAt { bag, at, goal, tries, time, planner_config, margin, json }) => {
            let mut cfg = match planner_config {
                Some(p) => snow_common::config::load_yaml::<snow_plan_node::PlannerParams>(&p)?.planner,
                None => Default::default(),
            };
            if let Some(m) = margin {
                cfg.sample_margin_m = m;
            }
            let goal = goal.map(|g| [g[0], g[1], g[2]]);
            let r = eval_plan::run(&eval_plan::PlanAtOpts { bag: &bag, at, goal, tries, time_s: time, cfg })?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                let f = |k: &str| r[k].as_f64().map_or("-".into(), |v| format!("{v:.1}"));
                println!("found a way {} of {} times in {} s (margin {} m); median length {} m ({} m backing up), cost {}", r["found"], r["tries"], time, r["sample_margin_m"], f("length_m_median"), f("reverse_m_median"), f("cost_median"));
            }
        }
        Cmd::Eval(EvalCmd::Flicker(BagWindowArgs { bag, from, to, json })) => {
            let r = eval_flicker::run(&bag, from, to)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                let f = |k: &str| r[k].as_f64().map_or("-".into(), |v| format!("{v:.0}"));
                println!(
                    "{} map updates ({} malformed dropped): lethal crossed {} times in {} cells ({} an update, at most {} in one cell); the inscribed bar {} times in {} cells ({} an update, at most {})",
                    r["updates"], r["bad_updates"], r["lethal_crossings"], r["lethal_cells"], f("lethal_crossings_per_update"), r["lethal_max_per_cell"], r["inscribed_crossings"], r["inscribed_cells"], f("inscribed_crossings_per_update"), r["inscribed_max_per_cell"]
                );
            }
        }
        Cmd::Eval(EvalCmd::CrossTrack(BagWindowArgs { bag, from, to, json })) => {
            let r = eval_cross_track::run(&bag, from, to)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                let f = |v: &serde_json::Value| v.as_f64().map_or("-".into(), |x| format!("{x:.3}"));
                println!(
                    "cross-track to the global path RMS {} m, max {} m ({} samples, {} global paths); to the local trajectory in force RMS {} m, max {} m ({} samples)",
                    f(&r["global"]["rms_m"]), f(&r["global"]["max_m"]), r["global"]["n"], r["global_paths"], f(&r["local"]["rms_m"]), f(&r["local"]["max_m"]), r["local"]["n"]
                );
            }
        }
        Cmd::Eval(EvalCmd::TrackAt { bag, seed, sim_config, at, from, to, step, tracker_config, out, mask_pixels, json }) => {
            let scenario = match sim_config {
                Some(p) => snow_common::config::load_yaml(&p)?,
                None => snow_sim::scenario::ScenarioConfig::default(),
            };
            let params = match tracker_config {
                Some(p) => snow_common::config::load_yaml::<snow_track_node::TrackerParams>(&p)?,
                None => Default::default(),
            };
            let mut times = at;
            if let (Some(a), Some(b)) = (from, to) {
                anyhow::ensure!(step > 0.0 && b >= a, "--from/--to/--step: want --to >= --from and --step > 0");
                times.extend((0..=((b - a) / step).floor() as usize).map(|k| a + k as f64 * step));
            }
            anyhow::ensure!(!times.is_empty(), "give --at T[,T...] or --from A --to B");
            let r = eval_track_at::run(&eval_track_at::TrackAtOpts { bag: &bag, seed, scenario, times, params, out: out.as_deref(), mask_pixels })?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                let f = |v: &serde_json::Value| v.as_f64().map_or("     -".into(), |x| format!("{x:6.1}"));
                for row in r["rows"].as_array().into_iter().flatten() {
                    if let Some(e) = row.get("error") {
                        println!("{:7.1} s  {}", row["t"].as_f64().unwrap_or(f64::NAN), e);
                        continue;
                    }
                    let rec = &row["recorded"];
                    println!(
                        "{:7.1} s  true yaw {} deg  box IoU {:4.2}  pos {:4.2} m  axis off {}  front off {}  mask {:4} px ({:3.0} % high, {:3.0} % low)  | recorded: pos {:4.2} m  axis off {}  front off {}",
                        row["t"].as_f64().unwrap_or(f64::NAN), f(&row["truth"]["yaw_deg"]), row["box_iou"].as_f64().unwrap_or(0.0), row["pos_err_m"].as_f64().unwrap_or(f64::NAN),
                        f(&row["axis_err_deg"]), f(&row["front_err_deg"]), row["mask_px"].as_u64().unwrap_or(0), 100.0 * row["mask_high_frac"].as_f64().unwrap_or(0.0), 100.0 * row["mask_low_frac"].as_f64().unwrap_or(0.0),
                        rec["pos_err_m"].as_f64().unwrap_or(f64::NAN), f(&rec["axis_err_deg"]), f(&rec["front_err_deg"])
                    );
                }
                println!("axis error RMS: rendered again {} deg, recorded {} deg, over {} moments", f(&r["axis_err_rms_deg"]), f(&r["recorded_axis_err_rms_deg"]), r["moments"]);
            }
        }
        Cmd::Eval(EvalCmd::Heading { bag, from, to, step, replay, tracker_config, json }) => {
            anyhow::ensure!(replay || tracker_config.is_none(), "--tracker-config is for --replay");
            let replay = match (replay, tracker_config) {
                (false, _) => None,
                (true, None) => Some(Default::default()),
                (true, Some(p)) => Some(snow_common::config::load_yaml::<snow_track_node::TrackerParams>(&p)?.track),
            };
            let r = eval_heading::run(&eval_heading::HeadingOpts { bag: &bag, from, to, step: if json { 0.0 } else { step }, replay })?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                let line = |name: &str, r: &serde_json::Value| println!("{name} heading: {:.1} deg RMS, {:.1} max, turned round (> 90 deg off) for {:.1} s: {}", r["heading_rms_deg"].as_f64().unwrap_or(f64::NAN), r["heading_max_deg"].as_f64().unwrap_or(f64::NAN), r["turned_round_s"].as_f64().unwrap_or(0.0), r["turned_round_spans_s"]);
                line("tracked", &r);
                if r.get("replay").is_some() {
                    line("replayed", &r["replay"]);
                }
            }
        }
        Cmd::Eval(EvalCmd::Drive { seeds: s, max_time, resolution, local, pursuit_config, planner_config, trace, json }) => {
            let pursuit = match pursuit_config {
                Some(p) => snow_common::config::load_yaml::<snow_control_node::PursuitParams>(&p)?.pursuit,
                None => Default::default(),
            };
            let planner = match planner_config {
                Some(p) => snow_common::config::load_yaml::<snow_plan_node::PlannerParams>(&p)?.planner,
                None => Default::default(),
            };
            let teb = match local.as_str() {
                "teb" => Some(snow_plan::teb::TebConfig::default()),
                "none" => None,
                other => bail!("--local must be teb or none, not '{other}'"),
            };
            let o = eval_drive::DriveOpts { max_time_s: max_time, teb, teb_window_m: 12.0, planner, pursuit, cost: Default::default(), resolution, trace };
            let r = eval_drive::eval(&seeds(&s)?, &o, json)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("closed-loop drives, {} runs (planner + pure pursuit, truth pose and costmap, slip on)", r["n_runs"]);
                for run in r["runs"].as_array().unwrap() {
                    println!("  seed {:>4}: {} in {:.0} s, cross-track RMS {:.3} m max {:.3} m, {} re-plans", run["seed"], run["reason"].as_str().unwrap_or("?"),
                        run["time_s"].as_f64().unwrap_or(f64::NAN), run["cross_track_rms_m"].as_f64().unwrap_or(f64::NAN), run["cross_track_max_m"].as_f64().unwrap_or(f64::NAN), run["replans"]);
                }
                println!("reached {:.0} %, cross-track RMS {:.3} m, max {:.3} m, re-plan {} ms (median)", 100.0 * r["reached_rate"].as_f64().unwrap(),
                    r["cross_track_rms_m"].as_f64().unwrap(), r["cross_track_max_m"].as_f64().unwrap(), r["replan_ms"]);
            }
        }
        Cmd::Bench(BenchCmd::Map { frames, seed, spacing, config, json }) => {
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
        Cmd::Bench(BenchCmd::Teb { runs, json }) => {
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
        Cmd::Bench(BenchCmd::Ekf { cycles, json }) => {
            let r = report::bench_ekf(cycles)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("EKF: {:.0} predict+update cycles/s on one core ({} cycles)", r["cycles_per_s"].as_f64().unwrap(), cycles);
            }
        }
        Cmd::Bench(BenchCmd::Render { seed, weather, frames, camera, json }) => {
            let r = report::bench_render(seed, &weather, frames, camera.width, camera.height)?;
            keep(&r)?;
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("render {}x{} ({}): {:.1} frames/s on one core, median {:.2} ms/frame over {} frames",
                    camera.width, camera.height, weather, r["render_fps"].as_f64().unwrap(), r["ms_per_frame_median"].as_f64().unwrap(), frames);
            }
        }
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
        Cmd::Fixtures { dir, check } => fixtures(&dir, check)?,
        Cmd::Config { what, scenario } => print_config(&what, &scenario)?,
        Cmd::Results { runs, out, check } => results::write(&runs, &out, check)?,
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
    };
    mission::run(&o)?;
    Ok(out)
}

/// A component's defaults as YAML (`snow_nav config sim|ekf`, and `snow_nav sim config`).
fn print_config(what: &str, scenario: &str) -> Result<()> {
    let yaml = match what {
        "sim" => serde_yaml::to_string(&snow_sim::scenario::ScenarioConfig::named(scenario).map_err(anyhow::Error::msg)?)?,
        "ekf" => serde_yaml::to_string(&snow_ekf::EkfConfig::default())?,
        "mapper" => serde_yaml::to_string(&snow_map::NodeConfig::default())?,
        "planner" => serde_yaml::to_string(&snow_plan_node::PlannerParams::default())?,
        "pursuit" => serde_yaml::to_string(&snow_control_node::PursuitParams::default())?,
        "teb" => serde_yaml::to_string(&snow_plan_node::local::TebParams::default())?,
        "mission" => serde_yaml::to_string(&snow_mission_node::MissionParams::default())?,
        "link" => serde_yaml::to_string(&snow_mission_node::LinkParams::default())?,
        other => bail!("no configuration '{other}' (sim, ekf, mapper, planner, pursuit, teb, mission, link)"),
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
