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

/// How much turning with the bit on, without a break, makes it no wall, deg. A wall on the right leaves
/// the sensor's look within a fraction of a turn (a follower edges away from it, and the bit flips);
/// two whole turns with the bit on is a sensor stuck on, or a light shining into it.
const STUCK_TURN_DEG: f64 = 720.0;

/// Judges whether the wall bit can be believed. A stuck bit would line every path with a wall that is
/// not there in the robot map, and feed the localisation lines along it; it is ignored from the frame
/// it is judged stuck until it reads off again.
#[derive(Debug, Clone, Default)]
pub struct StuckGuard {
    on: bool,
    turned_on_deg: f64,
    stuck: bool,
}

impl StuckGuard {
    /// One sensor frame: the bit as read and the turn made since the last frame, deg (either sign).
    /// Returns the bit to believe.
    pub fn frame(&mut self, wall: bool, turned_deg: f64) -> bool {
        if !wall {
            *self = StuckGuard::default();
            return false;
        }
        self.on = true;
        if turned_deg.is_finite() {
            self.turned_on_deg += turned_deg.abs();
        }
        if self.turned_on_deg >= STUCK_TURN_DEG {
            self.stuck = true;
        }
        self.believed()
    }

    /// The last frame's bit as believed: on, and not judged stuck.
    pub fn believed(&self) -> bool {
        self.on && !self.stuck
    }

    /// The bit is on and judged stuck.
    pub fn stuck(&self) -> bool {
        self.stuck
    }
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

    #[test]
    fn a_bit_on_through_two_whole_turns_is_not_believed_until_it_reads_off() {
        let mut g = StuckGuard::default();
        // Following a wall: on and off, turning a little each frame, for ever believed.
        for i in 0..10_000 {
            let on = i % 50 < 40;
            assert_eq!(g.frame(on, 0.5), on, "frame {i}");
        }
        // Stuck on while the robot spins: believed for the first 720°, then not.
        let mut believed = 0;
        for _ in 0..1000 {
            believed += usize::from(g.frame(true, 2.0));
        }
        assert_eq!(believed, 359, "2° a frame: believed until the turn reaches 720°");
        assert!(g.stuck());
        assert!(!g.frame(true, 0.0), "still on, still not believed, however still the robot stands");
        assert!(!g.frame(false, 0.0));
        assert!(!g.stuck());
        assert!(g.frame(true, 1.0), "off once, then on: believed again");
        // Turns either way count, and a non-finite turn is no turn.
        let mut g = StuckGuard::default();
        for k in 0..400 {
            g.frame(true, if k % 2 == 0 { 1.0 } else { -1.0 });
            g.frame(true, f64::NAN);
        }
        assert!(!g.stuck(), "400° in all");
        for _ in 0..320 {
            g.frame(true, -1.0);
        }
        assert!(g.stuck(), "720° in all");
    }
}
