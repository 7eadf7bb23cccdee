//! A private ROS master for harnesses (the integration tests, `snow_nav fuzz`): a roscore on a
//! free port (never 11311), nodes started with rosrun or roslaunch, `rosbag play --clock` and
//! `rosbag record`, and teardown of exactly the processes it started (each in its own process
//! group, stopped by PID with SIGINT, then SIGKILL after a grace period).
//!
//! Needs the environment of `env.sh` (ROS tools on PATH, the built workspace on
//! ROS_PACKAGE_PATH); `Ros::start` fails with a clear message otherwise.
use anyhow::{bail, Context, Result};
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A free TCP port on loopback other than 11311.
pub fn free_port() -> u16 {
    loop {
        let l = TcpListener::bind("127.0.0.1:0").expect("bind loopback");
        let p = l.local_addr().unwrap().port();
        if p != 11311 {
            return p;
        }
    }
}

/// Ports `Ros::start` tries before it gives up.
const START_ATTEMPTS: usize = 4;

/// The PID in a getPid answer.
fn master_pid(resp: &str) -> Option<u32> {
    match parse_response(resp)? {
        XVal::A(v) => match v.get(2) {
            Some(XVal::I(p)) => u32::try_from(*p).ok(),
            _ => None,
        },
        _ => None,
    }
}

/// The parent of process `pid` (/proc/PID/stat's fourth field).
fn parent_pid(pid: u32) -> Option<u32> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // the command name in parentheses may hold spaces: the fields after its closing one
    stat.rsplit_once(')')?.1.split_whitespace().nth(1)?.parse().ok()
}

struct Proc {
    name: String,
    child: Child,
    log: PathBuf,
}

pub struct Ros {
    pub port: u16,
    pub uri: String,
    pub dir: PathBuf,
    /// The host it runs on: a network namespace (None: this one) and the address its master
    /// and nodes listen on (ROS_IP).
    netns: Option<String>,
    pub ip: String,
    procs: Vec<Proc>,
}

fn which(prog: &str) -> bool {
    std::env::var_os("PATH").map_or(false, |p| std::env::split_paths(&p).any(|d| d.join(prog).is_file()))
}

impl Ros {
    /// Start a private roscore and wait until the master answers.
    pub fn start() -> Result<Ros> {
        Ros::start_on(free_port, None, "127.0.0.1")
    }

    /// A private roscore inside network namespace `ns`, listening on its address `ip`; the
    /// processes it starts run there too (a host of its own: crate::netns).
    pub fn start_in(ns: &crate::netns::Netns, ip: &str) -> Result<Ros> {
        let pick = || ns.run_in(free_port).expect("a thread in the namespace");
        Ros::start_on(pick, Some(ns.name.clone()), ip)
    }

    /// `start` on the ports `pick` gives, the next where one is taken.
    fn start_on(mut pick: impl FnMut() -> u16, netns: Option<String>, ip: &str) -> Result<Ros> {
        for tool in ["roscore", "rosrun", "roslaunch", "rosbag", "rosparam"] {
            if !which(tool) {
                bail!("`{tool}` not on PATH: run scripts/setup.sh and `source env.sh` before these tests");
            }
        }
        // the port is free when chosen, but another process may bind it before the master does
        // (a node's XML-RPC server, another test's master): then roscore fails, or a master
        // that is not ours answers on it; another port is tried
        let mut last = String::new();
        for _ in 0..START_ATTEMPTS {
            let port = pick();
            // a directory of this harness alone (its Drop removes it and kills what logs into
            // it), also where a failed attempt was on a port another harness of this process has
            static STARTED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
            let n = STARTED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let dir = std::env::temp_dir().join(format!("snow_nav_test_{}_{}_{n}", std::process::id(), port));
            std::fs::create_dir_all(&dir)?;
            let mut ros = Ros { port, uri: format!("http://{ip}:{port}"), dir, netns: netns.clone(), ip: ip.to_string(), procs: Vec::new() };
            let core = ros.spawn("roscore", "roscore", &["-p", &port.to_string()])?;
            let t0 = Instant::now();
            let ours = loop {
                if let Ok(resp) = ros.xmlrpc("getPid", &["/snow_nav_test"]) {
                    break master_pid(&resp).and_then(parent_pid) == Some(core);
                }
                let exited = ros.procs.last_mut().is_some_and(|p| !matches!(p.child.try_wait(), Ok(None)));
                if exited || t0.elapsed() > Duration::from_secs(30) {
                    break false;
                }
                std::thread::sleep(Duration::from_millis(100));
            };
            if ours {
                // rosout is started by roscore right after the master; give it a moment
                std::thread::sleep(Duration::from_millis(500));
                return Ok(ros);
            }
            last = format!("roscore on port {port} did not come up as this harness's master; log: {}", ros.log_tail("roscore"));
        }
        bail!("{last} ({START_ATTEMPTS} ports tried)")
    }

