//! Benchmark entry points for `npm run bench`: the JS side times `bench_run` with performance.now().
//! Only with the crate's `bench` feature: bench.mjs builds that module on its own, so the app's
//! module carries neither these exports nor emss-sim.

use wasm_bindgen::prelude::*;

/// Names of all workloads, in print order.
#[wasm_bindgen]
pub fn bench_names() -> Vec<String> {
    emss_sim::bench::workloads().iter().map(|w| w.name.to_string()).collect()
}

/// Runs `iterations` iterations of the named workload; returns the sum of their results.
#[wasm_bindgen]
pub fn bench_run(name: &str, iterations: u32) -> Result<f64, JsError> {
    let w = emss_sim::bench::find(name).ok_or_else(|| JsError::new(&format!("unknown benchmark '{name}'")))?;
    Ok((0..iterations).map(|_| (w.run)()).sum())
}

#[wasm_bindgen]
extern "C" {
    /// The host's clock (browsers and Node have `performance.now()`).
    #[wasm_bindgen(js_namespace = performance, js_name = now)]
    fn performance_now() -> f64;
}

/// The Core's step times during exploration on nav2_depot (`emss_sim::bench::tick_budget`), timed in
/// WASM with the host's clock: one JSON object, as `emss-bench --ticks` prints natively.
#[wasm_bindgen]
pub fn bench_ticks(task: &str, sim_s: f64) -> Result<String, JsError> {
    let task: &'static str = match task {
        "spline-discovery" => "spline-discovery",
        "frontier" => "frontier",
        "mission" => "mission",
        other => return Err(JsError::new(&format!("bench_ticks: task '{other}' is not spline-discovery, frontier or mission"))),
    };
    let mut now = performance_now;
    let t = emss_sim::bench::tick_budget::exploration_tick_times(task, sim_s, &mut now).map_err(|e| JsError::new(&e))?;
    serde_json::to_string(&t).map_err(|e| JsError::new(&e.to_string()))
}
