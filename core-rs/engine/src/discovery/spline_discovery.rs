//! The Spline Discovery Task (report 5.3.7.6, Code 5-18 … 5-26): explore by driving splines along the
//! cut level of the height map, re-planning as the robot's map grows.
//!
//! Each tick: update the robot's map from its senses; while following a spline, look ahead over the
//! sweep angle and range on that map — an obstacle in the critical area stops the robot and turns it
//! away, one farther ahead makes it re-plan; a bump backs off and turns. When a spline ends, re-plan:
//! window, flood, cut, sort, thin (`plan_cut_path`). It finishes when no height above the termination
//! level remains in the window.
//!
//! Guards the report lacks: the cut level can fail to give three points (then drive to the peak, or
//! stop); and a stall guard notices when re-plans stop adding anything to the map. A stall first sends
//! the robot on an escape — back along its trail, then a spell of wall following, which needs no plan
//! and so is not misled by a map that odometry drift has bent out of shape — and ends the task only
//! when escapes stop helping too, so it cannot re-plan forever.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::cut_level::Termination;
use super::height_map::Discovered;
use super::bump_spots::{BumpSpots, Spot, SPOT_RADIUS_MM};
use super::recovery::{freer_side_deg, Recovery};
use super::way_in::WayIn;
use crate::sensing::Senses;
use super::planner::Work;
use super::{CutPlan, CutPlanJob, CutPlanSettings};
use super::frontier::{FrontierJob, FrontierSettings};
use crate::config::{keys, Config, IntKey};
use crate::geometry::{heading_difference_deg, heading_of, path_length_mm, Pose};
use crate::kinematics::WheelSpeeds;
use crate::coverage::{CoveragePlanner, CoverageSettings, PlanStep, PlannerFigures};
use super::sweep_bridge::{Bridge, BridgeStep};
use crate::maps::exploration::{Cell, ExplorationMap};
use super::wall_follow::WallFollow;
use crate::motion::{Plan, SegmentStep};
use crate::tasks::spline_navigation::SplineNavigationTask;
use crate::tasks::{Task, TaskContext, TaskError, TaskStep};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SplineDiscoverySettings {
    pub plan: CutPlanSettings,
    /// SPLINEDISCOVERYTASK_EXPLORATION_MAP_GRID_SIZE.
    pub cell_mm: f64,
    /// SPLINEDISCOVERYTASK_SWEEP_ANGLE, SPLINEDISCOVERYTASK_RANGE_MM (beyond the bumper).
    pub sweep_deg: f64,
    pub range_mm: f64,
    /// SPLINENAVIGATIONTASK_CRITICAL_AREA_DISTANCE_MM, measured from the bumper here.
    pub critical_mm: f64,
    /// SPLINEDISCOVERYTASK_DETOUR_ANGLE: the turn after a critical obstacle or a bump (report: 90°).
    pub detour_deg: f64,
    pub robot_radius_mm: f64,
    /// The task gives up when the map has not gained `stall_min_cells` known cells for `stall_s` seconds
    /// (with at least a few re-plans tried meanwhile): nothing reachable is left to learn.
    pub stall_s: f64,
    pub stall_min_cells: usize,
    /// Add to `stall_s` the time the longest plan since the last gain takes to drive (its length over
    /// the target speed): in a large open space the next unknown area can be a long drive across floor
    /// already known, and a fixed 90 s would stop the robot on the way there.
    pub stall_scales_with_drive: bool,
    /// Turn once on the spot at the start so the IR paints a first circle of the room.
    pub initial_scan: bool,
    /// Length of one escape's wall following after a stall, s.
    pub escape_s: f64,
    /// Stalls in a row, each followed by an escape that taught the map nothing, before the task ends.
    pub max_escapes: u32,
    /// Take the termination criterion's word only after one escape has failed to find anything new:
    /// with odometry drift a room can look closed in the robot's map while a doorway is still open.
    pub confirm_explored: bool,
    /// Once the room is mapped (seen or swept), go on until its floor is swept too: plan again with
    /// only swept cells counting as discovered. A no-op when `plan.discovered` is already `OpenOnly`.
    pub then_sweep: bool,
    /// Planning work per tick, in cells (see `planner::Work`): a re-plan needing more is finished over
    /// the next ticks while the robot stands still.
    pub plan_budget: u64,
    /// How the sweep phase plans (`then_sweep`): the coverage planner, or the cut level on swept cells.
    pub sweep_planner: SweepPlanner,
    /// The coverage planner's lanes and wall margin (its radius is `robot_radius_mm`).
    pub coverage: CoverageSettings,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SweepPlanner {
    /// `crate::coverage`: walls first, boustrophedon lanes, then back for what was missed.
    Coverage,
    /// The report's planner again, with only swept cells counting as discovered.
    CutLevel,
}

impl SweepPlanner {
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "coverage" => Some(Self::Coverage),
            "cut_level" => Some(Self::CutLevel),
            _ => None,
        }
    }
}

impl Default for SplineDiscoverySettings {
    fn default() -> Self {
        Self {
            plan: CutPlanSettings {
                relative_width_mm: 16_000.0,
                relative_height_mm: 16_000.0,
                cut_level: 3,
                max_height: 60,
                cut_point_distance_mm: 300.0,
                min_points: 3,
                termination: Termination::AtOrBelow(1),
                flood_mode: super::height_map::FloodMode::ObstaclesBlock,
                max_jump_mm: 500.0,
                seal_mm: 150.0,
                discovered: super::height_map::Discovered::OpenOrSeen,
                route_inflate_mm: 130.0,
            },
            cell_mm: 100.0,
            sweep_deg: 30.0,
            range_mm: 300.0,
            critical_mm: 120.0,
            detour_deg: 90.0,
            robot_radius_mm: 165.0,
            stall_s: 60.0,
            stall_min_cells: 10,
            stall_scales_with_drive: true,
            initial_scan: true,
            escape_s: 45.0,
            max_escapes: 3,
            confirm_explored: true,
            then_sweep: true,
            plan_budget: super::frontier_task::PLAN_BUDGET,
            sweep_planner: SweepPlanner::Coverage,
            coverage: CoverageSettings::default(),
        }
    }
}

impl SplineDiscoverySettings {
    /// The defaults, with every SPLINEDISCOVERYTASK_* key that means something here read from the
    /// configuration (grid size, sweep angle, range, window, cut level and maximum height in flood steps,
    /// cut-point distance, detour angle) plus the robot radius. Not read: the report's command interval
    /// (the task ticks with the Core) and TERRAIN_UNKNOWN_HEIGHT (the report's sentinel for an unreached
    /// cell; the flood here uses its own). `CutPlanSettings::check` still bounds them when planning.
    pub fn from_config(c: &Config) -> Self {
        let d = Self::default();
        let steps = |key: IntKey| c.i64(key).clamp(1, i64::from(i32::MAX));
        Self {
            cell_mm: c.f64(keys::SPLINE_DISCOVERY_GRID_SIZE_MM),
            sweep_deg: c.f64(keys::SPLINE_DISCOVERY_SWEEP_ANGLE_DEG),
            range_mm: c.f64(keys::SPLINE_DISCOVERY_RANGE_MM),
            detour_deg: c.f64(keys::SPLINE_DISCOVERY_DETOUR_ANGLE_DEG),
            plan: CutPlanSettings {
                relative_width_mm: c.f64(keys::SPLINE_DISCOVERY_REL_WIDTH_MM),
                relative_height_mm: c.f64(keys::SPLINE_DISCOVERY_REL_HEIGHT_MM),
                cut_level: steps(keys::SPLINE_DISCOVERY_CUT_LEVEL) as i32,
                max_height: steps(keys::SPLINE_DISCOVERY_MAX_HEIGHT) as u32,
                cut_point_distance_mm: c.f64(keys::SPLINE_DISCOVERY_CUT_POINT_DISTANCE_MM),
                ..d.plan
            },
            robot_radius_mm: c.f64(keys::ROBOT_RADIUS_MM),
            sweep_planner: SweepPlanner::from_name(c.choice(keys::SPLINE_DISCOVERY_SWEEP_PLANNER)).unwrap_or(d.sweep_planner),
            coverage: CoverageSettings {
                lane_mm: c.f64(keys::SPLINE_DISCOVERY_SWEEP_LANE_MM),
                wall_margin_mm: c.f64(keys::SPLINE_DISCOVERY_SWEEP_WALL_MARGIN_MM),
                radius_mm: c.f64(keys::ROBOT_RADIUS_MM),
            },
            ..d
        }
    }
}

