//! The Core against the emulated Create, byte for byte: Core command bytes → emulator → sensor
//! stream bytes → Core. The emulator's true pose is the independent truth.

use emss_engine::brain::{Core, CoreConfig, LogLevel};
use emss_engine::config::keys;
use emss_engine::controller::{EmssMode, StopReason};
use emss_engine::kinematics::WheelSpeeds;
use emss_engine::maps::heat::HeatChannel;
use emss_engine::geometry::Pose;
use emss_engine::tracker::TrackerKind;
use emss_emulator::{EmulatedCreate, EmulatorConfig};
use emss_engine::maps::exploration::Cell;
use emss_emulator::physical::PhysicalMap;
use emss_engine::geometry::normalize_deg;
use emss_engine::tasks::TaskState;

const FRAME_MS: f64 = 15.0;

fn emulator(start: Pose) -> EmulatedCreate {
    noisy_emulator(start, EmulatorConfig::default().seed, false)
}

fn noisy_emulator(start: Pose, seed: u64, noise: bool) -> EmulatedCreate {
    EmulatedCreate::new(
        PhysicalMap::test_room(),
        EmulatorConfig {
            start,
            seed,
            noise,
            ..Default::default()
        },
    )
    .unwrap()
}

fn core_at(start: Pose, tracker: TrackerKind) -> Core {
    Core::new(CoreConfig {
        start_pose: Some(start),
        tracker: Some(tracker),
        exact_encoders: true, // `emulator()` runs with noise off
        ..Default::default()
    })
    .unwrap()
}

/// Runs the loop for `ms`: every 15 ms the emulator advances, its bytes go to every core, each core
/// ticks, and the first core's command bytes go back to the robot. Calls `each` after every step.
fn run(
    emu: &mut EmulatedCreate,
    cores: &mut [&mut Core],
    t_ms: &mut f64,
    ms: f64,
    mut each: impl FnMut(&EmulatedCreate, &[&mut Core]),
) {
    let steps = (ms / FRAME_MS).round() as usize;
    for _ in 0..steps {
        let rx = emu.advance(FRAME_MS);
        *t_ms += FRAME_MS;
        let mut first_tx = Vec::new();
        for (i, c) in cores.iter_mut().enumerate() {
            c.on_serial_bytes(&rx);
            let tx = c.tick(*t_ms);
            if i == 0 {
                first_tx = tx;
            }
        }
        emu.write(&first_tx);
        each(emu, cores);
    }
}

