//! 142 / 149 replies for a known request.

use crate::{decode_query_reply, query_reply_len, PacketId, QueryReplyReader, SensorFrame};

#[test]
fn query_list_of_distance_and_angle() {
    // `149 2 19 20` → 4 bytes: distance −200, angle 15.
    let ids = [PacketId::DISTANCE, PacketId::ANGLE];
    assert_eq!(query_reply_len(&ids), 4);
    let mut f = SensorFrame::default();
    decode_query_reply(&ids, &[0xFF, 0x38, 0x00, 0x0F], &mut f).expect("4 bytes");
    assert_eq!((f.distance_mm, f.angle_deg), (-200, 15));
    let e = decode_query_reply(&ids, &[0xFF, 0x38, 0x00], &mut f).unwrap_err();
    assert_eq!(e.to_string(), "query reply needs 4 bytes, got 3");
}

#[test]
fn sensors_group_6_reply_arriving_in_pieces() {
    // `142 6` → 52 bytes; OI mode (packet 35) is byte 40 of group 6 (26 bytes of group 0 + 14 of group 4).
    let ids = [PacketId::GROUP_6];
    let mut reply = [0u8; 52];
    reply[40] = 2;
    reply[12] = 0x01; // distance 0x0100 = 256
    let mut r = QueryReplyReader::new(&ids);
    let base = SensorFrame::default();
    assert_eq!(r.push(&reply[..30], &base), (30, None));
    assert_eq!(r.remaining(), 22);
    let mut tail = reply[30..].to_vec();
    tail.extend_from_slice(&[19, 1]); // bytes after the reply are not taken
    let (used, done) = r.push(&tail, &base);
    assert_eq!(used, 22);
    let f = done.expect("complete").expect("valid");
    assert_eq!(f.oi_mode, crate::OiMode::Safe);
    assert_eq!(f.distance_mm, 256);
    assert!(r.is_complete());
}

#[test]
fn encoded_reply_reads_back() {
    use crate::encode_query_reply;
    let ids = [PacketId::BUMPS_WHEEL_DROPS, PacketId::DISTANCE, PacketId::GROUP_3];
    let f = SensorFrame { bump_left: true, distance_mm: -7, voltage_mv: 14000, current_ma: -900, ..SensorFrame::default() };
    let bytes = encode_query_reply(&ids, &f);
    assert_eq!(bytes.len(), 1 + 2 + 10);
    assert_eq!(&bytes[..3], &[0b10, 0xFF, 0xF9]);
    let mut back = SensorFrame::default();
    decode_query_reply(&ids, &bytes, &mut back).expect("own reply");
    assert_eq!(back, f);
}
