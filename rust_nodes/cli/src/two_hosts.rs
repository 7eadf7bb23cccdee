//! The mission on two hosts (`snow_nav mission --two-hosts`): network namespaces of the run's
//! own for the UAV and the UGV, joined by a veth pair, each with its own roscore on its own
//! address and the radio's firewall (config/radio_firewall.nft); the UGV's half
//! (launch/ugv.launch: link_bridge and pure pursuit) started here, the UAV's (mission.launch
//! with two_hosts:=true) by the mission's own harness once its thread has entered the UAV's
//! namespace; between the two bridges the radio's relay (snow_link::relay) with the run's
//! faults. The simulation's wires (/clock to the UGV, /ugv/cmd_vel back) go straight over the
//! veth, outside the relay. Everything is removed when the run ends, also on failure (Drop).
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
pub const USER: &str = "uav";
/// In a run's output directory: the UAV side's password and the UGV side's dictionary.
pub const PASSWORD_FILE: &str = "link_password";
pub const DICTIONARY_FILE: &str = "link_users";

/// A fresh random password for the link, written (0600) to `out`'s password file and, as the
/// one `USER`'s line, to its dictionary; the dictionary's path.
pub fn write_credentials(out: &Path) -> Result<PathBuf> {
    let password: String = (0..24).map(|_| rand::thread_rng().sample(rand::distributions::Alphanumeric) as char).collect();
    let dict = out.join(DICTIONARY_FILE);
    std::fs::write(&dict, format!("{USER}:{password}\n"))?;
    std::fs::write(out.join(PASSWORD_FILE), &password)?;
    for f in [&dict, &out.join(PASSWORD_FILE)] {
        std::fs::set_permissions(f, std::os::unix::fs::PermissionsExt::from_mode(0o600))?;
    }
    Ok(dict)
}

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
    relay: Relay,
    /// The best-effort link's (UDP: the fast lane, snow_link::qos).
    relay_udp: Relay,
    password_file: PathBuf,
    radio: Radio,
    started: Instant,
    /// Where this thread's network namespace was before it entered the UAV's.
    home: Option<std::fs::File>,
    pub uav: Netns,
    pub ugv: RosHost,
}

fn stop(c: &mut Child) {
    crate::shutdown::stop_group(c, Duration::from_secs(6));
}

/// A host of a harness: a network namespace with its own roscore on `ip` and its own ROS_HOME;
/// the roscore stops (and what else of the host's is left is killed) when dropped, before the
/// namespace goes.
pub struct RosHost {
    core: Option<Child>,
    pub master: String,
    pub ip: String,
    pub ros_home: PathBuf,
    out: PathBuf,
    pub ns: Netns,
}

impl RosHost {
    /// A roscore in `ns` on `ip` (a free port), its log `<name>_roscore.log` in `out`.
    pub fn start(ns: Netns, ip: &str, out: &Path, name: &str) -> Result<RosHost> {
        let ros_home = out.join(format!("ros_{name}"));
        std::fs::create_dir_all(&ros_home)?;
        let port = ns.run_in(crate::master::free_port)??;
        let master = format!("http://{ip}:{port}");
        let log = out.join(format!("{name}_roscore.log"));
        let mut host = RosHost { core: None, master, ip: ip.to_string(), ros_home, out: out.to_path_buf(), ns };
        host.core = Some(host.command("roscore", &format!("{name}_roscore.log"))?.args(["-p", &port.to_string()]).spawn().context("roscore")?);
        let t0 = Instant::now();
        while !host.ns.run_in(|| crate::master::system_state(&host.master).is_ok())? {
            if t0.elapsed() > Duration::from_secs(30) {
                bail!("the {name} host's roscore did not come up (see {})", log.display());
            }
            std::thread::sleep(Duration::from_millis(200));
        }
        Ok(host)
    }

    /// `program` on this host, with its master, address and ROS_HOME, stdout and stderr to `log`
    /// in the output directory, in a process group of its own.
    pub fn command(&self, program: &str, log: &str) -> Result<Command> {
        let mut c = self.ns.command(program);
        let f = std::fs::File::create(self.out.join(log))?;
        c.env("ROS_MASTER_URI", &self.master).env("ROS_IP", &self.ip).env_remove("ROS_HOSTNAME").env("ROS_HOME", &self.ros_home).stdin(Stdio::null()).stderr(f.try_clone()?).stdout(f).process_group(0);
        Ok(c)
    }

    /// The first message on `topic` as YAML (`rostopic echo -n 1`), waiting `timeout` at most.
    pub fn echo_once(&self, topic: &str, timeout: Duration) -> Option<String> {
        let mut child = self.command("rostopic", "/dev/null").ok()?.args(["echo", "-n", "1", topic]).stdout(Stdio::piped()).spawn().ok()?;
        let t0 = Instant::now();
        while matches!(child.try_wait(), Ok(None)) && t0.elapsed() < timeout {
            std::thread::sleep(Duration::from_millis(100));
        }
        if matches!(child.try_wait(), Ok(None)) {
            stop(&mut child);
        }
        let mut text = String::new();
        std::io::Read::read_to_string(&mut child.stdout.take()?, &mut text).ok()?;
        let first = text.split("\n---").next().unwrap_or("").trim().to_string();
        (!first.is_empty()).then_some(first)
    }

