//! Stopping from outside: SIGTERM, SIGINT and SIGHUP to `snow_nav` are taken as a request to
//! stop (a flag the commands that run processes poll), so that they stop their whole tree (each
//! child's process group, then the roscore) instead of leaving it running. A second signal of
//! the same kind while stopping has the default effect.
use std::sync::atomic::{AtomicI32, Ordering};

static SIGNAL: AtomicI32 = AtomicI32::new(0);

extern "C" fn on_signal(sig: libc::c_int) {
    SIGNAL.store(sig, Ordering::SeqCst);
    // the next one of this kind is not caught
    unsafe { libc::signal(sig, libc::SIG_DFL) };
}

/// Catch SIGTERM, SIGINT and SIGHUP from now on.
pub fn install() {
    for sig in [libc::SIGTERM, libc::SIGINT, libc::SIGHUP] {
        unsafe { libc::signal(sig, on_signal as *const () as libc::sighandler_t) };
    }
}

/// The signal that asked to stop, if one did.
pub fn requested() -> Option<i32> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

pub fn name(sig: i32) -> &'static str {
    match sig {
        libc::SIGTERM => "SIGTERM",
        libc::SIGINT => "SIGINT",
        libc::SIGHUP => "SIGHUP",
        _ => "a signal",
    }
}

/// Stop `child` and its process group (it was spawned with `process_group(0)`): the harness's
/// own (SIGINT to the group, roslaunch shuts its nodes down on it; SIGKILL after `grace`).
pub use snow_msgs::roscore::stop_group;

/// PIDs of the processes whose environment holds `ROS_HOME=<ros_home>`: those of one run, as
/// each run sets a ROS_HOME of its own (roslaunch starts each node in a session of its own, so
/// they are not in roslaunch's process group).
pub fn processes_of_run(ros_home: &std::path::Path) -> Vec<i32> {
    let want = format!("ROS_HOME={}", ros_home.display()).into_bytes();
    let me = std::process::id() as i32;
    let Ok(dir) = std::fs::read_dir("/proc") else { return Vec::new() };
    dir.filter_map(|e| e.ok()?.file_name().to_str()?.parse::<i32>().ok())
        .filter(|&pid| pid != me)
        .filter(|pid| std::fs::read(format!("/proc/{pid}/environ")).is_ok_and(|env| env.split(|&b| b == 0).any(|v| v == want.as_slice())))
        .collect()
}

/// SIGKILL whatever of the run is left (`processes_of_run`); how many there were.
pub fn kill_rest_of_run(ros_home: &std::path::Path) -> usize {
    let left = processes_of_run(ros_home);
    for &pid in &left {
        unsafe { libc::kill(pid, libc::SIGKILL) };
    }
    left.len()
}
