//! proptest strategies: valid sensor frames, stream requests and commands.

use crate::command::{DriveRadius, Note};
use crate::{decode_packet, encode_packet, packet_len, ChargingState, Command, OiMode, PacketId, SensorFrame};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

pub(crate) fn arb_packet_id() -> impl Strategy<Value = PacketId> {
    (0u8..=42).prop_map(|i| PacketId::new(i).expect("0–42 are valid"))
}

/// A non-empty stream request whose frame body fits the length byte.
pub(crate) fn arb_stream_ids() -> impl Strategy<Value = Vec<PacketId>> {
    prop::collection::vec(arb_packet_id(), 1..8).prop_map(|mut ids| {
        while ids.iter().map(|&p| 1 + packet_len(p)).sum::<usize>() > 255 {
            ids.pop();
        }
        ids
    })
}

/// A frame the robot could send: flags are 0/1, enumerations in range, everything else any value.
pub(crate) fn arb_frame() -> impl Strategy<Value = SensorFrame> {
    let flags = prop::collection::vec(any::<bool>(), 19);
    let bytes = prop::collection::vec(any::<u8>(), 8);
    let words = prop::collection::vec(any::<u16>(), 16);
    (flags, bytes, words, 0u8..=5, 0u8..=3, any::<i8>()).prop_map(|(b, u8s, w, charging, mode, temp)| SensorFrame {
        bump_right: b[0],
        bump_left: b[1],
        wheel_drop_right: b[2],
        wheel_drop_left: b[3],
        wheel_drop_caster: b[4],
        wall: b[5],
        cliff_left: b[6],
        cliff_front_left: b[7],
        cliff_front_right: b[8],
        cliff_right: b[9],
        virtual_wall: b[10],
        overcurrents: u8s[0] & 0x1F,
        unused_15: u8s[1],
        unused_16: u8s[2],
        ir_byte: u8s[3],
        play_button: b[11],
        advance_button: b[12],
        distance_mm: w[0] as i16,
        angle_deg: w[1] as i16,
        charging_state: ChargingState::from_code(charging).expect("0–5"),
        voltage_mv: w[2],
        current_ma: w[3] as i16,
        battery_temperature_c: temp,
        battery_charge_mah: w[4],
        battery_capacity_mah: w[5],
        wall_signal: w[6],
        cliff_left_signal: w[7],
        cliff_front_left_signal: w[8],
        cliff_front_right_signal: w[9],
        cliff_right_signal: w[10],
        cargo_bay_digital_inputs: u8s[4],
        cargo_bay_analog: w[11],
        internal_charger_available: b[13],
        home_base_available: b[14],
        oi_mode: OiMode::from_code(mode).expect("0–3"),
        song_number: u8s[5],
        song_playing: b[15],
        stream_packet_count: u8s[6],
        requested_velocity_mm_s: w[12] as i16,
        requested_radius_mm: w[13] as i16,
        requested_right_velocity_mm_s: w[14] as i16,
        requested_left_velocity_mm_s: w[15] as i16,
        ..SensorFrame::default()
    })
}

fn arb_radius() -> impl Strategy<Value = DriveRadius> {
    prop_oneof![
        Just(DriveRadius::Straight),
        Just(DriveRadius::TurnInPlaceCw),
        Just(DriveRadius::TurnInPlaceCcw),
        // ±1 are the turn codes and decode as those, so the plain radii leave them out.
        (-2000i32..=2000).prop_filter("±1 are turn codes", |r| r.abs() != 1).prop_map(DriveRadius::Mm),
    ]
}

fn speed() -> impl Strategy<Value = i32> {
    -500i32..=500
}

