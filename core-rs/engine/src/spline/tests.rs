use super::*;
use approx::assert_abs_diff_eq;
use nalgebra::Vector2;
use proptest::prelude::*;

fn spline(kernel: Kernel, values: &[f64]) -> Spline1D {
    Spline1D::from_values(kernel, values).expect("valid test spline")
}

const CLAMPED: Kernel = Kernel::Clamped { start_slope: 1.5, end_slope: -0.5 };

#[test]
fn golden_natural_zero_one_zero_one() {
    // Solved by hand from the report's system: z = (0, −4, 4, 0), so the middles are
    // (x_i + x_{i+1})/2 − (z_i + z_{i+1})/16 = 0.75, 0.5, 0.25.
    let s = spline(Kernel::Natural, &[0.0, 1.0, 0.0, 1.0]);
    assert_abs_diff_eq!(s.value(0, 0.5).unwrap(), 0.75, epsilon = 1e-12);
    assert_abs_diff_eq!(s.value(1, 0.5).unwrap(), 0.5, epsilon = 1e-12);
    assert_abs_diff_eq!(s.value(2, 0.5).unwrap(), 0.25, epsilon = 1e-12);
    assert_abs_diff_eq!(s.second_derivative(1, 0.0).unwrap(), -4.0, epsilon = 1e-12);
    assert_abs_diff_eq!(s.second_derivative(2, 0.0).unwrap(), 4.0, epsilon = 1e-12);
}

#[test]
fn natural_end_conditions() {
    let s = spline(Kernel::Natural, &[3.0, -1.0, 4.0, 1.0, -5.0, 9.0]);
    assert_abs_diff_eq!(s.second_derivative(0, 0.0).unwrap(), 0.0, epsilon = 1e-12);
    assert_abs_diff_eq!(s.second_derivative(4, 1.0).unwrap(), 0.0, epsilon = 1e-12);
}

#[test]
fn clamped_end_slopes_hold() {
    let s = spline(CLAMPED, &[3.0, -1.0, 4.0, 1.0, -5.0]);
    assert_abs_diff_eq!(s.first_derivative(0, 0.0).unwrap(), 1.5, epsilon = 1e-12);
    assert_abs_diff_eq!(s.first_derivative(3, 1.0).unwrap(), -0.5, epsilon = 1e-12);
    // Two nodes: the single Hermite cubic with those slopes.
    let s = spline(CLAMPED, &[0.0, 1.0]);
    assert_abs_diff_eq!(s.first_derivative(0, 0.0).unwrap(), 1.5, epsilon = 1e-12);
    assert_abs_diff_eq!(s.first_derivative(0, 1.0).unwrap(), -0.5, epsilon = 1e-12);
}

#[test]
fn clamped_reproduces_a_cubic_exactly() {
    // A cubic spline with the true end slopes *is* the cubic: independent truth for the solver rows.
    let f = |u: f64| 2.0 - u + 0.5 * u * u - 0.25 * u * u * u;
    let df = |u: f64| -1.0 + u - 0.75 * u * u;
    let values: Vec<f64> = (0..6).map(|i| f(i as f64)).collect();
    let s = spline(Kernel::Clamped { start_slope: df(0.0), end_slope: df(5.0) }, &values);
    for node in 0..5 {
        for t in [0.1, 0.33, 0.5, 0.9] {
            assert_abs_diff_eq!(s.value(node, t).unwrap(), f(node as f64 + t), epsilon = 1e-10);
        }
    }
}

#[test]
fn natural_keeps_straight_lines_straight() {
    let s = spline(Kernel::Natural, &[1.0, 3.0, 5.0, 7.0, 9.0]);
    for node in 0..4 {
        assert_abs_diff_eq!(s.value(node, 0.3).unwrap(), 1.0 + 2.0 * (node as f64 + 0.3), epsilon = 1e-12);
    }
}

#[test]
fn catmull_rom_stays_within_range_on_step_data() {
    let steps = [0.0, 0.0, 0.0, 10.0, 10.0, 10.0, -5.0, -5.0, 10.0];
    let s = spline(Kernel::CatmullRom, &steps);
    for v in s.sample(200).unwrap() {
        assert!((-5.0..=10.0).contains(&v), "{v} leaves the nodes' range");
    }
    // Flat runs stay flat (no ringing next to a step).
    assert_abs_diff_eq!(s.value(1, 0.5).unwrap(), 0.0, epsilon = 1e-12);
    // The natural spline on the same data does overshoot: that is the report's "swing".
    let n = spline(Kernel::Natural, &steps);
    assert!(n.sample(200).unwrap().iter().any(|v| *v < -5.0 - 1e-3 || *v > 10.0 + 1e-3));
}

