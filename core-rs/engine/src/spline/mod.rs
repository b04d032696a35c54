//! Splines (report 4.3, 4.4, 5.3.1.3): the report's `Spline1T` with selectable kernels, and a 2-D
//! curve made of two of them.
//!
//! Nodes of a [`Spline1D`] sit at parameters 0, 1, 2, …; segment `node` runs from node `node` to
//! `node + 1` and is evaluated at a local `t ∈ [0, 1]`. Derivatives are with respect to that `t`,
//! which for these uniform nodes is the same as the derivative along the spline's parameter.

pub mod curve;
pub mod kernels;
pub mod tridiagonal;

use std::cell::OnceCell;

pub use curve::{Curve2D, CurveKernel};
pub use kernels::Cubic;

/// Everything that can be wrong with spline input, each naming the value and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplineError {
    #[error("a spline needs at least 2 nodes, it has {count}")]
    TooFewNodes { count: usize },
    #[error("node value {value} at index {index} is not a finite number")]
    NonFinite { index: usize, value: f64 },
    #[error("way point {index} is the same as way point {prev} ({x_mm}, {y_mm}); consecutive points must differ", prev = index.saturating_sub(1))]
    DuplicatePoint { index: usize, x_mm: f64, y_mm: f64 },
    #[error("segment {node} does not exist: the spline has segments 0..={last}", last = segments.saturating_sub(1))]
    SegmentOutOfRange { node: usize, segments: usize },
    #[error("node index {index} does not exist: the spline has nodes 0..{count}")]
    NodeOutOfRange { index: usize, count: usize },
    #[error("segment parameter t = {t} is outside [0, 1]")]
    ParameterOutOfRange { t: f64 },
    #[error("clamped end slopes must be finite, got start {start_slope}, end {end_slope}")]
    BadSlopes { start_slope: f64, end_slope: f64 },
    #[error("unknown spline kernel '{name}': use natural, clamped or catmull-rom")]
    UnknownKernel { name: String },
    #[error("tridiagonal system has mismatched lengths: sub {sub}, diag {diag}, sup {sup}, rhs {rhs} (all must be equal and ≥ 1)")]
    SystemShape { sub: usize, diag: usize, sup: usize, rhs: usize },
    #[error("tridiagonal system is singular (zero pivot at row {row})")]
    SingularSystem { row: usize },
}

/// How the cubics between the nodes are chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kernel {
    /// The report's natural C² cubic spline: S'' = 0 at both ends (SplineKernelNRNatural).
    Natural,
    /// C² cubic with given first derivatives at both ends, per node step — how the robot's current
    /// heading is imposed on a new path.
    Clamped { start_slope: f64, end_slope: f64 },
    /// Centripetal Catmull-Rom: C¹ only, local, no overshoot past flat steps. For 1-D data the
    /// centripetal knot gaps are |Δvalue|^½ (the public parameter stays 0, 1, 2, …); a [`Curve2D`]
    /// uses the 2-D distances instead. It is C¹ in that centripetal parameter, so `first_derivative`
    /// (per local t) may jump at a node where neighbouring gaps differ; the tangent direction does not.
    CatmullRom,
}

impl Kernel {
    /// Kernel by the names the UI and settings use: "natural", "clamped" (zero end slopes unless set
    /// otherwise), "catmull-rom".
    pub fn from_name(name: &str) -> Result<Kernel, SplineError> {
        match name.trim().to_ascii_lowercase().as_str() {
            "natural" => Ok(Kernel::Natural),
            "clamped" => Ok(Kernel::Clamped { start_slope: 0.0, end_slope: 0.0 }),
            "catmull-rom" | "catmullrom" | "catmull_rom" => Ok(Kernel::CatmullRom),
            _ => Err(SplineError::UnknownKernel { name: name.to_string() }),
        }
    }
}

/// Checks that every value is finite; the error names the first one that is not.
pub(crate) fn check_finite(values: &[f64]) -> Result<(), SplineError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SplineError::NonFinite { index, value: values[index] }),
        None => Ok(()),
    }
}

/// Segment cubics for a kernel over explicit knot gaps (all > 0 for the C² kernels).
pub(crate) fn segments_for(kernel: Kernel, values: &[f64], gaps: &[f64]) -> Result<Vec<Cubic>, SplineError> {
    if values.len() < 2 {
        return Err(SplineError::TooFewNodes { count: values.len() });
    }
    check_finite(values)?;
    match kernel {
        Kernel::Natural => kernels::c2_cubic(values, gaps, None),
        Kernel::Clamped { start_slope, end_slope } => {
            if !start_slope.is_finite() || !end_slope.is_finite() {
                return Err(SplineError::BadSlopes { start_slope, end_slope });
            }
            kernels::c2_cubic(values, gaps, Some((start_slope, end_slope)))
        }
        Kernel::CatmullRom => Ok(kernels::catmull_rom(values, gaps)),
    }
}

