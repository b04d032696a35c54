//! The watchdog: no valid sensor frame, or no tick, for `controller.watchdog_ms` (whose one default,
//! 200 ms, is the schema's) while connected latches a stop. A Create obeys its last command until told otherwise, so a silent link or a
//! stalled host must end in a stop.

use serde::{Deserialize, Serialize};

#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WatchdogView {
    pub tripped: bool,
    pub reason: Option<String>,
    pub timeout_ms: f64,
    /// Time since the last valid frame at the last tick; `None` before the first frame.
    pub frame_age_ms: Option<f64>,
}

#[derive(Debug, Default)]
pub struct Watchdog {
    last_tick_ms: Option<f64>,
    last_frame_ms: Option<f64>,
    reason: Option<String>,
}

impl Watchdog {
    /// A new link: nothing has been heard yet, so the watchdog arms with the first frame.
    pub fn reconnected(&mut self) {
        self.last_frame_ms = None;
    }

    /// The tick at `now_ms` brought at least one valid frame.
    pub fn frame_seen(&mut self, now_ms: f64) {
        self.last_frame_ms = Some(now_ms);
    }

    /// Has any frame arrived since the link opened?
    pub fn heard_robot(&self) -> bool {
        self.last_frame_ms.is_some()
    }

    /// Did the tick at `now_ms` bring a frame?
    pub fn frame_at(&self, now_ms: f64) -> bool {
        self.last_frame_ms == Some(now_ms)
    }

    /// The time since the previous tick (0 for the first or a clock that went back).
    pub fn dt_ms(&self, now_ms: f64) -> f64 {
        match self.last_tick_ms {
            Some(t) if now_ms >= t => now_ms - t,
            _ => 0.0,
        }
    }

    /// Checks the tick at `now_ms` and records it; returns the reason when the watchdog trips now.
    pub fn tick(&mut self, now_ms: f64, dt_ms: f64, connected: bool, timeout_ms: f64) -> Option<String> {
        let tripped = if !connected || self.reason.is_some() {
            None
        } else if let Some(t) = self.last_frame_ms.filter(|t| now_ms - t > timeout_ms) {
            Some(format!("no valid sensor frame for {:.0} ms (limit {timeout_ms:.0} ms)", now_ms - t))
        } else if self.last_tick_ms.is_some() && self.last_frame_ms.is_some() && dt_ms > timeout_ms {
            Some(format!("the core was not ticked for {dt_ms:.0} ms (limit {timeout_ms:.0} ms)"))
        } else {
            None
        };
        self.last_tick_ms = Some(now_ms);
        if let Some(r) = &tripped {
            self.reason = Some(r.clone());
        }
        tripped
    }

    /// The user released the emergency stop: the watchdog may trip again.
    pub fn release(&mut self) {
        self.reason = None;
    }

    pub fn view(&self, now_ms: f64, timeout_ms: f64) -> WatchdogView {
        WatchdogView {
            tripped: self.reason.is_some(),
            reason: self.reason.clone(),
            timeout_ms,
            frame_age_ms: self.last_frame_ms.map(|t| now_ms - t),
        }
    }
}
