//! Manipulation primitives (adaptive-hand-primitives.txt, Sec. III-C/D, V).
//!
//! Every trial is annotated with the seed's features: the final object pose (x, y, theta) and
//! the motor positions at the start and the end. The features are standardised and clustered
//! with k-means; k is chosen by the best mean silhouette over k = 2..=6 (the seed used an
//! expert; the silhouette stands in for that judgement and its scores are written out). Each
//! cluster's motor samples (normalised to [0, 1] as the OpenHand driver commands them) are
//! projected by PCA: the components are the cluster's synergy set S1, S2, ... (ordered by the
//! number of trials), with their explained variance. Two clusters that are the same primitive
//! driven in opposite directions from the grasp are pooled into one set first
//! ([`opposite_pairs`]).
//!
//! The range of object motion of a primitive (Table II) is measured by driving the primitive
//! from the grasp start in the quasistatic model, in both directions, until the grasp is less
//! stable than the stability threshold.

use super::explore::Trial;
use super::grasp::{GraspStart, SpatialGraspStart};
use super::hand_model::HandModel;
use super::kmeans::{choose_k, Clustering};
use super::pca::pca;
use super::planar::{Disc, PlanarHand};
use super::spatial::{SpatialHand, Sphere};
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
    /// The k-means clusters (labels) this set was built from: one, or two that are the same
    /// primitive driven in opposite directions (see [`opposite_pairs`]).
    #[serde(default)]
    pub clusters: Vec<usize>,
}

/// Cosine of the largest angle between two PC1 lines that still count as one primitive.
const SAME_LINE_COS: f64 = 0.866; // 30 deg
/// Cosine below which two clusters' mean motions from the grasp point in opposite directions.
const OPPOSITE_COS: f64 = -0.5;

fn cosine(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let na = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    let nb = b.iter().map(|x| x * x).sum::<f64>().sqrt();
    if na < 1e-12 || nb < 1e-12 {
        return 0.0;
    }
    d / (na * nb)
}

