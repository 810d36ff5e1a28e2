//! A trained UKR manifold and its evaluation: `f(x)` at a latent (periodic latent time, latent
//! radius), its Jacobian, the latent radius of a real radius and the latent time of a
//! demonstration phase (the tables training leaves behind), and the reconstruction error of
//! the training postures. The regression and its kernel are described in [`super`].
//!
//! The inverse mapping `g(y) = argmin_x ||y - f(x)||^2` starts at the latent of the nearest
//! training posture and runs Levenberg-Marquardt on the two latent coordinates.

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use super::config::UkrConfig;
use crate::hand::posture::{HandPosture, N_JOINTS};

/// A trained manifold. `y` holds the training postures row by row (rad).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UkrManifold {
    pub joint_names: Vec<String>,
    pub dim: usize,
    pub h_t_rad: f64,
    pub h_r_m: f64,
    /// (latent time rad, latent radius m) per training posture.
    pub latents: Vec<[f64; 2]>,
    /// Kernel weight of each training posture (mean 1): `f(x) = sum_i w_i y_i K_i / sum_j w_j K_j`.
    pub weights: Vec<f64>,
    pub y: Vec<f64>,
    /// Sequence id and real radius (m) of each training posture.
    pub point_seq: Vec<u32>,
    pub point_radius_m: Vec<f64>,
    /// (real radius m, mean latent radius m) of each distinct training radius, sorted: the
    /// latent radius of a real radius interpolates this table piecewise linearly
    /// (extrapolating the end segments).
    pub radius_table: Vec<[f64; 2]>,
    /// Latent time at phases `2 pi k / len` of the demonstrations' own timing (their sample
    /// index), averaged over the sequences: walking the phase uniformly reproduces the
    /// demonstrated timing, walking latent time uniformly would not (latents bunch up).
    pub phase_table: Vec<f64>,
    pub config: UkrConfig,
    /// LOO error (mean squared, rad^2) at the start and the end of training.
    pub loo_initial: f64,
    pub loo_final: f64,
    #[serde(skip)]
    pub(super) cache: Vec<[f64; 4]>,
}

impl UkrManifold {
    pub(super) fn build_cache(&mut self) {
        self.cache =
            self.latents.iter().zip(&self.weights).map(|(x, w)| [x[0].cos(), x[0].sin(), x[1], *w]).collect();
    }

    /// Per training sequence: (real radius m, mean latent radius m), in sequence order.
    pub fn sequence_radii(&self) -> Vec<(u32, f64, f64)> {
        let mut out: Vec<(u32, f64, f64, usize)> = Vec::new();
        for i in 0..self.latents.len() {
            match out.iter_mut().find(|o| o.0 == self.point_seq[i]) {
                Some(o) => {
                    o.2 += self.latents[i][1];
                    o.3 += 1;
                }
                None => out.push((self.point_seq[i], self.point_radius_m[i], self.latents[i][1], 1)),
            }
        }
        out.into_iter().map(|(s, r, sum, n)| (s, r, sum / n as f64)).collect()
    }

    /// The latent radius for a real cap radius (piecewise linear through the training radii's
    /// mean latent radii; the identity offset by the one radius if there is only one).
    pub fn latent_radius_for(&self, radius_m: f64) -> f64 {
        let t = &self.radius_table;
        match t.len() {
            0 => radius_m,
            1 => radius_m + t[0][1] - t[0][0],
            n => {
                let k = t.iter().position(|p| p[0] > radius_m).unwrap_or(n).clamp(1, n - 1);
                let (a, b) = (t[k - 1], t[k]);
                a[1] + (radius_m - a[0]) * (b[1] - a[1]) / (b[0] - a[0])
            }
        }
    }

