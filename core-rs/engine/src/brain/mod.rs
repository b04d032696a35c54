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

use crate::config::{keys, Applies, Config};
use crate::controller::safety::{SafetyEvent, SafetyInput};
use crate::controller::{
    ControlInput, Controller, ControllerError, ControllerEvent, ControllerKind, ControllerSettings, EmssMode, StopReason,
};
use crate::geometry::Pose;
use crate::ir_range;
use crate::localisation::{Bumps, LocalisationKind, LocalisationStatus, PositionUncertainty, WallLocaliser};
use crate::kinematics::WheelSpeeds;
use crate::maps::blob::{self, MapBlobError};
use crate::maps::grid::GridMap;
use crate::maps::heat::{HeatChannel, HeatError, HeatMap};
use crate::power::{BatteryView, PowerMonitor};
use crate::tasks::{Interruption, TaskContext, TaskManager, TaskRequest};
use crate::tracker::{calibration_from_config, MovementTracker, TrackerKind};
use emss_oi::{Command, LinkBudget, Model, OiMode, PacketId, SensorFrame};
use serde::{Deserialize, Serialize};
use thiserror::Error;

mod exploration;
mod heat_painter;
mod intake;
mod log;
mod model_defaults;
mod session;
mod snapshot;
mod watchdog;

pub use exploration::{cell_rgba, tile_rgba as exploration_tile_rgba, RobotMap};
pub use heat_painter::HeatSettings;
pub use log::{LogEntry, LogLevel, LOG_CAPACITY};
pub use session::{stream_packets, CREATE2_STREAM_PACKETS, KEEP_ALIVE_MS, STREAM_PACKETS};
pub use snapshot::{BlockView, CoreSnapshot};
pub use watchdog::WatchdogView;


use heat_painter::HeatPainter;
use intake::Intake;
use log::LogRing;
use session::OiSession;
use watchdog::Watchdog;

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
    #[error("maps not imported: {0}")]
    Maps(#[from] MapBlobError),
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
    /// Which robot: `create` (default) or `create2`. Decides the baud the page opens, the commands
    /// that may be sent, the stream, the odometry source and the obstacle and dock sensors.
    pub model: Model,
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
            model: Model::Create,
        }
    }
}

/// How often safety acted since the Core started, by kind (for tests and figures).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SafetyTally {
    /// Bumper presses seen as collisions (latched or held back).
    pub collisions: u64,
    /// Bumps or IR-buffer stops left to a task that handles contacts (motors held back, not latched).
    pub left_to_task: u64,
}

/// Manual driving is a dead-man's control: a joystick deflection that is not repeated within this
/// long is dropped (the page re-sends while a control is held). A hidden tab, a stalled page or a
/// lost message then ends in a stop, not in a robot obeying its last command.
pub const MANUAL_DEADMAN_MS: f64 = 300.0;


pub struct Core {
    config: Config,
    tally: SafetyTally,
    /// When the joystick was last deflected (Core time), while it is.
    joystick_at_ms: Option<f64>,
    /// Which single packets (by id) have arrived in a frame: the snapshot shows only their fields.
    received: [bool; 59],
    session: OiSession,
    watchdog: Watchdog,
    intake: Intake,
    tracker: MovementTracker,
    exact_encoders: bool,
    controller: Controller,
    heat: HeatMap,
    painter: HeatPainter,
    /// The robot's own map, fed every sensor frame whatever drives (issue 6 §1).
    exploration: RobotMap,
    grid: GridMap,
    tasks: TaskManager,
    sensors: SensorFrame,
    ir_range_mm: Option<f64>,
    /// The heading prior from walls (`tracker.localisation`), `None` when odometry alone is trusted.
    localiser: Option<WallLocaliser>,
    /// The last frame's wall bit (packet 8; off when the frame had none), and whether it is believed.
    wall_guard: crate::wall_sensor::StuckGuard,
    /// The Create 2's light bumper gaps (packet order), once streamed.
    light_bumper_mm: Option<[Option<f64>; 6]>,
    model: Model,
    now_ms: f64,
    log: LogRing,
    snapshot_seq: u64,
    power: PowerMonitor,
    /// The Home Base learnt by starting on its contacts (used when `home_base.pose` is not set).
    learned_base: Option<Pose>,
    /// Whether the first frames have been looked at for "started on the contacts".
    base_checked: bool,
    /// The power LED last commanded (colour, intensity); `None` forces the next to go out.
    led_sent: Option<(u8, u8)>,
}

/// Whether the tracker should allow for the angle packet's unread fraction: asked for, and a robot
/// whose odometry is the whole-degree angle packet (not encoder counts).
fn integer_angle(c: &Config, model: Model) -> bool {
    c.bool(keys::TRACKER_UNREAD_TURN) && model.spec().encoders.is_none()
}

