//! `snow_nav fuzz`: the bad-input matrix. Under a private roscore with a simulated clock (this
//! process publishes /clock), each node of `targets::all()` is started as a user starts it and
//! fed good data (`targets::World`); then, for every input topic and every class of bad input
//! that applies to it (`cases`), the bad message goes out among the good data, and the case
//! passes when:
//! - alive: the node still answers its master with the same PID;
//! - finite: everything it put out meanwhile is sound (`snow_msgs::valid`);
//! - logged: a line on /rosout from the node, after the bad message, names the problem (one of
//!   the case's words; the bad message is sent again every 0.5 s for up to 2.5 s, as one kind of
//!   problem is logged at most once a second);
//! - recovered: its output (the target's topic, sound and, where it is stamped, from data after
//!   the bad message) comes within the target's recovery time of the last bad message.
use crate::fuzz::cases::{cases, Case, Expect};
use crate::fuzz::msg::{watch, Msg, Outputs, Pubs};
use crate::fuzz::targets::{all, Input, Target, World, CAMERA};
use anyhow::{bail, Result};
use serde_json::{json, Value};
use snow_msgs::msg::rosgraph_msgs::{Clock, Log};
use snow_msgs::roscore::Ros;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

mod cases;
mod msg;
mod targets;

pub struct FuzzOpts {
    /// Node names to run (empty: all).
    pub nodes: Vec<String>,
    /// The track fixture bag the good camera frame comes from.
    pub fixture: PathBuf,
    pub quiet: bool,
}

/// The simulated clock this process publishes: 100 s at the start, then wall time.
struct SimClock {
    t0: Instant,
}

const CLOCK_START_NS: u64 = 100_000_000_000;

impl SimClock {
    fn now_ns(&self) -> u64 {
        CLOCK_START_NS + self.t0.elapsed().as_nanos() as u64
    }
}

/// /rosout lines: when they came, the node, the level, the text.
type Logs = Arc<Mutex<Vec<(Instant, String, i8, String)>>>;

/// The good data of one target, sent by a thread of its own; the last stamp and count per topic.
struct Feed {
    world: Arc<World>,
    pubs: Arc<Pubs>,
    inputs: Vec<Input>,
    clock: Arc<SimClock>,
    state: Mutex<HashMap<&'static str, (u64, u64)>>,
}