enum Phase {
    Start,
    Scan(Recovery),
    Plan,
    /// A re-plan too large for one tick, going on (the robot holds still meanwhile); `whole` once the
    /// local window said explored and the whole map is being looked over.
    Planning { job: Box<CutPlanJob>, whole: bool },
    /// The coverage planner catching up with the map before its next run (the robot holds still).
    SweepPlanning,
    /// The sweep has nothing left on the map: the nearest frontier, to map (and then sweep) beyond it.
    FrontierPlanning(Box<FrontierJob>),
    /// The sweep's pass has cells left that its stands do not lead to: the way there over the fine map.
    Bridging(Box<Bridge>),
    Follow(Box<SplineNavigationTask>),
    Recover(Recovery),
    /// Back along the robot's own recent path first (it was driven, so it is free — the way out of a
    /// pocket the map's margins close), then along the nearest wall it meets (`wall_follow`).
    Escape { back: Option<Box<Backtrack>>, follow: Box<WallFollow> },
    Done(String),
}

/// The escape's drive back.
enum Backtrack {
    /// A spline along the trail's recent points.
    Trail(SplineNavigationTask),
    /// Straight legs back along the way in, turning on the spot between them. It ends by `until_ms`
    /// even if something holds the robot, and once it has not got on (moved or turned by
    /// `WAY_OUT_PROGRESS_*`) since `progress` for `WAY_OUT_STALL_MS`: held by what its way leads
    /// through, when the tracked pose has drifted since it came in.
    WayOut { plan: Plan, until_ms: f64, progress: Option<(Pose, f64)> },
}

impl Backtrack {
    fn way_out(here: Vector2<f64>, heading_deg: f64, points: &[Vector2<f64>], now_ms: f64) -> Self {
        let len_mm = path_length_mm(&[&[here][..], points].concat());
        Backtrack::WayOut {
            plan: WayIn::plan(here, heading_deg, points, WAY_OUT_SPEED_MM_S),
            until_ms: now_ms + len_mm * WAY_OUT_MS_PER_MM + WAY_OUT_SLACK_MS,
            progress: None,
        }
    }

    /// The wheel speeds for this tick, or `None` when the backtrack is over (a bump ends either kind).
    fn tick(&mut self, ctx: &TaskContext) -> Result<Option<WheelSpeeds>, TaskError> {
        if ctx.bumped() {
            return Ok(None);
        }
        match self {
            Backtrack::Trail(nav) => Ok(match nav.tick(ctx)? {
                TaskStep::Drive(w) => Some(w),
                TaskStep::Finished => None,
            }),
            Backtrack::WayOut { plan, until_ms, progress } => {
                let p = ctx.pose;
                match progress {
                    Some((q, _)) if (p.x_mm - q.x_mm).hypot(p.y_mm - q.y_mm) < WAY_OUT_PROGRESS_MM
                        && heading_difference_deg(q.heading_deg, p.heading_deg).abs() < WAY_OUT_PROGRESS_DEG => {}
                    _ => *progress = Some((p, ctx.now_ms)),
                }
                let held = progress.is_some_and(|(_, t)| ctx.now_ms - t > WAY_OUT_STALL_MS);
                if held || ctx.now_ms > *until_ms {
                    return Ok(None);
                }
                Ok(match plan.tick(&ctx.pose, ctx.settings) {
                    SegmentStep::Drive(w) => Some(w),
                    SegmentStep::Done => None,
                })
            }
        }
    }
}

pub struct SplineDiscoveryTask {
    s: SplineDiscoverySettings,
    senses: Senses,
    phase: Phase,
    replans: u32,
    replans_since_progress: u32,
    known_at_progress: usize,
    progress_ms: Option<f64>,
    /// Drive time of the longest plan made since the map last grew, ms (see `stall_scales_with_drive`).
    stall_allowance_ms: f64,
    /// The report's `lastProcessWasCollision`: a far obstacle re-plans once, not on every tick.
    last_was_collision: bool,
    last_replan_ms: f64,
    bumps: u32,
    critical_turns: u32,
    peak_drives: u32,
    last_level: Option<i32>,
    last_plan_points: usize,
    escapes: u32,
    /// Escapes since the map last grew.
    escapes_since_progress: u32,
    /// The termination criterion was met and an escape is checking it (reset when the map grows).
    confirming_explored: bool,
    /// Tracked positions at least `TRAIL_SPACING_MM` apart, newest last (the backtrack's way out).
    trail: std::collections::VecDeque<Vector2<f64>>,
    /// The loop-free way the robot came, for the way out of a spot it has not left for a while.
    way_in: WayIn,
    /// Escapes that took that way out.
    ways_out: u32,
    /// Escapes instead of finishing, the robot shut in by its own map (`FrontierJob::sealed_in`).
    sealed_escapes: u32,
    /// The escapes' time with the wall sensor on, ms (how much of them followed a wall).
    escape_on_wall_ms: f64,
    /// When the mapping phase ended (then_sweep), ms since the task started.
    mapped_at_ms: Option<f64>,
    started_ms: Option<f64>,
    /// Ticks spent planning, re-plans that needed more than one tick, and the most work in one tick.
    plan_ticks: u64,
    sliced_plans: u32,
    max_tick_expansions: u64,
    /// The sweep phase's planner (`SweepPlanner::Coverage`), from when the mapping phase ended.
    coverage: Option<Box<CoveragePlanner>>,
    /// The figures of the coverage planners this run dropped (the one before a hand-over to mapping).
    earlier_sweeps: Option<PlannerFigures>,
    /// Following a coverage run begun here, mm (the look-ahead then stops only for what is in the way
    /// right now).
    sweep_run_from_mm: Option<Vector2<f64>>,
    /// Coverage runs in a row stopped before they got going.
    stuck_runs: u32,
    /// Following the way to a frontier (for the path figures).
    following_frontier: bool,
    /// Frontier goals driven to after the coverage plan ran out, so none is chosen twice.
    frontier_goals: Vec<(i32, i32)>,
    /// Sweeping from the start ran out (no frontier the map leads to, or a stall) and the report's
    /// height-map discovery took over to map what is left, to be swept after it.
    handed_over_ms: Option<f64>,
    /// Recent bump contacts, to notice a spot the plans keep leading back into.
    bump_spots: BumpSpots,
    /// Coverage cells given up because they lie at such a spot.
    spot_cells_given_up: usize,
    /// Tracked distance driven in each kind of phase (`PATH_KINDS`), mm, and the last pose it was
    /// measured from: where the path goes, for the benchmark's path over the sweep's bound.
    path_by_kind_mm: [f64; PATH_KINDS.len()],
    last_xy_mm: Option<Vector2<f64>>,
    /// Time spent in each kind of phase, the same kinds and `planning` last (`time_s`), ms: where the
    /// run's hours go (a stall and its escape cost minutes that no path figure shows).
    time_by_kind_ms: [f64; PATH_KINDS.len() + 1],
}

/// What the robot drives for, in `SplineDiscoveryTask::figures`' `path_m` (and `time_s`, which adds
/// `planning`: held still while a plan is worked out).
const PATH_KINDS: [&str; 5] = ["sweep", "explore", "frontier", "escape", "recover"];

/// Trips to a frontier after the coverage plan ran out, at most: sweeping and exploring interleave
/// until the map shows no reachable frontier, or this many trips have not finished it.
const MAX_FRONTIER_TRIPS: usize = 30;
/// A frontier trip's way points: every this many cells of its A* path.
const FRONTIER_WAYPOINT_EVERY: usize = 3;

/// Shortest time between two look-ahead re-plans; a plan needs a moment to turn the robot away.
const LOOKAHEAD_REPLAN_COOLDOWN_MS: f64 = 1000.0;
/// The trail kept for backtracking: a point every 100 mm, the last 20 m.
const TRAIL_SPACING_MM: f64 = 100.0;
const TRAIL_POINTS: usize = 200;
/// How far one escape backs along the trail, and the spacing of its way points.
const BACKTRACK_MM: f64 = 2000.0;
const BACKTRACK_SPACING_MM: f64 = 250.0;
/// A way out may take this long per mm of its way points, plus `WAY_OUT_SLACK_MS`: a slow crawl along
/// it, not a robot held fast.
const WAY_OUT_MS_PER_MM: f64 = 1000.0 / 50.0;
const WAY_OUT_SLACK_MS: f64 = 10_000.0;
/// The way out has got on when it has moved this far, mm, or turned this much, deg…
const WAY_OUT_PROGRESS_MM: f64 = 50.0;
const WAY_OUT_PROGRESS_DEG: f64 = 20.0;
/// …and is held when it has not for this long, ms.
const WAY_OUT_STALL_MS: f64 = 4000.0;
/// The way out drives slowly: it squeezes past what it came in by.
const WAY_OUT_SPEED_MM_S: f64 = 100.0;

/// A coverage run that has taken the robot less than this far was stopped before it got going, mm.
const RUN_GOT_GOING_MM: f64 = 50.0;
/// Coverage runs in a row stopped before they got going, before an escape.
const MAX_STUCK_RUNS: u32 = 3;
/// Sweep cells whose stand or centre is this close to such a spot are given up: the spot's own reach
/// and half a lane beyond it.
const SPOT_GIVE_UP_MM: f64 = SPOT_RADIUS_MM + 150.0;

