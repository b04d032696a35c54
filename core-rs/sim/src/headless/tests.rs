//! End-to-end runs: Core ↔ emulated Create through the OI bytes, on the generated test room
//! (4 m × 3 m, box at x 2800…3200, y 800…1200 mm) and on a bundled floor plan.

use super::*;
use crate::fixture::ClosedLoop;
use emss_engine::geometry::normalize_deg;
use emss_emulator::physical::{test_room_png, PhysicalMap};
use emss_oi::Model;

fn room() -> PhysicalMap {
    PhysicalMap::test_room()
}

fn pose(x_mm: f64, y_mm: f64, heading_deg: f64) -> Pose {
    Pose { x_mm, y_mm, heading_deg }
}

fn kv(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect()
}

fn run_quiet(map: PhysicalMap, opts: &RunOptions) -> RunResult {
    match run_on_map(map, opts, &mut |_| {}) {
        Ok(r) => r,
        Err(e) => panic!("run failed: {e}"),
    }
}

fn dist(a: Pose, b: Pose) -> f64 {
    ((a.x_mm - b.x_mm).powi(2) + (a.y_mm - b.y_mm).powi(2)).sqrt()
}

#[test]
fn square_and_rotate360_end_at_the_start_noise_off() {
    let start = pose(800.0, 1800.0, 0.0);
    for (model, pattern) in Model::ALL.into_iter().flat_map(|m| ["square", "rotate360"].map(|p| (m, p))) {
        let mut o = RunOptions::new("test-move", start);
        o.params = kv(&[("pattern", pattern), ("size_mm", "1000"), ("speed_mm_s", "200")]);
        o.max_sim_s = 120.0;
        o.model = model;
        let r = run_quiet(room(), &o);
        assert!(r.finished, "{model} {pattern}: {:?}", r.state);
        let d = dist(r.final_pose, start);
        let h = normalize_deg(r.final_pose.heading_deg - start.heading_deg).abs();
        assert!(d < 20.0 && h < 2.0, "{model} {pattern}: ended {d:.1} mm and {h:.2}° from the start");
        assert_eq!(r.collisions, 0, "{model}");
    }
}

#[test]
fn straight_path_reaches_its_target_noise_off() {
    for model in Model::ALL {
        for (x, y, h0) in [(3500.0, 2500.0, 0.0), (700.0, 600.0, 90.0)] {
            let mut o = RunOptions::new("straight-path", pose(1500.0, 1800.0, h0));
            o.params = kv(&[("x_mm", &x.to_string()), ("y_mm", &y.to_string())]);
            o.max_sim_s = 60.0;
            o.model = model;
            let r = run_quiet(room(), &o);
            assert!(r.finished, "{model}: {:?}", r.state);
            let d = dist(r.final_pose, pose(x, y, 0.0));
            assert!(d < 20.0, "{model}: target ({x}, {y}) missed by {d:.1} mm");
        }
    }
}

fn five_points() -> Vec<Vector2<f64>> {
    [(1200.0, 2300.0), (1800.0, 2000.0), (2400.0, 2200.0), (2700.0, 1800.0), (2400.0, 1500.0)]
        .iter()
        .map(|&(x, y)| Vector2::new(x, y))
        .collect()
}

#[test]
fn spline_navigation_passes_five_points_noise_off_and_on() {
    // A 2.9 m curve. With noise on the emulator under-reports each wheel by its table 7-1 factor,
    // which grows with speed, so uncorrected turns are under-reported and the tracked pose drifts
    // (about 210 mm off at 200 mm/s). The tracker's table 7-1 calibration undoes that; the jitter left
    // keeps every point within 11 mm at 200 mm/s and 25 mm at 300 mm/s (measured, seed 7).
    // On the Create 2 the tracker integrates the encoder counts (43/44), which carry the jitter but
    // not table 7-1, so no calibration is applied; it must reach the same 50 mm, and end within 50 mm
    // of the last point (issue 15).
    let cases = [(false, "200", 50.0), (true, "100", 50.0), (true, "200", 50.0), (true, "300", 50.0)];
    for (model, (noise, speed, limit_mm)) in Model::ALL.into_iter().flat_map(|m| cases.map(|c| (m, c))) {
        let mut o = RunOptions::new("spline-navigation", pose(600.0, 2200.0, 0.0));
        o.nav = five_points();
        o.params = kv(&[("speed_mm_s", speed)]);
        o.noise = noise;
        o.seed = 7;
        o.max_sim_s = 120.0;
        o.model = model;
        let r = run_quiet(room(), &o);
        assert!(r.finished, "{model} noise {noise}: {:?}", r.state);
        for (i, d) in r.nav_min_distance_mm.iter().enumerate() {
            assert!(*d < limit_mm, "{model} noise {noise} {speed} mm/s: point {i} passed at {d:.1} mm (limit {limit_mm})");
        }
        let last = o.nav[o.nav.len() - 1];
        let end = dist(r.final_pose, pose(last.x, last.y, 0.0));
        eprintln!("{model} noise {noise} {speed} mm/s: points passed at {:?} mm, ended {end:.1} mm from the last", r.nav_min_distance_mm.iter().map(|d| d.round()).collect::<Vec<_>>());
        assert!(end < 50.0, "{model} noise {noise} {speed} mm/s: ended {end:.1} mm from the last point");
        assert!(r.max_command_mm_s <= 500.0, "commanded {}", r.max_command_mm_s);
        assert!(r.figures["max_command_mm_s"].as_f64().unwrap_or(999.0) <= 500.0);
        assert_eq!(r.collisions, 0, "{model} noise {noise}");
    }
}

