//! Differential-drive kinematics (report 4.6).
//!
//! [`exact_step`] is the closed-form pose update the emulator moves the true robot with. The report's two
//! angle emulations (Code 5-12) are kept as [`report_linear_angle_deg`] and [`report_physics_angle_deg`]
//! so a test can say how far off each one is (see `tests::report_methods_error_after_one_second`).
//!
//! Frame: the floor frame of `geometry` (x right, y down, heading counter-clockwise on screen).
//! A positive `right − left` wheel difference turns counter-clockwise (heading increases).

use serde::{Deserialize, Serialize};

use crate::geometry::{forward, normalize_deg, Pose};

/// Commanded or measured wheel speeds, mm/s, positive forward.
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct WheelSpeeds {
    pub left_mm_s: f64,
    pub right_mm_s: f64,
}

/// The Create's wheel base (distance between the wheel contact points), mm.
pub const CREATE_WHEEL_BASE_MM: f64 = 258.0;
/// The Create's wheel speed limit, mm/s (both directions).
pub const CREATE_MAX_WHEEL_SPEED_MM_S: f64 = 500.0;

/// Below this heading change (rad) the arc formula loses precision to cancellation; the straight-line
/// limit is then exact to far below a micrometre for any realistic step.
const STRAIGHT_EPS_RAD: f64 = 1e-12;

impl WheelSpeeds {
    pub fn new(left_mm_s: f64, right_mm_s: f64) -> Self {
        WheelSpeeds { left_mm_s, right_mm_s }
    }

    /// Speed of the robot's centre, mm/s.
    pub fn linear_mm_s(&self) -> f64 {
        (self.left_mm_s + self.right_mm_s) / 2.0
    }

    /// Turn rate, rad/s, counter-clockwise positive.
    pub fn angular_rad_s(&self, wheel_base_mm: f64) -> f64 {
        (self.right_mm_s - self.left_mm_s) / wheel_base_mm
    }

    /// Both wheels limited to ±`limit_mm_s` independently, as the Create's firmware does. NaN becomes 0
    /// so a bad input can never poison the pose.
    pub fn clamped(&self, limit_mm_s: f64) -> WheelSpeeds {
        let c = |v: f64| if v.is_nan() { 0.0 } else { v.clamp(-limit_mm_s, limit_mm_s) };
        WheelSpeeds { left_mm_s: c(self.left_mm_s), right_mm_s: c(self.right_mm_s) }
    }
}


/// Exact pose after driving with constant wheel speeds for `dt_ms`.
///
/// Constant wheel speeds move the centre on a circle of radius R = v/ω (report eq. 7 measured from
/// the centre instead of the left wheel), so the new pose is the chord of that arc — no integration
/// error however long the step. vL = vR is the straight-line limit and vL = −vR turns on the spot.
/// The returned heading is wrapped into (−180, 180].
pub fn exact_step(pose: Pose, wheels: WheelSpeeds, dt_ms: f64, wheel_base_mm: f64) -> Pose {
    let dt_s = dt_ms / 1000.0;
    let v = wheels.linear_mm_s();
    let dtheta_rad = wheels.angular_rad_s(wheel_base_mm) * dt_s;
    let theta0 = pose.heading_deg.to_radians();
    let (x, y) = if dtheta_rad.abs() < STRAIGHT_EPS_RAD {
        let f = forward(pose.heading_deg);
        (pose.x_mm + f.x * v * dt_s, pose.y_mm + f.y * v * dt_s)
    } else {
        // In a y-up frame the arc is Δx = R(sin θ1 − sin θ0), Δy_up = −R(cos θ1 − cos θ0); our y is
        // down, so the second sign flips.
        let r = v / (dtheta_rad / dt_s);
        let theta1 = theta0 + dtheta_rad;
        (pose.x_mm + r * (theta1.sin() - theta0.sin()), pose.y_mm + r * (theta1.cos() - theta0.cos()))
    };
    Pose { x_mm: x, y_mm: y, heading_deg: normalize_deg(pose.heading_deg + dtheta_rad.to_degrees()) }
}

