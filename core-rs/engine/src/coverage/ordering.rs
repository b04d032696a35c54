//! Which coverage cells to sweep next, in what order.
//!
//! Three passes, as a cleaning robot does them: the edges first (the cells along walls and furniture,
//! followed round from one to the next), then the interior in boustrophedon lanes (on along the lane
//! until the next cell is swept or blocked, one lane over, back the other way), and at the end the cells
//! whose floor is still partly unswept, each tried once from the stand that sweeps the most of it. A run
//! ends where the lanes can go no further (a critical point of the boustrophedon decomposition); the
//! next one starts at the nearest cell still to sweep, reached over the shortest way through sweepable
//! cells (BA*'s backtracking, Viet et al. 2013, with a breadth-first search on the coarse grid). Every
//! run is planned on the map as it is now, so what the sweep discovers is planned around on the next.

use std::collections::{HashMap, HashSet, VecDeque};

use super::grid::{CoverageGrid, Key};
use crate::maps::exploration::ExplorationMap;

/// A cell still counts as to be swept while at least this many of its fine cells are unswept.
pub const MIN_UNSWEPT: u32 = 2;
/// The go-back pass visits a stand only when it would sweep at least this many unswept fine cells.
pub const MIN_MISSED_GAIN: u32 = 3;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    Edges,
    Interior,
    Missed,
}

impl Pass {
    /// The pass after this one, `None` after the last.
    pub fn next(self) -> Option<Pass> {
        match self {
            Pass::Edges => Some(Pass::Interior),
            Pass::Interior => Some(Pass::Missed),
            Pass::Missed => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Pass::Edges => "edges",
            Pass::Interior => "interior",
            Pass::Missed => "missed",
        }
    }
}

/// One planned run: the way there (anchors of the cells passed, not swept on purpose) and the cells to
/// sweep, each with the point the robot's centre passes.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    pub pass: Pass,
    pub transit: Vec<(Key, (f64, f64))>,
    pub sweep: Vec<(Key, (f64, f64))>,
    /// Coverage cells the search looked at (its cost).
    pub expanded: usize,
}

impl Run {
    /// Every point of the run in driving order, mm.
    pub fn points_mm(&self) -> Vec<(f64, f64)> {
        self.transit.iter().chain(self.sweep.iter()).map(|(_, p)| *p).collect()
    }
}

/// Is this cell still to be swept in this pass?
pub fn is_target(grid: &CoverageGrid, key: Key, pass: Pass) -> bool {
    let Some(c) = grid.cell(key) else { return false };
    // Given up in the first passes; the go-back pass still tries it once.
    if grid.given_up(key) && pass != Pass::Missed {
        return false;
    }
    match pass {
        Pass::Edges => c.edge && c.anchor_mm.is_some() && c.unswept >= MIN_UNSWEPT && !grid.visited(key),
        Pass::Interior => c.anchor_mm.is_some() && c.unswept >= MIN_UNSWEPT && !grid.visited(key),
        Pass::Missed => c.missed_anchor_mm.is_some() && c.missed_gain >= MIN_MISSED_GAIN && !grid.missed_tried(key),
    }
}

/// Where the robot's centre stands to sweep `key` in `pass`.
pub fn point_for(grid: &CoverageGrid, key: Key, pass: Pass) -> Option<(f64, f64)> {
    let c = grid.cell(key)?;
    if pass == Pass::Missed {
        c.missed_anchor_mm
    } else {
        c.anchor_mm
    }
}

/// How many rings of cells around a robot standing where no stand is are searched for one to start from.
const SEED_RINGS: i32 = 4;
const FOUR: [(i32, i32); 4] = [(1, 0), (-1, 0), (0, 1), (0, -1)];
const EIGHT: [(i32, i32); 8] = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)];

fn add(k: Key, d: (i32, i32)) -> Key {
    (k.0 + d.0, k.1 + d.1)
}

/// The next run of `pass` from the robot at `from_mm`, at most `max_sweep` cells long; `None` when the
/// pass has nothing left that can be reached. `heading` is the direction of the last lane (its sign is
/// kept when the new run is laid along the same axis), as a unit step (±1, 0) or (0, ±1).
pub fn next_run(grid: &CoverageGrid, map: &ExplorationMap, from_mm: (f64, f64), heading: (i32, i32), pass: Pass, max_sweep: usize) -> Option<Run> {
    let start = grid.key_of(from_mm.0, from_mm.1);
    let (target, transit, expanded) = nearest_target(grid, start, pass)?;
    let mut run = Run { pass, transit, sweep: Vec::new(), expanded };
    let first = point_for(grid, target, pass)?;
    run.sweep.push((target, first));
    match pass {
        Pass::Missed => {}
        Pass::Edges => follow_edges(grid, map, &mut run, max_sweep),
        Pass::Interior => lanes(grid, map, &mut run, heading, max_sweep),
    }
    Some(run)
}

