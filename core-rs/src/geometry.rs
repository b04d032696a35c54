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

use nalgebra::Vector2;

// The floor frame is the map image's: x to the right, y *down*, millimetres from the top-left corner.
// Headings are counter-clockwise *as seen from above / on screen*, like the Create's angle packet.
// Because y points down, a heading θ points along (cos θ, −sin θ). Every module goes through these
// three functions instead of writing the signs again.

/// Unit vector the robot faces at `heading_deg`.
pub fn forward(heading_deg: f64) -> Vector2<f64> {
    let r = heading_deg.to_radians();
    Vector2::new(r.cos(), -r.sin())
}

/// Unit vector to the robot's left at `heading_deg` (forward turned 90° counter-clockwise on screen).
pub fn left_of(heading_deg: f64) -> Vector2<f64> {
    let r = heading_deg.to_radians();
    Vector2::new(-r.sin(), -r.cos())
}

/// Heading, in degrees in (−180, 180], of a direction vector in the floor frame.
pub fn heading_of(direction: Vector2<f64>) -> f64 {
    (-direction.y).atan2(direction.x).to_degrees()
}
