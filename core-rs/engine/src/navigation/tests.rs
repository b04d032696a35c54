use super::*;
use crate::geometry::{forward, heading_of, left_of, normalize_deg};
use approx::assert_abs_diff_eq;
use nalgebra::Vector2;
use proptest::prelude::*;

fn v(x: f64, y: f64) -> Vector2<f64> {
    Vector2::new(x, y)
}

fn settings(speed: f64, interval_ms: f64) -> NavigationSettings {
    NavigationSettings { target_speed_mm_s: speed, interval_ms, ..NavigationSettings::default() }
}

/// Independent truth: drive the planned speeds with exact differential-drive kinematics (constant
/// wheel speeds over each tick give an arc) and return the poses after each tick.
fn drive(ws: &WheelSplines, b: f64) -> Vec<(Vector2<f64>, f64)> {
    let first = ws.nodes()[0];
    let (mut p, mut h_rad) = (first.center, first.heading_deg.to_radians());
    let mut out = vec![(p, h_rad.to_degrees())];
    for step in ws.steps() {
        let dt = step.interval_ms / 1000.0;
        let (l, r) = (step.speeds.left_mm_s, step.speeds.right_mm_s);
        let (vel, omega) = (0.5 * (l + r), (r - l) / (2.0 * b)); // omega counter-clockwise on screen
        let h1 = h_rad + omega * dt;
        if omega.abs() < 1e-12 {
            p += vel * dt * forward(h_rad.to_degrees());
        } else {
            // ∫ v·(cos θ, −sin θ) dt with θ = θ0 + ω t (y down).
            p += (vel / omega) * v(h1.sin() - h_rad.sin(), h1.cos() - h_rad.cos());
        }
        h_rad = h1;
        out.push((p, h_rad.to_degrees()));
    }
    out
}

#[test]
fn straight_path_gives_equal_speeds_at_the_target() {
    // Unevenly spaced way points on a line: arc-length nodes make every full tick the same.
    // (Uniform knots need evenly spaced points for that: through uneven ones their x(u) runs back
    // and forth along the line — the report's reason to prefer non-uniform splines.)
    let uneven = [v(0.0, 0.0), v(150.0, 0.0), v(1000.0, 0.0), v(1234.0, 0.0)];
    let even = [v(0.0, 0.0), v(411.0, 0.0), v(822.0, 0.0), v(1234.0, 0.0)];
    for kernel in [NavKernel::Natural, NavKernel::Clamped, NavKernel::CatmullRom] {
        for (chord_length, pts) in [(true, uneven), (false, even)] {
            let st = NavigationSettings { kernel, chord_length, ..settings(200.0, 100.0) };
            let ws = WheelSplines::build(&pts, st).unwrap();
            assert_abs_diff_eq!(ws.path_length_mm(), 1234.0, epsilon = 1e-6);
            // 20 mm per tick: 61 full ticks and one of 14 mm.
            assert_eq!(ws.tick_count(), 62);
            for (i, s) in ws.speeds().iter().enumerate() {
                let want = if i == 61 { 140.0 } else { 200.0 };
                assert_abs_diff_eq!(s.left_mm_s, want, epsilon = 1e-6);
                assert_abs_diff_eq!(s.right_mm_s, want, epsilon = 1e-6);
            }
            // Wheels sit b to either side: left of heading 0 is −y in our frame.
            let n = ws.nodes()[10];
            assert_abs_diff_eq!(n.left, v(200.0, -129.0), epsilon = 1e-6);
            assert_abs_diff_eq!(n.right, v(200.0, 129.0), epsilon = 1e-6);
        }
    }
}

/// Way points on a circle of radius `r` around the origin, `dir` = +1 counter-clockwise on screen.
fn circle(r: f64, dir: f64, quarter_turns: usize) -> Vec<Vector2<f64>> {
    (0..=quarter_turns * 6).map(|i| r * forward(dir * i as f64 * 15.0)).collect()
}

