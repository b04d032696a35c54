//! Seeking the base when the robot's map cannot lead there: a bounce biased toward where the base
//! should be. Drift bends the map, so a planned way home can run into walls that are not where the map
//! has them; the base itself is still near where the robot believes it (drift is metres, the buoys
//! reach 2.5 m). So: aim at the believed spot and drive; on a bump (or an obstacle right ahead on the
//! range finder) back off, turn away by an angle that changes from one bounce to the next, drive a
//! stretch, and aim again. The caller stops it as soon as a beam is received.

use crate::config::keys;
use crate::geometry::{heading_difference_deg, heading_of};
use crate::kinematics::WheelSpeeds;
use crate::motion::wheels_for;
use crate::sensing::TaskContext;
use nalgebra::Vector2;

const SPEED_MM_S: f64 = 200.0;
const TURN_WHEEL_MM_S: f64 = 100.0;
/// Longest straight toward the goal before turning away to try another line, mm.
const AIM_LEG_MM: f64 = 3000.0;
/// The stretch driven after turning away from an obstacle, mm.
const AWAY_LEG_MM: f64 = 900.0;
const BACK_MS: f64 = 700.0;
const BACK_MM_S: f64 = 150.0;
/// An obstacle this close ahead on the range finder counts as a bump, mm.
const AHEAD_MM: f64 = 120.0;
/// Turn-away angles, tried in turn (alternating sides), degrees.
const TURNS_DEG: [f64; 4] = [70.0, -110.0, 130.0, -80.0];

#[derive(Debug, Clone, Copy)]
enum Leg {
    Aim { from: Vector2<f64> },
    Back { left_ms: f64 },
    Turn { target_deg: f64 },
    Away { from: Vector2<f64> },
}

pub struct Seek {
    goal: Vector2<f64>,
    leg: Option<Leg>,
    bounces: usize,
}

impl Seek {
    pub fn new(goal: Vector2<f64>) -> Self {
        Seek { goal, leg: None, bounces: 0 }
    }

    /// A seek that starts with the bounce off an obstacle just bumped (back off, turn away, a stretch).
    pub fn after_bump(goal: Vector2<f64>) -> Self {
        Seek { goal, leg: Some(Leg::Back { left_ms: BACK_MS }), bounces: 0 }
    }

    /// Done bouncing off the last obstacle: aiming at the goal again after at least one bounce.
    pub fn bounced(&self) -> bool {
        self.bounces > 0 && matches!(self.leg, Some(Leg::Aim { .. }))
    }

    pub fn tick(&mut self, ctx: &TaskContext) -> WheelSpeeds {
        let pos = Vector2::new(ctx.pose.x_mm, ctx.pose.y_mm);
        let wheel_base = 2.0 * ctx.settings.f64(keys::ROBOT_WHEEL_OFFSET_MM);
        let blocked = ctx.bumped() || ctx.ir_range_mm.is_some_and(|r| r < AHEAD_MM);
        let leg = self.leg.get_or_insert(Leg::Aim { from: pos });
        if blocked && matches!(leg, Leg::Aim { .. } | Leg::Away { .. }) {
            *leg = Leg::Back { left_ms: BACK_MS };
        }
        match *leg {
            Leg::Back { left_ms } => {
                if left_ms > 0.0 {
                    *leg = Leg::Back { left_ms: left_ms - ctx.dt_ms.max(1.0) };
                    return WheelSpeeds { left_mm_s: -BACK_MM_S, right_mm_s: -BACK_MM_S };
                }
                let turn = TURNS_DEG[self.bounces % TURNS_DEG.len()];
                self.bounces += 1;
                *leg = Leg::Turn { target_deg: ctx.pose.heading_deg + turn };
                WheelSpeeds::default()
            }
            Leg::Turn { target_deg } => {
                let err = heading_difference_deg(ctx.pose.heading_deg, target_deg);
                if err.abs() <= 3.0 {
                    *leg = Leg::Away { from: pos };
                    return WheelSpeeds::default();
                }
                let w = TURN_WHEEL_MM_S * err.signum();
                WheelSpeeds { left_mm_s: -w, right_mm_s: w }
            }
            Leg::Away { from } => {
                if (pos - from).norm() >= AWAY_LEG_MM {
                    *leg = Leg::Aim { from: pos };
                    return WheelSpeeds::default();
                }
                WheelSpeeds { left_mm_s: SPEED_MM_S, right_mm_s: SPEED_MM_S }
            }
            Leg::Aim { from } => {
                let to = self.goal - pos;
                if to.norm() < 300.0 || (pos - from).norm() >= AIM_LEG_MM {
                    // At the believed spot (or a long way along one line) without a beam: try another line.
                    *leg = Leg::Back { left_ms: 0.0 };
                    return WheelSpeeds::default();
                }
                let err = heading_difference_deg(ctx.pose.heading_deg, heading_of(to));
                if err.abs() > 40.0 {
                    let w = TURN_WHEEL_MM_S * err.signum();
                    return WheelSpeeds { left_mm_s: -w, right_mm_s: w };
                }
                wheels_for(SPEED_MM_S, (err * 2.0).clamp(-45.0, 45.0), wheel_base)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::geometry::Pose;

    #[test]
    fn it_aims_at_the_goal_and_backs_off_a_bump_then_turns_away() {
        let cfg = Config::new();
        let mut ctx = TaskContext::new(&cfg);
        ctx.dt_ms = 15.0;
        ctx.pose = Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 0.0 };
        let mut s = Seek::new(Vector2::new(2000.0, 0.0));
        let w = s.tick(&ctx);
        assert!(w.left_mm_s > 0.0 && (w.left_mm_s - w.right_mm_s).abs() < 1e-9, "straight at the goal ahead: {w:?}");
        ctx.bump_left = true;
        let w = s.tick(&ctx);
        assert!(w.left_mm_s < 0.0 && w.right_mm_s < 0.0, "a bump backs off: {w:?}");
        ctx.bump_left = false;
        for _ in 0..60 {
            s.tick(&ctx);
        }
        let w = s.tick(&ctx);
        assert!(w.left_mm_s < 0.0 && w.right_mm_s > 0.0, "then turns away (counter-clockwise first): {w:?}");
    }
}
