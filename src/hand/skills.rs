//! The hand's skills as the bus sees them: goal, feedback and result types (serde) for
//! `hand.grasp`, `hand.open` and `hand.ukr_cycle`, and [`HandSkills`], the synchronous core
//! that serves them on any [`HandBackend`]. A bus adapter only decodes a goal, calls the
//! matching `run_*` with a cancel flag and a feedback sink, and publishes the result; errors
//! (unknown prototype, bad parameters, cancellation) come back as [`HandError`].

use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use super::backend::HandBackend;
use super::cycle::{ukr_cycle, CycleFeedback, CycleParams};
use super::error::HandError;
use super::grasp::{grasp, open, GraspFeedback, GraspOutcome, GraspSet, RoutineConfig};
use super::posture::HandPosture;
use super::ukr::UkrManifold;

/// Skill names on the bus.
pub const SKILL_GRASP: &str = "hand.grasp";
pub const SKILL_OPEN: &str = "hand.open";
pub const SKILL_UKR_CYCLE: &str = "hand.ukr_cycle";

/// `hand.grasp` goal: the prototype to execute (`power`, `pinch`, `precision`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspGoal {
    pub prototype: String,
}

/// `hand.grasp` feedback (every control period).
pub type GraspSkillFeedback = GraspFeedback;

/// `hand.grasp` result: the routine's outcome. A grasp that closed without enough contacts is
/// a result with `success: false` and a `reason`, not an error.
pub type GraspResult = GraspOutcome;

/// `hand.open` goal: open to a prototype's pre-shape, or flat (all joints 0) without one.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct OpenGoal {
    #[serde(default)]
    pub prototype: Option<String>,
}

/// `hand.open` feedback: time since the start (s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OpenFeedback {
    pub elapsed_s: f64,
}

/// `hand.open` result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OpenResult {
    pub posture: HandPosture,
    pub elapsed_s: f64,
}

/// `hand.ukr_cycle` goal: cap radius (m), speed (cycles per second), number of cycles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UkrCycleGoal {
    pub radius_m: f64,
    pub speed: f64,
    pub cycles: u32,
    /// How much smaller than the cap the latent radius is (m); default
    /// [`super::cycle::DEFAULT_SQUEEZE_M`] (5 mm, what the simulated hand needs to press hard
    /// enough on the rim).
    #[serde(default)]
    pub squeeze_m: Option<f64>,
}

/// `hand.ukr_cycle` feedback (after each cycle).
pub type UkrCycleFeedback = CycleFeedback;

/// `hand.ukr_cycle` result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UkrCycleResult {
    pub cycles_done: u32,
    pub latent_radius_m: f64,
    pub elapsed_s: f64,
}

/// Serves the three skills on one hand.
pub struct HandSkills {
    pub hand: Box<dyn HandBackend + Send>,
    pub grasps: GraspSet,
    pub manifold: Option<UkrManifold>,
    pub config: RoutineConfig,
}

impl HandSkills {
    pub fn run_grasp(
        &mut self,
        goal: &GraspGoal,
        cancel: &AtomicBool,
        feedback: &mut dyn FnMut(&GraspSkillFeedback),
    ) -> Result<GraspResult, HandError> {
        let proto = self.grasps.get(&goal.prototype)?.clone();
        grasp(self.hand.as_mut(), &proto, &self.config, cancel, feedback)
    }

    pub fn run_open(
        &mut self,
        goal: &OpenGoal,
        cancel: &AtomicBool,
        feedback: &mut dyn FnMut(&OpenFeedback),
    ) -> Result<OpenResult, HandError> {
        let posture = match &goal.prototype {
            Some(name) => self.grasps.get(name)?.pre_shape,
            None => HandPosture::ZERO,
        };
        let elapsed_s = open(self.hand.as_mut(), &posture, &self.config, cancel)?;
        feedback(&OpenFeedback { elapsed_s });
        Ok(OpenResult { posture: self.hand.measured(), elapsed_s })
    }

    pub fn run_ukr_cycle(
        &mut self,
        goal: &UkrCycleGoal,
        cancel: &AtomicBool,
        feedback: &mut dyn FnMut(&UkrCycleFeedback),
    ) -> Result<UkrCycleResult, HandError> {
        let ukr = self.manifold.as_ref().ok_or_else(|| {
            HandError::Invalid("no UKR manifold loaded (skills/cap_turn/manifold.ukr)".into())
        })?;
        let mut params = CycleParams::new(goal.radius_m, goal.speed, goal.cycles);
        if let Some(s) = goal.squeeze_m {
            params.squeeze_m = s;
        }
        let o = ukr_cycle(self.hand.as_mut(), ukr, &params, &self.config, cancel, feedback)?;
        Ok(UkrCycleResult {
            cycles_done: o.cycles_done,
            latent_radius_m: o.latent_radius_m,
            elapsed_s: o.elapsed_s,
        })
    }
}
