//! Headless runs (`emss-sim run`, benchmarks, tests): the Core drives the emulated Create through
//! the real OI bytes — startup bytes and drive commands into the emulator, its sensor stream back
//! into the Core — as fast as the machine can, one 15 ms stream frame per step.
//!
//! No clock here (the core has none): the caller measures wall time.

use emss_engine::registry;
use emss_engine::tasks::{TaskError, TaskId, TaskState};
use emss_engine::config::Value;
use crate::metrics::{exploration_figures, ExplorationFigures};
use crate::pose_error::{PoseErrorFigures, PoseErrorLog};
use emss_engine::maps::exploration::ExplorationMap;
use crate::fixture::{ClosedLoop, FixtureError};
use emss_engine::geometry::Pose;
use emss_emulator::physical::PhysicalMap;
use nalgebra::Vector2;
use serde::Serialize;
use thiserror::Error;

/// The Create streams a sensor frame every 15 ms; one step is one frame.
pub use crate::fixture::STEP_MS;
/// The exploration figures are scored on the floor plan's own pixels (a coarser grid reads the swept
/// share high: a cell counts as swept when its centre is), but never finer than this, mm.
const EVAL_CELL_MIN_MM: f64 = 10.0;
/// The tracked pose is compared with the truth every this many steps (60 ms).
const POSE_ERROR_EVERY_STEPS: u64 = 4;
/// Poses for the scoring path and the map trail are kept when the robot moved this far (or turned
/// 10°) since the last kept one; the scorer interpolates between them.
const TRAIL_STEP_MM: f64 = 20.0;

/// A full Create battery, mAh (the `--battery-mah` default and limit).
pub const BATTERY_CAPACITY_MAH: f64 = 3000.0;

/// The body radius the overlap check uses, with half a millimetre of slack for contact.
const OVERLAP_RADIUS_MM: f64 = 165.0 - 0.5;

#[derive(Debug, Error)]
pub enum HeadlessError {
    #[error("map: {0}")]
    Map(String),
    #[error("start pose: {0}")]
    Start(String),
    #[error(transparent)]
    Task(#[from] TaskError),
    #[error("setting: {0}")]
    Setting(String),
    #[error("core: {0}")]
    Core(String),
    #[error("--record: {0}")]
    Record(String),
    #[error("--max-sim-s {0} is outside the allowed range (0, 86400] s")]
    MaxSim(f64),
}

#[derive(Debug, Clone)]
pub struct RunOptions {
    pub start: Pose,
    pub task: String,
    pub params: Vec<(String, String)>,
    pub nav: Vec<Vector2<f64>>,
    pub seed: u64,
    pub noise: bool,
    pub max_sim_s: f64,
    /// Extra settings `key=value` (schema keys or the report's names).
    pub settings: Vec<(String, String)>,
    /// The emulator's Home Base (its emitter, beams along the heading), if any.
    pub dock: Option<Pose>,
    /// The charge the run starts with, mAh (`None`: full).
    pub battery_mah: Option<f64>,
    /// Write the run as an MCAP recording (`crate::record`) to this file.
    pub record: Option<std::path::PathBuf>,
    /// The floor plan's name, for the recording (a bundled map's name lets the page show it).
    pub map_name: Option<String>,
    /// Which robot is emulated and driven.
    pub model: emss_oi::Model,
}

impl RunOptions {
    pub fn new(task: &str, start: Pose) -> Self {
        RunOptions {
            start,
            task: task.to_string(),
            params: Vec::new(),
            nav: Vec::new(),
            seed: 1,
            noise: false,
            max_sim_s: 600.0,
            settings: Vec::new(),
            dock: None,
            battery_mah: None,
            record: None,
            map_name: None,
            model: emss_oi::Model::Create,
        }
    }
}

/// One row of the `--trace` CSV.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TraceRow {
    pub t_ms: f64,
    pub true_pose: Pose,
    pub odo_pose: Pose,
    pub left_mm_s: f64,
    pub right_mm_s: f64,
    pub battery_mah: f64,
    /// Packet 34's bits: 1 internal charger, 2 Home Base.
    pub charging_sources: u8,
    pub oi_mode: u8,
}

pub const TRACE_HEADER: &str =
    "t_ms,true_x_mm,true_y_mm,true_heading_deg,odo_x_mm,odo_y_mm,odo_heading_deg,left_mm_s,right_mm_s,battery_mah,charging_sources,oi_mode";

