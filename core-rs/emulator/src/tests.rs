//! Emulator tests against independent truth: the map's geometry, table 7-2, the OI spec's bytes and
//! behaviour, the analytic kinematics, the charger's constants (times as charge / current) and the
//! Spot spiral's closed form; the demos are checked against what the OI manual says they do.

use super::*;
use emss_engine::kinematics::exact_step;
use crate::physical::{test_room_rgba, TEST_ROOM_INNER_MM, TEST_ROOM_MM_PER_PX};
use emss_oi::{StreamEvent, StreamParser};

const EAST_WALL_MM: f64 = TEST_ROOM_INNER_MM.2;
const R: f64 = 165.0;

fn pose(x: f64, y: f64, h: f64) -> Pose {
    Pose { x_mm: x, y_mm: y, heading_deg: h }
}

fn emu_at(start: Pose) -> EmulatedCreate {
    emu_with(EmulatorConfig { start, ..EmulatorConfig::default() })
}

fn emu_with(config: EmulatorConfig) -> EmulatedCreate {
    EmulatedCreate::new(PhysicalMap::test_room(), config).expect("free start pose")
}

/// Start + Safe, as clients do.
fn safe(e: &mut EmulatedCreate) {
    e.write(&[128, 131]);
    assert_eq!(e.mode(), OiMode::Safe);
}

fn query(e: &mut EmulatedCreate, id: u8) -> Vec<u8> {
    e.write(&[142, id]);
    e.advance(0.0)
}

fn u16_of(b: &[u8]) -> u16 {
    u16::from_be_bytes([b[0], b[1]])
}

fn i16_of(b: &[u8]) -> i16 {
    i16::from_be_bytes([b[0], b[1]])
}

fn run_ms(e: &mut EmulatedCreate, ms: u32) {
    for _ in 0..ms / 15 {
        e.advance(15.0);
    }
}

#[test]
fn driving_into_a_wall_stops_at_it_with_both_bumps() {
    let mut e = emu_at(pose(2000.0, 2000.0, 0.0));
    safe(&mut e);
    e.write(&[137, 1, 44, 0x80, 0x00]); // 300 mm/s straight
    let m = PhysicalMap::test_room();
    for _ in 0..700 {
        e.advance(15.0);
        let p = e.true_pose();
        assert!(!m.disc_collides(p.x_mm, p.y_mm, R), "inside the wall at {p:?}");
        assert!(p.x_mm <= EAST_WALL_MM - R);
    }
    let p = e.true_pose();
    assert!((p.x_mm - (EAST_WALL_MM - R)).abs() < 1e-6, "stopped at {} not at the wall", p.x_mm);
    assert_eq!(p.y_mm, 2000.0);
    let b = query(&mut e, 7);
    assert_eq!(b, vec![0b11], "bump left and right");
    assert_eq!(e.collisions(), 1);
    assert!(e.state().stalled);
    // Overcurrent on both wheel motors while pushing (packet 14 bits 3 and 4).
    assert_eq!(query(&mut e, 14), vec![0b1_1000]);
    // Backing off releases the bumper.
    e.write(&[137, 0xFF, 0x38, 0x80, 0x00]); // −200 mm/s
    e.advance(30.0);
    assert_eq!(query(&mut e, 7), vec![0]);
    assert!(e.true_pose().x_mm < EAST_WALL_MM - R - 5.0);
}

#[test]
fn oblique_contact_presses_one_side() {
    // Heading 30° towards the north wall (inner face y = 40): the contact is on the robot's left.
    let mut e = emu_at(pose(2000.0, 400.0, 60.0));
    safe(&mut e);
    e.write(&[137, 0, 200, 0x80, 0x00]);
    run_ms(&mut e, 3000);
    assert!((e.true_pose().y_mm - (TEST_ROOM_INNER_MM.1 + R)).abs() < 1e-6);
    assert_eq!(query(&mut e, 7), vec![0b10], "left bump only");
    let mut e = emu_at(pose(2000.0, 400.0, 120.0));
    safe(&mut e);
    e.write(&[137, 0, 200, 0x80, 0x00]);
    run_ms(&mut e, 3000);
    assert_eq!(query(&mut e, 7), vec![0b01], "right bump only");
}

#[test]
fn ir_analog_matches_table_7_2() {
    for &(measured, analog) in ir_range::TABLE_7_2.iter() {
        // The sensor sits 90 mm ahead of the centre (165 mm front − 75 mm offset); the table's actual
        // distance = measured + 75 is from the sensor.
        let actual = measured + ir_range::SENSOR_OFFSET_MM;
        let x = EAST_WALL_MM - actual - (R - ir_range::SENSOR_OFFSET_MM);
        let mut e = emu_at(pose(x, 1500.0, 0.0));
        e.write(&[128]);
        let reply = query(&mut e, 33);
        let expected = if measured <= ir_range::SATURATION_MEASURED_MM { analog } else { ir_range::SATURATED_ANALOG };
        assert_eq!(u16_of(&reply), expected, "{measured} mm from the front");
        assert_eq!(ir_range::analog_to_front_mm(u16_of(&reply)).map(|d| d.round()), Some(measured.min(800.0)));
    }
    // Open space ahead: saturated.
    let mut e = emu_at(pose(500.0, 1500.0, 0.0));
    e.write(&[128]);
    assert_eq!(u16_of(&query(&mut e, 33)), ir_range::SATURATED_ANALOG);
}

