//! Manipulation primitives (adaptive-hand-primitives.txt, Sec. III-C/D, V).
//!
//! Every trial is annotated with the seed's features: the final object pose (x, y, theta) and
//! the motor positions at the start and the end. The features are standardised and clustered
//! with k-means; k is chosen by the best mean silhouette over k = 2..=6 (the seed used an
//! expert; the silhouette stands in for that judgement and its scores are written out). Each
//! cluster's motor samples (normalised to [0, 1] as the OpenHand driver commands them) are
//! projected by PCA: the components are the cluster's synergy set S1, S2, ... (ordered by the
//! number of trials), with their explained variance.
//!
//! The range of object motion of a primitive (Table II) is measured by driving the primitive
//! from the grasp start in the quasistatic model, in both directions, until the grasp is less
//! stable than the stability threshold.

use super::explore::Trial;
use super::grasp::GraspStart;
use super::hand_model::HandModel;
use super::kmeans::{choose_k, Clustering};
use super::pca::pca;
use super::planar::{Disc, PlanarHand};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Object motion range of one primitive, relative to the grasp start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct ObjectRange {
    pub x_mm: [f64; 2],
    pub y_mm: [f64; 2],
    pub theta_deg: [f64; 2],
    /// Amplitude range [min, max] (normalised motor units) over which the grasp held.
    pub amplitude: [f64; 2],
}

/// One synergy set: the PCA of one cluster.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SynergySet {
    pub name: String,
    pub trials: usize,
    /// Mean normalised motor position of the cluster's samples.
    pub mean: Vec<f64>,
    /// Principal components (unit vectors in normalised motor space), PC1 first.
    pub components: Vec<Vec<f64>>,
    pub explained_variance: Vec<f64>,
    /// Range of object motion per component, when measured.
    #[serde(default)]
    pub ranges: Vec<ObjectRange>,
}

/// `skills/primitives/HAND.yaml`: the synergy sets of a hand for every object size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SynergyLibrary {
    pub hand: String,
    pub sizes: Vec<SynergyFile>,
}

/// The synergy sets of one hand and object, as written to `skills/primitives/HAND.yaml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SynergyFile {
    pub hand: String,
    pub object_shape: String,
    pub object_diameter_m: f64,
    pub source: String,
    pub trials: usize,
    pub k: usize,
    /// How k was chosen and the score of every candidate.
    pub k_selection: String,
    pub k_scores: Vec<(usize, f64)>,
    /// Normalised motor positions of the grasp start (the origin of every primitive).
    pub grasp_motors: Vec<f64>,
    pub synergy_sets: Vec<SynergySet>,
}

/// The seed's features of one trial: final pose (mm, mm, deg), start and end motors (normalised).
pub fn trial_features(model: &HandModel, t: &Trial) -> Option<Vec<f64>> {
    let first = t.samples.first()?;
    let last = t.samples.last()?;
    let mut f = vec![last.object.x_m * 1e3, last.object.y_m * 1e3, last.object.theta_rad.to_degrees()];
    for s in [first, last] {
        for (m, v) in s.motors_rad.iter().enumerate() {
            f.push(model.normalise(m, *v));
        }
    }
    Some(f)
}

/// z-scores per column; constant columns become 0.
pub fn standardise(rows: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = rows.len() as f64;
    let d = rows.first().map_or(0, |r| r.len());
    let mut out = rows.to_vec();
    for j in 0..d {
        let mean = rows.iter().map(|r| r[j]).sum::<f64>() / n;
        let sd = (rows.iter().map(|r| (r[j] - mean).powi(2)).sum::<f64>() / n).sqrt();
        for r in out.iter_mut() {
            r[j] = if sd > 1e-12 { (r[j] - mean) / sd } else { 0.0 };
        }
    }
    out
}

#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum PrimitiveError {
    #[error("need at least {need} trials to cluster, have {have}")]
    TooFewTrials { need: usize, have: usize },
}

/// k, the clustering, and the silhouette score of every candidate k.
pub type KChoice = (usize, Clustering, Vec<(usize, f64)>);

/// Clusters the trials and returns (k, clustering, silhouette scores).
pub fn cluster_trials(
    model: &HandModel,
    trials: &[Trial],
    rng: &mut ChaCha8Rng,
) -> Result<KChoice, PrimitiveError> {
    let feats: Vec<Vec<f64>> = trials.iter().filter_map(|t| trial_features(model, t)).collect();
    if feats.len() < 6 {
        return Err(PrimitiveError::TooFewTrials { need: 6, have: feats.len() });
    }
    let z = standardise(&feats);
    Ok(choose_k(&z, 2..=6, 8, rng))
}

