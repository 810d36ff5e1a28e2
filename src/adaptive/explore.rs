//! Manipulation-workspace exploration (task-specific-models.txt, Sec. II-C).
//!
//! From the stable grasp, each trial perturbs the motor positions randomly: a random direction
//! in motor space, followed step by step with a random jitter on every step (a random walk with
//! drift). The quasistatic equilibrium is solved at every step, warm-started from the last one.
//! A trial is terminated when the grasp is less stable than the stability threshold (or the
//! solver fails, or a motor leaves its range); it is kept only when the object path is at least
//! the length threshold long. Kept trials are the "feasible manipulation paths".

use super::grasp::GraspStart;
use super::hand_model::HandModel;
use super::planar::{Disc, PlanarHand, Pose2};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// One recorded instant of a trial.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    pub motors_rad: Vec<f64>,
    pub object: Pose2,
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
}

impl Trial {
    /// Length of the object path (m), translation only.
    pub fn path_length_m(&self) -> f64 {
        self.samples
            .windows(2)
            .map(|w| {
                let (a, b) = (&w[0].object, &w[1].object);
                ((a.x_m - b.x_m).powi(2) + (a.y_m - b.y_m).powi(2)).sqrt()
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
}

impl Default for ExploreParams {
    fn default() -> Self {
        Self {
            stability_threshold: 0.05,
            length_threshold_m: 0.004,
            step_rad: 0.04,
            jitter: 0.3,
            max_steps: 60,
        }
    }
}

/// Standard normal sample (Box-Muller), so that the only randomness is the seeded RNG.
pub fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.gen_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Runs one exploration trial; `None` when it was omitted (too short).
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
    let norm = dir.iter().map(|d| d * d).sum::<f64>().sqrt().max(1e-12);
    dir.iter_mut().for_each(|d| *d /= norm);
    let mut motors = start.motors_rad.clone();
    let mut state = start.equilibrium.state.clone();
    let rolling = vec![true; hand.n_fingers()];
    let mut samples = vec![Sample {
        motors_rad: motors.clone(),
        object: state.object,
        stability: start.equilibrium.stability,
    }];
    for _ in 0..params.max_steps {
        let mut next = motors.clone();
        for (m, v) in next.iter_mut().enumerate() {
            *v += params.step_rad * (dir[m] + params.jitter * gauss(rng));
        }
        if next
            .iter()
            .enumerate()
            .any(|(m, v)| *v < model.motors[m].range_rad[0] || *v > model.motors[m].range_rad[1])
        {
            break;
        }
        let Ok(eq) = hand.equilibrium(disc, &next, &state, &start.refs, &rolling) else {
            break;
        };
        if eq.stability < params.stability_threshold {
            break;
        }
        motors = next;
        state = eq.state;
        samples.push(Sample { motors_rad: motors.clone(), object: state.object, stability: eq.stability });
    }
    let trial = Trial { samples, slipped: false, dropped: false };
    (trial.path_length_m() >= params.length_threshold_m).then_some(trial)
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
    mut progress: impl FnMut(usize, usize),
) -> (Vec<Trial>, usize) {
    let mut kept = Vec::with_capacity(n_kept);
    let mut attempts = 0;
    while kept.len() < n_kept && attempts < max_attempts {
        attempts += 1;
        if let Some(t) = explore_trial(model, hand, disc, start, params, rng) {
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
