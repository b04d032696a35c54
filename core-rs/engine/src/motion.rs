//! Closed-loop motion primitives the geometric tasks are made of: drive a planned line, turn to a
//! planned (unwrapped) heading, drive a planned arc, chase a point. Each works on the tracked pose
//! every tick, so the robot ends where the *plan* says rather than accumulating each segment's
//! stopping error — a square ends at its start because every side is the planned side, not "1 m from
//! wherever the last turn stopped".

use crate::config::{keys, Config};
use crate::geometry::{forward, heading_difference_deg, heading_of, left_of, normalize_deg, Pose};
use crate::kinematics::WheelSpeeds;
use nalgebra::Vector2;

/// Slowest wheel speed used while closing in (the report found < 50 mm/s inaccurate on the real
/// Create; 20 mm/s is the OI's useful minimum and keeps the final overshoot below a millimetre).
pub const MIN_SPEED_MM_S: f64 = 20.0;
/// Deceleration used for the approach profile v = sqrt(2·a·s).
pub const DECEL_MM_S2: f64 = 400.0;
/// A line is done when less than this remains along it.
pub const LINE_DONE_MM: f64 = 0.5;
/// A turn is done when the heading is within this of the target. The OI angle packet counts whole
/// degrees, so the tracked heading moves in 1° steps: a tolerance under 0.5° could hunt forever.
pub const TURN_DONE_DEG: f64 = 0.6;
/// Heading-hold gain, (deg/s of turn rate) per degree of heading error.
const HEADING_GAIN_PER_S: f64 = 4.0;
/// How far ahead on a line the robot aims, mm (pure pursuit); short enough to converge quickly.
const LOOKAHEAD_MM: f64 = 150.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Segment {
    /// Drive the straight line `from` → `to` at up to `speed_mm_s`, stopping at `to`.
    Line { from: Vector2<f64>, to: Vector2<f64>, speed_mm_s: f64 },
    /// Turn on the spot until the unwrapped heading (degrees turned since the plan's start heading,
    /// so 360 is a full turn) reaches `heading_deg`. `speed_mm_s` is the wheel speed.
    Turn { heading_deg: f64, speed_mm_s: f64 },
    /// Drive around `centre` with radius `radius_mm` until the unwrapped heading reaches
    /// `end_heading_deg` (counter-clockwise when it is above the heading at the segment's start).
    Arc { centre: Vector2<f64>, radius_mm: f64, end_heading_deg: f64, speed_mm_s: f64 },
    /// Steer toward `to` without stopping; done within `radius_mm` or once passed.
    Chase { to: Vector2<f64>, speed_mm_s: f64, radius_mm: f64 },
}

/// Follows the heading across ticks without the ±180° wrap so multi-turn targets work.
#[derive(Debug, Clone, Copy, Default)]
pub struct HeadingUnwrapper {
    last_deg: Option<f64>,
    unwrapped_deg: f64,
}

impl HeadingUnwrapper {
    pub fn update(&mut self, heading_deg: f64) -> f64 {
        match self.last_deg {
            None => self.unwrapped_deg = heading_deg,
            Some(last) => self.unwrapped_deg += normalize_deg(heading_deg - last),
        }
        self.last_deg = Some(heading_deg);
        self.unwrapped_deg
    }
    pub fn value(&self) -> f64 {
        self.unwrapped_deg
    }
}

fn pos(p: &Pose) -> Vector2<f64> {
    Vector2::new(p.x_mm, p.y_mm)
}

/// Wheel speeds for a forward speed and a turn rate (deg/s, counter-clockwise positive).
pub fn wheels_for(v_mm_s: f64, turn_deg_s: f64, wheel_base_mm: f64) -> WheelSpeeds {
    let half = turn_deg_s.to_radians() * wheel_base_mm / 2.0;
    WheelSpeeds { left_mm_s: v_mm_s - half, right_mm_s: v_mm_s + half }
}

