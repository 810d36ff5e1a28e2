//! Ridge least squares over trial data: one basis row per recorded sample (thousands of rows,
//! a few to a few tens of columns), solved through the normal equations.
//!
//! [`ridge_least_squares`] is the one the task models use. It is faer's (a blocked `AᵀA` and a
//! Cholesky factorisation); [`ridge_least_squares_nalgebra`] is the earlier row-by-row
//! accumulation and LU, kept so that `benches/adaptive_linalg.rs` can compare the two and the
//! tests can check that they agree.

use faer::linalg::solvers::Solve;
use faer::{Col, Mat, Side};

/// Relative ridge: `RIDGE * max diag(AᵀA)` is added to the diagonal, so a basis column that the
/// data never excite (a pose coordinate that stays constant) gets a zero coefficient instead of
/// a singular system.
const RIDGE: f64 = 1e-9;

/// Coefficients `c` minimising `|A c - y|² + RIDGE max diag(AᵀA) |c|²`, `A` having the rows
/// `basis`. All zeros when the system cannot be factorised (only for non-finite data).
pub fn ridge_least_squares(basis: &[Vec<f64>], y: &[f64]) -> Vec<f64> {
    ridge_least_squares_faer(basis, y)
}

/// [`ridge_least_squares`] with faer: `Aᵀ` is filled column by column (one basis row is one
/// column, contiguous in memory), `AᵀA` and `Aᵀy` are one matrix product each, and the ridged
/// `AᵀA` (symmetric positive definite) is solved by Cholesky.
pub fn ridge_least_squares_faer(basis: &[Vec<f64>], y: &[f64]) -> Vec<f64> {
    let n = basis.len();
    let Some(k) = basis.first().map(Vec::len) else {
        return Vec::new();
    };
    let at = Mat::<f64>::from_fn(k, n, |j, i| basis[i][j]);
    let y = Col::<f64>::from_fn(n, |i| y[i]);
    let mut ata = &at * at.transpose();
    let aty = &at * &y;
    let scale = (0..k).map(|i| ata[(i, i)]).fold(0.0, f64::max).max(1e-12);
    for i in 0..k {
        ata[(i, i)] += RIDGE * scale;
    }
    match ata.llt(Side::Lower) {
        Ok(llt) => {
            let c = llt.solve(&aty);
            (0..k).map(|i| c[i]).collect()
        }
        Err(_) => vec![0.0; k],
    }
}

/// [`ridge_least_squares`] with nalgebra, as the task models computed it before faer: `AᵀA` and
/// `Aᵀy` accumulated row by row, then LU.
pub fn ridge_least_squares_nalgebra(basis: &[Vec<f64>], y: &[f64]) -> Vec<f64> {
    let Some(k) = basis.first().map(Vec::len) else {
        return Vec::new();
    };
    let mut ata = nalgebra::DMatrix::<f64>::zeros(k, k);
    let mut aty = nalgebra::DVector::<f64>::zeros(k);
    for (b, yi) in basis.iter().zip(y) {
        for i in 0..k {
            aty[i] += b[i] * yi;
            for j in 0..k {
                ata[(i, j)] += b[i] * b[j];
            }
        }
    }
    let scale = (0..k).map(|i| ata[(i, i)]).fold(0.0, f64::max).max(1e-12);
    for i in 0..k {
        ata[(i, i)] += RIDGE * scale;
    }
    ata.lu().solve(&aty).map(|v| v.iter().copied().collect()).unwrap_or_else(|| vec![0.0; k])
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Quadratic monomials of a 3-D pose in mm / deg, as the task models' basis.
    fn basis_rows(n: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut rows = Vec::with_capacity(n);
        let mut y = Vec::with_capacity(n);
        for _ in 0..n {
            let p = [rng.gen_range(-20.0..20.0), rng.gen_range(-10.0..30.0), rng.gen_range(-40.0..40.0)];
            let mut b = vec![1.0, p[0], p[1], p[2]];
            for i in 0..3 {
                for j in i..3 {
                    b.push(p[i] * p[j]);
                }
            }
            y.push(0.3 + 0.01 * p[0] - 0.004 * p[2] + 2e-4 * p[0] * p[1] + rng.gen_range(-0.01..0.01));
            rows.push(b);
        }
        (rows, y)
    }

    #[test]
    fn faer_and_nalgebra_agree() {
        let (rows, y) = basis_rows(3000, 7);
        let f = ridge_least_squares_faer(&rows, &y);
        let n = ridge_least_squares_nalgebra(&rows, &y);
        assert_eq!(f.len(), 10);
        for (a, b) in f.iter().zip(&n) {
            assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{a} vs {b}");
        }
        // The fit recovers the generating coefficients.
        assert!((f[0] - 0.3).abs() < 2e-3 && (f[1] - 0.01).abs() < 1e-4 && (f[3] + 0.004).abs() < 1e-4);
    }

    #[test]
    fn a_constant_column_gets_no_weight() {
        let (mut rows, y) = basis_rows(200, 3);
        rows.iter_mut().for_each(|r| r[3] = 0.0);
        for c in [ridge_least_squares_faer(&rows, &y), ridge_least_squares_nalgebra(&rows, &y)] {
            assert!(c.iter().all(|v| v.is_finite()));
            assert!(c[3].abs() < 1e-12);
        }
    }
}
