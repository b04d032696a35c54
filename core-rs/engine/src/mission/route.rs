//! The way home: an A* path on the Core's robot map (obstacles inflated by the body, unknown cells
//! passable so a half-known map still gives a way) to a goal point, followed by chasing its way points
//! on the tracked pose. Planning is sliced by `planner::Work`, so a long way across a large map never
//! costs one tick more than its budget. A bump or an obstacle right ahead on the map re-plans from
//! where the robot is; a goal that cannot be reached on the map is driven to straight.

use crate::discovery::planner::{AstarJob, PassGrid, Work};
use crate::geometry::{forward, path_length_mm, Pose};
use crate::kinematics::WheelSpeeds;
use crate::maps::exploration::ExplorationMap;
use crate::motion::{Plan, Segment, SegmentStep};
use crate::sensing::TaskContext;
use nalgebra::Vector2;

/// Way points every this many path cells.
const WAYPOINT_EVERY_CELLS: usize = 3;
/// How far around a blocked goal cell a passable one is looked for, cells.
const GOAL_SEARCH_CELLS: i32 = 6;
/// Cells the planning grid reaches beyond the map's known bounds.
const MARGIN_CELLS: i32 = 10;
/// Round a place the robot ran into, re-plans keep the robot's centre this far away, mm: what it
/// met is there whatever the map says (a wall drawn dashed, or drawn a little off by drift, leaves
/// gaps the planner would otherwise aim for again and again).
const BUMP_BLOCK_MM: f64 = 250.0;
/// Where on the bumper a one-sided bump touched, from straight ahead, degrees.
const BUMP_SIDE_DEG: f64 = 40.0;

/// The planning grid for a robot of `radius_mm` on `map`, covering what the map knows and both ends
/// of the way (either may lie in space the map has not seen).
pub fn pass_grid(map: &ExplorationMap, radius_mm: f64, from: (i32, i32), to: (i32, i32)) -> PassGrid {
    let (mut c0, mut r0, mut c1, mut r1) = map.bounds().unwrap_or((from.0, from.1, from.0, from.1));
    for (c, r) in [from, to] {
        c0 = c0.min(c);
        r0 = r0.min(r);
        c1 = c1.max(c);
        r1 = r1.max(r);
    }
    // A little under the radius: the map's wall cells sit up to half a cell inside the real wall.
    PassGrid::from_exploration_within(map, (radius_mm - 15.0).max(0.0), (c0, r0, c1, r1), MARGIN_CELLS, true)
}

/// The passable cell nearest `goal` (within `GOAL_SEARCH_CELLS`), as the planner needs a free goal.
fn free_goal(g: &PassGrid, goal: (i32, i32)) -> Option<(i32, i32)> {
    if g.passable(goal.0, goal.1) {
        return Some(goal);
    }
    (1..=GOAL_SEARCH_CELLS).find_map(|ring| {
        let mut best: Option<((i32, i32), i32)> = None;
        for dr in -ring..=ring {
            for dc in -ring..=ring {
                if dr.abs().max(dc.abs()) != ring || !g.passable(goal.0 + dc, goal.1 + dr) {
                    continue;
                }
                let d2 = dc * dc + dr * dr;
                if best.is_none_or(|(_, b)| d2 < b) {
                    best = Some(((goal.0 + dc, goal.1 + dr), d2));
                }
            }
        }
        best.map(|(c, _)| c)
    })
}

/// A planning job from a pose to a point; `step` answers the way points (the goal last) once done.
pub struct RouteJob {
    grid: PassGrid,
    job: Option<AstarJob>,
    goal: Vector2<f64>,
    cell_mm: f64,
}

impl RouteJob {
    pub fn new(map: &ExplorationMap, from: Pose, goal: Vector2<f64>, radius_mm: f64) -> RouteJob {
        Self::avoiding(map, from, goal, radius_mm, &[])
    }

    /// As `new`, keeping the robot's centre `BUMP_BLOCK_MM` from each of `touched` (places it ran
    /// into, tracked frame).
    pub fn avoiding(map: &ExplorationMap, from: Pose, goal: Vector2<f64>, radius_mm: f64, touched: &[Vector2<f64>]) -> RouteJob {
        let start = map.cell_of(from.x_mm, from.y_mm);
        let mut grid = pass_grid(map, radius_mm, start, map.cell_of(goal.x, goal.y));
        let cell_mm = map.cell_mm();
        let reach = (BUMP_BLOCK_MM / cell_mm).ceil() as i32;
        for p in touched {
            let (pc, pr) = map.cell_of(p.x, p.y);
            for dr in -reach..=reach {
                for dc in -reach..=reach {
                    let (cx, cy) = ((f64::from(pc + dc) + 0.5) * cell_mm, (f64::from(pr + dr) + 0.5) * cell_mm);
                    if (Vector2::new(cx, cy) - p).norm() <= BUMP_BLOCK_MM {
                        grid.set(pc + dc, pr + dr, false);
                    }
                }
            }
        }
        grid.open_way_out(start, 6);
        let goal_cell = free_goal(&grid, map.cell_of(goal.x, goal.y));
        let job = goal_cell.map(|g| AstarJob::new(&grid, start, g));
        RouteJob { grid, job, goal, cell_mm: map.cell_mm() }
    }

