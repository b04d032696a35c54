//! The Core against the emulated Create, byte for byte: Core command bytes → emulator → sensor
//! stream bytes → Core. The emulator's true pose is the independent truth.

use emss_engine::brain::{Core, LogLevel};
use emss_engine::config::keys;
use emss_engine::controller::{EmssMode, StopReason};
use emss_engine::kinematics::WheelSpeeds;
use emss_engine::maps::heat::HeatChannel;
use emss_engine::geometry::Pose;
use emss_engine::tracker::TrackerKind;
use emss_engine::maps::exploration::Cell;
use emss_engine::geometry::normalize_deg;
use emss_engine::tasks::{Interruption, TaskState};
use emss_sim::fixture::{steps_in, ClosedLoop, ClosedLoopBuilder};

/// The tracker comparison feeds a second core the very same bytes (its commands are dropped), which
/// `ClosedLoop` does not model: this small loop steps the fixture and hands the second core each
/// step's bytes. Calls `each` after every step.
fn run_with_shadow(lp: &mut ClosedLoop, shadow: &mut Core, ms: f64, mut each: impl FnMut(&ClosedLoop, &Core)) {
    for _ in 0..steps_in(ms) {
        let rx = lp.step();
        shadow.on_serial_bytes(&rx);
        shadow.tick(lp.t_ms);
        each(lp, shadow);
    }
}

fn dist(a: Pose, b: Pose) -> f64 {
    ((a.x_mm - b.x_mm).powi(2) + (a.y_mm - b.y_mm).powi(2)).sqrt()
}

#[test]
fn joystick_for_one_second_moves_the_tracked_pose_about_speed_times_time() {
    let start = Pose {
        x_mm: 1000.0,
        y_mm: 1500.0,
        heading_deg: 0.0,
    };
    let mut lp = ClosedLoop::at(start).tracker(TrackerKind::Arc).build().unwrap();
    lp.connect();
    lp.run_ms(150.0, |_| {});
    // Full forward yoke: FLUIDDRIVECONTROLLER_SPEED = 300 mm/s (the setting's default).
    lp.hold_joystick(0.0, 1.0).unwrap();
    let before = lp.tracked_pose();
    lp.run_ms(1000.0, |_| {});
    lp.hold_joystick(0.0, 0.0).unwrap();
    let moved = lp.tracked_pose().x_mm - before.x_mm;
    lp.run_ms(300.0, |_| {});
    let coasted = lp.tracked_pose().x_mm - before.x_mm - moved;
    let (core, emu) = (&lp.core, &lp.emu);
    println!("joystick 1 s at 300 mm/s: tracked {moved:.1} mm, then {coasted:.1} mm after release; true x {:.1}", emu.true_pose().x_mm);
    // One frame of latency each way is 4.5 mm at 300 mm/s.
    assert!((moved - 300.0).abs() <= 12.0, "moved {moved} mm");
    assert!(
        coasted.abs() <= 12.0,
        "kept moving {coasted} mm after the joystick was released"
    );
    assert!(
        dist(core.pose(), emu.true_pose()) < 3.0,
        "tracked {:?} vs true {:?}",
        core.pose(),
        emu.true_pose()
    );
    assert!(core.pose().y_mm == 1500.0);
}

