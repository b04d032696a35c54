//! The report's Core (5.2, 5.3): owns and ticks every component. Bytes from the robot go in through
//! `on_serial_bytes`, time goes in through `tick(now_ms)`, command bytes come out of `tick`. No I/O
//! and no clock live here; the web worker (or a test, or `emss-sim`) drives it.
//!
//! Per tick, in this order (the report's two threads become one deterministic sequence):
//! 1. watchdog: no valid sensor frame, or no tick, for `controller.watchdog_ms` → latched stop;
//! 2. the task manager gets a `TaskContext` built from the tracked pose and the sensors, and may
//!    answer with wheel speeds;
//! 3. the controller turns its mode (or the task's speeds) into wheel speeds and applies safety
//!    last, so no task can bypass a bump, IR or user emergency stop (a task that handles contacts
//!    is held back from the obstacle in the same tick but not latched nor interrupted);
//! 4. Drive Direct goes out only when the speeds changed, or as a keep-alive.
//!
//! Odometry is integrated per sensor frame (each frame is one reading of packets 19/20), and the
//! tracker's moves paint the heat map's open-area trail.

use crate::config::{keys, Config, Value};
use crate::controller::block::SlowStart;
use crate::controller::safety::{SafetyEvent, SafetyInput};
use crate::controller::{
    ControlInput, Controller, ControllerError, ControllerEvent, ControllerKind, ControllerSettings,
    EmssMode, StopReason,
};
use crate::geometry::{forward, Pose};
use crate::ir_range;
use crate::kinematics::WheelSpeeds;
use crate::maps::grid::GridMap;
use crate::maps::heat::{HeatChannel, HeatError, HeatMap};
use emss_oi::{
    link_budget, Command, LinkBudget, OiMode, PacketId, SensorFrame, StreamEvent, StreamParser,
};
use crate::tasks::{TaskContext, TaskManager};
use crate::odometry_error::{CalibrationKind, OdometryCalibration};
use crate::tracker::{MovementTracker, TrackerKind};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use thiserror::Error;

/// The packets the core uses, streamed with opcode 148, in this order. 40 bytes per 15 ms frame
/// (46 % of the 57600-baud link; the test `stream_fits_the_link_budget` prints it).
pub const STREAM_PACKETS: [PacketId; 14] = [
    PacketId::BUMPS_WHEEL_DROPS, // 7: bumps (collision) and wheel drops
    PacketId::DISTANCE,          // 19: odometry for the tracker and block moves
    PacketId::ANGLE,             // 20
    PacketId::REQUESTED_LEFT_VELOCITY, // 42, 41: the wheel speeds a reading was taken at, which
    PacketId::REQUESTED_RIGHT_VELOCITY, // the tracker's table 7-1 calibration needs
    PacketId::CARGO_BAY_ANALOG,  // 33: the Sharp IR range finder
    PacketId::OI_MODE,           // 35: did the robot leave Safe mode by itself?
    PacketId::VOLTAGE,           // 22–26: battery panel
    PacketId::CURRENT,
    PacketId::BATTERY_CHARGE,
    PacketId::BATTERY_CAPACITY,
    PacketId::CHARGING_STATE, // 21, 34: charging (Safe mode drops to Passive on the charger)
    PacketId::CHARGING_SOURCES,
    PacketId::IR_BYTE, // 17: Home Base / remote codes for the sensors panel
];

/// Drive Direct is re-sent at least this often even if unchanged (cheap insurance against a lost
/// command byte; the Create itself has no command timeout).
pub const KEEP_ALIVE_MS: f64 = 1000.0;
/// The watchdog: no valid frame (or no tick) for this long stops the robot.
pub const DEFAULT_WATCHDOG_MS: i64 = 200;
const LOG_CAPACITY: usize = 2000;
/// Where the IR sensor sits behind the front edge is `ir_range::SENSOR_OFFSET_MM`; the front edge is
/// the body radius ahead of the centre.
const BAD_FRAME_LOG_FIRST: u64 = 10;

