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

#[allow(unused_imports)] // named in the docs
use super::explore::Sample;
use super::explore::Trial;
use super::hand_model::HandModel;
use super::kmeans::choose_k;
use super::least_squares::ridge_least_squares;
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
    #[error("no task (explored path) was executed often enough for a {folds}-fold CV per task: a task needs {need} usable executions")]
    NoRepeatedTask { folds: usize, need: usize },
    #[error("a cross-validation needs at least 2 folds, got {0}")]
    TooFewFolds(usize),
    #[error("a random forest needs at least one tree and one sample per leaf (got {trees} trees, {min_leaf} per leaf)")]
    EmptyForest { trees: usize, min_leaf: usize },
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

/// What the regressors predict.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// The normalised motor position itself, from the forest alone.
    Absolute,
    /// The motor displacement from the task's start motor positions (which the hand knows when
    /// the task starts), as a quadratic least-squares map of the object displacement (the
    /// inverse hand-object Jacobian to second order) plus a forest on its residual.
    Displacement,
}

/// Forest sizes, inputs and seeds.
#[derive(Debug, Clone, Copy)]
pub struct ForestParams {
    pub n_trees: usize,
    pub min_samples_leaf: usize,
    pub seed: u64,
    pub inputs: Inputs,
    pub target: Target,
    /// Half width of the local-linear (Savitzky-Golay, order 1) smoothing of the measured poses
    /// (samples).
    pub smoothing_half_window: usize,
    /// Time between samples (s).
    pub sample_period_s: f64,
    /// Motors that the similarity S scores (bit m = motor m); 0 scores all. A motor locked
    /// during the trials (Model O's abduction in the seed's test) would only inflate S.
    pub scored_motors_mask: u32,
    /// The trials are executions of one task: one model is trained on all of them, without
    /// clustering or classifier (the seed's Table I protocol: the models of one task, trained
    /// on the other executions of that task).
    pub one_task: bool,
}

impl Default for ForestParams {
    fn default() -> Self {
        Self {
            n_trees: 40,
            min_samples_leaf: 2,
            seed: 7,
            inputs: Inputs::PoseTimeGoal,
            target: Target::Displacement,
            smoothing_half_window: 8,
            sample_period_s: 0.0125,
            scored_motors_mask: 0,
            one_task: false,
        }
    }
}

impl ForestParams {
    /// The parameters of a one-task model ([`ForestParams::one_task`]): absolute motor
    /// positions from the pose and the time. The executions of one task trace one path in
    /// pose space, which does not determine the quadratic hand-object map of
    /// [`Target::Displacement`] off that path (on a separate data set, T42 PP and PF at 30 mm,
    /// seed 2: S 99.37 / 99.37 with it, 99.69 / 99.65 without).
    pub fn for_one_task(self) -> Self {
        Self { one_task: true, target: Target::Absolute, inputs: Inputs::PoseTime, ..self }
    }
}

/// A planar pose as features (mm, mm, deg).
pub fn pose_features(p: &Pose2) -> Vec<f64> {
    vec![p.x_m * 1e3, p.y_m * 1e3, p.theta_rad.to_degrees()]
}

/// Local-linear smoothing of a sequence of feature rows: at every instant a straight line is
/// fitted by least squares to the samples within `half` on either side (the window is cut at
/// the ends) and evaluated there. Unlike a moving average it does not pull the ends of a
/// trajectory towards its middle, and it follows a constant-speed motion without lag.
pub fn smooth_rows(rows: &[Vec<f64>], half: usize) -> Vec<Vec<f64>> {
    let n = rows.len();
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half).min(n - 1);
            let m = (hi - lo + 1) as f64;
            let tm = (lo..=hi).map(|k| k as f64).sum::<f64>() / m;
            let stt: f64 = (lo..=hi).map(|k| (k as f64 - tm).powi(2)).sum();
            (0..rows[i].len())
                .map(|d| {
                    let ym = (lo..=hi).map(|k| rows[k][d]).sum::<f64>() / m;
                    if stt <= 0.0 {
                        return ym;
                    }
                    let sty: f64 = (lo..=hi).map(|k| (k as f64 - tm) * (rows[k][d] - ym)).sum();
                    ym + sty / stt * (i as f64 - tm)
                })
                .collect()
        })
        .collect()
}

