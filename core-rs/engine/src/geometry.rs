//! Geometry (report 4.1, 4.2, 5.3.1.1–2) on nalgebra.
//!
//! The report's `Vector2T` is nalgebra's `Vector2<f64>`; its `Trafo2T` (homogeneous 3×3 rigid
//! transforms, composed with `*`) is nalgebra's `Isometry2<f64>`. This module only adds the report's
//! vocabulary (`trans`, `rot`) and the one place where the floor frame's downward y is encoded.

use nalgebra::{Isometry2, Point2, Vector2};
use serde::{Deserialize, Serialize};

/// A robot pose in the floor's frame: millimetres and degrees, heading 0 = +x, counter-clockwise
/// positive (see docs/ARCHITECTURE.md for how this meets the screen's downward y).
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    pub x_mm: f64,
    pub y_mm: f64,
    pub heading_deg: f64,
}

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

/// A polyline's length through `points`, mm.
pub fn path_length_mm(points: &[Vector2<f64>]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Heading, in degrees in (−180, 180], of a direction vector in the floor frame.
pub fn heading_of(direction: Vector2<f64>) -> f64 {
    // atan2 gives −180 for (−1, +0) (−y = −0); fold it into the documented (−180, 180].
    normalize_deg((-direction.y).atan2(direction.x).to_degrees())
}

/// The report's `Trafo2D`: a rigid transform of the floor frame.
pub type Trafo = Isometry2<f64>;

/// Translation by (`x_mm`, `y_mm`) — the report's `Trafo2D::trans`.
pub fn trans(x_mm: f64, y_mm: f64) -> Trafo {
    Isometry2::translation(x_mm, y_mm)
}

/// Rotation by `deg` counter-clockwise *on screen* — the report's `Trafo2D::rot`.
///
/// nalgebra rotates counter-clockwise in a y-up frame; with y down that is clockwise on screen, so
/// the angle is negated here, once, and `rot(θ)` maps +x onto `forward(θ)`.
pub fn rot(deg: f64) -> Trafo {
    Isometry2::rotation(-deg.to_radians())
}

/// The transform taking the robot's body frame (x forward, y to its right on screen, as the floor's
/// axes at heading 0) to the floor: `trans(x, y) * rot(heading)`.
pub fn pose_to_trafo(pose: Pose) -> Trafo {
    trans(pose.x_mm, pose.y_mm) * rot(pose.heading_deg)
}

/// Inverse of [`pose_to_trafo`]; the heading comes back normalised to (−180, 180].
pub fn trafo_to_pose(t: &Trafo) -> Pose {
    Pose {
        x_mm: t.translation.vector.x,
        y_mm: t.translation.vector.y,
        heading_deg: normalize_deg(-t.rotation.angle().to_degrees()),
    }
}

/// "First `first`, then `then`" as one transform. Matrix order is the reverse of the sentence
/// (report 4.2, footnote 13), which is the mistake this helper exists to prevent.
pub fn then(first: &Trafo, then: &Trafo) -> Trafo {
    then * first
}

/// Applies a transform to a point (rotation and translation).
pub fn apply(t: &Trafo, p: Vector2<f64>) -> Vector2<f64> {
    (t * Point2::from(p)).coords
}

/// Applies only the rotation of a transform to a direction vector (directions do not translate).
pub fn apply_direction(t: &Trafo, v: Vector2<f64>) -> Vector2<f64> {
    t * v
}

/// Angle normalised to (−180, 180]. Non-finite input comes back as NaN rather than panicking.
pub fn normalize_deg(a_deg: f64) -> f64 {
    if !a_deg.is_finite() {
        return f64::NAN;
    }
    let r = a_deg.rem_euclid(360.0); // [0, 360], 360 only by rounding of tiny negatives
    if r > 180.0 {
        r - 360.0
    } else {
        r
    }
}

/// Signed angle, degrees in (−180, 180], that turns direction `from` onto direction `to`,
/// counter-clockwise on screen positive (the report's `Vector2D::angle`, with a sign). A zero vector
/// counts as heading 0.
pub fn angle_between_deg(from: Vector2<f64>, to: Vector2<f64>) -> f64 {
    normalize_deg(heading_of(to) - heading_of(from))
}

/// Signed turn, degrees in (−180, 180], from heading `from_deg` to heading `to_deg`.
pub fn heading_difference_deg(from_deg: f64, to_deg: f64) -> f64 {
    normalize_deg(to_deg - from_deg)
}

/// Euclidean distance between two points, mm.
pub fn distance_mm(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    (a - b).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    #[test]
    fn rot_maps_x_axis_onto_forward() {
        for deg in [0.0, 30.0, 90.0, 135.0, 180.0, -45.0, -90.0] {
            let v = apply_direction(&rot(deg), Vector2::new(1.0, 0.0));
            let f = forward(deg);
            assert_abs_diff_eq!(v.x, f.x, epsilon = 1e-12);
            assert_abs_diff_eq!(v.y, f.y, epsilon = 1e-12);
        }
        // 90° counter-clockwise on screen faces up the image, i.e. towards negative y.
        let up = apply_direction(&rot(90.0), Vector2::new(1.0, 0.0));
        assert_abs_diff_eq!(up.y, -1.0, epsilon = 1e-12);
    }

    #[test]
    fn rot_maps_y_of_body_onto_right_not_left() {
        // Body y is the floor's +y at heading 0, i.e. the robot's right on screen.
        let v = apply_direction(&rot(37.0), Vector2::new(0.0, 1.0));
        let l = left_of(37.0);
        assert_abs_diff_eq!(v.x, -l.x, epsilon = 1e-12);
        assert_abs_diff_eq!(v.y, -l.y, epsilon = 1e-12);
    }

    #[test]
    fn report_example_composition() {
        // Report Code 5-3: t1 = trans(6,5) * rot(45°); t3 = trans(1,1) * t1.
        let t1 = trans(6.0, 5.0) * rot(45.0);
        let t3 = trans(1.0, 1.0) * t1;
        let p = apply(&t3, Vector2::new(2.0_f64.sqrt(), 0.0));
        // (√2, 0) rotated 45° on screen is (1, −1); then +(6,5) and +(1,1).
        assert_abs_diff_eq!(p.x, 8.0, epsilon = 1e-12);
        assert_abs_diff_eq!(p.y, 5.0, epsilon = 1e-12);
        // `then` is the same thing written in sentence order.
        let t3b = then(&t1, &trans(1.0, 1.0));
        assert_abs_diff_eq!(apply(&t3b, Vector2::new(3.0, 4.0)), apply(&t3, Vector2::new(3.0, 4.0)), epsilon = 1e-12);
    }

    #[test]
    fn pose_round_trip_and_point_in_front() {
        let pose = Pose { x_mm: 100.0, y_mm: 200.0, heading_deg: 90.0 };
        let t = pose_to_trafo(pose);
        // A point 50 mm in front of a robot facing up the screen lies at smaller y.
        let p = apply(&t, Vector2::new(50.0, 0.0));
        assert_abs_diff_eq!(p, Vector2::new(100.0, 150.0), epsilon = 1e-9);
        let back = trafo_to_pose(&t);
        assert_abs_diff_eq!(back.x_mm, 100.0, epsilon = 1e-12);
        assert_abs_diff_eq!(back.heading_deg, 90.0, epsilon = 1e-12);
    }

    #[test]
    fn normalize_examples() {
        assert_eq!(normalize_deg(180.0), 180.0);
        assert_eq!(normalize_deg(-180.0), 180.0);
        assert_eq!(normalize_deg(540.0), 180.0);
        assert_abs_diff_eq!(normalize_deg(-190.0), 170.0, epsilon = 1e-12);
        assert_abs_diff_eq!(normalize_deg(725.0), 5.0, epsilon = 1e-12);
        assert!(normalize_deg(f64::NAN).is_nan());
        assert!(normalize_deg(f64::INFINITY).is_nan());
    }

    #[test]
    fn angle_between_is_signed_counter_clockwise_on_screen() {
        let east = Vector2::new(1.0, 0.0);
        let up_screen = Vector2::new(0.0, -1.0);
        assert_abs_diff_eq!(angle_between_deg(east, up_screen), 90.0, epsilon = 1e-12);
        assert_abs_diff_eq!(angle_between_deg(up_screen, east), -90.0, epsilon = 1e-12);
        assert_abs_diff_eq!(heading_difference_deg(170.0, -170.0), 20.0, epsilon = 1e-12);
    }

    #[test]
    fn heading_of_stays_in_the_half_open_range_on_the_negative_x_axis() {
        // −x with y = +0 (and −0): atan2 yields −180 for one of the zeros; both must be +180.
        for y in [0.0, -0.0] {
            assert_eq!(heading_of(Vector2::new(-1.0, y)), 180.0, "y = {y:?}");
        }
        assert_eq!(heading_of(Vector2::new(1.0, 0.0)), 0.0);
        assert_eq!(heading_of(Vector2::new(0.0, -1.0)), 90.0, "up on screen is +90");
        assert_eq!(heading_of(Vector2::new(0.0, 1.0)), -90.0);
        // heading_of(forward(180)) must also give 180, not −180 (forward(180).y is ±tiny).
        let h = heading_of(forward(180.0));
        assert!(h > 179.999_999 && h <= 180.0, "{h}");
    }

    proptest! {
        #[test]
        fn normalize_range_and_congruence(a in -1.0e6f64..1.0e6) {
            let n = normalize_deg(a);
            prop_assert!(n > -180.0 && n <= 180.0, "{a} -> {n}");
            let k = ((a - n) / 360.0).round();
            prop_assert!((a - n - k * 360.0).abs() < 1e-6);
        }

        #[test]
        fn compose_inverse_round_trip(
            x in -1e4f64..1e4, y in -1e4f64..1e4, h in -720.0f64..720.0,
            x2 in -1e4f64..1e4, y2 in -1e4f64..1e4, h2 in -720.0f64..720.0,
            px in -1e4f64..1e4, py in -1e4f64..1e4,
        ) {
            let a = trans(x, y) * rot(h);
            let b = trans(x2, y2) * rot(h2);
            let p = Vector2::new(px, py);
            // (a·b)⁻¹ · (a·b) · p == p and a⁻¹ · (a·b) == b.
            let ab = a * b;
            let back = apply(&ab.inverse(), apply(&ab, p));
            prop_assert!((back - p).norm() < 1e-6);
            let b_again = a.inverse() * ab;
            prop_assert!((apply(&b_again, p) - apply(&b, p)).norm() < 1e-6);
            // Rotations add on screen as headings do.
            let r = trafo_to_pose(&(rot(h) * rot(h2)));
            prop_assert!(heading_difference_deg(r.heading_deg, h + h2).abs() < 1e-9);
            // Rigid: distances are kept.
            let q = Vector2::new(py, px);
            prop_assert!((distance_mm(apply(&ab, p), apply(&ab, q)) - distance_mm(p, q)).abs() < 1e-6);
        }

        #[test]
        fn heading_of_forward_round_trip(h in -179.99f64..180.0) {
            let got = heading_of(forward(h));
            prop_assert!(got > -180.0 && got <= 180.0, "{h} -> {got}");
            prop_assert!(heading_difference_deg(heading_of(forward(h)), h).abs() < 1e-9);
            prop_assert!((forward(h).dot(&left_of(h))).abs() < 1e-12);
            prop_assert!((heading_difference_deg(h, heading_of(left_of(h))) - 90.0).abs() < 1e-9);
        }
    }
}