/// Raw vs Arc on curves, fed the very same stream: the position error against the emulator's true
/// pose, sampled every frame. Returns (raw mean, raw final, arc mean, arc final) in mm.
fn compare_trackers(left_mm_s: f64, right_mm_s: f64, ms: f64) -> (f64, f64, f64, f64) {
    let start = Pose {
        x_mm: 1500.0,
        y_mm: 1500.0,
        heading_deg: 0.0,
    };
    let loop_at = ClosedLoop::at(start);
    let mut lp = loop_at.clone().tracker(TrackerKind::Raw).build().unwrap();
    let mut arc = loop_at.tracker(TrackerKind::Arc).core().unwrap();
    lp.connect();
    arc.startup_bytes(); // the shadow connects too; its bytes are dropped like all it sends
    run_with_shadow(&mut lp, &mut arc, 90.0, |_, _| {});
    lp.core.set_wheel_speeds(WheelSpeeds {
        left_mm_s,
        right_mm_s,
    })
    .unwrap();
    arc.set_wheel_speeds(WheelSpeeds {
        left_mm_s,
        right_mm_s,
    })
    .unwrap();
    let (mut raw_sum, mut arc_sum, mut n) = (0.0, 0.0, 0.0);
    run_with_shadow(&mut lp, &mut arc, ms, |lp, arc| {
        raw_sum += dist(lp.tracked_pose(), lp.true_pose());
        arc_sum += dist(arc.pose(), lp.true_pose());
        n += 1.0;
    });
    let (raw, emu) = (&lp.core, &lp.emu);
    assert_eq!(
        emu.collisions(),
        0,
        "the curve must stay clear of the walls"
    );
    (
        raw_sum / n,
        dist(raw.pose(), emu.true_pose()),
        arc_sum / n,
        dist(arc.pose(), emu.true_pose()),
    )
}

#[test]
fn arc_tracker_is_closer_to_the_true_pose_than_raw_on_curves() {
    // (left, right, duration): a gentle 516 mm-radius curve, a tight 215 mm one, and a near-spin.
    for (l, r, ms) in [
        (150.0, 250.0, 6000.0),
        (100.0, 400.0, 3000.0),
        (-150.0, 300.0, 3000.0),
    ] {
        let (raw_mean, raw_final, arc_mean, arc_final) = compare_trackers(l, r, ms);
        println!(
            "curve L={l} R={r} mm/s for {ms} ms: Raw error mean {raw_mean:.2} mm, final {raw_final:.2} mm; \
             Arc mean {arc_mean:.2} mm, final {arc_final:.2} mm; Arc is {:.1}× closer on average",
            raw_mean / arc_mean.max(1e-9)
        );
        assert!(
            arc_mean < raw_mean,
            "L={l} R={r}: arc {arc_mean} vs raw {raw_mean}"
        );
        assert!(
            arc_final < raw_final,
            "L={l} R={r}: arc {arc_final} vs raw {raw_final}"
        );
    }
}

#[test]
fn an_obstacle_ahead_stops_the_robot_inside_the_ir_buffer_before_it_touches() {
    // Facing the test room's box (x 2800…3200, y 800…1200) from 635 mm away (front edge at 2165).
    let start = Pose {
        x_mm: 2000.0,
        y_mm: 1000.0,
        heading_deg: 0.0,
    };
    let mut lp = ClosedLoop::at(start).tracker(TrackerKind::Arc).build().unwrap();
    lp.start_streaming();
    lp.hold_joystick(0.0, 1.0).unwrap();
    lp.run_ms(4000.0, |_| {});
    let s = lp.core.snapshot();
    let (core, emu) = (&lp.core, &lp.emu);
    let gap_mm = 2800.0 - (emu.true_pose().x_mm + 165.0);
    println!(
        "IR stop: front edge {gap_mm:.1} mm from the box; reason: {:?}",
        s.emergency_stop_reason
    );
    assert_eq!(emu.collisions(), 0);
    assert!(
        matches!(core.controller().emergency_stop_reason(), Some(StopReason::IrObstacle { .. })),
        "{:?}",
        s.emergency_stop_reason
    );
    // Stopped inside the 100 mm buffer, and not further than a frame's worth of travel past it.
    assert!(gap_mm > 0.0 && gap_mm < 100.0, "gap {gap_mm}");
    assert_eq!(emu.state().wheels, WheelSpeeds::default());
    assert!(
        core.channel_value(HeatChannel::CollisionArea, 2800.0, 1000.0) > 0.0
            || core.channel_value(HeatChannel::CollisionArea, 2810.0, 1000.0) > 0.0
    );
}