fn localiser_from_config(c: &Config) -> Option<WallLocaliser> {
    let kind = LocalisationKind::parse(c.choice(keys::TRACKER_LOCALISATION))?;
    WallLocaliser::for_kind(kind, c.f64(keys::ROBOT_RADIUS_MM))
}

impl Core {
    pub fn new(cfg: CoreConfig) -> Result<Core, CoreError> {
        let settings_error = |e: &dyn std::fmt::Display| CoreError::Settings(e.to_string());
        let mut config = Config::new();
        let spec = cfg.model.spec();
        // The model's own defaults (wheel offset, the short-range sensor's limits); the user's settings win.
        for (key, value) in model_defaults::defaults(cfg.model) {
            config.set(key, value).map_err(|e| settings_error(&e))?;
        }
        // Table 7-1 is the original Create's encoders; `auto` applies it to no other model.
        let exact_encoders = cfg.exact_encoders || !spec.odometry_table_7_1;
        if let Some(s) = &cfg.settings {
            config.import_json(&s.to_string()).map_err(|e| settings_error(&e))?;
        }
        let tracker_kind = match cfg.tracker {
            Some(k) => k,
            None => TrackerKind::parse(config.choice(keys::TRACKER_KIND)).unwrap_or(TrackerKind::Arc),
        };
        let start = cfg.start_pose.unwrap_or(Pose {
            x_mm: config.f64(keys::ROBOT_START_X_MM),
            y_mm: config.f64(keys::ROBOT_START_Y_MM),
            heading_deg: config.f64(keys::ROBOT_START_HEADING_DEG),
        });
        if !(start.x_mm.is_finite() && start.y_mm.is_finite() && start.heading_deg.is_finite()) {
            return Err(CoreError::Settings(format!("start pose {start:?} is not finite")));
        }
        let mut tracker = MovementTracker::new(tracker_kind, start);
        tracker.set_calibration(calibration_from_config(&config, exact_encoders));
        tracker.set_integer_angle(integer_angle(&config, cfg.model));
        let mut core = Core {
            session: OiSession::new(cfg.full_mode, cfg.model),
            watchdog: Watchdog::default(),
            intake: Intake::for_model(cfg.model),
            tracker,
            exact_encoders,
            controller: Controller::new(cfg.controller, ControllerSettings::from_config(&config))?,
            heat: HeatMap::new(cfg.heat_cell_mm)?,
            painter: HeatPainter::new(HeatSettings::from_config(&config)),
            exploration: RobotMap::from_config(&config).map_err(|e| settings_error(&e))?,
            grid: GridMap::new(config.f64(keys::GENERAL_GRID_SIZE_MM)).map_err(|e| settings_error(&e))?,
            tasks: TaskManager::new(),
            sensors: SensorFrame::default(),
            ir_range_mm: None,
            localiser: localiser_from_config(&config),
            wall_guard: Default::default(),
            light_bumper_mm: None,
            model: cfg.model,
            now_ms: 0.0,
            log: LogRing::default(),
            snapshot_seq: 0,
            power: PowerMonitor::new(),
            learned_base: None,
            base_checked: false,
            led_sent: None,
            tally: SafetyTally::default(),
            joystick_at_ms: None,
            received: [false; 59],
            config,
        };
        let message = format!(
            "core ready for the {}: {:?} controller, {:?} tracker, odometry calibration {} ({})",
            cfg.model,
            cfg.controller,
            tracker_kind,
            if core.tracker.calibration().is_some() { "table 7-1" } else { "none" },
            core.config.choice(keys::TRACKER_CALIBRATION)
        );
        core.log(LogLevel::Info, "core", message);
        Ok(core)
    }

    // ---- connection -------------------------------------------------------------------------

    /// Start, Safe (Full only if the core was created with `full_mode`), and a Stream (148) of
    /// `STREAM_PACKETS`. Marks the core connected; the watchdog arms with the first valid frame.
    pub fn startup_bytes(&mut self) -> Vec<u8> {
        self.watchdog.reconnected();
        self.intake.reconnected();
        self.session.startup_bytes(&mut self.log)
    }

    /// Full mode (132), only on this explicit request; logs the warning.
    pub fn full_mode_bytes(&mut self) -> Vec<u8> {
        self.session.full_mode_bytes(&mut self.log)
    }

    /// The link cost of the stream the core requests from the original Create.
    pub fn link_budget() -> LinkBudget {
        OiSession::link_budget(Model::Create)
    }

    /// The link cost of the stream the core requests from `model`, at its baud.
    pub fn link_budget_for(model: Model) -> LinkBudget {
        OiSession::link_budget(model)
    }