    /// The latent time of demonstration phase `phase_rad` (one cycle = 2 pi), through
    /// [`Self::phase_table`] (periodic linear interpolation; identity without a table).
    pub fn time_at_phase(&self, phase_rad: f64) -> f64 {
        let n = self.phase_table.len();
        if n == 0 {
            return phase_rad;
        }
        let turns = (phase_rad / TAU).floor();
        let u = (phase_rad - turns * TAU) / TAU * n as f64;
        let k = (u.floor() as usize).min(n - 1);
        let w = u - k as f64;
        let a = self.phase_table[k];
        let mut b = self.phase_table[(k + 1) % n];
        if k + 1 == n {
            b += TAU;
        }
        turns * TAU + a + w * (b - a)
    }

    /// Number of training postures.
    pub fn len(&self) -> usize {
        self.latents.len()
    }
    pub fn is_empty(&self) -> bool {
        self.latents.is_empty()
    }

    /// `f(x)` into `out` (length `dim`); does not allocate.
    pub fn eval_into(&self, t_rad: f64, r_m: f64, out: &mut [f64]) {
        let (c, s) = (t_rad.cos(), t_rad.sin());
        let it2 = 1.0 / (self.h_t_rad * self.h_t_rad);
        let ir2 = 0.5 / (self.h_r_m * self.h_r_m);
        out.iter_mut().for_each(|v| *v = 0.0);
        let mut sum = 0.0;
        let mut nearest = (f64::INFINITY, 0);
        for (i, p) in self.cache.iter().enumerate() {
            let dr = r_m - p[2];
            let a = (1.0 - (c * p[0] + s * p[1])) * it2 + dr * dr * ir2;
            if a < nearest.0 {
                nearest = (a, i);
            }
            if a > 30.0 {
                continue;
            }
            let k = (-a).exp() * p[3];
            sum += k;
            let yi = &self.y[i * self.dim..(i + 1) * self.dim];
            for (o, v) in out.iter_mut().zip(yi) {
                *o += k * v;
            }
        }
        if sum < 1e-200 {
            // Far from every latent: the Nadaraya-Watson limit is the nearest one's posture.
            out.copy_from_slice(&self.y[nearest.1 * self.dim..(nearest.1 + 1) * self.dim]);
            return;
        }
        for o in out.iter_mut() {
            *o /= sum;
        }
    }

    /// `f(x)` as a posture (rad).
    pub fn eval(&self, t_rad: f64, r_m: f64) -> HandPosture {
        let mut q = [0.0; N_JOINTS];
        self.eval_into(t_rad, r_m, &mut q);
        HandPosture::new(q)
    }

    /// `f(x)` and its derivatives with respect to t and r.
    fn eval_with_jacobian(&self, t_rad: f64, r_m: f64) -> (Vec<f64>, Vec<[f64; 2]>) {
        let (c, s) = (t_rad.cos(), t_rad.sin());
        let it2 = 1.0 / (self.h_t_rad * self.h_t_rad);
        let ir2 = 1.0 / (self.h_r_m * self.h_r_m);
        let d = self.dim;
        let mut f = vec![0.0; d];
        let mut sum = 0.0;
        let mut ks = Vec::with_capacity(self.cache.len());
        for p in &self.cache {
            let dr = r_m - p[2];
            let a = (1.0 - (c * p[0] + s * p[1])) * it2 + 0.5 * dr * dr * ir2;
            let k = (-a).exp() * p[3];
            ks.push(k);
            sum += k;
        }
        let sum = sum.max(1e-300);
        for (i, k) in ks.iter().enumerate() {
            for q in 0..d {
                f[q] += k * self.y[i * d + q] / sum;
            }
        }
        let mut jac = vec![[0.0; 2]; d];
        for (i, (k, p)) in ks.iter().zip(&self.cache).enumerate() {
            let dlog_t = -(s * p[0] - c * p[1]) * it2;
            let dlog_r = -(r_m - p[2]) * ir2;
            for q in 0..d {
                let w = k * (self.y[i * d + q] - f[q]) / sum;
                jac[q][0] += w * dlog_t;
                jac[q][1] += w * dlog_r;
            }
        }
        (f, jac)
    }

