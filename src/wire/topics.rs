//! Every topic of ambidex, typed: the one place that spells their keys.
//!
//! A [`Topic`] is `ambidex/<cell>/<node>/<topic>` with the message type it carries; the cell
//! comes from the session that uses it. Framework keys (liveliness, skills, cancel) are the
//! bus's own (`crate::bus::keys`).
//!
//! | topic | message | published by |
//! | --- | --- | --- |
//! | `sim/joints/<group>` | [`JointState`] | the simulated world, every step |
//! | `sim/cmd/<group>` | [`JointState`] (targets) | arm and hand servers, to the world |
//! | `sim/fingertips` | [`FingertipForces`] | the simulated world |
//! | `sim/ground_truth` | [`GroundTruth`] | the simulated world (tests only) |
//! | `sim/camera` | [`GrayFrame`] | the simulated camera |
//! | `sim/step` | [`Step`] | whoever paces a lockstep world |
//! | `hand/<side>/joints` | [`JointState`] | the Shadow hand server |
//! | `vision/objects/<object>` | [`ObjectPose`] | the vision node |
//! | `hsm/trace` | [`TraceRecord`] | the statechart node, every macrostep |
//! | `<node>/inbox` | [`BusEvent`] | the statechart's `send` to a node |
//! | `events/<source>/<name>` | [`BusEvent`] | any node's events for the statechart |
//! | `events/sim/command.rejected` | [`BusEvent`] | the simulated world, a target its guard refused |
//! | `<node>/stream` | [`JointState`] | the diagnostic node's `bus.stream` |

use crate::bus::{BusEvent, Topic};

use super::common::{GrayFrame, JointState};
use super::hsm::TraceRecord;
use super::sim::{FingertipForces, GroundTruth, Step};
use super::vision::ObjectPose;

/// The node name the simulated world publishes under.
pub const SIM_NODE: &str = "sim";

/// Measured joint states of a joint group of the world (`right_arm`, `left_hand`, ...).
pub fn sim_joints(group: &str) -> Topic<JointState> {
    Topic::new(SIM_NODE, format!("joints/{group}"))
}

/// Joint targets for a joint group of the world.
pub fn sim_cmd(group: &str) -> Topic<JointState> {
    Topic::new(SIM_NODE, format!("cmd/{group}"))
}

/// Joint targets for any group (the world's subscription).
pub fn sim_cmd_any() -> Topic<JointState> {
    Topic::new(SIM_NODE, "cmd/*")
}

/// Fingertip touch readings of both hands.
pub fn sim_fingertips() -> Topic<FingertipForces> {
    Topic::new(SIM_NODE, "fingertips")
}

/// The world's ground truth, for tests.
pub fn sim_ground_truth() -> Topic<GroundTruth> {
    Topic::new(SIM_NODE, "ground_truth")
}

/// Frames of the simulated camera.
pub fn sim_camera() -> Topic<GrayFrame> {
    Topic::new(SIM_NODE, "camera")
}

/// Step requests of a lockstep world.
pub fn sim_step() -> Topic<Step> {
    Topic::new(SIM_NODE, "step")
}

/// The node name of the Shadow hand server of `side` (`right`, `left`).
pub fn hand_node(side: &str) -> String {
    format!("hand/{side}")
}

/// The measured posture of the Shadow hand of `side`.
pub fn hand_joints(side: &str) -> Topic<JointState> {
    Topic::new(hand_node(side), "joints")
}

/// The filtered pose of a tracked object, camera frame.
pub fn vision_object(object: &str) -> Topic<ObjectPose> {
    Topic::new("vision", format!("objects/{object}"))
}

/// Every macrostep of the statechart.
pub fn hsm_trace() -> Topic<TraceRecord> {
    Topic::new("hsm", "trace")
}

/// Events addressed to one node (the statechart's `send` with a target).
pub fn inbox(node: &str) -> Topic<BusEvent> {
    Topic::new(node, "inbox")
}

/// Every event for the statechart, from any source (`events/<source>/<name>`).
pub fn events_any() -> Topic<BusEvent> {
    Topic::new("events", "**")
}

/// The simulated world's refusals of joint targets (its event `command.rejected`, data
/// `{"error": ...}`): the world's safety guard held a group where it was.
pub fn sim_rejections() -> Topic<BusEvent> {
    Topic::new("events", format!("{SIM_NODE}/command.rejected"))
}

/// The joint states of `bus.stream` served by `node`.
pub fn diag_stream(node: &str) -> Topic<JointState> {
    Topic::new(node, "stream")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bus::keys;

    #[test]
    fn keys_are_the_documented_ones() {
        assert_eq!(sim_joints("right_arm").key("lab"), "ambidex/lab/sim/joints/right_arm");
        assert_eq!(sim_cmd("left_hand").key("lab"), "ambidex/lab/sim/cmd/left_hand");
        assert_eq!(hand_joints("left").key("c2"), "ambidex/c2/hand/left/joints");
        assert_eq!(vision_object("jar").key("lab"), "ambidex/lab/vision/objects/jar");
        assert_eq!(inbox("vision").key("lab"), "ambidex/lab/vision/inbox");
        // A node's events land under `events/**`.
        let event = keys::event("lab", "vision", "jar.lost");
        assert!(event.starts_with(events_any().key("lab").trim_end_matches("**")), "{event}");
        assert_eq!(sim_rejections().key("lab"), keys::event("lab", SIM_NODE, "command.rejected"));
    }
}