    /// The robot this Core speaks to.
    pub fn model(&self) -> Model {
        self.model
    }

    /// Marks the link closed (the page disconnected): the watchdog stops watching.
    pub fn disconnected(&mut self) {
        self.session.disconnected(&mut self.log);
    }

    /// Bytes from the robot (any chunking). Frames update the sensors and the tracker at once.
    pub fn on_serial_bytes(&mut self, bytes: &[u8]) {
        for f in self.session.receive(bytes, &mut self.log) {
            self.on_frame(&f.packets, f.sensors);
        }
    }

    fn on_frame(&mut self, packets: &[PacketId], s: SensorFrame) {
        for p in packets {
            if let Some(seen) = self.received.get_mut(usize::from(u8::from(*p))) {
                *seen = true;
            }
        }
        let mut moved_mm = None;
        let mut turned_deg = 0.0;
        if let Some(r) = self.intake.frame(packets, &s) {
            let (d, a) = self.tracker.corrected(r.distance_mm, r.angle_deg, r.left_mm_s, r.right_mm_s);
            turned_deg = a;
            self.intake.add_motion(d, a);
            self.tracker.update(d, a);
            let moves = self.tracker.take_moves();
            self.painter.paint_trail(&mut self.heat, &moves);
            moved_mm = Some(d);
        }
        if packets.contains(&PacketId::LIGHT_BUMP_LEFT_SIGNAL) && packets.contains(&PacketId::LIGHT_BUMP_RIGHT_SIGNAL) {
            // The light bumper stands in for the range finder: its forward sensors feed the IR
            // buffer and the tasks' look-ahead, all six the robot map.
            let gaps = crate::light_bumper::ranges_mm(s.light_bump_signals());
            self.light_bumper_mm = Some(gaps);
            self.ir_range_mm = crate::light_bumper::ahead_mm(&gaps);
        }
        if packets.contains(&PacketId::CARGO_BAY_ANALOG) {
            // Table 7-2 gives the distance from the sensor; the controller's limits are from the front.
            self.ir_range_mm = ir_range::analog_to_mm(s.cargo_bay_analog).map(|mm| mm - ir_range::SENSOR_OFFSET_MM);
        }
        self.believe_wall(packets.contains(&PacketId::WALL) && s.wall, turned_deg);
        if let (Some(w), Some(d)) = (self.localiser.as_mut(), moved_mm) {
            let bumps = Bumps { left: s.bump_left, right: s.bump_right };
            if let Some(c) = w.observe_frame_with_light(self.tracker.estimate(), d, self.ir_range_mm, self.light_bumper_mm.as_ref(), self.wall_guard.believed(), bumps, Some(self.exploration.map())) {
                self.tracker.correct(c.heading_deg, c.dx_mm, c.dy_mm);
            }
        }
        if packets.contains(&PacketId::OI_MODE) {
            let before = self.session.robot_mode_now();
            if before != Some(s.oi_mode) {
                self.led_sent = None; // Passive ignored the LEDs; show the charge again in Safe
            }
            if self.session.robot_mode(s.oi_mode, &mut self.log) {
                let on_charger = s.home_base_available || s.internal_charger_available;
                if on_charger && self.tasks.running_expects_dock() {
                    // The robot stops itself on the contacts: the docking task's success.
                    self.controller.stop();
                    self.log(LogLevel::Info, "robot", "on the Home Base: the robot dropped to Passive and charges".into());
                } else {
                    self.controller.emergency_stop(StopReason::RobotLeftControl { oi_mode: s.oi_mode.code() });
                }
            }
        }
        if !self.base_checked && packets.contains(&PacketId::CHARGING_SOURCES) {
            self.base_checked = true;
            if s.home_base_available && self.tracker.total_distance_mm() == 0.0 {
                let base = crate::mission::home_base_from_docked(self.tracker.pose());
                self.learned_base = Some(base);
                self.log(LogLevel::Info, "core", format!("started on the Home Base: base at ({:.0}, {:.0}) mm facing {:.0}°", base.x_mm, base.y_mm, base.heading_deg));
            }
        }
        self.sensors = s;
    }

    // ---- time -------------------------------------------------------------------------------

