//! Which robot the OI bytes are for. The original Create (OI v2, 2007–2013) and the Create 2 (a
//! Roomba 600 with a serial port) share the codec's bones — the stream frame, the checksum, packets
//! 7–42 with the same sizes, Drive and Drive Direct — and differ in the details this module lists:
//! baud, which opcodes exist and what they mean, the packets and groups beyond 42, the number of song
//! slots, the wheel geometry and encoders, the Home Base codes and the Passive-mode sleep.
//!
//! Every model difference the codec, the engine and the emulator act on is a field of [`ModelSpec`];
//! nothing else in the workspace asks "is this a Create 2". Sources: the Create OI v2 manual
//! (`shared/docs/create-oi.md`) and iRobot's Create 2 OI specification (`docs/CREATE2-OI.md`).

use super::command::CommandKind;
use super::OiError;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The robot at the other end of the serial cable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// The original iRobot Create (OI v2).
    #[default]
    Create,
    /// The iRobot Create 2 / Roomba 600.
    Create2,
}

/// The Home Base's IR codes as a model sends them in the IR packets (17, 52, 53): a fixed prefix
/// plus one bit per beam the receiver sees. The red buoy is the right-hand one as seen from the room.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct HomeBaseCodes {
    /// The code with no beam bit set ("reserved"): 240 on the Create, 160 on the Roomba 600.
    pub reserved: u8,
    pub force_field_bit: u8,
    pub green_bit: u8,
    pub red_bit: u8,
}

impl HomeBaseCodes {
    /// The IR byte for this mix of beams (never the reserved code alone when a beam is seen).
    pub fn code(&self, red: bool, green: bool, force_field: bool) -> u8 {
        let mut c = self.reserved;
        if red {
            c |= self.red_bit;
        }
        if green {
            c |= self.green_bit;
        }
        if force_field {
            c |= self.force_field_bit;
        }
        c
    }

    /// (red, green, force field) for a Home Base code, None for anything else (nothing received,
    /// remote control codes, the bare reserved code).
    pub fn beams(&self, byte: u8) -> Option<(bool, bool, bool)> {
        let bits = self.force_field_bit | self.green_bit | self.red_bit;
        if byte & !bits != self.reserved || byte == self.reserved {
            return None;
        }
        Some((byte & self.red_bit != 0, byte & self.green_bit != 0, byte & self.force_field_bit != 0))
    }
}

/// Wheel encoders streamed as raw counts (the Create 2's packets 43/44).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Encoders {
    pub counts_per_rev: f64,
    pub wheel_diameter_mm: f64,
}

impl Encoders {
    /// Wheel travel of one count: π · diameter / counts per revolution.
    pub fn mm_per_count(&self) -> f64 {
        std::f64::consts::PI * self.wheel_diameter_mm / self.counts_per_rev
    }
}

/// Everything that differs between the models, in one table per model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelSpec {
    /// The name settings, the CLI and the page use: `create`, `create2`.
    pub name: &'static str,
    pub label: &'static str,
    /// The baud rate the robot talks at after power-on (8N1, no flow control).
    pub baud: u32,
    /// Highest single packet id; single packets are 7…this.
    pub max_packet: u8,
    /// Group ids, each with its first and last single packet (groups are contiguous runs).
    pub groups: &'static [(u8, u8, u8)],
    /// Human text of the valid ids, for errors.
    pub packets_text: &'static str,
    /// The commands the robot has; any other command is refused before a byte is sent.
    pub commands: &'static [CommandKind],
    /// Why a missing command is missing, for the refusal's message.
    pub missing_commands_text: &'static str,
    /// Song slots 0…songs−1.
    pub songs: u8,
    pub wheel_base_mm: f64,
    /// Raw encoder counts (43/44) exist: the tracker integrates them instead of 19/20.
    pub encoders: Option<Encoders>,
    /// The light bumper (45–51) exists.
    pub light_bumper: bool,
    /// The cargo bay (digital inputs 32, analog 33 where emss wires its IR range finder) exists.
    pub cargo_bay: bool,
    /// Dock IR receivers: omni (17) always; left/right (52, 53) where true.
    pub side_ir_receivers: bool,
    pub home_base: HomeBaseCodes,
    /// The IR packets' value when nothing is received: 255 on the Create; the Create 2 spec lists no
    /// such code and its receivers read 0 when idle.
    pub ir_nothing: u8,
    /// The encoders under-report with speed as the report's table 7-1 measured on the original Create
    /// (the tracker's `table_7_1` calibration and the emulator's noise model are that robot's).
    pub odometry_table_7_1: bool,
    /// Passive mode with no command goes to sleep after this long on battery (None: never).
    pub passive_sleep_ms: Option<f64>,
}

use CommandKind as K;