impl Feed {
    fn seq(&self, topic: &str) -> u64 {
        self.state.lock().unwrap().get(topic).map_or(0, |s| s.1)
    }
    fn last_ns(&self, topic: &str) -> u64 {
        self.state.lock().unwrap().get(topic).map_or(0, |s| s.0)
    }
    fn send(&self, topic: &'static str, m: Msg, ns: u64) {
        self.pubs.send(topic, m);
        let mut st = self.state.lock().unwrap();
        let e = st.entry(topic).or_insert((0, 0));
        *e = (ns, e.1 + 1);
    }
    /// One good message of `topic` now (of the whole camera frame, for a camera topic).
    fn send_good(&self, topic: &'static str) {
        let ns = self.clock.now_ns();
        if CAMERA.contains(&topic) {
            for i in self.inputs.iter().filter(|i| CAMERA.contains(&i.topic)) {
                self.send(i.topic, self.world.good(i.topic, ns, 0), ns);
            }
        } else {
            self.send(topic, self.world.good(topic, ns, self.seq(topic)), ns);
        }
    }
    /// The camera frame's other topics, good, stamped as `bad`, so that the node pairs them.
    fn companions(&self, topic: &str, bad: &mut Msg) {
        if !CAMERA.contains(&topic) {
            return;
        }
        let ns = bad.stamp_ns().unwrap_or(0);
        for i in self.inputs.iter().filter(|i| CAMERA.contains(&i.topic) && i.topic != topic) {
            let mut m = self.world.good(i.topic, self.clock.now_ns(), 0);
            m.set_stamp_ns(ns);
            self.pubs.send(i.topic, m);
        }
    }
    fn latched(&self) -> impl Iterator<Item = &Input> {
        self.inputs.iter().filter(|i| i.period_s <= 0.0)
    }
    fn run(self: Arc<Self>, stop: Arc<AtomicBool>) {
        let mut next: HashMap<&str, Instant> = HashMap::new();
        for i in self.latched() {
            self.send_good(i.topic);
        }
        while !stop.load(Ordering::Relaxed) {
            let now = Instant::now();
            let mut camera_sent = false;
            for i in self.inputs.iter().filter(|i| i.period_s > 0.0) {
                let due = next.get(i.topic).map_or(true, |t| now >= *t);
                if !due {
                    continue;
                }
                next.insert(i.topic, now + Duration::from_secs_f64(i.period_s));
                if CAMERA.contains(&i.topic) {
                    if !camera_sent {
                        self.send_good(i.topic);
                        camera_sent = true;
                    }
                } else {
                    self.send_good(i.topic);
                }
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}

#[derive(Clone, Debug, serde::Serialize)]
struct CaseResult {
    node: String,
    topic: String,
    class: String,
    alive: bool,
    finite: bool,
    logged: bool,
    recovered: bool,
    /// The line that named the problem (or the node's last line after the bad message).
    log: Option<String>,
    /// What was unsound in the output, if anything.
    unsound: Option<String>,
    /// From the last bad message to the output (s).
    recovery_s: Option<f64>,
}

impl CaseResult {
    fn passed(&self) -> bool {
        self.alive && self.finite && self.logged && self.recovered
    }
    fn name(&self) -> String {
        format!("{}: {}: {}", self.node, self.topic, self.class)
    }
}

fn words_match(line: &str, words: &[&str]) -> bool {
    let l = line.to_lowercase();
    words.iter().any(|w| l.contains(&w.to_lowercase()))
}

/// Lines of `node` since `since`.
fn lines_since(logs: &Logs, node: &str, since: Instant) -> Vec<String> {
    logs.lock().unwrap().iter().filter(|(t, n, _, _)| *t >= since && n == node).map(|(_, _, _, m)| m.clone()).collect()
}

/// The first sound, active output after `after` (stamped, where it is, at or after `clock_ns`).
fn recovered_at(out: &Outputs, after: Instant, clock_ns: u64) -> Option<Instant> {
    out.lock().unwrap().iter().find(|o| o.at > after && o.active && o.problem.is_none() && o.stamp_ns.map_or(true, |s| s >= clock_ns)).map(|o| o.at)
}

fn unsound_since(out: &Outputs, since: Instant) -> Option<String> {
    out.lock().unwrap().iter().find(|o| o.at >= since && o.problem.is_some()).and_then(|o| o.problem.clone())
}

fn run_case(t: &Target, input: &Input, case: &Case, feed: &Feed, logs: &Logs, out: &Outputs, ros: &Ros, pid: u32) -> CaseResult {
    let t_case = Instant::now();
    let send_bad = || {
        let ns = feed.clock.now_ns();
        let good = feed.world.good(input.topic, ns, feed.seq(input.topic));
        for mut m in (case.make)(&good, ns, feed.last_ns(input.topic)) {
            feed.companions(input.topic, &mut m);
            feed.pubs.send(input.topic, m);
            std::thread::sleep(Duration::from_millis(20));
        }
    };
    send_bad();
    let mut logged_line = None;
    match case.expect {
        Expect::Logged(words) => {
            let mut last_send = Instant::now();
            while t_case.elapsed() < Duration::from_millis(2500) {
                std::thread::sleep(Duration::from_millis(50));
                if let Some(l) = lines_since(logs, t.node, t_case).into_iter().find(|l| words_match(l, words)) {
                    logged_line = Some(l);
                    break;
                }
                if last_send.elapsed() >= Duration::from_millis(500) {
                    send_bad();
                    last_send = Instant::now();
                }
            }
        }
        Expect::Accepted => std::thread::sleep(Duration::from_millis(300)),
    }
    let t_bad = Instant::now();
    let clock_bad = feed.clock.now_ns();
    // a valid message that replaced a latched input (an empty path cancels the plan): the good
    // one again; and the target's request for new output
    if case.expect == Expect::Accepted && input.period_s <= 0.0 {
        feed.send_good(input.topic);
    }
    if let Some(k) = t.kick {
        feed.send_good(k);
    }
    let limit = Duration::from_secs_f64(t.recovery_s);
    let mut rec = None;
    while t_bad.elapsed() < limit + Duration::from_millis(100) {
        if let Some(at) = recovered_at(out, t_bad, clock_bad) {
            rec = Some(at.duration_since(t_bad).as_secs_f64());
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let alive = ros.node_pid(t.node) == Some(pid);
    let logged = matches!(case.expect, Expect::Accepted) || logged_line.is_some();
    let log = logged_line.or_else(|| lines_since(logs, t.node, t_case).pop());
    let unsound = unsound_since(out, t_case);
    CaseResult {
        node: t.name().into(),
        topic: input.topic.into(),
        class: case.class.into(),
        alive,
        finite: unsound.is_none(),
        logged,
        recovered: rec.is_some_and(|r| r <= t.recovery_s),
        log,
        unsound,
        recovery_s: rec,
    }
}

/// Run one target's cases: start it, feed it, wait for its first output, then case by case.
fn run_target(ros: &mut Ros, t: &Target, world: &Arc<World>, clock: &Arc<SimClock>, logs: &Logs, dir: &std::path::Path, quiet: bool) -> Result<Vec<CaseResult>> {
    let pubs = Arc::new(Pubs::default());
    for i in &t.inputs {
        let sample = world.good(i.topic, clock.now_ns(), 0);
        pubs.advertise(i.topic, &sample, i.period_s <= 0.0)?;
    }
    let out: Outputs = Default::default();
    let _watch = watch(t.output.0, t.output.1, out.clone())?;
    let first = ros.started();
    t.start(ros, dir)?;
    for i in &t.inputs {
        ros.wait_for(i.topic, false, Some(t.node), Duration::from_secs(60))?;
    }
    let feed = Arc::new(Feed { world: world.clone(), pubs: pubs.clone(), inputs: t.inputs.clone(), clock: clock.clone(), state: Mutex::new(HashMap::new()) });
    let stop = Arc::new(AtomicBool::new(false));
    let feeder = {
        let (f, s) = (feed.clone(), stop.clone());
        std::thread::spawn(move || f.run(s))
    };
    if let Some(k) = t.kick {
        std::thread::sleep(Duration::from_millis(500));
        feed.send_good(k);
    }
    let t0 = Instant::now();
    let warm = loop {
        if recovered_at(&out, t0, 0).is_some() {
            break true;
        }
        if t0.elapsed() > Duration::from_secs(60) {
            break false;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut results = Vec::new();
    let pid = ros.node_pid(t.node);
    match (warm, pid) {
        (true, Some(pid)) => {
            for input in &t.inputs {
                for case in cases(input.role).into_iter().filter(|c| !t.skip.contains(&c.class)) {
                    let r = run_case(t, input, &case, &feed, logs, &out, ros, pid);
                    if !quiet && !r.passed() {
                        eprintln!("[fuzz] FAIL {} (alive {}, finite {}, logged {}, recovered {}): {}", r.name(), r.alive, r.finite, r.logged, r.recovered, r.log.as_deref().unwrap_or("no log line"));
                    }
                    results.push(r);
                    std::thread::sleep(Duration::from_millis(100));
                }
            }
        }
        _ => {
            // no output from good data: every case fails, and says why
            let why = if pid.is_none() { "the node is not running" } else { "no output from good data in 60 s" };
            eprintln!("[fuzz] {}: {why}", t.name());
            for input in &t.inputs {
                for case in cases(input.role).into_iter().filter(|c| !t.skip.contains(&c.class)) {
                    results.push(CaseResult {
                        node: t.name().into(),
                        topic: input.topic.into(),
                        class: case.class.into(),
                        alive: pid.is_some(),
                        finite: true,
                        logged: false,
                        recovered: false,
                        log: Some(why.into()),
                        unsound: None,
                        recovery_s: None,
                    });
                }
            }
        }
    }
    stop.store(true, Ordering::Relaxed);
    let _ = feeder.join();
    pubs.clear();
    ros.stop_from(first);
    Ok(results)
}

pub fn run(o: &FuzzOpts) -> Result<Value> {
    let targets: Vec<Target> = all().into_iter().filter(|t| o.nodes.is_empty() || o.nodes.iter().any(|n| n == t.name())).collect();
    if targets.is_empty() {
        bail!("no such node: {:?} (the matrix has {})", o.nodes, all().iter().map(|t| t.name()).collect::<Vec<_>>().join(", "));
    }
    let world = Arc::new(World::load(&o.fixture)?);
    let mut ros = Ros::start()?;
    ros.set_param("/use_sim_time", "true")?;
    // this process is a node of that master too: it publishes the clock and the data
    ros.join_as("snow_nav_fuzz");
    let logs: Logs = Default::default();
    let l = logs.clone();
    let _rosout = rosrust::subscribe("/rosout", 1000, move |m: Log| l.lock().unwrap().push((Instant::now(), m.name, m.level, m.msg))).map_err(|e| anyhow::anyhow!("subscribing /rosout: {e}"))?;
    let clock = Arc::new(SimClock { t0: Instant::now() });
    let clock_pub = rosrust::publish::<Clock>("/clock", 10).map_err(|e| anyhow::anyhow!("advertising /clock: {e}"))?;
    let stop = Arc::new(AtomicBool::new(false));
    let ticker = {
        let (c, s) = (clock.clone(), stop.clone());
        std::thread::spawn(move || {
            while !s.load(Ordering::Relaxed) {
                let _ = clock_pub.send(Clock { clock: rosrust::Time::from_nanos(c.now_ns() as i64) });
                std::thread::sleep(Duration::from_millis(5));
            }
        })
    };
    let t0 = Instant::now();
    let dir = ros.dir.clone();
    let mut results = Vec::new();
    let mut per_node = Vec::new();
    for t in &targets {
        let r = run_target(&mut ros, t, &world, &clock, &logs, &dir, o.quiet)?;
        let passed = r.iter().filter(|c| c.passed()).count();
        if !o.quiet {
            eprintln!("[fuzz] {}: {passed} of {} cases pass", t.name(), r.len());
        }
        per_node.push(json!({"node": t.name(), "cases": r.len(), "passed": passed}));
        results.extend(r);
    }
    stop.store(true, Ordering::Relaxed);
    let _ = ticker.join();
    let count = |f: fn(&CaseResult) -> bool| results.iter().filter(|c| f(c)).count();
    Ok(json!({
        "cases": results.len(),
        "survived": count(|c| c.alive),
        "finite": count(|c| c.finite),
        "logged": count(|c| c.logged),
        "recovered": count(|c| c.recovered),
        "passed": count(|c| c.passed()),
        "failing": results.iter().filter(|c| !c.passed()).map(|c| c.name()).collect::<Vec<_>>(),
        "nodes": per_node,
        "details": results,
        "seconds": t0.elapsed().as_secs_f64(),
    }))
}
