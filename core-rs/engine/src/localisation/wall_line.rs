//! Wall lines from the IR range finder: each hit is a point on some surface placed through the
//! tracked pose; a run of consecutive hits that lies on one straight line is a wall segment seen under
//! one pose error (the run lasts a few seconds, too short for the error to change much).

use std::collections::VecDeque;

use nalgebra::{Matrix2, SymmetricEigen, Vector2};

use crate::geometry::{forward, Pose};

/// Hits beyond this range (from the bumper) are too coarse to fit lines with (table 7-2 flattens).
const MAX_RANGE_MM: f64 = 550.0;
/// Consecutive hits farther apart than this are not on the same wall.
const MAX_GAP_MM: f64 = 120.0;
/// A run ends when the robot drove this far without a hit.
const MAX_TRAVEL_GAP_MM: f64 = 250.0;
/// Hits kept in one run; a longer run is fitted and a new one begun.
const MAX_RUN_HITS: usize = 200;
/// A hit this close to the previous one (the robot standing still, or driving straight at the wall)
/// adds nothing along the wall.
const MIN_STEP_MM: f64 = 5.0;
const MIN_HITS: usize = 10;
const MIN_SPAN_MM: f64 = 250.0;
/// RMS distance of the hits from their line; a rougher run is not one flat wall.
const MAX_RMS_MM: f64 = 10.0;

/// A straight wall segment.
#[derive(Debug, Clone, PartialEq)]
pub struct WallLine {
    /// Direction of the line, deg, in the heading convention of `geometry::forward` (mod 180°).
    pub angle_deg: f64,
    pub rms_mm: f64,
    pub span_mm: f64,
    pub points: Vec<Vector2<f64>>,
    /// Where the robot was when the run ended (the side of the wall it saw it from).
    pub robot: Vector2<f64>,
    /// The distance driven when the run's last hit was taken, mm (the run may end later, once the
    /// robot drove on without a hit).
    pub last_hit_travel_mm: f64,
}

#[derive(Debug, Clone)]
struct Hit {
    p: Vector2<f64>,
    travel_mm: f64,
}

/// Gathers runs of IR hits and hands out the ones that are straight walls.
#[derive(Debug, Clone)]
pub struct WallLineFinder {
    radius_mm: f64,
    run: VecDeque<Hit>,
    travel_mm: f64,
}

impl WallLineFinder {
    /// `radius_mm`: the body radius; the IR range is measured from the bumper.
    pub fn new(radius_mm: f64) -> Self {
        WallLineFinder { radius_mm, run: VecDeque::new(), travel_mm: 0.0 }
    }

    pub fn radius_mm(&self) -> f64 {
        self.radius_mm
    }

    /// Distance driven so far, mm.
    pub fn travel_mm(&self) -> f64 {
        self.travel_mm
    }

    /// Forgets the run in progress (the pose jumped).
    pub fn clear(&mut self) {
        self.run.clear();
    }

    /// One sensor frame: the tracked pose after its odometry, the distance driven in it, the IR range
    /// from the bumper. Returns a wall line when a run just ended as one.
    pub fn observe(&mut self, pose: Pose, moved_mm: f64, ir_range_mm: Option<f64>) -> Option<WallLine> {
        let robot = Vector2::new(pose.x_mm, pose.y_mm);
        let hit = ir_range_mm.filter(|r| r.is_finite() && *r >= 0.0 && *r <= MAX_RANGE_MM).map(|r| robot + forward(pose.heading_deg) * (self.radius_mm + r));
        self.observe_point(pose, moved_mm, hit)
    }

