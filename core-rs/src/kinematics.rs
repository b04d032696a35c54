//! Differential-drive kinematics (report 4.6).

use serde::{Deserialize, Serialize};

/// Commanded or measured wheel speeds, mm/s, positive forward.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct WheelSpeeds {
    pub left_mm_s: f64,
    pub right_mm_s: f64,
}
