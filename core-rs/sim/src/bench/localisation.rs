//! The wall localisation's cost per sensor frame (issue 12: "say its cost"). A robot drives a 4 m
//! square room's diagonal back and forth, turning on the spot at each wall, with the IR range computed
//! analytically from the walls: lines are fitted and landmarks matched as in a run.

use super::Workload;
use emss_engine::geometry::{forward, Pose};
use emss_engine::localisation::{Bumps, LocalisationKind, WallLocaliser};

pub fn workloads() -> Vec<Workload> {
    vec![
        Workload { name: "localisation_10000_frames", unit: "10 000 sensor frames (150 s of stream)", run: localisation_10000_frames },
        Workload { name: "scan_match_10000_frames", unit: "10 000 sensor frames (150 s of stream)", run: scan_match_10000_frames },
        Workload { name: "particles_10000_frames", unit: "10 000 sensor frames (150 s of stream)", run: particles_10000_frames },
    ]
}

const ROOM_MM: f64 = 4000.0;
const RADIUS_MM: f64 = 165.0;

/// IR range from the bumper to the nearest wall straight ahead, if within the sensor's 800 mm.
fn ir_range_mm(p: Pose) -> Option<f64> {
    let d = forward(p.heading_deg);
    let t = [(0.0 - p.x_mm) / d.x, (ROOM_MM - p.x_mm) / d.x, (0.0 - p.y_mm) / d.y, (ROOM_MM - p.y_mm) / d.y]
        .into_iter()
        .filter(|t| t.is_finite() && *t > 0.0)
        .fold(f64::INFINITY, f64::min);
    let r = t - RADIUS_MM;
    (r <= 800.0).then_some(r.max(0.0))
}

fn localisation_10000_frames() -> f64 {
    drive(WallLocaliser::new(RADIUS_MM, true))
}

/// The same drive through `tracker.localisation = scan-match`: the wall lines and a point-to-line match
/// of the hit window every 200 mm of progress.
fn scan_match_10000_frames() -> f64 {
    drive(WallLocaliser::for_kind(LocalisationKind::ScanMatch, RADIUS_MM).expect("a localiser"))
}

/// The same drive through `tracker.localisation = particles`: the wall lines and the 256-particle cloud
/// weighed by every IR reading 20 mm from the last.
fn particles_10000_frames() -> f64 {
    drive(WallLocaliser::for_kind(LocalisationKind::Particles, RADIUS_MM).expect("a localiser"))
}

fn drive(mut l: WallLocaliser) -> f64 {
    let mut pose = Pose { x_mm: 1000.0, y_mm: 1000.0, heading_deg: 3.0 };
    let mut sum = 0.0;
    let mut turning = 0u32;
    for _ in 0..10_000 {
        let moved = if turning > 0 {
            turning -= 1;
            pose.heading_deg += 1.5;
            0.0
        } else {
            let step = forward(pose.heading_deg) * 3.0;
            pose.x_mm += step.x;
            pose.y_mm += step.y;
            3.0
        };
        let range = ir_range_mm(pose);
        if turning == 0 && range.is_some_and(|r| r < 150.0) {
            turning = 120; // 180° on the spot
        }
        if let Some(c) = l.observe_frame(pose, moved, range, false, Bumps::default(), None) {
            sum += c.heading_deg + c.dx_mm + c.dy_mm;
        }
    }
    sum + f64::from(l.status().lines) + l.status().scan.map_or(0.0, |s| f64::from(s.matches))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_workload_fits_lines_and_is_deterministic() {
        let a = localisation_10000_frames();
        assert!(a.is_finite() && a >= 2.0, "{a}");
        assert_eq!(a, localisation_10000_frames());
        let m = scan_match_10000_frames();
        assert!(m.is_finite() && m >= 2.0, "{m}");
        let p = particles_10000_frames();
        assert!(p.is_finite() && p >= 2.0, "{p}");
        assert_eq!(p, particles_10000_frames());
    }
}
