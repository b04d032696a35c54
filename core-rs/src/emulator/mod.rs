//! The emulated Create (report 5.3.3.4, grown into a byte-level robot): OI command bytes in, the bytes
//! a Create would send out, advanced in simulated time so it can sit behind a serial port in real time
//! or run thousands of times faster in a test. Deterministic: all noise comes from one seeded PCG.
//!
//! Commands are decoded by `oi::CommandDecoder` and replies encoded by the `oi` encoders; this module
//! only decides what the robot does. Submodules: `body` (motion against the physical map, contact
//! sensors), `odometry` (packets 19/20), `battery` (21–26), `home_base` (packet 17 and charging).

pub mod battery;
pub mod body;
pub mod home_base;
pub mod odometry;
#[cfg(test)]
mod tests;

use std::collections::VecDeque;

use rand::SeedableRng;
use rand_distr::StandardNormal;
use rand::Rng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::geometry::Pose;
use crate::ir_range;
use crate::kinematics::{wrap_deg, WheelSpeeds, CREATE_MAX_WHEEL_SPEED_MM_S};
use crate::maps::physical::PhysicalMap;
use crate::oi::{self, Command, CommandDecoder, DriveRadius, Note, OiMode, PacketId, SensorFrame};

use battery::Battery;
use body::Body;
use home_base::HomeBase;
use odometry::Odometry;

/// The robot's stream period, µs.
pub const STREAM_PERIOD_US: u64 = 15_000;
/// Longest physics step, µs; motion is sub-stepped further inside `Body::drive`.
const MAX_STEP_US: u64 = 15_000;
/// Longest `advance` call, ms: a bigger request is cut to this so a bad argument cannot hang a caller.
pub const MAX_ADVANCE_MS: f64 = 600_000.0;
/// Commands held while a Wait command runs; beyond this further commands are dropped (and counted).
pub const MAX_QUEUED_COMMANDS: usize = 4096;
/// Commands executed per `write`/step at most: a script that plays itself loops like on the robot,
/// but cannot hang the caller.
const MAX_COMMANDS_PER_RUN: usize = 10_000;
/// Largest magnitude of a Drive radius, mm.
const MAX_RADIUS_MM: i32 = 2000;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EmulatorConfig {
    /// True pose at start, floor frame (mm from the map's top-left, y down, heading CCW degrees).
    pub start: Pose,
    pub seed: u64,
    /// Odometry error fitted to table 7-1 and jitter on the range finder; off gives exact values.
    pub noise: bool,
    /// Drop the angle packet's fraction at every read (the Create 1 losing small turns).
    pub coarse_angle: bool,
    /// Home Base emitter pose (beams point along its heading), if there is one.
    pub dock: Option<Pose>,
    pub initial_charge_mah: f64,
    /// Mode after power-on; the real robot starts in Off and needs Start (128).
    pub start_mode: OiMode,
}

impl Default for EmulatorConfig {
    fn default() -> Self {
        EmulatorConfig {
            start: Pose::default(),
            seed: 1,
            noise: false,
            coarse_angle: false,
            dock: None,
            initial_charge_mah: 2700.0,
            start_mode: OiMode::Off,
        }
    }
}

#[derive(Debug, Error, Clone, PartialEq)]
pub enum EmulatorError {
    #[error("pose ({x_mm:.1} mm, {y_mm:.1} mm) puts the 165 mm robot into an obstacle or off the {width_mm:.0}×{height_mm:.0} mm map; choose a free spot at least 165 mm from walls")]
    PoseBlocked { x_mm: f64, y_mm: f64, width_mm: f64, height_mm: f64 },
    #[error("pose has a non-finite value ({x_mm}, {y_mm}, {heading_deg}°); all three must be finite numbers")]
    PoseNotFinite { x_mm: f64, y_mm: f64, heading_deg: f64 },
}

/// What a running Wait command (155–158) waits for.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Wait {
    Time { until_us: u64 },
    Distance { target_mm: f64, done_mm: f64 },
    Angle { target_deg: f64, done_deg: f64 },
    Event { event: i32 },
}

#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Leds {
    pub play: bool,
    pub advance: bool,
    pub power_color: u8,
    pub power_intensity: u8,
}