    /// One sensor frame with the surface point a sensor saw, if it saw one.
    pub fn observe_point(&mut self, pose: Pose, moved_mm: f64, point: Option<Vector2<f64>>) -> Option<WallLine> {
        if moved_mm.is_finite() {
            self.travel_mm += moved_mm.abs();
        }
        let robot = Vector2::new(pose.x_mm, pose.y_mm);
        let hit = point.map(|p| Hit { p, travel_mm: self.travel_mm }).filter(|h| h.p.iter().all(|v| v.is_finite()));
        let Some(hit) = hit else {
            let stale = self.run.back().is_some_and(|last| self.travel_mm - last.travel_mm > MAX_TRAVEL_GAP_MM);
            return if stale { self.close(robot) } else { None };
        };
        let mut line = None;
        if let Some(last) = self.run.back() {
            if (hit.p - last.p).norm() > MAX_GAP_MM || hit.travel_mm - last.travel_mm > MAX_TRAVEL_GAP_MM {
                line = self.close(robot);
            }
        }
        if self.run.back().is_some_and(|last| (hit.p - last.p).norm() < MIN_STEP_MM) {
            return line;
        }
        self.run.push_back(hit);
        if self.run.len() >= MAX_RUN_HITS {
            line = line.or_else(|| self.close(robot));
        }
        line
    }

    fn close(&mut self, robot: Vector2<f64>) -> Option<WallLine> {
        let last_hit_travel_mm = self.run.back().map_or(self.travel_mm, |h| h.travel_mm);
        let points: Vec<Vector2<f64>> = self.run.drain(..).map(|h| h.p).collect();
        fit_wall(&points, robot).map(|w| WallLine { last_hit_travel_mm, ..w })
    }
}

/// The principal line of a point set: through the mean, along the direction of largest spread.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrincipalLine {
    pub mean: Vector2<f64>,
    /// Unit direction along the line and its normal.
    pub dir: Vector2<f64>,
    pub normal: Vector2<f64>,
    /// RMS distance of the points from the line, and their spread along it (standard deviations), mm.
    pub rms_mm: f64,
    pub sd_along_mm: f64,
}

/// The points' principal line (a 2×2 eigen-decomposition of their scatter); `None` without points.
pub fn principal_line(points: &[Vector2<f64>]) -> Option<PrincipalLine> {
    if points.is_empty() {
        return None;
    }
    let n = points.len() as f64;
    let mean = points.iter().fold(Vector2::zeros(), |a, p| a + p) / n;
    let cov = points.iter().fold(Matrix2::zeros(), |a, p| {
        let d = p - mean;
        a + d * d.transpose()
    }) / n;
    let eig = SymmetricEigen::new(cov);
    let (major, minor) = if eig.eigenvalues[0] >= eig.eigenvalues[1] { (0, 1) } else { (1, 0) };
    Some(PrincipalLine {
        mean,
        dir: eig.eigenvectors.column(major).into_owned(),
        normal: eig.eigenvectors.column(minor).into_owned(),
        rms_mm: eig.eigenvalues[minor].max(0.0).sqrt(),
        sd_along_mm: eig.eigenvalues[major].max(0.0).sqrt(),
    })
}

/// The straight wall the points lie on, or `None` when they are too few, too short or not on one line.
pub fn fit_wall(points: &[Vector2<f64>], robot: Vector2<f64>) -> Option<WallLine> {
    if points.len() < MIN_HITS || !robot.iter().all(|v| v.is_finite()) {
        return None;
    }
    let PrincipalLine { mean, dir, rms_mm, .. } = principal_line(points)?;
    let along = points.iter().map(|p| (p - mean).dot(&dir));
    let (lo, hi) = along.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), a| (lo.min(a), hi.max(a)));
    let span_mm = hi - lo;
    if !(span_mm >= MIN_SPAN_MM && rms_mm <= MAX_RMS_MM) {
        return None;
    }
    // forward(θ) = (cos θ, −sin θ): the angle of a direction (x, y) is atan2(−y, x).
    let angle_deg = (-dir.y).atan2(dir.x).to_degrees();
    Some(WallLine { angle_deg, rms_mm, span_mm, points: points.to_vec(), robot, last_hit_travel_mm: 0.0 })
}

