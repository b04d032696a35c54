//! The local height map of report 4.7 (Code 4-3, 5-21 … 5-23): a fixed-size window of status cells
//! centred on the robot, flooded breadth-first from the robot's cell over the 8 neighbours. A cell's
//! height is the number of steps from the nearest known cell (or the robot) through unknown cells, capped
//! at the maximum height; obstacle and discovered cells are pinned to 0.
//!
//! Differences from the report's code, on purpose:
//! - The report's neighbour loop includes the cell itself (k = j = 0); that only raises the robot's own
//!   cell to 1 when it is unknown. Here the robot's cell is 0: the robot stands on it.
//! - The report records the peak while flooding, but a cell first reached at height h can later be
//!   lowered by a shorter path, leaving a stale peak. Here the peak is taken after the flood.
//! - The report's obstacles seed the flood like discovered cells, so heights continue through walls into
//!   space the robot can never reach. `FloodMode::ObstaclesBlock` stops the flood at obstacles (they stay
//!   0 but do not propagate); `FloodMode::Report` keeps the report's behaviour.
//!
//! The implementation is a multi-source BFS (exact for unit steps, each cell visited once) instead of the
//! report's relax-and-requeue loop; the tests check the two agree on random grids.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::maps::exploration::{Cell, ExplorationMap};

/// The report's three exploration states (Code 5-22).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub enum Status {
    #[default]
    Unknown,
    Discovered,
    Obstacle,
}

impl Status {
    /// Report Code 5-22: the open area wins over a collision at the same place.
    pub fn from_cell(c: Cell) -> Status {
        Self::from_cell_as(c, Discovered::OpenOrSeen)
    }

    pub fn from_cell_as(c: Cell, d: Discovered) -> Status {
        match (c, d) {
            (Cell::Open, _) | (Cell::SeenFree, Discovered::OpenOrSeen) => Status::Discovered,
            (Cell::Obstacle, _) => Status::Obstacle,
            _ => Status::Unknown,
        }
    }
}

/// Which robot-map cells count as discovered for the height map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Discovered {
    /// Swept or seen free: explore until the map is known (mapping).
    #[default]
    OpenOrSeen,
    /// Only what the footprint swept: explore until the floor is covered (sweeping).
    OpenOnly,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum FloodMode {
    /// Obstacles are 0 and seed the flood like discovered cells (the report's Code 5-23).
    Report,
    /// Obstacles are 0 but the flood does not pass through them.
    #[default]
    ObstaclesBlock,
}

#[derive(Debug, Error, PartialEq)]
pub enum HeightMapError {
    #[error("grid size {cols}×{rows} cells is outside the allowed range 1..={MAX_SIDE_CELLS} per side")]
    Size { cols: usize, rows: usize },
    #[error("cell ({col}, {row}) is outside the grid 0..{cols} × 0..{rows}")]
    OutOfGrid { col: i64, row: i64, cols: usize, rows: usize },
    #[error("max height {0} is outside the allowed range 1..={MAX_HEIGHT_LIMIT}")]
    MaxHeight(u32),
}

pub const MAX_SIDE_CELLS: usize = 1024;
pub const MAX_HEIGHT_LIMIT: u32 = 100_000;
/// Height reported for cells the flood never reached (the report's TERRAIN_UNKNOWN_HEIGHT sentinel).
pub const UNREACHED: i32 = -1;

/// A rectangular grid of statuses, row-major, (col, row) from the top-left.
#[derive(Debug, Clone, PartialEq)]
pub struct StatusGrid {
    cols: usize,
    rows: usize,
    cells: Vec<Status>,
}

impl StatusGrid {
    pub fn new(cols: usize, rows: usize) -> Result<Self, HeightMapError> {
        if cols == 0 || rows == 0 || cols > MAX_SIDE_CELLS || rows > MAX_SIDE_CELLS {
            return Err(HeightMapError::Size { cols, rows });
        }
        Ok(Self { cols, rows, cells: vec![Status::Unknown; cols * rows] })
    }