const CREATE_COMMANDS: &[CommandKind] = &[
    K::Start, K::Baud, K::Control, K::Safe, K::Full, K::Spot, K::Cover, K::Demo, K::Drive,
    K::LowSideDrivers, K::Leds, K::Song, K::PlaySong, K::Sensors, K::CoverAndDock,
    K::PwmLowSideDrivers, K::DriveDirect, K::DigitalOutputs, K::Stream, K::QueryList,
    K::PauseResumeStream, K::SendIr, K::Script, K::PlayScript, K::ShowScript, K::WaitTime,
    K::WaitDistance, K::WaitAngle, K::WaitEvent,
];

const CREATE2_COMMANDS: &[CommandKind] = &[
    K::Reset, K::Start, K::Baud, K::Control, K::Safe, K::Full, K::Power, K::Spot, K::Clean, K::Max,
    K::Drive, K::Motors, K::Leds, K::Song, K::PlaySong, K::Sensors, K::SeekDock, K::PwmMotors,
    K::DriveDirect, K::DrivePwm, K::Stream, K::QueryList, K::PauseResumeStream, K::SchedulingLeds,
    K::DigitLedsRaw, K::DigitLedsAscii, K::Buttons, K::Schedule, K::SetDayTime, K::Stop,
];

const CREATE_GROUPS: &[(u8, u8, u8)] =
    &[(0, 7, 26), (1, 7, 16), (2, 17, 20), (3, 21, 26), (4, 27, 34), (5, 35, 42), (6, 7, 42)];

const CREATE2_GROUPS: &[(u8, u8, u8)] = &[
    (0, 7, 26), (1, 7, 16), (2, 17, 20), (3, 21, 26), (4, 27, 34), (5, 35, 42), (6, 7, 42),
    (100, 7, 58), (101, 43, 58), (106, 46, 51), (107, 54, 58),
];

static CREATE: ModelSpec = ModelSpec {
    name: "create",
    label: "iRobot Create",
    baud: 57600,
    max_packet: 42,
    groups: CREATE_GROUPS,
    packets_text: "0…42 (groups 0–6, packets 7–42)",
    commands: CREATE_COMMANDS,
    missing_commands_text: "the Create's opcodes are 128–158 except 133 and 146",
    songs: 16,
    wheel_base_mm: 258.0,
    encoders: None,
    light_bumper: false,
    cargo_bay: true,
    side_ir_receivers: false,
    home_base: HomeBaseCodes { reserved: 240, force_field_bit: 2, green_bit: 4, red_bit: 8 },
    ir_nothing: 255,
    odometry_table_7_1: true,
    passive_sleep_ms: None,
};

static CREATE2: ModelSpec = ModelSpec {
    name: "create2",
    label: "iRobot Create 2",
    baud: 115_200,
    max_packet: 58,
    groups: CREATE2_GROUPS,
    packets_text: "packets 7–58 and groups 0–6, 100, 101, 106, 107 of the Create 2",
    commands: CREATE2_COMMANDS,
    missing_commands_text: "the Create 2 has no scripts, waits, Send IR, demos or cargo bay IO",
    songs: 5,
    wheel_base_mm: 235.0,
    encoders: Some(Encoders { counts_per_rev: 508.8, wheel_diameter_mm: 72.0 }),
    light_bumper: true,
    cargo_bay: false,
    side_ir_receivers: true,
    home_base: HomeBaseCodes { reserved: 160, force_field_bit: 1, green_bit: 4, red_bit: 8 },
    ir_nothing: 0,
    odometry_table_7_1: false,
    passive_sleep_ms: Some(5.0 * 60_000.0),
};

impl Model {
    pub const ALL: [Model; 2] = [Model::Create, Model::Create2];

    pub fn spec(self) -> &'static ModelSpec {
        match self {
            Model::Create => &CREATE,
            Model::Create2 => &CREATE2,
        }
    }

    pub fn name(self) -> &'static str {
        self.spec().name
    }

    pub fn label(self) -> &'static str {
        self.spec().label
    }

    pub fn baud(self) -> u32 {
        self.spec().baud
    }

    /// Reads `create` / `create2` (as the CLI, settings and page write them).
    pub fn parse(s: &str) -> Result<Model, OiError> {
        Model::ALL
            .into_iter()
            .find(|m| m.name() == s.trim())
            .ok_or_else(|| OiError::UnknownModel(s.to_string()))
    }

    /// Whether `id` (a single packet or a group) exists on this model.
    pub fn has_packet(self, id: u8) -> bool {
        let spec = self.spec();
        (7..=spec.max_packet).contains(&id) || spec.groups.iter().any(|g| g.0 == id)
    }

    /// First and last single packet of group `id`, if this model has the group.
    pub fn group_range(self, id: u8) -> Option<(u8, u8)> {
        self.spec().groups.iter().find(|g| g.0 == id).map(|g| (g.1, g.2))
    }

    pub fn supports(self, kind: CommandKind) -> bool {
        self.spec().commands.contains(&kind)
    }

    /// The command this model's opcode byte starts, if any.
    pub fn command_at(self, opcode: u8) -> Option<CommandKind> {
        self.spec().commands.iter().copied().find(|k| k.opcode() == opcode)
    }
}

impl fmt::Display for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.label())
    }
}
