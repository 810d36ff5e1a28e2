//! Training a UKR manifold on demonstration sequences ([`UkrManifold::train`]).
//!
//! Latents start per sequence: radius = the sequence's real radius (metres), times by a time
//! registration of all sequences against each other ([`crate::hand::registration`]: DTW on joint
//! velocities, averaged over the other sequences, smoothed), so that like postures of
//! different demonstrators start at like latent times ([`UkrConfig::register_times`];
//! otherwise equally spaced over one period).
//!
//! Training minimises the leave-one-out (LOO) reconstruction error `R(X) = 1/N sum_i ||y_i -
//! f_{-i}(x_i)||^2` plus structure terms: each sequence's radius coordinates are pulled to
//! their mean; each sequence's latent times stay ordered (every step, the wrap-around one
//! included, at least half its initial step) and near their initial steps (a quadratic term,
//! so that one sequence spans one period and keeps its registered timing); neighbouring
//! radius groups keep their order at least half their real spacing apart.
//!
//! Bandwidths come from a grid at the initial latents: plain LOO always prefers the narrowest
//! radius kernel (the other sequences of the same radius explain each posture) and a time
//! kernel that smooths the training postures' noise, so `(h_t, h_r)` is the pair that best
//! reconstructs the interior radii from the other radii alone (by LOO if there are fewer than
//! three radii); `h_t` is chosen again halfway, by the same criterion. The first half runs with
//! a wider radius kernel (coarse to fine) so that the radius groups align their latent times
//! with each other. With a free radius coordinate, its mean and spread are held at their
//! initial values after every step (LOO alone would spread the groups apart without bound).
//! The optimiser is iRprop- with the analytic gradient (checked against finite differences in
//! the tests): Rprop rather than L-BFGS (argmin) because the gradient scales of the latents
//! differ by orders of magnitude and change abruptly with the hinge terms, Rprop only uses
//! signs, needs no line search, is what the UKR literature uses, and adds no dependency.
//!
//! The latent radius ([`UkrConfig::radius_latents`]) is by default one free coordinate per
//! real radius, shared by all its sequences: they stay together in radius exactly, and the
//! radii may move relative to each other. Free per-posture radii (the seed's choice) let LOO
//! use the radius to tell the demonstrators apart: each radius's sequences spread over
//! millimetres of latent radius, and the manifold generalises worse to unseen radii
//! (`docs/hand.md`). `Fixed` keeps the real radii and learns the latent times only.
//!
//! After training, latent time 0 is put at the sequences' mean start, and a phase table maps
//! the demonstrations' own timing (phase = sample index over one cycle) to latent time, so
//! that walking the phase uniformly reproduces the demonstrated timing.

use std::f64::consts::TAU;

use super::config::{RadiusLatents, UkrConfig};
use super::manifold::UkrManifold;
use super::wrap_pi;
use crate::hand::demos::DemoSet;
use crate::hand::error::HandError;
use crate::hand::posture::{JOINT_NAMES, N_JOINTS};
use crate::hand::registration;

/// A progress report during training: iteration, total, current cost.
pub type Progress<'a> = &'a mut dyn FnMut(usize, usize, f64);

pub(super) struct Sequences {
    /// Point indices of each sequence, in time order.
    members: Vec<Vec<usize>>,
    /// Point indices of each distinct real radius, by increasing radius, with that radius.
    radius_groups: Vec<(f64, Vec<usize>)>,
    /// Per sequence, the initial latent time step from each member to the next (the last one
    /// wraps around to the first): what the spacing and order terms keep.
    nominal_steps: Vec<Vec<f64>>,
}

impl Sequences {
    fn new(members: Vec<Vec<usize>>, radius_m: &[f64], x0: &[[f64; 2]]) -> Self {
        let mut radius_groups: Vec<(f64, Vec<usize>)> = Vec::new();
        for (i, &r) in radius_m.iter().enumerate() {
            match radius_groups.iter_mut().find(|g| (g.0 - r).abs() < 1e-9) {
                Some(g) => g.1.push(i),
                None => radius_groups.push((r, vec![i])),
            }
        }
        radius_groups.sort_by(|a, b| a.0.total_cmp(&b.0));
        let nominal_steps = members
            .iter()
            .map(|m| {
                let len = m.len();
                (0..len)
                    .map(|k| x0[m[(k + 1) % len]][0] - x0[m[k]][0] + if k + 1 == len { TAU } else { 0.0 })
                    .collect()
            })
            .collect();
        Self { members, radius_groups, nominal_steps }
    }
}

