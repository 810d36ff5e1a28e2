//! Principal component analysis of motor-position samples.

use nalgebra::{DMatrix, SymmetricEigen};

/// Components (unit rows, by decreasing variance) and the fraction of variance of each.
#[derive(Debug, Clone, PartialEq)]
pub struct Pca {
    pub mean: Vec<f64>,
    pub components: Vec<Vec<f64>>,
    pub explained_variance_ratio: Vec<f64>,
}

/// PCA of `rows` (each of the same length). Signs: the largest-magnitude entry of each
/// component is made positive (PCs are defined up to sign).
pub fn pca(rows: &[Vec<f64>]) -> Option<Pca> {
    let n = rows.len();
    let d = rows.first()?.len();
    if n < 2 || d == 0 {
        return None;
    }
    let mean: Vec<f64> = (0..d).map(|j| rows.iter().map(|r| r[j]).sum::<f64>() / n as f64).collect();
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
    let mut order: Vec<usize> = (0..d).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let total: f64 = eig.eigenvalues.iter().map(|v| v.max(0.0)).sum();
    let mut components = Vec::new();
    let mut ratio = Vec::new();
    for &i in &order {
        let mut c: Vec<f64> = eig.eigenvectors.column(i).iter().copied().collect();
        let big = c.iter().cloned().fold(0.0f64, |a, v| if v.abs() > a.abs() { v } else { a });
        if big < 0.0 {
            c.iter_mut().for_each(|v| *v = -*v);
        }
        components.push(c);
        ratio.push(if total > 0.0 { eig.eigenvalues[i].max(0.0) / total } else { 0.0 });
    }
    Some(Pca { mean, components, explained_variance_ratio: ratio })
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
}
