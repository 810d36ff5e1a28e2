//! A registry of message types and skills by tag and by name: a value its callers fill.
//!
//! The bus knows only its own protocol types; the layer above lists every wire type and skill
//! (`crate::wire::registry`). Tools decode with it what they did not subscribe to by type:
//! `ambidex bus echo` turns any sample into JSON, and `ambidex bus call` turns a JSON goal into
//! the typed goal of the skill named on the command line. [`install`] makes one registry the
//! process's, so that [`super::codec::decode`] can name the type a wrong payload holds.

use std::sync::OnceLock;

use serde_json::Value;

use super::codec::{self, type_tag, Message};
use super::skill::Skill;

/// A message type known to a registry.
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

    /// Decodes a payload of this type into JSON.
    pub fn decode_json(&self, payload: &[u8]) -> Result<Value, codec::CodecError> {
        (self.to_json)(payload)
    }
}

/// A skill known to a registry: its name, how to move its goal between JSON and the wire, and
/// the JSON schemas of its goal, feedback and result (as their JSON appears on the bus tools
/// and in a chart's `event.data`).
pub struct SkillEntry {
    pub name: &'static str,
    pub goal_type: &'static str,
    pub feedback_type: &'static str,
    pub result_type: &'static str,
    /// An example goal, shown in help and errors.
    pub goal_example: &'static str,
    goal_from_json: fn(Value) -> Result<Vec<u8>, String>,
    schemas: fn() -> SkillSchemas,
}

/// JSON schemas (draft 2020-12, as `schemars` writes them) of a skill and its three types.
#[derive(Debug, Clone)]
pub struct SkillSchemas {
    /// The skill's own schema: its doc comment is the `description`.
    pub skill: Value,
    pub goal: Value,
    pub feedback: Value,
    pub result: Value,
}

fn schema_of<T: schemars::JsonSchema>() -> Value {
    schemars::schema_for!(T).to_value()
}

impl SkillEntry {
    /// Turns a JSON goal into the encoded goal of this skill.
    pub fn encode_goal(&self, goal: Value) -> Result<Vec<u8>, String> {
        (self.goal_from_json)(goal)
    }

    /// The JSON schemas of the skill's goal, feedback and result.
    pub fn schemas(&self) -> SkillSchemas {
        (self.schemas)()
    }

    /// The skill's description (the first paragraph of its doc comment), if it has one.
    pub fn description(&self) -> Option<String> {
        let s = self.schemas().skill;
        s.get("description")
            .and_then(Value::as_str)
            .map(|d| d.split("\n\n").next().unwrap_or(d).replace('\n', " "))
    }
}

/// Message types and skills by name.
#[derive(Default)]
pub struct Registry {
    types: Vec<TypeEntry>,
    skills: Vec<SkillEntry>,
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// A registry with the bus's own protocol types (skill requests, replies, cancels, events,
    /// the world's clock).
    pub fn with_bus_types() -> Self {
        use super::skill::{CancelReply, CancelRequest, SkillReply, SkillRequest};
        let mut r = Self::new();
        r.add_type::<SkillRequest>();
        r.add_type::<SkillReply>();
        r.add_type::<CancelRequest>();
        r.add_type::<CancelReply>();
        r.add_type::<super::event::BusEvent>();
        r.add_type::<super::clock::ClockTime>();
        r.add_type::<super::clock::ClockWait>();
        r
    }

    /// Adds a message type (once; a second add of the same type is ignored).
    pub fn add_type<T: Message>(&mut self) -> &mut Self {
        if !self.types.iter().any(|t| t.name == T::TYPE_NAME) {
            self.types.push(TypeEntry::of::<T>());
        }
        self
    }

    /// Adds a skill and its three types, with an example goal (JSON) for help and errors.
    pub fn add_skill<S>(&mut self, goal_example: &'static str) -> &mut Self
    where
        S: Skill + schemars::JsonSchema,
        S::Goal: schemars::JsonSchema,
        S::Feedback: schemars::JsonSchema,
        S::Result: schemars::JsonSchema,
    {
        self.add_type::<S::Goal>().add_type::<S::Feedback>().add_type::<S::Result>();
        if !self.skills.iter().any(|s| s.name == S::NAME) {
            self.skills.push(SkillEntry {
                name: S::NAME,
                goal_type: S::Goal::TYPE_NAME,
                feedback_type: S::Feedback::TYPE_NAME,
                result_type: S::Result::TYPE_NAME,
                goal_example,
                goal_from_json: |value| {
                    let goal: S::Goal = serde_json::from_value(value).map_err(|e| e.to_string())?;
                    Ok(codec::encode(&goal))
                },
                schemas: || SkillSchemas {
                    skill: schema_of::<S>(),
                    goal: schema_of::<S::Goal>(),
                    feedback: schema_of::<S::Feedback>(),
                    result: schema_of::<S::Result>(),
                },
            });
        }
        self
    }

    /// The name of the type with this tag.
    pub fn type_name_of_tag(&self, tag: u32) -> Option<&'static str> {
        self.types.iter().find(|t| t.tag == tag).map(|t| t.name)
    }

    /// The message type with this name.
    pub fn type_named(&self, name: &str) -> Option<&TypeEntry> {
        self.types.iter().find(|t| t.name == name)
    }

    /// All message types.
    pub fn types(&self) -> &[TypeEntry] {
        &self.types
    }

    /// All skills.
    pub fn skills(&self) -> &[SkillEntry] {
        &self.skills
    }

    /// The skill with this name.
    pub fn skill(&self, name: &str) -> Option<&SkillEntry> {
        self.skills.iter().find(|s| s.name == name)
    }

    /// Decodes any known payload into (type name, JSON).
    pub fn to_json(&self, payload: &[u8]) -> Result<(&'static str, Value), codec::CodecError> {
        let (header, _) = codec::split(payload)?;
        let entry =
            self.types.iter().find(|t| t.tag == header.tag).ok_or_else(|| codec::CodecError::WrongType {
                expected: "any known ambidex type",
                found: format!("an unknown type (tag {:#010x})", header.tag),
            })?;
        Ok((entry.name, entry.decode_json(payload)?))
    }
}

static INSTALLED: OnceLock<&'static Registry> = OnceLock::new();

/// Makes `registry` the process's registry (the first call wins): decoding errors then name
/// the type a payload holds.
pub fn install(registry: &'static Registry) {
    if INSTALLED.set(registry).is_ok() {
        codec::set_type_namer(|tag| installed()?.type_name_of_tag(tag));
    }
}

/// The process's registry, if one was installed.
pub fn installed() -> Option<&'static Registry> {
    INSTALLED.get().copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bus_types_decode_to_json() {
        let r = Registry::with_bus_types();
        let bytes = codec::encode(&super::super::skill::CancelRequest { goal_id: 7 });
        let (name, v) = r.to_json(&bytes).unwrap();
        assert_eq!(name, "ambidex.CancelRequest");
        assert_eq!(v["goal_id"], 7);
        assert!(r.skill("bus.echo").is_none(), "the bus itself serves no skill");
    }
}
