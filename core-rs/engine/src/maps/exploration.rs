//! The robot's own map of its environment (issue 6 §1), in the odometry frame of the movement tracker.
//!
//! Every cell is one of four states, written only from what the robot itself senses:
//! - `Open`: the robot's footprint passed over it (the tracked pose, so it drifts with odometry);
//! - `SeenFree`: the forward IR ray passed through it without a hit;
//! - `Obstacle`: a bump contact point, or the IR ray's hit point;
//! - `Unknown`: nothing yet.
//!
//! The map is unbounded (the robot does not know the room's size): cells live in square tiles created
//! on first write. Each tile remembers the map version of its last change so a viewport can redraw only
//! what changed since the version it last drew.

use std::collections::HashMap;


use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::geometry::{forward, Pose};
use super::blob::{check_tile, read_section_header, write_section_header, MapBlobError, Reader, Writer, EXPLORATION_TAG};

/// State of one exploration cell. The discriminants are the bytes `tile_bytes` hands to drawing code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[repr(u8)]
pub enum Cell {
    #[default]
    Unknown = 0,
    Open = 1,
    SeenFree = 2,
    Obstacle = 3,
}

impl Cell {
    /// Open or SeenFree: space the robot has evidence is free.
    pub fn is_free(self) -> bool {
        matches!(self, Cell::Open | Cell::SeenFree)
    }

    pub(crate) fn from_u8(b: u8) -> Cell {
        match b {
            1 => Cell::Open,
            2 => Cell::SeenFree,
            3 => Cell::Obstacle,
            _ => Cell::Unknown,
        }
    }
}