    pub fn cols(&self) -> usize {
        self.cols
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    pub fn get(&self, col: usize, row: usize) -> Option<Status> {
        (col < self.cols && row < self.rows).then(|| self.cells[row * self.cols + col])
    }

    pub fn set(&mut self, col: i64, row: i64, s: Status) -> Result<(), HeightMapError> {
        let (c, r) = self.check(col, row)?;
        self.cells[r * self.cols + c] = s;
        Ok(())
    }

    fn check(&self, col: i64, row: i64) -> Result<(usize, usize), HeightMapError> {
        if col < 0 || row < 0 || col as usize >= self.cols || row as usize >= self.rows {
            return Err(HeightMapError::OutOfGrid { col, row, cols: self.cols, rows: self.rows });
        }
        Ok((col as usize, row as usize))
    }

    /// Parses a picture like `"..#\n?..\n"`: `#` obstacle, `.` discovered, anything else unknown.
    /// Lines must have equal length. For tests and examples.
    pub fn from_ascii(s: &str) -> Result<Self, HeightMapError> {
        let lines: Vec<&str> = s.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
        let rows = lines.len();
        let cols = lines.first().map_or(0, |l| l.chars().count());
        let mut g = StatusGrid::new(cols, rows)?;
        for (r, l) in lines.iter().enumerate() {
            if l.chars().count() != cols {
                return Err(HeightMapError::Size { cols: l.chars().count(), rows });
            }
            for (c, ch) in l.chars().enumerate() {
                g.cells[r * cols + c] = match ch {
                    '#' => Status::Obstacle,
                    '.' => Status::Discovered,
                    _ => Status::Unknown,
                };
            }
        }
        Ok(g)
    }

    /// The window of `map` cells `cols`×`rows` whose centre cell (cols/2, rows/2) is `center` (a cell of
    /// the exploration map). The window is aligned with the map's own cells (Code 5-22 resamples the heat
    /// map at the window's grid; aligning avoids the aliasing that resampling brings).
    pub fn window(map: &ExplorationMap, center: (i32, i32), cols: usize, rows: usize) -> Result<Self, HeightMapError> {
        Self::window_as(map, center, cols, rows, Discovered::OpenOrSeen)
    }

    pub fn window_as(map: &ExplorationMap, center: (i32, i32), cols: usize, rows: usize, d: Discovered) -> Result<Self, HeightMapError> {
        let mut g = StatusGrid::new(cols, rows)?;
        let (c0, r0) = window_origin(center, cols, rows);
        for (slot, b) in g.cells.iter_mut().zip(map.rect_bytes(c0, r0, cols, rows)) {
            *slot = Status::from_cell_as(Cell::from_u8(b), d);
        }
        Ok(g)
    }
}

/// Exploration-map cell of the window's (0, 0) for a window centred on `center`.
pub fn window_origin(center: (i32, i32), cols: usize, rows: usize) -> (i32, i32) {
    (center.0 - (cols / 2) as i32, center.1 - (rows / 2) as i32)
}

/// Result of the flood: one height per cell (row-major), UNREACHED where the flood never got.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeightMap {
    pub cols: usize,
    pub rows: usize,
    pub heights: Vec<i32>,
    /// Highest cell (first in row-major order among equals), None when nothing is above 0.
    pub peak: Option<(usize, usize)>,
    pub peak_height: i32,
}

impl HeightMap {
    pub fn height(&self, col: usize, row: usize) -> Option<i32> {
        (col < self.cols && row < self.rows).then(|| self.heights[row * self.cols + col])
    }

    /// Highest height anywhere (0 when everything reached is known).
    pub fn max_height(&self) -> i32 {
        self.peak_height
    }
}

/// Floods `grid` from `start` (report Code 5-23, see the module comment for the deliberate differences).
pub fn flood(grid: &StatusGrid, start: (usize, usize), max_height: u32, mode: FloodMode) -> Result<HeightMap, HeightMapError> {
    let mut job = FloodJob::new(grid, start, max_height, mode)?;
    loop {
        if let Some(h) = job.step(grid, &mut super::planner::Work::unlimited()) {
            return Ok(h);
        }
    }
}