    /// Advances the core to `now_ms` (any monotonic clock in ms) and returns the command bytes to
    /// write now (often none).
    pub fn tick(&mut self, now_ms: f64) -> Vec<u8> {
        if !now_ms.is_finite() {
            self.log(LogLevel::Error, "core", format!("tick time {now_ms} ms is not finite; robot stopped"));
            self.controller.emergency_stop(StopReason::Watchdog { detail: format!("invalid tick time {now_ms}") });
            return self.session.drive_bytes(WheelSpeeds::default(), true, self.now_ms, &mut self.log);
        }
        let dt_ms = self.watchdog.dt_ms(now_ms);
        self.now_ms = now_ms;
        self.log.set_time(now_ms);
        let since = self.intake.take();
        if since.frames > 0 {
            self.watchdog.frame_seen(now_ms);
        }
        let timeout_ms = self.config.i64(keys::CONTROLLER_WATCHDOG_MS) as f64;
        if let Some(detail) = self.watchdog.tick(now_ms, dt_ms, self.session.connected(), timeout_ms) {
            self.log(LogLevel::Error, "watchdog", format!("{detail}: robot stopped; release the emergency stop to drive again"));
            self.controller.emergency_stop(StopReason::Watchdog { detail });
        }
        self.expire_manual_driving(now_ms);

        let sensors = SafetyInput {
            bump_left: since.bump_left || (since.frames == 0 && self.sensors.bump_left),
            bump_right: since.bump_right || (since.frames == 0 && self.sensors.bump_right),
            wheel_drop: since.wheel_drop,
            cliffs: if since.frames == 0 { self.last_cliffs() } else { since.cliffs },
            ir_range_mm: self.ir_range_mm,
        };
        let battery_frame = (self.received[25] && self.received[26]).then_some(&self.sensors);
        self.power.tick(battery_frame, since.distance_mm, dt_ms);
        let task_speeds = self.tick_tasks(now_ms, dt_ms, &sensors);
        self.carry_out_task_requests();
        // Asked after the task's tick: a task that just ended no longer shields its contacts.
        let task_handles_contacts = task_speeds.is_some() && self.tasks.running_handles_contacts();
        let sensors = SafetyInput { ir_range_mm: self.ir_range_mm_for_safety(), ..sensors };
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
        let wheels = if self.watchdog.heard_robot() { out.wheels } else { WheelSpeeds::default() };
        let mut bytes = self.session.tick_bytes(wheels, now_ms, &mut self.log);
        bytes.extend(self.power_led_bytes());
        bytes
    }

    /// What the running task asked for in this tick: control back (Safe), a re-anchored pose.
    fn carry_out_task_requests(&mut self) {
        for r in self.tasks.take_requests() {
            match r {
                TaskRequest::TakeControl => {
                    self.session.take_control();
                    self.log(LogLevel::Mode, "tasks", "task takes control: Safe mode (charging stops)".into());
                }
                TaskRequest::Reanchor(pose) => {
                    let (off_mm, off_deg) = self.tracker.reanchor(pose);
                    if let Some(w) = self.localiser.as_mut() {
                        w.pose_jumped();
                    }
                    self.log(
                        LogLevel::Info,
                        "tracker",
                        format!("re-anchored on the Home Base at ({:.0}, {:.0}) mm, {:.0}°: the tracked pose was {off_mm:.0} mm and {off_deg:.1}° off", pose.x_mm, pose.y_mm, pose.heading_deg),
                    );
                }
            }
        }
    }

    /// The power LED shows the charge, green at full to red at empty (opcode 139), sent when the
    /// shade changes and only while the robot obeys actuator commands (Safe or Full).
    fn power_led_bytes(&mut self) -> Vec<u8> {
        let in_control = matches!(self.session.robot_mode_now(), Some(OiMode::Safe | OiMode::Full));
        let Some(b) = self.battery() else { return Vec::new() };
        if !self.session.connected() || !in_control {
            return Vec::new();
        }
        let led = PowerMonitor::power_led(b.percent);
        if self.led_sent == Some(led) {
            return Vec::new();
        }
        self.led_sent = Some(led);
        Command::Leds { play: false, advance: false, power_color: led.0, power_intensity: led.1 }.encode().unwrap_or_default()
    }

    /// The battery as the robot last reported it, with the measured consumption.
    pub fn battery(&self) -> Option<BatteryView> {
        self.power.view(self.config.f64(keys::BATTERY_DEFAULT_MAH_PER_M))
    }

    /// Where the Home Base stands in the robot's frame: the setting, else what the robot learnt.
    pub fn home_base(&self) -> Option<Pose> {
        self.config.pose(keys::HOME_BASE_POSE).or(self.learned_base)
    }

    /// "Dock now": a running mission goes home (and later carries on); otherwise a Dock task goes
    /// first in the queue and starts, interrupting the running task.
    pub fn dock_now(&mut self) -> Result<(), CoreError> {
        if self.home_base().is_none() {
            return Err(CoreError::Task("no Home Base known: set home_base.pose (x_mm,y_mm,heading_deg) or start the robot on the base".into()));
        }
        if self.tasks.dock_now() {
            self.log(LogLevel::Info, "tasks", "dock now: the mission goes home".into());
            return Ok(());
        }
        let id = self.add_task("dock", &[], &[])?;
        if self.tasks.running().is_some() {
            self.tasks.interrupt(Interruption::UserStop);
            self.drain_task_log();
        }
        self.tasks.move_to(id, 0);
        self.tasks.start();
        Ok(())
    }

