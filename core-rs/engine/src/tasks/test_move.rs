//! Test Move Task (report 5.3.7.2): diagnostic movements for calibration and accuracy observation.
//! Square and Triangle turn left (counter-clockwise) at each corner; Circle drives a constant-curvature
//! arc; Vector Circle chases 36 points on the same circle (a polygon of vectors) so the two can be
//! compared.

use crate::motion::{Plan, Segment, SegmentStep};
use super::{Task, TaskContext, TaskError, TaskStep};
use crate::geometry::{forward, left_of, Pose};
use nalgebra::Vector2;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pattern {
    Square,
    Rotate90,
    Rotate360,
    Triangle,
    Straight,
    Circle,
    VectorCircle,
}

pub const PATTERN_NAMES: &[&str] = &["square", "rotate90", "rotate360", "triangle", "straight", "circle", "vector-circle"];

impl Pattern {
    pub fn parse(name: &str) -> Result<Pattern, TaskError> {
        Ok(match name {
            "square" => Pattern::Square,
            "rotate90" => Pattern::Rotate90,
            "rotate360" => Pattern::Rotate360,
            "triangle" => Pattern::Triangle,
            "straight" => Pattern::Straight,
            "circle" => Pattern::Circle,
            "vector-circle" => Pattern::VectorCircle,
            other => {
                return Err(TaskError::BadParameter {
                    name: "pattern".into(),
                    value: format!("{other:?}"),
                    allowed: PATTERN_NAMES.join(" | "),
                })
            }
        })
    }
    pub fn name(self) -> &'static str {
        match self {
            Pattern::Square => "square",
            Pattern::Rotate90 => "rotate90",
            Pattern::Rotate360 => "rotate360",
            Pattern::Triangle => "triangle",
            Pattern::Straight => "straight",
            Pattern::Circle => "circle",
            Pattern::VectorCircle => "vector-circle",
        }
    }
}

/// Vertices of the vector circle.
const VECTOR_CIRCLE_POINTS: usize = 36;

pub struct TestMoveTask {
    pattern: Pattern,
    size_mm: f64,
    speed_mm_s: f64,
    plan: Option<Plan>,
    start: Option<Pose>,
    last_pose: Pose,
}

impl TestMoveTask {
    /// `size_mm`: side (square, triangle), length (straight) or diameter (circles); unused by rotations.
    pub fn new(pattern: Pattern, size_mm: f64, speed_mm_s: f64) -> Self {
        TestMoveTask { pattern, size_mm, speed_mm_s, plan: None, start: None, last_pose: Pose::default() }
    }

    /// The plan from a start pose, all in absolute floor coordinates.
    fn plan_from(&self, start: &Pose) -> Plan {
        let p0 = Vector2::new(start.x_mm, start.y_mm);
        let v = self.speed_mm_s;
        let polygon = |sides: usize, turn_deg: f64| {
            let mut segs = Vec::new();
            let mut p = p0;
            for i in 0..sides {
                let heading = start.heading_deg + turn_deg * i as f64;
                let q = p + forward(heading) * self.size_mm;
                // Close the polygon exactly on the start point.
                let q = if i + 1 == sides { p0 } else { q };
                segs.push(Segment::Line { from: p, to: q, speed_mm_s: v });
                segs.push(Segment::Turn { heading_deg: turn_deg * (i + 1) as f64, speed_mm_s: v.min(200.0) });
                p = q;
            }
            segs
        };
        let segments = match self.pattern {
            Pattern::Square => polygon(4, 90.0),
            Pattern::Triangle => polygon(3, 120.0),
            Pattern::Rotate90 => vec![Segment::Turn { heading_deg: 90.0, speed_mm_s: v }],
            Pattern::Rotate360 => vec![Segment::Turn { heading_deg: 360.0, speed_mm_s: v }],
            Pattern::Straight => {
                vec![Segment::Line { from: p0, to: p0 + forward(start.heading_deg) * self.size_mm, speed_mm_s: v }]
            }
            Pattern::Circle => {
                let r = self.size_mm / 2.0;
                vec![Segment::Arc { centre: p0 + left_of(start.heading_deg) * r, radius_mm: r, end_heading_deg: 360.0, speed_mm_s: v }]
            }
            Pattern::VectorCircle => {
                let r = self.size_mm / 2.0;
                let centre = p0 + left_of(start.heading_deg) * r;
                let mut segs = Vec::new();
                let mut prev = p0;
                for k in 1..=VECTOR_CIRCLE_POINTS {
                    // Point k of the circle, counter-clockwise from the start.
                    let a = (k as f64 / VECTOR_CIRCLE_POINTS as f64) * 360.0;
                    let radial = (p0 - centre).normalize();
                    let rotated = rotate_screen_ccw(radial, a) * r;
                    let q = if k == VECTOR_CIRCLE_POINTS { p0 } else { centre + rotated };
                    if k == VECTOR_CIRCLE_POINTS {
                        segs.push(Segment::Line { from: prev, to: q, speed_mm_s: v });
                    } else {
                        segs.push(Segment::Chase { to: q, speed_mm_s: v, radius_mm: 15.0 });
                    }
                    prev = q;
                }
                // The last chord leaves the robot 360/36° short of its start heading; turn it back.
                segs.push(Segment::Turn { heading_deg: 360.0, speed_mm_s: v.min(200.0) });
                segs
            }
        };
        Plan::new(segments)
    }
}