/// `v` turned by `angle_deg` in the heading convention: forward(θ)·r ↦ forward(θ + angle)·r.
pub fn turn(v: Vector2<f64>, angle_deg: f64) -> Vector2<f64> {
    let (s, c) = angle_deg.to_radians().sin_cos();
    Vector2::new(v.x * c + v.y * s, -v.x * s + v.y * c)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// `n` points along the line through `origin` at `angle_deg`, `step_mm` apart, alternately
    /// ±`jitter_mm` off it.
    pub(crate) fn line(origin: Vector2<f64>, angle_deg: f64, n: usize, step_mm: f64, jitter_mm: f64) -> Vec<Vector2<f64>> {
        let d = forward(angle_deg);
        let normal = Vector2::new(-d.y, d.x);
        (0..n).map(|i| origin + d * (i as f64 * step_mm) + normal * (jitter_mm * if i % 2 == 0 { 1.0 } else { -1.0 })).collect()
    }

    fn same_line_deg(a: f64, b: f64) -> f64 {
        ((a - b).rem_euclid(180.0)).min((b - a).rem_euclid(180.0))
    }

    #[test]
    fn a_straight_run_of_hits_gives_its_angle_and_a_short_run_or_a_pillar_gives_none() {
        let w = fit_wall(&line(Vector2::new(100.0, 200.0), 30.0, 20, 40.0, 5.0), Vector2::zeros()).unwrap();
        assert!(same_line_deg(w.angle_deg, 30.0) < 0.5 && (w.rms_mm - 5.0).abs() < 0.5 && (w.span_mm - 760.0).abs() < 1.0, "{w:?}");
        assert!(fit_wall(&line(Vector2::zeros(), 0.0, 20, 10.0, 1.0), Vector2::zeros()).is_none(), "190 mm is too short");
        // A pillar of 200 mm radius swept over 90°.
        let pillar: Vec<Vector2<f64>> = (0..30).map(|i| forward(i as f64 * 3.0) * 200.0).collect();
        assert!(fit_wall(&pillar, Vector2::zeros()).is_none(), "a round obstacle is not a wall");
    }

    #[test]
    fn turn_agrees_with_forward() {
        for (h, a) in [(0.0, 90.0), (30.0, -45.0), (170.0, 20.0)] {
            let v = turn(forward(h) * 3.0, a);
            assert!((v - forward(h + a) * 3.0).norm() < 1e-9);
        }
    }

    #[test]
    fn a_robot_turning_in_front_of_a_wall_yields_one_line_when_the_run_ends() {
        let mut f = WallLineFinder::new(165.0);
        let mut lines = Vec::new();
        // The robot stands at the origin; the wall is the line x = 500 (running along y).
        for k in -20..=20 {
            let heading = k as f64 * 2.0;
            let r = 500.0 / heading.to_radians().cos() - 165.0;
            lines.extend(f.observe(Pose { x_mm: 0.0, y_mm: 0.0, heading_deg: heading }, 1.0, Some(r)));
        }
        assert!(lines.is_empty(), "the run is still open");
        for _ in 0..300 {
            lines.extend(f.observe(Pose::default(), 1.0, None));
        }
        assert_eq!(lines.len(), 1);
        assert!(same_line_deg(lines[0].angle_deg, 90.0) < 0.1, "{:?}", lines[0].angle_deg);
        // It ended 250 mm of driving after its last hit, which came after 41 mm.
        assert!((lines[0].last_hit_travel_mm - 41.0).abs() < 1e-9 && f.travel_mm() > 290.0, "{} {}", lines[0].last_hit_travel_mm, f.travel_mm());
    }

    #[test]
    fn garbage_readings_never_panic_or_make_lines() {
        let mut f = WallLineFinder::new(165.0);
        for v in [f64::NAN, f64::INFINITY, -1.0, 1e300] {
            assert!(f.observe(Pose { x_mm: v, y_mm: 0.0, heading_deg: v }, v, Some(v)).is_none());
            assert!(f.observe(Pose::default(), 1.0, Some(v)).is_none());
        }
    }
}
