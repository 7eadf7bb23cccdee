//! A one-message mailbox for nodes whose work is slower than their input: the subscriber's
//! callback `put`s every message (never blocks), the worker `take`s the newest and the ones it
//! replaced are counted as skipped. This is how segmentation_node keeps only the newest frame.
use std::sync::{Condvar, Mutex};
use std::time::Duration;

pub struct Latest<T> {
    slot: Mutex<(Option<T>, u64)>,
    ready: Condvar,
}

impl<T> Default for Latest<T> {
    fn default() -> Self {
        Latest { slot: Mutex::new((None, 0)), ready: Condvar::new() }
    }
}

impl<T> Latest<T> {
    pub fn new() -> Self {
        Self::default()
    }

    /// Store `v`, replacing (and counting as skipped) a message not yet taken.
    pub fn put(&self, v: T) {
        let mut s = self.slot.lock().unwrap();
        if s.0.replace(v).is_some() {
            s.1 += 1;
        }
        self.ready.notify_one();
    }

    /// The newest message, waiting at most `timeout` for one; with it, how many were skipped
    /// since the last take.
    pub fn take(&self, timeout: Duration) -> Option<(T, u64)> {
        let s = self.slot.lock().unwrap();
        let (mut s, _) = self.ready.wait_timeout_while(s, timeout, |s| s.0.is_none()).unwrap();
        let v = s.0.take()?;
        let skipped = std::mem::take(&mut s.1);
        Some((v, skipped))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn keeps_only_the_newest_and_counts_the_rest() {
        let l = Latest::new();
        assert!(l.take(Duration::from_millis(1)).is_none());
        l.put(1);
        l.put(2);
        l.put(3);
        assert_eq!(l.take(Duration::ZERO), Some((3, 2)));
        assert!(l.take(Duration::from_millis(1)).is_none());
        l.put(4);
        assert_eq!(l.take(Duration::ZERO), Some((4, 0)));
    }

    #[test]
    fn a_waiting_worker_wakes_on_put() {
        let l = Arc::new(Latest::new());
        let l2 = l.clone();
        let t = std::thread::spawn(move || l2.take(Duration::from_secs(10)));
        std::thread::sleep(Duration::from_millis(20));
        l.put("frame");
        assert_eq!(t.join().unwrap(), Some(("frame", 0)));
    }
}
