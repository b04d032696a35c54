//! The exploration tasks' bump recovery: back off, then turn toward the freer side.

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