impl TraceRow {
    pub fn to_csv(&self) -> String {
        let (t, o) = (self.true_pose, self.odo_pose);
        format!(
            "{:.0},{:.2},{:.2},{:.3},{:.2},{:.2},{:.3},{:.1},{:.1},{:.1},{},{}",
            self.t_ms, t.x_mm, t.y_mm, t.heading_deg, o.x_mm, o.y_mm, o.heading_deg, self.left_mm_s, self.right_mm_s,
            self.battery_mah, self.charging_sources, self.oi_mode
        )
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct RunResult {
    pub task: String,
    /// The robot emulated and driven (`create`, `create2`).
    pub model: emss_oi::Model,
    pub finished: bool,
    /// Waiting / Running / Finished / Interrupted / Failed, with the reason.
    pub state: TaskState,
    pub sim_s: f64,
    /// Filled in by the caller, which owns the clock.
    pub wall_s: Option<f64>,
    /// True distance driven, mm.
    pub path_mm: f64,
    pub collisions: u32,
    /// Steps on which the true body overlapped a wall (must be 0: the emulator stops bodies at walls).
    pub overlap_steps: u64,
    pub final_pose: Pose,
    pub final_tracked_pose: Pose,
    /// Largest wheel speed the Core commanded, mm/s.
    pub max_command_mm_s: f64,
    /// For tasks with navigation points: closest true approach to each, mm.
    pub nav_min_distance_mm: Vec<f64>,
    pub figures: serde_json::Value,
    /// Why the run ended: the task's own reason when it finished, the interruption or failure, or the
    /// simulated-time budget.
    pub stop_reason: String,
    /// For tasks that keep a map of their own (`Task::exploration_map`): the robot's map scored against
    /// the ground truth by `discovery::metrics::exploration_figures`.
    pub exploration: Option<ExplorationFigures>,
    /// The tracked pose against the truth over the whole run (the odometry frame laid on the floor
    /// through the start pose).
    pub pose_error: Option<PoseErrorFigures>,
    /// What the Core's localisation did (`tracker.localisation`), when it runs.
    pub localisation: Option<emss_engine::localisation::LocalisationStatus>,
    /// The robot's final map and its tracked trail (odometry frame), for `--map-out`.
    #[serde(skip)]
    pub robot_map: Option<ExplorationMap>,
    #[serde(skip)]
    pub odo_trail: Vec<Pose>,
    /// Runs with a Home Base or a battery to watch (missions, docking): what kept the robot alive.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sustain: Option<SustainFigures>,
}

/// The self-sustaining figures of a run (issue 11 §5), judged from the emulator's truth.
#[derive(Debug, Clone, Default, Serialize)]
pub struct SustainFigures {
    /// Arrivals on the contacts (the emulator's contact state), and whether the run ended docked.
    pub docks: u32,
    pub docked: bool,
    /// Approaches the Core's docking made (from the task's figures).
    pub dock_attempts: u64,
    /// The battery ran out off the base.
    pub strandings: u32,
    /// Times the robot went over a drop.
    pub falls: u32,
    /// Times charging started (packet 21 leaving Not charging).
    pub charge_cycles: u32,
    pub battery_min_percent: f64,
    pub time_charging_s: f64,
    /// True against tracked pose a moment after each dock (once the Core re-anchored), mm and deg.
    pub pose_error_after_dock: Vec<(f64, f64)>,
    /// Swept coverage after 2 h of simulated time, when the run lasted that long.
    pub swept_coverage_2h: Option<f64>,
}

/// Runs one task to its end (or `max_sim_s`). `on_step` sees every step (for the trace).
pub fn run(map_png: &[u8], mm_per_px: f64, opts: &RunOptions, on_step: &mut dyn FnMut(&TraceRow)) -> Result<RunResult, HeadlessError> {
    let map = PhysicalMap::from_png(map_png, mm_per_px).map_err(|e| HeadlessError::Map(e.to_string()))?;
    run_on_map(map, opts, on_step)
}

pub fn run_on_map(map: PhysicalMap, opts: &RunOptions, on_step: &mut dyn FnMut(&TraceRow)) -> Result<RunResult, HeadlessError> {
    if !(opts.max_sim_s > 0.0 && opts.max_sim_s <= 86_400.0) {
        return Err(HeadlessError::MaxSim(opts.max_sim_s));
    }
    let mut settings = serde_json::Map::new();
    // Validate settings against the schema first so a bad one is named before anything runs.
    let mut check = emss_engine::config::Config::new();
    for (k, v) in &opts.settings {
        let spec = emss_engine::config::spec_by_any_name(k)
            .ok_or_else(|| HeadlessError::Setting(format!("unknown setting {k:?}")))?;
        let value = spec.parse(v).map_err(|e| HeadlessError::Setting(e.to_string()))?;
        check.set(spec.key, value.clone()).map_err(|e| HeadlessError::Setting(e.to_string()))?;
        settings.insert(spec.key.to_string(), serde_json::to_value(&value).unwrap_or_default());
    }
    // The emulator's noise switch follows the run's option.
    settings.insert(emss_engine::config::keys::EMULATOR_NOISE.into(), serde_json::Value::Bool(opts.noise));
    let _ = check.set(emss_engine::config::keys::EMULATOR_NOISE, Value::Bool(opts.noise));
    // Build the task before anything runs, so a bad name or parameter is a clear error.
    let task = registry::build(&opts.task, &opts.params, &opts.nav, &check)?;
    let nav_points: Vec<Vector2<f64>> = {
        let mut pts = opts
            .params
            .iter()
            .filter(|(k, _)| k == "nav")
            .map(|(_, v)| registry::parse_points(v))
            .collect::<Result<Vec<_>, _>>()?
            .concat();
        pts.extend_from_slice(&opts.nav);
        pts
    };

    let eval_map = opts.dock.is_some().then(|| map.clone());
    let builder = ClosedLoop::at(opts.start)
        .map(map)
        .seed(opts.seed)
        .noise(opts.noise)
        .settings(serde_json::Value::Object(settings))
        .dock(opts.dock)
        .battery_mah(opts.battery_mah.unwrap_or(BATTERY_CAPACITY_MAH))
        .model(opts.model);
    let core_config = builder.core_config();
    let built = builder.build();
    let mut lp = match built {
        Ok(lp) => lp,
        Err(FixtureError::Emulator(e)) => return Err(HeadlessError::Start(e.to_string())),
        Err(FixtureError::Core(e)) => return Err(HeadlessError::Core(e.to_string())),
    };
    #[cfg(not(feature = "record"))]
    if opts.record.is_some() {
        return Err(HeadlessError::Record("this build of emss-sim has no recording (its `record` feature is off)".into()));
    }
    #[cfg(feature = "record")]
    if let Some(path) = &opts.record {
        let file = std::fs::File::create(path).map_err(|e| HeadlessError::Record(format!("cannot create {}: {e}", path.display())))?;
        let recorder = crate::record::Recorder::new(std::io::BufWriter::new(file), &core_config, "emss-sim", opts.map_name.as_deref()).map_err(HeadlessError::Record)?;
        lp.tap = Some(Box::new(recorder));
    }
    lp.connect();
    let id: TaskId = lp.core.tasks_mut().push(task);
    lp.core.tasks_mut().start();
    if let Some(tap) = lp.tap.as_mut() {
        // The same task as the Core's own add_task would build: the replay queues it that way.
        tap.input(lp.t_ms, "add_task", serde_json::json!([opts.task, task_params_json(&opts.params, &opts.nav)]));
        tap.input(lp.t_ms, "start_tasks", serde_json::json!([]));
    }

    let mut nav_min = vec![f64::INFINITY; nav_points.len()];
    let mut overlap_steps = 0u64;
    let mut max_cmd = 0.0f64;
    let mut state = TaskState::Waiting;
    let odom_start = lp.tracked_pose();
    let mut true_trail = vec![opts.start];
    let mut odo_trail = vec![odom_start];
    let keep = |trail: &mut Vec<Pose>, p: Pose| {
        let last = trail[trail.len() - 1];
        let turned = emss_engine::geometry::normalize_deg(p.heading_deg - last.heading_deg).abs();
        if (p.x_mm - last.x_mm).hypot(p.y_mm - last.y_mm) >= TRAIL_STEP_MM || turned >= 10.0 {
            trail.push(p);
        }
    };
    let watch_power = opts.dock.is_some() || opts.battery_mah.is_some();
    let mut sustain = SustainFigures { battery_min_percent: 100.0, ..SustainFigures::default() };
    let mut was_docked = lp.emu.state().docked;
    let mut was_charging = false;
    let mut was_fallen = false;
    let mut was_empty = false;
    let mut check_pose_at: Option<f64> = None;
    let mut coverage_2h_trail: Option<usize> = None;
    let mut pose_errors = PoseErrorLog::new(odom_start, opts.start);
    let mut steps = 0u64;
    // A developer's window into a headless run: EMSS_SIM_LOG=1 prints the Core's log to stderr as it goes.
    let print_log = std::env::var_os("EMSS_SIM_LOG").is_some();
    let mut log_seq = 0u64;
    lp.run_until(opts.max_sim_s * 1000.0, |lp| {
        let (emu, core) = (&lp.emu, &lp.core);
        let truth = emu.true_pose();
        if print_log {
            for e in core.log_since(log_seq) {
                log_seq = e.seq;
                eprintln!("{:9.2} [{}] {} (true {:.0},{:.0},{:.1}°)", e.time_ms / 1000.0, e.source, e.message, truth.x_mm, truth.y_mm, truth.heading_deg);
            }
        }
        let cmd = core.controller().last_output();
        let st = emu.state();
        let charging = st.charging_state != emss_oi::ChargingState::NotCharging;
        if watch_power {
            let docked = st.docked;
            if docked && !was_docked {
                sustain.docks += 1;
                check_pose_at = Some(lp.t_ms + 1000.0);
            }
            was_docked = docked;
            if charging && !was_charging {
                sustain.charge_cycles += 1;
            }
            if charging {
                sustain.time_charging_s += STEP_MS / 1000.0;
            }
            let fallen = st.fallen;
            if fallen && !was_fallen {
                sustain.falls += 1;
            }
            was_fallen = fallen;
            let empty = st.battery_charge_mah <= 0.0;
            if empty && !was_empty && !docked {
                sustain.strandings += 1;
            }
            was_empty = empty;
            sustain.battery_min_percent = sustain.battery_min_percent.min(st.battery_charge_mah / st.battery_capacity_mah * 100.0);
            if check_pose_at.is_some_and(|t| lp.t_ms >= t) {
                check_pose_at = None;
                let odo = core.pose();
                let d = (truth.x_mm - odo.x_mm).hypot(truth.y_mm - odo.y_mm);
                let a = emss_engine::geometry::normalize_deg(truth.heading_deg - odo.heading_deg).abs();
                sustain.pose_error_after_dock.push((d, a));
            }
            if coverage_2h_trail.is_none() && lp.t_ms >= 7_200_000.0 {
                coverage_2h_trail = Some(true_trail.len());
            }
        }
        was_charging = charging;
        max_cmd = max_cmd.max(cmd.left_mm_s.abs()).max(cmd.right_mm_s.abs());
        if emu.map().disc_collides(truth.x_mm, truth.y_mm, OVERLAP_RADIUS_MM) {
            overlap_steps += 1;
        }
        for (m, p) in nav_min.iter_mut().zip(&nav_points) {
            *m = m.min((Vector2::new(truth.x_mm, truth.y_mm) - p).norm());
        }
        on_step(&TraceRow {
            t_ms: lp.t_ms,
            true_pose: truth,
            odo_pose: core.pose(),
            left_mm_s: cmd.left_mm_s,
            right_mm_s: cmd.right_mm_s,
            battery_mah: st.battery_charge_mah,
            charging_sources: u8::from(st.internal_charger_available) | (u8::from(st.home_base_available) << 1),
            oi_mode: st.mode.code(),
        });
        keep(&mut true_trail, truth);
        keep(&mut odo_trail, core.pose());
        if steps % POSE_ERROR_EVERY_STEPS == 0 {
            pose_errors.record(truth, core.pose(), core.position_uncertainty());
        }
        steps += 1;

        state = core.tasks().state(id).cloned().unwrap_or(TaskState::Waiting);
        matches!(state, TaskState::Finished | TaskState::Failed(_) | TaskState::Interrupted(_))
    });
    // Let the stop command reach the wheels and the robot come to rest before the final pose.
    for _ in 0..4 {
        lp.step();
    }
    if check_pose_at.is_some() {
        // Docked just before the end: let the re-anchor land, then measure.
        lp.run_ms(1000.0, |_| {});
        let (truth, odo) = (lp.emu.true_pose(), lp.core.pose());
        let d = (truth.x_mm - odo.x_mm).hypot(truth.y_mm - odo.y_mm);
        let a = emss_engine::geometry::normalize_deg(truth.heading_deg - odo.heading_deg).abs();
        sustain.pose_error_after_dock.push((d, a));
    }
    if let Some(mut tap) = lp.tap.take() {
        tap.finish(lp.t_ms, &mut lp.core).map_err(HeadlessError::Record)?;
    }
    let ClosedLoop { emu, core, t_ms, .. } = lp;
    pose_errors.record(emu.true_pose(), core.pose(), core.position_uncertainty());
    let eval_cell_mm = emu.map().mm_per_px().max(EVAL_CELL_MIN_MM);
    sustain.docked = emu.state().docked;
    true_trail.push(emu.true_pose());
    odo_trail.push(core.pose());
    let figures = core.tasks().figures(id).unwrap_or(serde_json::Value::Null);
    let stop_reason = match &state {
        TaskState::Finished => figures
            .get("finished_reason")
            .and_then(|r| r.as_str())
            .map_or_else(|| "finished".to_string(), |r| r.to_string()),
        TaskState::Interrupted(r) => format!("interrupted: {r}"),
        TaskState::Failed(r) => format!("failed: {r}"),
        TaskState::Waiting | TaskState::Running => format!("simulated-time budget reached: --max-sim-s {} s", opts.max_sim_s),
    };
    let robot_map = core.tasks().exploration_map(id).cloned();
    // The judge's side: the robot's map against the ground truth, which the robot never read.
    let radius = core.config().f64(emss_engine::config::keys::ROBOT_RADIUS_MM);
    let exploration = robot_map
        .as_ref()
        .map(|m| exploration_figures(emu.map(), opts.start, odom_start, m, &true_trail, radius, eval_cell_mm));
    if let (Some(n), Some(m), Some(world)) = (coverage_2h_trail, robot_map.as_ref(), eval_map.as_ref()) {
        // The sweep after 2 h: the true path up to then, scored as the whole run is.
        let f = exploration_figures(world, opts.start, odom_start, m, &true_trail[..n.max(1)], radius, eval_cell_mm);
        sustain.swept_coverage_2h = Some(f.swept_coverage);
    }
    sustain.dock_attempts = figures
        .get("dock_attempts")
        .or_else(|| figures.get("attempts"))
        .and_then(|v| v.as_u64())
        .unwrap_or(0);
    Ok(RunResult {
        task: opts.task.clone(),
        model: opts.model,
        finished: state == TaskState::Finished,
        state,
        sim_s: t_ms / 1000.0,
        wall_s: None,
        path_mm: emu.path_mm(),
        collisions: emu.collisions(),
        overlap_steps,
        final_pose: emu.true_pose(),
        final_tracked_pose: core.pose(),
        max_command_mm_s: max_cmd,
        nav_min_distance_mm: nav_min,
        figures,
        stop_reason,
        exploration,
        pose_error: pose_errors.figures(),
        localisation: core.localisation(),
        robot_map,
        odo_trail,
        sustain: watch_power.then_some(sustain),
    })
}

/// The task's parameters as the wasm Core's `add_task` takes them: `{ name: text }`, every `nav`
/// (and the extra points) joined into one `x,y;x,y` list in their order.
fn task_params_json(params: &[(String, String)], nav: &[Vector2<f64>]) -> String {
    let mut obj = serde_json::Map::new();
    let mut points: Vec<String> = params.iter().filter(|(k, _)| k == "nav").map(|(_, v)| v.clone()).collect();
    points.extend(nav.iter().map(|p| format!("{},{}", p.x, p.y)));
    for (k, v) in params.iter().filter(|(k, _)| k != "nav") {
        obj.insert(k.clone(), serde_json::Value::String(v.clone()));
    }
    if !points.is_empty() {
        obj.insert("nav".into(), serde_json::Value::String(points.join(";")));
    }
    serde_json::Value::Object(obj).to_string()
}

/// Parses `x_mm,y_mm,heading_deg`.
pub fn parse_start(text: &str) -> Result<Pose, HeadlessError> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let bad = || HeadlessError::Start(format!("{text:?} is not x_mm,y_mm,heading_deg (three finite numbers)"));
    if parts.len() != 3 {
        return Err(bad());
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = p.parse::<f64>().map_err(|_| bad())?;
        if !slot.is_finite() {
            return Err(bad());
        }
    }
    Ok(Pose { x_mm: v[0], y_mm: v[1], heading_deg: v[2] })
}

#[cfg(test)]
mod tests;
