//! Task-specific models (task-specific-models.txt, Sec. II-E, III-F).
//!
//! Offline: the trials are clustered (k-means on the seed's features, k by silhouette); for each
//! cluster one random-forest regressor per motor maps the object pose along the trajectory to
//! the normalised motor position (the inverse of the hand-object Jacobian, in motor space); a
//! random-forest classifier maps the user's (start pose, end pose) to the cluster.
//! Online: the user's start and end poses pick the model; the model turns an object trajectory
//! into a motor trajectory.
//!
//! Evaluation: the similarity S = 100 (1 − RMS(pa − pe) / RMS(pa)) % between actual and
//! estimated normalised motor trajectories of a trial, 10-fold cross-validated over trials.

use super::explore::Trial;
use super::hand_model::HandModel;
use super::kmeans::choose_k;
use super::planar::Pose2;
use super::primitives::{standardise, trial_features};
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use smartcore::ensemble::random_forest_classifier::{
    RandomForestClassifier, RandomForestClassifierParameters,
};
use smartcore::ensemble::random_forest_regressor::{RandomForestRegressor, RandomForestRegressorParameters};
use smartcore::linalg::basic::matrix::DenseMatrix;

type Regressor = RandomForestRegressor<f64, f64, DenseMatrix<f64>, Vec<f64>>;
type Classifier = RandomForestClassifier<f64, u32, DenseMatrix<f64>, Vec<u32>>;

#[derive(Debug, thiserror::Error)]
pub enum TaskModelError {
    #[error("need at least {need} trials, have {have}")]
    TooFewTrials { need: usize, have: usize },
    #[error("random forest: {0}")]
    Forest(String),
}

fn forest_err(e: smartcore::error::Failed) -> TaskModelError {
    TaskModelError::Forest(e.to_string())
}

/// Which parts of the object trajectory the regressors see.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inputs {
    /// The pose at the instant.
    Pose,
    /// The pose and the time since the start of the trajectory.
    PoseTime,
    /// The pose, the time, and the trajectory's end pose (the user's goal).
    PoseTimeGoal,
}

/// Forest sizes, inputs and seeds.
#[derive(Debug, Clone, Copy)]
pub struct ForestParams {
    pub n_trees: usize,
    pub min_samples_leaf: usize,
    pub seed: u64,
    pub inputs: Inputs,
    /// Half width of the centred moving average applied to the measured poses (samples).
    pub smoothing_half_window: usize,
    /// Time between samples (s).
    pub sample_period_s: f64,
}

impl Default for ForestParams {
    fn default() -> Self {
        Self {
            n_trees: 40,
            min_samples_leaf: 2,
            seed: 7,
            inputs: Inputs::PoseTimeGoal,
            smoothing_half_window: 8,
            sample_period_s: 0.0125,
        }
    }
}

/// A pose as features (mm, mm, deg).
pub fn pose_features(p: &Pose2) -> Vec<f64> {
    vec![p.x_m * 1e3, p.y_m * 1e3, p.theta_rad.to_degrees()]
}

/// Centred moving average of a pose sequence (the tracker's noise is white).
pub fn smooth(poses: &[Pose2], half: usize) -> Vec<Pose2> {
    (0..poses.len())
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half).min(poses.len() - 1);
            let n = (hi - lo + 1) as f64;
            let w = &poses[lo..=hi];
            Pose2 {
                x_m: w.iter().map(|p| p.x_m).sum::<f64>() / n,
                y_m: w.iter().map(|p| p.y_m).sum::<f64>() / n,
                theta_rad: w.iter().map(|p| p.theta_rad).sum::<f64>() / n,
            }
        })
        .collect()
}

/// Regression inputs of every instant of an object trajectory.
pub fn trajectory_features(poses: &[Pose2], params: &ForestParams) -> Vec<Vec<f64>> {
    if poses.is_empty() {
        return Vec::new();
    }
    let sm = smooth(poses, params.smoothing_half_window);
    let goal = pose_features(&sm[sm.len() - 1]);
    sm.iter()
        .enumerate()
        .map(|(i, p)| {
            let mut f = pose_features(p);
            if params.inputs != Inputs::Pose {
                f.push(i as f64 * params.sample_period_s);
            }
            if params.inputs == Inputs::PoseTimeGoal {
                f.extend_from_slice(&goal);
            }
            f
        })
        .collect()
}

/// Classifier input: start and end poses.
fn task_features(start: &Pose2, end: &Pose2) -> Vec<f64> {
    let mut f = pose_features(start);
    f.extend(pose_features(end));
    f
}

/// One cluster's model: a forest per motor.
struct ClusterModel {
    per_motor: Vec<Regressor>,
}