#[test]
fn coefficients_are_recomputed_once_after_changes() {
    let mut s = Spline1D::new(Kernel::Natural);
    s.add_node(0.0).unwrap();
    s.add_node(1.0).unwrap();
    assert!(s.is_stale());
    assert_abs_diff_eq!(s.value(0, 0.5).unwrap(), 0.5, epsilon = 1e-12);
    assert!(!s.is_stale());
    s.add_node(0.0).unwrap();
    s.add_node(1.0).unwrap();
    assert!(s.is_stale());
    assert_abs_diff_eq!(s.value(0, 0.5).unwrap(), 0.75, epsilon = 1e-12);
    assert_eq!(s.remove_node(3).unwrap(), 1.0);
    assert!(s.is_stale());
    // (0, 1, 0) natural: z_1 = −3, middle of segment 0 = 0.5 + 3/16.
    assert_abs_diff_eq!(s.value(0, 0.5).unwrap(), 0.6875, epsilon = 1e-12);
    s.clear();
    assert_eq!(s.node_count(), 0);
    assert_eq!(s.value(0, 0.0), Err(SplineError::TooFewNodes { count: 0 }));
}

#[test]
fn error_cases_are_errors() {
    let mut s = Spline1D::new(Kernel::Natural);
    assert_eq!(s.value(0, 0.0), Err(SplineError::TooFewNodes { count: 0 }));
    s.add_node(1.0).unwrap();
    assert_eq!(s.first_derivative(0, 0.0), Err(SplineError::TooFewNodes { count: 1 }));
    assert!(matches!(s.add_node(f64::NAN), Err(SplineError::NonFinite { index: 1, .. })));
    assert!(matches!(s.add_node(f64::INFINITY), Err(SplineError::NonFinite { .. })));
    assert_eq!(s.node_count(), 1, "refused values are not stored");
    s.add_node(2.0).unwrap();
    assert_eq!(s.value(1, 0.5), Err(SplineError::SegmentOutOfRange { node: 1, segments: 1 }));
    assert!(matches!(s.value(0, 1.5), Err(SplineError::ParameterOutOfRange { .. })));
    assert!(matches!(s.value(0, f64::NAN), Err(SplineError::ParameterOutOfRange { .. })));
    assert!(matches!(s.remove_node(7), Err(SplineError::NodeOutOfRange { index: 7, count: 2 })));
    let bad = Kernel::Clamped { start_slope: f64::NAN, end_slope: 0.0 };
    assert!(matches!(Spline1D::from_values(bad, &[0.0, 1.0]), Err(SplineError::BadSlopes { .. })));
    assert!(matches!(Kernel::from_name("bezier"), Err(SplineError::UnknownKernel { .. })));
    // Messages name the value and the allowed range.
    let msg = SplineError::ParameterOutOfRange { t: 1.5 }.to_string();
    assert!(msg.contains("1.5") && msg.contains("[0, 1]"), "{msg}");
}

#[test]
fn curve_errors_are_errors() {
    let p = |x, y| Vector2::new(x, y);
    for kernel in [CurveKernel::Natural, CurveKernel::CatmullRom, CurveKernel::from_name("clamped").unwrap()] {
        assert!(matches!(Curve2D::new(&[p(0.0, 0.0)], kernel, false), Err(SplineError::TooFewNodes { count: 1 })));
        assert!(matches!(Curve2D::new(&[], kernel, true), Err(SplineError::TooFewNodes { count: 0 })));
        assert!(matches!(
            Curve2D::new(&[p(0.0, 0.0), p(1.0, f64::NAN)], kernel, false),
            Err(SplineError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            Curve2D::new(&[p(0.0, 0.0), p(5.0, 5.0), p(5.0, 5.0), p(9.0, 0.0)], kernel, true),
            Err(SplineError::DuplicatePoint { index: 2, .. })
        ));
    }
    // Equal but not consecutive points are fine (a closed loop).
    assert!(Curve2D::new(&[p(0.0, 0.0), p(5.0, 0.0), p(5.0, 5.0), p(0.0, 0.0)], CurveKernel::Natural, true).is_ok());
}

#[test]
fn chord_length_curve_runs_at_even_speed_on_a_line() {
    // Unevenly spaced points on a line: with chord-length knots the natural spline is the line at
    // constant speed per unit of u, i.e. |C'(t)| equals each segment's chord.
    let pts: Vec<Vector2<f64>> = [0.0, 10.0, 100.0, 130.0].iter().map(|&x| Vector2::new(x, 2.0 * x)).collect();
    let c = Curve2D::new(&pts, CurveKernel::Natural, true).unwrap();
    for node in 0..3 {
        let chord = (pts[node + 1] - pts[node]).norm();
        for t in [0.0, 0.25, 0.5, 1.0] {
            assert_abs_diff_eq!(c.first_derivative(node, t).unwrap().norm(), chord, epsilon = 1e-9);
        }
    }
    // Uniform knots on the same points: still on the line, but the speed varies within a segment.
    let u = Curve2D::new(&pts, CurveKernel::Natural, false).unwrap();
    let d = u.first_derivative(0, 0.0).unwrap().norm() - u.first_derivative(0, 1.0).unwrap().norm();
    assert!(d.abs() > 1.0);
    let q = u.point(1, 0.5).unwrap();
    assert_abs_diff_eq!(q.y, 2.0 * q.x, epsilon = 1e-9);
}

#[test]
fn clamped_curve_starts_along_the_given_heading() {
    let pts = [Vector2::new(0.0, 0.0), Vector2::new(1000.0, 0.0), Vector2::new(1000.0, 1000.0)];
    for chord in [false, true] {
        let c = Curve2D::new(&pts, CurveKernel::Clamped { start_heading_deg: Some(90.0), end_heading_deg: Some(-90.0) }, chord)
            .unwrap();
        let d0 = c.first_derivative(0, 0.0).unwrap();
        let d1 = c.first_derivative(1, 1.0).unwrap();
        assert_abs_diff_eq!(crate::geometry::heading_of(d0), 90.0, epsilon = 1e-9);
        assert_abs_diff_eq!(crate::geometry::heading_of(d1), -90.0, epsilon = 1e-9);
    }
}

#[test]
fn curve_curvature_sign_matches_heading_change() {
    // Points on a circle of radius 500 mm visited counter-clockwise on screen (y down: angle φ at
    // (cos φ, −sin φ)); the heading grows, so the curvature is +1/500 in the middle.
    let pts: Vec<Vector2<f64>> = (0..=12).map(|i| 500.0 * crate::geometry::forward(i as f64 * 15.0)).collect();
    let c = Curve2D::new(&pts, CurveKernel::Natural, true).unwrap();
    let k = c.at(6.5).curvature_per_mm();
    assert_abs_diff_eq!(k, 1.0 / 500.0, epsilon = 1e-5);
}

fn values_strategy() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-1000.0f64..1000.0, 2..30)
}