/// The training objective's weighted LOO kernel at latents `x` (`n x n`, row-major, zero
/// diagonal): `k[i][j] = w[j] exp(-(1 - cos(t_i - t_j)) / h_t^2 - (r_i - r_j)^2 / (2 h_r^2))`.
/// Row i reconstructs posture i; contributor j enters with its weight.
pub fn fill_kernel(k: &mut [f64], x: &[[f64; 2]], w: &[f64], h_t_rad: f64, h_r_m: f64) {
    let n = x.len();
    let (it2, ir2) = (1.0 / (h_t_rad * h_t_rad), 0.5 / (h_r_m * h_r_m));
    let cs: Vec<(f64, f64)> = x.iter().map(|p| (p[0].cos(), p[0].sin())).collect();
    for i in 0..n {
        k[i * n + i] = 0.0;
        for j in (i + 1)..n {
            let dr = x[i][1] - x[j][1];
            let a = (1.0 - (cs[i].0 * cs[j].0 + cs[i].1 * cs[j].1)) * it2 + dr * dr * ir2;
            let kij = (-a).exp();
            k[i * n + j] = kij * w[j];
            k[j * n + i] = kij * w[i];
        }
    }
}

/// Cost pieces and gradient for the current latents.
pub(super) struct Objective<'a> {
    y: &'a [f64],
    dim: usize,
    n: usize,
    h_t: f64,
    h_r: f64,
    seqs: &'a Sequences,
    /// Kernel weight of each posture as a contributor.
    w: &'a [f64],
    lambda_radius: f64,
    lambda_order: f64,
    lambda_spacing: f64,
    k: Vec<f64>,
    f: Vec<f64>,
    e: Vec<f64>,
}

