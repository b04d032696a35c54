//! Finding the Home Base's centre line precisely before the last approach.
//!
//! Seen from the base, the robot receives both buoys only inside a narrow wedge around the centre line.
//! Driving across the wedge, the two points where the robot's receiver leaves it lie symmetric about the
//! line, so their midpoint is on it. Two such cuts, one farther out and one nearer, give the line's
//! direction in the robot's own (tracked) frame, however much that frame has drifted: the last approach
//! then drives down the real line and arrives square, and the docked heading can be re-anchored from
//! how far the robot is turned from that line. After each cut the robot, still square to the line,
//! drives its centre onto it and turns along it, so the next stretch starts on the line and the last
//! approach needs no steering (converging on the line at an angle over the last few hundred
//! millimetres arrives turned, beyond the contacts' play).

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
/// wedge after `SEEK_MM` turns round (`SIDE_SEEK_MM` when a buoy said which way the wedge is: a
/// receiver beside the wedge may be its own swing, `RECEIVER_FORWARD_MM`, plus the robot's offset
/// from the line away from it).
const MAX_SWEEP_MM: f64 = 900.0;
const SEEK_MM: f64 = 250.0;
const SIDE_SEEK_MM: f64 = 600.0;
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
    /// `seek_mm`: how far it goes without entering the wedge before turning round.
    Out { from: Vector2<f64>, was_in: bool, dir: f64, reversed: bool, seek_mm: f64 },
    /// Backward across the wedge until the receiver leaves it on the other side.
    Back { from: Vector2<f64>, first_edge: Vector2<f64>, was_in: bool, first_side: i32, dir: f64 },
    /// Toward the base along the believed line.
    Advance { from: Vector2<f64> },
    /// Along the present heading (square to the line) until the centre is on the line through
    /// `point` heading `line_deg`; then turn along it and go on to `then`.
    Centre { point: Vector2<f64>, line_deg: f64, then: Next },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Next {
    Cut,
    Advance,
    /// The line is measured and the robot on it, facing the base.
    Done,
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
    /// Where the robot last was when it had moved or turned noticeably, and when: a robot that is told
    /// to drive and does not move is stuck (backing into something the front bumper cannot feel).
    last_moved: Option<(Pose, f64)>,
    /// The measured line once both cuts are in: a point on it and its heading toward the base.
    found: Option<(Vector2<f64>, f64)>,
}

/// A robot that neither moves `STUCK_MM` nor turns `STUCK_DEG` in `STUCK_MS` while the finder drives it
/// is stuck: give up rather than push on for the whole stage limit.
const STUCK_MM: f64 = 15.0;
const STUCK_DEG: f64 = 3.0;
const STUCK_MS: f64 = 2500.0;
/// Centred on the line when within this of it, mm.
const CENTRED_MM: f64 = 3.0;

/// Longest any stage may take, ms: the longest sweep at its speed, with room to spare.
const STAGE_LIMIT_MS: f64 = (MAX_SWEEP_MM / CUT_SPEED_MM_S) * 1000.0 * 1.5;

impl AxisFinder {
    /// Starts with the robot somewhere in or near the wedge; `line_deg` the believed heading toward the base.
    pub fn new(line_deg: f64) -> Self {
        AxisFinder {
            line_deg,
            stage: Stage::Turn { target_deg: line_deg + 90.0, then: Next::Cut },
            cuts: Vec::new(),
            stage_ms: None,
            last_stage: None,
            last_moved: None,
            found: None,
        }
    }

    /// Whether `pose` has stayed put (position and heading) for `STUCK_MS`.
    fn stuck(&mut self, now_ms: f64, pose: Pose) -> bool {
        let (p, t) = *self.last_moved.get_or_insert((pose, now_ms));
        let moved = (pose.x_mm - p.x_mm).hypot(pose.y_mm - p.y_mm) > STUCK_MM || heading_difference_deg(p.heading_deg, pose.heading_deg).abs() > STUCK_DEG;
        if moved {
            self.last_moved = Some((pose, now_ms));
            return false;
        }
        now_ms - t > STUCK_MS
    }

