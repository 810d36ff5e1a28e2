//! The adaptive-hand node's skills: `adaptive.grasp`, `adaptive.release`,
//! `adaptive.primitive` and `adaptive.move_object`.
//!
//! Motor positions are normalised (0 open, 1 closed, per motor); object poses are in the hand
//! frame (metres, radians).

use serde::{Deserialize, Serialize};

use crate::bus::registry::Registry;

/// A planar object pose in the hand frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Pose2 {
    pub x_m: f64,
    pub y_m: f64,
    pub theta_rad: f64,
}

crate::wire_messages! { family "adaptive";
    /// Goal of `adaptive.grasp` and `adaptive.release`: the hand it is meant for (checked
    /// against the node's, so that a chart written for one hand does not drive another).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct HandGoal {
        #[serde(default)]
        pub hand: Option<String>,
    }

    /// Goal of `adaptive.primitive`: one principal component of a synergy set.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct PrimitiveGoal {
        #[serde(default)]
        pub hand: Option<String>,
        pub synergy_set: String,
        /// 1-based, as in the tables.
        pub component: usize,
        /// Normalised motor units along the component.
        pub amplitude: f64,
    }

    /// Goal of `adaptive.move_object`: desired start and end object poses.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct MoveObjectGoal {
        #[serde(default)]
        pub hand: Option<String>,
        pub start: Pose2,
        pub end: Pose2,
    }

    /// Feedback of the motion skills: progress and the motors just commanded (normalised).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct MotionFeedback {
        pub step: usize,
        pub steps: usize,
        pub positions: Vec<f64>,
    }

    /// Result of every adaptive skill.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct MotionResult {
        pub hand: String,
        pub steps_sent: usize,
        /// Motor positions read back at the end (normalised).
        pub final_positions: Vec<f64>,
        /// Object pose at the end, where the backend observes it (simulation).
        pub object: Option<Pose2>,
    }
}

crate::wire_skill!(
    /// `adaptive.grasp`: close on the object at the grasp start (equal motor loads).
    Grasp = "adaptive.grasp", HandGoal, MotionFeedback, MotionResult
);
crate::wire_skill!(
    /// `adaptive.release`: open the hand.
    Release = "adaptive.release", HandGoal, MotionFeedback, MotionResult
);
crate::wire_skill!(
    /// `adaptive.primitive`: one component of a synergy set with an amplitude.
    Primitive = "adaptive.primitive", PrimitiveGoal, MotionFeedback, MotionResult
);
crate::wire_skill!(
    /// `adaptive.move_object`: start and end pose -> classifier -> task model -> motors.
    MoveObject = "adaptive.move_object", MoveObjectGoal, MotionFeedback, MotionResult
);

pub(super) fn register(r: &mut Registry) {
    r.add_skill::<Grasp>(r#"{"hand": "t42_pp"}"#)
        .add_skill::<Release>(r#"{"hand": "t42_pp"}"#)
        .add_skill::<Primitive>(
            r#"{"hand": "t42_pp", "synergy_set": "S1", "component": 1, "amplitude": 0.04}"#,
        )
        .add_skill::<MoveObject>(
            r#"{"hand": "t42_pp", "start": {"x_m": 0.0, "y_m": 0.0873, "theta_rad": 0.0}, "end": {"x_m": 0.01, "y_m": 0.086, "theta_rad": 0.0}}"#,
        );
}