/// `flood` as a job that stops when its `Work` is spent (one unit per queue pop) and goes on later.
///
/// It floods its own copy of the grid with a one-cell border around it (`OUTSIDE`, marked reached
/// from the start so it is never queued), so the inner loops step by fixed index offsets without
/// bounds checks. The pops are those of a plain breadth-first flood of the grid: phase 1 pops every
/// reached cell once, phase 2 every source and every unknown cell it lowers once — counts that do not
/// depend on the order of the neighbours, nor do the reached set or the heights (multi-source
/// breadth-first distances), so neither does the `Work` a step takes.
#[derive(Debug, Clone)]
pub struct FloodJob {
    /// The grid's own size; the padded one is (cols + 2) × (rows + 2).
    cols: usize,
    rows: usize,
    /// Padded index of the start cell.
    start: usize,
    cap: i32,
    mode: FloodMode,
    /// 1: finding the reached cells; 2: heights.
    phase: u8,
    /// The padded grid's statuses (`Status as u8`, or `OUTSIDE` on the border).
    cells: Vec<u8>,
    reached: Vec<bool>,
    heights: Vec<i32>,
    /// The breadth-first queue of padded indices; `head` is the front. A plain vector read forward
    /// is the same first-in-first-out order as a deque.
    queue: Vec<u32>,
    head: usize,
}

const UNKNOWN: u8 = Status::Unknown as u8;
const OBSTACLE: u8 = Status::Obstacle as u8;
/// The padded grid's border: not a cell of the grid.
const OUTSIDE: u8 = 3;

impl FloodJob {
    pub fn new(grid: &StatusGrid, start: (usize, usize), max_height: u32, mode: FloodMode) -> Result<Self, HeightMapError> {
        if max_height == 0 || max_height > MAX_HEIGHT_LIMIT {
            return Err(HeightMapError::MaxHeight(max_height));
        }
        let (sc, sr) = grid.check(start.0 as i64, start.1 as i64)?;
        let (cols, rows) = (grid.cols, grid.rows);
        let pc = cols + 2;
        let n = pc * (rows + 2);
        let mut cells = vec![OUTSIDE; n];
        for (r, row) in grid.cells.chunks_exact(cols).enumerate() {
            let at = (r + 1) * pc + 1;
            for (slot, &st) in cells[at..at + cols].iter_mut().zip(row) {
                *slot = st as u8;
            }
        }
        let reached: Vec<bool> = cells.iter().map(|&c| c == OUTSIDE).collect();
        let mut job = Self { cols, rows, start: (sr + 1) * pc + sc + 1, cap: max_height as i32, mode, phase: 1, cells, reached, heights: Vec::new(), queue: Vec::with_capacity(cols * rows), head: 0 };
        job.reached[job.start] = true;
        job.queue.push(job.start as u32);
        Ok(job)
    }

    /// The 8 steps from padded index `i` in the order of `neighbours8`, each where `step_allowed`
    /// lets it (in blocking mode a diagonal between two obstacles touching at a corner is closed),
    /// as `f(padded index)`. A step onto the border is offered too; the callers never take it.
    #[inline(always)]
    fn for_each_step(cells: &[u8], pc: usize, mode: FloodMode, i: usize, mut f: impl FnMut(usize)) {
        let block = mode == FloodMode::ObstaclesBlock;
        let (up, down) = (i - pc, i + pc);
        let corner_open = |a: usize, b: usize| !(block && cells[a] == OBSTACLE && cells[b] == OBSTACLE);
        if corner_open(up, i - 1) {
            f(up - 1);
        }
        f(up);
        if corner_open(up, i + 1) {
            f(up + 1);
        }
        f(i - 1);
        f(i + 1);
        if corner_open(down, i - 1) {
            f(down - 1);
        }
        f(down);
        if corner_open(down, i + 1) {
            f(down + 1);
        }
    }

