//! Link budget against hand arithmetic: 57600 baud 8N1 = 5760 bytes/s = 86.4 bytes per 15 ms.

use crate::link_budget::bytes_per_slot;
use crate::{link_budget, PacketId};

#[test]
fn slot_capacity_at_57600() {
    assert!((bytes_per_slot(57600) - 86.4).abs() < 1e-12);
    assert!((bytes_per_slot(115200) - 172.8).abs() < 1e-12);
}

#[test]
fn group_6_costs_56_bytes_of_86_4() {
    // 19, n, id 6, 52 data bytes, checksum.
    let b = link_budget(&[PacketId::GROUP_6]);
    assert_eq!(b.bytes_per_frame, 56);
    assert!((b.share_of_57600 - 56.0 / 86.4).abs() < 1e-12);
    assert!((b.bytes_per_second - 56.0 / 0.015).abs() < 1e-9);
    assert!(b.fits);
}

#[test]
fn odometry_stream_is_cheap_and_two_group_6_do_not_fit() {
    // 19, n, 19, d, d, 20, a, a, checksum = 9 bytes.
    let b = link_budget(&[PacketId::DISTANCE, PacketId::ANGLE]);
    assert_eq!(b.bytes_per_frame, 9);
    assert!((b.share_of_57600 - 9.0 / 86.4).abs() < 1e-12);
    let two = link_budget(&[PacketId::GROUP_6, PacketId::GROUP_6]);
    assert_eq!(two.bytes_per_frame, 3 + 2 * 53);
    assert!(!two.fits);
}
