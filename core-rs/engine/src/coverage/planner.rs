//! The coverage planner: the grid kept up to date, the passes in order, one run at a time.
//!
//! `step` is resumable: the grid's update is sliced by the work allowance, and a run is planned only
//! once the grid has caught up with the map (the robot holds still meanwhile). A target the robot was
//! sent to `MAX_ATTEMPTS` times without reaching it is given up, so a cell the map shows as reachable
//! but the floor does not cannot hold the sweep forever.

use std::collections::HashMap;

use nalgebra::Vector2;

use super::grid::{CoverageGrid, CoverageSettings, CoverageSettingsError, Key};
use super::ordering::{is_target, next_run, point_for, Pass};
use super::path::run_waypoints_mm;
use crate::maps::exploration::ExplorationMap;

/// Runs sent to one target before it is given up.
pub const MAX_ATTEMPTS: u8 = 3;
/// Longest run in coverage cells: the sweep re-plans at least this often, on the map as it is then.
pub const MAX_RUN_CELLS: usize = 40;

#[derive(Debug, Clone, PartialEq)]
pub enum PlanStep {
    /// The grid is still catching up with the map: call again next tick.
    Working,
    /// Drive through these points (mm, the map's frame), then call again.
    Drive { pass: Pass, points_mm: Vec<Vector2<f64>> },
    /// The pass in hand has cells left, but no stand leads to them from here: plan a way to one of
    /// `targets()` over the fine map and report it with `bridged`, or call `step` again to go on with
    /// the next pass.
    Stranded,
    /// Every pass is done: nothing reachable is left to sweep.
    Done,
}

/// What a planner did, for the figures; summed over the planners of one run (a task that maps
/// between two sweeps starts a fresh planner for the second, and the first's work still counts).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PlannerFigures {
    pub runs: u32,
    pub given_up: u32,
    pub bridges: u32,
    pub passes_skipped: u32,
    /// Per pass (edges, interior, missed), the way there included, mm.
    pub planned_mm: [f64; 3],
    pub cells_recomputed: u64,
}

impl std::ops::Add for PlannerFigures {
    type Output = PlannerFigures;

    fn add(self, o: PlannerFigures) -> PlannerFigures {
        PlannerFigures {
            runs: self.runs + o.runs,
            given_up: self.given_up + o.given_up,
            bridges: self.bridges + o.bridges,
            passes_skipped: self.passes_skipped + o.passes_skipped,
            planned_mm: [0, 1, 2].map(|i| self.planned_mm[i] + o.planned_mm[i]),
            cells_recomputed: self.cells_recomputed + o.cells_recomputed,
        }
    }
}

#[derive(Debug, Clone)]
pub struct CoveragePlanner {
    grid: CoverageGrid,
    pass: Pass,
    heading: (i32, i32),
    begun: bool,
    attempts: HashMap<Key, u8>,
    /// Runs, give-ups, bridges, skipped passes and planned length so far (`cells_recomputed` is the
    /// grid's own count, filled in by `figures`).
    counts: PlannerFigures,
    /// `Stranded` was said for the pass in hand: the next `step` that finds no run goes on to the next.
    stranded: bool,
    /// The target of the last run planned (bridged or not), and whether planning it gave it up.
    last_target: Option<(Key, bool)>,
}

impl CoveragePlanner {
    pub fn new(s: CoverageSettings, fine_mm: f64) -> Result<Self, CoverageSettingsError> {
        Ok(Self { grid: CoverageGrid::new(s, fine_mm)?, pass: Pass::Edges, heading: (1, 0), begun: false, attempts: HashMap::new(), counts: PlannerFigures::default(), stranded: false, last_target: None })
    }

    pub fn grid(&self) -> &CoverageGrid {
        &self.grid
    }

    #[cfg(test)]
    pub(crate) fn grid_mut_for_tests(&mut self) -> &mut CoverageGrid {
        &mut self.grid
    }

    pub fn pass(&self) -> Pass {
        self.pass
    }

    /// The map has grown where the sweep had not been (an exploration trip to a frontier): start the
    /// passes over, so the new floor gets its edges and lanes too. What was swept stays visited.
    pub fn reopen(&mut self) {
        self.pass = Pass::Edges;
        self.stranded = false;
    }

    /// The pass in hand has stopped gaining floor (its runs fail, or sweep nothing new): go on with the
    /// next one, so a wall-following pass that the map's bends keep spoiling does not cost the lanes
    /// and the go-back pass. False in the last pass.
    pub fn skip_pass(&mut self) -> bool {
        match self.pass.next() {
            Some(p) => {
                self.pass = p;
                self.stranded = false;
                self.counts.passes_skipped += 1;
                true
            }
            None => false,
        }
    }

    /// The robot keeps bumping at this point (mm): no pass, the go-back one included, sends it to a cell
    /// whose stand or centre lies within `radius_mm` of it. Returns how many cells were given up.
    pub fn give_up_around(&mut self, x_mm: f64, y_mm: f64, radius_mm: f64) -> usize {
        let near = |p: (f64, f64)| (p.0 - x_mm).hypot(p.1 - y_mm) <= radius_mm;
        let keys: Vec<Key> = self.grid.cells()
            .filter(|(k, c)| near(self.grid.center_mm(*k)) || c.anchor_mm.is_some_and(near) || c.missed_anchor_mm.is_some_and(near))
            .map(|(k, _)| k)
            .filter(|k| !(self.grid.given_up(*k) && self.grid.missed_tried(*k)))
            .collect();
        for k in &keys {
            self.grid.give_up(*k);
            self.grid.mark_missed_tried(*k);
        }
        keys.len()
    }