/// Everything readable about the emulated robot, for the UI and tests (`state_json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EmulatorState {
    pub time_ms: f64,
    pub mode: OiMode,
    pub pose: Pose,
    pub wheels: WheelSpeeds,
    pub requested_wheels: WheelSpeeds,
    pub bump_left: bool,
    pub bump_right: bool,
    pub wheel_drop_left: bool,
    pub wheel_drop_right: bool,
    pub wheel_drop_caster: bool,
    pub fallen: bool,
    pub cliffs: [bool; 4],
    pub wall: bool,
    pub stalled: bool,
    pub ir_byte: u8,
    pub ir_analog: u16,
    pub ir_distance_mm: Option<f64>,
    pub battery_charge_mah: f64,
    pub battery_capacity_mah: f64,
    pub battery_voltage_mv: f64,
    pub battery_current_ma: f64,
    pub battery_temperature_c: f64,
    pub charging_state: oi::ChargingState,
    pub docked: bool,
    pub home_base_available: bool,
    pub internal_charger_available: bool,
    pub leds: Leds,
    pub song_playing: Option<u8>,
    pub songs_defined: Vec<u8>,
    pub stream_packets: Vec<u8>,
    pub stream_paused: bool,
    pub waiting: bool,
    pub script_len: usize,
    pub low_side_drivers: u8,
    pub pwm_low_side_drivers: [u8; 3],
    pub digital_outputs: u8,
    pub last_sent_ir: Option<u8>,
    pub baud_code: Option<u8>,
    pub demo: Option<String>,
    pub collisions: u32,
    pub path_mm: f64,
    pub frames_sent: u64,
    pub decode_errors: u32,
    pub ignored_commands: u32,
    pub dropped_commands: u32,
    pub unread_distance_mm: f64,
    pub unread_angle_deg: f64,
}

pub struct EmulatedCreate {
    map: PhysicalMap,
    config: EmulatorConfig,
    body: Body,
    rng: Pcg64,
    decoder: CommandDecoder,
    queue: VecDeque<Command>,
    wait: Option<Wait>,
    out: Vec<u8>,
    time_us: u64,
    frac_us: f64,

    pose: Pose,
    mode: OiMode,
    requested: WheelSpeeds,
    wheels: WheelSpeeds,
    requested_velocity: i16,
    requested_radius: i16,
    requested_right: i16,
    requested_left: i16,

    bump_left: bool,
    bump_right: bool,
    stalled: bool,
    cliffs: [bool; 4],
    lifted: (bool, bool, bool),
    terrain_drop: (bool, bool, bool),
    fallen: bool,
    wall: bool,
    wall_signal: u16,
    ir_distance_mm: Option<f64>,
    ir_analog: u16,
    ir_byte: u8,
    play_button: bool,
    advance_button: bool,

    odometry: Odometry,
    battery: Battery,
    home_base: Option<HomeBase>,
    internal_charger: bool,
    charger_was_available: bool,

    stream: Vec<PacketId>,
    stream_paused: bool,
    next_frame_us: u64,

    leds: Leds,
    songs: [Option<Vec<Note>>; 16],
    song: Option<(u8, u64)>,
    last_song: u8,
    script: Vec<u8>,
    low_side_drivers: u8,
    pwm_low_side: [u8; 3],
    digital_outputs: u8,
    last_sent_ir: Option<u8>,
    baud_code: Option<u8>,
    demo: Option<String>,

    collisions: u32,
    path_mm: f64,
    frames_sent: u64,
    decode_errors: u32,
    ignored_commands: u32,
    dropped_commands: u32,
}

fn check_pose(map: &PhysicalMap, body: &Body, p: Pose) -> Result<(), EmulatorError> {
    if !(p.x_mm.is_finite() && p.y_mm.is_finite() && p.heading_deg.is_finite()) {
        return Err(EmulatorError::PoseNotFinite { x_mm: p.x_mm, y_mm: p.y_mm, heading_deg: p.heading_deg });
    }
    if map.disc_collides(p.x_mm, p.y_mm, body.radius_mm) {
        return Err(EmulatorError::PoseBlocked {
            x_mm: p.x_mm,
            y_mm: p.y_mm,
            width_mm: map.width_mm(),
            height_mm: map.height_mm(),
        });
    }
    Ok(())
}

fn clamp_i16(v: f64) -> i16 {
    if v.is_nan() {
        0
    } else {
        v.round().clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16
    }
}

