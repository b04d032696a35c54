//! Typed OI commands, one variant per command of either model: the original Create's 128–158 (133 and
//! 146 do not exist on it) and the Create 2's (7 Reset, 133 Power, 135 Clean, 136 Max, 138 Motors,
//! 143 Seek Dock, 144 PWM Motors, 146 Drive PWM, 162–168 schedule and display, 173 Stop). Which model
//! has which command is `ModelSpec::commands` (model.rs); `encode_for` refuses a command the model
//! lacks and checks every field against that model's spec, failing with the value and its allowed
//! range — it never clamps silently. `encode` is `encode_for(Model::Create)`. Decoding (the robot's side) lives in
//! `decoder.rs` and is deliberately lenient where the robot is (e.g. a velocity of 600 is read as 600;
//! the emulator then clamps it as the robot does).

use super::model::Model;
use super::packet::{packet_len, PacketId};
use super::OiError;
use serde::{Deserialize, Serialize};

pub(crate) mod opcode {
    pub(crate) const START: u8 = 128;
    pub(crate) const BAUD: u8 = 129;
    pub(crate) const CONTROL: u8 = 130;
    pub(crate) const SAFE: u8 = 131;
    pub(crate) const FULL: u8 = 132;
    pub(crate) const SPOT: u8 = 134;
    pub(crate) const COVER: u8 = 135;
    pub(crate) const DEMO: u8 = 136;
    pub(crate) const DRIVE: u8 = 137;
    pub(crate) const LOW_SIDE_DRIVERS: u8 = 138;
    pub(crate) const LEDS: u8 = 139;
    pub(crate) const SONG: u8 = 140;
    pub(crate) const PLAY_SONG: u8 = 141;
    pub(crate) const SENSORS: u8 = 142;
    pub(crate) const COVER_AND_DOCK: u8 = 143;
    pub(crate) const PWM_LOW_SIDE_DRIVERS: u8 = 144;
    pub(crate) const DRIVE_DIRECT: u8 = 145;
    pub(crate) const DIGITAL_OUTPUTS: u8 = 147;
    pub(crate) const STREAM: u8 = 148;
    pub(crate) const QUERY_LIST: u8 = 149;
    pub(crate) const PAUSE_RESUME_STREAM: u8 = 150;
    pub(crate) const SEND_IR: u8 = 151;
    pub(crate) const SCRIPT: u8 = 152;
    pub(crate) const PLAY_SCRIPT: u8 = 153;
    pub(crate) const SHOW_SCRIPT: u8 = 154;
    pub(crate) const WAIT_TIME: u8 = 155;
    pub(crate) const WAIT_DISTANCE: u8 = 156;
    pub(crate) const WAIT_ANGLE: u8 = 157;
    pub(crate) const WAIT_EVENT: u8 = 158;
    // The Create 2's own opcodes (the reused ones, 134–136, 138, 143, 144, share the constants above).
    pub(crate) const RESET: u8 = 7;
    pub(crate) const POWER: u8 = 133;
    pub(crate) const DRIVE_PWM: u8 = 146;
    pub(crate) const SCHEDULING_LEDS: u8 = 162;
    pub(crate) const DIGIT_LEDS_RAW: u8 = 163;
    pub(crate) const DIGIT_LEDS_ASCII: u8 = 164;
    pub(crate) const BUTTONS: u8 = 165;
    pub(crate) const SCHEDULE: u8 = 167;
    pub(crate) const SET_DAY_TIME: u8 = 168;
    pub(crate) const STOP: u8 = 173;
}