impl SplineDiscoveryTask {
    pub fn new(s: SplineDiscoverySettings) -> Result<Self, TaskError> {
        let mut coverage = None;
        if s.sweep_planner == SweepPlanner::Coverage {
            // Checked now so bad settings fail the task's start, not its sweep an hour later.
            let p = CoveragePlanner::new(CoverageSettings { radius_mm: s.robot_radius_mm, ..s.coverage }, s.cell_mm)
                .map_err(|e| TaskError::BadParameter { name: "coverage".into(), value: format!("{:?}", s.coverage), allowed: e.to_string() })?;
            // Sweeping from the start (mode `sweep`): the coverage planner sweeps what the map shows and
            // goes to the nearest frontier when that is done, so exploring and sweeping interleave.
            if s.plan.discovered == Discovered::OpenOnly {
                coverage = Some(Box::new(p));
            }
        }
        let senses = Senses::new(s.cell_mm, s.robot_radius_mm)
            .map_err(|e| TaskError::BadParameter { name: "cell_mm".into(), value: s.cell_mm.to_string(), allowed: e.to_string() })?;
        Ok(Self {
            phase: Phase::Start,
            s,
            senses,
            replans: 0,
            replans_since_progress: 0,
            known_at_progress: 0,
            progress_ms: None,
            stall_allowance_ms: 0.0,
            last_was_collision: false,
            last_replan_ms: f64::NEG_INFINITY,
            bumps: 0,
            critical_turns: 0,
            peak_drives: 0,
            last_level: None,
            last_plan_points: 0,
            escapes: 0,
            escapes_since_progress: 0,
            confirming_explored: false,
            mapped_at_ms: None,
            started_ms: None,
            trail: std::collections::VecDeque::new(),
            way_in: WayIn::new(),
            ways_out: 0,
            sealed_escapes: 0,
            escape_on_wall_ms: 0.0,
            plan_ticks: 0,
            sliced_plans: 0,
            max_tick_expansions: 0,
            coverage,
            earlier_sweeps: None,
            sweep_run_from_mm: None,
            frontier_goals: Vec::new(),
            handed_over_ms: None,
            bump_spots: BumpSpots::default(),
            spot_cells_given_up: 0,
            path_by_kind_mm: [0.0; PATH_KINDS.len()],
            time_by_kind_ms: [0.0; PATH_KINDS.len() + 1],
            last_xy_mm: None,
            following_frontier: false,
            stuck_runs: 0,
        })
    }

    /// The robot's map (odometry frame), for drawing and for the exploration figures.
    pub fn map(&self) -> &ExplorationMap {
        &self.senses.map
    }

    /// What the stall guard watches grow: the known cells while mapping; while sweeping also the swept
    /// ones, since sweeping turns known Seen-free cells into Open without learning a new cell.
    fn known(&self) -> usize {
        let m = &self.senses.map;
        let known = m.count(Cell::Open) + m.count(Cell::SeenFree) + m.count(Cell::Obstacle);
        if self.s.plan.discovered == Discovered::OpenOnly {
            known + m.count(Cell::Open)
        } else {
            known
        }
    }

    /// The mapping phase is over: with `then_sweep`, plan on swept cells only from now on. False when
    /// there is no sweep phase to start (not asked for, or already sweeping).
    fn start_sweeping(&mut self, ctx: &TaskContext) -> bool {
        if !self.s.then_sweep || self.s.plan.discovered != Discovered::OpenOrSeen {
            return false;
        }
        self.s.plan.discovered = Discovered::OpenOnly;
        if self.s.sweep_planner == SweepPlanner::Coverage {
            let s = CoverageSettings { radius_mm: self.s.robot_radius_mm, ..self.s.coverage };
            match CoveragePlanner::new(s, self.s.cell_mm) {
                Ok(p) => {
                    self.retire_coverage();
                    self.coverage = Some(Box::new(p));
                }
                // Checked when the task was made; a robot radius changed since falls back to the cut level.
                Err(_) => self.s.sweep_planner = SweepPlanner::CutLevel,
            }
        }
        self.mapped_at_ms = Some(ctx.now_ms - self.started_ms.unwrap_or(ctx.now_ms));
        self.confirming_explored = false;
        self.escapes_since_progress = 0;
        self.replans_since_progress = 0;
        self.progress_ms = None;
        true
    }

    /// Drop the coverage planner in hand, keeping its figures for the run's totals.
    fn retire_coverage(&mut self) {
        if let Some(c) = self.coverage.take() {
            self.earlier_sweeps = Some(self.earlier_sweeps.unwrap_or_default() + c.figures());
        }
    }

    /// The coverage planners' figures over the whole run, `None` if no planner ever ran.
    fn sweep_figures(&self) -> Option<PlannerFigures> {
        self.earlier_sweeps.into_iter().chain(self.coverage.as_ref().map(|c| c.figures())).reduce(|a, b| a + b)
    }

    /// Mode `sweep` has run out of what its map leads to: the frontiers it can reach are gone (a way on
    /// can be narrower on the map than the frontier search's inflation) or its sweep stalled. The cut
    /// level of the height map finds its way differently (it drives toward the unknown's heights, not
    /// to a frontier cell's A* path), so before the task ends it maps what is left as mode
    /// `map_then_sweep` does, and sweeps that afterwards with a fresh coverage plan. Once only.
    fn hand_over_to_mapping(&mut self, ctx: &TaskContext) -> bool {
        if self.handed_over_ms.is_some() || self.s.then_sweep || self.coverage.is_none() || self.s.plan.discovered != Discovered::OpenOnly {
            return false;
        }
        self.handed_over_ms = Some(ctx.now_ms - self.started_ms.unwrap_or(ctx.now_ms));
        self.retire_coverage();
        self.s.plan.discovered = Discovered::OpenOrSeen;
        self.s.then_sweep = true;
        self.confirming_explored = false;
        self.escapes_since_progress = 0;
        self.replans_since_progress = 0;
        self.progress_ms = None;
        true
    }

    fn escape(&mut self, ctx: &TaskContext) -> Phase {
        self.escapes += 1;
        self.escapes_since_progress += 1;
        // The next stall window starts after the escape.
        self.progress_ms = None;
        // Out of a spot the robot has not left for a while, the way it came in; else the recent trail.
        let here = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
        let way_out = if self.way_in.confined(ctx.now_ms) { self.way_in.way_out(here) } else { Vec::new() };
        let back = if way_out.is_empty() {
            let points = self.backtrack_points();
            let nav = if points.is_empty() { None } else { SplineNavigationTask::new(points, None).ok() };
            nav.map(|nav| Box::new(Backtrack::Trail(nav.planning_lazily())))
        } else {
            self.ways_out += 1;
            Some(Box::new(Backtrack::way_out(here, ctx.pose.heading_deg, &way_out, ctx.now_ms)))
        };
        Phase::Escape { back, follow: Box::new(WallFollow::new(self.s.escape_s)) }
    }

    /// The robot is here now: the stretch since the last tick goes to the phase in hand.
    fn count_path(&mut self, here: Vector2<f64>) {
        if let Some(last) = self.last_xy_mm.replace(here) {
            let kind = self.path_kind();
            self.path_by_kind_mm[kind] += (here - last).norm();
        }
    }

    /// The tick before's command has driven for the phase in hand for `dt_ms`.
    fn count_time(&mut self, dt_ms: f64) {
        if dt_ms.is_finite() && dt_ms > 0.0 {
            let kind = if self.planning() { PATH_KINDS.len() } else { self.path_kind() };
            self.time_by_kind_ms[kind] += dt_ms;
        }
    }

    /// Which of `PATH_KINDS` the phase in hand drives for.
    fn path_kind(&self) -> usize {
        match &self.phase {
            Phase::Follow(_) if self.sweep_run_from_mm.is_some() => 0,
            Phase::Follow(_) if self.following_frontier => 2,
            Phase::Follow(_) => 1,
            Phase::Escape { .. } => 3,
            Phase::Scan(_) | Phase::Recover(_) => 4,
            _ => 1,
        }
    }