    /// The inverse mapping `g(y)`: the latent (t in [0, 2 pi), r) whose posture is closest to
    /// `y`, from the nearest training posture's latent.
    pub fn inverse(&self, y: &HandPosture) -> [f64; 2] {
        let d = self.dim;
        let nearest = (0..self.len())
            .min_by(|&a, &b| {
                let da: f64 = (0..d).map(|q| (self.y[a * d + q] - y.q_rad[q]).powi(2)).sum();
                let db: f64 = (0..d).map(|q| (self.y[b * d + q] - y.q_rad[q]).powi(2)).sum();
                da.total_cmp(&db)
            })
            .unwrap_or(0);
        let mut x = self.latents.get(nearest).copied().unwrap_or([0.0, 0.0]);
        let cost = |f: &[f64]| -> f64 { (0..d).map(|q| (f[q] - y.q_rad[q]).powi(2)).sum() };
        let (mut f, mut jac) = self.eval_with_jacobian(x[0], x[1]);
        let mut c0 = cost(&f);
        let mut mu = 1e-3;
        // Scale r so that both coordinates are comparable to their bandwidths.
        let scale = [1.0 / self.h_t_rad, 1.0 / self.h_r_m];
        for _ in 0..100 {
            let mut a = [[0.0; 2]; 2];
            let mut b = [0.0; 2];
            for q in 0..d {
                let jq = [jac[q][0] / scale[0], jac[q][1] / scale[1]];
                let e = f[q] - y.q_rad[q];
                for u in 0..2 {
                    b[u] -= jq[u] * e;
                    for v in 0..2 {
                        a[u][v] += jq[u] * jq[v];
                    }
                }
            }
            let tr = (a[0][0] + a[1][1]).max(1e-300);
            let (a00, a11) = (a[0][0] + mu * tr, a[1][1] + mu * tr);
            let det = a00 * a11 - a[0][1] * a[1][0];
            if det.abs() < 1e-300 {
                break;
            }
            let dz = [(a11 * b[0] - a[0][1] * b[1]) / det, (a00 * b[1] - a[1][0] * b[0]) / det];
            let cand = [x[0] + dz[0] / scale[0], x[1] + dz[1] / scale[1]];
            let (fc, jc) = self.eval_with_jacobian(cand[0], cand[1]);
            let cc = cost(&fc);
            if cc < c0 {
                let done = c0 - cc < 1e-14 * (1.0 + c0);
                x = cand;
                f = fc;
                jac = jc;
                c0 = cc;
                mu = (mu / 3.0).max(1e-9);
                if done {
                    break;
                }
            } else {
                mu *= 4.0;
                if mu > 1e6 {
                    break;
                }
            }
        }
        [x[0].rem_euclid(TAU), x[1]]
    }

    /// Root mean squared reconstruction error of the training postures (rad): with each
    /// posture's own term (`leave_one_out = false`) or without it.
    pub fn reconstruction_rmse_rad(&self, leave_one_out: bool) -> f64 {
        let d = self.dim;
        let n = self.len();
        let it2 = 1.0 / (self.h_t_rad * self.h_t_rad);
        let ir2 = 0.5 / (self.h_r_m * self.h_r_m);
        let mut total = 0.0;
        let mut f = vec![0.0; d];
        for i in 0..n {
            if leave_one_out {
                f.iter_mut().for_each(|v| *v = 0.0);
                let mut sum = 0.0;
                for (j, p) in self.cache.iter().enumerate() {
                    if j == i {
                        continue;
                    }
                    let dr = self.cache[i][2] - p[2];
                    let a = (1.0 - (self.cache[i][0] * p[0] + self.cache[i][1] * p[1])) * it2 + dr * dr * ir2;
                    let k = (-a).exp() * p[3];
                    sum += k;
                    for q in 0..d {
                        f[q] += k * self.y[j * d + q];
                    }
                }
                f.iter_mut().for_each(|v| *v /= sum.max(1e-300));
            } else {
                self.eval_into(self.latents[i][0], self.latents[i][1], &mut f);
            }
            total += (0..d).map(|q| (f[q] - self.y[i * d + q]).powi(2)).sum::<f64>();
        }
        (total / (n * d) as f64).sqrt()
    }
}