/// The kind of a command without its data: what a model's table lists, and what decides the opcode
/// byte and the framing of the data after it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum CommandKind {
    Start, Baud, Control, Safe, Full, Spot, Cover, Demo, Drive, LowSideDrivers, Leds, Song, PlaySong,
    Sensors, CoverAndDock, PwmLowSideDrivers, DriveDirect, DigitalOutputs, Stream, QueryList,
    PauseResumeStream, SendIr, Script, PlayScript, ShowScript, WaitTime, WaitDistance, WaitAngle,
    WaitEvent,
    // Create 2
    Reset, Power, Clean, Max, Motors, SeekDock, PwmMotors, DrivePwm, SchedulingLeds, DigitLedsRaw,
    DigitLedsAscii, Buttons, Schedule, SetDayTime, Stop,
}

/// How the data after an opcode is framed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Framing {
    Fixed(usize),
    /// Song: number, N, then N note pairs.
    Song,
    /// Stream / Query List: N, then N ids.
    Counted,
    /// Script: N (≤ 100), then N bytes.
    Script,
}

impl CommandKind {
    pub fn opcode(self) -> u8 {
        use opcode::*;
        use CommandKind as K;
        match self {
            K::Start => START,
            K::Baud => BAUD,
            K::Control => CONTROL,
            K::Safe => SAFE,
            K::Full => FULL,
            K::Spot => SPOT,
            K::Cover | K::Clean => COVER,
            K::Demo | K::Max => DEMO,
            K::Drive => DRIVE,
            K::LowSideDrivers | K::Motors => LOW_SIDE_DRIVERS,
            K::Leds => LEDS,
            K::Song => SONG,
            K::PlaySong => PLAY_SONG,
            K::Sensors => SENSORS,
            K::CoverAndDock | K::SeekDock => COVER_AND_DOCK,
            K::PwmLowSideDrivers | K::PwmMotors => PWM_LOW_SIDE_DRIVERS,
            K::DriveDirect => DRIVE_DIRECT,
            K::DigitalOutputs => DIGITAL_OUTPUTS,
            K::Stream => STREAM,
            K::QueryList => QUERY_LIST,
            K::PauseResumeStream => PAUSE_RESUME_STREAM,
            K::SendIr => SEND_IR,
            K::Script => SCRIPT,
            K::PlayScript => PLAY_SCRIPT,
            K::ShowScript => SHOW_SCRIPT,
            K::WaitTime => WAIT_TIME,
            K::WaitDistance => WAIT_DISTANCE,
            K::WaitAngle => WAIT_ANGLE,
            K::WaitEvent => WAIT_EVENT,
            K::Reset => RESET,
            K::Power => POWER,
            K::DrivePwm => DRIVE_PWM,
            K::SchedulingLeds => SCHEDULING_LEDS,
            K::DigitLedsRaw => DIGIT_LEDS_RAW,
            K::DigitLedsAscii => DIGIT_LEDS_ASCII,
            K::Buttons => BUTTONS,
            K::Schedule => SCHEDULE,
            K::SetDayTime => SET_DAY_TIME,
            K::Stop => STOP,
        }
    }

