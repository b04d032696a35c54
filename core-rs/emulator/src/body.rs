//! The robot's body against the physical map: moving without passing through walls, and what the
//! bumper, cliff sensors, wheel-drop switches, wall sensor and IR range finder see from a pose.

use nalgebra::Vector2;

use emss_engine::geometry::{forward, heading_of, left_of, normalize_deg, Pose};
use emss_engine::ir_range;
use emss_engine::light_bumper;
use emss_oi::Model;
use emss_engine::kinematics::{exact_step, WheelSpeeds};
use crate::physical::PhysicalMap;

/// Contacts within this shell around the body press the bumper, mm. The collision search ends far
/// closer than this to the wall, so a robot stopped by a wall always reports the bump.
pub(crate) const CONTACT_SHELL_MM: f64 = 0.5;
/// Contacts within ± this angle of straight ahead press both bumper switches, degrees.
pub(crate) const BUMP_BOTH_HALF_ANGLE_DEG: f64 = 15.0;
/// The bumper covers the front half; contacts behind ±90° press nothing.
pub(crate) const BUMPER_HALF_ANGLE_DEG: f64 = 90.0;
/// Cliff sensors: angle from straight ahead (left positive) and distance from the centre, for
/// left, front left, front right, right.
pub(crate) const CLIFF_SENSORS: [(f64, f64); 4] = [(60.0, 150.0), (20.0, 155.0), (-20.0, 155.0), (-60.0, 150.0)];
/// Wheel contact points half the wheel base to either side; the caster this far ahead, mm.
pub(crate) const CASTER_FORWARD_MM: f64 = 130.0;
/// Wall sensor: on the right front of the bumper, looking to the right.
pub(crate) const WALL_SENSOR_ANGLE_DEG: f64 = -60.0;
pub(crate) const WALL_DETECT_MM: f64 = 50.0;
pub(crate) const WALL_SIGNAL_RANGE_MM: f64 = 150.0;
pub(crate) const WALL_SIGNAL_MAX: f64 = 1023.0;
/// Cliff signal (packets 28–31) over floor and over a drop.
pub(crate) const CLIFF_SIGNAL_FLOOR: u16 = 1200;
pub(crate) const CLIFF_SIGNAL_DROP: u16 = 8;
/// Bisection steps when a sub-step ends inside an obstacle: 2⁻⁴⁰ of a ≤ 5 mm step is far below a nm.
const BISECT_STEPS: u32 = 40;

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Body {
    pub wheel_base_mm: f64,
    pub radius_mm: f64,
    /// The IR range finder's distance ahead of the centre: the body's front less the 75 mm offset.
    pub ir_forward_mm: f64,
}

impl Default for Body {
    fn default() -> Self {
        Body::for_model(Model::Create)
    }
}

impl Body {
    /// The model's wheel base (258 mm Create, 235 mm Create 2). Both bodies are emulated as the same
    /// 330 mm disc, so a map and its start poses fit either robot.
    pub(crate) fn for_model(model: Model) -> Body {
        Body { wheel_base_mm: model.spec().wheel_base_mm, radius_mm: 165.0, ir_forward_mm: 165.0 - ir_range::SENSOR_OFFSET_MM }
    }
}

/// Outcome of one motion step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Moved {
    pub pose: Pose,
    /// Share of the step actually driven, 0…1 (1 unless an obstacle stopped it).
    pub fraction: f64,
    pub blocked: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Bumps {
    pub left: bool,
    pub right: bool,
}

