//! The Core's own robot map (issue 6 §1): one exploration map, fed every sensor frame whatever is
//! driving (a task, the joystick, block moves), so the Interface can show what the robot knows for any
//! task and for manual driving. It is built through the same `discovery::sensing::Senses` the
//! exploration tasks use — tracked pose footprint, IR ray, bump contacts — and never from the
//! emulator's ground truth. Tasks keep their own maps (they may start at any time and plan on what
//! they saw themselves); this one starts with the Core.

use crate::config::{keys, Config};
use crate::sensing::Senses;
use crate::maps::exploration::{Cell, ExplorationError, ExplorationMap};
use crate::sensing::TaskContext;

/// RGBA per cell state, chosen to read over the Interface's physical layer (dark floor, light walls):
/// Unknown is transparent so the floor plan shows through; the footprint a clear green, IR-seen floor a
/// fainter pale cyan (weaker evidence than the body passing), obstacles a medium red that stands out on
/// the dark floor and on the light walls it should coincide with.
pub const UNKNOWN_RGBA: [u8; 4] = [0, 0, 0, 0];
pub const OPEN_RGBA: [u8; 4] = [60, 200, 110, 115];
pub const SEEN_FREE_RGBA: [u8; 4] = [170, 215, 235, 70];
pub const OBSTACLE_RGBA: [u8; 4] = [205, 35, 35, 235];

pub fn cell_rgba(c: Cell) -> [u8; 4] {
    match c {
        Cell::Unknown => UNKNOWN_RGBA,
        Cell::Open => OPEN_RGBA,
        Cell::SeenFree => SEEN_FREE_RGBA,
        Cell::Obstacle => OBSTACLE_RGBA,
    }
}

/// Row-major RGBA (`maps::exploration::TILE_CELLS`² × 4 bytes) of one tile of `map`.
pub fn tile_rgba(map: &ExplorationMap, tile_col: i32, tile_row: i32) -> Vec<u8> {
    let cells = map.tile_bytes(tile_col, tile_row);
    let mut out = Vec::with_capacity(cells.len() * 4);
    for b in cells {
        let c = match b {
            1 => Cell::Open,
            2 => Cell::SeenFree,
            3 => Cell::Obstacle,
            _ => Cell::Unknown,
        };
        out.extend_from_slice(&cell_rgba(c));
    }
    out
}

#[derive(Debug, Clone)]
pub struct RobotMap {
    senses: Senses,
    /// The last sensing error's message, kept so the Core logs a repeated error once, not every frame.
    last_error: Option<String>,
}

impl RobotMap {
    /// Cell size from the Spline Discovery's exploration-grid setting, body radius from the robot's.
    pub fn from_config(c: &Config) -> Result<Self, ExplorationError> {
        Ok(Self {
            senses: Senses::new(
                c.f64(keys::SPLINE_DISCOVERY_GRID_SIZE_MM),
                c.f64(keys::ROBOT_RADIUS_MM),
            )?,
            last_error: None,
        })
    }

    /// One sensor frame's evidence. Returns an error's message only when it differs from the last one.
    pub fn update(&mut self, ctx: &TaskContext) -> Option<String> {
        match self.senses.update(ctx) {
            Ok(()) => {
                self.last_error = None;
                None
            }
            Err(e) => {
                let msg = e.to_string();
                if self.last_error.as_deref() == Some(msg.as_str()) {
                    return None;
                }
                self.last_error = Some(msg.clone());
                Some(msg)
            }
        }
    }

    pub fn map(&self) -> &ExplorationMap {
        &self.senses.map
    }

    /// Puts an imported map in place of this one (the caller checked its cell size matches).
    pub fn replace_map(&mut self, map: ExplorationMap) {
        self.senses.map = map;
        self.last_error = None;
    }

    /// Open + SeenFree + Obstacle cells.
    pub fn known_cells(&self) -> usize {
        let m = &self.senses.map;
        m.count(Cell::Open) + m.count(Cell::SeenFree) + m.count(Cell::Obstacle)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maps::exploration::TILE_CELLS;

    #[test]
    fn tile_rgba_puts_each_cell_colour_at_its_row_major_place() {
        let mut m = ExplorationMap::new(100.0).unwrap();
        m.set(1, 0, Cell::Open);
        m.set(0, 2, Cell::Obstacle);
        m.set(33, 0, Cell::SeenFree); // next tile to the right, its column 1
        let t = tile_rgba(&m, 0, 0);
        assert_eq!(t.len(), (TILE_CELLS * TILE_CELLS * 4) as usize);
        let at = |t: &[u8], c: i32, r: i32| -> [u8; 4] {
            let i = ((r * TILE_CELLS + c) * 4) as usize;
            [t[i], t[i + 1], t[i + 2], t[i + 3]]
        };
        assert_eq!(at(&t, 1, 0), OPEN_RGBA);
        assert_eq!(at(&t, 0, 2), OBSTACLE_RGBA);
        assert_eq!(at(&t, 0, 0), UNKNOWN_RGBA);
        assert_eq!(at(&tile_rgba(&m, 1, 0), 1, 0), SEEN_FREE_RGBA);
        // Unknown must stay see-through; the three known states must differ from each other.
        assert_eq!(UNKNOWN_RGBA[3], 0);
        assert!(
            OPEN_RGBA != SEEN_FREE_RGBA
                && SEEN_FREE_RGBA != OBSTACLE_RGBA
                && OPEN_RGBA != OBSTACLE_RGBA
        );
    }
}
