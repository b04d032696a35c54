use super::*;
use emss_oi::{encode_stream_frame, OiMode};
use crate::tasks::{Task, TaskError, TaskStep};
use approx::assert_abs_diff_eq;
use proptest::prelude::*;

const DRIVE_DIRECT: u8 = 145;

fn core() -> Core {
    Core::new(CoreConfig {
        start_pose: Some(Pose {
            x_mm: 1000.0,
            y_mm: 1000.0,
            heading_deg: 0.0,
        }),
        // Synthetic frames carry exact readings.
        exact_encoders: true,
        ..Default::default()
    })
    .unwrap()
}

/// A robot at rest in Safe mode, nothing ahead (IR saturated).
fn quiet_frame() -> SensorFrame {
    SensorFrame {
        oi_mode: OiMode::Safe,
        cargo_bay_analog: ir_range::SATURATED_ANALOG,
        ..Default::default()
    }
}

fn frame_bytes(f: &SensorFrame) -> Vec<u8> {
    encode_stream_frame(&STREAM_PACKETS, f)
}

/// Decodes the Drive Direct commands in `bytes` as (left, right).
fn drives(bytes: &[u8]) -> Vec<(i32, i32)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == DRIVE_DIRECT && i + 4 < bytes.len() {
            let right = i16::from_be_bytes([bytes[i + 1], bytes[i + 2]]) as i32;
            let left = i16::from_be_bytes([bytes[i + 3], bytes[i + 4]]) as i32;
            out.push((left, right));
            i += 5;
        } else {
            i += 1;
        }
    }
    out
}

/// Connects and feeds one quiet frame at t = 0.
fn connected() -> Core {
    let mut c = core();
    c.startup_bytes();
    c.on_serial_bytes(&frame_bytes(&quiet_frame()));
    c.tick(0.0);
    c
}

#[test]
fn startup_is_start_safe_and_a_stream_of_the_used_packets() {
    let mut c = core();
    let b = c.startup_bytes();
    // OI spec: Start 128, Safe 131, Stream 148 N ids…
    assert_eq!(
        b,
        vec![128, 131, 148, 22, 7, 9, 10, 11, 12, 8, 13, 18, 19, 20, 42, 41, 33, 35, 22, 23, 24, 25, 26, 21, 34, 17]
    );
    let mut full = Core::new(CoreConfig {
        full_mode: true,
        ..Default::default()
    })
    .unwrap();
    assert_eq!(&full.startup_bytes()[..2], &[128, 132]);
    assert!(full
        .snapshot()
        .log
        .iter()
        .any(|e| e.level == LogLevel::Warning && e.message.contains("cliff")));
    assert_eq!(core().full_mode_bytes(), vec![132]);
}

#[test]
fn stream_fits_the_link_budget() {
    let b = Core::link_budget();
    println!(
        "core stream: {} packets, {} bytes per 15 ms frame, {:.1} % of 57600 baud ({:.0} B/s)",
        STREAM_PACKETS.len(),
        b.bytes_per_frame,
        b.share_of_57600 * 100.0,
        b.bytes_per_second
    );
    // 3 framing bytes + 22 ids + data 1 + 4×1 (cliffs) + 3×1 (wall, virtual wall, buttons)
    // + 2+2+2+2+2+1+2+1+2+2+1+1+1 = 56 (packet 24, the battery temperature, is one byte).
    assert_eq!(b.bytes_per_frame, 56);
    // The issue's limit: the stream keeps 30 % of the link free for commands and retries.
    assert!(b.share_of_57600 <= 0.70, "{:.1} % of the link", b.share_of_57600 * 100.0);
}

#[test]
fn ir_reading_uses_table_7_2_at_the_tabulated_points_and_between() {
    let csv = include_str!("../../../data/ir_range_finder_table_7_2.csv");
    let mut rows = 0;
    for line in csv.lines().skip(1) {
        let cols: Vec<f64> = line.split(',').map(|v| v.trim().parse().unwrap()).collect();
        let (measured_mm, analog) = (cols[0], cols[3] as u16);
        let mut c = connected();
        c.on_serial_bytes(&frame_bytes(&SensorFrame {
            cargo_bay_analog: analog,
            ..quiet_frame()
        }));
        c.tick(15.0);
        // The core reports the gap from the robot's front edge: the table's measured column.
        let got = c.snapshot().ir_range_mm.unwrap();
        assert_abs_diff_eq!(got, measured_mm, epsilon = 1e-9);
        rows += 1;
    }
    assert_eq!(rows, 19);
    // Between points: 287 lies between (100 mm, 320) and (150 mm, 254): 100 + 33/66·50 = 125 mm.
    let mut c = connected();
    c.on_serial_bytes(&frame_bytes(&SensorFrame {
        cargo_bay_analog: 287,
        ..quiet_frame()
    }));
    c.tick(15.0);
    assert_abs_diff_eq!(c.ir_range_mm().unwrap(), 125.0, epsilon = 1e-9);
    // Fainter than the table: nothing in range.
    c.on_serial_bytes(&frame_bytes(&SensorFrame {
        cargo_bay_analog: 60,
        ..quiet_frame()
    }));
    c.tick(30.0);
    assert_eq!(c.ir_range_mm(), None);
}

