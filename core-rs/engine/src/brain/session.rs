//! The OI session with the robot: the start-up bytes, the sensor stream in, the mode the robot says
//! it is in (and re-sending Safe/Full after a drop to Passive), and Drive Direct out only when the
//! speeds change or as a keep-alive.

use super::log::{LogLevel, LogRing};
use crate::kinematics::WheelSpeeds;
use emss_oi::{
    link_budget_for, BadFrameReason, Command, LinkBudget, Model, OiMode, PacketId, StreamEvent, StreamFrame, StreamParser,
};

/// The packets the core uses, streamed with opcode 148, in this order. 56 bytes per 15 ms frame
/// (64.8 % of the 57600-baud link, under the 70 % the issue allows; the test
/// `stream_fits_the_link_budget` checks it).
pub const STREAM_PACKETS: [PacketId; 22] = [
    PacketId::BUMPS_WHEEL_DROPS, // 7: bumps (collision) and wheel drops
    PacketId::CLIFF_LEFT,        // 9–12: cliffs latch a stop in every mode, Full included
    PacketId::CLIFF_FRONT_LEFT,
    PacketId::CLIFF_FRONT_RIGHT,
    PacketId::CLIFF_RIGHT,
    PacketId::WALL,              // 8, 13, 18: the sensors panel
    PacketId::VIRTUAL_WALL,
    PacketId::BUTTONS,
    PacketId::DISTANCE,          // 19: odometry for the tracker and block moves
    PacketId::ANGLE,             // 20
    PacketId::REQUESTED_LEFT_VELOCITY, // 42, 41: the wheel speeds a reading was taken at, which
    PacketId::REQUESTED_RIGHT_VELOCITY, // the tracker's table 7-1 calibration needs
    PacketId::CARGO_BAY_ANALOG,  // 33: the Sharp IR range finder
    PacketId::OI_MODE,           // 35: did the robot leave Safe mode by itself?
    PacketId::VOLTAGE,           // 22–26: battery panel
    PacketId::CURRENT,
    PacketId::BATTERY_TEMPERATURE, // 24: the battery gauge's °C
    PacketId::BATTERY_CHARGE,
    PacketId::BATTERY_CAPACITY,
    PacketId::CHARGING_STATE, // 21, 34: charging (Safe mode drops to Passive on the charger)
    PacketId::CHARGING_SOURCES,
    PacketId::IR_BYTE, // 17: Home Base / remote codes for the sensors panel
];

/// The Create 2's stream: the same safety, panel and battery packets, but odometry from the wheel
/// encoder counts (43/44: the distance and angle packets have known firmware faults on it), the light
/// bumper's bits and six signals (45–51) in place of the cargo bay's range finder (33), and the left and
/// right dock receivers (52, 53) beside the omni one. 77 bytes per 15 ms frame: 44.6 % of the
/// 115200-baud link (`stream_fits_the_link_budget` checks both models).
pub const CREATE2_STREAM_PACKETS: [PacketId; 30] = [
    PacketId::BUMPS_WHEEL_DROPS,
    PacketId::CLIFF_LEFT,
    PacketId::CLIFF_FRONT_LEFT,
    PacketId::CLIFF_FRONT_RIGHT,
    PacketId::CLIFF_RIGHT,
    PacketId::WALL,
    PacketId::VIRTUAL_WALL,
    PacketId::BUTTONS,
    PacketId::LEFT_ENCODER_COUNTS, // 43, 44: odometry
    PacketId::RIGHT_ENCODER_COUNTS,
    PacketId::REQUESTED_LEFT_VELOCITY, // 42, 41: the sensors panel's requested wheels
    PacketId::REQUESTED_RIGHT_VELOCITY,
    PacketId::LIGHT_BUMPER, // 45–51: the short-range obstacle sensor
    PacketId::LIGHT_BUMP_LEFT_SIGNAL,
    PacketId::LIGHT_BUMP_FRONT_LEFT_SIGNAL,
    PacketId::LIGHT_BUMP_CENTER_LEFT_SIGNAL,
    PacketId::LIGHT_BUMP_CENTER_RIGHT_SIGNAL,
    PacketId::LIGHT_BUMP_FRONT_RIGHT_SIGNAL,
    PacketId::LIGHT_BUMP_RIGHT_SIGNAL,
    PacketId::OI_MODE,
    PacketId::VOLTAGE,
    PacketId::CURRENT,
    PacketId::BATTERY_TEMPERATURE,
    PacketId::BATTERY_CHARGE,
    PacketId::BATTERY_CAPACITY,
    PacketId::CHARGING_STATE,
    PacketId::CHARGING_SOURCES,
    PacketId::IR_BYTE, // 17, 52, 53: the dock beams on the omni, left and right receivers
    PacketId::IR_BYTE_LEFT,
    PacketId::IR_BYTE_RIGHT,
];

