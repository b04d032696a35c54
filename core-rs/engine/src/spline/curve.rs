//! A 2-D curve t ↦ (x(t), y(t)) made of two splines over shared knots (report 4.3, 5.3.1.3).
//!
//! Segment `node` is evaluated at local `t ∈ [0, 1]` as in [`super::Spline1D`]; derivatives are
//! with respect to that local `t`. The knots (the parameter gaps between nodes) are uniform, or the
//! chord lengths when asked (a non-uniform spline whose parameter roughly follows distance, which
//! tames the swings of uniform splines through unevenly spaced points), and for Catmull-Rom always
//! the centripetal gaps |ΔP|^½.

use nalgebra::Vector2;

use super::{segments_for, Cubic, Kernel, SplineError};
use crate::geometry;

/// Points closer than this are the same point: the parameterisation would divide by their distance.
const DUPLICATE_MM: f64 = 1e-6;

/// Kernel of a 2-D curve. `Clamped` takes headings (floor frame, degrees) instead of per-axis
/// slopes; `None` means "the direction of the first (last) chord".
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CurveKernel {
    Natural,
    Clamped { start_heading_deg: Option<f64>, end_heading_deg: Option<f64> },
    CatmullRom,
}

impl CurveKernel {
    /// "natural" | "clamped" | "catmull-rom"; clamped by name uses the chord directions at the ends.
    pub fn from_name(name: &str) -> Result<CurveKernel, SplineError> {
        Ok(match Kernel::from_name(name)? {
            Kernel::Natural => CurveKernel::Natural,
            Kernel::Clamped { .. } => CurveKernel::Clamped { start_heading_deg: None, end_heading_deg: None },
            Kernel::CatmullRom => CurveKernel::CatmullRom,
        })
    }
}

/// Position and the first two derivatives (per unit of local t) at one place on a curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    pub pos: Vector2<f64>,
    pub d1: Vector2<f64>,
    pub d2: Vector2<f64>,
}

impl CurvePoint {
    /// Signed curvature, 1/mm, positive when the curve turns counter-clockwise on screen (heading
    /// increasing). With y down that is (x''·y' − x'·y'')/|C'|³, the opposite sign of the y-up formula.
    /// Zero where the curve stops (C' = 0) instead of a NaN.
    pub fn curvature_per_mm(&self) -> f64 {
        let speed = self.d1.norm();
        if speed < 1e-12 {
            return 0.0;
        }
        (self.d2.x * self.d1.y - self.d1.x * self.d2.y) / (speed * speed * speed)
    }
}

#[derive(Debug, Clone)]
pub struct Curve2D {
    points: Vec<Vector2<f64>>,
    kernel: CurveKernel,
    chord_length: bool,
    xs: Vec<Cubic>,
    ys: Vec<Cubic>,
}

impl Curve2D {
    /// Builds the curve through `points` (at least 2, finite, no two consecutive ones equal).
    pub fn new(points: &[Vector2<f64>], kernel: CurveKernel, chord_length: bool) -> Result<Curve2D, SplineError> {
        if points.len() < 2 {
            return Err(SplineError::TooFewNodes { count: points.len() });
        }
        for (i, p) in points.iter().enumerate() {
            for v in [p.x, p.y] {
                if !v.is_finite() {
                    return Err(SplineError::NonFinite { index: i, value: v });
                }
            }
        }
        let chords: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        if let Some(i) = chords.iter().position(|&c| c < DUPLICATE_MM) {
            let p = points[i + 1];
            return Err(SplineError::DuplicatePoint { index: i + 1, x_mm: p.x, y_mm: p.y });
        }
        let gaps: Vec<f64> = match kernel {
            CurveKernel::CatmullRom => chords.iter().map(|c| c.sqrt()).collect(),
            _ if chord_length => chords.clone(),
            _ => vec![1.0; chords.len()],
        };
        let xv: Vec<f64> = points.iter().map(|p| p.x).collect();
        let yv: Vec<f64> = points.iter().map(|p| p.y).collect();
        let (kx, ky) = match kernel {
            CurveKernel::Natural => (Kernel::Natural, Kernel::Natural),
            CurveKernel::CatmullRom => (Kernel::CatmullRom, Kernel::CatmullRom),
            CurveKernel::Clamped { start_heading_deg, end_heading_deg } => {
                let last = chords.len() - 1;
                // Tangent per unit of u whose length is the chord's "speed" (chord / gap), so the
                // imposed heading does not also impose a swing.
                let dir = |heading: Option<f64>, i: usize| -> Result<Vector2<f64>, SplineError> {
                    let chord = points[i + 1] - points[i];
                    let unit = match heading {
                        Some(h) if h.is_finite() => geometry::forward(h),
                        Some(h) => return Err(SplineError::BadSlopes { start_slope: h, end_slope: h }),
                        None => chord / chords[i],
                    };
                    Ok(unit * (chords[i] / gaps[i]))
                };
                let s0 = dir(start_heading_deg, 0)?;
                let s1 = dir(end_heading_deg, last)?;
                (
                    Kernel::Clamped { start_slope: s0.x, end_slope: s1.x },
                    Kernel::Clamped { start_slope: s0.y, end_slope: s1.y },
                )
            }
        };
        let xs = segments_for(kx, &xv, &gaps)?;
        let ys = segments_for(ky, &yv, &gaps)?;
        Ok(Curve2D { points: points.to_vec(), kernel, chord_length, xs, ys })
    }