/// Rotates a vector counter-clockwise *on screen* (y down) by `deg`.
fn rotate_screen_ccw(v: Vector2<f64>, deg: f64) -> Vector2<f64> {
    let (s, c) = deg.to_radians().sin_cos();
    Vector2::new(c * v.x + s * v.y, -s * v.x + c * v.y)
}

impl Task for TestMoveTask {
    fn name(&self) -> &str {
        "test-move"
    }

    fn tick(&mut self, ctx: &TaskContext) -> Result<TaskStep, TaskError> {
        self.last_pose = ctx.pose;
        if self.plan.is_none() {
            self.start = Some(ctx.pose);
            self.plan = Some(self.plan_from(&ctx.pose));
        }
        let Some(plan) = self.plan.as_mut() else { return Ok(TaskStep::Finished) };
        Ok(match plan.tick(&ctx.pose, ctx.settings) {
            SegmentStep::Drive(w) => TaskStep::Drive(w),
            SegmentStep::Done => TaskStep::Finished,
        })
    }

    fn progress(&self) -> f64 {
        self.plan.as_ref().map_or(0.0, |p| p.progress())
    }

    fn figures(&self) -> serde_json::Value {
        let (dx, dy, dh) = match self.start {
            Some(s) => (
                self.last_pose.x_mm - s.x_mm,
                self.last_pose.y_mm - s.y_mm,
                crate::geometry::normalize_deg(self.last_pose.heading_deg - s.heading_deg),
            ),
            None => (0.0, 0.0, 0.0),
        };
        serde_json::json!({
            "pattern": self.pattern.name(),
            "size_mm": self.size_mm,
            "speed_mm_s": self.speed_mm_s,
            "tracked_offset_from_start_mm": (dx * dx + dy * dy).sqrt(),
            "tracked_heading_change_deg": dh,
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::tasks::sim;
    use super::*;
    use crate::geometry::normalize_deg;

    fn end_error(pattern: Pattern, size: f64, speed: f64, start: Pose) -> (f64, f64, sim::Run) {
        let mut t = TestMoveTask::new(pattern, size, speed);
        let r = sim::run(&mut t, start, 120.0);
        assert!(r.finished, "{pattern:?} did not finish");
        let d = ((r.pose.x_mm - start.x_mm).powi(2) + (r.pose.y_mm - start.y_mm).powi(2)).sqrt();
        (d, normalize_deg(r.pose.heading_deg - start.heading_deg).abs(), r)
    }

    #[test]
    fn closed_patterns_end_at_start_in_ideal_kinematics() {
        let start = Pose { x_mm: 2000.0, y_mm: 2000.0, heading_deg: 30.0 };
        for p in [Pattern::Square, Pattern::Triangle, Pattern::Rotate360, Pattern::Circle, Pattern::VectorCircle] {
            let (d, h, _) = end_error(p, 1000.0, 200.0, start);
            assert!(d < 5.0 && h < 1.0, "{p:?}: {d} mm, {h} deg");
        }
    }

    #[test]
    fn square_visits_its_corners() {
        let start = Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 0.0 };
        let (_, _, r) = end_error(Pattern::Square, 1000.0, 300.0, start);
        // Heading 0 faces +x; left turns go toward −y (up on screen).
        for corner in [(1000.0, 0.0), (1000.0, -1000.0), (0.0, -1000.0)] {
            let best = r.trail.iter().map(|p| ((p.x_mm - corner.0).powi(2) + (p.y_mm - corner.1).powi(2)).sqrt()).fold(f64::MAX, f64::min);
            assert!(best < 5.0, "corner {corner:?} missed by {best}");
        }
        assert!(r.max_wheel_mm_s <= 500.0);
    }

    #[test]
    fn rotate90_and_straight_end_where_planned() {
        let start = Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: 170.0 };
        let (_, _, r) = end_error(Pattern::Rotate90, 0.0, 150.0, start);
        assert!((normalize_deg(r.pose.heading_deg - (-100.0))).abs() < 0.5, "{}", r.pose.heading_deg);
        let (_, _, r) = end_error(Pattern::Straight, 750.0, 250.0, start);
        let f = forward(170.0) * 750.0;
        assert!(((r.pose.x_mm - f.x).powi(2) + (r.pose.y_mm - f.y).powi(2)).sqrt() < 2.0);
    }

    #[test]
    fn unknown_pattern_is_refused_with_the_choices() {
        let e = Pattern::parse("hexagon").unwrap_err().to_string();
        assert!(e.contains("hexagon") && e.contains("vector-circle"), "{e}");
        for n in PATTERN_NAMES {
            assert_eq!(Pattern::parse(n).map(|p| p.name()), Ok(*n));
        }
    }
}
