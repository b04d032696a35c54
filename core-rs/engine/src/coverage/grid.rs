//! The coverage grid: the robot's fine map seen at the lane width.
//!
//! One coverage cell per `lane_mm` square of the floor (a block of whole fine cells). For each it keeps
//! where the robot's centre should stand to sweep it — its anchor: the free point nearest the cell's
//! centre that keeps the robot's edge `wall_margin_mm` off every obstacle cell; for a cell along a wall,
//! the point pressed against that wall instead, so the strip by the wall is swept — how many of its free
//! fine cells the footprint has not yet passed over, and which anchor would sweep the most of those
//! (the go-back pass at the end).
//!
//! Nothing is recomputed that did not change: `begin` turns the map's tiles changed since the last look
//! into dirty coverage cells (a tile and the reach of the clearance around it), `work` recomputes dirty
//! cells within a work allowance, so a large floor is brought up to date over several ticks.

use std::collections::{HashMap, HashSet, VecDeque};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::maps::exploration::{Cell, ExplorationMap, TILE_CELLS};

/// A coverage cell's (column, row).
pub type Key = (i32, i32);

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CoverageSettings {
    /// Side of a coverage cell and spacing of the sweep's lanes, mm. A little under the robot's width so
    /// that neighbouring lanes overlap and a pose that drifts a few centimetres leaves no strip unswept.
    pub lane_mm: f64,
    /// The robot's radius, mm.
    pub radius_mm: f64,
    /// How far the robot's edge keeps from the centre of the nearest obstacle cell, mm. A wall's surface
    /// lies somewhere in its obstacle cells; less margin sweeps closer to it and bumps more often.
    pub wall_margin_mm: f64,
}

impl Default for CoverageSettings {
    fn default() -> Self {
        Self { lane_mm: 300.0, radius_mm: 165.0, wall_margin_mm: 20.0 }
    }
}

#[derive(Debug, Error, PartialEq)]
pub enum CoverageSettingsError {
    #[error("{name} = {value} mm is outside the allowed range {min}..={max} mm")]
    Range { name: &'static str, value: f64, min: f64, max: f64 },
}

fn check_range(name: &'static str, value: f64, min: f64, max: f64) -> Result<(), CoverageSettingsError> {
    if value.is_finite() && (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(CoverageSettingsError::Range { name, value, min, max })
    }
}

/// What the grid knows of one coverage cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoverageCell {
    /// Where the robot's centre stands to sweep the cell, mm in the map's frame; `None` when the robot
    /// fits nowhere in it.
    pub anchor_mm: Option<(f64, f64)>,
    /// Part of the cell's floor lies closer to an obstacle than the robot's centre may go: a cell along
    /// a wall (or furniture), whose anchor hugs it.
    pub edge: bool,
    /// Free fine cells inside the cell, and those of them the footprint has not passed over yet.
    pub free: u32,
    pub unswept: u32,
    /// The anchor (inside the cell) that would sweep the most of the still-unswept fine cells around it,
    /// and how many it would.
    pub missed_anchor_mm: Option<(f64, f64)>,
    pub missed_gain: u32,
}

#[derive(Debug, Clone)]
pub struct CoverageGrid {
    s: CoverageSettings,
    fine_mm: f64,
    /// Fine cells per coverage cell side.
    k: i32,
    cells: HashMap<Key, CoverageCell>,
    /// The map version `begin` last looked at.
    seen_version: u64,
    dirty: VecDeque<Key>,
    queued: HashSet<Key>,
    visited: HashSet<Key>,
    missed_tried: HashSet<Key>,
    given_up: HashSet<Key>,
    recomputed: u64,
}

/// Work charged for recomputing one coverage cell, per fine cell in it: about the map reads it makes,
/// divided by the reads one flood expansion of the discovery planner makes, so one allowance means about
/// the same time in both.
const WORK_PER_FINE_CELL: u64 = 16;
/// Wall stands tried per coverage cell (bounds the work of a cell in a cluttered corner).
const MAX_WALL_STANDS: usize = 16;

