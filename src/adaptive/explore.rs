//! Manipulation-workspace exploration (task-specific-models.txt, Sec. II-C).
//!
//! From the stable grasp, each trial perturbs the motor positions randomly: a random direction
//! in motor space, followed step by step with a random jitter on every step (a random walk with
//! drift). The quasistatic equilibrium is solved at every step, warm-started from the last one.
//! A trial is terminated when the grasp is less stable than the stability threshold (or the
//! solver fails, or a motor leaves its range); it is kept only when the object path is at least
//! the length threshold long. Kept trials are the "feasible manipulation paths".

use super::grasp::{GraspStart, SpatialGraspStart};
use super::hand_model::HandModel;
use super::planar::{Disc, PlanarHand, Pose2};
use super::spatial::{Pose3, SpatialHand, Sphere};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// The out-of-plane part of a spatial object pose (hand frame): the height above the palm and
/// the x, y components of the object's rotation vector. The in-plane part (x, y and the z
/// component of the rotation vector) is the sample's [`Pose2`].
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct OutOfPlane {
    pub z_m: f64,
    pub rx_rad: f64,
    pub ry_rad: f64,
}

/// One recorded instant of a trial.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    pub motors_rad: Vec<f64>,
    /// Planar pose (x, y, rotation about z); for spatial hands the in-plane part of the pose.
    pub object: Pose2,
    /// For spatial hands: z and the rotation about x and y.
    #[serde(default)]
    pub out_of_plane: Option<OutOfPlane>,
    /// Stability measure at this instant (NaN when not known, e.g. for experiment replays).
    pub stability: f64,
}

/// One manipulation trial.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trial {
    pub samples: Vec<Sample>,
    /// Whether any contact slipped (experiment replays only).
    pub slipped: bool,
    /// Whether the grasp was lost before the commanded path ended.
    pub dropped: bool,
    /// Which explored path an experiment trial executes (repeated executions of one path share
    /// it); `None` for explored and imported trials.
    #[serde(default)]
    pub path: Option<u32>,
}

impl Sample {
    /// The object pose as features: x, y (mm), rotation about z (deg), and for spatial hands
    /// z (mm) and the rotations about x, y (deg).
    pub fn pose_features(&self) -> Vec<f64> {
        let p = &self.object;
        let mut f = vec![p.x_m * 1e3, p.y_m * 1e3, p.theta_rad.to_degrees()];
        if let Some(o) = &self.out_of_plane {
            f.extend([o.z_m * 1e3, o.rx_rad.to_degrees(), o.ry_rad.to_degrees()]);
        }
        f
    }
}

impl Trial {
    /// Length of the object path (m), translation only.
    pub fn path_length_m(&self) -> f64 {
        self.samples
            .windows(2)
            .map(|w| {
                let (a, b) = (&w[0].object, &w[1].object);
                let dz = match (&w[0].out_of_plane, &w[1].out_of_plane) {
                    (Some(p), Some(q)) => p.z_m - q.z_m,
                    _ => 0.0,
                };
                ((a.x_m - b.x_m).powi(2) + (a.y_m - b.y_m).powi(2) + dz * dz).sqrt()
            })
            .sum()
    }
}

/// Parameters of the exploration.
#[derive(Debug, Clone, Copy)]
pub struct ExploreParams {
    /// A trial ends when the stability measure falls below this.
    pub stability_threshold: f64,
    /// A terminated trial shorter than this object path is omitted (m).
    pub length_threshold_m: f64,
    /// Motor step per sample (rad).
    pub step_rad: f64,
    /// Standard deviation of the per-step jitter, relative to the step.
    pub jitter: f64,
    pub max_steps: usize,
    /// Motors held at their grasp position (bit m = motor m), e.g. Model O's abduction motor,
    /// which the seed locked for its similarity test.
    pub locked_mask: u32,
}

impl Default for ExploreParams {
    fn default() -> Self {
        Self {
            stability_threshold: 0.05,
            length_threshold_m: 0.004,
            step_rad: 0.04,
            jitter: 0.3,
            max_steps: 60,
            locked_mask: 0,
        }
    }
}