proptest! {
    #[test]
    fn every_kernel_interpolates_the_nodes(values in values_strategy()) {
        for kernel in [Kernel::Natural, CLAMPED, Kernel::CatmullRom] {
            let s = spline(kernel, &values);
            for (i, v) in values.iter().enumerate() {
                let got = if i + 1 < values.len() { s.value(i, 0.0).unwrap() } else { s.value(i - 1, 1.0).unwrap() };
                prop_assert!((got - v).abs() < 1e-9 * (1.0 + v.abs()), "{kernel:?} node {i}: {got} vs {v}");
            }
        }
    }

    #[test]
    fn c2_kernels_are_c1_and_c2_at_interior_nodes(values in values_strategy()) {
        for kernel in [Kernel::Natural, CLAMPED] {
            let s = spline(kernel, &values);
            for i in 1..values.len() - 1 {
                let tol = 1e-8 * (1.0 + values.iter().fold(0.0f64, |m, v| m.max(v.abs())));
                let (l1, r1) = (s.first_derivative(i - 1, 1.0).unwrap(), s.first_derivative(i, 0.0).unwrap());
                let (l2, r2) = (s.second_derivative(i - 1, 1.0).unwrap(), s.second_derivative(i, 0.0).unwrap());
                prop_assert!((l1 - r1).abs() < tol, "{kernel:?} S' jumps at {i}: {l1} vs {r1}");
                prop_assert!((l2 - r2).abs() < tol, "{kernel:?} S'' jumps at {i}: {l2} vs {r2}");
            }
        }
    }

    #[test]
    fn catmull_rom_is_c1_in_its_own_parameter(values in values_strategy()) {
        // C¹ in the centripetal parameter u: dS/dt / h must agree on both sides of a node.
        let s = spline(Kernel::CatmullRom, &values);
        for i in 1..values.len() - 1 {
            let (h0, h1) = ((values[i] - values[i - 1]).abs().sqrt(), (values[i + 1] - values[i]).abs().sqrt());
            if h0 > 1e-3 && h1 > 1e-3 {
                let l = s.first_derivative(i - 1, 1.0).unwrap() / h0;
                let r = s.first_derivative(i, 0.0).unwrap() / h1;
                prop_assert!((l - r).abs() < 1e-7 * (1.0 + l.abs()), "node {i}: {l} vs {r}");
            }
        }
    }

    #[test]
    fn curves_interpolate_their_points(
        raw in prop::collection::vec((-5000.0f64..5000.0, -5000.0f64..5000.0), 2..20), chord in any::<bool>()
    ) {
        let pts: Vec<Vector2<f64>> = raw.iter().map(|&(x, y)| Vector2::new(x, y)).collect();
        for kernel in [CurveKernel::Natural, CurveKernel::CatmullRom, CurveKernel::from_name("clamped").unwrap()] {
            match Curve2D::new(&pts, kernel, chord) {
                Ok(c) => {
                    for (i, p) in pts.iter().enumerate() {
                        let q = if i + 1 < pts.len() { c.point(i, 0.0).unwrap() } else { c.point(i - 1, 1.0).unwrap() };
                        prop_assert!((q - p).norm() < 1e-6, "{kernel:?} point {i}");
                    }
                }
                Err(SplineError::DuplicatePoint { .. }) => {}
                Err(e) => prop_assert!(false, "unexpected {e}"),
            }
        }
    }
}