#[test]
fn drive_commands_go_out_only_on_change_and_as_keep_alive() {
    let mut c = connected();
    c.set_joystick(0.0, 1.0).unwrap();
    let mut sent = Vec::new();
    for k in 1..=100 {
        let t = k as f64 * 15.0;
        if k % 10 == 0 {
            // The page repeats a held control (the Core's dead-man); an unchanged yoke sends nothing new.
            c.set_joystick(0.0, 1.0).unwrap();
        }
        c.on_serial_bytes(&frame_bytes(&quiet_frame()));
        let b = c.tick(t);
        for d in drives(&b) {
            sent.push((t, d));
        }
    }
    // First tick after the joystick: 300 mm/s both wheels; then silence until the 1 s keep-alive.
    assert_eq!(sent[0], (15.0, (300, 300)));
    assert_eq!(sent.len(), 2, "{sent:?}");
    assert!(sent[1].0 >= 1015.0 && sent[1].1 == (300, 300));
}

#[test]
fn no_drive_command_before_the_robot_answered() {
    let mut c = core();
    c.startup_bytes();
    c.set_joystick(0.0, 1.0).unwrap();
    let b = c.tick(0.0);
    assert!(drives(&b).iter().all(|&d| d == (0, 0)), "{:?}", drives(&b));
}

#[test]
fn watchdog_stops_without_frames_and_resumes_only_on_release() {
    let mut c = connected();
    c.set_joystick(0.0, 1.0).unwrap();
    c.on_serial_bytes(&frame_bytes(&quiet_frame()));
    assert_eq!(drives(&c.tick(15.0)), vec![(300, 300)]);
    // Frames stop. Within 200 ms nothing happens…
    for t in [65.0, 115.0, 165.0, 215.0] {
        assert!(drives(&c.tick(t)).is_empty(), "t={t}");
    }
    // …past it, the stop goes out and the snapshot says why.
    assert_eq!(drives(&c.tick(265.0)), vec![(0, 0)]);
    let s = c.snapshot();
    assert!(s.watchdog.tripped && s.emergency_stop);
    assert!(
        s.watchdog
            .reason
            .as_deref()
            .unwrap()
            .contains("no valid sensor frame"),
        "{:?}",
        s.watchdog.reason
    );
    assert_eq!(s.mode, EmssMode::EmergencyStop);
    // Frames come back and the joystick is still held: the robot stays stopped.
    for k in 0..10 {
        c.on_serial_bytes(&frame_bytes(&quiet_frame()));
        let _ = c.set_joystick(0.0, 1.0);
        let b = c.tick(280.0 + 15.0 * k as f64);
        assert!(drives(&b).iter().all(|&d| d == (0, 0)));
    }
    // The user's release, then the joystick drives again.
    c.release_emergency_stop();
    c.set_joystick(0.0, 1.0).unwrap();
    c.on_serial_bytes(&frame_bytes(&quiet_frame()));
    assert_eq!(drives(&c.tick(450.0)), vec![(300, 300)]);
    assert!(!c.snapshot().watchdog.tripped);
}

#[test]
fn watchdog_stops_when_the_core_was_not_ticked() {
    let mut c = connected();
    c.set_joystick(0.0, 1.0).unwrap();
    c.on_serial_bytes(&frame_bytes(&quiet_frame()));
    c.tick(15.0);
    // The worker stalled for 300 ms; frames piled up meanwhile.
    for _ in 0..20 {
        c.on_serial_bytes(&frame_bytes(&quiet_frame()));
    }
    assert_eq!(drives(&c.tick(315.0)), vec![(0, 0)]);
    assert!(c.snapshot().watchdog.reason.unwrap().contains("not ticked"));
}

/// A task that always wants to drive ahead at 250 mm/s.
struct Pusher;
impl Task for Pusher {
    fn name(&self) -> &str {
        "pusher"
    }
    fn tick(&mut self, _: &TaskContext) -> Result<TaskStep, TaskError> {
        Ok(TaskStep::Drive(WheelSpeeds {
            left_mm_s: 250.0,
            right_mm_s: 250.0,
        }))
    }
    fn progress(&self) -> f64 {
        0.0
    }
    fn figures(&self) -> serde_json::Value {
        serde_json::Value::Null
    }
}

#[test]
fn tasks_drive_through_the_controller_and_cannot_bypass_the_emergency_stop() {
    let mut c = connected();
    c.tasks_mut().push(Box::new(Pusher));
    c.tasks_mut().start();
    c.on_serial_bytes(&frame_bytes(&quiet_frame()));
    assert_eq!(drives(&c.tick(15.0)), vec![(250, 250)]);
    assert_eq!(c.snapshot().mode, EmssMode::WheelDrive);
    // The button: stop bytes at once, and every later tick stays stopped.
    assert_eq!(drives(&c.emergency_stop()), vec![(0, 0)]);
    for k in 2..50 {
        c.on_serial_bytes(&frame_bytes(&quiet_frame()));
        let b = c.tick(15.0 * k as f64);
        assert!(drives(&b).iter().all(|&d| d == (0, 0)));
    }
    assert!(!c.snapshot().task_running);
}