/// The packets the Core streams from `model`.
pub fn stream_packets(model: Model) -> &'static [PacketId] {
    match model {
        Model::Create => &STREAM_PACKETS,
        Model::Create2 => &CREATE2_STREAM_PACKETS,
    }
}

/// Drive Direct is re-sent at least this often even if unchanged (cheap insurance against a lost
/// command byte; the Create itself has no command timeout).
pub const KEEP_ALIVE_MS: f64 = 1000.0;

/// Bad frames logged one by one before only every 100th is.
const BAD_FRAME_LOG_FIRST: u64 = 10;

pub struct OiSession {
    model: Model,
    full_mode: bool,
    connected: bool,
    parser: StreamParser,
    frames: u64,
    bad_frames: u64,
    last_sent: Option<(i32, i32)>,
    last_sent_ms: f64,
    robot_mode: Option<OiMode>,
    resend_mode: bool,
    /// Frames of another model's stream length arrived (and no good frame since).
    looks_like: Option<Model>,
}

impl OiSession {
    pub fn new(full_mode: bool, model: Model) -> Self {
        OiSession {
            model,
            full_mode,
            connected: false,
            parser: StreamParser::expecting_on(model, stream_packets(model)),
            frames: 0,
            bad_frames: 0,
            last_sent: None,
            last_sent_ms: 0.0,
            robot_mode: None,
            resend_mode: false,
            looks_like: None,
        }
    }

    pub fn connected(&self) -> bool {
        self.connected
    }

    pub fn full_mode(&self) -> bool {
        self.full_mode
    }

    pub fn frames(&self) -> u64 {
        self.frames
    }

    pub fn bad_frames(&self) -> u64 {
        self.bad_frames
    }

    /// The link cost of the stream the session requests from `model`, at its baud.
    pub fn link_budget(model: Model) -> LinkBudget {
        link_budget_for(model, stream_packets(model))
    }

    /// The bytes of `c` for this session's robot. Every command the session sends exists on both
    /// models, so a refusal is a bug: logged, never sent.
    fn encode(&self, c: &Command, log: &mut LogRing) -> Vec<u8> {
        match c.encode_for(self.model) {
            Ok(b) => b,
            Err(e) => {
                log.push(LogLevel::Error, "oi", format!("command not sent: {e}"));
                Vec::new()
            }
        }
    }

    /// Start, Safe (Full only if asked for), and a Stream (148) of the model's packets.
    pub fn startup_bytes(&mut self, log: &mut LogRing) -> Vec<u8> {
        self.connected = true;
        self.last_sent = None;
        let packets = stream_packets(self.model);
        self.parser = StreamParser::expecting_on(self.model, packets);
        if self.full_mode {
            log.push(LogLevel::Warning, "core", "Full mode requested: the robot's cliff and wheel-drop protection is off".into());
        }
        let mut out = Vec::new();
        for c in [Command::Start, self.mode_command(), Command::Stream { packets: packets.to_vec() }] {
            // These fixed commands are always in range; an error would be a bug worth seeing.
            out.extend(self.encode(&c, log));
        }
        log.push(
            LogLevel::Info,
            "core",
            format!(
                "start-up sent to the {}: Start, {}, stream of {} packets",
                self.model,
                if self.full_mode { "Full" } else { "Safe" },
                packets.len()
            ),
        );
        out
    }

    /// Full mode (132), only on this explicit request; logs the warning.
    pub fn full_mode_bytes(&mut self, log: &mut LogRing) -> Vec<u8> {
        self.full_mode = true;
        log.push(LogLevel::Warning, "core", "Full mode: the robot's cliff and wheel-drop protection is off".into());
        self.encode(&Command::Full, log)
    }

    /// The link closed (the page disconnected).
    pub fn disconnected(&mut self, log: &mut LogRing) {
        if self.connected {
            self.connected = false;
            log.push(LogLevel::Warning, "core", "disconnected".into());
        }
    }