impl<'a> Objective<'a> {
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        y: &'a [f64],
        dim: usize,
        h_t: f64,
        h_r: f64,
        seqs: &'a Sequences,
        w: &'a [f64],
        cfg: &UkrConfig,
    ) -> Self {
        let n = y.len() / dim;
        Self {
            y,
            dim,
            n,
            h_t,
            h_r,
            seqs,
            w,
            lambda_radius: cfg.lambda_radius,
            lambda_order: cfg.lambda_order,
            lambda_spacing: cfg.lambda_spacing,
            k: vec![0.0; n * n],
            f: vec![0.0; n * dim],
            e: vec![0.0; n * dim],
        }
    }

    /// LOO error only (no gradient, no structure terms).
    pub(super) fn loo(&mut self, x: &[[f64; 2]]) -> f64 {
        self.kernel(x);
        self.reconstruct()
    }

    fn kernel(&mut self, x: &[[f64; 2]]) {
        fill_kernel(&mut self.k, x, self.w, self.h_t, self.h_r);
    }

    /// From `self.k`: `f`, `e` and the LOO error. Returns the mean squared error.
    fn reconstruct(&mut self) -> f64 {
        let (n, d) = (self.n, self.dim);
        let mut total = 0.0;
        for i in 0..n {
            let row = &self.k[i * n..(i + 1) * n];
            let s: f64 = row.iter().sum::<f64>().max(1e-300);
            let fi = &mut self.f[i * d..(i + 1) * d];
            fi.iter_mut().for_each(|v| *v = 0.0);
            for (j, &kij) in row.iter().enumerate() {
                if kij < 1e-14 {
                    continue;
                }
                let yj = &self.y[j * d..(j + 1) * d];
                for (a, b) in fi.iter_mut().zip(yj) {
                    *a += kij * b;
                }
            }
            for v in fi.iter_mut() {
                *v /= s;
            }
            for c in 0..d {
                let e = self.f[i * d + c] - self.y[i * d + c];
                self.e[i * d + c] = e;
                total += e * e;
            }
        }
        total / n as f64
    }

    /// Mean squared error of reconstructing the postures of the `interior` radii from the
    /// postures of the other radii only (uses `self.k` from the last [`Self::loo`]).
    fn cross_radius_error(&self, radius_m: &[f64], interior: &[f64]) -> f64 {
        let (n, d) = (self.n, self.dim);
        let mut total = 0.0;
        let mut count = 0usize;
        let mut f = vec![0.0; d];
        for i in 0..n {
            if !interior.iter().any(|r| (r - radius_m[i]).abs() < 1e-9) {
                continue;
            }
            f.iter_mut().for_each(|v| *v = 0.0);
            let mut s = 0.0;
            for j in 0..n {
                if (radius_m[j] - radius_m[i]).abs() < 1e-9 {
                    continue;
                }
                let k = self.k[i * n + j];
                s += k;
                for c in 0..d {
                    f[c] += k * self.y[j * d + c];
                }
            }
            let s = s.max(1e-300);
            total += (0..d).map(|c| (f[c] / s - self.y[i * d + c]).powi(2)).sum::<f64>();
            count += 1;
        }
        total / count.max(1) as f64
    }

    /// Total cost and its gradient with respect to the latents.
    pub(super) fn cost_grad(&mut self, x: &[[f64; 2]], grad: &mut [[f64; 2]]) -> f64 {
        let (n, d) = (self.n, self.dim);
        self.kernel(x);
        let loo = self.reconstruct();
        // g_i = (2/N) / S_i; dR/dK_ij (row i) = g_i (e_i . y_j - e_i . f_i).
        let mut g = vec![0.0; n];
        let mut q = vec![0.0; n];
        for i in 0..n {
            let s: f64 = self.k[i * n..(i + 1) * n].iter().sum::<f64>().max(1e-300);
            g[i] = 2.0 / (n as f64 * s);
            q[i] = (0..d).map(|c| self.e[i * d + c] * self.f[i * d + c]).sum();
        }
        let (it2, ir2) = (1.0 / (self.h_t * self.h_t), 1.0 / (self.h_r * self.h_r));
        let cs: Vec<(f64, f64)> = x.iter().map(|p| (p[0].cos(), p[0].sin())).collect();
        grad.iter_mut().for_each(|v| *v = [0.0; 2]);
        for i in 0..n {
            let ei = &self.e[i * d..(i + 1) * d];
            for j in (i + 1)..n {
                let (kij, kji) = (self.k[i * n + j], self.k[j * n + i]);
                if kij < 1e-14 && kji < 1e-14 {
                    continue;
                }
                let yj = &self.y[j * d..(j + 1) * d];
                let yi = &self.y[i * d..(i + 1) * d];
                let ej = &self.e[j * d..(j + 1) * d];
                let mut pij = 0.0;
                let mut pji = 0.0;
                for c in 0..d {
                    pij += ei[c] * yj[c];
                    pji += ej[c] * yi[c];
                }
                let w = kij * g[i] * (pij - q[i]) + kji * g[j] * (pji - q[j]);
                let sin_ij = cs[i].1 * cs[j].0 - cs[i].0 * cs[j].1;
                let dt = w * sin_ij * it2;
                let dr = w * (x[i][1] - x[j][1]) * ir2;
                grad[i][0] -= dt;
                grad[j][0] += dt;
                grad[i][1] -= dr;
                grad[j][1] += dr;
            }
        }
        let nf = n as f64;
        let mut structure = 0.0;
        for (m, steps) in self.seqs.members.iter().zip(&self.seqs.nominal_steps) {
            let mean_r = m.iter().map(|&i| x[i][1]).sum::<f64>() / m.len() as f64;
            for &i in m {
                let dr = (x[i][1] - mean_r) * ir2.sqrt();
                structure += self.lambda_radius / nf * dr * dr;
                grad[i][1] += 2.0 * self.lambda_radius / nf * (x[i][1] - mean_r) * ir2;
            }
            let len = m.len();
            for k in 0..len {
                let (a, b) = (m[k], m[(k + 1) % len]);
                let step = x[b][0] - x[a][0] + if k + 1 == len { TAU } else { 0.0 };
                let nominal = steps[k];
                let delta = 0.5 * nominal;
                let dev = (step - nominal) / nominal;
                structure += self.lambda_spacing / nf * dev * dev;
                let dspace = 2.0 * self.lambda_spacing / nf * dev / nominal;
                grad[b][0] += dspace;
                grad[a][0] -= dspace;
                let short = delta - step;
                if short > 0.0 {
                    structure += self.lambda_order / nf * (short / delta).powi(2);
                    let dstep = -2.0 * self.lambda_order / nf * short / (delta * delta);
                    grad[b][0] += dstep;
                    grad[a][0] -= dstep;
                }
            }
        }
        // Neighbouring radius groups keep their order, at least half their real spacing apart.
        let means: Vec<f64> = self
            .seqs
            .radius_groups
            .iter()
            .map(|g| g.1.iter().map(|&i| x[i][1]).sum::<f64>() / g.1.len() as f64)
            .collect();
        for k in 1..means.len() {
            let (lo, hi) = (&self.seqs.radius_groups[k - 1], &self.seqs.radius_groups[k]);
            let margin = 0.5 * (hi.0 - lo.0);
            let short = margin - (means[k] - means[k - 1]);
            if short > 0.0 && margin > 0.0 {
                structure += self.lambda_order * (short / margin).powi(2);
                let d = -2.0 * self.lambda_order * short / (margin * margin);
                for &i in &hi.1 {
                    grad[i][1] += d / hi.1.len() as f64;
                }
                for &i in &lo.1 {
                    grad[i][1] -= d / lo.1.len() as f64;
                }
            }
        }
        loo + structure
    }
}