#[test]
fn safe_mode_drops_to_passive_on_wheel_drop_full_does_not() {
    let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
    safe(&mut e);
    e.write(&[145, 0, 200, 0, 200]);
    run_ms(&mut e, 300);
    e.lift(true, false, false);
    let x_lifted = e.true_pose().x_mm;
    run_ms(&mut e, 300);
    assert_eq!(e.mode(), OiMode::Passive);
    assert_eq!(query(&mut e, 35), vec![1]);
    assert_eq!(query(&mut e, 7), vec![0b1000], "left wheel drop bit");
    assert_eq!(e.true_pose().x_mm, x_lifted, "stopped");
    assert_eq!(query(&mut e, 42), vec![0, 0], "requested left velocity reset");
    // Drive commands are now ignored (Passive).
    e.lift(false, false, false);
    e.write(&[145, 0, 200, 0, 200]);
    run_ms(&mut e, 300);
    assert_eq!(e.true_pose().x_mm, x_lifted);

    let mut f = emu_at(pose(1000.0, 1500.0, 0.0));
    f.write(&[128, 132]);
    f.write(&[145, 0, 200, 0, 200]);
    f.lift(false, false, true);
    run_ms(&mut f, 300);
    assert_eq!(f.mode(), OiMode::Full);
    assert_eq!(f.true_pose().x_mm, 1000.0, "lifted: the wheels spin, the robot stays");
    // The encoders still count the spinning wheels (as on the robot).
    assert!(i16_of(&query(&mut f, 19)) > 50);
}

#[test]
fn off_listens_for_start_only_and_passive_ignores_actuators() {
    let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
    assert_eq!(e.mode(), OiMode::Off);
    e.write(&[131, 142, 35]);
    assert_eq!(e.advance(0.0), Vec::<u8>::new(), "Off: no reply");
    assert_eq!(e.mode(), OiMode::Off);
    e.write(&[128]);
    assert_eq!(query(&mut e, 35), vec![1]);
    e.write(&[137, 0, 200, 0x80, 0x00]);
    run_ms(&mut e, 300);
    assert_eq!(e.true_pose().x_mm, 1000.0, "Passive ignores Drive");
    e.write(&[132]);
    assert_eq!(query(&mut e, 35), vec![3]);
}

#[test]
fn distance_and_angle_packets_sum_to_the_truth_with_noise_off() {
    let start = pose(1000.0, 1500.0, 0.0);
    let mut e = emu_at(start);
    safe(&mut e);
    let (mut sum_d, mut sum_a) = (0i64, 0i64);
    // A gentle curve (vL 150, vR 250) then straight, read with 149 2 19 20 every 45 ms.
    e.write(&[145, 0, 250, 0, 150]);
    for _ in 0..40 {
        e.advance(45.0);
        e.write(&[149, 2, 19, 20]);
        let r = e.advance(0.0);
        assert_eq!(r.len(), 4);
        sum_d += i64::from(i16_of(&r[0..2]));
        sum_a += i64::from(i16_of(&r[2..4]));
    }
    // 1.8 s of the curve: truth from the closed-form kinematics.
    let truth = exact_step(start, WheelSpeeds::new(150.0, 250.0), 1800.0, 258.0);
    assert!((e.true_pose().x_mm - truth.x_mm).abs() < 1e-6 && (e.true_pose().y_mm - truth.y_mm).abs() < 1e-6);
    let true_turn = (100.0 / 258.0 * 1.8f64).to_degrees();
    assert!((sum_d as f64 - 360.0).abs() < 1.0, "distance sum {sum_d} vs 360 mm");
    assert!((sum_a as f64 - true_turn).abs() < 1.0, "angle sum {sum_a} vs {true_turn:.2}°");
    assert!((e.path_mm() - 360.0).abs() < 1e-9);
    // Naming distance twice in one list reads the movement once.
    e.advance(100.0);
    e.write(&[149, 3, 19, 2, 19]);
    let r = e.advance(0.0);
    assert_eq!(r.len(), 2 + 6 + 2);
    assert_eq!(i16_of(&r[0..2]), 20, "100 ms at 200 mm/s");
    assert_eq!(i16_of(&r[4..6]), 0, "group 2's distance (17, 18, 19, 20): already read");
    assert!(i16_of(&r[6..8]) > 0, "group 2's angle: first read of the turn");
    assert_eq!(i16_of(&r[8..10]), 0);
}

#[test]
fn stream_frames_every_15_ms_with_valid_checksums() {
    let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
    safe(&mut e);
    e.write(&[148, 2, 6, 19]); // group 6 plus distance again
    let mut parser = StreamParser::new();
    let mut frame_times = Vec::new();
    let mut raw = Vec::new();
    for ms in 1..=300u32 {
        let b = e.advance(1.0);
        if !b.is_empty() {
            frame_times.push(ms);
            for ev in parser.push(&b) {
                assert!(matches!(ev, StreamEvent::Frame(_)), "bad frame {ev:?}");
            }
            raw.push(b);
        }
    }
    assert_eq!(frame_times, (1..=20).map(|k| 15 * k).collect::<Vec<_>>());
    for f in &raw {
        // Header 19, n = 1 + 52 + 1 + 2, checksum: the byte sum including header and checksum is 0.
        assert_eq!(f[0], 19);
        assert_eq!(f[1], 56);
        assert_eq!(f.len(), 3 + 56);
        assert_eq!(f.iter().fold(0u8, |s, &b| s.wrapping_add(b)), 0);
    }
    assert_eq!(parser.stats().frames, 20);
    // 59 bytes fit the ~86 a 15 ms slot carries at 57600 baud; group 6 twice (109) does not.
    assert!(e.state().stream_fits_link);
    let mut g = emu_at(pose(1000.0, 1500.0, 0.0));
    g.write(&[128, 148, 2, 6, 6]);
    assert!(!g.state().stream_fits_link);
    // Pause stops frames, resume restarts them 15 ms later.
    e.write(&[150, 0]);
    assert!(e.advance(100.0).is_empty());
    e.write(&[150, 1]);
    assert!(e.advance(14.0).is_empty());
    assert_eq!(e.advance(1.0).len(), 59);
}