    /// The spec's name, for messages.
    pub fn name(self) -> &'static str {
        use CommandKind as K;
        match self {
            K::Start => "Start",
            K::Baud => "Baud",
            K::Control => "Control",
            K::Safe => "Safe",
            K::Full => "Full",
            K::Spot => "Spot",
            K::Cover => "Cover",
            K::Demo => "Demo",
            K::Drive => "Drive",
            K::LowSideDrivers => "Low Side Drivers",
            K::Leds => "LEDs",
            K::Song => "Song",
            K::PlaySong => "Play Song",
            K::Sensors => "Sensors",
            K::CoverAndDock => "Cover and Dock",
            K::PwmLowSideDrivers => "PWM Low Side Drivers",
            K::DriveDirect => "Drive Direct",
            K::DigitalOutputs => "Digital Outputs",
            K::Stream => "Stream",
            K::QueryList => "Query List",
            K::PauseResumeStream => "Pause/Resume Stream",
            K::SendIr => "Send IR",
            K::Script => "Script",
            K::PlayScript => "Play Script",
            K::ShowScript => "Show Script",
            K::WaitTime => "Wait Time",
            K::WaitDistance => "Wait Distance",
            K::WaitAngle => "Wait Angle",
            K::WaitEvent => "Wait Event",
            K::Reset => "Reset",
            K::Power => "Power",
            K::Clean => "Clean",
            K::Max => "Max",
            K::Motors => "Motors",
            K::SeekDock => "Seek Dock",
            K::PwmMotors => "PWM Motors",
            K::DrivePwm => "Drive PWM",
            K::SchedulingLeds => "Scheduling LEDs",
            K::DigitLedsRaw => "Digit LEDs Raw",
            K::DigitLedsAscii => "Digit LEDs ASCII",
            K::Buttons => "Buttons",
            K::Schedule => "Schedule",
            K::SetDayTime => "Set Day/Time",
            K::Stop => "Stop",
        }
    }

    pub(crate) fn framing(self) -> Framing {
        use CommandKind as K;
        Framing::Fixed(match self {
            K::Start | K::Control | K::Safe | K::Full | K::Spot | K::Cover | K::CoverAndDock
            | K::PlayScript | K::ShowScript | K::Reset | K::Power | K::Clean | K::Max | K::SeekDock
            | K::Stop => 0,
            K::Baud | K::Demo | K::LowSideDrivers | K::PlaySong | K::Sensors | K::DigitalOutputs
            | K::PauseResumeStream | K::SendIr | K::WaitTime | K::WaitEvent | K::Motors | K::Buttons => 1,
            K::WaitDistance | K::WaitAngle | K::SchedulingLeds => 2,
            K::Leds | K::PwmLowSideDrivers | K::PwmMotors | K::SetDayTime => 3,
            K::Drive | K::DriveDirect | K::DrivePwm | K::DigitLedsRaw | K::DigitLedsAscii => 4,
            K::Schedule => 15,
            K::Song => return Framing::Song,
            K::Stream | K::QueryList => return Framing::Counted,
            K::Script => return Framing::Script,
        })
    }
}

/// Spec limits, named once.
pub(crate) const MAX_WHEEL_SPEED_MM_S: i32 = 500;
pub(crate) const MAX_RADIUS_MM: i32 = 2000;
pub(crate) const MAX_SONG_NOTES: usize = 16;
pub(crate) const MAX_SCRIPT_BYTES: usize = 100;
/// Drive's radius for "straight". The spec allows 0x8000 or 0x7FFF; we emit 0x8000 (what the manual
/// lists first and what public Create 1 clients send) and read both.
pub(crate) const RADIUS_STRAIGHT: u16 = 0x8000;
pub(crate) const RADIUS_STRAIGHT_ALT: u16 = 0x7FFF;
pub(crate) const RADIUS_TURN_CW: u16 = 0xFFFF;
pub(crate) const RADIUS_TURN_CCW: u16 = 0x0001;
/// Wait Event ids: the sources list 20 or 22 events; we accept the wider list (±1…22).
pub(crate) const MAX_EVENT_ID: i32 = 22;

/// Drive's radius (opcode 137): a turning radius in mm or one of the special codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DriveRadius {
    Straight,
    TurnInPlaceCw,
    TurnInPlaceCcw,
    /// −2000…2000 mm; positive turns left (counter-clockwise). ±1 are the same bytes as the turn-in-place
    /// codes and decode as those.
    Mm(i32),
}

impl DriveRadius {
    /// The two radius bytes' value. Errors for a radius outside −2000…2000 mm.
    pub fn code(self) -> Result<u16, OiError> {
        match self {
            DriveRadius::Straight => Ok(RADIUS_STRAIGHT),
            DriveRadius::TurnInPlaceCw => Ok(RADIUS_TURN_CW),
            DriveRadius::TurnInPlaceCcw => Ok(RADIUS_TURN_CCW),
            DriveRadius::Mm(r) => {
                OiError::check("radius", r.into(), "mm", -MAX_RADIUS_MM as i64, MAX_RADIUS_MM as i64)?;
                Ok(r as i16 as u16)
            }
        }
    }