impl CoverageGrid {
    /// A grid over a map of `fine_mm` cells. The lane must be at least one fine cell and no wider than
    /// the robot (wider lanes leave strips between them).
    pub fn new(s: CoverageSettings, fine_mm: f64) -> Result<Self, CoverageSettingsError> {
        check_range("radius_mm", s.radius_mm, 50.0, 500.0)?;
        check_range("fine cell_mm", fine_mm, 5.0, 1000.0)?;
        check_range("lane_mm", s.lane_mm, fine_mm.max(50.0), 2.0 * s.radius_mm)?;
        check_range("wall_margin_mm", s.wall_margin_mm, 0.0, 300.0)?;
        let k = ((s.lane_mm / fine_mm).round() as i32).max(1);
        Ok(Self {
            s,
            fine_mm,
            k,
            cells: HashMap::new(),
            seen_version: 0,
            dirty: VecDeque::new(),
            queued: HashSet::new(),
            visited: HashSet::new(),
            missed_tried: HashSet::new(),
            given_up: HashSet::new(),
            recomputed: 0,
        })
    }

    pub fn settings(&self) -> &CoverageSettings {
        &self.s
    }

    /// The real side of a coverage cell: `lane_mm` rounded to whole fine cells.
    pub fn cell_side_mm(&self) -> f64 {
        f64::from(self.k) * self.fine_mm
    }

    /// Least distance from the robot's centre to an obstacle cell's centre.
    pub fn clearance_mm(&self) -> f64 {
        self.s.radius_mm + self.s.wall_margin_mm
    }

    /// The coverage cell containing the point.
    pub fn key_of(&self, x_mm: f64, y_mm: f64) -> Key {
        let side = self.cell_side_mm();
        (to_index(x_mm / side), to_index(y_mm / side))
    }

    pub fn center_mm(&self, key: Key) -> (f64, f64) {
        let side = self.cell_side_mm();
        ((f64::from(key.0) + 0.5) * side, (f64::from(key.1) + 0.5) * side)
    }

    pub fn cell(&self, key: Key) -> Option<&CoverageCell> {
        self.cells.get(&key)
    }

