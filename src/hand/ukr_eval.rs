//! How good a cap-turning manifold is, against two baselines, on synthesised demonstrations.
//!
//! Leave-one-radius-out (LORO): for each interior radius of the demonstrations (both
//! neighbours present, so that the interpolation baseline exists), a manifold is trained
//! without that radius's sequences, with the bandwidths and settings of the evaluated
//! manifold. Its latent radius for the held-out radius comes from the training sequences'
//! relation of mean latent radius to real radius (a least-squares line); its cycle is `f(t,
//! r_lat)` at `M` latent times over one period. The truth is the synthesiser's noise-free,
//! unwarped cycle at that radius ([`demos::nominal_cycle`]) at `M` equally spaced phases. Both
//! are compared after the best circular shift (phase alignment); the RMSE is over all joints
//! and phases, in degrees, averaged over the held-out radii.
//!
//! Baselines on the same folds: `pca` projects the truth onto the best 2-D linear subspace
//! (mean + two principal axes) of the training postures, i.e. a 2-D linear manifold with
//! oracle latents (favourable to PCA); `interp` takes the mean cycle of each neighbouring
//! radius (each sequence resampled over its own samples, phase-aligned to the first, averaged)
//! and interpolates linearly in radius.

// Index loops over rows and columns mirror the formulas in the docs.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::TAU;
use std::time::Instant;

use nalgebra::{DMatrix, SymmetricEigen};
use serde::Serialize;

use super::demos::{self, DemoSet, LidGeometry};
use super::error::HandError;
use super::model::HandModel;
use super::posture::{HandPosture, N_JOINTS};
use super::ukr::UkrManifold;

/// Phases per generated cycle.
pub const CYCLE_SAMPLES: usize = 100;

/// One held-out radius.
#[derive(Debug, Clone, Serialize)]
pub struct LoroFold {
    pub radius_m: f64,
    pub latent_radius_m: f64,
    pub ukr_rmse_deg: f64,
    pub pca_rmse_deg: f64,
    pub interp_rmse_deg: f64,
}

/// Mean latent radius of the sequences of one real radius.
#[derive(Debug, Clone, Serialize)]
pub struct LatentRadius {
    pub radius_m: f64,
    pub latent_radius_m: f64,
}

/// The figures `ambidex ukr eval` prints.
#[derive(Debug, Clone, Serialize)]
pub struct EvalReport {
    pub recon_rmse_deg: f64,
    pub loo_rmse_deg: f64,
    pub loro_rmse_deg: f64,
    pub loro_rmse_deg_pca: f64,
    pub loro_rmse_deg_interp: f64,
    pub eval_us: f64,
    pub n_train: usize,
    pub h_t_rad: f64,
    pub h_r_m: f64,
    pub latent_radius: Vec<LatentRadius>,
    pub folds: Vec<LoroFold>,
}

fn rmse_deg(a: &[HandPosture], b: &[HandPosture]) -> f64 {
    let mut s = 0.0;
    for (p, q) in a.iter().zip(b) {
        for j in 0..N_JOINTS {
            s += (p.q_rad[j] - q.q_rad[j]).powi(2);
        }
    }
    (s / (a.len() * N_JOINTS) as f64).sqrt().to_degrees()
}

/// `b` circularly shifted to best match `a`, and that RMSE (deg).
pub fn align(a: &[HandPosture], b: &[HandPosture]) -> (Vec<HandPosture>, f64) {
    let n = b.len();
    let mut best = (f64::INFINITY, 0);
    for shift in 0..n {
        let shifted: Vec<HandPosture> = (0..n).map(|k| b[(k + shift) % n]).collect();
        let e = rmse_deg(a, &shifted);
        if e < best.0 {
            best = (e, shift);
        }
    }
    ((0..n).map(|k| b[(k + best.1) % n]).collect(), best.0)
}

fn mean_cycle(set: &DemoSet, radius_m: f64, m: usize) -> Vec<HandPosture> {
    let mut cycles = set
        .sequences
        .iter()
        .filter(|s| (s.radius_m - radius_m).abs() < 1e-9)
        .map(|s| HandPosture::resample_cycle(&s.postures, m));
    let Some(first) = cycles.next() else { return Vec::new() };
    let mut sum: Vec<[f64; N_JOINTS]> = first.iter().map(|p| p.q_rad).collect();
    let mut count = 1.0;
    for c in cycles {
        let (aligned, _) = align(&first, &c);
        for (s, p) in sum.iter_mut().zip(&aligned) {
            for j in 0..N_JOINTS {
                s[j] += p.q_rad[j];
            }
        }
        count += 1.0;
    }
    sum.into_iter().map(|q| HandPosture::new(q.map(|v| v / count))).collect()
}

fn pca_projection(set: &DemoSet, truth: &[HandPosture]) -> Vec<HandPosture> {
    let ys: Vec<&HandPosture> = set.sequences.iter().flat_map(|s| &s.postures).collect();
    let n = ys.len() as f64;
    let mut mean = [0.0; N_JOINTS];
    for p in &ys {
        for j in 0..N_JOINTS {
            mean[j] += p.q_rad[j] / n;
        }
    }
    let mut cov = DMatrix::<f64>::zeros(N_JOINTS, N_JOINTS);
    for p in &ys {
        for a in 0..N_JOINTS {
            for b in 0..N_JOINTS {
                cov[(a, b)] += (p.q_rad[a] - mean[a]) * (p.q_rad[b] - mean[b]) / n;
            }
        }
    }
    let eig = SymmetricEigen::new(cov);
    let mut order: Vec<usize> = (0..N_JOINTS).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let axes: Vec<Vec<f64>> =
        order[..2].iter().map(|&k| eig.eigenvectors.column(k).iter().copied().collect()).collect();
    truth
        .iter()
        .map(|p| {
            let mut q = mean;
            for ax in &axes {
                let z: f64 = (0..N_JOINTS).map(|j| (p.q_rad[j] - mean[j]) * ax[j]).sum();
                for j in 0..N_JOINTS {
                    q[j] += z * ax[j];
                }
            }
            HandPosture::new(q)
        })
        .collect()
}