/// Wheel speeds for Drive (137): `velocity` is the mean wheel speed, the radius is the centre's turning
/// radius, positive to the left. Velocity is clamped to ±500 first, then each wheel to ±500 (the
/// outer wheel of a tight fast turn would otherwise exceed it). A radius of 0 is read as straight.
pub fn drive_wheels(velocity_mm_s: i32, radius: DriveRadius, wheel_base_mm: f64) -> WheelSpeeds {
    let v = f64::from(velocity_mm_s.clamp(-500, 500));
    let w = match radius {
        DriveRadius::Straight | DriveRadius::Mm(0) => WheelSpeeds::new(v, v),
        DriveRadius::TurnInPlaceCw => WheelSpeeds::new(v, -v),
        DriveRadius::TurnInPlaceCcw => WheelSpeeds::new(-v, v),
        DriveRadius::Mm(r) => {
            let r = f64::from(r.clamp(-MAX_RADIUS_MM, MAX_RADIUS_MM));
            let half = wheel_base_mm / 2.0;
            WheelSpeeds::new(v * (r - half) / r, v * (r + half) / r)
        }
    };
    w.clamped(CREATE_MAX_WHEEL_SPEED_MM_S)
}

fn radius_word(radius: DriveRadius) -> i16 {
    match radius {
        DriveRadius::Straight => i16::MIN, // 0x8000
        DriveRadius::TurnInPlaceCw => -1,
        DriveRadius::TurnInPlaceCcw => 1,
        DriveRadius::Mm(r) => r.clamp(i32::from(i16::MIN), i32::from(i16::MAX)) as i16,
    }
}

impl EmulatedCreate {
    pub fn new(map: PhysicalMap, config: EmulatorConfig) -> Result<EmulatedCreate, EmulatorError> {
        let body = Body::default();
        check_pose(&map, &body, config.start)?;
        let mut start = config.start;
        start.heading_deg = wrap_deg(start.heading_deg);
        let mut emu = EmulatedCreate {
            body,
            rng: Pcg64::seed_from_u64(config.seed),
            decoder: CommandDecoder::new(),
            queue: VecDeque::new(),
            wait: None,
            out: Vec::new(),
            time_us: 0,
            frac_us: 0.0,
            pose: start,
            mode: config.start_mode,
            requested: WheelSpeeds::default(),
            wheels: WheelSpeeds::default(),
            requested_velocity: 0,
            requested_radius: 0,
            requested_right: 0,
            requested_left: 0,
            bump_left: false,
            bump_right: false,
            stalled: false,
            cliffs: [false; 4],
            lifted: (false, false, false),
            terrain_drop: (false, false, false),
            fallen: false,
            wall: false,
            wall_signal: 0,
            ir_distance_mm: None,
            ir_analog: ir_range::SATURATED_ANALOG,
            ir_byte: home_base::IR_NOTHING,
            play_button: false,
            advance_button: false,
            odometry: Odometry::new(body.wheel_base_mm, config.noise, config.coarse_angle),
            battery: Battery::new(config.initial_charge_mah),
            home_base: config.dock.map(|pose| HomeBase { pose }),
            internal_charger: false,
            charger_was_available: false,
            stream: Vec::new(),
            stream_paused: false,
            next_frame_us: 0,
            leds: Leds::default(),
            songs: Default::default(),
            song: None,
            last_song: 0,
            script: Vec::new(),
            low_side_drivers: 0,
            pwm_low_side: [0; 3],
            digital_outputs: 0,
            last_sent_ir: None,
            baud_code: None,
            demo: None,
            collisions: 0,
            path_mm: 0.0,
            frames_sent: 0,
            decode_errors: 0,
            ignored_commands: 0,
            dropped_commands: 0,
            map,
            config,
        };
        emu.sense();
        emu.charger_was_available = emu.charger_available();
        Ok(emu)
    }

    // ---- the serial side -------------------------------------------------------------------------

    /// OI command bytes from the client, in any chunking. Commands run at the current simulated time
    /// (or queue behind a running Wait); any reply is returned by the next [`advance`](Self::advance).
    pub fn write(&mut self, bytes: &[u8]) {
        for item in self.decoder.push(bytes) {
            match item {
                Ok(cmd) => {
                    if self.queue.len() < MAX_QUEUED_COMMANDS {
                        self.queue.push_back(cmd);
                    } else {
                        self.dropped_commands = self.dropped_commands.saturating_add(1);
                    }
                }
                Err(_) => self.decode_errors = self.decode_errors.saturating_add(1),
            }
        }
        self.run_queue();
    }

