//! The page's view of the Core, at display rate.

use super::log::LogEntry;
use super::watchdog::WatchdogView;
use crate::controller::{ControllerKind, EmssMode};
use crate::geometry::Pose;
use crate::kinematics::WheelSpeeds;
use crate::tracker::TrackerKind;
use serde::{Deserialize, Serialize};

#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlockView {
    pub kind: String,
    pub target: f64,
    pub progress: f64,
    pub fraction: f64,
}

/// Everything the page shows, at display rate.
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoreSnapshot {
    pub time_ms: f64,
    pub pose: Pose,
    /// Last commanded wheel speeds (after safety).
    pub wheels: WheelSpeeds,
    pub controller: ControllerKind,
    pub tracker: TrackerKind,
    pub mode: EmssMode,
    pub emergency_stop: bool,
    pub emergency_stop_reason: Option<String>,
    pub watchdog: WatchdogView,
    pub connected: bool,
    pub full_mode: bool,
    /// The robot model the Core speaks to: `create` or `create2`.
    pub model: String,
    /// Set when the robot's frames look like the other model's (their length is that model's
    /// stream): says which model to choose instead.
    pub model_mismatch: Option<String>,
    /// Every decoded field of the latest merged sensor frame (units in the names).
    #[cfg_attr(feature = "ts", ts(type = "Record<string, number | boolean>"))]
    pub sensors: serde_json::Value,
    /// IR range from the robot's front edge, mm (table 7-2); `None` = nothing in range.
    pub ir_range_mm: Option<f64>,
    pub frames: u64,
    pub bad_frames: u64,
    pub distance_total_mm: f64,
    pub block: Option<BlockView>,
    pub joystick: (f64, f64),
    pub task_running: bool,
    pub heat_version: u64,
    /// Version and known-cell count of the Core's robot map (`Core::exploration`).
    pub exploration_version: u64,
    pub exploration_known_cells: usize,
    /// The battery packets with the Core's estimates, once they arrived.
    pub battery: Option<crate::power::BatteryView>,
    /// Set while the charge is below `battery.warn_percent` and the robot is not charging.
    pub battery_warning: Option<String>,
    /// Where the Home Base stands in the robot's frame (the setting, or learnt at the start).
    pub home_base: Option<crate::geometry::Pose>,
    /// What the localisation knows (`tracker.localisation`; `None`: odometry alone).
    pub localisation: Option<crate::localisation::LocalisationStatus>,
    /// Log entries since the previous snapshot.
    pub log: Vec<LogEntry>,
}