    /// The range finder's reading for the safety filter: none while a docking task homes inside the
    /// base's force field, where what it sees is the base it is meant to touch (the task and the map
    /// still get the reading).
    fn ir_range_mm_for_safety(&self) -> Option<f64> {
        let codes = self.model.spec().home_base;
        let field = self.received[17] && crate::mission::beams::Beams::seen(&codes, &self.ir_bytes()).field;
        if field && self.tasks.running_homing_on_base() {
            None
        } else {
            self.ir_range_mm
        }
    }

    /// The IR bytes of every dock receiver streamed (omni; left and right where streamed).
    fn ir_bytes(&self) -> Vec<u8> {
        let mut v = vec![self.sensors.ir_byte];
        if self.received[52] && self.received[53] {
            v.extend([self.sensors.ir_byte_left, self.sensors.ir_byte_right]);
        }
        v
    }

    /// The wall bit as the tasks, the localisation and the robot map take it: not while it is judged
    /// stuck on (`wall_sensor::StuckGuard`), which the log says once each time.
    fn believe_wall(&mut self, wall: bool, turned_deg: f64) {
        let was_stuck = self.wall_guard.stuck();
        self.wall_guard.frame(wall, turned_deg);
        if self.wall_guard.stuck() && !was_stuck {
            self.log(LogLevel::Warning, "robot", "wall sensor (packet 8) on through two whole turns: ignored until it reads off (stuck, or a light shining into it?)".into());
        } else if was_stuck && !self.wall_guard.stuck() {
            self.log(LogLevel::Info, "robot", "wall sensor reads off again: believed again".into());
        }
    }

    /// The dead-man: a joystick deflection not repeated within `MANUAL_DEADMAN_MS` is dropped.
    fn expire_manual_driving(&mut self, now_ms: f64) {
        let Some(at) = self.joystick_at_ms else { return };
        let silent_ms = now_ms - at;
        if silent_ms > MANUAL_DEADMAN_MS {
            self.joystick_at_ms = None;
            if self.controller.set_joystick(0.0, 0.0).is_ok() {
                self.log(
                    LogLevel::Warning,
                    "controller",
                    format!("joystick silent for {silent_ms:.0} ms (limit {MANUAL_DEADMAN_MS:.0} ms): robot stopped; hold the control to drive"),
                );
            }
        }
    }

    /// The cliff sensors of the last frame (a tick without frames keeps what was last seen).
    fn last_cliffs(&self) -> [bool; 4] {
        let s = &self.sensors;
        [s.cliff_left, s.cliff_front_left, s.cliff_front_right, s.cliff_right]
    }

    fn tick_tasks(&mut self, now_ms: f64, dt_ms: f64, s: &SafetyInput) -> Option<WheelSpeeds> {
        let joystick = self.controller.joystick();
        // Built through `new` so fields added later keep their defaults here.
        let mut ctx = TaskContext::new(&self.config);
        ctx.now_ms = now_ms;
        ctx.dt_ms = dt_ms;
        ctx.pose = self.tracker.pose();
        ctx.unread_turn_deg = self.tracker.unread_turn_deg();
        ctx.bump_left = s.bump_left;
        ctx.bump_right = s.bump_right;
        ctx.ir_range_mm = s.ir_range_mm;
        ctx.wheel_drop = s.wheel_drop;
        ctx.wall = self.wall_guard.believed();
        ctx.emergency_stop = self.controller.emergency_stop_reason().is_some();
        ctx.joystick = (self.controller.mode() == EmssMode::Joystick).then_some(joystick);
        ctx.ir_byte = if self.received[17] { self.sensors.ir_byte } else { self.model.spec().ir_nothing };
        ctx.ir_bytes_side = (self.received[52] && self.received[53]).then_some((self.sensors.ir_byte_left, self.sensors.ir_byte_right));
        ctx.home_base_codes = self.model.spec().home_base;
        ctx.light_bumper_mm = self.light_bumper_mm;
        ctx.oi_mode = self.session.robot_mode_now();
        ctx.battery = self.battery();
        ctx.home_base = self.home_base();
        // Only a tick that brought sensor frames carries new evidence for the robot's map.
        let map_error = if self.watchdog.frame_at(now_ms) { self.exploration.update(&ctx) } else { None };
        ctx.robot_map = Some(self.exploration.map());
        let speeds = self.tasks.tick(&ctx);
        if let Some(e) = map_error {
            self.log(LogLevel::Error, "exploration", format!("robot map not updated: {e}"));
        }
        self.drain_task_log();
        // The manager answers a one-off zero when a task ends; the controller already stops a
        // task's WheelDrive when the speeds stop coming, and must not override a user who took over.
        self.tasks.running().and(speeds)
    }

