//! A run's points as way points for the wheel splines: a straight stretch keeps only its ends (the
//! spline through many collinear points is the same line, with more nodes to build), a turn keeps its
//! corner so the spline passes the anchor that sweeps it.

use nalgebra::Vector2;

/// How far a dropped point may lie off the line between the points kept around it, mm.
pub const COLLINEAR_MM: f64 = 20.0;
/// Points closer than this to the one before are dropped, mm.
pub const MIN_SPACING_MM: f64 = 5.0;
/// Longest straight stretch between two kept points, mm: a long lane still gets a way point now and
/// then, so a re-plan from the middle of it starts from a nearby point.
pub const MAX_STRETCH_MM: f64 = 3000.0;

/// The points in order with the middle of every straight stretch dropped.
pub fn run_waypoints_mm(points: &[(f64, f64)]) -> Vec<Vector2<f64>> {
    // Two cells can share a stand (pressed into the same corner): the spline needs distinct points.
    let mut pts: Vec<Vector2<f64>> = Vec::with_capacity(points.len());
    for p in points.iter().map(|p| Vector2::new(p.0, p.1)) {
        if pts.last().is_none_or(|l: &Vector2<f64>| (p - l).norm() > MIN_SPACING_MM) {
            pts.push(p);
        }
    }
    let mut out: Vec<Vector2<f64>> = Vec::new();
    let mut i = 0;
    while i < pts.len() {
        out.push(pts[i]);
        // The farthest j whose stretch from i has every point between within COLLINEAR_MM of it.
        let mut j = i + 1;
        while j + 1 < pts.len() && (pts[j + 1] - pts[i]).norm() <= MAX_STRETCH_MM && (i + 1..=j).all(|m| off_line(pts[m], pts[i], pts[j + 1]) <= COLLINEAR_MM) {
            j += 1;
        }
        i = j;
    }
    out
}

/// Distance of `p` from the segment a–b, mm.
fn off_line(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    if len2 <= f64::EPSILON {
        return (p - a).norm();
    }
    let t = ((p - a).dot(&ab) / len2).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lane_keeps_its_ends_and_its_corners() {
        // Along x for five cells, one lane over, back for two.
        let pts = [(0.0, 0.0), (300.0, 0.0), (600.0, 0.0), (900.0, 0.0), (1200.0, 0.0), (1200.0, 300.0), (900.0, 300.0), (600.0, 300.0)];
        let w = run_waypoints_mm(&pts);
        let got: Vec<(f64, f64)> = w.iter().map(|p| (p.x, p.y)).collect();
        assert_eq!(got, vec![(0.0, 0.0), (1200.0, 0.0), (1200.0, 300.0), (600.0, 300.0)]);
    }

    #[test]
    fn a_long_lane_keeps_a_point_every_few_metres_and_nothing_is_lost_at_the_ends() {
        let pts: Vec<(f64, f64)> = (0..=40).map(|i| (f64::from(i) * 300.0, 0.0)).collect();
        let w = run_waypoints_mm(&pts);
        assert_eq!(w.first().map(|p| p.x), Some(0.0));
        assert_eq!(w.last().map(|p| p.x), Some(12_000.0));
        assert!(w.windows(2).all(|p| (p[1] - p[0]).norm() <= MAX_STRETCH_MM), "{w:?}");
        assert!(w.len() <= 6, "{}", w.len());
        assert_eq!(run_waypoints_mm(&[]), Vec::<Vector2<f64>>::new());
        assert_eq!(run_waypoints_mm(&[(5.0, 5.0)]).len(), 1);
        // A point repeated (two cells sharing a corner stand) is kept once.
        assert_eq!(run_waypoints_mm(&[(0.0, 0.0), (300.0, 0.0), (300.0, 0.0), (300.0, 300.0)]).len(), 3);
    }
}