    /// Reads any radius word as the robot does: both straight codes, both turn codes, else millimetres.
    pub fn from_code(code: u16) -> DriveRadius {
        match code {
            RADIUS_STRAIGHT | RADIUS_STRAIGHT_ALT => DriveRadius::Straight,
            RADIUS_TURN_CW => DriveRadius::TurnInPlaceCw,
            RADIUS_TURN_CCW => DriveRadius::TurnInPlaceCcw,
            r => DriveRadius::Mm(r as i16 as i32),
        }
    }
}

/// One note of a song: MIDI note 31–127 and its duration in 1/64 s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Note {
    pub note: u8,
    pub duration_64ths: u8,
}

/// Every command of the original Create OI.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum Command {
    /// 128: into Passive mode.
    Start,
    /// 129: baud code 0–11 (10 = 57600, 11 = 115200).
    Baud { code: u8 },
    /// 130: old name of Safe.
    Control,
    /// 131
    Safe,
    /// 132
    Full,
    /// 134
    Spot,
    /// 135
    Cover,
    /// 136: demo 0–9, or 255 to abort the running demo.
    Demo { demo: u8 },
    /// 137: velocity −500…500 mm/s and a radius.
    Drive { velocity_mm_s: i32, radius: DriveRadius },
    /// 138: bits 0–2 switch low side drivers 0–2.
    LowSideDrivers { bits: u8 },
    /// 139: Play (bit 1) and Advance (bit 3) LEDs; power LED colour 0 green … 255 red, intensity.
    Leds { play: bool, advance: bool, power_color: u8, power_intensity: u8 },
    /// 140: song 0–15 of 1–16 notes.
    Song { number: u8, notes: Vec<Note> },
    /// 141: song 0–15.
    PlaySong { number: u8 },
    /// 142: one packet or group; the reply is its bytes alone.
    Sensors { packet: PacketId },
    /// 143
    CoverAndDock,
    /// 144: duty cycles 0–128 (128 = 100 %), in the spec's byte order LD2, LD1, LD0.
    PwmLowSideDrivers { ld2: u8, ld1: u8, ld0: u8 },
    /// 145: wheel velocities −500…500 mm/s each. The bytes carry the right wheel first.
    DriveDirect { right_mm_s: i32, left_mm_s: i32 },
    /// 147: bits 0–2 set digital outputs 0–2.
    DigitalOutputs { bits: u8 },
    /// 148: start streaming these packets every 15 ms.
    Stream { packets: Vec<PacketId> },
    /// 149: one reply with these packets back to back.
    QueryList { packets: Vec<PacketId> },
    /// 150: pause (false) or resume (true) the stream.
    PauseResumeStream { resume: bool },
    /// 151: one byte sent on the IR LED (cargo bay pin).
    SendIr { byte: u8 },
    /// 152: up to 100 bytes of commands to store as the script.
    Script { bytes: Vec<u8> },
    /// 153
    PlayScript,
    /// 154
    ShowScript,
    /// 155: wait, in tenths of a second.
    WaitTime { tenths_s: u8 },
    /// 156: wait until the robot has driven this far (s16 mm).
    WaitDistance { distance_mm: i32 },
    /// 157: wait until the robot has turned this far (s16 degrees, counter-clockwise positive).
    WaitAngle { angle_deg: i32 },
    /// 158: wait for event 1…22, or its inverse if negative.
    WaitEvent { event: i32 },
    // ---- Create 2 only ----
    /// 7: reset the robot as if its battery had been taken out (it prints its boot text, then Off).
    Reset,
    /// 133: power the robot down (the OI goes to Passive).
    Power,
    /// 135 on the Create 2: start the default cleaning cycle.
    Clean,
    /// 136 on the Create 2: the Max cleaning cycle (no data byte, unlike the Create's Demo).
    Max,
    /// 138 on the Create 2: bit 0 side brush, 1 vacuum, 2 main brush, 3 side brush clockwise, 4 main
    /// brush outward.
    Motors { bits: u8 },
    /// 143 on the Create 2: drive onto the Home Base.
    SeekDock,
    /// 144 on the Create 2: main brush and side brush −127…127, vacuum 0…127.
    PwmMotors { main_brush: i32, side_brush: i32, vacuum: u8 },
    /// 146: wheel PWM −255…255 each, right first on the wire.
    DrivePwm { right_pwm: i32, left_pwm: i32 },
    /// 162: weekday LEDs (bits 0–6 Sunday…Saturday) and scheduling LEDs (bits 0–4).
    SchedulingLeds { weekdays: u8, leds: u8 },
    /// 163: the four 7-segment digits' segment bits, digit 3 (left) first.
    DigitLedsRaw { digits: [u8; 4] },
    /// 164: four ASCII characters 32…126 for the digit display, left first.
    DigitLedsAscii { chars: [u8; 4] },
    /// 165: press buttons (bit 0 Clean … bit 7 Clock).
    Buttons { bits: u8 },
    /// 167: the cleaning schedule, days then 7 × (hour, minute).
    Schedule { bytes: [u8; 15] },
    /// 168: day 0–6 (Sunday = 0), hour 0–23, minute 0–59.
    SetDayTime { day: u8, hour: u8, minute: u8 },
    /// 173: stop the OI (streams stop, the robot no longer answers until Start).
    Stop,
}

