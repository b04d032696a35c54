//! Stream frames (opcode 148): a hand-built group-6 frame, the checksum rule, and parser properties.

use super::strategies::{arb_frame, arb_stream_ids};
use crate::stream::{checksum_for, MAX_FRAME_LEN};
use crate::{
    encode_stream_frame, try_encode_stream_frame, BadFrameReason, OiMode, PacketId, SensorFrame, StreamEvent,
    StreamParser, CHECKSUM_INCLUDES_HEADER,
};
use proptest::prelude::*;

/// A group-6 frame written out byte by byte from the packet table.
fn hand_group_6() -> Vec<u8> {
    let mut f = vec![19, 53, 6];
    f.extend([2, 0, 0, 0, 0, 0, 0, 0, 0, 0]); // 7–16: bump left
    f.extend([255, 0, 0, 100, 255, 251]); // 17 IR none, 18, 19 distance 100, 20 angle −5
    f.extend([0, 58, 152, 254, 212, 30, 9, 196, 10, 140]); // 21, 22 15000 mV, 23 −300 mA, 24 30 °C, 25 2500, 26 2700 mAh
    f.extend([0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0]); // 27–31 signals, 32, 33 analog 512, 34
    f.extend([2, 0, 0, 1, 0, 100, 128, 0, 0, 0, 0, 0]); // 35 Safe, 36, 37, 38 one packet, 39 100, 40 0x8000, 41, 42
    // Sum of 19 + 53 + 6 + the data = 2235 ≡ 187 (mod 256), so the checksum is 256 − 187 = 69.
    f.push(69);
    f
}

fn hand_group_6_sensors() -> SensorFrame {
    SensorFrame {
        bump_left: true,
        ir_byte: 255,
        distance_mm: 100,
        angle_deg: -5,
        voltage_mv: 15000,
        current_ma: -300,
        battery_temperature_c: 30,
        battery_charge_mah: 2500,
        battery_capacity_mah: 2700,
        cargo_bay_analog: 512,
        oi_mode: OiMode::Safe,
        stream_packet_count: 1,
        requested_velocity_mm_s: 100,
        requested_radius_mm: -32768,
        ..SensorFrame::default()
    }
}

fn frames(events: &[StreamEvent]) -> Vec<Vec<u8>> {
    events
        .iter()
        .filter_map(|e| match e {
            // Re-encoding a decoded frame gives its bytes back, so frames compare as bytes.
            StreamEvent::Frame(f) => Some(encode_stream_frame(&f.packets, &f.sensors)),
            StreamEvent::BadFrame { .. } => None,
        })
        .collect()
}

#[test]
fn hand_built_group_6_frame_checksum_and_decode() {
    let bytes = hand_group_6();
    assert_eq!(bytes.len(), 56);
    // The checksum makes the sum of every byte, header included, 0 mod 256.
    assert_eq!(bytes.iter().fold(0u8, |a, &b| a.wrapping_add(b)), 0);
    assert_eq!(checksum_for(&bytes[..55]), 69);
    // Our encoder produces the same bytes …
    assert_eq!(encode_stream_frame(&[PacketId::GROUP_6], &hand_group_6_sensors()), bytes);
    // … and the parser reads them back.
    let events = StreamParser::new().push(&bytes);
    match events.as_slice() {
        [StreamEvent::Frame(f)] => {
            assert_eq!(f.packets, vec![PacketId::GROUP_6]);
            assert_eq!(f.sensors, hand_group_6_sensors());
        }
        other => panic!("expected one frame, got {other:?}"),
    }
}

/// The working rule is header-inclusive (Create 2 manual, libcreate on real Create 1 robots), not the
/// Create manual's prose. The same frame with the prose's checksum (the header left out: 88) is refused.
#[test]
fn checksum_rule_is_header_inclusive() {
    const { assert!(CHECKSUM_INCLUDES_HEADER) };
    let mut prose = hand_group_6();
    prose[55] = 88;
    let events = StreamParser::new().push(&prose);
    assert_eq!(events.len(), 1);
    assert!(matches!(events[0], StreamEvent::BadFrame { reason: BadFrameReason::Checksum { sum: 19 } }), "{events:?}");
    // A small frame worked by hand too: distance 1 → 19 + 3 + 19 + 0 + 1 = 42, checksum 256 − 42 = 214.
    let f = SensorFrame { distance_mm: 1, ..SensorFrame::default() };
    assert_eq!(encode_stream_frame(&[PacketId::DISTANCE], &f), vec![19, 3, 19, 0, 1, 214]);
}