#[test]
fn a_glancing_bump_into_a_wall_stops_the_robot_and_paints_red() {
    // 30° towards the top wall (inner face y = 40): the side of the bumper touches while the IR
    // beam still sees the wall 165 mm beyond the front edge, outside the buffer.
    let start = Pose {
        x_mm: 1000.0,
        y_mm: 400.0,
        heading_deg: 30.0,
    };
    let mut lp = ClosedLoop::at(start).tracker(TrackerKind::Arc).build().unwrap();
    lp.start_streaming();
    lp.hold_joystick(0.0, 0.7).unwrap();
    lp.run_ms(3000.0, |_| {});
    let s = lp.core.snapshot();
    let (core, emu) = (&lp.core, &lp.emu);
    println!(
        "bump: reason {:?}, collisions {}, true {:?}",
        s.emergency_stop_reason,
        emu.collisions(),
        emu.true_pose()
    );
    assert!(emu.collisions() >= 1);
    assert!(
        matches!(core.controller().emergency_stop_reason(), Some(StopReason::Collision { .. })),
        "{:?}",
        s.emergency_stop_reason
    );
    assert_eq!(s.wheels, WheelSpeeds::default());
    assert!(s.log.iter().any(|e| e.level == LogLevel::Collision));
    // Red heat near where the wall is, green along the way.
    let p = core.pose();
    let near_wall = (-40..=40).step_by(10).any(|dx| {
        core.channel_value(HeatChannel::CollisionArea, p.x_mm + dx as f64 * 4.0, 60.0) > 0.0
    });
    assert!(near_wall, "no collision heat near the wall above {p:?}");
    assert!(core.channel_value(HeatChannel::OpenArea, 1100.0, 343.0) > 0.0);
}

// ---- tasks that handle contacts vs. the latched collision stop ----------------------------------

/// A loop (Arc tracker, noise off) whose core has the latching bump / IR stop explicitly on (the
/// default, stated so the test keeps meaning it if the default ever changes); `.settings(..)` adds more.
fn with_emergency_stop(start: Pose) -> ClosedLoopBuilder {
    ClosedLoop::at(start)
        .tracker(TrackerKind::Arc)
        .settings(serde_json::json!({ keys::EMSS_EMERGENCY_STOP_ENABLED.name(): true }))
}

