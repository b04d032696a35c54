//! The closed loop every Core-against-emulator run is built on: an [`EmulatedCreate`] on a physical
//! map, a [`Core`] whose `exact_encoders` follows the emulator's noise switch, the Core's startup
//! bytes into the emulator ([`ClosedLoop::connect`]), then one 15 ms stream frame per
//! [`ClosedLoop::step`]: `emu.advance(15)` → `core.on_serial_bytes` → `core.tick(t)` → `emu.write`.
//!
//! ```no_run
//! # use emss_sim::fixture::ClosedLoop;
//! # use emss_engine::geometry::Pose;
//! let mut lp = ClosedLoop::at(Pose { x_mm: 1000.0, y_mm: 1500.0, heading_deg: 0.0 }).build().unwrap();
//! lp.start_streaming(); // connect; the first frames reach the Core
//! lp.hold_joystick(0.0, 1.0).unwrap();
//! let hit = lp.run_until(4000.0, |lp| lp.core.controller().emergency_stop_reason().is_some());
//! ```
//!
//! Used by [`crate::headless`] and the tests; the map defaults to [`PhysicalMap::test_room`].

use emss_emulator::physical::PhysicalMap;
use emss_emulator::{EmulatedCreate, EmulatorConfig, EmulatorError};
use emss_engine::brain::{Core, CoreConfig, CoreError};
use emss_engine::geometry::Pose;
use emss_engine::tracker::TrackerKind;
use emss_oi::Model;

/// The Create streams a sensor frame every 15 ms; one step is one frame.
pub const STEP_MS: f64 = 15.0;

