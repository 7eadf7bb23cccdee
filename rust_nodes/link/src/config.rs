//! config/link_bridge.yaml: one robot's end of the link, and the Zenoh configuration made from
//! it. Zenoh runs as a peer with scouting off (it reaches only the endpoints named here, and
//! answers no one's multicast); a bridge that only connects listens nowhere.
use serde::{Deserialize, Serialize};
use snow_mission::LinkConfig;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The UAV's end: takes the channels from its master and sends them.
    Uav,
    /// The UGV's end: publishes what arrives under `prefix`.
    Ugv,
}

/// Zenoh's user/password authentication: the connecting side names `user` and `password` (or
/// `password_file`, a file holding it, so that it is not on the parameter server or in
/// roslaunch's output); the listening side checks them against `dictionary_file` (lines
/// `user:password`). Empty: none.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Auth {
    pub user: String,
    pub password: String,
    pub password_file: String,
    pub dictionary_file: String,
}

/// Zenoh endpoints ("tcp/10.0.0.2:7447").
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Endpoints {
    pub listen: Vec<String>,
    pub connect: Vec<String>,
}

/// The UAV side's budget for map updates and telemetry (control is never held back by it), and
/// how old each class may be, when sent and when received.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Budget {
    /// Token bucket: bytes per second and its depth (bytes).
    pub budget_bytes_per_s: f64,
    pub burst_bytes: f64,
    /// Framing counted per message (bytes).
    pub overhead_bytes: usize,
    /// Messages held per class at most (the oldest are dropped).
    pub queue_limit: usize,
    /// Control, map, telemetry older than this (s) are dropped.
    pub max_age_s: [f64; 3],
}

