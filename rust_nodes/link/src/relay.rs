//! The radio's faults between the two bridges, for the harnesses (tests, two-host missions) and
//! not part of either robot's stack: this kernel has no netem, so a TCP relay that the UAV's
//! bridge connects to and that connects on to the UGV's endpoint delays, throttles and stops
//! what crosses it, seeded.
//!
//! Zenoh's link is TCP, so a lost radio packet is not a hole in the stream but a retransmission:
//! each `MSS`-byte segment is lost with probability `loss`, and then it and everything behind it
//! wait `retransmit_ms` more (head-of-line blocking, as TCP does). One-way `latency_ms` plus a
//! uniform `jitter_ms` either way, order kept; `bandwidth_kbps` (kilobits per second, each way)
//! as a token bucket of `BURST_S` of traffic; during `outages` ([start_s, duration_s] from the
//! relay's start, or from when `Relay::outage_clock` is started) nothing is forwarded, and what
//! waits goes when it ends (a long outage may let Zenoh's lease expire and the session close; the
//! bridge reconnects).
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::io::{Read, Write};
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A TCP segment's payload on an Ethernet-sized path (bytes).
pub const MSS: usize = 1448;
/// The bandwidth bucket's depth (s of traffic at the cap).
pub const BURST_S: f64 = 0.05;
/// What the radio holds queued each way (bytes), as a modem's buffer: beyond it the sender's
/// TCP is held back, and the sender's own queues (Zenoh's, by priority) fill instead.
pub const QUEUE_BYTES: usize = 32 * 1024;
/// Read size (bytes): the queue holds QUEUE_BYTES / CHUNK chunks.
const CHUNK: usize = 4 * 1024;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RelayConfig {
    /// Probability that a segment is lost (and retransmitted).
    pub loss: f64,
    pub latency_ms: f64,
    pub jitter_ms: f64,
    /// Each way, kilobits per second; 0: no cap.
    pub bandwidth_kbps: f64,
    /// [start_s, duration_s] from the outage clock's start (the relay's, unless it is held:
    /// `OutageClock`).
    pub outages: Vec<[f64; 2]>,
    /// What a lost segment costs (ms): TCP's retransmission timeout.
    pub retransmit_ms: f64,
    pub seed: u64,
}

impl Default for RelayConfig {
    fn default() -> Self {
        RelayConfig { loss: 0.0, latency_ms: 0.0, jitter_ms: 0.0, bandwidth_kbps: 0.0, outages: Vec::new(), retransmit_ms: 200.0, seed: 1 }
    }
}

impl RelayConfig {
    /// Whether the link is down `t` s after the start.
    pub fn down(&self, t: f64) -> bool {
        self.outages.iter().any(|o| t >= o[0] && t < o[0] + o[1])
    }
    /// When the outage holding `t` ends (s), or `t` when up.
    pub fn up_again(&self, t: f64) -> f64 {
        let mut t = t;
        while let Some(o) = self.outages.iter().find(|o| t >= o[0] && t < o[0] + o[1]) {
            t = o[0] + o[1];
        }
        t
    }
}

/// Where the outages' schedule starts, in s after the relay's start: at once (0) by default, or
/// held until `start_at` (a harness whose schedule is in simulated time, which begins later).
/// Shared by the relay's threads.
#[derive(Clone, Debug)]
pub struct OutageClock(Arc<AtomicU64>);

impl Default for OutageClock {
    fn default() -> Self {
        OutageClock(Arc::new(AtomicU64::new(0f64.to_bits())))
    }
}

impl OutageClock {
    /// No outage until `start_at`.
    pub fn held() -> OutageClock {
        OutageClock(Arc::new(AtomicU64::new(f64::NAN.to_bits())))
    }
    /// The schedule starts `s` s after the relay's start.
    pub fn start_at(&self, s: f64) {
        self.0.store(s.to_bits(), Ordering::SeqCst);
    }
    fn origin(&self) -> Option<f64> {
        Some(f64::from_bits(self.0.load(Ordering::SeqCst))).filter(|o| o.is_finite())
    }
    /// Whether `cfg`'s link is down `now` s after the relay's start.
    fn down(&self, cfg: &RelayConfig, now: f64) -> bool {
        self.origin().is_some_and(|o| cfg.down(now - o))
    }
    /// When the outage holding `now` ends (s after the relay's start), or `now`.
    fn up_again(&self, cfg: &RelayConfig, now: f64) -> f64 {
        self.origin().map_or(now, |o| cfg.up_again(now - o) + o)
    }
}

