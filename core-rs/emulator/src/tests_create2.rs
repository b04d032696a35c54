//! The emulated Create 2 against its OI specification (`docs/CREATE2-OI.md`): its opcodes, packets
//! 43–58 and groups, encoder counts against the analytic wheel travel, the light bumper against the
//! map's geometry, the Roomba 600 Home Base codes and Passive mode's five-minute sleep.

use super::*;
use crate::physical::TEST_ROOM_INNER_MM;
use emss_engine::light_bumper;
use emss_oi::{decode_query_reply, StreamEvent, StreamParser};

fn pose(x: f64, y: f64, h: f64) -> Pose {
    Pose { x_mm: x, y_mm: y, heading_deg: h }
}

fn create2(start: Pose) -> EmulatedCreate {
    create2_with(EmulatorConfig { start, ..EmulatorConfig::default() })
}

fn create2_with(config: EmulatorConfig) -> EmulatedCreate {
    EmulatedCreate::new(PhysicalMap::test_room(), EmulatorConfig { model: Model::Create2, ..config }).expect("free start pose")
}

fn run_ms(e: &mut EmulatedCreate, ms: u32) {
    for _ in 0..ms / 15 {
        e.advance(15.0);
    }
}

fn group_101(e: &mut EmulatedCreate) -> SensorFrame {
    e.write(&[142, 101]);
    let reply = e.advance(0.0);
    assert_eq!(reply.len(), 28, "group 101 is 28 bytes");
    let mut f = SensorFrame::default();
    decode_query_reply(&[Model::Create2.packet(101).unwrap()], &reply, &mut f).unwrap();
    f
}

#[test]
fn group_100_is_80_bytes_and_the_create_has_no_such_packet() {
    let mut e = create2(pose(2000.0, 2000.0, 0.0));
    e.write(&[128, 142, 100]);
    assert_eq!(e.advance(0.0).len(), 80);
    let mut c = EmulatedCreate::new(PhysicalMap::test_room(), EmulatorConfig { start: pose(2000.0, 2000.0, 0.0), ..EmulatorConfig::default() }).unwrap();
    c.write(&[128, 142, 100, 142, 43]);
    assert!(c.advance(0.0).is_empty(), "the original Create does not answer for 43 or 100");
}

#[test]
fn encoder_counts_are_wheel_travel_over_pi_72_by_508_8() {
    let mut e = create2(pose(1000.0, 2000.0, 0.0));
    e.write(&[128, 131]);
    let before = group_101(&mut e);
    // 200 mm/s for 3 s, noise off: 600 mm per wheel.
    e.write(&Command::drive_direct(200, 200).encode_for(Model::Create2).unwrap());
    run_ms(&mut e, 3000);
    e.write(&Command::drive_direct(0, 0).encode_for(Model::Create2).unwrap());
    let after = group_101(&mut e);
    let travelled = e.true_pose().x_mm - 1000.0;
    let counts = |a: i16, b: i16| f64::from(a.wrapping_sub(b));
    let expect = travelled / (std::f64::consts::PI * 72.0 / 508.8);
    for (name, got) in [("left", counts(after.left_encoder_counts, before.left_encoder_counts)), ("right", counts(after.right_encoder_counts, before.right_encoder_counts))] {
        assert!((got - expect).abs() <= 1.0, "{name}: {got} counts for {travelled:.1} mm (expected {expect:.1})");
    }
    assert!((travelled - 600.0).abs() < 20.0, "{travelled}");
}

#[test]
fn the_light_bumper_sees_the_wall_ahead_by_ray_casts() {
    // Facing the east wall, 60 mm between the bumper and the wall.
    let east = TEST_ROOM_INNER_MM.2;
    let cx = east - 165.0 - 60.0;
    let mut e = create2(pose(cx, 1500.0, 0.0));
    e.write(&[128]);
    let f = group_101(&mut e);
    let signals = f.light_bump_signals();
    for (i, a) in light_bumper::SENSOR_ANGLES_DEG.iter().enumerate() {
        // The sensor sits on the bumper at angle a and looks outward along a: the gap to a wall
        // perpendicular to the heading is (east − its x) / cos a, if that is within reach.
        let sx = cx + 165.0 * a.to_radians().cos();
        let gap = (east - sx) / a.to_radians().cos();
        let expected = light_bumper::mm_to_signal(gap);
        assert!((i32::from(signals[i]) - i32::from(expected)).abs() <= 2, "sensor {i} at {a}°: {} vs {expected} ({gap:.1} mm)", signals[i]);
    }
    assert!(signals[2] > 200 && signals[3] > 200, "the centre sensors see the wall 60 mm ahead: {signals:?}");
    assert_eq!(f.light_bumps()[2], signals[2] >= light_bumper::DETECT_SIGNAL);
    // In the middle of the room nothing is within 150 mm.
    let mut e = create2(pose(2000.0, 1500.0, 0.0));
    e.write(&[128]);
    assert_eq!(group_101(&mut e).light_bump_signals(), [0; 6]);
}

