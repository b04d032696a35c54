//! The Create's wall sensor (packet 8): an IR proximity sensor at the right front of the bumper,
//! looking out to the right. It answers only "a wall close by on the right", so where it sees the wall
//! is known to within its reach, and to within a few millimetres while a follower holds the wall at
//! the edge of that reach (where the bit flips).

use nalgebra::Vector2;

use crate::geometry::{forward, Pose};

/// Where the sensor sits on the body: this far round from the heading, deg (negative = right).
const BODY_ANGLE_DEG: f64 = -60.0;
/// And this far inside the bumper's edge, mm.
const INSET_MM: f64 = 5.0;
/// It looks at right angles to the heading, to the right.
const LOOK_DEG: f64 = -90.0;
/// Where from the sensor a wall it reports most likely is, mm: the sensor reaches about 50 mm, and a
/// wall followed with it sits mostly near that edge.
const SEEN_AT_MM: f64 = 40.0;

/// The point of the wall the sensor reports, placed through `pose`, for a body of `radius_mm`.
pub fn seen_point(pose: Pose, radius_mm: f64) -> Vector2<f64> {
    let sensor = Vector2::new(pose.x_mm, pose.y_mm) + forward(pose.heading_deg + BODY_ANGLE_DEG) * (radius_mm - INSET_MM);
    sensor + forward(pose.heading_deg + LOOK_DEG) * SEEN_AT_MM
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_point_seen_lies_to_the_right_of_the_robot_ahead_of_its_centre() {
        // Facing +x (forward(0) = (1, 0)); the right is +y in this y-down frame.
        let p = seen_point(Pose { x_mm: 1000.0, y_mm: 500.0, heading_deg: 0.0 }, 165.0);
        let (ahead, right) = (p.x - 1000.0, p.y - 500.0);
        assert!((ahead - 80.0).abs() < 0.5, "ahead by (radius − 5)·cos 60° = 80 mm: {ahead}");
        assert!((right - (160.0 * 60f64.to_radians().sin() + 40.0)).abs() < 0.5, "right by 139 + 40 mm: {right}");
        // Turned 90° to the left, the right side is +x.
        let q = seen_point(Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 90.0 }, 165.0);
        assert!(q.x > 170.0 && q.y < 0.0, "{q:?}");
    }
}
