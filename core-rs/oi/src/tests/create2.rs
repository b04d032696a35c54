//! The Create 2 model against its OI specification's bytes (`docs/CREATE2-OI.md`), the differences
//! from the original Create, and properties of its codec (round trips, garbage never panics).

use crate::fuzz;
use crate::tests::strategies::{arb_command2, arb_create2_packet_id, arb_frame2, round_trip_packet};
use crate::{
    decode_packet, encode_packet, encode_stream_frame, link_budget_for, packet_len, Command, CommandDecoder,
    Model, OiError, PacketId, SensorFrame, StreamEvent, StreamParser,
};
use proptest::prelude::*;

fn c2(id: u8) -> PacketId {
    Model::Create2.packet(id).expect("a Create 2 packet")
}

#[test]
fn group_sizes_are_the_specs() {
    // Spec: group 100 = 80 bytes, 101 = 28, 106 = 12, 107 = 9; the Create's groups keep their sizes.
    for (g, n) in [(100, 80), (101, 28), (106, 12), (107, 9), (0, 26), (6, 52)] {
        assert_eq!(packet_len(c2(g)), n, "group {g}");
    }
    assert_eq!(packet_len(c2(43)), 2);
    assert_eq!(packet_len(c2(45)), 1);
    assert_eq!(packet_len(c2(58)), 1);
}

#[test]
fn the_create_has_none_of_the_new_packets() {
    for id in [43u8, 45, 52, 58, 100, 101, 106, 107] {
        assert_eq!(Model::Create.packet(id), Err(OiError::UnknownPacket { id, model: Model::Create }));
        assert!(Model::Create2.packet(id).is_ok(), "{id}");
    }
    for id in [59u8, 99, 102, 108, 255] {
        let e = Model::Create2.packet(id).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("packet id {id} is outside packets 7–58 and groups 0–6, 100, 101, 106, 107 of the Create 2")
        );
    }
}

#[test]
fn encoder_light_bumper_and_stasis_decode_as_the_spec_says() {
    // Group 101: 43 left counts (s16), 44 right counts, 45 light bumper bits (0 left … 5 right),
    // 46–51 signals, 52/53 IR left/right, 54–57 currents (s16), 58 stasis.
    let mut d = vec![0xFF, 0xFE, 0x01, 0x00, 0b10_0101];
    d.extend([0x0F, 0xFF, 0, 1, 0, 2, 0, 3, 0, 4, 0x01, 0x00]);
    d.extend([172, 161]);
    d.extend([0xFF, 0x38, 0x00, 0xC8, 0, 0, 0, 0]);
    d.push(0b01);
    assert_eq!(d.len(), 28);
    let mut f = SensorFrame::default();
    decode_packet(c2(101), &d, &mut f).unwrap();
    assert_eq!((f.left_encoder_counts, f.right_encoder_counts), (-2, 256));
    assert_eq!(f.light_bumps(), [true, false, true, false, false, true]);
    assert_eq!(f.light_bump_signals(), [4095, 1, 2, 3, 4, 256]);
    assert_eq!((f.ir_byte_left, f.ir_byte_right), (172, 161));
    assert_eq!((f.left_motor_current_ma, f.right_motor_current_ma), (-200, 200));
    assert!(f.stasis_toggling && !f.stasis_disabled);
    let mut back = Vec::new();
    encode_packet(c2(101), &f, &mut back);
    assert_eq!(back, d);
}

#[test]
fn commands_only_the_create_2_has_encode_as_its_spec_says() {
    let m = Model::Create2;
    assert_eq!(Command::Reset.encode_for(m).unwrap(), [7]);
    assert_eq!(Command::Power.encode_for(m).unwrap(), [133]);
    assert_eq!(Command::Clean.encode_for(m).unwrap(), [135]);
    assert_eq!(Command::Max.encode_for(m).unwrap(), [136]);
    assert_eq!(Command::SeekDock.encode_for(m).unwrap(), [143]);
    assert_eq!(Command::Stop.encode_for(m).unwrap(), [173]);
    assert_eq!(Command::Motors { bits: 0b10101 }.encode_for(m).unwrap(), [138, 21]);
    // Drive PWM: right first, s16 big-endian; −255 = 0xFF01.
    assert_eq!(Command::DrivePwm { right_pwm: -255, left_pwm: 100 }.encode_for(m).unwrap(), [146, 0xFF, 0x01, 0, 100]);
    assert_eq!(Command::PwmMotors { main_brush: -127, side_brush: 5, vacuum: 127 }.encode_for(m).unwrap(), [144, 0x81, 5, 127]);
    assert_eq!(Command::Stream { packets: vec![c2(101)] }.encode_for(m).unwrap(), [148, 1, 101]);
    // Shared commands: the same bytes on both models.
    let dd = Command::drive_direct(-100, 200);
    assert_eq!(dd.encode_for(m).unwrap(), dd.encode().unwrap());
}

