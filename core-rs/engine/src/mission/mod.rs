//! Self-sustaining work (issue 11; the report's glossary: a robot that "realizes if its job is
//! finished or the battery status is low and reacts correspondingly"): the Dock task brings the robot
//! home onto the Home Base's contacts, the mission explores, goes home when the battery says so,
//! charges and carries on.

pub mod axis;
pub mod beams;
pub mod dock;
pub mod mission_task;
pub mod route;
pub mod seek;

pub use dock::DockTask;

use crate::geometry::{forward, normalize_deg, Pose};

/// On the Home Base's contacts the robot's centre is this far in front of the emitter, facing it.
pub const HOME_BASE_CONTACT_OFFSET_MM: f64 = 200.0;

/// The robot's pose on the contacts of a Home Base whose emitter is at `base`.
pub fn docked_pose_at(base: Pose) -> Pose {
    let f = forward(base.heading_deg) * HOME_BASE_CONTACT_OFFSET_MM;
    Pose { x_mm: base.x_mm + f.x, y_mm: base.y_mm + f.y, heading_deg: normalize_deg(base.heading_deg + 180.0) }
}

/// How far a robot on the contacts may be turned from facing the base, degrees: the contacts are
/// short strips under its front, so it sits square to within this.
pub const CONTACT_PLAY_DEG: f64 = 15.0;

/// The pose a robot on the contacts of `base` is re-anchored to: the docked position, turned within
/// the contacts' play by the median of three estimates of how it sits there: square (homing on the
/// beams ends square: 0.6° on average over the 617 docks of a `bench:sustain` run), the measured
/// centre line's `line_off_deg` (tracked heading less the line's, when one was measured) and the
/// tracked heading's own offset. A single estimate far off is outvoted by the other two: a line
/// measured on short cuts (10° off on nav2_depot), or a tracked heading that drifted 20° since the last
/// dock. With no line the tracked heading is kept: it is all there is beside the square guess.
pub fn reanchor_pose(base: Pose, tracked_heading_deg: f64, line_off_deg: Option<f64>) -> Pose {
    let docked = docked_pose_at(base);
    let tracked_off = crate::geometry::heading_difference_deg(docked.heading_deg, tracked_heading_deg);
    let off = match line_off_deg {
        Some(line) if line.is_finite() => {
            let mut three = [0.0, line, tracked_off];
            three.sort_by(f64::total_cmp);
            three[1]
        }
        _ => tracked_off,
    };
    let off = if off.is_finite() { off.clamp(-CONTACT_PLAY_DEG, CONTACT_PLAY_DEG) } else { 0.0 };
    Pose { heading_deg: normalize_deg(docked.heading_deg + off), ..docked }
}

/// The emitter pose of a Home Base whose contacts a robot at `docked` sits on.
pub fn home_base_from_docked(docked: Pose) -> Pose {
    let f = forward(docked.heading_deg) * HOME_BASE_CONTACT_OFFSET_MM;
    Pose { x_mm: docked.x_mm + f.x, y_mm: docked.y_mm + f.y, heading_deg: normalize_deg(docked.heading_deg + 180.0) }
}
pub use mission_task::{ExploreFactory, MissionPhase, MissionTask};

#[cfg(test)]
mod tests {
    use super::*;

    /// Beams along 30°: the docked heading is 210°.
    const BASE: Pose = Pose { x_mm: 100.0, y_mm: 200.0, heading_deg: 30.0 };

    fn off(tracked_heading_deg: f64, line_off_deg: Option<f64>) -> f64 {
        let p = reanchor_pose(BASE, tracked_heading_deg, line_off_deg);
        let docked = docked_pose_at(BASE);
        assert!((p.x_mm - docked.x_mm).hypot(p.y_mm - docked.y_mm) < 1e-9, "the position is the docked one: {p:?}");
        crate::geometry::heading_difference_deg(docked.heading_deg, p.heading_deg)
    }

    #[test]
    fn a_line_far_off_is_outvoted_by_square_and_the_tracked_heading() {
        // The nav2_depot case: the line says +4.9°, the tracked heading -14.8°; square (0°) is between.
        assert!(off(210.0 - 14.8, Some(4.9)).abs() < 1e-9);
        // Line and tracked heading agree the robot is turned: the nearer of the two to square is taken.
        assert!((off(213.0, Some(2.5)) - 2.5).abs() < 1e-9);
        assert!((off(207.5, Some(-4.0)) + 2.5).abs() < 1e-9);
        // A tracked heading drifted far one way and a line a little the other: square.
        assert!(off(240.0, Some(-1.0)).abs() < 1e-9);
    }

    #[test]
    fn without_a_line_the_tracked_heading_is_kept_within_the_play() {
        assert!((off(218.0, None) - 8.0).abs() < 1e-9);
        assert!((off(240.0, None) - CONTACT_PLAY_DEG).abs() < 1e-9);
        assert!((off(170.0, None) + CONTACT_PLAY_DEG).abs() < 1e-9);
    }

    #[test]
    fn garbage_in_gives_a_square_docked_pose_not_a_panic() {
        assert!(off(f64::NAN, None).abs() < 1e-9);
        assert!(off(210.0, Some(f64::NAN)).abs() < 1e-9);
        assert!(off(f64::INFINITY, Some(3.0)).abs() <= CONTACT_PLAY_DEG);
    }
}
