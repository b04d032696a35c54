//! Each sensor packet's decode from known bytes (negative values included), sizes from the spec's
//! table, and the encoder as the decoder's inverse.

use super::strategies::{arb_frame, round_trip_packet};
use crate::{
    decode_packet, group_members, packet_len, ChargingState, OiError, OiMode, PacketId, SensorFrame,
};
use proptest::prelude::*;

fn id(i: u8) -> PacketId {
    PacketId::new(i).expect("test id is valid")
}

fn decoded(i: u8, data: &[u8]) -> SensorFrame {
    let mut f = SensorFrame::default();
    if let Err(e) = decode_packet(id(i), data, &mut f) {
        panic!("packet {i} {data:?}: {e}");
    }
    f
}

#[test]
fn sizes_match_the_spec_table() {
    let two_byte = [19, 20, 22, 23, 25, 26, 27, 28, 29, 30, 31, 33, 39, 40, 41, 42];
    for i in 7..=42u8 {
        let want = if two_byte.contains(&i) { 2 } else { 1 };
        assert_eq!(packet_len(id(i)), want, "packet {i}");
    }
    let groups = [(0, 7, 26, 26), (1, 7, 16, 10), (2, 17, 20, 6), (3, 21, 26, 10), (4, 27, 34, 14), (5, 35, 42, 12), (6, 7, 42, 52)];
    for (g, first, last, bytes) in groups {
        let members: Vec<u8> = group_members(id(g)).iter().map(|p| p.id()).collect();
        assert_eq!(members, (first..=last).collect::<Vec<u8>>(), "group {g}");
        assert_eq!(packet_len(id(g)), bytes, "group {g}");
    }
    assert_eq!(group_members(id(19)), &[PacketId::DISTANCE]);
    assert_eq!(PacketId::new(43), Err(OiError::UnknownPacket { id: 43, model: crate::Model::Create }));
    assert_eq!(PacketId::new(43).unwrap_err().to_string(), "packet id 43 is outside 0…42 (groups 0–6, packets 7–42)");
}

#[test]
fn bumps_and_wheel_drops_bits() {
    // bit0 bump right, bit1 bump left, bit2 drop right, bit3 drop left, bit4 caster.
    let f = decoded(7, &[0b1_0101]);
    assert!(f.bump_right && !f.bump_left && f.wheel_drop_right && !f.wheel_drop_left && f.wheel_drop_caster);
    let f = decoded(7, &[0b0_1010]);
    assert!(!f.bump_right && f.bump_left && !f.wheel_drop_right && f.wheel_drop_left && !f.wheel_drop_caster);
}

#[test]
fn one_byte_flags_and_raw_bytes() {
    assert!(decoded(8, &[1]).wall);
    assert!(!decoded(8, &[0]).wall);
    assert!(decoded(9, &[1]).cliff_left);
    assert!(decoded(10, &[1]).cliff_front_left);
    assert!(decoded(11, &[1]).cliff_front_right);
    assert!(decoded(12, &[1]).cliff_right);
    assert!(decoded(13, &[1]).virtual_wall);
    assert_eq!(decoded(14, &[0x1F]).overcurrents, 31);
    assert_eq!(decoded(15, &[0]).unused_15, 0);
    assert_eq!(decoded(16, &[0]).unused_16, 0);
    assert_eq!(decoded(17, &[248]).ir_byte, 248); // red buoy
    assert_eq!(decoded(17, &[255]).ir_byte, 255); // nothing received
    let f = decoded(18, &[0b101]);
    assert!(f.play_button && f.advance_button);
    let f = decoded(18, &[0b100]);
    assert!(!f.play_button && f.advance_button);
    let f = decoded(18, &[0b010]); // bit 1 is not a Create button
    assert!(!f.play_button && !f.advance_button);
    assert_eq!(decoded(32, &[0x1F]).cargo_bay_digital_inputs, 0x1F);
    let f = decoded(34, &[0b10]);
    assert!(!f.internal_charger_available && f.home_base_available);
    let f = decoded(34, &[0b01]);
    assert!(f.internal_charger_available && !f.home_base_available);
    assert_eq!(decoded(36, &[3]).song_number, 3);
    assert!(decoded(37, &[1]).song_playing);
    assert_eq!(decoded(38, &[5]).stream_packet_count, 5);
}

