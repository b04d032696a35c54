//! Controllers (report 5.3.3): what the wheels should do this tick, and the safety that has the last
//! word on it.
//!
//! One `Controller` holds the three kinds of the report. `Block` accepts only block moves and turns,
//! `Fluid` only the joystick, `Emss` everything, through its modes (Idle, Move, Turn, Joystick,
//! WheelDrive, EmergencyStop). A task's wheel speeds arrive as WheelDrive. Whatever the mode or task
//! produced goes through `Safety` last, every tick: a latched emergency stop (user, collision, IR
//! obstacle, wheel drop, watchdog) outputs zero within the same tick and stays until
//! `release_emergency_stop` is called on purpose. A task that handles contacts (`ControlInput::
//! task_handles_contacts`) is held back from a bump or the IR buffer without a latch.

pub mod block;
pub mod fluid;
pub mod safety;

use crate::config::{keys, Config};
use crate::kinematics::WheelSpeeds;
use block::{BlockDrive, BlockKind, BlockProfile, BlockStep, SlowStart};
use fluid::FluidSettings;
use safety::{Safety, SafetyEvent, SafetyInput, SafetySettings};
use serde::{Deserialize, Serialize};
use std::fmt;
use thiserror::Error;

#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    Block,
    Fluid,
    Emss,
}

impl ControllerKind {
    pub fn parse(name: &str) -> Result<Self, ControllerError> {
        match name
            .to_ascii_lowercase()
            .replace([' ', '_', '-'], "")
            .as_str()
        {
            "block" | "blockdrive" => Ok(ControllerKind::Block),
            "fluid" | "fluiddrive" => Ok(ControllerKind::Fluid),
            "emss" => Ok(ControllerKind::Emss),
            _ => Err(ControllerError::UnknownKind(name.to_string())),
        }
    }
}

/// The Emss Controller's modes (report 5.3.3.3). The other kinds use the subset they support.
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EmssMode {
    Idle,
    Move,
    Turn,
    Joystick,
    WheelDrive,
    EmergencyStop,
}

/// Why the robot is held stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum StopReason {
    User,
    Collision {
        left: bool,
        right: bool,
    },
    IrObstacle {
        range_mm: f64,
    },
    WheelDrop,
    /// A cliff sensor saw a drop (which of left, front left, front right, right).
    Cliff {
        left: bool,
        front_left: bool,
        front_right: bool,
        right: bool,
    },
    Watchdog {
        detail: String,
    },
    /// The robot left Safe/Full mode by itself (cliff, wheel drop, charger: it is in Passive now).
    RobotLeftControl {
        oi_mode: u8,
    },
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopReason::User => write!(f, "emergency stop by the user"),
            StopReason::Collision { left, right } => {
                let side = match (left, right) {
                    (true, true) => "both bumpers",
                    (true, false) => "left bumper",
                    _ => "right bumper",
                };
                write!(f, "collision ({side})")
            }
            StopReason::IrObstacle { range_mm } => {
                write!(
                    f,
                    "obstacle {range_mm:.0} mm ahead, inside the IR emergency-stop buffer"
                )
            }
            StopReason::WheelDrop => write!(f, "a wheel dropped"),
            StopReason::Cliff { left, front_left, front_right, right } => {
                let sides: Vec<&str> = [(*left, "left"), (*front_left, "front left"), (*front_right, "front right"), (*right, "right")]
                    .into_iter()
                    .filter_map(|(on, name)| on.then_some(name))
                    .collect();
                write!(f, "cliff ({} sensor)", sides.join(", "))
            }
            StopReason::Watchdog { detail } => write!(f, "watchdog: {detail}"),
            StopReason::RobotLeftControl { oi_mode } => {
                write!(f, "the robot left Safe mode by itself (OI mode {oi_mode}: cliff, wheel drop or charger)")
            }
        }
    }
}

#[derive(Debug, Error, PartialEq)]
pub enum ControllerError {
    #[error("unknown controller kind {0:?}; allowed: \"block\", \"fluid\", \"emss\"")]
    UnknownKind(String),
    #[error("{what} = {value} is outside {range}")]
    OutOfRange {
        what: &'static str,
        value: f64,
        range: String,
    },
    #[error("the {kind:?} controller does not support {what}; use {use_instead}")]
    NotSupported {
        kind: ControllerKind,
        what: &'static str,
        use_instead: &'static str,
    },
    #[error("the robot is emergency-stopped ({0}); release the emergency stop first")]
    EmergencyStopped(String),
}

