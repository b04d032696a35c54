//! Ordering cut points into a drivable path (report Code 4-4, 5-25, 5-26).
//!
//! Greedy nearest neighbour: start at the point nearest the robot, then always go to the nearest point
//! not yet taken. The report's theory version (Code 4-4) keeps the candidate when its distance is
//! *greater* than the best so far, so it picks the farthest point (a zig-zag across the contour); its
//! implementation (5-25) compares correctly but in the Manhattan metric and starts at whatever point the
//! column scan found first. Here the comparison is `<`, the metric Euclidean, ties go to the earlier
//! point, and the start is the point nearest the robot.

/// A point in any consistent unit (cells or millimetres).
pub type Pt = [f64; 2];

fn dist(a: Pt, b: Pt) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Greedy nearest-neighbour order of `points`, starting at the one nearest `from` (or the first one when
/// `from` is None). O(n²), fine for the few hundred cells of a contour.
pub fn sort_nearest_neighbour(points: &[Pt], from: Option<Pt>) -> Vec<Pt> {
    nearest_neighbour_run(points, from, f64::INFINITY)
}

/// `leading_run(&sort_nearest_neighbour(points, from), max_step)` without sorting the rest: the greedy
/// tour stops at its first step longer than `max_step`, so a planner pays for the piece it drives and
/// not for the whole contour. Same choices (Euclidean, ties to the earlier point).
pub fn nearest_neighbour_run(points: &[Pt], from: Option<Pt>, max_step: f64) -> Vec<Pt> {
    let mut left: Vec<Pt> = points.to_vec();
    let mut out: Vec<Pt> = Vec::new();
    let mut current = match from {
        Some(p) => p,
        None => match left.first() {
            Some(&p) => p,
            None => return out,
        },
    };
    while !left.is_empty() {
        let mut best = 0;
        let mut best_d = f64::INFINITY;
        for (k, &p) in left.iter().enumerate() {
            let d = dist(current, p);
            if d < best_d {
                best_d = d;
                best = k;
            }
        }
        let next = left.remove(best);
        if let Some(&last) = out.last() {
            if dist(last, next) > max_step {
                break;
            }
        }
        out.push(next);
        current = next;
    }
    out
}

/// Keeps the first point and then every point at least `min_distance` from the last one kept (Code
/// 5-26). The report never keeps the final point; here it is treated like the others.
pub fn thin(points: &[Pt], min_distance: f64) -> Vec<Pt> {
    let mut out: Vec<Pt> = Vec::new();
    for &p in points {
        match out.last() {
            Some(&last) if dist(last, p) < min_distance => {}
            _ => out.push(p),
        }
    }
    out
}

/// The leading run of `points` up to (not including) the first step longer than `max_step`. A nearest-
/// neighbour tour over a contour with several pieces jumps between them through unknown space; driving
/// only the first piece and re-planning is safer.
pub fn leading_run(points: &[Pt], max_step: f64) -> Vec<Pt> {
    let mut out: Vec<Pt> = Vec::new();
    for &p in points {
        if let Some(&last) = out.last() {
            if dist(last, p) > max_step {
                break;
            }
        }
        out.push(p);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Code 4-4 exactly as printed (selection by "greater than the current best"), for the comparison.
    fn report_sort_4_4(points: &[Pt]) -> Vec<Pt> {
        let mut v = points.to_vec();
        for i in 0..v.len() {
            let mut distance = f64::NEG_INFINITY; // "infinity" with ">" never fires; this is its intent
            let mut nearest = 0;
            for k in i + 1..v.len() {
                if dist(v[i], v[k]) > distance {
                    distance = dist(v[i], v[k]);
                    nearest = k;
                }
            }
            if i + 1 != v.len() {
                v.swap(i + 1, nearest);
            }
        }
        v
    }

    #[test]
    fn nearest_neighbour_walks_a_line_in_order() {
        let pts = [[3.0, 0.0], [0.0, 0.0], [4.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert_eq!(
            sort_nearest_neighbour(&pts, Some([-1.0, 0.0])),
            vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]]
        );
        // The report's ">" picks the farthest each time: 3 → 0 → 4 → 1 ... a zig-zag.
        let bad = report_sort_4_4(&pts);
        assert_eq!(bad[..3], [[3.0, 0.0], [0.0, 0.0], [4.0, 0.0]]);
    }

    #[test]
    fn nearest_neighbour_goes_around_a_ring() {
        // The 8 cells around (1,1) in row-major order; from the robot at (1,1) the tour must go around,
        // every step 1 cell long (no diagonal jump across the ring).
        let ring = [[0., 0.], [1., 0.], [2., 0.], [0., 1.], [2., 1.], [0., 2.], [1., 2.], [2., 2.]];
        let tour = sort_nearest_neighbour(&ring, Some([1.0, 1.0]));
        assert_eq!(tour[0], [1.0, 0.0], "nearest to the robot, earliest among equals");
        for w in tour.windows(2) {
            assert!(dist(w[0], w[1]) <= 1.0 + 1e-9, "{:?}", tour);
        }
        assert_eq!(tour.len(), 8);
    }

    #[test]
    fn thinning_keeps_points_at_least_the_distance_apart() {
        let pts: Vec<Pt> = (0..11).map(|i| [i as f64, 0.0]).collect();
        assert_eq!(thin(&pts, 3.0), vec![[0.0, 0.0], [3.0, 0.0], [6.0, 0.0], [9.0, 0.0]]);
        assert_eq!(thin(&pts, 0.0).len(), 11);
        assert!(thin(&[], 2.0).is_empty());
    }

    #[test]
    fn leading_run_stops_at_the_first_jump() {
        let pts = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [9.0, 0.0], [10.0, 0.0]];
        assert_eq!(leading_run(&pts, 1.5).len(), 3);
        assert_eq!(leading_run(&pts, 7.0).len(), 5);
    }

    proptest! {
        #[test]
        fn the_run_is_the_leading_run_of_the_whole_tour(pts in prop::collection::vec((0i32..40, 0i32..40), 0..80), step in 1.0f64..12.0, from in prop::option::of((0i32..40, 0i32..40))) {
            let pts: Vec<Pt> = pts.into_iter().map(|(x, y)| [f64::from(x), f64::from(y)]).collect();
            let from = from.map(|(x, y)| [f64::from(x) + 0.3, f64::from(y)]);
            prop_assert_eq!(nearest_neighbour_run(&pts, from, step), leading_run(&sort_nearest_neighbour(&pts, from), step));
        }
    }

    proptest! {
        #[test]
        fn sort_is_a_permutation_with_greedy_steps(pts in prop::collection::vec((-50i32..50, -50i32..50), 0..40)) {
            let pts: Vec<Pt> = pts.iter().map(|&(x, y)| [x as f64, y as f64]).collect();
            let tour = sort_nearest_neighbour(&pts, None);
            let mut a = pts.clone();
            let mut b = tour.clone();
            a.sort_by(|p, q| p.partial_cmp(q).unwrap());
            b.sort_by(|p, q| p.partial_cmp(q).unwrap());
            prop_assert_eq!(a, b);
            // Each step goes to a nearest remaining point.
            for i in 1..tour.len() {
                let d = dist(tour[i - 1], tour[i]);
                for later in &tour[i..] {
                    prop_assert!(d <= dist(tour[i - 1], *later) + 1e-9);
                }
            }
            let thinned = thin(&tour, 7.0);
            for w in thinned.windows(2) { prop_assert!(dist(w[0], w[1]) >= 7.0); }
        }
    }
}
