//! k-means (Lloyd's algorithm with k-means++ seeding and restarts) and the silhouette score
//! used to choose k.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A clustering: labels per point, centroids, within-cluster sum of squares.
#[derive(Debug, Clone, PartialEq)]
pub struct Clustering {
    pub labels: Vec<usize>,
    pub centroids: Vec<Vec<f64>>,
    pub inertia: f64,
}

fn dist2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

fn nearest(p: &[f64], centroids: &[Vec<f64>]) -> (usize, f64) {
    centroids.iter().enumerate().map(|(i, c)| (i, dist2(p, c))).fold((0, f64::INFINITY), |a, b| {
        if b.1 < a.1 {
            b
        } else {
            a
        }
    })
}

fn run_once(points: &[Vec<f64>], k: usize, rng: &mut ChaCha8Rng) -> Clustering {
    let n = points.len();
    // k-means++ seeding.
    let mut centroids = vec![points[rng.gen_range(0..n)].clone()];
    while centroids.len() < k {
        let d: Vec<f64> = points.iter().map(|p| nearest(p, &centroids).1).collect();
        let total: f64 = d.iter().sum();
        if total <= 0.0 {
            centroids.push(points[rng.gen_range(0..n)].clone());
            continue;
        }
        let mut r = rng.gen::<f64>() * total;
        let mut pick = n - 1;
        for (i, di) in d.iter().enumerate() {
            r -= di;
            if r <= 0.0 {
                pick = i;
                break;
            }
        }
        centroids.push(points[pick].clone());
    }
    let dim = points[0].len();
    let mut labels = vec![0; n];
    for _ in 0..300 {
        let mut changed = false;
        for (i, p) in points.iter().enumerate() {
            let (l, _) = nearest(p, &centroids);
            if labels[i] != l {
                labels[i] = l;
                changed = true;
            }
        }
        let mut sums = vec![vec![0.0; dim]; k];
        let mut counts = vec![0usize; k];
        for (p, &l) in points.iter().zip(&labels) {
            counts[l] += 1;
            for d in 0..dim {
                sums[l][d] += p[d];
            }
        }
        for c in 0..k {
            if counts[c] > 0 {
                centroids[c] = sums[c].iter().map(|s| s / counts[c] as f64).collect();
            }
        }
        if !changed {
            break;
        }
    }
    let inertia = points.iter().zip(&labels).map(|(p, &l)| dist2(p, &centroids[l])).sum();
    Clustering { labels, centroids, inertia }
}

/// Best of `restarts` k-means runs (lowest inertia). `points` must not be empty, `k >= 1`.
pub fn kmeans(points: &[Vec<f64>], k: usize, restarts: usize, rng: &mut ChaCha8Rng) -> Clustering {
    let k = k.clamp(1, points.len());
    (0..restarts.max(1))
        .map(|_| run_once(points, k, rng))
        .fold(None::<Clustering>, |best, c| match best {
            Some(b) if b.inertia <= c.inertia => Some(b),
            _ => Some(c),
        })
        .expect("at least one restart")
}

/// Mean silhouette coefficient of a labelling (−1..1, higher is better separated).
pub fn silhouette(points: &[Vec<f64>], labels: &[usize], k: usize) -> f64 {
    let n = points.len();
    if k < 2 || n < 3 {
        return 0.0;
    }
    let mut total = 0.0;
    for i in 0..n {
        let mut sum = vec![0.0; k];
        let mut cnt = vec![0usize; k];
        for j in 0..n {
            if i != j {
                sum[labels[j]] += dist2(&points[i], &points[j]).sqrt();
                cnt[labels[j]] += 1;
            }
        }
        let own = labels[i];
        if cnt[own] == 0 {
            continue;
        }
        let a = sum[own] / cnt[own] as f64;
        let b = (0..k)
            .filter(|&c| c != own && cnt[c] > 0)
            .map(|c| sum[c] / cnt[c] as f64)
            .fold(f64::INFINITY, f64::min);
        if b.is_finite() {
            total += (b - a) / a.max(b);
        }
    }
    total / n as f64
}

/// Chooses k in `k_range` by the largest silhouette; returns (k, clustering, scores).
pub fn choose_k(
    points: &[Vec<f64>],
    k_range: std::ops::RangeInclusive<usize>,
    restarts: usize,
    rng: &mut ChaCha8Rng,
) -> (usize, Clustering, Vec<(usize, f64)>) {
    let mut scores = Vec::new();
    let mut best: Option<(usize, Clustering, f64)> = None;
    for k in k_range {
        if k > points.len() {
            break;
        }
        let c = kmeans(points, k, restarts, rng);
        let s = silhouette(points, &c.labels, k);
        scores.push((k, s));
        if best.as_ref().is_none_or(|b| s > b.2) {
            best = Some((k, c, s));
        }
    }
    let (k, c, _) = best.unwrap_or_else(|| (1, kmeans(points, 1, 1, rng), 0.0));
    (k, c, scores)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn finds_three_blobs() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let centres = [[0.0, 0.0], [5.0, 5.0], [-5.0, 5.0]];
        let pts: Vec<Vec<f64>> = (0..90)
            .map(|i| {
                let c = centres[i % 3];
                vec![c[0] + rng.gen_range(-0.5..0.5), c[1] + rng.gen_range(-0.5..0.5)]
            })
            .collect();
        let (k, c, _) = choose_k(&pts, 2..=6, 5, &mut rng);
        assert_eq!(k, 3);
        for i in 0..90 {
            assert_eq!(c.labels[i], c.labels[i % 3]);
        }
    }
}
