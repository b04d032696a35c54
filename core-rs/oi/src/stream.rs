//! Opcode-148 stream frames: `19, n, id1, data1…, id2, data2…, checksum`, every 15 ms.
//!
//! [`StreamParser`] takes bytes in any chunking, checks each candidate frame's structure (known ids
//! whose sizes exactly fill `n`) and checksum, and on any failure reports a bad frame and moves on by
//! ONE byte — not the whole claimed frame — so a corrupted length or a dropped byte cannot swallow the
//! good frame that follows. It buffers at most one frame (≤ 258 bytes) between calls.
//!
//! A false header whose length byte claims a long frame would make the parser wait for up to 255
//! bytes, holding back the real frames behind it. So while a candidate is incomplete, the parser looks
//! further into the bytes it holds: a complete, valid frame with the same ids as the last good frame
//! that starts inside the candidate proves the candidate false (a real frame of that layout cannot
//! contain another one), and the parser moves on to it at once.
//!
//! If the parser is told which ids were requested ([`StreamParser::expecting`]), it also rejects any
//! candidate whose length or ids differ right at the length byte.

use super::model::Model;
use super::packet::{decode_in_place, encode_packet, packet_len, PacketId, SensorFrame};
use super::OiError;
use serde::{Deserialize, Serialize};
use std::fmt;

/// First byte of every stream frame.
pub const STREAM_HEADER: u8 = 19;

/// Whether the header byte 19 is part of the checksum sum. The Create manual's prose says the bytes
/// "between the header and the checksum", but the Create 2 manual and libcreate, which streams from
/// real Create 1 robots, include the header: the low byte of the sum of ALL frame bytes, header and
/// checksum included, is 0. We follow the robots, and this constant is the only place that says so.
pub const CHECKSUM_INCLUDES_HEADER: bool = true;

/// Longest possible frame: header, n = 255, 255 body bytes, checksum.
pub(crate) const MAX_FRAME_LEN: usize = 3 + 255;
const BUFFER_CAP: usize = 2 * MAX_FRAME_LEN;

/// The checksum byte that makes `frame_without_checksum` (header first) a valid frame.
pub(crate) fn checksum_for(frame_without_checksum: &[u8]) -> u8 {
    let summed = if CHECKSUM_INCLUDES_HEADER { frame_without_checksum } else { &frame_without_checksum[1.min(frame_without_checksum.len())..] };
    let sum = summed.iter().fold(0u8, |acc, &b| acc.wrapping_add(b));
    sum.wrapping_neg()
}

fn checksum_ok(frame: &[u8]) -> bool {
    let summed = if CHECKSUM_INCLUDES_HEADER { frame } else { &frame[1.min(frame.len())..] };
    summed.iter().fold(0u8, |acc, &b| acc.wrapping_add(b)) == 0
}

/// One good frame: which packets it carried and the sensor state after applying them to all earlier
/// frames (packets not in this frame keep their last streamed value).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StreamFrame {
    pub packets: Vec<PacketId>,
    pub sensors: SensorFrame,
}

#[derive(Debug, Clone, PartialEq)]
pub enum BadFrameReason {
    /// The sum of the frame's bytes (see [`CHECKSUM_INCLUDES_HEADER`]) was this, not 0.
    Checksum { sum: u8 },
    /// The body named an id the parser's model does not have.
    UnknownPacket { id: u8 },
    /// The packets' sizes do not add up to the length byte `n`.
    LengthMismatch { n: u8, packets_end: usize },
    /// The frame is not the stream that was requested.
    Unexpected { n: u8, expected_n: usize },
    /// A value the packet cannot hold (e.g. OI mode 7).
    BadValue(OiError),
    /// Incomplete, but a complete good frame of the last good frame's layout starts inside it.
    Overlapped { n: u8, next_frame_at: usize },
}

impl fmt::Display for BadFrameReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BadFrameReason::Checksum { sum } => write!(f, "checksum: bytes sum to {sum} mod 256, not 0"),
            BadFrameReason::UnknownPacket { id } => write!(f, "packet id {id} is not a packet of this robot model"),
            BadFrameReason::LengthMismatch { n, packets_end } => {
                write!(f, "length byte {n} does not match the packets, which end at byte {packets_end}")
            }
            BadFrameReason::Unexpected { n, expected_n } => {
                write!(f, "length byte {n} or ids differ from the requested stream ({expected_n} bytes)")
            }
            BadFrameReason::BadValue(e) => write!(f, "{e}"),
            BadFrameReason::Overlapped { n, next_frame_at } => {
                write!(f, "length byte {n} would run over a good frame starting {next_frame_at} bytes later")
            }
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum StreamEvent {
    Frame(StreamFrame),
    BadFrame { reason: BadFrameReason },
}

/// Running totals, for the link diagnostics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StreamStats {
    pub frames: u64,
    pub bad_frames: u64,
    /// Bytes dropped while looking for a header (garbage, rejected headers).
    pub skipped_bytes: u64,
}