    /// Stop the roscore and kill what of this host's run is left (by its ROS_HOME).
    fn stop(&mut self) {
        if let Some(c) = self.core.as_mut() {
            stop(c);
        }
        crate::shutdown::kill_rest_of_run(&self.ros_home);
    }
}

impl Drop for RosHost {
    fn drop(&mut self) {
        self.stop();
    }
}

impl TwoHosts {
    /// Make the two hosts, start the UGV's half and the relay; `seed` seeds the radio.
    /// `outages`: [start_s, duration_s] of wall time from the instant `start_outages` names (the
    /// simulator's clock at 0), none before it is called.
    pub fn start(out: &Path, radio: &Radio, outages: &[[f64; 2]], seed: u64) -> Result<TwoHosts> {
        static RUNS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let tag = format!("{}{}", std::process::id(), (b'a' + (n % 26) as u8) as char);
        let uav = Netns::create(&format!("snow_uav_{tag}"))?;
        let ugv = Netns::create(&format!("snow_ugv_{tag}"))?;
        veth(&uav, &format!("su{tag}"), &format!("{UAV_IP}/24"), &ugv, &format!("sg{tag}"), &format!("{UGV_IP}/24"))?;
        // the radio's firewalls: into the UGV only its bridge's endpoint, into the UAV only the
        // simulation's wires (a real UAV's bridge listens on nothing)
        ugv.firewall(&[&format!("sg{tag}")], &[RADIO_PORT])?;
        uav.firewall(&[&format!("su{tag}")], &[WIRES_PORT])?;
        let dict = write_credentials(out)?;
        let ugv = RosHost::start(ugv, UGV_IP, out, "ugv")?;
        let mut ugv_launch = ugv.command("roslaunch", "ugv_roslaunch.log")?;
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
        let cfg = RelayConfig { loss: radio.loss, latency_ms: radio.latency_ms, jitter_ms: radio.jitter_ms, bandwidth_kbps: radio.bandwidth_kbps, outages: outages.to_vec(), seed, ..Default::default() };
        let upstream = format!("{UGV_IP}:{RADIO_PORT}").parse()?;
        // one radio: the two links share its capacity (first come, first served) and its outages
        let (air, t0, outage_clock) = (relay::Air::new(cfg.bandwidth_kbps), Instant::now(), relay::OutageClock::held());
        let relay = uav.run_in(|| -> Result<Relay> { Ok(relay::start_with(air.clone(), t0, outage_clock.clone(), std::net::TcpListener::bind("127.0.0.1:0")?, upstream, cfg.clone())?) })??;
        let relay_udp = uav.run_in(|| -> Result<Relay> { Ok(relay::start_udp_with(air.clone(), t0, outage_clock, std::net::UdpSocket::bind("127.0.0.1:0")?, upstream, cfg)?) })??;
        Ok(TwoHosts { ugv_launch, relay, relay_udp, password_file: out.join(PASSWORD_FILE), radio: radio.clone(), started: Instant::now(), home: None, uav, ugv })
    }

    /// Move the calling thread into the UAV's host (the mission's harness runs there), until
    /// `finish`.
    pub fn enter_uav(&mut self) -> Result<()> {
        self.home = Some(snow_msgs::netns::save()?);
        self.uav.enter()
    }

    /// The radio's outages are counted from `at` (the simulator's clock at 0).
    pub fn start_outages(&self, at: Instant) {
        self.relay.outage_clock.start_at(at.saturating_duration_since(self.relay.started).as_secs_f64());
    }

    /// mission.launch's arguments for the UAV's half.
    pub fn uav_launch_args(&self) -> Vec<String> {
        vec![
            "two_hosts:=true".into(),
            // the reliable link with a small send buffer (the backlog waits in Zenoh's queues,
            // where control overtakes it) and the fast lane's best-effort one (the bridge gives
            // each its role: snow_link::config::with_link_roles)
            format!("link_connect:=['tcp/{}#so_sndbuf={}', 'udp/{}']", self.relay.addr, relay::QUEUE_BYTES, self.relay_udp.addr),
            format!("link_user:={USER}"),
            format!("link_password_file:={}", self.password_file.display()),
            format!("sim_wires_listen:=[tcp/{UAV_IP}:{WIRES_PORT}]"),
        ]
    }

    /// Stop the UGV's half and return this thread to its own namespace (again: a no-op).
    fn stop_ugv(&mut self) {
        stop(&mut self.ugv_launch);
        self.ugv.stop();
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
        let text = self.ugv.echo_once("/link/received", Duration::from_secs(5)).unwrap_or_default();
        let received: Option<serde_yaml::Value> = serde_yaml::from_str(&text).ok().filter(|v: &serde_yaml::Value| v.is_mapping());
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
            "trajectory_latency_p50_ms": f("trajectory_latency_p50_ms"),
            "trajectory_latency_p99_ms": f("trajectory_latency_p99_ms"),
            "path_latency_p50_ms": f("path_latency_p50_ms"),
            "path_latency_p99_ms": f("path_latency_p99_ms"),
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