#[test]
fn frames_merge_into_the_latest_state() {
    let mut p = StreamParser::new();
    let a = SensorFrame { distance_mm: 10, angle_deg: 3, ..SensorFrame::default() };
    let b = SensorFrame { distance_mm: -4, ..SensorFrame::default() };
    p.push(&encode_stream_frame(&[PacketId::DISTANCE, PacketId::ANGLE], &a));
    let events = p.push(&encode_stream_frame(&[PacketId::DISTANCE], &b));
    let StreamEvent::Frame(f) = &events[0] else { panic!("{events:?}") };
    // Angle keeps its last streamed value; the caller sums per-frame distance from `packets`.
    assert_eq!((f.sensors.distance_mm, f.sensors.angle_deg), (-4, 3));
    assert_eq!(p.latest().distance_mm, -4);
    assert_eq!(p.stats().frames, 2);
}

#[test]
fn structural_rejections_and_bad_values() {
    let reason = |bytes: &[u8]| match StreamParser::new().push(bytes).first() {
        Some(StreamEvent::BadFrame { reason }) => reason.clone(),
        other => panic!("{other:?}"),
    };
    assert_eq!(reason(&[19, 3, 99]), BadFrameReason::UnknownPacket { id: 99 });
    // Distance needs 2 data bytes; n = 2 leaves it 1.
    assert_eq!(reason(&[19, 2, 19]), BadFrameReason::LengthMismatch { n: 2, packets_end: 3 });
    // OI mode 9 with a valid checksum: 19 + 2 + 35 + 9 = 65 → 191.
    let r = reason(&[19, 2, 35, 9, 191]);
    assert_eq!(r.to_string(), "OI mode 9 is outside 0…3");
    let mut p = StreamParser::expecting(&[PacketId::DISTANCE]);
    let other = encode_stream_frame(&[PacketId::ANGLE], &SensorFrame::default());
    assert!(matches!(p.push(&other)[0], StreamEvent::BadFrame { reason: BadFrameReason::Unexpected { .. } }));
}

#[test]
fn oversized_stream_frames_are_refused_or_trimmed() {
    let f = SensorFrame::default();
    let five = [PacketId::GROUP_6; 5];
    assert_eq!(try_encode_stream_frame(&five, &f).unwrap_err().to_string(), "stream frame body 265 bytes is outside 0…255");
    // The infallible encoder keeps the four that fit and stays a valid frame.
    let bytes = encode_stream_frame(&five, &f);
    assert_eq!(bytes.len(), 3 + 4 * 53);
    assert!(matches!(&StreamParser::new().push(&bytes)[..], [StreamEvent::Frame(_)]));
}

#[test]
fn every_split_point_of_two_hand_frames() {
    let mut bytes = hand_group_6();
    bytes.extend(encode_stream_frame(&[PacketId::DISTANCE, PacketId::ANGLE], &SensorFrame::default()));
    let whole = StreamParser::new().push(&bytes);
    assert_eq!(frames(&whole).len(), 2);
    for cut in 0..=bytes.len() {
        let mut p = StreamParser::new();
        let mut got = p.push(&bytes[..cut]);
        got.extend(p.push(&bytes[cut..]));
        assert_eq!(got, whole, "cut at {cut}");
    }
    let mut p = StreamParser::new();
    let one_by_one: Vec<StreamEvent> = bytes.iter().flat_map(|b| p.push(std::slice::from_ref(b))).collect();
    assert_eq!(one_by_one, whole);
}

/// How a run of good frames gets damaged between the frames before and after it.
#[derive(Debug, Clone)]
enum Damage {
    /// Bytes of noise between frames.
    Garbage(Vec<u8>),
    /// One byte of the victim frame XOR-ed with a non-zero mask.
    Flip { at: prop::sample::Index, mask: u8 },
    /// One byte of the victim frame lost.
    Drop { at: prop::sample::Index },
    /// The victim frame cut short.
    Truncate { keep: prop::sample::Index },
    /// The victim's length byte replaced.
    Length { n: u8 },
}

