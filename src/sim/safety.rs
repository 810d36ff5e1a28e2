//! The cell's safety controller, in the simulator: nothing moves an arm outside the security
//! box of `config/cell_geometry.yaml` or into the table, the frame or the other arm, whoever
//! commands it (a script, the bus, a test).
//!
//! It uses the kinematics' [`Cell`] check (the security box lives there, where the arm server
//! uses it too) (the one the reach map uses: the
//! arm's and hand's capsules inside the box and `clearance_m` clear of the environment, of the
//! other arm and of the arm's own shoulder). Two guards:
//! - a commanded target that fails the check is refused with the reason (the arm keeps its
//!   previous target);
//! - before every physics step, the next set-point of a moving arm is checked; if it fails
//!   (the straight-line path in joint space between two feasible postures may leave the box),
//!   the arm stops where it is (its target becomes its set-point) and the stop is reported.

use super::error::SimError;
use crate::kinematics::cell::{Cell, Infeasible, Side};

/// The guard over both arms of the cell.
pub struct SafetyGuard {
    cell: Cell,
}

impl SafetyGuard {
    pub fn new(cell: Cell) -> Self {
        SafetyGuard { cell }
    }

    /// Checks arm `side` at `q_rad` with the other arm at `other_q_rad` (URDF order).
    pub fn check(&self, side: Side, q_rad: &[f64], other_q_rad: &[f64]) -> Result<(), Infeasible> {
        self.cell.check(side, q_rad, other_q_rad)
    }

    /// [`SafetyGuard::check`] as a command error naming the group.
    pub fn check_command(
        &self,
        group: &str,
        side: Side,
        q_rad: &[f64],
        other_q_rad: &[f64],
    ) -> Result<(), SimError> {
        self.check(side, q_rad, other_q_rad)
            .map_err(|e| SimError::Command(format!("group `{group}`: target {q_rad:.3?} refused: {e}")))
    }
}