#[test]
fn the_roomba_600_home_base_codes_reach_omni_left_and_right() {
    // The test room's west-wall base, beams east; the robot on the centre line 1 m out, facing it.
    let base = pose(60.0, 1500.0, 0.0);
    let mut e = create2_with(EmulatorConfig { start: pose(1200.0, 1500.0, 180.0), dock: Some(base), ..EmulatorConfig::default() });
    e.write(&[128, 149, 3, 17, 52, 53]);
    let r = e.advance(0.0);
    assert_eq!(r.len(), 3);
    // Centred: red + green buoys → 172 on a Roomba 600 (the Create would say 252).
    assert_eq!(r[0], 172, "omni: {r:?}");
    for code in &r[1..] {
        assert!((161..=173).contains(code) && code & 0xF0 == 160, "side receivers see Roomba 600 codes: {r:?}");
    }
    // Close in: the force field bit (1) joins.
    e.set_pose(pose(400.0, 1500.0, 180.0)).unwrap();
    e.write(&[142, 17]);
    assert_eq!(e.advance(0.0), [173]);
    // No base: 0 on every receiver.
    e.set_home_base(None);
    e.write(&[149, 3, 17, 52, 53]);
    assert_eq!(e.advance(0.0), [0, 0, 0]);
}

#[test]
fn create_2_opcodes_do_what_its_spec_says() {
    let mut e = create2(pose(2000.0, 2000.0, 0.0));
    e.write(&[128, 131]);
    // Drive PWM: right 255 (full), left −255 → spin in place clockwise at the wheels' 500 mm/s.
    e.write(&[146, 0x00, 0xFF, 0xFF, 0x01]);
    let s = e.state();
    assert_eq!((s.requested_wheels.left_mm_s, s.requested_wheels.right_mm_s), (-500.0, 500.0));
    // 173 Stop: the OI stops, stream and all; Off until Start.
    e.write(&[148, 1, 7]);
    run_ms(&mut e, 60);
    e.write(&[173]);
    assert_eq!(e.mode(), OiMode::Off);
    assert!(e.state().stream_packets.is_empty());
    assert_eq!(e.state().requested_wheels, WheelSpeeds::default());
    assert!(e.advance(100.0).is_empty(), "no more frames after Stop");
    // 136 on the Create 2 is Max (no data byte): the 128 after it is Start, not a demo number.
    e.write(&[128, 136]);
    assert!(e.demo_running(), "Max cleaning runs");
    assert_eq!(e.mode(), OiMode::Passive);
    e.write(&[131]);
    assert!(!e.demo_running());
    // 7 Reset: the boot text, then Off.
    e.write(&[7]);
    let out = e.advance(0.0);
    assert!(String::from_utf8_lossy(&out).contains("bl-start"), "{out:?}");
    assert_eq!(e.mode(), OiMode::Off);
    // 152 Script does not exist: counted as a decode error, nothing stored.
    e.write(&[128, 152, 1, 131]);
    assert_eq!(e.state().script_len, 0);
    assert_eq!(e.mode(), OiMode::Safe, "the 131 after the bad opcode still runs");
}

#[test]
fn passive_mode_sleeps_after_five_minutes_without_a_command() {
    let mut e = create2(pose(2000.0, 2000.0, 0.0));
    e.write(&[128, 148, 1, 35]);
    run_ms(&mut e, 299_000);
    assert_eq!(e.mode(), OiMode::Passive, "awake before five minutes");
    run_ms(&mut e, 2_000);
    assert_eq!(e.mode(), OiMode::Off, "asleep after five minutes");
    assert!(e.advance(100.0).is_empty(), "a sleeping robot streams nothing");
    // A command now and then keeps it awake.
    e.write(&[128]);
    for _ in 0..10 {
        run_ms(&mut e, 60_000);
        e.write(&[142, 35]);
        let _ = e.advance(0.0);
    }
    assert_eq!(e.mode(), OiMode::Passive);
    // The original Create never sleeps.
    let mut c = EmulatedCreate::new(PhysicalMap::test_room(), EmulatorConfig { start: pose(2000.0, 2000.0, 0.0), ..EmulatorConfig::default() }).unwrap();
    c.write(&[128]);
    run_ms(&mut c, 400_000);
    assert_eq!(c.mode(), OiMode::Passive);
}

#[test]
fn a_create_2_streams_its_encoders_in_valid_frames() {
    let mut e = create2(pose(1000.0, 2000.0, 0.0));
    e.write(&[128, 131, 148, 3, 43, 44, 106, 145, 0, 100, 0, 100]);
    let bytes = e.advance(300.0);
    let mut p = StreamParser::expecting_on(Model::Create2, &[PacketId::LEFT_ENCODER_COUNTS, PacketId::RIGHT_ENCODER_COUNTS, PacketId::GROUP_106]);
    let frames: Vec<_> = p.push(&bytes).into_iter().filter_map(|ev| match ev {
        StreamEvent::Frame(f) => Some(f),
        StreamEvent::BadFrame { .. } => None,
    }).collect();
    assert!(frames.len() >= 19, "{} frames in 300 ms", frames.len());
    let first = frames.first().unwrap().sensors.left_encoder_counts;
    let last = frames.last().unwrap().sensors.left_encoder_counts;
    assert!(last.wrapping_sub(first) > 50, "the counts grow while it drives: {first} → {last}");
}