/// Centred moving average of a pose sequence (kept for callers that want plain averaging).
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

/// Regression inputs of every instant of an object trajectory (rows of pose features, see
/// [`Sample::pose_features`]). With [`Target::Displacement`] the poses are taken relative to
/// the smoothed start pose, and the start pose is an input too.
pub fn trajectory_features(poses: &[Vec<f64>], params: &ForestParams) -> Vec<Vec<f64>> {
    if poses.is_empty() {
        return Vec::new();
    }
    let sm = smooth_rows(poses, params.smoothing_half_window);
    let goal = sm[sm.len() - 1].clone();
    sm.iter()
        .enumerate()
        .map(|(i, p)| {
            let mut f = p.clone();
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

/// Number of pose coordinates at the front of a [`trajectory_features`] row.
fn pose_dim(row_len: usize, params: &ForestParams) -> usize {
    let extra = usize::from(params.inputs != Inputs::Pose);
    let copies = 1 + usize::from(params.inputs == Inputs::PoseTimeGoal);
    (row_len - extra) / copies
}

/// Quadratic monomials of the pose displacement (and a constant): the basis of the
/// second-order inverse hand-object Jacobian.
pub fn quadratic_basis(row: &[f64], d: usize) -> Vec<f64> {
    let p = &row[..d];
    let mut b = Vec::with_capacity(1 + d + d * (d + 1) / 2);
    b.push(1.0);
    b.extend_from_slice(p);
    for i in 0..d {
        for j in i..d {
            b.push(p[i] * p[j]);
        }
    }
    b
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Pose features of every sample of a trial.
pub fn trial_poses(t: &Trial) -> Vec<Vec<f64>> {
    t.samples.iter().map(|s| s.pose_features()).collect()
}

/// Classifier input: start and end pose features.
fn task_features(start: &[f64], end: &[f64]) -> Vec<f64> {
    let mut f = start.to_vec();
    f.extend_from_slice(end);
    f
}

/// One cluster's model: a forest per motor (on what the polynomial leaves, for
/// [`Target::Displacement`]).
struct ClusterModel {
    per_motor: Vec<Regressor>,
}

/// The quadratic least-squares map from the pose to the motor displacement, per motor (empty
/// for [`Target::Absolute`]).
struct Polynomial {
    linear: Vec<Vec<f64>>,
    /// Per pose coordinate, the [min, max] seen in training: the polynomial is evaluated with
    /// its inputs clamped to this box, so that it never extrapolates.
    pose_box: Vec<[f64; 2]>,
    d: usize,
}

impl Polynomial {
    fn eval(&self, motor: usize, row: &[f64]) -> f64 {
        let c = &self.linear[motor];
        if c.is_empty() {
            return 0.0;
        }
        let mut r = row[..self.d].to_vec();
        for (v, [lo, hi]) in r.iter_mut().zip(&self.pose_box) {
            *v = v.clamp(*lo, *hi);
        }
        dot(c, &quadratic_basis(&r, self.d))
    }
}

/// Fewest trials [`TaskModels::train`] accepts.
pub const MIN_TRAINING_TRIALS: usize = 6;

/// The trained set of task-specific models and the classifier that picks one.
pub struct TaskModels {
    n_motors: usize,
    params: ForestParams,
    polynomial: Polynomial,
    /// Per motor, the [min, max] normalised position seen in training: estimates are clamped
    /// to it (a pose the training never saw, e.g. after an unseen slip, must not drive the
    /// estimate to motor positions no task ever used).
    motor_box: Vec<[f64; 2]>,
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
        if params.n_trees == 0 || params.min_samples_leaf == 0 {
            return Err(TaskModelError::EmptyForest {
                trees: params.n_trees,
                min_leaf: params.min_samples_leaf,
            });
        }
        let trials: Vec<&Trial> = trials.iter().filter(|t| t.samples.len() >= 2).collect();
        if trials.len() < MIN_TRAINING_TRIALS {
            return Err(TaskModelError::TooFewTrials { need: MIN_TRAINING_TRIALS, have: trials.len() });
        }
        let (k, labels) = if params.one_task {
            (1, vec![0; trials.len()])
        } else {
            let feats: Vec<Vec<f64>> = trials.iter().filter_map(|t| trial_features(model, t)).collect();
            let (k, clustering, _) = choose_k(&standardise(&feats), 2..=6, 4, rng);
            (k, clustering.labels)
        };
        let n_motors = model.motors.len();
        let displacement = params.target == Target::Displacement;
        // Motor targets of a trial: normalised positions, or their displacement from the start.
        let targets = |t: &Trial, m: usize| -> Vec<f64> {
            let m0 = if displacement { model.normalise(m, t.samples[0].motors_rad[m]) } else { 0.0 };
            t.samples.iter().map(|s| model.normalise(m, s.motors_rad[m]) - m0).collect()
        };
        // The polynomial part is fitted on all trials: it is the hand's inverse hand-object
        // Jacobian, common to every task, and fitting it globally keeps it from extrapolating
        // when a trial strays into a region its cluster never saw.
        let all_x: Vec<Vec<f64>> =
            trials.iter().flat_map(|t| trajectory_features(&trial_poses(t), params)).collect();
        let d = pose_dim(all_x[0].len(), params);
        let pose_box: Vec<[f64; 2]> = (0..d)
            .map(|j| {
                all_x
                    .iter()
                    .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], r| [lo.min(r[j]), hi.max(r[j])])
            })
            .collect();
        let linear: Vec<Vec<f64>> = if displacement {
            let basis: Vec<Vec<f64>> = all_x.iter().map(|r| quadratic_basis(r, d)).collect();
            (0..n_motors)
                .map(|m| {
                    let y: Vec<f64> = trials.iter().flat_map(|t| targets(t, m)).collect();
                    ridge_least_squares(&basis, &y)
                })
                .collect()
        } else {
            vec![Vec::new(); n_motors]
        };
        let motor_box: Vec<[f64; 2]> = (0..n_motors)
            .map(|m| {
                trials.iter().flat_map(|t| &t.samples).fold(
                    [f64::INFINITY, f64::NEG_INFINITY],
                    |[lo, hi], s| {
                        let v = model.normalise(m, s.motors_rad[m]);
                        [lo.min(v), hi.max(v)]
                    },
                )
            })
            .collect();
        let polynomial = Polynomial { linear, pose_box, d };
        let mut models = Vec::with_capacity(k);
        for c in 0..k {
            let members: Vec<&Trial> =
                trials.iter().zip(&labels).filter(|(_, &l)| l == c).map(|(t, _)| *t).collect();
            let x: Vec<Vec<f64>> =
                members.iter().flat_map(|t| trajectory_features(&trial_poses(t), params)).collect();
            if x.len() < 4 {
                models.push(None);
                continue;
            }
            let xm = matrix(&x)?;
            let mut per_motor = Vec::with_capacity(n_motors);
            for m in 0..n_motors {
                let mut y: Vec<f64> = members.iter().flat_map(|t| targets(t, m)).collect();
                for (yi, r) in y.iter_mut().zip(&x) {
                    *yi -= polynomial.eval(m, r);
                }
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
                .zip(&labels)
                .filter(|(_, l)| models[**l].is_some())
                .map(|(t, l)| {
                    let s = t.samples[0].pose_features();
                    let e = t.samples[t.samples.len() - 1].pose_features();
                    (task_features(&s, &e), *l as u32)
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
        Ok(Self { n_motors, params: *params, polynomial, motor_box, models, classifier, only })
    }

    /// Picks the task-specific model for a start and end pose (rows of
    /// [`Sample::pose_features`]).
    pub fn classify(&self, start: &[f64], end: &[f64]) -> Result<usize, TaskModelError> {
        let Some(c) = &self.classifier else {
            return Ok(self.only);
        };
        let x = matrix(&[task_features(start, end)])?;
        let label = c.predict(&x).map_err(forest_err)?[0] as usize;
        Ok(if self.models.get(label).is_some_and(|m| m.is_some()) { label } else { self.only })
    }

    /// Normalised motor trajectory for a planar object trajectory, starting from the normalised
    /// motor positions `start_motors` (used with [`Target::Displacement`]).
    pub fn motor_trajectory(
        &self,
        poses: &[Pose2],
        start_motors: &[f64],
    ) -> Result<Vec<Vec<f64>>, TaskModelError> {
        let rows: Vec<Vec<f64>> = poses.iter().map(pose_features).collect();
        self.motor_trajectory_features(&rows, start_motors)
    }

    /// Normalised motor trajectory for an object trajectory given as rows of pose features,
    /// with the model picked from its first and last poses. Rows: samples; columns: motors.
    pub fn motor_trajectory_features(
        &self,
        poses: &[Vec<f64>],
        start_motors: &[f64],
    ) -> Result<Vec<Vec<f64>>, TaskModelError> {
        let (Some(first), Some(last)) = (poses.first(), poses.last()) else {
            return Ok(Vec::new());
        };
        let label = self.classify(first, last)?;
        let Some(Some(model)) = self.models.get(label) else {
            return Err(TaskModelError::Forest("no usable model".into()));
        };
        let feats = trajectory_features(poses, &self.params);
        let x = matrix(&feats)?;
        let mut cols = Vec::with_capacity(self.n_motors);
        for (m, f) in model.per_motor.iter().enumerate() {
            let mut c = f.predict(&x).map_err(forest_err)?;
            if self.params.target == Target::Displacement {
                let m0 = start_motors.get(m).copied().unwrap_or(0.0);
                for (v, r) in c.iter_mut().zip(&feats) {
                    *v += m0 + self.polynomial.eval(m, r);
                }
            }
            let [lo, hi] = self.motor_box[m];
            c.iter_mut().for_each(|v| *v = v.clamp(lo, hi));
            cols.push(c);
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

/// [`similarity_pct`] over the motors of a [`ForestParams::scored_motors_mask`] (0: all).
fn scored_similarity(actual: &[Vec<f64>], estimated: &[Vec<f64>], mask: u32) -> f64 {
    let keep = |m: usize| mask == 0 || (m < 32 && mask & (1 << m) != 0);
    let pick = |rows: &[Vec<f64>]| -> Vec<Vec<f64>> {
        rows.iter()
            .map(|r| r.iter().enumerate().filter(|(m, _)| keep(*m)).map(|(_, v)| *v).collect())
            .collect()
    };
    similarity_pct(&pick(actual), &pick(estimated))
}

/// The normalised motor positions of a trial (rows: samples).
pub fn normalised_motors(model: &HandModel, t: &Trial) -> Vec<Vec<f64>> {
    t.samples.iter().map(|s| model.normalise_all(&s.motors_rad)).collect()
}

/// At every sample index, the mean of the trajectories that are that long (rows: samples).
fn mean_motor_trajectory(trajectories: &[Vec<Vec<f64>>]) -> Vec<Vec<f64>> {
    let len = trajectories.iter().map(Vec::len).max().unwrap_or(0);
    (0..len)
        .map(|i| {
            let rows: Vec<&Vec<f64>> = trajectories.iter().filter_map(|t| t.get(i)).collect();
            (0..rows[0].len()).map(|m| rows.iter().map(|r| r[m]).sum::<f64>() / rows.len() as f64).collect()
        })
        .collect()
}

/// S of one trial under trained models (over the motors of
/// [`ForestParams::scored_motors_mask`]).
pub fn trial_similarity(model: &HandModel, models: &TaskModels, t: &Trial) -> Result<f64, TaskModelError> {
    similarity_against(models, t, &normalised_motors(model, t))
}

/// [`trial_similarity`] with the trial's normalised motor positions already at hand.
fn similarity_against(models: &TaskModels, t: &Trial, actual: &[Vec<f64>]) -> Result<f64, TaskModelError> {
    let est = models.motor_trajectory_features(&trial_poses(t), &actual[0])?;
    Ok(scored_similarity(actual, &est, models.params.scored_motors_mask))
}

/// Result of a cross-validation.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct CvResult {
    /// Mean S over all test trials.
    pub similarity_pct: f64,
    /// Standard deviation of the per-fold means.
    pub similarity_sd_pct: f64,
    /// Standard deviation of S over the test trials.
    pub similarity_sd_over_trials_pct: f64,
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

/// k-fold cross-validation over trials (shuffled with `rng`). With `by_path`, all executions
/// of one explored path ([`Trial::path`]) fall into the same fold, so that every test trial
/// executes a path the models never saw.
pub fn cross_validate(
    model: &HandModel,
    trials: &[Trial],
    folds: usize,
    params: &ForestParams,
    by_path: bool,
    rng: &mut ChaCha8Rng,
) -> Result<CvResult, TaskModelError> {
    let usable: Vec<&Trial> = trials.iter().filter(|t| t.samples.len() >= 2).collect();
    if folds < 2 {
        return Err(TaskModelError::TooFewFolds(folds));
    }
    if usable.len() < folds * 2 {
        return Err(TaskModelError::TooFewTrials { need: folds * 2, have: usable.len() });
    }
    // Groups of trial indices that must share a fold.
    let mut groups: Vec<Vec<usize>> = Vec::new();
    if by_path {
        let mut index: std::collections::BTreeMap<u32, usize> = std::collections::BTreeMap::new();
        for (i, t) in usable.iter().enumerate() {
            match t.path {
                Some(p) => {
                    let g = *index.entry(p).or_insert_with(|| {
                        groups.push(Vec::new());
                        groups.len() - 1
                    });
                    groups[g].push(i);
                }
                None => groups.push(vec![i]),
            }
        }
    } else {
        groups = (0..usable.len()).map(|i| vec![i]).collect();
    }
    groups.shuffle(rng);
    let mut fold_of = vec![0usize; usable.len()];
    for (pos, g) in groups.iter().enumerate() {
        for &i in g {
            fold_of[i] = pos % folds;
        }
    }
    let mut fold_means = Vec::new();
    let mut all = Vec::new();
    for f in 0..folds {
        let test: Vec<&Trial> = (0..usable.len()).filter(|&i| fold_of[i] == f).map(|i| usable[i]).collect();
        let train: Vec<Trial> =
            (0..usable.len()).filter(|&i| fold_of[i] != f).map(|i| usable[i].clone()).collect();
        if test.is_empty() {
            continue;
        }
        let models = TaskModels::train(model, &train, params, rng)?;
        let s: Vec<f64> =
            test.iter().map(|t| trial_similarity(model, &models, t)).collect::<Result<_, _>>()?;
        fold_means.push(mean_sd(&s).0);
        all.extend(s);
    }
    Ok(CvResult {
        similarity_pct: mean_sd(&all).0,
        similarity_sd_pct: mean_sd(&fold_means).1,
        similarity_sd_over_trials_pct: mean_sd(&all).1,
        folds,
        trials: usable.len(),
    })
}

/// Result of the per-task evaluation ([`cross_validate_per_task`]).
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct PerTaskResult {
    /// Mean S over all test executions.
    pub similarity_pct: f64,
    /// Standard deviation of the per-task means.
    pub similarity_sd_over_tasks_pct: f64,
    /// Standard deviation of S over the test executions.
    pub similarity_sd_over_trials_pct: f64,
    /// The same folds scored against a playback of the task: at every sample index, the mean
    /// normalised motor positions of the task's training executions (no object information).
    pub playback_similarity_pct: f64,
    /// Tasks (paths) with enough executions to be evaluated.
    pub tasks: usize,
    pub trials: usize,
    /// Unseen slip per task: every task that has both slipping and enough non-slipping
    /// executions is trained on the latter and tested on the former (mean S, SD over trials,
    /// count).
    pub unseen_slip: Option<(f64, f64, usize)>,
}

/// The seed's Table I protocol: the executions of one task (one explored path,
/// [`Trial::path`]) are split into `folds` folds; the task's model ([`ForestParams::one_task`])
/// is trained on the other folds of that task and tested on the held-out executions (with
/// `params` as given; the CLI uses [`ForestParams::for_one_task`]). Tasks with fewer usable
/// executions than `folds`, or than a training set needs ([`MIN_TRAINING_TRIALS`] besides the
/// largest fold), are skipped. Also the seed's unseen-slip test per task (its Fig. 12).
pub fn cross_validate_per_task(
    model: &HandModel,
    trials: &[Trial],
    folds: usize,
    params: &ForestParams,
    rng: &mut ChaCha8Rng,
) -> Result<PerTaskResult, TaskModelError> {
    let params = ForestParams { one_task: true, ..*params };
    if folds < 2 {
        return Err(TaskModelError::TooFewFolds(folds));
    }
    let mut tasks: std::collections::BTreeMap<u32, Vec<&Trial>> = std::collections::BTreeMap::new();
    for t in trials.iter().filter(|t| t.samples.len() >= 2) {
        if let Some(p) = t.path {
            tasks.entry(p).or_default().push(t);
        }
    }
    let mut task_means = Vec::new();
    let mut all = Vec::new();
    let mut playback = Vec::new();
    let mut slip = Vec::new();
    let enough = |n: usize| n >= folds && n - n.div_ceil(folds) >= MIN_TRAINING_TRIALS;
    for executions in tasks.values().filter(|e| enough(e.len())) {
        let mut order: Vec<&Trial> = executions.clone();
        order.shuffle(rng);
        let mut s_task = Vec::new();
        for f in 0..folds {
            let train: Vec<Trial> = order
                .iter()
                .enumerate()
                .filter(|(pos, _)| pos % folds != f)
                .map(|(_, t)| (*t).clone())
                .collect();
            let models = TaskModels::train(model, &train, &params, rng)?;
            let mean =
                mean_motor_trajectory(&train.iter().map(|t| normalised_motors(model, t)).collect::<Vec<_>>());
            for (_, t) in order.iter().enumerate().filter(|(pos, _)| pos % folds == f) {
                let actual = normalised_motors(model, t);
                s_task.push(similarity_against(&models, t, &actual)?);
                let est: Vec<Vec<f64>> =
                    (0..actual.len()).map(|i| mean[i.min(mean.len() - 1)].clone()).collect();
                playback.push(scored_similarity(&actual, &est, params.scored_motors_mask));
            }
        }
        task_means.push(mean_sd(&s_task).0);
        all.extend(s_task);
        let (slipping, kept): (Vec<&Trial>, Vec<&Trial>) = executions.iter().partition(|t| t.slipped);
        if !slipping.is_empty() && kept.len() >= MIN_TRAINING_TRIALS {
            let train: Vec<Trial> = kept.into_iter().cloned().collect();
            let models = TaskModels::train(model, &train, &params, rng)?;
            for t in slipping {
                slip.push(trial_similarity(model, &models, t)?);
            }
        }
    }
    if all.is_empty() {
        let need = (folds..).find(|n| enough(*n)).unwrap_or(folds);
        return Err(TaskModelError::NoRepeatedTask { folds, need });
    }
    let (m, sd_trials) = mean_sd(&all);
    Ok(PerTaskResult {
        similarity_pct: m,
        similarity_sd_over_tasks_pct: mean_sd(&task_means).1,
        similarity_sd_over_trials_pct: sd_trials,
        playback_similarity_pct: mean_sd(&playback).0,
        tasks: task_means.len(),
        trials: all.len(),
        unseen_slip: (!slip.is_empty()).then(|| {
            let (m, sd) = mean_sd(&slip);
            (m, sd, slip.len())
        }),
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