/// Exact heading change, degrees counter-clockwise, for constant wheel speeds over `dt_ms`.
pub fn exact_angle_deg(wheels: WheelSpeeds, dt_ms: f64, wheel_base_mm: f64) -> f64 {
    (wheels.angular_rad_s(wheel_base_mm) * dt_ms / 1000.0).to_degrees()
}

/// Distance travelled by the centre, mm (signed), as the Create's distance packet defines it: the mean
/// of both wheels' travel.
pub fn exact_distance_mm(wheels: WheelSpeeds, dt_ms: f64) -> f64 {
    wheels.linear_mm_s() * dt_ms / 1000.0
}

/// The report's first angle emulation, "based on the linear motion of each wheel" (Code 5-12, the
/// `calculateAngleBasedOnRotationalSpeed` branch), reproduced literally: each wheel's travel as a
/// fraction of a circle of radius `wheel_offset_mm`, the difference in degrees, then multiplied by π/2.
/// Algebraically that is π × the exact angle — kept only to measure it.
pub fn report_linear_angle_deg(wheels: WheelSpeeds, dt_ms: f64, wheel_offset_mm: f64) -> f64 {
    let t_s = dt_ms / 1000.0;
    let circumference = 2.0 * std::f64::consts::PI * wheel_offset_mm;
    let angle_l = wheels.left_mm_s * t_s / circumference * 360.0;
    let angle_r = wheels.right_mm_s * t_s / circumference * 360.0;
    (angle_r - angle_l) * std::f64::consts::PI / 2.0
}

/// The report's second angle emulation, "using physics" (section 4.6, Code 5-12's else branch),
/// reproduced literally: the left wheel's arc over its radius R_L = vL·d/(vR − vL). Its β/γ steps
/// cancel, so for vL ≠ 0 it equals the exact angle. Faithful to the original it returns 0 for
/// vL = vR and NaN for vL = 0 (0/0: the left wheel is the pivot) — a defect the test documents.
pub fn report_physics_angle_deg(wheels: WheelSpeeds, dt_ms: f64, wheel_offset_mm: f64) -> f64 {
    let (vl, vr) = (wheels.left_mm_s, wheels.right_mm_s);
    if vl == vr {
        return 0.0;
    }
    let arclen_l = vl * dt_ms / 1000.0;
    let d = wheel_offset_mm * 2.0;
    let radius_l = vl * d / (vr - vl);
    let alpha = (arclen_l / radius_l).to_degrees();
    let beta = 180.0 - 90.0 - alpha;
    90.0 - beta
}

