//! `ambidex adaptive primitives`: synergy sets (k-means + PCA) of the stored trials with the
//! range of object motion of each primitive; prints Tables I-III and writes the library
//! (`skills/primitives/HAND.yaml`).

use super::setup::{load, seed_for, setup, Sim, Start};
use super::Common;
use crate::adaptive::explore::ExploreParams;
use crate::adaptive::pca::angle_up_to_sign_deg;
use crate::adaptive::primitives::{
    extract_synergies, primitive_range, primitive_range_spatial, SynergyLibrary,
};
use crate::adaptive::store::{TrialSource, TrialStore};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

/// Table I of the seed (S1-PC1, S2-PC1), for the angle report. Model O's S2-PC1 in the seed
/// has two entries (two of the fingers), so only its S1-PC1 is compared.
fn table_one(hand: &str) -> Option<Vec<Vec<f64>>> {
    match hand {
        "t42_pp" => Some(vec![vec![0.7085, -0.7056], vec![-0.4694, 0.8829]]),
        "t42_pf" => Some(vec![vec![0.7072, -0.7070], vec![-0.4756, 0.8797]]),
        "p3" => Some(vec![vec![0.6842, -0.7292]]),
        "model_o" => Some(vec![vec![0.2708, 0.4282, 0.8370, 0.2067]]),
        _ => None,
    }
}

pub(super) fn run(
    common: &Common,
    diameters: &[f64],
    source: TrialSource,
    out: Option<PathBuf>,
    skip_ranges: bool,
) -> anyhow::Result<i32> {
    let s = setup(common)?;
    let store = TrialStore::open(&common.db_path()?)?;
    let mut files = Vec::new();
    for &d in diameters {
        let (trials, start) = load(&s, &store, common, d, source)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed_for(common.seed, d));
        let mut file =
            extract_synergies(&s.model, &trials, d * 1e-3, source.as_str(), start.motors_rad(), &mut rng)?;
        file.object_shape = s.shape().into();
        let threshold = ExploreParams::default().stability_threshold;
        for set in file.synergy_sets.iter_mut().filter(|_| !skip_ranges) {
            set.ranges = set
                .components
                .iter()
                .map(|c| match (&s.sim, &start) {
                    (Sim::Planar(h), Start::Planar(disc, g)) => {
                        primitive_range(&s.model, h, disc, g, c, threshold)
                    }
                    (Sim::Spatial(h), Start::Spatial(sphere, g)) => {
                        primitive_range_spatial(&s.model, h, sphere, g, c, threshold)
                    }
                    _ => unreachable!("the start is built for the hand's kind"),
                })
                .collect();
        }
        files.push(file);
    }
    // Table I analogue.
    println!("Synergy sets of {} ({} trials)", s.model.hand, source.as_str());
    println!(
        "{:>8} {:>4} {:>6} {:>3} {:>28} {:>8} {:>12}",
        "size", "set", "trials", "PC", "component", "var %", "vs Table I"
    );
    for f in &files {
        println!(
            "{:>8} k={} (chosen by best silhouette, silhouette {:?})",
            format!("{:.0} mm", f.object_diameter_m * 1e3),
            f.k,
            f.k_scores.iter().map(|(k, s)| format!("{k}:{s:.3}")).collect::<Vec<_>>()
        );
        for (si, set) in f.synergy_sets.iter().enumerate() {
            for (pi, c) in set.components.iter().enumerate() {
                let vs = table_one(&s.model.hand)
                    .and_then(|t| {
                        (pi == 0 && si < t.len() && t[si].len() == c.len())
                            .then(|| angle_up_to_sign_deg(c, &t[si]))
                    })
                    .map_or(String::new(), |a| format!("{a:.1} deg"));
                println!(
                    "{:>8} {:>4} {:>6} {:>3} {:>28} {:>8.1} {:>12}",
                    "",
                    set.name,
                    set.trials,
                    pi + 1,
                    format!("{:.4?}", c),
                    100.0 * set.explained_variance[pi],
                    vs
                );
            }
        }
    }
    // Table II analogue.
    println!("\nRanges of object motion per primitive (from the grasp start, x/y mm, theta deg)");
    for f in &files {
        for set in &f.synergy_sets {
            for (pi, r) in set.ranges.iter().enumerate() {
                println!(
                    "{:>6.0} mm {}-PC{}: x [{:7.2}, {:7.2}]  y [{:7.2}, {:7.2}]  theta [{:7.2}, {:7.2}]",
                    f.object_diameter_m * 1e3,
                    set.name,
                    pi + 1,
                    r.x_mm[0],
                    r.x_mm[1],
                    r.y_mm[0],
                    r.y_mm[1],
                    r.theta_deg[0],
                    r.theta_deg[1]
                );
            }
        }
    }
    // Table III analogue.
    println!("\nPC1 coefficients across object sizes");
    for f in &files {
        let pcs: Vec<String> =
            f.synergy_sets.iter().map(|set| format!("{}-PC1 {:.4?}", set.name, set.components[0])).collect();
        println!("{:>6.0} mm  {}", f.object_diameter_m * 1e3, pcs.join("  "));
    }
    // Not into the shipped library of the checkout: a data directory, unless told where.
    let path = match out {
        Some(p) => p,
        None => crate::assets::data_file(format!("primitives/{}.yaml", s.model.hand))?,
    };
    if let Some(p) = path.parent() {
        std::fs::create_dir_all(p)?;
    }
    let lib = SynergyLibrary { hand: s.model.hand.clone(), sizes: files };
    std::fs::write(&path, serde_yaml::to_string(&lib)?)?;
    println!(
        "\nwrote {} (use it with `adaptive run --primitives` or the adaptive node's `primitives`)",
        path.display()
    );
    Ok(0)
}
