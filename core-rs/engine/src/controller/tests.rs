use super::*;
use approx::assert_abs_diff_eq;

fn controller(kind: ControllerKind) -> Controller {
    Controller::new(kind, ControllerSettings::default()).unwrap()
}

fn tick(c: &mut Controller, task: Option<WheelSpeeds>, sensors: SafetyInput) -> ControlOutput {
    // Ideal odometry from the last command, so block moves progress.
    let w = c.last_output();
    let dt_ms = 15.0;
    let d = (w.left_mm_s + w.right_mm_s) / 2.0 * dt_ms / 1000.0;
    let a = ((w.right_mm_s - w.left_mm_s) / (2.0 * 129.0)).to_degrees() * dt_ms / 1000.0;
    c.tick(&ControlInput {
        dt_ms,
        distance_mm: d,
        angle_deg: a,
        sensors,
        task_speeds: task,
        task_handles_contacts: false,
    })
}

fn moving(w: WheelSpeeds) -> bool {
    w.left_mm_s != 0.0 || w.right_mm_s != 0.0
}

const TASK: WheelSpeeds = WheelSpeeds {
    left_mm_s: 200.0,
    right_mm_s: 250.0,
};

/// One way of making a kind move: (kind, name, action, task output).
type WayToMove = (
    ControllerKind,
    &'static str,
    fn(&mut Controller),
    Option<WheelSpeeds>,
);

fn ways_to_move() -> Vec<WayToMove> {
    vec![
        (
            ControllerKind::Block,
            "block move",
            |c| c.block_move(1000.0, 200.0).unwrap(),
            None,
        ),
        (
            ControllerKind::Block,
            "block turn",
            |c| c.block_turn(-180.0, 90.0).unwrap(),
            None,
        ),
        (
            ControllerKind::Fluid,
            "joystick",
            |c| c.set_joystick(0.3, 0.8).unwrap(),
            None,
        ),
        (
            ControllerKind::Emss,
            "move",
            |c| c.block_move(-1000.0, 300.0).unwrap(),
            None,
        ),
        (
            ControllerKind::Emss,
            "turn",
            |c| c.block_turn(720.0, 100.0).unwrap(),
            None,
        ),
        (
            ControllerKind::Emss,
            "joystick",
            |c| c.set_joystick(-1.0, 0.0).unwrap(),
            None,
        ),
        (
            ControllerKind::Emss,
            "wheel drive",
            |c| c.set_wheel_speeds(TASK).unwrap(),
            None,
        ),
        (ControllerKind::Emss, "task", |_| {}, Some(TASK)),
        (ControllerKind::Block, "task on block", |_| {}, Some(TASK)),
        (ControllerKind::Fluid, "task on fluid", |_| {}, Some(TASK)),
    ]
}

#[test]
fn emergency_stop_overrides_every_mode_within_one_tick() {
    for (kind, name, start, task) in ways_to_move() {
        let mut c = controller(kind);
        start(&mut c);
        for _ in 0..5 {
            tick(&mut c, task, SafetyInput::default());
        }
        assert!(
            moving(c.last_output()),
            "{name}: should be moving before the stop"
        );
        c.emergency_stop(StopReason::User);
        let out = tick(&mut c, task, SafetyInput::default());
        assert_eq!(
            out.wheels,
            WheelSpeeds::default(),
            "{name}: not stopped within one tick"
        );
        assert_eq!(c.mode(), EmssMode::EmergencyStop, "{name}");
        assert!(
            out.events.iter().any(|e| matches!(
                e,
                ControllerEvent::EmergencyStop {
                    reason: StopReason::User
                }
            )),
            "{name}"
        );
        // Nothing gets it moving again: the task keeps asking, the joystick is pushed, a block move is refused.
        let _ = c.set_joystick(0.0, 1.0);
        assert!(matches!(
            c.block_move(100.0, 100.0),
            Err(ControllerError::EmergencyStopped(_) | ControllerError::NotSupported { .. })
        ));
        for _ in 0..20 {
            assert_eq!(
                tick(&mut c, task, SafetyInput::default()).wheels,
                WheelSpeeds::default(),
                "{name}"
            );
        }
        // Leaving needs the deliberate call; afterwards the old motion is gone (only a task resumes).
        assert_eq!(c.release_emergency_stop(), Some(StopReason::User));
        assert_eq!(c.mode(), EmssMode::Idle, "{name}");
        let after = tick(&mut c, task, SafetyInput::default()).wheels;
        assert_eq!(
            moving(after),
            task.is_some(),
            "{name}: motion after release"
        );
    }
}