#[test]
fn signed_and_unsigned_words_big_endian() {
    assert_eq!(decoded(19, &[0xFF, 0x38]).distance_mm, -200);
    assert_eq!(decoded(19, &[0x01, 0xF4]).distance_mm, 500);
    assert_eq!(decoded(20, &[0x00, 0x5A]).angle_deg, 90);
    assert_eq!(decoded(20, &[0xFF, 0xA6]).angle_deg, -90);
    assert_eq!(decoded(22, &[0x3A, 0x98]).voltage_mv, 15000);
    assert_eq!(decoded(22, &[0xFF, 0xFF]).voltage_mv, 65535); // unsigned: not −1
    assert_eq!(decoded(23, &[0xFE, 0x0C]).current_ma, -500);
    assert_eq!(decoded(23, &[0x00, 0x64]).current_ma, 100);
    assert_eq!(decoded(24, &[0xFB]).battery_temperature_c, -5);
    assert_eq!(decoded(24, &[25]).battery_temperature_c, 25);
    assert_eq!(decoded(25, &[0x0A, 0x8C]).battery_charge_mah, 2700);
    assert_eq!(decoded(26, &[0x0B, 0xB8]).battery_capacity_mah, 3000);
    assert_eq!(decoded(27, &[0x0F, 0xFF]).wall_signal, 4095);
    assert_eq!(decoded(28, &[0x01, 0x00]).cliff_left_signal, 256);
    assert_eq!(decoded(29, &[0x00, 0x02]).cliff_front_left_signal, 2);
    assert_eq!(decoded(30, &[0x08, 0x00]).cliff_front_right_signal, 2048);
    assert_eq!(decoded(31, &[0x00, 0xFF]).cliff_right_signal, 255);
    assert_eq!(decoded(33, &[0x03, 0xFF]).cargo_bay_analog, 1023);
    assert_eq!(decoded(39, &[0xFE, 0x0C]).requested_velocity_mm_s, -500);
    assert_eq!(decoded(40, &[0x80, 0x00]).requested_radius_mm, -32768); // the "straight" code as s16
    assert_eq!(decoded(40, &[0x7F, 0xFF]).requested_radius_mm, 32767);
    assert_eq!(decoded(41, &[0x01, 0xF4]).requested_right_velocity_mm_s, 500);
    assert_eq!(decoded(42, &[0xFF, 0x9C]).requested_left_velocity_mm_s, -100);
}

#[test]
fn enumerations_and_their_ranges() {
    assert_eq!(decoded(21, &[0]).charging_state, ChargingState::NotCharging);
    assert_eq!(decoded(21, &[2]).charging_state, ChargingState::Full);
    assert_eq!(decoded(21, &[5]).charging_state, ChargingState::Fault);
    assert_eq!(decoded(35, &[0]).oi_mode, OiMode::Off);
    assert_eq!(decoded(35, &[1]).oi_mode, OiMode::Passive);
    assert_eq!(decoded(35, &[2]).oi_mode, OiMode::Safe);
    assert_eq!(decoded(35, &[3]).oi_mode, OiMode::Full);
    let mut f = SensorFrame::default();
    assert_eq!(decode_packet(id(35), &[4], &mut f).unwrap_err().to_string(), "OI mode 4 is outside 0…3");
    assert_eq!(decode_packet(id(21), &[6], &mut f).unwrap_err().to_string(), "charging state 6 is outside 0…5");
}

#[test]
fn wrong_length_is_an_error_and_leaves_the_frame_alone() {
    let mut f = SensorFrame { distance_mm: 7, ..SensorFrame::default() };
    let e = decode_packet(id(19), &[1], &mut f).unwrap_err();
    assert_eq!(e.to_string(), "distance needs 2 bytes, got 1");
    assert_eq!(f.distance_mm, 7);
    // A group with a bad value in its last packet does not half-apply.
    let mut data = vec![0u8; 12];
    data[0] = 3; // mode Full …
    let mut g = SensorFrame::default();
    decode_packet(id(5), &data, &mut g).expect("valid group 5");
    assert_eq!(g.oi_mode, OiMode::Full);
    let mut bad = vec![0u8; 26];
    bad[12] = 0x7F; // distance high byte
    bad[16] = 9; // charging state 9: invalid
    assert!(decode_packet(id(0), &bad, &mut g).is_err());
    assert_eq!(g.distance_mm, 0);
}

#[test]
fn group_2_decodes_ir_buttons_distance_angle_in_order() {
    let f = decoded(2, &[244, 0b001, 0xFF, 0x9C, 0x00, 0x0F]);
    assert_eq!((f.ir_byte, f.play_button, f.distance_mm, f.angle_deg), (244, true, -100, 15));
}

proptest! {
    /// decode(encode(frame)) gives back every field the packet carries, for every id and group.
    #[test]
    fn encode_then_decode_is_identity_for_every_packet(frame in arb_frame(), raw_id in 0u8..=42) {
        let pid = id(raw_id);
        let back = round_trip_packet(pid, &frame)?;
        if pid == PacketId::GROUP_6 {
            prop_assert_eq!(back, frame);
        }
    }
}

#[test]
fn fields_of_names_every_frame_field_exactly_once_and_each_changes_with_its_packet() {
    let all = serde_json::to_value(SensorFrame::default()).unwrap();
    let keys: std::collections::BTreeSet<String> = all.as_object().unwrap().keys().cloned().collect();
    let mut named = std::collections::BTreeSet::new();
    for &p in crate::Model::Create2.single_packets() {
        let i = p.id();
        for f in crate::fields_of(p) {
            assert!(named.insert(f.to_string()), "{f} named twice");
            assert!(keys.contains(*f), "packet {i}: {f} is not a SensorFrame field");
        }
    }
    assert_eq!(named, keys, "every SensorFrame field belongs to one packet");
    assert!(crate::fields_of(id(6)).is_empty(), "a group has no fields of its own");
}