/// The radio's capacity each way (`bandwidth_kbps`), shared by everything a relay carries, and
/// by a TCP relay and a datagram relay made on the same `Air`: first come, first served, as a
/// radio without QoS queues. A token bucket of `BURST_S` at the cap that goes into debt: each
/// send reserves its bytes and waits until they are paid.
pub struct Air {
    rate: f64,
    depth: f64,
    /// (tokens, at s) each way.
    state: [std::sync::Mutex<(f64, f64)>; 2],
}

impl Air {
    pub fn new(bandwidth_kbps: f64) -> Arc<Air> {
        let rate = bandwidth_kbps * 1000.0 / 8.0;
        let depth = (rate * BURST_S).max(MSS as f64);
        Arc::new(Air { rate, depth, state: [std::sync::Mutex::new((depth, 0.0)), std::sync::Mutex::new((depth, 0.0))] })
    }
    /// Reserve `bytes` going `dir`-wards at `now` (s from the relay's start): how long to wait
    /// before sending them (s).
    pub fn reserve(&self, dir: usize, bytes: usize, now: f64) -> f64 {
        if self.rate <= 0.0 {
            return 0.0;
        }
        let mut s = self.state[dir].lock().unwrap();
        s.0 = (s.0 + (now - s.1).max(0.0) * self.rate).min(self.depth);
        s.1 = now.max(s.1);
        s.0 -= bytes as f64;
        if s.0 >= 0.0 {
            0.0
        } else {
            -s.0 / self.rate
        }
    }
}

/// What crossed, each way: [to upstream, back].
#[derive(Debug, Default)]
pub struct RelayStats {
    pub bytes: [AtomicU64; 2],
    pub lost_segments: [AtomicU64; 2],
    pub connections: AtomicU64,
}

/// A running relay; stops (closing its connections) when dropped.
pub struct Relay {
    pub addr: SocketAddr,
    pub stats: Arc<RelayStats>,
    pub started: Instant,
    /// Where `outages` are counted from.
    pub outage_clock: OutageClock,
    stop: Arc<AtomicBool>,
}

impl Drop for Relay {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        // wake a TCP relay's accept loop (a UDP relay's readers time out by themselves)
        let _ = TcpStream::connect_timeout(&self.addr, Duration::from_millis(200));
    }
}

/// Listen on `listener` and relay each connection to `upstream` under `cfg`.
pub fn start(listener: TcpListener, upstream: SocketAddr, cfg: RelayConfig) -> std::io::Result<Relay> {
    start_with(Air::new(cfg.bandwidth_kbps), Instant::now(), OutageClock::default(), listener, upstream, cfg)
}

/// `start` on a shared `air`, its clock from `started`, its outages on `outage_clock`.
pub fn start_with(air: Arc<Air>, started: Instant, outage_clock: OutageClock, listener: TcpListener, upstream: SocketAddr, cfg: RelayConfig) -> std::io::Result<Relay> {
    let addr = listener.local_addr()?;
    let oc = outage_clock.clone();
    let stats = Arc::new(RelayStats::default());
    let stop = Arc::new(AtomicBool::new(false));
    let (st, sp) = (stats.clone(), stop.clone());
    std::thread::Builder::new().name("relay-accept".into()).spawn(move || {
        let mut n = 0u64;
        for conn in listener.incoming() {
            if sp.load(Ordering::SeqCst) {
                break;
            }
            let Ok(down) = conn else { continue };
            let Ok(up) = TcpStream::connect(upstream) else {
                let _ = down.shutdown(Shutdown::Both);
                continue;
            };
            st.connections.fetch_add(1, Ordering::Relaxed);
            let _ = (down.set_nodelay(true), up.set_nodelay(true));
            for (dir, (from, to)) in [(down.try_clone(), up.try_clone()), (up.try_clone(), down.try_clone())].into_iter().enumerate() {
                let (Ok(from), Ok(to)) = (from, to) else { continue };
                let seed = cfg.seed.wrapping_mul(1000).wrapping_add(2 * n + dir as u64);
                pump(from, to, cfg.clone(), seed, dir, (started, oc.clone()), air.clone(), st.clone(), sp.clone());
            }
            n += 1;
        }
    })?;
    Ok(Relay { addr, stats, started, outage_clock, stop })
}

