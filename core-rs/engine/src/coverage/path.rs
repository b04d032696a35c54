//! A run's points as way points for the wheel splines: a straight stretch keeps its ends, the points
//! next to them, and a point every metre or so; a turn keeps its corner so the spline passes the
//! anchor that sweeps it.
//!
//! The points beside each corner are what keep a lane straight. A natural cubic spline is global: through
//! a lane's two ends alone, the U-turns at either end bend the whole lane, and a boustrophedon's lanes
//! (ends a lane width apart) swing up to a lane width off their line and cross one another. With the
//! neighbours kept, the bend is spent within one lane width of the corner.

use nalgebra::Vector2;

/// How far a dropped point may lie off the line between the points kept around it, mm.
pub const COLLINEAR_MM: f64 = 20.0;
/// Points closer than this to the one before are dropped, mm.
pub const MIN_SPACING_MM: f64 = 5.0;
/// Longest straight stretch between two kept points, mm: a long lane gets a way point now and then, so
/// the spline cannot bow between them and a re-plan from the middle of it starts from a nearby point.
pub const MAX_STRETCH_MM: f64 = 1000.0;

/// The points in order with the middle of every straight stretch thinned.
pub fn run_waypoints_mm(points: &[(f64, f64)]) -> Vec<Vector2<f64>> {
    // Two cells can share a stand (pressed into the same corner): the spline needs distinct points.
    let mut pts: Vec<Vector2<f64>> = Vec::with_capacity(points.len());
    for p in points.iter().map(|p| Vector2::new(p.0, p.1)) {
        if pts.last().is_none_or(|l: &Vector2<f64>| (p - l).norm() > MIN_SPACING_MM) {
            pts.push(p);
        }
    }
    let mut keep = vec![false; pts.len()];
    let mut i = 0;
    while i < pts.len() {
        keep[i] = true;
        // The farthest j whose stretch from i has every point between within COLLINEAR_MM of it.
        let mut j = i + 1;
        while j + 1 < pts.len() && (pts[j + 1] - pts[i]).norm() <= MAX_STRETCH_MM && (i + 1..=j).all(|m| off_line(pts[m], pts[i], pts[j + 1]) <= COLLINEAR_MM) {
            j += 1;
        }
        i = j;
    }
    // A corner's neighbours (and the ends'), so the spline turns within one point spacing of it. A
    // point kept only to break a long lane is no corner.
    let kept: Vec<usize> = (0..pts.len()).filter(|&k| keep[k]).collect();
    let corner = |n: usize| n == 0 || n + 1 == kept.len() || off_line(pts[kept[n]], pts[kept[n - 1]], pts[kept[n + 1]]) > COLLINEAR_MM;
    for k in (0..kept.len()).filter(|&n| corner(n)).map(|n| kept[n]) {
        if k > 0 {
            keep[k - 1] = true;
        }
        if k + 1 < pts.len() {
            keep[k + 1] = true;
        }
    }
    pts.into_iter().zip(keep).filter_map(|(p, k)| k.then_some(p)).collect()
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
    use crate::navigation::NavigationPath;
    use crate::spline::CurveKernel;

    /// A boustrophedon's cell points: `lanes` lanes of `cells` cells along x, `pitch_mm` apart both ways.
    fn boustrophedon(lanes: i32, cells: i32, pitch_mm: f64) -> Vec<(f64, f64)> {
        (0..lanes).flat_map(|l| (0..cells).map(move |c| if l % 2 == 0 { c } else { cells - 1 - c }).map(move |c| (f64::from(c) * pitch_mm, f64::from(l) * pitch_mm))).collect()
    }

    #[test]
    fn the_spline_through_a_boustrophedons_way_points_keeps_to_its_lanes() {
        // Lanes of 3 m, 300 mm apart, driven as the robot does: a natural spline, chord-length
        // parameterised, through the way points. Along a lane (a lane width in from its ends) the curve
        // must keep to the lane within a sixth of the lane width, or neighbouring lanes leave strips
        // and cross. Through the lane ends alone it swings up to a lane width off.
        let pitch = 300.0;
        let pts = boustrophedon(5, 11, pitch);
        let w = run_waypoints_mm(&pts);
        assert!(w.len() < pts.len(), "the middle of a lane is thinned: {} of {}", w.len(), pts.len());
        let path = NavigationPath::new(&w, CurveKernel::Natural, true).unwrap();
        let (mut worst_off_lane, mut worst_past_end) = (0.0_f64, 0.0_f64);
        for p in path.sample(40) {
            worst_past_end = worst_past_end.max(-p.x).max(p.x - 3000.0);
            if p.x > pitch && p.x < 3000.0 - pitch {
                let lane = (p.y / pitch).round().clamp(0.0, 4.0);
                worst_off_lane = worst_off_lane.max((p.y - lane * pitch).abs());
            }
        }
        assert!(worst_off_lane <= pitch / 6.0, "{worst_off_lane:.0} mm off its lane");
        // The U-turns bulge past the lane ends, but by less than a third of a lane.
        assert!(worst_past_end <= pitch / 3.0, "{worst_past_end:.0} mm past the lane end");
    }

    #[test]
    fn a_lane_keeps_its_ends_and_its_corners() {
        // Along x for five cells, one lane over, back for two.
        let pts = [(0.0, 0.0), (300.0, 0.0), (600.0, 0.0), (900.0, 0.0), (1200.0, 0.0), (1200.0, 300.0), (900.0, 300.0), (600.0, 300.0)];
        let w = run_waypoints_mm(&pts);
        let got: Vec<(f64, f64)> = w.iter().map(|p| (p.x, p.y)).collect();
        // The middle of the first lane goes; the corner's and the ends' neighbours stay.
        assert_eq!(got, vec![(0.0, 0.0), (300.0, 0.0), (900.0, 0.0), (1200.0, 0.0), (1200.0, 300.0), (900.0, 300.0), (600.0, 300.0)]);
    }

    #[test]
    fn a_long_lane_keeps_a_point_every_few_metres_and_nothing_is_lost_at_the_ends() {
        let pts: Vec<(f64, f64)> = (0..=40).map(|i| (f64::from(i) * 300.0, 0.0)).collect();
        let w = run_waypoints_mm(&pts);
        assert_eq!(w.first().map(|p| p.x), Some(0.0));
        assert_eq!(w.last().map(|p| p.x), Some(12_000.0));
        assert!(w.windows(2).all(|p| (p[1] - p[0]).norm() <= MAX_STRETCH_MM), "{w:?}");
        // Every third point (900 mm apart, the most within a metre), and the two next to the ends.
        assert!(w.len() <= 14 + 2, "{}", w.len());
        assert_eq!(run_waypoints_mm(&[]), Vec::<Vector2<f64>>::new());
        assert_eq!(run_waypoints_mm(&[(5.0, 5.0)]).len(), 1);
        // A point repeated (two cells sharing a corner stand) is kept once.
        assert_eq!(run_waypoints_mm(&[(0.0, 0.0), (300.0, 0.0), (300.0, 0.0), (300.0, 300.0)]).len(), 3);
    }
}
