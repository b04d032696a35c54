//! The Home Base (report 3.2): two IR beams and a force field in packet 17, and charging contacts.
//!
//! The base sits at `pose` (x, y of its emitter, heading = the direction its beams point into the
//! room). Seen from the base looking out, the red buoy covers the left sector and the green buoy the
//! right, overlapping in a narrow strip on the centre line where a robot sees both, which is how the
//! report's robot tells whether to steer left or right until it is centred.
//! The force field is a short-range field in front of the base. Every signal needs a clear line of
//! sight from the emitter to the robot's omnidirectional receiver on the front of the bumper.
//!
//! A robot is docked when its centre is within [`DOCK_TOLERANCE_MM`] of the beam axis and within the
//! contact strip ([`CONTACT_STRIP_MM`]) at the charge point, which is [`CONTACT_OFFSET_MM`] in front of
//! the emitter, facing the base within [`DOCK_HEADING_TOLERANCE_DEG`].

use emss_engine::geometry::{forward, heading_of, normalize_deg, Pose};
use crate::physical::PhysicalMap;
use emss_oi::Model;
use nalgebra::Vector2;

/// Packet 17 codes (Create OI): base value and flags. (The Create 2's come from its `ModelSpec`.)
pub(crate) const IR_NOTHING: u8 = 255;
pub(crate) const IR_HOME_BASE: u8 = 240;
pub(crate) const IR_FORCE_FIELD: u8 = 2;
pub(crate) const IR_GREEN_BUOY: u8 = 4;
pub(crate) const IR_RED_BUOY: u8 = 8;

/// Half-width of the strip around the centre line where both buoys overlap, degrees.
pub(crate) const BUOY_OVERLAP_DEG: f64 = 6.0;
/// How far each buoy sector reaches to its side of the centre line, degrees.
pub(crate) const BUOY_SECTOR_DEG: f64 = 60.0;
/// Range of the buoys, mm.
pub(crate) const BUOY_RANGE_MM: f64 = 2500.0;
/// Range and half-angle of the force field, mm and degrees.
pub(crate) const FORCE_FIELD_RANGE_MM: f64 = 600.0;
pub(crate) const FORCE_FIELD_HALF_ANGLE_DEG: f64 = 90.0;
/// Charge point distance in front of the emitter, mm (robot's radius plus the base's tower).
pub(crate) const CONTACT_OFFSET_MM: f64 = 200.0;
/// How far the robot's centre may be from the charge point with its contacts still on the base's, mm.
pub(crate) const DOCK_TOLERANCE_MM: f64 = 40.0;
/// Depth of the contact plates along the beam axis, mm: they close from 5 mm before the charge point
/// to 15 mm past it.
pub(crate) const CONTACT_STRIP_MM: f64 = 20.0;
/// How far the robot may be turned from facing the base with its contacts still touching, degrees:
/// the contacts are short strips under the front, so the robot must be roughly square to the base.
pub(crate) const DOCK_HEADING_TOLERANCE_DEG: f64 = 15.0;
/// The IR receiver sits on top of the bumper, this far forward of the robot's centre, mm.
pub(crate) const RECEIVER_FORWARD_MM: f64 = 140.0;
/// The Create 2's left and right dock receivers (52, 53), this far to either side of straight ahead
/// on the bumper, degrees.
pub(crate) const SIDE_RECEIVER_DEG: f64 = 40.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HomeBase {
    pub pose: Pose,
}

impl HomeBase {
    /// Where the robot's centre is when it sits on the contacts.
    pub fn charge_point(&self) -> Vector2<f64> {
        Vector2::new(self.pose.x_mm, self.pose.y_mm) + forward(self.pose.heading_deg) * CONTACT_OFFSET_MM
    }

    /// The robot's pose when docked exactly.
    pub fn docked_pose(&self) -> Pose {
        let c = self.charge_point();
        Pose { x_mm: c.x, y_mm: c.y, heading_deg: normalize_deg(self.pose.heading_deg + 180.0) }
    }

