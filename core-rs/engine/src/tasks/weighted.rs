//! Weighted steering task (report 4.5.2): drives through navigation points with the system of
//! weights instead of splines, reacting only to the current state. The weight contributions of the
//! latest tick are in `figures()["weights"]` for the UI. The chain is the report's six weights plus
//! an approach weight (see `weights::Approach`) that stops it orbiting a point.

use super::weights::{task_system, Contribution, WeightInputs};
use super::{Task, TaskContext, TaskError, TaskStep};
use crate::config::keys;
use crate::geometry::{forward, heading_difference_deg, heading_of, Pose};
use crate::kinematics::WheelSpeeds;
use nalgebra::Vector2;

pub struct WeightedTask {
    points: Vec<Vector2<f64>>,
    next: usize,
    last: Vec<Contribution>,
    last_pose: Pose,
}

impl WeightedTask {
    pub fn new(points_mm: Vec<Vector2<f64>>) -> Result<Self, TaskError> {
        if points_mm.is_empty() {
            return Err(TaskError::BadParameter {
                name: "nav".into(),
                value: "no points".into(),
                allowed: "at least one navigation point".into(),
            });
        }
        Ok(WeightedTask { points: points_mm, next: 0, last: Vec::new(), last_pose: Pose::default() })
    }
}

impl Task for WeightedTask {
    fn name(&self) -> &str {
        "weighted"
    }

    fn tick(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError> {
        self.last_pose = ctx.pose;
        let s = ctx.settings;
        let here = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
        let arrival = s.f64(keys::WEIGHTED_ARRIVAL_RADIUS_MM);
        // A point counts as reached inside the radius, or (not for the last) once it is behind and close,
        // so the robot does not circle a point it just missed by a little.
        while let Some(p) = self.points.get(self.next) {
            let d = *p - here;
            let is_last = self.next + 1 == self.points.len();
            let behind = d.dot(&forward(ctx.pose.heading_deg)) < 0.0 && d.norm() < 3.0 * arrival;
            if d.norm() <= arrival || (!is_last && behind) {
                self.next += 1;
            } else {
                break;
            }
        }
        let Some(target) = self.points.get(self.next) else { return Ok(TaskStep::Finished) };
        let alpha = heading_difference_deg(ctx.pose.heading_deg, heading_of(*target - here));
        let s_max = s.f64(keys::WEIGHTED_SENSOR_MAX_MM);
        let dist = (*target - here).norm();
        // Slow down on the final approach so the last point is not overshot (v_max is an input of
        // the last weight, so this is a change of input, not of the system).
        let is_last = self.next + 1 == self.points.len();
        let v_max = s.f64(keys::WEIGHTED_MAX_SPEED_MM_S);
        let v_max = if is_last { v_max.min((dist * 2.0).max(40.0)) } else { v_max };
        let inputs = WeightInputs {
            alpha_deg: alpha,
            s_collision_mm: ctx.ir_range_mm.unwrap_or(s_max).min(s_max),
            s_max_mm: s_max,
            joystick: ctx.joystick,
            emergency_stop: ctx.emergency_stop,
            v_max_mm_s: v_max,
        };
        // Closeness for the approach weight: 0 beyond four arrival radii, 1 at the point.
        let closeness = (1.0 - dist / (4.0 * arrival).max(1.0)).clamp(0.0, 1.0);
        let (out, contributions) = task_system(&inputs, closeness);
        self.last = contributions;
        let w = WheelSpeeds { left_mm_s: out.v_left, right_mm_s: out.v_right };
        Ok(TaskStep::Drive(crate::motion::limit_keep_ratio(w, s.f64(keys::ROBOT_MAX_WHEEL_SPEED_MM_S))))
    }

    fn progress(&self) -> f64 {
        self.next as f64 / self.points.len() as f64
    }

    fn figures(&self) -> serde_json::Value {
        serde_json::json!({
            "next_point": self.next,
            "points": self.points.len(),
            "weights": self.last,
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::tasks::sim;
    use super::*;

    #[test]
    fn reaches_every_point_in_ideal_kinematics() {
        let pts = vec![Vector2::new(1500.0, 0.0), Vector2::new(1500.0, 1500.0), Vector2::new(0.0, 800.0)];
        let mut t = WeightedTask::new(pts.clone()).unwrap();
        let r = sim::run(&mut t, Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 90.0 }, 120.0);
        assert!(r.finished);
        for p in &pts {
            let best = r.trail.iter().map(|q| (Vector2::new(q.x_mm, q.y_mm) - p).norm()).fold(f64::MAX, f64::min);
            assert!(best < 3.0 * 60.0, "{p:?} missed by {best}");
        }
        let last = pts[2];
        assert!((Vector2::new(r.pose.x_mm, r.pose.y_mm) - last).norm() < 70.0);
        let f = t.figures();
        assert_eq!(f["weights"].as_array().map(|a| a.len()), Some(7));
    }

    #[test]
    fn needs_a_point() {
        assert!(WeightedTask::new(vec![]).is_err());
    }
}