#[test]
fn spline_navigation_replans_around_the_box() {
    // The straight line from (600, 1000) to (3700, 1000) runs through the box (y 800…1200). The
    // Create sees it 800 mm ahead with its range finder and curves round. The Create 2 sees it only
    // with its light bumper (150 mm reach): too close to curve away, so it turns on the spot toward
    // the detour first and then goes round. Both reach the end point without touching the box.
    for model in Model::ALL {
        let mut o = RunOptions::new("spline-navigation", pose(600.0, 1000.0, 0.0));
        o.nav = vec![Vector2::new(2000.0, 1000.0), Vector2::new(3700.0, 1000.0)];
        o.max_sim_s = 120.0;
        o.model = model;
        let r = run_quiet(room(), &o);
        eprintln!("{model}: {:?} {}", r.state, r.figures);
        assert!(r.figures["replans"].as_u64().unwrap_or(0) >= 1, "{model}: {}", r.figures);
        assert_eq!(r.collisions, 0, "{model}: {}", r.figures);
        assert!(r.finished, "{model}: {:?}", r.state);
        assert!(r.nav_min_distance_mm[1] < 150.0, "{model}: end point missed by {}", r.nav_min_distance_mm[1]);
    }
}

#[test]
fn discovery_ten_minutes_in_a_bundled_map_never_overlaps_a_wall() {
    let png = include_bytes!("../../../../public/maps/turtlebot3_world.png");
    let mut o = RunOptions::new("discovery", pose(2425.0, 2375.0, 0.0));
    o.params = kv(&[("max_s", "600")]);
    o.max_sim_s = 610.0;
    o.noise = true;
    o.seed = 3;
    let r = match run(png, 50.0, &o, &mut |_| {}) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert!(r.finished, "{:?} {}", r.state, r.figures);
    assert!(r.sim_s >= 600.0);
    assert_eq!(r.overlap_steps, 0);
    assert!(r.path_mm > 20_000.0, "only {} mm driven: {}", r.path_mm, r.figures);
}

#[test]
fn weighted_reaches_its_points() {
    for model in Model::ALL {
        let mut o = RunOptions::new("weighted", pose(600.0, 2400.0, 0.0));
        o.nav = vec![Vector2::new(1800.0, 2400.0), Vector2::new(2400.0, 1800.0)];
        o.max_sim_s = 60.0;
        o.model = model;
        let r = run_quiet(room(), &o);
        assert!(r.finished, "{model}: {:?}", r.state);
        assert!(r.nav_min_distance_mm.iter().all(|d| *d < 200.0), "{model}: {:?}", r.nav_min_distance_mm);
        assert_eq!(r.figures["weights"].as_array().map(|a| a.len()), Some(7));
    }
}

#[test]
fn trace_has_a_row_per_step_and_bad_input_is_refused() {
    let png = test_room_png().unwrap_or_default();
    let mut o = RunOptions::new("test-move", pose(800.0, 1800.0, 0.0));
    o.params = kv(&[("pattern", "straight"), ("size_mm", "500")]);
    let mut rows = Vec::new();
    let r = run(&png, 20.0, &o, &mut |row| rows.push(row.to_csv())).unwrap();
    assert!(r.finished);
    assert!(rows.len() as f64 >= r.sim_s * 1000.0 / STEP_MS - 10.0);
    assert_eq!(rows[0].split(',').count(), TRACE_HEADER.split(',').count());
    // Start inside the wall, unknown task, unknown parameter.
    let bad_start = RunOptions::new("discovery", pose(10.0, 10.0, 0.0));
    assert!(matches!(run(&png, 20.0, &bad_start, &mut |_| {}), Err(HeadlessError::Start(_))));
    let bad_task = RunOptions::new("fly", pose(800.0, 1800.0, 0.0));
    assert!(matches!(run(&png, 20.0, &bad_task, &mut |_| {}), Err(HeadlessError::Task(_))));
    let mut bad_param = RunOptions::new("discovery", pose(800.0, 1800.0, 0.0));
    bad_param.params = kv(&[("speed", "1")]);
    assert!(matches!(run(&png, 20.0, &bad_param, &mut |_| {}), Err(HeadlessError::Task(_))));
    assert!(parse_start("1,2").is_err());
    assert_eq!(parse_start("1, 2, -90").unwrap(), pose(1.0, 2.0, -90.0));
}

