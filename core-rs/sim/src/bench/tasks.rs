//! Task workloads: headless runs of the Core against the emulated Create (through the OI bytes) on
//! the bundled TurtleBot3 world. One iteration = one run; the returned value is the simulated
//! seconds it covered, so `simulated s / wall s` is the harness's division.

use super::Workload;
use emss_engine::geometry::Pose;
use crate::headless::{run, RunOptions};
use nalgebra::Vector2;

const MAP_PNG: &[u8] = include_bytes!("../../../../public/maps/turtlebot3_world.png");
const MAP_MM_PER_PX: f64 = 50.0;
/// The map's listed start (index.json): a free spot between the pillars.
const START: Pose = Pose { x_mm: 2425.0, y_mm: 2375.0, heading_deg: 90.0 };

fn sim_s(opts: &RunOptions) -> f64 {
    match run(MAP_PNG, MAP_MM_PER_PX, opts, &mut |_| {}) {
        Ok(r) => r.sim_s,
        Err(_) => f64::NAN,
    }
}

/// Spline Navigation up the corridor between the pillars, with noise (seeded), 10 simulated s.
fn spline_navigation_10s() -> f64 {
    let mut o = RunOptions::new("spline-navigation", START);
    o.nav = vec![Vector2::new(2425.0, 1900.0), Vector2::new(2380.0, 1200.0), Vector2::new(2450.0, 700.0)];
    o.noise = true;
    o.seed = 11;
    o.max_sim_s = 10.0;
    sim_s(&o)
}

/// Discovery bounce with noise (seeded), 10 simulated s.
fn discovery_10s() -> f64 {
    let mut o = RunOptions::new("discovery", START);
    o.noise = true;
    o.seed = 11;
    o.max_sim_s = 10.0;
    sim_s(&o)
}

pub fn workloads() -> Vec<Workload> {
    vec![
        Workload { name: "sim_spline_navigation_10s", unit: "simulated s", run: spline_navigation_10s },
        Workload { name: "sim_discovery_10s", unit: "simulated s", run: discovery_10s },
    ]
}

#[cfg(test)]
mod tests {
    #[test]
    fn workloads_run_and_cover_their_simulated_time() {
        for w in super::workloads() {
            let s = (w.run)();
            assert!(s > 5.0 && s <= 10.1, "{}: {s}", w.name);
        }
    }
}
