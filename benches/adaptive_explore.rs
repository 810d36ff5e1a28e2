//! Headline figure: exploration speed (the issue asks for 1000 trials in <= 60 s on one core).
//! One iteration explores 50 feasible T42 PP trials with a 30 mm cylinder.

use ambidex::adaptive::explore::{explore, ExploreParams};
use ambidex::adaptive::grasp::grasp_start;
use ambidex::adaptive::hand_model::HandModel;
use ambidex::adaptive::planar::{Disc, PlanarHand};
use criterion::{criterion_group, criterion_main, Criterion};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn bench(c: &mut Criterion) {
    let model = HandModel::load_named(&HandModel::default_dir(), "t42_pp").expect("hand file");
    let hand = PlanarHand::new(&model).expect("planar hand");
    let disc = Disc { radius_m: 0.015 };
    let start = grasp_start(&hand, &disc, model.grasp_preload_n).expect("grasp");
    let params = ExploreParams::default();
    let mut g = c.benchmark_group("adaptive");
    g.sample_size(10);
    g.bench_function("explore_50_trials_t42_pp_30mm", |b| {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        b.iter(|| explore(&model, &hand, &disc, &start, &params, 50, 1000, &mut rng, |_, _| {}).0.len())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
