//! Training settings of a UKR manifold ([`super::training`]); a trained manifold keeps the
//! settings it was trained with.

use serde::{Deserialize, Serialize};

/// Training settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UkrConfig {
    /// Candidate time bandwidths (rad); the best LOO error at the initial latents is kept.
    pub time_bandwidths_rad: Vec<f64>,
    /// Candidate radius bandwidths (m).
    pub radius_bandwidths_m: Vec<f64>,
    /// Rprop iterations.
    pub iterations: usize,
    /// Weight of the "sequence keeps its radius" term (in units of the LOO error per h_r^2).
    pub lambda_radius: f64,
    /// Weight of the "latent times stay ordered" term.
    pub lambda_order: f64,
    /// What the latent radius coordinates may do.
    pub radius_latents: RadiusLatents,
    /// Radius bandwidth of the first half of training, as a multiple of the chosen one.
    pub coarse_radius_factor: f64,
    /// Weight of the soft "latent time steps stay near their initial values" term.
    pub lambda_spacing: f64,
    /// Initial latent times by time registration of the sequences ([`crate::hand::registration`]);
    /// otherwise equally spaced over one period.
    pub register_times: bool,
    /// Smoothing of the registered phase deviation (standard deviation, fraction of a cycle).
    pub registration_smoothing_cycles: f64,
    /// Weight every posture by the latent time it spans in its sequence, so that each sequence
    /// counts the same wherever it was sampled densely or sparsely (otherwise weight 1).
    pub balance_sequences: bool,
}

impl Default for UkrConfig {
    fn default() -> Self {
        Self {
            time_bandwidths_rad: vec![0.06, 0.08, 0.1, 0.12, 0.15, 0.18, 0.25, 0.35],
            radius_bandwidths_m: vec![0.002, 0.003, 0.004, 0.006],
            iterations: 300,
            lambda_radius: 0.01,
            lambda_order: 0.01,
            lambda_spacing: 2.0,
            coarse_radius_factor: 4.0,
            radius_latents: RadiusLatents::Shared,
            register_times: true,
            registration_smoothing_cycles: 0.1,
            balance_sequences: true,
        }
    }
}

/// How the latent radius coordinates are learnt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
pub enum RadiusLatents {
    /// One free latent radius per real radius, shared by all its postures (its sequences stay
    /// together in radius exactly).
    Shared,
    /// Every posture's latent radius stays at its sequence's real radius; only the latent
    /// times are learnt.
    Fixed,
    /// Every posture has its own free latent radius, as in the seed (held together by the
    /// "sequence keeps its radius" term).
    Free,
}
