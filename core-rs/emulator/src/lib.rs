//! The emulated Create (report 5.3.3.4, grown into a byte-level robot): OI command bytes in, the bytes
//! a Create — or, with `EmulatorConfig::model`, a Create 2 — would send out, advanced in simulated time so it can sit behind a serial port in real time
//! or run thousands of times faster in a test. Deterministic: all noise comes from one seeded PCG.
//!
//! The physical map it moves on (`physical`, the report's 5.3.6.3) is the ground truth; the robot's
//! side (`emss-engine`) cannot see this crate.
//!
//! Commands are decoded by `emss_oi::CommandDecoder` and replies encoded by the `oi` encoders; this module
//! only decides what the robot does. Submodules: `body` (motion against the physical map, contact
//! sensors), `odometry` (packets 19/20), `battery` (21–26, the charger's states), `home_base`
//! (packet 17 and the contacts), `demo` (the built-in Spot, Cover and Cover and Dock behaviours),
//! `commands` (what each command does), `replies` (sensor frames out), `state` (the readable view).
//!
//! The Create 2 differs only where its `ModelSpec` (emss-oi) says: its opcodes (Reset, Power, Clean,
//! Max, Motors, Seek Dock, PWM Motors, Drive PWM, Stop) through its decoder, packets 43–58 (encoder
//! counts from the same noisy wheel travel, the light bumper by ray casts, left/right dock IR, motor
//! currents, stasis), the Roomba 600 Home Base codes, the 235 mm wheel base and Passive mode's sleep
//! after five minutes without a command on battery. The byte stream is not timed per byte, so the
//! 115200 baud only shows as the link budget of the stream it is asked for (`state().stream_fits_link`).
//!
//! Charging as on a Create: on the Home Base's contacts packet 34 reports the Home Base, a robot in
//! Safe drops to Passive when a charger appears, and the pack charges only in Off or Passive (so
//! Safe or Full on the base stops charging). A flat pack powers the robot down to Off.

// Everything is crate-private unless the crate root exports it.
#![warn(unreachable_pub)]

mod battery;
mod body;
mod commands;
mod demo;
mod home_base;
mod odometry;
pub mod map_files;
pub mod physical;
mod replies;
mod state;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_create2;

pub use state::{EmulatorState, Leds};

use std::collections::VecDeque;

use rand::SeedableRng;
use rand_distr::StandardNormal;
use rand::Rng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use emss_engine::geometry::{normalize_deg, Pose};
use emss_engine::ir_range;
use emss_engine::kinematics::{WheelSpeeds, CREATE_MAX_WHEEL_SPEED_MM_S};
use crate::physical::PhysicalMap;
use emss_oi::{self as oi, Command, CommandDecoder, DriveRadius, Model, Note, OiMode, PacketId, SensorFrame};

use battery::Battery;
use body::Body;
use home_base::HomeBase;
use odometry::Odometry;

/// The pack's capacity, mAh (packet 26): the most an `initial_charge_mah` can be.
pub const BATTERY_CAPACITY_MAH: f64 = battery::CAPACITY_MAH;
/// The robot's stream period, µs.
pub const STREAM_PERIOD_US: u64 = 15_000;
/// Longest physics step, µs; motion is sub-stepped further inside `Body::drive`.
const MAX_STEP_US: u64 = 15_000;
/// Longest `advance` call, ms: a bigger request is cut to this so a bad argument cannot hang a caller.
pub const MAX_ADVANCE_MS: f64 = 600_000.0;
/// Commands held while a Wait command runs; beyond this further commands are dropped (and counted).
pub const MAX_QUEUED_COMMANDS: usize = 4096;
/// Commands executed per `write`/step at most, so no input can hang the caller.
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
    /// Which robot to be: the original Create (default) or the Create 2.
    pub model: Model,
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
            model: Model::Create,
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


