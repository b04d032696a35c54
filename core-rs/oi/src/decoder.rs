//! The robot's side of the command link: OI bytes in arbitrary chunks → [`Command`]s. The emulator
//! feeds serial bytes here. Never panics, and holds at most one command's bytes (≤ 257) between calls.
//!
//! Lenient where the robot is: a well-framed command with out-of-spec values (velocity 600, radius
//! 3000) decodes to those values and the emulator clamps them. Errors are only for bytes that cannot
//! be a command: an unknown opcode (skip that one byte and try the next as an opcode), a length field
//! outside the spec (song of 0 or 17 notes, script over 100 bytes: skip the opcode byte only, since the
//! length cannot be trusted to frame anything), or a packet id the Create lacks (the command is framed,
//! so all of it is consumed).

use super::command::{opcode, Command, DriveRadius, Note, MAX_SCRIPT_BYTES, MAX_SONG_NOTES};
use super::packet::PacketId;
use super::OiError;

/// Longest command: Stream/Query List with 255 ids.
pub(crate) const MAX_COMMAND_LEN: usize = 2 + 255;
/// The pending buffer never grows beyond this, whatever the caller pushes at once.
const BUFFER_CAP: usize = 2 * MAX_COMMAND_LEN;

#[derive(Debug, Default, Clone)]
pub struct CommandDecoder {
    pending: Vec<u8>,
}

enum Step {
    NeedMore,
    Item { consumed: usize, item: Result<Command, OiError> },
}

impl CommandDecoder {
    pub fn new() -> Self {
        Self { pending: Vec::with_capacity(BUFFER_CAP) }
    }

    /// Feeds bytes; returns every command (or error) completed by them, in order.
    pub fn push(&mut self, bytes: &[u8]) -> Vec<Result<Command, OiError>> {
        let mut out = Vec::new();
        let mut rest = bytes;
        while !rest.is_empty() {
            if self.pending.is_empty() {
                // Nothing held: decode straight from the caller's bytes, keep only the incomplete tail.
                let used = decode_run(rest, &mut out);
                self.pending.extend_from_slice(&rest[used..]);
                rest = &[];
            } else {
                let room = BUFFER_CAP - self.pending.len();
                let (now, later) = rest.split_at(room.min(rest.len()));
                self.pending.extend_from_slice(now);
                rest = later;
                let used = decode_run(&self.pending, &mut out);
                self.pending.drain(..used);
            }
        }
        out
    }

    /// Bytes held waiting for the rest of a command.
    pub fn pending_len(&self) -> usize {
        self.pending.len()
    }

    /// Drops a half-received command (e.g. after the port was reopened).
    pub fn reset(&mut self) {
        self.pending.clear();
    }
}

/// Decodes every complete command at the start of `buf`; returns the bytes used. What is left is
/// one incomplete command (shorter than `MAX_COMMAND_LEN`).
fn decode_run(buf: &[u8], out: &mut Vec<Result<Command, OiError>>) -> usize {
    let mut at = 0;
    while let Step::Item { consumed, item } = decode_one(&buf[at..]) {
        at += consumed;
        out.push(item);
    }
    at
}

/// Data bytes after the opcode for fixed-size commands; None for variable-size or unknown ones.
fn fixed_data_len(op: u8) -> Option<usize> {
    use opcode::*;
    Some(match op {
        START | CONTROL | SAFE | FULL | SPOT | COVER | COVER_AND_DOCK | PLAY_SCRIPT | SHOW_SCRIPT => 0,
        BAUD | DEMO | LOW_SIDE_DRIVERS | PLAY_SONG | SENSORS | DIGITAL_OUTPUTS | PAUSE_RESUME_STREAM
        | SEND_IR | WAIT_TIME | WAIT_EVENT => 1,
        WAIT_DISTANCE | WAIT_ANGLE => 2,
        LEDS | PWM_LOW_SIDE_DRIVERS => 3,
        DRIVE | DRIVE_DIRECT => 4,
        _ => return None,
    })
}

fn skip_opcode(err: OiError) -> Step {
    Step::Item { consumed: 1, item: Err(err) }
}