#[derive(Debug, Clone, Default)]
pub struct StreamParser {
    /// Whose packet ids are valid in a frame.
    model: Model,
    pending: Vec<u8>,
    latest: SensorFrame,
    expected: Option<Expected>,
    /// Ids of the last good frame, for the overlap check.
    last_layout: Option<Expected>,
    stats: StreamStats,
}

#[derive(Debug, Clone, PartialEq)]
struct Expected {
    ids: Vec<PacketId>,
    body_len: usize,
}

enum Candidate {
    NeedMore,
    Reject(BadFrameReason),
    Accept { len: usize, frame: StreamFrame },
}

impl StreamParser {
    /// A parser of the original Create's frames.
    pub fn new() -> Self {
        Self::for_model(Model::Create)
    }

    /// A parser of `model`'s frames (its packet ids; the frame format is the same on both models).
    pub fn for_model(model: Model) -> Self {
        Self { model, pending: Vec::with_capacity(BUFFER_CAP), ..Self::default() }
    }

    /// A parser that only accepts frames of exactly this stream request (what was sent with 148).
    pub fn expecting(ids: &[PacketId]) -> Self {
        Self::expecting_on(Model::Create, ids)
    }

    /// The same on `model`.
    pub fn expecting_on(model: Model, ids: &[PacketId]) -> Self {
        let mut p = Self::for_model(model);
        p.set_expected(Some(ids));
        p
    }

    pub fn model(&self) -> Model {
        self.model
    }

    /// Changes (or clears) the stream the parser expects, e.g. after a new 148 request.
    pub fn set_expected(&mut self, ids: Option<&[PacketId]>) {
        self.expected = ids.map(|ids| Expected {
            ids: ids.to_vec(),
            body_len: ids.iter().map(|&p| 1 + packet_len(p)).sum(),
        });
    }

    /// The merged sensor state of every good frame so far.
    pub fn latest(&self) -> &SensorFrame {
        &self.latest
    }

    pub fn stats(&self) -> StreamStats {
        self.stats
    }

    /// Bytes held back as the possible start of a frame (never more than one frame's worth).
    pub fn pending_len(&self) -> usize {
        self.pending.len()
    }

    /// Forgets held bytes (e.g. after the port was reopened); keeps the merged state and stats.
    pub fn reset(&mut self) {
        self.pending.clear();
    }

    /// Feeds bytes; returns the frames and bad frames they completed, in order.
    pub fn push(&mut self, bytes: &[u8]) -> Vec<StreamEvent> {
        let mut events = Vec::new();
        let mut rest = bytes;
        // Taken out so `scan` can borrow it while updating the rest of `self`.
        let mut pending = std::mem::take(&mut self.pending);
        while !rest.is_empty() {
            if pending.is_empty() {
                // Nothing held: parse straight from the caller's bytes and keep only the incomplete
                // tail, which is shorter than one frame.
                let used = self.scan(rest, &mut events);
                pending.extend_from_slice(&rest[used..]);
                rest = &[];
            } else {
                let room = BUFFER_CAP - pending.len();
                let (now, later) = rest.split_at(room.min(rest.len()));
                pending.extend_from_slice(now);
                rest = later;
                let used = self.scan(&pending, &mut events);
                pending.drain(..used);
            }
        }
        self.pending = pending;
        events
    }

    /// Parses as much of `buf` as possible; returns how many bytes were used up. What is left is
    /// the start of one incomplete candidate frame.
    fn scan(&mut self, buf: &[u8], events: &mut Vec<StreamEvent>) -> usize {
        let mut at = 0;
        loop {
            let Some(offset) = buf[at..].iter().position(|&b| b == STREAM_HEADER) else {
                self.stats.skipped_bytes += (buf.len() - at) as u64;
                return buf.len();
            };
            self.stats.skipped_bytes += offset as u64;
            at += offset;
            match candidate(self.model, &buf[at..], self.expected.as_ref(), &self.latest) {
                Candidate::NeedMore => match self.overlapping_frame(&buf[at..]) {
                    Some(reason) => {
                        self.stats.bad_frames += 1;
                        self.stats.skipped_bytes += 1;
                        events.push(StreamEvent::BadFrame { reason });
                        at += 1;
                    }
                    None => return at,
                },
                Candidate::Reject(reason) => {
                    self.stats.bad_frames += 1;
                    self.stats.skipped_bytes += 1;
                    events.push(StreamEvent::BadFrame { reason });
                    at += 1;
                }
                Candidate::Accept { len, frame } => {
                    self.stats.frames += 1;
                    if self.last_layout.as_ref().map(|l| &l.ids) != Some(&frame.packets) {
                        self.last_layout = Some(Expected { ids: frame.packets.clone(), body_len: len - 3 });
                    }
                    self.latest = frame.sensors.clone();
                    events.push(StreamEvent::Frame(frame));
                    at += len;
                }
            }
        }
    }