    /// `None` while the work budget ran out; then the way points (empty: no way on the map).
    pub fn step(&mut self, work: &mut Work) -> Option<Vec<Vector2<f64>>> {
        let Some(job) = self.job.as_mut() else { return Some(Vec::new()) };
        let path = job.step(&self.grid, work)?;
        let Some(path) = path else { return Some(Vec::new()) };
        let mut pts: Vec<Vector2<f64>> = path
            .cells
            .iter()
            .skip(1)
            .step_by(WAYPOINT_EVERY_CELLS)
            // Cell centres, as `ExplorationMap::cell_center_mm` places them.
            .map(|&(c, r)| Vector2::new((f64::from(c) + 0.5) * self.cell_mm, (f64::from(r) + 0.5) * self.cell_mm))
            .collect();
        pts.push(self.goal);
        Some(pts)
    }
}

/// What a route did this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RouteStep {
    Drive(WheelSpeeds),
    Arrived,
    /// The map's way keeps running into things (a map bent by drift): let the beams or a search take over.
    GaveUp,
}

/// When the map has no way for the body, the share of its radius a second plan keeps clear: a door
/// that noise dots or a drifted wall line narrowed on the map is often still wide enough on the
/// floor, and driving straight at a goal in another room only meets the wall between.
const TIGHT_RADIUS_SHARE: f64 = 0.6;

/// Bumps, and re-plans, after which a route gives up.
const MAX_BUMPS: u32 = 12;
const MAX_REPLANS: u32 = 40;

enum Leg {
    Planning(RouteJob),
    Follow(Plan),
    Backup { left_ms: f64 },
}

/// Drives to a goal point on the robot's map, re-planning after bumps.
pub struct Route {
    goal: Vector2<f64>,
    speed_mm_s: f64,
    radius_mm: f64,
    leg: Option<Leg>,
    pub replans: u32,
    pub bumps: u32,
    /// Length of the last plan, mm (the way points from where the robot was).
    pub planned_mm: f64,
    /// Closest the robot has come to the goal, and when it last got 100 mm closer.
    best_mm: f64,
    best_ms: Option<f64>,
    /// The map had no way for the whole body: plans keep `TIGHT_RADIUS_SHARE` of it clear.
    pub tight: bool,
    /// Where the robot ran into something (tracked frame): re-plans keep clear of them.
    touched: Vec<Vector2<f64>>,
    /// Only the map's way: a map with none gives up rather than driving straight at the goal.
    map_only: bool,
}

/// An obstacle this close ahead on the range finder (from the bumper) ends the leg: back off, re-plan
/// on the map that now holds it, mm.
const CRITICAL_IR_MM: f64 = 150.0;
/// No 100 mm of progress toward the goal in this long: re-plan from here, ms.
const STALL_MS: f64 = 8000.0;
/// Back off this long after a bump before re-planning, ms (at `BACKUP_MM_S`).
const BACKUP_MS: f64 = 1200.0;
const BACKUP_MM_S: f64 = 120.0;

impl Route {
    pub fn new(goal: Vector2<f64>, speed_mm_s: f64, radius_mm: f64) -> Route {
        Route { goal, speed_mm_s, radius_mm, leg: None, replans: 0, bumps: 0, planned_mm: 0.0, best_mm: f64::INFINITY, best_ms: None, tight: false, touched: Vec::new(), map_only: false }
    }

    /// A route that keeps clear of `touched` (places run into before) and follows only a way the map
    /// has (a search re-planning from where it got to: driving straight is what it already does).
    pub fn avoiding(goal: Vector2<f64>, speed_mm_s: f64, radius_mm: f64, touched: Vec<Vector2<f64>>) -> Route {
        Route { touched, map_only: true, ..Route::new(goal, speed_mm_s, radius_mm) }
    }

    /// Where the robot ran into something on this route (and before it, for `avoiding`).
    pub fn touched(&self) -> &[Vector2<f64>] {
        &self.touched
    }

    pub fn goal(&self) -> Vector2<f64> {
        self.goal
    }

    /// A plan on the robot's map from where the robot is (keeping the tight clearance once the map had
    /// no way for the whole body); without a map, straight at the goal.
    fn plan_leg(&self, ctx: &TaskContext) -> Leg {
        let radius_mm = if self.tight { self.radius_mm * TIGHT_RADIUS_SHARE } else { self.radius_mm };
        match ctx.robot_map {
            Some(m) if m.bounds().is_some() => Leg::Planning(RouteJob::avoiding(m, ctx.pose, self.goal, radius_mm, &self.touched)),
            _ => Leg::Follow(self.follow(Vec::new())),
        }
    }