    pub fn points(&self) -> &[Vector2<f64>] {
        &self.points
    }
    pub fn kernel(&self) -> CurveKernel {
        self.kernel
    }
    pub fn chord_length(&self) -> bool {
        self.chord_length
    }
    pub fn segment_count(&self) -> usize {
        self.xs.len()
    }

    fn check(&self, node: usize, t: f64) -> Result<(), SplineError> {
        if node >= self.xs.len() {
            return Err(SplineError::SegmentOutOfRange { node, segments: self.xs.len() });
        }
        if !(0.0..=1.0).contains(&t) {
            return Err(SplineError::ParameterOutOfRange { t });
        }
        Ok(())
    }

    pub fn point(&self, node: usize, t: f64) -> Result<Vector2<f64>, SplineError> {
        self.check(node, t)?;
        Ok(self.eval(node, t).pos)
    }
    pub fn first_derivative(&self, node: usize, t: f64) -> Result<Vector2<f64>, SplineError> {
        self.check(node, t)?;
        Ok(self.eval(node, t).d1)
    }
    pub fn second_derivative(&self, node: usize, t: f64) -> Result<Vector2<f64>, SplineError> {
        self.check(node, t)?;
        Ok(self.eval(node, t).d2)
    }

    /// Evaluation without checks, for callers that derived `node`, `t` themselves.
    pub(crate) fn eval(&self, node: usize, t: f64) -> CurvePoint {
        let (x, y) = (&self.xs[node], &self.ys[node]);
        CurvePoint {
            pos: Vector2::new(x.value(t), y.value(t)),
            d1: Vector2::new(x.first_derivative(t), y.first_derivative(t)),
            d2: Vector2::new(x.second_derivative(t), y.second_derivative(t)),
        }
    }

    /// Evaluation at the global parameter u ∈ [0, segment_count] (clamped into it; NaN gives 0).
    pub fn at(&self, u: f64) -> CurvePoint {
        let n = self.xs.len();
        let u = if u.is_nan() { 0.0 } else { u.clamp(0.0, n as f64) };
        let node = (u as usize).min(n - 1); // u ≥ 0: truncation is the floor (see `d1_at`)
        self.eval(node, u - node as f64)
    }

    /// `at(u).d1` alone (the same arithmetic, without the position and the second derivative): the
    /// arc-length quadrature evaluates nothing else, many times per wheel node.
    pub fn d1_at(&self, u: f64) -> Vector2<f64> {
        let n = self.xs.len();
        let u = if u.is_nan() { 0.0 } else { u.clamp(0.0, n as f64) };
        // u is in [0, n] here, so truncation is its floor (`f64::floor` is a libm call on the
        // baseline x86-64 target, and this runs many times per wheel node).
        let node = (u as usize).min(n - 1);
        let t = u - node as f64;
        Vector2::new(self.xs[node].first_derivative(t), self.ys[node].first_derivative(t))
    }

    /// `per_segment` points per segment plus the last point (0 is treated as 1).
    pub fn sample(&self, per_segment: u32) -> Vec<Vector2<f64>> {
        let k = per_segment.max(1);
        let mut out = Vec::with_capacity(self.xs.len() * k as usize + 1);
        for node in 0..self.xs.len() {
            for j in 0..k {
                out.push(self.eval(node, j as f64 / k as f64).pos);
            }
        }
        out.push(self.eval(self.xs.len() - 1, 1.0).pos);
        out
    }
}