/// Every tunable of the controllers, with the report's setting names in the comments.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ControllerSettings {
    /// ROBOT_WHEEL_OFFSET_MM.
    pub wheel_offset_mm: f64,
    pub max_wheel_mm_s: f64,
    pub slow_start: SlowStart,
    pub slow_start_ms: f64,
    pub block_min_speed_mm_s: f64,
    /// EMSSCONTROLLER_MOVEMENT_ACCURACY (mm for moves, degrees for turns).
    pub movement_accuracy: f64,
    /// FLUIDDRIVECONTROLLER_SPEED.
    pub fluid_speed_mm_s: f64,
    pub fluid_turn_speed_mm_s: f64,
    pub fluid_dead_band: f64,
    /// true: turn in place with the forward yoke centred (improved); false: the report's formula.
    pub fluid_turn_in_place: bool,
    /// EMSSCONTROLLER_EMERGENCY_STOP_ENABLED.
    pub emergency_stop_enabled: bool,
    /// EMSSCONTROLLER_SHARP_IR_SENSOR_CUTOFF_VALUE (as mm).
    pub ir_cutoff_mm: f64,
    /// EMSSCONTROLLER_SHARP_IR_SENSOR_EMERGENCYSTOP_BUFFER_MM.
    pub ir_emergency_buffer_mm: f64,
    pub stop_on_wheel_drop: bool,
}

impl ControllerSettings {
    /// The controller's tuning from the typed configuration (report 5.3.10.1–4 and robot settings).
    pub fn from_config(c: &Config) -> Self {
        let d = ControllerSettings::default();
        ControllerSettings {
            wheel_offset_mm: c.f64(keys::ROBOT_WHEEL_OFFSET_MM),
            max_wheel_mm_s: c.f64(keys::ROBOT_MAX_WHEEL_SPEED_MM_S),
            slow_start: match c.choice(keys::BLOCK_SLOW_START) {
                "linear" => SlowStart::Linear,
                "square" => SlowStart::Square,
                _ => SlowStart::Off,
            },
            movement_accuracy: d.movement_accuracy.min(c.f64(keys::EMSS_MOVEMENT_ACCURACY_MM)),
            fluid_speed_mm_s: c.f64(keys::FLUID_SPEED_MM_S).min(c.f64(keys::ROBOT_MAX_WHEEL_SPEED_MM_S)),
            emergency_stop_enabled: c.bool(keys::EMSS_EMERGENCY_STOP_ENABLED),
            ir_cutoff_mm: c.f64(keys::EMSS_IR_CUTOFF_MM),
            ir_emergency_buffer_mm: c.f64(keys::EMSS_IR_EMERGENCY_STOP_BUFFER_MM),
            ..d
        }
    }
}

impl Default for ControllerSettings {
    fn default() -> Self {
        ControllerSettings {
            wheel_offset_mm: 129.0,
            max_wheel_mm_s: 500.0,
            slow_start: SlowStart::Linear,
            slow_start_ms: 500.0,
            block_min_speed_mm_s: 20.0,
            movement_accuracy: 2.0,
            fluid_speed_mm_s: 300.0,
            fluid_turn_speed_mm_s: 120.0,
            fluid_dead_band: 0.05,
            fluid_turn_in_place: true,
            emergency_stop_enabled: true,
            ir_cutoff_mm: 800.0,
            ir_emergency_buffer_mm: 150.0,
            stop_on_wheel_drop: true,
        }
    }
}

fn check(what: &'static str, value: f64, lo: f64, hi: f64) -> Result<(), ControllerError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(ControllerError::OutOfRange {
            what,
            value,
            range: format!("[{lo}, {hi}]"),
        })
    }
}

impl ControllerSettings {
    pub fn validate(&self) -> Result<(), ControllerError> {
        check("wheel_offset_mm", self.wheel_offset_mm, 50.0, 500.0)?;
        check("max_wheel_mm_s", self.max_wheel_mm_s, 1.0, 500.0)?;
        check("slow_start_ms", self.slow_start_ms, 0.0, 10_000.0)?;
        check(
            "block_min_speed_mm_s",
            self.block_min_speed_mm_s,
            0.0,
            100.0,
        )?;
        check("movement_accuracy", self.movement_accuracy, 0.0, 50.0)?;
        check(
            "fluid_speed_mm_s",
            self.fluid_speed_mm_s,
            0.0,
            self.max_wheel_mm_s,
        )?;
        check(
            "fluid_turn_speed_mm_s",
            self.fluid_turn_speed_mm_s,
            0.0,
            self.max_wheel_mm_s,
        )?;
        check("fluid_dead_band", self.fluid_dead_band, 0.0, 0.5)?;
        check("ir_cutoff_mm", self.ir_cutoff_mm, 0.0, 2000.0)?;
        check(
            "ir_emergency_buffer_mm",
            self.ir_emergency_buffer_mm,
            0.0,
            2000.0,
        )?;
        Ok(())
    }

