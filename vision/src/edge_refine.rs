//! Corner refinement by fitting the marker's four outer edges ("edge_fit"): along each side,
//! grey-level profiles across the edge locate it to a fraction of a pixel with the area
//! method (the edge sits where the integrated dark-to-light transition says, which is exact for
//! an ideal area-sampled step and unbiased under symmetric blur); a total-least-squares line
//! through those points per side, and the corners are the intersections of adjacent lines.
//! OpenCV's `cornerSubPix` on the L-shaped outer corners of a marker is biased by up to ~0.3 px
//! depending on the sub-pixel phase of the edges (measured on rendered markers); this is not.

use nalgebra::{Matrix2, Point2, Vector2};

/// A borrowed 8-bit grey image.
pub struct GrayView<'a> {
    pub data: &'a [u8],
    pub width: usize,
    pub height: usize,
    pub stride: usize,
}

impl GrayView<'_> {
    /// Bilinear sample at (x, y), pixel centres at integers; `None` outside.
    fn sample(&self, x: f64, y: f64) -> Option<f64> {
        if x < 0.0 || y < 0.0 || x > (self.width - 1) as f64 || y > (self.height - 1) as f64 {
            return None;
        }
        let (x0, y0) = (x.floor() as usize, y.floor() as usize);
        let (x1, y1) = ((x0 + 1).min(self.width - 1), (y0 + 1).min(self.height - 1));
        let (fx, fy) = (x - x0 as f64, y - y0 as f64);
        let p = |xx: usize, yy: usize| self.data[yy * self.stride + xx] as f64;
        Some(
            (p(x0, y0) * (1.0 - fx) + p(x1, y0) * fx) * (1.0 - fy)
                + (p(x0, y1) * (1.0 - fx) + p(x1, y1) * fx) * fy,
        )
    }
}

/// Sub-pixel point on the edge through `p` with outward normal `n`, profile half-length `half`.
fn edge_point(img: &GrayView, p: Point2<f64>, n: Vector2<f64>, half: f64) -> Option<Point2<f64>> {
    const STEP: f64 = 0.1;
    let steps = (2.0 * half / STEP).round() as usize;
    let mut v = Vec::with_capacity(steps + 1);
    for i in 0..=steps {
        let s = -half + i as f64 * STEP;
        let q = p + n * s;
        v.push(img.sample(q.x, q.y)?);
    }
    // Levels from the profile's ends (inside dark, outside light), a quarter of it each.
    let k = (steps / 4).max(1);
    let inner = v[..k].iter().sum::<f64>() / k as f64;
    let outer = v[steps + 1 - k..].iter().sum::<f64>() / k as f64;
    if outer - inner < 25.0 {
        return None; // no clear dark-to-light edge here (occlusion, glare, wrong side)
    }
    // Area method: the light fraction integrated over [-half, half] equals half - e.
    let f = |x: f64| ((x - inner) / (outer - inner)).clamp(-0.2, 1.2);
    let mut area = 0.0;
    for i in 0..steps {
        area += 0.5 * (f(v[i]) + f(v[i + 1])) * STEP;
    }
    let e = half - area;
    if e.abs() > half * 0.8 {
        return None;
    }
    Some(p + n * e)
}

/// Total-least-squares line through points: (a point on it, unit direction).
fn fit_line(points: &[Point2<f64>]) -> Option<(Point2<f64>, Vector2<f64>)> {
    if points.len() < 4 {
        return None;
    }
    let c = points.iter().map(|p| p.coords).sum::<Vector2<f64>>() / points.len() as f64;
    let mut cov = Matrix2::zeros();
    for p in points {
        let d = p.coords - c;
        cov += d * d.transpose();
    }
    let eig = cov.symmetric_eigen();
    let i = if eig.eigenvalues[0] > eig.eigenvalues[1] { 0 } else { 1 };
    Some((Point2::from(c), eig.eigenvectors.column(i).into_owned()))
}

fn intersect(a: &(Point2<f64>, Vector2<f64>), b: &(Point2<f64>, Vector2<f64>)) -> Option<Point2<f64>> {
    let m = Matrix2::new(a.1.x, -b.1.x, a.1.y, -b.1.y);
    let t = m.try_inverse()? * (b.0 - a.0);
    Some(a.0 + a.1 * t.x)
}

/// Refine the 4 corners (OpenCV order) of a marker with `cells` cells per side (bits + 2).
/// Returns `None` when an edge cannot be measured (the caller keeps OpenCV's corners).
pub fn refine_corners(img: &GrayView, corners: &[Point2<f64>; 4], cells: usize) -> Option<[Point2<f64>; 4]> {
    let mut cur = *corners;
    for _pass in 0..2 {
        let centre = Point2::from(cur.iter().map(|p| p.coords).sum::<Vector2<f64>>() / 4.0);
        let mut lines = Vec::with_capacity(4);
        for k in 0..4 {
            let (a, b) = (cur[k], cur[(k + 1) % 4]);
            let len = (b - a).norm();
            if len < 8.0 {
                return None;
            }
            let dir = (b - a) / len;
            let mut n = Vector2::new(-dir.y, dir.x);
            if n.dot(&(a + (b - a) * 0.5 - centre)) < 0.0 {
                n = -n;
            }
            // Stay inside the black border cell and the white quiet zone of one cell.
            let half = (0.45 * len / cells as f64).clamp(1.0, 4.0);
            let samples = ((len * 0.7) as usize).clamp(6, 60);
            let pts: Vec<Point2<f64>> = (0..samples)
                .filter_map(|j| {
                    let t = 0.15 + 0.7 * j as f64 / (samples - 1) as f64;
                    edge_point(img, a + (b - a) * t, n, half)
                })
                .collect();
            if pts.len() < samples / 2 {
                return None;
            }
            lines.push(fit_line(&pts)?);
        }
        let mut next = cur;
        for (k, c) in next.iter_mut().enumerate() {
            *c = intersect(&lines[(k + 3) % 4], &lines[k])?;
        }
        if next.iter().zip(corners.iter()).any(|(a, b)| (a - b).norm() > 3.0) {
            return None;
        }
        cur = next;
    }
    Some(cur)
}
