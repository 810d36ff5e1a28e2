//! The whole offline pipeline on small trial counts: grasp start, exploration, experiment
//! replay, SQLite store, synergy extraction, task models, and the statechart file.

use ambidex::adaptive::experiment::{replay, ExperimentParams};
use ambidex::adaptive::explore::{explore, ExploreParams};
use ambidex::adaptive::grasp::{grasp_start, GraspStart};
use ambidex::adaptive::hand_model::HandModel;
use ambidex::adaptive::pca::angle_up_to_sign_deg;
use ambidex::adaptive::planar::{Disc, PlanarHand};
use ambidex::adaptive::primitives::{extract_synergies, SynergyFile};
use ambidex::adaptive::store::{TrialSource, TrialStore};
use ambidex::adaptive::task_model::{
    cross_validate, cross_validate_per_task, trial_similarity, ForestParams, TaskModels,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// T42 PP holding a 30 mm cylinder at its grasp start.
fn t42_pp_30mm() -> (HandModel, PlanarHand, Disc, GraspStart) {
    let model = HandModel::load_named(&HandModel::default_dir(), "t42_pp").unwrap();
    let hand = PlanarHand::new(&model).unwrap();
    let disc = Disc { radius_m: 0.015 };
    let start = grasp_start(&hand, &disc, model.grasp_preload_n).unwrap();
    (model, hand, disc, start)
}

#[test]
fn pipeline_small() {
    let (model, hand, disc, start) = t42_pp_30mm();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (explored, _) =
        explore(&model, &hand, &disc, &start, &ExploreParams::default(), 60, 600, &mut rng, |_, _| {});
    let params = ExperimentParams { samples_per_step: 2, ..Default::default() };
    let experiments: Vec<_> =
        explored.iter().map(|t| replay(&model, &hand, &disc, &start, t, &params, &mut rng)).collect();

    let mut store = TrialStore::in_memory().unwrap();
    let h = store.upsert_hand("t42_pp", 2, "hand: t42_pp").unwrap();
    let o = store.object_id("cylinder", 0.03).unwrap();
    store.insert_trials(h, o, TrialSource::Experiment, Some(11), &experiments).unwrap();
    let back = store.load_trials(h, o, Some(TrialSource::Experiment), 2).unwrap();
    assert_eq!(back.len(), experiments.len());

    // The first synergy set's PC1 is the differential (equilibrium-point) direction: it must
    // come out of the simulation, so this only asserts what the model produces, within 10 deg
    // on this small sample.
    let syn = extract_synergies(&model, &back, 0.03, "experiment", &start.motors_rad, &mut rng).unwrap();
    let s1 = &syn.synergy_sets[0];
    let angle = angle_up_to_sign_deg(&s1.components[0], &[0.7085, -0.7056]);
    assert!(angle < 10.0, "S1-PC1 {:?} is {angle:.1} deg from Table I", s1.components[0]);
    let yaml = syn.to_yaml().unwrap();
    assert_eq!(SynergyFile::from_yaml(&yaml).unwrap(), syn);

    let fp = ForestParams { n_trees: 10, ..Default::default() };
    let cv = cross_validate(&model, &back, 5, &fp, false, &mut rng).unwrap();
    assert!(cv.similarity_pct > 80.0 && cv.similarity_pct <= 100.0, "{cv:?}");
    // Settings that cannot work are errors that say why, not a panic or NaN figures.
    for folds in [0, 1] {
        let e = cross_validate(&model, &back, folds, &fp, false, &mut rng).unwrap_err();
        assert_eq!(e.to_string(), format!("a cross-validation needs at least 2 folds, got {folds}"));
        assert!(cross_validate_per_task(&model, &back, folds, &fp, &mut rng).is_err());
    }
    let no_trees = ForestParams { n_trees: 0, ..fp };
    let e = TaskModels::train(&model, &back, &no_trees, &mut rng).err().unwrap();
    assert!(e.to_string().contains("at least one tree"), "{e}");
}

#[test]
fn statechart_invokes_the_adaptive_skills() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("statecharts/adaptive_primitives.yaml");
    let text = std::fs::read_to_string(path).unwrap();
    let doc: serde_yaml::Value = serde_yaml::from_str(&text).unwrap();
    let states = doc["states"].as_mapping().unwrap();
    for s in ["grasp", "primitives", "move_object", "release", "done"] {
        assert!(states.contains_key(s), "missing state {s}");
    }
    assert!(text.contains("skill: adaptive.primitive") && text.contains("skill: adaptive.move_object"));
}

/// The seed's Table I protocol: each task's models are trained on the other executions of that
/// task. A task's model must reproduce its own held-out executions better than another task's.
#[test]
fn per_task_cross_validation() {
    let (model, hand, disc, start) = t42_pp_30mm();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (explored, _) =
        explore(&model, &hand, &disc, &start, &ExploreParams::default(), 4, 200, &mut rng, |_, _| {});
    assert_eq!(explored.len(), 4);
    let params = ExperimentParams { samples_per_step: 2, ..Default::default() };
    let mut trials = Vec::new();
    for (p, path) in explored.iter().enumerate() {
        for _ in 0..8 {
            let mut t = replay(&model, &hand, &disc, &start, path, &params, &mut rng);
            t.path = Some(p as u32);
            trials.push(t);
        }
    }
    let fp = ForestParams { n_trees: 8, ..Default::default() }.for_one_task();
    let r = cross_validate_per_task(&model, &trials, 4, &fp, &mut rng).unwrap();
    let usable = trials.iter().filter(|t| t.samples.len() >= 2).count();
    assert_eq!(r.trials, usable, "{r:?}");
    assert!(r.tasks >= 3, "{r:?}");
    assert!(r.similarity_pct > 95.0 && r.similarity_pct <= 100.0, "{r:?}");
    assert!(r.playback_similarity_pct > 95.0 && r.playback_similarity_pct <= 100.0, "{r:?}");

    // A model of task 0 on the executions of the other tasks: clearly worse.
    let of = |p: u32| -> Vec<_> {
        trials.iter().filter(|t| t.path == Some(p) && t.samples.len() >= 2).cloned().collect()
    };
    let task0 = of(0);
    let models = TaskModels::train(&model, &task0[1..], &fp, &mut rng).unwrap();
    let own = trial_similarity(&model, &models, &task0[0]).unwrap();
    let others: Vec<f64> =
        (1..4).flat_map(of).map(|t| trial_similarity(&model, &models, &t).unwrap()).collect();
    let other = others.iter().sum::<f64>() / others.len() as f64;
    assert!(own > other + 2.0, "own task {own:.2} %, other tasks {other:.2} %");

    // Distinct paths only (no task executed twice): nothing to evaluate, said so.
    let distinct: Vec<_> =
        trials.iter().map(|t| ambidex::adaptive::explore::Trial { path: None, ..t.clone() }).collect();
    let e = cross_validate_per_task(&model, &distinct, 4, &fp, &mut rng).unwrap_err();
    assert!(
        e.to_string().contains("no task (explored path) was executed often enough for a 4-fold CV"),
        "{e}"
    );
    assert!(e.to_string().contains("needs 8 usable executions"), "{e}");
}
