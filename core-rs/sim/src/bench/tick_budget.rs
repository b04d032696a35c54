//! The tick budget: how long one 15 ms step of the Core (its serial bytes in, then `tick`) takes
//! while an exploration task plans on the largest bundled floor plan. Safety (the watchdog, an
//! E-STOP, a cliff) is handled inside `tick`, so a slow tick delays it; the budget is 10 ms.
//! The caller passes the clock (native `Instant`, or `performance.now()` in WASM). Each step is timed
//! in `ROUNDS` identical runs and its least time kept, so a shared machine's other processes do not
//! show up as slow ticks.

use crate::fixture::ClosedLoop;
use emss_emulator::physical::PhysicalMap;
use emss_engine::geometry::Pose;

const DEPOT_PNG: &[u8] = include_bytes!("../../../../public/maps/nav2_depot.png");
const DEPOT_MM_PER_PX: f64 = 50.0;
/// nav2_depot's listed start and Home Base (index.json).
const DEPOT_START: Pose = Pose { x_mm: 14675.0, y_mm: 7475.0, heading_deg: 0.0 };
const DEPOT_BASE: Pose = Pose { x_mm: 18075.0, y_mm: 9125.0, heading_deg: 90.0 };

/// Step times of one run, ms.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TickTimes {
    pub task: &'static str,
    pub steps: usize,
    pub median_ms: f64,
    pub p99_ms: f64,
    pub max_ms: f64,
    /// Simulated time of the slowest step, s.
    pub max_at_s: f64,
    /// How many identical runs each step's time is the least of (the runs are deterministic, so a step
    /// does the same work in each; the least time leaves out the other processes of a shared machine).
    pub rounds: usize,
    /// The slowest step of the first run alone, ms (what a single run measures, preemption included).
    pub max_single_run_ms: f64,
    /// The task's own figure: the most planning work (cell expansions) any one tick did.
    pub max_tick_expansions: Option<u64>,
}

/// Rounds `exploration_tick_times` takes the least of.
pub const ROUNDS: usize = 3;

/// Runs `task` on nav2_depot (noise on, seed 1) for `sim_s` simulated seconds, timing every step's
/// Core work with `now_ms`, `ROUNDS` times; each step's time is its least over the rounds.
pub fn exploration_tick_times(task: &'static str, sim_s: f64, now_ms: &mut dyn FnMut() -> f64) -> Result<TickTimes, String> {
    exploration_tick_times_rounds(task, sim_s, ROUNDS, now_ms)
}

pub fn exploration_tick_times_rounds(task: &'static str, sim_s: f64, rounds: usize, now_ms: &mut dyn FnMut() -> f64) -> Result<TickTimes, String> {
    let rounds = rounds.max(1);
    let mut least: Vec<(f64, f64)> = Vec::new();
    let mut max_single_run_ms = 0.0;
    let mut max_tick_expansions = None;
    for round in 0..rounds {
        let (times, work) = one_run(task, sim_s, now_ms)?;
        if round == 0 {
            max_single_run_ms = times.iter().map(|t| t.1).fold(0.0, f64::max);
            max_tick_expansions = work;
            least = times;
        } else {
            for (l, t) in least.iter_mut().zip(times) {
                l.1 = l.1.min(t.1);
            }
        }
    }
    let (mut max_ms, mut max_at_s) = (0.0, 0.0);
    for &(t, took) in &least {
        if took > max_ms {
            max_ms = took;
            max_at_s = t;
        }
    }
    let mut times: Vec<f64> = least.iter().map(|t| t.1).collect();
    times.sort_by(f64::total_cmp);
    let at = |q: f64| times.get(((times.len() as f64 - 1.0) * q).round() as usize).copied().unwrap_or(0.0);
    Ok(TickTimes { task, steps: times.len(), median_ms: at(0.5), p99_ms: at(0.99), max_ms, max_at_s, rounds, max_single_run_ms, max_tick_expansions })
}

/// One run: (simulated s, ms) of every step, and the task's `max_tick_expansions` figure.
fn one_run(task: &'static str, sim_s: f64, now_ms: &mut dyn FnMut() -> f64) -> Result<(Vec<(f64, f64)>, Option<u64>), String> {
    let map = PhysicalMap::from_png(DEPOT_PNG, DEPOT_MM_PER_PX).map_err(|e| e.to_string())?;
    let mut b = ClosedLoop::at(DEPOT_START).map(map).noise(true).seed(1);
    if task == "mission" {
        // The mission prices its way home on top of the exploration's planning: it needs a base.
        let pose = format!("{},{},{}", DEPOT_BASE.x_mm, DEPOT_BASE.y_mm, DEPOT_BASE.heading_deg);
        b = b.dock(Some(DEPOT_BASE)).settings(serde_json::json!({ "home_base.pose": pose }));
    }
    let mut lp = b.build().map_err(|e| e.to_string())?;
    lp.start_streaming();
    let id = lp.core.add_task(task, &[], &[]).map_err(|e| e.to_string())?;
    lp.core.tasks_mut().start();
    let steps = (sim_s * 1000.0 / crate::fixture::STEP_MS) as usize;
    let mut times = Vec::with_capacity(steps);
    for _ in 0..steps {
        let (from_robot, t) = lp.advance_robot();
        let started = now_ms();
        lp.core.on_serial_bytes(&from_robot);
        let to_robot = lp.core.tick(t);
        let took = now_ms() - started;
        lp.emu.write(&to_robot);
        times.push((t / 1000.0, took));
        if lp.core.tasks().running().is_none() {
            break;
        }
    }
    let work = lp.core.tasks().figures(id).and_then(|f| f["max_tick_expansions"].as_u64().or_else(|| f["explore"]["max_tick_expansions"].as_u64()));
    Ok((times, work))
}
