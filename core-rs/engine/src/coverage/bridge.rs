//! The way to the sweep's next cell when the coverage cells do not lead there.
//!
//! `ordering` reaches its targets through coverage cells with a stand, and a stand keeps the full
//! sweeping clearance (radius and wall margin). A doorway or a gap between furniture can be too narrow
//! for a stand and still wide enough to drive through, so the robot can end a pass in a part of the
//! floor whose stands connect to nothing still to sweep: the pass would end with most of the floor
//! left. The bridge plans over the fine map instead, at the body's radius as the way home does, to the
//! nearest target's stand, and is sliced by the work allowance like every planner.

use std::collections::HashMap;

use super::grid::{CoverageGrid, Key};
use super::ordering::{is_target, point_for, Pass};
use crate::discovery::planner::{AstarJob, NearestJob, PassGrid, Work};
use crate::maps::exploration::ExplorationMap;

/// Fine cells a robot standing in the inflated margin may cross to get out of it.
const WAY_OUT_CELLS: usize = 4;
/// A way point every this many fine cells of the path.
const WAYPOINT_EVERY_CELLS: usize = 3;
/// How much under the body's radius obstacles are inflated, tried in turn while nothing is reached.
/// The first is the way home's (the map's wall cells sit up to half a cell inside the real wall). The
/// robot can stand in a pocket whose way in is narrower on its map than its body — it drove in, and
/// hits from slanting rays thicken the walls either side — so narrower ways are tried before the pass
/// is given up; a tight one costs a bump or two, which the spline navigation backs off from.
const SHRINK_MM: [f64; 3] = [15.0, 50.0, 90.0];

/// Fine cell of each target's stand, with its coverage cell and the stand, mm.
type Targets = HashMap<(i32, i32), (Key, (f64, f64))>;

#[derive(Debug, Clone)]
enum Search {
    Nearest(NearestJob),
    Path { job: AstarJob, target: Key, stand_mm: (f64, f64) },
}

/// One search for a way to the nearest target of a pass.
#[derive(Debug, Clone)]
pub struct Bridge {
    grid: PassGrid,
    radius_mm: f64,
    /// Index into `SHRINK_MM` of the grid in hand.
    level: usize,
    start: (i32, i32),
    targets: Targets,
    search: Search,
}

#[derive(Debug, Clone, PartialEq)]
pub enum BridgeStep {
    /// Call again with more work.
    Working,
    /// Drive through these points (mm): the last one is the stand of `target`.
    Found { target: Key, points_mm: Vec<(f64, f64)> },
    /// No target of the pass can be reached on the map either.
    Unreachable,
}

impl Bridge {
    /// `None` when the pass has no target left at all.
    pub fn new(cov: &CoverageGrid, map: &ExplorationMap, from_mm: (f64, f64), pass: Pass) -> Option<Self> {
        let targets: Targets = cov
            .cells()
            .filter(|(k, _)| is_target(cov, *k, pass))
            .filter_map(|(k, _)| point_for(cov, k, pass).map(|p| (map.cell_of(p.0, p.1), (k, p))))
            .collect();
        if targets.is_empty() {
            return None;
        }
        let radius_mm = cov.settings().radius_mm;
        let start = map.cell_of(from_mm.0, from_mm.1);
        let (grid, search) = Self::search(map, radius_mm, 0, start, &targets);
        Some(Self { grid, radius_mm, level: 0, start, targets, search })
    }

    fn search(map: &ExplorationMap, radius_mm: f64, level: usize, start: (i32, i32), targets: &Targets) -> (PassGrid, Search) {
        let mut grid = PassGrid::from_exploration(map, (radius_mm - SHRINK_MM[level]).max(0.0), 2, false);
        grid.open_way_out(start, WAY_OUT_CELLS);
        let mut cells: Vec<(i32, i32)> = targets.keys().copied().collect();
        // The same answer every run: the map's iteration order is not part of the result.
        cells.sort_unstable();
        let job = NearestJob::new(&grid, start, &cells);
        (grid, Search::Nearest(job))
    }

    pub fn step(&mut self, map: &ExplorationMap, work: &mut Work) -> BridgeStep {
        loop {
            match &mut self.search {
                Search::Nearest(job) => match job.step(&self.grid, work) {
                    None => return BridgeStep::Working,
                    Some(None) if self.level + 1 < SHRINK_MM.len() => {
                        self.level += 1;
                        (self.grid, self.search) = Self::search(map, self.radius_mm, self.level, self.start, &self.targets);
                        if !work.take_batch(1) {
                            return BridgeStep::Working;
                        }
                    }
                    Some(None) => return BridgeStep::Unreachable,
                    Some(Some((_, mut found))) => {
                        found.sort_unstable();
                        let Some((cell, (target, stand_mm))) = found.first().and_then(|c| self.targets.get(c).map(|t| (*c, *t))) else {
                            return BridgeStep::Unreachable;
                        };
                        self.search = Search::Path { job: AstarJob::new(&self.grid, self.start, cell), target, stand_mm };
                    }
                },
                Search::Path { job, target, stand_mm } => match job.step(&self.grid, work) {
                    None => return BridgeStep::Working,
                    Some(None) => return BridgeStep::Unreachable,
                    Some(Some(path)) => {
                        // The path's own ends are the robot's cell and the stand's cell: the stand
                        // itself ends the way.
                        let n = path.cells.len();
                        let mut points_mm: Vec<(f64, f64)> = path
                            .cells
                            .iter()
                            .enumerate()
                            .filter(|(i, _)| *i > 0 && *i + 1 < n && i % WAYPOINT_EVERY_CELLS == 0)
                            .map(|(_, &(c, r))| map.cell_center_mm(c, r))
                            .collect();
                        points_mm.push(*stand_mm);
                        return BridgeStep::Found { target: *target, points_mm };
                    }
                },
            }
        }
    }
}