/// Training postures, initial latents, sequence ids, radii and sequence structure.
type Flat = (Vec<f64>, Vec<[f64; 2]>, Vec<u32>, Vec<f64>, Sequences);

pub(super) fn flatten(set: &DemoSet, cfg: &UkrConfig) -> Flat {
    let registered =
        cfg.register_times.then(|| registration::register(set, cfg.registration_smoothing_cycles));
    let mut y = Vec::with_capacity(set.len() * N_JOINTS);
    let mut x = Vec::new();
    let mut seq = Vec::new();
    let mut rad = Vec::new();
    let mut members = Vec::new();
    for (si, s) in set.sequences.iter().enumerate() {
        let n = s.postures.len();
        let mut m = Vec::with_capacity(n);
        for (k, p) in s.postures.iter().enumerate() {
            m.push(x.len());
            y.extend_from_slice(&p.q_rad);
            let t = registered.as_ref().map_or(TAU * k as f64 / n as f64, |r| r[si][k]);
            x.push([t, s.radius_m]);
            seq.push(s.seq);
            rad.push(s.radius_m);
        }
        members.push(m);
    }
    let seqs = Sequences::new(members, &rad, &x);
    (y, x, seq, rad, seqs)
}

/// Kernel weights (mean 1): with `balance`, each posture's share of its sequence's initial
/// latent period (half the steps to its neighbours), scaled so that every sequence weighs the
/// same in total; otherwise 1.
fn posture_weights(seqs: &Sequences, n: usize, balance: bool) -> Vec<f64> {
    let mut w = vec![1.0; n];
    if balance && !seqs.members.is_empty() {
        let per_sequence = n as f64 / seqs.members.len() as f64;
        for (m, steps) in seqs.members.iter().zip(&seqs.nominal_steps) {
            let len = m.len();
            for k in 0..len {
                w[m[k]] = 0.5 * (steps[k] + steps[(k + len - 1) % len]) / TAU * per_sequence;
            }
        }
    }
    w
}

