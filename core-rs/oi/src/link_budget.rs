//! What a stream costs on the serial link. At 57600 baud with 8N1 framing each byte takes 10 bit
//! times, so the link carries 5760 bytes/s = 86.4 bytes in each 15 ms stream slot. A stream that needs
//! more than that cannot keep up and frames queue or get lost; request only the packets you use.

use super::model::Model;
use super::packet::{packet_len, PacketId};
use serde::{Deserialize, Serialize};

pub(crate) const BAUD_DEFAULT: u32 = 57600;
/// Start bit + 8 data bits + stop bit.
pub(crate) const BITS_PER_BYTE_8N1: u32 = 10;
pub(crate) const STREAM_PERIOD_MS: f64 = 15.0;

/// Bytes a 15 ms slot carries at `baud` with 8N1.
pub(crate) fn bytes_per_slot(baud: u32) -> f64 {
    baud as f64 / BITS_PER_BYTE_8N1 as f64 * STREAM_PERIOD_MS / 1000.0
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinkBudget {
    /// Header, length byte, each id and its data, checksum.
    pub bytes_per_frame: usize,
    /// bytes_per_frame / 86.4 (1.0 = the whole 15 ms slot at 57600 baud).
    pub share_of_57600: f64,
    pub bytes_per_second: f64,
    /// The model's baud rate the share below is of.
    pub baud: u32,
    /// bytes_per_frame / the bytes one 15 ms slot carries at `baud` (86.4 at 57600, 172.8 at 115200).
    pub share_of_link: f64,
    /// share_of_link ≤ 1.
    pub fits: bool,
}

/// The cost of streaming `ids` (as sent with opcode 148) at the Create's 57600 baud.
pub fn link_budget(ids: &[PacketId]) -> LinkBudget {
    link_budget_for(Model::Create, ids)
}

/// The cost of streaming `ids` on `model`'s link (57600 or 115200 baud).
pub fn link_budget_for(model: Model, ids: &[PacketId]) -> LinkBudget {
    let bytes_per_frame = 3 + ids.iter().map(|&p| 1 + packet_len(p)).sum::<usize>();
    let share_of_57600 = bytes_per_frame as f64 / bytes_per_slot(BAUD_DEFAULT);
    let share_of_link = bytes_per_frame as f64 / bytes_per_slot(model.baud());
    LinkBudget {
        bytes_per_frame,
        share_of_57600,
        bytes_per_second: bytes_per_frame as f64 * 1000.0 / STREAM_PERIOD_MS,
        baud: model.baud(),
        share_of_link,
        fits: share_of_link <= 1.0,
    }
}