#[test]
fn circular_path_gives_the_differential_ratio() {
    let (r, b) = (1000.0, 129.0);
    for dir in [1.0, -1.0] {
        let ws = WheelSplines::build(&circle(r, dir, 3), settings(200.0, 100.0)).unwrap();
        let speeds = ws.speeds();
        // Away from the natural ends, every tick is on the arc.
        let mid = &speeds[speeds.len() / 4..3 * speeds.len() / 4];
        for s in mid {
            let (inner, outer) = if dir > 0.0 { (s.left_mm_s, s.right_mm_s) } else { (s.right_mm_s, s.left_mm_s) };
            assert!((inner / outer - (r - b) / (r + b)).abs() < 2e-3, "{inner} / {outer}");
            assert_abs_diff_eq!(0.5 * (inner + outer), 200.0, epsilon = 1e-6);
        }
        // Counter-clockwise on screen turns left: the left wheel, left_of(heading), is inside.
        let n = ws.nodes()[ws.nodes().len() / 2];
        let inner_wheel = if dir > 0.0 { n.left } else { n.right };
        assert!((inner_wheel.norm() - (r - b)).abs() < 1.0, "{}", inner_wheel.norm());
        assert_abs_diff_eq!(n.left, n.center + b * left_of(n.heading_deg), epsilon = 1e-9);
    }
}

#[test]
fn driving_the_plan_follows_the_curve_and_ends_at_the_last_point() {
    let pts = [v(0.0, 0.0), v(1000.0, 300.0), v(1500.0, -400.0), v(2500.0, 0.0), v(2600.0, 900.0)];
    for kernel in [NavKernel::Natural, NavKernel::CatmullRom] {
        let st = NavigationSettings { kernel, ..settings(300.0, 50.0) };
        let ws = WheelSplines::build(&pts, st).unwrap();
        let poses = drive(&ws, st.wheel_offset_mm);
        for ((p, h), node) in poses.iter().zip(ws.nodes()) {
            assert!((p - node.center).norm() < 5.0, "{kernel:?}: off the curve by {}", (p - node.center).norm());
            assert!(normalize_deg(h - node.heading_deg).abs() < 1e-6);
        }
        let (end, _) = poses.last().unwrap();
        assert!((end - pts[4]).norm() < 5.0, "ends at {end}");
    }
}

#[test]
fn hairpin_stays_within_the_wheel_limit() {
    // A U-turn of 100 mm diameter, tighter than the wheel offset: the inner wheel must reverse.
    let pts = [v(0.0, 0.0), v(800.0, 0.0), v(850.0, 50.0), v(800.0, 100.0), v(0.0, 100.0)];
    for kernel in [NavKernel::Natural, NavKernel::Clamped, NavKernel::CatmullRom] {
        for speed in [200.0, 500.0] {
            let st = NavigationSettings { kernel, ..settings(speed, 100.0) };
            let ws = WheelSplines::build(&pts, st).unwrap();
            let speeds = ws.speeds();
            for s in &speeds {
                assert!(s.left_mm_s.is_finite() && s.right_mm_s.is_finite());
                assert!(s.left_mm_s.abs() <= 500.0 + 1e-9 && s.right_mm_s.abs() <= 500.0 + 1e-9, "{kernel:?} {s:?}");
            }
            assert!(ws.max_wheel_speed_mm_s() <= 500.0 + 1e-9);
            assert!(speeds.iter().any(|s| s.left_mm_s < 0.0 || s.right_mm_s < 0.0), "{kernel:?}: no reversal");
            // It still gets there, facing back the way it came.
            let poses = drive(&ws, st.wheel_offset_mm);
            let (end, h) = poses.last().unwrap();
            assert!((end - v(0.0, 100.0)).norm() < 10.0, "{kernel:?} ends at {end}");
            let last = ws.nodes().last().unwrap();
            assert!(normalize_deg(h - last.heading_deg).abs() < 1e-6, "{kernel:?} ends facing {h}");
            assert!(normalize_deg(h - 180.0).abs() < 30.0, "{kernel:?} ends facing {h}");
            for ((p, _), node) in poses.iter().zip(ws.nodes()) {
                assert!((p - node.center).norm() < 10.0, "{kernel:?}: off the curve by {}", (p - node.center).norm());
            }
        }
    }
}