/// The cycle of a manifold at latent radius `r_m`, at `m` equally spaced phases of the
/// demonstrations' timing ([`UkrManifold::time_at_phase`]).
pub fn manifold_cycle(ukr: &UkrManifold, r_m: f64, m: usize) -> Vec<HandPosture> {
    (0..m).map(|k| ukr.eval(ukr.time_at_phase(TAU * k as f64 / m as f64), r_m)).collect()
}

/// Mean time of one `f(x)` evaluation (µs) over latents spread across the manifold.
pub fn time_eval_us(ukr: &UkrManifold, evaluations: usize) -> f64 {
    let radii: Vec<f64> = ukr.sequence_radii().iter().map(|s| s.2).collect();
    let (lo, hi) = radii.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| (a.min(*r), b.max(*r)));
    let mut out = [0.0; N_JOINTS];
    let mut sink = 0.0;
    let start = Instant::now();
    for k in 0..evaluations {
        let u = (k as f64 * 0.618_033_988_75).fract();
        ukr.eval_into(TAU * (k as f64 * 0.754_877_666).fract(), lo + (hi - lo) * u, &mut out);
        sink += out[3];
    }
    let us = start.elapsed().as_secs_f64() * 1e6 / evaluations as f64;
    std::hint::black_box(sink);
    us
}

/// Evaluates `ukr` (trained on `set`) as the module docs describe. `progress` sees the fold
/// being trained.
pub fn evaluate(
    ukr: &UkrManifold,
    set: &DemoSet,
    model: &HandModel,
    lid: &LidGeometry,
    progress: &mut dyn FnMut(&str),
) -> Result<EvalReport, HandError> {
    let radii = set.radii_m();
    if radii.len() < 3 {
        return Err(HandError::Invalid(format!(
            "leave-one-radius-out needs at least 3 distinct radii, the demonstrations have {}",
            radii.len()
        )));
    }
    let mut folds = Vec::new();
    for k in 1..radii.len() - 1 {
        let held = radii[k];
        progress(&format!("fold {k}/{}: without r = {:.1} cm", radii.len() - 2, held * 100.0));
        let train = DemoSet {
            sequences: set.sequences.iter().filter(|s| (s.radius_m - held).abs() > 1e-9).cloned().collect(),
        };
        let cfg = super::ukr::UkrConfig {
            time_bandwidths_rad: vec![ukr.h_t_rad],
            radius_bandwidths_m: vec![ukr.h_r_m],
            ..ukr.config.clone()
        };
        let sub = UkrManifold::train(&train, &cfg, &mut |_, _, _| {})?;
        let truth = demos::nominal_cycle(model, lid, held, CYCLE_SAMPLES)?;
        let latent_radius_m = sub.latent_radius_for(held);
        let (_, ukr_rmse_deg) = align(&truth, &manifold_cycle(&sub, latent_radius_m, CYCLE_SAMPLES));
        let pca_rmse_deg = rmse_deg(&truth, &pca_projection(&train, &truth));
        let (lo, hi) = (radii[k - 1], radii[k + 1]);
        let c_lo = mean_cycle(&train, lo, CYCLE_SAMPLES);
        let (c_hi, _) = align(&c_lo, &mean_cycle(&train, hi, CYCLE_SAMPLES));
        let w = (held - lo) / (hi - lo);
        let interp: Vec<HandPosture> = c_lo.iter().zip(&c_hi).map(|(a, b)| a.lerp(b, w)).collect();
        let (_, interp_rmse_deg) = align(&truth, &interp);
        folds.push(LoroFold { radius_m: held, latent_radius_m, ukr_rmse_deg, pca_rmse_deg, interp_rmse_deg });
    }
    let nf = folds.len() as f64;
    let mut latent_radius: Vec<LatentRadius> = Vec::new();
    for r in &radii {
        let s: Vec<f64> =
            ukr.sequence_radii().iter().filter(|p| (p.1 - r).abs() < 1e-9).map(|p| p.2).collect();
        if !s.is_empty() {
            latent_radius
                .push(LatentRadius { radius_m: *r, latent_radius_m: s.iter().sum::<f64>() / s.len() as f64 });
        }
    }
    Ok(EvalReport {
        recon_rmse_deg: ukr.reconstruction_rmse_rad(false).to_degrees(),
        loo_rmse_deg: ukr.reconstruction_rmse_rad(true).to_degrees(),
        loro_rmse_deg: folds.iter().map(|f| f.ukr_rmse_deg).sum::<f64>() / nf,
        loro_rmse_deg_pca: folds.iter().map(|f| f.pca_rmse_deg).sum::<f64>() / nf,
        loro_rmse_deg_interp: folds.iter().map(|f| f.interp_rmse_deg).sum::<f64>() / nf,
        eval_us: time_eval_us(ukr, 20_000),
        n_train: ukr.len(),
        h_t_rad: ukr.h_t_rad,
        h_r_m: ukr.h_r_m,
        latent_radius,
        folds,
    })
}