    /// The contacts close where the robot's plates meet the base's: its centre within
    /// `DOCK_TOLERANCE_MM` of the beam axis to either side, and along the axis in a strip
    /// `CONTACT_STRIP_MM` deep at the charge point (so a robot driving on stops where a real one
    /// would, not anywhere inside a 40 mm circle), facing the base within the heading tolerance.
    pub fn is_docked(&self, robot: Pose) -> bool {
        let rel = Vector2::new(robot.x_mm - self.pose.x_mm, robot.y_mm - self.pose.y_mm);
        let axis = forward(self.pose.heading_deg);
        let along = rel.dot(&axis);
        let lateral = (rel - axis * along).norm();
        let facing = normalize_deg(robot.heading_deg - (self.pose.heading_deg + 180.0)).abs();
        let depth = CONTACT_OFFSET_MM - along; // > 0: deeper onto the base than the charge point
        lateral <= DOCK_TOLERANCE_MM
            && (-CONTACT_STRIP_MM / 4.0..=CONTACT_STRIP_MM * 3.0 / 4.0).contains(&depth)
            && facing <= DOCK_HEADING_TOLERANCE_DEG
    }

    /// Packet 17's value (the original Create's codes) for a robot at `robot`: 255 when nothing is
    /// received.
    pub fn ir_byte(&self, robot: Pose, map: &PhysicalMap) -> u8 {
        let rx = Vector2::new(robot.x_mm, robot.y_mm) + forward(robot.heading_deg) * RECEIVER_FORWARD_MM;
        match self.beams_at(rx, map) {
            Some((red, green, field)) => Model::Create.spec().home_base.code(red, green, field),
            None => IR_NOTHING,
        }
    }

    /// The IR byte a receiver at `robot` turned `offset_deg` from its heading (0 = the omni one on
    /// the bumper's front, ± = the Create 2's side receivers) reads, in `model`'s codes.
    pub fn ir_code(&self, robot: Pose, offset_deg: f64, map: &PhysicalMap, model: Model) -> u8 {
        let rx = Vector2::new(robot.x_mm, robot.y_mm) + forward(robot.heading_deg + offset_deg) * RECEIVER_FORWARD_MM;
        let spec = model.spec();
        match self.beams_at(rx, map) {
            Some((red, green, field)) => spec.home_base.code(red, green, field),
            None => spec.ir_nothing,
        }
    }

