//! The command line's arguments (clap): every command, its flags and their defaults.
use crate::*;
use clap::{Args, Parser, Subcommand};

#[derive(Parser)]
#[command(name = "snow_nav", version, about = "snow_nav offline jobs: simulator, datasets, bags, evaluation, benchmarks")]
pub struct Cli {
    #[command(subcommand)]
    pub cmd: Cmd,
    /// Also write the command's result as a run record: its JSON with the command line, the
    /// commit, the machine and the date (docs/runs/*.json, which `snow_nav results` reads).
    /// For the commands with a JSON result (eval, bench, mission, batch, render).
    #[arg(long, global = true, value_name = "FILE")]
    pub record: Option<PathBuf>,
}

#[derive(Subcommand)]
pub enum Cmd {
    /// The simulator: export datasets, record bags, pictures, its default config.
    #[command(subcommand)]
    Sim(SimCmd),
    /// Evaluations on held-out seeds.
    #[command(subcommand)]
    Eval(EvalCmd),
    /// Benchmarks.
    #[command(subcommand)]
    Bench(BenchCmd),
    /// The UAV-UGV link between hosts of its own: a stranger on the radio (rogue).
    #[command(subcommand)]
    Link(LinkCmd),
    /// Print a component's default configuration as YAML: sim (scenario), ekf, mapper, planner, pursuit, teb, mission, link, link_bridge.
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
    /// commit and the date it was measured at, written to docs/results.md and the README's results
    /// block (or --check them).
    Results {
        #[arg(long, default_value = "docs/runs")]
        runs: PathBuf,
        #[arg(long, default_value = "docs/results.md")]
        out: PathBuf,
        /// The README whose block between the results markers is the same table.
        #[arg(long, default_value = "README.md")]
        readme: PathBuf,
        /// Fail where the files are not what the records give, instead of writing them.
        #[arg(long)]
        check: bool,
    },
    /// The bad-input matrix: every node that subscribes to anything, started as a user starts
    /// it under a private roscore and fed good data, gets every class of bad input that applies
    /// to each of its topics; a case passes when the node stays alive, puts out only sound
    /// values, logs a line naming the problem and puts out good output again within its
    /// recovery time. Prints the counts and the failing cases (--json: one JSON object).
    Fuzz {
        /// Only these nodes (ekf, segmentation, tracker, mapper, planner, teb, pure_pursuit,
        /// link, mission); repeatable. Default: all.
        #[arg(long = "node")]
        nodes: Vec<String>,
        /// The bag whose middle camera frame (and the poses at it) is the good data.
        #[arg(long, default_value = "tests/fixtures/track_3s.bag")]
        fixture: PathBuf,
        #[arg(long)]
        json: bool,
        /// No progress lines.
        #[arg(long)]
        quiet: bool,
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
pub struct MissionArgs {
    #[arg(long, default_value = "default")]
    pub scenario: String,
    #[arg(long, default_value = "clear")]
    pub weather: String,
    /// Sim seconds at most (the mission ends when the UGV is at the goal).
    #[arg(long, default_value_t = 400.0)]
    pub duration: f64,
    /// Sim seconds per wall second.
    #[arg(long, default_value_t = 1.0)]
    pub rate: f64,
    /// Link outages START:DURATION (sim s), repeatable: link_node's, or with --two-hosts the radio relay's (nothing crosses it either way).
    #[arg(long = "link-outage", value_parser = parse_pair)]
    pub link_outages: Vec<(f64, f64)>,
    /// Kill a node NAME@SECONDS (wall time after the launch); the launch respawns it. Repeatable.
    #[arg(long = "kill")]
    pub kills: Vec<String>,
    /// Extra roslaunch arguments name:=value, repeatable.
    #[arg(long = "arg")]
    pub launch_args: Vec<String>,
    /// Keep the camera images in the bag (large).
    #[arg(long)]
    pub full_bag: bool,
    /// Delete the bag after the report (batch: the bags of failed runs are kept without it, the
    /// successful runs' always deleted).
    #[arg(long)]
    pub drop_bag: bool,
    /// Render rviz/snow_nav.rviz from the bag at these times (s from its start, comma-separated)
    /// into OUT/render, shown in the report.
    #[arg(long, value_delimiter = ',')]
    pub render_at: Vec<f64>,
    /// The UAV's and the UGV's halves on hosts of their own (network namespaces, as root), their
    /// bridges on Zenoh through a relay with the radio's faults (--loss, --latency-ms,
    /// --jitter-ms, --bandwidth-kbps).
    #[arg(long)]
    pub two_hosts: bool,
    /// With --two-hosts: the probability that a TCP segment is lost (and retransmitted).
    #[arg(long, default_value_t = 0.05)]
    pub loss: f64,
    /// With --two-hosts: one-way latency (ms).
    #[arg(long, default_value_t = 50.0)]
    pub latency_ms: f64,
    /// With --two-hosts: uniform jitter either way (ms).
    #[arg(long, default_value_t = 20.0)]
    pub jitter_ms: f64,
    /// With --two-hosts: the radio's throughput each way, kilobits per second (2000 = 250 kB/s;
    /// 0 = no cap).
    #[arg(long, default_value_t = 2000.0)]
    pub bandwidth_kbps: f64,
}

pub fn parse_pair(s: &str) -> std::result::Result<(f64, f64), String> {
    let (a, b) = s.split_once(':').ok_or("expected START:DURATION")?;
    Ok((a.parse().map_err(|e| format!("{e}"))?, b.parse().map_err(|e| format!("{e}"))?))
}

impl MissionArgs {
    pub fn opts(&self, seed: u64, out: &Path, quiet: bool, keep_bag: bool) -> Result<mission::MissionOpts> {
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
            two_hosts: self.two_hosts.then(|| crate::two_hosts::Radio { loss: self.loss, latency_ms: self.latency_ms, jitter_ms: self.jitter_ms, bandwidth_kbps: self.bandwidth_kbps }),
        })
    }
}