fn kv(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// The body radius with half a millimetre of slack for contact, as the headless runner checks.
const OVERLAP_RADIUS_MM: f64 = 164.5;

#[test]
fn discovery_bounces_for_two_minutes_with_the_emergency_stop_on_without_being_interrupted() {
    let start = Pose {
        x_mm: 1000.0,
        y_mm: 1500.0,
        heading_deg: 20.0,
    };
    // The IR looks straight ahead: with the default 45° detour and 300 mm range it turns away from
    // every wall of the empty test room before touching one (0 bumps in 120 s). A 10° detour and
    // a 150 mm range make it leave walls at grazing angles, so the bumper's side finds them.
    let mut lp = with_emergency_stop(start)
        .settings(serde_json::json!({ keys::DISCOVERY_DETOUR_ANGLE_DEG.name(): 10.0, keys::DISCOVERY_RANGE_MM.name(): 150.0 }))
        .build()
        .unwrap();
    lp.start_streaming();
    let id = lp.core.add_task("discovery", &[], &[]).unwrap();
    lp.core.tasks_mut().start();
    let mut overlaps = 0u32;
    let mut latched_ticks = 0u32;
    lp.run_ms(120_000.0, |lp| {
        let p = lp.true_pose();
        if lp.emu.map().disc_collides(p.x_mm, p.y_mm, OVERLAP_RADIUS_MM) {
            overlaps += 1;
        }
        if lp.core.controller().emergency_stop_reason().is_some() {
            latched_ticks += 1;
        }
    });
    let (core, emu) = (&lp.core, &lp.emu);
    let tally = core.safety_tally();
    let (held_back, collision_lines) = (tally.left_to_task, tally.collisions);
    let figures = core.tasks().figures(id).unwrap_or_default();
    let bumps = figures["bumps"].as_u64().unwrap_or(0);
    println!(
        "discovery 120 s, emergency stop on: state {:?}; emulator collisions {}, task bumps {bumps}, \
         held back {held_back}, collisions {collision_lines}, overlaps {overlaps}, \
         true path {:.0} mm; figures {figures}",
        core.tasks().state(id),
        emu.collisions(),
        emu.path_mm()
    );
    assert_eq!(core.tasks().state(id), Some(&TaskState::Running));
    assert_eq!(
        latched_ticks, 0,
        "a bump latched a stop under a task that handles contacts"
    );
    assert!(bumps >= 3, "only {bumps} bumps handled: {figures}");
    // The emulator counts body-against-wall contacts (fewer than bumper presses).
    assert!(emu.collisions() >= 1);
    // Every new press counts both as a collision and as held back for the task.
    assert!(
        collision_lines >= bumps && held_back >= bumps,
        "{collision_lines} / {held_back} vs {bumps}"
    );
    assert_eq!(overlaps, 0);
    assert!(
        emu.path_mm() > 10_000.0,
        "only {:.0} mm driven",
        emu.path_mm()
    );
}

#[test]
fn a_straight_path_into_a_wall_is_still_interrupted_by_the_latched_collision_stop() {
    // Target beyond the top wall (inner face y = 40) at a shallow angle: the side of the bumper
    // touches first while the IR beam still sees the wall outside the buffer.
    let start = Pose {
        x_mm: 1000.0,
        y_mm: 400.0,
        heading_deg: 0.0,
    };
    let mut lp = with_emergency_stop(start).build().unwrap();
    lp.start_streaming();
    let id = lp
        .core
        .add_task(
            "straight-path",
            &kv(&[("x_mm", "2500"), ("y_mm", "-200")]),
            &[],
        )
        .unwrap();
    lp.core.tasks_mut().start();
    lp.run_ms(10_000.0, |_| {});
    let (core, emu) = (&lp.core, &lp.emu);
    let reason = core.controller().emergency_stop_reason().cloned();
    println!(
        "straight path into the wall: state {:?}, latched {:?}, collisions {}",
        core.tasks().state(id),
        reason,
        emu.collisions()
    );
    assert!(
        matches!(reason, Some(StopReason::Collision { .. })),
        "{reason:?}"
    );
    assert!(emu.collisions() >= 1);
    match core.tasks().state(id) {
        Some(TaskState::Interrupted(r)) => assert_eq!(*r, Interruption::EmergencyStop),
        other => panic!("expected Interrupted, got {other:?}"),
    }
    assert_eq!(emu.state().wheels, WheelSpeeds::default());
    assert_eq!(core.controller().mode(), EmssMode::EmergencyStop);
}

#[test]
fn the_users_emergency_stop_still_interrupts_discovery() {
    let start = Pose {
        x_mm: 1000.0,
        y_mm: 1500.0,
        heading_deg: 20.0,
    };
    let mut lp = with_emergency_stop(start).build().unwrap();
    lp.start_streaming();
    let id = lp.core.add_task("discovery", &[], &[]).unwrap();
    lp.core.tasks_mut().start();
    lp.run_ms(3000.0, |_| {});
    assert_eq!(lp.core.tasks().state(id), Some(&TaskState::Running));
    assert!(lp.emu.state().wheels != WheelSpeeds::default());
    let bytes = lp.core.emergency_stop();
    lp.emu.write(&bytes);
    // The stop bytes go out at once; within one frame the wheels are at rest.
    lp.step();
    assert_eq!(lp.emu.state().wheels, WheelSpeeds::default());
    let before = lp.true_pose();
    lp.run_ms(2000.0, |_| {});
    assert!(dist(before, lp.true_pose()) < 1.0, "moved after the stop");
    let core = &lp.core;
    assert_eq!(
        core.tasks().state(id),
        Some(&TaskState::Interrupted(Interruption::EmergencyStop))
    );
    assert_eq!(
        core.controller().emergency_stop_reason(),
        Some(&StopReason::User)
    );
}

#[test]
fn discovery_with_a_range_below_the_ir_buffer_turns_instead_of_stalling_in_front_of_a_wall() {
    // discovery.range_mm 50 < the 100 mm IR buffer: the controller holds forward motion back from
    // 100 mm on; the task must treat the buffer as its obstacle distance, or it would sit there.
    let start = Pose {
        x_mm: 2000.0,
        y_mm: 1000.0,
        heading_deg: 0.0,
    };
    let mut lp = with_emergency_stop(start)
        .settings(serde_json::json!({ keys::DISCOVERY_RANGE_MM.name(): 50.0 }))
        .build()
        .unwrap();
    lp.start_streaming();
    let id = lp.core.add_task("discovery", &[], &[]).unwrap();
    lp.core.tasks_mut().start();
    lp.run_ms(30_000.0, |_| {});
    let (core, emu) = (&lp.core, &lp.emu);
    let figures = core.tasks().figures(id).unwrap_or_default();
    println!(
        "discovery range 50 mm: path {:.0} mm, {figures}",
        emu.path_mm()
    );
    assert_eq!(core.tasks().state(id), Some(&TaskState::Running));
    assert!(core.controller().emergency_stop_reason().is_none());
    assert!(figures["ir_stops"].as_u64().unwrap_or(0) >= 2, "{figures}");
    assert!(
        emu.path_mm() > 3000.0,
        "stalled after {:.0} mm",
        emu.path_mm()
    );
}

#[test]
fn the_cores_robot_map_marks_the_driven_path_open_and_the_wall_the_ir_saw_as_obstacle() {
    // Joystick straight along y = 1500 towards the east wall (inner face x = 3960); the box
    // (y 800…1200) is beside the path, not on it. The IR stop ends the drive in front of the wall.
    let start = Pose {
        x_mm: 1000.0,
        y_mm: 1500.0,
        heading_deg: 0.0,
    };
    let mut lp = ClosedLoop::at(start).tracker(TrackerKind::Arc).build().unwrap();
    assert_eq!(
        lp.core.exploration().known_cells(),
        0,
        "nothing known before the robot answers"
    );
    lp.start_streaming();
    let v0 = lp.core.snapshot().exploration_version;
    assert!(v0 > 0, "the first frames mark the footprint at the start");
    lp.hold_joystick(0.0, 1.0).unwrap();
    lp.run_ms(8000.0, |_| {});
    let s = lp.core.snapshot();
    let (core, emu) = (&lp.core, &lp.emu);
    let end = emu.true_pose();
    assert!(
        end.x_mm > 3300.0,
        "drove up to the IR stop before the wall: {end:?}"
    );
    assert!(
        s.exploration_version > v0 && s.exploration_known_cells == core.exploration().known_cells()
    );

    let map = core.exploration().map();
    let mut x = start.x_mm;
    while x <= end.x_mm {
        assert_eq!(
            map.get_at_mm(x, 1500.0),
            Cell::Open,
            "path cell at x = {x} mm"
        );
        x += 100.0;
    }
    // Off the path by more than the body radius nothing was swept.
    assert_ne!(map.get_at_mm(2000.0, 1500.0 + 300.0), Cell::Open);

    let obstacles: Vec<(f64, f64)> = map
        .known_cells()
        .filter(|&(_, _, c)| c == Cell::Obstacle)
        .map(|(col, row, _)| map.cell_center_mm(col, row))
        .collect();
    assert!(!obstacles.is_empty(), "the IR saw the wall");
    for (cx, cy) in &obstacles {
        // Every obstacle is the east wall's face (within a cell and the tracker's drift), in the IR's line.
        assert!(
            (cx - 3960.0).abs() <= 150.0,
            "obstacle at ({cx}, {cy}) is not on the wall"
        );
        assert!(
            (cy - 1500.0).abs() <= 150.0,
            "obstacle at ({cx}, {cy}) is off the IR's line"
        );
    }
    // Between the robot's front and the wall the IR saw free floor.
    let front_x = end.x_mm + 165.0;
    let gap_cell = map.get_at_mm((front_x + 3960.0) / 2.0, 1500.0);
    assert!(
        gap_cell.is_free(),
        "floor between front ({front_x}) and wall is {gap_cell:?}"
    );
    assert_eq!(emu.collisions(), 0);
}

/// Curves and spins on the spot for a minute against the emulator with noise on (table 7-1's
/// under-reporting plus jitter), with the given `tracker.odometry_calibration`. Returns the final
/// heading error (deg) and position error (mm) against the true pose.
fn drift_with_noise(calibration: &str, seed: u64) -> (f64, f64) {
    let start = Pose {
        x_mm: 1300.0,
        y_mm: 1500.0,
        heading_deg: 0.0,
    };
    // Noise on: the core's encoders are not exact (the fixture sets `exact_encoders: !noise`).
    let mut lp = ClosedLoop::at(start)
        .seed(seed)
        .noise(true)
        .tracker(TrackerKind::Arc)
        .settings(serde_json::json!({ keys::TRACKER_CALIBRATION.name(): calibration }))
        .build()
        .unwrap();
    lp.start_streaming();
    // Left and right circles of 387 mm radius around the start, and spins at two speeds.
    for (l, r, ms) in [
        (150.0, 300.0, 16_000.0),
        (200.0, -200.0, 6_000.0),
        (300.0, 150.0, 16_000.0),
        (-80.0, 80.0, 10_000.0),
        (150.0, 300.0, 12_000.0),
    ] {
        lp.core
            .set_wheel_speeds(WheelSpeeds {
                left_mm_s: l,
                right_mm_s: r,
            })
            .unwrap();
        lp.run_ms(ms, |_| {});
    }
    let (core, emu) = (&lp.core, &lp.emu);
    assert_eq!(emu.collisions(), 0, "the manoeuvre must stay clear of the walls");
    let heading_err = normalize_deg(core.pose().heading_deg - emu.true_pose().heading_deg).abs();
    (heading_err, dist(core.pose(), emu.true_pose()))
}

#[test]
fn table_7_1_calibration_keeps_the_tracked_pose_close_with_noise_on() {
    let (mut none_sum, mut cal_sum) = (0.0, 0.0);
    for seed in 1..=3 {
        let (h_none, p_none) = drift_with_noise("none", seed);
        let (h_cal, p_cal) = drift_with_noise("auto", seed);
        println!(
            "seed {seed}: after 60 s of curves and spins, heading error {h_none:.1}° uncalibrated vs \
             {h_cal:.1}° calibrated; position error {p_none:.0} mm vs {p_cal:.0} mm"
        );
        // The jitter alone is left: a few degrees a minute at most.
        assert!(h_cal < 6.0 && p_cal < 100.0, "seed {seed}: {h_cal}° {p_cal} mm");
        none_sum += h_none;
        cal_sum += h_cal;
    }
    assert!(cal_sum < none_sum / 4.0, "calibrated {cal_sum}° vs uncalibrated {none_sum}°");
}

#[test]
fn discovery_blocked_behind_after_a_bump_turns_out_instead_of_reversing_for_ever() {
    // A chair leg ahead and to the side (the bumper meets it, the forward IR ray misses it) and a
    // table leg right behind: the back-off after the bump moves the robot 15 mm and stalls. A Create
    // has no bumper at the back, so nothing says so but the time the back-off takes.
    let start = Pose { x_mm: 1500.0, y_mm: 2000.0, heading_deg: 0.0 };
    // A 60 mm leg centred 215 mm from the robot, 40° off its heading; a 60 × 40 mm leg whose face
    // is 15 mm behind the body (1500 − 165 − 1320).
    let ahead = (1640.0, 2100.0, 1700.0, 2160.0);
    let behind = (1260.0, 1980.0, 1320.0, 2020.0);
    let map = emss_emulator::physical::test_room_with_boxes(&[ahead, behind]).unwrap();
    let mut lp = ClosedLoop::at(start).map(map).build().unwrap();
    lp.start_streaming();
    let id = lp.core.add_task("discovery", &[], &[]).unwrap();
    lp.core.tasks_mut().start();
    let mut farthest_mm = 0.0f64;
    lp.run_ms(30_000.0, |lp| farthest_mm = farthest_mm.max(dist(lp.true_pose(), start)));
    let figures = lp.core.tasks().figures(id).unwrap_or_default();
    println!("blocked behind: farthest {farthest_mm:.0} mm from the start, collisions {}, {figures}", lp.emu.collisions());
    assert!(lp.emu.collisions() >= 1, "the bumper met the leg ahead");
    assert!(figures["backups_cut_short"].as_u64().unwrap_or(0) >= 1, "{figures}");
    assert!(farthest_mm > 500.0, "stayed between the legs: {farthest_mm:.0} mm at most from the start");
}

#[test]
fn the_way_in_leads_out_of_a_chair_leg_pocket_without_touching_a_leg() {
    use emss_engine::discovery::way_in::WayIn;
    use emss_engine::motion::SegmentStep;
    use nalgebra::Vector2;
    // Four 100 mm legs 350 mm apart round the robot's 330 mm body, as under a chair; the robot came in
    // from below (+y) and has jostled inside for a minute and a half, facing a leg.
    let legs = [(1225.0, 1225.0, 1325.0, 1325.0), (1675.0, 1225.0, 1775.0, 1325.0), (1225.0, 1675.0, 1325.0, 1775.0), (1675.0, 1675.0, 1775.0, 1775.0)];
    let start = Pose { x_mm: 1500.0, y_mm: 1500.0, heading_deg: 45.0 };
    let map = emss_emulator::physical::test_room_with_boxes(&legs).unwrap();
    let mut lp = ClosedLoop::at(start).map(map).build().unwrap();
    lp.start_streaming();
    let mut way_in = WayIn::new();
    let mut now_ms = 0.0;
    for i in 0..=13 {
        way_in.visit(Vector2::new(1500.0, 2800.0 - f64::from(i) * 100.0), now_ms);
        now_ms += 500.0;
    }
    for k in 0..180 {
        way_in.visit(Vector2::new(1500.0 + f64::from(k % 3) * 20.0, 1500.0 + f64::from(k % 2) * 30.0), now_ms);
        now_ms += 500.0;
    }
    assert!(way_in.confined(now_ms));
    let here = lp.tracked_pose();
    let points = way_in.way_out(Vector2::new(here.x_mm, here.y_mm));
    assert!(!points.is_empty(), "a way out");
    let mut plan = WayIn::plan(Vector2::new(here.x_mm, here.y_mm), here.heading_deg, &points, 100.0);
    let mut done = false;
    for _ in 0..emss_sim::fixture::steps_in(40_000.0) {
        let pose = lp.tracked_pose();
        let w = match plan.tick(&pose, lp.core.config()) {
            SegmentStep::Drive(w) => w,
            SegmentStep::Done => {
                done = true;
                WheelSpeeds::default()
            }
        };
        if let Err(e) = lp.core.set_wheel_speeds(w) {
            panic!("the way out drove at a leg: {e}");
        }
        if done {
            break;
        }
        lp.step();
    }
    let end = lp.true_pose();
    println!("way out: ended at ({:.0}, {:.0}), collisions {}", end.x_mm, end.y_mm, lp.emu.collisions());
    assert!(done, "the way out ended");
    assert_eq!(lp.emu.collisions(), 0, "no leg touched");
    assert!(end.y_mm > 1775.0 + 165.0 && (end.x_mm - 1500.0).abs() < 200.0, "out below the legs: ({:.0}, {:.0})", end.x_mm, end.y_mm);
}
