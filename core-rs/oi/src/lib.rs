//! The iRobot Open Interface as bytes: the report's COIL (5.3.2), rebuilt without a serial port, for
//! two models — the original Create (OI v2) and the Create 2 (Roomba 600). Everything here is pure:
//! bytes in, typed values out, and back.
//!
//! - [`model`]: [`Model`] and its [`ModelSpec`], the one table of what differs between the robots.
//! - [`command`]: a typed [`Command`] per opcode 128–158 with range-checked [`Command::encode`].
//! - [`decoder`]: [`CommandDecoder`], the robot's side — a byte stream in, commands out (the emulator).
//! - [`packet`]: sensor packets 7–42 and groups 0–6 ([`PacketId`]) into one typed [`SensorFrame`].
//! - [`stream`]: [`StreamParser`] for opcode-148 frames, checksum-validated and resynchronising,
//!   and [`encode_stream_frame`] for the emulator.
//! - [`query`]: replies to 142 (Sensors) and 149 (Query List) for a known request.
//! - [`link_budget()`]: what a chosen stream costs on the 57600-baud link per 15 ms slot.
//! - [`fuzz`]: the random-input harness for both byte readers (tests and `examples/fuzz_oi.rs`).
//!
//! Facts come from the OI manual as summarised in `shared/docs/create-oi.md`; where sources disagree
//! (the stream checksum) the chosen rule is one constant with a test saying why.

// Everything is crate-private unless the crate root exports it.
#![warn(unreachable_pub)]

mod command;
mod decoder;
#[cfg(any(test, feature = "fuzz"))]
pub mod fuzz;
mod link_budget;
mod model;
mod packet;
mod query;
mod stream;

pub use command::{Command, CommandKind, DriveRadius, Note};
pub use decoder::CommandDecoder;
pub use link_budget::{link_budget, link_budget_for, LinkBudget};
pub use model::{Encoders, HomeBaseCodes, Model, ModelSpec};
pub use packet::{
    decode_packet, encode_packet, fields_of, group_members, packet_len, ChargingState, OiMode, PacketId,
    SensorFrame,
};
pub use query::{decode_query_reply, encode_query_reply, query_reply_len, QueryReplyReader};
pub use stream::{
    encode_stream_frame, try_encode_stream_frame, BadFrameReason, StreamEvent, StreamFrame,
    StreamParser, StreamStats, CHECKSUM_INCLUDES_HEADER, STREAM_HEADER,
};

use std::fmt;

/// Everything that can go wrong turning values into OI bytes or bytes into values. Messages name the
/// offending value and what would have been allowed, e.g. "velocity 600 mm/s is outside −500…500".
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum OiError {
    /// A value does not fit the field the spec gives it.
    #[error("{what} {value}{unit} is outside {min}…{max}", value = Signed(*.value), unit = unit_suffix(.unit), min = Signed(*.min), max = Signed(*.max))]
    OutOfRange {
        what: &'static str,
        value: i64,
        unit: &'static str,
        min: i64,
        max: i64,
    },
    /// A byte where an opcode was expected is not one of the model's opcodes.
    #[error("byte {op} is not an OI opcode of the {model} ({})", model.spec().missing_commands_text)]
    UnknownOpcode { op: u8, model: Model },
    /// A packet id the model does not have.
    #[error("packet id {id} is outside {}", model.spec().packets_text)]
    UnknownPacket { id: u8, model: Model },
    /// A command the model does not have; it is refused before any byte is sent.
    #[error("{command} (opcode {opcode}) does not exist on the {model}: {}; nothing was sent", model.spec().missing_commands_text)]
    NotOnModel { command: &'static str, opcode: u8, model: Model },
    /// A model name that is neither `create` nor `create2`.
    #[error("robot model {0:?} is not one of create, create2")]
    UnknownModel(String),
    /// A packet or reply got a different number of bytes than its size.
    #[error("{what} needs {expected} bytes, got {got}")]
    WrongLength {
        what: &'static str,
        expected: usize,
        got: usize,
    },
}

impl OiError {
    pub(crate) fn range(what: &'static str, value: i64, unit: &'static str, min: i64, max: i64) -> Self {
        OiError::OutOfRange { what, value, unit, min, max }
    }

    /// Ok if `min <= value <= max`, else the range error naming the value.
    pub(crate) fn check(what: &'static str, value: i64, unit: &'static str, min: i64, max: i64) -> Result<(), Self> {
        if (min..=max).contains(&value) {
            Ok(())
        } else {
            Err(Self::range(what, value, unit, min, max))
        }
    }
}

/// Prints negative numbers with a real minus sign (U+2212), as the error messages are read by people.
struct Signed(i64);

impl fmt::Display for Signed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0 < 0 {
            write!(f, "\u{2212}{}", self.0.unsigned_abs())
        } else {
            write!(f, "{}", self.0)
        }
    }
}

fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

#[cfg(test)]
mod tests;
