//! The mission on two hosts (`snow_nav mission --two-hosts`): network namespaces of the run's
//! own for the UAV and the UGV, joined by a veth pair, each with its own roscore on its own
//! address; the UGV's half (launch/ugv.launch: link_bridge and pure pursuit) started here, the
//! UAV's (mission.launch with two_hosts:=true) by the mission's own harness once its thread has
//! entered the UAV's namespace; between the two bridges the radio's relay (snow_link::relay)
//! with the run's faults. The simulation's wires (/clock to the UGV, /ugv/cmd_vel back) go
//! straight over the veth, outside the relay. Everything is removed when the run ends, also on
//! failure (Drop).
use anyhow::{bail, Context, Result};
use rand::Rng;
use serde_json::{json, Value};
use snow_link::relay::{self, Relay, RelayConfig};
use snow_msgs::netns::{veth, Netns};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub const UAV_IP: &str = "10.78.1.1";
pub const UGV_IP: &str = "10.78.1.2";
/// The UGV bridge's radio endpoint and the UAV bridge's wires endpoint.
pub const RADIO_PORT: u16 = 7447;
pub const WIRES_PORT: u16 = 7448;
const USER: &str = "uav";

/// The radio between the hosts (the relay's settings; `bandwidth_kbps` in kilobits per second).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Radio {
    pub loss: f64,
    pub latency_ms: f64,
    pub jitter_ms: f64,
    pub bandwidth_kbps: f64,
}

pub struct TwoHosts {
    // dropped in this order: the UGV's processes, the relay, then the namespaces
    ugv_launch: Child,
    ugv_core: Child,
    relay: Relay,
    /// The best-effort link's (UDP: the fast lane, snow_link::qos).
    relay_udp: Relay,
    password_file: PathBuf,
    pub ugv_master: String,
    ros_home: PathBuf,
    radio: Radio,
    started: Instant,
    /// Where this thread's network namespace was before it entered the UAV's.
    home: Option<std::fs::File>,
    pub uav: Netns,
    pub ugv: Netns,
}

fn stop(c: &mut Child) {
    crate::shutdown::stop_group(c, Duration::from_secs(6));
}

impl TwoHosts {
    /// Make the two hosts, start the UGV's half and the relay; `seed` seeds the radio.
    pub fn start(out: &Path, radio: &Radio, seed: u64) -> Result<TwoHosts> {
        static RUNS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let tag = format!("{}{}", std::process::id(), (b'a' + (n % 26) as u8) as char);
        let uav = Netns::create(&format!("snow_uav_{tag}"))?;
        let ugv = Netns::create(&format!("snow_ugv_{tag}"))?;
        veth(&uav, &format!("su{tag}"), &format!("{UAV_IP}/24"), &ugv, &format!("sg{tag}"), &format!("{UGV_IP}/24"))?;
        let password: String = (0..24).map(|_| rand::thread_rng().sample(rand::distributions::Alphanumeric) as char).collect();
        let dict = out.join("link_users");
        std::fs::write(&dict, format!("{USER}:{password}\n"))?;
        std::fs::write(out.join("link_password"), &password)?;
        for f in [&dict, &out.join("link_password")] {
            std::fs::set_permissions(f, std::os::unix::fs::PermissionsExt::from_mode(0o600))?;
        }
        let ros_home = out.join("ros_ugv");
        std::fs::create_dir_all(&ros_home)?;
        let port = ugv.run_in(crate::master::free_port)??;
        let ugv_master = format!("http://{UGV_IP}:{port}");
        let cmd = |program: &str, log: &str| -> Result<Command> {
            let mut c = ugv.command(program);
            c.env("ROS_MASTER_URI", &ugv_master).env("ROS_IP", UGV_IP).env_remove("ROS_HOSTNAME").env("ROS_HOME", &ros_home).stdin(Stdio::null()).stdout(std::fs::File::create(out.join(log))?).stderr(Stdio::null()).process_group(0);
            Ok(c)
        };
        let ugv_core = cmd("roscore", "ugv_roscore.log")?.args(["-p", &port.to_string()]).spawn().context("roscore on the UGV's host")?;
        let t0 = Instant::now();
        while !ugv.run_in(|| crate::master::system_state(&ugv_master).is_ok())? {
            if t0.elapsed() > Duration::from_secs(30) {
                bail!("the UGV host's roscore did not come up (see {})", out.join("ugv_roscore.log").display());
            }
            std::thread::sleep(Duration::from_millis(200));
        }
        let mut ugv_launch = cmd("roslaunch", "ugv_roslaunch.log")?;
        ugv_launch.args([
            "--sigint-timeout=2",
            "--sigterm-timeout=1",
            "snow_nav",
            "ugv.launch",
            &format!("listen:=[tcp/{UGV_IP}:{RADIO_PORT}, udp/{UGV_IP}:{RADIO_PORT}]"),
            &format!("dictionary_file:={}", dict.display()),
            &format!("sim_connect:=[tcp/{UAV_IP}:{WIRES_PORT}]"),
            "use_sim_time:=true",
        ]);
        let ugv_launch = ugv_launch.spawn().context("roslaunch ugv.launch")?;
        let cfg = RelayConfig { loss: radio.loss, latency_ms: radio.latency_ms, jitter_ms: radio.jitter_ms, bandwidth_kbps: radio.bandwidth_kbps, seed, ..Default::default() };
        let upstream = format!("{UGV_IP}:{RADIO_PORT}").parse()?;
        // one radio: the two links share its capacity, first come first served
        let (air, t0) = (relay::Air::new(cfg.bandwidth_kbps), Instant::now());
        let relay = uav.run_in(|| -> Result<Relay> { Ok(relay::start_with(air.clone(), t0, std::net::TcpListener::bind("127.0.0.1:0")?, upstream, cfg.clone())?) })??;
        let relay_udp = uav.run_in(|| -> Result<Relay> { Ok(relay::start_udp_with(air.clone(), t0, std::net::UdpSocket::bind("127.0.0.1:0")?, upstream, cfg)?) })??;
        Ok(TwoHosts { ugv_launch, ugv_core, relay, relay_udp, password_file: out.join("link_password"), ugv_master, ros_home, radio: radio.clone(), started: Instant::now(), home: None, uav, ugv })
    }

