//! What recording costs (`emss-bench --record`): an hour of exploration on nav2_depot (noise on) is
//! recorded to a file, and each step's Core work (its bytes in, then `tick`) is timed beside the
//! recorder's share of that step on the Core's thread (handing over the rx/tick/tx bytes, the 4 Hz
//! snapshot, the 30 s robot map), in
//! the same run; the overhead is the recorder's time over the Core's, both as the Core's thread's CPU
//! time (the caller's clock), less what reading the clock costs.

use super::Recorder;
use crate::fixture::{ClosedLoop, LoopTap};
use emss_emulator::physical::PhysicalMap;
use emss_engine::geometry::Pose;

const DEPOT_PNG: &[u8] = include_bytes!("../../../../public/maps/nav2_depot.png");
const DEPOT_START: Pose = Pose { x_mm: 14675.0, y_mm: 7475.0, heading_deg: 0.0 };

#[derive(Debug, Clone, serde::Serialize)]
pub struct RecordingCost {
    pub task: String,
    pub sim_s: f64,
    pub file_bytes: u64,
    /// The file's size scaled to one hour of recording, MB (10^6 bytes).
    pub mb_per_hour: f64,
    /// The Core's own work per step (bytes in + tick), ms, mean.
    pub core_ms_per_step: f64,
    /// The recorder's work per step (its tap calls), ms, mean.
    pub record_ms_per_step: f64,
    /// Of that: the bytes and ticks (`/serial/*`, `/core/tick`), the rest being the 4 Hz snapshot,
    /// poses and log and the 30 s maps, ms per step.
    pub journal_ms_per_step: f64,
    /// The slowest step's recorder work, ms (a maps step).
    pub record_max_ms: f64,
    /// record / core, percent.
    pub overhead_percent: f64,
}

/// Records `task` for `sim_s` simulated seconds to `path`, timing with `now_ms`.
pub fn recording_cost(task: &str, sim_s: f64, path: &std::path::Path, now_ms: &mut dyn FnMut() -> f64) -> Result<RecordingCost, String> {
    let map = PhysicalMap::from_png(DEPOT_PNG, 50.0).map_err(|e| e.to_string())?;
    let builder = ClosedLoop::at(DEPOT_START).map(map).noise(true).seed(1);
    let config = builder.core_config();
    let mut lp = builder.build().map_err(|e| e.to_string())?;
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rec = Recorder::new(std::io::BufWriter::new(file), &config, "emss-bench", Some("nav2_depot"))?;
    let bytes = lp.core.startup_bytes();
    rec.input(0.0, "startup_bytes", serde_json::json!([]));
    rec.tx(0.0, &bytes);
    lp.emu.write(&bytes);
    lp.core.add_task(task, &[("max_s".into(), format!("{sim_s}"))], &[]).map_err(|e| e.to_string())?;
    lp.core.tasks_mut().start();
    rec.input(0.0, "add_task", serde_json::json!([task, format!("{{\"max_s\":\"{sim_s}\"}}")]));
    rec.input(0.0, "start_tasks", serde_json::json!([]));
    let steps = (sim_s * 1000.0 / crate::fixture::STEP_MS) as usize;
    // What reading the clock itself costs, taken off every interval below.
    let clock_ms = {
        let (t0, mut last) = (now_ms(), 0.0);
        for _ in 0..10_000 {
            last = now_ms();
        }
        (last - t0) / 10_000.0
    };
    let (mut core_ms, mut rec_ms, mut journal_ms, mut max_ms) = (0.0, 0.0, 0.0, 0.0f64);
    for _ in 0..steps {
        let (from_robot, t) = lp.advance_robot();
        let a = now_ms();
        rec.rx(t, &from_robot);
        rec.tick(t);
        let b = now_ms();
        lp.core.on_serial_bytes(&from_robot);
        let to_robot = lp.core.tick(t);
        let c = now_ms();
        rec.tx(t, &to_robot);
        let c2 = now_ms();
        rec.observe(t, &mut lp.core, &lp.emu);
        let d = now_ms();
        lp.emu.write(&to_robot);
        core_ms += (c - b - clock_ms).max(0.0);
        let r = (b - a - clock_ms).max(0.0) + (d - c - 2.0 * clock_ms).max(0.0);
        rec_ms += r;
        journal_ms += (b - a - clock_ms).max(0.0) + (c2 - c - clock_ms).max(0.0);
        max_ms = max_ms.max(r);
    }
    rec.finish(lp.t_ms, &mut lp.core)?;
    let file_bytes = std::fs::metadata(path).map_err(|e| e.to_string())?.len();
    let n = steps.max(1) as f64;
    Ok(RecordingCost {
        task: task.into(),
        sim_s,
        file_bytes,
        mb_per_hour: file_bytes as f64 / 1e6 * 3600.0 / sim_s,
        core_ms_per_step: core_ms / n,
        record_ms_per_step: rec_ms / n,
        journal_ms_per_step: journal_ms / n,
        record_max_ms: max_ms,
        overhead_percent: 100.0 * rec_ms / core_ms.max(1e-9),
    })
}
