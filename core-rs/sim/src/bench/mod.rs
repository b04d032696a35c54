//! Benchmark workloads, shared by the native `emss-bench` binary and the WASM build, so that both run
//! the very same code and `npm run bench` can compare them. Timing is done by the caller.

pub mod navigation;
pub mod emulator;
pub mod explore;
pub mod localisation;
pub mod oi;
pub mod tasks;
pub mod tick_budget;

/// One named workload. `run` does one iteration and returns a value derived from the work, so the
/// optimiser cannot drop it. `unit` says what one iteration is (for the printed table).
#[derive(Clone, Copy)]
pub struct Workload {
    pub name: &'static str,
    pub unit: &'static str,
    pub run: fn() -> f64,
}

/// Every workload, in the order they are printed.
pub fn workloads() -> Vec<Workload> {
    let mut all = Vec::new();
    all.extend(navigation::workloads());
    all.extend(emulator::workloads());
    all.extend(oi::workloads());
    all.extend(tasks::workloads());
    all.extend(localisation::workloads());
    all
}

pub fn find(name: &str) -> Option<Workload> {
    workloads().into_iter().find(|w| w.name == name)
}
