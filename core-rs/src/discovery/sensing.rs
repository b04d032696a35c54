//! What both exploration tasks share: building the robot's map from its senses each tick, the look-ahead
//! over that map, and the bump recovery (back off, turn away).

use crate::config::{keys, Config};
use crate::geometry::{forward, Pose};
use crate::kinematics::WheelSpeeds;
use crate::maps::exploration::{Cell, ExplorationError, ExplorationMap};
use crate::tasks::motion::{Plan, Segment, SegmentStep};
use crate::tasks::TaskContext;

/// The GP2D12 is reliable to 800 mm (report 3.4.5); free space is only claimed up to here, where a
/// miss is still trustworthy.
pub const IR_FREE_MAX_MM: f64 = 700.0;

/// The robot's map, fed from the tracked pose, the IR range and the bumpers — nothing else.
#[derive(Debug, Clone)]
pub struct Senses {
    pub map: ExplorationMap,
    pub radius_mm: f64,
}

impl Senses {
    pub fn new(cell_mm: f64, radius_mm: f64) -> Result<Self, ExplorationError> {
        Ok(Self { map: ExplorationMap::new(cell_mm)?, radius_mm })
    }

    pub fn update(&mut self, ctx: &TaskContext) -> Result<(), ExplorationError> {
        let p = ctx.pose;
        self.map.mark_footprint(p, self.radius_mm)?;
        // The range is measured from the robot's front (the bumper), so the sensor sits one radius ahead.
        let range = ctx.ir_range_mm.filter(|r| r.is_finite() && *r >= 0.0);
        match range {
            Some(r) if r <= IR_FREE_MAX_MM => self.map.mark_ir_ray(p, self.radius_mm, Some(r), IR_FREE_MAX_MM)?,
            _ => self.map.mark_ir_ray(p, self.radius_mm, None, IR_FREE_MAX_MM)?,
        }
        if ctx.bumped() {
            self.map.mark_bump(p, self.radius_mm, ctx.bump_left, ctx.bump_right)?;
        }
        Ok(())
    }

    /// The nearest Obstacle cell in the robot's map inside the corridor the body sweeps when it drives
    /// straight on: within ±`sweep_deg`/2 of the heading, up to `range_mm` beyond the bumper, and (unlike
    /// the report's plain cone) no farther to the side than the body's half-width plus `margin_mm` — a wall
    /// alongside the path is not in the way. Distance returned from the bumper, mm.
    pub fn obstacle_ahead(&self, pose: Pose, sweep_deg: f64, range_mm: f64, margin_mm: f64) -> Option<f64> {
        let step = (self.map.cell_mm() / 2.0).max(5.0);
        let half = (sweep_deg / 2.0).clamp(0.0, 90.0);
        let a_step = 3.0;
        let mut best: Option<f64> = None;
        let mut d = 0.0;
        while d <= range_mm {
            let reach = self.radius_mm + d;
            let mut a = -half;
            loop {
                let dir = forward(pose.heading_deg + a);
                let lateral = reach * a.to_radians().sin().abs();
                if lateral <= self.radius_mm + margin_mm
                    && self.map.get_at_mm(pose.x_mm + dir.x * reach, pose.y_mm + dir.y * reach) == Cell::Obstacle
                {
                    best = Some(d);
                    break;
                }
                if a >= half {
                    break;
                }
                a = (a + a_step).min(half);
            }
            if best.is_some() {
                return best;
            }
            d += step;
        }
        None
    }
}

/// Back off from a bump, then turn away from the side that was hit.
#[derive(Debug, Clone)]
pub struct Recovery {
    backup_left_ms: f64,
    turn: Plan,
}

const BACKUP_MS: f64 = 500.0;
const BACKUP_MM_S: f64 = 150.0;

impl Recovery {
    /// `turn_deg` positive = counter-clockwise.
    pub fn new(turn_deg: f64, settings: &Config) -> Self {
        let speed = settings.f64(keys::NAV_TARGET_SPEED_MM_S).clamp(50.0, 200.0);
        Self { backup_left_ms: BACKUP_MS, turn: Plan::new(vec![Segment::Turn { heading_deg: turn_deg, speed_mm_s: speed }]) }
    }

    /// After a bump: left bumper → turn clockwise (right), right bumper → counter-clockwise, both → `both_deg`.
    pub fn after_bump(left: bool, right: bool, angle_deg: f64, both_deg: f64, settings: &Config) -> Self {
        let turn = match (left, right) {
            (true, false) => -angle_deg,
            (false, true) => angle_deg,
            _ => both_deg,
        };
        Self::new(turn, settings)
    }

    pub fn without_backup(turn_deg: f64, settings: &Config) -> Self {
        let mut r = Self::new(turn_deg, settings);
        r.backup_left_ms = 0.0;
        r
    }