#[test]
fn a_command_the_model_lacks_is_refused_with_nothing_sent() {
    let e = Command::Script { bytes: vec![] }.encode_for(Model::Create2).unwrap_err();
    assert_eq!(e, OiError::NotOnModel { command: "Script", opcode: 152, model: Model::Create2 });
    assert_eq!(
        e.to_string(),
        "Script (opcode 152) does not exist on the iRobot Create 2: the Create 2 has no scripts, waits, Send IR, demos or cargo bay IO; nothing was sent"
    );
    for c in [Command::DigitalOutputs { bits: 1 }, Command::SendIr { byte: 1 }, Command::Demo { demo: 1 }, Command::Cover, Command::CoverAndDock, Command::LowSideDrivers { bits: 1 }, Command::WaitTime { tenths_s: 1 }] {
        assert!(matches!(c.encode_for(Model::Create2), Err(OiError::NotOnModel { .. })), "{c:?}");
    }
    for c in [Command::Reset, Command::Stop, Command::Max, Command::SeekDock, Command::DrivePwm { right_pwm: 0, left_pwm: 0 }] {
        assert!(matches!(c.encode(), Err(OiError::NotOnModel { model: Model::Create, .. })), "{c:?}");
    }
    let mut out = vec![1, 2];
    assert!(Command::Stop.encode_into(&mut out).is_err());
    assert_eq!(out, [1, 2], "a refused command leaves the buffer as it was");
    // A packet the Create lacks is refused in a Create request, taken in a Create 2 one.
    assert!(Command::Sensors { packet: c2(100) }.encode().is_err());
    assert_eq!(Command::Sensors { packet: c2(100) }.encode_for(Model::Create2).unwrap(), [142, 100]);
}

#[test]
fn ranges_are_per_model() {
    // The Create 2 has song slots 0–4, the Create 0–15.
    let e = Command::PlaySong { number: 5 }.encode_for(Model::Create2).unwrap_err();
    assert_eq!(e.to_string(), "song number 5 is outside 0…4");
    assert!(Command::PlaySong { number: 5 }.encode().is_ok());
    assert_eq!(
        Command::DrivePwm { right_pwm: 256, left_pwm: 0 }.encode_for(Model::Create2).unwrap_err().to_string(),
        "right wheel PWM 256 is outside \u{2212}255…255"
    );
    assert!(Command::SetDayTime { day: 7, hour: 0, minute: 0 }.encode_for(Model::Create2).is_err());
    assert!(Command::DigitLedsAscii { chars: *b"AB\x01D" }.encode_for(Model::Create2).is_err());
}

#[test]
fn the_decoder_frames_reused_opcodes_by_model() {
    // 136 is Demo with one data byte on the Create, Max with none on the Create 2: the same bytes
    // frame differently.
    let bytes = [136, 128, 131];
    assert_eq!(CommandDecoder::new().push(&bytes), vec![Ok(Command::Demo { demo: 128 }), Ok(Command::Safe)]);
    assert_eq!(CommandDecoder::for_model(Model::Create2).push(&bytes), vec![Ok(Command::Max), Ok(Command::Start), Ok(Command::Safe)]);
    assert_eq!(CommandDecoder::for_model(Model::Create2).push(&[135, 143, 173, 7]), vec![Ok(Command::Clean), Ok(Command::SeekDock), Ok(Command::Stop), Ok(Command::Reset)]);
    // The Create 2 has no 152: one byte skipped, named as the Create 2's.
    let got = CommandDecoder::for_model(Model::Create2).push(&[152, 128]);
    assert_eq!(got, vec![Err(OiError::UnknownOpcode { op: 152, model: Model::Create2 }), Ok(Command::Start)]);
    // 7 is not a Create opcode.
    assert_eq!(CommandDecoder::new().push(&[7]), vec![Err(OiError::UnknownOpcode { op: 7, model: Model::Create })]);
}

#[test]
fn a_create_2_stream_frame_of_group_100_is_80_data_bytes_and_parses_only_as_a_create_2() {
    let mut f = SensorFrame { left_encoder_counts: 1234, light_bump_center_left: true, ..SensorFrame::default() };
    f.ir_byte = 255;
    let bytes = encode_stream_frame(&[c2(100)], &f);
    assert_eq!(bytes.len(), 3 + 1 + 80);
    assert_eq!(bytes[1], 81);
    let ev = StreamParser::for_model(Model::Create2).push(&bytes);
    assert!(matches!(&ev[..], [StreamEvent::Frame(fr)] if fr.sensors.left_encoder_counts == 1234 && fr.sensors.light_bump_center_left));
    // The Create's parser does not know packet 100.
    let ev = StreamParser::new().push(&bytes);
    assert!(ev.iter().all(|e| !matches!(e, StreamEvent::Frame(_))), "{ev:?}");
}

