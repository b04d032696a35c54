//! Frontier Exploration Task (the baseline, Yamauchi 1997): on the robot's own map, pick the nearest (or
//! best) reachable frontier, drive the A* path to it, repeat until no frontier is reachable.
//!
//! The path is followed by chasing its cells a few at a time (pure pursuit on the tracked pose). The
//! task re-plans when the goal is reached, when the goal's frontier has vanished (the IR saw it on the
//! way), when a bump or an obstacle right ahead interrupts it, or when it takes far longer than planned.
//! A goal reached (or abandoned) twice is excluded, so the loop always ends.

use serde::{Deserialize, Serialize};

use super::frontier::{is_frontier_cell, FrontierChoice, FrontierJob, FrontierSettings, FrontierTarget};
use super::planner::Work;
use super::recovery::{freer_side_deg, Recovery};
use crate::sensing::Senses;
use crate::config::{keys, Config};
use crate::maps::exploration::{Cell, ExplorationMap};
use crate::motion::{Plan, Segment, SegmentStep};
use crate::tasks::{Task, TaskContext, TaskError, TaskStep};
use nalgebra::Vector2;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrontierTaskSettings {
    pub frontier: FrontierSettings,
    pub cell_mm: f64,
    pub robot_radius_mm: f64,
    pub speed_mm_s: f64,
    /// Way points every this many path cells.
    pub waypoint_every_cells: usize,
    /// How often the task checks that the goal is still worth driving to.
    pub check_every_ms: f64,
    /// Obstacle this close ahead of the bumper (robot's map): stop and turn.
    pub critical_mm: f64,
    pub initial_scan: bool,
    /// Planning work per tick, in cell expansions (see `planner::Work`): a plan needing more is finished
    /// over the next ticks while the robot stands still.
    pub plan_budget: u64,
}

impl Default for FrontierTaskSettings {
    fn default() -> Self {
        Self {
            frontier: FrontierSettings { inflate_mm: 150.0, min_size_cells: 3, approach_mm: 250.0, choice: FrontierChoice::Nearest },
            cell_mm: 100.0,
            robot_radius_mm: 165.0,
            speed_mm_s: 200.0,
            waypoint_every_cells: 3,
            check_every_ms: 1000.0,
            critical_mm: 120.0,
            initial_scan: true,
            plan_budget: PLAN_BUDGET,
        }
    }
}

impl FrontierTaskSettings {
    /// Defaults with the robot radius and target speed from the configuration.
    pub fn from_config(c: &Config) -> Self {
        Self {
            robot_radius_mm: c.f64(keys::ROBOT_RADIUS_MM),
            speed_mm_s: c.f64(keys::NAV_TARGET_SPEED_MM_S),
            cell_mm: c.f64(keys::SPLINE_DISCOVERY_GRID_SIZE_MM),
            ..Self::default()
        }
    }
}

/// Cell expansions a plan may use per tick (about 1–2 ms natively; see docs/BENCHMARKS.md).
pub const PLAN_BUDGET: u64 = 20_000;

enum Phase {
    Start,
    Scan(Recovery),
    Plan,
    /// A plan too large for one tick, going on (the robot holds still meanwhile).
    Planning(Box<FrontierJob>),
    Follow { plan: Plan, goal: (i32, i32), cells: Vec<(i32, i32)>, waypoints: Vec<(i32, i32)>, deadline_ms: f64, next_check_ms: f64 },
    Recover(Recovery),
    Done(String),
}

pub struct FrontierTask {
    s: FrontierTaskSettings,
    senses: Senses,
    phase: Phase,
    /// Goals given up on (reached without the frontier going away, or abandoned), with how often.
    attempts: Vec<((i32, i32), u32)>,
    excluded: Vec<(i32, i32)>,
    plans: u32,
    goals_reached: u32,
    bumps: u32,
    none_found: u32,
    planned_mm: f64,
    /// Ticks spent planning, plans that needed more than one tick, and the most expansions in one tick.
    plan_ticks: u64,
    sliced_plans: u32,
    max_tick_expansions: u64,
}

impl FrontierTask {
    pub fn new(s: FrontierTaskSettings) -> Result<Self, TaskError> {
        let senses = Senses::new(s.cell_mm, s.robot_radius_mm)
            .map_err(|e| TaskError::BadParameter { name: "cell_mm".into(), value: s.cell_mm.to_string(), allowed: e.to_string() })?;
        Ok(Self {
            s,
            senses,
            phase: Phase::Start,
            attempts: Vec::new(),
            excluded: Vec::new(),
            plans: 0,
            goals_reached: 0,
            bumps: 0,
            none_found: 0,
            planned_mm: 0.0,
            plan_ticks: 0,
            sliced_plans: 0,
            max_tick_expansions: 0,
        })
    }

    pub fn map(&self) -> &ExplorationMap {
        &self.senses.map
    }

