//! Geometry (report 4.1, 4.2, 5.3.1.1–2) on nalgebra.

use serde::{Deserialize, Serialize};

/// A robot pose in the floor's frame: millimetres and degrees, heading 0 = +x, counter-clockwise
/// positive (see docs/ARCHITECTURE.md for how this meets the screen's downward y).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    pub x_mm: f64,
    pub y_mm: f64,
    pub heading_deg: f64,
}
