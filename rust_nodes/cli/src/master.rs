//! Talking to a ROS master as rostopic and rosparam do: XML-RPC over HTTP on its port, the
//! system state (who publishes and subscribes what) and parameters.
use anyhow::{Context, Result};
use std::io::Write;
use std::time::Duration;

/// A free TCP port on loopback (for a private roscore).
pub fn free_port() -> Result<u16> {
    Ok(std::net::TcpListener::bind("127.0.0.1:0")?.local_addr()?.port())
}

/// One XML-RPC call to the master (as rostopic and rosparam make them): the response's XML.
fn master_call(master: &str, method: &str, params: &[&str]) -> Result<String> {
    let host = master.trim_start_matches("http://").trim_end_matches('/');
    let params: String = params.iter().map(|p| format!("<param><value><string>{p}</string></value></param>")).collect();
    let body = format!("<?xml version=\"1.0\"?><methodCall><methodName>{method}</methodName><params>{params}</params></methodCall>");
    let mut c = std::net::TcpStream::connect(host).with_context(|| format!("the master at {master}"))?;
    c.set_read_timeout(Some(Duration::from_secs(5)))?;
    write!(c, "POST /RPC2 HTTP/1.0\r\nHost: {host}\r\nContent-Type: text/xml\r\nContent-Length: {}\r\n\r\n{body}", body.len())?;
    let mut resp = String::new();
    std::io::Read::read_to_string(&mut c, &mut resp)?;
    let xml = resp.split_once("\r\n\r\n").map_or("", |(_, b)| b).to_string();
    anyhow::ensure!(xml.contains("<methodResponse>"), "the master's answer is not an XML-RPC response");
    Ok(xml)
}

/// Who publishes and who subscribes each topic: (topic, node names), as the master's
/// getSystemState answers (its services are left out), and each topic's type (getTopicTypes).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SystemState {
    pub publishers: Vec<(String, Vec<String>)>,
    pub subscribers: Vec<(String, Vec<String>)>,
    /// (topic, message type), for the topics the master knows a type of.
    pub types: Vec<(String, String)>,
}

impl SystemState {
    /// The union of this state and `other`: every (topic, node) pair and topic type either
    /// holds, in topic and node order. A run's checks merged: nodes that came up late or went
    /// down early (shutting down, or killed) are kept.
    pub fn merge(&mut self, other: SystemState) {
        use std::collections::{BTreeMap, BTreeSet};
        let union = |a: &mut Vec<(String, Vec<String>)>, b: Vec<(String, Vec<String>)>| {
            let mut m: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
            for (t, ns) in a.drain(..).chain(b) {
                m.entry(t).or_default().extend(ns);
            }
            *a = m.into_iter().map(|(t, ns)| (t, ns.into_iter().collect())).collect();
        };
        union(&mut self.publishers, other.publishers);
        union(&mut self.subscribers, other.subscribers);
        let types: BTreeMap<String, String> = self.types.drain(..).chain(other.types).collect();
        self.types = types.into_iter().collect();
    }
}

/// The master's system state and topic types (as `rostopic info` asks them).
pub fn system_state(master: &str) -> Result<SystemState> {
    let mut s = parse_system_state(&master_call(master, "getSystemState", &["/snow_nav_mission"])?);
    s.types = parse_topic_types(&master_call(master, "getTopicTypes", &["/snow_nav_mission"])?);
    Ok(s)
}

/// getTopicTypes' answer [code, status, [[topic, type], ...]]: the pairs.
fn parse_topic_types(xml: &str) -> Vec<(String, String)> {
    let strings: Vec<&str> = xml.split("<string>").skip(1).filter_map(|r| r.split("</string>").next()).collect();
    // the first string is the status message
    strings.get(1..).unwrap_or_default().chunks_exact(2).map(|p| (p[0].to_string(), p[1].to_string())).collect()
}

/// sim_node's pace parameter (launch/sim.launch names the node snow_sim).
const SIM_PACE_PARAM: &str = "/snow_sim/pace";

/// The simulator's pace, [sim s, wall s] since its first step (sim_node's ~pace), if it has
/// set it.
pub fn sim_pace(master: &str) -> Option<(f64, f64)> {
    let xml = master_call(master, "getParam", &["/snow_nav_mission", SIM_PACE_PARAM]).ok()?;
    let v = doubles_of(&xml);
    // [code, status, [sim, wall]]: the two doubles; a missing parameter answers code -1
    (v.len() == 2).then(|| (v[0], v[1]))
}

/// The `<double>` values of an XML-RPC answer, in order.
fn doubles_of(xml: &str) -> Vec<f64> {
    xml.split("<double>").skip(1).filter_map(|r| r.split("</double>").next()?.trim().parse().ok()).collect()
}

