//! Finding the Home Base's centre line precisely before the last approach.
//!
//! Seen from the base, the robot receives both buoys only inside a narrow wedge around the centre line.
//! Driving across the wedge, the two points where the robot's receiver leaves it lie symmetric about the
//! line, so their midpoint is on it. Two such cuts, one farther out and one nearer, give the line's
//! direction in the robot's own (tracked) frame, however much that frame has drifted: the last approach
//! then drives down the real line and arrives square, and the docked heading can be re-anchored from
//! how far the robot is turned from that line.

use super::beams::Beams;
use crate::geometry::{forward, heading_difference_deg, heading_of, Pose};
use crate::kinematics::WheelSpeeds;
use nalgebra::Vector2;

/// The Create's omnidirectional IR receiver sits on top of the bumper, this far ahead of the centre, mm.
pub const RECEIVER_FORWARD_MM: f64 = 140.0;
/// Speed across the wedge, mm/s: slow, so an edge is placed within a millimetre per 15 ms frame.
const CUT_SPEED_MM_S: f64 = 50.0;
/// Speed of the move between the two cuts, mm/s, and its length, mm.
const ADVANCE_SPEED_MM_S: f64 = 80.0;
pub const ADVANCE_MM: f64 = 350.0;
/// A cut that finds no edge within this much travel is given up, mm; one that has not entered the
/// wedge after `SEEK_MM` turns round.
const MAX_SWEEP_MM: f64 = 900.0;
const SEEK_MM: f64 = 250.0;
/// Turn on the spot until within this of the target heading, degrees.
const TURN_DONE_DEG: f64 = 2.0;
const TURN_WHEEL_MM_S: f64 = 60.0;

