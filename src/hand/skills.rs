//! [`HandSkills`]: the synchronous core behind the hand server's three skills (`hand.grasp`,
//! `hand.open`, `hand.ukr_cycle`) on any [`HandBackend`]. The node (`super::node`) decodes a
//! goal, calls the matching `run_*` with a cancel flag and a feedback sink, and converts the
//! outcome to its wire type; errors (unknown prototype, bad parameters, cancellation) come back
//! as [`HandError`].

use std::sync::atomic::AtomicBool;

use super::backend::HandBackend;
use super::cycle::{ukr_cycle, CycleFeedback, CycleOutcome, CycleParams};
use super::error::HandError;
use super::grasp::{grasp, open, GraspFeedback, GraspOutcome, GraspSet, GripHold, RoutineConfig};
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
    /// The grip kept since the last grasp that held, until the next skill starts.
    pub hold: Option<GripHold>,
}

impl HandSkills {
    /// Closes the grasp prototype `prototype`.
    pub fn run_grasp(
        &mut self,
        prototype: &str,
        cancel: &AtomicBool,
        feedback: &mut dyn FnMut(&GraspFeedback),
    ) -> Result<GraspOutcome, HandError> {
        self.hold = None;
        let proto = self.grasps.get(prototype)?.clone();
        let o = grasp(self.hand.as_mut(), &proto, &self.config, cancel, feedback)?;
        if let (true, Some(q)) = (o.success, o.commanded) {
            self.hold = Some(GripHold::new(&proto, q));
        }
        Ok(o)
    }

    /// One control period of the grip kept since the last grasp (nothing without one): the
    /// fingers that press too little close a little, those that press too much open. When the
    /// object is gone from the grip ([`GripHold::lost`]) the hold ends, and this returns the
    /// prototype it held and the fingertip forces (N, thumb..little), once.
    /// Whether a grip is kept between skills (the last grasp held, and nothing has moved the
    /// hand since).
    pub fn holding(&self) -> bool {
        self.hold.is_some()
    }

    pub fn hold_step(&mut self) -> Option<(String, [f64; 5])> {
        let h = self.hold.as_mut()?;
        h.step(self.hand.as_mut(), self.config.control_period_s);
        // The hold runs beside the hand's own pace: no wait here.
        self.hand.step(0.0);
        if h.lost() {
            let prototype = h.prototype.clone();
            self.hold = None;
            return Some((prototype, self.hand.fingertip_forces_n()));
        }
        None
    }

    /// Opens to the pre-shape of `prototype`, or flat (all joints 0) without one.
    pub fn run_open(
        &mut self,
        prototype: Option<&str>,
        cancel: &AtomicBool,
    ) -> Result<OpenOutcome, HandError> {
        self.hold = None;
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
        self.hold = None;
        let ukr = self.manifold.as_ref().ok_or_else(|| {
            HandError::Invalid("no UKR manifold loaded (skills/cap_turn/manifold.ukr)".into())
        })?;
        ukr_cycle(self.hand.as_mut(), ukr, params, &self.config, cancel, feedback)
    }
}