#[test]
fn collision_stops_when_enabled_and_only_signals_when_not() {
    let bump = SafetyInput {
        bump_left: true,
        ..Default::default()
    };
    let mut c = controller(ControllerKind::Emss);
    c.set_wheel_speeds(TASK).unwrap();
    tick(&mut c, None, SafetyInput::default());
    let out = tick(&mut c, None, bump);
    assert_eq!(out.wheels, WheelSpeeds::default());
    assert!(out.events.iter().any(|e| matches!(
        e,
        ControllerEvent::Safety(SafetyEvent::Collision {
            left: true,
            right: false
        })
    )));
    assert_eq!(
        c.emergency_stop_reason(),
        Some(&StopReason::Collision {
            left: true,
            right: false
        })
    );

    let s = ControllerSettings {
        emergency_stop_enabled: false,
        ..Default::default()
    };
    let mut c = Controller::new(ControllerKind::Emss, s).unwrap();
    c.set_wheel_speeds(TASK).unwrap();
    let out = tick(&mut c, None, bump);
    assert_eq!(out.wheels, TASK);
    assert!(out
        .events
        .iter()
        .any(|e| matches!(e, ControllerEvent::Safety(SafetyEvent::Collision { .. }))));
    assert!(c.emergency_stop_reason().is_none());
}

#[test]
fn after_a_collision_the_robot_can_back_out_but_not_push_on() {
    let bump = SafetyInput {
        bump_right: true,
        ..Default::default()
    };
    let mut c = controller(ControllerKind::Emss);
    c.set_joystick(0.0, 1.0).unwrap();
    tick(&mut c, None, bump);
    assert!(c.emergency_stop_reason().is_some());
    c.release_emergency_stop();
    // Still pressed: forward is filtered to a turn-free stop…
    c.set_joystick(0.0, 1.0).unwrap();
    assert_eq!(tick(&mut c, None, bump).wheels, WheelSpeeds::default());
    assert!(
        c.emergency_stop_reason().is_none(),
        "a held bumper must not re-latch"
    );
    // …while reversing passes.
    c.set_joystick(0.0, -1.0).unwrap();
    let w = tick(&mut c, None, bump).wheels;
    assert!(w.left_mm_s < 0.0 && w.right_mm_s < 0.0);
    // A new press latches again.
    tick(&mut c, None, SafetyInput::default());
    tick(&mut c, None, bump);
    assert!(c.emergency_stop_reason().is_some());
}

#[test]
fn ir_obstacles_signal_below_cutoff_and_stop_inside_the_buffer_when_driving_ahead() {
    let ir = |mm: f64| SafetyInput {
        ir_range_mm: Some(mm),
        ..Default::default()
    };
    let mut c = controller(ControllerKind::Emss);
    c.set_wheel_speeds(TASK).unwrap();
    // Beyond the 800 mm cutoff: nothing.
    let out = tick(&mut c, None, ir(900.0));
    assert!(!out
        .events
        .iter()
        .any(|e| matches!(e, ControllerEvent::Safety(_))));
    // Below the cutoff: object detected, still driving.
    let out = tick(&mut c, None, ir(400.0));
    assert_eq!(out.wheels, TASK);
    assert!(out
        .events
        .contains(&ControllerEvent::Safety(SafetyEvent::ObjectDetected {
            range_mm: 400.0
        })));
    // Inside the 150 mm buffer: stop within this tick.
    let out = tick(&mut c, None, ir(120.0));
    assert_eq!(out.wheels, WheelSpeeds::default());
    assert_eq!(
        c.emergency_stop_reason(),
        Some(&StopReason::IrObstacle { range_mm: 120.0 })
    );
    // After release, turning away in place is allowed in front of the obstacle.
    c.release_emergency_stop();
    c.set_joystick(1.0, 0.0).unwrap();
    let w = tick(&mut c, None, ir(120.0)).wheels;
    assert!(w.left_mm_s > 0.0 && w.right_mm_s < 0.0);
    assert!(c.emergency_stop_reason().is_none());
}