impl UkrManifold {
    /// Trains a manifold on a demonstration set. `progress` sees every iteration.
    pub fn train(set: &DemoSet, cfg: &UkrConfig, progress: Progress<'_>) -> Result<Self, HandError> {
        if set.sequences.iter().any(|s| s.postures.len() < 3) || set.sequences.is_empty() {
            return Err(HandError::Invalid("UKR training needs sequences of at least 3 postures".into()));
        }
        if cfg.time_bandwidths_rad.is_empty()
            || cfg.radius_bandwidths_m.is_empty()
            || cfg.time_bandwidths_rad.iter().chain(&cfg.radius_bandwidths_m).any(|h| h.is_nan() || *h <= 0.0)
        {
            return Err(HandError::Invalid("UKR bandwidths must be positive and non-empty".into()));
        }
        let (y, mut x, point_seq, point_radius_m, seqs) = flatten(set, cfg);
        let weights = posture_weights(&seqs, x.len(), cfg.balance_sequences);
        let unstructured =
            UkrConfig { lambda_radius: 0.0, lambda_order: 0.0, lambda_spacing: 0.0, ..cfg.clone() };
        let mut radii: Vec<f64> = point_radius_m.clone();
        radii.sort_by(f64::total_cmp);
        radii.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        let interior: Vec<f64> =
            if radii.len() >= 3 { radii[1..radii.len() - 1].to_vec() } else { Vec::new() };
        // (h_t, h_r, LOO, cross-radius error)
        // Plain LOO always prefers the narrowest radius bandwidth (other sequences of the same
        // radius explain each posture) and a time bandwidth that smooths the noise of the
        // training postures, so both are chosen by how well the interior radii are
        // reconstructed from the other radii alone: a manifold is for radii it has not seen.
        // Without interior radii, by LOO. `score` gives (LOO, that criterion).
        let by_cross = !interior.is_empty();
        let score = |h_t: f64, h_r: f64, x: &[[f64; 2]]| {
            let mut o = Objective::new(&y, N_JOINTS, h_t, h_r, &seqs, &weights, &unstructured);
            let loo = o.loo(x);
            (loo, if by_cross { o.cross_radius_error(&point_radius_m, &interior) } else { loo })
        };
        let mut grid = Vec::new();
        for &h_t in &cfg.time_bandwidths_rad {
            for &h_r in &cfg.radius_bandwidths_m {
                let (loo, criterion) = score(h_t, h_r, &x);
                grid.push((h_t, h_r, loo, criterion));
            }
        }
        let (loo_initial, h_t, h_r) =
            grid.iter().min_by(|a, b| a.3.total_cmp(&b.3)).map(|g| (g.2, g.0, g.1)).expect("non-empty grid");
        let mut h_t = h_t;
        // Coarse to fine: the first half runs with a wide radius kernel so that the radius
        // groups align their latent times with each other (with the narrow one they barely
        // interact, and a time offset between neighbouring radii blurs every radius between).
        let h_r_coarse = cfg.coarse_radius_factor.max(1.0) * h_r;
        let mut obj = Objective::new(&y, N_JOINTS, h_t, h_r_coarse, &seqs, &weights, cfg);
        let n = x.len();
        let mut grad = vec![[0.0; 2]; n];
        let mut prev = vec![[0.0; 2]; n];
        let step0 = [0.02, 0.1 * h_r];
        let max_step = [0.3, h_r];
        let min_step = [1e-6, 1e-9];
        let mut step = vec![step0; n];
        let radius_moments = |x: &[[f64; 2]]| {
            let m = x.iter().map(|p| p[1]).sum::<f64>() / x.len() as f64;
            let v = x.iter().map(|p| (p[1] - m).powi(2)).sum::<f64>() / x.len() as f64;
            (m, v.sqrt())
        };
        let (r_mean0, r_std0) = radius_moments(&x);
        let reselect_at = cfg.iterations / 2;
        for it in 0..cfg.iterations {
            if it == reselect_at && it > 0 {
                // Aligned latents support a narrower time kernel: choose h_t again (same
                // criterion as at the start).
                let mut best_t = (f64::INFINITY, h_t);
                for &cand in cfg.time_bandwidths_rad.iter().filter(|&&c| c <= h_t) {
                    let (_, criterion) = score(cand, h_r, &x);
                    if criterion < best_t.0 {
                        best_t = (criterion, cand);
                    }
                }
                h_t = best_t.1;
                obj = Objective::new(&y, N_JOINTS, h_t, h_r, &seqs, &weights, cfg);
                prev.iter_mut().for_each(|p| *p = [0.0; 2]);
                step.iter_mut().for_each(|s| *s = step0);
            }
            let cost = obj.cost_grad(&x, &mut grad);
            progress(it + 1, cfg.iterations, cost);
            if cfg.radius_latents == RadiusLatents::Shared {
                // The gradient of a group's one latent radius, on each of its postures: they
                // then take the same Rprop steps and stay tied.
                for (_, g) in &seqs.radius_groups {
                    let sum: f64 = g.iter().map(|&i| grad[i][1]).sum();
                    for &i in g {
                        grad[i][1] = sum;
                    }
                }
            }
            let coords = if cfg.radius_latents == RadiusLatents::Fixed { 1 } else { 2 };
            for i in 0..n {
                for c in 0..coords {
                    let prod = grad[i][c] * prev[i][c];
                    if prod > 0.0 {
                        step[i][c] = (step[i][c] * 1.2).min(max_step[c]);
                    } else if prod < 0.0 {
                        step[i][c] = (step[i][c] * 0.5).max(min_step[c]);
                        grad[i][c] = 0.0;
                    }
                    x[i][c] -= grad[i][c].signum() * step[i][c] * (grad[i][c] != 0.0) as u8 as f64;
                    prev[i][c] = grad[i][c];
                }
            }
            // The LOO error alone would spread the radius groups apart without bound (each
            // is best explained by itself); keep the radius coordinate's mean and spread.
            let (m, sd) = radius_moments(&x);
            if sd > 1e-12 && r_std0 > 1e-12 {
                for p in x.iter_mut() {
                    p[1] = r_mean0 + (p[1] - m) * r_std0 / sd;
                }
            }
        }
        let loo_final = Objective::new(&y, N_JOINTS, h_t, h_r, &seqs, &weights, cfg).loo(&x);
        // Latent time 0 at the (circular) mean of the sequences' first postures.
        let (sc, ss) =
            seqs.members.iter().fold((0.0, 0.0), |(a, b), m| (a + x[m[0]][0].cos(), b + x[m[0]][0].sin()));
        let shift = ss.atan2(sc);
        for p in x.iter_mut() {
            p[0] -= shift;
        }
        let mut m = Self {
            joint_names: JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
            dim: N_JOINTS,
            h_t_rad: h_t,
            h_r_m: h_r,
            latents: x,
            weights,
            y,
            point_seq,
            point_radius_m,
            radius_table: Vec::new(),
            phase_table: Vec::new(),
            config: cfg.clone(),
            loo_initial,
            loo_final,
            cache: Vec::new(),
        };
        m.radius_table = m.fit_radius();
        m.phase_table = phase_table(&m.latents, &seqs, PHASE_BINS);
        m.build_cache();
        Ok(m)
    }

