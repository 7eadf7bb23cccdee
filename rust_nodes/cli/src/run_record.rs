//! Run records: a measurement's JSON with what it was measured at (the command, the commit,
//! the machine, the date), written to docs/runs/ so that a figure can be traced and read back
//! (the mission report sets the benchmarks' figures beside what the nodes used).
use anyhow::{Context, Result};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::Command;

/// `v` with a `record` object: the command line, the commit (with `+dirty` when the tree had
/// changes), the date (UTC, RFC 3339) and the machine (host, CPUs, CPU model).
pub fn stamped(v: Value) -> Value {
    let out = |cmd: &str, args: &[&str]| Command::new(cmd).args(args).output().ok().filter(|o| o.status.success()).map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    let commit = out("git", &["rev-parse", "--short=10", "HEAD"]).unwrap_or_default();
    let dirty = out("git", &["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    let cpu_model = std::fs::read_to_string("/proc/cpuinfo").ok().and_then(|s| s.lines().find(|l| l.starts_with("model name")).and_then(|l| l.split(':').nth(1)).map(|m| m.trim().to_string()));
    let record = json!({
        "command": std::env::args().collect::<Vec<_>>().join(" "),
        "commit": if dirty { format!("{commit}+dirty") } else { commit },
        "date": out("date", &["-u", "+%Y-%m-%dT%H:%M:%SZ"]),
        "machine": {
            "host": out("hostname", &[]),
            "cpus": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(0),
            "cpu_model": cpu_model,
        },
    });
    let mut v = v;
    if let Some(o) = v.as_object_mut() {
        o.insert("record".into(), record);
    }
    v
}

/// Write `v`, stamped, to `path` (pretty JSON).
pub fn write(path: &Path, v: &Value) -> Result<()> {
    if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(d)?;
    }
    std::fs::write(path, serde_json::to_string_pretty(&stamped(v.clone()))? + "\n").with_context(|| format!("writing {}", path.display()))
}

/// Where the benchmarks' records of the node's work live: docs/runs/bench_<name>.json of the
/// checkout the command runs in.
pub fn bench_path(name: &str) -> PathBuf {
    PathBuf::from("docs/runs").join(format!("bench_{name}.json"))
}

/// A record read back, if it is there and is JSON.
pub fn read(path: &Path) -> Option<Value> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_record_is_stamped_and_reads_back() {
        let dir = std::env::temp_dir().join(format!("snow_nav_record_{}", std::process::id()));
        let p = dir.join("sub/bench_x.json");
        super::write(&p, &serde_json::json!({"ms_per_frame": 1.5})).unwrap();
        let v = super::read(&p).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(v["ms_per_frame"], 1.5);
        assert!(v["record"]["command"].is_string() && v["record"]["machine"]["cpus"].as_u64().unwrap() >= 1, "{v}");
        assert!(v["record"].get("commit").is_some() && v["record"].get("date").is_some());
    }
}
