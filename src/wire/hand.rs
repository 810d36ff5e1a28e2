//! The Shadow hand server's skills: `hand.grasp`, `hand.open` and `hand.ukr_cycle`, and its
//! joint topic (`ambidex/<cell>/hand/<side>/joints`, a [`super::JointState`] in the canonical
//! 24-joint order).
//!
//! Fingertip arrays (`[f64; 5]`) are in the order thumb, index, middle, ring, little.

use serde::{Deserialize, Serialize};

use crate::bus::registry::Registry;

/// Joints of a Shadow hand.
pub const HAND_JOINTS: usize = 24;

/// A finger, in the order of fingertip arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Finger {
    Thumb,
    Index,
    Middle,
    Ring,
    Little,
}

/// A finger touching with a force (N).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FingerContact {
    pub finger: Finger,
    pub force_n: f64,
}

/// 24 joint angles (rad) in the canonical order.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct HandPosture {
    pub q_rad: [f64; HAND_JOINTS],
}

crate::wire_messages! { family "hand";
    /// `hand.grasp` goal: the prototype to execute (`power`, `pinch`, `precision`).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct GraspGoal {
        pub prototype: String,
    }

    /// `hand.grasp` feedback, every control period.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct GraspFeedback {
        /// `pre_shape` or `closing`.
        pub phase: String,
        pub elapsed_s: f64,
        pub forces_n: [f64; 5],
        pub touching: usize,
    }

    /// `hand.grasp` result: the grasp holds. (One that does not is a failure of the skill,
    /// kind `aborted`, with the reason: "grasp `power` does not hold: ...".)
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    [schema_version = 2]
    pub struct GraspResult {
        pub prototype: String,
        /// Fingers at or above the force threshold, with their force.
        pub touching: Vec<FingerContact>,
        pub forces_n: [f64; 5],
        pub elapsed_s: f64,
    }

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

    /// `hand.open` result: the posture reached.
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
        /// How much smaller than the cap the latent radius is (m); default: the hand
        /// server's (5 mm, what the simulated hand needs to press hard enough on the rim).
        #[serde(default)]
        pub squeeze_m: Option<f64>,
    }

    /// `hand.ukr_cycle` feedback, after each cycle.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct UkrCycleFeedback {
        pub cycle: u32,
        pub cycles: u32,
        pub latent_t_rad: f64,
        pub elapsed_s: f64,
        /// Largest fingertip forces during the cycle (N).
        pub max_forces_n: [f64; 5],
    }

    /// `hand.ukr_cycle` result.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct UkrCycleResult {
        pub cycles_done: u32,
        pub latent_radius_m: f64,
        pub elapsed_s: f64,
    }
}

crate::wire_skill!(
    /// `hand.grasp`: pre-shape, then close until the prototype's fingers touch.
    Grasp = "hand.grasp", GraspGoal, GraspFeedback, GraspResult
);
crate::wire_skill!(
    /// `hand.open`: open to a pre-shape or flat.
    Open = "hand.open", OpenGoal, OpenFeedback, OpenResult
);
crate::wire_skill!(
    /// `hand.ukr_cycle`: walk the cap-turning manifold's latent time at a radius.
    UkrCycle = "hand.ukr_cycle", UkrCycleGoal, UkrCycleFeedback, UkrCycleResult
);

pub(super) fn register(r: &mut Registry) {
    r.add_skill::<Grasp>(r#"{"prototype": "power"}"#)
        .add_skill::<Open>(r#"{"prototype": "power"}"#)
        .add_skill::<UkrCycle>(r#"{"radius_m": 0.025, "speed": 0.2, "cycles": 2}"#);
}