    /// Let `dt_ms` of simulated time pass; returns every byte the robot sent meanwhile (query replies
    /// first, then stream frames at their 15 ms instants). Non-finite or negative time does nothing; a
    /// call is capped at [`MAX_ADVANCE_MS`].
    pub fn advance(&mut self, dt_ms: f64) -> Vec<u8> {
        if dt_ms.is_finite() && dt_ms > 0.0 {
            let total_us = dt_ms.min(MAX_ADVANCE_MS) * 1000.0 + self.frac_us;
            let whole_us = total_us.floor();
            self.frac_us = total_us - whole_us;
            let end_us = self.time_us + whole_us as u64;
            while self.time_us < end_us {
                let mut next = end_us.min(self.time_us + MAX_STEP_US);
                if self.streaming() {
                    next = next.min(self.next_frame_us.max(self.time_us + 1));
                }
                if let Some(Wait::Time { until_us }) = self.wait {
                    next = next.min(until_us.max(self.time_us + 1));
                }
                if let Some((_, until)) = self.song {
                    next = next.min(until.max(self.time_us + 1));
                }
                let h_us = next - self.time_us;
                self.physics(h_us);
                self.time_us = next;
                if self.streaming() && self.time_us >= self.next_frame_us {
                    self.emit_frame();
                    self.next_frame_us += STREAM_PERIOD_US;
                }
                self.check_wait();
                self.run_queue();
            }
        }
        std::mem::take(&mut self.out)
    }

    // ---- readable state ----------------------------------------------------------------------------

    pub fn true_pose(&self) -> Pose {
        self.pose
    }
    pub fn mode(&self) -> OiMode {
        self.mode
    }
    /// Number of times the robot ran into something (a contact that stopped a move it was making).
    pub fn collisions(&self) -> u32 {
        self.collisions
    }
    /// Distance the centre has really travelled, mm.
    pub fn path_mm(&self) -> f64 {
        self.path_mm
    }
    pub fn time_ms(&self) -> f64 {
        self.time_us as f64 / 1000.0
    }
    pub fn map(&self) -> &PhysicalMap {
        &self.map
    }
    pub fn config(&self) -> &EmulatorConfig {
        &self.config
    }
    pub fn home_base(&self) -> Option<HomeBase> {
        self.home_base
    }
    /// Sum of every distance/angle packet value read so far (what a perfect client would integrate).
    pub fn total_reported(&self) -> (i64, i64) {
        (self.odometry.total_read_distance_mm, self.odometry.total_read_angle_deg)
    }

    pub fn state(&self) -> EmulatorState {
        let (unread_d, unread_a) = self.odometry.pending();
        EmulatorState {
            time_ms: self.time_ms(),
            mode: self.mode,
            pose: self.pose,
            wheels: self.wheels,
            requested_wheels: self.requested,
            bump_left: self.bump_left,
            bump_right: self.bump_right,
            wheel_drop_left: self.lifted.0 || self.terrain_drop.0,
            wheel_drop_right: self.lifted.1 || self.terrain_drop.1,
            wheel_drop_caster: self.lifted.2 || self.terrain_drop.2,
            fallen: self.fallen,
            cliffs: self.cliffs,
            wall: self.wall,
            stalled: self.stalled,
            ir_byte: self.ir_byte,
            ir_analog: self.ir_analog,
            ir_distance_mm: self.ir_distance_mm,
            battery_charge_mah: self.battery.charge_mah,
            battery_capacity_mah: self.battery.capacity_mah,
            battery_voltage_mv: self.battery.voltage_mv(),
            battery_current_ma: self.battery.current_ma,
            battery_temperature_c: self.battery.temperature_c,
            charging_state: self.battery.state,
            docked: self.docked(),
            home_base_available: self.docked(),
            internal_charger_available: self.internal_charger,
            leds: self.leds,
            song_playing: self.song.map(|(n, _)| n),
            songs_defined: (0..16u8).filter(|&i| self.songs[i as usize].is_some()).collect(),
            stream_packets: self.stream.iter().map(|p| p.id()).collect(),
            stream_paused: self.stream_paused,
            waiting: self.wait.is_some(),
            script_len: self.script.len(),
            low_side_drivers: self.low_side_drivers,
            pwm_low_side_drivers: self.pwm_low_side,
            digital_outputs: self.digital_outputs,
            last_sent_ir: self.last_sent_ir,
            baud_code: self.baud_code,
            demo: self.demo.clone(),
            collisions: self.collisions,
            path_mm: self.path_mm,
            frames_sent: self.frames_sent,
            decode_errors: self.decode_errors,
            ignored_commands: self.ignored_commands,
            dropped_commands: self.dropped_commands,
            unread_distance_mm: unread_d,
            unread_angle_deg: unread_a,
        }
    }

    // ---- the world acting on the robot (UI and tests) ---------------------------------------------

