//! The cost of a whole exploration run (issue 12: a 2-hour run of a 150 m² plan in ≤ 10 s): one
//! headless `emss-sim run` as the benchmarks over many maps and seeds do it, timed with the caller's
//! clock (thread CPU time natively, so other processes on a shared machine do not count), with the
//! run's own figures beside the time, so a faster build that drives differently shows up at once.

use crate::headless::{self, RunOptions};
use emss_engine::geometry::Pose;
use serde::Serialize;

/// One timed run.
#[derive(Debug, Clone, Serialize)]
pub struct ExploreTiming {
    pub map: String,
    pub task: String,
    pub seed: u64,
    /// Simulated time the run lasted (the budget, or less when the task finished), s.
    pub sim_s: f64,
    /// The caller's clock over the run (map loading and the final scoring included), s.
    pub cpu_s: f64,
    pub swept: f64,
    pub mapped: f64,
    pub accuracy: f64,
    pub path_m: f64,
    pub pose_p95_mm: Option<f64>,
    pub stop_reason: String,
}

/// Runs `task` on the floor plan (`png`, `mm_per_px`) from `start`, noise on, for at most `sim_s`
/// simulated seconds, as `emss-sim run --noise on --seed <seed> --max-sim-s <sim_s>` does.
pub fn timed_run(
    map: &str,
    png: &[u8],
    mm_per_px: f64,
    start: Pose,
    task: &str,
    seed: u64,
    sim_s: f64,
    clock_s: &mut dyn FnMut() -> f64,
) -> Result<ExploreTiming, String> {
    let mut opts = RunOptions::new(task, start);
    opts.seed = seed;
    opts.noise = true;
    opts.max_sim_s = sim_s;
    let t0 = clock_s();
    let r = headless::run(png, mm_per_px, &opts, &mut |_| {}).map_err(|e| format!("{map} {task}: {e}"))?;
    let cpu_s = clock_s() - t0;
    let e = r.exploration.as_ref();
    Ok(ExploreTiming {
        map: map.to_string(),
        task: task.to_string(),
        seed,
        sim_s: r.sim_s,
        cpu_s,
        swept: e.map_or(f64::NAN, |e| e.swept_coverage),
        mapped: e.map_or(f64::NAN, |e| e.mapped_coverage),
        accuracy: e.map_or(f64::NAN, |e| e.map_accuracy),
        path_m: r.path_mm / 1000.0,
        pose_p95_mm: r.pose_error.as_ref().map(|p| p.p95_mm),
        stop_reason: r.stop_reason,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The timed run is the headless run: same figures as `headless::run` with the same options, and
    /// the time is the clock's difference over it.
    #[test]
    fn a_timed_run_reports_the_headless_runs_figures_and_the_clocks_time() {
        let png = include_bytes!("../../../../public/maps/turtlebot3_world.png");
        let start = Pose { x_mm: 2425.0, y_mm: 2375.0, heading_deg: 0.0 };
        let mut ticks = 0.0;
        let mut clock = || {
            ticks += 1.5;
            ticks
        };
        let t = timed_run("turtlebot3_world", png, 50.0, start, "frontier", 2, 60.0, &mut clock).unwrap();
        let mut opts = RunOptions::new("frontier", start);
        opts.seed = 2;
        opts.noise = true;
        opts.max_sim_s = 60.0;
        let r = headless::run(png, 50.0, &opts, &mut |_| {}).unwrap();
        let e = r.exploration.unwrap();
        assert_eq!(t.cpu_s, 1.5);
        assert_eq!((t.swept, t.mapped, t.accuracy), (e.swept_coverage, e.mapped_coverage, e.map_accuracy));
        assert_eq!(t.path_m, r.path_mm / 1000.0);
        assert!(t.sim_s > 0.0 && t.sim_s <= 60.1, "{}", t.sim_s);
        assert!(timed_run("x", b"not a png", 50.0, start, "frontier", 1, 60.0, &mut || 0.0).unwrap_err().contains("x frontier"));
    }
}
