//! The way to the coverage sweep's next cell when the coverage cells do not lead there.
//!
//! `coverage::ordering` reaches its targets through coverage cells with a stand, and a stand keeps the full
//! sweeping clearance (radius and wall margin). A doorway or a gap between furniture can be too narrow
//! for a stand and still wide enough to drive through, so the robot can end a pass in a part of the
//! floor whose stands connect to nothing still to sweep: the pass would end with most of the floor
//! left. The bridge plans over the fine map instead, at the body's radius as the way home does, to the
//! nearest target's stand, and is sliced by the work allowance like every planner.

use std::collections::HashMap;

use super::planner::{AstarJob, NearestJob, PassGrid, Work};
use crate::coverage::grid::Key;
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
    /// A search from the robot at `from_mm` to the nearest of `targets` (coverage cells and their
    /// stands, mm) for a body of `radius_mm`; `None` when there is no target at all.
    pub fn new(targets: &[(Key, (f64, f64))], map: &ExplorationMap, from_mm: (f64, f64), radius_mm: f64) -> Option<Self> {
        let targets: Targets = targets.iter().map(|&(k, p)| (map.cell_of(p.0, p.1), (k, p))).collect();
        if targets.is_empty() {
            return None;
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coverage::{CoveragePlanner, CoverageSettings, PlanStep};
    use crate::geometry::Pose;
    use crate::maps::exploration::Cell;

    /// Two 1.5 × 2 m rooms (100 mm cells) either side of a 300 mm wall with a 200 mm gap in it: too
    /// narrow for a sweeping stand and for the way home's inflation, as a doorway can look on a map
    /// whose walls the hits have thickened.
    fn two_rooms() -> ExplorationMap {
        let mut m = ExplorationMap::new(100.0).unwrap();
        for r in 0..22 {
            for c in 0..35 {
                let outer = r == 0 || c == 0 || r == 21 || c == 34;
                let wall = (16..=18).contains(&c) && !(10..=11).contains(&r);
                m.set(c, r, if outer || wall { Cell::Obstacle } else { Cell::SeenFree });
            }
        }
        m
    }

    /// An ideal robot (straight lines, its footprint marked as it goes) swept by the coverage planner,
    /// with or without the bridge; the fine cells of the right room swept, and the bridges driven.
    fn sweep_from_the_left(bridge: bool) -> (usize, usize, u32) {
        let mut m = two_rooms();
        let s = CoverageSettings::default();
        let mut p = CoveragePlanner::new(s, 100.0).unwrap();
        let mut at = (500.0, 1000.0);
        let mark = |m: &mut ExplorationMap, p: &mut CoveragePlanner, x: f64, y: f64| {
            m.mark_footprint(Pose { x_mm: x, y_mm: y, heading_deg: 0.0 }, s.radius_mm).unwrap();
            p.visit(x, y);
        };
        mark(&mut m, &mut p, at.0, at.1);
        for _ in 0..5_000 {
            let (step, _) = p.step(&m, at, 20_000);
            let points = match step {
                PlanStep::Working => continue,
                PlanStep::Done => break,
                PlanStep::Stranded if !bridge => continue,
                PlanStep::Stranded => {
                    let Some(mut b) = Bridge::new(&p.targets(), &m, at, s.radius_mm) else { continue };
                    match b.step(&m, &mut Work::unlimited()) {
                        BridgeStep::Found { target, points_mm } => match p.bridged(target, at, &points_mm) {
                            PlanStep::Drive { points_mm, .. } => points_mm,
                            other => panic!("a bridged run is driven: {other:?}"),
                        },
                        _ => continue,
                    }
                }
                PlanStep::Drive { points_mm, .. } => points_mm,
            };
            for q in points {
                let n = ((q.x - at.0).hypot(q.y - at.1) / 20.0).ceil().max(1.0) as usize;
                for i in 1..=n {
                    let t = i as f64 / n as f64;
                    let (x, y) = (at.0 + (q.x - at.0) * t, at.1 + (q.y - at.1) * t);
                    assert!(m.get_at_mm(x, y) != Cell::Obstacle, "the way never enters a wall: ({x:.0}, {y:.0})");
                    mark(&mut m, &mut p, x, y);
                }
                at = (q.x, q.y);
            }
        }
        let right: Vec<(i32, i32)> = (19..=33).flat_map(|c| (1..=20).map(move |r| (c, r))).collect();
        let swept = right.iter().filter(|&&(c, r)| m.get(c, r) == Cell::Open).count();
        (swept, right.len(), p.figures().bridges)
    }

    #[test]
    fn a_pocket_whose_way_out_is_too_narrow_for_a_stand_is_left_for_the_rest_of_the_floor() {
        let (swept, of, bridges) = sweep_from_the_left(true);
        assert!(bridges >= 1, "the way out is planned over the fine map");
        assert!(swept as f64 >= 0.85 * of as f64, "the right room is swept too: {swept} of {of} cells");
        // Without the bridge the sweep ends in the left room.
        let (swept, _, bridges) = sweep_from_the_left(false);
        assert_eq!((swept, bridges), (0, 0));
    }

    #[test]
    fn no_target_no_search_and_a_walled_off_target_is_unreachable() {
        let m = two_rooms();
        assert!(Bridge::new(&[], &m, (500.0, 1000.0), 165.0).is_none());
        let mut closed = m.clone();
        for r in 10..=11 {
            for c in 16..=18 {
                closed.set(c, r, Cell::Obstacle);
            }
        }
        let mut b = Bridge::new(&[((9, 3), (2500.0, 1000.0))], &closed, (500.0, 1000.0), 165.0).unwrap();
        assert_eq!(b.step(&closed, &mut Work::unlimited()), BridgeStep::Unreachable);
    }
}
