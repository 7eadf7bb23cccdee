//! Network namespaces for harnesses: hosts of their own on this machine (`ip netns`, as root),
//! joined by veth pairs with addresses of the harness's choosing. A namespace is deleted when its
//! `Netns` is dropped (stop what runs in it first: `Ros`'s Drop does for its processes).
use anyhow::{bail, Context, Result};
use std::os::fd::AsRawFd;
use std::process::Command;

/// The ruleset `Netns::firewall` loads, the one the README gives robots.
pub const RADIO_FIREWALL: &str = include_str!("../../../config/radio_firewall.nft");

pub struct Netns {
    pub name: String,
}

fn ip(args: &[&str]) -> Result<()> {
    let out = Command::new("ip").args(args).output().context("running ip (iproute2)")?;
    if !out.status.success() {
        bail!("ip {}: {}", args.join(" "), String::from_utf8_lossy(&out.stderr).trim());
    }
    Ok(())
}

impl Netns {
    /// A new namespace `name` with its loopback up; an error if one of that name exists.
    pub fn create(name: &str) -> Result<Netns> {
        ip(&["netns", "add", name]).context("creating a network namespace (needs root)")?;
        let ns = Netns { name: name.to_string() };
        ns.ip(&["link", "set", "lo", "up"])?;
        Ok(ns)
    }

    /// `ip ARGS` inside this namespace.
    pub fn ip(&self, args: &[&str]) -> Result<()> {
        let mut a = vec!["-n", self.name.as_str()];
        a.extend_from_slice(args);
        ip(&a)
    }

    /// A command that runs `program` inside this namespace (`ip netns exec`, which execs it: the
    /// child's PID is the program's).
    pub fn command(&self, program: &str) -> Command {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", &self.name, program]);
        c
    }

    /// Move the calling thread into this namespace (`enter`).
    pub fn enter(&self) -> Result<()> {
        enter(&self.name)
    }

    /// The radio's host firewall (config/radio_firewall.nft) on `ifaces` of this namespace: only
    /// TCP and UDP to `ports` come in on them (none for `[]`), and the replies to what the
    /// namespace started.
    pub fn firewall(&self, ifaces: &[&str], ports: &[u16]) -> Result<()> {
        if ifaces.is_empty() {
            bail!("a firewall needs an interface");
        }
        // port 0: nothing listens there
        let ports = if ports.is_empty() { &[0][..] } else { ports };
        let set = |v: Vec<String>| format!("{{{}}}", v.join(","));
        let radio_if = set(ifaces.iter().map(|i| format!("\"{i}\"")).collect());
        let zenoh_ports = set(ports.iter().map(|p| p.to_string()).collect());
        let mut child = self
            .command("nft")
            .args(["-D", &format!("radio_if={radio_if}"), "-D", &format!("zenoh_ports={zenoh_ports}"), "-f", "/dev/stdin"])
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .context("running nft (Debian's nftables)")?;
        std::io::Write::write_all(&mut child.stdin.take().expect("piped"), RADIO_FIREWALL.as_bytes())?;
        let out = child.wait_with_output()?;
        if !out.status.success() {
            bail!("nft in {}: {}", self.name, String::from_utf8_lossy(&out.stderr).trim());
        }
        Ok(())
    }

    /// The TCP ports something listens on in this namespace, on any address (`ss -ltnH`).
    pub fn listening_tcp_ports(&self) -> Result<Vec<u16>> {
        let out = self.command("ss").args(["-ltnH"]).output().context("running ss (iproute2)")?;
        if !out.status.success() {
            bail!("ss in {}: {}", self.name, String::from_utf8_lossy(&out.stderr).trim());
        }
        let mut ports: Vec<u16> = String::from_utf8_lossy(&out.stdout).lines().filter_map(|l| l.split_whitespace().nth(3)?.rsplit(':').next()?.parse().ok()).collect();
        ports.sort_unstable();
        ports.dedup();
        Ok(ports)
    }

    /// Run `f` on a thread of its own inside this namespace (`run_in`).
    pub fn run_in<T: Send>(&self, f: impl FnOnce() -> T + Send) -> Result<T> {
        run_in(&self.name, f)
    }
}

impl Drop for Netns {
    fn drop(&mut self) {
        let _ = ip(&["netns", "delete", &self.name]);
    }
}

/// Move the calling thread into namespace `name`: the sockets it opens and the threads and
/// processes it starts from then on are inside it.
pub fn enter(name: &str) -> Result<()> {
    let f = std::fs::File::open(format!("/var/run/netns/{name}")).with_context(|| format!("namespace {name}"))?;
    setns(&f, name)
}

/// The calling thread's namespace now, to come back to with `restore`.
pub fn save() -> Result<std::fs::File> {
    std::fs::File::open("/proc/thread-self/ns/net").context("this thread's network namespace")
}

/// Move the calling thread back into a namespace `save` kept.
pub fn restore(saved: &std::fs::File) -> Result<()> {
    setns(saved, "the saved namespace")
}

fn setns(f: &std::fs::File, what: &str) -> Result<()> {
    // SAFETY: setns on a valid namespace file descriptor affects only the calling thread.
    if unsafe { libc::setns(f.as_raw_fd(), libc::CLONE_NEWNET) } != 0 {
        bail!("setns into {what}: {}", std::io::Error::last_os_error());
    }
    Ok(())
}

