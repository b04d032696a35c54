//! The recording's layout, shared with the page's recorder (`web/src/recording/format.ts`): topic
//! names, message encodings, the JSON schemas (the files in `core-rs/sim/recording/`, which the page
//! reads too) and the payloads built for Foxglove's well-known schemas.
//!
//! Frames: Foxglove's world is right-handed with y up, in metres; ours is the floor image's, y down, in
//! millimetres, headings counter-clockwise as seen from above. So x_m = x_mm / 1000, y_m = −y_mm / 1000
//! and the yaw is the heading unchanged (flipping y turns "counter-clockwise on screen" into the usual
//! counter-clockwise about +z).

use emss_engine::brain::{LogEntry, LogLevel};
use emss_engine::geometry::Pose;
use serde_json::{json, Value};

/// Version of the layout below (in `/core/start`'s `format`).
pub const FORMAT_VERSION: u32 = 1;
pub const PROFILE: &str = "emss";

pub const TOPIC_START: &str = "/core/start";
pub const TOPIC_RX: &str = "/serial/rx";
pub const TOPIC_TX: &str = "/serial/tx";
pub const TOPIC_TICK: &str = "/core/tick";
pub const TOPIC_INPUT: &str = "/core/input";
pub const TOPIC_SNAPSHOT: &str = "/core/snapshot";
pub const TOPIC_POSE: &str = "/robot/tracked_pose";
pub const TOPIC_TRUE_POSE: &str = "/emulator/true_pose";
pub const TOPIC_LOG: &str = "/log";
pub const TOPIC_SETTINGS: &str = "/core/settings";
pub const TOPIC_MAP_EXPLORATION: &str = "/maps/exploration";
pub const TOPIC_MAP_HEAT: &str = "/maps/heat";
pub const TOPIC_MAPS_BLOB: &str = "/maps/blob";
/// The page's camera at a low rate (`foxglove.CompressedImage`); headless runs have no camera and
/// register the channel empty, so both writers' files list the same channels.
pub const TOPIC_CAMERA: &str = "/camera/image";

/// Raw serial bytes, exactly as they crossed the wire (no schema).
pub const ENCODING_BYTES: &str = "emss.serial";
/// A tick: f64 `now_ms` then f64 `wall_ms` (NaN: none), little-endian (no schema).
pub const ENCODING_TICK: &str = "emss.tick";
/// The EMSSMAPS blob (`engine/src/maps/blob.rs`; no schema).
pub const ENCODING_MAPS: &str = "emss.maps";

pub const SCHEMA_POSE_IN_FRAME: &str = include_str!("../../recording/foxglove.PoseInFrame.json");
pub const SCHEMA_LOG: &str = include_str!("../../recording/foxglove.Log.json");
pub const SCHEMA_GRID: &str = include_str!("../../recording/foxglove.Grid.json");
pub const SCHEMA_COMPRESSED_IMAGE: &str = include_str!("../../recording/foxglove.CompressedImage.json");
pub const SCHEMA_START: &str = include_str!("../../recording/emss.CoreStart.json");
pub const SCHEMA_INPUT: &str = include_str!("../../recording/emss.CoreInput.json");
pub const SCHEMA_SNAPSHOT: &str = include_str!("../../recording/emss.CoreSnapshot.json");
pub const SCHEMA_SETTINGS: &str = include_str!("../../recording/emss.Settings.json");

/// The snapshot channel's rate and the maps' interval (plus one of each at the end).
pub const SNAPSHOT_EVERY_MS: f64 = 250.0;
pub const MAPS_EVERY_MS: f64 = 30_000.0;

pub const FRAME_ID: &str = "floor";

/// Grids are written with cells at least this large (the heat map's 10 mm cells are pooled 5 × 5,
/// each the most of its block): Foxglove draws them as well, at a 25th of the size. The exact maps are
/// in `/maps/blob`.
pub const GRID_MIN_CELL_MM: f64 = 50.0;

pub fn tick_payload(now_ms: f64, wall_ms: Option<f64>) -> [u8; 16] {
    let mut b = [0u8; 16];
    b[..8].copy_from_slice(&now_ms.to_le_bytes());
    b[8..].copy_from_slice(&wall_ms.unwrap_or(f64::NAN).to_le_bytes());
    b
}

/// `(now_ms, wall_ms)` of a tick payload, or None when it is not 16 bytes.
pub fn parse_tick(b: &[u8]) -> Option<(f64, Option<f64>)> {
    if b.len() != 16 {
        return None;
    }
    let now = f64::from_le_bytes(b[..8].try_into().ok()?);
    let wall = f64::from_le_bytes(b[8..].try_into().ok()?);
    Some((now, wall.is_finite().then_some(wall)))
}