#[test]
fn wheel_drop_stops() {
    let mut c = controller(ControllerKind::Fluid);
    c.set_joystick(0.0, 0.5).unwrap();
    let out = tick(
        &mut c,
        None,
        SafetyInput {
            wheel_drop: true,
            ..Default::default()
        },
    );
    assert_eq!(out.wheels, WheelSpeeds::default());
    assert_eq!(c.emergency_stop_reason(), Some(&StopReason::WheelDrop));
}

#[test]
fn task_output_is_limited_and_never_nan() {
    let mut c = controller(ControllerKind::Emss);
    let out = tick(
        &mut c,
        Some(WheelSpeeds {
            left_mm_s: 900.0,
            right_mm_s: -900.0,
        }),
        SafetyInput::default(),
    );
    assert_eq!(
        out.wheels,
        WheelSpeeds {
            left_mm_s: 500.0,
            right_mm_s: -500.0
        }
    );
    let out = tick(
        &mut c,
        Some(WheelSpeeds {
            left_mm_s: f64::NAN,
            right_mm_s: 1.0,
        }),
        SafetyInput::default(),
    );
    assert_eq!(out.wheels, WheelSpeeds::default());
    assert!(out
        .events
        .contains(&ControllerEvent::Safety(SafetyEvent::InvalidCommand)));
    // The task ends: back to Idle, stopped.
    tick(&mut c, None, SafetyInput::default());
    assert_eq!(c.mode(), EmssMode::Idle);
    assert_eq!(c.last_output(), WheelSpeeds::default());
}

#[test]
fn emss_modes_follow_the_commands_and_log_changes() {
    let mut c = controller(ControllerKind::Emss);
    c.block_move(30.0, 100.0).unwrap();
    assert_eq!(c.mode(), EmssMode::Move);
    let mut changes = Vec::new();
    let mut finished = false;
    for _ in 0..200 {
        for e in tick(&mut c, None, SafetyInput::default()).events {
            match e {
                ControllerEvent::ModeChanged { from, to } => changes.push((from, to)),
                ControllerEvent::BlockFinished {
                    kind: BlockKind::Move,
                    progress,
                } => {
                    finished = true;
                    assert!((progress - 30.0).abs() <= 2.0, "progress {progress}");
                }
                _ => {}
            }
        }
    }
    assert!(finished);
    assert_eq!(changes.last(), Some(&(EmssMode::Move, EmssMode::Idle)));
    c.set_joystick(0.5, 0.0).unwrap();
    assert_eq!(c.mode(), EmssMode::Joystick);
    c.block_turn(90.0, 45.0).unwrap();
    assert_eq!(c.mode(), EmssMode::Turn);
    assert_eq!(c.joystick(), (0.0, 0.0));
}

#[test]
fn joystick_mode_uses_the_fluid_mapping() {
    for kind in [ControllerKind::Fluid, ControllerKind::Emss] {
        let mut c = controller(kind);
        c.set_joystick(0.0, 1.0).unwrap();
        let w = tick(&mut c, None, SafetyInput::default()).wheels;
        // Full forward yoke: FLUIDDRIVECONTROLLER_SPEED (300 mm/s) on both wheels (after the dead band).
        assert_abs_diff_eq!(w.left_mm_s, 300.0, epsilon = 1e-9);
        assert_abs_diff_eq!(w.right_mm_s, 300.0, epsilon = 1e-9);
    }
}

#[test]
fn kinds_refuse_what_they_do_not_support_with_clear_errors() {
    let mut b = controller(ControllerKind::Block);
    let e = b.set_joystick(0.0, 1.0).unwrap_err();
    assert!(e.to_string().contains("block_move"), "{e}");
    let mut f = controller(ControllerKind::Fluid);
    assert!(matches!(
        f.block_move(100.0, 100.0),
        Err(ControllerError::NotSupported { .. })
    ));
    let mut e = controller(ControllerKind::Emss);
    let err = e.block_move(100.0, 800.0).unwrap_err().to_string();
    assert!(err.contains("800") && err.contains("[1, 500]"), "{err}");
    assert!(e.set_joystick(f64::NAN, 0.0).is_err());
    assert!(e
        .block_turn(90.0, 500.0)
        .unwrap_err()
        .to_string()
        .contains("speed_deg_s"));
    assert!(ControllerKind::parse("Fluid Drive").is_ok());
    assert!(ControllerKind::parse("pid").is_err());
}

