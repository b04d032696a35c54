//! Closed loop: Spline Discovery with its coverage sweep (`spline_discovery.sweep_planner = coverage`,
//! the default) drives the emulated Create through the OI bytes on the bundled turtlebot3_world plan
//! (19 m² of sweepable floor between nine pillars), noise off, and is scored against the ground truth
//! (`emss_sim::metrics`, the true path): it must sweep a stated share of the floor, end by itself and
//! never overlap a wall, and sweep clearly more than the report's cut-level planner does in its sweep.

use emss_engine::geometry::Pose;
use emss_sim::headless::{run, RunOptions, RunResult};

const TURTLEBOT_PNG: &[u8] = include_bytes!("../../../public/maps/turtlebot3_world.png");

fn sweep_with(planner: &str) -> RunResult {
    let mut o = RunOptions::new("spline-discovery", Pose { x_mm: 2425.0, y_mm: 2375.0, heading_deg: 0.0 });
    o.noise = false;
    o.seed = 1;
    o.max_sim_s = 7200.0;
    o.settings = vec![("spline_discovery.sweep_planner".into(), planner.into())];
    let r = run(TURTLEBOT_PNG, 50.0, &o, &mut |_| {}).expect("a headless run");
    let f = r.exploration.expect("exploration figures");
    eprintln!("{planner}: {:.0} s, swept {:.3}, mapped {:.3}, path {:.0} m (bound {:.0} m), {} collisions, {} overlap steps — {}", r.sim_s, f.swept_coverage, f.mapped_coverage, r.path_mm / 1000.0, f.sweep_lower_bound_mm / 1000.0, r.collisions, r.overlap_steps, r.stop_reason);
    r
}

#[test]
fn the_coverage_sweep_covers_the_small_plan_and_never_overlaps_a_wall() {
    // Measured (noise off, seed 1): coverage swept 0.928 in 1115 s, path 172 m (2.9 × the bound,
    // the mapping phase included), 18 bumper contacts, 0 overlap steps; the cut-level sweep 0.80.
    let cov = sweep_with("coverage");
    let f = cov.exploration.unwrap();
    assert!(cov.finished, "{}", cov.stop_reason);
    assert!(cov.stop_reason.contains("coverage plan"), "the coverage plan ends it: {}", cov.stop_reason);
    assert_eq!(cov.overlap_steps, 0, "the true body never overlaps a wall");
    assert!(f.swept_coverage >= 0.90, "swept {:.3}", f.swept_coverage);
    assert_eq!(cov.figures["sweep_pass"], "missed", "all three passes ran: {}", cov.figures);
    let cut = sweep_with("cut_level");
    let g = cut.exploration.unwrap();
    assert!(f.swept_coverage >= g.swept_coverage + 0.05, "coverage {:.3} vs cut level {:.3}", f.swept_coverage, g.swept_coverage);
}