    /// The last run was stopped before it got going, by something at the robot's own stand: it does not
    /// count against its target.
    pub fn refund(&mut self) {
        if let Some((k, gave_up)) = self.last_target.take() {
            if let Some(n) = self.attempts.get_mut(&k) {
                *n = n.saturating_sub(1);
            }
            if gave_up {
                self.grid.take_back_give_up(k);
                self.counts.given_up = self.counts.given_up.saturating_sub(1);
            }
        }
    }

    /// Runs, give-ups, bridges over the fine map, passes skipped for gaining nothing, planned length
    /// per pass, and the grid cells recomputed, so far.
    pub fn figures(&self) -> PlannerFigures {
        PlannerFigures { cells_recomputed: self.grid.recomputed(), ..self.counts }
    }

    /// The robot's centre is here now (every tick while sweeping).
    pub fn visit(&mut self, x_mm: f64, y_mm: f64) {
        self.grid.visit(x_mm, y_mm);
    }

    /// Plan on: bring the grid up to date within `max_work`, then the next run from `from_mm`. Returns
    /// the step and the work used.
    pub fn step(&mut self, map: &ExplorationMap, from_mm: (f64, f64), max_work: u64) -> (PlanStep, u64) {
        if !self.begun {
            self.grid.begin(map);
            self.begun = true;
        }
        let mut used = self.grid.work(map, max_work);
        if !self.grid.up_to_date() {
            return (PlanStep::Working, used);
        }
        self.begun = false;
        loop {
            if let Some(run) = next_run(&self.grid, map, from_mm, self.heading, self.pass, MAX_RUN_CELLS) {
                used += run.expanded as u64;
                // A go-back run is its one cell (`ordering`), so the attempt marks all of it tried.
                self.attempt(run.sweep[0].0);
                if let [.., a, b] = run.sweep.as_slice() {
                    let d = (b.0 .0 - a.0 .0, b.0 .1 - a.0 .1);
                    if d.0.abs() + d.1.abs() == 1 {
                        self.heading = d;
                    }
                }
                return (self.drive(from_mm, &run.points_mm()), used);
            }
            // Nothing the stands lead to: is anything of this pass left on the floor beyond them?
            if !self.stranded && self.grid.cells().any(|(k, _)| is_target(&self.grid, k, self.pass)) {
                self.stranded = true;
                return (PlanStep::Stranded, used);
            }
            self.stranded = false;
            match self.pass.next() {
                Some(p) => self.pass = p,
                None => return (PlanStep::Done, used),
            }
        }
    }

    /// The pass's cells still to sweep, with the stand each is swept from (mm).
    pub fn targets(&self) -> Vec<(Key, (f64, f64))> {
        let mut t: Vec<(Key, (f64, f64))> = self.grid.cells().filter(|(k, _)| is_target(&self.grid, *k, self.pass)).filter_map(|(k, _)| point_for(&self.grid, k, self.pass).map(|p| (k, p))).collect();
        // The same order every run: the grid's iteration order is not part of any result.
        t.sort_unstable_by_key(|(k, _)| *k);
        t
    }

    /// After `Stranded`: the way (mm, ending on `target`'s stand) the caller found to one of the
    /// targets. Counted as an attempt like any run's, so a target the floor does not let the robot
    /// reach is given up and cannot be bridged to for ever.
    pub fn bridged(&mut self, target: Key, from_mm: (f64, f64), points_mm: &[(f64, f64)]) -> PlanStep {
        self.stranded = false;
        self.attempt(target);
        self.counts.bridges += 1;
        self.drive(from_mm, points_mm)
    }

    /// One more run sent to `target`; the last allowed (or the go-back pass's only one) gives it up.
    fn attempt(&mut self, target: Key) {
        let n = self.attempts.entry(target).or_insert(0);
        *n += 1;
        let was = self.grid.given_up(target);
        if *n >= MAX_ATTEMPTS || self.pass == Pass::Missed {
            self.grid.give_up(target);
            self.counts.given_up += u32::from(self.pass != Pass::Missed);
        }
        self.last_target = Some((target, !was && self.grid.given_up(target) && self.pass != Pass::Missed));
        if self.pass == Pass::Missed {
            self.grid.mark_missed_tried(target);
        }
    }

    /// The run through `points` (mm) from `from_mm`, counted in the pass's planned length.
    fn drive(&mut self, from_mm: (f64, f64), points: &[(f64, f64)]) -> PlanStep {
        self.counts.runs += 1;
        let len: f64 = std::iter::once(from_mm).chain(points.iter().copied()).collect::<Vec<_>>().windows(2).map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)).sum();
        self.counts.planned_mm[self.pass as usize] += len;
        PlanStep::Drive { pass: self.pass, points_mm: run_waypoints_mm(points) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refund_takes_back_the_last_attempt_and_the_give_up_it_made() {
        let mut p = CoveragePlanner::new(CoverageSettings::default(), 100.0).unwrap();
        let k = (3, 4);
        for _ in 0..MAX_ATTEMPTS {
            p.attempt(k);
        }
        assert!(p.grid.given_up(k) && p.figures().given_up == 1);
        p.refund();
        assert!(!p.grid.given_up(k), "the robot's own stand stopped the run: the cell stays to sweep");
        assert_eq!((p.attempts[&k], p.figures().given_up), (MAX_ATTEMPTS - 1, 0));
        // Once per run: a second refund has nothing to take back.
        p.refund();
        assert_eq!(p.attempts[&k], MAX_ATTEMPTS - 1);
        // A cell given up before the last attempt stays given up.
        let j = (5, 5);
        p.grid.give_up(j);
        p.attempt(j);
        p.refund();
        assert!(p.grid.given_up(j));
    }
}