#[test]
fn battery_drains_driving_and_charges_on_the_dock() {
    // Home Base on the west wall, beams pointing east; the robot approaches facing the base (heading
    // 180°) along its centre line.
    let dock = pose(60.0, 1500.0, 0.0);
    let mut e = emu_with(EmulatorConfig { start: pose(1000.0, 1500.0, 180.0), dock: Some(dock), ..EmulatorConfig::default() });
    safe(&mut e);
    let charge0 = u16_of(&query(&mut e, 25));
    assert_eq!(u16_of(&query(&mut e, 26)), 3000);
    e.write(&[137, 0, 200, 0x80, 0x00]);
    let mut seen_ir = Vec::new();
    let mut driving_current_ma = 0;
    for i in 0..400 {
        e.advance(15.0);
        if i == 10 {
            driving_current_ma = i16_of(&query(&mut e, 23));
        }
        let ir = query(&mut e, 17)[0];
        if seen_ir.last() != Some(&ir) {
            seen_ir.push(ir);
        }
        if e.mode() == OiMode::Passive {
            break;
        }
    }
    // On the centre line: both buoys, then the force field too as it gets within 600 mm.
    assert_eq!(seen_ir, vec![252, 254]);
    assert_eq!(e.mode(), OiMode::Passive, "plugging into the Home Base drops Safe to Passive");
    assert!(e.state().docked);
    assert_eq!(query(&mut e, 34), vec![0b10], "Home Base charging source");
    assert_eq!(driving_current_ma, -1000, "driving at 200 mm/s draws 1 A (report 3.4.2: 3 h of 3000 mAh)");
    let charge_driving = e.state().battery_charge_mah;
    assert!(charge_driving < f64::from(charge0) - 0.5, "drained while driving");
    run_ms(&mut e, 60_000);
    assert_eq!(query(&mut e, 21), vec![2], "charging state: full charging");
    assert!(i16_of(&query(&mut e, 23)) > 1000, "charging current");
    let gained = e.state().battery_charge_mah - charge_driving;
    // The charger waits 2 s, then covers the load and puts 1.5 A into the pack: 58 s × 1.5 A.
    let expected = battery::FAST_CHARGE_MA * (60.0 - battery::WAITING_MS / 1000.0) / 3600.0;
    assert!((gained - expected).abs() < 0.01, "a minute on the base gains {expected} mAh, got {gained}");
}

#[test]
fn idle_drains_less_than_driving() {
    let mut idle = emu_at(pose(1000.0, 1500.0, 0.0));
    safe(&mut idle);
    let mut drive = emu_at(pose(1000.0, 1500.0, 90.0));
    safe(&mut drive);
    drive.write(&[145, 0xFF, 0x38, 0, 200]); // turn in place at 200 mm/s per wheel
    run_ms(&mut idle, 3000);
    run_ms(&mut drive, 3000);
    let used = |e: &EmulatedCreate| 2700.0 - e.state().battery_charge_mah;
    assert!((used(&idle) - 200.0 * 3.0 / 3600.0).abs() < 1e-3);
    assert!((used(&drive) - 1000.0 * 3.0 / 3600.0).abs() < 1e-3);
}

#[test]
fn drive_bytes_from_the_spec() {
    // 137 255 56 1 244: −200 mm/s on a 500 mm radius (the OI manual's example).
    let mut e = emu_at(pose(2000.0, 1500.0, 0.0));
    safe(&mut e);
    e.write(&[137, 255, 56, 1, 244]);
    e.write(&[149, 4, 39, 40, 41, 42]);
    let r = e.advance(0.0);
    assert_eq!(i16_of(&r[0..2]), -200);
    assert_eq!(i16_of(&r[2..4]), 500);
    assert_eq!(i16_of(&r[4..6]), -252, "right wheel −200·629/500");
    assert_eq!(i16_of(&r[6..8]), -148, "left wheel −200·371/500");
    // Moving backwards on a left-hand radius: after 1 s the heading rose by (vR − vL)/258 rad.
    run_ms(&mut e, 990);
    let turned = e.true_pose().heading_deg;
    let expected = ((-251.6 + 148.4) / 258.0 * 0.99f64).to_degrees();
    assert!((turned - expected).abs() < 1e-6, "{turned} vs {expected}");
}

#[test]
fn drive_direct_is_right_first_and_clamped() {
    let mut e = emu_at(pose(2000.0, 1500.0, 0.0));
    safe(&mut e);
    e.write(&[145, 0x02, 0x58, 0xFD, 0xA8]); // right +600, left −600
    assert_eq!(e.state().requested_wheels, WheelSpeeds::new(-500.0, 500.0));
    run_ms(&mut e, 150);
    assert!(e.true_pose().heading_deg > 0.0, "right wheel forward turns counter-clockwise");
    assert_eq!((e.true_pose().x_mm, e.true_pose().y_mm), (2000.0, 1500.0));
}

#[test]
fn group_6_reply_is_52_bytes_and_decodes() {
    let mut e = emu_with(EmulatorConfig { start: pose(1000.0, 1500.0, 0.0), ..EmulatorConfig::default() });
    safe(&mut e);
    let r = query(&mut e, 6);
    assert_eq!(r.len(), 52);
    let mut f = SensorFrame::default();
    oi::decode_query_reply(&[PacketId::new(6).unwrap()], &r, &mut f).unwrap();
    assert_eq!(f.oi_mode, OiMode::Safe);
    assert_eq!(f.battery_capacity_mah, 3000);
    assert_eq!(f.ir_byte, 255);
    assert_eq!(f.cargo_bay_analog, ir_range::SATURATED_ANALOG);
}

#[test]
fn wait_time_and_scripts() {
    // Drive 200 mm/s, wait 1.0 s, stop: 200 mm.
    let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
    safe(&mut e);
    e.write(&[137, 0, 200, 0x80, 0x00, 155, 10, 137, 0, 0, 0, 0]);
    run_ms(&mut e, 3000);
    assert!((e.true_pose().x_mm - 1200.0).abs() < 1e-6, "{}", e.true_pose().x_mm);
    // The same as a script, with Wait Distance: drives exactly 150 mm (to within one sub-step).
    let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
    safe(&mut e);
    let script = [137, 0, 100, 0x80, 0x00, 156, 0, 150, 137, 0, 0, 0, 0];
    let mut bytes = vec![152, script.len() as u8];
    bytes.extend_from_slice(&script);
    e.write(&bytes);
    e.write(&[154]);
    let shown = e.advance(0.0);
    assert_eq!(shown[0] as usize, script.len());
    assert_eq!(&shown[1..], &script);
    e.write(&[153]);
    run_ms(&mut e, 3000);
    let moved = e.true_pose().x_mm - 1000.0;
    assert!((150.0..150.0 + 1.5 + 1e-9).contains(&moved), "moved {moved}");
}