impl Default for Budget {
    fn default() -> Self {
        let l = LinkConfig::default();
        Budget { budget_bytes_per_s: l.budget_bytes_per_s, burst_bytes: l.burst_bytes, overhead_bytes: l.overhead_bytes, queue_limit: l.queue_limit, max_age_s: l.max_age_s }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BridgeParams {
    pub role: Role,
    /// The radio: by default the UGV listens and the UAV connects to it.
    pub zenoh: Endpoints,
    pub auth: Auth,
    /// Received topics are this prefix + the channel's name (/ugv/odometry -> /link/ugv/odometry).
    pub prefix: String,
    /// Heartbeats (control class, the fast lane) per second, sent by the UAV; the UGV's
    /// controller stops 0.5 s after the last: at 10 Hz four in a row must be lost for that.
    pub heartbeat_hz: f64,
    pub budget: Budget,
    /// The UAV side's clock (Hz) for what the budget holds back; control goes at once.
    pub tick_hz: f64,
    /// /link/stats per second.
    pub stats_hz: f64,
    /// The channel the UGV's controller follows (`receive::PLANNER`): its latency is the link's
    /// control latency (/link/received). The local trajectory with TEB, the global path without.
    pub controller_input: String,
    /// Simulation only: a second session standing in for the UGV's own wires (the simulator's
    /// /clock to the UGV host, its /ugv/cmd_vel back to the simulator), outside the radio and
    /// without authentication (between the harness's own namespaces). Empty: none.
    pub sim_wires: Endpoints,
}

impl Default for BridgeParams {
    fn default() -> Self {
        BridgeParams {
            role: Role::Ugv,
            zenoh: Endpoints { listen: vec!["tcp/127.0.0.1:7447".into()], connect: Vec::new() },
            auth: Auth::default(),
            prefix: "/link".into(),
            heartbeat_hz: 10.0,
            budget: Budget::default(),
            tick_hz: 50.0,
            stats_hz: 1.0,
            controller_input: "/ugv/local_trajectory".into(),
            sim_wires: Endpoints::default(),
        }
    }
}

impl BridgeParams {
    /// The budget as snow_mission's Link runs it here: its queues and token bucket, with nothing
    /// lost, delayed or fragmented (that is the radio's and Zenoh's).
    pub fn budget_link(&self) -> LinkConfig {
        let b = &self.budget;
        LinkConfig {
            budget_bytes_per_s: b.budget_bytes_per_s,
            burst_bytes: b.burst_bytes,
            overhead_bytes: b.overhead_bytes,
            loss: 0.0,
            latency_s: 0.0,
            outages: Vec::new(),
            mtu_bytes: usize::MAX / 2,
            queue_limit: b.queue_limit,
            max_age_s: b.max_age_s,
            seed: 0,
        }
    }
}

/// The connecting side's endpoints with the links' roles: where both a TCP and a UDP endpoint are
/// named, a TCP one without metadata carries the reliable priorities (`qos::RELIABLE_LINK`) and a
/// UDP one the fast lane's (`qos::FAST_LANE_LINK`); an endpoint with metadata of its own, or a
/// TCP endpoint alone (everything then goes by TCP), is kept as it is.
pub fn with_link_roles(connect: &[String]) -> Vec<String> {
    let proto = |e: &str| e.split('/').next().unwrap_or("").to_string();
    let both = connect.iter().any(|e| proto(e) == "tcp") && connect.iter().any(|e| proto(e) == "udp");
    connect
        .iter()
        .map(|e| {
            let meta = match proto(e).as_str() {
                "tcp" => crate::qos::RELIABLE_LINK,
                "udp" => crate::qos::FAST_LANE_LINK,
                _ => return e.clone(),
            };
            if !both || e.contains('?') {
                return e.clone();
            }
            match e.split_once('#') {
                Some((addr, config)) => format!("{addr}{meta}#{config}"),
                None => format!("{e}{meta}"),
            }
        })
        .collect()
}

/// A Zenoh configuration: a peer on these endpoints (the connecting ones `with_link_roles`), no
/// scouting, `auth` where given.
pub fn zenoh_config(ends: &Endpoints, auth: &Auth) -> Result<zenoh::Config, String> {
    let mut usrpwd = serde_json::Map::new();
    let mut password = auth.password.clone();
    if !auth.password_file.is_empty() {
        let p = std::fs::read_to_string(&auth.password_file).map_err(|e| format!("auth.password_file {}: {e}", auth.password_file))?;
        password = p.trim_end_matches(['\n', '\r']).to_string();
    }
    if !auth.user.is_empty() || !password.is_empty() {
        usrpwd.insert("user".into(), auth.user.clone().into());
        usrpwd.insert("password".into(), password.into());
    }
    if !auth.dictionary_file.is_empty() {
        if !std::path::Path::new(&auth.dictionary_file).is_file() {
            return Err(format!("auth.dictionary_file {} is not a file", auth.dictionary_file));
        }
        usrpwd.insert("dictionary_file".into(), auth.dictionary_file.clone().into());
    }
    let v = serde_json::json!({
        "mode": "peer",
        "listen": { "endpoints": ends.listen },
        "connect": { "endpoints": with_link_roles(&ends.connect) },
        "scouting": { "multicast": { "enabled": false }, "gossip": { "enabled": false } },
        // a reliable link and a best-effort one (qos::FAST_LANE_LINK) to the same peer
        "transport": { "auth": { "usrpwd": usrpwd }, "unicast": { "max_links": 2 } },
    });
    zenoh::Config::from_json5(&v.to_string()).map_err(|e| format!("zenoh configuration: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_auth_and_no_scouting() {
        let ends = Endpoints { listen: vec![], connect: vec!["tcp/10.0.0.2:7447".into()] };
        let auth = Auth { user: "uav".into(), password: "secret".into(), ..Default::default() };
        let c = zenoh_config(&ends, &auth).unwrap();
        let j = |k: &str| c.get_json(k).unwrap();
        assert!(j("connect/endpoints").contains("tcp/10.0.0.2:7447"));
        assert_eq!(j("scouting/multicast/enabled"), "false");
        assert_eq!(j("scouting/gossip/enabled"), "false");
        assert_eq!(j("transport/auth/usrpwd/user"), "\"uav\"");
        assert!(!j("listen/endpoints").contains("tcp"), "a bridge that connects listens nowhere: {}", j("listen/endpoints"));
        let dir = std::env::temp_dir().join(format!("snow_link_cfg_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("pw"), "from-a-file\n").unwrap();
        let from_file = Auth { user: "uav".into(), password_file: dir.join("pw").display().to_string(), ..Default::default() };
        assert_eq!(zenoh_config(&ends, &from_file).unwrap().get_json("transport/auth/usrpwd/password").unwrap(), "\"from-a-file\"");
        assert!(zenoh_config(&ends, &Auth { password_file: "/nonexistent/pw".into(), ..Default::default() }).is_err());
        let _ = std::fs::remove_dir_all(&dir);
        let missing = Auth { dictionary_file: "/nonexistent/dict".into(), ..Default::default() };
        assert!(zenoh_config(&ends, &missing).unwrap_err().contains("not a file"));
        assert!(zenoh_config(&Endpoints { listen: vec!["nonsense".into()], connect: vec![] }, &Auth::default()).is_err());
    }

    #[test]
    fn tcp_and_udp_endpoints_get_the_reliable_and_the_fast_lane_roles() {
        let v = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let both = with_link_roles(&v(&["tcp/10.0.0.2:7447#so_sndbuf=32768", "udp/10.0.0.2:7447"]));
        assert_eq!(both, v(&["tcp/10.0.0.2:7447?prio=2-7;rel=1#so_sndbuf=32768", "udp/10.0.0.2:7447?prio=1-1;rel=0"]));
        assert_eq!(with_link_roles(&v(&["tcp/10.0.0.2:7447"])), v(&["tcp/10.0.0.2:7447"]), "TCP alone carries every priority");
        let own = v(&["tcp/10.0.0.2:7447?prio=1-7;rel=1", "udp/10.0.0.2:7447?prio=1-1;rel=0"]);
        assert_eq!(with_link_roles(&own), own);
        let c = zenoh_config(&Endpoints { listen: vec![], connect: v(&["tcp/10.0.0.2:7447", "udp/10.0.0.2:7447"]) }, &Auth::default()).unwrap();
        assert!(c.get_json("connect/endpoints").unwrap().contains("udp/10.0.0.2:7447?prio=1-1;rel=0"), "{}", c.get_json("connect/endpoints").unwrap());
    }

    #[test]
    fn the_budget_loses_and_delays_nothing() {
        let p = BridgeParams { budget: Budget { budget_bytes_per_s: 1e4, max_age_s: [0.2, 5.0, 1.0], ..Default::default() }, ..Default::default() };
        let b = p.budget_link();
        assert_eq!((b.loss, b.latency_s, b.outages.len()), (0.0, 0.0, 0));
        assert_eq!((b.budget_bytes_per_s, b.max_age_s), (1e4, [0.2, 5.0, 1.0]));
        assert!(b.mtu_bytes > 1 << 40, "Zenoh fragments, not the budget");
    }

    #[test]
    fn the_config_file_documents_the_defaults() {
        let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../config/link_bridge.yaml"));
        snow_common::config::check_documents_defaults::<BridgeParams>(path, "snow_nav config link_bridge").unwrap();
    }
}