    /// Counts a goal as tried; after the second try the goal's neighbourhood is excluded.
    fn give_up_on(&mut self, goal: (i32, i32)) {
        let n = match self.attempts.iter_mut().find(|(g, _)| *g == goal) {
            Some((_, n)) => {
                *n += 1;
                *n
            }
            None => {
                self.attempts.push((goal, 1));
                1
            }
        };
        if n >= 2 {
            for dr in -1..=1 {
                for dc in -1..=1 {
                    self.excluded.push((goal.0 + dc, goal.1 + dr));
                }
            }
        }
    }

    /// Starts a plan: reads the map and goes as far as this tick's work allows.
    fn plan(&mut self, ctx: &TaskContext, work: &mut Work) -> Phase {
        self.plans += 1;
        let job = FrontierJob::new(&self.senses.map, ctx.pose, &self.s.frontier, &self.excluded);
        let phase = self.go_on_planning(Box::new(job), ctx, work);
        if matches!(phase, Phase::Planning(_)) {
            self.sliced_plans += 1;
        }
        phase
    }

    fn go_on_planning(&mut self, mut job: Box<FrontierJob>, ctx: &TaskContext, work: &mut Work) -> Phase {
        self.plan_ticks += 1;
        match job.step(work) {
            Some(target) => self.planned(target, ctx),
            None => Phase::Planning(job),
        }
    }

    fn planned(&mut self, target: Option<FrontierTarget>, ctx: &TaskContext) -> Phase {
        let Some(t) = target else {
            self.none_found += 1;
            // The robot may stand inside an inflated zone after a bump; back off and look once more.
            return if self.none_found <= 2 {
                let turn = freer_side_deg(&self.senses.map, ctx.pose, self.s.robot_radius_mm, 90.0);
                Phase::Recover(Recovery::new(turn, ctx.settings))
            } else {
                Phase::Done("no reachable frontier".into())
            };
        };
        self.none_found = 0;
        self.planned_mm += t.path_mm;
        let every = self.s.waypoint_every_cells.max(1);
        let mut waypoints: Vec<(i32, i32)> = t.path.cells.iter().skip(1).step_by(every).copied().collect();
        if waypoints.last() != t.path.cells.last() {
            waypoints.extend(t.path.cells.last());
        }
        let cell = self.senses.map.cell_mm();
        let segs: Vec<Segment> = waypoints
            .iter()
            .enumerate()
            .map(|(i, &(c, r))| {
                let (x, y) = self.senses.map.cell_center_mm(c, r);
                let last = i + 1 == waypoints.len();
                Segment::Chase { to: Vector2::new(x, y), speed_mm_s: self.s.speed_mm_s, radius_mm: if last { cell * 0.7 } else { cell * 1.5 } }
            })
            .collect();
        if segs.is_empty() {
            // Already at the goal: the frontier persists where the robot stands. Try elsewhere.
            self.give_up_on(t.goal);
            self.give_up_on(t.goal);
            let turn = freer_side_deg(&self.senses.map, ctx.pose, self.s.robot_radius_mm, 90.0);
            return Phase::Recover(Recovery::without_backup(turn, ctx.settings));
        }
        let deadline_ms = ctx.now_ms + 15_000.0 + 3.0 * t.path_mm / self.s.speed_mm_s.max(20.0) * 1000.0;
        Phase::Follow { plan: Plan::new(segs), goal: t.goal, cells: t.cells, waypoints, deadline_ms, next_check_ms: ctx.now_ms + self.s.check_every_ms }
    }

    /// The task's phases for one tick (at most three transitions), planning within `work`.
    fn step_phases(&mut self, ctx: &TaskContext, work: &mut Work) -> Result<TaskStep, TaskError> {
        for _ in 0..3 {
            match &mut self.phase {
                Phase::Done(_) => return Ok(TaskStep::Finished),
                Phase::Start => {
                    self.phase = if self.s.initial_scan { Phase::Scan(Recovery::without_backup(360.0, ctx.settings)) } else { Phase::Plan };
                }
                Phase::Scan(r) | Phase::Recover(r) => match r.tick(ctx) {
                    Some(w) => return Ok(TaskStep::Drive(w)),
                    None => self.phase = Phase::Plan,
                },
                Phase::Plan => self.phase = self.plan(ctx, work),
                Phase::Planning(_) if work.exhausted() => return Ok(TaskStep::Drive(Default::default())),
                Phase::Planning(_) => {
                    let Phase::Planning(job) = std::mem::replace(&mut self.phase, Phase::Plan) else { unreachable!() };
                    self.phase = self.go_on_planning(job, ctx, work);
                }
                Phase::Follow { plan, goal, cells, waypoints, deadline_ms, next_check_ms } => {
                    let goal = *goal;
                    if let Some(d) = self.senses.obstacle_ahead(ctx.pose, 30.0, self.s.critical_mm, 10.0) {
                        let _ = d;
                        self.give_up_on(goal);
                        let turn = freer_side_deg(&self.senses.map, ctx.pose, self.s.robot_radius_mm, 90.0);
                        self.phase = Phase::Recover(Recovery::without_backup(turn, ctx.settings));
                        continue;
                    }
                    if ctx.now_ms >= *next_check_ms {
                        *next_check_ms = ctx.now_ms + self.s.check_every_ms;
                        // Looked up cell by cell: the goal's frontier and the way points only, not the whole map.
                        let m = &self.senses.map;
                        let vanished = !cells.iter().any(|&c| is_frontier_cell(m, c));
                        let blocked = waypoints.iter().any(|&c| !passable_now(m, self.s.frontier.inflate_mm, c));
                        if vanished || blocked {
                            self.phase = Phase::Plan;
                            continue;
                        }
                        if ctx.now_ms > *deadline_ms {
                            self.give_up_on(goal);
                            self.phase = Phase::Plan;
                            continue;
                        }
                    }
                    match plan.tick(&ctx.pose, ctx.settings) {
                        SegmentStep::Drive(w) => return Ok(TaskStep::Drive(w)),
                        SegmentStep::Done => {
                            self.goals_reached += 1;
                            // Reached: if the frontier is still there next time, this goal did not help.
                            let m = &self.senses.map;
                            if cells.iter().any(|&c| is_frontier_cell(m, c)) {
                                self.give_up_on(goal);
                            }
                            self.phase = Phase::Plan;
                        }
                    }
                }
            }
        }
        Ok(TaskStep::Drive(Default::default()))
    }


}