/// Breadth-first over cells with a stand (4-neighbours, so a diagonal step cannot cut a wall's corner)
/// to the nearest target; the way there excludes the start cell.
fn nearest_target(grid: &CoverageGrid, start: Key, pass: Pass) -> Option<(Key, Vec<(Key, (f64, f64))>, usize)> {
    let standable = |k: Key| grid.cell(k).is_some_and(|c| c.anchor_mm.is_some());
    let mut parent: HashMap<Key, Option<Key>> = HashMap::new();
    let mut queue = VecDeque::new();
    if standable(start) {
        parent.insert(start, None);
        queue.push_back(start);
    } else {
        // The robot stands where no stand is (pressed to a wall, or its map drifted under it): start
        // from the standable cells of the nearest ring around it that has any.
        for ring in 1..=SEED_RINGS {
            for dj in -ring..=ring {
                for di in -ring..=ring {
                    let k = add(start, (di, dj));
                    if (di.abs() == ring || dj.abs() == ring) && standable(k) {
                        parent.insert(k, None);
                        queue.push_back(k);
                    }
                }
            }
            if !queue.is_empty() {
                break;
            }
        }
    }
    let mut expanded = 0;
    while let Some(k) = queue.pop_front() {
        expanded += 1;
        if is_target(grid, k, pass) {
            let mut way = Vec::new();
            let mut at = parent[&k];
            while let Some(p) = at {
                way.push(p);
                at = parent[&p];
            }
            way.reverse();
            // The first cell of the way is the start (or one next to it): the robot is there already.
            let skip = usize::from(way.first().is_some_and(|&f| f == start || parent[&f].is_none()));
            let transit = way.into_iter().skip(skip).filter_map(|c| grid.cell(c).and_then(|g| g.anchor_mm).map(|p| (c, p))).collect();
            return Some((k, transit, expanded));
        }
        for d in FOUR {
            let n = add(k, d);
            if !parent.contains_key(&n) && standable(n) {
                parent.insert(n, Some(k));
                queue.push_back(n);
            }
        }
    }
    None
}

/// Round the edge cells from the first: each step to a neighbouring edge cell still to sweep, the one
/// that turns least from the last step, reachable in a straight line.
fn follow_edges(grid: &CoverageGrid, map: &ExplorationMap, run: &mut Run, max_sweep: usize) {
    let mut taken: HashSet<Key> = run.sweep.iter().map(|(k, _)| *k).collect();
    let mut dir: Option<(i32, i32)> = None;
    while run.sweep.len() < max_sweep {
        let (at, p) = *run.sweep.last().expect("the run starts with its target");
        let turn = |d: (i32, i32)| match dir {
            None => 0.0,
            Some(prev) => {
                let a = f64::from(prev.1).atan2(f64::from(prev.0));
                let b = f64::from(d.1).atan2(f64::from(d.0));
                let t = (b - a).abs();
                t.min(std::f64::consts::TAU - t)
            }
        };
        let mut options: Vec<(i32, i32)> = EIGHT.iter().copied().filter(|&d| {
            let n = add(at, d);
            !taken.contains(&n) && is_target(grid, n, Pass::Edges)
        }).collect();
        options.sort_by(|a, b| turn(*a).total_cmp(&turn(*b)).then(a.cmp(b)));
        let Some((d, n, q)) = options.into_iter().find_map(|d| {
            let n = add(at, d);
            let q = point_for(grid, n, Pass::Edges)?;
            grid.segment_clear(map, p, q).then_some((d, n, q))
        }) else {
            break;
        };
        taken.insert(n);
        run.sweep.push((n, q));
        dir = Some(d);
    }
}

