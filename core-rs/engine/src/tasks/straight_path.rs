//! Straight Path Move Task (report 5.3.7.3): turn toward a target point, then drive straight to it.
//! Several in a row make the report's "chunky" path. The line is fixed from where the robot stands
//! when the task starts, and held on the tracked pose while driving.

use crate::motion::{Plan, Segment, SegmentStep};
use super::{Task, TaskContext, TaskError, TaskStep};
use crate::config::keys;
use crate::geometry::{heading_difference_deg, heading_of, Pose};
use nalgebra::Vector2;

pub struct StraightPathMoveTask {
    target: Vector2<f64>,
    speed_mm_s: Option<f64>,
    plan: Option<Plan>,
    last_pose: Pose,
    start_distance_mm: f64,
}

impl StraightPathMoveTask {
    /// `speed_mm_s: None` uses the `straight_path.speed_mm_s` setting.
    pub fn new(x_mm: f64, y_mm: f64, speed_mm_s: Option<f64>) -> Self {
        StraightPathMoveTask {
            target: Vector2::new(x_mm, y_mm),
            speed_mm_s,
            plan: None,
            last_pose: Pose::default(),
            start_distance_mm: 0.0,
        }
    }

    fn distance_left_mm(&self) -> f64 {
        (self.target - Vector2::new(self.last_pose.x_mm, self.last_pose.y_mm)).norm()
    }
}

impl Task for StraightPathMoveTask {
    fn name(&self) -> &str {
        "straight-path"
    }

    fn tick(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError> {
        self.last_pose = ctx.pose;
        let s = ctx.settings;
        if self.plan.is_none() {
            let here = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
            self.start_distance_mm = (self.target - here).norm();
            if self.start_distance_mm <= s.f64(keys::STRAIGHT_PATH_ACCURACY_MM) {
                return Ok(TaskStep::Finished);
            }
            let turn = heading_difference_deg(ctx.pose.heading_deg, heading_of(self.target - here));
            let speed = self.speed_mm_s.unwrap_or_else(|| s.f64(keys::STRAIGHT_PATH_SPEED_MM_S));
            self.plan = Some(Plan::new(vec![
                Segment::Turn { heading_deg: turn, speed_mm_s: s.f64(keys::STRAIGHT_PATH_TURN_SPEED_MM_S) },
                Segment::Line { from: here, to: self.target, speed_mm_s: speed },
            ]));
        }
        let Some(plan) = self.plan.as_mut() else { return Ok(TaskStep::Finished) };
        Ok(match plan.tick(&ctx.pose, s) {
            SegmentStep::Drive(w) => TaskStep::Drive(w),
            SegmentStep::Done => TaskStep::Finished,
        })
    }

    fn progress(&self) -> f64 {
        if self.start_distance_mm <= 0.0 {
            return if self.plan.is_some() { 1.0 } else { 0.0 };
        }
        (1.0 - self.distance_left_mm() / self.start_distance_mm).clamp(0.0, 1.0)
    }

    fn figures(&self) -> serde_json::Value {
        serde_json::json!({
            "target_x_mm": self.target.x,
            "target_y_mm": self.target.y,
            "tracked_distance_to_target_mm": self.distance_left_mm(),
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::tasks::sim;
    use super::*;

    #[test]
    fn reaches_targets_in_every_direction() {
        let start = Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 0.0 };
        for (x, y) in [(1000.0, 0.0), (-800.0, 300.0), (0.0, -1500.0), (350.0, 900.0), (-10.0, -10.0)] {
            let mut t = StraightPathMoveTask::new(x, y, None);
            let r = sim::run(&mut t, start, 60.0);
            assert!(r.finished);
            let d = ((r.pose.x_mm - x).powi(2) + (r.pose.y_mm - y).powi(2)).sqrt();
            assert!(d < 6.0, "target ({x},{y}) missed by {d} mm");
        }
    }

    #[test]
    fn chunky_path_of_three_moves() {
        let mut pose = Pose { x_mm: 100.0, y_mm: 100.0, heading_deg: 45.0 };
        for (x, y) in [(1100.0, 100.0), (1100.0, 1100.0), (100.0, 100.0)] {
            let mut t = StraightPathMoveTask::new(x, y, Some(300.0));
            let r = sim::run(&mut t, pose, 60.0);
            pose = r.pose;
            assert!(((pose.x_mm - x).powi(2) + (pose.y_mm - y).powi(2)).sqrt() < 6.0);
        }
    }
}
