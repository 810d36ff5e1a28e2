//! Principal component analysis of motor-position samples (one row per recorded sample,
//! thousands of rows, one column per motor).
//!
//! [`pca`] is the one the synergy extraction uses. It is faer's (the covariance as one blocked
//! matrix product, then faer's self-adjoint eigendecomposition); [`pca_nalgebra`] is the
//! earlier row-by-row covariance and nalgebra's `SymmetricEigen`, kept so that
//! `benches/adaptive_linalg.rs` can compare the two and the tests can check that they agree.
//! Both share the ordering, the sign convention and the variance ratios.

use faer::{Mat, Side};
use nalgebra::{DMatrix, SymmetricEigen};

/// Components (unit rows, by decreasing variance) and the fraction of variance of each.
#[derive(Debug, Clone, PartialEq)]
pub struct Pca {
    pub mean: Vec<f64>,
    pub components: Vec<Vec<f64>>,
    pub explained_variance_ratio: Vec<f64>,
}

/// PCA of `rows` (each of the same length). Signs: the largest-magnitude entry of each
/// component is made positive (PCs are defined up to sign). `None` for fewer than two rows or
/// empty rows.
pub fn pca(rows: &[Vec<f64>]) -> Option<Pca> {
    pca_faer(rows)
}

/// [`pca`] with faer: the centred samples are laid out as the columns of `Xᵀ` (one row of
/// `rows` is one contiguous column), the covariance is `Xᵀ X / (n - 1)`.
pub fn pca_faer(rows: &[Vec<f64>]) -> Option<Pca> {
    let (n, d, mean) = shape_and_mean(rows)?;
    let xt = Mat::<f64>::from_fn(d, n, |j, i| rows[i][j] - mean[j]);
    let cov = (&xt * xt.transpose()) * faer::Scale(1.0 / (n - 1) as f64);
    let eig = cov.self_adjoint_eigen(Side::Lower).ok()?;
    let s = eig.S().column_vector();
    let u = eig.U();
    let values: Vec<f64> = (0..d).map(|i| s[i]).collect();
    let vectors: Vec<Vec<f64>> = (0..d).map(|i| (0..d).map(|r| u[(r, i)]).collect()).collect();
    Some(from_eigen(mean, &values, vectors))
}

/// [`pca`] with nalgebra, as the synergy extraction computed it before faer: the covariance
/// accumulated row by row, then `SymmetricEigen`.
pub fn pca_nalgebra(rows: &[Vec<f64>]) -> Option<Pca> {
    let (n, d, mean) = shape_and_mean(rows)?;
    let mut cov = DMatrix::zeros(d, d);
    for r in rows {
        for a in 0..d {
            for b in 0..d {
                cov[(a, b)] += (r[a] - mean[a]) * (r[b] - mean[b]);
            }
        }
    }
    cov /= (n - 1) as f64;
    let eig = SymmetricEigen::new(cov);
    let values: Vec<f64> = eig.eigenvalues.iter().copied().collect();
    let vectors: Vec<Vec<f64>> =
        (0..d).map(|i| eig.eigenvectors.column(i).iter().copied().collect()).collect();
    Some(from_eigen(mean, &values, vectors))
}

/// Number of rows, their length and their mean; `None` when there is nothing to analyse.
fn shape_and_mean(rows: &[Vec<f64>]) -> Option<(usize, usize, Vec<f64>)> {
    let n = rows.len();
    let d = rows.first()?.len();
    if n < 2 || d == 0 {
        return None;
    }
    let mean: Vec<f64> = (0..d).map(|j| rows.iter().map(|r| r[j]).sum::<f64>() / n as f64).collect();
    Some((n, d, mean))
}

/// The PCA from the covariance's eigenvalues and (unit) eigenvectors, in any order.
fn from_eigen(mean: Vec<f64>, values: &[f64], vectors: Vec<Vec<f64>>) -> Pca {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
    let total: f64 = values.iter().map(|v| v.max(0.0)).sum();
    let mut components = Vec::new();
    let mut ratio = Vec::new();
    for &i in &order {
        let mut c = vectors[i].clone();
        let big = c.iter().cloned().fold(0.0f64, |a, v| if v.abs() > a.abs() { v } else { a });
        if big < 0.0 {
            c.iter_mut().for_each(|v| *v = -*v);
        }
        components.push(c);
        ratio.push(if total > 0.0 { values[i].max(0.0) / total } else { 0.0 });
    }
    Pca { mean, components, explained_variance_ratio: ratio }
}

/// Angle between two directions up to sign (deg).
pub fn angle_up_to_sign_deg(a: &[f64], b: &[f64]) -> f64 {
    let dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let na: f64 = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    let nb: f64 = b.iter().map(|x| x * x).sum::<f64>().sqrt();
    (dot.abs() / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_line() {
        let rows: Vec<Vec<f64>> = (0..50)
            .map(|i| {
                let t = i as f64 / 10.0;
                let w = if i % 2 == 0 { 0.01 } else { -0.01 };
                vec![0.6 * t + 0.8 * w, -0.8 * t + 0.6 * w]
            })
            .collect();
        let p = pca(&rows).unwrap();
        assert!(angle_up_to_sign_deg(&p.components[0], &[0.6, -0.8]) < 0.1);
        assert!(p.explained_variance_ratio[0] > 0.99);
        assert!(p.components[0][1] > 0.0 && p.components[0][0] < 0.0);
    }

    /// Motor-like rows about 0.5: independent amplitudes of decreasing spread (so every
    /// component is well determined) along the axes turned by a Householder reflection.
    fn motor_rows(n: usize, d: usize, seed: u64) -> Vec<Vec<f64>> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let v: Vec<f64> = (0..d).map(|j| j as f64 + 1.0).collect();
        let vv: f64 = v.iter().map(|x| x * x).sum();
        (0..n)
            .map(|_| {
                let z: Vec<f64> = (0..d).map(|j| rng.gen_range(-0.3..0.3) / (j as f64 + 1.0)).collect();
                let vz: f64 = v.iter().zip(&z).map(|(a, b)| a * b).sum();
                (0..d).map(|j| 0.5 + z[j] - 2.0 * v[j] * vz / vv).collect()
            })
            .collect()
    }

    #[test]
    fn faer_and_nalgebra_agree() {
        for (d, seed) in [(2, 1), (4, 2), (7, 3)] {
            let rows = motor_rows(5000, d, seed);
            let f = pca_faer(&rows).unwrap();
            let n = pca_nalgebra(&rows).unwrap();
            assert_eq!(f.mean, n.mean);
            for (a, b) in f.explained_variance_ratio.iter().zip(&n.explained_variance_ratio) {
                assert!((a - b).abs() < 1e-9, "d {d}: ratio {a} vs {b}");
            }
            // Each component up to its sign (the sign convention is shared, but an entry pair
            // of nearly equal magnitude could pick it differently).
            for (cf, cn) in f.components.iter().zip(&n.components) {
                let s = cf.iter().zip(cn).map(|(x, y)| x * y).sum::<f64>().signum();
                for (x, y) in cf.iter().zip(cn) {
                    assert!((x - s * y).abs() < 1e-9, "d {d}: component {cf:?} vs {cn:?}");
                }
            }
        }
    }
}
