//! Spline and navigation workloads for `npm run bench` (issue 2, section 7). Inputs are fixed
//! formulas, so native and WASM runs do exactly the same work.

use nalgebra::Vector2;

use super::Workload;
use emss_engine::navigation::{NavigationSettings, WheelSpeedStep, WheelSplines};
use emss_engine::spline::{Kernel, Spline1D};

pub fn workloads() -> Vec<Workload> {
    vec![
        Workload { name: "spline_1000_nodes", unit: "build + 10 evaluations per segment", run: spline_1000_nodes },
        Workload { name: "wheel_splines_100_points", unit: "build + every tick's wheel speeds", run: wheel_splines_100_points },
    ]
}

/// A natural spline through 1000 nodes, solved once, evaluated at 10 points of every segment.
fn spline_1000_nodes() -> f64 {
    let mut s = Spline1D::new(Kernel::Natural);
    for i in 0..1000 {
        let x = i as f64;
        // Deterministic, wiggly, finite: never fails.
        let _ = s.add_node((x * 0.37).sin() * 100.0 + (x * 0.011).cos() * 40.0);
    }
    let mut sum = 0.0;
    for node in 0..s.segment_count() {
        for k in 0..10 {
            sum += s.value(node, k as f64 / 10.0).unwrap_or(0.0);
        }
    }
    sum
}

/// 100 way points on a meandering path (about 60 m), wheel splines at the Create's defaults, then
/// `wheel_speed` for every tick as a task would call it.
fn wheel_splines_100_points() -> f64 {
    let points: Vec<Vector2<f64>> = (0..100)
        .map(|i| {
            let t = i as f64;
            Vector2::new(600.0 * t, 800.0 * (t * 0.7).sin() + 300.0 * (t * 0.23).cos())
        })
        .collect();
    let settings = NavigationSettings { target_speed_mm_s: 300.0, interval_ms: 50.0, ..NavigationSettings::default() };
    let Ok(mut ws) = WheelSplines::build(&points, settings) else {
        return f64::NAN;
    };
    let mut sum = 0.0;
    let mut tick = 0;
    while let WheelSpeedStep::Speeds(s) = ws.wheel_speed(tick, 50.0) {
        sum += s.left_mm_s - s.right_mm_s;
        tick += 1;
    }
    sum + tick as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn workloads_run_and_are_deterministic() {
        for w in workloads() {
            let a = (w.run)();
            assert!(a.is_finite(), "{} gave {a}", w.name);
            assert_eq!(a, (w.run)(), "{}", w.name);
        }
    }
}
