//! The scan matcher's reference: every IR hit and head-on bump the robot placed (through its corrected
//! pose) before the current match window, in a spatial hash of 100 mm buckets, with the local surface
//! line around any place. A point-to-line reference (rather than a likelihood field) is what keeps a
//! window that runs past the end of what was seen before from being pulled back along the wall: the
//! distance to a line does not change along it.

use std::collections::HashMap;

use nalgebra::Vector2;

use super::wall_line::principal_line;

const BUCKET_MM: f64 = 100.0;
/// A point closer than this to one already stored adds nothing; a bucket keeps at most this many.
const MIN_SPACING_MM: f64 = 10.0;
const MAX_PER_BUCKET: usize = 12;
/// Neighbours within this radius of the nearest point make its surface line.
const LINE_RADIUS_MM: f64 = 60.0;
const MIN_LINE_POINTS: usize = 3;
/// The neighbours' spread across the line over their spread along it: above this they are a corner or
/// a clutter of legs, not a line, and a point there gives no direction.
const MAX_FLATNESS: f64 = 0.15;
/// And their RMS distance from the line may not exceed this, mm (table 7-2's noise at half a metre is
/// a few mm; a corner's two walls make far more).
const MAX_LINE_RMS_MM: f64 = 8.0;

/// The surface near a place: a point on it and its unit normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceLine {
    pub point: Vector2<f64>,
    pub normal: Vector2<f64>,
}

#[derive(Debug, Clone, Default)]
pub struct HitField {
    buckets: HashMap<(i32, i32), Vec<Vector2<f64>>>,
    hits: usize,
}

fn bucket_of(p: Vector2<f64>) -> (i32, i32) {
    ((p.x / BUCKET_MM).floor() as i32, (p.y / BUCKET_MM).floor() as i32)
}

impl HitField {
    /// Points stored.
    pub fn hits(&self) -> usize {
        self.hits
    }

    pub fn clear(&mut self) {
        self.buckets.clear();
        self.hits = 0;
    }

    pub fn add(&mut self, p: Vector2<f64>) {
        if !p.iter().all(|v| v.is_finite() && v.abs() < 1.0e7) {
            return;
        }
        if self.near(p, MIN_SPACING_MM).next().is_some() {
            return;
        }
        let b = self.buckets.entry(bucket_of(p)).or_default();
        if b.len() < MAX_PER_BUCKET {
            b.push(p);
            self.hits += 1;
        }
    }

    /// Stored points within `radius_mm` (at most one bucket beyond it) of `p`.
    fn near(&self, p: Vector2<f64>, radius_mm: f64) -> impl Iterator<Item = Vector2<f64>> + '_ {
        let (c, r) = bucket_of(p);
        let reach = (radius_mm / BUCKET_MM).ceil() as i32;
        (r - reach..=r + reach)
            .flat_map(move |row| (c - reach..=c + reach).map(move |col| (col, row)))
            .filter_map(|k| self.buckets.get(&k))
            .flatten()
            .copied()
            .filter(move |q| (q - p).norm_squared() <= radius_mm * radius_mm)
    }

    /// The nearest stored point within `max_mm` of `p`, and the straight surface through its neighbours;
    /// `None` when nothing is that near, or the neighbours are not on a line.
    pub fn surface_near(&self, p: Vector2<f64>, max_mm: f64) -> Option<SurfaceLine> {
        let nearest = self.near(p, max_mm).min_by(|a, b| (a - p).norm_squared().total_cmp(&(b - p).norm_squared()))?;
        let around: Vec<Vector2<f64>> = self.near(nearest, LINE_RADIUS_MM).collect();
        let normal = line_normal(&around)?;
        let mean = around.iter().fold(Vector2::zeros(), |a, q| a + q) / around.len() as f64;
        Some(SurfaceLine { point: mean, normal })
    }
}

/// The unit normal of the line through `points`, or `None` when they are too few or not on a line.
pub fn line_normal(points: &[Vector2<f64>]) -> Option<Vector2<f64>> {
    if points.len() < MIN_LINE_POINTS {
        return None;
    }
    let l = principal_line(points)?;
    let flat = l.sd_along_mm > 0.0 && l.rms_mm <= MAX_FLATNESS * l.sd_along_mm && l.rms_mm <= MAX_LINE_RMS_MM;
    flat.then_some(l.normal)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wall_gives_its_line_and_a_corner_none() {
        let mut f = HitField::default();
        for i in 0..40 {
            f.add(Vector2::new(1000.0 + 15.0 * f64::from(i), -500.0)); // along x at y = −500
        }
        let s = f.surface_near(Vector2::new(1300.0, -470.0), 100.0).expect("a line");
        assert!(s.normal.y.abs() > 0.999, "{s:?}");
        assert!((s.point.y + 500.0).abs() < 1e-9, "{s:?}");
        // Beyond the end of the wall the nearest point is its end, and the line is still the wall's.
        let end = f.surface_near(Vector2::new(1700.0, -480.0), 150.0).expect("the end");
        assert!(end.normal.y.abs() > 0.999, "{end:?}");
        assert!(f.surface_near(Vector2::new(1300.0, -300.0), 100.0).is_none(), "200 mm away is not near");
        // A corner: the neighbours spread both ways.
        let mut c = HitField::default();
        for i in 0..6 {
            c.add(Vector2::new(15.0 * f64::from(i), 0.0));
            c.add(Vector2::new(0.0, 15.0 * f64::from(i)));
        }
        assert!(c.surface_near(Vector2::new(5.0, 5.0), 50.0).is_none());
    }

    #[test]
    fn repeated_and_broken_points_are_not_stored() {
        let mut f = HitField::default();
        f.add(Vector2::new(0.0, 0.0));
        f.add(Vector2::new(3.0, 4.0)); // 5 mm from the first
        f.add(Vector2::new(f64::NAN, 0.0));
        f.add(Vector2::new(1.0e9, 0.0));
        assert_eq!(f.hits(), 1);
    }
}
