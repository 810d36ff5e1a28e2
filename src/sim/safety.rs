//! The cell's safety controller, in the simulator: nothing moves an arm outside the security
//! box of `config/cell_geometry.yaml` or into the table, the frame or the other arm, whoever
//! commands it (a script, the bus, a test).
//!
//! It uses the kinematics' [`Cell`] check (the security box lives there, where the arm server
//! uses it too) (the one the reach map uses: the
//! arm's and hand's capsules inside the box and half of `clearance_m` clear of the environment,
//! of the other arm and of the arm's own shoulder: plans keep all of it), with both hands'
//! fingers where they are (a plan is checked with the hands as seen; a guard that took them
//! for open would stop an arm beside a closed hand whose fingers it thought stretched out).
//! Two guards:
//! - a commanded target that fails the check is refused with the reason (the arm keeps its
//!   previous target);
//! - before every physics step, the next set-point of a moving arm is checked; if it fails
//!   (the straight-line path in joint space between two feasible postures may leave the box),
//!   the arm stops where it is (its target becomes its set-point) and the stop is reported.

use super::error::SimError;
use crate::kinematics::cell::{Cell, Infeasible, SceneState, Side};
use crate::kinematics::shadow_hand::canonical_from_named;

/// The guard over both arms of the cell.
pub struct SafetyGuard {
    cell: Cell,
}

/// The guard's clearance as a fraction of the cell's `clearance_m`, which plans keep: an arm
/// tracks its set-points within a few millimetres (it sags under a load), and a plan at the
/// clearance must not stop it for that; a link still never comes nearer than this.
pub const GUARD_CLEARANCE_FRACTION: f64 = 0.5;

impl SafetyGuard {
    pub fn new(mut cell: Cell) -> Self {
        cell.geometry.clearance_m *= GUARD_CLEARANCE_FRACTION;
        SafetyGuard { cell }
    }

    /// Checks arm `side` at `q_rad` with the other arm at `other_q_rad` (URDF order), the hands
    /// at `hands` (each in the cell's hand-joint order, [`SafetyGuard::hand_posture`]; empty:
    /// open).
    pub fn check(
        &self,
        side: Side,
        q_rad: &[f64],
        other_q_rad: &[f64],
        hands: &[Vec<f64>; 2],
    ) -> Result<(), Infeasible> {
        let scene = SceneState { hand_q: hands.clone(), ..SceneState::default() };
        self.cell.check_in(&scene, side, q_rad, other_q_rad).map(|_| ())
    }

    /// The posture of the hand of `side` in the cell's hand-joint order, from its joints'
    /// names and positions (rad); joints the hand does not name are 0.
    pub fn hand_posture<'a>(&self, side: Side, joints: impl IntoIterator<Item = (&'a str, f64)>) -> Vec<f64> {
        self.cell.hand_q(side, &canonical_from_named(joints))
    }

    /// [`SafetyGuard::check`] as a command error naming the group.
    pub fn check_command(
        &self,
        group: &str,
        side: Side,
        q_rad: &[f64],
        other_q_rad: &[f64],
        hands: &[Vec<f64>; 2],
    ) -> Result<(), SimError> {
        self.check(side, q_rad, other_q_rad, hands)
            .map_err(|e| SimError::Command(format!("group `{group}`: target {q_rad:.3?} refused: {e}")))
    }
}
