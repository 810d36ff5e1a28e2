//! Every message type and skill that ambidex puts on the bus, by tag and by name.
//!
//! The registry lets tools decode what they did not subscribe to by type: `ambidex bus echo`
//! turns any sample into JSON, and `ambidex bus call` turns a JSON goal into the typed goal of
//! the skill named on the command line.

use std::sync::OnceLock;

use serde_json::Value;

use super::codec::{self, type_tag, Message};
use super::skill::Skill;

/// A message type known to this build.
pub struct TypeEntry {
    pub name: &'static str,
    pub tag: u32,
    pub schema_version: u16,
    to_json: fn(&[u8]) -> Result<Value, codec::CodecError>,
    from_json: fn(Value) -> Result<Vec<u8>, String>,
}

impl TypeEntry {
    fn of<T: Message>() -> Self {
        TypeEntry {
            name: T::TYPE_NAME,
            tag: type_tag(T::TYPE_NAME),
            schema_version: T::SCHEMA_VERSION,
            to_json: |bytes| {
                let msg = codec::decode::<T>(bytes)?;
                Ok(serde_json::to_value(&msg).unwrap_or(Value::Null))
            },
            from_json: |value| {
                let msg: T = serde_json::from_value(value).map_err(|e| e.to_string())?;
                Ok(codec::encode(&msg))
            },
        }
    }

    /// Encodes a JSON value as this type.
    pub fn encode_json(&self, value: Value) -> Result<Vec<u8>, String> {
        (self.from_json)(value)
    }
}

/// A skill known to this build: its name and how to move its goal, feedback and result
/// between JSON and the wire.
pub struct SkillEntry {
    pub name: &'static str,
    pub goal_type: &'static str,
    pub feedback_type: &'static str,
    pub result_type: &'static str,
    /// An example goal, shown in help and errors.
    pub goal_example: &'static str,
    goal_from_json: fn(Value) -> Result<Vec<u8>, String>,
}

impl SkillEntry {
    fn of<S: Skill>(goal_example: &'static str) -> Self {
        SkillEntry {
            name: S::NAME,
            goal_type: S::Goal::TYPE_NAME,
            feedback_type: S::Feedback::TYPE_NAME,
            result_type: S::Result::TYPE_NAME,
            goal_example,
            goal_from_json: |value| {
                let goal: S::Goal = serde_json::from_value(value).map_err(|e| e.to_string())?;
                Ok(codec::encode(&goal))
            },
        }
    }

    /// Turns a JSON goal into the encoded goal of this skill.
    pub fn encode_goal(&self, goal: Value) -> Result<Vec<u8>, String> {
        (self.goal_from_json)(goal)
    }
}

fn all_types() -> &'static [TypeEntry] {
    static TYPES: OnceLock<Vec<TypeEntry>> = OnceLock::new();
    TYPES.get_or_init(|| {
        use crate::bus::messages::*;
        use crate::speech::skill as sp;
        vec![
            TypeEntry::of::<JointState>(),
            TypeEntry::of::<BusEvent>(),
            TypeEntry::of::<EchoGoal>(),
            TypeEntry::of::<EchoFeedback>(),
            TypeEntry::of::<EchoResult>(),
            TypeEntry::of::<CountGoal>(),
            TypeEntry::of::<CountFeedback>(),
            TypeEntry::of::<CountResult>(),
            TypeEntry::of::<StreamGoal>(),
            TypeEntry::of::<StreamFeedback>(),
            TypeEntry::of::<StreamResult>(),
            TypeEntry::of::<GrayFrame>(),
            TypeEntry::of::<ObjectPoseMsg>(),
            TypeEntry::of::<crate::bus::skill::SkillRequest>(),
            TypeEntry::of::<crate::bus::skill::SkillReply>(),
            TypeEntry::of::<crate::bus::skill::CancelRequest>(),
            TypeEntry::of::<crate::bus::skill::CancelReply>(),
            TypeEntry::of::<sp::SayGoal>(),
            TypeEntry::of::<sp::SayFeedback>(),
            TypeEntry::of::<sp::SayResult>(),
            TypeEntry::of::<crate::hsm::node::TraceRecord>(),
            TypeEntry::of::<crate::sim::bus_adapter::SimStep>(),
            TypeEntry::of::<crate::sim::bus_adapter::FingertipForces>(),
            TypeEntry::of::<crate::sim::bus_adapter::GroundTruthMsg>(),
            TypeEntry::of::<crate::adaptive::node::HandGoal>(),
            TypeEntry::of::<crate::adaptive::node::PrimitiveSkillGoal>(),
            TypeEntry::of::<crate::adaptive::node::MoveObjectSkillGoal>(),
            TypeEntry::of::<crate::adaptive::node::MotionFeedback>(),
            TypeEntry::of::<crate::adaptive::node::MotionResult>(),
            TypeEntry::of::<crate::hand::skills::GraspGoal>(),
            TypeEntry::of::<crate::hand::skills::GraspSkillFeedback>(),
            TypeEntry::of::<crate::hand::skills::GraspResult>(),
            TypeEntry::of::<crate::hand::skills::OpenGoal>(),
            TypeEntry::of::<crate::hand::skills::OpenFeedback>(),
            TypeEntry::of::<crate::hand::skills::OpenResult>(),
            TypeEntry::of::<crate::hand::skills::UkrCycleGoal>(),
            TypeEntry::of::<crate::hand::skills::UkrCycleFeedback>(),
            TypeEntry::of::<crate::hand::skills::UkrCycleResult>(),
        ]
    })
}

