//! [`HandSkills`]: the synchronous core behind the hand server's three skills (`hand.grasp`,
//! `hand.open`, `hand.ukr_cycle`) on any [`HandBackend`]. The node (`super::node`) decodes a
//! goal, calls the matching `run_*` with a cancel flag and a feedback sink, and converts the
//! outcome to its wire type; errors (unknown prototype, bad parameters, cancellation) come back
//! as [`HandError`].

use std::sync::atomic::AtomicBool;

use super::backend::HandBackend;
use super::cycle::{ukr_cycle, CycleFeedback, CycleOutcome, CycleParams};
use super::error::HandError;
use super::grasp::{grasp, open, GraspFeedback, GraspOutcome, GraspSet, RoutineConfig};
use super::posture::HandPosture;
use super::ukr::UkrManifold;

/// How an opening ended: the posture reached and the time it took (s).
#[derive(Debug, Clone, PartialEq)]
pub struct OpenOutcome {
    pub posture: HandPosture,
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
    /// Closes the grasp prototype `prototype`.
    pub fn run_grasp(
        &mut self,
        prototype: &str,
        cancel: &AtomicBool,
        feedback: &mut dyn FnMut(&GraspFeedback),
    ) -> Result<GraspOutcome, HandError> {
        let proto = self.grasps.get(prototype)?.clone();
        grasp(self.hand.as_mut(), &proto, &self.config, cancel, feedback)
    }

    /// Opens to the pre-shape of `prototype`, or flat (all joints 0) without one.
    pub fn run_open(
        &mut self,
        prototype: Option<&str>,
        cancel: &AtomicBool,
    ) -> Result<OpenOutcome, HandError> {
        let posture = match prototype {
            Some(name) => self.grasps.get(name)?.pre_shape,
            None => HandPosture::ZERO,
        };
        let elapsed_s = open(self.hand.as_mut(), &posture, &self.config, cancel)?;
        Ok(OpenOutcome { posture: self.hand.measured(), elapsed_s })
    }

    /// Walks the cap-turning manifold as `params` say.
    pub fn run_ukr_cycle(
        &mut self,
        params: &CycleParams,
        cancel: &AtomicBool,
        feedback: &mut dyn FnMut(&CycleFeedback),
    ) -> Result<CycleOutcome, HandError> {
        let ukr = self.manifold.as_ref().ok_or_else(|| {
            HandError::Invalid("no UKR manifold loaded (skills/cap_turn/manifold.ukr)".into())
        })?;
        ukr_cycle(self.hand.as_mut(), ukr, params, &self.config, cancel, feedback)
    }
}
