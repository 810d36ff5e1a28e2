//! The whole offline pipeline on small trial counts: grasp start, exploration, experiment
//! replay, SQLite store, synergy extraction, task models, and the statechart file.

use ambidex::adaptive::experiment::{replay, ExperimentParams};
use ambidex::adaptive::explore::{explore, ExploreParams};
use ambidex::adaptive::grasp::grasp_start;
use ambidex::adaptive::hand_model::HandModel;
use ambidex::adaptive::pca::angle_up_to_sign_deg;
use ambidex::adaptive::planar::{Disc, PlanarHand};
use ambidex::adaptive::primitives::{extract_synergies, SynergyFile};
use ambidex::adaptive::store::{TrialSource, TrialStore};
use ambidex::adaptive::task_model::{cross_validate, ForestParams};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn pipeline_small() {
    let model = HandModel::load_named(&HandModel::default_dir(), "t42_pp").unwrap();
    let hand = PlanarHand::new(&model).unwrap();
    let disc = Disc { radius_m: 0.015 };
    let start = grasp_start(&hand, &disc, model.grasp_preload_n).unwrap();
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
