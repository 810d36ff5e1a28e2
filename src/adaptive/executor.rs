//! Execution of primitives and task models on a hand (simulated or real).
//!
//! [`PrimitiveExecutor`] turns a skill goal into a motor trajectory in the OpenHand driver's
//! normalised units ([0, 1] of each motor's range) and plays it on a [`MotorBackend`]:
//! - `adaptive.primitive` ([`PrimitiveGoal`]): synergy set, component, amplitude →
//!   grasp start + amplitude · PC, ramped in small steps;
//! - `adaptive.move_object` ([`MoveObjectGoal`]): desired start and end object pose →
//!   classifier → task-specific model → motor trajectory along the straight pose path.
//!
//! The bus node (`ambidex node adaptive`, Zenoh) is not here: it owns a `PrimitiveExecutor` and
//! a backend, decodes goals, calls [`PrimitiveExecutor::plan_primitive`] /
//! [`PrimitiveExecutor::plan_move_object`] and [`PrimitiveExecutor::play`] with a cancel flag,
//! and forwards the feedback closure's calls as skill feedback.

use super::grasp::GraspStart;
use super::hand_model::HandModel;
use super::planar::{Disc, PlanarHand, PlanarState, Pose2, RollingRef};
use super::primitives::SynergyFile;
use super::task_model::TaskModels;
use std::sync::atomic::{AtomicBool, Ordering};

/// Goal of the `adaptive.primitive` skill.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PrimitiveGoal {
    /// Synergy set name, e.g. "S1".
    pub synergy_set: String,
    /// Principal component, 1-based as in the tables (PC1 = 1).
    pub component: usize,
    /// Amplitude along the component (normalised motor units; negative moves the other way).
    pub amplitude: f64,
}

/// Goal of the `adaptive.move_object` skill: object poses in the hand frame.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MoveObjectGoal {
    pub start: Pose2,
    pub end: Pose2,
}

/// Result of playing a trajectory.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlayResult {
    pub steps_sent: usize,
    pub cancelled: bool,
    /// Last positions read back (normalised).
    pub final_positions: Vec<f64>,
}

