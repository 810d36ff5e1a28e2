//! The simulated world on the bus (`ambidex node sim`).
//!
//! | key (under `ambidex/<cell>/sim/`) | message | direction |
//! | --- | --- | --- |
//! | `joints/<group>` | [`super::JointState`] (rad, rad/s, N m) every step | out |
//! | `fingertips` | [`FingertipForces`] (N, world frame) every step | out |
//! | `ground_truth` | [`GroundTruth`], marked as ground truth, for tests | out |
//! | `camera` | [`super::GrayFrame`] at the camera rate | out |
//! | `cmd/<group>` | [`super::JointState`] whose `position_rad` are the targets | in |
//! | `step` | [`Step`]: advance n steps (lockstep) | in |
//!
//! Groups: `right_arm`, `left_arm` (7 joints), `right_hand`, `left_hand` (24).

use serde::{Deserialize, Serialize};

use crate::bus::registry::Registry;

/// One fingertip's touch reading.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FingertipReading {
    /// `<group>/<link>`, e.g. `right_hand/thdistal`.
    pub name: String,
    /// Net normal contact force, world frame, newtons.
    pub force_world_n: [f64; 3],
    /// Sum of contact normal force magnitudes, newtons (what a pressure sensor reads).
    pub pressure_n: f64,
    pub touches_object: bool,
}

crate::wire_messages! { family "sim";
    /// Advance a lockstep simulation by `n` steps.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct Step {
        pub n: u64,
    }

    /// Every fingertip's reading at one time (s of simulated time).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct FingertipForces {
        pub t_s: f64,
        pub tips: Vec<FingertipReading>,
    }

    /// The simulator's true object poses (the JSON of the world's ground truth), for tests
    /// only: `ground_truth` is always true so that no one mistakes it for a measurement.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct GroundTruth {
        pub ground_truth: bool,
        pub t_s: f64,
        pub json: String,
    }
}

pub(super) fn register(r: &mut Registry) {
    r.add_type::<Step>().add_type::<FingertipForces>().add_type::<GroundTruth>();
}