    fn drain_task_log(&mut self) {
        for line in self.tasks.take_log() {
            self.log(LogLevel::Info, "tasks", line);
        }
    }

    fn on_controller_event(&mut self, e: ControllerEvent) {
        let pose = self.tracker.pose();
        match e {
            ControllerEvent::Safety(SafetyEvent::Collision { left, right }) => {
                self.tally.collisions += 1;
                let reach = self.config.f64(keys::ROBOT_BUMPER_OFFSET_MM);
                self.painter.collision(&mut self.heat, pose, left, right, reach);
                let side = match (left, right) {
                    (true, true) => "front",
                    (true, false) => "left",
                    _ => "right",
                };
                self.log(LogLevel::Collision, "controller", format!("collision ({side} bumper) at ({:.0}, {:.0}) mm", pose.x_mm, pose.y_mm));
            }
            ControllerEvent::Safety(SafetyEvent::ObjectDetected { range_mm }) => {
                let reach = self.config.f64(keys::ROBOT_RADIUS_MM) + range_mm;
                self.painter.object(&mut self.heat, pose, reach);
            }
            ControllerEvent::Safety(SafetyEvent::BumpLeftToTask { left, right }) => {
                self.log_left_to_task(StopReason::Collision { left, right });
            }
            ControllerEvent::Safety(SafetyEvent::IrBufferLeftToTask { range_mm }) => {
                self.log_left_to_task(StopReason::IrObstacle { range_mm });
            }
            ControllerEvent::Safety(SafetyEvent::InvalidCommand) => {
                self.log(LogLevel::Error, "controller", "a non-finite wheel speed was commanded and replaced by a stop".into());
            }
            ControllerEvent::EmergencyStop { reason } => {
                self.log(LogLevel::Warning, "controller", format!("EMERGENCY STOP: {reason}"));
            }
            ControllerEvent::ModeChanged { from, to } => {
                self.log(LogLevel::Mode, "controller", format!("mode {from:?} → {to:?}"));
            }
            ControllerEvent::BlockFinished { kind, progress } => {
                self.log(LogLevel::Info, "controller", format!("block {kind:?} done: {progress:.1}"));
            }
            ControllerEvent::BlockTimedOut { kind, progress, target } => {
                self.log(LogLevel::Warning, "controller", format!("block {kind:?} stopped: reached {progress:.1} of {target:.1} in three times the expected time"));
            }
        }
    }

    /// A bump or an IR-buffer stop under a task that handles contacts: held back, not latched.
    fn log_left_to_task(&mut self, reason: StopReason) {
        self.tally.left_to_task += 1;
        let task = match self.tasks.running_name() {
            Some((id, name)) => format!("{id} ({name})"),
            None => "?".into(),
        };
        self.log(LogLevel::Collision, "controller", format!("{reason}: motors held back, not latched; task {task} handles contacts and steers away"));
    }

    // ---- commands from the user ------------------------------------------------------------

    /// Joystick, x right / y forward, each −1..=1. A deflected joystick takes over from a running
    /// task (the task is interrupted), so the user never fights a task for the wheels.
    /// Manual driving is a dead-man's control: repeat the call at least every `MANUAL_DEADMAN_MS`
    /// while the control is held, or the Core drops the deflection.
    pub fn set_joystick(&mut self, x_right: f64, y_forward: f64) -> Result<(), CoreError> {
        self.controller.set_joystick(x_right, y_forward)?;
        self.joystick_at_ms = (x_right != 0.0 || y_forward != 0.0).then_some(self.now_ms);
        if (x_right != 0.0 || y_forward != 0.0) && self.controller.emergency_stop_reason().is_none()
        {
            self.take_over_from_task("the joystick");
        }
        Ok(())
    }

    fn take_over_from_task(&mut self, by: &'static str) {
        if self.tasks.running().is_some() {
            self.tasks.interrupt(Interruption::TakenOver { by });
            self.drain_task_log();
        }
    }

    /// Latches the emergency stop and returns the stop bytes to write at once (the next tick sends
    /// them too if the caller ignores these).
    pub fn emergency_stop(&mut self) -> Vec<u8> {
        self.controller.emergency_stop(StopReason::User);
        self.tasks.interrupt(Interruption::EmergencyStop);
        for e in self.controller.take_events() {
            self.on_controller_event(e);
        }
        if self.session.connected() {
            self.session.drive_bytes(WheelSpeeds::default(), true, self.now_ms, &mut self.log)
        } else {
            Vec::new()
        }
    }