/// The Task Manager inside the Core, against the emulator: the user's emergency stop interrupts
/// the running task and the robot stops within a tick; a failing task is marked Failed, the robot
/// stops and the next task does not start by itself.
#[test]
fn core_emergency_stop_and_failing_task_stop_the_robot() {
    use emss_engine::tasks::{Interruption, Task, TaskContext, TaskStep};
    struct FailsAfter(u32);
    impl Task for FailsAfter {
        fn name(&self) -> &str {
            "fails-after"
        }
        fn tick(&mut self, _: &TaskContext) -> Result<TaskStep, TaskError> {
            if self.0 == 0 {
                return Err(TaskError::Failed("sensor check failed".into()));
            }
            self.0 -= 1;
            Ok(TaskStep::Drive(emss_engine::kinematics::WheelSpeeds { left_mm_s: 200.0, right_mm_s: 200.0 }))
        }
        fn progress(&self) -> f64 {
            0.0
        }
        fn figures(&self) -> serde_json::Value {
            serde_json::Value::Null
        }
    }
    let start = pose(800.0, 1800.0, 0.0);
    let cfg = emss_engine::config::Config::new();
    for case in ["emergency", "failure"] {
        let mut lp = ClosedLoop::at(start).build().unwrap();
        lp.connect();
        let first: Box<dyn Task> = if case == "emergency" {
            registry::build("straight-path", &kv(&[("x_mm", "3500"), ("y_mm", "1800")]), &[], &cfg).unwrap()
        } else {
            Box::new(FailsAfter(100))
        };
        let a = lp.core.tasks_mut().push(first);
        let b = lp.core.tasks_mut().push(registry::build("test-move", &kv(&[("pattern", "rotate90")]), &[], &cfg).unwrap());
        lp.core.tasks_mut().start();
        lp.run_ms(80.0 * STEP_MS, |_| {});
        let moving_at = lp.true_pose();
        assert!(moving_at.x_mm > start.x_mm + 100.0, "{case}: robot did not drive");
        if case == "emergency" {
            let bytes = lp.core.emergency_stop();
            lp.emu.write(&bytes);
        }
        lp.run_ms(40.0 * STEP_MS, |_| {});
        let stopped_at = lp.true_pose();
        lp.run_ms(60.0 * STEP_MS, |_| {});
        let later = lp.true_pose();
        assert!(dist(stopped_at, later) < 0.5, "{case}: robot still moving after the stop");
        let core = &lp.core;
        match (case, core.tasks().state(a)) {
            ("emergency", Some(TaskState::Interrupted(r))) => assert_eq!(*r, Interruption::EmergencyStop),
            ("failure", Some(TaskState::Failed(r))) => assert!(r.contains("sensor check failed"), "{r}"),
            (_, other) => panic!("{case}: first task in state {other:?}"),
        }
        assert_eq!(core.tasks().state(b), Some(&TaskState::Waiting), "{case}: next task started by itself");
        assert!((later.heading_deg - stopped_at.heading_deg).abs() < 0.1);
    }
}

#[test]
fn spline_discovery_with_noise_on_terminates_in_the_test_room_without_overlapping_a_wall() {
    // Table 7-1's odometry noise, the calibrated tracker, three seeds, the default map-then-sweep mode.
    // Measured: swept 0.79–0.92, mapped 0.89–0.90, finished in 409–1163 s of simulated time after
    // 4–17 escapes (one confirms "explored"; the others follow stalls). Mapping alone measured swept
    // 0.56–0.67, mapped 0.88–0.91; 0.5 swept / 0.75 mapped fail a strategy that stalls against a wall
    // or finishes after its first plan.
    for seed in 1..=3 {
        let mut o = RunOptions::new("spline-discovery", pose(1000.0, 1500.0, 0.0));
        o.max_sim_s = 1800.0;
        o.noise = true;
        o.seed = seed;
        let r = run_quiet(room(), &o);
        let f = r.exploration.expect("exploration figures");
        eprintln!("seed {seed}: {:.0} s, swept {:.2} mapped {:.2}, {} — {}", r.sim_s, f.swept_coverage, f.mapped_coverage, r.stop_reason, r.figures);
        assert!(r.finished, "seed {seed}: {}", r.stop_reason);
        assert_eq!(r.overlap_steps, 0);
        assert!(r.figures["escapes"].as_u64().is_some_and(|e| e >= 1), "the 'explored' verdict is confirmed by an escape");
        assert!(f.swept_coverage > 0.5 && f.mapped_coverage > 0.75, "seed {seed}: {f:?}");
    }
}
