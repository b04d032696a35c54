//! The robot-side command decoder: spec bytes back to commands, any chunking, resync after junk.

use super::command_golden::golden;
use super::strategies::arb_command;
use crate::command::DriveRadius;
use crate::decoder::MAX_COMMAND_LEN;
use crate::{Command, CommandDecoder, OiError, PacketId};
use proptest::prelude::*;

fn decode_all(bytes: &[u8]) -> Vec<Result<Command, OiError>> {
    CommandDecoder::new().push(bytes)
}

#[test]
fn golden_bytes_decode_to_their_commands() {
    for (c, bytes) in golden() {
        assert_eq!(decode_all(&bytes), vec![Ok(c.clone())], "{bytes:?}");
    }
}

#[test]
fn both_straight_codes_and_the_turn_codes_decode() {
    let straight_alt = decode_all(&[137, 0, 100, 0x7F, 0xFF]);
    assert_eq!(straight_alt, vec![Ok(Command::drive_straight(100))]);
    assert_eq!(decode_all(&[137, 0, 50, 0xFF, 0xFF]), vec![Ok(Command::turn_in_place_cw(50))]);
    assert_eq!(decode_all(&[137, 0, 50, 0x00, 0x01]), vec![Ok(Command::turn_in_place_ccw(50))]);
}

#[test]
fn out_of_spec_values_are_read_as_sent_for_the_robot_to_clamp() {
    // 600 mm/s = 0x0258 with radius 3000 = 0x0BB8: framed fine, values beyond the spec.
    assert_eq!(
        decode_all(&[137, 0x02, 0x58, 0x0B, 0xB8]),
        vec![Ok(Command::Drive { velocity_mm_s: 600, radius: DriveRadius::Mm(3000) })]
    );
    assert_eq!(decode_all(&[145, 0x80, 0x00, 0x7F, 0xFF]), vec![Ok(Command::drive_direct(32767, -32768))]);
}

#[test]
fn unknown_opcodes_are_one_error_per_byte_then_the_next_command_decodes() {
    let got = decode_all(&[0, 133, 146, 159, 255, 128, 131]);
    assert_eq!(
        got,
        vec![
            Err(OiError::UnknownOpcode { op: 0, model: crate::Model::Create }),
            Err(OiError::UnknownOpcode { op: 133, model: crate::Model::Create }),
            Err(OiError::UnknownOpcode { op: 146, model: crate::Model::Create }),
            Err(OiError::UnknownOpcode { op: 159, model: crate::Model::Create }),
            Err(OiError::UnknownOpcode { op: 255, model: crate::Model::Create }),
            Ok(Command::Start),
            Ok(Command::Safe),
        ]
    );
    assert_eq!(OiError::UnknownOpcode { op: 133, model: crate::Model::Create }.to_string(), "byte 133 is not an OI opcode of the iRobot Create (the Create's opcodes are 128–158 except 133 and 146)");
}

#[test]
fn bad_length_fields_skip_only_the_opcode() {
    // Song of 17 notes: the length cannot frame anything, so the opcode alone goes and 1, 17 are junk.
    let got = decode_all(&[140, 1, 17, 128]);
    assert_eq!(got[0], Err(OiError::range("song length", 17, "notes", 1, 16)));
    assert_eq!(got[0].as_ref().unwrap_err().to_string(), "song length 17 notes is outside 1…16");
    assert_eq!(got[1..], [Err(OiError::UnknownOpcode { op: 1, model: crate::Model::Create }), Err(OiError::UnknownOpcode { op: 17, model: crate::Model::Create }), Ok(Command::Start)]);
    let got = decode_all(&[152, 101, 131]);
    assert_eq!(got[0].as_ref().unwrap_err().to_string(), "script length 101 bytes is outside 0…100");
    assert_eq!(got.last(), Some(&Ok(Command::Safe)));
}

#[test]
fn unknown_packet_ids_in_a_framed_request_consume_the_request() {
    assert_eq!(decode_all(&[142, 43, 128]), vec![Err(OiError::UnknownPacket { id: 43, model: crate::Model::Create }), Ok(Command::Start)]);
    assert_eq!(decode_all(&[148, 2, 7, 99, 128]), vec![Err(OiError::UnknownPacket { id: 99, model: crate::Model::Create }), Ok(Command::Start)]);
}

#[test]
fn a_half_command_waits_for_its_rest() {
    let mut d = CommandDecoder::new();
    assert!(d.push(&[145, 0]).is_empty());
    assert_eq!(d.pending_len(), 2);
    assert!(d.push(&[100, 0]).is_empty());
    assert_eq!(d.push(&[50]), vec![Ok(Command::drive_direct(50, 100))]);
    assert_eq!(d.pending_len(), 0);
    // A Stream request with its count byte still missing.
    assert!(d.push(&[148]).is_empty());
    assert_eq!(d.push(&[1, 6]), vec![Ok(Command::Stream { packets: vec![PacketId::GROUP_6] })]);
}

#[test]
fn typical_client_startup_sequence() {
    // What public clients send: Start, Safe, stream distance+angle, drive straight 200, stop.
    let bytes = [128, 131, 148, 2, 19, 20, 137, 0, 200, 0x80, 0, 137, 0, 0, 0, 0];
    let got: Vec<Command> = decode_all(&bytes).into_iter().map(|r| r.expect("valid")).collect();
    assert_eq!(
        got,
        vec![
            Command::Start,
            Command::Safe,
            Command::Stream { packets: vec![PacketId::DISTANCE, PacketId::ANGLE] },
            Command::drive_straight(200),
            Command::drive_radius(0, 0),
        ]
    );
}

proptest! {
    /// Any valid command sequence encodes and decodes back to itself, however the bytes are chunked.
    #[test]
    fn commands_round_trip_in_any_chunking(cmds in prop::collection::vec(arb_command(), 1..12), cuts in prop::collection::vec(any::<prop::sample::Index>(), 0..6)) {
        let mut bytes = Vec::new();
        for c in &cmds {
            c.encode_into(&mut bytes).map_err(|e| TestCaseError::fail(format!("{c:?}: {e}")))?;
        }
        let mut at: Vec<usize> = cuts.iter().map(|i| i.index(bytes.len() + 1)).collect();
        at.sort();
        let mut d = CommandDecoder::new();
        let mut got = Vec::new();
        let mut last = 0;
        for cut in at.into_iter().chain([bytes.len()]) {
            got.extend(d.push(&bytes[last..cut]));
            last = cut;
        }
        let want: Vec<Result<Command, OiError>> = cmds.into_iter().map(Ok).collect();
        prop_assert_eq!(got, want);
        prop_assert_eq!(d.pending_len(), 0);
    }

    /// Junk of non-opcode bytes before a valid command costs one error per byte, then the command.
    #[test]
    fn resyncs_after_non_opcode_junk(junk in prop::collection::vec(0u8..128, 0..50), c in arb_command()) {
        let mut bytes = junk.clone();
        c.encode_into(&mut bytes).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let got = decode_all(&bytes);
        prop_assert_eq!(got.len(), junk.len() + 1);
        prop_assert_eq!(got.last(), Some(&Ok(c)));
    }

    /// Arbitrary bytes never panic and never leave more than one command's worth pending.
    #[test]
    fn arbitrary_bytes_keep_the_decoder_bounded(chunks in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..600), 0..6)) {
        let mut d = CommandDecoder::new();
        for chunk in &chunks {
            let _ = d.push(chunk);
            prop_assert!(d.pending_len() < MAX_COMMAND_LEN);
        }
    }
}