    /// A spot the robot has bumped into again and again: give up the sweep's cells there, since a plan
    /// that leads into it would only lead into it again, and turn to face away from it (not by the
    /// fixed detour of a single bump, which brought it back). Backing out along the trail as well was
    /// measured and did worse (16 seeds × 3 plans): its turn-around spins cost heading.
    fn leave_spot(&mut self, spot: Spot, ctx: &TaskContext) -> Phase {
        if let Some(c) = self.coverage.as_mut() {
            self.spot_cells_given_up += c.give_up_around(spot.centre_mm.x, spot.centre_mm.y, SPOT_GIVE_UP_MM);
        }
        let away = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm) - spot.centre_mm;
        let turn = if away.norm() > 1.0 { heading_difference_deg(ctx.pose.heading_deg, heading_of(away)) } else { 180.0 };
        Phase::Recover(Recovery::new(turn, ctx.settings))
    }

    /// A coverage run stopped where the robot stands (a contact its map marked at the bumper): that is
    /// not the target's fault, and turning on the spot would give every target that way up in seconds.
    /// Back off as after a bump; after a few in a row, escape.
    fn run_stopped_before_it_got_going(&mut self, turn_deg: f64, ctx: &TaskContext) -> Phase {
        if let Some(c) = self.coverage.as_mut() {
            c.refund();
        }
        self.stuck_runs += 1;
        if self.stuck_runs < MAX_STUCK_RUNS {
            return Phase::Recover(Recovery::new(turn_deg, ctx.settings));
        }
        self.stuck_runs = 0;
        self.escape(ctx)
    }

    /// Up to `BACKTRACK_MM` of the trail, newest first, thinned, and taken off the trail so that the
    /// next backtrack reaches farther back.
    fn backtrack_points(&mut self) -> Vec<Vector2<f64>> {
        let mut out: Vec<Vector2<f64>> = Vec::new();
        let mut walked = 0.0;
        let mut prev: Option<Vector2<f64>> = None;
        while let Some(p) = self.trail.pop_back() {
            if let Some(q) = prev {
                walked += (p - q).norm();
            }
            prev = Some(p);
            if out.last().is_none_or(|l| (p - l).norm() >= BACKTRACK_SPACING_MM) && walked >= BACKTRACK_SPACING_MM {
                out.push(p);
            }
            if walked >= BACKTRACK_MM {
                break;
            }
        }
        out
    }

    fn replan(&mut self, ctx: &TaskContext, work: &mut Work) -> Result<Phase, TaskError> {
        self.replans += 1;
        self.replans_since_progress += 1;
        self.last_replan_ms = ctx.now_ms;
        let since = ctx.now_ms - self.progress_ms.unwrap_or(ctx.now_ms);
        if since > self.s.stall_s * 1000.0 + self.stall_allowance_ms && self.replans_since_progress >= 5 {
            if self.escapes_since_progress >= self.s.max_escapes && self.start_sweeping(ctx) {
                // What is left unknown cannot be reached or seen: the map is as good as it gets.
                return Ok(Phase::Plan);
            }
            if self.escapes_since_progress >= self.s.max_escapes && self.coverage.as_mut().is_some_and(|c| c.skip_pass()) {
                // A sweep pass that stopped gaining is not the end of the sweep: the next pass plans
                // other runs (lanes instead of wall edges, then the go-back for what was missed).
                self.escapes_since_progress = 0;
                self.replans_since_progress = 0;
                self.progress_ms = None;
                return Ok(Phase::SweepPlanning);
            }
            if self.escapes_since_progress >= self.s.max_escapes && self.hand_over_to_mapping(ctx) {
                return Ok(Phase::Plan);
            }
            if self.escapes_since_progress >= self.s.max_escapes {
                return Ok(Phase::Done(format!(
                    "stalled: the map gained nothing in {:.0} s over {} re-plans and {} escapes",
                    since / 1000.0,
                    self.replans_since_progress,
                    self.escapes_since_progress
                )));
            }
            return Ok(self.escape(ctx));
        }
        if self.coverage.is_some() {
            return self.plan_sweep(ctx, work);
        }
        let job = CutPlanJob::new(self.senses.map.clone(), ctx.pose, &self.s.plan).map_err(|e| TaskError::Failed(e.to_string()))?;
        let phase = self.go_on_planning(Box::new(job), false, ctx, work)?;
        if matches!(phase, Phase::Planning { .. }) {
            self.sliced_plans += 1;
        }
        Ok(phase)
    }

    /// One tick of the coverage planner: the grid brought up to date within `work`, then its next run.
    fn plan_sweep(&mut self, ctx: &TaskContext, work: &mut Work) -> Result<Phase, TaskError> {
        let Some(cov) = self.coverage.as_mut() else { return Ok(Phase::Plan) };
        self.plan_ticks += 1;
        let allowed = self.s.plan_budget.saturating_sub(work.used()).max(1);
        let (step, used) = cov.step(&self.senses.map, (ctx.pose.x_mm, ctx.pose.y_mm), allowed);
        work.take_batch(used.min(allowed));
        match step {
            PlanStep::Working => Ok(Phase::SweepPlanning),
            PlanStep::Stranded => match Bridge::new(&cov.targets(), &self.senses.map, (ctx.pose.x_mm, ctx.pose.y_mm), self.s.robot_radius_mm) {
                Some(b) => Ok(Phase::Bridging(Box::new(b))),
                None => Ok(Phase::SweepPlanning),
            },
            PlanStep::Done if self.frontier_goals.len() < MAX_FRONTIER_TRIPS => {
                let s = FrontierSettings { inflate_mm: self.s.robot_radius_mm - 15.0, ..FrontierSettings::default() };
                Ok(Phase::FrontierPlanning(Box::new(FrontierJob::new(&self.senses.map, ctx.pose, &s, &self.frontier_goals))))
            }
            PlanStep::Done if self.hand_over_to_mapping(ctx) => Ok(Phase::Plan),
            PlanStep::Done => Ok(Phase::Done("explored and swept: the coverage plan has nothing left to sweep".into())),
            PlanStep::Drive { points_mm, .. } => self.sweep_run(points_mm, ctx),
        }
    }

    /// Follow a coverage run (planned by the grid's stands or bridged over the fine map), less the
    /// points the robot already stands on; with none left, plan on.
    fn sweep_run(&mut self, points_mm: Vec<Vector2<f64>>, ctx: &TaskContext) -> Result<Phase, TaskError> {
        let here = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
        let points: Vec<Vector2<f64>> = points_mm.into_iter().filter(|p| (p - here).norm() > 1.0).collect();
        self.last_plan_points = points.len();
        self.last_level = None;
        if points.is_empty() {
            return Ok(Phase::SweepPlanning);
        }
        self.sweep_run_from_mm = Some(here);
        Ok(Phase::Follow(Box::new(SplineNavigationTask::new(points, None)?.planning_lazily())))
    }

    /// One tick of a re-plan: on with the job as far as `work` allows, then what the plan says.
    fn go_on_planning(&mut self, mut job: Box<CutPlanJob>, whole: bool, ctx: &TaskContext, work: &mut Work) -> Result<Phase, TaskError> {
        self.plan_ticks += 1;
        let Some((plan, _)) = job.step(work) else {
            return Ok(Phase::Planning { job, whole });
        };
        if plan == CutPlan::Explored && !whole {
            // The window is local (the report's relative exploration size): a room larger than it can
            // be finished around the robot and not at its far end. Look over the whole map first (the
            // same copy of it, from the same pose).
            let pose = job.pose();
            let map = job.into_map();
            if let Some(w) = whole_map_window(&map, pose, &self.s.plan) {
                let job = CutPlanJob::new(map, pose, &w).map_err(|e| TaskError::Failed(e.to_string()))?;
                return self.go_on_planning(Box::new(job), true, ctx, work);
            }
        }
        self.planned(plan, ctx)
    }

    /// What the re-plan's answer leads to.
    fn planned(&mut self, plan: CutPlan, ctx: &TaskContext) -> Result<Phase, TaskError> {
        let points = match plan {
            CutPlan::Explored if self.s.confirm_explored && !self.confirming_explored => {
                self.confirming_explored = true;
                return Ok(self.escape(ctx));
            }
            CutPlan::Explored if self.start_sweeping(ctx) => return Ok(Phase::Plan),
            CutPlan::Explored if self.mapped_at_ms.is_some() => return Ok(Phase::Done("explored and swept: no height above the termination level".into())),
            CutPlan::Explored => return Ok(Phase::Done("explored: no height above the termination level".into())),
            CutPlan::NoCut { peak_mm: None } => return Ok(Phase::Done("explored: no cut level and no peak".into())),
            CutPlan::NoCut { peak_mm: Some(p) } => {
                self.peak_drives += 1;
                self.last_level = None;
                vec![p]
            }
            CutPlan::Path { level, waypoints_mm } => {
                self.last_level = Some(level);
                waypoints_mm
            }
        };
        self.last_plan_points = points.len();
        let here = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
        let points: Vec<Vector2<f64>> = points.into_iter().filter(|p| (p - here).norm() > 1.0).collect();
        if points.is_empty() {
            return Ok(Phase::Recover(Recovery::without_backup(self.s.detour_deg, ctx.settings)));
        }
        if self.s.stall_scales_with_drive {
            let speed_mm_s = ctx.settings.f64(keys::NAV_TARGET_SPEED_MM_S).max(20.0);
            let length_mm: f64 = std::iter::once(here).chain(points.iter().copied()).collect::<Vec<_>>().windows(2).map(|w| (w[1] - w[0]).norm()).sum();
            self.stall_allowance_ms = self.stall_allowance_ms.max(length_mm / speed_mm_s * 1000.0);
        }
        Ok(Phase::Follow(Box::new(SplineNavigationTask::new(points, None)?.planning_lazily())))
    }
    /// The task's phases for one tick (at most three transitions), planning within `work`.
    fn step_phases(&mut self, ctx: &TaskContext, work: &mut Work) -> Result<TaskStep, TaskError> {
        for _ in 0..3 {
            match &mut self.phase {
                Phase::Done(_) => return Ok(TaskStep::Finished),
                Phase::Scan(r) | Phase::Recover(r) => match r.tick(ctx) {
                    Some(w) => return Ok(TaskStep::Drive(w)),
                    None => self.phase = Phase::Plan,
                },
                Phase::Start => {
                    self.phase = if self.s.initial_scan { Phase::Scan(Recovery::without_backup(360.0, ctx.settings)) } else { Phase::Plan };
                }
                Phase::Plan => {
                    self.sweep_run_from_mm = None;
                    self.following_frontier = false;
                    self.phase = self.replan(ctx, work)?;
                    if matches!(self.phase, Phase::Follow(_)) && work.used() > 0 && self.coverage.is_some() {
                        return Ok(TaskStep::Drive(Default::default()));
                    }
                }
                Phase::SweepPlanning | Phase::FrontierPlanning(_) | Phase::Bridging(_) if work.exhausted() => return Ok(TaskStep::Drive(Default::default())),
                Phase::Bridging(b) => match b.step(&self.senses.map, work) {
                    BridgeStep::Working => return Ok(TaskStep::Drive(Default::default())),
                    BridgeStep::Unreachable => self.phase = Phase::SweepPlanning,
                    BridgeStep::Found { target, points_mm } => {
                        let from = (ctx.pose.x_mm, ctx.pose.y_mm);
                        let Some(PlanStep::Drive { points_mm, .. }) = self.coverage.as_mut().map(|c| c.bridged(target, from, &points_mm)) else {
                            self.phase = Phase::SweepPlanning;
                            continue;
                        };
                        self.phase = self.sweep_run(points_mm, ctx)?;
                        if matches!(self.phase, Phase::Follow(_)) {
                            return Ok(TaskStep::Drive(Default::default()));
                        }
                    }
                },
                Phase::FrontierPlanning(job) => match (job.step(work), job.sealed_in()) {
                    (None, _) => return Ok(TaskStep::Drive(Default::default())),
                    (Some(None), _) if self.hand_over_to_mapping(ctx) => self.phase = Phase::Plan,
                    (Some(None), sealed) => {
                        self.phase = if sealed && self.escapes_since_progress < self.s.max_escapes {
                            self.sealed_escapes += 1;
                            self.escape(ctx)
                        } else {
                            Phase::Done("explored and swept: the coverage plan has nothing left and no frontier is reachable".into())
                        };
                    }
                    (Some(Some(t)), _) => {
                        self.frontier_goals.push(t.goal);
                        let n = t.waypoints_mm.len();
                        let points: Vec<Vector2<f64>> = t.waypoints_mm.iter().enumerate()
                            .filter(|(i, _)| *i > 0 && (i % FRONTIER_WAYPOINT_EVERY == 0 || *i + 1 == n))
                            .map(|(_, p)| Vector2::new(p[0], p[1])).collect();
                        if let Some(c) = self.coverage.as_mut() {
                            c.reopen();
                        }
                        self.phase = if points.is_empty() { Phase::Plan } else { Phase::Follow(Box::new(SplineNavigationTask::new(points, None)?.planning_lazily())) };
                        self.following_frontier = true;
                        return Ok(TaskStep::Drive(Default::default()));
                    }
                },
                Phase::SweepPlanning => {
                    self.phase = self.plan_sweep(ctx, work)?;
                    if !matches!(self.phase, Phase::Done(_)) {
                        // Driving starts next tick, as after a sliced cut-level plan.
                        return Ok(TaskStep::Drive(Default::default()));
                    }
                }
                Phase::Planning { .. } if work.exhausted() => return Ok(TaskStep::Drive(Default::default())),
                Phase::Planning { .. } => {
                    let Phase::Planning { job, whole } = std::mem::replace(&mut self.phase, Phase::Plan) else { unreachable!() };
                    self.phase = self.go_on_planning(job, whole, ctx, work)?;
                    if matches!(self.phase, Phase::Follow(_)) {
                        // The spline's wheel speeds are built on its first tick: the next one, not
                        // this one that has already done its share of planning.
                        return Ok(TaskStep::Drive(Default::default()));
                    }
                }
                Phase::Escape { back, follow } => {
                    if let Some(b) = back {
                        // A bump ends the backtrack; the follower deals with it on this very tick.
                        if let Some(w) = b.tick(ctx)? {
                            return Ok(TaskStep::Drive(w));
                        }
                        *back = None;
                    }
                    match follow.tick(ctx)? {
                        TaskStep::Drive(w) => return Ok(TaskStep::Drive(w)),
                        TaskStep::Finished => {
                            self.escape_on_wall_ms += follow.on_wall_s() * 1000.0;
                            self.phase = Phase::Plan;
                        }
                    }
                }
                Phase::Follow(nav) => {
                    // A coverage run goes up to its wall on purpose: only what is closer than half the
                    // wall margin is in the way, and a far obstacle needs no re-plan (the run is short
                    // and the next one is planned on the map as it is then).
                    // How far the coverage run in hand has taken the robot, mm.
                    let run_moved_mm = self.sweep_run_from_mm.map(|p| (Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm) - p).norm());
                    let (range_mm, critical_mm) = if run_moved_mm.is_some() {
                        let c = (self.s.coverage.wall_margin_mm / 2.0).min(self.s.critical_mm);
                        (c, c)
                    } else {
                        (self.s.range_mm, self.s.critical_mm)
                    };
                    let ahead = self.senses.obstacle_ahead(ctx.pose, self.s.sweep_deg, range_mm, 20.0);
                    match ahead {
                        Some(d) if d <= critical_mm => {
                            self.critical_turns += 1;
                            self.last_was_collision = true;
                            let turn = freer_side_deg(&self.senses.map, ctx.pose, self.s.robot_radius_mm, self.s.detour_deg);
                            self.phase = if run_moved_mm.is_some_and(|d| d < RUN_GOT_GOING_MM) {
                                self.run_stopped_before_it_got_going(turn, ctx)
                            } else {
                                Phase::Recover(Recovery::without_backup(turn, ctx.settings))
                            };
                            continue;
                        }
                        Some(_) if !self.last_was_collision && ctx.now_ms - self.last_replan_ms > LOOKAHEAD_REPLAN_COOLDOWN_MS => {
                            self.last_was_collision = true;
                            self.phase = Phase::Plan;
                            continue;
                        }
                        Some(_) => {}
                        None => self.last_was_collision = false,
                    }
                    if run_moved_mm.is_some_and(|d| d >= RUN_GOT_GOING_MM) {
                        self.stuck_runs = 0;
                    }
                    match nav.tick(ctx)? {
                        TaskStep::Drive(w) => return Ok(TaskStep::Drive(w)),
                        TaskStep::Finished => self.phase = Phase::Plan,
                    }
                }
            }
        }
        Ok(TaskStep::Drive(Default::default()))
    }
}