/// Extracts synergy sets from trials (k-means on features, PCA per cluster).
pub fn extract_synergies(
    model: &HandModel,
    trials: &[Trial],
    object_diameter_m: f64,
    source: &str,
    grasp_motors_rad: &[f64],
    rng: &mut ChaCha8Rng,
) -> Result<SynergyFile, PrimitiveError> {
    let trials: Vec<&Trial> = trials.iter().filter(|t| !t.samples.is_empty()).collect();
    let owned: Vec<Trial> = trials.iter().map(|t| (*t).clone()).collect();
    let (k, clustering, scores) = cluster_trials(model, &owned, rng)?;
    let mut sets = Vec::new();
    for c in 0..k {
        let members: Vec<&Trial> =
            owned.iter().zip(&clustering.labels).filter(|(_, &l)| l == c).map(|(t, _)| t).collect();
        let rows: Vec<Vec<f64>> = members
            .iter()
            .flat_map(|t| t.samples.iter())
            .map(|s| s.motors_rad.iter().enumerate().map(|(m, v)| model.normalise(m, *v)).collect())
            .collect();
        if let Some(p) = pca(&rows) {
            sets.push(SynergySet {
                name: String::new(),
                trials: members.len(),
                mean: p.mean,
                components: p.components,
                explained_variance: p.explained_variance_ratio,
                ranges: Vec::new(),
            });
        }
    }
    sets.sort_by_key(|s| std::cmp::Reverse(s.trials));
    for (i, s) in sets.iter_mut().enumerate() {
        s.name = format!("S{}", i + 1);
    }
    Ok(SynergyFile {
        hand: model.hand.clone(),
        object_shape: "cylinder".into(),
        object_diameter_m,
        source: source.into(),
        trials: owned.len(),
        k,
        k_selection: "k-means++ (8 restarts) on standardised seed features; k in 2..=6 with the largest mean silhouette".into(),
        k_scores: scores,
        grasp_motors: grasp_motors_rad.iter().enumerate().map(|(m, v)| model.normalise(m, *v)).collect(),
        synergy_sets: sets,
    })
}

/// Drives `component` (normalised motor units) from the grasp start until the grasp is less
/// stable than `stability_threshold`, both ways, and returns the object motion range.
pub fn primitive_range(
    model: &HandModel,
    hand: &PlanarHand,
    disc: &Disc,
    start: &GraspStart,
    component: &[f64],
    stability_threshold: f64,
) -> ObjectRange {
    let o = start.equilibrium.state.object;
    let mut r = ObjectRange::default();
    let step = 0.004;
    let rolling = vec![true; hand.n_fingers()];
    for dir in [1.0, -1.0] {
        let mut state = start.equilibrium.state.clone();
        for i in 1..=250 {
            let a = dir * step * i as f64;
            let motors: Vec<f64> = start
                .motors_rad
                .iter()
                .enumerate()
                .map(|(m, v)| model.denormalise(m, model.normalise(m, *v) + a * component[m]))
                .collect();
            if motors
                .iter()
                .enumerate()
                .any(|(m, v)| *v < model.motors[m].range_rad[0] || *v > model.motors[m].range_rad[1])
            {
                break;
            }
            let Ok(eq) = hand.equilibrium(disc, &motors, &state, &start.refs, &rolling) else {
                break;
            };
            if eq.stability < stability_threshold {
                break;
            }
            state = eq.state;
            let p = state.object;
            let dx = (p.x_m - o.x_m) * 1e3;
            let dy = (p.y_m - o.y_m) * 1e3;
            let dt = (p.theta_rad - o.theta_rad).to_degrees();
            r.x_mm = [r.x_mm[0].min(dx), r.x_mm[1].max(dx)];
            r.y_mm = [r.y_mm[0].min(dy), r.y_mm[1].max(dy)];
            r.theta_deg = [r.theta_deg[0].min(dt), r.theta_deg[1].max(dt)];
            r.amplitude = [r.amplitude[0].min(a), r.amplitude[1].max(a)];
        }
    }
    r
}

impl SynergyLibrary {
    /// Loads `skills/primitives/HAND.yaml`.
    pub fn load(path: &std::path::Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        serde_yaml::from_str(&text).map_err(|e| {
            let loc = e.location().map_or(String::new(), |l| format!(":{}:{}", l.line(), l.column()));
            format!("{}{loc}: {e}", path.display())
        })
    }

    /// The synergy sets extracted for the object size nearest to `diameter_m`.
    pub fn nearest_size(&self, diameter_m: f64) -> Option<&SynergyFile> {
        self.sizes.iter().min_by(|a, b| {
            (a.object_diameter_m - diameter_m).abs().total_cmp(&(b.object_diameter_m - diameter_m).abs())
        })
    }
}

impl SynergyFile {
    pub fn to_yaml(&self) -> Result<String, serde_yaml::Error> {
        serde_yaml::to_string(self)
    }

    pub fn from_yaml(text: &str) -> Result<Self, serde_yaml::Error> {
        serde_yaml::from_str(text)
    }
}