    fn follow(&self, pts: Vec<Vector2<f64>>) -> Plan {
        let pts = if pts.is_empty() { vec![self.goal] } else { pts };
        let n = pts.len();
        let segs = pts
            .into_iter()
            .enumerate()
            .map(|(i, to)| Segment::Chase { to, speed_mm_s: self.speed_mm_s, radius_mm: if i + 1 == n { 60.0 } else { 150.0 } })
            .collect();
        Plan::new(segs)
    }

    pub fn tick(&mut self, ctx: &TaskContext, work: &mut Work) -> RouteStep {
        let here = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
        if (here - self.goal).norm() <= 80.0 {
            return RouteStep::Arrived;
        }
        let following = matches!(self.leg, Some(Leg::Follow(_)));
        if ctx.bumped() && !matches!(self.leg, Some(Leg::Backup { .. })) {
            self.bumps += 1;
            let side_deg = match (ctx.bump_left, ctx.bump_right) {
                (true, false) => BUMP_SIDE_DEG,
                (false, true) => -BUMP_SIDE_DEG,
                _ => 0.0,
            };
            self.touched.push(here + forward(ctx.pose.heading_deg + side_deg) * self.radius_mm);
            self.leg = Some(Leg::Backup { left_ms: BACKUP_MS });
        } else if let Some(r) = ctx.ir_range_mm.filter(|&r| following && r < CRITICAL_IR_MM) {
            self.touched.push(here + forward(ctx.pose.heading_deg) * (self.radius_mm + r));
            self.leg = Some(Leg::Backup { left_ms: BACKUP_MS / 2.0 });
        }
        let to_goal = (here - self.goal).norm();
        if to_goal < self.best_mm - 100.0 || self.best_ms.is_none() {
            self.best_mm = to_goal;
            self.best_ms = Some(ctx.now_ms);
        } else if following && self.best_ms.is_some_and(|t| ctx.now_ms - t > STALL_MS) {
            self.best_ms = Some(ctx.now_ms);
            self.best_mm = to_goal;
            self.leg = Some(Leg::Backup { left_ms: BACKUP_MS / 2.0 });
        }
        if self.bumps >= MAX_BUMPS || self.replans >= MAX_REPLANS {
            return RouteStep::GaveUp;
        }
        for _ in 0..3 {
            match self.leg.take() {
                None => {
                    self.replans += 1;
                    self.leg = Some(self.plan_leg(ctx));
                }
                Some(Leg::Planning(mut job)) => match job.step(work) {
                    None => {
                        self.leg = Some(Leg::Planning(job));
                        return RouteStep::Drive(WheelSpeeds::default());
                    }
                    Some(pts) if pts.is_empty() && !self.tight => {
                        self.tight = true;
                        self.leg = Some(self.plan_leg(ctx));
                    }
                    Some(pts) if pts.is_empty() && self.map_only => return RouteStep::GaveUp,
                    Some(pts) => {
                        self.planned_mm = path_length_mm(&[&[here][..], &pts[..]].concat());
                        self.leg = Some(Leg::Follow(self.follow(pts)));
                    }
                },
                Some(Leg::Follow(mut plan)) => match plan.tick(&ctx.pose, ctx.settings) {
                    SegmentStep::Drive(w) => {
                        self.leg = Some(Leg::Follow(plan));
                        return RouteStep::Drive(w);
                    }
                    SegmentStep::Done => return RouteStep::Arrived,
                },
                Some(Leg::Backup { left_ms }) => {
                    if left_ms > 0.0 {
                        self.leg = Some(Leg::Backup { left_ms: left_ms - ctx.dt_ms.max(1.0) });
                        return RouteStep::Drive(WheelSpeeds { left_mm_s: -BACKUP_MM_S, right_mm_s: -BACKUP_MM_S });
                    }
                    // `None`: plan again from here.
                }
            }
        }
        RouteStep::Drive(WheelSpeeds::default())
    }
}

/// The length of the way home from `from` to `goal` on `map`, mm, planned within `work`: a job kept
/// by the caller between ticks.
pub struct DistanceEstimate {
    job: RouteJob,
    from: Vector2<f64>,
}

impl DistanceEstimate {
    pub fn new(map: &ExplorationMap, from: Pose, goal: Vector2<f64>, radius_mm: f64) -> Self {
        DistanceEstimate { job: RouteJob::new(map, from, goal, radius_mm), from: Vector2::new(from.x_mm, from.y_mm) }
    }