/// Scales both wheels down together (keeping the curvature) so neither exceeds `limit_mm_s`.
pub fn limit_keep_ratio(w: WheelSpeeds, limit_mm_s: f64) -> WheelSpeeds {
    let m = w.left_mm_s.abs().max(w.right_mm_s.abs());
    if m > limit_mm_s && m > 0.0 {
        let k = limit_mm_s / m;
        WheelSpeeds { left_mm_s: w.left_mm_s * k, right_mm_s: w.right_mm_s * k }
    } else {
        w
    }
}

fn approach_speed(remaining_mm: f64, cruise_mm_s: f64) -> f64 {
    (2.0 * DECEL_MM_S2 * remaining_mm.max(0.0)).sqrt().clamp(MIN_SPEED_MM_S, cruise_mm_s.max(MIN_SPEED_MM_S))
}

/// The outcome of one tick of a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SegmentStep {
    Drive(WheelSpeeds),
    Done,
}

/// Executes a list of segments in order.
#[derive(Debug, Clone)]
pub struct Plan {
    segments: Vec<Segment>,
    index: usize,
    unwrap: HeadingUnwrapper,
    /// Heading (unwrapped) at the start of the plan; Turn/Arc targets are relative to it.
    start_heading_deg: Option<f64>,
}

impl Plan {
    pub fn new(segments: Vec<Segment>) -> Self {
        Plan { segments, index: 0, unwrap: HeadingUnwrapper::default(), start_heading_deg: None }
    }

    pub fn progress(&self) -> f64 {
        if self.segments.is_empty() {
            1.0
        } else {
            self.index as f64 / self.segments.len() as f64
        }
    }

    pub fn current(&self) -> Option<&Segment> {
        self.segments.get(self.index)
    }

    pub fn is_done(&self) -> bool {
        self.index >= self.segments.len()
    }

    /// One tick: the wheel speeds toward the current segment, advancing through finished ones.
    pub fn tick(&mut self, pose: &Pose, settings: &Config) -> SegmentStep {
        let heading = self.unwrap.update(pose.heading_deg);
        let start = *self.start_heading_deg.get_or_insert(heading);
        let base = 2.0 * settings.f64(keys::ROBOT_WHEEL_OFFSET_MM);
        let limit = settings.f64(keys::ROBOT_MAX_WHEEL_SPEED_MM_S);
        // Several segments may complete on the same tick (e.g. a zero-length line).
        for _ in 0..4 {
            let Some(seg) = self.segments.get(self.index).copied() else {
                return SegmentStep::Done;
            };
            match step_segment(&seg, pose, heading - start, base) {
                SegmentStep::Done => self.index += 1,
                SegmentStep::Drive(w) => return SegmentStep::Drive(limit_keep_ratio(w, limit)),
            }
        }
        SegmentStep::Drive(WheelSpeeds::default())
    }
}

