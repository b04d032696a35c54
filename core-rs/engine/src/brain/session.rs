//! The OI session with the robot: the start-up bytes, the sensor stream in, the mode the robot says
//! it is in (and re-sending Safe/Full after a drop to Passive), and Drive Direct out only when the
//! speeds change or as a keep-alive.

use super::log::{LogLevel, LogRing};
use crate::kinematics::WheelSpeeds;
use emss_oi::{link_budget, Command, LinkBudget, OiMode, PacketId, StreamEvent, StreamFrame, StreamParser};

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

/// Drive Direct is re-sent at least this often even if unchanged (cheap insurance against a lost
/// command byte; the Create itself has no command timeout).
pub const KEEP_ALIVE_MS: f64 = 1000.0;

/// Bad frames logged one by one before only every 100th is.
const BAD_FRAME_LOG_FIRST: u64 = 10;

pub struct OiSession {
    full_mode: bool,
    connected: bool,
    parser: StreamParser,
    frames: u64,
    bad_frames: u64,
    last_sent: Option<(i32, i32)>,
    last_sent_ms: f64,
    robot_mode: Option<OiMode>,
    resend_mode: bool,
}

impl OiSession {
    pub fn new(full_mode: bool) -> Self {
        OiSession {
            full_mode,
            connected: false,
            parser: StreamParser::expecting(&STREAM_PACKETS),
            frames: 0,
            bad_frames: 0,
            last_sent: None,
            last_sent_ms: 0.0,
            robot_mode: None,
            resend_mode: false,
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

    /// The link cost of the stream the session requests.
    pub fn link_budget() -> LinkBudget {
        link_budget(&STREAM_PACKETS)
    }

    /// Start, Safe (Full only if asked for), and a Stream (148) of `STREAM_PACKETS`.
    pub fn startup_bytes(&mut self, log: &mut LogRing) -> Vec<u8> {
        self.connected = true;
        self.last_sent = None;
        self.parser = StreamParser::expecting(&STREAM_PACKETS);
        if self.full_mode {
            log.push(LogLevel::Warning, "core", "Full mode requested: the robot's cliff and wheel-drop protection is off".into());
        }
        let mut out = Vec::new();
        for c in [Command::Start, self.mode_command(), Command::Stream { packets: STREAM_PACKETS.to_vec() }] {
            // These fixed commands are always in range; an error would be a bug worth seeing.
            match c.encode() {
                Ok(b) => out.extend(b),
                Err(e) => log.push(LogLevel::Error, "oi", format!("could not encode start-up command: {e}")),
            }
        }
        log.push(
            LogLevel::Info,
            "core",
            format!("start-up sent: Start, {}, stream of {} packets", if self.full_mode { "Full" } else { "Safe" }, STREAM_PACKETS.len()),
        );
        out
    }

    /// Full mode (132), only on this explicit request; logs the warning.
    pub fn full_mode_bytes(&mut self, log: &mut LogRing) -> Vec<u8> {
        self.full_mode = true;
        log.push(LogLevel::Warning, "core", "Full mode: the robot's cliff and wheel-drop protection is off".into());
        Command::Full.encode().unwrap_or_default()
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
                    frames.push(f);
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
            bytes.extend(self.mode_command().encode().unwrap_or_default());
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
        match Command::drive_direct(l, r).encode() {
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
