//! Autonomous exploration, headless: Spline Discovery (report 4.7) maps a bundled floor plan through
//! the real OI bytes for ten simulated minutes, and the run is scored against the ground truth.
//!
//! `cargo run --release --example explore_room [-- spline-discovery|frontier|discovery]`

use emss_engine::geometry::Pose;
use emss_sim::headless::{run, RunOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let task = std::env::args().nth(1).unwrap_or_else(|| "spline-discovery".into());
    let map = include_bytes!("../../../public/maps/turtlebot3_world.png");
    let mut opts = RunOptions::new(&task, Pose { x_mm: 2425.0, y_mm: 2375.0, heading_deg: 90.0 });
    opts.noise = true;
    opts.max_sim_s = 600.0;
    let result = run(map, 50.0, &opts, &mut |_| {})?;
    println!("{task}: {} after {:.0} s, {:.1} m driven, {} collisions", result.stop_reason, result.sim_s, result.path_mm / 1000.0, result.collisions);
    if let Some(f) = result.exploration {
        println!("swept {:.2}, mapped {:.2}, map accuracy {:.2}", f.swept_coverage, f.mapped_coverage, f.map_accuracy);
    }
    Ok(())
}
