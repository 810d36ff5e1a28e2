//! `ambidex adaptive collect`: replay the explored paths through the rougher experiment model
//! and store them as experiment trials.

use super::setup::{bar, seed_for, setup, start_for, Sim, Start};
use super::Common;
use crate::adaptive::experiment::{replay, replay_spatial, ExperimentParams, TrackerDistortion};
use crate::adaptive::store::{TrialSource, TrialStore};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    common: Common,
    diameter_mm: Vec<f64>,
    limit: Option<usize>,
    repeats: usize,
    friction_spread: f64,
    tracker_position_mm: f64,
    tracker_rotation_deg: f64,
    tracker_jitter_mm: f64,
    tracker_jitter_deg: f64,
) -> anyhow::Result<i32> {
    let s = setup(&common)?;
    let mut store = TrialStore::open(&common.db_path()?)?;
    let hid = store.hand_id(&s.model.hand)?;
    for d in diameter_mm {
        let start = start_for(&s, d)?;
        let oid = store.object_id(s.shape(), d * 1e-3)?;
        let mut explored = store.load_trials(hid, oid, Some(TrialSource::Explore), s.model.motors.len())?;
        if explored.is_empty() {
            anyhow::bail!(
                "no explored trials for {} / {d} mm in {}: run `ambidex adaptive explore` first",
                s.model.hand,
                common.db_path()?.display()
            );
        }
        if let Some(l) = limit {
            explored.truncate(l);
        }
        let pb = bar(explored.len() as u64, &format!("collect {d} mm"));
        let mut rng = ChaCha8Rng::seed_from_u64(seed_for(common.seed, d) ^ 0xC011EC7);
        let params = ExperimentParams {
            friction_rel_sd: friction_spread,
            tracker_position_sd_m: tracker_jitter_mm * 1e-3,
            tracker_rotation_sd_rad: tracker_jitter_deg.to_radians(),
            distortion: TrackerDistortion::new(
                tracker_position_mm * 1e-3,
                tracker_rotation_deg.to_radians(),
                common.seed,
            ),
            ..Default::default()
        };
        let mut out = Vec::with_capacity(explored.len() * repeats.max(1));
        for (i, t) in explored.iter().enumerate() {
            for _ in 0..repeats.max(1) {
                let mut r = match (&s.sim, &start) {
                    (Sim::Planar(h), Start::Planar(disc, g)) => {
                        replay(&s.model, h, disc, g, t, &params, &mut rng)
                    }
                    (Sim::Spatial(h), Start::Spatial(sphere, g)) => {
                        replay_spatial(&s.model, h, sphere, g, t, &params, &mut rng)
                    }
                    _ => unreachable!("the start is built for the hand's kind"),
                };
                r.path = Some(i as u32);
                out.push(r);
            }
            pb.inc(1);
        }
        pb.finish_and_clear();
        store.replace_trials(hid, oid, TrialSource::Experiment, Some(common.seed), &out)?;
        println!(
            "{} / {d} mm: {} experiment trials, {} slipped, {} dropped the object",
            s.model.hand,
            out.len(),
            out.iter().filter(|t| t.slipped).count(),
            out.iter().filter(|t| t.dropped).count()
        );
    }
    Ok(0)
}