    /// The height map once done; None when `work` ran out first (call again with the same grid).
    pub fn step(&mut self, _grid: &StatusGrid, work: &mut super::planner::Work) -> Option<HeightMap> {
        let (cols, rows, pc) = (self.cols, self.rows, self.cols + 2);
        let mode = self.mode;
        let propagates = |s: u8| s != OBSTACLE || mode == FloodMode::Report;
        let start = self.start;
        if self.phase == 1 {
            // Phase 1: which cells the flood reaches at all.
            while self.head < self.queue.len() {
                if !work.take() {
                    return None;
                }
                let i = self.queue[self.head] as usize;
                self.head += 1;
                if i != start && !propagates(self.cells[i]) {
                    continue;
                }
                let (reached, queue) = (&mut self.reached, &mut self.queue);
                Self::for_each_step(&self.cells, pc, mode, i, |n| {
                    if !reached[n] {
                        reached[n] = true;
                        queue.push(n as u32);
                    }
                });
            }
            // Phase 2: heights = steps from the nearest source (robot, or a reached known cell that
            // propagates) through unknown cells. Reached known cells are pinned to 0 whether or not they
            // propagate.
            self.queue.clear();
            self.head = 0;
            self.heights = vec![UNREACHED; self.cells.len()];
            for (i, &st) in self.cells.iter().enumerate() {
                if st != OUTSIDE && self.reached[i] && st != UNKNOWN {
                    self.heights[i] = 0;
                    if propagates(st) {
                        self.queue.push(i as u32);
                    }
                }
            }
            if self.heights[start] == UNREACHED || !propagates(self.cells[start]) {
                self.heights[start] = 0;
                self.queue.push(start as u32);
            }
            self.phase = 2;
        }
        while self.head < self.queue.len() {
            if !work.take() {
                return None;
            }
            let i = self.queue[self.head] as usize;
            self.head += 1;
            let h = (self.heights[i] + 1).min(self.cap);
            let (cells, reached, heights, queue) = (&self.cells, &self.reached, &mut self.heights, &mut self.queue);
            Self::for_each_step(cells, pc, mode, i, |n| {
                if reached[n] && heights[n] == UNREACHED && cells[n] == UNKNOWN {
                    heights[n] = h;
                    queue.push(n as u32);
                }
            });
        }
        let padded = std::mem::take(&mut self.heights);
        let mut heights = Vec::with_capacity(cols * rows);
        for r in 0..rows {
            let at = (r + 1) * pc + 1;
            heights.extend_from_slice(&padded[at..at + cols]);
        }
        let mut peak = None;
        let mut peak_height = 0;
        for (i, &h) in heights.iter().enumerate() {
            if h > peak_height {
                peak_height = h;
                peak = Some((i % cols, i / cols));
            }
        }
        Some(HeightMap { cols, rows, heights, peak, peak_height })
    }
}

/// In blocking mode a diagonal step between two obstacles that touch at a corner is closed.
#[cfg(test)]
fn step_allowed(grid: &StatusGrid, from: (usize, usize), to: (usize, usize), mode: FloodMode) -> bool {
    if mode == FloodMode::Report || from.0 == to.0 || from.1 == to.1 {
        return true;
    }
    let a = grid.cells[from.1 * grid.cols + to.0];
    let b = grid.cells[to.1 * grid.cols + from.0];
    !(a == Status::Obstacle && b == Status::Obstacle)
}