fn task_tick(c: &mut Controller, task: WheelSpeeds, sensors: SafetyInput) -> ControlOutput {
    c.tick(&ControlInput {
        dt_ms: 15.0,
        sensors,
        task_speeds: Some(task),
        task_handles_contacts: true,
        ..Default::default()
    })
}

#[test]
fn a_task_that_handles_contacts_is_held_back_from_a_bump_without_a_latch() {
    let bump = SafetyInput {
        bump_left: true,
        ..Default::default()
    };
    let back = WheelSpeeds {
        left_mm_s: -100.0,
        right_mm_s: -100.0,
    };
    let mut c = controller(ControllerKind::Emss);
    assert_eq!(task_tick(&mut c, TASK, SafetyInput::default()).wheels, TASK);
    // The press: the forward command of this tick does not go out, nothing latches, it is signalled.
    let out = task_tick(&mut c, TASK, bump);
    assert_eq!(out.wheels, WheelSpeeds::default());
    assert!(c.emergency_stop_reason().is_none());
    assert_eq!(c.mode(), EmssMode::WheelDrive);
    assert!(out.events.iter().any(|e| matches!(
        e,
        ControllerEvent::Safety(SafetyEvent::Collision {
            left: true,
            right: false
        })
    )));
    assert!(out
        .events
        .contains(&ControllerEvent::Safety(SafetyEvent::BumpLeftToTask {
            left: true,
            right: false
        })));
    assert!(!out
        .events
        .iter()
        .any(|e| matches!(e, ControllerEvent::EmergencyStop { .. })));
    // Still pressed: pushing on is stripped to its turn (200/250 → −25/+25), reversing passes.
    let w = task_tick(&mut c, TASK, bump).wheels;
    assert_abs_diff_eq!(w.left_mm_s, -25.0, epsilon = 1e-9);
    assert_abs_diff_eq!(w.right_mm_s, 25.0, epsilon = 1e-9);
    assert_eq!(task_tick(&mut c, back, bump).wheels, back);
    // Backing off on the very tick of a new press is allowed too.
    task_tick(&mut c, back, SafetyInput::default());
    assert_eq!(task_tick(&mut c, back, bump).wheels, back);
    assert!(c.emergency_stop_reason().is_none());
    // The same press without the flag (a task that does not handle contacts) latches.
    task_tick(&mut c, TASK, SafetyInput::default());
    let out = tick(&mut c, Some(TASK), bump);
    assert_eq!(out.wheels, WheelSpeeds::default());
    assert!(matches!(
        c.emergency_stop_reason(),
        Some(StopReason::Collision { .. })
    ));
}

#[test]
fn a_task_that_handles_contacts_cannot_drive_ahead_inside_the_ir_buffer() {
    let ir = |mm: f64| SafetyInput {
        ir_range_mm: Some(mm),
        ..Default::default()
    };
    let ahead = WheelSpeeds {
        left_mm_s: 200.0,
        right_mm_s: 200.0,
    };
    let spin = WheelSpeeds {
        left_mm_s: 100.0,
        right_mm_s: -100.0,
    };
    let mut c = controller(ControllerKind::Emss);
    assert_eq!(task_tick(&mut c, ahead, ir(400.0)).wheels, ahead);
    let out = task_tick(&mut c, ahead, ir(120.0));
    assert_eq!(out.wheels, WheelSpeeds::default());
    assert!(c.emergency_stop_reason().is_none());
    let left_to_task = |o: &ControlOutput| {
        o.events
            .iter()
            .filter(|e| {
                matches!(
                    e,
                    ControllerEvent::Safety(SafetyEvent::IrBufferLeftToTask { .. })
                )
            })
            .count()
    };
    assert_eq!(left_to_task(&out), 1);
    // Held back every tick it tries, signalled once per entry into the buffer.
    let out = task_tick(&mut c, ahead, ir(110.0));
    assert_eq!(out.wheels, WheelSpeeds::default());
    assert_eq!(left_to_task(&out), 0);
    assert_eq!(task_tick(&mut c, spin, ir(110.0)).wheels, spin);
    // A latch that is already there (the user's) still wins over the flag.
    c.emergency_stop(StopReason::User);
    assert_eq!(
        task_tick(&mut c, spin, ir(400.0)).wheels,
        WheelSpeeds::default()
    );
    assert_eq!(c.emergency_stop_reason(), Some(&StopReason::User));
}
