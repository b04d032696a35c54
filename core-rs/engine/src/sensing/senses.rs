//! Building the robot's map from its senses each tick, and the look-ahead over that map: shared by the
//! exploration tasks and the Core's own robot map.

use crate::geometry::{forward, Pose};
use crate::light_bumper;
use crate::wall_sensor;
use crate::maps::exploration::{Cell, ExplorationError, ExplorationMap};
use super::TaskContext;

/// The GP2D12 is reliable to 800 mm (report 3.4.5); free space is only claimed up to here, where a
/// miss is still trustworthy.
pub const IR_FREE_MAX_MM: f64 = 700.0;

/// The robot's map, fed from the tracked pose, the IR range, the bumpers and the wall sensor — nothing else.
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
        let p = ctx.sensing_pose();
        self.map.mark_footprint(p, self.radius_mm)?;
        if let Some(gaps) = ctx.light_bumper_mm {
            // The light bumper: six short rays from the bumper edge, each claiming free space only up
            // to its own reach (its forward reading in `ir_range_mm` is the same evidence again).
            for (a, gap) in light_bumper::SENSOR_ANGLES_DEG.iter().zip(gaps) {
                let ray = Pose { heading_deg: p.heading_deg + a, ..p };
                let hit = gap.filter(|r| r.is_finite() && *r >= 0.0 && *r <= light_bumper::REACH_MM);
                self.map.mark_ir_ray(ray, self.radius_mm, hit, light_bumper::REACH_MM)?;
            }
        } else {
            // The range is measured from the robot's front (the bumper), so the sensor sits one radius ahead.
            let range = ctx.ir_range_mm.filter(|r| r.is_finite() && *r >= 0.0);
            match range {
                Some(r) if r <= IR_FREE_MAX_MM => self.map.mark_ir_ray(p, self.radius_mm, Some(r), IR_FREE_MAX_MM)?,
                _ => self.map.mark_ir_ray(p, self.radius_mm, None, IR_FREE_MAX_MM)?,
            }
        }
        if ctx.bumped() {
            self.map.mark_bump(p, self.radius_mm, ctx.bump_left, ctx.bump_right)?;
        }
        if ctx.wall {
            // The wall sensor: a wall within its few centimetres on the right. Wherever the sensor
            // looks while the bit is on, the point is within a cell of that wall; a cell the body has
            // driven over stays Open.
            let q = wall_sensor::seen_point(p, self.radius_mm);
            self.map.mark_hit(q.x, q.y)?;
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
        // A NaN sweep would never reach its end: look straight ahead only.
        let half = if half.is_nan() { 0.0 } else { half };
        let a_step = 3.0;
        // The fan's directions (and each one's |sin| for the lateral reach) are the same at every
        // distance: computed once per call, not once per distance step.
        let mut fan: Vec<(nalgebra::Vector2<f64>, f64)> = Vec::new();
        let mut a = -half;
        loop {
            fan.push((forward(pose.heading_deg + a), a.to_radians().sin().abs()));
            if a >= half {
                break;
            }
            a = (a + a_step).min(half);
        }
        let mut d = 0.0;
        while d <= range_mm {
            let reach = self.radius_mm + d;
            for &(dir, sin_abs) in &fan {
                let lateral = reach * sin_abs;
                if lateral <= self.radius_mm + margin_mm
                    && self.map.get_at_mm(pose.x_mm + dir.x * reach, pose.y_mm + dir.y * reach) == Cell::Obstacle
                {
                    return Some(d);
                }
            }
            d += step;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::geometry::forward;

    #[test]
    fn the_wall_sensor_marks_the_wall_on_the_right_and_never_floor_the_body_drove_over() {
        let cfg = Config::new();
        let mut ctx = TaskContext::new(&cfg);
        ctx.pose = Pose { x_mm: 2000.0, y_mm: 2000.0, heading_deg: 0.0 };
        let seen = wall_sensor::seen_point(ctx.pose, 165.0);
        let mut s = Senses::new(50.0, 165.0).unwrap();
        s.update(&ctx).unwrap();
        assert_ne!(s.map.get_at_mm(seen.x, seen.y), Cell::Obstacle, "the sensor off says nothing");
        ctx.wall = true;
        s.update(&ctx).unwrap();
        assert_eq!(s.map.get_at_mm(seen.x, seen.y), Cell::Obstacle, "the sensor on: a wall to the right ({seen:?})");
        // Where the body has been, the floor is known free: the sensor does not paint a wall there.
        let mut s = Senses::new(50.0, 165.0).unwrap();
        ctx.wall = false;
        ctx.pose = Pose { x_mm: seen.x, y_mm: seen.y, heading_deg: 0.0 };
        s.update(&ctx).unwrap();
        ctx.pose = Pose { x_mm: 2000.0, y_mm: 2000.0, heading_deg: 0.0 };
        ctx.wall = true;
        s.update(&ctx).unwrap();
        assert_eq!(s.map.get_at_mm(seen.x, seen.y), Cell::Open);
    }

    /// The light bumper marks its six short rays; unlike the range finder it claims no free space
    /// beyond its 150 mm reach, and what it sees is an obstacle in the sensor's own direction.
    #[test]
    fn the_light_bumper_marks_six_short_rays_and_nothing_beyond_its_reach() {
        let cfg = Config::new();
        let mut ctx = TaskContext::new(&cfg);
        ctx.pose = Pose { x_mm: 2000.0, y_mm: 2000.0, heading_deg: 0.0 };
        // Centre-left (+12°) sees something 60 mm out; the rest see nothing within reach.
        ctx.light_bumper_mm = Some([None, None, Some(60.0), None, None, None]);
        let mut s = Senses::new(20.0, 165.0).unwrap();
        s.update(&ctx).unwrap();
        let at = |angle: f64, from_bumper: f64| {
            let d = forward(angle) * (165.0 + from_bumper);
            s.map.get_at_mm(2000.0 + d.x, 2000.0 + d.y)
        };
        assert_eq!(at(light_bumper::SENSOR_ANGLES_DEG[2], 61.0), Cell::Obstacle);
        assert_eq!(at(light_bumper::SENSOR_ANGLES_DEG[2], 25.0), Cell::SeenFree);
        assert_eq!(at(light_bumper::SENSOR_ANGLES_DEG[5], 120.0), Cell::SeenFree, "right sensor: free to its reach");
        assert_eq!(at(0.0, 400.0), Cell::Unknown, "no free space claimed 400 mm ahead");
        // The same picture with the range finder instead claims free space far ahead.
        let mut ctx2 = TaskContext::new(&cfg);
        ctx2.pose = ctx.pose;
        let mut s2 = Senses::new(20.0, 165.0).unwrap();
        s2.update(&ctx2).unwrap();
        let d = forward(0.0) * (165.0 + 400.0);
        assert_eq!(s2.map.get_at_mm(2000.0 + d.x, 2000.0 + d.y), Cell::SeenFree);
    }
}