/// Any command that encodes without error, in the form the decoder gives back.
pub(crate) fn arb_command() -> impl Strategy<Value = Command> {
    let notes = prop::collection::vec((31u8..=127, any::<u8>()).prop_map(|(note, d)| Note { note, duration_64ths: d }), 1..=16);
    prop_oneof![
        Just(Command::Start),
        (0u8..=11).prop_map(|code| Command::Baud { code }),
        Just(Command::Control),
        Just(Command::Safe),
        Just(Command::Full),
        Just(Command::Spot),
        Just(Command::Cover),
        prop_oneof![0u8..=9, Just(255u8)].prop_map(|demo| Command::Demo { demo }),
        (speed(), arb_radius()).prop_map(|(v, radius)| Command::Drive { velocity_mm_s: v, radius }),
        (0u8..=7).prop_map(|bits| Command::LowSideDrivers { bits }),
        (any::<bool>(), any::<bool>(), any::<u8>(), any::<u8>()).prop_map(|(play, advance, power_color, power_intensity)| {
            Command::Leds { play, advance, power_color, power_intensity }
        }),
        (0u8..=15, notes).prop_map(|(number, notes)| Command::Song { number, notes }),
        (0u8..=15).prop_map(|number| Command::PlaySong { number }),
        arb_packet_id().prop_map(|packet| Command::Sensors { packet }),
        Just(Command::CoverAndDock),
        (0u8..=128, 0u8..=128, 0u8..=128).prop_map(|(ld2, ld1, ld0)| Command::PwmLowSideDrivers { ld2, ld1, ld0 }),
        (speed(), speed()).prop_map(|(l, r)| Command::drive_direct(l, r)),
        (0u8..=7).prop_map(|bits| Command::DigitalOutputs { bits }),
        arb_stream_ids().prop_map(|packets| Command::Stream { packets }),
        prop::collection::vec(arb_packet_id(), 0..20).prop_map(|packets| Command::QueryList { packets }),
        any::<bool>().prop_map(|resume| Command::PauseResumeStream { resume }),
        any::<u8>().prop_map(|byte| Command::SendIr { byte }),
        prop::collection::vec(any::<u8>(), 0..=100).prop_map(|bytes| Command::Script { bytes }),
        Just(Command::PlayScript),
        Just(Command::ShowScript),
        any::<u8>().prop_map(|tenths_s| Command::WaitTime { tenths_s }),
        any::<i16>().prop_map(|d| Command::WaitDistance { distance_mm: d.into() }),
        any::<i16>().prop_map(|a| Command::WaitAngle { angle_deg: a.into() }),
        prop_oneof![1i32..=22, -22i32..=-1].prop_map(|event| Command::WaitEvent { event }),
    ]
}

/// Any packet or group of the Create 2.
pub(crate) fn arb_create2_packet_id() -> impl Strategy<Value = PacketId> {
    let m = crate::Model::Create2;
    prop_oneof![
        (0u8..=58).prop_filter_map("7–58 and 0–6", move |i| m.packet(i).ok()),
        prop::sample::select(vec![100u8, 101, 106, 107]).prop_map(move |i| m.packet(i).expect("group")),
    ]
}

/// A frame a Create 2 could send: the Create's fields plus 43–58.
pub(crate) fn arb_frame2() -> impl Strategy<Value = SensorFrame> {
    let flags = prop::collection::vec(any::<bool>(), 8);
    let words = prop::collection::vec(any::<u16>(), 12);
    (arb_frame(), flags, words, any::<u8>(), any::<u8>()).prop_map(|(mut f, b, w, irl, irr)| {
        f.left_encoder_counts = w[0] as i16;
        f.right_encoder_counts = w[1] as i16;
        f.set_light_bumps([b[0], b[1], b[2], b[3], b[4], b[5]]);
        f.set_light_bump_signals([w[2], w[3], w[4], w[5], w[6], w[7]]);
        f.ir_byte_left = irl;
        f.ir_byte_right = irr;
        f.left_motor_current_ma = w[8] as i16;
        f.right_motor_current_ma = w[9] as i16;
        f.main_brush_current_ma = w[10] as i16;
        f.side_brush_current_ma = w[11] as i16;
        f.stasis_toggling = b[6];
        f.stasis_disabled = b[7];
        f
    })
}

