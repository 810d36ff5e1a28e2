//! `ambidex adaptive plot`: the motor samples, their clusters and each synergy set's principal
//! components, as a PNG.

use super::setup::{load, setup, source_name};
use super::{Common, Source};
use crate::adaptive::primitives::extract_synergies;
use crate::adaptive::store::TrialStore;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

pub(super) fn run(
    common: Common,
    diameter_mm: f64,
    source: Source,
    out: Option<PathBuf>,
) -> anyhow::Result<i32> {
    let out = match out {
        Some(p) => p,
        None => crate::assets::data_file("plots/adaptive_primitives.png")?,
    };
    let s = setup(&common)?;
    let store = TrialStore::open(&common.db_path()?)?;
    let (trials, g) = load(&s, &store, &common, diameter_mm, source.into())?;
    let mut rng = ChaCha8Rng::seed_from_u64(common.seed);
    let file = extract_synergies(
        &s.model,
        &trials,
        diameter_mm * 1e-3,
        source_name(source.into()),
        g.motors_rad(),
        &mut rng,
    )?;
    let (_, clustering, _) = crate::adaptive::primitives::cluster_trials(
        &s.model,
        &trials,
        &mut ChaCha8Rng::seed_from_u64(common.seed),
    )?;
    crate::adaptive::plot::plot_synergies(&out, &s.model, &trials, &clustering.labels, &file)?;
    println!("wrote {}", out.display());
    Ok(0)
}
