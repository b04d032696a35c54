//! The robot's side of the command link: OI bytes in arbitrary chunks → [`Command`]s. The emulator
//! feeds serial bytes here. Never panics, and holds at most one command's bytes (≤ 257) between calls.
//!
//! Lenient where the robot is: a well-framed command with out-of-spec values (velocity 600, radius
//! 3000) decodes to those values and the emulator clamps them. Errors are only for bytes that cannot
//! be a command: an unknown opcode (skip that one byte and try the next as an opcode), a length field
//! outside the spec (song of 0 or 17 notes, script over 100 bytes: skip the opcode byte only, since the
//! length cannot be trusted to frame anything), or a packet id the Create lacks (the command is framed,
//! so all of it is consumed).

use super::command::{Command, CommandKind, DriveRadius, Framing, Note, MAX_SCRIPT_BYTES, MAX_SONG_NOTES};
use super::model::Model;
use super::OiError;

/// Longest command: Stream/Query List with 255 ids.
pub(crate) const MAX_COMMAND_LEN: usize = 2 + 255;
/// The pending buffer never grows beyond this, whatever the caller pushes at once.
const BUFFER_CAP: usize = 2 * MAX_COMMAND_LEN;

/// Decodes one model's commands: which opcodes exist, what they mean and which packet ids they may
/// name come from the model's table (`ModelSpec::commands`).
#[derive(Debug, Default, Clone)]
pub struct CommandDecoder {
    pending: Vec<u8>,
    model: Model,
}

enum Step {
    NeedMore,
    Item { consumed: usize, item: Result<Command, OiError> },
}

impl CommandDecoder {
    /// The original Create's decoder.
    pub fn new() -> Self {
        Self::for_model(Model::Create)
    }

    pub fn for_model(model: Model) -> Self {
        Self { pending: Vec::with_capacity(BUFFER_CAP), model }
    }

    pub fn model(&self) -> Model {
        self.model
    }