fn connect(emu: &mut EmulatedCreate, core: &mut Core, others: &mut [&mut Core]) {
    let start = core.startup_bytes();
    for o in others.iter_mut() {
        o.startup_bytes();
    }
    emu.write(&start);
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
    let mut emu = emulator(start);
    let mut core = core_at(start, TrackerKind::Arc);
    connect(&mut emu, &mut core, &mut []);
    let mut t = 0.0;
    run(&mut emu, &mut [&mut core], &mut t, 150.0, |_, _| {});
    // Full forward yoke: FLUIDDRIVECONTROLLER_SPEED = 300 mm/s (the setting's default).
    core.set_joystick(0.0, 1.0).unwrap();
    let before = core.pose();
    run(&mut emu, &mut [&mut core], &mut t, 1000.0, |_, _| {});
    core.set_joystick(0.0, 0.0).unwrap();
    let moved = core.pose().x_mm - before.x_mm;
    run(&mut emu, &mut [&mut core], &mut t, 300.0, |_, _| {});
    let coasted = core.pose().x_mm - before.x_mm - moved;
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
    let mut emu = emulator(start);
    let mut raw = core_at(start, TrackerKind::Raw);
    let mut arc = core_at(start, TrackerKind::Arc);
    connect(&mut emu, &mut raw, &mut [&mut arc]);
    let mut t = 0.0;
    run(&mut emu, &mut [&mut raw, &mut arc], &mut t, 90.0, |_, _| {});
    raw.set_wheel_speeds(WheelSpeeds {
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
    run(
        &mut emu,
        &mut [&mut raw, &mut arc],
        &mut t,
        ms,
        |e, cores| {
            raw_sum += dist(cores[0].pose(), e.true_pose());
            arc_sum += dist(cores[1].pose(), e.true_pose());
            n += 1.0;
        },
    );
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
    let mut emu = emulator(start);
    let mut core = core_at(start, TrackerKind::Arc);
    connect(&mut emu, &mut core, &mut []);
    let mut t = 0.0;
    run(&mut emu, &mut [&mut core], &mut t, 90.0, |_, _| {});
    core.set_joystick(0.0, 1.0).unwrap();
    run(&mut emu, &mut [&mut core], &mut t, 4000.0, |_, _| {});
    let s = core.snapshot();
    let gap_mm = 2800.0 - (emu.true_pose().x_mm + 165.0);
    println!(
        "IR stop: front edge {gap_mm:.1} mm from the box; reason: {:?}",
        s.emergency_stop_reason
    );
    assert_eq!(emu.collisions(), 0);
    assert!(
        s.emergency_stop_reason
            .as_deref()
            .unwrap_or("")
            .contains("IR"),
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
    let mut emu = emulator(start);
    let mut core = core_at(start, TrackerKind::Arc);
    connect(&mut emu, &mut core, &mut []);
    let mut t = 0.0;
    run(&mut emu, &mut [&mut core], &mut t, 90.0, |_, _| {});
    core.set_joystick(0.0, 0.7).unwrap();
    run(&mut emu, &mut [&mut core], &mut t, 3000.0, |_, _| {});
    let s = core.snapshot();
    println!(
        "bump: reason {:?}, collisions {}, true {:?}",
        s.emergency_stop_reason,
        emu.collisions(),
        emu.true_pose()
    );
    assert!(emu.collisions() >= 1);
    assert!(
        s.emergency_stop_reason
            .as_deref()
            .unwrap_or("")
            .contains("collision"),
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

/// A core with the latching bump / IR stop explicitly on (the default, stated so the test keeps
/// meaning it if the default ever changes).
fn core_with_emergency_stop(start: Pose) -> Core {
    core_with_settings(start, serde_json::json!({}))
}

fn core_with_settings(start: Pose, mut settings: serde_json::Value) -> Core {
    settings[keys::EMSS_EMERGENCY_STOP_ENABLED.name()] = serde_json::Value::Bool(true);
    Core::new(CoreConfig {
        start_pose: Some(start),
        tracker: Some(TrackerKind::Arc),
        settings: Some(settings),
        exact_encoders: true,
        ..Default::default()
    })
    .unwrap()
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
    let mut emu = emulator(start);
    // The IR looks straight ahead: with the default 45° detour and 300 mm range it turns away from
    // every wall of the empty test room before touching one (0 bumps in 120 s). A 10° detour and
    // a 150 mm range make it leave walls at grazing angles, so the bumper's side finds them.
    let mut core = core_with_settings(
        start,
        serde_json::json!({ keys::DISCOVERY_DETOUR_ANGLE_DEG: 10.0, keys::DISCOVERY_RANGE_MM: 150.0 }),
    );
    connect(&mut emu, &mut core, &mut []);
    let mut t = 0.0;
    run(&mut emu, &mut [&mut core], &mut t, 90.0, |_, _| {});
    let id = core.add_task("discovery", &[], &[]).unwrap();
    core.tasks_mut().start();
    let mut overlaps = 0u32;
    let mut latched_ticks = 0u32;
    let mut log = Vec::new();
    run(&mut emu, &mut [&mut core], &mut t, 120_000.0, |e, c| {
        let p = e.true_pose();
        if e.map().disc_collides(p.x_mm, p.y_mm, OVERLAP_RADIUS_MM) {
            overlaps += 1;
        }
        if c[0].controller().emergency_stop_reason().is_some() {
            latched_ticks += 1;
        }
    });
    log.extend(core.snapshot().log);
    let held_back = log
        .iter()
        .filter(|e| e.level == LogLevel::Collision && e.message.contains("handles contacts"))
        .count();
    let collision_lines = log
        .iter()
        .filter(|e| e.level == LogLevel::Collision && e.message.contains(" bumper) at ("))
        .count();
    let figures = core.tasks().figures(id).unwrap_or_default();
    let bumps = figures["bumps"].as_u64().unwrap_or(0);
    println!(
        "discovery 120 s, emergency stop on: state {:?}; emulator collisions {}, task bumps {bumps}, \
         held-back log lines {held_back}, collision log lines {collision_lines}, overlaps {overlaps}, \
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
    // Every new press is logged both as a collision and as held back for the task.
    assert!(
        collision_lines as u64 >= bumps && held_back as u64 >= bumps,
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
    let mut emu = emulator(start);
    let mut core = core_with_emergency_stop(start);
    connect(&mut emu, &mut core, &mut []);
    let mut t = 0.0;
    run(&mut emu, &mut [&mut core], &mut t, 90.0, |_, _| {});
    let id = core
        .add_task(
            "straight-path",
            &kv(&[("x_mm", "2500"), ("y_mm", "-200")]),
            &[],
        )
        .unwrap();
    core.tasks_mut().start();
    run(&mut emu, &mut [&mut core], &mut t, 10_000.0, |_, _| {});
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
        Some(TaskState::Interrupted(r)) => assert!(r.contains("emergency stop"), "{r}"),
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
    let mut emu = emulator(start);
    let mut core = core_with_emergency_stop(start);
    connect(&mut emu, &mut core, &mut []);
    let mut t = 0.0;
    run(&mut emu, &mut [&mut core], &mut t, 90.0, |_, _| {});
    let id = core.add_task("discovery", &[], &[]).unwrap();
    core.tasks_mut().start();
    run(&mut emu, &mut [&mut core], &mut t, 3000.0, |_, _| {});
    assert_eq!(core.tasks().state(id), Some(&TaskState::Running));
    assert!(emu.state().wheels != WheelSpeeds::default());
    let bytes = core.emergency_stop();
    emu.write(&bytes);
    // The stop bytes go out at once; within one frame the wheels are at rest.
    run(&mut emu, &mut [&mut core], &mut t, 15.0, |_, _| {});
    assert_eq!(emu.state().wheels, WheelSpeeds::default());
    let before = emu.true_pose();
    run(&mut emu, &mut [&mut core], &mut t, 2000.0, |_, _| {});
    assert!(dist(before, emu.true_pose()) < 1.0, "moved after the stop");
    assert_eq!(
        core.tasks().state(id),
        Some(&TaskState::Interrupted("emergency stop".into()))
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
    let mut emu = emulator(start);
    let mut core = core_with_settings(start, serde_json::json!({ keys::DISCOVERY_RANGE_MM: 50.0 }));
    connect(&mut emu, &mut core, &mut []);
    let mut t = 0.0;
    run(&mut emu, &mut [&mut core], &mut t, 90.0, |_, _| {});
    let id = core.add_task("discovery", &[], &[]).unwrap();
    core.tasks_mut().start();
    run(&mut emu, &mut [&mut core], &mut t, 30_000.0, |_, _| {});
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
    let mut emu = emulator(start);
    let mut core = core_at(start, TrackerKind::Arc);
    assert_eq!(
        core.exploration().known_cells(),
        0,
        "nothing known before the robot answers"
    );
    connect(&mut emu, &mut core, &mut []);
    let mut t = 0.0;
    run(&mut emu, &mut [&mut core], &mut t, 90.0, |_, _| {});
    let v0 = core.snapshot().exploration_version;
    assert!(v0 > 0, "the first frames mark the footprint at the start");
    core.set_joystick(0.0, 1.0).unwrap();
    run(&mut emu, &mut [&mut core], &mut t, 8000.0, |_, _| {});
    let s = core.snapshot();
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
    let mut emu = noisy_emulator(start, seed, true);
    let mut core = Core::new(CoreConfig {
        start_pose: Some(start),
        tracker: Some(TrackerKind::Arc),
        settings: Some(serde_json::json!({ keys::TRACKER_CALIBRATION: calibration })),
        ..Default::default()
    })
    .unwrap();
    connect(&mut emu, &mut core, &mut []);
    let mut t = 0.0;
    run(&mut emu, &mut [&mut core], &mut t, 90.0, |_, _| {});
    // Left and right circles of 387 mm radius around the start, and spins at two speeds.
    for (l, r, ms) in [
        (150.0, 300.0, 16_000.0),
        (200.0, -200.0, 6_000.0),
        (300.0, 150.0, 16_000.0),
        (-80.0, 80.0, 10_000.0),
        (150.0, 300.0, 12_000.0),
    ] {
        core.set_wheel_speeds(WheelSpeeds {
            left_mm_s: l,
            right_mm_s: r,
        })
        .unwrap();
        run(&mut emu, &mut [&mut core], &mut t, ms, |_, _| {});
    }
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