pub fn stamp(log_time_ns: u64) -> Value {
    json!({ "sec": log_time_ns / 1_000_000_000, "nsec": log_time_ns % 1_000_000_000 })
}

/// A pose of ours as `foxglove.PoseInFrame`.
pub fn pose_in_frame(log_time_ns: u64, p: Pose) -> Value {
    let half = p.heading_deg.to_radians() / 2.0;
    json!({
        "timestamp": stamp(log_time_ns),
        "frame_id": FRAME_ID,
        "pose": {
            "position": { "x": p.x_mm / 1000.0, "y": -p.y_mm / 1000.0, "z": 0.0 },
            "orientation": { "x": 0.0, "y": 0.0, "z": half.sin(), "w": half.cos() }
        }
    })
}

/// A log entry as `foxglove.Log` (collisions are warnings, mode changes info).
pub fn log_message(log_time_ns: u64, e: &LogEntry) -> Value {
    let level = match e.level {
        LogLevel::Info | LogLevel::Mode => 2,
        LogLevel::Warning | LogLevel::Collision => 3,
        LogLevel::Error => 4,
    };
    json!({
        "timestamp": stamp(log_time_ns),
        "level": level,
        "message": e.message,
        "name": e.source,
        "file": "",
        "line": 0
    })
}

/// One map of an EMSSMAPS blob: its cell size, bytes per cell and tiles (col, row, cells).
#[derive(Debug, Clone, PartialEq)]
pub struct BlobMap {
    pub tag: [u8; 4],
    pub cell_mm: f64,
    pub channels: usize,
    pub side: usize,
    pub tiles: Vec<(i32, i32, Vec<u8>)>,
}

/// The two maps of a blob the Core exported (its layout is `engine/src/maps/blob.rs`'s); None for a
/// blob that does not read (the Core wrote it, so that is a bug, not the user's).
pub fn parse_maps_blob(b: &[u8]) -> Option<Vec<BlobMap>> {
    let mut at = 12usize;
    if b.get(..8)? != b"EMSSMAPS" {
        return None;
    }
    let sections = u16::from_le_bytes(b.get(10..12)?.try_into().ok()?);
    let mut out = Vec::new();
    for _ in 0..sections {
        let tag: [u8; 4] = b.get(at..at + 4)?.try_into().ok()?;
        let cell_mm = f64::from_le_bytes(b.get(at + 4..at + 12)?.try_into().ok()?);
        let channels = u16::from_le_bytes(b.get(at + 20..at + 22)?.try_into().ok()?) as usize;
        let side = u16::from_le_bytes(b.get(at + 22..at + 24)?.try_into().ok()?) as usize;
        let count = u32::from_le_bytes(b.get(at + 24..at + 28)?.try_into().ok()?) as usize;
        at += 28;
        let cells = channels * side * side;
        let mut tiles = Vec::with_capacity(count);
        for _ in 0..count {
            let col = i32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?);
            let row = i32::from_le_bytes(b.get(at + 4..at + 8)?.try_into().ok()?);
            tiles.push((col, row, b.get(at + 16..at + 16 + cells)?.to_vec()));
            at += 16 + cells;
        }
        out.push(BlobMap { tag, cell_mm, channels, side, tiles });
    }
    Some(out)
}