    /// Pick the robot up and put it down elsewhere (it must fit there). Clears a fall.
    pub fn set_pose(&mut self, pose: Pose) -> Result<(), EmulatorError> {
        check_pose(&self.map, &self.body, pose)?;
        self.pose = Pose { heading_deg: wrap_deg(pose.heading_deg), ..pose };
        self.fallen = false;
        self.sense();
        Ok(())
    }

    /// Hold wheels off the floor (the wheel-drop switches); the wheels then spin without moving it.
    pub fn lift(&mut self, left: bool, right: bool, caster: bool) {
        self.lifted = (left, right, caster);
        self.sense();
        self.safety();
    }

    pub fn set_buttons(&mut self, play: bool, advance: bool) {
        self.play_button = play;
        self.advance_button = advance;
    }

    /// Put a Home Base down (or take it away). Its pose: the emitter, beams along its heading.
    pub fn set_home_base(&mut self, dock: Option<Pose>) {
        self.home_base = dock.map(|pose| HomeBase { pose });
        self.config.dock = dock;
        self.sense();
    }

    /// Plug the charger into the robot's own socket.
    pub fn set_internal_charger(&mut self, plugged: bool) {
        self.internal_charger = plugged;
    }

    // ---- commands ------------------------------------------------------------------------------------

    fn run_queue(&mut self) {
        let mut budget = MAX_COMMANDS_PER_RUN;
        while self.wait.is_none() && budget > 0 {
            let Some(cmd) = self.queue.pop_front() else { break };
            self.execute(cmd);
            budget -= 1;
        }
    }

    fn actuators_enabled(&self) -> bool {
        matches!(self.mode, OiMode::Safe | OiMode::Full)
    }

    fn stop_motors(&mut self) {
        self.requested = WheelSpeeds::default();
        self.requested_velocity = 0;
        self.requested_radius = 0;
        self.requested_right = 0;
        self.requested_left = 0;
    }

