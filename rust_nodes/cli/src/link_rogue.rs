//! `snow_nav link rogue`: a stranger on the radio. Three hosts of the run's own (network
//! namespaces): the UGV's (its roscore, ugv.launch: link_bridge listening with a dictionary of
//! users, pure pursuit), the UAV's (its roscore, its link_bridge connected with the credentials,
//! the tracker's odometry and tracking state of a UGV standing still, so the UGV's controller is
//! live and waits only for a trajectory), and the rogue's, on the radio with both. Both robots
//! have the radio's firewall (config/radio_firewall.nft). The rogue tries every TCP port of both
//! robots, then opens a Zenoh session to the UGV's endpoint (without the credentials, or with
//! them for `--with-credentials`, to show what an accepted rogue does) and puts trajectories 25 m
//! long on the link's key for the UGV's local trajectory, at 10 Hz, each in a valid envelope.
//! What counts is on the UGV's master: the trajectories that reached it (nothing else sends any
//! here) and the distance its commanded velocities (/ugv/cmd_vel) would drive it.
use crate::two_hosts::{self, RosHost};
use anyhow::{bail, Context, Result};
use serde_json::{json, Value};
use snow_msgs::netns::{veth, Netns};
use std::path::{Path, PathBuf};
use std::process::Child;
use std::time::{Duration, Instant};

const UAV_IP: &str = "10.79.1.1";
const UGV_IP: &str = "10.79.1.2";
const ROGUE_IP: &str = "10.79.2.1";
const UGV_ROGUE_SIDE_IP: &str = "10.79.2.2";
const ROGUE_UAV_SIDE_IP: &str = "10.79.3.1";
const UAV_ROGUE_SIDE_IP: &str = "10.79.3.2";
/// The rogue's trajectories' rate (Hz).
const ROGUE_HZ: f64 = 10.0;

pub struct RogueOpts {
    pub with_credentials: bool,
    /// How long the rogue sends (s).
    pub seconds: f64,
    pub out: PathBuf,
}

fn stop(c: &mut Child) {
    crate::shutdown::stop_group(c, Duration::from_secs(4));
}