/// Run `f` on a thread of its own inside namespace `name`.
pub fn run_in<T: Send>(name: &str, f: impl FnOnce() -> T + Send) -> Result<T> {
    std::thread::scope(|s| {
        s.spawn(|| {
            enter(name)?;
            Ok(f())
        })
        .join()
        .map_err(|_| anyhow::anyhow!("a thread in namespace {name} panicked"))?
    })
}

/// A veth pair between `a` and `b`: interface `a_if` in `a` with address `a_addr` ("10.77.1.1/24"),
/// `b_if` in `b` with `b_addr`, both up. Deleting either namespace removes the pair.
pub fn veth(a: &Netns, a_if: &str, a_addr: &str, b: &Netns, b_if: &str, b_addr: &str) -> Result<()> {
    ip(&["link", "add", a_if, "netns", &a.name, "type", "veth", "peer", "name", b_if, "netns", &b.name])?;
    a.ip(&["addr", "add", a_addr, "dev", a_if])?;
    b.ip(&["addr", "add", b_addr, "dev", b_if])?;
    a.ip(&["link", "set", a_if, "up"])?;
    b.ip(&["link", "set", b_if, "up"])?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::net::{TcpListener, TcpStream};

    #[test]
    fn two_hosts_reach_each_other_and_the_root_namespace_does_not_reach_them() {
        let tag = std::process::id();
        let a = Netns::create(&format!("snow_t_a_{tag}")).unwrap();
        let b = Netns::create(&format!("snow_t_b_{tag}")).unwrap();
        veth(&a, &format!("sta{tag}"), "10.77.9.1/24", &b, &format!("stb{tag}"), "10.77.9.2/24").unwrap();
        let listener = b.run_in(|| TcpListener::bind("10.77.9.2:0").unwrap()).unwrap();
        let port = listener.local_addr().unwrap().port();
        let addr = format!("10.77.9.2:{port}");
        assert!(a.run_in(|| TcpStream::connect(&addr).is_ok()).unwrap(), "a reaches b");
        assert!(TcpStream::connect_timeout(&addr.parse().unwrap(), std::time::Duration::from_millis(300)).is_err(), "not from outside");
        let out = a.command("ip").args(["-o", "addr"]).output().unwrap();
        assert!(String::from_utf8_lossy(&out.stdout).contains("10.77.9.1"));
        let home = save().unwrap();
        a.enter().unwrap();
        assert!(TcpStream::connect(&addr).is_ok(), "this thread in a");
        restore(&home).unwrap();
        assert!(TcpStream::connect_timeout(&addr.parse().unwrap(), std::time::Duration::from_millis(300)).is_err(), "back home");
        let name = a.name.clone();
        drop(listener);
        drop(a);
        assert!(!std::path::Path::new(&format!("/var/run/netns/{name}")).exists(), "deleted");
    }

    #[test]
    fn the_firewall_lets_only_its_ports_in_on_its_interface() {
        let tag = std::process::id();
        let a = Netns::create(&format!("snow_t_fa_{tag}")).unwrap();
        let b = Netns::create(&format!("snow_t_fb_{tag}")).unwrap();
        veth(&a, &format!("sfa{tag}"), "10.77.8.1/24", &b, &format!("sfb{tag}"), "10.77.8.2/24").unwrap();
        // in b: the link's port, another port on every address, another one on b's address
        let (open, any, own) = b.run_in(|| (TcpListener::bind("10.77.8.2:0").unwrap(), TcpListener::bind("0.0.0.0:0").unwrap(), TcpListener::bind("10.77.8.2:0").unwrap())).unwrap();
        let port = |l: &TcpListener| l.local_addr().unwrap().port();
        let reach = |ns: &Netns, addr: String| ns.run_in(move || TcpStream::connect_timeout(&addr.parse().unwrap(), std::time::Duration::from_millis(500)).is_ok()).unwrap();
        assert!(reach(&a, format!("10.77.8.2:{}", port(&any))), "reachable before the firewall");
        b.firewall(&[&format!("sfb{tag}")], &[port(&open)]).unwrap();
        assert!(reach(&a, format!("10.77.8.2:{}", port(&open))), "the link's port");
        assert!(!reach(&a, format!("10.77.8.2:{}", port(&any))), "a port on every address");
        assert!(!reach(&a, format!("10.77.8.2:{}", port(&own))), "a port on the radio's address");
        assert!(reach(&b, format!("127.0.0.1:{}", port(&any))), "loopback untouched");
        // what b starts itself gets its replies
        let back = a.run_in(|| TcpListener::bind("10.77.8.1:0").unwrap()).unwrap();
        assert!(reach(&b, format!("10.77.8.1:{}", port(&back))), "b connects out");
        // loaded again: replaced, not doubled
        b.firewall(&[&format!("sfb{tag}")], &[port(&open)]).unwrap();
        let rules = b.command("nft").args(["list", "ruleset"]).output().unwrap();
        assert_eq!(String::from_utf8_lossy(&rules.stdout).matches("table inet snow_nav_radio").count(), 1);
        let ports = b.listening_tcp_ports().unwrap();
        for l in [&open, &any, &own] {
            assert!(ports.contains(&port(l)), "{ports:?}");
        }
        assert!(b.firewall(&[], &[1]).is_err());
        b.firewall(&[&format!("sfb{tag}")], &[]).unwrap();
        assert!(!reach(&a, format!("10.77.8.2:{}", port(&open))), "no port open");
    }
}