/// Figures kept per kind (`PATH_KINDS`, then `planning` where there is one more), from mm or ms to
/// m or s with one decimal.
fn per_kind_in_thousands(values: &[f64]) -> serde_json::Value {
    PATH_KINDS.iter().chain(std::iter::once(&"planning")).zip(values).map(|(k, v)| (k.to_string(), serde_json::json!((v / 100.0).round() / 10.0))).collect::<serde_json::Map<_, _>>().into()
}

/// `s` with its window grown to cover every cell the map has written, centred on the robot, or `None`
/// when the window already does.
fn whole_map_window(map: &ExplorationMap, pose: crate::geometry::Pose, s: &CutPlanSettings) -> Option<CutPlanSettings> {
    let (c0, r0, c1, r1) = map.bounds()?;
    let cell = map.cell_mm();
    let (x0, y0) = map.cell_center_mm(c0, r0);
    let (x1, y1) = map.cell_center_mm(c1, r1);
    // Two cells of margin so the flood sees the unknown just outside what is known.
    let half_w = (pose.x_mm - x0).abs().max((x1 - pose.x_mm).abs()) + 2.0 * cell;
    let half_h = (pose.y_mm - y0).abs().max((y1 - pose.y_mm).abs()) + 2.0 * cell;
    // 50 m is the most `CutPlanSettings::check` accepts.
    let (w, h) = ((2.0 * half_w).min(50_000.0), (2.0 * half_h).min(50_000.0));
    if w <= s.relative_width_mm && h <= s.relative_height_mm {
        return None;
    }
    Some(CutPlanSettings { relative_width_mm: w.max(s.relative_width_mm), relative_height_mm: h.max(s.relative_height_mm), ..*s })
}