impl Command {
    /// Drive straight at `velocity_mm_s` (radius code 0x8000).
    pub fn drive_straight(velocity_mm_s: i32) -> Command {
        Command::Drive { velocity_mm_s, radius: DriveRadius::Straight }
    }

    /// Turn in place clockwise (radius code 0xFFFF) with wheel speed `velocity_mm_s`.
    pub fn turn_in_place_cw(velocity_mm_s: i32) -> Command {
        Command::Drive { velocity_mm_s, radius: DriveRadius::TurnInPlaceCw }
    }

    /// Turn in place counter-clockwise (radius code 0x0001) with wheel speed `velocity_mm_s`.
    pub fn turn_in_place_ccw(velocity_mm_s: i32) -> Command {
        Command::Drive { velocity_mm_s, radius: DriveRadius::TurnInPlaceCcw }
    }

    /// Drive on a radius in mm (positive = left / counter-clockwise).
    pub fn drive_radius(velocity_mm_s: i32, radius_mm: i32) -> Command {
        Command::Drive { velocity_mm_s, radius: DriveRadius::Mm(radius_mm) }
    }

    /// Set each wheel's speed. Arguments are left, right as people say it; the bytes put right first.
    pub fn drive_direct(left_mm_s: i32, right_mm_s: i32) -> Command {
        Command::DriveDirect { right_mm_s, left_mm_s }
    }

    /// Both stop commands public clients send; this one is `137 0 0 128 0` (straight at 0).
    pub fn stop() -> Command {
        Command::drive_straight(0)
    }

    pub fn opcode(&self) -> u8 {
        self.kind().opcode()
    }