#[derive(Debug, thiserror::Error)]
pub enum ExecError {
    #[error("unknown synergy set '{0}' (known: {1})")]
    UnknownSet(String, String),
    #[error("synergy set {set} has no component {component} (it has {n})")]
    UnknownComponent { set: String, component: usize, n: usize },
    #[error("amplitude {0} is not finite")]
    BadAmplitude(f64),
    #[error("no task models loaded: train them first")]
    NoTaskModels,
    #[error("task model: {0}")]
    Model(#[from] super::task_model::TaskModelError),
    #[error("motor backend: {0}")]
    Backend(#[from] BackendError),
}

/// Errors of a motor backend.
#[derive(Debug, thiserror::Error)]
pub enum BackendError {
    #[error("expected {expected} positions, got {got}")]
    Count { expected: usize, got: usize },
    #[error("position {value} of motor {motor} is outside [0, 1]")]
    OutOfRange { motor: usize, value: f64 },
    #[error("the hand lost the object: {0}")]
    Lost(String),
    #[error("{0}")]
    Io(String),
}

/// A set of hand motors commanded in normalised units (0 = open, 1 = closed end of the range).
pub trait MotorBackend {
    fn n_motors(&self) -> usize;
    /// Commands positions (normalised, each in [0, 1]).
    fn command(&mut self, positions: &[f64]) -> Result<(), BackendError>;
    /// Reads present positions (normalised).
    fn read(&mut self) -> Result<Vec<f64>, BackendError>;
}

/// A simulated hand: commanded motors drive the quasistatic model; the object pose is observable.
pub struct SimBackend {
    model: HandModel,
    hand: PlanarHand,
    disc: Disc,
    refs: Vec<RollingRef>,
    state: PlanarState,
    positions: Vec<f64>,
    /// Whether the object is in the grasp (false after a failed equilibrium).
    pub holding: bool,
}

impl SimBackend {
    /// A simulated hand holding a disc at its grasp start.
    pub fn new(model: HandModel, hand: PlanarHand, disc: Disc, start: &GraspStart) -> Self {
        let positions = model.normalise_all(&start.motors_rad);
        Self {
            model,
            hand,
            disc,
            refs: start.refs.clone(),
            state: start.equilibrium.state.clone(),
            positions,
            holding: true,
        }
    }

    /// Current object pose (hand frame).
    pub fn object(&self) -> Pose2 {
        self.state.object
    }
}

impl MotorBackend for SimBackend {
    fn n_motors(&self) -> usize {
        self.model.motors.len()
    }

    fn command(&mut self, positions: &[f64]) -> Result<(), BackendError> {
        check(positions, self.n_motors())?;
        self.positions = positions.to_vec();
        if !self.holding {
            return Ok(());
        }
        let motors: Vec<f64> =
            positions.iter().enumerate().map(|(m, p)| self.model.denormalise(m, *p)).collect();
        let rolling = vec![true; self.hand.n_fingers()];
        match self.hand.equilibrium(&self.disc, &motors, &self.state, &self.refs, &rolling) {
            Ok(eq) if eq.stability > 0.0 => {
                self.state = eq.state;
                Ok(())
            }
            Ok(eq) => {
                self.holding = false;
                Err(BackendError::Lost(format!("stability {:.3}", eq.stability)))
            }
            Err(e) => {
                self.holding = false;
                Err(BackendError::Lost(e.to_string()))
            }
        }
    }

    fn read(&mut self) -> Result<Vec<f64>, BackendError> {
        Ok(self.positions.clone())
    }
}

fn check(positions: &[f64], n: usize) -> Result<(), BackendError> {
    if positions.len() != n {
        return Err(BackendError::Count { expected: n, got: positions.len() });
    }
    for (motor, &value) in positions.iter().enumerate() {
        if !(0.0..=1.0).contains(&value) {
            return Err(BackendError::OutOfRange { motor, value });
        }
    }
    Ok(())
}

/// Plans and plays primitives and task-model motions.
pub struct PrimitiveExecutor {
    synergies: SynergyFile,
    task_models: Option<TaskModels>,
    /// Largest change of any motor between two commands (normalised).
    pub max_step: f64,
}

impl PrimitiveExecutor {
    pub fn new(synergies: SynergyFile, task_models: Option<TaskModels>) -> Self {
        Self { synergies, task_models, max_step: 0.005 }
    }

    /// Whether task models are loaded (for `plan_move_object`).
    pub fn has_task_models(&self) -> bool {
        self.task_models.is_some()
    }

    /// Normalised motor positions of the grasp start.
    pub fn grasp_positions(&self) -> &[f64] {
        &self.synergies.grasp_motors
    }

    /// Grasp start + amplitude · PC, ramped so that no motor moves more than `max_step` a step.
    pub fn plan_primitive(&self, goal: &PrimitiveGoal) -> Result<Vec<Vec<f64>>, ExecError> {
        let set =
            self.synergies.synergy_sets.iter().find(|s| s.name == goal.synergy_set).ok_or_else(|| {
                ExecError::UnknownSet(
                    goal.synergy_set.clone(),
                    self.synergies
                        .synergy_sets
                        .iter()
                        .map(|s| s.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                )
            })?;
        if goal.component == 0 || goal.component > set.components.len() {
            return Err(ExecError::UnknownComponent {
                set: set.name.clone(),
                component: goal.component,
                n: set.components.len(),
            });
        }
        if !goal.amplitude.is_finite() {
            return Err(ExecError::BadAmplitude(goal.amplitude));
        }
        let pc = &set.components[goal.component - 1];
        let start = &self.synergies.grasp_motors;
        let biggest = pc.iter().fold(0.0f64, |a, v| a.max(v.abs())) * goal.amplitude.abs();
        let steps = ((biggest / self.max_step).ceil() as usize).max(1);
        Ok((1..=steps)
            .map(|k| {
                let a = goal.amplitude * k as f64 / steps as f64;
                start.iter().zip(pc).map(|(s, c)| (s + a * c).clamp(0.0, 1.0)).collect()
            })
            .collect())
    }

    /// The user's start and end poses → classifier → task model → motor trajectory along the
    /// straight pose path (`samples` instants), starting from the grasp start's motors.
    pub fn plan_move_object(
        &self,
        goal: &MoveObjectGoal,
        samples: usize,
    ) -> Result<Vec<Vec<f64>>, ExecError> {
        let models = self.task_models.as_ref().ok_or(ExecError::NoTaskModels)?;
        let n = samples.max(2);
        let poses: Vec<Pose2> = (0..n)
            .map(|i| {
                let a = i as f64 / (n - 1) as f64;
                Pose2 {
                    x_m: goal.start.x_m + a * (goal.end.x_m - goal.start.x_m),
                    y_m: goal.start.y_m + a * (goal.end.y_m - goal.start.y_m),
                    theta_rad: goal.start.theta_rad + a * (goal.end.theta_rad - goal.start.theta_rad),
                }
            })
            .collect();
        Ok(models
            .motor_trajectory(&poses, &self.synergies.grasp_motors)?
            .into_iter()
            .map(|r| r.into_iter().map(|v| v.clamp(0.0, 1.0)).collect())
            .collect())
    }

    /// Sends a trajectory; stops early (leaving the hand where it is) when `cancel` is set.
    pub fn play(
        &self,
        backend: &mut dyn MotorBackend,
        trajectory: &[Vec<f64>],
        cancel: &AtomicBool,
        mut feedback: impl FnMut(usize, &[f64]),
    ) -> Result<PlayResult, ExecError> {
        let mut sent = 0;
        for p in trajectory {
            if cancel.load(Ordering::SeqCst) {
                return Ok(PlayResult {
                    steps_sent: sent,
                    cancelled: true,
                    final_positions: backend.read()?,
                });
            }
            backend.command(p)?;
            sent += 1;
            feedback(sent, p);
        }
        Ok(PlayResult { steps_sent: sent, cancelled: false, final_positions: backend.read()? })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adaptive::explore::{explore, ExploreParams};
    use crate::adaptive::grasp::grasp_start;
    use crate::adaptive::primitives::extract_synergies;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn s1_pc1_moves_the_object_sideways_in_the_sim() {
        let model = HandModel::load_named(&HandModel::default_dir(), "t42_pp").unwrap();
        let hand = PlanarHand::new(&model).unwrap();
        let disc = Disc { radius_m: 0.015 };
        let start = grasp_start(&hand, &disc, model.grasp_preload_n).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (trials, _) =
            explore(&model, &hand, &disc, &start, &ExploreParams::default(), 40, 400, &mut rng, |_, _| {});
        let syn = extract_synergies(&model, &trials, 0.03, "explore", &start.motors_rad, &mut rng).unwrap();
        let exec = PrimitiveExecutor::new(syn, None);
        let mut sim = SimBackend::new(model.clone(), hand.clone(), disc, &start);
        let x0 = sim.object().x_m;
        let traj = exec
            .plan_primitive(&PrimitiveGoal { synergy_set: "S1".into(), component: 1, amplitude: 0.05 })
            .unwrap();
        assert!(traj.windows(2).all(|w| w[0].iter().zip(&w[1]).all(|(a, b)| (a - b).abs() <= 0.005 + 1e-12)));
        let cancel = AtomicBool::new(false);
        let r = exec.play(&mut sim, &traj, &cancel, |_, _| {}).unwrap();
        assert_eq!(r.steps_sent, traj.len());
        assert!((sim.object().x_m - x0).abs() > 0.003, "{:?}", sim.object());
        // Cancel before the first step: nothing is sent.
        cancel.store(true, Ordering::SeqCst);
        assert_eq!(exec.play(&mut sim, &traj, &cancel, |_, _| {}).unwrap().steps_sent, 0);
        // Bad goals are errors, not panics.
        assert!(exec
            .plan_primitive(&PrimitiveGoal { synergy_set: "S9".into(), component: 1, amplitude: 0.1 })
            .is_err());
        assert!(exec
            .plan_primitive(&PrimitiveGoal { synergy_set: "S1".into(), component: 3, amplitude: 0.1 })
            .is_err());
        assert!(sim.command(&[1.5, 0.2]).is_err());
    }
}