#[test]
fn a_bump_stops_the_robot_and_paints_red_at_the_bumper() {
    let mut c = connected();
    c.set_joystick(0.0, 1.0).unwrap();
    c.on_serial_bytes(&frame_bytes(&quiet_frame()));
    c.tick(15.0);
    c.on_serial_bytes(&frame_bytes(&SensorFrame {
        bump_left: true,
        bump_right: true,
        ..quiet_frame()
    }));
    assert_eq!(drives(&c.tick(30.0)), vec![(0, 0)]);
    let s = c.snapshot();
    assert!(s.emergency_stop_reason.unwrap().contains("collision"));
    assert!(s.log.iter().any(|e| e.level == LogLevel::Collision));
    // Robot at (1000, 1000) facing +x: the bumper is 165 mm ahead.
    assert!(c.channel_value(HeatChannel::CollisionArea, 1165.0, 1000.0) > 0.0);
    assert_eq!(
        c.channel_value(HeatChannel::CollisionArea, 1000.0, 1000.0),
        0.0
    );
}

#[test]
fn an_ir_obstacle_inside_the_buffer_stops_and_is_painted_ahead() {
    let mut c = connected();
    c.set_joystick(0.0, 1.0).unwrap();
    // 50 mm from the front (analog 429), inside the 100 mm default buffer.
    c.on_serial_bytes(&frame_bytes(&SensorFrame {
        cargo_bay_analog: 429,
        ..quiet_frame()
    }));
    // The robot was standing (last command 0, 0), so the stop needs no new bytes: none may drive.
    assert!(drives(&c.tick(15.0)).iter().all(|&d| d == (0, 0)));
    assert_eq!(c.snapshot().wheels, WheelSpeeds::default());
    assert!(c
        .snapshot()
        .emergency_stop_reason
        .unwrap()
        .contains("50 mm"));
    // Obstacle at centre + radius 165 + 50 ahead.
    assert!(c.channel_value(HeatChannel::CollisionArea, 1215.0, 1000.0) > 0.0);
}

#[test]
fn odometry_moves_the_tracked_pose_and_leaves_a_green_trail() {
    let mut c = connected();
    for k in 1..=50 {
        c.on_serial_bytes(&frame_bytes(&SensorFrame {
            distance_mm: 10,
            ..quiet_frame()
        }));
        c.tick(15.0 * k as f64);
    }
    let p = c.pose();
    assert_abs_diff_eq!(p.x_mm, 1500.0, epsilon = 1e-9);
    assert_abs_diff_eq!(p.y_mm, 1000.0, epsilon = 1e-9);
    for x in [1100.0, 1250.0, 1450.0] {
        assert!(
            c.channel_value(HeatChannel::OpenArea, x, 1000.0) > 0.0,
            "x={x}"
        );
    }
    assert_eq!(c.channel_value(HeatChannel::OpenArea, 1250.0, 1200.0), 0.0);
    assert!(!c.heat().tiles_since(0).is_empty());
}

#[test]
fn block_move_progresses_from_odometry_and_finishes() {
    let mut c = connected();
    c.block_move(100.0, 200.0).unwrap();
    let mut last = (0, 0);
    for k in 1..200 {
        // Emulated odometry: what the last command would have driven in 15 ms.
        let d = ((last.0 + last.1) as f64 / 2.0 * 0.015).round() as i16;
        c.on_serial_bytes(&frame_bytes(&SensorFrame {
            distance_mm: d,
            ..quiet_frame()
        }));
        if let Some(&cmd) = drives(&c.tick(15.0 * k as f64)).last() {
            last = cmd;
        }
    }
    assert_eq!(last, (0, 0));
    assert_eq!(c.snapshot().mode, EmssMode::Idle);
    assert!(
        (c.pose().x_mm - 1100.0).abs() <= 4.0,
        "x = {}",
        c.pose().x_mm
    );
}

#[test]
fn robot_dropping_to_passive_stops_and_release_resends_safe() {
    let mut c = connected();
    c.set_joystick(0.0, 1.0).unwrap();
    c.on_serial_bytes(&frame_bytes(&SensorFrame {
        oi_mode: OiMode::Passive,
        ..quiet_frame()
    }));
    c.tick(15.0);
    assert!(c
        .snapshot()
        .emergency_stop_reason
        .unwrap()
        .contains("left Safe mode"));
    c.release_emergency_stop();
    let b = c.tick(30.0);
    assert_eq!(b.first(), Some(&131));
}

#[test]
fn snapshot_log_holds_new_entries_once_and_serializes() {
    let mut c = connected();
    c.set_wall_clock_ms(1.7e12);
    let first = c.snapshot();
    assert!(!first.log.is_empty());
    c.emergency_stop();
    let second = c.snapshot();
    assert!(second
        .log
        .iter()
        .all(|e| e.seq > first.log.last().unwrap().seq));
    assert!(second
        .log
        .iter()
        .any(|e| e.message.contains("EMERGENCY STOP") && e.wall_ms == Some(1.7e12)));
    let json = serde_json::to_string(&second).unwrap();
    for key in [
        "\"pose\"",
        "\"wheels\"",
        "\"mode\":\"EmergencyStop\"",
        "\"watchdog\"",
        "\"sensors\"",
        "\"level\":\"mode\"",
    ] {
        assert!(json.contains(key), "{key} missing in {json}");
    }
    assert!(c.snapshot().log.is_empty());
}