fn arb_create2_stream_ids() -> impl Strategy<Value = Vec<PacketId>> {
    prop::collection::vec(arb_create2_packet_id(), 1..6).prop_map(|mut ids| {
        while ids.iter().map(|&p| 1 + packet_len(p)).sum::<usize>() > 255 {
            ids.pop();
        }
        ids
    })
}

/// Any Create 2 command that encodes without error, in the form its decoder gives back.
pub(crate) fn arb_command2() -> impl Strategy<Value = Command> {
    let notes = prop::collection::vec((31u8..=127, any::<u8>()).prop_map(|(note, d)| Note { note, duration_64ths: d }), 1..=16);
    let schedule = (0u8..=127, prop::collection::vec((0u8..=23, 0u8..=59), 7)).prop_map(|(days, times)| {
        let mut bytes = [0u8; 15];
        bytes[0] = days;
        for (i, (h, m)) in times.into_iter().enumerate() {
            bytes[1 + 2 * i] = h;
            bytes[2 + 2 * i] = m;
        }
        Command::Schedule { bytes }
    });
    prop_oneof![
        Just(Command::Reset),
        Just(Command::Start),
        (0u8..=11).prop_map(|code| Command::Baud { code }),
        Just(Command::Safe),
        Just(Command::Full),
        Just(Command::Power),
        Just(Command::Spot),
        Just(Command::Clean),
        Just(Command::Max),
        (speed(), arb_radius()).prop_map(|(v, radius)| Command::Drive { velocity_mm_s: v, radius }),
        (0u8..=31).prop_map(|bits| Command::Motors { bits }),
        (any::<bool>(), any::<bool>(), any::<u8>(), any::<u8>()).prop_map(|(play, advance, power_color, power_intensity)| {
            Command::Leds { play, advance, power_color, power_intensity }
        }),
        (0u8..=4, notes).prop_map(|(number, notes)| Command::Song { number, notes }),
        (0u8..=4).prop_map(|number| Command::PlaySong { number }),
        arb_create2_packet_id().prop_map(|packet| Command::Sensors { packet }),
        Just(Command::SeekDock),
        (-127i32..=127, -127i32..=127, 0u8..=127).prop_map(|(main_brush, side_brush, vacuum)| Command::PwmMotors { main_brush, side_brush, vacuum }),
        (speed(), speed()).prop_map(|(l, r)| Command::drive_direct(l, r)),
        (-255i32..=255, -255i32..=255).prop_map(|(right_pwm, left_pwm)| Command::DrivePwm { right_pwm, left_pwm }),
        arb_create2_stream_ids().prop_map(|packets| Command::Stream { packets }),
        prop::collection::vec(arb_create2_packet_id(), 0..20).prop_map(|packets| Command::QueryList { packets }),
        any::<bool>().prop_map(|resume| Command::PauseResumeStream { resume }),
        (0u8..=127, 0u8..=31).prop_map(|(weekdays, leds)| Command::SchedulingLeds { weekdays, leds }),
        prop::array::uniform4(0u8..=127).prop_map(|digits| Command::DigitLedsRaw { digits }),
        prop::array::uniform4(32u8..=126).prop_map(|chars| Command::DigitLedsAscii { chars }),
        any::<u8>().prop_map(|bits| Command::Buttons { bits }),
        schedule,
        (0u8..=6, 0u8..=23, 0u8..=59).prop_map(|(day, hour, minute)| Command::SetDayTime { day, hour, minute }),
        Just(Command::Stop),
    ]
}

/// Encodes packet `pid` of `frame`, checks the length and that decoding then encoding again gives the
/// same bytes, and returns the decoded frame (the caller compares it where the packet carries it all).
pub(crate) fn round_trip_packet(pid: PacketId, frame: &SensorFrame) -> Result<SensorFrame, TestCaseError> {
    let mut bytes = Vec::new();
    encode_packet(pid, frame, &mut bytes);
    prop_assert_eq!(bytes.len(), packet_len(pid));
    let mut back = SensorFrame::default();
    decode_packet(pid, &bytes, &mut back).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let mut again = Vec::new();
    encode_packet(pid, &back, &mut again);
    prop_assert_eq!(&again, &bytes);
    Ok(back)
}