/// The kernel's socket buffers kept to a radio's size (they would otherwise hold megabytes
/// that no priority can overtake).
fn small_buffers(s: &TcpStream) {
    let n: libc::c_int = QUEUE_BYTES as libc::c_int;
    for opt in [libc::SO_SNDBUF, libc::SO_RCVBUF] {
        // SAFETY: setsockopt on a socket this function borrows, with an int option value
        unsafe { libc::setsockopt(std::os::fd::AsRawFd::as_raw_fd(s), libc::SOL_SOCKET, opt, &n as *const _ as *const libc::c_void, std::mem::size_of::<libc::c_int>() as libc::socklen_t) };
    }
}

/// Relay datagrams between the first peer that sends to `socket` and `upstream` under `cfg`, for
/// Zenoh's best-effort UDP link: each `MSS` bytes of a datagram (an IP fragment) is lost with
/// probability `loss`, and with it the datagram (dropped, not retransmitted), delayed by the latency and jitter, held to the bandwidth, and dropped during
/// an outage (a radio out of range does not keep them).
pub fn start_udp(socket: UdpSocket, upstream: SocketAddr, cfg: RelayConfig) -> std::io::Result<Relay> {
    start_udp_with(Air::new(cfg.bandwidth_kbps), Instant::now(), OutageClock::default(), socket, upstream, cfg)
}

