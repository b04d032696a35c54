//! The Core's log: a ring of the last entries, each stamped with the Core's time and, when the page
//! gave one, its wall clock. Components write into it; the page drains it with each snapshot.

use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// How many entries the ring keeps; older ones are dropped first.
pub const LOG_CAPACITY: usize = 2000;

#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LogLevel {
    Info,
    Warning,
    Error,
    Collision,
    /// Mode changes.
    Mode,
}

#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogEntry {
    pub seq: u64,
    /// The core's time (the `now_ms` of the tick; simulated time in emulation).
    pub time_ms: f64,
    /// The page's wall clock (ms since the epoch) last given with `set_wall_clock_ms`, if any.
    pub wall_ms: Option<f64>,
    pub level: LogLevel,
    pub source: String,
    pub message: String,
}

#[derive(Debug, Default)]
pub struct LogRing {
    entries: VecDeque<LogEntry>,
    seq: u64,
    now_ms: f64,
    wall_ms: Option<f64>,
}

impl LogRing {
    /// The time stamped on the entries written from now on.
    pub fn set_time(&mut self, now_ms: f64) {
        self.now_ms = now_ms;
    }

    pub fn set_wall_clock_ms(&mut self, wall_ms: Option<f64>) {
        self.wall_ms = wall_ms;
    }

    pub fn push(&mut self, level: LogLevel, source: &str, message: String) {
        self.seq += 1;
        if self.entries.len() >= LOG_CAPACITY {
            self.entries.pop_front();
        }
        self.entries.push_back(LogEntry {
            seq: self.seq,
            time_ms: self.now_ms,
            wall_ms: self.wall_ms,
            level,
            source: source.to_string(),
            message,
        });
    }

    /// The sequence number of the newest entry (0 before the first).
    pub fn last_seq(&self) -> u64 {
        self.seq
    }

    /// Entries with `seq > after_seq` still held (the last `LOG_CAPACITY`).
    pub fn since(&self, after_seq: u64) -> Vec<LogEntry> {
        self.entries.iter().filter(|e| e.seq > after_seq).cloned().collect()
    }
}
