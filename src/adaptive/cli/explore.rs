//! `ambidex adaptive explore`: explore the manipulation workspace in the quasistatic model and
//! store the feasible paths.

use super::setup::{bar, seed_for, setup, start_for, Sim, Start};
use super::Common;
use crate::adaptive::explore::{explore, explore_spatial, ExploreParams};
use crate::adaptive::store::{TrialSource, TrialStore};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub(super) fn run(
    common: Common,
    diameter_mm: Vec<f64>,
    trials: usize,
    stability_threshold: f64,
    length_threshold_mm: f64,
    lock_motors: Vec<usize>,
) -> anyhow::Result<i32> {
    let s = setup(&common)?;
    if let Some(m) = lock_motors.iter().find(|m| **m >= s.model.motors.len()) {
        anyhow::bail!("--lock-motors {m}: hand '{}' has {} motors", s.model.hand, s.model.motors.len());
    }
    let mut store = TrialStore::open(&common.db_path()?)?;
    let hid = store.upsert_hand(&s.model.hand, s.model.motors.len(), &s.yaml)?;
    let params = ExploreParams {
        stability_threshold,
        length_threshold_m: length_threshold_mm * 1e-3,
        locked_mask: lock_motors.iter().fold(0, |a, m| a | (1 << m)),
        ..Default::default()
    };
    for d in diameter_mm {
        let start = start_for(&s, d)?;
        let (offset, load, qdc, stab) = match &start {
            Start::Planar(_, g) => (g.wrist_offset_m, g.contact_load_n, g.q_dc_m, g.equilibrium.stability),
            Start::Spatial(_, g) => (g.wrist_offset_m, g.contact_load_n, g.q_dc_m, g.equilibrium.stability),
        };
        println!(
            "{} / {d} mm {}: wrist offset {:.1} mm, contact load {:.3} N, Q_DC {:.2} mm, motors {:?} rad, stability {:.3}",
            s.model.hand,
            s.shape(),
            offset * 1e3,
            load,
            qdc * 1e3,
            start.motors_rad().iter().map(|m| (m * 1e3).round() / 1e3).collect::<Vec<_>>(),
            stab
        );
        let pb = bar(trials as u64, &format!("explore {d} mm"));
        let mut rng = ChaCha8Rng::seed_from_u64(seed_for(common.seed, d));
        let t0 = std::time::Instant::now();
        let progress = |k: usize, _| pb.set_position(k as u64);
        let (kept, attempts) = match (&s.sim, &start) {
            (Sim::Planar(h), Start::Planar(disc, g)) => {
                explore(&s.model, h, disc, g, &params, trials, trials * 20, &mut rng, progress)
            }
            (Sim::Spatial(h), Start::Spatial(sphere, g)) => {
                explore_spatial(&s.model, h, sphere, g, &params, trials, trials * 20, &mut rng, progress)
            }
            _ => unreachable!("the start is built for the hand's kind"),
        };
        let secs = t0.elapsed().as_secs_f64();
        pb.finish_and_clear();
        let oid = store.object_id(s.shape(), d * 1e-3)?;
        store.replace_trials(hid, oid, TrialSource::Explore, Some(common.seed), &kept)?;
        let samples: usize = kept.iter().map(|t| t.samples.len()).sum();
        println!(
            "  kept {} of {attempts} attempts ({samples} equilibria) in {secs:.2} s ({:.0} trials/s)",
            kept.len(),
            kept.len() as f64 / secs
        );
    }
    Ok(0)
}