    pub fn cells(&self) -> impl Iterator<Item = (Key, &CoverageCell)> + '_ {
        self.cells.iter().map(|(k, c)| (*k, c))
    }

    /// The robot's centre is at this point: every coverage cell whose anchor it passes within half a
    /// lane of counts as visited (a wall cell's anchor can lie in the next cell, towards its wall).
    pub fn visit(&mut self, x_mm: f64, y_mm: f64) {
        let (i, j) = self.key_of(x_mm, y_mm);
        let near = self.cell_side_mm() / 2.0;
        for dj in -1..=1 {
            for di in -1..=1 {
                let key = (i + di, j + dj);
                if let Some((ax, ay)) = self.cells.get(&key).and_then(|c| c.anchor_mm) {
                    if (ax - x_mm).hypot(ay - y_mm) <= near {
                        self.visited.insert(key);
                    }
                }
            }
        }
    }

    pub fn visited(&self, key: Key) -> bool {
        self.visited.contains(&key)
    }

    /// The go-back pass tries each cell once.
    pub fn mark_missed_tried(&mut self, key: Key) {
        self.missed_tried.insert(key);
    }

    pub fn missed_tried(&self, key: Key) -> bool {
        self.missed_tried.contains(&key)
    }

    /// The planner sent the robot here often enough without it arriving: no pass chooses it again.
    pub fn give_up(&mut self, key: Key) {
        self.given_up.insert(key);
    }

    /// The give-up was the robot's fault, not the cell's (see `CoveragePlanner::refund`).
    pub fn take_back_give_up(&mut self, key: Key) {
        self.given_up.remove(&key);
    }

    pub fn given_up(&self, key: Key) -> bool {
        self.given_up.contains(&key)
    }

    /// Coverage cells recomputed so far (the incremental update's cost, for the figures and tests).
    pub fn recomputed(&self) -> u64 {
        self.recomputed
    }

    /// True when every change `begin` has seen is worked in.
    pub fn up_to_date(&self) -> bool {
        self.dirty.is_empty()
    }

    /// Queue the coverage cells the map's changes since the last call can have altered: those over a
    /// changed tile and within the clearance's reach of it.
    pub fn begin(&mut self, map: &ExplorationMap) {
        if map.version() == self.seen_version {
            return;
        }
        let reach = (self.clearance_mm() / self.fine_mm).ceil() as i32 + 1;
        for (tc, tr) in map.changed_tiles_since(self.seen_version) {
            let (c0, r0) = (tc * TILE_CELLS - reach, tr * TILE_CELLS - reach);
            let (c1, r1) = ((tc + 1) * TILE_CELLS - 1 + reach, (tr + 1) * TILE_CELLS - 1 + reach);
            for j in r0.div_euclid(self.k)..=r1.div_euclid(self.k) {
                for i in c0.div_euclid(self.k)..=c1.div_euclid(self.k) {
                    if self.queued.insert((i, j)) {
                        self.dirty.push_back((i, j));
                    }
                }
            }
        }
        self.seen_version = map.version();
    }

    /// Recompute queued cells while `max_work` lasts (always at least one, so it makes progress);
    /// returns the work used.
    pub fn work(&mut self, map: &ExplorationMap, max_work: u64) -> u64 {
        let per_cell = WORK_PER_FINE_CELL * (self.k * self.k) as u64;
        let mut used = 0;
        while let Some(key) = self.dirty.front().copied() {
            if used > 0 && used + per_cell > max_work {
                break;
            }
            self.dirty.pop_front();
            self.queued.remove(&key);
            used += per_cell;
            self.recomputed += 1;
            match self.compute(map, key) {
                Some(c) => self.cells.insert(key, c),
                None => self.cells.remove(&key),
            };
        }
        used
    }

    /// `begin` and `work` without a limit (tests, one-shot use).
    pub fn update_all(&mut self, map: &ExplorationMap) {
        self.begin(map);
        self.work(map, u64::MAX);
    }

    /// Distance from the point to the nearest obstacle cell's centre within `reach_mm`, and that centre;
    /// infinite when there is none.
    pub fn nearest_obstacle(&self, map: &ExplorationMap, x_mm: f64, y_mm: f64, reach_mm: f64) -> (f64, Option<(f64, f64)>) {
        let (c0, r0) = map.cell_of(x_mm - reach_mm, y_mm - reach_mm);
        let (c1, r1) = map.cell_of(x_mm + reach_mm, y_mm + reach_mm);
        let mut best = (f64::INFINITY, None);
        for r in r0..=r1 {
            for c in c0..=c1 {
                if map.get(c, r) == Cell::Obstacle {
                    let (ox, oy) = map.cell_center_mm(c, r);
                    let d = (ox - x_mm).hypot(oy - y_mm);
                    if d < best.0 {
                        best = (d, Some((ox, oy)));
                    }
                }
            }
        }
        best
    }

    /// The robot's centre may stand here: on a free fine cell, its clearance from every obstacle kept.
    pub fn stand_ok(&self, map: &ExplorationMap, x_mm: f64, y_mm: f64) -> bool {
        map.get_at_mm(x_mm, y_mm).is_free() && self.nearest_obstacle(map, x_mm, y_mm, self.clearance_mm()).0 >= self.clearance_mm() - 1e-6
    }

    /// The robot can drive straight from `a` to `b` with its body off every obstacle cell's centre by
    /// half the margin (a straight wall followed at the full clearance passes; a corner cut does not).
    pub fn segment_clear(&self, map: &ExplorationMap, a: (f64, f64), b: (f64, f64)) -> bool {
        let need = self.s.radius_mm + self.s.wall_margin_mm / 2.0;
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let steps = (len / (self.fine_mm / 2.0)).ceil().max(1.0) as usize;
        (0..=steps).all(|i| {
            let t = i as f64 / steps as f64;
            let (x, y) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            map.get_at_mm(x, y) != Cell::Obstacle && self.nearest_obstacle(map, x, y, need).0 >= need
        })
    }

    /// One coverage cell from the fine map, or `None` when it holds no free floor.
    fn compute(&self, map: &ExplorationMap, key: Key) -> Option<CoverageCell> {
        let (c0, r0) = (key.0 * self.k, key.1 * self.k);
        let clear = self.clearance_mm();
        let (cx, cy) = self.center_mm(key);
        let (mut free, mut unswept) = (0u32, 0u32);
        let mut strip = false;
        // Candidate stands: fine cell centres with the clearance kept, and their distance to a wall.
        let mut stands: Vec<((f64, f64), f64, Option<(f64, f64)>)> = Vec::new();
        for r in r0..r0 + self.k {
            for c in c0..c0 + self.k {
                let cell = map.get(c, r);
                if !cell.is_free() {
                    continue;
                }
                free += 1;
                if cell != Cell::Open {
                    unswept += 1;
                }
                let p = map.cell_center_mm(c, r);
                let (d, o) = self.nearest_obstacle(map, p.0, p.1, clear + self.fine_mm);
                if d >= clear {
                    stands.push((p, d, o));
                } else {
                    strip = true;
                }
            }
        }
        if free == 0 {
            return None;
        }
        let dist_c = |p: (f64, f64)| (p.0 - cx).hypot(p.1 - cy);
        let centre = stands.iter().map(|s| s.0).min_by(|a, b| dist_c(*a).total_cmp(&dist_c(*b)));
        // An obstacle within one fine cell beyond the clearance also makes an edge cell: the strip along
        // it is narrower than a cell but still only swept from a stand pressed against it.
        let near_wall = stands.iter().any(|s| s.1 < clear + self.fine_mm);
        let edge = centre.is_some() && (strip || near_wall);
        let hugs = if edge { self.wall_stands(map, &stands) } else { Vec::new() };
        // The edge pass stands against the nearest wall: of the wall stands, the one nearest the centre.
        let anchor = if edge { hugs.iter().copied().min_by(|a, b| dist_c(*a).total_cmp(&dist_c(*b))).or(centre) } else { centre };
        let candidates: Vec<(f64, f64)> = hugs.iter().copied().chain(stands.iter().map(|s| s.0)).collect();
        let (missed_anchor_mm, missed_gain) = self.best_missed(map, &candidates, anchor);
        Some(CoverageCell { anchor_mm: anchor, edge, free, unswept, missed_anchor_mm, missed_gain })
    }

    /// Stands pressed against the walls: each stand near a wall moved along the line from each nearby
    /// obstacle cell to exactly the clearance, and once more from there (a corner has two walls), kept
    /// when the clearance from every obstacle still holds. At most `MAX_WALL_STANDS`.
    fn wall_stands(&self, map: &ExplorationMap, stands: &[((f64, f64), f64, Option<(f64, f64)>)]) -> Vec<(f64, f64)> {
        let clear = self.clearance_mm();
        let reach = clear + 1.5 * self.fine_mm;
        let mut out: Vec<(f64, f64)> = Vec::new();
        let mut frontier: Vec<(f64, f64)> = stands.iter().filter(|s| s.1 < reach).map(|s| s.0).collect();
        for _round in 0..2 {
            let mut next = Vec::new();
            for p in frontier {
                let (c0, r0) = map.cell_of(p.0 - reach, p.1 - reach);
                let (c1, r1) = map.cell_of(p.0 + reach, p.1 + reach);
                for r in r0..=r1 {
                    for c in c0..=c1 {
                        if map.get(c, r) != Cell::Obstacle || out.len() >= MAX_WALL_STANDS {
                            continue;
                        }
                        let o = map.cell_center_mm(c, r);
                        let d = (p.0 - o.0).hypot(p.1 - o.1);
                        if d <= clear + 1e-6 || d > reach {
                            continue;
                        }
                        let q = (o.0 + (p.0 - o.0) * clear / d, o.1 + (p.1 - o.1) * clear / d);
                        let fresh = out.iter().all(|e| (e.0 - q.0).hypot(e.1 - q.1) > 10.0);
                        if fresh && map.get_at_mm(q.0, q.1).is_free() && self.nearest_obstacle(map, q.0, q.1, clear).0 >= clear - 1e-6 {
                            out.push(q);
                            next.push(q);
                        }
                    }
                }
            }
            frontier = next;
        }
        out
    }

    /// Of the stands (and the anchor), the one whose footprint covers the most unswept free fine cells.
    fn best_missed(&self, map: &ExplorationMap, stands: &[(f64, f64)], anchor: Option<(f64, f64)>) -> (Option<(f64, f64)>, u32) {
        let reach = self.s.radius_mm - self.fine_mm / 4.0;
        let mut best: (Option<(f64, f64)>, u32) = (None, 0);
        for p in anchor.into_iter().chain(stands.iter().copied()) {
            let (c0, r0) = map.cell_of(p.0 - reach, p.1 - reach);
            let (c1, r1) = map.cell_of(p.0 + reach, p.1 + reach);
            let mut n = 0;
            for r in r0..=r1 {
                for c in c0..=c1 {
                    let cell = map.get(c, r);
                    let (x, y) = map.cell_center_mm(c, r);
                    if cell == Cell::SeenFree && (x - p.0).hypot(y - p.1) <= reach {
                        n += 1;
                    }
                }
            }
            if n > best.1 {
                best = (Some(p), n);
            }
        }
        best
    }
}