/// One tick of one segment. `turned_deg` is the unwrapped heading relative to the plan's start.
fn step_segment(seg: &Segment, pose: &Pose, turned_deg: f64, wheel_base_mm: f64) -> SegmentStep {
    let p = pos(pose);
    match *seg {
        Segment::Line { from, to, speed_mm_s } => {
            let d = to - from;
            let len = d.norm();
            if len < LINE_DONE_MM {
                return SegmentStep::Done;
            }
            let u = d / len;
            let remaining = (to - p).dot(&u);
            if remaining <= LINE_DONE_MM {
                return SegmentStep::Done;
            }
            let line_heading = heading_of(u);
            // Aim at a point on the line ahead (pure pursuit); in the last stretch hold the line's
            // heading instead, because a look-ahead point closer than the lateral error would swing
            // the heading around.
            let along = (p - from).dot(&u);
            let aim_heading = if remaining > 40.0 {
                let aim = from + u * (along + LOOKAHEAD_MM.min(remaining)).min(len);
                heading_of(aim - p)
            } else {
                line_heading
            };
            let err = heading_difference_deg(pose.heading_deg, aim_heading);
            let v = approach_speed(remaining, speed_mm_s);
            SegmentStep::Drive(wheels_for(v, HEADING_GAIN_PER_S * err, wheel_base_mm))
        }
        Segment::Turn { heading_deg, speed_mm_s } => {
            let err = heading_deg - turned_deg;
            if err.abs() <= TURN_DONE_DEG {
                return SegmentStep::Done;
            }
            let wheel = approach_speed(err.abs().to_radians() * wheel_base_mm / 2.0, speed_mm_s);
            let s = err.signum();
            SegmentStep::Drive(WheelSpeeds { left_mm_s: -s * wheel, right_mm_s: s * wheel })
        }
        Segment::Arc { centre, radius_mm, end_heading_deg, speed_mm_s } => {
            let r_abs = radius_mm.abs().max(1.0);
            let remaining_deg = end_heading_deg - turned_deg;
            let ccw = remaining_deg > 0.0;
            if remaining_deg.abs() <= TURN_DONE_DEG {
                return SegmentStep::Done;
            }
            let remaining_mm = remaining_deg.abs().to_radians() * r_abs;
            let v = approach_speed(remaining_mm, speed_mm_s);
            // Feed-forward turn rate of the circle plus a correction toward the tangent heading that
            // also pulls a radial error back in.
            let sign = if ccw { 1.0 } else { -1.0 };
            let radial = p - centre;
            let dist = radial.norm().max(1.0);
            let tangent = if ccw { Vector2::new(radial.y, -radial.x) } else { Vector2::new(-radial.y, radial.x) } / dist;
            // On screen (y down) counter-clockwise motion about the centre has tangent (ry, −rx).
            let radial_err = dist - r_abs;
            let want = heading_of(tangent) + sign * (radial_err / 200.0).atan().to_degrees();
            let err = heading_difference_deg(pose.heading_deg, want);
            let ff_deg_s = sign * (v / r_abs).to_degrees();
            SegmentStep::Drive(wheels_for(v, ff_deg_s + HEADING_GAIN_PER_S * err, wheel_base_mm))
        }
        Segment::Chase { to, speed_mm_s, radius_mm } => {
            let d = to - p;
            if d.norm() <= radius_mm || d.dot(&forward(pose.heading_deg)) < 0.0 && d.norm() < 2.0 * radius_mm {
                return SegmentStep::Done;
            }
            let err = heading_difference_deg(pose.heading_deg, heading_of(d));
            // Slow down for big heading errors so the robot turns before it runs off.
            let v = speed_mm_s * (1.0 - err.abs() / 90.0).max(0.1);
            SegmentStep::Drive(wheels_for(v, HEADING_GAIN_PER_S * err, wheel_base_mm))
        }
    }
}

/// Unit vector to the robot's left at a heading, re-exported for task geometry.
pub fn left(heading_deg: f64) -> Vector2<f64> {
    left_of(heading_deg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrapper_counts_full_turns() {
        let mut u = HeadingUnwrapper::default();
        let mut h = 170.0;
        u.update(h);
        for _ in 0..72 {
            h = normalize_deg(h + 5.0);
            u.update(h);
        }
        assert!((u.value() - (170.0 + 360.0)).abs() < 1e-9);
    }

    #[test]
    fn wheels_for_turns_counter_clockwise_with_right_faster() {
        let w = wheels_for(100.0, 90.0, 258.0);
        assert!(w.right_mm_s > w.left_mm_s);
        assert!((w.right_mm_s - w.left_mm_s - std::f64::consts::FRAC_PI_2 * 258.0).abs() < 1e-9);
    }

    #[test]
    fn limit_keeps_curvature() {
        let w = limit_keep_ratio(WheelSpeeds { left_mm_s: 250.0, right_mm_s: 1000.0 }, 500.0);
        assert_eq!((w.left_mm_s, w.right_mm_s), (125.0, 500.0));
    }
}