#[test]
fn a_cusp_is_turned_on_the_spot() {
    // Straight out and straight back: the curve reverses, which no forward arc can follow.
    let pts = [v(0.0, 0.0), v(500.0, 0.0), v(0.0, 0.0001)];
    let ws = WheelSplines::build(&pts, NavigationSettings { kernel: NavKernel::CatmullRom, ..settings(200.0, 100.0) });
    let ws = ws.unwrap();
    for s in ws.speeds() {
        assert!(s.left_mm_s.abs() <= 500.0 + 1e-9 && s.right_mm_s.abs() <= 500.0 + 1e-9, "{s:?}");
    }
    assert!(ws.speeds().iter().any(|s| (s.left_mm_s + s.right_mm_s).abs() < 1e-6 && s.left_mm_s.abs() > 100.0));
}

#[test]
fn tight_corner_slows_the_centre_not_the_limit() {
    let pts = [v(0.0, 0.0), v(1000.0, 0.0), v(1000.0, 1000.0)];
    let st = settings(500.0, 100.0);
    let ws = WheelSplines::build(&pts, st).unwrap();
    let centre: Vec<f64> = ws.speeds().iter().map(|s| 0.5 * (s.left_mm_s + s.right_mm_s)).collect();
    assert!(centre.iter().any(|c| *c < 450.0), "the corner should slow the centre");
    assert!(ws.max_wheel_speed_mm_s() <= 500.0 + 1e-9);
}

#[test]
fn wheel_speed_ticks_finished_and_offset() {
    let pts = [v(0.0, 0.0), v(100.0, 0.0)];
    let mut ws = WheelSplines::build(&pts, settings(200.0, 100.0)).unwrap();
    assert_eq!(ws.tick_count(), 5);
    for tick in 0..5 {
        match ws.wheel_speed(tick, 100.0) {
            WheelSpeedStep::Speeds(s) => assert_abs_diff_eq!(s.left_mm_s, 200.0, epsilon = 1e-9),
            WheelSpeedStep::Finished => panic!("finished early at {tick}"),
        }
    }
    assert_eq!(ws.wheel_speed(5, 100.0), WheelSpeedStep::Finished);
    assert_eq!(ws.wheel_speed(u32::MAX, 100.0), WheelSpeedStep::Finished);
    // Fixed interval: another interval is refused, as in the report.
    assert_eq!(ws.wheel_speed(0, 150.0), WheelSpeedStep::Finished);
    assert_eq!(ws.wheel_speed(0, f64::NAN), WheelSpeedStep::Finished);
    assert_eq!(ws.wheel_speed(0, -5.0), WheelSpeedStep::Finished);
    ws.set_tick_offset(4);
    assert!(matches!(ws.wheel_speed(0, 100.0), WheelSpeedStep::Speeds(_)));
    assert_eq!(ws.wheel_speed(1, 100.0), WheelSpeedStep::Finished);
}

