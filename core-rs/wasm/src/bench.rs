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