fn arb_damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        prop::collection::vec(any::<u8>(), 1..80).prop_map(Damage::Garbage),
        (any::<prop::sample::Index>(), 1u8..=255).prop_map(|(at, mask)| Damage::Flip { at, mask }),
        any::<prop::sample::Index>().prop_map(|at| Damage::Drop { at }),
        any::<prop::sample::Index>().prop_map(|keep| Damage::Truncate { keep }),
        any::<u8>().prop_map(|n| Damage::Length { n }),
    ]
}

fn damaged(victim: &[u8], d: &Damage) -> Vec<u8> {
    let mut v = victim.to_vec();
    match d {
        Damage::Garbage(g) => return g.clone(),
        Damage::Flip { at, mask } => {
            let i = at.index(v.len());
            v[i] ^= mask;
        }
        Damage::Drop { at } => {
            v.remove(at.index(v.len()));
        }
        Damage::Truncate { keep } => v.truncate(keep.index(v.len())),
        Damage::Length { n } => {
            if v[1] == *n {
                v[1] = n.wrapping_add(1);
            } else {
                v[1] = *n;
            }
        }
    }
    v
}

fn arb_frames(min: usize, max: usize) -> impl Strategy<Value = Vec<Vec<u8>>> {
    (arb_stream_ids(), prop::collection::vec(arb_frame(), min..=max))
        .prop_map(|(ids, fs)| fs.iter().map(|f| encode_stream_frame(&ids, f)).collect())
}

fn parse_in_chunks(p: &mut StreamParser, bytes: &[u8], chunk: usize) -> Result<Vec<Vec<u8>>, TestCaseError> {
    let mut events = Vec::new();
    for piece in bytes.chunks(chunk.max(1)) {
        events.extend(p.push(piece));
        prop_assert!(p.pending_len() < MAX_FRAME_LEN);
    }
    Ok(frames(&events))
}

/// `before` good frames, the damage, then `after` good frames (at least one): every good frame must come
/// out, in order. Checked twice: (1) with nothing after `after[0]`, when the parser already knows the
/// layout (a good frame came before, or it was told the request) — the first intact frame is decoded
/// as soon as its last byte is in; (2) with a tail of good frames at least one maximal frame long, as
/// a live stream gives, when it is not.
fn check_resync(before: &[Vec<u8>], damage: &[u8], after: &[Vec<u8>], expect: Option<&[PacketId]>, chunk: usize) -> Result<(), TestCaseError> {
    let new_parser = || match expect {
        Some(ids) => StreamParser::expecting(ids),
        None => StreamParser::new(),
    };
    let mut tail = after.to_vec();
    while tail.iter().map(Vec::len).sum::<usize>() < MAX_FRAME_LEN + after[0].len() {
        tail.push(after[0].clone());
    }
    let mut bytes: Vec<u8> = before.concat();
    bytes.extend_from_slice(damage);
    bytes.extend(tail.concat());
    let got = parse_in_chunks(&mut new_parser(), &bytes, chunk)?;
    let originals: Vec<Vec<u8>> = before.iter().chain(tail.iter()).cloned().collect();
    // Noise can itself form a frame that passes the structure and checksum checks (a chance of about
    // 1 in 256 per false header that gets that far); such a case says nothing about resync.
    prop_assume!(got.iter().all(|g| originals.contains(g)));
    prop_assert_eq!(got, originals);
    if !before.is_empty() || expect.is_some() {
        let mut upto: Vec<u8> = before.concat();
        upto.extend_from_slice(damage);
        upto.extend_from_slice(&after[0]);
        let got = parse_in_chunks(&mut new_parser(), &upto, chunk)?;
        let mut want = before.to_vec();
        want.push(after[0].clone());
        prop_assert_eq!(got, want, "first intact frame after the damage not decoded on arrival");
    }
    Ok(())
}