#[derive(Debug, Error)]
pub enum CoreError {
    #[error("core settings: {0}")]
    Settings(String),
    #[error(transparent)]
    Controller(#[from] ControllerError),
    #[error(transparent)]
    Heat(#[from] HeatError),
    #[error("task: {0}")]
    Task(String),
    #[error("time {0} ms is not a finite number")]
    Time(f64),
}

/// What the Core is created with (JSON from the page: `{ controller, tracker, fullMode, start_pose,
/// settings, heat_cell_mm, exactEncoders }`, every field optional).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CoreConfig {
    pub controller: ControllerKind,
    /// `None`: the `tracker.kind` setting.
    pub tracker: Option<TrackerKind>,
    /// Full OI mode instead of Safe: the robot's own cliff and wheel-drop protection is off.
    #[serde(alias = "fullMode")]
    pub full_mode: bool,
    /// `None`: the `robot.start_*` settings.
    #[serde(alias = "startPose")]
    pub start_pose: Option<Pose>,
    /// Overrides of `config::Config` keys, `{ "emss_controller.ir_cutoff_mm": 700, … }`.
    pub settings: Option<serde_json::Value>,
    #[serde(alias = "heatCellMm")]
    pub heat_cell_mm: f64,
    /// The robot is an emulator with noise off: its encoders are exact, so the `auto` odometry
    /// calibration applies none. A real Create (the default) gets table 7-1's.
    #[serde(alias = "exactEncoders")]
    pub exact_encoders: bool,
}

impl Default for CoreConfig {
    fn default() -> Self {
        CoreConfig {
            controller: ControllerKind::Emss,
            tracker: None,
            full_mode: false,
            start_pose: None,
            settings: None,
            heat_cell_mm: 10.0,
            exact_encoders: false,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LogLevel {
    Info,
    Warning,
    Error,
    Collision,
    /// Mode changes.
    Mode,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogEntry {
    pub seq: u64,
    /// The core's time (the `now_ms` of the tick; simulated time in emulation).
    pub time_ms: f64,
    /// The page's wall clock (ms since the epoch) last given with `set_wall_clock_ms`, if any.
    pub wall_ms: Option<f64>,
    pub level: LogLevel,
    pub source: String,
    pub message: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WatchdogView {
    pub tripped: bool,
    pub reason: Option<String>,
    pub timeout_ms: f64,
    /// Time since the last valid frame at the last tick; `None` before the first frame.
    pub frame_age_ms: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlockView {
    pub kind: String,
    pub target: f64,
    pub progress: f64,
    pub fraction: f64,
}

/// Everything the page shows, at display rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoreSnapshot {
    pub time_ms: f64,
    pub pose: Pose,
    /// Last commanded wheel speeds (after safety).
    pub wheels: WheelSpeeds,
    pub controller: ControllerKind,
    pub tracker: TrackerKind,
    pub mode: EmssMode,
    pub emergency_stop: bool,
    pub emergency_stop_reason: Option<String>,
    pub watchdog: WatchdogView,
    pub connected: bool,
    pub full_mode: bool,
    /// Every decoded field of the latest merged sensor frame (units in the names).
    pub sensors: serde_json::Value,
    /// IR range from the robot's front edge, mm (table 7-2); `None` = nothing in range.
    pub ir_range_mm: Option<f64>,
    pub frames: u64,
    pub bad_frames: u64,
    pub distance_total_mm: f64,
    pub block: Option<BlockView>,
    pub joystick: (f64, f64),
    pub task_running: bool,
    pub heat_version: u64,
    /// Version and known-cell count of the Core's robot map (`Core::exploration`).
    pub exploration_version: u64,
    pub exploration_known_cells: usize,
    /// Log entries since the previous snapshot.
    pub log: Vec<LogEntry>,
}

/// Sensor state accumulated between ticks: a bump that came and went between two ticks still
/// counts, and odometry adds up.
#[derive(Debug, Clone, Copy, Default)]
struct SinceTick {
    frames: u32,
    distance_mm: f64,
    angle_deg: f64,
    bump_left: bool,
    bump_right: bool,
    wheel_drop: bool,
}

#[derive(Debug, Clone, Copy)]
struct HeatSettings {
    spot_mm: f64,
    open_opacity: f64,
    collision_opacity: f64,
    object_opacity: f64,
    open_rgb: [u8; 3],
    collision_rgb: [u8; 3],
}

pub struct Core {
    config: Config,
    full_mode: bool,
    parser: StreamParser,
    tracker: MovementTracker,
    exact_encoders: bool,
    /// Packets 42 and 41 of the last frame (left, right), mm/s.
    requested_wheels_mm_s: (f64, f64),
    controller: Controller,
    heat: HeatMap,
    /// The robot's own map, fed every sensor frame whatever drives (issue 6 §1).
    exploration: RobotMap,
    grid: GridMap,
    tasks: TaskManager,
    sensors: SensorFrame,
    ir_range_mm: Option<f64>,
    since_tick: SinceTick,
    frames: u64,
    bad_frames: u64,
    connected: bool,
    now_ms: f64,
    last_tick_ms: Option<f64>,
    last_frame_ms: Option<f64>,
    watchdog_reason: Option<String>,
    last_sent: Option<(i32, i32)>,
    last_sent_ms: f64,
    robot_mode: Option<OiMode>,
    resend_mode: bool,
    last_trail: Option<(f64, f64)>,
    log: VecDeque<LogEntry>,
    log_seq: u64,
    snapshot_seq: u64,
    wall_ms: Option<f64>,
    heat_settings: HeatSettings,
}

impl Core {
    pub fn new(cfg: CoreConfig) -> Result<Core, CoreError> {
        let mut config = Config::new();
        // The issue asks for 200 ms; the schema's default may differ, an explicit setting wins.
        config
            .set(
                keys::CONTROLLER_WATCHDOG_MS,
                Value::Int(DEFAULT_WATCHDOG_MS),
            )
            .map_err(|e| CoreError::Settings(e.to_string()))?;
        if let Some(s) = &cfg.settings {
            config
                .import_json(&s.to_string())
                .map_err(|e| CoreError::Settings(e.to_string()))?;
        }
        let tracker_kind = match cfg.tracker {
            Some(k) => k,
            None => TrackerKind::parse(config.text(keys::TRACKER_KIND)).unwrap_or(TrackerKind::Arc),
        };
        let start = cfg.start_pose.unwrap_or(Pose {
            x_mm: config.f64(keys::ROBOT_START_X_MM),
            y_mm: config.f64(keys::ROBOT_START_Y_MM),
            heading_deg: config.f64(keys::ROBOT_START_HEADING_DEG),
        });
        if !(start.x_mm.is_finite() && start.y_mm.is_finite() && start.heading_deg.is_finite()) {
            return Err(CoreError::Settings(format!(
                "start pose {start:?} is not finite"
            )));
        }
        let controller = Controller::new(cfg.controller, controller_settings(&config))?;
        let heat = HeatMap::new(cfg.heat_cell_mm)?;
        let grid = GridMap::new(config.f64(keys::GENERAL_GRID_SIZE_MM))
            .map_err(|e| CoreError::Settings(e.to_string()))?;
        let heat_settings = heat_settings(&config);
        let exploration =
            RobotMap::from_config(&config).map_err(|e| CoreError::Settings(e.to_string()))?;
        let mut core = Core {
            full_mode: cfg.full_mode,
            parser: StreamParser::expecting(&STREAM_PACKETS),
            tracker: MovementTracker::new(tracker_kind, start),
            requested_wheels_mm_s: (0.0, 0.0),
            exact_encoders: cfg.exact_encoders,
            controller,
            heat,
            exploration,
            grid,
            tasks: TaskManager::new(),
            sensors: SensorFrame::default(),
            ir_range_mm: None,
            since_tick: SinceTick::default(),
            frames: 0,
            bad_frames: 0,
            connected: false,
            now_ms: 0.0,
            last_tick_ms: None,
            last_frame_ms: None,
            watchdog_reason: None,
            last_sent: None,
            last_sent_ms: 0.0,
            robot_mode: None,
            resend_mode: false,
            last_trail: None,
            log: VecDeque::new(),
            log_seq: 0,
            snapshot_seq: 0,
            wall_ms: None,
            heat_settings,
            config,
        };
        core.tracker.set_calibration(tracker_calibration(&core.config, core.exact_encoders));
        core.log(
            LogLevel::Info,
            "core",
            format!(
                "core ready: {:?} controller, {:?} tracker, odometry calibration {} ({})",
                cfg.controller,
                tracker_kind,
                if core.tracker.calibration().is_some() { "table 7-1" } else { "none" },
                core.config.text(keys::TRACKER_CALIBRATION)
            ),
        );
        Ok(core)
    }

    // ---- connection -------------------------------------------------------------------------

    /// Start, Safe (Full only if the core was created with `full_mode`), and a Stream (148) of
    /// `STREAM_PACKETS`. Marks the core connected; the watchdog arms with the first valid frame.
    pub fn startup_bytes(&mut self) -> Vec<u8> {
        self.connected = true;
        self.last_frame_ms = None;
        self.last_sent = None;
        self.parser = StreamParser::expecting(&STREAM_PACKETS);
        let mode = if self.full_mode {
            Command::Full
        } else {
            Command::Safe
        };
        if self.full_mode {
            self.log(
                LogLevel::Warning,
                "core",
                "Full mode requested: the robot's cliff and wheel-drop protection is off".into(),
            );
        }
        let mut out = Vec::new();
        for c in [
            Command::Start,
            mode,
            Command::Stream {
                packets: STREAM_PACKETS.to_vec(),
            },
        ] {
            // These fixed commands are always in range; an error would be a bug worth seeing.
            match c.encode() {
                Ok(b) => out.extend(b),
                Err(e) => self.log(
                    LogLevel::Error,
                    "oi",
                    format!("could not encode start-up command: {e}"),
                ),
            }
        }
        self.log(
            LogLevel::Info,
            "core",
            format!(
                "start-up sent: Start, {}, stream of {} packets",
                if self.full_mode { "Full" } else { "Safe" },
                STREAM_PACKETS.len()
            ),
        );
        out
    }

    /// Full mode (132), only on this explicit request; logs the warning.
    pub fn full_mode_bytes(&mut self) -> Vec<u8> {
        self.full_mode = true;
        self.log(
            LogLevel::Warning,
            "core",
            "Full mode: the robot's cliff and wheel-drop protection is off".into(),
        );
        Command::Full.encode().unwrap_or_default()
    }

    /// The link cost of the stream the core requests.
    pub fn link_budget() -> LinkBudget {
        link_budget(&STREAM_PACKETS)
    }

    /// Marks the link closed (the page disconnected): the watchdog stops watching.
    pub fn disconnected(&mut self) {
        if self.connected {
            self.connected = false;
            self.log(LogLevel::Warning, "core", "disconnected".into());
        }
    }

    /// Bytes from the robot (any chunking). Frames update the sensors and the tracker at once.
    pub fn on_serial_bytes(&mut self, bytes: &[u8]) {
        for ev in self.parser.push(bytes) {
            match ev {
                StreamEvent::Frame(f) => self.on_frame(&f.packets, f.sensors),
                StreamEvent::BadFrame { reason } => {
                    self.bad_frames += 1;
                    if self.bad_frames <= BAD_FRAME_LOG_FIRST || self.bad_frames.is_multiple_of(100)
                    {
                        self.log(
                            LogLevel::Warning,
                            "oi",
                            format!("bad sensor frame #{}: {reason}", self.bad_frames),
                        );
                    }
                }
            }
        }
    }

    fn on_frame(&mut self, packets: &[PacketId], s: SensorFrame) {
        self.frames += 1;
        self.since_tick.frames += 1;
        let has = |p: PacketId| packets.contains(&p);
        if has(PacketId::DISTANCE) || has(PacketId::ANGLE) {
            let d = if has(PacketId::DISTANCE) {
                f64::from(s.distance_mm)
            } else {
                0.0
            };
            let a = if has(PacketId::ANGLE) {
                f64::from(s.angle_deg)
            } else {
                0.0
            };
            let (left_mm_s, right_mm_s) = self.reading_wheel_speeds(packets, &s);
            let (d, a) = self.tracker.corrected(d, a, left_mm_s, right_mm_s);
            self.since_tick.distance_mm += d;
            self.since_tick.angle_deg += a;
            self.tracker.update(d, a);
            self.paint_trail();
        }
        if has(PacketId::BUMPS_WHEEL_DROPS) {
            self.since_tick.bump_left |= s.bump_left;
            self.since_tick.bump_right |= s.bump_right;
            self.since_tick.wheel_drop |=
                s.wheel_drop_left || s.wheel_drop_right || s.wheel_drop_caster;
        }
        if has(PacketId::CARGO_BAY_ANALOG) {
            // Table 7-2 gives the distance from the sensor; the controller's limits are from the front.
            self.ir_range_mm = ir_range::analog_to_mm(s.cargo_bay_analog)
                .map(|mm| mm - ir_range::SENSOR_OFFSET_MM);
        }
        if has(PacketId::OI_MODE) {
            self.on_robot_mode(s.oi_mode);
        }
        self.sensors = s;
    }

    /// The wheel speeds a reading was driven at. The distance and angle cover the time since the last
    /// frame, the requested velocities are the robot's now: across a speed change the larger of the two
    /// is the one the wheels mostly ran at (a start or a stop mid-interval moved only at the fast one).
    fn reading_wheel_speeds(&mut self, packets: &[PacketId], s: &SensorFrame) -> (f64, f64) {
        let prev = self.requested_wheels_mm_s;
        let cur = (
            if packets.contains(&PacketId::REQUESTED_LEFT_VELOCITY) { f64::from(s.requested_left_velocity_mm_s) } else { prev.0 },
            if packets.contains(&PacketId::REQUESTED_RIGHT_VELOCITY) { f64::from(s.requested_right_velocity_mm_s) } else { prev.1 },
        );
        self.requested_wheels_mm_s = cur;
        let larger = |a: f64, b: f64| if a.abs() >= b.abs() { a } else { b };
        (larger(prev.0, cur.0), larger(prev.1, cur.1))
    }

    fn on_robot_mode(&mut self, mode: OiMode) {
        let before = self.robot_mode.replace(mode);
        if before == Some(mode) {
            return;
        }
        self.log(LogLevel::Mode, "robot", format!("robot OI mode {:?}", mode));
        let was_driving = matches!(before, Some(OiMode::Safe | OiMode::Full));
        if was_driving && matches!(mode, OiMode::Passive | OiMode::Off) {
            self.controller
                .emergency_stop(StopReason::RobotLeftControl {
                    oi_mode: mode.code(),
                });
        }
    }

    /// Open-area heat along the tracked path: a spot whenever the robot moved a quarter spot.
    fn paint_trail(&mut self) {
        let moves = self.tracker.take_moves();
        let h = self.heat_settings;
        let spacing = (h.spot_mm / 4.0).max(1.0);
        for m in moves {
            let (lx, ly) = *self.last_trail.get_or_insert((m.from.x_mm, m.from.y_mm));
            let (dx, dy) = (m.to.x_mm - lx, m.to.y_mm - ly);
            let dist = (dx * dx + dy * dy).sqrt();
            if dist < spacing {
                continue;
            }
            // At most 64 spots per move so a wild reading cannot stall a tick.
            let n = ((dist / spacing).floor() as usize).min(64);
            for k in 1..=n {
                let t = k as f64 / n as f64;
                let _ = self.heat.register_heat(
                    HeatChannel::OpenArea,
                    lx + dx * t,
                    ly + dy * t,
                    h.open_opacity,
                    h.spot_mm,
                );
            }
            self.last_trail = Some((m.to.x_mm, m.to.y_mm));
        }
    }

    // ---- time -------------------------------------------------------------------------------

    /// Advances the core to `now_ms` (any monotonic clock in ms) and returns the command bytes to
    /// write now (often none).
    pub fn tick(&mut self, now_ms: f64) -> Vec<u8> {
        if !now_ms.is_finite() {
            self.log(
                LogLevel::Error,
                "core",
                format!("tick time {now_ms} ms is not finite; robot stopped"),
            );
            self.controller.emergency_stop(StopReason::Watchdog {
                detail: format!("invalid tick time {now_ms}"),
            });
            return self.drive_bytes(WheelSpeeds::default(), true);
        }
        let dt_ms = match self.last_tick_ms {
            Some(t) if now_ms >= t => now_ms - t,
            _ => 0.0,
        };
        self.now_ms = now_ms;
        let since = std::mem::take(&mut self.since_tick);
        if since.frames > 0 {
            self.last_frame_ms = Some(now_ms);
        }
        self.check_watchdog(now_ms, dt_ms);
        self.last_tick_ms = Some(now_ms);

        let sensors = SafetyInput {
            bump_left: since.bump_left || (since.frames == 0 && self.sensors.bump_left),
            bump_right: since.bump_right || (since.frames == 0 && self.sensors.bump_right),
            wheel_drop: since.wheel_drop,
            ir_range_mm: self.ir_range_mm,
        };
        let task_speeds = self.tick_tasks(now_ms, dt_ms, &sensors);
        // Asked after the task's tick: a task that just ended no longer shields its contacts.
        let task_handles_contacts = task_speeds.is_some() && self.tasks.running_handles_contacts();
        let out = self.controller.tick(&ControlInput {
            dt_ms,
            distance_mm: since.distance_mm,
            angle_deg: since.angle_deg,
            sensors,
            task_speeds,
            task_handles_contacts,
        });
        for e in out.events {
            self.on_controller_event(e);
        }
        // No drive command before the robot has answered: nothing is known about its surroundings.
        let wheels = if self.last_frame_ms.is_some() {
            out.wheels
        } else {
            WheelSpeeds::default()
        };
        let mut bytes = Vec::new();
        if std::mem::take(&mut self.resend_mode) {
            bytes.extend(
                if self.full_mode {
                    Command::Full
                } else {
                    Command::Safe
                }
                .encode()
                .unwrap_or_default(),
            );
        }
        if self.connected {
            let force = now_ms - self.last_sent_ms >= KEEP_ALIVE_MS;
            bytes.extend(self.drive_bytes(wheels, force));
        }
        bytes
    }

    fn check_watchdog(&mut self, now_ms: f64, dt_ms: f64) {
        if !self.connected || self.watchdog_reason.is_some() {
            return;
        }
        let timeout = self.config.f64(keys::CONTROLLER_WATCHDOG_MS);
        let reason = if let Some(t) = self.last_frame_ms.filter(|t| now_ms - t > timeout) {
            Some(format!(
                "no valid sensor frame for {:.0} ms (limit {timeout:.0} ms)",
                now_ms - t
            ))
        } else if self.last_tick_ms.is_some() && self.last_frame_ms.is_some() && dt_ms > timeout {
            Some(format!(
                "the core was not ticked for {dt_ms:.0} ms (limit {timeout:.0} ms)"
            ))
        } else {
            None
        };
        if let Some(detail) = reason {
            self.watchdog_reason = Some(detail.clone());
            self.log(
                LogLevel::Error,
                "watchdog",
                format!("{detail}: robot stopped; release the emergency stop to drive again"),
            );
            self.controller
                .emergency_stop(StopReason::Watchdog { detail });
        }
    }

    fn tick_tasks(&mut self, now_ms: f64, dt_ms: f64, s: &SafetyInput) -> Option<WheelSpeeds> {
        let joystick = self.controller.joystick();
        // Built through `new` so fields the tasks helper adds later keep their defaults here.
        let mut ctx = TaskContext::new(&self.config);
        ctx.now_ms = now_ms;
        ctx.dt_ms = dt_ms;
        ctx.pose = self.tracker.pose();
        ctx.bump_left = s.bump_left;
        ctx.bump_right = s.bump_right;
        ctx.ir_range_mm = s.ir_range_mm;
        ctx.wheel_drop = s.wheel_drop;
        ctx.emergency_stop = self.controller.emergency_stop_reason().is_some();
        ctx.joystick = (self.controller.mode() == EmssMode::Joystick).then_some(joystick);
        // Only a tick that brought sensor frames carries new evidence for the robot's map.
        let map_error = if self.last_frame_ms == Some(now_ms) {
            self.exploration.update(&ctx)
        } else {
            None
        };
        let speeds = self.tasks.tick(&ctx);
        if let Some(e) = map_error {
            self.log(
                LogLevel::Error,
                "exploration",
                format!("robot map not updated: {e}"),
            );
        }
        for line in self.tasks.take_log() {
            self.log(LogLevel::Info, "tasks", line);
        }
        // The manager answers a one-off zero when a task ends; the controller already stops a
        // task's WheelDrive when the speeds stop coming, and must not override a user who took over.
        self.tasks.running().and(speeds)
    }

    /// A collision-area heat spot `reach_mm` from the robot's centre, `angle_deg` off its heading.
    fn collision_heat(&mut self, pose: Pose, angle_deg: f64, reach_mm: f64, opacity: f64) {
        let at = forward(pose.heading_deg + angle_deg) * reach_mm;
        let spot_mm = self.heat_settings.spot_mm;
        let _ = self.heat.register_heat(HeatChannel::CollisionArea, pose.x_mm + at.x, pose.y_mm + at.y, opacity, spot_mm);
    }

    fn on_controller_event(&mut self, e: ControllerEvent) {
        let pose = self.tracker.pose();
        let h = self.heat_settings;
        match e {
            ControllerEvent::Safety(SafetyEvent::Collision { left, right }) => {
                // Heat where the bumper touched: ahead, turned towards the side that was hit.
                let side_deg = match (left, right) {
                    (true, false) => 30.0,
                    (false, true) => -30.0,
                    _ => 0.0,
                };
                let reach = self.config.f64(keys::ROBOT_BUMPER_OFFSET_MM);
                self.collision_heat(pose, side_deg, reach, h.collision_opacity);
                let side = if left && right {
                    "front"
                } else if left {
                    "left"
                } else {
                    "right"
                };
                self.log(
                    LogLevel::Collision,
                    "controller",
                    format!(
                        "collision ({side} bumper) at ({:.0}, {:.0}) mm",
                        pose.x_mm, pose.y_mm
                    ),
                );
            }
            ControllerEvent::Safety(SafetyEvent::ObjectDetected { range_mm }) => {
                let reach = self.config.f64(keys::ROBOT_RADIUS_MM) + range_mm;
                self.collision_heat(pose, 0.0, reach, h.object_opacity);
            }
            ControllerEvent::Safety(
                e @ (SafetyEvent::BumpLeftToTask { .. } | SafetyEvent::IrBufferLeftToTask { .. }),
            ) => {
                let reason = match e {
                    SafetyEvent::BumpLeftToTask { left, right } => {
                        StopReason::Collision { left, right }
                    }
                    SafetyEvent::IrBufferLeftToTask { range_mm } => {
                        StopReason::IrObstacle { range_mm }
                    }
                    _ => return,
                };
                let task = match self.tasks.running_name() {
                    Some((id, name)) => format!("{id} ({name})"),
                    None => "?".into(),
                };
                self.log(
                    LogLevel::Collision,
                    "controller",
                    format!("{reason}: motors held back, not latched; task {task} handles contacts and steers away"),
                );
            }
            ControllerEvent::Safety(SafetyEvent::InvalidCommand) => {
                self.log(
                    LogLevel::Error,
                    "controller",
                    "a non-finite wheel speed was commanded and replaced by a stop".into(),
                );
            }
            ControllerEvent::EmergencyStop { reason } => {
                self.log(
                    LogLevel::Warning,
                    "controller",
                    format!("EMERGENCY STOP: {reason}"),
                );
            }
            ControllerEvent::ModeChanged { from, to } => {
                self.log(
                    LogLevel::Mode,
                    "controller",
                    format!("mode {from:?} → {to:?}"),
                );
            }
            ControllerEvent::BlockFinished { kind, progress } => {
                self.log(
                    LogLevel::Info,
                    "controller",
                    format!("block {kind:?} done: {progress:.1}"),
                );
            }
            ControllerEvent::BlockTimedOut {
                kind,
                progress,
                target,
            } => {
                self.log(LogLevel::Warning, "controller", format!("block {kind:?} stopped: reached {progress:.1} of {target:.1} in three times the expected time"));
            }
        }
    }

    /// Drive Direct bytes if the rounded speeds changed since the last send (or `force`).
    fn drive_bytes(&mut self, w: WheelSpeeds, force: bool) -> Vec<u8> {
        let l = w.left_mm_s.round().clamp(-500.0, 500.0) as i32;
        let r = w.right_mm_s.round().clamp(-500.0, 500.0) as i32;
        if !force && self.last_sent == Some((l, r)) {
            return Vec::new();
        }
        match Command::drive_direct(l, r).encode() {
            Ok(b) => {
                self.last_sent = Some((l, r));
                self.last_sent_ms = self.now_ms;
                b
            }
            Err(e) => {
                self.log(
                    LogLevel::Error,
                    "oi",
                    format!("drive command not sent: {e}"),
                );
                Vec::new()
            }
        }
    }

    // ---- commands from the user ------------------------------------------------------------

    /// Joystick, x right / y forward, each −1..=1. A deflected joystick takes over from a running
    /// task (the task is interrupted), so the user never fights a task for the wheels.
    pub fn set_joystick(&mut self, x_right: f64, y_forward: f64) -> Result<(), CoreError> {
        self.controller.set_joystick(x_right, y_forward)?;
        if (x_right != 0.0 || y_forward != 0.0) && self.controller.emergency_stop_reason().is_none()
        {
            self.take_over_from_task("the joystick");
        }
        Ok(())
    }

    fn take_over_from_task(&mut self, by: &str) {
        if self.tasks.running().is_some() {
            self.tasks
                .interrupt(&format!("the user took over with {by}"));
            for line in self.tasks.take_log() {
                self.log(LogLevel::Info, "tasks", line);
            }
        }
    }

    /// Latches the emergency stop and returns the stop bytes to write at once (the next tick sends
    /// them too if the caller ignores these).
    pub fn emergency_stop(&mut self) -> Vec<u8> {
        self.controller.emergency_stop(StopReason::User);
        self.tasks.interrupt("emergency stop");
        for e in self.controller.take_events() {
            self.on_controller_event(e);
        }
        if self.connected {
            self.drive_bytes(WheelSpeeds::default(), true)
        } else {
            Vec::new()
        }
    }

    /// The deliberate user action that leaves an emergency stop (user, collision, IR, watchdog).
    /// If the robot dropped to Passive meanwhile, the next tick re-sends Safe (or Full).
    pub fn release_emergency_stop(&mut self) {
        if let Some(reason) = self.controller.release_emergency_stop() {
            self.watchdog_reason = None;
            if matches!(self.robot_mode, Some(OiMode::Passive)) && self.connected {
                self.resend_mode = true;
            }
            self.log(
                LogLevel::Info,
                "controller",
                format!("emergency stop released (was: {reason})"),
            );
            for e in self.controller.take_events() {
                self.on_controller_event(e);
            }
        }
    }

    pub fn block_move(&mut self, distance_mm: f64, speed_mm_s: f64) -> Result<(), CoreError> {
        self.controller.block_move(distance_mm, speed_mm_s)?;
        self.take_over_from_task("a block move");
        Ok(())
    }

    pub fn block_turn(&mut self, angle_deg: f64, speed_deg_s: f64) -> Result<(), CoreError> {
        self.controller.block_turn(angle_deg, speed_deg_s)?;
        self.take_over_from_task("a block turn");
        Ok(())
    }

    pub fn set_wheel_speeds(&mut self, w: WheelSpeeds) -> Result<(), CoreError> {
        self.controller.set_wheel_speeds(w)?;
        self.take_over_from_task("wheel drive");
        Ok(())
    }

    pub fn stop(&mut self) {
        self.controller.stop();
    }

    pub fn set_controller(&mut self, kind: ControllerKind) {
        if kind != self.controller.kind() {
            self.controller.set_kind(kind);
            self.log(LogLevel::Mode, "core", format!("controller → {kind:?}"));
        }
    }

    pub fn set_tracker(&mut self, kind: TrackerKind) {
        if kind != self.tracker.kind() {
            self.tracker.set_kind(kind);
            self.log(LogLevel::Mode, "core", format!("tracker → {kind:?}"));
        }
    }

    pub fn reset_pose(&mut self, pose: Pose) {
        self.tracker.reset(pose);
        self.last_trail = None;
    }

    /// Page wall-clock time (ms since the epoch) to stamp log entries with, besides the core time.
    pub fn set_wall_clock_ms(&mut self, wall_ms: f64) {
        self.wall_ms = wall_ms.is_finite().then_some(wall_ms);
    }

    // ---- settings ----------------------------------------------------------------------------

    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Imports `{ key: value }` settings (all-or-nothing) and re-derives the components' tuning.
    pub fn import_settings_json(&mut self, json: &str) -> Result<usize, CoreError> {
        let mut next = self.config.clone();
        let n = next
            .import_json(json)
            .map_err(|e| CoreError::Settings(e.to_string()))?;
        self.controller.set_settings(controller_settings(&next))?;
        self.grid = GridMap::new(next.f64(keys::GENERAL_GRID_SIZE_MM))
            .map_err(|e| CoreError::Settings(e.to_string()))?;
        self.heat_settings = heat_settings(&next);
        let geometry = |c: &Config| {
            (
                c.f64(keys::SPLINE_DISCOVERY_GRID_SIZE_MM),
                c.f64(keys::ROBOT_RADIUS_MM),
            )
        };
        if geometry(&next) != geometry(&self.config) {
            // A new cell size cannot reinterpret the old cells; the map starts over.
            self.exploration =
                RobotMap::from_config(&next).map_err(|e| CoreError::Settings(e.to_string()))?;
        }
        self.tracker.set_calibration(tracker_calibration(&next, self.exact_encoders));
        self.config = next;
        Ok(n)
    }

    // ---- maps --------------------------------------------------------------------------------

    pub fn register_heat(
        &mut self,
        channel: HeatChannel,
        x_mm: f64,
        y_mm: f64,
        opacity: f64,
        size_mm: f64,
    ) -> Result<(), CoreError> {
        Ok(self
            .heat
            .register_heat(channel, x_mm, y_mm, opacity, size_mm)?)
    }

    pub fn channel_value(&self, channel: HeatChannel, x_mm: f64, y_mm: f64) -> f64 {
        self.heat.channel_value(channel, x_mm, y_mm)
    }

    pub fn heat(&self) -> &HeatMap {
        &self.heat
    }

    /// The Core's robot map (odometry frame = the tracker's, like the heat map).
    pub fn exploration(&self) -> &RobotMap {
        &self.exploration
    }

    pub fn heat_colors(&self) -> ([u8; 3], [u8; 3]) {
        (
            self.heat_settings.open_rgb,
            self.heat_settings.collision_rgb,
        )
    }

    pub fn grid(&self) -> &GridMap {
        &self.grid
    }

    // ---- components --------------------------------------------------------------------------

    /// The task-manager slot: queue, start and stop tasks here; the Core ticks it.
    pub fn tasks_mut(&mut self) -> &mut TaskManager {
        &mut self.tasks
    }

    /// Builds a task by its registry name with `(param, value)` pairs (and extra navigation
    /// points) under the current settings, and queues it; returns its id.
    pub fn add_task(
        &mut self,
        name: &str,
        params: &[(String, String)],
        nav: &[nalgebra::Vector2<f64>],
    ) -> Result<crate::tasks::TaskId, CoreError> {
        let task = crate::registry::build(name, params, nav, &self.config)
            .map_err(|e| CoreError::Task(e.to_string()))?;
        let id = self.tasks.push(task);
        self.log(
            LogLevel::Info,
            "tasks",
            format!("task {id} ({name}) queued"),
        );
        Ok(id)
    }

    pub fn tasks(&self) -> &TaskManager {
        &self.tasks
    }

    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    pub fn tracker(&self) -> &MovementTracker {
        &self.tracker
    }

    pub fn pose(&self) -> Pose {
        self.tracker.pose()
    }

    pub fn sensors(&self) -> &SensorFrame {
        &self.sensors
    }

    pub fn ir_range_mm(&self) -> Option<f64> {
        self.ir_range_mm
    }

    // ---- log and snapshot --------------------------------------------------------------------

    fn log(&mut self, level: LogLevel, source: &str, message: String) {
        self.log_seq += 1;
        if self.log.len() >= LOG_CAPACITY {
            self.log.pop_front();
        }
        self.log.push_back(LogEntry {
            seq: self.log_seq,
            time_ms: self.now_ms,
            wall_ms: self.wall_ms,
            level,
            source: source.to_string(),
            message,
        });
    }

    /// Log entries with `seq > after_seq` still held (the last `LOG_CAPACITY`).
    pub fn log_since(&self, after_seq: u64) -> Vec<LogEntry> {
        self.log
            .iter()
            .filter(|e| e.seq > after_seq)
            .cloned()
            .collect()
    }

    /// The page's view of the core; `log` holds the entries since the previous snapshot.
    pub fn snapshot(&mut self) -> CoreSnapshot {
        let log = self.log_since(self.snapshot_seq);
        self.snapshot_seq = self.log_seq;
        let reason = self
            .controller
            .emergency_stop_reason()
            .map(|r| r.to_string());
        CoreSnapshot {
            time_ms: self.now_ms,
            pose: self.tracker.pose(),
            wheels: self.controller.last_output(),
            controller: self.controller.kind(),
            tracker: self.tracker.kind(),
            mode: self.controller.mode(),
            emergency_stop: reason.is_some(),
            emergency_stop_reason: reason,
            watchdog: WatchdogView {
                tripped: self.watchdog_reason.is_some(),
                reason: self.watchdog_reason.clone(),
                timeout_ms: self.config.f64(keys::CONTROLLER_WATCHDOG_MS),
                frame_age_ms: self.last_frame_ms.map(|t| self.now_ms - t),
            },
            connected: self.connected,
            full_mode: self.full_mode,
            sensors: serde_json::to_value(&self.sensors).unwrap_or(serde_json::Value::Null),
            ir_range_mm: self.ir_range_mm,
            frames: self.frames,
            bad_frames: self.bad_frames,
            distance_total_mm: self.tracker.total_distance_mm(),
            block: self.controller.block().map(|b| BlockView {
                kind: format!("{:?}", b.kind).to_lowercase(),
                target: b.target,
                progress: b.progress,
                fraction: b.fraction(),
            }),
            joystick: self.controller.joystick(),
            task_running: self.tasks.running().is_some(),
            heat_version: self.heat.version(),
            exploration_version: self.exploration.map().version(),
            exploration_known_cells: self.exploration.known_cells(),
            log,
        }
    }
}

/// The controller's tuning from the typed configuration (report 5.3.10.1–4 and robot settings).
fn tracker_calibration(c: &Config, exact_encoders: bool) -> Option<OdometryCalibration> {
    match CalibrationKind::parse(c.text(keys::TRACKER_CALIBRATION)) {
        Some(CalibrationKind::Auto) if exact_encoders => None,
        Some(CalibrationKind::Table7_1 | CalibrationKind::Auto) => Some(OdometryCalibration::table_7_1(
            2.0 * c.f64(keys::ROBOT_WHEEL_OFFSET_MM),
        )),
        _ => None,
    }
}

fn controller_settings(c: &Config) -> ControllerSettings {
    let d = ControllerSettings::default();
    ControllerSettings {
        wheel_offset_mm: c.f64(keys::ROBOT_WHEEL_OFFSET_MM),
        max_wheel_mm_s: c.f64(keys::ROBOT_MAX_WHEEL_SPEED_MM_S),
        slow_start: match c.text(keys::BLOCK_SLOW_START) {
            "linear" => SlowStart::Linear,
            "square" => SlowStart::Square,
            _ => SlowStart::Off,
        },
        movement_accuracy: d
            .movement_accuracy
            .min(c.f64(keys::EMSS_MOVEMENT_ACCURACY_MM)),
        fluid_speed_mm_s: c
            .f64(keys::FLUID_SPEED_MM_S)
            .min(c.f64(keys::ROBOT_MAX_WHEEL_SPEED_MM_S)),
        emergency_stop_enabled: c.bool(keys::EMSS_EMERGENCY_STOP_ENABLED),
        ir_cutoff_mm: c.f64(keys::EMSS_IR_CUTOFF_MM),
        ir_emergency_buffer_mm: c.f64(keys::EMSS_IR_EMERGENCY_STOP_BUFFER_MM),
        ..d
    }
}

fn heat_settings(c: &Config) -> HeatSettings {
    HeatSettings {
        spot_mm: c.f64(keys::HEAT_SPOT_SIZE_MM),
        open_opacity: c.f64(keys::HEAT_OPACITY_OPEN_AREA) / 100.0,
        collision_opacity: c.f64(keys::HEAT_OPACITY_COLLISION) / 100.0,
        object_opacity: c.f64(keys::HEAT_OPACITY_OBJECT) / 100.0,
        open_rgb: parse_rgb(c.text(keys::HEAT_OPEN_AREA_COLOR)).unwrap_or([0, 192, 0]),
        collision_rgb: parse_rgb(c.text(keys::HEAT_COLLISION_AREA_COLOR)).unwrap_or([224, 0, 0]),
    }
}

/// "#rrggbb" → [r, g, b].
fn parse_rgb(s: &str) -> Option<[u8; 3]> {
    let h = s.strip_prefix('#')?;
    if h.len() != 6 || !h.is_ascii() {
        return None;
    }
    let byte = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
    Some([byte(0)?, byte(2)?, byte(4)?])
}

mod exploration;
pub use exploration::{cell_rgba, tile_rgba as exploration_tile_rgba, RobotMap};

#[cfg(test)]
mod tests;