/// A blob map as `foxglove.Grid`: one field per channel (exploration: `state` 0 unknown, 1 open,
/// 2 seen free, 3 obstacle; heat: `open`, `collision` 0..=255), rows flipped so y points up; None
/// for a map with no tiles.
pub fn grid_message(log_time_ns: u64, m: &BlobMap) -> Option<Value> {
    let (min_c, max_c) = m.tiles.iter().fold((i32::MAX, i32::MIN), |(a, b), t| (a.min(t.0), b.max(t.0)));
    let (min_r, max_r) = m.tiles.iter().fold((i32::MAX, i32::MIN), |(a, b), t| (a.min(t.1), b.max(t.1)));
    if m.tiles.is_empty() {
        return None;
    }
    let side = m.side;
    let pool = ((GRID_MIN_CELL_MM / m.cell_mm).ceil() as usize).max(1);
    let cols = ((max_c - min_c + 1) as usize * side).div_ceil(pool);
    let rows = ((max_r - min_r + 1) as usize * side).div_ceil(pool);
    let ch = m.channels;
    let mut data = vec![0u8; cols * rows * ch];
    for (tc, tr, cells) in &m.tiles {
        for c in 0..ch {
            for y in 0..side {
                let our_row = ((*tr - min_r) as usize * side + y) / pool;
                let out_row = rows - 1 - our_row;
                for x in 0..side {
                    let col = ((*tc - min_c) as usize * side + x) / pool;
                    let v = cells[c * side * side + y * side + x];
                    let at = (out_row * cols + col) * ch + c;
                    data[at] = data[at].max(v);
                }
            }
        }
    }
    let names: &[&str] = if &m.tag == b"HEAT" { &["open", "collision"] } else { &["state"] };
    let fields: Vec<Value> = (0..ch)
        .map(|i| json!({ "name": names.get(i).copied().unwrap_or("value"), "offset": i, "type": 1 }))
        .collect();
    let cell_m = m.cell_mm / 1000.0;
    let left_m = f64::from(min_c) * side as f64 * cell_m;
    // The pooled grid's last row may reach past the tiles' bottom edge: its lower-left corner is there.
    let bottom_m = -(f64::from(min_r) * side as f64 * cell_m + (rows * pool) as f64 * cell_m);
    let cell_m = cell_m * pool as f64;
    Some(json!({
        "timestamp": stamp(log_time_ns),
        "frame_id": FRAME_ID,
        "pose": {
            "position": { "x": left_m, "y": bottom_m, "z": 0.0 },
            "orientation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 }
        },
        "column_count": cols,
        "cell_size": { "x": cell_m, "y": cell_m },
        "row_stride": cols * ch,
        "cell_stride": ch,
        "fields": fields,
        "data": base64(&data)
    }))
}

/// Standard base64 with padding (the JSON encoding of Foxglove's `bytes` fields).
pub fn base64(b: &[u8]) -> String {
    use base64::Engine;
    base64::engine::general_purpose::STANDARD.encode(b)
}

/// Inverse of [`base64`]; None for text that is not base64.
pub fn unbase64(s: &str) -> Option<Vec<u8>> {
    use base64::Engine;
    base64::engine::general_purpose::STANDARD.decode(s).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trips_rfc4648_vectors() {
        for (plain, coded) in [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v"), ("foob", "Zm9vYg=="), ("fooba", "Zm9vYmE="), ("foobar", "Zm9vYmFy")] {
            assert_eq!(base64(plain.as_bytes()), coded);
            assert_eq!(unbase64(coded).unwrap(), plain.as_bytes());
        }
    }

    #[test]
    fn heading_90_faces_up_the_screen_which_is_plus_y_in_foxglove() {
        let v = pose_in_frame(0, Pose { x_mm: 1000.0, y_mm: 2000.0, heading_deg: 90.0 });
        let q = &v["pose"]["orientation"];
        let yaw = 2.0 * q["z"].as_f64().unwrap().atan2(q["w"].as_f64().unwrap());
        assert!((yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(v["pose"]["position"]["y"].as_f64(), Some(-2.0));
    }

    #[test]
    fn heat_cells_are_pooled_to_50_mm_keeping_the_most_of_each_block() {
        // A 10-cell tile of 10 mm cells: 2 × 2 pooled cells of 50 mm; one hot cell in our top-right block.
        let mut cells = vec![0u8; 100];
        cells[3 * 10 + 7] = 200; // row 3, col 7: top-right block
        cells[8 * 10 + 1] = 9; // row 8, col 1: bottom-left block
        let m = BlobMap { tag: *b"EXPL", cell_mm: 10.0, channels: 1, side: 10, tiles: vec![(0, 0, cells)] };
        let g = grid_message(0, &m).unwrap();
        assert_eq!(g["column_count"], 2);
        assert_eq!(g["cell_size"]["x"].as_f64(), Some(0.05));
        // Data rows go up: first the bottom row [9, 0], then the top row [0, 200].
        assert_eq!(unbase64(g["data"].as_str().unwrap()).unwrap(), vec![9, 0, 0, 200]);
    }

    #[test]
    fn grid_puts_our_top_row_last_so_y_points_up() {
        // One 2x2 tile at (0, 0): our row 0 = [1, 2], row 1 = [3, 0].
        let m = BlobMap { tag: *b"EXPL", cell_mm: 100.0, channels: 1, side: 2, tiles: vec![(0, 0, vec![1, 2, 3, 0])] };
        let g = grid_message(0, &m).unwrap();
        assert_eq!(unbase64(g["data"].as_str().unwrap()).unwrap(), vec![3, 0, 1, 2]);
        assert_eq!(g["pose"]["position"]["y"].as_f64(), Some(-0.2));
        assert_eq!(g["column_count"], 2);
    }
}
