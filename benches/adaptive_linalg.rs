//! Dense linear algebra over trial data, nalgebra (the earlier code) against faer (the code path
//! now): the synergy PCA (`adaptive::pca`) and the task models' quadratic ridge least squares
//! (`adaptive::least_squares`).
//!
//! Inputs are those of `ambidex adaptive explore --hand t42_pp --diameter-mm 30 --trials 300`
//! (seed 1): the normalised motor positions of every sample (PCA, 2 columns) and the quadratic
//! basis of every sample's smoothed pose features (least squares, 10 columns), the shapes that
//! `ambidex adaptive primitives` and `eval` see. Model O's shapes (4 motors; a 6-D pose, 28
//! basis columns) are drawn by seed at the same row count.
//!
//! Short run: `cargo bench --bench adaptive_linalg -- --warm-up-time 1 --measurement-time 3`.

use ambidex::adaptive::explore::{explore, ExploreParams};
use ambidex::adaptive::grasp::grasp_start;
use ambidex::adaptive::hand_model::HandModel;
use ambidex::adaptive::least_squares::{ridge_least_squares_faer, ridge_least_squares_nalgebra};
use ambidex::adaptive::pca::{pca_faer, pca_nalgebra};
use ambidex::adaptive::planar::{Disc, PlanarHand};
use ambidex::adaptive::task_model::{quadratic_basis, trajectory_features, trial_poses, ForestParams};
use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Rows of the 300 explored T42 PP trials: (normalised motors, quadratic pose basis, motor 0's
/// normalised position as the fit's target).
fn t42_pp_rows() -> (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>) {
    let model = HandModel::load_named(&HandModel::default_dir(), "t42_pp").expect("hand file");
    let hand = PlanarHand::new(&model).expect("planar hand");
    let disc = Disc { radius_m: 0.015 };
    let start = grasp_start(&hand, &disc, model.grasp_preload_n).expect("grasp");
    // The CLI's seed for --seed 1 and 30 mm.
    let mut rng = ChaCha8Rng::seed_from_u64(1 ^ 30_000);
    let (trials, _) =
        explore(&model, &hand, &disc, &start, &ExploreParams::default(), 300, 6000, &mut rng, |_, _| {});
    let motors: Vec<Vec<f64>> =
        trials.iter().flat_map(|t| &t.samples).map(|s| model.normalise_all(&s.motors_rad)).collect();
    let params = ForestParams::default();
    let d = trials[0].samples[0].pose_features().len();
    let basis: Vec<Vec<f64>> = trials
        .iter()
        .flat_map(|t| trajectory_features(&trial_poses(t), &params))
        .map(|r| quadratic_basis(&r, d))
        .collect();
    let y: Vec<f64> =
        trials.iter().flat_map(|t| &t.samples).map(|s| model.normalise(0, s.motors_rad[0])).collect();
    (motors, basis, y)
}

/// `n` rows of `d` motor-like values and `n` quadratic bases of a `pose_dim`-D pose, by seed.
fn drawn_rows(n: usize, d: usize, pose_dim: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let motors: Vec<Vec<f64>> = (0..n)
        .map(|_| {
            let a: f64 = rng.gen_range(-0.3..0.3);
            (0..d).map(|j| 0.5 + a * (j as f64 + 0.5).cos() + rng.gen_range(-0.05..0.05)).collect()
        })
        .collect();
    let basis: Vec<Vec<f64>> = (0..n)
        .map(|_| {
            let p: Vec<f64> = (0..pose_dim).map(|_| rng.gen_range(-30.0..30.0)).collect();
            quadratic_basis(&p, pose_dim)
        })
        .collect();
    let y: Vec<f64> = basis
        .iter()
        .map(|b| 0.5 + 0.01 * b[1] - 1e-4 * b[pose_dim + 1] + rng.gen_range(-0.01..0.01))
        .collect();
    (motors, basis, y)
}

fn bench(c: &mut Criterion) {
    let (motors, basis, y) = t42_pp_rows();
    let n = motors.len();
    println!(
        "t42_pp 30 mm, 300 explored trials: {n} samples, PCA {} columns, basis {} columns",
        motors[0].len(),
        basis[0].len()
    );
    let (o_motors, o_basis, o_y) = drawn_rows(n, 4, 6, 2);
    let cases = [("t42_pp", &motors, &basis, &y), ("model_o_shape", &o_motors, &o_basis, &o_y)];

    let mut g = c.benchmark_group("adaptive_pca");
    for (name, m, _, _) in &cases {
        let id = format!("{name}_{}x{}", m.len(), m[0].len());
        g.bench_with_input(BenchmarkId::new("nalgebra", &id), m, |b, m| {
            b.iter(|| pca_nalgebra(black_box(m)))
        });
        g.bench_with_input(BenchmarkId::new("faer", &id), m, |b, m| b.iter(|| pca_faer(black_box(m))));
    }
    g.finish();

    let mut g = c.benchmark_group("adaptive_least_squares");
    for (name, _, a, y) in &cases {
        let id = format!("{name}_{}x{}", a.len(), a[0].len());
        g.bench_with_input(BenchmarkId::new("nalgebra", &id), &(a, y), |b, (a, y)| {
            b.iter(|| ridge_least_squares_nalgebra(black_box(a), black_box(y)))
        });
        g.bench_with_input(BenchmarkId::new("faer", &id), &(a, y), |b, (a, y)| {
            b.iter(|| ridge_least_squares_faer(black_box(a), black_box(y)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