    /// A command with this master's environment (and the test's own ROS_HOME for logs).
    pub fn command(&self, program: &str, args: &[&str]) -> Command {
        let mut c = match &self.netns {
            Some(ns) => {
                let mut c = Command::new("ip");
                c.args(["netns", "exec", ns, program]);
                c
            }
            None => Command::new(program),
        };
        c.args(args).env("ROS_MASTER_URI", &self.uri).env("ROS_IP", &self.ip).env_remove("ROS_HOSTNAME").env("ROS_HOME", &self.dir).env("ROS_LOG_DIR", self.dir.join("log"));
        c
    }

    /// Run a command to completion (e.g. rosparam set, rosbag play); error on non-zero exit.
    pub fn run(&self, program: &str, args: &[&str], timeout: Duration) -> Result<String> {
        let mut child = self.command(program, args).stdout(Stdio::piped()).stderr(Stdio::piped()).process_group(0).spawn().with_context(|| format!("starting {program}"))?;
        let t0 = Instant::now();
        loop {
            if let Some(st) = child.try_wait()? {
                let mut out = String::new();
                child.stdout.take().unwrap().read_to_string(&mut out).ok();
                let mut err = String::new();
                child.stderr.take().unwrap().read_to_string(&mut err).ok();
                if !st.success() {
                    bail!("{program} {args:?} failed ({st}): {err}{out}");
                }
                return Ok(out + &err);
            }
            if t0.elapsed() > timeout {
                stop_group(&mut child, Duration::from_secs(3));
                bail!("{program} {args:?} timed out after {timeout:?}");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Start a long-running process in its own process group; returns its PID.
    pub fn spawn(&mut self, name: &str, program: &str, args: &[&str]) -> Result<u32> {
        let log = self.dir.join(format!("{name}.log"));
        let f = std::fs::File::create(&log)?;
        let child = self.command(program, args).stdin(Stdio::null()).stdout(f.try_clone()?).stderr(f).process_group(0).spawn().with_context(|| format!("starting {program}"))?;
        let pid = child.id();
        self.procs.push(Proc { name: name.to_string(), child, log });
        Ok(pid)
    }

    /// `rosrun pkg type args...` (rosrun execs the node, so the PID is the node's).
    pub fn node(&mut self, name: &str, pkg: &str, ty: &str, args: &[&str]) -> Result<u32> {
        let mut a = vec![pkg, ty];
        a.extend_from_slice(args);
        self.spawn(name, "rosrun", &a)
    }

    /// `roslaunch pkg file args...` against this master.
    pub fn launch(&mut self, name: &str, pkg: &str, file: &str, args: &[&str]) -> Result<u32> {
        let mut a = vec![pkg, file];
        a.extend_from_slice(args);
        self.spawn(name, "roslaunch", &a)
    }

    /// Publish one message with `rostopic pub -1` (waits until it is sent).
    pub fn publish_once(&self, topic: &str, ty: &str, yaml: &str) -> Result<String> {
        self.run("rostopic", &["pub", "-1", topic, ty, yaml], Duration::from_secs(30))
    }

    pub fn set_param(&self, name: &str, value: &str) -> Result<()> {
        self.run("rosparam", &["set", name, value], Duration::from_secs(20)).map(|_| ())
    }

    /// Start `rosbag record` of `topics` into `out`; stop it with `stop(pid)`.
    pub fn record(&mut self, out: &Path, topics: &[&str]) -> Result<u32> {
        let o = out.display().to_string();
        let mut a = vec!["record", "-O", o.as_str(), "--tcpnodelay"];
        a.extend_from_slice(topics);
        self.spawn("record", "rosbag", &a)
    }

    /// PID of the (last started) `rosbag record`.
    pub fn record_pid(&self) -> u32 {
        self.procs.iter().rev().find(|p| p.name == "record").map(|p| p.child.id()).expect("no recorder started")
    }

    /// `rosbag play --clock -q` (blocks until the bag has played); the number of messages in
    /// the bag. The bag is read whole first (`crate::bag`), and a play that printed an error
    /// fails: Debian's rosbag play exits 0 after a fatal read error on a truncated bag.
    pub fn play(&self, bag: &Path, extra: &[&str]) -> Result<usize> {
        let n = crate::bag::read_messages(bag, None).with_context(|| format!("{} before playing it", bag.display()))?.len();
        if n == 0 {
            bail!("{} holds no messages", bag.display());
        }
        let b = bag.display().to_string();
        let mut a = vec!["play", "--clock", "-q", b.as_str()];
        a.extend_from_slice(extra);
        let out = self.run("rosbag", &a, Duration::from_secs(300))?;
        if let Some(l) = out.lines().find(|l| l.contains("ERROR") || l.contains("Exception") || l.contains("rror reading")) {
            bail!("rosbag play {}: {l}", bag.display());
        }
        Ok(n)
    }

    /// How many processes were started so far (for `stop_from`).
    pub fn started(&self) -> usize {
        self.procs.len()
    }

    /// Stop the processes started since `started()` answered `n`, the last first.
    pub fn stop_from(&mut self, n: usize) {
        while self.procs.len() > n {
            let mut p = self.procs.pop().unwrap();
            stop_group(&mut p.child, Duration::from_secs(8));
        }
    }

    pub fn is_running(&mut self, pid: u32) -> bool {
        self.procs.iter_mut().find(|p| p.child.id() == pid).map_or(false, |p| matches!(p.child.try_wait(), Ok(None)))
    }

    /// Stop one started process (SIGINT to its group, then SIGKILL after `grace`).
    pub fn stop(&mut self, pid: u32) {
        if let Some(i) = self.procs.iter().position(|p| p.child.id() == pid) {
            let mut p = self.procs.remove(i);
            stop_group(&mut p.child, Duration::from_secs(8));
        }
    }

    /// Stop the master (the roscore and its rosout), leaving the nodes running without it.
    pub fn stop_master(&mut self) {
        if let Some(core) = self.procs.iter().find(|p| p.name == "roscore").map(|p| p.child.id()) {
            self.stop(core);
        }
    }

    pub fn log_tail(&self, name: &str) -> String {
        let path = self.procs.iter().find(|p| p.name == name).map(|p| p.log.clone()).unwrap_or_else(|| self.dir.join(format!("{name}.log")));
        let s = std::fs::read_to_string(path).unwrap_or_default();
        s.lines().rev().take(30).collect::<Vec<_>>().into_iter().rev().collect::<Vec<_>>().join("\n")
    }

    /// Wait until `topic` has a publisher and (optionally) `subscriber_node` subscribes to it.
    pub fn wait_for(&self, topic: &str, need_publisher: bool, subscriber: Option<&str>, timeout: Duration) -> Result<()> {
        let t0 = Instant::now();
        loop {
            if let Some((pubs, subs)) = self.xmlrpc("getSystemState", &["/snow_nav_test"]).ok().and_then(|r| system_state(&r)) {
                let ok_pub = !need_publisher || section_has(&pubs, topic, None);
                let ok_sub = subscriber.map_or(true, |n| section_has(&subs, topic, Some(n)));
                if ok_pub && ok_sub {
                    return Ok(());
                }
            }
            if t0.elapsed() > timeout {
                bail!("timed out waiting for {topic} (publisher {need_publisher}, subscriber {subscriber:?})");
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// Make this process a node `name` of this master (rosrust::init, once per process: a test
    /// or a command that publishes and subscribes itself), on the master's address (for a
    /// master in a namespace, the calling thread must have entered it: `Netns::enter`).
    pub fn join_as(&self, name: &str) {
        std::env::set_var("ROS_MASTER_URI", &self.uri);
        std::env::set_var("ROS_IP", &self.ip);
        std::env::remove_var("ROS_HOSTNAME");
        rosrust::init(name);
    }

    /// A minimal XML-RPC call to the master (string parameters); returns the response body.
    pub fn xmlrpc(&self, method: &str, params: &[&str]) -> Result<String> {
        self.call(&format!("{}:{}", self.ip, self.port), method, params)
    }

    /// `xmlrpc_call` from this harness's host.
    fn call(&self, addr: &str, method: &str, params: &[&str]) -> Result<String> {
        match &self.netns {
            Some(ns) => crate::netns::run_in(ns, || xmlrpc_call(addr, method, params))?,
            None => xmlrpc_call(addr, method, params),
        }
    }

    /// The PID of the running node `name` ("/ekf"), asked of the node itself (getPid on the
    /// URI the master has for it); None when the master does not know it or it does not answer
    /// (it died, or hangs).
    pub fn node_pid(&self, name: &str) -> Option<u32> {
        let resp = self.xmlrpc("lookupNode", &["/snow_nav_harness", name]).ok()?;
        let XVal::A(v) = parse_response(&resp)? else { return None };
        let XVal::S(uri) = v.get(2)? else { return None };
        let addr = uri.trim_start_matches("http://").trim_end_matches('/');
        let resp = self.call(addr, "getPid", &["/snow_nav_harness"]).ok()?;
        let XVal::A(v) = parse_response(&resp)? else { return None };
        match v.get(2)? {
            XVal::I(pid) => u32::try_from(*pid).ok(),
            _ => None,
        }
    }
}

/// One XML-RPC call (string parameters) to `addr` ("host:port"); the response body, an error
/// unless its status code is 1.
fn xmlrpc_call(addr: &str, method: &str, params: &[&str]) -> Result<String> {
    let body = format!(
        "<?xml version=\"1.0\"?><methodCall><methodName>{method}</methodName><params>{}</params></methodCall>",
        params.iter().map(|p| format!("<param><value><string>{p}</string></value></param>")).collect::<String>()
    );
    let mut s = TcpStream::connect(addr)?;
    s.set_read_timeout(Some(Duration::from_secs(5)))?;
    write!(s, "POST /RPC2 HTTP/1.0\r\nHost: {addr}\r\nContent-Type: text/xml\r\nContent-Length: {}\r\n\r\n{}", body.len(), body)?;
    let mut resp = String::new();
    s.read_to_string(&mut resp)?;
    match parse_response(&resp) {
        Some(XVal::A(v)) if v.first() == Some(&XVal::I(1)) => {}
        _ => bail!("{addr} answered: {resp}"),
    }
    Ok(resp)
}

/// An XML-RPC value, as much of it as the master's answers need.
#[derive(Debug, Clone, PartialEq)]
pub enum XVal {
    S(String),
    I(i64),
    A(Vec<XVal>),
}

fn skip_ws(s: &mut &str) {
    *s = s.trim_start();
}

fn eat(s: &mut &str, tag: &str) -> bool {
    skip_ws(s);
    if let Some(r) = s.strip_prefix(tag) {
        *s = r;
        true
    } else {
        false
    }
}

fn until<'a>(s: &mut &'a str, end: &str) -> Option<&'a str> {
    let i = s.find(end)?;
    let v = &s[..i];
    *s = &s[i + end.len()..];
    Some(v)
}

fn parse_value(s: &mut &str) -> Option<XVal> {
    if !eat(s, "<value>") {
        return None;
    }
    let v = if eat(s, "<array>") {
        eat(s, "<data>");
        let mut items = Vec::new();
        while let Some(v) = parse_value(s) {
            items.push(v);
        }
        if !(eat(s, "</data>") && eat(s, "</array>")) {
            return None;
        }
        XVal::A(items)
    } else if eat(s, "<string>") {
        XVal::S(until(s, "</string>")?.to_string())
    } else if eat(s, "<int>") {
        XVal::I(until(s, "</int>")?.trim().parse().ok()?)
    } else if eat(s, "<i4>") {
        XVal::I(until(s, "</i4>")?.trim().parse().ok()?)
    } else if eat(s, "<boolean>") {
        XVal::I(until(s, "</boolean>")?.trim().parse().ok()?)
    } else {
        let i = s.find("</value>")?;
        let v = XVal::S(s[..i].to_string());
        *s = &s[i..];
        v
    };
    if !eat(s, "</value>") {
        return None;
    }
    Some(v)
}

/// Parse the first `<value>` of a methodResponse.
pub fn parse_response(resp: &str) -> Option<XVal> {
    let i = resp.find("<value>")?;
    let mut s = &resp[i..];
    parse_value(&mut s)
}

/// (topic, nodes) lists of getSystemState: publishers and subscribers.
type TopicNodes = Vec<(String, Vec<String>)>;

fn system_state(resp: &str) -> Option<(TopicNodes, TopicNodes)> {
    let XVal::A(top) = parse_response(resp)? else { return None };
    let XVal::A(sections) = top.get(2)?.clone() else { return None };
    let conv = |x: &XVal| -> TopicNodes {
        let XVal::A(entries) = x else { return Vec::new() };
        entries
            .iter()
            .filter_map(|e| match e {
                XVal::A(pair) if pair.len() == 2 => match (&pair[0], &pair[1]) {
                    (XVal::S(t), XVal::A(ns)) => Some((t.clone(), ns.iter().filter_map(|n| if let XVal::S(n) = n { Some(n.clone()) } else { None }).collect())),
                    _ => None,
                },
                _ => None,
            })
            .collect()
    };
    Some((conv(sections.first()?), conv(sections.get(1)?)))
}

fn section_has(section: &TopicNodes, topic: &str, node: Option<&str>) -> bool {
    section.iter().any(|(t, ns)| t == topic && node.map_or(!ns.is_empty(), |n| ns.iter().any(|x| x == n)))
}

fn group_alive(pgid: i32) -> bool {
    unsafe { libc::kill(-pgid, 0) == 0 }
}

/// SIGINT to the process group of `child` (spawned with `process_group(0)`: all of it was
/// started by us), wait for every member to exit (e.g. `rosbag record`'s writer closing its
/// bag, roslaunch shutting its nodes down), SIGKILL to the group after `grace`, the child reaped.
pub fn stop_group(child: &mut Child, grace: Duration) {
    let pid = child.id() as i32;
    if matches!(child.try_wait(), Ok(None)) || group_alive(pid) {
        unsafe { libc::kill(-pid, libc::SIGINT) };
    }
    let t0 = Instant::now();
    while t0.elapsed() < grace {
        let leader_done = !matches!(child.try_wait(), Ok(None));
        if leader_done && !group_alive(pid) {
            return;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    unsafe { libc::kill(-pid, libc::SIGKILL) };
    let _ = child.wait();
}

/// SIGKILL to every process whose command line logs into `dir` (`__log:=DIR/...`: the nodes a
/// roslaunch of this harness started, each in a session of its own, which outlive a roslaunch
/// killed before it could stop them: a node sleeping on a clock that stopped with the bag never
/// sees the SIGINT); how many.
fn kill_logging_into(dir: &Path) -> usize {
    let needle = format!("__log:={}/", dir.display());
    let mut n = 0;
    for e in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let Some(pid) = e.file_name().to_str().and_then(|s| s.parse::<i32>().ok()) else { continue };
        let Ok(cmd) = std::fs::read(e.path().join("cmdline")) else { continue };
        if cmd.split(|&b| b == 0).any(|a| a.starts_with(needle.as_bytes())) {
            unsafe { libc::kill(pid, libc::SIGKILL) };
            n += 1;
        }
    }
    n
}

impl Drop for Ros {
    fn drop(&mut self) {
        // reverse order: nodes, then roscore last
        while let Some(mut p) = self.procs.pop() {
            stop_group(&mut p.child, Duration::from_secs(8));
        }
        let left = kill_logging_into(&self.dir);
        if left > 0 {
            eprintln!("[ros] {left} node(s) of this harness outlived their roslaunch: killed");
        }
        if std::env::var_os("SNOW_NAV_KEEP_TEST_LOGS").is_none() {
            std::fs::remove_dir_all(&self.dir).ok();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn parses_a_system_state_answer() {
        let r = "<?xml version='1.0'?>\n<methodResponse>\n<params>\n<param>\n<value><array><data>\n<value><int>1</int></value>\n<value><string>current system state</string></value>\n<value><array><data>\n<value><array><data>\n<value><array><data>\n<value><string>/rosout_agg</string></value>\n<value><array><data>\n<value><string>/rosout</string></value>\n</data></array></value>\n</data></array></value>\n</data></array></value>\n<value><array><data>\n<value><array><data>\n<value><string>/image</string></value>\n<value><array><data>\n<value><string>/otsu</string></value>\n</data></array></value>\n</data></array></value>\n</data></array></value>\n<value><array><data>\n</data></array></value>\n</data></array></value>\n</data></array></value>\n</param>\n</params>\n</methodResponse>\n";
        let (p, s) = system_state(r).unwrap();
        assert!(section_has(&p, "/rosout_agg", Some("/rosout")));
        assert!(section_has(&s, "/image", Some("/otsu")));
        assert!(!section_has(&s, "/image", Some("/other")));
        assert!(!section_has(&p, "/image", None));
    }
    #[test]
    fn a_get_pid_answer_and_a_processs_parent_are_read() {
        let r = "<?xml version='1.0'?>\n<methodResponse>\n<params>\n<param>\n<value><array><data>\n<value><int>1</int></value>\n<value><string></string></value>\n<value><int>4242</int></value>\n</data></array></value>\n</param>\n</params>\n</methodResponse>\n";
        assert_eq!(master_pid(r), Some(4242));
        assert_eq!(master_pid("<methodResponse/>"), None);
        assert_eq!(parent_pid(std::process::id()), Some(unsafe { libc::getppid() } as u32));
        assert_eq!(parent_pid(u32::MAX), None);
    }

    #[test]
    fn a_harness_is_its_own_masters_parent_and_a_taken_port_is_left_for_another() {
        // the first port picked is taken by another master (as when a port freed for the
        // harness is bound by someone else first): the harness starts on the next one, and it is
        // its own master that answers there
        let a = Ros::start().unwrap();
        let mut ports = [a.port, free_port()].into_iter();
        let b = Ros::start_on(|| ports.next().unwrap_or_else(free_port), None, "127.0.0.1").unwrap();
        assert_ne!(a.port, b.port);
        for r in [&a, &b] {
            let pid = master_pid(&r.xmlrpc("getPid", &["/t"]).unwrap()).unwrap();
            assert_eq!(parent_pid(pid), Some(r.procs[0].child.id()), "the master on {} is this harness's roscore's", r.port);
        }
    }

    #[test]
    fn free_port_is_never_the_default_master() {
        for _ in 0..50 {
            assert_ne!(free_port(), 11311);
        }
    }
}
