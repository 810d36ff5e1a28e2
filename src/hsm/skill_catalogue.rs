//! The skill catalogue: which skills exist and the goal type each takes, so that the checker
//! can reject an `invoke` of an unknown skill or with arguments that do not fit its goal.
//!
//! Format (YAML):
//! ```yaml
//! skills:
//!   arm.reach_grasp:
//!     description: Reach a grasp pose on an object.
//!     goal:
//!       arm: { type: string, enum: [left, right] }
//!       object: string                       # short form: just the type
//!       speed: { type: number, required: false }
//! ```
//! Types: `string`, `number`, `integer`, `boolean`, `array`, `object`, `any`.

use super::diagnostic::Diagnostics;
use super::yaml_tree::{parse_yaml, YNode};
use std::collections::BTreeMap;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldType {
    String,
    Number,
    Integer,
    Boolean,
    Array,
    Object,
    Any,
}

impl FieldType {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "string" => Self::String,
            "number" => Self::Number,
            "integer" => Self::Integer,
            "boolean" => Self::Boolean,
            "array" => Self::Array,
            "object" => Self::Object,
            "any" => Self::Any,
            _ => return None,
        })
    }
    pub fn name(self) -> &'static str {
        match self {
            Self::String => "a string",
            Self::Number => "a number",
            Self::Integer => "an integer",
            Self::Boolean => "true or false",
            Self::Array => "a list",
            Self::Object => "a mapping",
            Self::Any => "any value",
        }
    }
    pub fn accepts(self, v: &serde_json::Value) -> bool {
        use serde_json::Value as J;
        match self {
            Self::String => v.is_string(),
            Self::Number => v.is_number(),
            Self::Integer => v.is_i64() || v.is_u64(),
            Self::Boolean => v.is_boolean(),
            Self::Array => matches!(v, J::Array(_)),
            Self::Object => matches!(v, J::Object(_)),
            Self::Any => true,
        }
    }
}

#[derive(Debug, Clone)]
pub struct GoalField {
    pub ty: FieldType,
    pub required: bool,
    pub allowed: Option<Vec<serde_json::Value>>,
}

#[derive(Debug, Clone, Default)]
pub struct SkillSpec {
    pub description: Option<String>,
    pub goal: BTreeMap<String, GoalField>,
}

#[derive(Debug, Clone, Default)]
pub struct SkillCatalogue {
    pub skills: BTreeMap<String, SkillSpec>,
}

impl SkillCatalogue {
    /// Parses a catalogue; problems go to `d` with positions.
    pub fn from_yaml(text: &str, d: &mut Diagnostics) -> Option<Self> {
        let root = match parse_yaml(text) {
            Ok(r) => r,
            Err(e) => {
                d.error(e.pos, format!("YAML syntax: {}", e.message));
                return None;
            }
        };
        let Some(skills) = root.get("skills").and_then(YNode::as_map) else {
            d.error(root.pos, "a skill catalogue is a mapping with `skills:`");
            return None;
        };
        let mut cat = SkillCatalogue::default();
        for (k, v) in skills {
            let name = k.as_str().unwrap_or_default().to_string();
            let mut spec = SkillSpec {
                description: v.get("description").and_then(|x| x.as_str()).map(str::to_string),
                ..Default::default()
            };
            if let Some(goal) = v.get("goal").and_then(YNode::as_map) {
                for (fk, fv) in goal {
                    let fname = fk.as_str().unwrap_or_default().to_string();
                    let (ty_node, required, allowed) = match fv.as_map() {
                        Some(_) => (
                            fv.get("type"),
                            fv.get("required")
                                .map(|r| r.to_json() != serde_json::json!(false))
                                .unwrap_or(true),
                            fv.get("enum").map(|e| e.to_json().as_array().cloned().unwrap_or_default()),
                        ),
                        None => (Some(fv), true, None),
                    };
                    let ty = match ty_node.and_then(|t| t.as_str()).and_then(FieldType::parse) {
                        Some(t) => t,
                        None => {
                            d.error(ty_node.map(|t| t.pos).unwrap_or(fv.pos), format!("goal field `{fname}` of skill `{name}` needs a type: string, number, integer, boolean, array, object or any"));
                            continue;
                        }
                    };
                    spec.goal.insert(fname, GoalField { ty, required, allowed });
                }
            }
            cat.skills.insert(name, spec);
        }
        Some(cat)
    }
}
