//! Every opcode's bytes, written out from the spec's table, and every range check's message.

use crate::command::{DriveRadius, Note};
use crate::{Command, PacketId};

fn bytes(c: Command) -> Vec<u8> {
    match c.encode() {
        Ok(b) => b,
        Err(e) => panic!("{c:?} should encode: {e}"),
    }
}

fn err(c: Command) -> String {
    match c.encode() {
        Ok(b) => panic!("{c:?} should be refused, encoded as {b:?}"),
        Err(e) => e.to_string(),
    }
}

fn ids(raw: &[u8]) -> Vec<PacketId> {
    raw.iter().map(|&i| PacketId::new(i).expect("test ids are valid")).collect()
}

/// (command, the spec's bytes) for every opcode 128–158 the Create has.
pub(crate) fn golden() -> Vec<(Command, Vec<u8>)> {
    vec![
        (Command::Start, vec![128]),
        (Command::Baud { code: 10 }, vec![129, 10]),
        (Command::Control, vec![130]),
        (Command::Safe, vec![131]),
        (Command::Full, vec![132]),
        (Command::Spot, vec![134]),
        (Command::Cover, vec![135]),
        (Command::Demo { demo: 2 }, vec![136, 2]),
        (Command::Demo { demo: 255 }, vec![136, 255]),
        // The spec's own example: −200 mm/s = 0xFF38, radius 500 = 0x01F4.
        (Command::drive_radius(-200, 500), vec![137, 255, 56, 1, 244]),
        (Command::drive_straight(200), vec![137, 0, 200, 0x80, 0x00]),
        (Command::turn_in_place_cw(100), vec![137, 0, 100, 0xFF, 0xFF]),
        (Command::turn_in_place_ccw(100), vec![137, 0, 100, 0x00, 0x01]),
        (Command::drive_radius(300, -1500), vec![137, 1, 44, 0xFA, 0x24]),
        (Command::LowSideDrivers { bits: 5 }, vec![138, 5]),
        // Play = bit 1 (2), Advance = bit 3 (8).
        (Command::Leds { play: true, advance: true, power_color: 128, power_intensity: 255 }, vec![139, 10, 128, 255]),
        (Command::Leds { play: false, advance: true, power_color: 0, power_intensity: 10 }, vec![139, 8, 0, 10]),
        (
            Command::Song { number: 1, notes: vec![Note { note: 60, duration_64ths: 32 }, Note { note: 62, duration_64ths: 16 }] },
            vec![140, 1, 2, 60, 32, 62, 16],
        ),
        (Command::PlaySong { number: 1 }, vec![141, 1]),
        (Command::Sensors { packet: PacketId::GROUP_6 }, vec![142, 6]),
        (Command::CoverAndDock, vec![143]),
        // Byte order LD2, LD1, LD0.
        (Command::PwmLowSideDrivers { ld2: 128, ld1: 64, ld0: 0 }, vec![144, 128, 64, 0]),
        // Right wheel first: right −100 = 0xFF9C, then left 100.
        (Command::drive_direct(100, -100), vec![145, 255, 156, 0, 100]),
        (Command::DigitalOutputs { bits: 3 }, vec![147, 3]),
        (Command::Stream { packets: ids(&[7, 19]) }, vec![148, 2, 7, 19]),
        (Command::QueryList { packets: ids(&[19, 20]) }, vec![149, 2, 19, 20]),
        (Command::PauseResumeStream { resume: false }, vec![150, 0]),
        (Command::PauseResumeStream { resume: true }, vec![150, 1]),
        (Command::SendIr { byte: 129 }, vec![151, 129]),
        (Command::Script { bytes: vec![137, 0, 100, 128, 0, 156, 3, 232, 137, 0, 0, 128, 0] },
            vec![152, 13, 137, 0, 100, 128, 0, 156, 3, 232, 137, 0, 0, 128, 0]),
        (Command::PlayScript, vec![153]),
        (Command::ShowScript, vec![154]),
        (Command::WaitTime { tenths_s: 50 }, vec![155, 50]),
        // −1000 = 0xFC18.
        (Command::WaitDistance { distance_mm: -1000 }, vec![156, 0xFC, 0x18]),
        (Command::WaitAngle { angle_deg: 90 }, vec![157, 0, 90]),
        (Command::WaitAngle { angle_deg: -90 }, vec![157, 0xFF, 0xA6]),
        // −5 as s8 = 251: wait for "not event 5".
        (Command::WaitEvent { event: -5 }, vec![158, 251]),
        (Command::WaitEvent { event: 1 }, vec![158, 1]),
    ]
}

#[test]
fn every_opcode_encodes_to_the_spec_bytes() {
    for (c, want) in golden() {
        assert_eq!(bytes(c.clone()), want, "{c:?}");
    }
    // Every opcode of the Create appears at least once.
    let mut ops: Vec<u8> = golden().iter().map(|(c, _)| c.opcode()).collect();
    ops.sort();
    ops.dedup();
    let all: Vec<u8> = (128..=158).filter(|&o| o != 133 && o != 146).collect();
    assert_eq!(ops, all);
}

#[test]
fn script_constructor_concatenates_the_commands() {
    let s = Command::script(&[Command::drive_straight(100), Command::WaitDistance { distance_mm: 1000 }, Command::stop()])
        .expect("13 bytes fit a script");
    assert_eq!(bytes(s), vec![152, 13, 137, 0, 100, 128, 0, 156, 3, 232, 137, 0, 0, 128, 0]);
    let long = vec![Command::drive_straight(100); 21]; // 105 bytes
    assert_eq!(Command::script(&long).unwrap_err().to_string(), "script length 105 bytes is outside 0…100");
}

