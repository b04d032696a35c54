//! Drive a 1 m square with the Test Move task: the Core commands the emulated Create through the
//! real OI bytes, and the emulator's true pose is compared with the tracked one.
//!
//! `cargo run --example drive_square [-- --noise]`

use emss_engine::geometry::Pose;
use emss_engine::tasks::TaskState;
use emss_sim::fixture::ClosedLoop;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let noise = std::env::args().any(|a| a == "--noise");
    let start = Pose { x_mm: 1500.0, y_mm: 2000.0, heading_deg: 0.0 };
    let mut lp = ClosedLoop::at(start).noise(noise).build()?;
    lp.start_streaming();
    let params = [("pattern", "square"), ("size_mm", "1000"), ("speed_mm_s", "200")].map(|(k, v)| (k.to_string(), v.to_string()));
    let id = lp.core.add_task("test-move", &params, &[])?;
    lp.core.tasks_mut().start();
    lp.run_until(120_000.0, |lp| !matches!(lp.core.tasks().state(id), Some(TaskState::Running | TaskState::Waiting)));
    let (t, o) = (lp.true_pose(), lp.tracked_pose());
    println!("task state: {:?} after {:.1} s", lp.core.tasks().state(id), lp.t_ms / 1000.0);
    println!("true    ({:7.1}, {:7.1}) mm, {:6.1}°", t.x_mm, t.y_mm, t.heading_deg);
    println!("tracked ({:7.1}, {:7.1}) mm, {:6.1}°", o.x_mm, o.y_mm, o.heading_deg);
    println!("end point error {:.1} mm from the start", ((t.x_mm - start.x_mm).powi(2) + (t.y_mm - start.y_mm).powi(2)).sqrt());
    Ok(())
}
