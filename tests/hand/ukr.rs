//! Structured UKR on synthesised cap-turning demonstrations: training lowers the
//! leave-one-out error, the inverse mapping recovers latents, files round-trip and damaged
//! ones are refused, and the evaluation beats the PCA baseline.

use std::f64::consts::TAU;

use crate::hand_common;
use ambidex::hand::demos::{self, DemoSet, SynthConfig};
use ambidex::hand::ukr::{UkrConfig, UkrManifold};
use ambidex::hand::HandError;
use hand_common::{model, run, scratch_dir};

/// 5 radii x 2 sequences: small enough for debug builds.
fn small_set() -> DemoSet {
    demos::synthesize(&model(), &SynthConfig { sequences_per_radius: 2, seed: 11, ..SynthConfig::default() })
        .unwrap()
}

fn small_cfg(iterations: usize) -> UkrConfig {
    UkrConfig { iterations, ..UkrConfig::default() }
}

#[test]
fn training_reduces_leave_one_out_error_and_inverse_recovers_latents() {
    let set = small_set();
    let mut costs = Vec::new();
    // The optimiser from equally spaced latent times, with a weak pull to them.
    let cfg = UkrConfig { register_times: false, lambda_spacing: 0.02, ..small_cfg(30) };
    let ukr = UkrManifold::train(&set, &cfg, &mut |_, _, c| costs.push(c)).unwrap();
    assert_eq!(costs.len(), 30);
    assert!(ukr.loo_final < 0.8 * ukr.loo_initial, "LOO {} -> {}", ukr.loo_initial, ukr.loo_final);
    // Registering the sequences in time starts lower than equal spacing does.
    let registered = UkrManifold::train(&set, &small_cfg(0), &mut |_, _, _| {}).unwrap();
    assert!(
        registered.loo_initial < 0.9 * ukr.loo_initial,
        "LOO at the start: registered {} vs equally spaced {}",
        registered.loo_initial,
        ukr.loo_initial
    );
    assert!(costs.last().unwrap() < &costs[0]);
    // One latent radius per real radius (the default): its sequences share it, and it moved.
    let per_seq = ukr.sequence_radii();
    for (_, r, lat) in &per_seq {
        let same = per_seq.iter().filter(|p| (p.1 - r).abs() < 1e-9);
        assert!(same.clone().all(|p| (p.2 - lat).abs() < 1e-12), "radius {r}: {per_seq:?}");
    }
    assert!(per_seq.iter().any(|p| (p.2 - p.1).abs() > 1e-6), "{per_seq:?}");
    // Latent radii stay ordered like the real ones.
    let table = &ukr.radius_table;
    assert_eq!(table.len(), 5);
    assert!(table.windows(2).all(|w| w[1][1] > w[0][1]), "{table:?}");

    for (t, rr) in [(0.3, 0.02), (2.0, 0.025), (4.5, 0.03), (5.9, 0.022)] {
        let r = ukr.latent_radius_for(rr);
        let y = ukr.eval(t, r);
        let x = ukr.inverse(&y);
        let dt = ((x[0] - t + TAU / 2.0).rem_euclid(TAU) - TAU / 2.0).abs();
        // The posture at the recovered latent matches (the latents themselves up to what the
        // postures distinguish).
        let back = ukr.eval(x[0], x[1]);
        assert!(back.max_abs_diff(&y) < 0.5f64.to_radians(), "t {t} r {r}: got {x:?}");
        assert!(dt < 0.15 && (x[1] - r).abs() < 0.002, "t {t} r {r}: got {x:?}");
    }
}

#[test]
fn manifold_files_round_trip_and_damage_is_refused() {
    let set = small_set();
    let ukr = UkrManifold::train(&set, &small_cfg(5), &mut |_, _, _| {}).unwrap();
    let dir = scratch_dir("file");
    let f = dir.join("m.ukr");
    ukr.save(&f).unwrap();
    let back = UkrManifold::load(&f).unwrap();
    assert_eq!(back.latents, ukr.latents);
    assert_eq!(back.eval(1.0, 0.025), ukr.eval(1.0, 0.025));

    let bytes = std::fs::read(&f).unwrap();
    let reason = |b: &[u8]| match UkrManifold::from_bytes(b, &f) {
        Err(HandError::Manifold { reason, path }) => {
            assert_eq!(path, f);
            reason
        }
        other => panic!("expected a manifold error, got {other:?}"),
    };
    assert!(reason(b"hello").contains("AMBIDEX-UKR"));
    let mut flipped = bytes.clone();
    let n = flipped.len();
    flipped[n - 10] ^= 0x55;
    assert!(reason(&flipped).contains("checksum"));
    assert!(reason(&bytes[..n - 3]).contains("truncated"));
    let mut version = bytes.clone();
    version[12] = 9;
    assert!(reason(&version).contains("version 9"));
    // Through the CLI, the path is named.
    std::fs::write(dir.join("bad.ukr"), b"AMBIDEX-UKR\nxx").unwrap();
    let e = run(&[
        "ukr",
        "plot",
        dir.join("bad.ukr").to_str().unwrap(),
        "-o",
        dir.join("p.png").to_str().unwrap(),
    ])
    .unwrap_err()
    .to_string();
    assert!(e.contains("bad.ukr") && e.contains("truncated"), "{e}");
}

#[test]
fn eval_beats_pca_and_cli_train_plot_eval_work() {
    let dir = scratch_dir("cli");
    let demos_dir = dir.join("demos");
    std::fs::create_dir_all(&demos_dir).unwrap();
    let one_each = SynthConfig { sequences_per_radius: 1, seed: 11, ..SynthConfig::default() };
    demos::write_csv(&demos::synthesize(&model(), &one_each).unwrap(), &demos_dir.join("d.csv")).unwrap();
    let m = dir.join("m.ukr");
    let d = demos_dir.to_str().unwrap();
    assert_eq!(run(&["ukr", "train", d, "-o", m.to_str().unwrap(), "--iterations", "40"]).unwrap(), 0);
    let png = dir.join("grid.png");
    assert_eq!(
        run(&["ukr", "plot", m.to_str().unwrap(), "-o", png.to_str().unwrap(), "--cols", "4", "--rows", "3"])
            .unwrap(),
        0
    );
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);

    let ukr = UkrManifold::load(&m).unwrap();
    let set = demos::load(&demos_dir).unwrap();
    let report =
        ambidex::hand::ukr_eval::evaluate(&ukr, &set, &model(), &demos::LidGeometry::default(), &mut |_| {})
            .unwrap();
    assert_eq!(report.folds.len(), 3);
    assert!(report.loro_rmse_deg < report.loro_rmse_deg_pca, "{report:?}");
    assert!(report.recon_rmse_deg < 2.0, "{report:?}");
    assert!(report.eval_us > 0.0 && report.loro_rmse_deg.is_finite());
    assert_eq!(run(&["ukr", "eval", m.to_str().unwrap(), "--demos", d, "--json"]).unwrap(), 0);
}
