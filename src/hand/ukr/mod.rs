//! Structured Unsupervised Kernel Regression (UKR) manifolds of hand postures (Meinicke et
//! al. 2005; Klanke & Ritter 2007; Steffen et al., structured UKR for periodic motions).
//!
//! The manifold is a weighted Nadaraya-Watson regression `f(x) = sum_i w_i y_i K(x, x_i) /
//! sum_j w_j K(x, x_j)` over free latents `x_i = (t_i, r_i)`: `t` a periodic latent time (rad,
//! one cycle = 2 pi) and `r` a latent cap radius (m, initialised at the sequence's real
//! radius). The kernel is a Gaussian on `(cos t, sin t)` times a Gaussian on `r`:
//! `K = exp(-(1 - cos(t - t_i)) / h_t^2 - (r - r_i)^2 / (2 h_r^2))`. The weight `w_i` of a
//! posture is the latent time it spans in its sequence (half the steps to its neighbours), so
//! that every sequence counts the same wherever it was sampled densely or sparsely
//! ([`UkrConfig::balance_sequences`]; otherwise 1).
//!
//! The pieces, one file each:
//! - [`manifold`]: the trained manifold and its evaluation (`f(x)`, its Jacobian, the inverse
//!   mapping, the radius and phase tables). This is all a node links: it imports nothing of
//!   the training.
//! - [`config`]: the training settings (also stored in a manifold, as a record of how it was
//!   trained).
//! - [`training`]: initial latents, the LOO objective with its structure terms, bandwidth
//!   selection and the Rprop optimisation.
//! - [`file`]: the `.ukr` file format (read and write).
//! - [`bench`]: fixtures of the kernel-sum benchmarks (`benches/ukr_kernels.rs`).

// Index loops over rows and columns mirror the formulas in the docs.
#![allow(clippy::needless_range_loop)]

pub mod bench;
pub mod config;
pub mod file;
pub mod manifold;
pub mod training;

use std::f64::consts::TAU;

pub use config::{RadiusLatents, UkrConfig};
pub use file::FORMAT_VERSION;
pub use manifold::UkrManifold;
pub use training::Progress;

/// An angle wrapped to [-pi, pi).
pub(super) fn wrap_pi(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI
}
