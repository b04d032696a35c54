//! O(n) solve of a tridiagonal system (report 4.4.2, Code 4-1: the Thomas algorithm).
//!
//! Row i reads `sub[i]·x[i−1] + diag[i]·x[i] + sup[i]·x[i+1] = rhs[i]`; `sub[0]` and `sup[n−1]` are
//! ignored. Unlike the report's version the inputs are not overwritten, and a vanishing pivot is an
//! error instead of a division by zero. Without pivoting this is exact only for systems that need
//! none — the spline systems are strictly diagonally dominant, which guarantees that.

use super::SplineError;

/// Solves the system; all four slices must have the same length n ≥ 1.
pub fn solve(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[f64]) -> Result<Vec<f64>, SplineError> {
    let n = diag.len();
    if n == 0 || sub.len() != n || sup.len() != n || rhs.len() != n {
        return Err(SplineError::SystemShape {
            sub: sub.len(),
            diag: n,
            sup: sup.len(),
            rhs: rhs.len(),
        });
    }
    if let Some((row, v)) = sub
        .iter()
        .chain(diag)
        .chain(sup)
        .chain(rhs)
        .enumerate()
        .find(|(_, v)| !v.is_finite())
    {
        return Err(SplineError::NonFinite { index: row % n, value: *v });
    }
    // A pivot this much smaller than its row means the elimination is no longer trustworthy.
    let tiny = |row: usize, pivot: f64| {
        let scale = sub[row].abs() + diag[row].abs() + sup[row].abs();
        pivot.abs() <= f64::EPSILON * scale.max(f64::MIN_POSITIVE)
    };
    let mut c = vec![0.0; n]; // modified super-diagonal
    let mut d = vec![0.0; n]; // modified right-hand side
    if tiny(0, diag[0]) {
        return Err(SplineError::SingularSystem { row: 0 });
    }
    c[0] = sup[0] / diag[0];
    d[0] = rhs[0] / diag[0];
    for i in 1..n {
        let pivot = diag[i] - c[i - 1] * sub[i];
        if tiny(i, pivot) {
            return Err(SplineError::SingularSystem { row: i });
        }
        c[i] = sup[i] / pivot;
        d[i] = (rhs[i] - d[i - 1] * sub[i]) / pivot;
    }
    let mut x = d;
    for i in (0..n - 1).rev() {
        x[i] -= c[i] * x[i + 1];
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    use proptest::prelude::*;

    /// Independent truth: the same system as a dense matrix, solved by nalgebra's LU.
    fn dense_solve(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[f64]) -> Vec<f64> {
        let n = diag.len();
        let mut m = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            m[(i, i)] = diag[i];
            if i > 0 {
                m[(i, i - 1)] = sub[i];
            }
            if i + 1 < n {
                m[(i, i + 1)] = sup[i];
            }
        }
        let x = m.lu().solve(&DVector::from_column_slice(rhs)).expect("dense reference is regular");
        x.iter().copied().collect()
    }

    #[test]
    fn small_known_system() {
        // [2 1 0; 1 2 1; 0 1 2] x = [4 8 8] has x = (1, 2, 3).
        let x = solve(&[0.0, 1.0, 1.0], &[2.0, 2.0, 2.0], &[1.0, 1.0, 0.0], &[4.0, 8.0, 8.0]).unwrap();
        for (got, want) in x.iter().zip([1.0, 2.0, 3.0]) {
            assert!((got - want).abs() < 1e-12, "{x:?}");
        }
    }

    #[test]
    fn single_row() {
        assert_eq!(solve(&[9.0], &[4.0], &[9.0], &[2.0]).unwrap(), vec![0.5]);
    }

    #[test]
    fn errors_not_panics() {
        assert!(matches!(solve(&[], &[], &[], &[]), Err(SplineError::SystemShape { .. })));
        assert!(matches!(solve(&[0.0], &[1.0, 2.0], &[0.0], &[1.0]), Err(SplineError::SystemShape { .. })));
        assert!(matches!(solve(&[0.0, 1.0], &[0.0, 1.0], &[1.0, 0.0], &[1.0, 1.0]), Err(SplineError::SingularSystem { row: 0 })));
        // [1 1; 1 1] is singular at the second pivot.
        assert!(matches!(solve(&[0.0, 1.0], &[1.0, 1.0], &[1.0, 0.0], &[1.0, 1.0]), Err(SplineError::SingularSystem { row: 1 })));
        assert!(matches!(solve(&[0.0, 1.0], &[f64::NAN, 1.0], &[1.0, 0.0], &[1.0, 1.0]), Err(SplineError::NonFinite { .. })));
    }

    proptest! {
        #[test]
        fn matches_dense_lu_on_diagonally_dominant_systems(
            rows in prop::collection::vec((-10.0f64..10.0, -10.0f64..10.0, 0.1f64..10.0, -100.0f64..100.0), 1..40)
        ) {
            let sub: Vec<f64> = rows.iter().map(|r| r.0).collect();
            let sup: Vec<f64> = rows.iter().map(|r| r.1).collect();
            // Strict diagonal dominance, as in every spline system.
            let diag: Vec<f64> = rows.iter().map(|r| r.0.abs() + r.1.abs() + r.2).collect();
            let rhs: Vec<f64> = rows.iter().map(|r| r.3).collect();
            let fast = solve(&sub, &diag, &sup, &rhs).unwrap();
            let dense = dense_solve(&sub, &diag, &sup, &rhs);
            for (f, d) in fast.iter().zip(&dense) {
                prop_assert!((f - d).abs() <= 1e-9 * (1.0 + d.abs()), "{f} vs {d}");
            }
        }
    }
}