    fn execute(&mut self, cmd: Command) {
        if self.mode == OiMode::Off && cmd != Command::Start {
            self.ignored_commands = self.ignored_commands.saturating_add(1);
            return; // Off listens for Start only
        }
        let is_actuator = matches!(
            cmd,
            Command::Drive { .. }
                | Command::DriveDirect { .. }
                | Command::LowSideDrivers { .. }
                | Command::Leds { .. }
                | Command::PlaySong { .. }
                | Command::PwmLowSideDrivers { .. }
                | Command::DigitalOutputs { .. }
                | Command::SendIr { .. }
        );
        if is_actuator && !self.actuators_enabled() {
            self.ignored_commands = self.ignored_commands.saturating_add(1);
            return;
        }
        match cmd {
            Command::Start => {
                self.mode = OiMode::Passive;
                self.stop_motors();
            }
            Command::Baud { code } => self.baud_code = Some(code),
            Command::Control | Command::Safe => {
                self.mode = OiMode::Safe;
                // Safe reacts to the charger being plugged in, not to it already being there.
                self.charger_was_available = self.charger_available();
            }
            Command::Full => self.mode = OiMode::Full,
            Command::Spot => self.start_demo("spot"),
            Command::Cover => self.start_demo("cover"),
            Command::CoverAndDock => self.start_demo("cover and dock"),
            Command::Demo { demo } => {
                if demo == 255 {
                    self.demo = None;
                } else {
                    self.start_demo(&format!("demo {demo}"));
                }
            }
            Command::Drive { velocity_mm_s, radius } => {
                self.requested = drive_wheels(velocity_mm_s, radius, self.body.wheel_base_mm);
                self.requested_velocity = velocity_mm_s.clamp(-500, 500) as i16;
                self.requested_radius = radius_word(radius);
                self.requested_right = clamp_i16(self.requested.right_mm_s);
                self.requested_left = clamp_i16(self.requested.left_mm_s);
            }
            Command::DriveDirect { right_mm_s, left_mm_s } => {
                self.requested = WheelSpeeds::new(f64::from(left_mm_s), f64::from(right_mm_s)).clamped(CREATE_MAX_WHEEL_SPEED_MM_S);
                self.requested_right = clamp_i16(self.requested.right_mm_s);
                self.requested_left = clamp_i16(self.requested.left_mm_s);
            }
            Command::LowSideDrivers { bits } => self.low_side_drivers = bits & 0x07,
            Command::Leds { play, advance, power_color, power_intensity } => {
                self.leds = Leds { play, advance, power_color, power_intensity }
            }
            Command::Song { number, notes } => {
                if let Some(slot) = self.songs.get_mut(usize::from(number)) {
                    *slot = Some(notes);
                }
            }
            Command::PlaySong { number } => {
                if let Some(Some(notes)) = self.songs.get(usize::from(number)) {
                    let len_us: u64 = notes.iter().map(|n| u64::from(n.duration_64ths) * 1_000_000 / 64).sum();
                    self.song = Some((number, self.time_us + len_us.max(1)));
                    self.last_song = number;
                }
            }
            Command::Sensors { packet } => {
                let bytes = self.reply(&[packet]);
                self.out.extend_from_slice(&bytes);
            }
            Command::QueryList { packets } => {
                let bytes = self.reply(&packets);
                self.out.extend_from_slice(&bytes);
            }
            Command::PwmLowSideDrivers { ld2, ld1, ld0 } => self.pwm_low_side = [ld2.min(128), ld1.min(128), ld0.min(128)],
            Command::DigitalOutputs { bits } => self.digital_outputs = bits & 0x07,
            Command::Stream { packets } => {
                // An empty list stops the stream (there is nothing to send).
                self.stream = packets;
                self.stream_paused = false;
                self.next_frame_us = self.time_us + STREAM_PERIOD_US;
            }
            Command::PauseResumeStream { resume } => {
                if resume && self.stream_paused {
                    self.next_frame_us = self.time_us + STREAM_PERIOD_US;
                }
                self.stream_paused = !resume;
            }
            Command::SendIr { byte } => self.last_sent_ir = Some(byte),
            Command::Script { bytes } => self.script = bytes,
            Command::PlayScript => {
                // The script's commands run before anything received after Play Script.
                let mut d = CommandDecoder::new();
                let cmds: Vec<Command> = d.push(&self.script).into_iter().filter_map(Result::ok).collect();
                for c in cmds.into_iter().rev() {
                    if self.queue.len() < MAX_QUEUED_COMMANDS {
                        self.queue.push_front(c);
                    } else {
                        self.dropped_commands = self.dropped_commands.saturating_add(1);
                    }
                }
            }
            Command::ShowScript => {
                self.out.push(self.script.len().min(255) as u8);
                self.out.extend_from_slice(&self.script);
            }
            Command::WaitTime { tenths_s } => {
                self.wait = Some(Wait::Time { until_us: self.time_us + u64::from(tenths_s) * 100_000 });
            }
            Command::WaitDistance { distance_mm } => {
                self.wait = Some(Wait::Distance { target_mm: f64::from(distance_mm), done_mm: 0.0 })
            }
            Command::WaitAngle { angle_deg } => {
                self.wait = Some(Wait::Angle { target_deg: f64::from(angle_deg), done_deg: 0.0 })
            }
            Command::WaitEvent { event } => self.wait = Some(Wait::Event { event }),
        }
        self.check_wait();
    }

    fn start_demo(&mut self, name: &str) {
        // Demos are accepted and recorded but not driven: the robot sits in Passive as a demo would
        // leave it.
        self.demo = Some(name.to_string());
        self.mode = OiMode::Passive;
        self.stop_motors();
    }

    fn check_wait(&mut self) {
        let done = match self.wait {
            None => return,
            Some(Wait::Time { until_us }) => self.time_us >= until_us,
            Some(Wait::Distance { target_mm, done_mm }) => {
                if target_mm >= 0.0 {
                    done_mm >= target_mm
                } else {
                    done_mm <= target_mm
                }
            }
            Some(Wait::Angle { target_deg, done_deg }) => {
                if target_deg >= 0.0 {
                    done_deg >= target_deg
                } else {
                    done_deg <= target_deg
                }
            }
            Some(Wait::Event { event }) => {
                let happened = self.event(event.unsigned_abs());
                if event < 0 {
                    !happened
                } else {
                    happened
                }
            }
        };
        if done {
            self.wait = None;
        }
    }

    /// Wait Event ids of the OI spec; an id it does not define counts as having happened, so a
    /// mistaken wait cannot hang the robot.
    fn event(&self, id: u32) -> bool {
        let drops = (self.lifted.0 || self.terrain_drop.0, self.lifted.1 || self.terrain_drop.1, self.lifted.2 || self.terrain_drop.2);
        match id {
            1 => drops.0 || drops.1 || drops.2,
            2 => drops.2,
            3 => drops.0,
            4 => drops.1,
            5 => self.bump_left || self.bump_right,
            6 => self.bump_left,
            7 => self.bump_right,
            8 => false, // virtual wall: none in the emulated world
            9 => self.wall,
            10..=13 => self.cliffs[(id - 10) as usize],
            14 => self.ir_byte != home_base::IR_NOTHING && self.ir_byte >= home_base::IR_HOME_BASE,
            15 => self.advance_button,
            16 => self.play_button,
            17..=20 => false, // cargo bay digital inputs: nothing connected
            21 => self.mode == OiMode::Passive,
            _ => true,
        }
    }