impl Task for SplineDiscoveryTask {
    fn exploration_map(&self) -> Option<&ExplorationMap> {
        Some(&self.senses.map)
    }

    fn name(&self) -> &str {
        "spline-discovery"
    }

    fn tick(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError> {
        self.senses.update(ctx).map_err(|e| TaskError::Failed(format!("robot map: {e}")))?;
        self.started_ms.get_or_insert(ctx.now_ms);
        let here = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
        self.count_path(here);
        self.count_time(ctx.dt_ms);
        let backtracking = matches!(&self.phase, Phase::Escape { back: Some(_), .. });
        if !backtracking && self.trail.back().is_none_or(|p| (here - p).norm() >= TRAIL_SPACING_MM) {
            if self.trail.len() >= TRAIL_POINTS {
                self.trail.pop_front();
            }
            self.trail.push_back(here);
        }
        self.way_in.visit(here, ctx.now_ms);
        if let Some(cov) = self.coverage.as_mut() {
            cov.visit(ctx.pose.x_mm, ctx.pose.y_mm);
        }
        let known = self.known();
        let grew = known >= self.known_at_progress + self.s.stall_min_cells;
        if grew {
            self.escapes_since_progress = 0;
            self.confirming_explored = false;
        }
        if self.progress_ms.is_none() || grew {
            self.known_at_progress = known;
            self.progress_ms = Some(ctx.now_ms);
            self.stall_allowance_ms = 0.0;
            self.replans_since_progress = 0;
        }
        if ctx.bumped() && !matches!(self.phase, Phase::Recover(_) | Phase::Escape { .. } | Phase::Done(_)) {
            self.bumps += 1;
            self.phase = match self.bump_spots.bumped(ctx.now_ms, ctx.pose, self.s.robot_radius_mm, ctx.bump_left, ctx.bump_right) {
                Some(spot) => self.leave_spot(spot, ctx),
                None => {
                    let both = freer_side_deg(&self.senses.map, ctx.pose, self.s.robot_radius_mm, self.s.detour_deg);
                    Phase::Recover(Recovery::after_bump(ctx.bump_left, ctx.bump_right, self.s.detour_deg, both, ctx.settings))
                }
            };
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
        matches!(self.phase, Phase::Plan | Phase::Planning { .. } | Phase::SweepPlanning | Phase::FrontierPlanning(_) | Phase::Bridging(_))
    }

    fn observe(&mut self, ctx: &TaskContext) -> Result<(), TaskError> {
        self.senses.update(ctx).map_err(|e| TaskError::Failed(format!("robot map: {e}")))
    }

    fn resumed(&mut self, _ctx: &TaskContext) {
        // The plan and the backtrack trail belong to where the robot was; the stall guard's clock
        // must not count the time spent docked and charging.
        if !matches!(self.phase, Phase::Done(_)) {
            self.phase = Phase::Plan;
        }
        self.trail.clear();
        self.way_in.clear();
        self.bump_spots.clear();
        self.progress_ms = None;
        self.escapes_since_progress = 0;
        self.last_was_collision = false;
    }

    fn handles_contacts(&self) -> bool {
        // A bump is part of exploring: it is mapped, and the task backs off and turns by itself.
        true
    }

    fn figures(&self) -> serde_json::Value {
        let m = &self.senses.map;
        let sweeps = self.sweep_figures();
        serde_json::json!({
            "replans": self.replans,
            "bumps": self.bumps,
            "bump_spots": self.bump_spots.found(),
            "bump_spot_cells_given_up": self.spot_cells_given_up,
            "path_m": per_kind_in_thousands(&self.path_by_kind_mm),
            "time_s": per_kind_in_thousands(&self.time_by_kind_ms),
            "critical_turns": self.critical_turns,
            "peak_drives": self.peak_drives,
            "escapes": self.escapes,
            "ways_out": self.ways_out,
            "sealed_escapes": self.sealed_escapes,
            "escape_on_wall_s": (self.escape_on_wall_ms / 1000.0).round(),
            "phase": if self.s.plan.discovered == Discovered::OpenOnly { "sweep" } else { "map" },
            "mapped_at_s": self.mapped_at_ms.map(|ms| ms / 1000.0),
            "cut_level": self.last_level,
            "plan_points": self.last_plan_points,
            "plan_budget": self.s.plan_budget,
            "plan_ticks": self.plan_ticks,
            "sliced_plans": self.sliced_plans,
            "max_tick_expansions": self.max_tick_expansions,
            "open_cells": m.count(Cell::Open),
            "seen_free_cells": m.count(Cell::SeenFree),
            "obstacle_cells": m.count(Cell::Obstacle),
            "cell_mm": m.cell_mm(),
            "sweep_planner": match self.s.sweep_planner { SweepPlanner::Coverage => "coverage", SweepPlanner::CutLevel => "cut_level" },
            "sweep_pass": self.coverage.as_ref().map(|c| c.pass().name()),
            "sweep_runs": sweeps.map(|f| f.runs),
            "sweep_given_up": sweeps.map(|f| f.given_up),
            "sweep_bridges": sweeps.map(|f| f.bridges),
            "handed_over_to_mapping_s": self.handed_over_ms.map(|ms| (ms / 1000.0).round()),
            "sweep_passes_skipped": sweeps.map(|f| f.passes_skipped),
            "sweep_frontier_trips": self.frontier_goals.len(),
            "sweep_planned_m": sweeps.map(|f| f.planned_mm.map(|mm| (mm / 1000.0).round())),
            "sweep_cells_recomputed": sweeps.map(|f| f.cells_recomputed),
            "finished_reason": match &self.phase { Phase::Done(r) => Some(r.clone()), _ => None },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Pose;
    use crate::coverage::Pass;

    /// A task in mode `sweep`, as the registry builds it.
    fn sweeping_task() -> SplineDiscoveryTask {
        let mut s = SplineDiscoverySettings::default();
        s.plan.discovered = Discovered::OpenOnly;
        s.then_sweep = false;
        SplineDiscoveryTask::new(s).unwrap()
    }

    #[test]
    fn the_schema_defaults_are_the_task_defaults_and_every_key_is_read() {
        // The schema and the tuned defaults must agree, so the Settings Editor shows what runs.
        assert_eq!(SplineDiscoverySettings::from_config(&Config::new()), SplineDiscoverySettings::default());
        let mut c = Config::new();
        c.import_key_values("SPLINEDISCOVERYTASK_TERRAIN_CUT_LEVEL=7\nSPLINEDISCOVERYTASK_TERRAIN_MAP_MAX_HEIGHT=40\nSPLINEDISCOVERYTASK_RELATIVE_EXPLORATION_WIDTH_MM=9000\nSPLINEDISCOVERYTASK_RELATIVE_EXPLORATION_HEIGHT_MM=7000\nSPLINEDISCOVERYTASK_DETOUR_ANGLE=45\n").unwrap();
        let s = SplineDiscoverySettings::from_config(&c);
        assert_eq!((s.plan.cut_level, s.plan.max_height), (7, 40));
        assert_eq!((s.plan.relative_width_mm, s.plan.relative_height_mm, s.detour_deg), (9000.0, 7000.0, 45.0));
        // Steps, not fractions: the report-style fraction 0.5 is refused with the range named.
        let e = Config::new().import_key_values("SPLINEDISCOVERYTASK_TERRAIN_CUT_LEVEL=0.5\n").unwrap_err().to_string();
        assert!(e.contains("0.5"), "{e}");
    }

    #[test]
    fn an_escape_backs_along_the_trail_newest_first_and_uses_it_up() {
        let mut t = SplineDiscoveryTask::new(SplineDiscoverySettings::default()).unwrap();
        // 3 m driven along +x in 100 mm steps: the robot stands at x = 3000.
        t.trail = (0..=30).map(|i| Vector2::new(f64::from(i) * 100.0, 0.0)).collect();
        let back = t.backtrack_points();
        let xs: Vec<f64> = back.iter().map(|p| p.x).collect();
        // Every 250 mm or more (trail points of 100 mm: 300 mm), newest first, up to 2 m behind.
        assert_eq!(xs, vec![2700.0, 2400.0, 2100.0, 1800.0, 1500.0, 1200.0]);
        // What was backtracked over is gone; the next escape starts from there.
        assert_eq!(t.trail.back().map(|p| p.x), Some(900.0));
        // No trail, no backtrack (the escape is the wall following alone).
        t.trail.clear();
        assert!(t.backtrack_points().is_empty());
    }

    #[test]
    fn an_escape_from_a_spot_the_robot_has_not_left_for_a_minute_takes_the_way_in_back() {
        let mut t = SplineDiscoveryTask::new(SplineDiscoverySettings::default()).unwrap();
        // In along +x to 3 m, then a minute and a half of jostling within 100 mm there: the trail is
        // all jostle, the way in is not.
        let mut now_ms = 0.0;
        for i in 0..=30 {
            t.way_in.visit(Vector2::new(f64::from(i) * 100.0, 0.0), now_ms);
            now_ms += 500.0;
        }
        t.trail = (0..200).map(|i| Vector2::new(3000.0 - f64::from(i % 2) * 100.0, 0.0)).collect();
        let settings = Config::new();
        let mut ctx = TaskContext::new(&settings);
        for k in 0..180 {
            let here = Vector2::new(3000.0 - f64::from(k % 3) * 50.0, f64::from(k % 2) * 60.0);
            t.way_in.visit(here, now_ms);
            ctx.pose = Pose { x_mm: here.x, y_mm: here.y, heading_deg: 90.0 };
            now_ms += 500.0;
        }
        ctx.now_ms = now_ms;
        let Phase::Escape { back: Some(b), .. } = t.escape(&ctx) else { panic!("an escape with a drive back") };
        let Backtrack::WayOut { until_ms, .. } = *b else { panic!("the way in, not the trail") };
        assert_eq!(t.ways_out, 1);
        assert!(until_ms.is_finite() && until_ms > now_ms, "the way out is timed: {until_ms}");
        // Not confined (just arrived): the trail as before.
        let mut fresh = SplineDiscoveryTask::new(SplineDiscoverySettings::default()).unwrap();
        fresh.trail = t.trail.clone();
        fresh.way_in = WayIn::new();
        fresh.way_in.visit(Vector2::new(0.0, 0.0), 0.0);
        ctx.now_ms = 1000.0;
        ctx.pose = Pose { x_mm: 3000.0, y_mm: 0.0, heading_deg: 90.0 };
        let Phase::Escape { back: Some(b), .. } = fresh.escape(&ctx) else { panic!("an escape with a drive back") };
        assert!(matches!(*b, Backtrack::Trail(_)));
        assert_eq!(fresh.ways_out, 0);
    }

    #[test]
    fn a_way_out_held_fast_ends_after_the_stall_time_one_that_gets_on_does_not() {
        let settings = Config::new();
        let here = Vector2::new(1000.0, 1000.0);
        let way = [Vector2::new(1000.0, 2000.0), Vector2::new(1000.0, 3000.0)];
        let mut held = Backtrack::way_out(here, -90.0, &way, 0.0);
        let mut going = Backtrack::way_out(here, -90.0, &way, 0.0);
        let mut ctx = TaskContext::new(&settings);
        ctx.pose = Pose { x_mm: here.x, y_mm: here.y, heading_deg: -90.0 };
        let mut held_ended_ms = None;
        for k in 0..=400 {
            ctx.now_ms = f64::from(k) * 15.0;
            if held_ended_ms.is_none() && held.tick(&ctx).unwrap().is_none() {
                held_ended_ms = Some(ctx.now_ms);
            }
        }
        let ended = held_ended_ms.expect("a way out held fast ends");
        assert!((WAY_OUT_STALL_MS..WAY_OUT_STALL_MS + 100.0).contains(&ended), "ended at {ended} ms");
        // Driving on at 100 mm/s along the way (+y is heading -90°): still going after the stall time.
        for k in 0..=400 {
            ctx.now_ms = f64::from(k) * 15.0;
            ctx.pose.y_mm = here.y + ctx.now_ms * 0.1;
            assert!(going.tick(&ctx).unwrap().is_some(), "ended at {} ms while getting on", ctx.now_ms);
        }
        // A bump ends it at once.
        ctx.bump_left = true;
        assert!(going.tick(&ctx).unwrap().is_none());
    }

    #[test]
    fn no_reachable_frontier_while_shut_in_a_corner_of_the_map_escapes_instead_of_finishing() {
        use super::super::frontier::FrontierChoice;
        // The robot's map: a big room with an unknown doorway, and the robot in a 2 × 2 pocket whose
        // way in its map has closed.
        let pocket = "##############\n#..#.........?\n#..#.........?\n####.........#\n#............#\n##############";
        let map_of = |pic: &str| {
            let mut m = ExplorationMap::new(100.0).unwrap();
            for (r, line) in pic.lines().enumerate() {
                for (c, ch) in line.chars().enumerate() {
                    m.set(c as i32, r as i32, match ch { '.' => Cell::Open, '#' => Cell::Obstacle, _ => Cell::Unknown });
                }
            }
            m
        };
        let settings = Config::new();
        let mut ctx = TaskContext::new(&settings);
        ctx.pose = Pose { x_mm: 150.0, y_mm: 150.0, heading_deg: 0.0 };
        let fs = FrontierSettings { inflate_mm: 0.0, min_size_cells: 2, approach_mm: 0.0, choice: FrontierChoice::Nearest };
        let outcome = |map: &ExplorationMap, escapes_since_progress: u32| {
            let mut t = SplineDiscoveryTask::new(SplineDiscoverySettings::default()).unwrap();
            t.escapes_since_progress = escapes_since_progress;
            t.phase = Phase::FrontierPlanning(Box::new(FrontierJob::new(map, ctx.pose, &fs, &[])));
            let mut work = Work::new(t.s.plan_budget);
            let _ = t.step_phases(&ctx, &mut work).unwrap();
            (matches!(t.phase, Phase::Escape { .. }), matches!(t.phase, Phase::Done(_)), t.sealed_escapes)
        };
        assert_eq!(outcome(&map_of(pocket), 0), (true, false, 1), "shut in: an escape, not the end");
        assert_eq!(outcome(&map_of(pocket), 3), (false, true, 0), "after three escapes without a gain: done");
        assert_eq!(outcome(&map_of(&pocket.replace('?', "#")), 0), (false, true, 0), "no frontier anywhere: done");
    }

    #[test]
    fn an_escape_starts_with_the_backtrack_when_there_is_a_trail() {
        let mut t = SplineDiscoverySettings::default();
        t.escape_s = 30.0;
        let mut t = SplineDiscoveryTask::new(t).unwrap();
        t.trail = (0..=30).map(|i| Vector2::new(f64::from(i) * 100.0, 0.0)).collect();
        let settings = Config::new();
        let ctx = TaskContext::new(&settings);
        assert!(matches!(t.escape(&ctx), Phase::Escape { back: Some(_), .. }), "backs along the trail first");
        assert_eq!(t.escapes, 1);
        t.trail.clear();
        assert!(matches!(t.escape(&ctx), Phase::Escape { back: None, .. }), "no trail: the wall following alone");
    }

    #[test]
    fn a_stalled_sweep_pass_gives_way_to_the_next_and_only_the_last_ends_the_task() {
        let settings = Config::new();
        let mut t = SplineDiscoveryTask::new(SplineDiscoverySettings::default()).unwrap();
        let mut ctx = TaskContext::new(&settings);
        assert!(t.start_sweeping(&ctx), "the mapping phase ends into the coverage sweep");
        let stall_ms = t.s.stall_s * 1000.0 + 1.0;
        let stall = |t: &mut SplineDiscoveryTask, ctx: &mut TaskContext| {
            // Every escape spent, five re-plans and the stall window gone by without a gain.
            t.progress_ms = Some(ctx.now_ms);
            ctx.now_ms += stall_ms;
            t.escapes_since_progress = t.s.max_escapes;
            t.replans_since_progress = 4;
            t.replan(ctx, &mut Work::new(t.s.plan_budget)).unwrap()
        };
        for next in [Pass::Interior, Pass::Missed] {
            let phase = stall(&mut t, &mut ctx);
            assert!(matches!(phase, Phase::SweepPlanning), "the sweep goes on with the next pass: {}", t.figures());
            assert_eq!(t.coverage.as_ref().map(|c| c.pass()), Some(next));
            assert_eq!(t.escapes_since_progress, 0, "the next pass gets its own escapes");
        }
        assert_eq!(t.figures()["sweep_passes_skipped"], 2);
        let Phase::Done(why) = stall(&mut t, &mut ctx) else { panic!("the last pass's stall ends the task") };
        assert!(why.starts_with("stalled"), "{why}");
    }

    #[test]
    fn sweeping_from_the_start_hands_over_to_the_height_map_once_before_it_ends() {
        let settings = Config::new();
        let mut t = sweeping_task();
        let mut ctx = TaskContext::new(&settings);
        assert!(t.coverage.is_some(), "sweeping from the start");
        let stall_ms = t.s.stall_s * 1000.0 + 1.0;
        let mut stall = |t: &mut SplineDiscoveryTask| {
            t.progress_ms = Some(ctx.now_ms);
            ctx.now_ms += stall_ms;
            t.escapes_since_progress = t.s.max_escapes;
            t.replans_since_progress = 4;
            t.replan(&ctx, &mut Work::new(t.s.plan_budget)).unwrap()
        };
        // The edge and lane passes give way as in every sweep; the go-back pass's stall hands over.
        for _ in 0..2 {
            assert!(matches!(stall(&mut t), Phase::SweepPlanning));
        }
        assert!(matches!(stall(&mut t), Phase::Plan), "the height map maps what is left: {}", t.figures());
        assert!(t.coverage.is_none() && t.s.then_sweep && t.s.plan.discovered == Discovered::OpenOrSeen);
        assert!(t.figures()["handed_over_to_mapping_s"].is_number());
        // The dropped planner's work stays in the run's figures.
        assert_eq!(t.figures()["sweep_passes_skipped"], 2, "{}", t.figures());
        // Its mapping ends into a fresh sweep, whose last stall ends the task: no second hand-over.
        assert!(t.start_sweeping(&TaskContext::new(&settings)));
        for _ in 0..2 {
            assert!(matches!(stall(&mut t), Phase::SweepPlanning));
        }
        assert_eq!(t.figures()["sweep_passes_skipped"], 4, "both sweeps' skipped passes: {}", t.figures());
        let Phase::Done(why) = stall(&mut t) else { panic!("the second sweep's last stall ends the task") };
        assert!(why.starts_with("stalled"), "{why}");
    }

    #[test]
    fn bumping_again_and_again_at_one_spot_gives_its_cells_up() {
        let settings = Config::new();
        let mut t = sweeping_task();
        // A known floor around the robot, so the coverage grid has cells to give up.
        let mut known = ExplorationMap::new(t.s.cell_mm).unwrap();
        for r in -20..20 {
            for c in -20..20 {
                known.set(c, r, Cell::SeenFree);
            }
        }
        t.senses.map = known;
        let cov = t.coverage.as_mut().unwrap();
        cov.grid_mut_for_tests().update_all(&t.senses.map);
        // It keeps bumping head-on at x = 0.
        let mut ctx = TaskContext::new(&settings);
        ctx.bump_left = true;
        ctx.bump_right = true;
        for i in 0..3 {
            t.phase = Phase::Plan;
            ctx.now_ms = f64::from(i) * 3000.0;
            ctx.pose = Pose { x_mm: f64::from(i) * 10.0, y_mm: 0.0, heading_deg: 0.0 };
            let _ = t.tick(&ctx).unwrap();
            let Phase::Recover(r) = &t.phase else { panic!("bump {i}: backs off and turns as after any bump") };
            assert_eq!(t.figures()["bump_spots"], u32::from(i == 2), "bump {i}: only the third makes a spot");
            // The spot is straight ahead: leaving it is turning round; a single head-on bump turns by the
            // detour angle.
            let expected = if i == 2 { 180.0 } else { t.s.detour_deg };
            assert!((r.turn_deg().abs() - expected).abs() < 15.0, "bump {i}: turn {}°", r.turn_deg());
        }
        let given_up = t.figures()["bump_spot_cells_given_up"].as_u64().unwrap();
        assert!(given_up >= 4, "the sweep's cells at the spot are given up: {given_up}");
        let cov = t.coverage.as_ref().unwrap();
        let spot_key = cov.grid().key_of(185.0, 0.0);
        assert!(cov.grid().given_up(spot_key) && cov.grid().missed_tried(spot_key), "not even the go-back pass returns there");
        let far_key = cov.grid().key_of(-1500.0, -1500.0);
        assert!(!cov.grid().given_up(far_key), "cells elsewhere stay to sweep");
    }

    #[test]
    fn runs_stopped_where_the_robot_stands_back_off_cost_their_targets_nothing_and_end_in_an_escape() {
        let settings = Config::new();
        let mut t = sweeping_task();
        // A contact marked right at the bumper, straight ahead of the robot at the origin facing +x.
        t.senses.map.set(1, 0, Cell::Obstacle);
        t.trail = (-20..=0).map(|i| Vector2::new(f64::from(i) * 100.0, 50.0)).collect();
        let mut ctx = TaskContext::new(&settings);
        ctx.pose = Pose { x_mm: 0.0, y_mm: 50.0, heading_deg: 0.0 };
        let run = |t: &mut SplineDiscoveryTask| {
            t.sweep_run_from_mm = Some(Vector2::new(0.0, 50.0));
            t.phase = Phase::Follow(Box::new(SplineNavigationTask::new(vec![Vector2::new(1000.0, 50.0)], None).unwrap()));
        };
        for i in 0..MAX_STUCK_RUNS {
            run(&mut t);
            ctx.now_ms += 1000.0;
            let step = t.tick(&ctx).unwrap();
            if i + 1 < MAX_STUCK_RUNS {
                assert!(matches!(t.phase, Phase::Recover(_)), "run {i}: backs off and turns");
                // Backing off first (a turn alone would leave it facing the same contact).
                assert!(matches!(step, TaskStep::Drive(w) if w.left_mm_s < 0.0 && w.right_mm_s < 0.0), "run {i}: {step:?}");
            } else {
                assert!(matches!(t.phase, Phase::Escape { .. }), "the third in a row escapes");
            }
        }
        // A run stopped after it got going is the usual critical turn, on the spot.
        let mut t = sweeping_task();
        t.senses.map.set(1, 0, Cell::Obstacle);
        run(&mut t);
        t.sweep_run_from_mm = Some(Vector2::new(-500.0, 50.0));
        let step = t.tick(&ctx).unwrap();
        assert!(matches!(t.phase, Phase::Recover(_)));
        assert!(matches!(step, TaskStep::Drive(w) if w.left_mm_s * w.right_mm_s < 0.0), "{step:?}");
        assert_eq!(t.stuck_runs, 0);
    }

    #[test]
    fn the_path_figures_count_each_stretch_for_the_phase_that_drove_it() {
        let settings = Config::new();
        let mut t = sweeping_task();
        let drive = |t: &mut SplineDiscoveryTask, x0: f64, x1: f64| {
            for i in 0..=10 {
                t.count_path(Vector2::new(x0 + (x1 - x0) * f64::from(i) / 10.0, 0.0));
            }
        };
        let nav = || Phase::Follow(Box::new(SplineNavigationTask::new(vec![Vector2::new(5000.0, 0.0)], None).unwrap()));
        t.phase = nav();
        t.sweep_run_from_mm = Some(Vector2::zeros());
        drive(&mut t, 0.0, 1000.0);
        t.sweep_run_from_mm = None;
        t.following_frontier = true;
        drive(&mut t, 1000.0, 1500.0);
        t.following_frontier = false;
        drive(&mut t, 1500.0, 1700.0);
        t.phase = Phase::Recover(Recovery::new(45.0, &settings));
        drive(&mut t, 1700.0, 1800.0);
        let path = &t.figures()["path_m"];
        assert_eq!((path["sweep"].as_f64(), path["frontier"].as_f64(), path["explore"].as_f64(), path["recover"].as_f64()), (Some(1.0), Some(0.5), Some(0.2), Some(0.1)), "{path}");
        // Time, the same kinds and the planning the robot holds still for.
        t.count_time(1500.0);
        t.phase = Phase::SweepPlanning;
        t.count_time(700.0);
        t.count_time(f64::NAN);
        t.count_time(-5.0);
        t.phase = nav();
        t.sweep_run_from_mm = Some(Vector2::zeros());
        t.count_time(2000.0);
        let time = &t.figures()["time_s"];
        assert_eq!((time["recover"].as_f64(), time["planning"].as_f64(), time["sweep"].as_f64(), time["escape"].as_f64()), (Some(1.5), Some(0.7), Some(2.0), Some(0.0)), "{time}");
    }

    #[test]
    fn the_whole_map_window_covers_every_known_cell_around_the_robot() {
        let mut m = ExplorationMap::new(100.0).unwrap();
        m.set(-10, 0, Cell::Open);
        m.set(250, 30, Cell::Open);
        let s = SplineDiscoverySettings::default().plan;
        let at = |x_mm: f64| Pose { x_mm, y_mm: 0.0, heading_deg: 0.0 };
        // From x = 0 the far cell is 25 m away: the 16 m window grows to reach it both ways.
        let w = whole_map_window(&m, at(0.0), &s).expect("a larger window");
        assert!(w.relative_width_mm >= 2.0 * 25_050.0 - 1.0 || w.relative_width_mm == 50_000.0, "{}", w.relative_width_mm);
        assert_eq!(w.relative_height_mm, s.relative_height_mm, "the map is only 3 m tall");
        // A small map fits the window already.
        let mut small = ExplorationMap::new(100.0).unwrap();
        small.set(5, 5, Cell::Open);
        assert!(whole_map_window(&small, at(0.0), &s).is_none());
    }
}
