//! A node's work on `/diagnostics` (diagnostic_msgs/DiagnosticArray, as diagnostic_updater
//! publishes it, once a second): how many messages it processed, dropped and skipped, the mean
//! time it took per message and the CPU its process has used, so that rqt_runtime_monitor,
//! `rostopic echo /diagnostics` and the mission report (from the bag) read the same figures.
use crate::msg::diagnostic_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use crate::msg::std_msgs::Header;
use std::time::{Duration, Instant};

/// The topic, as diagnostic_updater names it.
pub const TOPIC: &str = "/diagnostics";
/// Keys of the status's values (the mission report reads them back).
pub const PROCESSED: &str = "messages processed";
pub const DROPPED: &str = "messages dropped";
pub const SKIPPED: &str = "messages skipped (newest kept)";
pub const MEAN_MS: &str = "processing ms per message (mean, wall)";
pub const CPU_S: &str = "process CPU s";

/// Counts of one node's work since it started, and the publisher they go out on.
#[derive(Clone)]
pub struct WorkStats {
    /// The status's name: the node's name and what it processes ("segmentation: camera frames").
    pub name: String,
    pub processed: u64,
    pub dropped: u64,
    pub skipped: u64,
    /// Wall time spent on the processed messages (ms, summed).
    pub ms_sum: f64,
    last_sent: Option<Instant>,
    publisher: Option<rosrust::Publisher<DiagnosticArray>>,
}

impl WorkStats {
    /// Counts that are not published (`message` builds the status).
    pub fn new(name: impl Into<String>) -> WorkStats {
        WorkStats { name: name.into(), processed: 0, dropped: 0, skipped: 0, ms_sum: 0.0, last_sent: None, publisher: None }
    }

    /// Counts published on `/diagnostics` by `publish_due` (an advertising failure is logged;
    /// the node goes on without its status).
    pub fn advertised(name: impl Into<String>) -> WorkStats {
        let publisher = match rosrust::publish::<DiagnosticArray>(TOPIC, 10) {
            Ok(p) => Some(p),
            Err(e) => {
                rosrust::ros_err!("cannot advertise {TOPIC}: {e}");
                None
            }
        };
        WorkStats { publisher, ..WorkStats::new(name) }
    }

    /// One message processed in `ms` of wall time.
    pub fn processed(&mut self, ms: f64) {
        self.processed_many(1, ms);
    }

    /// `n` messages processed in `ms` of wall time together.
    pub fn processed_many(&mut self, n: u64, ms: f64) {
        self.processed += n;
        if ms.is_finite() && ms >= 0.0 {
            self.ms_sum += ms;
        }
    }

    pub fn mean_ms(&self) -> f64 {
        if self.processed > 0 {
            self.ms_sum / self.processed as f64
        } else {
            0.0
        }
    }

    /// The status as a DiagnosticArray stamped `stamp`, with the process's CPU seconds `cpu_s`.
    pub fn message(&self, stamp: rosrust::Time, cpu_s: f64) -> DiagnosticArray {
        let kv = |key: &str, value: String| KeyValue { key: key.into(), value };
        DiagnosticArray {
            header: Header { seq: 0, stamp, frame_id: String::new() },
            status: vec![DiagnosticStatus {
                level: DiagnosticStatus::OK as i8,
                name: self.name.clone(),
                message: format!("{} processed, {} dropped, {:.1} ms mean", self.processed, self.dropped, self.mean_ms()),
                hardware_id: String::new(),
                values: vec![
                    kv(PROCESSED, self.processed.to_string()),
                    kv(DROPPED, self.dropped.to_string()),
                    kv(SKIPPED, self.skipped.to_string()),
                    kv(MEAN_MS, format!("{:.3}", self.mean_ms())),
                    kv(CPU_S, format!("{cpu_s:.3}")),
                ],
            }],
        }
    }

    /// Whether a status is due: the first call, then once every `period` of wall time.
    pub fn due(&mut self, period: Duration) -> bool {
        let due = self.last_sent.is_none_or(|t| t.elapsed() >= period);
        if due {
            self.last_sent = Some(Instant::now());
        }
        due
    }

    /// Publish the status if advertised and one is due (once a wall second), stamped with the
    /// node's clock.
    pub fn publish_due(&mut self) {
        if self.publisher.is_none() || !self.due(Duration::from_secs(1)) {
            return;
        }
        let m = self.message(rosrust::now(), snow_common::cpu::process_cpu_s());
        if let Some(Err(e)) = self.publisher.as_ref().map(|p| p.send(m)) {
            rosrust::ros_err_throttle!(30.0, "cannot publish {TOPIC}: {e}");
        }
    }
}

/// A status's figures read back (from a bag): processed, dropped, skipped, mean ms, CPU s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WorkFigures {
    pub processed: u64,
    pub dropped: u64,
    pub skipped: u64,
    pub mean_ms: f64,
    pub cpu_s: f64,
}

impl WorkFigures {
    pub fn of(status: &DiagnosticStatus) -> WorkFigures {
        let get = |k: &str| status.values.iter().find(|v| v.key == k).map(|v| v.value.trim().to_string()).unwrap_or_default();
        WorkFigures {
            processed: get(PROCESSED).parse().unwrap_or(0),
            dropped: get(DROPPED).parse().unwrap_or(0),
            skipped: get(SKIPPED).parse().unwrap_or(0),
            mean_ms: get(MEAN_MS).parse().unwrap_or(0.0),
            cpu_s: get(CPU_S).parse().unwrap_or(0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_status_reads_back_as_it_was_counted() {
        let mut s = WorkStats::new("segmentation: camera frames");
        s.processed(10.0);
        s.processed(30.0);
        s.processed(f64::NAN);
        s.dropped += 2;
        s.skipped += 5;
        let m = s.message(rosrust::Time { sec: 3, nsec: 0 }, 1.25);
        assert_eq!(m.status.len(), 1);
        assert_eq!(m.status[0].name, "segmentation: camera frames");
        let f = WorkFigures::of(&m.status[0]);
        assert_eq!(f, WorkFigures { processed: 3, dropped: 2, skipped: 5, mean_ms: 40.0 / 3.0_f64, cpu_s: 1.25 }.rounded());
    }

    #[test]
    fn a_status_is_due_first_then_once_a_period() {
        let mut s = WorkStats::new("x");
        assert!(s.due(Duration::from_millis(50)));
        assert!(!s.due(Duration::from_millis(50)));
        std::thread::sleep(Duration::from_millis(60));
        assert!(s.due(Duration::from_millis(50)));
    }

    #[test]
    fn missing_or_malformed_values_read_as_zero() {
        let st = DiagnosticStatus { level: 0, name: "x".into(), message: String::new(), hardware_id: String::new(), values: vec![KeyValue { key: PROCESSED.into(), value: "many".into() }] };
        assert_eq!(WorkFigures::of(&st), WorkFigures::default());
    }

    impl WorkFigures {
        /// As the message carries it (3 decimals).
        fn rounded(self) -> WorkFigures {
            WorkFigures { mean_ms: (self.mean_ms * 1000.0).round() / 1000.0, ..self }
        }
    }
}