/// The trained set of task-specific models and the classifier that picks one.
pub struct TaskModels {
    n_motors: usize,
    params: ForestParams,
    models: Vec<Option<ClusterModel>>,
    classifier: Option<Classifier>,
    /// The single cluster label when k-means found only one usable cluster.
    only: usize,
}

fn matrix(rows: &[Vec<f64>]) -> Result<DenseMatrix<f64>, TaskModelError> {
    DenseMatrix::from_2d_vec(&rows.to_vec()).map_err(forest_err)
}

impl TaskModels {
    /// Trains on `trials` (normalised motors).
    pub fn train(
        model: &HandModel,
        trials: &[Trial],
        params: &ForestParams,
        rng: &mut ChaCha8Rng,
    ) -> Result<Self, TaskModelError> {
        let trials: Vec<&Trial> = trials.iter().filter(|t| t.samples.len() >= 2).collect();
        if trials.len() < 6 {
            return Err(TaskModelError::TooFewTrials { need: 6, have: trials.len() });
        }
        let feats: Vec<Vec<f64>> = trials.iter().filter_map(|t| trial_features(model, t)).collect();
        let (k, clustering, _) = choose_k(&standardise(&feats), 2..=6, 4, rng);
        let n_motors = model.motors.len();
        let mut models = Vec::with_capacity(k);
        for c in 0..k {
            let members: Vec<&Trial> =
                trials.iter().zip(&clustering.labels).filter(|(_, &l)| l == c).map(|(t, _)| *t).collect();
            let x: Vec<Vec<f64>> = members
                .iter()
                .flat_map(|t| {
                    let poses: Vec<Pose2> = t.samples.iter().map(|s| s.object).collect();
                    trajectory_features(&poses, params)
                })
                .collect();
            if x.len() < 4 {
                models.push(None);
                continue;
            }
            let xm = matrix(&x)?;
            let mut per_motor = Vec::with_capacity(n_motors);
            for m in 0..n_motors {
                let y: Vec<f64> = members
                    .iter()
                    .flat_map(|t| t.samples.iter().map(|s| model.normalise(m, s.motors_rad[m])))
                    .collect();
                let p = RandomForestRegressorParameters::default()
                    .with_n_trees(params.n_trees)
                    .with_min_samples_leaf(params.min_samples_leaf)
                    .with_m(x[0].len())
                    .with_seed(params.seed + m as u64);
                per_motor.push(Regressor::fit(&xm, &y, p).map_err(forest_err)?);
            }
            models.push(Some(ClusterModel { per_motor }));
        }
        let usable: Vec<usize> = (0..k).filter(|c| models[*c].is_some()).collect();
        let only = usable.first().copied().unwrap_or(0);
        let classifier = if usable.len() >= 2 {
            let (x, y): (Vec<Vec<f64>>, Vec<u32>) = trials
                .iter()
                .zip(&clustering.labels)
                .filter(|(_, l)| models[**l].is_some())
                .map(|(t, l)| {
                    let s = &t.samples[0].object;
                    let e = &t.samples[t.samples.len() - 1].object;
                    (task_features(s, e), *l as u32)
                })
                .unzip();
            let p = RandomForestClassifierParameters {
                n_trees: params.n_trees as u16,
                min_samples_leaf: 1,
                seed: params.seed,
                ..Default::default()
            };
            Some(Classifier::fit(&matrix(&x)?, &y, p).map_err(forest_err)?)
        } else {
            None
        };
        Ok(Self { n_motors, params: *params, models, classifier, only })
    }

    /// Picks the task-specific model for a start and end pose.
    pub fn classify(&self, start: &Pose2, end: &Pose2) -> Result<usize, TaskModelError> {
        let Some(c) = &self.classifier else {
            return Ok(self.only);
        };
        let x = matrix(&[task_features(start, end)])?;
        let label = c.predict(&x).map_err(forest_err)?[0] as usize;
        Ok(if self.models.get(label).is_some_and(|m| m.is_some()) { label } else { self.only })
    }

    /// Normalised motor trajectory for an object trajectory, with the model picked from its
    /// first and last poses. Rows: samples; columns: motors.
    pub fn motor_trajectory(&self, poses: &[Pose2]) -> Result<Vec<Vec<f64>>, TaskModelError> {
        let (Some(first), Some(last)) = (poses.first(), poses.last()) else {
            return Ok(Vec::new());
        };
        let label = self.classify(first, last)?;
        let Some(Some(model)) = self.models.get(label) else {
            return Err(TaskModelError::Forest("no usable model".into()));
        };
        let x = matrix(&trajectory_features(poses, &self.params))?;
        let mut cols = Vec::with_capacity(self.n_motors);
        for f in &model.per_motor {
            cols.push(f.predict(&x).map_err(forest_err)?);
        }
        Ok((0..poses.len()).map(|i| cols.iter().map(|c| c[i]).collect()).collect())
    }
}

