//! Wheel splines (report 4.5.1): the navigation curve through way points, one wheel node per tick,
//! and the left/right wheel speeds that drive it within the Create's ±500 mm/s.
//!
//! `cargo run --example spline_path`

use emss_engine::navigation::{NavigationSettings, WheelSplines};
use nalgebra::Vector2;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let points = [(0.0, 0.0), (1000.0, 0.0), (1500.0, -500.0), (1000.0, -1000.0), (0.0, -1000.0)].map(|(x, y)| Vector2::new(x, y));
    let settings = NavigationSettings { target_speed_mm_s: 250.0, ..NavigationSettings::default() };
    let splines = WheelSplines::build(&points, settings)?;
    let speeds = splines.speeds();
    let top = speeds.iter().map(|w| w.left_mm_s.abs().max(w.right_mm_s.abs())).fold(0.0, f64::max);
    println!("path {:.0} mm in {} ticks of {} ms; fastest wheel {top:.0} mm/s", splines.path_length_mm(), splines.tick_count(), settings.interval_ms);
    for (tick, w) in speeds.iter().enumerate().step_by(5) {
        println!("tick {tick:3}: left {:6.1} mm/s, right {:6.1} mm/s", w.left_mm_s, w.right_mm_s);
    }
    Ok(())
}
