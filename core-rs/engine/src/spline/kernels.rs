//! The spline kernels: each turns node values and knot gaps into one cubic per segment, written in the
//! segment's local parameter t ∈ [0, 1]. Keeping every kernel in this one form means evaluation and
//! derivatives are shared code, and a kernel is only "how to find the cubics".

use super::{tridiagonal, SplineError};

/// One segment: `S(t) = a + b·t + c·t² + d·t³`, t ∈ [0, 1] local to the segment.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cubic {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
}

impl Cubic {
    pub fn value(&self, t: f64) -> f64 {
        self.a + t * (self.b + t * (self.c + t * self.d))
    }
    /// dS/dt in the local parameter.
    pub fn first_derivative(&self, t: f64) -> f64 {
        self.b + t * (2.0 * self.c + 3.0 * t * self.d)
    }
    /// d²S/dt² in the local parameter.
    pub fn second_derivative(&self, t: f64) -> f64 {
        2.0 * self.c + 6.0 * t * self.d
    }

    /// Cubic Hermite segment from values p0, p1 and *local* slopes m0, m1 (dS/dt at t = 0, 1).
    fn hermite(p0: f64, p1: f64, m0: f64, m1: f64) -> Cubic {
        Cubic {
            a: p0,
            b: m0,
            c: 3.0 * (p1 - p0) - 2.0 * m0 - m1,
            d: 2.0 * (p0 - p1) + m0 + m1,
        }
    }
}

/// C² cubic spline from the second derivatives z at the nodes (report 4.4.1). `gaps[i] = h_i` is the
/// parameter length of segment i. The report's S_i(u), rewritten in local t = (u − u_i)/h_i with
/// A = z_i·h²/6 and B = z_{i+1}·h²/6:
/// S = x_i + (x_{i+1} − x_i − 2A − B)·t + 3A·t² + (B − A)·t³.
fn from_second_derivatives(values: &[f64], gaps: &[f64], z: &[f64]) -> Vec<Cubic> {
    (0..gaps.len())
        .map(|i| {
            let h2 = gaps[i] * gaps[i];
            let a = z[i] * h2 / 6.0;
            let b = z[i + 1] * h2 / 6.0;
            Cubic { a: values[i], b: values[i + 1] - values[i] - 2.0 * a - b, c: 3.0 * a, d: b - a }
        })
        .collect()
}

/// Natural (S'' = 0 at both ends) or clamped (S' given at both ends, per unit of the knot
/// parameter u) cubic spline: the report's tridiagonal system in z_i = S''(u_i),
/// h_{i−1}·z_{i−1} + 2(h_{i−1} + h_i)·z_i + h_i·z_{i+1} = 6(b_i − b_{i−1}), b_i = (x_{i+1} − x_i)/h_i,
/// closed by z_0 = z_n = 0 (natural) or by the end-slope rows
/// 2h_0·z_0 + h_0·z_1 = 6(b_0 − s_0) and h_{n−1}·z_{n−1} + 2h_{n−1}·z_n = 6(s_n − b_{n−1}) (clamped).
pub fn c2_cubic(values: &[f64], gaps: &[f64], end_slopes: Option<(f64, f64)>) -> Result<Vec<Cubic>, SplineError> {
    let n = values.len(); // nodes; n − 1 segments
    let slope: Vec<f64> = (0..n - 1).map(|i| (values[i + 1] - values[i]) / gaps[i]).collect();
    let (mut sub, mut diag, mut sup, mut rhs) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for i in 1..n - 1 {
        sub[i] = gaps[i - 1];
        diag[i] = 2.0 * (gaps[i - 1] + gaps[i]);
        sup[i] = gaps[i];
        rhs[i] = 6.0 * (slope[i] - slope[i - 1]);
    }
    match end_slopes {
        None => {
            diag[0] = 1.0;
            diag[n - 1] = 1.0;
        }
        Some((s0, s1)) => {
            let (h0, hl) = (gaps[0], gaps[n - 2]);
            diag[0] = 2.0 * h0;
            sup[0] = h0;
            rhs[0] = 6.0 * (slope[0] - s0);
            sub[n - 1] = hl;
            diag[n - 1] = 2.0 * hl;
            rhs[n - 1] = 6.0 * (s1 - slope[n - 2]);
        }
    }
    let z = tridiagonal::solve(&sub, &diag, &sup, &rhs)?;
    Ok(from_second_derivatives(values, gaps, &z))
}

/// Catmull-Rom as a cubic Hermite spline whose node tangents come from the Barry–Goldman form,
/// m_i = q_{i−1} − (x_{i+1} − x_{i−1})/(h_{i−1} + h_i) + q_i with q_i = (x_{i+1} − x_i)/h_i.
/// With centripetal gaps h_i = |P_{i+1} − P_i|^½ this is the centripetal Catmull-Rom, which has no
/// cusps or loops within a segment and hugs the polygon. A zero gap (a flat step in 1-D data) gives
/// q = 0 and a constant segment, so flat runs stay flat and steps do not overshoot. Ends use the
/// reflected neighbour (P_{−1} = 2P_0 − P_1), which makes the end tangent the chord's slope.
pub fn catmull_rom(values: &[f64], gaps: &[f64]) -> Vec<Cubic> {
    let n = values.len();
    let q: Vec<f64> = (0..n - 1)
        .map(|i| if gaps[i] > 0.0 { (values[i + 1] - values[i]) / gaps[i] } else { 0.0 })
        .collect();
    // Tangents dS/du at the nodes.
    let m: Vec<f64> = (0..n)
        .map(|i| {
            if i == 0 {
                q[0]
            } else if i == n - 1 {
                q[n - 2]
            } else {
                let span = gaps[i - 1] + gaps[i];
                let middle = if span > 0.0 { (values[i + 1] - values[i - 1]) / span } else { 0.0 };
                q[i - 1] - middle + q[i]
            }
        })
        .collect();
    (0..n - 1)
        .map(|i| Cubic::hermite(values[i], values[i + 1], gaps[i] * m[i], gaps[i] * m[i + 1]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_meets_its_end_conditions() {
        let c = Cubic::hermite(1.0, 3.0, -2.0, 5.0);
        assert!((c.value(0.0) - 1.0).abs() < 1e-12 && (c.value(1.0) - 3.0).abs() < 1e-12);
        assert!((c.first_derivative(0.0) + 2.0).abs() < 1e-12 && (c.first_derivative(1.0) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn catmull_rom_reproduces_a_straight_line() {
        // Equally spaced collinear data: every tangent equals the line's slope.
        let v = [0.0, 2.0, 4.0, 6.0];
        let gaps = [1.0, 1.0, 1.0];
        for seg in catmull_rom(&v, &gaps) {
            assert!(seg.c.abs() < 1e-12 && seg.d.abs() < 1e-12, "{seg:?}");
            assert!((seg.b - 2.0).abs() < 1e-12);
        }
    }

    #[test]
    fn two_node_natural_is_a_line() {
        let segs = c2_cubic(&[1.0, 5.0], &[1.0], None).unwrap();
        assert_eq!(segs, vec![Cubic { a: 1.0, b: 4.0, c: 0.0, d: 0.0 }]);
    }
}
