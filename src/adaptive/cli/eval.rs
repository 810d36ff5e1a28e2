//! `ambidex adaptive eval`: cross-validated similarity of the random-forest task models (over
//! trials, over paths never seen, per task) and their similarity on unseen slip.

use super::setup::{load, setup};
use super::Common;
use crate::adaptive::store::{TrialSource, TrialStore};
use crate::adaptive::task_model::{
    cross_validate, cross_validate_per_task, unseen_slip, ForestParams, TaskModelError,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    common: Common,
    diameter_mm: f64,
    limit: Option<usize>,
    folds: usize,
    trees: usize,
    min_leaf: usize,
    score_motors: Vec<usize>,
    json: bool,
) -> anyhow::Result<i32> {
    let s = setup(&common)?;
    let store = TrialStore::open(&common.db_path()?)?;
    let (mut trials, _) = load(&s, &store, &common, diameter_mm, TrialSource::Experiment)?;
    if let Some(l) = limit {
        trials.truncate(l);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(common.seed);
    if let Some(m) = score_motors.iter().find(|m| **m >= s.model.motors.len()) {
        anyhow::bail!("--score-motors {m}: hand '{}' has {} motors", s.model.hand, s.model.motors.len());
    }
    let params = ForestParams {
        n_trees: trees,
        min_samples_leaf: min_leaf,
        scored_motors_mask: score_motors.iter().fold(0, |a, m| a | (1 << m)),
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    let cv = cross_validate(&s.model, &trials, folds, &params, false, &mut rng)?;
    let repeated = {
        let mut paths: Vec<u32> = trials.iter().filter_map(|t| t.path).collect();
        let n = paths.len();
        paths.sort_unstable();
        paths.dedup();
        paths.len() < n
    };
    let cv_new = if repeated {
        Some(cross_validate(&s.model, &trials, folds, &params, true, &mut rng)?)
    } else {
        None
    };
    // The seed's Table I protocol, when paths were executed repeatedly: the models of
    // one task, trained on the other executions of that task. Tasks executed too few
    // times are skipped; with none left there is no per-task figure.
    let per_task = if repeated {
        match cross_validate_per_task(&s.model, &trials, folds, &params.for_one_task(), &mut rng) {
            Ok(r) => Some(r),
            Err(TaskModelError::NoRepeatedTask { .. }) => None,
            Err(e) => return Err(e.into()),
        }
    } else {
        None
    };
    let per_task_slip = per_task.and_then(|p| p.unseen_slip);
    let slip = unseen_slip(&s.model, &trials, &params, &mut rng).ok();
    let out = serde_json::json!({
        "hand": s.model.hand,
        "object_diameter_mm": diameter_mm,
        "trials": cv.trials,
        "folds": cv.folds,
        "scored_motors": if score_motors.is_empty() { (0..s.model.motors.len()).collect() } else { score_motors.clone() },
        "similarity_pct": cv.similarity_pct,
        "similarity_sd_pct": cv.similarity_sd_pct,
        "similarity_sd_over_trials_pct": cv.similarity_sd_over_trials_pct,
        "similarity_new_paths_pct": cv_new.map(|c| c.similarity_pct),
        "similarity_new_paths_sd_pct": cv_new.map(|c| c.similarity_sd_pct),
        "similarity_per_task_pct": per_task.map(|p| p.similarity_pct),
        "similarity_per_task_sd_pct": per_task.map(|p| p.similarity_sd_over_tasks_pct),
        "similarity_per_task_playback_pct": per_task.map(|p| p.playback_similarity_pct),
        "tasks": per_task.map(|p| p.tasks),
        "similarity_per_task_unseen_slip_pct": per_task_slip.map(|s| s.0),
        "similarity_per_task_unseen_slip_sd_pct": per_task_slip.map(|s| s.1),
        "per_task_slipping_trials": per_task_slip.map(|s| s.2),
        "similarity_unseen_slip_pct": slip.map(|s| s.0),
        "similarity_unseen_slip_sd_pct": slip.map(|s| s.1),
        "slipping_trials": slip.map(|s| s.2),
        "seconds": t0.elapsed().as_secs_f64(),
    });
    if json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!("{} / {diameter_mm} mm, {} experiment trials:", s.model.hand, cv.trials);
        println!(
            "  S = {:.2} % (SD {:.2} %), {}-fold CV over trials",
            cv.similarity_pct, cv.similarity_sd_pct, cv.folds
        );
        if let Some(c) = cv_new {
            println!("  paths never seen: S = {:.2} % (SD {:.2} %)", c.similarity_pct, c.similarity_sd_pct);
        }
        if let Some(p) = per_task {
            println!(
                "  per task (the seed's protocol, {} tasks): S = {:.2} % (SD {:.2} %); playback of each \
                 task's mean motor trajectory: {:.2} %",
                p.tasks, p.similarity_pct, p.similarity_sd_over_tasks_pct, p.playback_similarity_pct
            );
        }
        println!(
            "  unseen slip: S = {}{}",
            slip.map_or("n/a (no slipping trials)".into(), |s| format!(
                "{:.2} % (SD {:.2} %, {} trials)",
                s.0, s.1, s.2
            )),
            per_task_slip.map_or(String::new(), |s| format!(
                "; per task {:.2} % (SD {:.2} %, {} trials)",
                s.0, s.1, s.2
            ))
        );
    }
    Ok(0)
}