#[test]
fn dynamic_interval_replans_past_the_flexibility() {
    let pts = [v(0.0, 0.0), v(1000.0, 0.0)];
    let st = NavigationSettings { dynamic_interval: true, interval_flexibility_ms: 20.0, ..settings(200.0, 100.0) };
    let mut ws = WheelSplines::build(&pts, st).unwrap();
    assert_eq!(ws.tick_count(), 50);
    // Within the flexibility: same plan.
    assert!(matches!(ws.wheel_speed(0, 115.0), WheelSpeedStep::Speeds(_)));
    assert_eq!(ws.rebuild_count(), 0);
    // Past it: the rest is re-planned at 40 mm per tick, still at 200 mm/s.
    match ws.wheel_speed(10, 200.0) {
        WheelSpeedStep::Speeds(s) => assert_abs_diff_eq!(s.right_mm_s, 200.0, epsilon = 1e-9),
        WheelSpeedStep::Finished => panic!(),
    }
    assert_eq!(ws.rebuild_count(), 1);
    // 10 ticks of 20 mm, then 800 mm in ticks of 40 mm.
    assert_eq!(ws.tick_count(), 30);
    assert_abs_diff_eq!(ws.nodes()[11].s_mm, 240.0, epsilon = 1e-6);
    assert_abs_diff_eq!(ws.nodes().last().unwrap().s_mm, 1000.0, epsilon = 1e-6);
}

#[test]
fn alignment_angle_is_the_turn_onto_the_curve() {
    // The path leaves upwards on screen (−y): heading 90°.
    let ws = WheelSplines::build(&[v(0.0, 0.0), v(0.0, -1000.0)], settings(200.0, 100.0)).unwrap();
    assert_abs_diff_eq!(ws.start_heading_deg(), 90.0, epsilon = 1e-9);
    assert_abs_diff_eq!(ws.alignment_angle_deg(0.0), 90.0, epsilon = 1e-9);
    assert_abs_diff_eq!(ws.alignment_angle_deg(-170.0), -100.0, epsilon = 1e-9);
    // Resuming at a later node aligns with the curve there: a counter-clockwise quarter circle
    // starts facing 90° and ends facing 180°.
    let mut ws = WheelSplines::build(&circle(1000.0, 1.0, 1), settings(200.0, 100.0)).unwrap();
    let last = ws.tick_count() as u32;
    ws.set_tick_offset(last);
    let end = ws.nodes().last().unwrap().heading_deg;
    assert!((end - 180.0).abs() < 5.0, "{end}");
    assert_abs_diff_eq!(ws.alignment_angle_deg(end), 0.0, epsilon = 1e-9);
}

#[test]
fn automatic_start_points_start_at_the_robot_along_its_heading() {
    let pose = crate::geometry::Pose { x_mm: 100.0, y_mm: 100.0, heading_deg: 90.0 };
    let pts = [v(1100.0, 100.0), v(2000.0, 500.0)];
    let st = NavigationSettings { auto_start_points: true, start_pose: Some(pose), kernel: NavKernel::Clamped, ..settings(200.0, 100.0) };
    let ws = WheelSplines::build(&pts, st).unwrap();
    assert_eq!(ws.navigation_points().len(), 4);
    assert_abs_diff_eq!(ws.nodes()[0].center, v(100.0, 100.0), epsilon = 1e-9);
    assert_abs_diff_eq!(ws.start_heading_deg(), 90.0, epsilon = 1e-6);
    assert_abs_diff_eq!(ws.alignment_angle_deg(90.0), 0.0, epsilon = 1e-6);
    // A way point at the robot's own position is not repeated.
    let st2 = NavigationSettings { kernel: NavKernel::Natural, ..st };
    let ws = WheelSplines::build(&[v(100.2, 100.0), v(1100.0, 100.0)], st2).unwrap();
    assert_eq!(ws.navigation_points().len(), 3);
    let lead = ws.navigation_points()[1] - ws.navigation_points()[0];
    assert_abs_diff_eq!(heading_of(lead), 90.0, epsilon = 1e-9);
    // Without a start pose the option cannot work.
    let st3 = NavigationSettings { start_pose: None, ..st };
    assert_eq!(WheelSplines::build(&pts, st3).unwrap_err(), NavError::MissingStartPose);
}