fn to_index(v: f64) -> i32 {
    v.floor().clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A `w`×`h` fine-cell room of SeenFree floor with an Obstacle ring around it (100 mm cells).
    pub(crate) fn room(w: i32, h: i32) -> ExplorationMap {
        let mut m = ExplorationMap::new(100.0).unwrap();
        for r in -1..=h {
            for c in -1..=w {
                let wall = r < 0 || c < 0 || r >= h || c >= w;
                m.set(c, r, if wall { Cell::Obstacle } else { Cell::SeenFree });
            }
        }
        m
    }

    #[test]
    fn anchors_keep_the_clearance_and_wall_cells_hug_the_wall() {
        let m = room(30, 30);
        let mut g = CoverageGrid::new(CoverageSettings::default(), 100.0).unwrap();
        g.update_all(&m);
        let clear = g.clearance_mm();
        for (key, c) in g.cells() {
            let a = c.anchor_mm.expect("every cell of an empty 3 m room has a stand");
            assert!(g.nearest_obstacle(&m, a.0, a.1, 1000.0).0 >= clear - 1e-6, "{key:?} {a:?}");
        }
        // The wall cell centres are at x = −50 mm: the first column's anchor is exactly the clearance off.
        let first = g.cell((0, 5)).unwrap();
        assert!(first.edge);
        assert!((first.anchor_mm.unwrap().0 - (-50.0 + clear)).abs() < 1e-6, "{first:?}");
        // A middle cell is no edge and stands at its centre's nearest fine cell.
        let mid = g.cell((5, 5)).unwrap();
        assert!(!mid.edge);
        assert_eq!(mid.anchor_mm, Some((1650.0, 1650.0)));
        assert_eq!((mid.free, mid.unswept), (9, 9));
    }

    #[test]
    fn only_cells_near_a_change_are_recomputed() {
        let mut m = room(100, 100);
        let mut g = CoverageGrid::new(CoverageSettings::default(), 100.0).unwrap();
        g.update_all(&m);
        let first = g.recomputed();
        assert!(first >= 34 * 34, "{first}");
        // Nothing changed: nothing recomputed.
        g.update_all(&m);
        assert_eq!(g.recomputed(), first);
        // One cell swept in the middle: one tile and its margin, far fewer than the whole floor.
        m.set(50, 50, Cell::Open);
        g.update_all(&m);
        let again = g.recomputed() - first;
        assert!(again > 0 && again < 200, "{again}");
        assert_eq!(g.cell(g.key_of(5050.0, 5050.0)).unwrap().unswept, 8);
    }

    #[test]
    fn work_is_sliced_and_finishes() {
        let m = room(60, 60);
        let mut g = CoverageGrid::new(CoverageSettings::default(), 100.0).unwrap();
        g.begin(&m);
        let mut slices = 0;
        while !g.up_to_date() {
            let used = g.work(&m, 20_000);
            assert!(used <= 20_000);
            slices += 1;
        }
        assert!(slices > 1, "a 6 m room takes more than one slice: {slices}");
        let mut whole = CoverageGrid::new(CoverageSettings::default(), 100.0).unwrap();
        whole.update_all(&m);
        for (k, c) in whole.cells() {
            assert_eq!(g.cell(k), Some(c));
        }
    }

    #[test]
    fn bad_settings_are_refused_naming_the_value() {
        let s = CoverageSettings { lane_mm: 400.0, ..CoverageSettings::default() };
        let e = CoverageGrid::new(s, 100.0).unwrap_err().to_string();
        assert!(e.contains("lane_mm = 400"), "{e}");
        let s = CoverageSettings { wall_margin_mm: f64::NAN, ..CoverageSettings::default() };
        assert!(CoverageGrid::new(s, 100.0).is_err());
    }
}