#[test]
fn out_of_range_values_are_errors_naming_value_and_range() {
    assert_eq!(err(Command::drive_straight(600)), "velocity 600 mm/s is outside \u{2212}500…500");
    assert_eq!(err(Command::drive_straight(-501)), "velocity \u{2212}501 mm/s is outside \u{2212}500…500");
    assert_eq!(err(Command::drive_radius(100, 2001)), "radius 2001 mm is outside \u{2212}2000…2000");
    assert_eq!(err(Command::drive_radius(100, -40000)), "radius \u{2212}40000 mm is outside \u{2212}2000…2000");
    assert_eq!(err(Command::drive_direct(0, 501)), "right velocity 501 mm/s is outside \u{2212}500…500");
    assert_eq!(err(Command::drive_direct(-70000, 0)), "left velocity \u{2212}70000 mm/s is outside \u{2212}500…500");
    let notes17 = vec![Note { note: 60, duration_64ths: 8 }; 17];
    assert_eq!(err(Command::Song { number: 0, notes: notes17 }), "song length 17 notes is outside 1…16");
    assert_eq!(err(Command::Song { number: 0, notes: vec![] }), "song length 0 notes is outside 1…16");
    assert_eq!(err(Command::Song { number: 16, notes: vec![Note { note: 60, duration_64ths: 8 }] }), "song number 16 is outside 0…15");
    assert_eq!(err(Command::Song { number: 0, notes: vec![Note { note: 30, duration_64ths: 8 }] }), "note 30 is outside 31…127");
    assert_eq!(err(Command::PlaySong { number: 16 }), "song number 16 is outside 0…15");
    assert_eq!(err(Command::Baud { code: 12 }), "baud code 12 is outside 0…11");
    assert_eq!(err(Command::Demo { demo: 10 }), "demo 10 is outside 0…9");
    assert_eq!(err(Command::LowSideDrivers { bits: 8 }), "output bits 8 is outside 0…7");
    assert_eq!(err(Command::DigitalOutputs { bits: 9 }), "output bits 9 is outside 0…7");
    assert_eq!(err(Command::PwmLowSideDrivers { ld2: 0, ld1: 129, ld0: 0 }), "low side driver duty cycle 129 is outside 0…128");
    assert_eq!(err(Command::Script { bytes: vec![0; 101] }), "script length 101 bytes is outside 0…100");
    assert_eq!(err(Command::WaitDistance { distance_mm: 40000 }), "wait distance 40000 mm is outside \u{2212}32768…32767");
    assert_eq!(err(Command::WaitAngle { angle_deg: -40000 }), "wait angle \u{2212}40000 deg is outside \u{2212}32768…32767");
    assert_eq!(err(Command::WaitEvent { event: 0 }), "event id magnitude 0 is outside 1…22");
    assert_eq!(err(Command::WaitEvent { event: -23 }), "event id magnitude 23 is outside 1…22");
    // Four group-6 packets need 4 × 53 = 212 bytes: fine; five need 265 and overflow the length byte.
    assert!(Command::Stream { packets: vec![PacketId::GROUP_6; 4] }.encode().is_ok());
    assert_eq!(err(Command::Stream { packets: vec![PacketId::GROUP_6; 5] }), "stream frame body 265 bytes is outside 0…255");
    assert_eq!(err(Command::QueryList { packets: vec![PacketId::DISTANCE; 256] }), "query list packet count 256 ids is outside 0…255");
}

#[test]
fn limits_themselves_are_allowed() {
    for c in [
        Command::drive_radius(500, 2000),
        Command::drive_radius(-500, -2000),
        Command::drive_direct(-500, 500),
        Command::Song { number: 15, notes: vec![Note { note: 127, duration_64ths: 255 }; 16] },
        Command::Song { number: 0, notes: vec![Note { note: 31, duration_64ths: 0 }] },
        Command::Script { bytes: vec![128; 100] },
        Command::WaitEvent { event: 22 },
        Command::WaitEvent { event: -22 },
        Command::PwmLowSideDrivers { ld2: 128, ld1: 128, ld0: 128 },
    ] {
        assert!(c.encode().is_ok(), "{c:?}");
    }
}

#[test]
fn radius_special_codes() {
    assert_eq!(DriveRadius::Straight.code(), Ok(0x8000));
    // Both straight codes are read as straight; 0xFFFF / 0x0001 are turn in place.
    assert_eq!(DriveRadius::from_code(0x8000), DriveRadius::Straight);
    assert_eq!(DriveRadius::from_code(0x7FFF), DriveRadius::Straight);
    assert_eq!(DriveRadius::from_code(0xFFFF), DriveRadius::TurnInPlaceCw);
    assert_eq!(DriveRadius::from_code(0x0001), DriveRadius::TurnInPlaceCcw);
    assert_eq!(DriveRadius::from_code(0x01F4), DriveRadius::Mm(500));
    assert_eq!(DriveRadius::from_code(0xFE0C), DriveRadius::Mm(-500));
    // Radius ±1 mm is the same word as the turn codes, so it is no error but it is a turn in place.
    assert_eq!(DriveRadius::Mm(1).code(), DriveRadius::TurnInPlaceCcw.code());
    assert_eq!(DriveRadius::Mm(-1).code(), DriveRadius::TurnInPlaceCw.code());
}

#[test]
fn failed_encode_into_leaves_the_buffer_as_it_was() {
    let mut out = vec![1, 2, 3];
    assert!(Command::drive_direct(0, 900).encode_into(&mut out).is_err());
    assert_eq!(out, vec![1, 2, 3]);
}