/// The receiver's position for a robot at `pose`.
pub fn receiver(pose: Pose) -> Vector2<f64> {
    Vector2::new(pose.x_mm, pose.y_mm) + forward(pose.heading_deg) * RECEIVER_FORWARD_MM
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Stage {
    /// Turn to `target_deg`, then go on to `then`.
    Turn { target_deg: f64, then: Next },
    /// Across the wedge (forward, or backward when `dir` is −1 after forward found nothing) until the
    /// receiver leaves it, having been in it.
    Out { from: Vector2<f64>, was_in: bool, dir: f64 },
    /// Backward across the wedge until the receiver leaves it on the other side.
    Back { from: Vector2<f64>, first_edge: Vector2<f64>, was_in: bool, first_side: i32, dir: f64 },
    /// Toward the base along the believed line.
    Advance { from: Vector2<f64> },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Next {
    Cut,
    Advance,
}

/// What the finder wants this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AxisStep {
    Drive(WheelSpeeds),
    /// The centre line: a point on it and its heading toward the base (tracked frame).
    Found { point: Vector2<f64>, toward_base_deg: f64 },
    /// No clean edges (the beams are not where they should be): home the plain way.
    GiveUp,
}

pub struct AxisFinder {
    /// The believed line's heading toward the base.
    line_deg: f64,
    stage: Stage,
    cuts: Vec<Vector2<f64>>,
    /// When the current stage began (a stage that takes far longer than its drive is stuck: a wheel
    /// against something the bumper, which is at the front, cannot feel).
    stage_ms: Option<f64>,
    last_stage: Option<std::mem::Discriminant<Stage>>,
}

/// Longest any stage may take, ms: the longest sweep at its speed, with room to spare.
const STAGE_LIMIT_MS: f64 = (MAX_SWEEP_MM / CUT_SPEED_MM_S) * 1000.0 * 1.5;

impl AxisFinder {
    /// Starts with the robot somewhere in or near the wedge; `line_deg` the believed heading toward the base.
    pub fn new(line_deg: f64) -> Self {
        AxisFinder { line_deg, stage: Stage::Turn { target_deg: line_deg + 90.0, then: Next::Cut }, cuts: Vec::new(), stage_ms: None, last_stage: None }
    }

    pub fn tick(&mut self, now_ms: f64, pose: Pose, beams: Beams) -> AxisStep {
        let d = std::mem::discriminant(&self.stage);
        if self.last_stage != Some(d) {
            self.last_stage = Some(d);
            self.stage_ms = Some(now_ms);
        }
        if self.stage_ms.is_some_and(|t| now_ms - t > STAGE_LIMIT_MS) {
            return AxisStep::GiveUp;
        }
        let here = Vector2::new(pose.x_mm, pose.y_mm);
        let inside = beams.centred();
        match self.stage {
            Stage::Turn { target_deg, then } => {
                let err = heading_difference_deg(pose.heading_deg, target_deg);
                if err.abs() > TURN_DONE_DEG {
                    let w = TURN_WHEEL_MM_S.min(err.abs() * 4.0 + 15.0) * err.signum();
                    return AxisStep::Drive(WheelSpeeds { left_mm_s: -w, right_mm_s: w });
                }
                self.stage = match then {
                    Next::Cut => Stage::Out { from: here, was_in: inside, dir: 1.0 },
                    Next::Advance => Stage::Advance { from: here },
                };
                AxisStep::Drive(WheelSpeeds::default())
            }
            Stage::Out { from, was_in, dir } => {
                let travelled = (here - from).norm();
                if travelled > MAX_SWEEP_MM {
                    return AxisStep::GiveUp;
                }
                if !was_in && !inside && travelled > SEEK_MM && dir > 0.0 {
                    // The wedge is the other way.
                    self.stage = Stage::Out { from: here, was_in: false, dir: -1.0 };
                    return AxisStep::Drive(WheelSpeeds::default());
                }
                if was_in && !inside {
                    self.stage = Stage::Back { from: here, first_edge: receiver(pose), was_in: false, first_side: beams.side(), dir: -dir };
                    return AxisStep::Drive(WheelSpeeds::default());
                }
                self.stage = Stage::Out { from, was_in: was_in || inside, dir };
                let v = CUT_SPEED_MM_S * dir;
                AxisStep::Drive(WheelSpeeds { left_mm_s: v, right_mm_s: v })
            }
            Stage::Back { from, first_edge, was_in, first_side, dir } => {
                if (here - from).norm() > MAX_SWEEP_MM {
                    return AxisStep::GiveUp;
                }
                if was_in && !inside {
                    if beams.side() == first_side && first_side != 0 {
                        // Left on the side it entered from: a flicker, not the far edge.
                        return AxisStep::GiveUp;
                    }
                    self.cuts.push((first_edge + receiver(pose)) / 2.0);
                    if self.cuts.len() >= 2 {
                        let d = self.cuts[1] - self.cuts[0];
                        if d.norm() < ADVANCE_MM / 2.0 {
                            return AxisStep::GiveUp;
                        }
                        return AxisStep::Found { point: self.cuts[1], toward_base_deg: heading_of(d) };
                    }
                    self.stage = Stage::Turn { target_deg: self.line_deg, then: Next::Advance };
                    return AxisStep::Drive(WheelSpeeds::default());
                }
                self.stage = Stage::Back { from, first_edge, was_in: was_in || inside, first_side, dir };
                let v = CUT_SPEED_MM_S * dir;
                AxisStep::Drive(WheelSpeeds { left_mm_s: v, right_mm_s: v })
            }
            Stage::Advance { from } => {
                if (here - from).norm() >= ADVANCE_MM {
                    self.stage = Stage::Turn { target_deg: self.line_deg + 90.0, then: Next::Cut };
                    return AxisStep::Drive(WheelSpeeds::default());
                }
                AxisStep::Drive(WheelSpeeds { left_mm_s: ADVANCE_SPEED_MM_S, right_mm_s: ADVANCE_SPEED_MM_S })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::normalize_deg;

    /// A base at the origin whose beams point along +x, wedge ±6°: what the receiver gets.
    fn beams_at(rx: Vector2<f64>) -> Beams {
        let phi = normalize_deg(heading_of(rx));
        Beams { red: (-6.0..=60.0).contains(&phi), green: (-60.0..=6.0).contains(&phi), field: false }
    }

    /// Drives the finder with a perfect unicycle; the tracked frame is turned by `frame_deg`.
    fn run(frame_deg: f64, start: Pose) -> (Vector2<f64>, f64) {
        let mut true_pose = start;
        let rot = |v: Vector2<f64>, deg: f64| {
            let (s, c) = deg.to_radians().sin_cos();
            // Headings are counter-clockwise with y down: rotating by +deg is (x, y) → (x c + y s, −x s + y c).
            Vector2::new(v.x * c + v.y * s, -v.x * s + v.y * c)
        };
        let believed_line = 180.0 + frame_deg;
        let mut f = AxisFinder::new(believed_line);
        for i in 0..20_000 {
            let p = rot(Vector2::new(true_pose.x_mm, true_pose.y_mm), frame_deg);
            let tracked = Pose { x_mm: p.x, y_mm: p.y, heading_deg: normalize_deg(true_pose.heading_deg + frame_deg) };
            match f.tick(f64::from(i) * 15.0, tracked, beams_at(receiver(true_pose))) {
                AxisStep::Drive(w) => {
                    let dt = 0.015;
                    let v = (w.left_mm_s + w.right_mm_s) / 2.0;
                    let omega = (w.right_mm_s - w.left_mm_s) / 258.0;
                    let d = forward(true_pose.heading_deg) * v * dt;
                    true_pose.x_mm += d.x;
                    true_pose.y_mm += d.y;
                    true_pose.heading_deg = normalize_deg(true_pose.heading_deg + omega.to_degrees() * dt);
                }
                AxisStep::Found { point, toward_base_deg } => return (point, toward_base_deg),
                AxisStep::GiveUp => panic!("frame {frame_deg}, start {start:?}: gave up at {true_pose:?} in {:?} after cuts {:?}", f.stage, f.cuts),
            }
        }
        panic!("never found the line");
    }

    #[test]
    fn two_cuts_find_the_line_through_a_turned_frame() {
        for (frame_deg, y) in [(0.0, 30.0), (8.0, -60.0), (-12.0, 150.0), (5.0, -150.0)] {
            let (point, dir) = run(frame_deg, Pose { x_mm: 1100.0, y_mm: y, heading_deg: 180.0 });
            // In the tracked frame the true line (the +x axis toward the base, heading 180°) is turned by frame_deg.
            let err = normalize_deg(dir - (180.0 + frame_deg));
            assert!(err.abs() < 1.5, "frame {frame_deg}°: line found at {dir:.2}°, off by {err:.2}°");
            // The point lies on the (turned) line: its distance from it is small.
            let n = forward(180.0 + frame_deg + 90.0);
            assert!(point.dot(&n).abs() < 10.0, "frame {frame_deg}°: point {point:?} is {:.1} mm off", point.dot(&n));
        }
    }
}