/// S = 100 (1 − RMS(pa − pe) / RMS(pa)) over all motors and samples.
pub fn similarity_pct(actual: &[Vec<f64>], estimated: &[Vec<f64>]) -> f64 {
    let mut num = 0.0;
    let mut den = 0.0;
    let mut n = 0usize;
    for (a, e) in actual.iter().zip(estimated) {
        for (x, y) in a.iter().zip(e) {
            num += (x - y) * (x - y);
            den += x * x;
            n += 1;
        }
    }
    if n == 0 || den == 0.0 {
        return f64::NAN;
    }
    100.0 * (1.0 - (num / n as f64).sqrt() / (den / n as f64).sqrt())
}

/// S of one trial under trained models.
pub fn trial_similarity(model: &HandModel, models: &TaskModels, t: &Trial) -> Result<f64, TaskModelError> {
    let poses: Vec<Pose2> = t.samples.iter().map(|s| s.object).collect();
    let est = models.motor_trajectory(&poses)?;
    let act: Vec<Vec<f64>> = t
        .samples
        .iter()
        .map(|s| s.motors_rad.iter().enumerate().map(|(m, v)| model.normalise(m, *v)).collect())
        .collect();
    Ok(similarity_pct(&act, &est))
}

/// Result of a cross-validation.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct CvResult {
    /// Mean S over all test trials.
    pub similarity_pct: f64,
    /// Standard deviation of the per-fold means.
    pub similarity_sd_pct: f64,
    pub folds: usize,
    pub trials: usize,
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd =
        if v.len() > 1 { (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() } else { 0.0 };
    (m, sd)
}

/// k-fold cross-validation over trials (shuffled with `rng`).
pub fn cross_validate(
    model: &HandModel,
    trials: &[Trial],
    folds: usize,
    params: &ForestParams,
    rng: &mut ChaCha8Rng,
) -> Result<CvResult, TaskModelError> {
    let usable: Vec<&Trial> = trials.iter().filter(|t| t.samples.len() >= 2).collect();
    if usable.len() < folds.max(2) * 2 {
        return Err(TaskModelError::TooFewTrials { need: folds.max(2) * 2, have: usable.len() });
    }
    let mut order: Vec<usize> = (0..usable.len()).collect();
    order.shuffle(rng);
    let mut fold_means = Vec::new();
    let mut all = Vec::new();
    for f in 0..folds {
        let test: Vec<&Trial> = order.iter().skip(f).step_by(folds).map(|&i| usable[i]).collect();
        let train: Vec<Trial> = order
            .iter()
            .enumerate()
            .filter(|(pos, _)| pos % folds != f)
            .map(|(_, &i)| usable[i].clone())
            .collect();
        let models = TaskModels::train(model, &train, params, rng)?;
        let s: Vec<f64> =
            test.iter().map(|t| trial_similarity(model, &models, t)).collect::<Result<_, _>>()?;
        fold_means.push(mean_sd(&s).0);
        all.extend(s);
    }
    Ok(CvResult {
        similarity_pct: mean_sd(&all).0,
        similarity_sd_pct: mean_sd(&fold_means).1,
        folds,
        trials: usable.len(),
    })
}

/// Trains without the slipping trials and tests on them: (mean S, SD over trials, count).
pub fn unseen_slip(
    model: &HandModel,
    trials: &[Trial],
    params: &ForestParams,
    rng: &mut ChaCha8Rng,
) -> Result<(f64, f64, usize), TaskModelError> {
    let train: Vec<Trial> = trials.iter().filter(|t| !t.slipped).cloned().collect();
    let test: Vec<&Trial> = trials.iter().filter(|t| t.slipped && t.samples.len() >= 2).collect();
    if test.is_empty() {
        return Err(TaskModelError::TooFewTrials { need: 1, have: 0 });
    }
    let models = TaskModels::train(model, &train, params, rng)?;
    let s: Vec<f64> = test.iter().map(|t| trial_similarity(model, &models, t)).collect::<Result<_, _>>()?;
    let (m, sd) = mean_sd(&s);
    Ok((m, sd, s.len()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn similarity_formula() {
        let a = vec![vec![1.0, 1.0], vec![1.0, 1.0]];
        assert!((similarity_pct(&a, &a) - 100.0).abs() < 1e-12);
        let e = vec![vec![0.9, 1.1], vec![1.1, 0.9]];
        assert!((similarity_pct(&a, &e) - 90.0).abs() < 1e-9);
    }
}