#[derive(Debug, Error, PartialEq)]
pub enum ExplorationError {
    #[error("cell size {0} mm is outside the allowed range {MIN_CELL_MM}..={MAX_CELL_MM} mm")]
    CellSize(f64),
    #[error("{name} = {value} is not a finite number")]
    NotFinite { name: &'static str, value: f64 },
    #[error("{name} = {value} mm is outside the allowed range 0..={max} mm")]
    Length { name: &'static str, value: f64, max: f64 },
}

pub const MIN_CELL_MM: f64 = 5.0;
pub const MAX_CELL_MM: f64 = 1000.0;
/// Longest ray or footprint radius accepted; far beyond any sensor the Create carries, it bounds the
/// work one call can cause.
pub const MAX_REACH_MM: f64 = 20_000.0;
/// Cells per tile side. 32×32 bytes = 1 KiB per tile keeps a 20 m room at 5 cm cells under 200 tiles.
pub const TILE_CELLS: i32 = 32;

#[derive(Debug, Clone)]
struct Tile {
    cells: Vec<u8>,
    version: u64,
}

/// Where a bump contact is placed relative to the robot's heading, per bumper state. The Create's
/// bumper is split in two halves at the front: both pressed means head-on; one alone means that side.
const BUMP_BOTH_DEG: [f64; 3] = [-15.0, 0.0, 15.0];
const BUMP_LEFT_DEG: [f64; 3] = [30.0, 45.0, 60.0];
const BUMP_RIGHT_DEG: [f64; 3] = [-30.0, -45.0, -60.0];

#[derive(Debug, Clone)]
pub struct ExplorationMap {
    cell_mm: f64,
    tiles: super::TileTable<Tile>,
    version: u64,
    /// Inclusive cell bounds of everything ever written, (min_col, min_row, max_col, max_row).
    bounds: Option<(i32, i32, i32, i32)>,
    counts: [usize; 4],
}

impl ExplorationMap {
    pub fn new(cell_mm: f64) -> Result<Self, ExplorationError> {
        if !cell_mm.is_finite() || !(MIN_CELL_MM..=MAX_CELL_MM).contains(&cell_mm) {
            return Err(ExplorationError::CellSize(cell_mm));
        }
        Ok(Self { cell_mm, tiles: HashMap::default(), version: 0, bounds: None, counts: [0; 4] })
    }

    pub fn cell_mm(&self) -> f64 {
        self.cell_mm
    }

    /// Increases with every change of any cell; 0 for an untouched map.
    pub fn version(&self) -> u64 {
        self.version
    }

    /// Cell (col, row) containing the point; cell (0, 0) spans [0, cell_mm) on both axes.
    pub fn cell_of(&self, x_mm: f64, y_mm: f64) -> (i32, i32) {
        (to_index(x_mm / self.cell_mm), to_index(y_mm / self.cell_mm))
    }

    pub fn cell_center_mm(&self, col: i32, row: i32) -> (f64, f64) {
        ((col as f64 + 0.5) * self.cell_mm, (row as f64 + 0.5) * self.cell_mm)
    }

    pub fn get(&self, col: i32, row: i32) -> Cell {
        let (key, idx) = split(col, row);
        self.tiles.get(&key).map_or(Cell::Unknown, |t| Cell::from_u8(t.cells[idx]))
    }

    pub fn get_at_mm(&self, x_mm: f64, y_mm: f64) -> Cell {
        let (c, r) = self.cell_of(x_mm, y_mm);
        self.get(c, r)
    }

    /// Writes a cell unconditionally (tests, the Terrain Lab, a loaded map). Sensing goes through the
    /// `mark_*` methods, which apply the evidence rules.
    pub fn set(&mut self, col: i32, row: i32, cell: Cell) {
        let old = self.get(col, row);
        if old == cell {
            return;
        }
        self.version += 1;
        let version = self.version;
        let (key, idx) = split(col, row);
        let tile = self
            .tiles
            .entry(key)
            .or_insert_with(|| Tile { cells: vec![0; (TILE_CELLS * TILE_CELLS) as usize], version });
        tile.cells[idx] = cell as u8;
        tile.version = version;
        self.counts[old as usize] = self.counts[old as usize].saturating_sub(1);
        self.counts[cell as usize] += 1;
        self.bounds = Some(match self.bounds {
            None => (col, row, col, row),
            Some((c0, r0, c1, r1)) => (c0.min(col), r0.min(row), c1.max(col), r1.max(row)),
        });
    }

    /// Number of cells in a state other than Unknown (Unknown is infinite and not counted).
    pub fn count(&self, cell: Cell) -> usize {
        if cell == Cell::Unknown {
            0
        } else {
            self.counts[cell as usize]
        }
    }

    /// Inclusive (min_col, min_row, max_col, max_row) of every cell ever written, or None.
    pub fn bounds(&self) -> Option<(i32, i32, i32, i32)> {
        self.bounds
    }

    /// The robot's disc at `pose` was here: every cell whose centre lies inside it becomes Open.
    /// An Obstacle is cleared only when the whole cell lies inside the disc, so a bump contact marked just
    /// outside the body is not erased by the very footprint that touched it.
    pub fn mark_footprint(&mut self, pose: Pose, radius_mm: f64) -> Result<(), ExplorationError> {
        check_pose(pose)?;
        check_len("radius_mm", radius_mm)?;
        let half_diag = self.cell_mm * std::f64::consts::FRAC_1_SQRT_2;
        let (c0, r0) = self.cell_of(pose.x_mm - radius_mm, pose.y_mm - radius_mm);
        let (c1, r1) = self.cell_of(pose.x_mm + radius_mm, pose.y_mm + radius_mm);
        for row in r0..=r1 {
            for col in c0..=c1 {
                let (cx, cy) = self.cell_center_mm(col, row);
                let d = (cx - pose.x_mm).hypot(cy - pose.y_mm);
                if d > radius_mm {
                    continue;
                }
                if self.get(col, row) == Cell::Obstacle && d + half_diag > radius_mm {
                    continue;
                }
                self.set(col, row, Cell::Open);
            }
        }
        Ok(())
    }

    /// The forward IR range finder: the ray from the sensor (`sensor_offset_mm` ahead of the pose's centre,
    /// along the heading) through free space up to `range_mm` (a hit, measured from the sensor) or up to
    /// `max_mm` when nothing was seen. Cells it passes become SeenFree (never over Open or Obstacle); the hit
    /// point's cell becomes Obstacle unless the robot's own footprint already proved it Open.
    pub fn mark_ir_ray(
        &mut self,
        pose: Pose,
        sensor_offset_mm: f64,
        range_mm: Option<f64>,
        max_mm: f64,
    ) -> Result<(), ExplorationError> {
        check_pose(pose)?;
        if !sensor_offset_mm.is_finite() || sensor_offset_mm.abs() > MAX_REACH_MM {
            return Err(ExplorationError::Length {
                name: "sensor_offset_mm",
                value: sensor_offset_mm,
                max: MAX_REACH_MM,
            });
        }
        check_len("max_mm", max_mm)?;
        let hit = match range_mm {
            Some(r) => {
                check_len("range_mm", r)?;
                Some(r.min(max_mm))
            }
            None => None,
        };
        let dir = forward(pose.heading_deg);
        let sx = pose.x_mm + dir.x * sensor_offset_mm;
        let sy = pose.y_mm + dir.y * sensor_offset_mm;
        let length = hit.unwrap_or(max_mm);
        let hit_cell = hit.map(|r| self.cell_of(sx + dir.x * r, sy + dir.y * r));
        for (col, row) in self.ray_cells(sx, sy, dir.x, dir.y, length) {
            if Some((col, row)) == hit_cell {
                break;
            }
            if self.get(col, row) == Cell::Unknown {
                self.set(col, row, Cell::SeenFree);
            }
        }
        if let Some((col, row)) = hit_cell {
            self.mark_hit_cell(col, row);
        }
        Ok(())
    }

    /// A short-range sensor's hit at a point (the wall sensor's): its cell becomes Obstacle unless the
    /// robot's own footprint already proved it Open, as for the IR ray's hit.
    pub fn mark_hit(&mut self, x_mm: f64, y_mm: f64) -> Result<(), ExplorationError> {
        check_pose(Pose { x_mm, y_mm, heading_deg: 0.0 })?;
        let (col, row) = self.cell_of(x_mm, y_mm);
        self.mark_hit_cell(col, row);
        Ok(())
    }

    fn mark_hit_cell(&mut self, col: i32, row: i32) {
        if self.get(col, row) != Cell::Open {
            self.set(col, row, Cell::Obstacle);
        }
    }

    /// Bumper contact at `pose`: a short arc of Obstacle cells just outside the body (radius + half a cell)
    /// on the pressed side(s). A bump is the strongest evidence the robot has, so it overrides any state.
    pub fn mark_bump(&mut self, pose: Pose, body_radius_mm: f64, left: bool, right: bool) -> Result<(), ExplorationError> {
        check_pose(pose)?;
        check_len("body_radius_mm", body_radius_mm)?;
        let angles: &[f64] = match (left, right) {
            (true, true) => &BUMP_BOTH_DEG,
            (true, false) => &BUMP_LEFT_DEG,
            (false, true) => &BUMP_RIGHT_DEG,
            (false, false) => return Ok(()),
        };
        let reach = body_radius_mm + self.cell_mm / 2.0;
        for a in angles {
            let d = forward(pose.heading_deg + a);
            let (col, row) = self.cell_of(pose.x_mm + d.x * reach, pose.y_mm + d.y * reach);
            self.set(col, row, Cell::Obstacle);
        }
        Ok(())
    }

    /// Cells a segment passes through, in order from the start (grid traversal after Amanatides & Woo):
    /// every cell the segment touches, none skipped, which sampling at fixed steps cannot promise.
    pub fn ray_cells(&self, x0_mm: f64, y0_mm: f64, dx: f64, dy: f64, length_mm: f64) -> Vec<(i32, i32)> {
        let mut out = Vec::new();
        let (mut col, mut row) = self.cell_of(x0_mm, y0_mm);
        out.push((col, row));
        let norm = dx.hypot(dy);
        // NaN fails every comparison, so `>` rejects it too.
        if norm.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || length_mm.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || !length_mm.is_finite() {
            return out;
        }
        let (ux, uy) = (dx / norm, dy / norm);
        let step_c = if ux > 0.0 { 1 } else { -1 };
        let step_r = if uy > 0.0 { 1 } else { -1 };
        let next_boundary = |i: i32, step: i32| (if step > 0 { i + 1 } else { i }) as f64 * self.cell_mm;
        let mut t_max_c = if ux != 0.0 { (next_boundary(col, step_c) - x0_mm) / ux } else { f64::INFINITY };
        let mut t_max_r = if uy != 0.0 { (next_boundary(row, step_r) - y0_mm) / uy } else { f64::INFINITY };
        let t_delta_c = if ux != 0.0 { self.cell_mm / ux.abs() } else { f64::INFINITY };
        let t_delta_r = if uy != 0.0 { self.cell_mm / uy.abs() } else { f64::INFINITY };
        loop {
            if t_max_c < t_max_r {
                if t_max_c > length_mm {
                    break;
                }
                col += step_c;
                t_max_c += t_delta_c;
            } else {
                if t_max_r > length_mm {
                    break;
                }
                row += step_r;
                t_max_r += t_delta_r;
            }
            out.push((col, row));
        }
        out
    }

    /// Tiles changed after `since_version`, as (tile_col, tile_row); a tile spans TILE_CELLS cells from
    /// (tile_col·TILE_CELLS, tile_row·TILE_CELLS).
    pub fn changed_tiles_since(&self, since_version: u64) -> Vec<(i32, i32)> {
        let mut v: Vec<(i32, i32)> =
            self.tiles.iter().filter(|(_, t)| t.version > since_version).map(|(k, _)| *k).collect();
        v.sort_unstable();
        v
    }

    /// Row-major cell bytes (the `Cell` discriminants) of one tile; all Unknown for a tile never written.
    pub fn tile_bytes(&self, tile_col: i32, tile_row: i32) -> Vec<u8> {
        self.tiles
            .get(&(tile_col, tile_row))
            .map_or_else(|| vec![0; (TILE_CELLS * TILE_CELLS) as usize], |t| t.cells.clone())
    }

    /// The cells of the rectangle `cols`×`rows` from (`col0`, `row0`), row-major, as `Cell`
    /// discriminants (0 = Unknown): the same as `get` on every cell, but copied a tile row at a time,
    /// so a planner pays one hash lookup per tile instead of one per cell.
    pub fn rect_bytes(&self, col0: i32, row0: i32, cols: usize, rows: usize) -> Vec<u8> {
        let mut out = vec![0u8; cols * rows];
        if cols == 0 || rows == 0 {
            return out;
        }
        let (col1, row1) = (col0 + cols as i32 - 1, row0 + rows as i32 - 1);
        for tr in row0.div_euclid(TILE_CELLS)..=row1.div_euclid(TILE_CELLS) {
            for tc in col0.div_euclid(TILE_CELLS)..=col1.div_euclid(TILE_CELLS) {
                let Some(tile) = self.tiles.get(&(tc, tr)) else { continue };
                let (tc0, tr0) = (tc * TILE_CELLS, tr * TILE_CELLS);
                let (a, b) = (col0.max(tc0), col1.min(tc0 + TILE_CELLS - 1));
                for r in row0.max(tr0)..=row1.min(tr0 + TILE_CELLS - 1) {
                    let src = ((r - tr0) * TILE_CELLS + (a - tc0)) as usize;
                    let dst = (r - row0) as usize * cols + (a - col0) as usize;
                    let n = (b - a + 1) as usize;
                    out[dst..dst + n].copy_from_slice(&tile.cells[src..src + n]);
                }
            }
        }
        out
    }

    /// Every known cell as (col, row, state), in no particular order.
    pub fn known_cells(&self) -> impl Iterator<Item = (i32, i32, Cell)> + '_ {
        self.tiles.iter().flat_map(|(&(tc, tr), t)| {
            t.cells.iter().enumerate().filter(|(_, &b)| b != 0).map(move |(i, &b)| {
                let i = i as i32;
                (tc * TILE_CELLS + i % TILE_CELLS, tr * TILE_CELLS + i / TILE_CELLS, Cell::from_u8(b))
            })
        })
    }
}

impl ExplorationMap {
    /// Appends this map's section of the map blob (`maps::blob`): cell size, version, every tile with
    /// its version and its cell bytes (the `Cell` discriminants), tiles sorted by (col, row).
    pub fn write_blob(&self, out: &mut Vec<u8>) {
        let keys = self.changed_tiles_since(0);
        let mut w = Writer(out);
        write_section_header(&mut w, EXPLORATION_TAG, self.cell_mm, self.version, 1, TILE_CELLS as u16, keys.len());
        for k in keys {
            let t = &self.tiles[&k];
            w.i32(k.0);
            w.i32(k.1);
            w.u64(t.version);
            w.bytes(&t.cells);
        }
    }