    /// `None` until done; then the path length (the straight distance × 1.5 when the map has no way).
    pub fn step(&mut self, work: &mut Work, goal: Vector2<f64>) -> Option<f64> {
        let pts = self.job.step(work)?;
        Some(if pts.len() <= 1 { (goal - self.from).norm() * 1.5 } else { path_length_mm(&[&[self.from][..], &pts[..]].concat()) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::maps::exploration::Cell;

    /// A closed 2 m room on the map whose only door is two cells (200 mm) wide: too narrow for the
    /// body's full clearance on cell centres, wide enough for the tight plan.
    fn room_with_a_narrow_door() -> ExplorationMap {
        let mut m = ExplorationMap::new(100.0).unwrap();
        for r in 0..=20 {
            for c in 0..=20 {
                let wall = r == 0 || c == 0 || r == 20 || c == 20;
                let door = c == 20 && (10..=11).contains(&r);
                m.set(c, r, if wall && !door { Cell::Obstacle } else { Cell::Open });
            }
        }
        m
    }

    fn plan_from(map: &ExplorationMap, from: Pose, goal: Vector2<f64>) -> Route {
        let settings = Config::new();
        let mut ctx = TaskContext::new(&settings);
        ctx.pose = from;
        ctx.robot_map = Some(map);
        let mut route = Route::new(goal, 200.0, 165.0);
        for _ in 0..200 {
            let step = route.tick(&ctx, &mut Work::new(20_000));
            ctx.now_ms += 15.0;
            if matches!(step, RouteStep::Drive(w) if w.left_mm_s != 0.0 || w.right_mm_s != 0.0) {
                break;
            }
        }
        route
    }

    /// The length of the way `RouteJob::avoiding` plans, mm (None: no way on the map).
    fn planned(map: &ExplorationMap, from: Pose, goal: Vector2<f64>, touched: &[Vector2<f64>]) -> Option<f64> {
        let mut job = RouteJob::avoiding(map, from, goal, 165.0, touched);
        let pts = job.step(&mut Work::new(1_000_000)).expect("planned within the budget");
        (!pts.is_empty()).then(|| path_length_mm(&[&[Vector2::new(from.x_mm, from.y_mm)][..], &pts[..]].concat()))
    }

    #[test]
    fn a_plan_keeps_clear_of_where_the_robot_ran_into_something() {
        // A closed room split by a wall (x 2000 mm) with two 600 mm gaps the map has open: one straight
        // ahead, one 2 m aside. The robot ran into the near one (the map's gap is not on the floor).
        let mut m = ExplorationMap::new(100.0).unwrap();
        for r in -10..=40 {
            for c in 0..=40 {
                let gap = (8..=13).contains(&r) || (28..=33).contains(&r);
                let edge = r == -10 || r == 40 || c == 0 || c == 40;
                m.set(c, r, if edge || (c == 20 && !gap) { Cell::Obstacle } else { Cell::Open });
            }
        }
        let from = Pose { x_mm: 1000.0, y_mm: 1100.0, heading_deg: 0.0 };
        let goal = Vector2::new(3000.0, 1100.0);
        let straight = planned(&m, from, goal, &[]).expect("a way");
        assert!(straight < 2100.0, "through the near gap: {straight:.0} mm");
        let touched = [Vector2::new(2000.0, 1100.0)];
        let round = planned(&m, from, goal, &touched).expect("a way");
        assert!(round > straight + 2000.0, "through the far gap: {round:.0} mm against {straight:.0} mm");
        // Both gaps run into: the map has no way left, and a search's route gives up on it.
        let both = [Vector2::new(2000.0, 1100.0), Vector2::new(2000.0, 3100.0)];
        assert_eq!(planned(&m, from, goal, &both), None);
    }

    #[test]
    fn a_door_the_map_narrowed_below_the_body_is_planned_through_with_the_tight_clearance() {
        let map = room_with_a_narrow_door();
        let from = Pose { x_mm: 500.0, y_mm: 500.0, heading_deg: 0.0 };
        let goal = Vector2::new(3000.0, 500.0);
        let route = plan_from(&map, from, goal);
        assert!(route.tight, "no way for the whole body, so the second plan is the tight one");
        // Through the door (x 2050, y 1100), not straight through the east wall.
        let straight = (goal - Vector2::new(from.x_mm, from.y_mm)).norm();
        assert!(route.planned_mm > straight + 300.0, "planned {:.0} mm against {straight:.0} mm straight", route.planned_mm);
        // A door as wide as the body needs is planned with the full clearance.
        let mut wide = room_with_a_narrow_door();
        for r in 8..=13 {
            wide.set(20, r, Cell::Open);
        }
        let route = plan_from(&wide, from, goal);
        assert!(!route.tight);
        assert!(route.planned_mm > straight + 300.0, "planned {:.0} mm", route.planned_mm);
    }
}