pub struct EmulatedCreate {
    map: PhysicalMap,
    config: EmulatorConfig,
    body: Body,
    rng: Pcg64,
    decoder: CommandDecoder,
    /// Commands to run, each marked whether it came from the script (see `commands::run_queue`).
    queue: VecDeque<(Command, bool)>,
    /// Set when a script plays itself again: the loop continues at the next step, not in this one.
    yield_run: bool,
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
    /// The Create 2's left and right dock receivers (52, 53).
    ir_byte_left: u8,
    ir_byte_right: u8,
    /// The Home Base beams any receiver sees, for the built-in dock behaviour.
    demo_ir_byte: u8,
    /// The light bumper's six signals (46–51) and detections (45).
    light_signals: [u16; 6],
    /// Motors (138) and PWM Motors (144) of the Create 2: brushes and vacuum (no effect on motion).
    motors: u8,
    pwm_motors: (i32, i32, u8),
    /// When the last command arrived, µs (Passive mode's sleep timer).
    last_command_us: u64,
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
    /// The built-in demo driving the wheels, if one runs (the robot is in Passive meanwhile).
    demo: Option<demo::Demo>,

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
        let body = Body::for_model(config.model);
        check_pose(&map, &body, config.start)?;
        let mut start = config.start;
        start.heading_deg = normalize_deg(start.heading_deg);
        let mut emu = EmulatedCreate {
            body,
            rng: Pcg64::seed_from_u64(config.seed),
            decoder: CommandDecoder::for_model(config.model),
            queue: VecDeque::new(),
            yield_run: false,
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
            ir_byte: config.model.spec().ir_nothing,
            ir_byte_left: config.model.spec().ir_nothing,
            ir_byte_right: config.model.spec().ir_nothing,
            demo_ir_byte: home_base::IR_NOTHING,
            light_signals: [0; 6],
            motors: 0,
            pwm_motors: (0, 0, 0),
            last_command_us: 0,
            play_button: false,
            advance_button: false,
            odometry: Odometry::for_model(config.model, config.noise, config.coarse_angle),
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
                    self.last_command_us = self.time_us;
                    self.enqueue_back((cmd, false))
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
    pub fn model(&self) -> Model {
        self.config.model
    }
    pub fn home_base(&self) -> Option<HomeBase> {
        self.home_base
    }
    /// On the Home Base's contacts (see `HomeBase::is_docked`: within the contact strip, facing the base
    /// within `DOCK_HEADING_TOLERANCE_DEG`).
    pub fn docked(&self) -> bool {
        self.home_base.is_some_and(|b| b.is_docked(self.pose))
    }
    /// The pack's charge now, mAh (packet 25 unrounded).
    pub fn battery_charge_mah(&self) -> f64 {
        self.battery.charge_mah
    }
    /// The pack's capacity, mAh (packet 26).
    pub fn battery_capacity_mah(&self) -> f64 {
        self.battery.capacity_mah
    }
    /// Packet 34's byte: bit 0 the internal charger, bit 1 the Home Base.
    pub fn charging_sources(&self) -> u8 {
        u8::from(self.internal_charger) | (u8::from(self.docked()) << 1)
    }
    /// Packet 21's state now.
    pub fn charging_state(&self) -> oi::ChargingState {
        self.battery.state
    }
    /// Gone over a drop (a cliff under a wheel); it stays there until picked up (`set_pose`).
    pub fn fallen(&self) -> bool {
        self.fallen
    }
    /// The pack is flat (the robot is then Off).
    pub fn battery_empty(&self) -> bool {
        self.battery.is_empty()
    }
    /// Whether a built-in demo (Spot, Cover, Cover and Dock) is driving the robot.
    pub fn demo_running(&self) -> bool {
        self.demo.is_some()
    }
    /// Sum of every distance/angle packet value read so far (what a perfect client would integrate).
    pub fn total_reported(&self) -> (i64, i64) {
        (self.odometry.total_read_distance_mm, self.odometry.total_read_angle_deg)
    }


    // ---- the world acting on the robot (UI and tests) ---------------------------------------------

    /// Pick the robot up and put it down elsewhere (it must fit there). Clears a fall.
    pub fn set_pose(&mut self, pose: Pose) -> Result<(), EmulatorError> {
        check_pose(&self.map, &self.body, pose)?;
        self.pose = Pose { heading_deg: normalize_deg(pose.heading_deg), ..pose };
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

    // ---- time ----------------------------------------------------------------------------------------

    pub(crate) fn streaming(&self) -> bool {
        !self.stream.is_empty() && !self.stream_paused
    }

    pub(crate) fn charger_available(&self) -> bool {
        self.docked() || self.internal_charger
    }

    pub(crate) fn physics(&mut self, h_us: u64) {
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
        self.passive_sleep(available);

        if self.demo.is_some() {
            self.run_demo();
        }
        // A demo drives in Passive: its firmware, not the OI, moves the wheels.
        self.wheels = if self.actuators_enabled() || self.demo.is_some() { self.requested } else { WheelSpeeds::default() };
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
        if let Some(d) = &mut self.demo {
            d.record(self.wheels.left_mm_s * t_s, self.wheels.right_mm_s * t_s);
        }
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
    pub(crate) fn sense(&mut self) {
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
        let model = self.config.model;
        let spec = model.spec();
        let code = |offset_deg: f64| match self.home_base {
            Some(b) => b.ir_code(self.pose, offset_deg, &self.map, model),
            None => spec.ir_nothing,
        };
        self.ir_byte = code(0.0);
        if spec.side_ir_receivers {
            self.ir_byte_left = code(home_base::SIDE_RECEIVER_DEG);
            self.ir_byte_right = code(-home_base::SIDE_RECEIVER_DEG);
        }
        // The built-in dock behaviour homes on what any receiver sees, in the codes it was written for.
        let seen = emss_engine::mission::beams::Beams::seen(&spec.home_base, &[self.ir_byte, self.ir_byte_left, self.ir_byte_right]);
        self.demo_ir_byte = if seen.any() { Model::Create.spec().home_base.code(seen.red, seen.green, seen.field) } else { home_base::IR_NOTHING };
        if spec.light_bumper {
            let gaps = self.body.light_bumper_mm(&self.map, self.pose);
            for (i, g) in gaps.iter().enumerate() {
                let clean = emss_engine::light_bumper::mm_to_signal(g.unwrap_or(f64::INFINITY));
                self.light_signals[i] = if self.config.noise && clean > 0 {
                    // Surfaces reflect differently; a few counts of jitter like the range finder's.
                    let jitter: f64 = self.rng.sample(StandardNormal);
                    (f64::from(clean) * (1.0 + 0.02 * jitter)).round().clamp(1.0, 4095.0) as u16
                } else {
                    clean
                };
            }
        }
    }

    /// Passive mode on battery with no command for the model's sleep time: the robot goes to sleep
    /// (Off; the stream stops) until Start wakes it.
    pub(crate) fn passive_sleep(&mut self, on_charger: bool) {
        let Some(sleep_ms) = self.config.model.spec().passive_sleep_ms else { return };
        if self.mode != OiMode::Passive || on_charger || self.demo.is_some() {
            return;
        }
        let idle_ms = self.time_us.saturating_sub(self.last_command_us) as f64 / 1000.0;
        if idle_ms >= sleep_ms {
            self.mode = OiMode::Off;
            self.stop_motors();
            self.stream.clear();
        }
    }

    /// Safe mode's reflexes: a wheel drop, or a cliff while moving forward (or turning tightly), stops
    /// the motors and drops to Passive.
    pub(crate) fn safety(&mut self) {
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

    /// One step of the running demo: it ends on a wheel drop, a flat pack (Off) or a charger (on the
    /// contacts the Create charges instead of driving, which is how Cover and Dock ends); otherwise
    /// its wheels become the requested ones, which packets 39–42 report as if it had sent them.
    pub(crate) fn run_demo(&mut self) {
        let dropped = self.lifted.0 || self.lifted.1 || self.lifted.2 || self.fallen;
        if dropped || self.mode == OiMode::Off || self.battery.is_empty() || self.charger_available() {
            self.end_demo();
            return;
        }
        let senses = demo::Senses {
            bump_left: self.bump_left,
            bump_right: self.bump_right,
            cliff_left: self.cliffs[0] || self.cliffs[1],
            cliff_right: self.cliffs[2] || self.cliffs[3],
            ir_byte: self.demo_ir_byte,
            stalled: self.stalled,
        };
        let Some(d) = self.demo.as_mut() else { return };
        match d.step(&senses, &mut self.rng) {
            demo::Step::Drive(w) => {
                let w = w.clamped(CREATE_MAX_WHEEL_SPEED_MM_S);
                self.requested = w;
                self.requested_velocity = clamp_i16(w.linear_mm_s());
                self.requested_radius = demo::radius_word(w, self.body.wheel_base_mm);
                self.requested_right = clamp_i16(w.right_mm_s);
                self.requested_left = clamp_i16(w.left_mm_s);
            }
            demo::Step::Done => self.end_demo(),
        }
    }

    /// Stop the demo and its motors; the robot stays in its mode (Passive).
    pub(crate) fn end_demo(&mut self) {
        if self.demo.take().is_some() {
            self.stop_motors();
            self.wheels = WheelSpeeds::default();
        }
    }

    pub(crate) fn safety_stop(&mut self) {
        self.stop_motors();
        self.wheels = WheelSpeeds::default();
        self.mode = OiMode::Passive;
    }

}