    // ---- time ----------------------------------------------------------------------------------------

    fn streaming(&self) -> bool {
        !self.stream.is_empty() && !self.stream_paused
    }

    fn docked(&self) -> bool {
        self.home_base.is_some_and(|b| b.is_docked(self.pose))
    }

    fn charger_available(&self) -> bool {
        self.docked() || self.internal_charger
    }

    fn physics(&mut self, h_us: u64) {
        let dt_ms = h_us as f64 / 1000.0;
        let available = self.charger_available();
        if self.mode == OiMode::Safe && available && !self.charger_was_available {
            self.safety_stop();
        }
        self.charger_was_available = available;
        if self.battery.is_empty() && self.mode != OiMode::Off {
            self.mode = OiMode::Off; // a flat pack powers the robot down
            self.stop_motors();
        }

        self.wheels = if self.actuators_enabled() { self.requested } else { WheelSpeeds::default() };
        let off_floor = self.fallen || self.lifted.0 || self.lifted.1 || self.lifted.2;
        let fraction = if off_floor {
            1.0 // the wheels spin freely; the encoders count it but the robot stays put
        } else if self.wheels == WheelSpeeds::default() {
            self.stalled = false;
            1.0
        } else {
            let moved = self.body.drive(&self.map, self.pose, self.wheels, dt_ms);
            if moved.blocked && !self.stalled {
                self.collisions = self.collisions.saturating_add(1);
            }
            self.stalled = moved.blocked;
            let v = self.wheels.linear_mm_s();
            let dtheta = (moved.pose.heading_deg - self.pose.heading_deg + 540.0).rem_euclid(360.0) - 180.0;
            self.path_mm += v.abs() * dt_ms / 1000.0 * moved.fraction;
            match &mut self.wait {
                Some(Wait::Distance { done_mm, .. }) => *done_mm += v * dt_ms / 1000.0 * moved.fraction,
                Some(Wait::Angle { done_deg, .. }) => *done_deg += dtheta,
                _ => {}
            }
            self.pose = moved.pose;
            moved.fraction
        };
        let t_s = dt_ms / 1000.0 * fraction;
        self.odometry.record(self.wheels.left_mm_s * t_s, self.wheels.right_mm_s * t_s, self.wheels.left_mm_s, self.wheels.right_mm_s, &mut self.rng);

        self.sense();
        self.safety();
        let charging = self.charger_available() && matches!(self.mode, OiMode::Off | OiMode::Passive);
        let stalled_wheels = if self.stalled { 2 } else { 0 };
        let (l, r) = if self.stalled { (0.0, 0.0) } else { (self.wheels.left_mm_s, self.wheels.right_mm_s) };
        self.battery.step(dt_ms, l, r, stalled_wheels, charging);
        if let Some((_, until)) = self.song {
            if self.time_us + h_us >= until {
                self.song = None;
            }
        }
    }

    /// Read every sensor from the current pose.
    fn sense(&mut self) {
        let b = self.body.bumps(&self.map, self.pose);
        self.bump_left = b.left;
        self.bump_right = b.right;
        self.cliffs = self.body.cliffs(&self.map, self.pose);
        self.terrain_drop = self.body.terrain_drops(&self.map, self.pose);
        if self.terrain_drop.0 || self.terrain_drop.1 || self.terrain_drop.2 {
            self.fallen = true; // it went over the edge and stays there until picked up
        }
        let (wall, signal) = self.body.wall(&self.map, self.pose);
        self.wall = wall;
        self.wall_signal = signal;
        self.ir_distance_mm = self.body.ir_distance_mm(&self.map, self.pose);
        let analog = ir_range::mm_to_analog(self.ir_distance_mm.unwrap_or(f64::INFINITY));
        self.ir_analog = if self.config.noise {
            // The report: the signal "slightly varies depending on the reflecting surface".
            let jitter: f64 = self.rng.sample(StandardNormal);
            (f64::from(analog) + jitter).round().clamp(0.0, 1023.0) as u16
        } else {
            analog
        };
        self.ir_byte = match self.home_base {
            Some(b) => b.ir_byte(self.pose, &self.map),
            None => home_base::IR_NOTHING,
        };
    }