    /// Largest turn rate the wheel limit allows, deg/s.
    pub fn max_turn_deg_s(&self) -> f64 {
        (self.max_wheel_mm_s / self.wheel_offset_mm).to_degrees()
    }

    fn block_profile(&self) -> BlockProfile {
        BlockProfile {
            slow_start: self.slow_start,
            ramp_ms: self.slow_start_ms,
            min_speed_mm_s: self.block_min_speed_mm_s,
            wheel_offset_mm: self.wheel_offset_mm,
            accuracy: self.movement_accuracy,
        }
    }

    fn fluid(&self) -> FluidSettings {
        FluidSettings {
            speed_mm_s: self.fluid_speed_mm_s,
            turn_speed_mm_s: self.fluid_turn_speed_mm_s,
            dead_band: self.fluid_dead_band,
            turn_in_place: self.fluid_turn_in_place,
            max_wheel_mm_s: self.max_wheel_mm_s,
        }
    }

    fn safety(&self) -> SafetySettings {
        SafetySettings {
            emergency_stop_enabled: self.emergency_stop_enabled,
            ir_cutoff_mm: self.ir_cutoff_mm,
            ir_emergency_buffer_mm: self.ir_emergency_buffer_mm,
            stop_on_wheel_drop: self.stop_on_wheel_drop,
            max_wheel_mm_s: self.max_wheel_mm_s,
        }
    }
}

