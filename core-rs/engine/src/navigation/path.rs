//! Way points, the navigation curve through them, and its arc length.

use nalgebra::Vector2;

use super::NavError;
use crate::geometry;
use crate::spline::curve::CurvePoint;
use crate::spline::{Curve2D, CurveKernel};

/// Sub-intervals per curve segment in the arc-length table; with 5-point Gauss–Legendre on each the
/// length is exact to far below a micrometre for way points metres apart.
const SUBDIVISIONS: usize = 32;

/// 5-point Gauss–Legendre nodes and weights on [−1, 1].
const GL_X: [f64; 5] = [0.0, -0.538_469_310_105_683_1, 0.538_469_310_105_683_1, -0.906_179_845_938_664, 0.906_179_845_938_664];
const GL_W: [f64; 5] = [0.568_888_888_888_888_9, 0.478_628_670_499_366_5, 0.478_628_670_499_366_5, 0.236_926_885_056_189_1, 0.236_926_885_056_189_1];

/// The way points and the navigation curve C through them (the report's navigation points and
/// navSplineX/navSplineY), parameterised by arc length for the wheel nodes.
#[derive(Debug, Clone)]
pub struct NavigationPath {
    curve: Curve2D,
    /// Global curve parameter u at each table breakpoint, and the arc length up to it.
    table_u: Vec<f64>,
    table_s_mm: Vec<f64>,
}

impl NavigationPath {
    pub fn new(points_mm: &[Vector2<f64>], kernel: CurveKernel, chord_length: bool) -> Result<NavigationPath, NavError> {
        if points_mm.len() < 2 {
            return Err(NavError::TooFewPoints { count: points_mm.len() });
        }
        let curve = Curve2D::new(points_mm, kernel, chord_length)?;
        let n = curve.segment_count() * SUBDIVISIONS;
        let mut table_u = Vec::with_capacity(n + 1);
        let mut table_s_mm = Vec::with_capacity(n + 1);
        table_u.push(0.0);
        table_s_mm.push(0.0);
        let du = 1.0 / SUBDIVISIONS as f64;
        let mut s = 0.0;
        for k in 0..n {
            let u0 = k as f64 * du;
            s += gauss_length(&curve, u0, u0 + du);
            table_u.push(u0 + du);
            table_s_mm.push(s);
        }
        Ok(NavigationPath { curve, table_u, table_s_mm })
    }

    pub fn points(&self) -> &[Vector2<f64>] {
        self.curve.points()
    }

    pub fn curve(&self) -> &Curve2D {
        &self.curve
    }

    pub fn length_mm(&self) -> f64 {
        self.table_s_mm.last().copied().unwrap_or(0.0)
    }

    /// Arc length from the start to way point `i` (clamped to the last point).
    pub fn arc_at_point_mm(&self, i: usize) -> f64 {
        let k = (i * SUBDIVISIONS).min(self.table_s_mm.len() - 1);
        self.table_s_mm[k]
    }

    /// Curve parameter u at arc length `s_mm` (clamped to the path).
    pub fn param_at_arc(&self, s_mm: f64) -> f64 {
        let total = self.length_mm();
        let s_mm = if s_mm.is_nan() { 0.0 } else { s_mm.clamp(0.0, total) };
        // Table interval holding s, then Newton on s(u) − s_mm kept inside it by bisection.
        let j = match self.table_s_mm.partition_point(|&s| s <= s_mm) {
            0 => 0,
            p => (p - 1).min(self.table_s_mm.len() - 2),
        };
        let (u_lo, u_hi) = (self.table_u[j], self.table_u[j + 1]);
        let (s_lo, s_hi) = (self.table_s_mm[j], self.table_s_mm[j + 1]);
        if s_hi - s_lo <= 0.0 {
            return u_lo;
        }
        let (mut lo, mut hi) = (u_lo, u_hi);
        let mut u = u_lo + (u_hi - u_lo) * (s_mm - s_lo) / (s_hi - s_lo);
        for _ in 0..12 {
            let f = s_lo + gauss_length(&self.curve, u_lo, u) - s_mm;
            if f.abs() < 1e-9 {
                break;
            }
            if f > 0.0 {
                hi = u;
            } else {
                lo = u;
            }
            let speed = self.curve.d1_at(u).norm();
            let next = if speed > 1e-12 { u - f / speed } else { f64::NAN };
            u = if next > lo && next < hi { next } else { 0.5 * (lo + hi) };
        }
        u
    }