/// A one-dimensional spline through values at parameters 0, 1, 2, … (the report's `Spline1D`).
///
/// Adding or removing nodes marks the coefficients stale; the next evaluation recomputes them once
/// and later evaluations reuse them.
#[derive(Debug, Clone)]
pub struct Spline1D {
    kernel: Kernel,
    values: Vec<f64>,
    cache: OnceCell<Result<Vec<Cubic>, SplineError>>,
}

impl Spline1D {
    pub fn new(kernel: Kernel) -> Spline1D {
        Spline1D { kernel, values: Vec::new(), cache: OnceCell::new() }
    }

    /// A spline through `values`, checked and computed at once.
    pub fn from_values(kernel: Kernel, values: &[f64]) -> Result<Spline1D, SplineError> {
        let mut s = Spline1D::new(kernel);
        for &v in values {
            s.add_node(v)?;
        }
        s.segments()?;
        Ok(s)
    }

    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    pub fn set_kernel(&mut self, kernel: Kernel) {
        self.kernel = kernel;
        self.cache = OnceCell::new();
    }

    /// Appends a node; NaN and infinities are refused so that a stale spline can never hold them.
    pub fn add_node(&mut self, value: f64) -> Result<(), SplineError> {
        if !value.is_finite() {
            return Err(SplineError::NonFinite { index: self.values.len(), value });
        }
        self.values.push(value);
        self.cache = OnceCell::new();
        Ok(())
    }

    /// Removes node `i` and returns its value.
    pub fn remove_node(&mut self, i: usize) -> Result<f64, SplineError> {
        if i >= self.values.len() {
            return Err(SplineError::NodeOutOfRange { index: i, count: self.values.len() });
        }
        self.cache = OnceCell::new();
        Ok(self.values.remove(i))
    }

    pub fn clear(&mut self) {
        self.values.clear();
        self.cache = OnceCell::new();
    }

    pub fn node_count(&self) -> usize {
        self.values.len()
    }

    pub fn nodes(&self) -> &[f64] {
        &self.values
    }

    /// Number of segments (node_count − 1, or 0).
    pub fn segment_count(&self) -> usize {
        self.values.len().saturating_sub(1)
    }

    /// True when the next evaluation will recompute the coefficients.
    pub fn is_stale(&self) -> bool {
        self.cache.get().is_none()
    }

    /// The segment cubics, computed now if stale.
    pub fn segments(&self) -> Result<&[Cubic], SplineError> {
        let computed = self.cache.get_or_init(|| {
            let gaps: Vec<f64> = match self.kernel {
                Kernel::CatmullRom => self.values.windows(2).map(|w| (w[1] - w[0]).abs().sqrt()).collect(),
                _ => vec![1.0; self.segment_count()],
            };
            segments_for(self.kernel, &self.values, &gaps)
        });
        computed.as_deref().map_err(Clone::clone)
    }

    fn segment(&self, node: usize, t: f64) -> Result<&Cubic, SplineError> {
        let segs = self.segments()?;
        if !(0.0..=1.0).contains(&t) {
            return Err(SplineError::ParameterOutOfRange { t });
        }
        segs.get(node).ok_or(SplineError::SegmentOutOfRange { node, segments: segs.len() })
    }

    /// S at local `t ∈ [0, 1]` of segment `node`.
    pub fn value(&self, node: usize, t: f64) -> Result<f64, SplineError> {
        Ok(self.segment(node, t)?.value(t))
    }

    pub fn first_derivative(&self, node: usize, t: f64) -> Result<f64, SplineError> {
        Ok(self.segment(node, t)?.first_derivative(t))
    }

    pub fn second_derivative(&self, node: usize, t: f64) -> Result<f64, SplineError> {
        Ok(self.segment(node, t)?.second_derivative(t))
    }

    /// `samples_per_segment` evenly spaced values per segment plus the last node (the Spline Lab's
    /// and the Vitest cross-check's sampling). 0 samples per segment is treated as 1.
    pub fn sample(&self, samples_per_segment: u32) -> Result<Vec<f64>, SplineError> {
        let segs = self.segments()?;
        let k = samples_per_segment.max(1);
        let mut out = Vec::with_capacity(segs.len() * k as usize + 1);
        for seg in segs {
            for j in 0..k {
                out.push(seg.value(j as f64 / k as f64));
            }
        }
        if let Some(last) = segs.last() {
            out.push(last.value(1.0));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests;