/// Boustrophedon lanes from the first cell: along the lane while the next cell is still to sweep, else
/// one lane over (and back the other way), else the run ends.
fn lanes(grid: &CoverageGrid, map: &ExplorationMap, run: &mut Run, heading: (i32, i32), max_sweep: usize) {
    let start = run.sweep[0].0;
    let reach = |d: (i32, i32)| {
        let mut n = 0;
        let mut k = add(start, d);
        while n < 64 && is_target(grid, k, Pass::Interior) {
            n += 1;
            k = add(k, d);
        }
        n
    };
    // Lay the lanes along the axis with the longer free run from the first cell, so a corridor is swept
    // along its length, not across it.
    let along_x = reach((1, 0)) + reach((-1, 0)) >= reach((0, 1)) + reach((0, -1));
    let mut d = if along_x {
        if heading.0 != 0 { (heading.0, 0) } else if reach((1, 0)) >= reach((-1, 0)) { (1, 0) } else { (-1, 0) }
    } else if heading.1 != 0 {
        (0, heading.1)
    } else if reach((0, 1)) >= reach((0, -1)) {
        (0, 1)
    } else {
        (0, -1)
    };
    if reach(d) == 0 && reach((-d.0, -d.1)) > 0 {
        d = (-d.0, -d.1);
    }
    let mut side = if along_x { (0, 1) } else { (1, 0) };
    let mut taken: HashSet<Key> = HashSet::from([start]);
    while run.sweep.len() < max_sweep {
        let (at, p) = *run.sweep.last().expect("the run starts with its target");
        let step = |dd: (i32, i32)| -> Option<(Key, (f64, f64))> {
            let n = add(at, dd);
            if taken.contains(&n) || !is_target(grid, n, Pass::Interior) {
                return None;
            }
            let q = point_for(grid, n, Pass::Interior)?;
            grid.segment_clear(map, p, q).then_some((n, q))
        };
        let minus_side = (-side.0, -side.1);
        let next = if let Some(x) = step(d) {
            x
        } else if let Some(x) = step(side) {
            d = (-d.0, -d.1);
            x
        } else if let Some(x) = step(minus_side) {
            d = (-d.0, -d.1);
            side = minus_side;
            x
        } else {
            break;
        };
        taken.insert(next.0);
        run.sweep.push(next);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coverage::grid::tests::room;
    use crate::coverage::grid::{CoverageGrid, CoverageSettings};

    fn grid_of(m: &ExplorationMap) -> CoverageGrid {
        let mut g = CoverageGrid::new(CoverageSettings::default(), 100.0).unwrap();
        g.update_all(m);
        g
    }

    #[test]
    fn the_edges_come_first_and_go_round_the_room() {
        let m = room(30, 21);
        let g = grid_of(&m);
        let run = next_run(&g, &m, (1500.0, 1000.0), (1, 0), Pass::Edges, 1000).expect("edges to sweep");
        assert!(run.sweep.iter().all(|(k, _)| g.cell(*k).unwrap().edge));
        // A 10 × 7 cell room has 2·10 + 2·5 = 30 edge cells, followed in one loop.
        assert_eq!(run.sweep.len(), 30, "{:?}", run.sweep.iter().map(|s| s.0).collect::<Vec<_>>());
        for w in run.sweep.windows(2) {
            let (a, b) = (w[0].0, w[1].0);
            assert!((a.0 - b.0).abs() <= 1 && (a.1 - b.1).abs() <= 1, "neighbours: {a:?} {b:?}");
        }
    }

    #[test]
    fn a_robot_standing_off_every_stand_still_finds_the_nearest_run() {
        // Two cells (600 mm) from the room, in a pocket the map shows no stand in: the search starts from
        // the nearest ring that has stands instead of giving up.
        let m = room(30, 21);
        let g = grid_of(&m);
        let run = next_run(&g, &m, (-650.0, 1000.0), (1, 0), Pass::Interior, 5).expect("a run from off the map");
        assert!(!run.sweep.is_empty());
    }

    #[test]
    fn interior_lanes_go_along_and_turn_one_lane_over() {
        let m = room(30, 21);
        let g = grid_of(&m);
        let run = next_run(&g, &m, (150.0, 150.0), (1, 0), Pass::Interior, 1000).expect("interior to sweep");
        let keys: Vec<Key> = run.sweep.iter().map(|s| s.0).collect();
        // Every step is one cell; the lane flips direction after each side step (boustrophedon).
        let mut flips = 0;
        for w in keys.windows(3) {
            let d1 = (w[1].0 - w[0].0, w[1].1 - w[0].1);
            let d2 = (w[2].0 - w[1].0, w[2].1 - w[1].1);
            assert_eq!(d1.0.abs() + d1.1.abs(), 1, "{keys:?}");
            if d1.1 != 0 && d2.0 != 0 {
                flips += 1;
            }
        }
        assert!(flips >= 5, "{flips} lane changes: {keys:?}");
        assert_eq!(keys.len(), 70, "one run sweeps a free rectangle whole");
    }
}
