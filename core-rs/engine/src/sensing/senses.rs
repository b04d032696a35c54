//! Building the robot's map from its senses each tick, and the look-ahead over that map: shared by the
//! exploration tasks and the Core's own robot map.

use crate::geometry::{forward, Pose};
use crate::light_bumper;
use crate::maps::exploration::{Cell, ExplorationError, ExplorationMap};
use super::TaskContext;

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
