//! Points rosrust's message generation at Debian's `.msg` files (`/usr/share/<pkg>/msg`) and at
//! the project's own (`catkin_ws/src/<pkg>/msg`), so no shell variable is needed, and makes cargo
//! rebuild this crate when any of those files change.
use std::path::PathBuf;

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let project_msgs = manifest.join("../../catkin_ws/src").canonicalize().expect("catkin_ws/src");
    let mut paths = vec![project_msgs.display().to_string(), "/usr/share".to_string()];
    if let Ok(extra) = std::env::var("SNOW_NAV_EXTRA_MSG_PATH") {
        paths.push(extra);
    }
    println!("cargo:rustc-env=ROSRUST_MSG_PATH={}", paths.join(":"));
    println!("cargo:rerun-if-env-changed=SNOW_NAV_EXTRA_MSG_PATH");
    println!("cargo:rerun-if-changed=src/lib.rs");
    for entry in std::fs::read_dir(&project_msgs).unwrap().flatten() {
        let msg_dir = entry.path().join("msg");
        if msg_dir.is_dir() {
            println!("cargo:rerun-if-changed={}", msg_dir.display());
            for f in std::fs::read_dir(&msg_dir).unwrap().flatten() {
                println!("cargo:rerun-if-changed={}", f.path().display());
            }
        }
    }
    for pkg in ["std_msgs", "sensor_msgs", "geometry_msgs", "nav_msgs", "tf2_msgs", "rosgraph_msgs", "visualization_msgs", "diagnostic_msgs"] {
        println!("cargo:rerun-if-changed=/usr/share/{pkg}/msg");
    }
}