    /// Feeds bytes; returns every command (or error) completed by them, in order.
    pub fn push(&mut self, bytes: &[u8]) -> Vec<Result<Command, OiError>> {
        let mut out = Vec::new();
        let mut rest = bytes;
        while !rest.is_empty() {
            if self.pending.is_empty() {
                // Nothing held: decode straight from the caller's bytes, keep only the incomplete tail.
                let used = decode_run(self.model, rest, &mut out);
                self.pending.extend_from_slice(&rest[used..]);
                rest = &[];
            } else {
                let room = BUFFER_CAP - self.pending.len();
                let (now, later) = rest.split_at(room.min(rest.len()));
                self.pending.extend_from_slice(now);
                rest = later;
                let used = decode_run(self.model, &self.pending, &mut out);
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
fn decode_run(model: Model, buf: &[u8], out: &mut Vec<Result<Command, OiError>>) -> usize {
    let mut at = 0;
    while let Step::Item { consumed, item } = decode_one(model, &buf[at..]) {
        at += consumed;
        out.push(item);
    }
    at
}

fn skip_opcode(err: OiError) -> Step {
    Step::Item { consumed: 1, item: Err(err) }
}

fn decode_one(model: Model, buf: &[u8]) -> Step {
    let Some(&op) = buf.first() else { return Step::NeedMore };
    let Some(kind) = model.command_at(op) else { return skip_opcode(OiError::UnknownOpcode { op, model }) };
    let total = match kind.framing() {
        Framing::Fixed(n) => 1 + n,
        Framing::Song => {
            let Some(&n) = buf.get(2) else { return Step::NeedMore };
            if n == 0 || n as usize > MAX_SONG_NOTES {
                return skip_opcode(OiError::range("song length", n.into(), "notes", 1, MAX_SONG_NOTES as i64));
            }
            3 + 2 * n as usize
        }
        Framing::Counted => {
            let Some(&n) = buf.get(1) else { return Step::NeedMore };
            2 + n as usize
        }
        Framing::Script => {
            let Some(&n) = buf.get(1) else { return Step::NeedMore };
            if n as usize > MAX_SCRIPT_BYTES {
                return skip_opcode(OiError::range("script length", n.into(), "bytes", 0, MAX_SCRIPT_BYTES as i64));
            }
            2 + n as usize
        }
    };
    if buf.len() < total {
        return Step::NeedMore;
    }
    Step::Item { consumed: total, item: build(model, kind, &buf[1..total]) }
}

/// `d` holds exactly the command's data bytes.
fn build(model: Model, kind: CommandKind, d: &[u8]) -> Result<Command, OiError> {
    use CommandKind as K;
    let s16 = |i: usize| i16::from_be_bytes([d[i], d[i + 1]]) as i32;
    let ids = |raw: &[u8]| raw.iter().map(|&id| model.packet(id)).collect::<Result<Vec<_>, _>>();
    let four = |d: &[u8]| [d[0], d[1], d[2], d[3]];
    Ok(match kind {
        K::Start => Command::Start,
        K::Baud => Command::Baud { code: d[0] },
        K::Control => Command::Control,
        K::Safe => Command::Safe,
        K::Full => Command::Full,
        K::Spot => Command::Spot,
        K::Cover => Command::Cover,
        K::Demo => Command::Demo { demo: d[0] },
        K::Drive => Command::Drive {
            velocity_mm_s: s16(0),
            radius: DriveRadius::from_code(u16::from_be_bytes([d[2], d[3]])),
        },
        K::LowSideDrivers => Command::LowSideDrivers { bits: d[0] },
        K::Leds => Command::Leds {
            play: d[0] & 0b0010 != 0,
            advance: d[0] & 0b1000 != 0,
            power_color: d[1],
            power_intensity: d[2],
        },
        K::Song => Command::Song {
            number: d[0],
            notes: d[2..].chunks_exact(2).map(|n| Note { note: n[0], duration_64ths: n[1] }).collect(),
        },
        K::PlaySong => Command::PlaySong { number: d[0] },
        K::Sensors => Command::Sensors { packet: model.packet(d[0])? },
        K::CoverAndDock => Command::CoverAndDock,
        K::PwmLowSideDrivers => Command::PwmLowSideDrivers { ld2: d[0], ld1: d[1], ld0: d[2] },
        K::DriveDirect => Command::DriveDirect { right_mm_s: s16(0), left_mm_s: s16(2) },
        K::DigitalOutputs => Command::DigitalOutputs { bits: d[0] },
        K::Stream => Command::Stream { packets: ids(&d[1..])? },
        K::QueryList => Command::QueryList { packets: ids(&d[1..])? },
        // The robot only knows 0 and 1 here; anything else is taken as "resume".
        K::PauseResumeStream => Command::PauseResumeStream { resume: d[0] != 0 },
        K::SendIr => Command::SendIr { byte: d[0] },
        K::Script => Command::Script { bytes: d[1..].to_vec() },
        K::PlayScript => Command::PlayScript,
        K::ShowScript => Command::ShowScript,
        K::WaitTime => Command::WaitTime { tenths_s: d[0] },
        K::WaitDistance => Command::WaitDistance { distance_mm: s16(0) },
        K::WaitAngle => Command::WaitAngle { angle_deg: s16(0) },
        K::WaitEvent => Command::WaitEvent { event: d[0] as i8 as i32 },
        K::Reset => Command::Reset,
        K::Power => Command::Power,
        K::Clean => Command::Clean,
        K::Max => Command::Max,
        K::Motors => Command::Motors { bits: d[0] },
        K::SeekDock => Command::SeekDock,
        K::PwmMotors => Command::PwmMotors { main_brush: d[0] as i8 as i32, side_brush: d[1] as i8 as i32, vacuum: d[2] },
        K::DrivePwm => Command::DrivePwm { right_pwm: s16(0), left_pwm: s16(2) },
        K::SchedulingLeds => Command::SchedulingLeds { weekdays: d[0], leds: d[1] },
        K::DigitLedsRaw => Command::DigitLedsRaw { digits: four(d) },
        K::DigitLedsAscii => Command::DigitLedsAscii { chars: four(d) },
        K::Buttons => Command::Buttons { bits: d[0] },
        K::Schedule => {
            let mut bytes = [0u8; 15];
            bytes.copy_from_slice(&d[..15]);
            Command::Schedule { bytes }
        }
        K::SetDayTime => Command::SetDayTime { day: d[0], hour: d[1], minute: d[2] },
        K::Stop => Command::Stop,
    })
}