    /// For an incomplete candidate at `held[0]`: a complete good frame of the last good layout starting
    /// inside it, if the held bytes contain one.
    fn overlapping_frame(&self, held: &[u8]) -> Option<BadFrameReason> {
        let layout = self.last_layout.as_ref()?;
        let n = *held.get(1)?;
        let inside = &held[1..held.len().min(3 + n as usize)];
        inside.iter().enumerate().filter(|&(_, &b)| b == STREAM_HEADER).find_map(|(i, _)| {
            let start = 1 + i;
            match candidate(self.model, &held[start..], Some(layout), &self.latest) {
                Candidate::Accept { .. } => Some(BadFrameReason::Overlapped { n, next_frame_at: start }),
                _ => None,
            }
        })
    }
}

/// Judges the frame that would start at `buf[0]` (a header byte) with the bytes there are so far,
/// rejecting as early as the bytes allow. `expected` pins the layout; `latest` is the state a good
/// frame's packets are applied to.
fn candidate(model: Model, buf: &[u8], expected: Option<&Expected>, latest: &SensorFrame) -> Candidate {
    let Some(&n) = buf.get(1) else { return Candidate::NeedMore };
    let n_usize = n as usize;
    if let Some(exp) = expected {
        if exp.body_len != n_usize {
            return Candidate::Reject(BadFrameReason::Unexpected { n, expected_n: exp.body_len });
        }
    }
    // Walk id/data pairs over the body bytes present.
    let body = &buf[2..buf.len().min(2 + n_usize)];
    let mut i = 0;
    let mut index = 0;
    while i < body.len() {
        let id = match model.packet(body[i]) {
            Ok(id) => id,
            Err(_) => return Candidate::Reject(BadFrameReason::UnknownPacket { id: body[i] }),
        };
        if let Some(exp) = expected {
            if exp.ids.get(index) != Some(&id) {
                return Candidate::Reject(BadFrameReason::Unexpected { n, expected_n: exp.body_len });
            }
        }
        i += 1 + packet_len(id);
        index += 1;
        if i > n_usize {
            return Candidate::Reject(BadFrameReason::LengthMismatch { n, packets_end: i });
        }
    }
    let len = 3 + n_usize;
    if buf.len() < len {
        return Candidate::NeedMore;
    }
    let frame_bytes = &buf[..len];
    if !checksum_ok(frame_bytes) {
        let sum = frame_bytes.iter().skip(usize::from(!CHECKSUM_INCLUDES_HEADER)).fold(0u8, |a, &b| a.wrapping_add(b));
        return Candidate::Reject(BadFrameReason::Checksum { sum });
    }
    // Structure and checksum hold: decode onto a copy so a bad value leaves the state untouched.
    let mut sensors = latest.clone();
    let mut packets = Vec::with_capacity(index);
    let body = &frame_bytes[2..2 + n_usize];
    let mut i = 0;
    while i < body.len() {
        // Ids were validated by the walk above.
        let Ok(id) = model.packet(body[i]) else { break };
        let data = &body[i + 1..i + 1 + packet_len(id)];
        if let Err(e) = decode_in_place(id, data, &mut sensors) {
            return Candidate::Reject(BadFrameReason::BadValue(e));
        }
        packets.push(id);
        i += 1 + data.len();
    }
    Candidate::Accept { len, frame: StreamFrame { packets, sensors } }
}

/// A stream frame as the robot sends it for `ids` and `frame` (the emulator's side). The length byte
/// holds at most 255 bytes of ids and data; ids that would not fit are left out, so the frame is
/// always valid (a request that large is refused by `Command::Stream`'s encoder anyway).
pub fn encode_stream_frame(ids: &[PacketId], frame: &SensorFrame) -> Vec<u8> {
    let mut body_len = 0usize;
    let fitting = ids
        .iter()
        .take_while(|&&p| {
            body_len += 1 + packet_len(p);
            body_len <= 255
        })
        .count();
    match try_encode_stream_frame(&ids[..fitting], frame) {
        Ok(bytes) => bytes,
        Err(_) => vec![STREAM_HEADER, 0, checksum_for(&[STREAM_HEADER, 0])],
    }
}

/// Like [`encode_stream_frame`] but refuses a stream whose body exceeds the 255 bytes `n` can count.
pub fn try_encode_stream_frame(ids: &[PacketId], frame: &SensorFrame) -> Result<Vec<u8>, OiError> {
    let body_len: usize = ids.iter().map(|&p| 1 + packet_len(p)).sum();
    OiError::check("stream frame body", body_len as i64, "bytes", 0, 255)?;
    let mut out = Vec::with_capacity(3 + body_len);
    out.push(STREAM_HEADER);
    out.push(body_len as u8);
    for &id in ids {
        out.push(id.id());
        encode_packet(id, frame, &mut out);
    }
    let c = checksum_for(&out);
    out.push(c);
    Ok(out)
}
