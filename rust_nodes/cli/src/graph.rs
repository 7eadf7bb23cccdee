//! The node / topic / frame diagram of a running launch: the master's system state and the TF
//! tree as Graphviz DOT (`snow_nav graph` turns it into SVG with Debian's `dot`).
use crate::master::SystemState;
use snow_msgs::bag::BagMessage;
use snow_msgs::msg::tf2_msgs::TFMessage;
use std::collections::{BTreeMap, BTreeSet};
use anyhow::{ensure, Context, Result};
use std::fmt::Write;
use std::path::Path;

/// The TF tree's links, (parent, child) frame pairs, in the bag's `/tf` and `/tf_static`.
pub fn frames_of(msgs: &[BagMessage]) -> BTreeSet<(String, String)> {
    msgs.iter()
        .filter(|m| m.topic == "/tf" || m.topic == "/tf_static")
        .filter_map(|m| m.decode::<TFMessage>().ok())
        .flat_map(|tf| tf.transforms.into_iter().map(|t| (t.header.frame_id, t.child_frame_id)))
        .collect()
}

/// Nodes left out of the diagram: ROS's own, the mission's recorder (the only reader of the
/// simulator's ground truth) and the command's own calls.
const HIDDEN_NODES: [&str; 3] = ["/rosout", "/record_sim", "/snow_nav_mission"];

/// Topics left out: logging, the clock and static TF every node touches (the frames are drawn
/// from TF itself), and the simulator's ground truth, which no node of the stack reads.
fn hidden_topic(t: &str) -> bool {
    matches!(t, "/rosout" | "/rosout_agg" | "/clock" | "/tf" | "/tf_static") || t.starts_with("/sim/")
}

/// DOT of the nodes (boxes), the topics between them (ellipses, with their types) and the TF
/// frames (`frames`: (parent, child) pairs). A topic is drawn when a shown node publishes or
/// subscribes it; a node when it touches a shown topic.
pub fn dot(state: &SystemState, frames: &BTreeSet<(String, String)>) -> String {
    let shown = |n: &String| !HIDDEN_NODES.contains(&n.as_str()) && !n.starts_with("/static_");
    let mut edges = BTreeSet::<(String, String)>::new();
    let mut topics = BTreeSet::<String>::new();
    let mut nodes = BTreeSet::<String>::new();
    for (list, out) in [(&state.publishers, true), (&state.subscribers, false)] {
        for (topic, ns) in list.iter().filter(|(t, _)| !hidden_topic(t)) {
            for n in ns.iter().filter(|n| shown(n)) {
                topics.insert(topic.clone());
                nodes.insert(n.clone());
                edges.insert(if out { (format!("n:{n}"), format!("t:{topic}")) } else { (format!("t:{topic}"), format!("n:{n}")) });
            }
        }
    }
    let types: BTreeMap<&str, &str> = state.types.iter().map(|(t, ty)| (t.as_str(), ty.as_str())).collect();
    let mut d = String::from("digraph snow_nav {\n  rankdir=LR;\n  node [fontname=\"DejaVu Sans\", fontsize=10];\n  edge [color=\"#555555\"];\n");
    for n in &nodes {
        let _ = writeln!(d, "  \"n:{n}\" [label=\"{}\", shape=box, style=\"filled,rounded\", fillcolor=\"#d7e6f5\"];", n.trim_start_matches('/'));
    }
    for t in &topics {
        let ty = types.get(t.as_str()).map_or(String::new(), |ty| format!("\\n{ty}"));
        let _ = writeln!(d, "  \"t:{t}\" [label=\"{t}{ty}\", shape=ellipse, fontsize=8, color=\"#888888\"];");
    }
    for (a, b) in &edges {
        let _ = writeln!(d, "  \"{a}\" -> \"{b}\";");
    }
    if !frames.is_empty() {
        d.push_str("  subgraph cluster_tf {\n    label=\"TF frames\";\n    fontname=\"DejaVu Sans\";\n    rankdir=TB;\n");
        for (p, c) in frames {
            let _ = writeln!(d, "    \"f:{p}\" [label=\"{p}\", shape=note, fontsize=9];\n    \"f:{c}\" [label=\"{c}\", shape=note, fontsize=9];\n    \"f:{p}\" -> \"f:{c}\";");
        }
        d.push_str("  }\n");
    }
    d.push_str("}\n");
    d
}

/// `dot_file` drawn as SVG at `svg` by Graphviz's `dot`, and copied beside it as `.dot`.
pub fn draw(dot_file: &Path, svg: &Path) -> Result<()> {
    let dot_text = std::fs::read_to_string(dot_file).with_context(|| format!("reading {}", dot_file.display()))?;
    if let Some(d) = svg.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(d)?;
    }
    let st = std::process::Command::new("dot").arg("-Tsvg").arg(dot_file).arg("-o").arg(svg).status().context("Graphviz's dot (the README's set-up installs graphviz)")?;
    ensure!(st.success(), "dot failed on {}", dot_file.display());
    std::fs::write(svg.with_extension("dot"), dot_text)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> SystemState {
        let l = |v: &[(&str, &[&str])]| v.iter().map(|(t, ns)| (t.to_string(), ns.iter().map(|n| n.to_string()).collect())).collect();
        SystemState {
            publishers: l(&[("/ugv/odometry", &["/tracker"]), ("/sim/ugv/odometry", &["/snow_sim"]), ("/rosout", &["/tracker"]), ("/tf_static", &["/static_map_odom"])]),
            subscribers: l(&[("/ugv/odometry", &["/planner", "/record_sim"]), ("/sim/ugv/odometry", &["/record_sim"])]),
            types: vec![("/ugv/odometry".into(), "nav_msgs/Odometry".into())],
        }
    }

    #[test]
    fn the_diagram_joins_publishers_to_subscribers_through_their_topics() {
        let frames = BTreeSet::from([("odom".to_string(), "ugv/base_link".to_string())]);
        let d = dot(&state(), &frames);
        assert!(d.contains("\"n:/tracker\" -> \"t:/ugv/odometry\";") && d.contains("\"t:/ugv/odometry\" -> \"n:/planner\";"), "{d}");
        assert!(d.contains("nav_msgs/Odometry"), "topic types are shown");
        assert!(d.contains("\"f:odom\" -> \"f:ugv/base_link\";"), "frames are drawn");
    }

    #[test]
    fn ground_truth_logging_the_recorder_and_static_tf_are_left_out() {
        let d = dot(&state(), &BTreeSet::new());
        for hidden in ["/sim/", "/rosout", "record_sim", "snow_sim", "static_map_odom", "cluster_tf"] {
            assert!(!d.contains(hidden), "{hidden} in {d}");
        }
    }
}