    /// None when done.
    pub fn tick(&mut self, ctx: &TaskContext) -> Option<WheelSpeeds> {
        if self.backup_left_ms > 0.0 {
            self.backup_left_ms -= ctx.dt_ms.max(1.0);
            return Some(WheelSpeeds { left_mm_s: -BACKUP_MM_S, right_mm_s: -BACKUP_MM_S });
        }
        match self.turn.tick(&ctx.pose, ctx.settings) {
            SegmentStep::Drive(w) => Some(w),
            SegmentStep::Done => None,
        }
    }
}

/// Which way to turn to face more free space: compares Obstacle counts in the two half-discs beside the robot.
pub fn freer_side_deg(map: &ExplorationMap, pose: Pose, radius_mm: f64, angle_deg: f64) -> f64 {
    let count = |sign: f64| {
        (1..=6)
            .flat_map(|k| [30.0, 60.0, 90.0, 120.0].map(move |a| (k, a)))
            .filter(|&(k, a)| {
                let d = forward(pose.heading_deg + sign * a);
                let r = radius_mm + k as f64 * 100.0;
                map.get_at_mm(pose.x_mm + d.x * r, pose.y_mm + d.y * r) == Cell::Obstacle
            })
            .count()
    };
    if count(1.0) <= count(-1.0) { angle_deg } else { -angle_deg }
}

#[cfg(test)]
pub(crate) mod world {
    //! A minimal world for testing exploration tasks: the ground-truth map, exact kinematics, the IR as
    //! a ray cast from the bumper, and bumps when the next step would overlap a wall (the robot then
    //! stays put). The task only ever sees the TaskContext.
    use super::*;
    use crate::kinematics::exact_step;
    use crate::maps::physical::PhysicalMap;
    use crate::tasks::{Task, TaskStep};

    pub struct Outcome {
        pub finished: bool,
        pub sim_s: f64,
        pub trail: Vec<Pose>,
        pub overlaps: u32,
        pub bumps: u32,
    }

    pub fn run(task: &mut dyn Task, world: &PhysicalMap, start: Pose, max_s: f64, cfg: &Config) -> Outcome {
        let dt = 15.0;
        let radius = 165.0;
        let mut pose = start;
        let mut bump = (false, false);
        let mut out = Outcome { finished: false, sim_s: 0.0, trail: vec![start], overlaps: 0, bumps: 0 };
        let mut t = 0.0;
        while t < max_s * 1000.0 {
            let mut ctx = TaskContext::new(cfg);
            ctx.now_ms = t;
            ctx.dt_ms = dt;
            // Odometry = truth here: the tasks' logic is under test, not the tracker.
            ctx.pose = Pose { x_mm: pose.x_mm - start.x_mm, y_mm: pose.y_mm - start.y_mm, heading_deg: pose.heading_deg };
            let front = forward(pose.heading_deg) * radius;
            ctx.ir_range_mm = world.ray_cast(pose.x_mm + front.x, pose.y_mm + front.y, pose.heading_deg, 800.0);
            ctx.bump_left = bump.0;
            ctx.bump_right = bump.1;
            let cmd = match task.tick(&ctx) {
                Ok(TaskStep::Drive(w)) => w,
                Ok(TaskStep::Finished) => {
                    out.finished = true;
                    break;
                }
                Err(e) => panic!("task error {e}"),
            };
            let next = exact_step(pose, cmd, dt, 258.0);
            if world.disc_collides(next.x_mm, next.y_mm, radius) {
                // Which half of the bumper: contact direction relative to the heading.
                let pts = world.contact_points(next.x_mm, next.y_mm, radius + 2.0);
                let (mut l, mut r) = (false, false);
                for p in pts {
                    let rel = crate::geometry::heading_difference_deg(pose.heading_deg, crate::geometry::heading_of(p - nalgebra::Vector2::new(pose.x_mm, pose.y_mm)));
                    if rel.abs() <= 100.0 {
                        if rel > 10.0 { l = true } else if rel < -10.0 { r = true } else { l = true; r = true }
                    }
                }
                if !(l || r) { l = true; r = true; }
                if !bump.0 && !bump.1 { out.bumps += 1; }
                bump = (l, r);
                // Turning in place is still allowed (the Create can rotate against a wall).
                let turned = Pose { heading_deg: next.heading_deg, ..pose };
                if !world.disc_collides(turned.x_mm, turned.y_mm, radius) { pose = turned; }
            } else {
                bump = (false, false);
                pose = next;
            }
            if world.disc_collides(pose.x_mm, pose.y_mm, radius - 1.0) { out.overlaps += 1; }
            out.trail.push(pose);
            t += dt;
        }
        out.sim_s = t / 1000.0;
        out
    }
}
