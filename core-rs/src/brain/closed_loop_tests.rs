//! The Core against the emulated Create, byte for byte: Core command bytes → emulator → sensor
//! stream bytes → Core. The emulator's true pose is the independent truth.

use super::*;
use crate::emulator::{EmulatedCreate, EmulatorConfig};
use crate::maps::physical::PhysicalMap;

const FRAME_MS: f64 = 15.0;

fn emulator(start: Pose) -> EmulatedCreate {
    EmulatedCreate::new(
        PhysicalMap::test_room(),
        EmulatorConfig {
            start,
            ..Default::default()
        },
    )
    .unwrap()
}

fn core_at(start: Pose, tracker: TrackerKind) -> Core {
    Core::new(CoreConfig {
        start_pose: Some(start),
        tracker: Some(tracker),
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