/// Why a [`ClosedLoop`] could not be built.
#[derive(Debug, thiserror::Error)]
pub enum FixtureError {
    /// The emulator refused the map or the start pose.
    #[error(transparent)]
    Emulator(#[from] EmulatorError),
    #[error(transparent)]
    Core(#[from] CoreError),
}

/// What the closed loop tells an observer of its run ([`ClosedLoop::tap`]): a recording.
pub trait LoopTap {
    /// Bytes from the robot, before the Core reads them.
    fn rx(&mut self, t_ms: f64, bytes: &[u8]);
    /// Bytes to the robot.
    fn tx(&mut self, t_ms: f64, bytes: &[u8]);
    /// `Core::tick(now_ms)`, before the call.
    fn tick(&mut self, now_ms: f64);
    /// Any other call into the Core, by the wasm Core's method name (`emss.CoreInput`).
    fn input(&mut self, t_ms: f64, op: &str, args: serde_json::Value);
    /// After each step: the Core and the robot's world as they are now.
    fn observe(&mut self, t_ms: f64, core: &mut Core, emu: &EmulatedCreate);
    /// The run is over: last maps, settings, summary; the file is complete after this.
    fn finish(&mut self, t_ms: f64, core: &mut Core) -> Result<(), String>;
}

/// Builds a [`ClosedLoop`]; see [`ClosedLoop::at`].
#[derive(Debug, Clone)]
pub struct ClosedLoopBuilder {
    map: Option<PhysicalMap>,
    start: Pose,
    seed: u64,
    noise: bool,
    settings: Option<serde_json::Map<String, serde_json::Value>>,
    tracker: Option<TrackerKind>,
    dock: Option<Pose>,
    battery_mah: Option<f64>,
    model: Model,
}

impl ClosedLoopBuilder {
    /// Which robot the emulator is and the Core speaks to (default: the original Create).
    pub fn model(mut self, model: Model) -> Self {
        self.model = model;
        self
    }

    /// A Home Base on the floor: its emitter, beams along the heading (default: none).
    pub fn dock(mut self, dock: Option<Pose>) -> Self {
        self.dock = dock;
        self
    }

    /// The charge the emulated battery starts with, mAh (default: the emulator's).
    pub fn battery_mah(mut self, mah: f64) -> Self {
        self.battery_mah = Some(mah);
        self
    }

    /// The physical map (default: the emulator's test room).
    pub fn map(mut self, map: PhysicalMap) -> Self {
        self.map = Some(map);
        self
    }

    /// The emulator's random seed (default: `EmulatorConfig::default().seed`).
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The emulator's noise (default off). The Core gets `exact_encoders: !noise`.
    pub fn noise(mut self, noise: bool) -> Self {
        self.noise = noise;
        self
    }

    /// Core settings overrides (`config` keys): the object's keys are merged into the ones given so
    /// far. Without any, the Core gets `settings: None`.
    pub fn settings(mut self, overrides: serde_json::Value) -> Self {
        let map = self.settings.get_or_insert_with(serde_json::Map::new);
        if let serde_json::Value::Object(o) = overrides {
            map.extend(o);
        }
        self
    }

    /// The Core's tracker (default: the `tracker.kind` setting).
    pub fn tracker(mut self, kind: TrackerKind) -> Self {
        self.tracker = Some(kind);
        self
    }

    /// The Core alone, configured as the loop's would be (for a second core fed the same bytes).
    pub fn core(&self) -> Result<Core, CoreError> {
        Core::new(self.core_config())
    }

    /// What [`ClosedLoopBuilder::core`] creates the Core with (a recording starts with it).
    pub fn core_config(&self) -> CoreConfig {
        CoreConfig {
            start_pose: Some(self.start),
            tracker: self.tracker,
            settings: self.settings.clone().map(serde_json::Value::Object),
            exact_encoders: !self.noise,
            model: self.model,
            ..CoreConfig::default()
        }
    }

    /// The emulator first (a bad map or start pose is its error), then the Core. Not connected yet.
    pub fn build(self) -> Result<ClosedLoop, FixtureError> {
        let defaults = EmulatorConfig::default();
        let config = EmulatorConfig {
            start: self.start,
            seed: self.seed,
            noise: self.noise,
            dock: self.dock,
            initial_charge_mah: self.battery_mah.unwrap_or(defaults.initial_charge_mah),
            model: self.model,
            ..defaults
        };
        let map = self.map.clone().unwrap_or_else(PhysicalMap::test_room);
        let emu = EmulatedCreate::new(map, config)?;
        let core = self.core()?;
        Ok(ClosedLoop { emu, core, t_ms: 0.0, held_joystick: None, tap: None })
    }
}

/// The Core driving the emulated Create through the real OI bytes. The fields are public: tests
/// command the Core and read the emulator's truth directly.
pub struct ClosedLoop {
    pub emu: EmulatedCreate,
    pub core: Core,
    /// The Core's time: 0 at build, +15 ms per step.
    pub t_ms: f64,
    /// A joystick deflection held by [`ClosedLoop::hold_joystick`], repeated every step as the page
    /// repeats a held control (the Core drops one not repeated within its dead-man time).
    held_joystick: Option<(f64, f64)>,
    /// Sees every byte, tick and call into the Core (a recording, `crate::record::Recorder`).
    pub tap: Option<Box<dyn LoopTap>>,
}

impl ClosedLoop {
    /// A builder for a loop whose robot (true and tracked pose) starts at `start`.
    pub fn at(start: Pose) -> ClosedLoopBuilder {
        ClosedLoopBuilder {
            map: None,
            start,
            seed: EmulatorConfig::default().seed,
            noise: false,
            settings: None,
            tracker: None,
            dock: None,
            battery_mah: None,
            model: Model::Create,
        }
    }

    /// Connects and runs the first 90 ms, so the first sensor frames have reached the Core and it
    /// may drive: where nearly every test and run starts.
    pub fn start_streaming(&mut self) -> &mut Self {
        self.connect();
        self.run_ms(90.0, |_| {});
        self
    }

    /// Sends the Core's startup bytes (Start, Safe/Full, stream request) to the emulator.
    pub fn connect(&mut self) -> &mut Self {
        let bytes = self.core.startup_bytes();
        if let Some(tap) = self.tap.as_mut() {
            tap.input(self.t_ms, "startup_bytes", serde_json::json!([]));
            tap.tx(self.t_ms, &bytes);
        }
        self.emu.write(&bytes);
        self
    }

    /// Holds the joystick at (x right, y forward) until told otherwise; (0, 0) lets go.
    pub fn hold_joystick(&mut self, x_right: f64, y_forward: f64) -> Result<(), CoreError> {
        if let Some(tap) = self.tap.as_mut() {
            tap.input(self.t_ms, "set_joystick", serde_json::json!([x_right, y_forward]));
        }
        self.core.set_joystick(x_right, y_forward)?;
        self.held_joystick = (x_right != 0.0 || y_forward != 0.0).then_some((x_right, y_forward));
        Ok(())
    }

    /// The robot's half of a step: 15 ms of the emulator, the Core's clock and the held joystick.
    /// Returns the robot's bytes and the Core time to tick at; [`ClosedLoop::step`] does the rest.
    pub fn advance_robot(&mut self) -> (Vec<u8>, f64) {
        let from_robot = self.emu.advance(STEP_MS);
        self.t_ms += STEP_MS;
        if let Some((x, y)) = self.held_joystick {
            // A refused repeat (an emergency stop, a block controller) is what the Core decided.
            if let Some(tap) = self.tap.as_mut() {
                tap.input(self.t_ms, "set_joystick", serde_json::json!([x, y]));
            }
            let _ = self.core.set_joystick(x, y);
        }
        (from_robot, self.t_ms)
    }

    /// One 15 ms frame. Returns the bytes the robot sent (already fed to the Core).
    pub fn step(&mut self) -> Vec<u8> {
        let (from_robot, _) = self.advance_robot();
        let Some(tap) = self.tap.as_mut() else {
            self.core.on_serial_bytes(&from_robot);
            let to_robot = self.core.tick(self.t_ms);
            self.emu.write(&to_robot);
            return from_robot;
        };
        tap.rx(self.t_ms, &from_robot);
        self.core.on_serial_bytes(&from_robot);
        tap.tick(self.t_ms);
        let to_robot = self.core.tick(self.t_ms);
        tap.tx(self.t_ms, &to_robot);
        self.emu.write(&to_robot);
        tap.observe(self.t_ms, &mut self.core, &self.emu);
        from_robot
    }

    /// `round(ms / 15)` steps, calling `each` after every one.
    pub fn run_ms(&mut self, ms: f64, mut each: impl FnMut(&ClosedLoop)) {
        for _ in 0..steps_in(ms) {
            self.step();
            each(self);
        }
    }

    /// Steps until `done` (called after every step) says so, at most `ceil(max_ms / 15)` steps.
    /// Returns whether `done` did.
    pub fn run_until(&mut self, max_ms: f64, mut done: impl FnMut(&ClosedLoop) -> bool) -> bool {
        let steps = (max_ms / STEP_MS).ceil() as u64;
        for _ in 0..steps {
            self.step();
            if done(self) {
                return true;
            }
        }
        false
    }

    /// The emulator's ground truth.
    pub fn true_pose(&self) -> Pose {
        self.emu.true_pose()
    }

    /// The Core's tracked pose.
    pub fn tracked_pose(&self) -> Pose {
        self.core.pose()
    }
}

/// The number of 15 ms steps in `ms`, rounded (as [`ClosedLoop::run_ms`] counts them).
pub fn steps_in(ms: f64) -> u64 {
    (ms / STEP_MS).round() as u64
}