/// Everything the controller needs for one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlInput {
    pub dt_ms: f64,
    /// Odometry of this tick (packets 19 and 20): drives Block progress.
    pub distance_mm: f64,
    pub angle_deg: f64,
    pub sensors: SafetyInput,
    /// The running task's wheel speeds, if a task is driving.
    pub task_speeds: Option<WheelSpeeds>,
    /// The driving task reacts to bumps and the IR buffer itself (`Task::handles_contacts`): those
    /// hold its forward motion back but do not latch a stop. Ignored when no task speeds are given.
    pub task_handles_contacts: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ControllerEvent {
    Safety(SafetyEvent),
    EmergencyStop {
        reason: StopReason,
    },
    ModeChanged {
        from: EmssMode,
        to: EmssMode,
    },
    BlockFinished {
        kind: BlockKind,
        progress: f64,
    },
    BlockTimedOut {
        kind: BlockKind,
        progress: f64,
        target: f64,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct ControlOutput {
    pub wheels: WheelSpeeds,
    pub events: Vec<ControllerEvent>,
}

/// Who set WheelDrive: a task's output ends with the task, a manual one stays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum WheelSource {
    Manual,
    Task,
}

#[derive(Debug, Clone)]
pub struct Controller {
    kind: ControllerKind,
    settings: ControllerSettings,
    mode: EmssMode,
    block: Option<BlockDrive>,
    joystick: (f64, f64),
    wheel_drive: WheelSpeeds,
    wheel_source: WheelSource,
    safety: Safety,
    pending: Vec<ControllerEvent>,
    last_output: WheelSpeeds,
}

impl Controller {
    pub fn new(
        kind: ControllerKind,
        settings: ControllerSettings,
    ) -> Result<Self, ControllerError> {
        settings.validate()?;
        Ok(Controller {
            kind,
            settings,
            mode: EmssMode::Idle,
            block: None,
            joystick: (0.0, 0.0),
            wheel_drive: WheelSpeeds::default(),
            wheel_source: WheelSource::Manual,
            safety: Safety::default(),
            pending: Vec::new(),
            last_output: WheelSpeeds::default(),
        })
    }

    pub fn kind(&self) -> ControllerKind {
        self.kind
    }

    pub fn mode(&self) -> EmssMode {
        self.mode
    }

    pub fn settings(&self) -> &ControllerSettings {
        &self.settings
    }

    pub fn block(&self) -> Option<&BlockDrive> {
        self.block.as_ref()
    }

    pub fn joystick(&self) -> (f64, f64) {
        self.joystick
    }

    pub fn last_output(&self) -> WheelSpeeds {
        self.last_output
    }

    pub fn emergency_stop_reason(&self) -> Option<&StopReason> {
        self.safety.latched()
    }

    pub fn set_settings(&mut self, settings: ControllerSettings) -> Result<(), ControllerError> {
        settings.validate()?;
        self.settings = settings;
        Ok(())
    }

    /// Switching kind stops whatever was going on (an emergency stop stays latched).
    pub fn set_kind(&mut self, kind: ControllerKind) {
        self.kind = kind;
        self.cancel_motion();
    }

    fn set_mode(&mut self, to: EmssMode) {
        if self.mode != to {
            self.pending.push(ControllerEvent::ModeChanged {
                from: self.mode,
                to,
            });
            self.mode = to;
        }
    }

    fn cancel_motion(&mut self) {
        self.block = None;
        self.joystick = (0.0, 0.0);
        self.wheel_drive = WheelSpeeds::default();
        if self.mode != EmssMode::EmergencyStop {
            self.set_mode(EmssMode::Idle);
        }
    }

    /// Stops any motion (not an emergency stop: nothing to release afterwards).
    pub fn stop(&mut self) {
        self.cancel_motion();
    }

    fn refuse_if_stopped(&self) -> Result<(), ControllerError> {
        match self.safety.latched() {
            Some(r) => Err(ControllerError::EmergencyStopped(r.to_string())),
            None => Ok(()),
        }
    }

    /// Joystick, x right / y forward in −1..=1. Ignored (Ok) while emergency-stopped, so a held
    /// joystick neither errors nor moves the robot.
    pub fn set_joystick(&mut self, x_right: f64, y_forward: f64) -> Result<(), ControllerError> {
        check("joystick x", x_right, -1.0, 1.0)?;
        check("joystick y", y_forward, -1.0, 1.0)?;
        if self.kind == ControllerKind::Block {
            return Err(ControllerError::NotSupported {
                kind: self.kind,
                what: "the joystick",
                use_instead: "block_move/block_turn",
            });
        }
        if self.safety.latched().is_some() {
            return Ok(());
        }
        self.joystick = (x_right, y_forward);
        if self.mode != EmssMode::Joystick && (x_right != 0.0 || y_forward != 0.0) {
            self.block = None;
            self.set_mode(EmssMode::Joystick);
        }
        Ok(())
    }

    pub fn block_move(&mut self, distance_mm: f64, speed_mm_s: f64) -> Result<(), ControllerError> {
        check("block move distance_mm", distance_mm, -100_000.0, 100_000.0)?;
        check(
            "block move speed_mm_s",
            speed_mm_s,
            1.0,
            self.settings.max_wheel_mm_s,
        )?;
        self.start_block(
            BlockDrive::new(BlockKind::Move, distance_mm, speed_mm_s),
            EmssMode::Move,
        )
    }

    pub fn block_turn(&mut self, angle_deg: f64, speed_deg_s: f64) -> Result<(), ControllerError> {
        check("block turn angle_deg", angle_deg, -3600.0, 3600.0)?;
        check(
            "block turn speed_deg_s",
            speed_deg_s,
            1.0,
            self.settings.max_turn_deg_s(),
        )?;
        self.start_block(
            BlockDrive::new(BlockKind::Turn, angle_deg, speed_deg_s),
            EmssMode::Turn,
        )
    }

    fn start_block(&mut self, b: BlockDrive, mode: EmssMode) -> Result<(), ControllerError> {
        if self.kind == ControllerKind::Fluid {
            return Err(ControllerError::NotSupported {
                kind: self.kind,
                what: "block moves",
                use_instead: "the joystick",
            });
        }
        self.refuse_if_stopped()?;
        self.joystick = (0.0, 0.0);
        self.block = Some(b);
        self.set_mode(mode);
        Ok(())
    }

    /// WheelDrive by hand (Emss only); a task's speeds come through `ControlInput::task_speeds`.
    pub fn set_wheel_speeds(&mut self, w: WheelSpeeds) -> Result<(), ControllerError> {
        let m = self.settings.max_wheel_mm_s;
        check("left_mm_s", w.left_mm_s, -m, m)?;
        check("right_mm_s", w.right_mm_s, -m, m)?;
        if self.kind != ControllerKind::Emss {
            return Err(ControllerError::NotSupported {
                kind: self.kind,
                what: "wheel drive",
                use_instead: "the Emss controller",
            });
        }
        self.refuse_if_stopped()?;
        self.block = None;
        self.joystick = (0.0, 0.0);
        self.wheel_drive = w;
        self.wheel_source = WheelSource::Manual;
        self.set_mode(EmssMode::WheelDrive);
        Ok(())
    }

    /// Latches an emergency stop. Takes effect in the very next `tick` (and is reported by it).
    pub fn emergency_stop(&mut self, reason: StopReason) {
        if self.safety.latch(reason.clone()) {
            self.on_latched(reason);
        }
    }

    fn on_latched(&mut self, reason: StopReason) {
        self.last_output = WheelSpeeds::default();
        self.block = None;
        self.joystick = (0.0, 0.0);
        self.wheel_drive = WheelSpeeds::default();
        self.pending.push(ControllerEvent::EmergencyStop { reason });
        self.set_mode(EmssMode::EmergencyStop);
    }

    /// The deliberate action that leaves an emergency stop. Returns the reason that was latched.
    pub fn release_emergency_stop(&mut self) -> Option<StopReason> {
        let r = self.safety.release();
        if r.is_some() {
            self.set_mode(EmssMode::Idle);
        }
        r
    }

    /// Events from commands given since the last tick (mode changes, emergency stops), drained.
    pub fn take_events(&mut self) -> Vec<ControllerEvent> {
        std::mem::take(&mut self.pending)
    }

    pub fn tick(&mut self, input: &ControlInput) -> ControlOutput {
        let mut events = std::mem::take(&mut self.pending);
        let desired = self.desired(input, &mut events);
        let mut safety_events = Vec::new();
        let task_handles_contacts = input.task_handles_contacts
            && input.task_speeds.is_some()
            && self.safety.latched().is_none();
        let (wheels, newly) = self.safety.apply(
            desired,
            &input.sensors,
            &self.settings.safety(),
            task_handles_contacts,
            &mut safety_events,
        );
        events.extend(safety_events.into_iter().map(ControllerEvent::Safety));
        if let Some(reason) = newly {
            self.on_latched(reason);
            events.append(&mut self.pending);
        }
        self.last_output = wheels;
        ControlOutput { wheels, events }
    }

    /// The mode's (or task's) wish, before safety.
    fn desired(&mut self, input: &ControlInput, events: &mut Vec<ControllerEvent>) -> WheelSpeeds {
        if self.safety.latched().is_some() {
            return WheelSpeeds::default();
        }
        match input.task_speeds {
            Some(w) => {
                // A task drives through WheelDrive; it replaces manual driving while it runs.
                self.block = None;
                self.joystick = (0.0, 0.0);
                self.wheel_drive = w;
                self.wheel_source = WheelSource::Task;
                self.set_mode(EmssMode::WheelDrive);
                events.append(&mut self.pending);
                return w;
            }
            None if self.mode == EmssMode::WheelDrive && self.wheel_source == WheelSource::Task => {
                self.wheel_drive = WheelSpeeds::default();
                self.set_mode(EmssMode::Idle);
                events.append(&mut self.pending);
            }
            None => {}
        }
        match self.mode {
            EmssMode::Idle | EmssMode::EmergencyStop => WheelSpeeds::default(),
            EmssMode::WheelDrive => self.wheel_drive,
            EmssMode::Joystick => fluid::joystick_wheel_speeds(
                self.joystick.0,
                self.joystick.1,
                &self.settings.fluid(),
            ),
            EmssMode::Move | EmssMode::Turn => {
                let profile = self.settings.block_profile();
                let Some(b) = self.block.as_mut() else {
                    self.set_mode(EmssMode::Idle);
                    events.append(&mut self.pending);
                    return WheelSpeeds::default();
                };
                match b.tick(&profile, input.dt_ms, input.distance_mm, input.angle_deg) {
                    BlockStep::Drive(w) => w,
                    BlockStep::Finished => {
                        events.push(ControllerEvent::BlockFinished {
                            kind: b.kind,
                            progress: b.progress,
                        });
                        self.block = None;
                        self.set_mode(EmssMode::Idle);
                        events.append(&mut self.pending);
                        WheelSpeeds::default()
                    }
                    BlockStep::TimedOut => {
                        events.push(ControllerEvent::BlockTimedOut {
                            kind: b.kind,
                            progress: b.progress,
                            target: b.target,
                        });
                        self.block = None;
                        self.set_mode(EmssMode::Idle);
                        events.append(&mut self.pending);
                        WheelSpeeds::default()
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests;