#[test]
fn a_looping_script_neither_hangs_nor_starves_the_client() {
    let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
    safe(&mut e);
    // Script: toggle the Play LED twice, then play itself again — forever.
    let script = [139, 2, 0, 0, 139, 0, 0, 0, 153];
    let mut bytes = vec![152, script.len() as u8];
    bytes.extend_from_slice(&script);
    bytes.push(153);
    e.write(&bytes);
    e.advance(150.0);
    assert!(e.state().queued_commands > 0, "still looping");
    // A query sent meanwhile is answered between two passes, within the next millisecond.
    e.write(&[142, 35]);
    assert_eq!(e.advance(1.0), vec![2]);
    // Start breaks nothing: the loop goes on in Passive, where LEDs are refused and counted.
    e.write(&[128]);
    let ignored = e.state().ignored_commands;
    e.advance(150.0);
    assert!(e.state().ignored_commands > ignored);
}

#[test]
fn songs_and_leds_are_readable() {
    let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
    safe(&mut e);
    e.write(&[140, 3, 2, 60, 32, 62, 32]); // song 3: two half-second notes
    e.write(&[141, 3, 139, 10, 128, 255]);
    assert_eq!(query(&mut e, 37), vec![1]);
    assert_eq!(query(&mut e, 36), vec![3]);
    let s = e.state();
    assert_eq!(s.leds, Leds { play: true, advance: true, power_color: 128, power_intensity: 255 });
    assert_eq!(s.songs_defined, vec![3]);
    run_ms(&mut e, 990);
    assert_eq!(query(&mut e, 37), vec![1]);
    e.advance(15.0);
    assert_eq!(query(&mut e, 37), vec![0]);
}

#[test]
fn cliffs_stop_safe_mode_and_swallow_full_mode() {
    // The test room with a red cliff band x 2000…2400 across the room.
    let (w, h, mut rgba) = test_room_rgba();
    for row in 2..h - 2 {
        for col in 100..120 {
            let i = ((row * w + col) * 4) as usize;
            rgba[i..i + 4].copy_from_slice(&[255, 0, 0, 255]);
        }
    }
    let map = || PhysicalMap::from_rgba_with_cliffs(w, h, &rgba, TEST_ROOM_MM_PER_PX, Some([255, 0, 0, 255])).unwrap();
    let mut e = EmulatedCreate::new(map(), EmulatorConfig { start: pose(1500.0, 1500.0, 0.0), ..EmulatorConfig::default() }).unwrap();
    safe(&mut e);
    e.write(&[137, 0, 200, 0x80, 0x00]);
    run_ms(&mut e, 5000);
    assert_eq!(e.mode(), OiMode::Passive);
    assert!(!e.state().fallen);
    let x = e.true_pose().x_mm;
    assert!(x < 2000.0 - 140.0 && x > 2000.0 - 160.0, "stopped with the front sensors just over the edge: {x}");
    assert_eq!(query(&mut e, 10), vec![1], "front left cliff");
    assert_eq!(u16_of(&query(&mut e, 29)), body::CLIFF_SIGNAL_DROP);

    let mut f = EmulatedCreate::new(map(), EmulatorConfig { start: pose(1500.0, 1500.0, 0.0), ..EmulatorConfig::default() }).unwrap();
    f.write(&[128, 132, 137, 0, 200, 0x80, 0x00]);
    run_ms(&mut f, 5000);
    assert!(f.state().fallen);
    assert_eq!(query(&mut f, 7)[0] & 0b1_0000, 0b1_0000, "caster dropped into the cliff");
    assert!(f.true_pose().x_mm < 2000.0);
}

#[test]
fn deterministic_per_seed() {
    let run = |seed: u64| {
        let mut e = emu_with(EmulatorConfig { start: pose(1000.0, 1500.0, 0.0), seed, noise: true, ..EmulatorConfig::default() });
        safe(&mut e);
        e.write(&[148, 3, 19, 20, 33, 145, 0, 250, 0, 150]);
        let mut all = Vec::new();
        for _ in 0..100 {
            all.extend(e.advance(15.0));
        }
        all
    };
    assert_eq!(run(7), run(7));
    assert_ne!(run(7), run(8));
}

#[test]
fn noise_model_under_reports_like_table_7_1() {
    let mut e = emu_with(EmulatorConfig { start: pose(500.0, 1500.0, 0.0), noise: true, ..EmulatorConfig::default() });
    safe(&mut e);
    e.write(&[137, 1, 44, 0x80, 0x00]); // 300 mm/s
    let mut reported = 0i64;
    for _ in 0..200 {
        e.advance(15.0);
        reported += i64::from(i16_of(&query(&mut e, 19)));
    }
    let ratio = reported as f64 / e.path_mm();
    assert!((ratio - 2354.0 / 2983.0).abs() < 0.02, "reported/actual {ratio:.3} at 300 mm/s");
}