    fn fit_radius(&self) -> Vec<[f64; 2]> {
        let mut table: Vec<[f64; 3]> = Vec::new();
        for (_, r, lat) in self.sequence_radii() {
            match table.iter_mut().find(|t| (t[0] - r).abs() < 1e-9) {
                Some(t) => {
                    t[1] += lat;
                    t[2] += 1.0;
                }
                None => table.push([r, lat, 1.0]),
            }
        }
        table.sort_by(|a, b| a[0].total_cmp(&b[0]));
        table.into_iter().map(|t| [t[0], t[1] / t[2]]).collect()
    }
}

/// Bins of [`UkrManifold::phase_table`].
const PHASE_BINS: usize = 48;

/// Average latent time per phase bin (see [`UkrManifold::phase_table`]).
fn phase_table(x: &[[f64; 2]], seqs: &Sequences, bins: usize) -> Vec<f64> {
    let mut sum = vec![0.0; bins];
    let mut count = vec![0.0; bins];
    for m in &seqs.members {
        let n = m.len() as f64;
        // The sequence's offset between latent time and phase (circular mean).
        let (c, s) = m.iter().enumerate().fold((0.0, 0.0), |(c, s), (k, &i)| {
            let d = x[i][0] - TAU * k as f64 / n;
            (c + d.cos(), s + d.sin())
        });
        let offset = s.atan2(c);
        for (k, &i) in m.iter().enumerate() {
            let phase = TAU * k as f64 / n;
            let resid = wrap_pi(x[i][0] - phase - offset);
            // Spread each sample over its two nearest bins (linear weights).
            let u = phase / TAU * bins as f64;
            let b0 = u.floor() as usize % bins;
            let w1 = u - u.floor();
            for (b, w) in [(b0, 1.0 - w1), ((b0 + 1) % bins, w1)] {
                sum[b] += w * resid;
                count[b] += w;
            }
        }
    }
    let mean: Vec<f64> =
        (0..bins).map(|b| if count[b] > 0.0 { sum[b] / count[b] } else { f64::NAN }).collect();
    // Empty bins take their neighbours' mean; then a light periodic smoothing.
    let filled: Vec<f64> = (0..bins)
        .map(|b| {
            if mean[b].is_finite() {
                return mean[b];
            }
            (1..bins)
                .find_map(|d| {
                    [mean[(b + d) % bins], mean[(b + bins - d) % bins]].into_iter().find(|v| v.is_finite())
                })
                .unwrap_or(0.0)
        })
        .collect();
    (0..bins)
        .map(|b| {
            let r = 0.25 * filled[(b + bins - 1) % bins] + 0.5 * filled[b] + 0.25 * filled[(b + 1) % bins];
            TAU * b as f64 / bins as f64 + r
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn analytic_gradient_matches_finite_differences() {
        let d = 3;
        let mut y = Vec::new();
        let mut x = Vec::new();
        let mut x0 = Vec::new();
        let mut members = vec![Vec::new(), Vec::new()];
        let mut true_r = Vec::new();
        for s in 0..2 {
            for k in 0..8 {
                let t = TAU * k as f64 / 8.0 + 0.1 * s as f64;
                let r = 0.02 + 0.005 * s as f64;
                members[s].push(x.len());
                // Slightly disordered latents so that the order term is active too.
                // Latent radii closer than half the real spacing: the radius order term acts.
                x.push([
                    t + if k == 3 { 0.5 } else { 0.0 },
                    0.02 + 0.001 * s as f64 + 0.001 * (k as f64).sin(),
                ]);
                x0.push([t, r]);
                true_r.push(r);
                y.extend_from_slice(&[t.cos(), t.sin() * r * 30.0, (2.0 * t).sin() * 0.3]);
            }
        }
        let seqs = Sequences::new(members, &true_r, &x0);
        // Uneven weights, so that the weighted kernel's gradient is checked too.
        let w: Vec<f64> = (0..x.len()).map(|i| 0.5 + (i % 5) as f64 * 0.3).collect();
        let cfg =
            UkrConfig { lambda_radius: 0.5, lambda_order: 0.5, lambda_spacing: 0.3, ..UkrConfig::default() };
        let mut obj = Objective::new(&y, d, 0.4, 0.004, &seqs, &w, &cfg);
        let mut g = vec![[0.0; 2]; x.len()];
        obj.cost_grad(&x, &mut g);
        let mut grad_scratch = vec![[0.0; 2]; x.len()];
        for i in 0..x.len() {
            for c in 0..2 {
                let h = if c == 0 { 1e-6 } else { 1e-8 };
                let mut xp = x.clone();
                xp[i][c] += h;
                let cp = obj.cost_grad(&xp, &mut grad_scratch);
                let mut xm = x.clone();
                xm[i][c] -= h;
                let cm = obj.cost_grad(&xm, &mut grad_scratch);
                let fd = (cp - cm) / (2.0 * h);
                assert!(
                    (fd - g[i][c]).abs() <= 1e-5 * (1.0 + fd.abs()),
                    "x[{i}][{c}]: fd {fd} vs analytic {}",
                    g[i][c]
                );
            }
        }
    }
}