fn decode_one(buf: &[u8]) -> Step {
    let Some(&op) = buf.first() else { return Step::NeedMore };
    let total = match fixed_data_len(op) {
        Some(n) => 1 + n,
        None => match op {
            opcode::SONG => {
                let Some(&n) = buf.get(2) else { return Step::NeedMore };
                if n == 0 || n as usize > MAX_SONG_NOTES {
                    return skip_opcode(OiError::range("song length", n.into(), "notes", 1, MAX_SONG_NOTES as i64));
                }
                3 + 2 * n as usize
            }
            opcode::STREAM | opcode::QUERY_LIST => {
                let Some(&n) = buf.get(1) else { return Step::NeedMore };
                2 + n as usize
            }
            opcode::SCRIPT => {
                let Some(&n) = buf.get(1) else { return Step::NeedMore };
                if n as usize > MAX_SCRIPT_BYTES {
                    return skip_opcode(OiError::range("script length", n.into(), "bytes", 0, MAX_SCRIPT_BYTES as i64));
                }
                2 + n as usize
            }
            _ => return skip_opcode(OiError::UnknownOpcode(op)),
        },
    };
    if buf.len() < total {
        return Step::NeedMore;
    }
    Step::Item { consumed: total, item: build(op, &buf[1..total]) }
}

/// `d` holds exactly the command's data bytes.
fn build(op: u8, d: &[u8]) -> Result<Command, OiError> {
    use opcode::*;
    let s16 = |i: usize| i16::from_be_bytes([d[i], d[i + 1]]) as i32;
    let ids = |raw: &[u8]| raw.iter().map(|&id| PacketId::new(id)).collect::<Result<Vec<_>, _>>();
    Ok(match op {
        START => Command::Start,
        BAUD => Command::Baud { code: d[0] },
        CONTROL => Command::Control,
        SAFE => Command::Safe,
        FULL => Command::Full,
        SPOT => Command::Spot,
        COVER => Command::Cover,
        DEMO => Command::Demo { demo: d[0] },
        DRIVE => Command::Drive {
            velocity_mm_s: s16(0),
            radius: DriveRadius::from_code(u16::from_be_bytes([d[2], d[3]])),
        },
        LOW_SIDE_DRIVERS => Command::LowSideDrivers { bits: d[0] },
        LEDS => Command::Leds {
            play: d[0] & 0b0010 != 0,
            advance: d[0] & 0b1000 != 0,
            power_color: d[1],
            power_intensity: d[2],
        },
        SONG => Command::Song {
            number: d[0],
            notes: d[2..].chunks_exact(2).map(|n| Note { note: n[0], duration_64ths: n[1] }).collect(),
        },
        PLAY_SONG => Command::PlaySong { number: d[0] },
        SENSORS => Command::Sensors { packet: PacketId::new(d[0])? },
        COVER_AND_DOCK => Command::CoverAndDock,
        PWM_LOW_SIDE_DRIVERS => Command::PwmLowSideDrivers { ld2: d[0], ld1: d[1], ld0: d[2] },
        DRIVE_DIRECT => Command::DriveDirect { right_mm_s: s16(0), left_mm_s: s16(2) },
        DIGITAL_OUTPUTS => Command::DigitalOutputs { bits: d[0] },
        STREAM => Command::Stream { packets: ids(&d[1..])? },
        QUERY_LIST => Command::QueryList { packets: ids(&d[1..])? },
        // The robot only knows 0 and 1 here; anything else is taken as "resume".
        PAUSE_RESUME_STREAM => Command::PauseResumeStream { resume: d[0] != 0 },
        SEND_IR => Command::SendIr { byte: d[0] },
        SCRIPT => Command::Script { bytes: d[1..].to_vec() },
        PLAY_SCRIPT => Command::PlayScript,
        SHOW_SCRIPT => Command::ShowScript,
        WAIT_TIME => Command::WaitTime { tenths_s: d[0] },
        WAIT_DISTANCE => Command::WaitDistance { distance_mm: s16(0) },
        WAIT_ANGLE => Command::WaitAngle { angle_deg: s16(0) },
        WAIT_EVENT => Command::WaitEvent { event: d[0] as i8 as i32 },
        _ => return Err(OiError::UnknownOpcode(op)),
    })
}