#[test]
fn rebuilding_from_the_real_pose_keeps_the_remaining_way_points() {
    let pts = [v(0.0, 0.0), v(1000.0, 0.0), v(2000.0, 500.0), v(3000.0, 500.0)];
    let mut ws = WheelSplines::build(&pts, settings(200.0, 100.0)).unwrap();
    // At tick 60 (1200 mm along) the tracker says the robot is 30 mm off to its left, 5° off.
    let node = ws.nodes()[60];
    let off = node.center + 30.0 * left_of(node.heading_deg);
    let pose = crate::geometry::Pose { x_mm: off.x, y_mm: off.y, heading_deg: node.heading_deg + 5.0 };
    let again = ws.rebuilt_from_pose(pose, 60).unwrap();
    let np = again.navigation_points();
    assert_abs_diff_eq!(np[0], off, epsilon = 1e-9);
    assert_eq!(&np[2..], &pts[2..], "way points not yet passed are kept");
    assert!(again.alignment_angle_deg(pose.heading_deg).abs() < 10.0);
    // Past the last way point nothing is left to drive.
    let end = ws.nodes().last().unwrap().center;
    let at_end = crate::geometry::Pose { x_mm: end.x, y_mm: end.y, heading_deg: 0.0 };
    assert!(ws.rebuilt_from_pose(at_end, ws.tick_count() as u32).is_err());
}

