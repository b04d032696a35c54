//! A Home Base in another room, behind the wall the robot stands at, with the robot's map wrong about
//! where the door is (as a drifted map is): the way the map gives runs into the wall, and the search
//! has to leave the room by the real door to find the beams. Success is the emulator's contact state.

use emss_emulator::physical::PhysicalMap;
use emss_engine::geometry::Pose;
use emss_engine::maps::blob::{FORMAT_VERSION, MAGIC, SECTIONS};
use emss_engine::maps::exploration::{Cell, ExplorationMap};
use emss_engine::maps::heat::HeatMap;
use emss_sim::fixture::ClosedLoop;

const MM_PER_PX: f64 = 20.0;
/// Two 4 m × 5 m rooms side by side, x 40…3980 and 4060…7960 mm, y 40…4960 mm.
const WIDTH_MM: f64 = 8000.0;
const HEIGHT_MM: f64 = 5000.0;
const WALL_X_MM: (f64, f64) = (3980.0, 4060.0);
/// The real door in the wall between them, at its far end from the base (y, mm).
const DOOR_Y_MM: (f64, f64) = (3900.0, 4700.0);
/// Where the robot's map has the door instead: straight between the robot and the base.
const MAPPED_DOOR_Y_MM: (f64, f64) = (700.0, 1500.0);
/// On the east face of the wall between the rooms, beams east into the east room.
const BASE: Pose = Pose { x_mm: 4080.0, y_mm: 1000.0, heading_deg: 0.0 };
const START: Pose = Pose { x_mm: 2000.0, y_mm: 1000.0, heading_deg: 0.0 };

fn wall_at(x: f64, y: f64, door: (f64, f64)) -> bool {
    let outer = x < 40.0 || y < 40.0 || x > WIDTH_MM - 40.0 || y > HEIGHT_MM - 40.0;
    let between = x > WALL_X_MM.0 && x < WALL_X_MM.1 && !(y > door.0 && y < door.1);
    outer || between
}

fn two_rooms() -> PhysicalMap {
    let (w, h) = ((WIDTH_MM / MM_PER_PX) as u32, (HEIGHT_MM / MM_PER_PX) as u32);
    let mut rgba = vec![0u8; (w * h * 4) as usize];
    for row in 0..h {
        for col in 0..w {
            let (x, y) = ((f64::from(col) + 0.5) * MM_PER_PX, (f64::from(row) + 0.5) * MM_PER_PX);
            if wall_at(x, y, DOOR_Y_MM) {
                rgba[((row * w + col) * 4 + 3) as usize] = 255;
            }
        }
    }
    PhysicalMap::from_rgba(w, h, &rgba, MM_PER_PX).expect("a valid plan")
}

/// The robot's map of both rooms, right but for the door: drawn where `MAPPED_DOOR_Y_MM` says.
fn mapped_with_the_door_elsewhere(cell_mm: f64) -> ExplorationMap {
    let mut m = ExplorationMap::new(cell_mm).expect("cell size");
    let (cols, rows) = ((WIDTH_MM / cell_mm) as i32, (HEIGHT_MM / cell_mm) as i32);
    for r in 0..rows {
        for c in 0..cols {
            let (x, y) = ((f64::from(c) + 0.5) * cell_mm, (f64::from(r) + 0.5) * cell_mm);
            // A wall cell wherever a wall passes through the cell, as the map draws walls.
            let half = cell_mm / 2.0;
            let wall = [(-half, 0.0), (half, 0.0), (0.0, -half), (0.0, half), (0.0, 0.0)]
                .iter()
                .any(|&(dx, dy)| wall_at(x + dx, y + dy, MAPPED_DOOR_Y_MM));
            m.set(c, r, if wall { Cell::Obstacle } else { Cell::Open });
        }
    }
    m
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 { (c >> 1) ^ 0xEDB8_8320 } else { c >> 1 };
        }
    }
    !c
}

/// A map blob (`maps::blob`'s layout) with an empty heat map and `robot_map`.
fn blob(heat_cell_mm: f64, robot_map: &ExplorationMap) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&SECTIONS.to_le_bytes());
    HeatMap::new(heat_cell_mm).expect("cell size").write_blob(&mut out);
    robot_map.write_blob(&mut out);
    let c = crc32(&out);
    out.extend_from_slice(&c.to_le_bytes());
    out
}

/// Docks from the west room with the map's door misplaced; true once on the contacts, within
/// `max_s` simulated seconds, and the dock task's figures.
fn dock_through_the_real_door(seed: u64, max_s: f64) -> (bool, serde_json::Value) {
    let mut lp = ClosedLoop::at(START)
        .map(two_rooms())
        .dock(Some(BASE))
        .noise(true)
        .seed(seed)
        .settings(serde_json::json!({ "home_base.pose": format!("{},{},{}", BASE.x_mm, BASE.y_mm, BASE.heading_deg) }))
        .build()
        .unwrap();
    lp.start_streaming();
    let map = mapped_with_the_door_elsewhere(lp.core.exploration().map().cell_mm());
    lp.core.import_maps(&blob(lp.core.heat().cell_mm(), &map)).expect("the map imports");
    let id = lp.core.add_task("dock", &[], &[]).unwrap();
    lp.core.tasks_mut().start();
    let mut bodies_overlapped = false;
    let docked = lp.run_until(max_s * 1000.0, |lp| {
        let p = lp.true_pose();
        bodies_overlapped |= wall_at(p.x_mm, p.y_mm, DOOR_Y_MM);
        lp.emu.state().docked
    });
    assert!(!bodies_overlapped, "the robot's centre never inside a wall");
    let figures = lp.core.tasks().figures(id).unwrap_or_default();
    (docked, figures)
}

#[test]
fn a_base_in_the_other_room_is_found_through_the_real_door_when_the_map_has_it_elsewhere() {
    for seed in [1, 2] {
        let (docked, figures) = dock_through_the_real_door(seed, 900.0);
        eprintln!("seed {seed}: {figures}");
        assert!(docked, "seed {seed}: not on the contacts within 15 min: {figures}");
    }
}