#[cfg(test)]
pub(crate) fn neighbours8(c: usize, r: usize, cols: usize, rows: usize) -> impl Iterator<Item = (usize, usize)> {
    (-1i64..=1)
        .flat_map(|dr| (-1i64..=1).map(move |dc| (dc, dr)))
        .filter(|&d| d != (0, 0))
        .filter_map(move |(dc, dr)| {
            let nc = c as i64 + dc;
            let nr = r as i64 + dr;
            (nc >= 0 && nr >= 0 && (nc as usize) < cols && (nr as usize) < rows).then_some((nc as usize, nr as usize))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::VecDeque;
    use proptest::prelude::*;

    fn rows_of(h: &HeightMap) -> Vec<Vec<i32>> {
        h.heights.chunks(h.cols).map(|r| r.to_vec()).collect()
    }

    /// The report's Code 5-23 literally (relax and re-queue, FIFO), without its self-neighbour and with
    /// the robot's cell pinned to 0, plus the obstacle-blocking switch. The reference for the BFS.
    fn report_relaxation(g: &StatusGrid, start: (usize, usize), max: i32, mode: FloodMode) -> Vec<i32> {
        let (cols, rows) = (g.cols, g.rows);
        let mut heights = vec![UNREACHED; cols * rows];
        heights[start.1 * cols + start.0] = 0;
        let mut q = VecDeque::new();
        q.push_back((start.0, start.1, 0));
        while let Some((x, y, ph)) = q.pop_front() {
            let h = (ph + 1).min(max);
            for (nx, ny) in neighbours8(x, y, cols, rows) {
                let n = ny * cols + nx;
                if (nx, ny) == start || !step_allowed(g, (x, y), (nx, ny), mode) {
                    continue;
                }
                if heights[n] > h || heights[n] == UNREACHED {
                    match g.cells[n] {
                        Status::Obstacle => {
                            let was = heights[n];
                            heights[n] = 0;
                            if mode == FloodMode::Report && was != 0 {
                                q.push_back((nx, ny, 0));
                            }
                        }
                        Status::Discovered => {
                            heights[n] = 0;
                            q.push_back((nx, ny, 0));
                        }
                        Status::Unknown => {
                            heights[n] = h;
                            q.push_back((nx, ny, h));
                        }
                    }
                }
            }
        }
        heights
    }

    #[test]
    fn all_unknown_gives_chebyshev_rings_capped() {
        let g = StatusGrid::new(7, 5).unwrap();
        let h = flood(&g, (3, 2), 2, FloodMode::Report).unwrap();
        assert_eq!(
            rows_of(&h),
            vec![
                vec![2, 2, 2, 2, 2, 2, 2],
                vec![2, 2, 1, 1, 1, 2, 2],
                vec![2, 2, 1, 0, 1, 2, 2],
                vec![2, 2, 1, 1, 1, 2, 2],
                vec![2, 2, 2, 2, 2, 2, 2],
            ]
        );
        assert_eq!(h.peak, Some((0, 0)), "first maximal cell in row-major order");
        assert_eq!(h.peak_height, 2);
    }

    #[test]
    fn known_cells_are_zero_and_pull_heights_down() {
        // Robot at (1,1). A discovered cell at (5,1) re-seeds the flood: heights fall again next to it.
        let g = StatusGrid::from_ascii(
            "??????\n\
             ?????.\n\
             ??????\n",
        )
        .unwrap();
        let h = flood(&g, (1, 1), 10, FloodMode::Report).unwrap();
        assert_eq!(rows_of(&h), vec![vec![1, 1, 1, 2, 1, 1], vec![1, 0, 1, 2, 1, 0], vec![1, 1, 1, 2, 1, 1]]);
        assert_eq!(h.peak, Some((3, 0)));
    }

    #[test]
    fn obstacles_pinned_to_zero_and_blocking_mode_stops_at_walls() {
        // A wall column at x=2 with the robot left of it.
        let pic = "??#???\n\
                   ??#???\n\
                   ??#???\n";
        let g = StatusGrid::from_ascii(pic).unwrap();
        let report = flood(&g, (0, 1), 10, FloodMode::Report).unwrap();
        assert_eq!(rows_of(&report), vec![vec![1, 1, 0, 1, 2, 3], vec![0, 1, 0, 1, 2, 3], vec![1, 1, 0, 1, 2, 3]]);
        let block = flood(&g, (0, 1), 10, FloodMode::ObstaclesBlock).unwrap();
        assert_eq!(
            rows_of(&block),
            vec![vec![1, 1, 0, -1, -1, -1], vec![0, 1, 0, -1, -1, -1], vec![1, 1, 0, -1, -1, -1]]
        );
        assert_eq!(block.peak_height, 1);
        // Two obstacles touching at a corner close the diagonal between them in blocking mode (a wall
        // seen as a staircase must not leak) ...
        let g = StatusGrid::from_ascii("?#??\n#???\n").unwrap();
        let h = flood(&g, (0, 0), 10, FloodMode::ObstaclesBlock).unwrap();
        assert_eq!(rows_of(&h), vec![vec![0, 0, -1, -1], vec![0, -1, -1, -1]], "blocked on both sides: no way out");
        // ... while the report's flood passes everything.
        let h = flood(&g, (0, 0), 10, FloodMode::Report).unwrap();
        assert_eq!(rows_of(&h), vec![vec![0, 0, 1, 2], vec![0, 1, 1, 2]]);
        let g = StatusGrid::from_ascii("?#??\n????\n").unwrap();
        let h = flood(&g, (0, 0), 10, FloodMode::ObstaclesBlock).unwrap();
        assert_eq!(rows_of(&h), vec![vec![0, 0, 2, 3], vec![1, 1, 2, 3]]);
    }

    #[test]
    fn peak_is_the_farthest_unknown_from_everything_known() {
        let g = StatusGrid::from_ascii(
            ".......\n\
             .?????.\n\
             .?????.\n\
             .?????.\n\
             .......\n",
        )
        .unwrap();
        let h = flood(&g, (0, 0), 100, FloodMode::ObstaclesBlock).unwrap();
        assert_eq!(h.peak, Some((2, 2)));
        assert_eq!(h.peak_height, 2);
        assert_eq!(h.height(3, 2), Some(2));
        assert_eq!(h.height(1, 2), Some(1));
        let all_known = StatusGrid::from_ascii("..\n.#\n").unwrap();
        let h = flood(&all_known, (0, 0), 5, FloodMode::Report).unwrap();
        assert_eq!(h.peak, None);
        assert_eq!(h.max_height(), 0);
    }

    #[test]
    fn rejects_bad_arguments() {
        assert!(StatusGrid::new(0, 3).is_err());
        assert!(StatusGrid::new(3, 2000).is_err());
        let g = StatusGrid::new(3, 3).unwrap();
        let e = flood(&g, (3, 0), 5, FloodMode::Report).unwrap_err();
        assert!(e.to_string().contains("(3, 0)"), "{e}");
        assert!(flood(&g, (0, 0), 0, FloodMode::Report).is_err());
        let mut g = g;
        assert!(g.set(-1, 0, Status::Obstacle).is_err());
    }

    #[test]
    fn window_reads_the_exploration_map_around_the_robot() {
        let mut m = ExplorationMap::new(100.0).unwrap();
        m.set(10, 20, Cell::Obstacle);
        m.set(11, 20, Cell::SeenFree);
        m.set(9, 19, Cell::Open);
        let g = StatusGrid::window(&m, (10, 20), 5, 3).unwrap();
        // origin = (10−2, 20−1) = (8, 19)
        assert_eq!(window_origin((10, 20), 5, 3), (8, 19));
        assert_eq!(g.get(2, 1), Some(Status::Obstacle));
        assert_eq!(g.get(3, 1), Some(Status::Discovered));
        assert_eq!(g.get(1, 0), Some(Status::Discovered));
        assert_eq!(g.get(0, 0), Some(Status::Unknown));
    }

    fn arb_grid() -> impl Strategy<Value = (StatusGrid, (usize, usize), u32)> {
        (1usize..12, 1usize..12).prop_flat_map(|(c, r)| {
            (prop::collection::vec(0u8..3, c * r), 0..c, 0..r, 1u32..8).prop_map(move |(v, sc, sr, max)| {
                let mut g = StatusGrid::new(c, r).unwrap();
                for (i, b) in v.iter().enumerate() {
                    g.cells[i] = match b {
                        0 => Status::Unknown,
                        1 => Status::Discovered,
                        _ => Status::Obstacle,
                    };
                }
                (g, (sc, sr), max)
            })
        })
    }

    proptest! {
        #[test]
        fn bfs_equals_the_reports_relaxation((g, s, max) in arb_grid(), report in any::<bool>()) {
            let mode = if report { FloodMode::Report } else { FloodMode::ObstaclesBlock };
            let h = flood(&g, s, max, mode).unwrap();
            prop_assert_eq!(&h.heights, &report_relaxation(&g, s, max as i32, mode));
            for (i, &v) in h.heights.iter().enumerate() {
                if g.cells[i] != Status::Unknown && v != UNREACHED { prop_assert_eq!(v, 0); }
                prop_assert!(v <= max as i32);
            }
        }

        /// The flood's work is that of a plain breadth-first flood, whatever its queue does inside:
        /// phase 1 pops each reached cell once (every cell with a height), phase 2 each source (a reached
        /// known cell that propagates, or the robot's cell when it is unknown or an obstacle) and each
        /// reached unknown cell once. Sliced plans rely on it: the same work per tick, the same ticks.
        #[test]
        fn the_floods_work_is_one_pop_per_reached_cell_and_per_lowered_one((g, s, max) in arb_grid(), report in any::<bool>()) {
            let mode = if report { FloodMode::Report } else { FloodMode::ObstaclesBlock };
            let h = flood(&g, s, max, mode).unwrap();
            let start = s.1 * g.cols + s.0;
            let propagates = |st: Status| st != Status::Obstacle || report;
            let reached = h.heights.iter().filter(|&&v| v != UNREACHED).count() as u64;
            let known_sources = (0..g.cells.len())
                .filter(|&i| h.heights[i] != UNREACHED && g.cells[i] != Status::Unknown && propagates(g.cells[i]))
                .count() as u64;
            let unknown = (0..g.cells.len()).filter(|&i| i != start && h.heights[i] != UNREACHED && g.cells[i] == Status::Unknown).count() as u64;
            let start_source = u64::from(g.cells[start] == Status::Unknown || !propagates(g.cells[start]));
            let mut job = FloodJob::new(&g, s, max, mode).unwrap();
            let mut w = crate::discovery::planner::Work::unlimited();
            prop_assert!(job.step(&g, &mut w).is_some());
            prop_assert_eq!(w.used(), reached + known_sources + start_source + unknown);
        }
    }
}