#[test]
fn error_cases_are_errors() {
    let ok = settings(200.0, 100.0);
    assert_eq!(WheelSplines::build(&[], ok).unwrap_err(), NavError::TooFewPoints { count: 0 });
    assert_eq!(WheelSplines::build(&[v(1.0, 2.0)], ok).unwrap_err(), NavError::TooFewPoints { count: 1 });
    assert!(matches!(
        WheelSplines::build(&[v(0.0, 0.0), v(f64::NAN, 1.0)], ok),
        Err(NavError::Spline(crate::spline::SplineError::NonFinite { index: 1, .. }))
    ));
    assert!(matches!(
        WheelSplines::build(&[v(0.0, 0.0), v(0.0, f64::INFINITY)], ok),
        Err(NavError::Spline(crate::spline::SplineError::NonFinite { .. }))
    ));
    assert!(matches!(
        WheelSplines::build(&[v(0.0, 0.0), v(10.0, 0.0), v(10.0, 0.0)], ok),
        Err(NavError::Spline(crate::spline::SplineError::DuplicatePoint { index: 2, .. }))
    ));
    for bad in [
        settings(0.0, 100.0),
        settings(501.0, 100.0),
        settings(f64::NAN, 100.0),
        settings(200.0, 0.0),
        settings(200.0, f64::INFINITY),
        NavigationSettings { wheel_offset_mm: -1.0, ..ok },
        NavigationSettings { max_wheel_speed_mm_s: 900.0, ..ok },
        NavigationSettings { interval_flexibility_ms: -1.0, ..ok },
    ] {
        let e = WheelSplines::build(&[v(0.0, 0.0), v(10.0, 0.0)], bad).unwrap_err();
        assert!(matches!(e, NavError::BadSetting { .. }), "{e}");
    }
    let msg = WheelSplines::build(&[v(0.0, 0.0), v(10.0, 0.0)], settings(600.0, 100.0)).unwrap_err().to_string();
    assert!(msg.contains("target_speed_mm_s") && msg.contains("600") && msg.contains("(0, 500]"), "{msg}");
    // A path of 10 km at 1 mm/s and 1 ms would be 10 billion ticks.
    assert!(matches!(
        WheelSplines::build(&[v(0.0, 0.0), v(1e7, 0.0)], settings(1.0, 1.0)),
        Err(NavError::TooManyTicks { .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
    #[test]
    fn any_way_points_give_finite_speeds_within_the_limit(
        raw in prop::collection::vec((-3000.0f64..3000.0, -3000.0f64..3000.0), 2..8),
        speed in 20.0f64..500.0, interval in 20.0f64..300.0, kernel in 0usize..3,
    ) {
        let pts: Vec<Vector2<f64>> = raw.iter().map(|&(x, y)| v(x, y)).collect();
        let kernel = [NavKernel::Natural, NavKernel::Clamped, NavKernel::CatmullRom][kernel];
        let st = NavigationSettings { kernel, ..settings(speed, interval) };
        match WheelSplines::build(&pts, st) {
            Ok(ws) => {
                for s in ws.speeds() {
                    prop_assert!(s.left_mm_s.is_finite() && s.right_mm_s.is_finite());
                    prop_assert!(s.left_mm_s.abs() <= 500.0 + 1e-9 && s.right_mm_s.abs() <= 500.0 + 1e-9);
                }
                prop_assert_eq!(ws.nodes().len(), ws.tick_count() + 1);
                prop_assert!((ws.nodes().last().unwrap().s_mm - ws.path_length_mm()).abs() < 1e-6);
            }
            Err(NavError::Spline(crate::spline::SplineError::DuplicatePoint { .. })) => {}
            Err(e) => prop_assert!(false, "unexpected error {}", e),
        }
    }

    /// A lazy plan answers every tick as the eager one does, bit for bit, and its nodes are the eager
    /// ones whatever look-ahead (`plan_past_arc`, `plan_through_node`) is asked of it in between.
    #[test]
    fn a_lazy_plan_is_the_eager_plan_tick_by_tick(
        raw in prop::collection::vec((-3000.0f64..3000.0, -3000.0f64..3000.0), 2..8),
        speed in 20.0f64..500.0, kernel in 0usize..3, ahead_mm in 0.0f64..800.0, every in 1usize..9,
        heading in -180.0f64..180.0,
    ) {
        let pts: Vec<Vector2<f64>> = raw.iter().map(|&(x, y)| v(x, y)).collect();
        let kernel = [NavKernel::Natural, NavKernel::Clamped, NavKernel::CatmullRom][kernel];
        let start = crate::geometry::Pose { x_mm: 10.0, y_mm: -20.0, heading_deg: heading };
        let st = NavigationSettings { kernel, auto_start_points: true, start_pose: Some(start), ..settings(speed, 100.0) };
        let (Ok(eager), Ok(mut lazy)) = (WheelSplines::build(&pts, st), WheelSplines::build_lazy(&pts, st)) else {
            return Ok(());
        };
        prop_assert!(eager.fully_planned());
        prop_assert_eq!(lazy.alignment_angle_deg(33.0).to_bits(), eager.alignment_angle_deg(33.0).to_bits());
        let mut tick = 0u32;
        loop {
            let got = lazy.wheel_speed(tick, 100.0);
            prop_assert!(tick == 0 || !lazy.fully_planned() || lazy.tick_count() == eager.tick_count());
            match (got, eager.steps().get(tick as usize)) {
                (WheelSpeedStep::Speeds(w), Some(step)) => {
                    prop_assert_eq!(w.left_mm_s.to_bits(), step.speeds.left_mm_s.to_bits());
                    prop_assert_eq!(w.right_mm_s.to_bits(), step.speeds.right_mm_s.to_bits());
                }
                (WheelSpeedStep::Finished, None) => break,
                (g, e) => prop_assert!(false, "tick {}: lazy {:?}, eager {:?}", tick, g, e),
            }
            if tick as usize % every == 0 {
                prop_assert!(lazy.plan_past_arc(tick as usize, ahead_mm).is_ok());
            }
            // Whatever is planned so far is the eager plan's beginning.
            let n = lazy.nodes().len();
            prop_assert!(n <= eager.nodes().len());
            prop_assert_eq!(lazy.nodes(), &eager.nodes()[..n]);
            prop_assert_eq!(lazy.steps(), &eager.steps()[..n - 1]);
            tick += 1;
        }
        prop_assert!(lazy.fully_planned());
        prop_assert_eq!(lazy.nodes(), eager.nodes());
    }
}
