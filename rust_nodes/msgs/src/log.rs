//! Rate-limited logging of dropped or rejected input, one limit per kind of problem: a line per
//! `PERIOD` of wall time for each kind, so that a stream of one bad message cannot hide another
//! kind, and the count of lines held back is told with the next one. rosrust's `*_throttle!`
//! macros limit per call site instead (one site for every kind of a node's errors hides all but
//! the first), and on the node's clock, which stops with a paused /clock.
use std::collections::HashMap;
use std::fmt::Display;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// At most one line per kind of problem in this much wall time.
pub const PERIOD: Duration = Duration::from_secs(1);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    Info,
    Warn,
    Error,
}

/// (last line's time, lines held back since) per kind.
static LAST: Mutex<Option<HashMap<String, (Instant, u64)>>> = Mutex::new(None);

/// Whether a line of `kind` is due at `now`; if so, how many were held back since the last one.
fn due(kind: &str, now: Instant) -> Option<u64> {
    let mut g = LAST.lock().unwrap_or_else(|e| e.into_inner());
    let m = g.get_or_insert_with(HashMap::new);
    match m.get_mut(kind) {
        Some((t, held)) if now.duration_since(*t) < PERIOD => {
            *held += 1;
            None
        }
        Some((t, held)) => {
            let n = *held;
            *t = now;
            *held = 0;
            Some(n)
        }
        None => {
            m.insert(kind.to_string(), (now, 0));
            Some(0)
        }
    }
}

/// Log `msg` at `level` unless a line of the same `kind` went out less than `PERIOD` ago.
/// `kind` names the problem ("imu: non-finite", "image: encoding"); the message says it all
/// (node, topic, value), as the kind is not printed.
pub fn limited(level: Level, kind: &str, msg: impl Display) {
    let Some(held) = due(kind, Instant::now()) else { return };
    let line = if held > 0 { format!("{msg} ({held} more like this since the last such line)") } else { msg.to_string() };
    match level {
        Level::Info => {
            rosrust::ros_info!("{line}");
        }
        Level::Warn => {
            rosrust::ros_warn!("{line}");
        }
        Level::Error => {
            rosrust::ros_err!("{line}");
        }
    }
}

pub fn error(kind: &str, msg: impl Display) {
    limited(Level::Error, kind, msg)
}

pub fn warn(kind: &str, msg: impl Display) {
    limited(Level::Warn, kind, msg)
}

pub fn info(kind: &str, msg: impl Display) {
    limited(Level::Info, kind, msg)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn one_line_per_kind_and_period_and_the_held_back_are_counted() {
        let t0 = Instant::now();
        assert_eq!(due("test a", t0), Some(0));
        assert_eq!(due("test a", t0 + Duration::from_millis(10)), None);
        assert_eq!(due("test a", t0 + Duration::from_millis(20)), None);
        // another kind is not held back by the first
        assert_eq!(due("test b", t0 + Duration::from_millis(30)), Some(0));
        assert_eq!(due("test a", t0 + PERIOD + Duration::from_millis(1)), Some(2));
        assert_eq!(due("test a", t0 + PERIOD * 3), Some(0));
    }
}