    /// (red, green, force field) at a receiver standing at `rx`, None when it receives nothing.
    pub fn beams_at(&self, rx: Vector2<f64>, map: &PhysicalMap) -> Option<(bool, bool, bool)> {
        let emitter = Vector2::new(self.pose.x_mm, self.pose.y_mm);
        let to_rx = rx - emitter;
        let dist = to_rx.norm();
        if dist < 1e-9 {
            return Some((true, true, true));
        }
        // Angle of the receiver as seen from the base, counter-clockwise from its heading: positive is
        // the base's left.
        let phi = normalize_deg(heading_of(to_rx) - self.pose.heading_deg);
        let red = dist <= BUOY_RANGE_MM && (-BUOY_OVERLAP_DEG..=BUOY_SECTOR_DEG).contains(&phi);
        let green = dist <= BUOY_RANGE_MM && (-BUOY_SECTOR_DEG..=BUOY_OVERLAP_DEG).contains(&phi);
        let field = dist <= FORCE_FIELD_RANGE_MM && phi.abs() <= FORCE_FIELD_HALF_ANGLE_DEG;
        if !(red || green || field) {
            return None;
        }
        // Line of sight: nothing solid between emitter and receiver.
        if let Some(hit) = map.ray_cast(emitter.x, emitter.y, heading_of(to_rx), dist) {
            if hit < dist - 1e-6 && hit > 0.0 {
                return None;
            }
        }
        Some((red, green, field))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> HomeBase {
        // On the test room's west wall, beams pointing east (+x).
        HomeBase { pose: Pose { x_mm: 60.0, y_mm: 1500.0, heading_deg: 0.0 } }
    }

    fn robot_at_phi(phi_deg: f64, dist_mm: f64) -> Pose {
        let b = base();
        let p = Vector2::new(b.pose.x_mm, b.pose.y_mm) + forward(phi_deg) * dist_mm;
        // Facing the base, so the receiver is 140 mm nearer along the same line.
        let heading = normalize_deg(phi_deg + 180.0);
        let c = p - forward(heading) * RECEIVER_FORWARD_MM;
        Pose { x_mm: c.x, y_mm: c.y, heading_deg: heading }
    }

    #[test]
    fn beams_by_sector() {
        let m = PhysicalMap::test_room();
        let b = base();
        // Codes from the OI spec: 248 red, 244 green, 252 red + green, 254 + force field, 242 field only.
        assert_eq!(b.ir_byte(robot_at_phi(30.0, 1500.0), &m), 248, "base's left (up the screen): red");
        assert_eq!(b.ir_byte(robot_at_phi(-30.0, 1500.0), &m), 244, "base's right: green");
        assert_eq!(b.ir_byte(robot_at_phi(0.0, 1500.0), &m), 252, "centre line: both");
        assert_eq!(b.ir_byte(robot_at_phi(0.0, 400.0), &m), 254, "close on the centre line: both + field");
        assert_eq!(b.ir_byte(robot_at_phi(80.0, 400.0), &m), 242, "close, off to the side: field only");
        assert_eq!(b.ir_byte(robot_at_phi(80.0, 1500.0), &m), 255, "outside every sector");
        assert_eq!(b.ir_byte(robot_at_phi(0.0, 3000.0), &m), 255, "out of range");
    }

    #[test]
    fn walls_block_the_beams() {
        // Base west of the box (x 2800…3200, y 800…1200), robot east of it, both at y = 1000.
        let m = PhysicalMap::test_room();
        let b = HomeBase { pose: Pose { x_mm: 1500.0, y_mm: 1000.0, heading_deg: 0.0 } };
        let robot = Pose { x_mm: 3600.0, y_mm: 1000.0, heading_deg: 180.0 };
        assert_eq!(b.ir_byte(robot, &m), 255);
        let robot = Pose { x_mm: 2600.0, y_mm: 1000.0, heading_deg: 180.0 };
        assert_eq!(b.ir_byte(robot, &m), 252);
    }

    #[test]
    fn docked_pose_is_docked() {
        let b = base();
        assert!(b.is_docked(b.docked_pose()));
        let mut p = b.docked_pose();
        p.x_mm += 50.0;
        assert!(!b.is_docked(p));
        let mut p = b.docked_pose();
        p.heading_deg = 0.0;
        assert!(!b.is_docked(p), "facing away");
        // The tolerances at their edges: 40 mm off the charge point, 15° off square.
        let mut p = b.docked_pose();
        p.y_mm += DOCK_TOLERANCE_MM - 0.1;
        p.heading_deg += DOCK_HEADING_TOLERANCE_DEG - 0.1;
        assert!(b.is_docked(p));
        let mut p = b.docked_pose();
        p.heading_deg += 15.1;
        assert!(!b.is_docked(p), "15.1° off square");
        let mut p = b.docked_pose();
        p.heading_deg -= 15.1;
        assert!(!b.is_docked(p), "15.1° off square the other way");
        let mut p = b.docked_pose();
        p.x_mm -= 40.1;
        assert!(!b.is_docked(p), "40.1 mm off the charge point");
        // Along the beam axis the plates are a 20 mm strip: 5 mm short of the charge point to 15 mm past.
        for (dx, docked) in [(4.9, true), (5.1, false), (-14.9, true), (-15.1, false)] {
            let mut p = b.docked_pose();
            p.x_mm += dx;
            assert_eq!(b.is_docked(p), docked, "{dx} mm along the axis");
        }
    }
}