impl ExploreParams {
    /// Whether motor `m` is held at its grasp position.
    pub fn is_locked(&self, m: usize) -> bool {
        m < 32 && self.locked_mask & (1 << m) != 0
    }

    /// Zeroes the locked motors' entries of a direction and renormalises it.
    fn lock(&self, dir: &mut [f64]) {
        for (m, d) in dir.iter_mut().enumerate() {
            if self.is_locked(m) {
                *d = 0.0;
            }
        }
        let norm = dir.iter().map(|d| d * d).sum::<f64>().sqrt().max(1e-12);
        dir.iter_mut().for_each(|d| *d /= norm);
    }
}

/// Standard normal sample (Box-Muller), so that the only randomness is the seeded RNG.
pub fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.gen_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Runs one exploration trial; `None` when it was omitted (too short).
/// One exploration step: the unlocked motors move by `step_rad` along `dir` plus jitter (the
/// jitter drawn for every motor, locked or not, so the random stream does not depend on the
/// locks); `None` when a motor would leave its range.
fn perturbed(
    model: &HandModel,
    params: &ExploreParams,
    motors: &[f64],
    dir: &[f64],
    rng: &mut ChaCha8Rng,
) -> Option<Vec<f64>> {
    let mut next = motors.to_vec();
    for (m, v) in next.iter_mut().enumerate() {
        let jitter = params.jitter * gauss(rng);
        if !params.is_locked(m) {
            *v += params.step_rad * (dir[m] + jitter);
        }
    }
    let outside = next.iter().enumerate().any(|(m, v)| {
        let [lo, hi] = model.motors[m].range_rad;
        *v < lo || *v > hi
    });
    (!outside).then_some(next)
}

pub fn explore_trial(
    model: &HandModel,
    hand: &PlanarHand,
    disc: &Disc,
    start: &GraspStart,
    params: &ExploreParams,
    rng: &mut ChaCha8Rng,
) -> Option<Trial> {
    let nm = hand.n_motors();
    let mut dir: Vec<f64> = (0..nm).map(|_| gauss(rng)).collect();
    params.lock(&mut dir);
    let norm = dir.iter().map(|d| d * d).sum::<f64>().sqrt().max(1e-12);
    dir.iter_mut().for_each(|d| *d /= norm);
    let mut motors = start.motors_rad.clone();
    let mut state = start.equilibrium.state.clone();
    let rolling = vec![true; hand.n_fingers()];
    let mut samples = vec![Sample {
        motors_rad: motors.clone(),
        object: state.object,
        out_of_plane: None,
        stability: start.equilibrium.stability,
    }];
    for _ in 0..params.max_steps {
        let Some(next) = perturbed(model, params, &motors, &dir, rng) else {
            break;
        };
        let Ok(eq) = hand.equilibrium(disc, &next, &state, &start.refs, &rolling) else {
            break;
        };
        if eq.stability < params.stability_threshold {
            break;
        }
        motors = next;
        state = eq.state;
        samples.push(Sample {
            motors_rad: motors.clone(),
            object: state.object,
            out_of_plane: None,
            stability: eq.stability,
        });
    }
    let trial = Trial { samples, slipped: false, dropped: false, path: None };
    (trial.path_length_m() >= params.length_threshold_m).then_some(trial)
}

/// A sample of a spatial hand: the sphere pose split into its in-plane part and the rest.
pub fn spatial_sample(motors_rad: &[f64], object: &Pose3, stability: f64) -> Sample {
    let p = object.position_m;
    let r = object.rotation_rad;
    Sample {
        motors_rad: motors_rad.to_vec(),
        object: Pose2 { x_m: p[0], y_m: p[1], theta_rad: r[2] },
        out_of_plane: Some(OutOfPlane { z_m: p[2], rx_rad: r[0], ry_rad: r[1] }),
        stability,
    }
}