    /// Move the calling thread into the UAV's host (the mission's harness runs there), until
    /// `finish`.
    pub fn enter_uav(&mut self) -> Result<()> {
        self.home = Some(snow_msgs::netns::save()?);
        self.uav.enter()
    }

    /// mission.launch's arguments for the UAV's half.
    pub fn uav_launch_args(&self) -> Vec<String> {
        vec![
            "two_hosts:=true".into(),
            // the reliable link with a small send buffer (the backlog waits in Zenoh's queues,
            // where control overtakes it) and the fast lane's best-effort one
            format!(
                // quoted: '?' ends a plain YAML scalar in a list
                "link_connect:=['tcp/{}{}#so_sndbuf={}', 'udp/{}{}']",
                self.relay.addr,
                snow_link::qos::RELIABLE_LINK,
                relay::QUEUE_BYTES,
                self.relay_udp.addr,
                snow_link::qos::FAST_LANE_LINK
            ),
            format!("link_user:={USER}"),
            format!("link_password_file:={}", self.password_file.display()),
            format!("sim_wires_listen:=[tcp/{UAV_IP}:{WIRES_PORT}]"),
        ]
    }

    /// Stop the UGV's half and return this thread to its own namespace (again: a no-op).
    fn stop_ugv(&mut self) {
        stop(&mut self.ugv_launch);
        stop(&mut self.ugv_core);
        crate::shutdown::kill_rest_of_run(&self.ros_home);
        if let Some(home) = self.home.take() {
            if let Err(e) = snow_msgs::netns::restore(&home) {
                eprintln!("[mission] {e:#}");
            }
        }
    }

    /// The UGV side's last /link/received, the relay's counts; then the UGV's half stops and
    /// the thread returns to its own namespace. The report's keys.
    pub fn finish(&mut self) -> Value {
        let wall_s = self.started.elapsed().as_secs_f64();
        // the UGV bridge publishes /link/received every second; 5 s at most (it may be gone)
        let echo = self
            .ugv
            .command("rostopic")
            .args(["echo", "-n", "1", "/link/received"])
            .env("ROS_MASTER_URI", &self.ugv_master)
            .env("ROS_IP", UGV_IP)
            .env("ROS_HOME", &self.ros_home)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .process_group(0)
            .spawn();
        let mut text = String::new();
        if let Ok(mut child) = echo {
            let t0 = Instant::now();
            while matches!(child.try_wait(), Ok(None)) && t0.elapsed() < Duration::from_secs(5) {
                std::thread::sleep(Duration::from_millis(100));
            }
            if matches!(child.try_wait(), Ok(None)) {
                stop(&mut child);
            }
            if let Some(mut out) = child.stdout.take() {
                let _ = std::io::Read::read_to_string(&mut out, &mut text);
            }
        }
        let received: Option<serde_yaml::Value> = serde_yaml::from_str(text.split("\n---").next().unwrap_or("")).ok().filter(|v: &serde_yaml::Value| v.is_mapping());
        self.stop_ugv();
        let f = |k: &str| received.as_ref().and_then(|r| r.get(k)).and_then(|v| v.as_f64());
        let arr = |k: &str| received.as_ref().and_then(|r| r.get(k)).and_then(|v| serde_json::to_value(v).ok()).unwrap_or(Value::Null);
        let s = &self.relay.stats;
        let u = &self.relay_udp.stats;
        let ld = |a: &std::sync::atomic::AtomicU64| a.load(std::sync::atomic::Ordering::Relaxed);
        let wire = ld(&s.bytes[0]) + ld(&s.bytes[1]) + ld(&u.bytes[0]) + ld(&u.bytes[1]);
        json!({
            "two_hosts": true,
            "control_latency_p50_ms": f("control_latency_p50_ms"),
            "control_latency_p99_ms": f("control_latency_p99_ms"),
            "wire_bytes_per_s": wire as f64 / wall_s.max(1e-9),
            "link_received": {
                "msgs": arr("msgs"), "bytes": arr("bytes"), "lost_msgs": arr("lost_msgs"), "late_msgs": arr("late_msgs"),
                "repeated_msgs": arr("repeated_msgs"), "malformed_msgs": arr("malformed_msgs"),
            },
            "radio": {
                "loss": self.radio.loss, "latency_ms": self.radio.latency_ms, "jitter_ms": self.radio.jitter_ms, "bandwidth_kbps": self.radio.bandwidth_kbps,
                "wire_bytes": [s.bytes[0].load(std::sync::atomic::Ordering::Relaxed), s.bytes[1].load(std::sync::atomic::Ordering::Relaxed)],
                "lost_segments": [s.lost_segments[0].load(std::sync::atomic::Ordering::Relaxed), s.lost_segments[1].load(std::sync::atomic::Ordering::Relaxed)],
                "connections": s.connections.load(std::sync::atomic::Ordering::Relaxed),
                "udp_bytes": [ld(&u.bytes[0]), ld(&u.bytes[1])],
                "udp_lost_datagrams": [ld(&u.lost_segments[0]), ld(&u.lost_segments[1])],
            },
        })
    }
}

impl Drop for TwoHosts {
    fn drop(&mut self) {
        self.stop_ugv();
    }
}