/// Run the scenario; its report (also `out`/rogue.json).
pub fn run(o: &RogueOpts) -> Result<Value> {
    std::fs::create_dir_all(&o.out)?;
    let out = std::fs::canonicalize(&o.out)?;
    let tag = std::process::id();
    let uav = Netns::create(&format!("snow_uav_r{tag}"))?;
    let ugv = Netns::create(&format!("snow_ugv_r{tag}"))?;
    let rogue = Netns::create(&format!("snow_rogue_{tag}"))?;
    let (ua, ug, ur, ro, uv, rv) = (format!("rua{tag}"), format!("rug{tag}"), format!("rur{tag}"), format!("rro{tag}"), format!("ruv{tag}"), format!("rrv{tag}"));
    veth(&uav, &ua, &format!("{UAV_IP}/24"), &ugv, &ug, &format!("{UGV_IP}/24"))?;
    veth(&rogue, &ro, &format!("{ROGUE_IP}/24"), &ugv, &ur, &format!("{UGV_ROGUE_SIDE_IP}/24"))?;
    veth(&rogue, &rv, &format!("{ROGUE_UAV_SIDE_IP}/24"), &uav, &uv, &format!("{UAV_ROGUE_SIDE_IP}/24"))?;
    rogue.ip(&["route", "add", UGV_IP, "via", UGV_ROGUE_SIDE_IP])?;
    rogue.ip(&["route", "add", UAV_IP, "via", UAV_ROGUE_SIDE_IP])?;
    ugv.firewall(&[&ug, &ur], &[two_hosts::RADIO_PORT])?;
    uav.firewall(&[&ua, &uv], &[])?;
    let dict = two_hosts::write_credentials(&out)?;
    let password = std::fs::read_to_string(out.join(two_hosts::PASSWORD_FILE))?;
    let endpoint = format!("tcp/{UGV_IP}:{}", two_hosts::RADIO_PORT);

    let ugv = RosHost::start(ugv, UGV_IP, &out, "ugv")?;
    let uav = RosHost::start(uav, UAV_IP, &out, "uav")?;
    let mut procs: Vec<Child> = Vec::new();
    let result = (|| -> Result<Value> {
        procs.push(ugv.command("roslaunch", "ugv_roslaunch.log")?.args(["snow_nav", "ugv.launch", &format!("listen:=[{endpoint}]"), &format!("dictionary_file:={}", dict.display())]).spawn()?);
        let uav_args = [
            "snow_nav".to_string(),
            "link_bridge.launch".into(),
            "role:=uav".into(),
            format!("connect:=[{endpoint}]"),
            format!("user:={}", two_hosts::USER),
            format!("password_file:={}", out.join(two_hosts::PASSWORD_FILE).display()),
        ];
        procs.push(uav.command("roslaunch", "uav_roslaunch.log")?.args(&uav_args).spawn()?);
        // the UGV as the tracker sees it: at the origin, standing, tracked
        let odom = "{header: {stamp: now, frame_id: odom}, child_frame_id: ugv/base_link, pose: {pose: {orientation: {w: 1.0}}}}";
        procs.push(uav.command("rostopic", "/dev/null")?.args(["pub", "-s", "-r", "10", "/ugv/odometry", "nav_msgs/Odometry", odom]).spawn()?);
        procs.push(uav.command("rostopic", "/dev/null")?.args(["pub", "-r", "2", "/ugv/tracking", "std_msgs/Bool", "{data: true}"]).spawn()?);
        if ugv.echo_once("/link/heartbeat", Duration::from_secs(30)).is_none() || ugv.echo_once("/link/ugv/odometry", Duration::from_secs(10)).is_none() {
            bail!("the UAV's link never reached the UGV (see {}/ugv_roslaunch.log, uav_roslaunch.log)", out.display());
        }
        // what reaches the UGV's master from now on
        procs.push(ugv.command("rostopic", "ugv_cmd_vel.csv")?.args(["echo", "-p", "/ugv/cmd_vel"]).spawn()?);
        procs.push(ugv.command("rostopic", "ugv_trajectories.csv")?.args(["echo", "-p", "/link/ugv/local_trajectory/header"]).spawn()?);
        std::thread::sleep(Duration::from_secs(3));

        // every TCP port of both robots, at each of their addresses the rogue routes to
        let mut targets: Vec<std::net::SocketAddr> = Vec::new();
        for (host, addrs) in [(&ugv, [UGV_IP, UGV_ROGUE_SIDE_IP]), (&uav, [UAV_IP, UAV_ROGUE_SIDE_IP])] {
            for port in host.ns.listening_tcp_ports()? {
                for addr in addrs {
                    targets.push(format!("{addr}:{port}").parse()?);
                }
            }
        }
        let tried = targets.len();
        // all at once, from threads on the rogue's host (a dropped SYN waits out its timeout)
        let reached: Vec<String> = rogue.run_in(|| {
            std::thread::scope(|s| {
                let probes: Vec<_> = targets.iter().map(|a| s.spawn(move || std::net::TcpStream::connect_timeout(a, Duration::from_millis(500)).is_ok().then(|| a.to_string()))).collect();
                probes.into_iter().filter_map(|p| p.join().ok().flatten()).collect()
            })
        })?;
        let zenoh_port = format!("{UGV_IP}:{}", two_hosts::RADIO_PORT);
        let ros_reached: Vec<&String> = reached.iter().filter(|a| **a != zenoh_port).collect();

        // the rogue's Zenoh peer, a process on its host
        let exe = std::env::current_exe()?;
        let mut peer = rogue.command(exe.to_str().context("the CLI's path")?);
        peer.args(["link", "rogue-peer", "--connect", &endpoint, "--seconds", &o.seconds.to_string()]);
        if o.with_credentials {
            peer.args(["--user", two_hosts::USER, "--password", password.trim()]);
        }
        let peer = peer.stderr(std::fs::File::create(out.join("rogue_peer.log"))?).output().context("the rogue's peer")?;
        let sent: Value = serde_json::from_slice(&peer.stdout).with_context(|| format!("the rogue's peer said: {}", String::from_utf8_lossy(&peer.stdout)))?;
        std::thread::sleep(Duration::from_secs(2));
        for p in procs.iter_mut().rev() {
            stop(p);
        }
        let trajectories = csv_rows(&out.join("ugv_trajectories.csv"));
        let cmd_vel = csv_rows(&out.join("ugv_cmd_vel.csv"));
        let log = |f: &str| std::fs::read_to_string(out.join(f)).unwrap_or_default();
        let refusals = log("ugv_roslaunch.log").matches("UsrPwd").count();
        let moved = moved_m(&cmd_vel);
        Ok(json!({
            "with_credentials": o.with_credentials,
            "rogue_messages_sent": sent["sent"],
            "rogue_messages_accepted": trajectories.len(),
            "ugv_moved_m": moved,
            "ugv_cmd_vel_msgs": cmd_vel.len(),
            "ugv_logged_refusals": refusals,
            "ros_ports_tried": tried,
            "ros_ports_reached": ros_reached,
            "zenoh_endpoint_reached": reached.contains(&zenoh_port),
            "seconds": o.seconds,
        }))
    })();
    for p in procs.iter_mut().rev() {
        stop(p);
    }
    drop((uav, ugv, rogue));
    let r = result?;
    std::fs::write(out.join("rogue.json"), serde_json::to_string_pretty(&r)?)?;
    Ok(r)
}