/// [`explore_trial`] for a spatial hand and a sphere. The rolling references are re-anchored
/// after every step (the spatial rolling constraint is first order in the rotation since the
/// reference).
pub fn explore_trial_spatial(
    model: &HandModel,
    hand: &SpatialHand,
    sphere: &Sphere,
    start: &SpatialGraspStart,
    params: &ExploreParams,
    rng: &mut ChaCha8Rng,
) -> Option<Trial> {
    let nm = hand.n_motors();
    let mut dir: Vec<f64> = (0..nm).map(|_| gauss(rng)).collect();
    params.lock(&mut dir);
    let norm = dir.iter().map(|d| d * d).sum::<f64>().sqrt().max(1e-12);
    dir.iter_mut().for_each(|d| *d /= norm);
    let mut motors = start.motors_rad.clone();
    let mut state = start.equilibrium.state.clone();
    let mut refs = start.refs.clone();
    let mut samples = vec![spatial_sample(&motors, &state.object, start.equilibrium.stability)];
    for _ in 0..params.max_steps {
        let Some(next) = perturbed(model, params, &motors, &dir, rng) else {
            break;
        };
        let Ok(eq) = hand.equilibrium(sphere, &next, &state, &refs) else {
            break;
        };
        if eq.stability < params.stability_threshold {
            break;
        }
        motors = next;
        state = eq.state;
        refs = hand.rolling_refs(&state, &motors, sphere);
        samples.push(spatial_sample(&motors, &state.object, eq.stability));
    }
    let trial = Trial { samples, slipped: false, dropped: false, path: None };
    (trial.path_length_m() >= params.length_threshold_m).then_some(trial)
}

/// [`explore`] for a spatial hand and a sphere.
#[allow(clippy::too_many_arguments)] // the seed's inputs, each needed; a struct would only rename them
pub fn explore_spatial(
    model: &HandModel,
    hand: &SpatialHand,
    sphere: &Sphere,
    start: &SpatialGraspStart,
    params: &ExploreParams,
    n_kept: usize,
    max_attempts: usize,
    rng: &mut ChaCha8Rng,
    progress: impl FnMut(usize, usize),
) -> (Vec<Trial>, usize) {
    keep_feasible(n_kept, max_attempts, progress, || {
        explore_trial_spatial(model, hand, sphere, start, params, rng)
    })
}

#[allow(clippy::too_many_arguments)] // the seed's inputs, each needed; a struct would only rename them
/// Explores until `n_kept` feasible trials are found (or `max_attempts` is reached), calling
/// `progress(kept, attempts)` after each attempt.
pub fn explore(
    model: &HandModel,
    hand: &PlanarHand,
    disc: &Disc,
    start: &GraspStart,
    params: &ExploreParams,
    n_kept: usize,
    max_attempts: usize,
    rng: &mut ChaCha8Rng,
    progress: impl FnMut(usize, usize),
) -> (Vec<Trial>, usize) {
    keep_feasible(n_kept, max_attempts, progress, || explore_trial(model, hand, disc, start, params, rng))
}

/// Runs `attempt` until `n_kept` trials are kept or `max_attempts` are made, calling
/// `progress(kept, attempts)` after each attempt.
fn keep_feasible(
    n_kept: usize,
    max_attempts: usize,
    mut progress: impl FnMut(usize, usize),
    mut attempt: impl FnMut() -> Option<Trial>,
) -> (Vec<Trial>, usize) {
    let mut kept = Vec::with_capacity(n_kept);
    let mut attempts = 0;
    while kept.len() < n_kept && attempts < max_attempts {
        attempts += 1;
        if let Some(t) = attempt() {
            kept.push(t);
        }
        progress(kept.len(), attempts);
    }
    (kept, attempts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adaptive::grasp::grasp_start;
    use rand::SeedableRng;

    #[test]
    fn exploration_is_deterministic_and_respects_thresholds() {
        let model = HandModel::load_named(&HandModel::default_dir(), "t42_pp").unwrap();
        let hand = PlanarHand::new(&model).unwrap();
        let disc = Disc { radius_m: 0.025 };
        let start = grasp_start(&hand, &disc, model.grasp_preload_n).unwrap();
        let params = ExploreParams::default();
        let run = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            explore(&model, &hand, &disc, &start, &params, 8, 200, &mut rng, |_, _| {}).0
        };
        let a = run(1);
        assert_eq!(a, run(1));
        assert_eq!(a.len(), 8);
        for t in &a {
            assert!(t.path_length_m() >= params.length_threshold_m);
            assert!(t.samples.iter().all(|s| s.stability >= params.stability_threshold));
        }
    }
}