#[test]
fn home_base_codes_are_per_model() {
    let c2 = Model::Create2.spec().home_base;
    let c1 = Model::Create.spec().home_base;
    // Roomba 600: 160 reserved, 161 force field, 164 green, 165 green+FF, 168 red, 169 red+FF,
    // 172 red+green, 173 all. Create: 240 + 242/244/248.
    assert_eq!([c2.code(false, false, true), c2.code(false, true, false), c2.code(true, false, false), c2.code(true, true, true)], [161, 164, 168, 173]);
    assert_eq!([c1.code(false, false, true), c1.code(false, true, false), c1.code(true, false, false), c1.code(true, true, true)], [242, 244, 248, 254]);
    assert_eq!(c2.beams(172), Some((true, true, false)));
    assert_eq!(c2.beams(160), None);
    assert_eq!(c2.beams(244), None, "a Create code means nothing to a Roomba 600");
    assert_eq!(c1.beams(172), None);
    assert_eq!(c2.beams(255), None);
}

#[test]
fn the_encoder_distance_per_count_is_pi_72_over_508_8() {
    let e = Model::Create2.spec().encoders.unwrap();
    assert!((e.mm_per_count() - std::f64::consts::PI * 72.0 / 508.8).abs() < 1e-12);
    assert!((e.mm_per_count() - 0.444_564).abs() < 1e-6);
    assert!(Model::Create.spec().encoders.is_none());
}

#[test]
fn link_budget_is_of_the_models_baud() {
    // 115200 baud 8N1 = 11520 bytes/s = 172.8 bytes per 15 ms; group 100 in a frame is 84 bytes.
    let b = link_budget_for(Model::Create2, &[c2(100)]);
    assert_eq!(b.bytes_per_frame, 84);
    assert_eq!(b.baud, 115_200);
    assert!((b.share_of_link - 84.0 / 172.8).abs() < 1e-12);
    let c = link_budget_for(Model::Create, &[c2(6)]);
    assert!((c.share_of_link - 56.0 / 86.4).abs() < 1e-12);
}

#[test]
fn model_names_parse_and_unknown_ones_say_what_is_allowed() {
    assert_eq!(Model::parse("create2"), Ok(Model::Create2));
    assert_eq!(Model::parse("create"), Ok(Model::Create));
    assert_eq!(Model::parse("roomba").unwrap_err().to_string(), "robot model \"roomba\" is not one of create, create2");
}

#[test]
fn create_2_fuzz_harness_survives_random_inputs() {
    let r = fuzz::run_for(Model::Create2, 0xC2, 2000);
    assert_eq!((r.oracle_failures, r.bound_violations), (0, 0), "{r:?}");
    assert!(r.stream_frames > 0 && r.commands > 0 && r.command_errors > 0, "{r:?}");
    assert!(r.resync_missed * 100 <= r.resync_checked, "{r:?}");
}

proptest! {
    /// decode(encode(frame)) for every Create 2 packet and group gives the same bytes back, and the
    /// whole of group 100 gives the frame back.
    #[test]
    fn create_2_packets_round_trip(frame in arb_frame2(), pid in arb_create2_packet_id()) {
        let back = round_trip_packet(pid, &frame)?;
        if pid == PacketId::GROUP_100 {
            prop_assert_eq!(back, frame);
        }
    }

    /// Every Create 2 command that encodes decodes back to itself with the Create 2's decoder.
    #[test]
    fn create_2_commands_round_trip(cmd in arb_command2()) {
        let bytes = cmd.encode_for(Model::Create2).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let got = CommandDecoder::for_model(Model::Create2).push(&bytes);
        prop_assert_eq!(got, vec![Ok(cmd)]);
    }

    /// Garbage never panics either reader and never grows their buffers past one frame / command.
    #[test]
    fn create_2_readers_survive_garbage(bytes in prop::collection::vec(any::<u8>(), 0..1500), chunk in 1usize..64) {
        let mut p = StreamParser::for_model(Model::Create2);
        let mut d = CommandDecoder::for_model(Model::Create2);
        for piece in bytes.chunks(chunk) {
            let _ = p.push(piece);
            let _ = d.push(piece);
            prop_assert!(p.pending_len() <= 258 && d.pending_len() <= 257);
        }
    }
}