    /// Safe mode's reflexes: a wheel drop, or a cliff while moving forward (or turning tightly), stops
    /// the motors and drops to Passive.
    fn safety(&mut self) {
        if self.mode != OiMode::Safe {
            return;
        }
        let dropped = self.lifted.0 || self.lifted.1 || self.lifted.2 || self.fallen;
        let v = self.requested.linear_mm_s();
        let turn = (self.requested.right_mm_s - self.requested.left_mm_s).abs() / 2.0;
        let risky_motion = v > 0.0 || (turn > 0.0 && v.abs() < turn);
        let cliff = self.cliffs.iter().any(|&c| c) && risky_motion;
        if dropped || cliff {
            self.safety_stop();
        }
    }

    fn safety_stop(&mut self) {
        self.stop_motors();
        self.wheels = WheelSpeeds::default();
        self.mode = OiMode::Passive;
    }

    // ---- replies -------------------------------------------------------------------------------------

    /// The sensor frame as of now. Distance and angle are read (and reset) only when `ids` include
    /// them, directly or through a group.
    fn frame_for(&mut self, ids: &[PacketId]) -> SensorFrame {
        let wants = |n: u8| ids.iter().any(|&id| oi::group_members(id).iter().any(|m| m.id() == n));
        let distance = if wants(19) { self.odometry.take_distance_mm() } else { 0 };
        let angle = if wants(20) { self.odometry.take_angle_deg() } else { 0 };
        let drops = (self.lifted.0 || self.terrain_drop.0, self.lifted.1 || self.terrain_drop.1, self.lifted.2 || self.terrain_drop.2);
        let overcurrent_wheels = if self.stalled { 0b1_1000 } else { 0 };
        let cliff_signal = |c: bool| if c { body::CLIFF_SIGNAL_DROP } else { body::CLIFF_SIGNAL_FLOOR };
        SensorFrame {
            bump_right: self.bump_right,
            bump_left: self.bump_left,
            wheel_drop_right: drops.1,
            wheel_drop_left: drops.0,
            wheel_drop_caster: drops.2,
            wall: self.wall,
            cliff_left: self.cliffs[0],
            cliff_front_left: self.cliffs[1],
            cliff_front_right: self.cliffs[2],
            cliff_right: self.cliffs[3],
            virtual_wall: false,
            overcurrents: overcurrent_wheels,
            unused_15: 0,
            unused_16: 0,
            ir_byte: self.ir_byte,
            play_button: self.play_button,
            advance_button: self.advance_button,
            distance_mm: distance,
            angle_deg: angle,
            charging_state: self.battery.state,
            voltage_mv: self.battery.voltage_mv().round().clamp(0.0, 65535.0) as u16,
            current_ma: clamp_i16(self.battery.current_ma),
            battery_temperature_c: self.battery.temperature_c.round().clamp(-128.0, 127.0) as i8,
            battery_charge_mah: self.battery.charge_mah.round().clamp(0.0, 65535.0) as u16,
            battery_capacity_mah: self.battery.capacity_mah.round().clamp(0.0, 65535.0) as u16,
            wall_signal: self.wall_signal,
            cliff_left_signal: cliff_signal(self.cliffs[0]),
            cliff_front_left_signal: cliff_signal(self.cliffs[1]),
            cliff_front_right_signal: cliff_signal(self.cliffs[2]),
            cliff_right_signal: cliff_signal(self.cliffs[3]),
            cargo_bay_digital_inputs: 0,
            cargo_bay_analog: self.ir_analog,
            internal_charger_available: self.internal_charger,
            home_base_available: self.docked(),
            oi_mode: self.mode,
            song_number: self.last_song,
            song_playing: self.song.is_some(),
            stream_packet_count: self.stream.len().min(255) as u8,
            requested_velocity_mm_s: self.requested_velocity,
            requested_radius_mm: self.requested_radius,
            requested_right_velocity_mm_s: self.requested_right,
            requested_left_velocity_mm_s: self.requested_left,
        }
    }

    /// Reply to 142/149: the packets' bytes back to back, no header, no checksum.
    fn reply(&mut self, ids: &[PacketId]) -> Vec<u8> {
        let frame = self.frame_for(ids);
        let mut out = Vec::new();
        for &id in ids {
            oi::encode_packet(id, &frame, &mut out);
        }
        out
    }

    fn emit_frame(&mut self) {
        let ids = self.stream.clone();
        let frame = self.frame_for(&ids);
        let bytes = oi::encode_stream_frame(&ids, &frame);
        self.out.extend_from_slice(&bytes);
        self.frames_sent += 1;
    }
}