    /// Position and derivatives at arc length `s_mm`.
    pub fn at_arc(&self, s_mm: f64) -> CurvePoint {
        self.curve.at(self.param_at_arc(s_mm))
    }

    /// Heading of the curve, degrees, at arc length `s_mm`. Where the curve momentarily stops
    /// (C′ = 0, a cusp), the direction of the neighbouring chord is used instead of atan2(0, 0).
    pub fn heading_at_arc_deg(&self, s_mm: f64) -> f64 {
        self.param_and_heading_at_arc(s_mm).1
    }

    /// `(param_at_arc(s_mm), heading_at_arc_deg(s_mm))` from one inversion: the wheel planner needs
    /// both at every node.
    pub fn param_and_heading_at_arc(&self, s_mm: f64) -> (f64, f64) {
        let u = self.param_at_arc(s_mm);
        (u, self.heading_at_param_deg(u))
    }

    /// The curve's heading at parameter `u` (see `heading_at_arc_deg`).
    fn heading_at_param_deg(&self, u: f64) -> f64 {
        let d1 = self.curve.d1_at(u);
        if d1.norm() > 1e-9 {
            return geometry::heading_of(d1);
        }
        let n = self.curve.segment_count() as f64;
        let (a, b) = ((u - 1e-4).max(0.0), (u + 1e-4).min(n));
        geometry::heading_of(self.curve.at(b).pos - self.curve.at(a).pos)
    }

    /// `per_segment` points per curve segment plus the last one.
    pub fn sample(&self, per_segment: u32) -> Vec<Vector2<f64>> {
        self.curve.sample(per_segment)
    }
}

/// ∫|C′(u)| du over [a, b] by 5-point Gauss–Legendre.
fn gauss_length(curve: &Curve2D, a: f64, b: f64) -> f64 {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    GL_X.iter().zip(GL_W).map(|(x, w)| w * curve.d1_at(mid + half * x).norm()).sum::<f64>() * half
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn straight_line_length_and_inverse() {
        let pts = [Vector2::new(0.0, 0.0), Vector2::new(300.0, 400.0), Vector2::new(600.0, 800.0)];
        for chord in [false, true] {
            let p = NavigationPath::new(&pts, CurveKernel::Natural, chord).unwrap();
            assert_abs_diff_eq!(p.length_mm(), 1000.0, epsilon = 1e-6);
            for s in [0.0, 123.4, 500.0, 999.0, 1000.0] {
                let q = p.at_arc(s).pos;
                assert_abs_diff_eq!(q.norm(), s, epsilon = 1e-6);
            }
        }
    }

    #[test]
    fn circle_length_is_close_to_two_pi_r() {
        let r = 800.0;
        let pts: Vec<Vector2<f64>> = (0..=24).map(|i| r * geometry::forward(i as f64 * 15.0)).collect();
        let p = NavigationPath::new(&pts, CurveKernel::Natural, true).unwrap();
        // A spline through 24 points of a circle: within 0.1 % of the circumference.
        let c = 2.0 * std::f64::consts::PI * r;
        assert!((p.length_mm() - c).abs() < 1e-3 * c, "{} vs {c}", p.length_mm());
        // Arc-length inversion: s(u(s)) = s.
        for s in [10.0, 1000.0, 3000.0, 5000.0] {
            let u = p.param_at_arc(s);
            // Independent length: a fine polyline along the curve.
            let steps = 20_000;
            let len: f64 = (0..steps)
                .map(|k| (p.curve().at(u * (k + 1) as f64 / steps as f64).pos - p.curve().at(u * k as f64 / steps as f64).pos).norm())
                .sum();
            assert_abs_diff_eq!(len, s, epsilon = 1e-2);
        }
    }

    #[test]
    fn too_few_points() {
        assert!(matches!(NavigationPath::new(&[], CurveKernel::Natural, true), Err(NavError::TooFewPoints { count: 0 })));
    }
}
