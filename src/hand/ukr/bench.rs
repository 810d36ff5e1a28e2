//! Fixtures of the kernel-sum benchmarks (`benches/ukr_kernels.rs`): the training objective's
//! loops as training runs them, at a trained manifold's latents, weights and bandwidths on the
//! demonstrations it was trained on, with the structure terms off (the LOO part only).

use super::config::UkrConfig;
use super::manifold::UkrManifold;
use super::training::{flatten, Objective, Sequences};

/// The training's kernel fill, for the benchmark's dense variants to share.
pub use super::training::fill_kernel;
use crate::hand::demos::DemoSet;

/// What the objective borrows: a manifold's postures, latents, weights and bandwidths, and the
/// sequence structure of its demonstrations.
pub struct ObjectiveFixture {
    y: Vec<f64>,
    dim: usize,
    latents: Vec<[f64; 2]>,
    weights: Vec<f64>,
    seqs: Sequences,
    h_t_rad: f64,
    h_r_m: f64,
    cfg: UkrConfig,
}

impl ObjectiveFixture {
    /// Fails when `set` is not the manifold's training set (another number of postures).
    pub fn new(set: &DemoSet, m: &UkrManifold) -> Result<Self, String> {
        let (y, _, _, _, seqs) = flatten(set, &m.config);
        if y.len() != m.y.len() {
            return Err(format!(
                "the demonstrations have {} postures, the manifold {}",
                y.len() / m.dim.max(1),
                m.len()
            ));
        }
        let cfg =
            UkrConfig { lambda_radius: 0.0, lambda_order: 0.0, lambda_spacing: 0.0, ..m.config.clone() };
        Ok(Self {
            y: m.y.clone(),
            dim: m.dim,
            latents: m.latents.clone(),
            weights: m.weights.clone(),
            seqs,
            h_t_rad: m.h_t_rad,
            h_r_m: m.h_r_m,
            cfg,
        })
    }

    /// The training objective over these inputs (allocates its `n x n` kernel once).
    pub fn objective(&self) -> FixtureObjective<'_> {
        FixtureObjective {
            objective: Objective::new(
                &self.y,
                self.dim,
                self.h_t_rad,
                self.h_r_m,
                &self.seqs,
                &self.weights,
                &self.cfg,
            ),
            latents: &self.latents,
        }
    }
}

/// The training objective at the fixture's latents.
pub struct FixtureObjective<'a> {
    objective: Objective<'a>,
    latents: &'a [[f64; 2]],
}

impl FixtureObjective<'_> {
    /// The LOO error (mean squared, rad^2): kernel and reconstruction.
    pub fn loo(&mut self) -> f64 {
        self.objective.loo(self.latents)
    }

    /// The LOO error and its gradient with respect to the latents (`grad`: one per posture).
    pub fn cost_grad(&mut self, grad: &mut [[f64; 2]]) -> f64 {
        self.objective.cost_grad(self.latents, grad)
    }
}
