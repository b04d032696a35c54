//! Emulator workloads: simulated steps per second with a full group-6 stream, the way the browser's
//! Web Worker and `emss-sim` run it. Fixed inputs, so native and WASM do exactly the same work.

use std::sync::OnceLock;

use super::Workload;
use emss_emulator::{EmulatedCreate, EmulatorConfig};
use emss_engine::geometry::Pose;
use emss_emulator::physical::PhysicalMap;

pub fn workloads() -> Vec<Workload> {
    vec![
        Workload { name: "emulator_1000_steps_group6", unit: "1000 steps of 15 ms, group-6 stream, driving", run: emulator_1000_steps_group6 },
        Workload { name: "physical_map_10000_ray_casts", unit: "10000 IR-range ray casts", run: physical_map_10000_ray_casts },
    ]
}

/// The bundled turtlebot3_world map (113 × 104 px at 50 mm/px), decoded once.
fn bundled_map() -> &'static PhysicalMap {
    static MAP: OnceLock<PhysicalMap> = OnceLock::new();
    MAP.get_or_init(|| {
        PhysicalMap::from_png(include_bytes!("../../../../public/maps/turtlebot3_world.png"), 50.0)
            .unwrap_or_else(|_| PhysicalMap::test_room())
    })
}

/// Start point from public/maps/index.json (≥ 400 mm clearance).
const START: Pose = Pose { x_mm: 2425.0, y_mm: 2375.0, heading_deg: 0.0 };

/// Start, Full, stream group 6, then 1000 × 15 ms of driving that changes every 1.5 s: the robot runs
/// into the map's obstacles, backs off, turns and arcs — collision search included. Returns the
/// bytes sent plus the path, so the work cannot be optimised away.
fn emulator_1000_steps_group6() -> f64 {
    drive_1000_steps().map(|(v, _)| v).unwrap_or(0.0)
}

fn drive_1000_steps() -> Option<(f64, EmulatedCreate)> {
    let config = EmulatorConfig { start: START, seed: 6, noise: true, ..EmulatorConfig::default() };
    let mut emu = EmulatedCreate::new(bundled_map().clone(), config).ok()?;
    emu.write(&[128, 132, 148, 1, 6]);
    let moves: [[u8; 5]; 4] = [
        [145, 0x01, 0x90, 0x01, 0x90], // straight at 400: 600 mm, farther than the start's clearance
        [145, 0xFF, 0x38, 0xFF, 0x38], // back at 200
        [145, 0x00, 0x96, 0xFF, 0x6A], // turn in place, 150
        [145, 0x01, 0x2C, 0x00, 0xC8], // right 300, left 200: a left arc
    ];
    let mut bytes_out = 0usize;
    for step in 0..1000usize {
        if step % 100 == 0 {
            emu.write(&moves[(step / 100) % moves.len()]);
        }
        bytes_out += emu.advance(15.0).len();
    }
    Some((bytes_out as f64 + emu.path_mm(), emu))
}

/// The range finder's query: 10000 casts from a grid of free points in every direction.
fn physical_map_10000_ray_casts() -> f64 {
    let map = bundled_map();
    let mut sum = 0.0;
    for i in 0..10_000u32 {
        let x = 1000.0 + f64::from(i % 100) * 30.0;
        let y = 1000.0 + f64::from(i / 100) * 30.0;
        let heading = f64::from(i) * 7.3;
        sum += map.ray_cast(x, y, heading, 875.0).unwrap_or(875.0);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn workloads_do_real_work() {
        // A group-6 frame is 56 bytes; 1000 steps of 15 ms send 1000 of them.
        let v = emulator_1000_steps_group6();
        assert!((56_000.0..56_000.0 + 15.0 * 500.0).contains(&v), "{v}");
        assert_eq!(emulator_1000_steps_group6(), v, "deterministic");
        assert!(physical_map_10000_ray_casts() > 0.0);
        let (_, emu) = drive_1000_steps().unwrap();
        assert!(emu.collisions() > 0, "the run should exercise the collision search");
    }
}