#[test]
fn bad_input_never_panics_and_is_counted() {
    let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
    e.write(&[128, 0, 1, 2, 255, 133, 146]);
    assert!(e.state().decode_errors >= 5);
    assert!(e.advance(f64::NAN).is_empty());
    assert!(e.advance(-5.0).is_empty());
    assert!(e.set_pose(pose(0.0, 0.0, 0.0)).is_err());
    let err = EmulatedCreate::new(PhysicalMap::test_room(), EmulatorConfig { start: pose(3000.0, 1000.0, 0.0), ..EmulatorConfig::default() });
    let msg = err.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(msg.contains("3000.0") && msg.contains("obstacle"), "{msg}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// Any byte soup: no panic, the robot never ends up inside a wall.
    #[test]
    fn random_bytes_never_break_it(bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..400), steps in 1usize..40) {
        let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
        e.write(&[128, 132]);
        let m = PhysicalMap::test_room();
        for chunk in bytes.chunks(17) {
            e.write(chunk);
            for _ in 0..steps {
                let _ = e.advance(15.0);
            }
            let p = e.true_pose();
            proptest::prop_assert!(!m.disc_collides(p.x_mm, p.y_mm, R));
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
    /// Driving straight from anywhere in any direction ends touching something: the final pose is
    /// free, and 0.01 mm further along the heading the body would overlap an obstacle.
    #[test]
    fn straight_runs_end_at_contact(x in 200.0f64..3800.0, y in 200.0f64..2800.0, h in -180.0f64..180.0) {
        let m = PhysicalMap::test_room();
        proptest::prop_assume!(!m.disc_collides(x, y, R));
        let mut e = emu_at(pose(x, y, h));
        e.write(&[128, 132, 137, 1, 244, 0x80, 0x00]); // 500 mm/s
        run_ms(&mut e, 12_000);
        let p = e.true_pose();
        proptest::prop_assert!(!m.disc_collides(p.x_mm, p.y_mm, R));
        let f = emss_engine::geometry::forward(p.heading_deg);
        proptest::prop_assert!(m.disc_collides(p.x_mm + f.x * 0.01, p.y_mm + f.y * 0.01, R), "not at contact: {p:?}");
        proptest::prop_assert!((p.heading_deg - emss_engine::geometry::normalize_deg(h)).abs() < 1e-9, "a straight run keeps its heading");
        proptest::prop_assert_eq!(e.collisions(), 1);
    }
}

// ---- charging and the built-in demos ---------------------------------------------------------------

/// The Home Base of these tests: on the test room's west wall, beams pointing east (as in
/// `home_base`'s own tests). Its charge point is at (260, 1500).
const BASE: Pose = Pose { x_mm: 60.0, y_mm: 1500.0, heading_deg: 0.0 };

/// Run a Cover and Dock (143) from `start` for at most `max_s` simulated seconds, checking every
/// step that the body never overlaps a wall. Returns the time it took to end on the contacts.
fn cover_and_dock_from(start: Pose, seed: u64, max_s: f64) -> Option<f64> {
    cover_and_dock_with(start, BASE, seed, max_s)
}

fn cover_and_dock_with(start: Pose, base: Pose, seed: u64, max_s: f64) -> Option<f64> {
    let mut e = emu_with(EmulatorConfig { start, seed, dock: Some(base), ..EmulatorConfig::default() });
    e.write(&[128, 143]);
    assert!(e.demo_running());
    let m = PhysicalMap::test_room();
    let steps = (max_s * 1000.0 / 15.0) as u32;
    for _ in 0..steps {
        e.advance(15.0);
        let p = e.true_pose();
        assert!(!m.disc_collides(p.x_mm, p.y_mm, R), "inside a wall at {p:?}");
        if !e.demo_running() {
            break;
        }
    }
    if e.docked() && !e.demo_running() {
        assert_eq!(e.mode(), OiMode::Passive);
        assert_eq!(e.state().wheels, WheelSpeeds::default(), "stopped on the contacts");
        Some(e.time_ms() / 1000.0)
    } else {
        eprintln!("no dock from {start:?}: ended at {:?} demo {:?}", e.true_pose(), e.state().demo);
        None
    }
}

#[test]
fn cover_and_dock_docks_from_starts_in_view() {
    // Distances 0.6–1.6 m, on and off the centre line, facing the base, across and away.
    let starts = [
        pose(1400.0, 1500.0, 180.0),
        pose(1300.0, 1200.0, 90.0),
        pose(900.0, 1900.0, -30.0),
        pose(1800.0, 1000.0, 0.0),
        pose(700.0, 1250.0, 135.0),
    ];
    for (i, &start) in starts.iter().enumerate() {
        let t = cover_and_dock_from(start, 1 + i as u64, 600.0);
        eprintln!("143 from {start:?}: docked after {t:?} s");
        assert!(t.is_some(), "143 did not dock from {start:?}");
    }
}

/// A measurement, not a check (`cargo test -p emss-emulator sweep -- --ignored --nocapture`): Cover
/// and Dock from a grid of starts (every 480 mm, three headings) for a base on each of the room's
/// walls, with the share that docked within 20 simulated minutes and the median and worst times.
#[test]
#[ignore]
fn sweep_cover_and_dock() {
    let m = PhysicalMap::test_room();
    for base in [BASE, pose(2000.0, 2940.0, 90.0), pose(3940.0, 2000.0, 180.0), pose(1000.0, 60.0, -90.0)] {
        let (mut n, mut times) = (0, Vec::new());
        for xi in 0..8u32 {
            for yi in 0..6u32 {
                for hi in 0..3u32 {
                    let p = pose(300.0 + 480.0 * f64::from(xi), 300.0 + 480.0 * f64::from(yi), -163.0 + 120.0 * f64::from(hi));
                    let near_base = ((p.x_mm - base.x_mm).powi(2) + (p.y_mm - base.y_mm).powi(2)).sqrt() < 400.0;
                    if m.disc_collides(p.x_mm, p.y_mm, R + 5.0) || near_base {
                        continue;
                    }
                    n += 1;
                    if let Some(t) = cover_and_dock_with(p, base, u64::from(xi * 100 + yi * 10 + hi), 1200.0) {
                        times.push(t);
                    }
                }
            }
        }
        times.sort_by(f64::total_cmp);
        let median = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
        let worst = times.last().copied().unwrap_or(f64::NAN);
        eprintln!("base {base:?}: {}/{n} docked, median {median:.0} s, worst {worst:.0} s", times.len());
    }
}

#[test]
fn cover_and_dock_docks_to_a_base_on_another_wall() {
    // On the south wall (inner face y = 2960), beams pointing up the screen (north).
    let base = pose(2000.0, 2940.0, 90.0);
    for (i, start) in [pose(2000.0, 1800.0, -90.0), pose(1500.0, 2000.0, 0.0), pose(2600.0, 1500.0, 180.0)].into_iter().enumerate() {
        let t = cover_and_dock_with(start, base, 10 + i as u64, 900.0);
        eprintln!("143 from {start:?} to the south wall's base: docked after {t:?} s");
        assert!(t.is_some(), "143 did not dock from {start:?}");
    }
}

#[test]
fn cover_and_dock_finds_a_base_out_of_view_by_covering() {
    // The far corner: 3.6 m from the base, beyond the buoys' 2.5 m.
    let start = pose(3500.0, 2500.0, 90.0);
    let e = emu_with(EmulatorConfig { start, dock: Some(BASE), ..EmulatorConfig::default() });
    assert_eq!(e.state().ir_byte, 255, "nothing received at the start");
    let t = cover_and_dock_from(start, 1, 1200.0);
    eprintln!("143 from {start:?} (out of view): docked after {t:?} s");
    assert!(t.is_some());
}

#[test]
fn cover_and_dock_is_deterministic_per_seed() {
    let run = |seed| {
        let mut e = emu_with(EmulatorConfig { start: pose(3500.0, 2500.0, 90.0), seed, dock: Some(BASE), ..EmulatorConfig::default() });
        e.write(&[128, 143]);
        run_ms(&mut e, 40_000);
        e.true_pose()
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6), "the bounce angles come from the seeded generator");
}

/// Charge as the robot sits on the contacts from `initial_mah`, Passive (Start only).
fn on_the_base(initial_mah: f64) -> EmulatedCreate {
    let base = home_base::HomeBase { pose: BASE };
    let mut e = emu_with(EmulatorConfig { start: base.docked_pose(), dock: Some(BASE), initial_charge_mah: initial_mah, ..EmulatorConfig::default() });
    assert!(e.docked());
    e.write(&[128]);
    e
}

#[test]
fn charge_states_over_the_wire() {
    // Just below the reconditioning threshold (150 mAh): 10 mAh to go at the low current.
    let threshold_mah = battery::RECONDITION_BELOW_SOC * battery::CAPACITY_MAH;
    let mut e = on_the_base(threshold_mah - 10.0);
    assert_eq!(query(&mut e, 34), vec![0b10], "packet 34: Home Base bit");
    assert_eq!(e.charging_sources(), 0b10);
    run_ms(&mut e, 1005);
    assert_eq!(query(&mut e, 21), vec![4], "waiting just after contact");
    assert_eq!(i16_of(&query(&mut e, 23)), 0);
    run_ms(&mut e, 2010);
    assert_eq!(query(&mut e, 21), vec![1], "reconditioning a nearly empty pack");
    assert_eq!(i16_of(&query(&mut e, 23)), battery::RECONDITION_CHARGE_MA as i16);
    // 10 mAh at 300 mA: 120 s, then full charging at 1.5 A.
    let recon_ms = 10.0 / battery::RECONDITION_CHARGE_MA * 3_600_000.0;
    run_ms(&mut e, (recon_ms - 1005.0) as u32);
    assert_eq!(query(&mut e, 21), vec![1]);
    run_ms(&mut e, 2010);
    assert_eq!(query(&mut e, 21), vec![2], "fast charging above the threshold");
    assert_eq!(i16_of(&query(&mut e, 23)), battery::FAST_CHARGE_MA as i16);
    let c0 = u16_of(&query(&mut e, 25));
    run_ms(&mut e, 60_000);
    assert_eq!(u16_of(&query(&mut e, 25)), c0 + 25, "a minute at 1.5 A: packet 25 climbs 25 mAh");
    // The internal charger too: both bits.
    e.set_internal_charger(true);
    assert_eq!(query(&mut e, 34), vec![0b11]);
    assert_eq!(e.charging_sources(), 0b11);
    // Entering Safe on the base stops charging (the OI manual); the pack discharges again.
    e.write(&[131]);
    e.advance(15.0);
    assert_eq!(e.mode(), OiMode::Safe, "Safe entered on the base stays Safe");
    assert_eq!(query(&mut e, 21), vec![0]);
    assert!(i16_of(&query(&mut e, 23)) < 0);
    let c1 = e.battery_charge_mah();
    run_ms(&mut e, 30_000);
    assert!(e.battery_charge_mah() < c1, "no charging in Safe");
    // Full does not charge either; Passive does again, after the charger's wait.
    e.write(&[132]);
    run_ms(&mut e, 3000);
    assert_eq!(query(&mut e, 21), vec![0]);
    e.write(&[128]);
    run_ms(&mut e, 3015);
    assert_eq!(query(&mut e, 21), vec![2]);
}

#[test]
fn charge_from_10_to_100_percent_takes_capacity_times_0_9_over_the_fast_current() {
    let cap = battery::CAPACITY_MAH;
    let mut e = on_the_base(0.1 * cap);
    let mut t_ms = 0.0;
    while e.battery_charge_mah() < cap && t_ms < 4.0 * 3_600_000.0 {
        e.advance(1000.0);
        t_ms += 1000.0;
    }
    let expected_ms = battery::WAITING_MS + 0.9 * cap / battery::FAST_CHARGE_MA * 3_600_000.0;
    // Polled once a second; each 15 ms step decides its state from the charge it starts with.
    assert!((t_ms - expected_ms).abs() <= 1000.0 + 15.0, "10→100 % in {t_ms} ms, expected {expected_ms} ms");
    eprintln!("10→100 % on the base: {:.0} s", t_ms / 1000.0);
    e.advance(1000.0);
    assert_eq!(query(&mut e, 21), vec![3], "trickle once full");
    assert_eq!(i16_of(&query(&mut e, 23)), battery::TRICKLE_MA as i16);
    assert_eq!(u16_of(&query(&mut e, 25)), 3000);
}

#[test]
fn full_mode_on_the_base_neither_drops_nor_charges() {
    let base = home_base::HomeBase { pose: BASE };
    let mut start = base.docked_pose();
    start.x_mm += 100.0; // 100 mm short of the contacts, facing them
    let mut e = emu_with(EmulatorConfig { start, dock: Some(BASE), ..EmulatorConfig::default() });
    e.write(&[128, 132, 137, 0, 50, 0x80, 0x00]);
    for _ in 0..200 {
        e.advance(15.0);
        if e.docked() {
            break;
        }
    }
    assert!(e.docked());
    e.write(&[137, 0, 0, 0, 0]);
    run_ms(&mut e, 3000);
    assert_eq!(e.mode(), OiMode::Full, "Full has no reaction to the charger");
    assert_eq!(query(&mut e, 34), vec![0b10]);
    assert_eq!(query(&mut e, 21), vec![0]);
}

#[test]
fn an_empty_pack_turns_the_robot_off_and_stops_it() {
    let mut e = emu_with(EmulatorConfig { start: pose(1000.0, 1500.0, 0.0), initial_charge_mah: 0.2, ..EmulatorConfig::default() });
    safe(&mut e);
    e.write(&[137, 0, 200, 0x80, 0x00]);
    run_ms(&mut e, 3000);
    assert!(e.battery_empty());
    assert_eq!(e.mode(), OiMode::Off);
    let x = e.true_pose().x_mm;
    run_ms(&mut e, 1000);
    assert_eq!(e.true_pose().x_mm, x, "motors stopped");
    // 0.2 mAh at 1 A lasts 0.72 s: 144 mm at 200 mm/s (to one step).
    assert!((x - 1000.0 - 144.0).abs() < 3.1, "{x}");
    // A demo stops too.
    let mut d = emu_with(EmulatorConfig { start: pose(1000.0, 1500.0, 0.0), initial_charge_mah: 0.2, ..EmulatorConfig::default() });
    d.write(&[128, 135]);
    run_ms(&mut d, 3000);
    assert_eq!(d.mode(), OiMode::Off);
    assert!(!d.demo_running());
}

#[test]
fn cover_drives_bounces_and_reports_its_wheels() {
    let m = PhysicalMap::test_room();
    let mut e = emu_with(EmulatorConfig { start: pose(1000.0, 1500.0, 0.0), seed: 4, ..EmulatorConfig::default() });
    e.write(&[128, 135]);
    assert_eq!(e.state().demo.as_deref(), Some("cover"));
    e.advance(15.0);
    // Straight at 250 mm/s, as if it had sent Drive 250 straight: packets 39–42.
    e.write(&[149, 4, 39, 40, 41, 42]);
    let r = e.advance(0.0);
    assert_eq!((i16_of(&r[0..2]), i16_of(&r[2..4]), i16_of(&r[4..6]), i16_of(&r[6..8])), (250, i16::MIN, 250, 250));
    let (mut min_x, mut max_x, mut min_y, mut max_y) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for _ in 0..(180_000 / 15) {
        e.advance(15.0);
        let p = e.true_pose();
        assert!(!m.disc_collides(p.x_mm, p.y_mm, R), "inside a wall at {p:?}");
        assert_eq!(e.mode(), OiMode::Passive, "a demo runs in Passive");
        (min_x, max_x, min_y, max_y) = (min_x.min(p.x_mm), max_x.max(p.x_mm), min_y.min(p.y_mm), max_y.max(p.y_mm));
    }
    assert!(e.demo_running(), "cover goes on until stopped");
    assert!(e.collisions() >= 10, "bounced {} times", e.collisions());
    assert!(e.path_mm() > 30_000.0, "{} mm in 3 min", e.path_mm());
    // It reaches all four walls' neighbourhoods (within 100 mm of touching).
    let (x0, y0, x1, y1) = TEST_ROOM_INNER_MM;
    assert!(min_x < x0 + R + 100.0 && max_x > x1 - R - 100.0 && min_y < y0 + R + 100.0 && max_y > y1 - R - 100.0, "x {min_x}…{max_x}, y {min_y}…{max_y}");
    // Demo 255 stops it where it is.
    e.write(&[136, 255]);
    e.advance(15.0);
    assert!(!e.demo_running());
    let p = e.true_pose();
    run_ms(&mut e, 1000);
    assert_eq!(e.true_pose(), p);
    assert_eq!(query(&mut e, 39), vec![0, 0]);
}

#[test]
fn cover_backs_off_a_cliff() {
    // A red cliff band x 2000…2400 across the room; Passive has no Safe reflex, the demo must stop.
    let (w, h, mut rgba) = test_room_rgba();
    for row in 2..h - 2 {
        for col in 100..120 {
            let i = ((row * w + col) * 4) as usize;
            rgba[i..i + 4].copy_from_slice(&[255, 0, 0, 255]);
        }
    }
    let map = PhysicalMap::from_rgba_with_cliffs(w, h, &rgba, TEST_ROOM_MM_PER_PX, Some([255, 0, 0, 255])).unwrap();
    let mut e = EmulatedCreate::new(map, EmulatorConfig { start: pose(1500.0, 1500.0, 0.0), ..EmulatorConfig::default() }).unwrap();
    e.write(&[128, 135]);
    for _ in 0..(120_000 / 15) {
        e.advance(15.0);
        assert!(!e.fallen(), "went over the edge at {:?}", e.true_pose());
    }
    assert!(e.demo_running());
}

#[test]
fn spot_spirals_out_to_a_metre_and_back_to_its_start() {
    let start = pose(1500.0, 1500.0, 0.0);
    let mut e = emu_at(start);
    e.write(&[128, 134]);
    let mut max_mm = 0.0f64;
    let mut steps = 0u32;
    while e.demo_running() && steps < 400_000 / 15 {
        e.advance(15.0);
        steps += 1;
        let p = e.true_pose();
        max_mm = max_mm.max(((p.x_mm - start.x_mm).powi(2) + (p.y_mm - start.y_mm).powi(2)).sqrt());
    }
    assert!(!e.demo_running(), "spot ends by itself");
    assert_eq!(e.mode(), OiMode::Passive);
    let p = e.true_pose();
    let end_mm = ((p.x_mm - start.x_mm).powi(2) + (p.y_mm - start.y_mm).powi(2)).sqrt();
    // Analytic: with r = a + bθ (b = pitch/2π) the robot is on a circle of radius r about a point
    // |(−b, a)| from the start, so it gets at most r_max + |(−b, a)| + b away, at least r_max − that.
    let (a, b, r_max) = (demo::SPOT_START_RADIUS_MM, demo::SPOT_PITCH_MM / (2.0 * std::f64::consts::PI), demo::SPOT_MAX_RADIUS_MM);
    let off = (a * a + b * b).sqrt() + b;
    assert!(max_mm <= r_max + off + 1.0 && max_mm >= r_max - off, "farthest {max_mm} mm");
    assert!(end_mm < 20.0, "ended {end_mm} mm from the start");
    // Path: 2 · ∫₀^Θ (a + bθ) dθ with Θ = 2π · 5 turns, at 200 mm/s.
    let big_theta = 2.0 * std::f64::consts::PI * 5.0;
    let path_mm = 2.0 * (a * big_theta + b * big_theta * big_theta / 2.0);
    assert!((e.path_mm() - path_mm).abs() < 0.005 * path_mm, "path {} vs {path_mm}", e.path_mm());
    assert!((e.time_ms() - path_mm / demo::SPOT_SPEED_MM_S * 1000.0).abs() < 50.0, "{} ms", e.time_ms());
    eprintln!("spot: {:.1} s, farthest {max_mm:.0} mm, ended {end_mm:.1} mm from the start", e.time_ms() / 1000.0);
}

#[test]
fn safe_full_start_and_demo_255_stop_a_demo() {
    for stop in [&[131u8][..], &[132], &[128], &[136, 255]] {
        let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
        e.write(&[128, 135]);
        run_ms(&mut e, 600);
        assert!(e.true_pose().x_mm > 1100.0, "cover drives");
        e.write(stop);
        assert!(!e.demo_running(), "{stop:?} stops the demo");
        let p = e.true_pose();
        run_ms(&mut e, 600);
        assert_eq!(e.true_pose(), p, "{stop:?}: stopped");
        assert_eq!(e.state().requested_wheels, WheelSpeeds::default());
    }
    // Safe from a demo: Safe mode, and the robot now obeys the client again.
    let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
    e.write(&[128, 143]);
    run_ms(&mut e, 300);
    e.write(&[131, 137, 0xFF, 0x38, 0x80, 0x00]);
    assert_eq!(e.mode(), OiMode::Safe);
    let x = e.true_pose().x_mm;
    run_ms(&mut e, 300);
    assert!(e.true_pose().x_mm < x - 50.0, "backs up as told");
}

#[test]
fn a_wheel_drop_stops_a_demo() {
    let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
    e.write(&[128, 134]);
    run_ms(&mut e, 600);
    e.lift(false, false, true);
    e.advance(15.0);
    assert!(!e.demo_running());
    assert_eq!(e.mode(), OiMode::Passive);
    let p = e.true_pose();
    e.lift(false, false, false);
    run_ms(&mut e, 600);
    assert_eq!(e.true_pose(), p, "put down again, it stays stopped");
}

#[test]
fn demo_numbers_and_refusals() {
    for (n, name) in [(0u8, "cover"), (1, "cover and dock"), (2, "spot")] {
        let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
        e.write(&[128, 131, 136, n]);
        assert_eq!(e.mode(), OiMode::Passive, "a demo puts the robot in Passive");
        assert_eq!(e.state().demo.as_deref(), Some(name));
    }
    let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
    e.write(&[128, 131, 136, 4]);
    assert_eq!(e.mode(), OiMode::Safe, "a refused demo changes nothing");
    assert!(!e.demo_running());
    assert_eq!(e.state().ignored_commands, 1);
    // In Off a demo is ignored like any command but Start.
    let mut e = emu_at(pose(1000.0, 1500.0, 0.0));
    e.write(&[143]);
    assert!(!e.demo_running());
}

#[test]
fn a_demo_started_on_the_base_ends_at_once() {
    let mut e = on_the_base(1000.0);
    e.write(&[135]);
    run_ms(&mut e, 300);
    assert!(!e.demo_running(), "on the contacts the Create charges rather than drives");
    assert!(e.docked());
}

#[test]
fn the_stream_flows_while_a_demo_drives() {
    let mut e = emu_with(EmulatorConfig { start: pose(1400.0, 1500.0, 180.0), dock: Some(BASE), ..EmulatorConfig::default() });
    e.write(&[128, 148, 4, 17, 34, 35, 41, 143]);
    let mut parser = StreamParser::new();
    let (mut frames, mut moving, mut docked_at) = (0u32, 0u32, None);
    for i in 0..(60_000 / 15) {
        for ev in parser.push(&e.advance(15.0)) {
            let StreamEvent::Frame(f) = ev else { panic!("bad frame {ev:?}") };
            frames += 1;
            assert_eq!(f.sensors.oi_mode, OiMode::Passive);
            if f.sensors.requested_right_velocity_mm_s != 0 {
                moving += 1;
            }
            if f.sensors.home_base_available && docked_at.is_none() {
                docked_at = Some(i);
            }
        }
    }
    assert_eq!(frames, 4000, "one frame every 15 ms throughout");
    assert!(moving > 100, "packet 41 shows the demo's wheels");
    assert!(docked_at.is_some(), "packet 34's Home Base bit once docked");
    assert_eq!(e.charging_state(), oi::ChargingState::Full);
}