    pub fn kind(&self) -> CommandKind {
        use CommandKind as K;
        match self {
            Command::Start => K::Start,
            Command::Baud { .. } => K::Baud,
            Command::Control => K::Control,
            Command::Safe => K::Safe,
            Command::Full => K::Full,
            Command::Spot => K::Spot,
            Command::Cover => K::Cover,
            Command::Demo { .. } => K::Demo,
            Command::Drive { .. } => K::Drive,
            Command::LowSideDrivers { .. } => K::LowSideDrivers,
            Command::Leds { .. } => K::Leds,
            Command::Song { .. } => K::Song,
            Command::PlaySong { .. } => K::PlaySong,
            Command::Sensors { .. } => K::Sensors,
            Command::CoverAndDock => K::CoverAndDock,
            Command::PwmLowSideDrivers { .. } => K::PwmLowSideDrivers,
            Command::DriveDirect { .. } => K::DriveDirect,
            Command::DigitalOutputs { .. } => K::DigitalOutputs,
            Command::Stream { .. } => K::Stream,
            Command::QueryList { .. } => K::QueryList,
            Command::PauseResumeStream { .. } => K::PauseResumeStream,
            Command::SendIr { .. } => K::SendIr,
            Command::Script { .. } => K::Script,
            Command::PlayScript => K::PlayScript,
            Command::ShowScript => K::ShowScript,
            Command::WaitTime { .. } => K::WaitTime,
            Command::WaitDistance { .. } => K::WaitDistance,
            Command::WaitAngle { .. } => K::WaitAngle,
            Command::WaitEvent { .. } => K::WaitEvent,
            Command::Reset => K::Reset,
            Command::Power => K::Power,
            Command::Clean => K::Clean,
            Command::Max => K::Max,
            Command::Motors { .. } => K::Motors,
            Command::SeekDock => K::SeekDock,
            Command::PwmMotors { .. } => K::PwmMotors,
            Command::DrivePwm { .. } => K::DrivePwm,
            Command::SchedulingLeds { .. } => K::SchedulingLeds,
            Command::DigitLedsRaw { .. } => K::DigitLedsRaw,
            Command::DigitLedsAscii { .. } => K::DigitLedsAscii,
            Command::Buttons { .. } => K::Buttons,
            Command::Schedule { .. } => K::Schedule,
            Command::SetDayTime { .. } => K::SetDayTime,
            Command::Stop => K::Stop,
        }
    }

    /// The command's bytes, opcode first; an error names the first field outside the spec's range.
    /// (The original Create's; see [`Command::encode_for`].)
    pub fn encode(&self) -> Result<Vec<u8>, OiError> {
        self.encode_for(Model::Create)
    }

    /// The command's bytes for `model`; an error if the model has no such command, or names the
    /// first field outside that model's range. Nothing is sent for a refused command.
    pub fn encode_for(&self, model: Model) -> Result<Vec<u8>, OiError> {
        let mut out = Vec::with_capacity(8);
        self.encode_into_for(model, &mut out)?;
        Ok(out)
    }

    /// Appends the command's bytes (the original Create's) to `out`; on an error `out` is left as it was.
    pub fn encode_into(&self, out: &mut Vec<u8>) -> Result<(), OiError> {
        self.encode_into_for(Model::Create, out)
    }

    /// Appends the command's bytes for `model` to `out`; on an error `out` is left as it was.
    pub fn encode_into_for(&self, model: Model, out: &mut Vec<u8>) -> Result<(), OiError> {
        let kind = self.kind();
        if !model.supports(kind) {
            return Err(OiError::NotOnModel { command: kind.name(), opcode: kind.opcode(), model });
        }
        let start = out.len();
        let result = self.encode_unchecked_tail(model, out);
        if result.is_err() {
            out.truncate(start);
        }
        result
    }

