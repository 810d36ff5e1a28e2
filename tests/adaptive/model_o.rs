//! Model O (spatial): the hand file, the grasp of a sphere, exploration that moves the sphere,
//! the experiment replay, the store round trip of 6-D poses, the task models, and a malformed
//! hand file.

use ambidex::adaptive::experiment::{replay_spatial, ExperimentParams};
use ambidex::adaptive::explore::{explore_spatial, ExploreParams};
use ambidex::adaptive::grasp::grasp_start_spatial;
use ambidex::adaptive::hand_model::HandModel;
use ambidex::adaptive::primitives::primitive_range_spatial;
use ambidex::adaptive::spatial::{SpatialHand, Sphere};
use ambidex::adaptive::store::{TrialSource, TrialStore};
use ambidex::adaptive::task_model::{cross_validate, ForestParams};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;

fn model_o() -> (HandModel, SpatialHand) {
    let m = HandModel::load_named(&HandModel::default_dir(), "model_o").unwrap();
    let h = SpatialHand::new(&m).unwrap();
    (m, h)
}

#[test]
fn model_o_moves_the_sphere_and_is_deterministic() {
    let (m, h) = model_o();
    let sphere = Sphere { radius_m: 0.02 };
    let g = grasp_start_spatial(&h, &sphere, m.grasp_preload_n).unwrap();
    assert!(g.equilibrium.stability > 0.0);
    assert!(g.q_dc_m < 0.005, "Q_DC {}", g.q_dc_m);
    assert!(g.equilibrium.contacts.iter().all(|c| c.normal_n > 0.0));
    let params = ExploreParams::default();
    let run = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        explore_spatial(&m, &h, &sphere, &g, &params, 6, 400, &mut rng, |_, _| {}).0
    };
    let trials = run(3);
    assert_eq!(trials, run(3));
    assert_eq!(trials.len(), 6);
    for t in &trials {
        assert!(t.path_length_m() >= params.length_threshold_m);
        let (a, b) = (&t.samples[0], &t.samples[t.samples.len() - 1]);
        let oa = a.out_of_plane.unwrap();
        let ob = b.out_of_plane.unwrap();
        let moved = ((a.object.x_m - b.object.x_m).powi(2)
            + (a.object.y_m - b.object.y_m).powi(2)
            + (oa.z_m - ob.z_m).powi(2))
        .sqrt();
        assert!(moved > 1e-3, "the sphere moved {moved} m");
        assert_eq!(a.motors_rad.len(), 4);
    }
    // Driving the abduction motor alone moves the sphere (Table II analogue of a primitive).
    let r = primitive_range_spatial(&m, &h, &sphere, &g, &[0.0, 0.0, 0.0, 1.0], params.stability_threshold);
    assert!(r.amplitude[1] > 0.0 && r.y_mm[1] - r.y_mm[0] > 0.5, "{r:?}");
    // Locking the abduction motor keeps it at the grasp.
    let locked = ExploreParams { locked_mask: 1 << 3, ..params };
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (lt, _) = explore_spatial(&m, &h, &sphere, &g, &locked, 3, 400, &mut rng, |_, _| {});
    for t in &lt {
        assert!(t.samples.iter().all(|s| s.motors_rad[3] == g.motors_rad[3]));
    }
}

#[test]
fn model_o_replay_store_and_task_models() {
    let (m, h) = model_o();
    let sphere = Sphere { radius_m: 0.02 };
    let g = grasp_start_spatial(&h, &sphere, m.grasp_preload_n).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let (explored, _) =
        explore_spatial(&m, &h, &sphere, &g, &ExploreParams::default(), 12, 800, &mut rng, |_, _| {});
    let params = ExperimentParams { samples_per_step: 2, ..Default::default() };
    let exp: Vec<_> =
        explored.iter().map(|t| replay_spatial(&m, &h, &sphere, &g, t, &params, &mut rng)).collect();
    assert!(exp.iter().all(|t| !t.samples.is_empty() && t.samples[0].out_of_plane.is_some()));
    let mut store = TrialStore::in_memory().unwrap();
    let hid = store.upsert_hand("model_o", 4, "hand: model_o").unwrap();
    let oid = store.object_id("sphere", 0.04).unwrap();
    store.insert_trials(hid, oid, TrialSource::Experiment, Some(9), &exp).unwrap();
    let back = store.load_trials(hid, oid, Some(TrialSource::Experiment), 4).unwrap();
    assert_eq!(back.len(), exp.len());
    for (a, b) in back.iter().zip(&exp) {
        // Replays have no stability (NaN), so compare the recorded parts.
        assert_eq!(a.samples.len(), b.samples.len());
        for (x, y) in a.samples.iter().zip(&b.samples) {
            assert_eq!((&x.motors_rad, x.object, x.out_of_plane), (&y.motors_rad, y.object, y.out_of_plane));
        }
    }
    let fp = ForestParams { n_trees: 6, ..Default::default() };
    let cv = cross_validate(&m, &back, 3, &fp, false, &mut rng).unwrap();
    assert!(cv.similarity_pct > 80.0 && cv.similarity_pct <= 100.0, "{cv:?}");
}

#[test]
fn malformed_model_o_file_is_a_located_error() {
    let text = std::fs::read_to_string(HandModel::default_dir().join("model_o.yaml")).unwrap();
    // A YAML type error: line and column.
    let broken = text.replacen("friction: 0.6", "friction: [0.6", 1);
    let e = HandModel::from_yaml_str(&broken, Path::new("model_o.yaml")).unwrap_err().to_string();
    assert!(e.starts_with("model_o.yaml:"), "{e}");
    let line: usize = e.split(':').nth(1).unwrap().parse().unwrap();
    assert!(line >= 4, "{e}");
    // A spatial finger without a lateral flexure stiffness: the element and the reason.
    let broken = text.replacen("lateral_stiffness_nm_per_rad: ", "lateral_limit_rad: ", 1);
    let e = HandModel::from_yaml_str(&broken, Path::new("model_o.yaml")).unwrap_err().to_string();
    assert!(e.contains("fingers[0] (thumb).phalanges") && e.contains("lateral_stiffness"), "{e}");
    // A planar base on a spatial hand.
    let broken = text.replacen("base_m: [0.0, -0.028000, 0.0]", "base_m: [0.0, -0.028]", 1);
    let e = HandModel::from_yaml_str(&broken, Path::new("model_o.yaml")).unwrap_err().to_string();
    assert!(e.contains("base_m") && e.contains("3 coordinates"), "{e}");
}
