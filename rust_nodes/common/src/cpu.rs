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
    /// This thread's own CPU seconds (CLOCK_THREAD_CPUTIME_ID).
    fn thread_cpu_s() -> f64 {
        let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: clock_gettime writes one timespec through the valid pointer it is given.
        assert_eq!(unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) }, 0);
        t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
    }

    #[test]
    fn cpu_time_grows_with_work_and_not_with_sleep() {
        // the work is counted in this thread's CPU time, not in wall time: on a busy machine 50
        // ms of wall time may hold only half of that on the CPU
        let a = super::process_cpu_s();
        let t0 = thread_cpu_s();
        let mut x = 0u64;
        while thread_cpu_s() - t0 < 0.05 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
        }
        std::hint::black_box(x);
        let b = super::process_cpu_s();
        assert!(b - a >= 0.05, "50 ms of this thread's CPU, but the process's grew {} s", b - a);
        std::thread::sleep(std::time::Duration::from_millis(100));
        let c = super::process_cpu_s();
        assert!(c - b < 0.02, "100 ms asleep used {} s of CPU", c - b);
    }
}
