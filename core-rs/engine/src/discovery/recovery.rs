//! The exploration tasks' bump recovery: back off, then turn toward the freer side — and on, while the
//! bumper stays pressed.
//!
//! The controller lets no forward motion out while the bumper is pressed under a task that handles
//! contacts. A body pinched between two obstacles (a wall on one side, a table's corner behind the
//! other) cannot back off either; a fixed turn then leaves it pressed, the next plan's forward motion is
//! held back, the next recovery turns back, and the robot stands there for the rest of the run. Turning
//! on until every contact lies behind the bumper lets it drive out.

use crate::config::{keys, Config};
use crate::geometry::{forward, Pose};
use crate::kinematics::WheelSpeeds;
use crate::maps::exploration::{Cell, ExplorationMap};
use crate::motion::{Plan, Segment, SegmentStep};
use crate::sensing::TaskContext;

/// Back off from a bump, then turn away from the side that was hit.
#[derive(Debug, Clone)]
pub struct Recovery {
    backup_left_ms: f64,
    turn: Plan,
    /// The turn planned, degrees (positive counter-clockwise); turning on while pressed goes the same way.
    turn_deg: f64,
    /// Turned on beyond the first turn because the bumper was still pressed, degrees.
    extra_deg: f64,
}

const BACKUP_MS: f64 = 500.0;
const BACKUP_MM_S: f64 = 150.0;
/// While the bumper is still pressed after the turn: on by this much at a time, a whole turn at most.
const PRESSED_STEP_DEG: f64 = 30.0;
const PRESSED_MAX_DEG: f64 = 360.0;

impl Recovery {
    /// `turn_deg` positive = counter-clockwise.
    pub fn new(turn_deg: f64, settings: &Config) -> Self {
        Self { backup_left_ms: BACKUP_MS, turn: Self::turn_plan(turn_deg, settings), turn_deg, extra_deg: 0.0 }
    }

    fn turn_plan(turn_deg: f64, settings: &Config) -> Plan {
        let speed = settings.f64(keys::NAV_TARGET_SPEED_MM_S).clamp(50.0, 200.0);
        Plan::new(vec![Segment::Turn { heading_deg: turn_deg, speed_mm_s: speed }])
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

    /// None when done: the turn made and the bumper released (or a whole turn more made pressed).
    pub fn tick(&mut self, ctx: &TaskContext) -> Option<WheelSpeeds> {
        if self.backup_left_ms > 0.0 {
            self.backup_left_ms -= ctx.dt_ms.max(1.0);
            return Some(WheelSpeeds { left_mm_s: -BACKUP_MM_S, right_mm_s: -BACKUP_MM_S });
        }
        loop {
            match self.turn.tick(&ctx.pose, ctx.settings) {
                SegmentStep::Drive(w) => return Some(w),
                SegmentStep::Done if ctx.bumped() && self.extra_deg < PRESSED_MAX_DEG => {
                    self.extra_deg += PRESSED_STEP_DEG;
                    let sign = if self.turn_deg < 0.0 { -1.0 } else { 1.0 };
                    self.turn = Self::turn_plan(sign * PRESSED_STEP_DEG, ctx.settings);
                }
                SegmentStep::Done => return None,
            }
        }
    }

    /// The turn planned after the back-off, degrees (positive counter-clockwise).
    pub fn turn_deg(&self) -> f64 {
        self.turn_deg
    }

    /// Degrees turned on beyond the planned turn because the bumper stayed pressed.
    pub fn extra_deg(&self) -> f64 {
        self.extra_deg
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
mod tests {
    use super::*;
    use crate::kinematics::exact_step;

    /// Runs a recovery from `heading_deg` on a robot that cannot move from its spot (pinched) and
    /// whose bumper is pressed while `pressed(heading)`; returns the heading it ends at and the ticks.
    fn run(turn_deg: f64, heading_deg: f64, pressed: impl Fn(f64) -> bool) -> (f64, usize) {
        let cfg = Config::new();
        let mut r = Recovery::new(turn_deg, &cfg);
        let mut pose = Pose { x_mm: 0.0, y_mm: 0.0, heading_deg };
        for tick in 0..10_000 {
            let mut ctx = TaskContext::new(&cfg);
            ctx.now_ms = tick as f64 * 15.0;
            ctx.dt_ms = 15.0;
            ctx.pose = pose;
            ctx.bump_left = pressed(pose.heading_deg);
            let Some(w) = r.tick(&ctx) else { return (pose.heading_deg, tick) };
            // Pinched: turning in place happens, driving (backing) does not.
            let spin = WheelSpeeds { left_mm_s: (w.left_mm_s - w.right_mm_s) / 2.0, right_mm_s: (w.right_mm_s - w.left_mm_s) / 2.0 };
            let moved = exact_step(pose, spin, 15.0, 258.0);
            pose = Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: moved.heading_deg };
        }
        panic!("the recovery never ended");
    }

    #[test]
    fn a_pinched_robot_turns_on_until_its_bumper_is_released() {
        // A wall at 180° and a table's corner at 50°: the bumper (the front ±90°) is free of both only
        // for headings between −90° and −40°. From −100°, a 45° turn to the left ends at −55°: free.
        let pressed = |h: f64| {
            let off = |a: f64| crate::geometry::normalize_deg(a - h).abs();
            off(180.0) <= 90.0 || off(50.0) <= 90.0
        };
        let (h, _) = run(45.0, -100.0, pressed);
        assert!(!pressed(h), "ends released at {h}°");
        // A 45° turn to the right from −80° ends at −125°, pressed: it turns on to the right, round
        // past the wall and the table, until it faces the gap again.
        let (h, _) = run(-45.0, -80.0, pressed);
        assert!(!pressed(h) && (-90.0..=-40.0).contains(&h), "ends released at {h}°");
    }

    #[test]
    fn a_robot_pressed_all_round_gives_up_after_one_more_whole_turn() {
        let (_, ticks) = run(45.0, 0.0, |_| true);
        let (_, plain) = run(45.0, 0.0, |_| false);
        assert!(ticks > plain * 4, "it turned on ({ticks} ticks against {plain})");
        let cfg = Config::new();
        let mut r = Recovery::new(45.0, &cfg);
        let mut pose = Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 0.0 };
        let mut ctx = TaskContext::new(&cfg);
        ctx.bump_left = true;
        for _ in 0..ticks + 5 {
            ctx.pose = pose;
            ctx.dt_ms = 15.0;
            let Some(w) = r.tick(&ctx) else { break };
            pose.heading_deg = exact_step(pose, w, 15.0, 258.0).heading_deg;
        }
        assert!((r.extra_deg() - PRESSED_MAX_DEG).abs() < 1e-9, "{}", r.extra_deg());
    }
}
