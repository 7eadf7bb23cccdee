//! CPU time consumed by this process (all of its threads), for CPU per message: in the
//! benchmarks, so that they can be set beside what a node uses in a mission, and in the nodes'
//! diagnostics.

/// Seconds of CPU (user + system) this process has used since it started, all threads
/// together; 0 where the clock cannot be read.
pub fn process_cpu_s() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec through the valid pointer it is given.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) } == 0;
    if ok {
        t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn cpu_time_grows_with_work_and_not_with_sleep() {
        let a = super::process_cpu_s();
        let t0 = std::time::Instant::now();
        let mut x = 0u64;
        while t0.elapsed().as_millis() < 50 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
        }
        std::hint::black_box(x);
        let b = super::process_cpu_s();
        assert!(b - a > 0.03, "50 ms of busy work used {} s of CPU", b - a);
        std::thread::sleep(std::time::Duration::from_millis(100));
        let c = super::process_cpu_s();
        assert!(c - b < 0.02, "100 ms asleep used {} s of CPU", c - b);
    }
}