#[test]
fn settings_are_validated_and_applied() {
    let mut c = connected();
    let e = c
        .import_settings_json(r#"{"emss_controller.ir_emergency_stop_buffer_mm": 5000}"#)
        .unwrap_err();
    assert!(e.to_string().contains("5000"), "{e}");
    c.import_settings_json(r#"{"emss_controller.ir_emergency_stop_buffer_mm": 300}"#)
        .unwrap();
    assert_eq!(c.controller().settings().ir_emergency_buffer_mm, 300.0);
    assert!(Core::new(CoreConfig {
        heat_cell_mm: 0.0,
        ..Default::default()
    })
    .is_err());
    let cfg: CoreConfig = serde_json::from_str(
        r#"{"controller":"fluid","tracker":"raw","fullMode":true,"start_pose":null}"#,
    )
    .unwrap();
    assert_eq!(
        (cfg.controller, cfg.tracker, cfg.full_mode),
        (ControllerKind::Fluid, Some(TrackerKind::Raw), true)
    );
}

proptest! {
    #[test]
    fn garbage_bytes_never_panic_nor_move_the_robot(chunks in proptest::collection::vec(proptest::collection::vec(any::<u8>(), 0..64), 1..20)) {
        let mut c = connected();
        for (k, chunk) in chunks.iter().enumerate() {
            c.on_serial_bytes(chunk);
            let b = c.tick(15.0 * (k + 1) as f64);
            // Nobody asked to drive: whatever the bytes, only stops (or nothing) go out.
            prop_assert!(drives(&b).iter().all(|&d| d == (0, 0)));
        }
    }
}

#[test]
fn the_joystick_takes_over_from_a_running_task() {
    let mut c = connected();
    c.tasks_mut().push(Box::new(Pusher));
    c.tasks_mut().start();
    c.on_serial_bytes(&frame_bytes(&quiet_frame()));
    assert_eq!(drives(&c.tick(15.0)), vec![(250, 250)]);
    c.set_joystick(0.0, 0.5).unwrap();
    c.on_serial_bytes(&frame_bytes(&quiet_frame()));
    let d = drives(&c.tick(30.0));
    assert_eq!(d.len(), 1);
    assert!(d[0].0 == d[0].1 && d[0].0 > 0 && d[0].0 < 250, "{d:?}");
    assert!(!c.snapshot().task_running);
    assert_eq!(c.controller().mode(), EmssMode::Joystick);
}

#[test]
fn tasks_are_added_by_registry_name_with_clear_errors() {
    let mut c = connected();
    let e = c.add_task("teleport", &[], &[]).unwrap_err().to_string();
    assert!(e.contains("teleport"), "{e}");
    let known = crate::registry::specs_json();
    let first: serde_json::Value = serde_json::from_str(&known).unwrap();
    let name = first[0]["name"].as_str().unwrap().to_string();
    let params: Vec<(String, String)> =
        if name == "spline-navigation" || first[0]["params"].to_string().contains("Points") {
            vec![("nav".into(), "1500,1000;2000,1200".into())]
        } else {
            Vec::new()
        };
    let id = c.add_task(&name, &params, &[]).unwrap();
    assert!(c.tasks().list().iter().any(|t| t.id == id));
}

#[test]
fn the_robot_map_starts_over_only_when_its_cell_size_changes() {
    let mut c = Core::new(CoreConfig::default()).unwrap();
    assert_eq!(c.exploration().map().cell_mm(), 100.0); // the schema's exploration grid default
    c.import_settings_json(r#"{"emss_controller.ir_emergency_stop_buffer_mm": 300}"#)
        .unwrap();
    assert_eq!(c.exploration().map().cell_mm(), 100.0);
    c.import_settings_json(r#"{"spline_discovery.exploration_grid_size_mm": 50}"#)
        .unwrap();
    assert_eq!(c.exploration().map().cell_mm(), 50.0);
    // Out of the schema's range: refused with the value named, and the map keeps its cells.
    let e = c
        .import_settings_json(r#"{"spline_discovery.exploration_grid_size_mm": 5}"#)
        .unwrap_err();
    assert!(e.to_string().contains('5'), "{e}");
    assert_eq!(c.exploration().map().cell_mm(), 50.0);
}

#[test]
fn the_localiser_is_rebuilt_for_a_new_robot_radius() {
    let mut c = Core::new(CoreConfig::default()).unwrap();
    let radius = |c: &Core| c.localiser.as_ref().map(WallLocaliser::radius_mm);
    assert_eq!(radius(&c), Some(165.0));
    c.import_settings_json(r#"{"robot.radius_mm": 180}"#).unwrap();
    assert_eq!(radius(&c), Some(180.0));
    c.import_settings_json(r#"{"tracker.localisation": "scan-match"}"#).unwrap();
    assert_eq!(radius(&c), Some(180.0));
    assert!(c.localisation().and_then(|l| l.scan).is_some());
}

#[test]
fn auto_calibration_follows_the_page_s_exact_encoders_flag() {
    let ready = |json: &str| {
        let cfg: CoreConfig = serde_json::from_str(json).unwrap();
        let mut c = Core::new(cfg).unwrap();
        let line = c.snapshot().log.iter().find(|l| l.message.starts_with("core ready")).map(|l| l.message.clone());
        (c.tracker().calibration().is_some(), line.unwrap_or_default())
    };
    let (on, line) = ready("{}");
    assert!(on && line.contains("odometry calibration table 7-1 (auto)"), "{line}");
    let (on, line) = ready(r#"{"exactEncoders": true}"#);
    assert!(!on && line.contains("odometry calibration none (auto)"), "{line}");
    // An explicit choice wins over the flag.
    let (on, _) = ready(r#"{"exactEncoders": true, "settings": {"tracker.odometry_calibration": "table_7_1"}}"#);
    assert!(on);
    let (on, _) = ready(r#"{"settings": {"tracker.odometry_calibration": "none"}}"#);
    assert!(!on);
    let err = Core::new(serde_json::from_str(r#"{"settings": {"tracker.odometry_calibration": "kalman"}}"#).unwrap())
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(err.contains("kalman") && err.contains("table_7_1"), "{err}");
}

#[test]
fn a_cliff_latches_a_stop_in_the_same_tick_also_in_full_mode() {
    for full_mode in [false, true] {
        let mut c = Core::new(CoreConfig { full_mode, exact_encoders: true, ..Default::default() }).unwrap();
        c.startup_bytes();
        c.on_serial_bytes(&frame_bytes(&quiet_frame()));
        c.tick(0.0);
        c.set_joystick(0.0, 1.0).unwrap();
        let mut t = 0.0;
        for _ in 0..20 {
            t += 15.0;
            c.on_serial_bytes(&frame_bytes(&quiet_frame()));
            c.tick(t);
        }
        assert!(c.controller().last_output().left_mm_s > 0.0, "driving before the cliff");
        let edge = SensorFrame { cliff_front_right: true, oi_mode: if full_mode { OiMode::Full } else { OiMode::Safe }, ..quiet_frame() };
        c.on_serial_bytes(&frame_bytes(&edge));
        let bytes = c.tick(t + 15.0);
        assert_eq!(drives(&bytes), vec![(0, 0)], "full mode {full_mode}: the stop goes out in the tick that saw the cliff");
        assert_eq!(
            c.controller().emergency_stop_reason(),
            Some(&StopReason::Cliff { left: false, front_left: false, front_right: true, right: false })
        );
    }
}

#[test]
fn after_a_cliff_stop_is_released_the_robot_may_back_away_but_not_drive_on() {
    let mut c = connected();
    let edge = SensorFrame { cliff_left: true, ..quiet_frame() };
    c.on_serial_bytes(&frame_bytes(&edge));
    c.tick(15.0);
    assert!(matches!(c.controller().emergency_stop_reason(), Some(StopReason::Cliff { left: true, .. })));
    c.release_emergency_stop();
    let mut t = 15.0;
    let mut run = |c: &mut Core, x: f64, y: f64| {
        let mut last = WheelSpeeds::default();
        for _ in 0..40 {
            c.set_joystick(x, y).unwrap();
            t += 15.0;
            c.on_serial_bytes(&frame_bytes(&edge));
            c.tick(t);
            last = c.controller().last_output();
        }
        last
    };
    let forward = run(&mut c, 0.0, 1.0);
    assert!(forward.left_mm_s + forward.right_mm_s <= 1e-9, "no forward motion over the edge: {forward:?}");
    let back = run(&mut c, 0.0, -1.0);
    assert!(back.left_mm_s < 0.0 && back.right_mm_s < 0.0, "backing away is allowed: {back:?}");
}

#[test]
fn a_joystick_deflection_that_is_not_repeated_stops_the_robot_after_the_dead_man_time() {
    let mut c = connected();
    c.set_joystick(0.0, 1.0).unwrap();
    let mut stopped_at = None;
    for k in 1..=40 {
        let t = k as f64 * 15.0;
        c.on_serial_bytes(&frame_bytes(&quiet_frame()));
        let b = c.tick(t);
        if stopped_at.is_none() && drives(&b).contains(&(0, 0)) {
            stopped_at = Some(t);
        }
    }
    let t = stopped_at.expect("the robot was stopped");
    assert!(t > MANUAL_DEADMAN_MS && t <= MANUAL_DEADMAN_MS + 15.0, "stopped at {t} ms");
    assert_eq!(c.controller().joystick(), (0.0, 0.0));
    assert!(c.snapshot().log.iter().any(|e| e.source == "controller" && e.level == LogLevel::Warning));
    // Not latched: the next deflection drives again.
    c.set_joystick(0.0, 1.0).unwrap();
    c.on_serial_bytes(&frame_bytes(&quiet_frame()));
    assert_eq!(drives(&c.tick(615.0)), vec![(300, 300)]);
}

/// `applies: now` is true: a setting imported into a running core changes what it does from the
/// next tick, with no reconnect; `applies: connect` ones are stored and wait for the next core.
#[test]
fn now_settings_change_the_running_core_and_connect_settings_wait() {
    let mut c = connected();
    c.set_joystick(0.0, 1.0).unwrap();
    c.on_serial_bytes(&frame_bytes(&quiet_frame()));
    assert_eq!(drives(&c.tick(15.0)), vec![(300, 300)]);
    // Fluid speed (now): the held joystick drives slower from the next tick.
    assert_eq!(crate::config::spec("fluid_drive.speed_mm_s").unwrap().applies, Applies::Now);
    c.import_settings_json(r#"{"fluid_drive.speed_mm_s": 150}"#).unwrap();
    c.on_serial_bytes(&frame_bytes(&quiet_frame()));
    assert_eq!(drives(&c.tick(30.0)), vec![(150, 150)]);
    // Watchdog (now): a longer limit lets 300 ms of silence pass, and trips past it.
    c.import_settings_json(r#"{"controller.watchdog_ms": 400}"#).unwrap();
    for t in [100.0, 200.0, 330.0, 420.0] {
        c.set_joystick(0.0, 1.0).unwrap(); // held: the dead-man must not be what stops it
        assert!(drives(&c.tick(t)).is_empty(), "t={t}");
    }
    assert_eq!(drives(&c.tick(450.0)), vec![(0, 0)]);
    assert_eq!(c.snapshot().watchdog.timeout_ms, 400.0);
    // Heat colour (now), and a bad colour is refused with nothing changed.
    c.import_settings_json(r##"{"heat_map.open_area_color": "#0000FF"}"##).unwrap();
    assert_eq!(c.heat_colors().0, [0, 0, 255]);
    let e = c.import_settings_json(r#"{"heat_map.open_area_color": "blue"}"#).unwrap_err().to_string();
    assert!(e.contains("\"blue\"") && e.contains("#rrggbb"), "{e}");
    assert_eq!(c.heat_colors().0, [0, 0, 255]);
    // Tracker kind (connect): stored, logged as waiting, and only a new core uses it.
    assert_eq!(crate::config::spec("tracker.kind").unwrap().applies, Applies::Connect);
    let before = c.tracker().kind();
    c.import_settings_json(r#"{"tracker.kind": "raw"}"#).unwrap();
    assert_eq!(c.tracker().kind(), before);
    assert_eq!(c.config().choice(keys::TRACKER_KIND), "raw");
    assert!(c.snapshot().log.iter().any(|l| l.message.contains("next connect: tracker.kind")));
    let next = Core::new(CoreConfig { settings: Some(serde_json::json!({ "tracker.kind": "raw" })), ..Default::default() }).unwrap();
    assert_eq!(next.tracker().kind(), TrackerKind::Raw);
}

/// The watchdog's one default is the schema's.
#[test]
fn the_watchdog_default_is_the_schema_s() {
    let mut c = core();
    let schema = crate::config::spec("controller.watchdog_ms").unwrap().default;
    assert_eq!(schema, crate::config::DefaultValue::Int(200));
    assert_eq!(c.snapshot().watchdog.timeout_ms, 200.0);
}

#[test]
fn the_snapshot_shows_only_the_sensor_fields_that_were_streamed() {
    let mut c = connected();
    let s = c.snapshot();
    let sensors = s.sensors.as_object().expect("an object");
    for streamed in ["bump_left", "cliff_front_right", "wall", "virtual_wall", "play_button", "cargo_bay_analog", "oi_mode", "battery_temperature_c"] {
        assert!(sensors.contains_key(streamed), "{streamed} missing: {sensors:?}");
    }
    for never in ["wall_signal", "cliff_left_signal", "overcurrents", "song_number"] {
        assert!(!sensors.contains_key(never), "{never} is not streamed but shown: {sensors:?}");
    }
    // Before any frame there is nothing to show.
    assert!(core().snapshot().sensors.as_object().is_some_and(|m| m.is_empty()));
}

#[test]
fn maps_export_and_import_round_trip_into_a_new_core() {
    let mut c = connected();
    for k in 1..=50 {
        c.on_serial_bytes(&frame_bytes(&SensorFrame { distance_mm: 10, ..quiet_frame() }));
        c.tick(15.0 * k as f64);
    }
    assert!(c.heat().tile_count() > 0 && c.exploration().known_cells() > 0);
    let blob = c.export_maps();
    assert_eq!(c.export_maps(), blob, "the export is deterministic");
    let mut d = core();
    d.import_maps(&blob).unwrap();
    assert_eq!(d.export_maps(), blob);
    assert_eq!(d.heat().tiles_since(0), c.heat().tiles_since(0));
    for t in c.heat().tiles_since(0) {
        for ch in HeatChannel::ALL {
            assert_eq!(d.heat().tile_values(t.tx, t.ty, ch), c.heat().tile_values(t.tx, t.ty, ch));
        }
    }
    let cells = |c: &Core| {
        let mut v: Vec<_> = c.exploration().map().known_cells().collect();
        v.sort_by_key(|&(x, y, _)| (x, y));
        v
    };
    assert_eq!(cells(&d), cells(&c));
    assert_eq!(d.exploration().known_cells(), c.exploration().known_cells());
    let s = d.snapshot();
    assert_eq!(s.heat_version, c.heat().version());
    assert!(s.log.iter().any(|e| e.message.starts_with("maps imported:")));
}

#[test]
fn a_bad_map_blob_is_refused_and_changes_nothing() {
    let mut c = connected();
    for k in 1..=20 {
        c.on_serial_bytes(&frame_bytes(&SensorFrame { distance_mm: 10, ..quiet_frame() }));
        c.tick(15.0 * k as f64);
    }
    let before = c.export_maps();
    let e = c.import_maps(b"garbage").unwrap_err().to_string();
    assert!(e.starts_with("maps not imported: map blob is 7 bytes"), "{e}");
    let mut cut = before.clone();
    cut.truncate(before.len() / 2);
    assert!(c.import_maps(&cut).is_err());
    assert_eq!(c.export_maps(), before);
    // A blob from a core with another robot-map cell size is refused, naming both sizes.
    let other = Core::new(CoreConfig {
        settings: Some(serde_json::json!({ "spline_discovery.exploration_grid_size_mm": 50 })),
        ..Default::default()
    })
    .unwrap()
    .export_maps();
    let e = c.import_maps(&other).unwrap_err().to_string();
    assert!(e.contains("exploration map in the blob has cell size 50 mm but this core's is 100 mm"), "{e}");
    assert_eq!(c.export_maps(), before);
}

// ---- the Create 2 ------------------------------------------------------------------------------

fn create2_core() -> Core {
    Core::new(CoreConfig {
        start_pose: Some(Pose { x_mm: 1000.0, y_mm: 1000.0, heading_deg: 0.0 }),
        model: Model::Create2,
        ..Default::default()
    })
    .unwrap()
}

fn create2_frame_bytes(f: &SensorFrame) -> Vec<u8> {
    encode_stream_frame(&CREATE2_STREAM_PACKETS, f)
}

#[test]
fn both_models_streams_fit_their_links() {
    for model in Model::ALL {
        let b = Core::link_budget_for(model);
        println!("{model}: {} bytes per 15 ms frame, {:.1} % of {} baud", b.bytes_per_frame, b.share_of_link * 100.0, b.baud);
        assert!(b.share_of_link <= 0.70, "{model}: {:.1} % of the link", b.share_of_link * 100.0);
    }
    // 56 (the Create's) − 19/20 (6) − 33 (3) + 43/44 (6) + 45 (2) + 46–51 (18) + 52/53 (4) = 77.
    let b = Core::link_budget_for(Model::Create2);
    assert_eq!(b.bytes_per_frame, 77);
    assert!((b.share_of_link - 77.0 / 172.8).abs() < 1e-12);
}

#[test]
fn the_create_2_start_up_asks_for_its_own_stream() {
    let mut c = create2_core();
    let bytes = c.startup_bytes();
    let mut want = vec![128, 131, 148, CREATE2_STREAM_PACKETS.len() as u8];
    want.extend(CREATE2_STREAM_PACKETS.iter().map(|p| p.id()));
    assert_eq!(bytes, want);
    assert!(!bytes[4..].contains(&19) && !bytes[4..].contains(&20), "no distance/angle packets");
    assert_eq!(c.snapshot().model, "create2");
    assert_eq!(c.config().f64(keys::ROBOT_WHEEL_OFFSET_MM), 117.5, "the Create 2's 235 mm base");
}

#[test]
fn the_create_2_tracker_integrates_encoder_counts_across_the_wrap() {
    let mut c = create2_core();
    c.startup_bytes();
    let mpc = std::f64::consts::PI * 72.0 / 508.8;
    // Start just below +32767 so the counts wrap; 20 frames of 45 counts each, both wheels.
    let mut counts: i16 = 32_500;
    let mut f = SensorFrame { oi_mode: OiMode::Safe, ..Default::default() };
    for i in 0..21 {
        f.left_encoder_counts = counts;
        f.right_encoder_counts = counts;
        // Distance/angle packets are not streamed on the Create 2; garbage in them must not count.
        f.distance_mm = 999;
        c.on_serial_bytes(&create2_frame_bytes(&f));
        c.tick(15.0 * f64::from(i));
        counts = counts.wrapping_add(45);
    }
    let p = c.pose();
    let expect = 20.0 * 45.0 * mpc;
    assert!((p.x_mm - 1000.0 - expect).abs() < 1e-6, "drove {:.3} mm, expected {expect:.3}", p.x_mm - 1000.0);
    assert!(p.heading_deg.abs() < 1e-9);
    // A turn: left back, right forward by 100 counts → (200 · mpc / 235) rad counter-clockwise.
    f.left_encoder_counts = f.left_encoder_counts.wrapping_sub(100);
    f.right_encoder_counts = f.right_encoder_counts.wrapping_add(100);
    c.on_serial_bytes(&create2_frame_bytes(&f));
    c.tick(400.0);
    let turned = (200.0 * mpc / 235.0).to_degrees();
    assert!((c.pose().heading_deg - turned).abs() < 1e-6, "{} vs {turned}", c.pose().heading_deg);
    // A reconnect takes the next frame as the new baseline: no jump.
    c.startup_bytes();
    let before = c.pose();
    f.left_encoder_counts = 0;
    f.right_encoder_counts = 0;
    c.on_serial_bytes(&create2_frame_bytes(&f));
    c.tick(500.0);
    assert_eq!(c.pose(), before);
}

#[test]
fn the_light_bumper_is_the_create_2s_ir_range_and_stops_the_robot_in_the_buffer() {
    let mut c = create2_core();
    c.startup_bytes();
    let mut f = SensorFrame { oi_mode: OiMode::Safe, ..Default::default() };
    c.on_serial_bytes(&create2_frame_bytes(&f));
    c.tick(0.0);
    assert_eq!(c.snapshot().ir_range_mm, None, "nothing within reach");
    // 30 mm ahead on the centre-right sensor: inside the light bumper's 40 mm buffer.
    let mut s = [0u16; 6];
    s[3] = crate::light_bumper::mm_to_signal(30.0);
    f.set_light_bump_signals(s);
    c.set_joystick(0.0, 1.0).unwrap();
    c.on_serial_bytes(&create2_frame_bytes(&f));
    let out = c.tick(15.0);
    let r = c.snapshot().ir_range_mm.unwrap();
    // 30 mm out along the sensor's 12° ray is (165 + 30)·cos 12° − 165 beyond the front on the heading.
    let expect = 195.0 * 12f64.to_radians().cos() - 165.0;
    assert!((r - expect).abs() < 1.0, "{r} vs {expect}");
    assert!(c.controller().emergency_stop_reason().is_some(), "driving ahead into 30 mm stops");
    assert!(drives(&out).iter().all(|&w| w == (0, 0)), "{:?}", drives(&out));
}

#[test]
fn the_create_2_refuses_commands_it_lacks_and_names_a_wrong_model_stream() {
    // The session's commands exist on both models; a Create-only one is refused with a clear error.
    let e = Command::SendIr { byte: 1 }.encode_for(Model::Create2).unwrap_err();
    assert!(e.to_string().contains("does not exist on the iRobot Create 2"), "{e}");
    // A Create Core fed the Create 2's stream frames: not its layout, and the snapshot says which
    // model the robot looks like.
    let mut c = core();
    c.startup_bytes();
    for _ in 0..3 {
        c.on_serial_bytes(&create2_frame_bytes(&SensorFrame::default()));
    }
    let m = c.snapshot().model_mismatch.expect("mismatch named");
    assert!(m.contains("iRobot Create 2") && m.contains("115200"), "{m}");
    assert_eq!(c.snapshot().frames, 0);
}

/// A wall bit stuck on would line every path in the robot map with a wall that is not there. The Core
/// believes it until the robot has turned two whole turns with it on, says so in the log, and believes
/// it again once it has read off.
#[test]
fn a_wall_sensor_stuck_on_is_ignored_until_it_reads_off() {
    use crate::maps::exploration::Cell;
    let mut c = connected();
    let mut t = 0.0;
    let mut feed = |c: &mut Core, wall: bool, distance_mm: i16, angle_deg: i16| {
        t += 15.0;
        c.on_serial_bytes(&frame_bytes(&SensorFrame { wall, distance_mm, angle_deg, ..quiet_frame() }));
        c.tick(t);
    };
    let walls = |c: &Core| c.exploration().map().count(Cell::Obstacle);
    // The snapshot hands over the log lines since the last one.
    let mut log = Vec::new();
    let mut said = |c: &mut Core, level: LogLevel, text: &str| {
        log.extend(c.snapshot().log);
        log.iter().filter(|e| e.level == level && e.message.contains(text)).count()
    };
    let stuck = "wall sensor (packet 8) on through two whole turns";
    // Driving with the bit on: a wall to the right, believed.
    for _ in 0..20 {
        feed(&mut c, true, 20, 0);
    }
    let believed = walls(&c);
    assert!(believed >= 3, "{believed} wall cells along 400 mm");
    // Spinning with it still on: two whole turns, then the log says it is ignored.
    for _ in 0..71 {
        feed(&mut c, true, 0, 10);
    }
    assert_eq!(said(&mut c, LogLevel::Warning, stuck), 0, "710° is not yet two turns");
    feed(&mut c, true, 0, 10);
    assert_eq!(said(&mut c, LogLevel::Warning, stuck), 1);
    let at_stuck = walls(&c);
    for _ in 0..20 {
        feed(&mut c, true, 20, 0);
    }
    assert_eq!(walls(&c), at_stuck, "no wall marked while the bit is stuck");
    assert_eq!(said(&mut c, LogLevel::Warning, stuck), 1, "said once");
    // It reads off once: believed again.
    feed(&mut c, false, 0, 0);
    assert_eq!(said(&mut c, LogLevel::Info, "wall sensor reads off again"), 1);
    for _ in 0..20 {
        feed(&mut c, true, 20, 0);
    }
    assert!(walls(&c) > at_stuck, "believed again: {} wall cells, {at_stuck} before", walls(&c));
}
