//! `snow_nav render`: rviz under Xvfb with a config (rviz/snow_nav.rviz), fed by a bag (played
//! under a private roscore, a few seconds up to each chosen time) or by a live mission (the
//! master of ROS_MASTER_URI), and a PNG screenshot of the screen at each time.
use anyhow::{bail, Context, Result};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub struct RenderOpts {
    /// None: a live master (ROS_MASTER_URI).
    pub bag: Option<PathBuf>,
    pub config: PathBuf,
    /// Seconds from the bag's start (bag), or wall seconds from now (live).
    pub at: Vec<f64>,
    /// Seconds of bag played before each time.
    pub window_s: f64,
    pub out: PathBuf,
    pub size: (u32, u32),
}

struct Guard(Vec<Child>);
impl Drop for Guard {
    fn drop(&mut self) {
        for c in self.0.iter_mut().rev() {
            let _ = Command::new("kill").args(["-INT", &c.id().to_string()]).status();
            let t0 = Instant::now();
            while t0.elapsed() < Duration::from_secs(5) {
                if let Ok(Some(_)) = c.try_wait() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn free_display() -> u32 {
    (90..200).find(|d| !Path::new(&format!("/tmp/.X11-unix/X{d}")).exists() && !Path::new(&format!("/tmp/.X{d}-lock")).exists()).unwrap_or(99)
}

/// Distinct colours in an RGB PNG and the fraction of pixels not of the most common colour: a
/// blank (uniform) screen has one colour and 0.
pub fn image_variety(path: &Path) -> Result<(usize, f64)> {
    image_variety_in(path, None)
}

/// As `image_variety`, within [x0, x1) x [y0, y1) (pixels) when given.
pub fn image_variety_in(path: &Path, region: Option<[u32; 4]>) -> Result<(usize, f64)> {
    let dec = png::Decoder::new(std::fs::File::open(path)?);
    let mut reader = dec.read_info()?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf)?;
    let ch = info.color_type.samples();
    let mut counts = std::collections::HashMap::new();
    for (i, px) in buf[..info.buffer_size()].chunks(ch).enumerate() {
        let (x, y) = ((i as u32) % info.width, (i as u32) / info.width);
        if region.is_some_and(|r| x < r[0] || y < r[1] || x >= r[2] || y >= r[3]) {
            continue;
        }
        *counts.entry([px[0], *px.get(1).unwrap_or(&0), *px.get(2).unwrap_or(&0)]).or_insert(0usize) += 1;
    }
    let n: usize = counts.values().sum();
    let top = counts.values().copied().max().unwrap_or(0);
    Ok((counts.len(), if n > 0 { 1.0 - top as f64 / n as f64 } else { 0.0 }))
}

pub fn render(o: &RenderOpts) -> Result<Value> {
    if !o.config.exists() {
        bail!("no rviz config {}", o.config.display());
    }
    std::fs::create_dir_all(&o.out)?;
    let mut guard = Guard(Vec::new());
    let display = free_display();
    let dsp = format!(":{display}");
    guard.0.push(
        Command::new("Xvfb")
            .args([dsp.as_str(), "-screen", "0", &format!("{}x{}x24", o.size.0, o.size.1), "-nolisten", "tcp"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .context("Xvfb (the README's set-up installs it)")?,
    );
    let t0 = Instant::now();
    while !Path::new(&format!("/tmp/.X11-unix/X{display}")).exists() {
        if t0.elapsed() > Duration::from_secs(10) {
            bail!("Xvfb did not start on {dsp}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let master = match &o.bag {
        Some(_) => {
            let port = std::net::TcpListener::bind("127.0.0.1:0")?.local_addr()?.port();
            let m = format!("http://127.0.0.1:{port}");
            guard.0.push(Command::new("roscore").args(["-p", &port.to_string()]).env("ROS_MASTER_URI", &m).stdout(Stdio::null()).stderr(Stdio::null()).spawn()?);
            let t0 = Instant::now();
            while !Command::new("rosparam").arg("list").env("ROS_MASTER_URI", &m).stdout(Stdio::null()).stderr(Stdio::null()).status()?.success() {
                if t0.elapsed() > Duration::from_secs(30) {
                    bail!("roscore did not come up");
                }
                std::thread::sleep(Duration::from_millis(200));
            }
            Command::new("rosparam").args(["set", "/use_sim_time", "true"]).env("ROS_MASTER_URI", &m).status()?;
            // the static transforms of the launch files
            guard.0.push(Command::new("roslaunch").args(["snow_nav", "static_tf.launch"]).env("ROS_MASTER_URI", &m).stdout(Stdio::null()).stderr(Stdio::null()).spawn()?);
            m
        }
        None => std::env::var("ROS_MASTER_URI").context("live render: ROS_MASTER_URI")?,
    };
    let log = std::fs::File::create(o.out.join("rviz.log"))?;
    guard.0.push(
        Command::new("rviz")
            .arg("-d")
            .arg(&o.config)
            .env("DISPLAY", &dsp)
            .env("ROS_MASTER_URI", &master)
            .env("LIBGL_ALWAYS_SOFTWARE", "1")
            .stdout(log.try_clone()?)
            .stderr(log)
            .spawn()
            .context("rviz")?,
    );
    // rviz takes a few seconds to come up
    std::thread::sleep(Duration::from_secs(6));
    let mut shots = Vec::new();
    let mut at = o.at.clone();
    at.sort_by(f64::total_cmp);
    let start = Instant::now();
    for t in at {
        match &o.bag {
            Some(bag) => {
                let s = (t - o.window_s).max(0.0);
                let st = Command::new("rosbag")
                    .args(["play", "--clock", "-q", "-s", &format!("{s}"), "-u", &format!("{}", t - s)])
                    .arg(bag)
                    .env("ROS_MASTER_URI", &master)
                    .stdout(Stdio::null())
                    .stderr(Stdio::null())
                    .status()?;
                if !st.success() {
                    bail!("rosbag play {} failed", bag.display());
                }
                std::thread::sleep(Duration::from_millis(1500));
            }
            None => {
                let wait = t - start.elapsed().as_secs_f64();
                if wait > 0.0 {
                    std::thread::sleep(Duration::from_secs_f64(wait));
                }
            }
        }
        let file = o.out.join(format!("rviz_{t:06.1}s.png"));
        let st = Command::new("import").args(["-display", &dsp, "-window", "root"]).arg(&file).stdout(Stdio::null()).stderr(Stdio::null()).status().context("import (ImageMagick)")?;
        if !st.success() || !file.exists() {
            bail!("screenshot at {t} s failed");
        }
        let (colours, non_bg) = image_variety(&file)?;
        // the left dock of rviz/snow_nav.rviz: the image panels (camera, depth, masks)
        let (panel_colours, _) = image_variety_in(&file, Some([0, 60, 340, 660]))?;
        // the 3D view: grids, paths, poses
        let (view_colours, view_non_bg) = image_variety_in(&file, Some([370, 70, o.size.0 - 20, o.size.1 - 60]))?;
        shots.push(json!({"t": t, "png": file.display().to_string(), "colours": colours, "non_background": non_bg,
            "panel_colours": panel_colours, "view_colours": view_colours, "view_non_background": view_non_bg}));
    }
    drop(guard);
    Ok(json!({"config": o.config.display().to_string(), "bag": o.bag.as_ref().map(|b| b.display().to_string()), "screenshots": shots}))
}
