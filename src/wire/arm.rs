//! The robot server's skills (`ambidex node arm`): `arm.move_joints`, `arm.move_pose`,
//! `arm.reach_grasp`, `arm.handover`, `arm.retract`, `arm.stop` and `arm.recover`, for both
//! arms of the cell.
//!
//! Joints are in the URDF's order of the arm's chain (7 for a PA-10), radians; poses are of
//! the hand's grasp frame in the world frame (the table top), metres and a unit quaternion.
//! A motion that does not reach its goal fails, with a reason that starts with its kind:
//! `unreachable: ...` (joint limits, IK, a goal in collision or outside the security box),
//! `collision_predicted: ...` (the two links, and where on the path or how far ahead),
//! `deadman: ...` (the joint states stopped, or the commander vanished), `protective_stop: ...`
//! (an earlier fault latched the arm until `arm.recover`), or the skill's own `cancelled`.

use serde::{Deserialize, Serialize};

use crate::bus::registry::Registry;

/// One of the two arms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ArmSide {
    Right,
    Left,
}

/// What a tool pose constrains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum PoseKind {
    /// Position and orientation.
    #[default]
    Full,
    /// Position only.
    Position,
    /// Position and the direction of `free_axis`; the rotation about it is free.
    FreeAxis,
}

/// An axis of the tool frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ToolAxis {
    X,
    Y,
    #[default]
    Z,
}

/// How the free rotation of a `free_axis` pose is chosen (the seed's Sec. IV).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum IkStrategy {
    /// As the IK solver finds it.
    Classic,
    /// Eq. 1: the tool's x axis away from the elbow.
    #[default]
    Eq1,
    /// Rotations about the axis from Eq. 1's outwards, the first that is clear of the scene.
    Search,
}

/// How a hand-over pose is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum HandoverKind {
    /// The cell's hand-over pose (`config/cell_geometry.yaml`).
    #[default]
    Fixed,
    /// Only the hands' relative pose is fixed: the object's pose is searched around the fixed
    /// one, with both arms' redundancy.
    Flexible,
}

fn right() -> ArmSide {
    ArmSide::Right
}
fn jar() -> String {
    "jar".into()
}
fn cup() -> String {
    "cup".into()
}

crate::wire_messages! { family "arm";
    /// `arm.move_joints` goal: a joint goal and a fraction of the velocity limits.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct MoveJointsGoal {
        pub side: ArmSide,
        pub q_rad: Vec<f64>,
        /// Fraction of the velocity limits, in (0, 1]; default: the server's.
        #[serde(default)]
        pub speed_scale: Option<f64>,
    }

    /// `arm.move_pose` goal: the hand's grasp frame in the world frame.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct MovePoseGoal {
        pub side: ArmSide,
        pub position_m: [f64; 3],
        /// Unit quaternion (x, y, z, w); default: identity.
        #[serde(default)]
        pub quaternion_xyzw: Option<[f64; 4]>,
        #[serde(default)]
        pub kind: PoseKind,
        /// The free axis of a `free_axis` pose (default z).
        #[serde(default)]
        pub free_axis: ToolAxis,
        #[serde(default)]
        pub strategy: IkStrategy,
        /// Fraction of the velocity limits, in (0, 1]; default: the server's.
        #[serde(default)]
        pub speed_scale: Option<f64>,
    }

    /// `arm.upright` goal: the arm stands the object its hand holds upright (as vision sees
    /// it), turning it about its point `point_m` (default the jar body's centre, [0, 0, 0.045]);
    /// `lean_rad` from the vertical towards where the hand's fingers point (default 0).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    [schema_version = 2]
    pub struct UprightGoal {
        pub side: ArmSide,
        #[serde(default = "jar")]
        pub object: String,
        #[serde(default)]
        pub point_m: Option<[f64; 3]>,
        #[serde(default)]
        pub lean_rad: Option<f64>,
        #[serde(default)]
        pub speed_scale: Option<f64>,
    }

    /// `arm.retract` goal: the hand backs off straight out of its palm, then the arm goes to
    /// the rest posture of `config/cell_geometry.yaml`; with `back_off_m`, it backs off that
    /// far (m, at most 0.2) and stays there (lifting what the hand holds off what it sat on).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    [schema_version = 2]
    pub struct RetractGoal {
        pub side: ArmSide,
        #[serde(default)]
        pub speed_scale: Option<f64>,
        #[serde(default)]
        pub back_off_m: Option<f64>,
    }

    /// An object's pose in the world frame (the table top): metres, unit quaternion.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct WorldPose {
        pub position_m: [f64; 3],
        /// Unit quaternion (x, y, z, w); default: identity.
        #[serde(default)]
        pub quaternion_xyzw: Option<[f64; 4]>,
    }

    /// `arm.reach_grasp` goal: bring a hand to a grasp prototype's pose on an object.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct ReachGraspGoal {
        pub side: ArmSide,
        /// The object, as the vision node names it (`vision/objects/<object>`).
        pub object: String,
        /// A grasp prototype of `skills/grasps.yaml`: its hand-object transform places the hand.
        pub grasp: String,
        /// The object's pose; default: the vision node's latest sighting of it.
        #[serde(default)]
        pub pose: Option<WorldPose>,
        /// The point of the object frame (m) that the prototype's object frame goes to; default
        /// the object frame's origin.
        #[serde(default)]
        pub grasp_point_m: Option<[f64; 3]>,
        /// How the grasp turns about a symmetric object's axis (`classic`: as seen).
        #[serde(default)]
        pub strategy: IkStrategy,
        /// The straight approach along the palm's normal (m); default: the server's.
        #[serde(default)]
        pub approach_m: Option<f64>,
        #[serde(default)]
        pub speed_scale: Option<f64>,
    }

    /// `arm.handover` goal: the object one hand holds into the other hand's grasp.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct HandoverGoal {
        /// The arm that holds the object now (default right); the other receives it.
        #[serde(default = "right")]
        pub holder: ArmSide,
        /// The held object, as vision names it (default `jar`).
        #[serde(default = "jar")]
        pub object: String,
        #[serde(default)]
        pub mode: HandoverKind,
        /// The receiving hand's prototype of `skills/grasps.yaml` (default `cup`) ...
        #[serde(default = "cup")]
        pub grasp: String,
        /// ... its object frame at this point of the object's (default the jar body's centre,
        /// [0, 0, 0.045]).
        #[serde(default)]
        pub grasp_point_m: Option<[f64; 3]>,
        #[serde(default)]
        pub speed_scale: Option<f64>,
    }

    /// `arm.handover` result: where the object was handed over and both arms' motions.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct HandoverResult {
        pub mode: HandoverKind,
        /// The object's pose at the hand-over (world).
        pub object: WorldPose,
        /// Candidate hand-over poses tried before this one.
        pub tried: u32,
        pub holder: MotionResult,
        pub receiver: MotionResult,
    }

    /// Feedback of the motion skills, at about 10 Hz.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct MotionFeedback {
        /// Fraction of the path done, 0 to 1.
        pub progress: f64,
        /// Largest joint distance from the commanded posture to the goal (rad).
        pub distance_rad: f64,
        /// Time since the motion started (s).
        pub t_s: f64,
    }

    /// Result of the motion skills: the goal was reached.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct MotionResult {
        pub side: ArmSide,
        /// The joints measured at the end (rad).
        pub q_rad: Vec<f64>,
        /// Largest joint error to the goal (rad).
        pub joint_error_rad: f64,
        /// Distance of the tool from where the goal puts it (m).
        pub tool_error_m: f64,
        pub duration_s: f64,
    }

    /// `arm.stop` goal: one arm, or both without a side.
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    pub struct StopGoal {
        #[serde(default)]
        pub side: Option<ArmSide>,
    }

    /// `arm.recover` goal: the arm to take out of its protective stop.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct RecoverGoal {
        pub side: ArmSide,
    }

    /// `arm.recover` result: the arm takes motions again; the mode it was in.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct RecoverResult {
        pub side: ArmSide,
        /// `protective_stop`, or `idle` / `holding` when there was nothing to recover from.
        pub was: String,
    }

    /// `arm.stop` feedback (none is sent).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct StopFeedback {}

    /// `arm.stop` result: the arms that were moving and are now held.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct StopResult {
        pub stopped: Vec<ArmSide>,
    }
}