    pub fn tick(&mut self, now_ms: f64, pose: Pose, beams: Beams) -> AxisStep {
        let d = std::mem::discriminant(&self.stage);
        if self.last_stage != Some(d) {
            self.last_stage = Some(d);
            self.stage_ms = Some(now_ms);
        }
        if self.stage_ms.is_some_and(|t| now_ms - t > STAGE_LIMIT_MS) || self.stuck(now_ms, pose) {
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
                    // Turning square to the line swings the receiver (ahead of the centre) sideways:
                    // out of the wedge, it is back over where it was by backing up, so cut backward
                    // first rather than seek the wedge the far way round.
                    // One buoy alone says which side of the wedge the receiver is on: square to the
                    // line (turned left of it), forward is toward the base's right, where a red-only
                    // (its left) receiver finds the wedge. Guessing backward there, a robot beside the
                    // line turned round just short of the wedge and swept the far way until it gave up.
                    Next::Cut => {
                        let (dir, seek_mm) = match (inside, beams.side()) {
                            (true, _) => (1.0, SEEK_MM),
                            (false, 0) => (-1.0, SEEK_MM),
                            (false, side) => (f64::from(side), SIDE_SEEK_MM),
                        };
                        Stage::Out { from: here, was_in: inside, dir, reversed: false, seek_mm }
                    }
                    Next::Advance => Stage::Advance { from: here },
                    Next::Done => {
                        let (point, toward_base_deg) = self.found.unwrap_or((here, self.line_deg));
                        return AxisStep::Found { point, toward_base_deg };
                    }
                };
                AxisStep::Drive(WheelSpeeds::default())
            }
            Stage::Centre { point, line_deg, then } => {
                // Signed travel along the heading that puts the centre on the line.
                let n = crate::geometry::left_of(line_deg);
                let across = forward(pose.heading_deg).dot(&n);
                let off = (here - point).dot(&n);
                if across.abs() < 0.5 || off.abs() <= CENTRED_MM {
                    self.stage = Stage::Turn { target_deg: line_deg, then };
                    return AxisStep::Drive(WheelSpeeds::default());
                }
                let travel = -off / across;
                let v = CUT_SPEED_MM_S.min(travel.abs() * 2.0 + 10.0) * travel.signum();
                AxisStep::Drive(WheelSpeeds { left_mm_s: v, right_mm_s: v })
            }
            Stage::Out { from, was_in, dir, reversed, seek_mm } => {
                let travelled = (here - from).norm();
                if travelled > MAX_SWEEP_MM {
                    return AxisStep::GiveUp;
                }
                if !was_in && !inside && travelled > seek_mm && !reversed {
                    // The wedge is the other way.
                    self.stage = Stage::Out { from: here, was_in: false, dir: -dir, reversed: true, seek_mm };
                    return AxisStep::Drive(WheelSpeeds::default());
                }
                if was_in && !inside {
                    self.stage = Stage::Back { from: here, first_edge: receiver(pose), was_in: false, first_side: beams.side(), dir: -dir };
                    return AxisStep::Drive(WheelSpeeds::default());
                }
                self.stage = Stage::Out { from, was_in: was_in || inside, dir, reversed, seek_mm };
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
                    let mid = (first_edge + receiver(pose)) / 2.0;
                    self.cuts.push(mid);
                    if self.cuts.len() >= 2 {
                        let d = self.cuts[1] - self.cuts[0];
                        if d.norm() < ADVANCE_MM / 2.0 {
                            return AxisStep::GiveUp;
                        }
                        self.found = Some((mid, heading_of(d)));
                        self.stage = Stage::Centre { point: mid, line_deg: heading_of(d), then: Next::Done };
                        return AxisStep::Drive(WheelSpeeds::default());
                    }
                    self.stage = Stage::Centre { point: mid, line_deg: self.line_deg, then: Next::Advance };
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
    fn run(frame_deg: f64, start: Pose) -> (Vector2<f64>, f64, Pose) {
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
                AxisStep::Found { point, toward_base_deg } => return (point, toward_base_deg, true_pose),
                AxisStep::GiveUp => panic!("frame {frame_deg}, start {start:?}: gave up at {true_pose:?} in {:?} after cuts {:?}", f.stage, f.cuts),
            }
        }
        panic!("never found the line");
    }

    #[test]
    fn a_robot_that_does_not_move_gives_up_within_seconds() {
        // Backing into something the front bumper cannot feel: the wheels are told to turn, the pose
        // stays. The finder gives up long before its stage limit.
        let mut f = AxisFinder::new(180.0);
        let stuck = Pose { x_mm: 1000.0, y_mm: 0.0, heading_deg: 270.0 };
        let centred = Beams { red: true, green: true, field: false };
        for i in 0..2000 {
            let t = f64::from(i) * 15.0;
            if f.tick(t, stuck, centred) == AxisStep::GiveUp {
                assert!(t <= STUCK_MS + 100.0, "gave up only after {t} ms");
                return;
            }
        }
        panic!("never gave up");
    }

    #[test]
    fn two_cuts_find_the_line_through_a_turned_frame() {
        for (frame_deg, y) in [(0.0, 30.0), (8.0, -60.0), (-12.0, 150.0), (5.0, -150.0)] {
            let (point, dir, robot) = run(frame_deg, Pose { x_mm: 1100.0, y_mm: y, heading_deg: 180.0 });
            // Done, the robot stands on the true line (y = 0) facing the base (180°), ready to drive straight on.
            assert!(robot.y_mm.abs() < 8.0, "frame {frame_deg}°: robot {:.1} mm off the line", robot.y_mm);
            assert!(normalize_deg(robot.heading_deg - 180.0).abs() < 2.5, "frame {frame_deg}°: robot turned {:.2}° from the line", normalize_deg(robot.heading_deg - 180.0));
            // In the tracked frame the true line (the +x axis toward the base, heading 180°) is turned by frame_deg.
            let err = normalize_deg(dir - (180.0 + frame_deg));
            assert!(err.abs() < 1.5, "frame {frame_deg}°: line found at {dir:.2}°, off by {err:.2}°");
            // The point lies on the (turned) line: its distance from it is small.
            let n = forward(180.0 + frame_deg + 90.0);
            assert!(point.dot(&n).abs() < 10.0, "frame {frame_deg}°: point {point:?} is {:.1} mm off", point.dot(&n));
        }
    }

    #[test]
    fn a_cut_begun_beside_the_wedge_goes_the_way_the_buoy_says() {
        // Beside the wedge after backing out of the force field (the Dock task measures from there
        // too): turning square to the line swings the receiver farther out on one side. The cut must
        // head for the wedge the buoy points to, not turn round short of it and sweep away from it.
        for (frame_deg, y) in [(0.0, 230.0), (0.0, -230.0), (6.0, 260.0), (-9.0, -260.0)] {
            let (_, dir, robot) = run(frame_deg, Pose { x_mm: 900.0, y_mm: y, heading_deg: 180.0 });
            assert!(robot.y_mm.abs() < 8.0, "frame {frame_deg}°, start {y}: robot {:.1} mm off the line", robot.y_mm);
            let err = normalize_deg(dir - (180.0 + frame_deg));
            assert!(err.abs() < 1.5, "frame {frame_deg}°, start {y}: line found at {dir:.2}°, off by {err:.2}°");
        }
    }
}