fn all_skills() -> &'static [SkillEntry] {
    static SKILLS: OnceLock<Vec<SkillEntry>> = OnceLock::new();
    SKILLS.get_or_init(|| {
        use crate::bus::messages::{Count, Echo, Stream};
        vec![
            SkillEntry::of::<crate::speech::skill::Say>(
                r#"{"text": "Please hand me the jar.", "priority": 0, "interrupt": false}"#,
            ),
            SkillEntry::of::<Echo>(r#"{"seq": 1}"#),
            SkillEntry::of::<Count>(r#"{"to": 5, "period_ms": 100}"#),
            SkillEntry::of::<Stream>(r#"{"hz": 1000.0, "count": 1000, "joints": 7}"#),
            SkillEntry::of::<crate::hand::node::Grasp>(r#"{"prototype": "power"}"#),
            SkillEntry::of::<crate::hand::node::Open>(r#"{"prototype": "power"}"#),
            SkillEntry::of::<crate::hand::node::UkrCycle>(r#"{"radius_m": 0.025, "speed": 0.2, "cycles": 2}"#),
            SkillEntry::of::<crate::adaptive::node::Grasp>(r#"{"hand": "t42_pp"}"#),
            SkillEntry::of::<crate::adaptive::node::Release>(r#"{"hand": "t42_pp"}"#),
            SkillEntry::of::<crate::adaptive::node::Primitive>(
                r#"{"hand": "t42_pp", "synergy_set": "S1", "component": 1, "amplitude": 0.04}"#,
            ),
            SkillEntry::of::<crate::adaptive::node::MoveObject>(
                r#"{"hand": "t42_pp", "start": {"x_m": 0.0, "y_m": 0.0873, "theta_rad": 0.0}, "end": {"x_m": 0.01, "y_m": 0.086, "theta_rad": 0.0}}"#,
            ),
        ]
    })
}

/// The name of the type with this tag, if this build knows it.
pub fn type_name_of_tag(tag: u32) -> Option<&'static str> {
    all_types().iter().find(|t| t.tag == tag).map(|t| t.name)
}

/// The message type with this name.
pub fn type_named(name: &str) -> Option<&'static TypeEntry> {
    all_types().iter().find(|t| t.name == name)
}

/// All message types known to this build.
pub fn types() -> &'static [TypeEntry] {
    all_types()
}

/// All skills known to this build.
pub fn skills() -> &'static [SkillEntry] {
    all_skills()
}

/// The skill with this name.
pub fn skill(name: &str) -> Option<&'static SkillEntry> {
    all_skills().iter().find(|s| s.name == name)
}

/// Decodes any known payload into (type name, JSON).
pub fn to_json(payload: &[u8]) -> Result<(&'static str, Value), codec::CodecError> {
    let (header, _) = codec::split(payload)?;
    let entry =
        all_types().iter().find(|t| t.tag == header.tag).ok_or_else(|| codec::CodecError::WrongType {
            expected: "any known ambidex type",
            found: format!("an unknown type (tag {:#010x})", header.tag),
        })?;
    Ok((entry.name, (entry.to_json)(payload)?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn tags_are_unique() {
        let mut seen = HashSet::new();
        for t in types() {
            assert!(seen.insert(t.tag), "tag collision for {}", t.name);
        }
    }

    #[test]
    fn skill_examples_parse() {
        for s in skills() {
            let v: Value = serde_json::from_str(s.goal_example).unwrap();
            s.encode_goal(v).unwrap_or_else(|e| panic!("{}: {e}", s.name));
        }
    }

    #[test]
    fn json_of_any_known_payload() {
        let bytes = codec::encode(&crate::bus::messages::EchoGoal { seq: 4 });
        let (name, v) = to_json(&bytes).unwrap();
        assert_eq!(name, "ambidex.EchoGoal");
        assert_eq!(v["seq"], 4);
    }
}