impl Body {
    /// Drive from `pose` at `wheels` for `dt_ms`, stopping at the first contact with an obstacle. The
    /// path is checked in sub-steps no longer than half a map pixel (≤ 5 mm), so no wall is skipped,
    /// and the sub-step that would overlap is bisected: the robot ends touching the wall, never in it.
    pub(crate) fn drive(&self, map: &PhysicalMap, pose: Pose, wheels: WheelSpeeds, dt_ms: f64) -> Moved {
        let path_mm = wheels.linear_mm_s().abs() * dt_ms / 1000.0;
        let max_sub_mm = (map.mm_per_px() / 2.0).min(5.0);
        let n = (path_mm / max_sub_mm).ceil().clamp(1.0, 1e6) as u32;
        let at = |f: f64| exact_step(pose, wheels, dt_ms * f, self.wheel_base_mm);
        let collides = |p: Pose| map.disc_collides(p.x_mm, p.y_mm, self.radius_mm);
        let mut free_f = 0.0;
        for i in 1..=n {
            let f = f64::from(i) / f64::from(n);
            if collides(at(f)) {
                let (mut lo, mut hi) = (free_f, f);
                for _ in 0..BISECT_STEPS {
                    let mid = (lo + hi) / 2.0;
                    if collides(at(mid)) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                // lo = 0 is the start pose itself, which is free (the emulator only accepts free poses).
                let end = if lo == 0.0 { pose } else { at(lo) };
                return Moved { pose: end, fraction: lo, blocked: true };
            }
            free_f = f;
        }
        Moved { pose: at(1.0), fraction: 1.0, blocked: false }
    }

    /// Which bumper switches the walls touching the body press.
    pub(crate) fn bumps(&self, map: &PhysicalMap, pose: Pose) -> Bumps {
        let c = Vector2::new(pose.x_mm, pose.y_mm);
        let mut b = Bumps::default();
        for q in map.contact_points(pose.x_mm, pose.y_mm, self.radius_mm + CONTACT_SHELL_MM) {
            let d = q - c;
            if d.norm() < 1e-9 {
                continue;
            }
            let phi = normalize_deg(heading_of(d) - pose.heading_deg);
            if phi.abs() > BUMPER_HALF_ANGLE_DEG {
                continue;
            }
            if phi.abs() <= BUMP_BOTH_HALF_ANGLE_DEG {
                b.left = true;
                b.right = true;
            } else if phi > 0.0 {
                b.left = true; // counter-clockwise of straight ahead is the robot's left
            } else {
                b.right = true;
            }
        }
        b
    }

    fn point(&self, pose: Pose, angle_deg: f64, dist_mm: f64) -> Vector2<f64> {
        Vector2::new(pose.x_mm, pose.y_mm) + forward(pose.heading_deg + angle_deg) * dist_mm
    }

    /// Cliff sensors left, front left, front right, right: over a cliff pixel?
    pub(crate) fn cliffs(&self, map: &PhysicalMap, pose: Pose) -> [bool; 4] {
        CLIFF_SENSORS.map(|(a, d)| {
            let p = self.point(pose, a, d);
            map.is_cliff(p.x, p.y)
        })
    }

    /// Wheel-drop switches (left, right, caster) from the floor under each wheel.
    pub(crate) fn terrain_drops(&self, map: &PhysicalMap, pose: Pose) -> (bool, bool, bool) {
        let c = Vector2::new(pose.x_mm, pose.y_mm);
        let l = c + left_of(pose.heading_deg) * (self.wheel_base_mm / 2.0);
        let r = c - left_of(pose.heading_deg) * (self.wheel_base_mm / 2.0);
        let k = c + forward(pose.heading_deg) * CASTER_FORWARD_MM;
        (map.is_cliff(l.x, l.y), map.is_cliff(r.x, r.y), map.is_cliff(k.x, k.y))
    }

    /// Wall sensor (packet 8) and wall signal (27).
    pub(crate) fn wall(&self, map: &PhysicalMap, pose: Pose) -> (bool, u16) {
        let p = self.point(pose, WALL_SENSOR_ANGLE_DEG, self.radius_mm - 5.0);
        let look = pose.heading_deg - 90.0;
        match map.ray_cast(p.x, p.y, look, WALL_SIGNAL_RANGE_MM) {
            Some(gap) => {
                let signal = (1.0 - gap / WALL_SIGNAL_RANGE_MM).clamp(0.0, 1.0) * WALL_SIGNAL_MAX;
                (gap <= WALL_DETECT_MM, signal.round() as u16)
            }
            None => (false, 0),
        }
    }

    /// The light bumper's six gaps from the bumper, mm (packet order, left to right), each a ray cast
    /// like the range finder's, from the bumper edge outward in the sensor's direction, up to its reach.
    pub(crate) fn light_bumper_mm(&self, map: &PhysicalMap, pose: Pose) -> [Option<f64>; 6] {
        light_bumper::SENSOR_ANGLES_DEG.map(|a| {
            let s = self.point(pose, a, self.radius_mm);
            map.ray_cast(s.x, s.y, pose.heading_deg + a, light_bumper::REACH_MM)
        })
    }

    /// Distance from the IR range finder to the first obstacle straight ahead, mm, if within its
    /// reach (875 mm from the sensor).
    pub(crate) fn ir_distance_mm(&self, map: &PhysicalMap, pose: Pose) -> Option<f64> {
        let s = self.point(pose, 0.0, self.ir_forward_mm);
        map.ray_cast(s.x, s.y, pose.heading_deg, ir_range::SATURATION_ACTUAL_MM)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physical::{PhysicalMap, TEST_ROOM_BOX_MM};

    fn p(x: f64, y: f64, h: f64) -> Pose {
        Pose { x_mm: x, y_mm: y, heading_deg: h }
    }

    #[test]
    fn bumper_sides() {
        let m = PhysicalMap::test_room();
        let b = Body::default();
        // Touching the east wall (inner face 3960) head-on: both.
        let at_wall = 3960.0 - 165.0;
        assert_eq!(b.bumps(&m, p(at_wall, 1500.0, 0.0)), Bumps { left: true, right: true });
        // Same spot, robot turned 45° left (CCW): the wall is on its right.
        assert_eq!(b.bumps(&m, p(at_wall, 1500.0, 45.0)), Bumps { left: false, right: true });
        assert_eq!(b.bumps(&m, p(at_wall, 1500.0, -45.0)), Bumps { left: true, right: false });
        // Backed against the wall: the bumper is not there.
        assert_eq!(b.bumps(&m, p(at_wall, 1500.0, 180.0)), Bumps::default());
        assert_eq!(b.bumps(&m, p(at_wall - 1.0, 1500.0, 0.0)), Bumps::default(), "1 mm away");
    }

    #[test]
    fn driving_into_the_box_stops_at_its_face() {
        let m = PhysicalMap::test_room();
        let b = Body::default();
        let (bx0, by0, _, by1) = TEST_ROOM_BOX_MM;
        let y = (by0 + by1) / 2.0;
        let mut pose = p(2000.0, y, 0.0);
        let w = WheelSpeeds::new(500.0, 500.0);
        let mut blocked = false;
        for _ in 0..400 {
            let mv = b.drive(&m, pose, w, 15.0);
            assert!(!m.disc_collides(mv.pose.x_mm, mv.pose.y_mm, 165.0), "never inside");
            pose = mv.pose;
            blocked |= mv.blocked;
        }
        assert!(blocked);
        assert!((pose.x_mm - (bx0 - 165.0)).abs() < 1e-6, "{}", pose.x_mm);
        assert!(pose.x_mm <= bx0 - 165.0);
    }

    #[test]
    fn ir_sees_the_wall_from_the_sensor() {
        let m = PhysicalMap::test_room();
        let b = Body::default();
        // Sensor 90 mm ahead of the centre; east wall at 3960.
        let d = b.ir_distance_mm(&m, p(3000.0, 2000.0, 0.0)).unwrap();
        assert!((d - (3960.0 - 3090.0)).abs() < 1e-9);
        assert_eq!(b.ir_distance_mm(&m, p(1000.0, 2000.0, 0.0)), None, "beyond 875 mm");
    }
}