crate::wire_skill!(
    /// `arm.move_joints`: move an arm to a joint goal along a checked path.
    MoveJoints = "arm.move_joints", MoveJointsGoal, MotionFeedback, MotionResult
);
crate::wire_skill!(
    /// `arm.move_pose`: move an arm's hand to a pose in the world frame (IK, then a checked path).
    MovePose = "arm.move_pose", MovePoseGoal, MotionFeedback, MotionResult
);
crate::wire_skill!(
    /// `arm.reach_grasp`: a hand to a grasp on an object (seen, or given), the last centimetres
    /// along a straight line.
    ReachGrasp = "arm.reach_grasp", ReachGraspGoal, MotionFeedback, MotionResult
);
crate::wire_skill!(
    /// `arm.handover`: the held object from one hand into the other's grasp, at the fixed
    /// hand-over pose or a flexible one.
    Handover = "arm.handover", HandoverGoal, MotionFeedback, HandoverResult
);
crate::wire_skill!(
    /// `arm.retract`: move an arm to its rest posture.
    Retract = "arm.retract", RetractGoal, MotionFeedback, MotionResult
);
crate::wire_skill!(
    /// `arm.upright`: the held object stood upright, turned with the hand about a point of it.
    Upright = "arm.upright", UprightGoal, MotionFeedback, MotionResult
);
crate::wire_skill!(
    /// `arm.stop`: decelerate an arm (or both) to a hold; their motions fail `cancelled`.
    Stop = "arm.stop", StopGoal, StopFeedback, StopResult
);

crate::wire_skill!(
    /// `arm.recover`: leave a protective stop (after a predicted collision or the deadman stopped
    /// a motion) once the arm's posture is clear again.
    Recover = "arm.recover", RecoverGoal, StopFeedback, RecoverResult
);

pub(super) fn register(r: &mut Registry) {
    r.add_skill::<MoveJoints>(r#"{"side": "right", "q_rad": [0.0, 0.5, 0.0, 1.2, 0.0, 0.6, 0.0], "speed_scale": 0.5}"#)
        .add_skill::<MovePose>(r#"{"side": "right", "position_m": [0.55, -0.2, 0.35], "quaternion_xyzw": [0.0, 0.7071, 0.0, 0.7071], "kind": "full"}"#)
        .add_skill::<ReachGrasp>(r#"{"side": "right", "object": "lid", "grasp": "precision"}"#)
        .add_skill::<Handover>(r#"{"holder": "right", "object": "jar", "mode": "flexible"}"#)
        .add_skill::<Retract>(r#"{"side": "right"}"#)
        .add_skill::<Upright>(r#"{"side": "left", "object": "jar"}"#)
        .add_skill::<Stop>(r#"{"side": "right"}"#)
        .add_skill::<Recover>(r#"{"side": "right"}"#);
}