    /// Bytes from the robot (any chunking) → the valid frames in them; bad frames are counted and
    /// logged (the first few, then every 100th).
    pub fn receive(&mut self, bytes: &[u8], log: &mut LogRing) -> Vec<StreamFrame> {
        let mut frames = Vec::new();
        for ev in self.parser.push(bytes) {
            match ev {
                StreamEvent::Frame(f) => {
                    self.frames += 1;
                    self.looks_like = None;
                    frames.push(f);
                }
                StreamEvent::BadFrame { reason: BadFrameReason::Unexpected { n, .. } } if self.other_model_with_body(n).is_some() => {
                    self.bad_frames += 1;
                    let other = self.other_model_with_body(n);
                    if self.looks_like != other {
                        self.looks_like = other;
                        if let Some(m) = other {
                            log.push(LogLevel::Error, "oi", self.mismatch_text(m));
                        }
                    }
                }
                StreamEvent::BadFrame { reason } => {
                    self.bad_frames += 1;
                    if self.bad_frames <= BAD_FRAME_LOG_FIRST || self.bad_frames.is_multiple_of(100) {
                        log.push(LogLevel::Warning, "oi", format!("bad sensor frame #{}: {reason}", self.bad_frames));
                    }
                }
            }
        }
        frames
    }

    /// A model other than ours whose Core stream has a body of `n` bytes.
    fn other_model_with_body(&self, n: u8) -> Option<Model> {
        Model::ALL
            .into_iter()
            .filter(|&m| m != self.model)
            .find(|&m| link_budget_for(m, stream_packets(m)).bytes_per_frame == usize::from(n) + 3)
    }

    fn mismatch_text(&self, other: Model) -> String {
        format!(
            "the robot sends frames of the {other}'s length, not the {}'s: choose {other} ({} baud) at Connect",
            self.model,
            other.baud()
        )
    }

    /// Why the robot does not look like the chosen model, while it does not.
    pub fn model_mismatch(&self) -> Option<String> {
        self.looks_like.map(|m| self.mismatch_text(m))
    }

    /// The robot reported its OI mode; true when it just left Safe/Full by itself (a charger, a
    /// cliff in Safe mode, the user's button), which must stop the controller.
    pub fn robot_mode(&mut self, mode: OiMode, log: &mut LogRing) -> bool {
        let before = self.robot_mode.replace(mode);
        if before == Some(mode) {
            return false;
        }
        log.push(LogLevel::Mode, "robot", format!("robot OI mode {:?}", mode));
        matches!(before, Some(OiMode::Safe | OiMode::Full)) && matches!(mode, OiMode::Passive | OiMode::Off)
    }

    /// The mode the robot last reported (packet 35).
    pub fn robot_mode_now(&self) -> Option<OiMode> {
        self.robot_mode
    }

    /// A task asked for control back (leaving the Passive mode of the Home Base): the next tick sends
    /// Safe (or Full).
    pub fn take_control(&mut self) {
        if self.connected {
            self.resend_mode = true;
        }
    }

    /// After an emergency stop is released: if the robot dropped to Passive meanwhile, the next
    /// tick re-sends Safe (or Full).
    pub fn resume_control(&mut self) {
        if matches!(self.robot_mode, Some(OiMode::Passive)) && self.connected {
            self.resend_mode = true;
        }
    }

    /// The bytes of this tick: a pending mode re-send, then Drive Direct if the speeds changed or
    /// the keep-alive is due.
    pub fn tick_bytes(&mut self, wheels: WheelSpeeds, now_ms: f64, log: &mut LogRing) -> Vec<u8> {
        let mut bytes = Vec::new();
        if std::mem::take(&mut self.resend_mode) {
            bytes.extend(self.encode(&self.mode_command(), log));
        }
        if self.connected {
            let force = now_ms - self.last_sent_ms >= KEEP_ALIVE_MS;
            bytes.extend(self.drive_bytes(wheels, force, now_ms, log));
        }
        bytes
    }

    /// Drive Direct bytes if the rounded speeds changed since the last send (or `force`).
    pub fn drive_bytes(&mut self, w: WheelSpeeds, force: bool, now_ms: f64, log: &mut LogRing) -> Vec<u8> {
        let l = w.left_mm_s.round().clamp(-500.0, 500.0) as i32;
        let r = w.right_mm_s.round().clamp(-500.0, 500.0) as i32;
        if !force && self.last_sent == Some((l, r)) {
            return Vec::new();
        }
        match Command::drive_direct(l, r).encode_for(self.model) {
            Ok(b) => {
                self.last_sent = Some((l, r));
                self.last_sent_ms = now_ms;
                b
            }
            Err(e) => {
                log.push(LogLevel::Error, "oi", format!("drive command not sent: {e}"));
                Vec::new()
            }
        }
    }

    fn mode_command(&self) -> Command {
        if self.full_mode {
            Command::Full
        } else {
            Command::Safe
        }
    }
}