/// getSystemState's answer [code, status, [publishers, subscribers, services]], each a list of
/// [topic, [node, ...]].
fn parse_system_state(xml: &str) -> SystemState {
    let unescape = |t: &str| t.replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&");
    let (mut depth, mut section) = (0usize, None::<usize>);
    let mut lists: [Vec<(String, Vec<String>)>; 2] = [Vec::new(), Vec::new()];
    let mut rest = xml;
    while let Some(i) = rest.find('<') {
        rest = &rest[i..];
        if let Some(r) = rest.strip_prefix("<array>") {
            depth += 1;
            if depth == 3 {
                section = Some(section.map_or(0, |k| k + 1));
            }
            if depth == 4 {
                if let Some(list) = section.and_then(|k| lists.get_mut(k)) {
                    list.push((String::new(), Vec::new()));
                }
            }
            rest = r;
        } else if let Some(r) = rest.strip_prefix("</array>") {
            depth = depth.saturating_sub(1);
            rest = r;
        } else if let Some(r) = rest.strip_prefix("<string>") {
            let end = r.find("</string>").unwrap_or(r.len());
            let text = unescape(&r[..end]);
            if let Some(e) = section.and_then(|k| lists.get_mut(k)).and_then(|l| l.last_mut()) {
                match depth {
                    4 => e.0 = text,
                    5 => e.1.push(text),
                    _ => {}
                }
            }
            rest = &r[end..];
        } else {
            rest = &rest[1..];
        }
    }
    let [publishers, subscribers] = lists;
    SystemState { publishers, subscribers, types: Vec::new() }
}

#[cfg(test)]
mod tests {
    #[test]
    fn publishers_and_subscribers_are_read_from_the_masters_system_state() {
        // the shape of rosmaster's answer (Python's xmlrpc: one element a line)
        let xml = "<?xml version='1.0'?>\n<methodResponse>\n<params>\n<param>\n<value><array><data>\n<value><int>1</int></value>\n<value><string>current system state</string></value>\n<value><array><data>\n\
            <value><array><data>\n<value><array><data>\n<value><string>/sim/ugv/odometry</string></value>\n<value><array><data>\n<value><string>/snow_sim</string></value>\n</data></array></value>\n</data></array></value>\n</data></array></value>\n\
            <value><array><data>\n<value><array><data>\n<value><string>/sim/ugv/odometry</string></value>\n<value><array><data>\n<value><string>/record_sim</string></value>\n<value><string>/a&amp;b</string></value>\n</data></array></value>\n</data></array></value>\n\
            <value><array><data>\n<value><string>/ugv/odometry</string></value>\n<value><array><data>\n<value><string>/teb</string></value>\n</data></array></value>\n</data></array></value>\n</data></array></value>\n\
            <value><array><data>\n<value><array><data>\n<value><string>/teb/get_loggers</string></value>\n<value><array><data>\n<value><string>/teb</string></value>\n</data></array></value>\n</data></array></value>\n</data></array></value>\n\
            </data></array></value>\n</data></array></value>\n</param>\n</params>\n</methodResponse>\n";
        let s = super::parse_system_state(xml);
        assert_eq!(
            s.subscribers,
            vec![("/sim/ugv/odometry".to_string(), vec!["/record_sim".to_string(), "/a&b".to_string()]), ("/ugv/odometry".to_string(), vec!["/teb".to_string()])],
            "the publishers and services lists are not subscribers"
        );
        assert_eq!(s.publishers, vec![("/sim/ugv/odometry".to_string(), vec!["/snow_sim".to_string()])], "the services are not publishers");
        assert_eq!(super::parse_system_state("<methodResponse></methodResponse>"), super::SystemState::default());
    }

    #[test]
    fn merged_states_keep_every_publisher_and_subscriber_either_held() {
        let st = |p: &[(&str, &[&str])], ty: &[(&str, &str)]| super::SystemState {
            publishers: p.iter().map(|(t, ns)| (t.to_string(), ns.iter().map(|n| n.to_string()).collect())).collect(),
            subscribers: Vec::new(),
            types: ty.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect(),
        };
        // the first check saw the whole stack; the last, during shut-down, only what was left
        let mut a = st(&[("/map/costmap", &["/mapper"]), ("/ugv/cmd_vel", &["/pure_pursuit"])], &[("/map/costmap", "nav_msgs/OccupancyGrid")]);
        a.merge(st(&[("/ugv/cmd_vel", &["/pure_pursuit", "/teleop"]), ("/explore/done", &["/explorer"])], &[("/explore/done", "std_msgs/Bool")]));
        assert_eq!(
            a,
            st(
                &[("/explore/done", &["/explorer"]), ("/map/costmap", &["/mapper"]), ("/ugv/cmd_vel", &["/pure_pursuit", "/teleop"])],
                &[("/explore/done", "std_msgs/Bool"), ("/map/costmap", "nav_msgs/OccupancyGrid")]
            )
        );
    }

    #[test]
    fn topic_types_are_the_pairs_after_the_status() {
        let xml = "<methodResponse><params><param><value><array><data><value><int>1</int></value><value><string>current topics</string></value><value><array><data>\
            <value><array><data><value><string>/clock</string></value><value><string>rosgraph_msgs/Clock</string></value></data></array></value>\
            <value><array><data><value><string>/ugv/cmd_vel</string></value><value><string>geometry_msgs/Twist</string></value></data></array></value>\
            </data></array></value></data></array></value></param></params></methodResponse>";
        assert_eq!(super::parse_topic_types(xml), vec![("/clock".into(), "rosgraph_msgs/Clock".into()), ("/ugv/cmd_vel".into(), "geometry_msgs/Twist".into())]);
        assert!(super::parse_topic_types("<methodResponse></methodResponse>").is_empty());
    }

    #[test]
    fn the_doubles_of_an_xml_rpc_answer_are_read_in_order() {
        assert_eq!(super::doubles_of("<value><double>81.5</double></value><value><double>90</double></value>"), vec![81.5, 90.0]);
    }
}
