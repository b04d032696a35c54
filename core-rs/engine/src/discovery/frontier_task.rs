//! Frontier Exploration Task (the baseline, Yamauchi 1997): on the robot's own map, pick the nearest (or
//! best) reachable frontier, drive the A* path to it, repeat until no frontier is reachable.
//!
//! The path is followed by chasing its cells a few at a time (pure pursuit on the tracked pose). The
//! task re-plans when the goal is reached, when the goal's frontier has vanished (the IR saw it on the
//! way), when a bump or an obstacle right ahead interrupts it, or when it takes far longer than planned.
//! A goal reached (or abandoned) twice is excluded, so the loop always ends.

use serde::{Deserialize, Serialize};

use super::frontier::{choose_frontier, frontier_cells, FrontierChoice, FrontierSettings};
use super::planner::PassGrid;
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

enum Phase {
    Start,
    Scan(Recovery),
    Plan,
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

    fn plan(&mut self, ctx: &TaskContext) -> Phase {
        self.plans += 1;
        let Some(t) = choose_frontier(&self.senses.map, ctx.pose, &self.s.frontier, &self.excluded) else {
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
                Phase::Plan => self.phase = self.plan(ctx),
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
                        let m = &self.senses.map;
                        let still: std::collections::HashSet<(i32, i32)> = frontier_cells(m).into_iter().collect();
                        let vanished = !cells.iter().any(|c| still.contains(c));
                        let grid = PassGrid::from_exploration(m, self.s.frontier.inflate_mm, 2, false);
                        let blocked = waypoints.iter().any(|&(c, r)| !grid.passable(c, r));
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
                            let still: std::collections::HashSet<(i32, i32)> = frontier_cells(m).into_iter().collect();
                            if cells.iter().any(|c| still.contains(c)) {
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

    fn progress(&self) -> f64 {
        match self.phase {
            Phase::Done(_) => 1.0,
            _ => 0.0,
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
            "open_cells": m.count(Cell::Open),
            "seen_free_cells": m.count(Cell::SeenFree),
            "obstacle_cells": m.count(Cell::Obstacle),
            "cell_mm": m.cell_mm(),
            "finished_reason": match &self.phase { Phase::Done(r) => Some(r.clone()), _ => None },
        })
    }
}