/// `PassGrid::from_exploration(map, inflate_mm, 2, false).passable(c, r)` for one cell: free, and no
/// Obstacle cell whose centre is nearer than the inflation radius.
fn passable_now(m: &ExplorationMap, inflate_mm: f64, (c, r): (i32, i32)) -> bool {
    if !m.get(c, r).is_free() {
        return false;
    }
    if !(inflate_mm.is_finite() && inflate_mm > 0.0) {
        return true;
    }
    let k = ((inflate_mm / m.cell_mm()).ceil() as i32).min(200);
    let lim = (inflate_mm / m.cell_mm()).powi(2);
    !(-k..=k).any(|dr| (-k..=k).any(|dc| ((dc * dc + dr * dr) as f64) < lim && m.get(c + dc, r + dr) == Cell::Obstacle))
}

impl Task for FrontierTask {
    fn exploration_map(&self) -> Option<&ExplorationMap> {
        Some(&self.senses.map)
    }

    fn name(&self) -> &str {
        "frontier"
    }

    fn tick(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError> {
        self.senses.update(ctx).map_err(|e| TaskError::Failed(format!("robot map: {e}")))?;
        if ctx.bumped() && !matches!(self.phase, Phase::Recover(_) | Phase::Done(_)) {
            self.bumps += 1;
            if let Phase::Follow { goal, .. } = self.phase {
                self.give_up_on(goal);
            }
            let both = freer_side_deg(&self.senses.map, ctx.pose, self.s.robot_radius_mm, 60.0);
            self.phase = Phase::Recover(Recovery::after_bump(ctx.bump_left, ctx.bump_right, 60.0, both, ctx.settings));
        }
        let mut work = Work::new(self.s.plan_budget);
        let step = self.step_phases(ctx, &mut work);
        self.max_tick_expansions = self.max_tick_expansions.max(work.used());
        step
    }

    fn progress(&self) -> f64 {
        match self.phase {
            Phase::Done(_) => 1.0,
            _ => 0.0,
        }
    }

    fn planning(&self) -> bool {
        matches!(self.phase, Phase::Plan | Phase::Planning(_))
    }

    fn observe(&mut self, ctx: &TaskContext) -> Result<(), TaskError> {
        self.senses.update(ctx).map_err(|e| TaskError::Failed(format!("robot map: {e}")))
    }

    fn resumed(&mut self, _ctx: &TaskContext) {
        // The path was planned from where the robot was; it starts again from where it is.
        if !matches!(self.phase, Phase::Done(_)) {
            self.phase = Phase::Plan;
        }
    }

    fn handles_contacts(&self) -> bool {
        // A bump is part of exploring: it is mapped, and the task backs off and turns by itself.
        true
    }

    fn figures(&self) -> serde_json::Value {
        let m = &self.senses.map;
        serde_json::json!({
            "plans": self.plans,
            "goals_reached": self.goals_reached,
            "bumps": self.bumps,
            "excluded_goals": self.excluded.len() / 9,
            "planned_mm": self.planned_mm,
            "plan_budget": self.s.plan_budget,
            "plan_ticks": self.plan_ticks,
            "sliced_plans": self.sliced_plans,
            "max_tick_expansions": self.max_tick_expansions,
            "open_cells": m.count(Cell::Open),
            "seen_free_cells": m.count(Cell::SeenFree),
            "obstacle_cells": m.count(Cell::Obstacle),
            "cell_mm": m.cell_mm(),
            "finished_reason": match &self.phase { Phase::Done(r) => Some(r.clone()), _ => None },
        })
    }
}
