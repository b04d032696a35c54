//! Replies to Sensors (142) and Query List (149): the requested packets' bytes back to back, with no
//! header and no checksum. Nothing in the bytes says where a reply starts, so they can only be read
//! for a known request — and must not be mixed with a running stream (see `create-oi.md`).

use super::packet::{decode_packet, packet_len, PacketId, SensorFrame};
use super::OiError;

/// Bytes the reply to a query for `ids` has (a 142 request is a one-id list).
pub fn query_reply_len(ids: &[PacketId]) -> usize {
    ids.iter().map(|&p| packet_len(p)).sum()
}

/// Decodes a complete reply to a query for `ids` into `frame`; it must be exactly the reply's length.
/// On an error `frame` is left as it was.
pub fn decode_query_reply(ids: &[PacketId], reply: &[u8], frame: &mut SensorFrame) -> Result<(), OiError> {
    let expected = query_reply_len(ids);
    if reply.len() != expected {
        return Err(OiError::WrongLength { what: "query reply", expected, got: reply.len() });
    }
    let mut next = frame.clone();
    let mut at = 0;
    for &id in ids {
        let n = packet_len(id);
        decode_packet(id, &reply[at..at + n], &mut next)?;
        at += n;
    }
    *frame = next;
    Ok(())
}

/// Collects a reply that arrives in pieces, for one outstanding request.
#[derive(Debug, Clone)]
pub struct QueryReplyReader {
    ids: Vec<PacketId>,
    expected: usize,
    got: Vec<u8>,
}

impl QueryReplyReader {
    pub fn new(ids: &[PacketId]) -> Self {
        let expected = query_reply_len(ids);
        Self { ids: ids.to_vec(), expected, got: Vec::with_capacity(expected) }
    }

    /// Takes bytes until the reply is complete. Returns how many of `bytes` belonged to the reply and,
    /// once complete, the decoded reply (applied to a copy of `base`). Bytes past the reply are left
    /// for the caller.
    pub fn push(&mut self, bytes: &[u8], base: &SensorFrame) -> (usize, Option<Result<SensorFrame, OiError>>) {
        let take = (self.expected - self.got.len()).min(bytes.len());
        self.got.extend_from_slice(&bytes[..take]);
        if self.got.len() < self.expected {
            return (take, None);
        }
        let mut frame = base.clone();
        let result = decode_query_reply(&self.ids, &self.got, &mut frame).map(|()| frame);
        (take, Some(result))
    }

    pub fn is_complete(&self) -> bool {
        self.got.len() == self.expected
    }

    pub fn remaining(&self) -> usize {
        self.expected - self.got.len()
    }
}

/// The reply bytes the robot sends for a 142 / 149 request of `ids` (the emulator's side).
pub fn encode_query_reply(ids: &[PacketId], frame: &SensorFrame) -> Vec<u8> {
    let mut out = Vec::with_capacity(query_reply_len(ids));
    for &id in ids {
        super::packet::encode_packet(id, frame, &mut out);
    }
    out
}