/// `start_udp` on a shared `air`, its clock from `started`, its outages on `outage_clock`.
pub fn start_udp_with(air: Arc<Air>, started: Instant, outage_clock: OutageClock, socket: UdpSocket, upstream: SocketAddr, cfg: RelayConfig) -> std::io::Result<Relay> {
    let addr = socket.local_addr()?;
    let up = UdpSocket::bind(if upstream.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" })?;
    up.connect(upstream)?;
    let stats = Arc::new(RelayStats::default());
    let stop = Arc::new(AtomicBool::new(false));
    let client: Arc<std::sync::Mutex<Option<SocketAddr>>> = Arc::default();
    for dir in 0..2 {
        let (from, to) = if dir == 0 { (socket.try_clone()?, up.try_clone()?) } else { (up.try_clone()?, socket.try_clone()?) };
        from.set_read_timeout(Some(Duration::from_millis(100)))?;
        let (tx, rx) = mpsc::sync_channel::<(f64, Vec<u8>)>(QUEUE_BYTES / 512);
        let (st, sp, c, cl, oc) = (stats.clone(), stop.clone(), cfg.clone(), client.clone(), outage_clock.clone());
        std::thread::spawn(move || {
            let mut rng = ChaCha8Rng::seed_from_u64(c.seed.wrapping_mul(1000).wrapping_add(500 + dir as u64));
            let mut buf = vec![0u8; 65536];
            while !sp.load(Ordering::SeqCst) {
                let (n, peer) = match from.recv_from(&mut buf) {
                    Ok(x) => x,
                    Err(_) => continue,
                };
                if dir == 0 {
                    *cl.lock().unwrap() = Some(peer);
                }
                let now = started.elapsed().as_secs_f64();
                // a datagram larger than a packet goes as IP fragments: losing any loses it
                let lost = c.loss > 0.0 && (0..n.div_ceil(MSS).max(1)).any(|_| rng.gen::<f64>() < c.loss);
                if oc.down(&c, now) || lost {
                    st.lost_segments[dir].fetch_add(1, Ordering::Relaxed);
                    continue;
                }
                let jitter = if c.jitter_ms > 0.0 { rng.gen_range(-c.jitter_ms..=c.jitter_ms) } else { 0.0 };
                // a full radio queue drops what comes (a datagram is not held back)
                let _ = tx.try_send((now + (c.latency_ms + jitter).max(0.0) * 1e-3, buf[..n].to_vec()));
            }
        });
        let (st, cl, air) = (stats.clone(), client.clone(), air.clone());
        std::thread::spawn(move || {
            while let Ok((due, bytes)) = rx.recv() {
                let now = started.elapsed().as_secs_f64();
                let wait = (due - now).max(0.0) + air.reserve(dir, bytes.len(), due.max(now));
                if wait > 0.0 {
                    std::thread::sleep(Duration::from_secs_f64(wait));
                }
                let sent = if dir == 0 { to.send(&bytes).is_ok() } else { cl.lock().unwrap().is_some_and(|p| to.send_to(&bytes, p).is_ok()) };
                if sent {
                    st.bytes[dir].fetch_add(bytes.len() as u64, Ordering::Relaxed);
                }
            }
        });
    }
    Ok(Relay { addr, stats, started, outage_clock, stop })
}

/// One direction: a reader that stamps each chunk with when it may leave, a writer that sends
/// it then (after any outage, within the bandwidth).
#[allow(clippy::too_many_arguments)]
fn pump(
    mut from: TcpStream,
    mut to: TcpStream,
    cfg: RelayConfig,
    seed: u64,
    dir: usize,
    (started, outage_clock): (Instant, OutageClock),
    air: Arc<Air>,
    stats: Arc<RelayStats>,
    stop: Arc<AtomicBool>,
) {
    let (tx, rx) = mpsc::sync_channel::<(f64, Vec<u8>)>(QUEUE_BYTES / CHUNK);
    small_buffers(&from);
    small_buffers(&to);
    let st = stats.clone();
    let c = cfg.clone();
    std::thread::spawn(move || {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut last = 0.0f64;
        let mut buf = vec![0u8; CHUNK];
        loop {
            let n = match from.read(&mut buf) {
                Ok(0) | Err(_) => break,
                Ok(n) => n,
            };
            let now = started.elapsed().as_secs_f64();
            let jitter = if c.jitter_ms > 0.0 { rng.gen_range(-c.jitter_ms..=c.jitter_ms) } else { 0.0 };
            let mut t = now + (c.latency_ms + jitter).max(0.0) * 1e-3;
            for _ in 0..n.div_ceil(MSS) {
                if c.loss > 0.0 && rng.gen::<f64>() < c.loss {
                    t += c.retransmit_ms * 1e-3;
                    st.lost_segments[dir].fetch_add(1, Ordering::Relaxed);
                }
            }
            // in order: never before the chunk ahead of it
            last = last.max(t);
            if tx.send((last, buf[..n].to_vec())).is_err() {
                break;
            }
        }
        let _ = from.shutdown(Shutdown::Both);
    });
    std::thread::spawn(move || {
        while let Ok((due, bytes)) = rx.recv() {
            if stop.load(Ordering::SeqCst) {
                break;
            }
            let mut now = started.elapsed().as_secs_f64();
            let wait_until = |t: f64, now: &mut f64| {
                if t > *now {
                    std::thread::sleep(Duration::from_secs_f64(t - *now));
                    *now = started.elapsed().as_secs_f64();
                }
            };
            wait_until(due, &mut now);
            // segment by segment: an outage or the cap may fall in the middle of a chunk
            for seg in bytes.chunks(MSS) {
                wait_until(outage_clock.up_again(&cfg, now), &mut now);
                let wait = air.reserve(dir, seg.len(), now);
                wait_until(now + wait, &mut now);
                if to.write_all(seg).is_err() {
                    let _ = to.shutdown(Shutdown::Both);
                    return;
                }
                stats.bytes[dir].fetch_add(seg.len() as u64, Ordering::Relaxed);
            }
        }
        let _ = to.shutdown(Shutdown::Both);
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An echo server on loopback, a relay in front of it, a client through the relay.
    fn through(cfg: RelayConfig) -> (Relay, TcpStream) {
        through_on(cfg, OutageClock::default())
    }

    fn through_on(cfg: RelayConfig, clock: OutageClock) -> (Relay, TcpStream) {
        let echo = TcpListener::bind("127.0.0.1:0").unwrap();
        let echo_addr = echo.local_addr().unwrap();
        std::thread::spawn(move || {
            for c in echo.incoming() {
                let Ok(mut c) = c else { break };
                std::thread::spawn(move || {
                    let mut b = [0u8; 65536];
                    while let Ok(n) = c.read(&mut b) {
                        if n == 0 || c.write_all(&b[..n]).is_err() {
                            break;
                        }
                    }
                });
            }
        });
        let relay = start_with(Air::new(cfg.bandwidth_kbps), Instant::now(), clock, TcpListener::bind("127.0.0.1:0").unwrap(), echo_addr, cfg).unwrap();
        let client = TcpStream::connect(relay.addr).unwrap();
        client.set_nodelay(true).unwrap();
        (relay, client)
    }

    fn round_trip(c: &mut TcpStream, n: usize) -> Duration {
        let msg: Vec<u8> = (0..n).map(|i| (i % 251) as u8).collect();
        let t0 = Instant::now();
        c.write_all(&msg).unwrap();
        let mut got = vec![0u8; n];
        c.read_exact(&mut got).unwrap();
        assert_eq!(got, msg, "bytes change or reorder");
        t0.elapsed()
    }

    #[test]
    fn latency_each_way_and_the_bytes_unchanged() {
        let (relay, mut c) = through(RelayConfig { latency_ms: 40.0, jitter_ms: 10.0, ..Default::default() });
        for _ in 0..5 {
            let rt = round_trip(&mut c, 100).as_secs_f64() * 1e3;
            // two ways, 30-50 ms each
            assert!((60.0..250.0).contains(&rt), "{rt} ms");
        }
        // each direction's thread counts a segment after its write returns, which may be after
        // the echo reached the client
        let counted = |dir: usize| {
            let t0 = Instant::now();
            while relay.stats.bytes[dir].load(Ordering::Relaxed) < 500 && t0.elapsed() < Duration::from_secs(2) {
                std::thread::sleep(Duration::from_millis(5));
            }
            relay.stats.bytes[dir].load(Ordering::Relaxed)
        };
        assert_eq!(counted(0), 500);
        assert_eq!(counted(1), 500);
    }

    #[test]
    fn the_bandwidth_cap_holds() {
        // 800 kbit/s = 100 kB/s each way: 100 kB out and back takes about 1 s
        let (_relay, mut c) = through(RelayConfig { bandwidth_kbps: 800.0, ..Default::default() });
        let s = round_trip(&mut c, 100_000).as_secs_f64();
        assert!((0.85..4.0).contains(&s), "{s} s for 100 kB at 100 kB/s");
    }

    #[test]
    fn nothing_crosses_in_an_outage_and_what_waited_goes_after() {
        let (relay, mut c) = through(RelayConfig { outages: vec![[0.3, 1.0]], ..Default::default() });
        assert!(round_trip(&mut c, 10) < Duration::from_millis(250), "up before the outage");
        let wait = Instant::now() + Duration::from_millis(450);
        std::thread::sleep(wait - Instant::now());
        let down_for = relay.started.elapsed().as_secs_f64();
        assert!(RelayConfig { outages: vec![[0.3, 1.0]], ..Default::default() }.down(down_for));
        let rt = round_trip(&mut c, 10).as_secs_f64();
        let expect = 1.3 - down_for;
        assert!(rt >= expect - 0.05 && rt < expect + 0.6, "{rt} s, the outage had {expect} s left");
        assert!(round_trip(&mut c, 10) < Duration::from_millis(500), "up after it");
    }

    #[test]
    fn a_held_outage_clock_counts_the_outages_from_when_it_is_started() {
        // down for 0.5 s from 0.2 s after the clock's start, which is 0.6 s after the relay's
        let (relay, mut c) = through_on(RelayConfig { outages: vec![[0.2, 0.5]], ..Default::default() }, OutageClock::held());
        std::thread::sleep(Duration::from_millis(300));
        assert!(round_trip(&mut c, 10) < Duration::from_millis(250), "no outage while the clock is held");
        relay.outage_clock.start_at(0.6);
        assert!(round_trip(&mut c, 10) < Duration::from_millis(250), "up before the outage");
        std::thread::sleep((relay.started + Duration::from_millis(900)).saturating_duration_since(Instant::now()));
        let rt = round_trip(&mut c, 10).as_secs_f64();
        let left = 1.3 - relay.started.elapsed().as_secs_f64() + rt;
        assert!(rt > 0.2 && rt < left + 0.6, "{rt} s round trip, the outage had about {left:.2} s left");
    }

    #[test]
    fn loss_is_retransmission_delay_seeded() {
        let cfg = RelayConfig { loss: 0.5, retransmit_ms: 300.0, seed: 4, ..Default::default() };
        let (relay, mut c) = through(cfg.clone());
        let mut slow = 0;
        for _ in 0..20 {
            if round_trip(&mut c, 100) > Duration::from_millis(150) {
                slow += 1;
            }
        }
        let lost = relay.stats.lost_segments[0].load(Ordering::Relaxed) + relay.stats.lost_segments[1].load(Ordering::Relaxed);
        // 40 segments at 0.5: 20 +- 10; a round trip is slow when either way lost one (0.75)
        assert!((8..=32).contains(&lost), "{lost} segments lost");
        assert!((8..=20).contains(&slow), "{slow} of 20 round trips delayed");
        assert!(cfg.up_again(3.0) == 3.0 && !cfg.down(0.0));
    }

    /// A datagram echo server on loopback; its address.
    fn udp_echo() -> SocketAddr {
        let echo = UdpSocket::bind("127.0.0.1:0").unwrap();
        let addr = echo.local_addr().unwrap();
        std::thread::spawn(move || {
            let mut b = [0u8; 2048];
            while let Ok((n, p)) = echo.recv_from(&mut b) {
                let _ = echo.send_to(&b[..n], p);
            }
        });
        addr
    }

    #[test]
    fn datagrams_are_lost_not_retransmitted_and_delayed() {
        let echo_addr = udp_echo();
        let relay = start_udp(UdpSocket::bind("127.0.0.1:0").unwrap(), echo_addr, RelayConfig { loss: 0.2, latency_ms: 30.0, seed: 9, ..Default::default() }).unwrap();
        let c = UdpSocket::bind("127.0.0.1:0").unwrap();
        c.set_read_timeout(Some(Duration::from_millis(200))).unwrap();
        let (mut back, mut rtts) = (0, Vec::new());
        for i in 0..50u8 {
            let t0 = Instant::now();
            c.send_to(&[i; 100], relay.addr).unwrap();
            let mut b = [0u8; 2048];
            if let Ok((n, _)) = c.recv_from(&mut b) {
                assert_eq!((n, b[0]), (100, i), "another datagram or changed bytes");
                back += 1;
                rtts.push(t0.elapsed().as_secs_f64());
            }
        }
        // each way 0.2: 0.64 come back, 32 of 50 expected
        assert!((20..=42).contains(&back), "{back} of 50 came back");
        assert!(rtts.iter().all(|&t| t >= 0.059), "faster than two latencies: {rtts:?}");
        let lost = relay.stats.lost_segments[0].load(Ordering::Relaxed) + relay.stats.lost_segments[1].load(Ordering::Relaxed);
        assert_eq!(lost as usize + back, 50, "each datagram either lost (one way or the other) or back");
    }

    #[test]
    fn datagrams_sent_in_a_held_clocks_outage_are_dropped() {
        let echo_addr = udp_echo();
        let clock = OutageClock::held();
        let relay =
            start_udp_with(Air::new(0.0), Instant::now(), clock.clone(), UdpSocket::bind("127.0.0.1:0").unwrap(), echo_addr, RelayConfig { outages: vec![[0.0, 60.0]], ..Default::default() }).unwrap();
        let c = UdpSocket::bind("127.0.0.1:0").unwrap();
        c.set_read_timeout(Some(Duration::from_millis(500))).unwrap();
        let echoed = |i: u8| {
            c.send_to(&[i; 10], relay.addr).unwrap();
            let mut b = [0u8; 64];
            c.recv_from(&mut b).is_ok()
        };
        assert!(echoed(1), "held: no outage yet");
        relay.outage_clock.start_at(relay.started.elapsed().as_secs_f64());
        assert!(!(2..6).any(echoed), "a datagram crossed in the outage");
    }
}