#[derive(Args, Clone)]
pub struct CameraArgs {
    #[arg(long, default_value_t = 320)]
    pub width: u32,
    #[arg(long, default_value_t = 240)]
    pub height: u32,
}

/// A held-out image set: seeds, conditions, frames per seed, camera size.
#[derive(Args, Clone)]
pub struct HeldOutArgs {
    #[arg(long, default_value = "10000..10075")]
    pub seeds: String,
    /// test (the held-out cycle of conditions), mixed, or a preset.
    #[arg(long, default_value = "test")]
    pub weather: String,
    #[arg(long, default_value_t = 4)]
    pub frames_per_seed: u32,
    #[command(flatten)]
    pub camera: CameraArgs,
}

#[derive(Subcommand)]
pub enum SimCmd {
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
pub struct FeedArgs {
    /// Road mask: unet (the shipped model), truth (the simulator's) or none.
    #[arg(long, default_value = "unet")]
    pub mask: String,
    /// ONNX model for --mask unet (default: models/road_unet.onnx).
    #[arg(long)]
    pub model: Option<PathBuf>,
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Camera pose: ekf (the EKF on the simulated IMU/GPS) or truth.
    #[arg(long, default_value = "ekf")]
    pub camera_pose: String,
}

impl FeedArgs {
    /// EKF poses (true) or true ones, and the model.
    pub fn resolve(&self) -> Result<(bool, PathBuf)> {
        let ekf = match self.camera_pose.as_str() {
            "ekf" => true,
            "truth" => false,
            other => bail!("--camera-pose must be ekf or truth, not '{other}'"),
        };
        Ok((ekf, self.model.clone().unwrap_or_else(snow_seg::unet::default_model)))
    }
}

#[derive(Subcommand)]
pub enum EvalCmd {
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
pub struct BagWindowArgs {
    #[arg(long)]
    pub bag: PathBuf,
    /// From (sim s: the messages' stamps)...
    #[arg(long, default_value_t = f64::NEG_INFINITY)]
    pub from: f64,
    /// ...to.
    #[arg(long, default_value_t = f64::INFINITY)]
    pub to: f64,
    #[arg(long)]
    pub json: bool,
}

/// A model benchmark's options: which model, threads, how many frames.
#[derive(Args)]
pub struct BenchModelArgs {
    /// ONNX model (default: the shipped one).
    #[arg(long)]
    pub model: Option<PathBuf>,
    #[arg(long, default_value_t = 2)]
    pub threads: usize,
    #[arg(long, default_value_t = 200)]
    pub frames: u32,
    #[arg(long, default_value_t = 10)]
    pub warmup: u32,
    #[command(flatten)]
    pub camera: CameraArgs,
    #[arg(long)]
    pub json: bool,
}

#[derive(Subcommand)]
pub enum BenchCmd {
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

#[derive(Subcommand)]
pub enum LinkCmd {
    /// A stranger on the radio: the UGV's and the UAV's hosts (network namespaces, the radio's
    /// firewall, the link up, a UGV standing by) and a rogue's, which tries every TCP port of both
    /// and puts trajectories on the link's keys without the credentials. Reports
    /// rogue_messages_sent, rogue_messages_accepted, ugv_moved_m, the ROS ports it reached and the
    /// refusals the UGV logged (rogue.json in --out). As root.
    Rogue {
        /// Give the rogue the link's credentials (what a stolen password would do).
        #[arg(long)]
        with_credentials: bool,
        /// How long the rogue sends (s).
        #[arg(long, default_value_t = 10.0)]
        seconds: f64,
        #[arg(long, default_value = "out/link_rogue")]
        out: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// The rogue's Zenoh peer, run by `link rogue` on the rogue's host.
    #[command(hide = true)]
    RoguePeer {
        #[arg(long)]
        connect: String,
        #[arg(long, default_value = "")]
        user: String,
        #[arg(long, default_value = "")]
        password: String,
        #[arg(long, default_value_t = 10.0)]
        seconds: f64,
    },
}