/// How the report's Raw Movement Tracker turns one (Δs, Δα) reading into a pose: move Δs along the old
/// heading, then turn. Used to compare the angle emulations in position as well as heading.
pub fn dead_reckon_step(pose: Pose, distance_mm: f64, angle_deg: f64) -> Pose {
    let f = forward(pose.heading_deg);
    Pose {
        x_mm: pose.x_mm + f.x * distance_mm,
        y_mm: pose.y_mm + f.y * distance_mm,
        heading_deg: normalize_deg(pose.heading_deg + angle_deg),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    const B: f64 = CREATE_WHEEL_BASE_MM;

    fn p(x: f64, y: f64, h: f64) -> Pose {
        Pose { x_mm: x, y_mm: y, heading_deg: h }
    }

    fn heading_err(a: f64, b: f64) -> f64 {
        normalize_deg(a - b).abs()
    }

    #[test]
    fn straight_200_mm_s_for_one_second_moves_200_mm() {
        let q = exact_step(p(1000.0, 500.0, 0.0), WheelSpeeds::new(200.0, 200.0), 1000.0, B);
        assert_abs_diff_eq!(q.x_mm, 1200.0, epsilon = 1e-9);
        assert_abs_diff_eq!(q.y_mm, 500.0, epsilon = 1e-9);
        assert_abs_diff_eq!(q.heading_deg, 0.0, epsilon = 1e-12);
        // Heading 90° faces up the screen (−y).
        let q = exact_step(p(0.0, 0.0, 90.0), WheelSpeeds::new(200.0, 200.0), 1000.0, B);
        assert_abs_diff_eq!(q.x_mm, 0.0, epsilon = 1e-9);
        assert_abs_diff_eq!(q.y_mm, -200.0, epsilon = 1e-9);
    }

    #[test]
    fn full_circle_returns_to_start() {
        // vL = 100, vR = 300: ω = 200/258 rad/s, so a full circle takes 2π·258/200 s.
        let wheels = WheelSpeeds::new(100.0, 300.0);
        let period_ms = 2.0 * std::f64::consts::PI * B / 200.0 * 1000.0;
        let start = p(2000.0, 1500.0, 37.0);
        let q = exact_step(start, wheels, period_ms, B);
        assert_abs_diff_eq!(q.x_mm, start.x_mm, epsilon = 1e-6);
        assert_abs_diff_eq!(q.y_mm, start.y_mm, epsilon = 1e-6);
        assert!(heading_err(q.heading_deg, start.heading_deg) < 1e-9);
        // The same circle in 15 ms steps also closes (the steps compose exactly).
        let mut r = start;
        let n = 1000;
        for _ in 0..n {
            r = exact_step(r, wheels, period_ms / n as f64, B);
        }
        assert_abs_diff_eq!(r.x_mm, start.x_mm, epsilon = 1e-6);
        assert_abs_diff_eq!(r.y_mm, start.y_mm, epsilon = 1e-6);
        // Half way round, the robot is one diameter (2R = 2·v/ω = 2·200·258/200 mm) away, on its left.
        let h = exact_step(start, wheels, period_ms / 2.0, B);
        let left = crate::geometry::left_of(start.heading_deg);
        assert_abs_diff_eq!(h.x_mm, start.x_mm + left.x * 2.0 * B, epsilon = 1e-6);
        assert_abs_diff_eq!(h.y_mm, start.y_mm + left.y * 2.0 * B, epsilon = 1e-6);
    }

    #[test]
    fn turn_in_place_360_keeps_position() {
        // vL = −vR = −200: ω = 400/258 rad/s; 360° takes 2π·258/400 s.
        let wheels = WheelSpeeds::new(-200.0, 200.0);
        let t_ms = 2.0 * std::f64::consts::PI * B / 400.0 * 1000.0;
        let start = p(300.0, 400.0, -45.0);
        let mut q = start;
        for _ in 0..100 {
            q = exact_step(q, wheels, t_ms / 100.0, B);
            assert_eq!((q.x_mm, q.y_mm), (start.x_mm, start.y_mm));
        }
        assert!(heading_err(q.heading_deg, start.heading_deg) < 1e-9);
        // A quarter turn is +90° (counter-clockwise when the right wheel leads).
        let q = exact_step(start, wheels, t_ms / 4.0, B);
        assert_abs_diff_eq!(q.heading_deg, 45.0, epsilon = 1e-9);
    }

    #[test]
    fn left_faster_turns_clockwise() {
        let q = exact_step(p(0.0, 0.0, 0.0), WheelSpeeds::new(300.0, 100.0), 500.0, B);
        assert!(q.heading_deg < 0.0);
        assert!(q.y_mm > 0.0, "a clockwise turn from heading 0 bends down the screen");
    }

    #[test]
    fn clamping_limits_each_wheel() {
        let w = WheelSpeeds::new(-900.0, f64::NAN).clamped(CREATE_MAX_WHEEL_SPEED_MM_S);
        assert_eq!(w, WheelSpeeds::new(-500.0, 0.0));
    }

    #[test]
    fn physics_method_is_exact_except_at_a_stopped_left_wheel() {
        let w = WheelSpeeds::new(150.0, 250.0);
        assert_abs_diff_eq!(report_physics_angle_deg(w, 100.0, B / 2.0), exact_angle_deg(w, 100.0, B), epsilon = 1e-9);
        assert!(report_physics_angle_deg(WheelSpeeds::new(0.0, 200.0), 100.0, B / 2.0).is_nan());
        assert_eq!(report_physics_angle_deg(WheelSpeeds::new(200.0, 200.0), 100.0, B / 2.0), 0.0);
        // The linear method is π × the exact angle.
        assert_abs_diff_eq!(
            report_linear_angle_deg(w, 100.0, B / 2.0),
            std::f64::consts::PI * exact_angle_deg(w, 100.0, B),
            epsilon = 1e-9
        );
    }

    /// The figure the issue asks for: a typical curve (vL = 150, vR = 250 mm/s, R ≈ 516 mm) for one
    /// second, read every 100 ms like the report's controller loop and dead-reckoned like its Raw
    /// Movement Tracker, against the exact pose. Run with `--nocapture` to see the numbers.
    #[test]
    fn report_methods_error_after_one_second() {
        let w = WheelSpeeds::new(150.0, 250.0);
        let start = p(0.0, 0.0, 0.0);
        let truth = exact_step(start, w, 1000.0, B);
        let mut lin = start;
        let mut phy = start;
        for _ in 0..10 {
            let d = exact_distance_mm(w, 100.0);
            lin = dead_reckon_step(lin, d, report_linear_angle_deg(w, 100.0, B / 2.0));
            phy = dead_reckon_step(phy, d, report_physics_angle_deg(w, 100.0, B / 2.0));
        }
        let pos_err = |q: Pose| ((q.x_mm - truth.x_mm).powi(2) + (q.y_mm - truth.y_mm).powi(2)).sqrt();
        let (lin_h, phy_h) = (heading_err(lin.heading_deg, truth.heading_deg), heading_err(phy.heading_deg, truth.heading_deg));
        let (lin_p, phy_p) = (pos_err(lin), pos_err(phy));
        println!(
            "after 1 s of vL=150 vR=250 mm/s (exact heading change {:.3} deg), read every 100 ms:\n  \
             linear method:  heading off by {:.3} deg, position off by {:.2} mm\n  \
             physics method: heading off by {:.6} deg, position off by {:.2} mm (only the tracker's straight segments)",
            truth.heading_deg, lin_h, lin_p, phy_h, phy_p
        );
        // The physics angle is exact; what is left is the tracker's chord approximation.
        assert!(phy_h < 1e-9);
        assert!(phy_p < 5.0 && phy_p > 0.0);
        // The linear method overshoots by (π − 1) × 22.2°.
        assert_abs_diff_eq!(lin_h, (std::f64::consts::PI - 1.0) * truth.heading_deg, epsilon = 1e-6);
        assert!(lin_p > 50.0);
    }

    proptest! {
        /// Splitting a step in two gives the same pose as one step (constant-speed arcs compose).
        #[test]
        fn steps_compose(vl in -500.0f64..500.0, vr in -500.0f64..500.0, h in -180.0f64..180.0, t in 1.0f64..2000.0, f in 0.01f64..0.99) {
            let start = p(10.0, -20.0, h);
            let w = WheelSpeeds::new(vl, vr);
            let one = exact_step(start, w, t, B);
            let two = exact_step(exact_step(start, w, t * f, B), w, t * (1.0 - f), B);
            prop_assert!((one.x_mm - two.x_mm).abs() < 1e-6);
            prop_assert!((one.y_mm - two.y_mm).abs() < 1e-6);
            prop_assert!(heading_err(one.heading_deg, two.heading_deg) < 1e-9);
        }

        /// The centre never moves farther than its path length |v|·t (a chord is never longer than its arc).
        #[test]
        fn chord_not_longer_than_arc(vl in -500.0f64..500.0, vr in -500.0f64..500.0, t in 0.0f64..5000.0) {
            let w = WheelSpeeds::new(vl, vr);
            let q = exact_step(p(0.0, 0.0, 0.0), w, t, B);
            let chord = (q.x_mm.powi(2) + q.y_mm.powi(2)).sqrt();
            prop_assert!(chord <= w.linear_mm_s().abs() * t / 1000.0 + 1e-6);
        }
    }
}