/// Groups clusters into synergy sets. A primitive is driven with positive and negative
/// amplitudes from the grasp start (Table II of the seed gives symmetric ranges), but k-means
/// on the seed's features (final pose, start and end motors) separates the trials that moved
/// the object one way from those that moved it the other way whenever the two halves are far
/// apart, which happens for large objects. Two clusters whose PC1 lines are within 30 deg and
/// whose mean motions from the grasp start point in opposite directions (cosine below -0.5)
/// are therefore one primitive seen from both ends and are pooled; each cluster is pooled at
/// most once, the most opposite pairs first. This rule stands in for the seed's expert review
/// of the clusters' structure. Returns the groups of cluster labels.
pub fn opposite_pairs(cluster_rows: &[Vec<Vec<f64>>], grasp: &[f64]) -> Vec<Vec<usize>> {
    let k = cluster_rows.len();
    let info: Vec<Option<(Vec<f64>, Vec<f64>)>> = cluster_rows
        .iter()
        .map(|rows| {
            let p = pca(rows)?;
            let disp: Vec<f64> = p.mean.iter().zip(grasp).map(|(m, g)| m - g).collect();
            Some((p.components[0].clone(), disp))
        })
        .collect();
    let mut pairs = Vec::new();
    for i in 0..k {
        for j in (i + 1)..k {
            let (Some((pi, di)), Some((pj, dj))) = (&info[i], &info[j]) else {
                continue;
            };
            let opposite = cosine(di, dj);
            if cosine(pi, pj).abs() >= SAME_LINE_COS && opposite <= OPPOSITE_COS {
                pairs.push((opposite, i, j));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut used = vec![false; k];
    let mut groups = Vec::new();
    for (_, i, j) in pairs {
        if !used[i] && !used[j] {
            used[i] = true;
            used[j] = true;
            groups.push(vec![i, j]);
        }
    }
    groups.extend((0..k).filter(|c| !used[*c]).map(|c| vec![c]));
    groups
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Two half-lines from the grasp along one direction pool; a third, crossing one does not.
    #[test]
    fn opposite_halves_pool_and_others_stay() {
        let g = vec![0.5, 0.5];
        let ray = |dx: f64, dy: f64, wobble: f64| -> Vec<Vec<f64>> {
            (0..40)
                .map(|i| {
                    let t = i as f64 * 0.005;
                    let w = if i % 2 == 0 { wobble } else { -wobble };
                    vec![0.5 + t * dx - w * dy, 0.5 + t * dy + w * dx]
                })
                .collect()
        };
        let a = ray(0.8, -0.6, 0.002);
        let b = ray(-0.7, 0.7, 0.002);
        let c = ray(0.6, 0.8, 0.002);
        let groups = opposite_pairs(&[a, b, c], &g);
        assert_eq!(groups, vec![vec![0, 1], vec![2]]);
        // Two rays the same way are different clusters of one direction, not pooled.
        let d = ray(0.8, -0.6, 0.002);
        let e = ray(0.75, -0.66, 0.004);
        assert_eq!(opposite_pairs(&[d, e], &g), vec![vec![0], vec![1]]);
    }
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
    let norm_rows = |members: &[&Trial]| -> Vec<Vec<f64>> {
        members.iter().flat_map(|t| t.samples.iter()).map(|s| model.normalise_all(&s.motors_rad)).collect()
    };
    let grasp: Vec<f64> = model.normalise_all(grasp_motors_rad);
    let cluster_rows: Vec<Vec<Vec<f64>>> = (0..k)
        .map(|c| {
            let members: Vec<&Trial> =
                owned.iter().zip(&clustering.labels).filter(|(_, &l)| l == c).map(|(t, _)| t).collect();
            norm_rows(&members)
        })
        .collect();
    let groups = opposite_pairs(&cluster_rows, &grasp);
    let mut sets = Vec::new();
    for g in &groups {
        let rows: Vec<Vec<f64>> = g.iter().flat_map(|&c| cluster_rows[c].iter().cloned()).collect();
        let trials = g.iter().map(|&c| clustering.labels.iter().filter(|&&l| l == c).count()).sum();
        if let Some(p) = pca(&rows) {
            sets.push(SynergySet {
                name: String::new(),
                trials,
                mean: p.mean,
                components: p.components,
                explained_variance: p.explained_variance_ratio,
                ranges: Vec::new(),
                clusters: g.clone(),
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
        k_selection: "k-means++ (8 restarts) on standardised seed features; k in 2..=6 with the largest mean silhouette; clusters that are one primitive driven both ways pooled (PC1 lines within 30 deg, opposite mean motions)".into(),
        k_scores: scores,
        grasp_motors: model.normalise_all(grasp_motors_rad),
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
            let Some(motors) = motors_along(model, &start.motors_rad, component, a) else {
                break;
            };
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
            r.include(dx, dy, dt, a);
        }
    }
    r
}

/// [`primitive_range`] for a spatial hand and a sphere (x, y, z would be the same; the table
/// reports x, y and the rotation about z, the in-plane part of the pose).
pub fn primitive_range_spatial(
    model: &HandModel,
    hand: &SpatialHand,
    sphere: &Sphere,
    start: &SpatialGraspStart,
    component: &[f64],
    stability_threshold: f64,
) -> ObjectRange {
    let o = start.equilibrium.state.object;
    let mut r = ObjectRange::default();
    let step = 0.004;
    for dir in [1.0, -1.0] {
        let mut state = start.equilibrium.state.clone();
        let mut refs = start.refs.clone();
        for i in 1..=250 {
            let a = dir * step * i as f64;
            let Some(motors) = motors_along(model, &start.motors_rad, component, a) else {
                break;
            };
            let Ok(eq) = hand.equilibrium(sphere, &motors, &state, &refs) else {
                break;
            };
            if eq.stability < stability_threshold {
                break;
            }
            state = eq.state;
            refs = hand.rolling_refs(&state, &motors, sphere);
            let p = state.object;
            let dx = (p.position_m[0] - o.position_m[0]) * 1e3;
            let dy = (p.position_m[1] - o.position_m[1]) * 1e3;
            let dt = (p.rotation_rad[2] - o.rotation_rad[2]).to_degrees();
            r.include(dx, dy, dt, a);
        }
    }
    r
}

/// Motor positions (rad) at amplitude `a` along `component` (normalised units) from `start_rad`;
/// `None` when a motor leaves its range.
fn motors_along(model: &HandModel, start_rad: &[f64], component: &[f64], a: f64) -> Option<Vec<f64>> {
    let motors: Vec<f64> = start_rad
        .iter()
        .enumerate()
        .map(|(m, v)| model.denormalise(m, model.normalise(m, *v) + a * component[m]))
        .collect();
    let inside = motors
        .iter()
        .enumerate()
        .all(|(m, v)| *v >= model.motors[m].range_rad[0] && *v <= model.motors[m].range_rad[1]);
    inside.then_some(motors)
}

impl ObjectRange {
    /// Widens the ranges to hold an object displacement (mm, mm, deg) reached at amplitude `a`.
    fn include(&mut self, dx_mm: f64, dy_mm: f64, dtheta_deg: f64, a: f64) {
        self.x_mm = [self.x_mm[0].min(dx_mm), self.x_mm[1].max(dx_mm)];
        self.y_mm = [self.y_mm[0].min(dy_mm), self.y_mm[1].max(dy_mm)];
        self.theta_deg = [self.theta_deg[0].min(dtheta_deg), self.theta_deg[1].max(dtheta_deg)];
        self.amplitude = [self.amplitude[0].min(a), self.amplitude[1].max(a)];
    }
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