    /// The deliberate user action that leaves an emergency stop (user, collision, IR, watchdog).
    /// If the robot dropped to Passive meanwhile, the next tick re-sends Safe (or Full).
    pub fn release_emergency_stop(&mut self) {
        if let Some(reason) = self.controller.release_emergency_stop() {
            self.watchdog.release();
            self.session.resume_control();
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

    /// Page wall-clock time (ms since the epoch) to stamp log entries with, besides the core time.
    pub fn set_wall_clock_ms(&mut self, wall_ms: f64) {
        self.log.set_wall_clock_ms(wall_ms.is_finite().then_some(wall_ms));
    }

    // ---- settings ----------------------------------------------------------------------------

    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Imports `{ key: value }` settings (all-or-nothing) and re-derives the components' tuning.
    ///
    /// What this re-derives, or reads afresh on every tick, task start or plan, is what the schema
    /// marks `Applies::Now`; the `Applies::Connect` keys (tracker kind, start pose, the page's
    /// controller and emulator choices) are only read when a core is created, so a change to one is
    /// stored and logged as waiting for the next connect.
    pub fn import_settings_json(&mut self, json: &str) -> Result<usize, CoreError> {
        let mut next = self.config.clone();
        let n = next
            .import_json(json)
            .map_err(|e| CoreError::Settings(e.to_string()))?;
        self.controller.set_settings(ControllerSettings::from_config(&next))?;
        self.grid = GridMap::new(next.f64(keys::GENERAL_GRID_SIZE_MM))
            .map_err(|e| CoreError::Settings(e.to_string()))?;
        self.painter.settings = HeatSettings::from_config(&next);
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
        self.tracker.set_calibration(calibration_from_config(&next, self.exact_encoders));
        self.tracker.set_integer_angle(integer_angle(&next, self.model));
        // The localiser places hits one body radius ahead: a new radius makes its old hits wrong.
        let localisation = |c: &Config| (c.choice(keys::TRACKER_LOCALISATION).to_string(), c.f64(keys::ROBOT_RADIUS_MM));
        if localisation(&next) != localisation(&self.config) {
            self.localiser = localiser_from_config(&next);
        }
        let waiting: Vec<&str> = Config::schema()
            .iter()
            .filter(|s| s.applies == Applies::Connect && next.get(s.key) != self.config.get(s.key))
            .map(|s| s.key)
            .collect();
        self.config = next;
        if !waiting.is_empty() {
            self.log(LogLevel::Info, "core", format!("settings stored, applied at the next connect: {}", waiting.join(", ")));
        }
        Ok(n)
    }

    // ---- maps --------------------------------------------------------------------------------

    pub fn channel_value(&self, channel: HeatChannel, x_mm: f64, y_mm: f64) -> f64 {
        self.heat.channel_value(channel, x_mm, y_mm)
    }

    /// The heat map (all channels, all tiles, cell size) and the robot map (cells, cell size) as one
    /// versioned binary blob (`maps::blob` has the layout). Deterministic: the same maps give the same bytes.
    pub fn export_maps(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(
            64 + self.heat.tile_count() * (16 + 2 * crate::maps::heat::TILE_SIZE_CELLS.pow(2)),
        );
        blob::write_header(&mut out);
        self.heat.write_blob(&mut out);
        self.exploration.map().write_blob(&mut out);
        blob::seal(&mut out);
        out
    }

    /// Replaces both maps with a blob from `export_maps`, all or nothing: the blob is validated whole
    /// (and its cell sizes checked against this core's) before either map changes. The maps keep the
    /// exported versions, so the viewports' "tiles since version" feeds go on as before.
    pub fn import_maps(&mut self, bytes: &[u8]) -> Result<(), CoreError> {
        let (heat, exploration) = crate::maps::read_blob(bytes)?;
        if heat.cell_mm() != self.heat.cell_mm() {
            return Err(MapBlobError::CellSizeMismatch { map: "heat", blob_mm: heat.cell_mm(), core_mm: self.heat.cell_mm() }.into());
        }
        let core_mm = self.exploration.map().cell_mm();
        if exploration.cell_mm() != core_mm {
            return Err(MapBlobError::CellSizeMismatch { map: "exploration", blob_mm: exploration.cell_mm(), core_mm }.into());
        }
        let (tiles, cells) = (heat.tile_count(), exploration.count(crate::maps::exploration::Cell::Open)
            + exploration.count(crate::maps::exploration::Cell::SeenFree)
            + exploration.count(crate::maps::exploration::Cell::Obstacle));
        self.heat = heat;
        self.exploration.replace_map(exploration);
        self.log(LogLevel::Info, "core", format!("maps imported: {tiles} heat tiles, {cells} known robot-map cells"));
        Ok(())
    }

    pub fn heat(&self) -> &HeatMap {
        &self.heat
    }

    /// The Core's robot map (odometry frame = the tracker's, like the heat map).
    pub fn exploration(&self) -> &RobotMap {
        &self.exploration
    }

    pub fn heat_colors(&self) -> ([u8; 3], [u8; 3]) {
        (self.painter.settings.open_rgb, self.painter.settings.collision_rgb)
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

    /// The best estimate of the pose (the tracker's, with the turn not yet reported).
    pub fn pose(&self) -> Pose {
        self.tracker.estimate()
    }

    pub fn sensors(&self) -> &SensorFrame {
        &self.sensors
    }

    pub fn safety_tally(&self) -> SafetyTally {
        self.tally
    }

    /// What the wall heading prior knows (`None` with `tracker.localisation = none`).
    pub fn localisation(&self) -> Option<LocalisationStatus> {
        self.localiser.as_ref().map(WallLocaliser::status)
    }

    /// How far off the tracked position may be (`LocalisationStatus::position` alone, for callers that
    /// sample it every few steps).
    pub fn position_uncertainty(&self) -> Option<PositionUncertainty> {
        self.localiser.as_ref()?.position_uncertainty()
    }

    pub fn ir_range_mm(&self) -> Option<f64> {
        self.ir_range_mm
    }

    // ---- log and snapshot --------------------------------------------------------------------

    /// The latest value of every sensor field whose packet has arrived; a packet never streamed is
    /// absent rather than shown as 0 or "no".
    fn received_sensors(&self) -> serde_json::Value {
        let serde_json::Value::Object(all) = serde_json::to_value(&self.sensors).unwrap_or_default() else {
            return serde_json::Value::Null;
        };
        let mut shown = serde_json::Map::new();
        for (id, _) in self.received.iter().enumerate().filter(|(_, seen)| **seen) {
            let Some(p) = u8::try_from(id).ok().and_then(|i| self.model.packet(i).ok()) else { continue };
            for f in emss_oi::fields_of(p) {
                if let Some(v) = all.get(*f) {
                    shown.insert((*f).to_string(), v.clone());
                }
            }
        }
        serde_json::Value::Object(shown)
    }

    /// A sentence for the Interface when the charge is low (below `battery.warn_percent`).
    fn battery_warning(&self) -> Option<String> {
        let b = self.battery()?;
        let warn = self.config.f64(keys::BATTERY_WARN_PERCENT);
        (b.percent < warn && !b.charging()).then(|| {
            let left = b.time_left_s.map(|s| format!(", about {:.0} min left at {:.0} mA", s / 60.0, -b.current_ma)).unwrap_or_default();
            format!("battery low: {:.0} % (warning below {warn:.0} %){left}; dock soon", b.percent)
        })
    }

    fn log(&mut self, level: LogLevel, source: &str, message: String) {
        self.log.push(level, source, message);
    }

    /// The log entries after `after_seq` (0: all still held), without consuming them as `snapshot` does.
    pub fn log_since(&self, after_seq: u64) -> Vec<LogEntry> {
        self.log.since(after_seq)
    }

    /// The page's view of the core; `log` holds the entries since the previous snapshot.
    pub fn snapshot(&mut self) -> CoreSnapshot {
        let log = self.log.since(self.snapshot_seq);
        self.snapshot_seq = self.log.last_seq();
        let reason = self.controller.emergency_stop_reason().map(|r| r.to_string());
        CoreSnapshot {
            time_ms: self.now_ms,
            pose: self.tracker.estimate(),
            wheels: self.controller.last_output(),
            controller: self.controller.kind(),
            tracker: self.tracker.kind(),
            mode: self.controller.mode(),
            emergency_stop: reason.is_some(),
            emergency_stop_reason: reason,
            watchdog: self.watchdog.view(self.now_ms, self.config.i64(keys::CONTROLLER_WATCHDOG_MS) as f64),
            connected: self.session.connected(),
            full_mode: self.session.full_mode(),
            model: self.model.name().to_string(),
            model_mismatch: self.session.model_mismatch(),
            sensors: self.received_sensors(),
            ir_range_mm: self.ir_range_mm,
            frames: self.session.frames(),
            bad_frames: self.session.bad_frames(),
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
            battery: self.battery(),
            battery_warning: self.battery_warning(),
            home_base: self.home_base(),
            localisation: self.localisation(),
            log,
        }
    }
}

#[cfg(test)]
mod tests;