    /// Reads a section written by `write_blob`, validating every field and cell; the counts and bounds
    /// are rebuilt from the cells (the bounds then cover the known cells).
    pub fn read_blob(r: &mut Reader, index: usize) -> Result<ExplorationMap, MapBlobError> {
        r.set_map("exploration");
        let h = read_section_header(r, index, EXPLORATION_TAG, 1, TILE_CELLS as u16)?;
        let mut map = ExplorationMap::new(h.cell_mm).map_err(|e| MapBlobError::CellSize {
            map: "exploration",
            cell_mm: h.cell_mm,
            reason: e.to_string(),
        })?;
        map.version = h.version;
        let tile_mm = h.cell_mm * TILE_CELLS as f64;
        let max_tile = ((MAX_POSE_MM + MAX_REACH_MM) / tile_mm).ceil() as i64 + 1;
        let n = (TILE_CELLS * TILE_CELLS) as usize;
        let mut prev = None;
        for i in 0..h.tiles {
            let tc = r.i32("tile column")?;
            let tr = r.i32("tile row")?;
            let version = r.u64("tile version")?;
            check_tile("exploration", i, (tc, tr), (tc, tr), prev, max_tile, version, h.version)?;
            prev = Some((tc, tr));
            let cells = r.take(n, format!("tile ({tc}, {tr}) cells"))?.to_vec();
            for (idx, &b) in cells.iter().enumerate() {
                if b > Cell::Obstacle as u8 {
                    return Err(MapBlobError::CellValue { col: tc, row: tr, index: idx, value: b });
                }
                if b != 0 {
                    map.counts[b as usize] += 1;
                    let col = tc * TILE_CELLS + idx as i32 % TILE_CELLS;
                    let row = tr * TILE_CELLS + idx as i32 / TILE_CELLS;
                    map.bounds = Some(match map.bounds {
                        None => (col, row, col, row),
                        Some((c0, r0, c1, r1)) => (c0.min(col), r0.min(row), c1.max(col), r1.max(row)),
                    });
                }
            }
            map.tiles.insert((tc, tr), Tile { cells, version });
        }
        Ok(map)
    }
}

/// Floor of a cell coordinate, saturating far outside the i32 range (inputs are validated to be finite
/// and bounded before they get here; this keeps the conversion total anyway).
fn to_index(v: f64) -> i32 {
    let f = v.floor();
    if f.is_nan() {
        0
    } else {
        f.clamp(i32::MIN as f64 / 2.0, i32::MAX as f64 / 2.0) as i32
    }
}

fn split(col: i32, row: i32) -> ((i32, i32), usize) {
    let tc = col.div_euclid(TILE_CELLS);
    let tr = row.div_euclid(TILE_CELLS);
    let idx = row.rem_euclid(TILE_CELLS) * TILE_CELLS + col.rem_euclid(TILE_CELLS);
    ((tc, tr), idx as usize)
}

/// The odometry frame has no bounds, but a pose farther than this is a broken tracker, not a room.
pub const MAX_POSE_MM: f64 = 1.0e7;

fn check_pose(p: Pose) -> Result<(), ExplorationError> {
    for (name, value) in [("x_mm", p.x_mm), ("y_mm", p.y_mm)] {
        if !value.is_finite() || value.abs() > MAX_POSE_MM {
            return Err(ExplorationError::Length { name, value, max: MAX_POSE_MM });
        }
    }
    if !p.heading_deg.is_finite() {
        return Err(ExplorationError::NotFinite { name: "heading_deg", value: p.heading_deg });
    }
    Ok(())
}

fn check_len(name: &'static str, value: f64) -> Result<(), ExplorationError> {
    if !value.is_finite() || !(0.0..=MAX_REACH_MM).contains(&value) {
        return Err(ExplorationError::Length { name, value, max: MAX_REACH_MM });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn pose(x: f64, y: f64, h: f64) -> Pose {
        Pose { x_mm: x, y_mm: y, heading_deg: h }
    }

    #[test]
    fn rejects_bad_cell_size_and_inputs() {
        assert!(ExplorationMap::new(0.0).is_err());
        assert!(ExplorationMap::new(f64::NAN).is_err());
        assert!(ExplorationMap::new(2000.0).is_err());
        let mut m = ExplorationMap::new(50.0).unwrap();
        let msg = m.mark_footprint(pose(0.0, 0.0, 0.0), -1.0).unwrap_err().to_string();
        assert!(msg.contains("radius_mm") && msg.contains("-1"), "{msg}");
        assert!(m.mark_ir_ray(pose(f64::NAN, 0.0, 0.0), 0.0, None, 800.0).is_err());
        assert!(m.mark_ir_ray(pose(0.0, 0.0, 0.0), 0.0, Some(f64::INFINITY), 800.0).is_err());
        assert!(m.mark_bump(pose(0.0, 0.0, f64::INFINITY), 165.0, true, true).is_err());
        assert_eq!(m.version(), 0, "rejected input must not change the map");
    }

    #[test]
    fn rect_bytes_agrees_with_get() {
        let mut m = ExplorationMap::new(100.0).unwrap();
        for (i, (c, r)) in [(-40, -3), (0, 0), (31, 31), (32, 5), (-1, 64), (70, -33), (5, 5)].into_iter().enumerate() {
            m.set(c, r, [Cell::Open, Cell::SeenFree, Cell::Obstacle][i % 3]);
        }
        for (c0, r0, cols, rows) in [(-45, -40, 120, 110), (0, 0, 1, 1), (30, 30, 5, 5), (-1, 63, 3, 3), (100, 100, 4, 2)] {
            let b = m.rect_bytes(c0, r0, cols, rows);
            for r in 0..rows {
                for c in 0..cols {
                    assert_eq!(b[r * cols + c], m.get(c0 + c as i32, r0 + r as i32) as u8, "({c0}+{c}, {r0}+{r})");
                }
            }
        }
    }

    #[test]
    fn cell_indexing_floors_negative_coordinates() {
        let m = ExplorationMap::new(100.0).unwrap();
        assert_eq!(m.cell_of(0.0, 99.9), (0, 0));
        assert_eq!(m.cell_of(-0.1, -100.0), (-1, -1));
        assert_eq!(m.cell_of(-100.1, 250.0), (-2, 2));
        assert_eq!(m.cell_center_mm(-1, 2), (-50.0, 250.0));
    }

    #[test]
    fn footprint_marks_exactly_the_cells_whose_centre_is_inside() {
        let mut m = ExplorationMap::new(100.0).unwrap();
        // Disc of radius 150 at the corner shared by cells (0,0),(−1,0),(0,−1),(−1,−1): centres at
        // distance √(50²+50²)=70.7 (4 cells) and √(150²+50²)=158 (out), so exactly 4 cells.
        m.mark_footprint(pose(0.0, 0.0, 0.0), 150.0).unwrap();
        assert_eq!(m.count(Cell::Open), 4);
        for (c, r) in [(0, 0), (-1, 0), (0, -1), (-1, -1)] {
            assert_eq!(m.get(c, r), Cell::Open);
        }
        assert_eq!(m.bounds(), Some((-1, -1, 0, 0)));
    }

    #[test]
    fn ir_ray_marks_free_cells_then_the_hit() {
        let mut m = ExplorationMap::new(100.0).unwrap();
        // Heading 0 faces +x. Sensor 50 mm ahead of (50,50) → at (100,50); hit at 350 mm → x=450, cell 4.
        m.mark_ir_ray(pose(50.0, 50.0, 0.0), 50.0, Some(350.0), 800.0).unwrap();
        assert_eq!(m.get(0, 0), Cell::Unknown, "behind the sensor");
        for c in 1..=3 {
            assert_eq!(m.get(c, 0), Cell::SeenFree, "col {c}");
        }
        assert_eq!(m.get(4, 0), Cell::Obstacle);
        assert_eq!(m.get(5, 0), Cell::Unknown);
        // Heading 90 faces −y (up on screen); no hit: free up to max.
        let mut m = ExplorationMap::new(100.0).unwrap();
        m.mark_ir_ray(pose(50.0, 50.0, 90.0), 0.0, None, 300.0).unwrap();
        for r in [0, -1, -2] {
            assert_eq!(m.get(0, r), Cell::SeenFree, "row {r}");
        }
        assert_eq!(m.get(0, -3), Cell::SeenFree, "cell touched at exactly 300 mm is included");
        assert_eq!(m.get(0, -4), Cell::Unknown);
        assert_eq!(m.count(Cell::Obstacle), 0);
    }

    #[test]
    fn evidence_rules_between_states() {
        let mut m = ExplorationMap::new(100.0).unwrap();
        m.mark_footprint(pose(250.0, 50.0, 0.0), 10.0).unwrap(); // cell (2,0) Open
        m.mark_ir_ray(pose(50.0, 50.0, 0.0), 0.0, Some(250.0), 800.0).unwrap();
        assert_eq!(m.get(2, 0), Cell::Open, "IR hit never overrides the robot's own footprint");
        m.mark_ir_ray(pose(50.0, 50.0, 0.0), 0.0, Some(400.0), 800.0).unwrap();
        assert_eq!(m.get(4, 0), Cell::Obstacle);
        m.mark_ir_ray(pose(50.0, 50.0, 0.0), 0.0, None, 800.0).unwrap();
        assert_eq!(m.get(4, 0), Cell::Obstacle, "a pass-through ray does not erase an obstacle");
        m.mark_bump(pose(100.0, 50.0, 0.0), 100.0, true, true).unwrap(); // contact at x≈250
        assert_eq!(m.get(2, 0), Cell::Obstacle, "a bump overrides Open");
    }

    #[test]
    fn bump_sides_land_on_the_correct_side() {
        // Heading 0 (+x): the robot's left is −y (up on screen).
        let mut m = ExplorationMap::new(20.0).unwrap();
        let p = pose(0.0, 0.0, 0.0);
        m.mark_bump(p, 165.0, true, false).unwrap();
        let cells: Vec<_> = m.known_cells().collect();
        assert_eq!(cells.len(), 3);
        for (c, r, s) in &cells {
            assert_eq!(*s, Cell::Obstacle);
            let (x, y) = m.cell_center_mm(*c, *r);
            assert!(x > 0.0 && y < 0.0, "left bump at ({x},{y}) must be ahead and to the left");
            let d = x.hypot(y);
            assert!((d - 175.0).abs() < 15.0, "contact {d} mm from centre");
        }
        let mut m = ExplorationMap::new(20.0).unwrap();
        m.mark_bump(p, 165.0, false, true).unwrap();
        assert!(m.known_cells().all(|(c, r, _)| m.cell_center_mm(c, r).1 > 0.0), "right bump is below (+y)");
        // The footprint that made contact does not erase it.
        m.mark_footprint(p, 165.0).unwrap();
        assert_eq!(m.count(Cell::Obstacle), 3);
    }

    #[test]
    fn versions_and_changed_tiles() {
        let mut m = ExplorationMap::new(10.0).unwrap();
        m.set(0, 0, Cell::Open);
        let v1 = m.version();
        m.set(0, 0, Cell::Open);
        assert_eq!(m.version(), v1, "writing the same state is not a change");
        m.set(-1, 40, Cell::Obstacle);
        assert_eq!(m.changed_tiles_since(0), vec![(-1, 1), (0, 0)]);
        assert_eq!(m.changed_tiles_since(v1), vec![(-1, 1)]);
        let bytes = m.tile_bytes(-1, 1);
        assert_eq!(bytes[((40 - 32) * TILE_CELLS + 31) as usize], Cell::Obstacle as u8);
        assert_eq!(m.count(Cell::Open), 1);
        m.set(0, 0, Cell::Unknown);
        assert_eq!(m.count(Cell::Open), 0);
    }

    proptest! {
        /// The traversal is gap-free (consecutive cells share an edge), starts in the start cell, ends in
        /// the end point's cell, and contains every cell a fine sampling of the segment visits.
        #[test]
        fn ray_cells_are_connected_and_complete(x in -500.0..500.0f64, y in -500.0..500.0f64,
                                                 h in -180.0..180.0f64, len in 0.0..1500.0f64) {
            let m = ExplorationMap::new(37.0).unwrap();
            let d = forward(h);
            let cells = m.ray_cells(x, y, d.x, d.y, len);
            prop_assert_eq!(cells[0], m.cell_of(x, y));
            for w in cells.windows(2) {
                let (a, b) = (w[0], w[1]);
                prop_assert_eq!((a.0 - b.0).abs() + (a.1 - b.1).abs(), 1);
            }
            let end = m.cell_of(x + d.x * len, y + d.y * len);
            prop_assert!(cells.contains(&end));
            for i in 0..=400 {
                let t = len * i as f64 / 400.0;
                let c = m.cell_of(x + d.x * t, y + d.y * t);
                prop_assert!(cells.contains(&c), "sample at t={} in {:?} missing", t, c);
            }
        }
    }
}