    fn encode_unchecked_tail(&self, model: Model, out: &mut Vec<u8>) -> Result<(), OiError> {
        let spec = model.spec();
        let packet = |p: &PacketId| -> Result<u8, OiError> { model.packet(p.id()).map(|p| p.id()) };
        out.push(self.opcode());
        match self {
            Command::Start
            | Command::Control
            | Command::Safe
            | Command::Full
            | Command::Spot
            | Command::Cover
            | Command::CoverAndDock
            | Command::PlayScript
            | Command::ShowScript
            | Command::Reset
            | Command::Power
            | Command::Clean
            | Command::Max
            | Command::SeekDock
            | Command::Stop => {}
            Command::Baud { code } => {
                OiError::check("baud code", (*code).into(), "", 0, 11)?;
                out.push(*code);
            }
            Command::Demo { demo } => {
                if *demo > 9 && *demo != 255 {
                    return Err(OiError::range("demo", (*demo).into(), "", 0, 9));
                }
                out.push(*demo);
            }
            Command::Drive { velocity_mm_s, radius } => {
                let v = wheel_speed("velocity", *velocity_mm_s)?;
                out.extend_from_slice(&v.to_be_bytes());
                out.extend_from_slice(&radius.code()?.to_be_bytes());
            }
            Command::LowSideDrivers { bits } | Command::DigitalOutputs { bits } => {
                OiError::check("output bits", (*bits).into(), "", 0, 7)?;
                out.push(*bits);
            }
            Command::Leds { play, advance, power_color, power_intensity } => {
                out.push(((*play as u8) << 1) | ((*advance as u8) << 3));
                out.push(*power_color);
                out.push(*power_intensity);
            }
            Command::Song { number, notes } => {
                OiError::check("song number", (*number).into(), "", 0, i64::from(spec.songs) - 1)?;
                OiError::check("song length", notes.len() as i64, "notes", 1, MAX_SONG_NOTES as i64)?;
                out.push(*number);
                out.push(notes.len() as u8);
                for n in notes {
                    OiError::check("note", n.note.into(), "", 31, 127)?;
                    out.push(n.note);
                    out.push(n.duration_64ths);
                }
            }
            Command::PlaySong { number } => {
                OiError::check("song number", (*number).into(), "", 0, i64::from(spec.songs) - 1)?;
                out.push(*number);
            }
            Command::Sensors { packet: p } => out.push(packet(p)?),
            Command::PwmLowSideDrivers { ld2, ld1, ld0 } => {
                for duty in [ld2, ld1, ld0] {
                    OiError::check("low side driver duty cycle", (*duty).into(), "", 0, 128)?;
                    out.push(*duty);
                }
            }
            Command::DriveDirect { right_mm_s, left_mm_s } => {
                let r = wheel_speed("right velocity", *right_mm_s)?;
                let l = wheel_speed("left velocity", *left_mm_s)?;
                out.extend_from_slice(&r.to_be_bytes());
                out.extend_from_slice(&l.to_be_bytes());
            }
            Command::Stream { packets } => {
                OiError::check("stream packet count", packets.len() as i64, "ids", 0, 255)?;
                // The frame's length byte must hold every requested packet with its id.
                let body: usize = packets.iter().map(|p| 1 + packet_len(*p)).sum();
                OiError::check("stream frame body", body as i64, "bytes", 0, 255)?;
                out.push(packets.len() as u8);
                for p in packets {
                    out.push(packet(p)?);
                }
            }
            Command::QueryList { packets } => {
                OiError::check("query list packet count", packets.len() as i64, "ids", 0, 255)?;
                out.push(packets.len() as u8);
                for p in packets {
                    out.push(packet(p)?);
                }
            }
            Command::PauseResumeStream { resume } => out.push(*resume as u8),
            Command::SendIr { byte } => out.push(*byte),
            Command::Script { bytes } => {
                OiError::check("script length", bytes.len() as i64, "bytes", 0, MAX_SCRIPT_BYTES as i64)?;
                out.push(bytes.len() as u8);
                out.extend_from_slice(bytes);
            }
            Command::WaitTime { tenths_s } => out.push(*tenths_s),
            Command::WaitDistance { distance_mm } => {
                let d = i16_field("wait distance", *distance_mm, "mm")?;
                out.extend_from_slice(&d.to_be_bytes());
            }
            Command::WaitAngle { angle_deg } => {
                let a = i16_field("wait angle", *angle_deg, "deg")?;
                out.extend_from_slice(&a.to_be_bytes());
            }
            Command::WaitEvent { event } => {
                let e = *event;
                // The sign only asks for the inverse event, so the range is on the magnitude.
                OiError::check("event id magnitude", i64::from(e).abs(), "", 1, MAX_EVENT_ID as i64)?;
                out.push(e as i8 as u8);
            }
            Command::Motors { bits } => {
                OiError::check("motor bits", (*bits).into(), "", 0, 31)?;
                out.push(*bits);
            }
            Command::PwmMotors { main_brush, side_brush, vacuum } => {
                OiError::check("main brush PWM", (*main_brush).into(), "", -127, 127)?;
                OiError::check("side brush PWM", (*side_brush).into(), "", -127, 127)?;
                OiError::check("vacuum PWM", (*vacuum).into(), "", 0, 127)?;
                out.extend_from_slice(&[*main_brush as i8 as u8, *side_brush as i8 as u8, *vacuum]);
            }
            Command::DrivePwm { right_pwm, left_pwm } => {
                OiError::check("right wheel PWM", (*right_pwm).into(), "", -255, 255)?;
                OiError::check("left wheel PWM", (*left_pwm).into(), "", -255, 255)?;
                out.extend_from_slice(&(*right_pwm as i16).to_be_bytes());
                out.extend_from_slice(&(*left_pwm as i16).to_be_bytes());
            }
            Command::SchedulingLeds { weekdays, leds } => {
                OiError::check("weekday LED bits", (*weekdays).into(), "", 0, 127)?;
                OiError::check("scheduling LED bits", (*leds).into(), "", 0, 31)?;
                out.extend_from_slice(&[*weekdays, *leds]);
            }
            Command::DigitLedsRaw { digits } => {
                for d in digits {
                    OiError::check("digit segment bits", (*d).into(), "", 0, 127)?;
                }
                out.extend_from_slice(digits);
            }
            Command::DigitLedsAscii { chars } => {
                for c in chars {
                    OiError::check("digit LED character", (*c).into(), "", 32, 126)?;
                }
                out.extend_from_slice(chars);
            }
            Command::Buttons { bits } => out.push(*bits),
            Command::Schedule { bytes } => {
                OiError::check("schedule days", bytes[0].into(), "", 0, 127)?;
                for pair in bytes[1..].chunks_exact(2) {
                    OiError::check("schedule hour", pair[0].into(), "h", 0, 23)?;
                    OiError::check("schedule minute", pair[1].into(), "min", 0, 59)?;
                }
                out.extend_from_slice(bytes);
            }
            Command::SetDayTime { day, hour, minute } => {
                OiError::check("day", (*day).into(), "", 0, 6)?;
                OiError::check("hour", (*hour).into(), "h", 0, 23)?;
                OiError::check("minute", (*minute).into(), "min", 0, 59)?;
                out.extend_from_slice(&[*day, *hour, *minute]);
            }
        }
        Ok(())
    }

    /// A Script (152) holding these commands' bytes; errors if one is invalid or they exceed 100 bytes.
    pub fn script(commands: &[Command]) -> Result<Command, OiError> {
        let mut bytes = Vec::new();
        for c in commands {
            c.encode_into(&mut bytes)?;
        }
        OiError::check("script length", bytes.len() as i64, "bytes", 0, MAX_SCRIPT_BYTES as i64)?;
        Ok(Command::Script { bytes })
    }
}

fn wheel_speed(what: &'static str, v_mm_s: i32) -> Result<i16, OiError> {
    let max = MAX_WHEEL_SPEED_MM_S as i64;
    OiError::check(what, v_mm_s.into(), "mm/s", -max, max)?;
    Ok(v_mm_s as i16)
}

fn i16_field(what: &'static str, v: i32, unit: &'static str) -> Result<i16, OiError> {
    i16::try_from(v).map_err(|_| OiError::range(what, v.into(), unit, i16::MIN.into(), i16::MAX.into()))
}