proptest! {
    /// Random frames of a random stream request round-trip through encode and parse.
    #[test]
    fn random_frames_round_trip(ids in arb_stream_ids(), fs in prop::collection::vec(arb_frame(), 1..5)) {
        let mut bytes = Vec::new();
        for f in &fs {
            bytes.extend(encode_stream_frame(&ids, f));
        }
        let events = StreamParser::new().push(&bytes);
        prop_assert_eq!(events.len(), fs.len());
        for (e, f) in events.iter().zip(&fs) {
            let StreamEvent::Frame(got) = e else { return Err(TestCaseError::fail(format!("{e:?}"))) };
            prop_assert_eq!(&got.packets, &ids);
            prop_assert_eq!(encode_stream_frame(&ids, &got.sensors), encode_stream_frame(&ids, f));
        }
    }

    /// A frame sequence split at any byte boundary decodes exactly as in one piece.
    #[test]
    fn any_split_decodes_the_same(fs in arb_frames(1, 3), cut in any::<prop::sample::Index>()) {
        let bytes = fs.concat();
        let whole = StreamParser::new().push(&bytes);
        let c = cut.index(bytes.len() + 1);
        let mut p = StreamParser::new();
        let mut split = p.push(&bytes[..c]);
        split.extend(p.push(&bytes[c..]));
        prop_assert_eq!(split, whole);
    }

    /// Garbage, a flipped or dropped byte, a truncated frame or a corrupted length never panics, and
    /// every intact frame after the damage is decoded (see `check_resync`).
    #[test]
    fn resyncs_on_the_next_intact_frame(fs in arb_frames(2, 8), split in any::<prop::sample::Index>(), d in arb_damage(), chunk in 1usize..100) {
        let k = split.index(fs.len() - 1); // victim index; at least one intact frame after it
        let victim = &fs[k];
        let after = fs[k + 1..].to_vec();
        let mut before = fs[..k].to_vec();
        if matches!(d, Damage::Garbage(_)) {
            before.push(victim.clone()); // garbage goes between frames; nothing is lost
        }
        check_resync(&before, &damaged(victim, &d), &after, None, chunk)?;
    }

    /// The same with the parser told which stream was requested.
    #[test]
    fn resyncs_when_expecting_the_request(ids in arb_stream_ids(), f in arb_frame(), d in arb_damage(), chunk in 1usize..100) {
        let frame = encode_stream_frame(&ids, &f);
        let before = vec![frame.clone()];
        let after = vec![frame.clone(); 2];
        check_resync(&before, &damaged(&frame, &d), &after, Some(&ids), chunk)?;
    }

    /// Arbitrary bytes in arbitrary chunks: no panic, bounded buffer, every byte accounted for.
    #[test]
    fn arbitrary_bytes_never_panic(chunks in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..700), 0..6)) {
        let mut p = StreamParser::new();
        let mut total = 0u64;
        for c in &chunks {
            let _ = p.push(c);
            total += c.len() as u64;
            prop_assert!(p.pending_len() < MAX_FRAME_LEN);
        }
        let s = p.stats();
        prop_assert!(s.skipped_bytes + p.pending_len() as u64 <= total);
    }
}

#[test]
fn corrupted_length_does_not_hold_back_the_next_frame() {
    let ids = [PacketId::DISTANCE, PacketId::ANGLE];
    let good = |d: i16| encode_stream_frame(&ids, &SensorFrame { distance_mm: d, ..SensorFrame::default() });
    let mut bytes = good(1);
    // Distance 192 makes the checksum 0 (19 + 6 + 19 + 192 + 20 = 256), which reads as id "group 0" when
    // the length is wrong, so the structure walk alone cannot reject the candidate early.
    let mut hurt = good(192);
    assert_eq!(hurt[8], 0);
    hurt[1] = 200; // claims 200 body bytes: would swallow the next frames
    bytes.extend(&hurt);
    bytes.extend(good(3));
    let events = StreamParser::new().push(&bytes);
    let distances: Vec<i16> = events
        .iter()
        .filter_map(|e| if let StreamEvent::Frame(f) = e { Some(f.sensors.distance_mm) } else { None })
        .collect();
    assert_eq!(distances, vec![1, 3]);
    assert!(events.iter().any(|e| matches!(e, StreamEvent::BadFrame { reason: BadFrameReason::Overlapped { n: 200, .. } })), "{events:?}");
}