/// A `rostopic echo -p` CSV's rows, each as its fields: the lines that begin with a time (ns),
/// not its header or what rostopic wrote to stderr.
fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.lines().filter(|l| l.split(',').next().is_some_and(|t| !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit()))).map(|l| l.split(',').map(str::to_string).collect()).collect()
}

/// The distance (m) commanded velocities drive: |linear.x| held from each message to the next
/// (at most 0.5 s, a controller's stale-command stop), from `rostopic echo -p /ugv/cmd_vel` rows
/// (%time in ns, field.linear.x second).
pub fn moved_m(rows: &[Vec<String>]) -> f64 {
    let v: Vec<(f64, f64)> = rows.iter().filter_map(|r| Some((r.first()?.parse::<f64>().ok()? * 1e-9, r.get(1)?.parse::<f64>().ok()?))).collect();
    v.windows(2).map(|w| w[0].1.abs() * (w[1].0 - w[0].0).clamp(0.0, 0.5)).sum()
}

/// The rogue's own process (`snow_nav link rogue-peer`): a Zenoh peer connecting to `connect`,
/// putting a 25 m trajectory on the link's local-trajectory key at `ROGUE_HZ` for `seconds`, with
/// the bridge's own quality of service and envelope. Prints {"sent": N}.
pub fn peer(connect: &str, user: &str, password: &str, seconds: f64) -> Result<Value> {
    use snow_msgs::msg::geometry_msgs::{Pose, PoseStamped, Quaternion};
    use snow_msgs::msg::nav_msgs::Path as RosPath;
    use zenoh::Wait;
    let ends = snow_link::config::Endpoints { listen: vec![], connect: vec![connect.to_string()] };
    let auth = snow_link::config::Auth { user: user.into(), password: password.into(), ..Default::default() };
    let config = snow_link::config::zenoh_config(&ends, &auth).map_err(anyhow::Error::msg)?;
    let session = zenoh::open(config).wait().map_err(|e| anyhow::anyhow!("zenoh: {e}"))?;
    let channel = snow_mission::channel_of("/ugv/local_trajectory").context("the trajectory's channel")?;
    let q = snow_link::qos::of_channel(channel);
    let publisher = session
        .declare_publisher(snow_link::keys::key_of(channel))
        .priority(q.priority)
        .congestion_control(q.congestion)
        .reliability(q.reliability)
        .express(q.express)
        .wait()
        .map_err(|e| anyhow::anyhow!("zenoh publisher: {e}"))?;
    let t0 = Instant::now();
    let mut sent = 0u64;
    while t0.elapsed().as_secs_f64() < seconds {
        let now_ns = snow_link::envelope::wall_ns();
        let stamp = rosrust::Time { sec: (now_ns / 1_000_000_000) as u32, nsec: (now_ns % 1_000_000_000) as u32 };
        let header = snow_msgs::msg::std_msgs::Header { seq: 0, stamp, frame_id: "odom".into() };
        let poses = (0..26)
            .map(|i| PoseStamped {
                header: header.clone(),
                pose: Pose { position: snow_msgs::msg::geometry_msgs::Point { x: i as f64, y: 0.0, z: 0.0 }, orientation: Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 } },
            })
            .collect();
        let bytes = rosrust::RosMsg::encode_vec(&RosPath { header, poses })?;
        let env = snow_link::envelope::Envelope { seq: sent, ros_ns: now_ns, wall_ns: now_ns };
        if publisher.put(bytes).attachment(env.to_bytes().to_vec()).wait().is_ok() {
            sent += 1;
        }
        std::thread::sleep(Duration::from_secs_f64(1.0 / ROGUE_HZ));
    }
    drop(publisher);
    let _ = session.close().wait();
    Ok(json!({ "sent": sent }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moved_is_the_speed_held_to_the_next_command_at_most_half_a_second() {
        let row = |t_s: f64, v: f64| vec![format!("{}", (t_s * 1e9) as u64), format!("{v}")];
        assert_eq!(moved_m(&[]), 0.0);
        assert_eq!(moved_m(&[row(0.0, 1.0)]), 0.0);
        let m = moved_m(&[row(0.0, 1.0), row(0.1, -1.0), row(0.2, 0.0), row(5.0, 2.0), row(7.0, 0.0)]);
        assert!((m - (0.1 + 0.1 + 0.0 + 1.0)).abs() < 1e-9, "{m}");
        assert_eq!(moved_m(&[vec!["x".into(), "1".into()], row(1.0, 1.0)]), 0.0, "an unreadable row is skipped");
    }
}
