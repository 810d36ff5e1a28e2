//! The skill catalogue: which skills exist, the goal each takes and the feedback and result it
//! gives back, so that the checker can reject an `invoke` of an unknown skill, arguments that do
//! not fit its goal, and guards or assignments that read a field its result does not have.
//!
//! The skills a build serves enter from their wire types ([`SkillCatalogue::add_schemas`] takes
//! the JSON schemas the registry derives from them), so their types are written once, in Rust.
//! A YAML file adds skills served elsewhere (a node in another language, a skill still planned):
//! ```yaml
//! skills:
//!   arm.reach_grasp:
//!     description: Reach a grasp pose on an object.
//!     goal:
//!       arm: { type: string, enum: [left, right] }
//!       object: string                       # short form: just the type
//!       speed: { type: number, required: false }
//!     result:                                # what `done.invoke.ID` carries as event.data
//!       tool_error_m: number
//!       joints_rad: { type: array, items: number }
//!       pose: { type: object, fields: { x_m: number, y_m: number }, nullable: true }
//!     feedback:                              # what `feedback.invoke.ID` carries
//!       progress: number
//! ```
//! Types: `string`, `number`, `integer`, `boolean`, `array`, `object`, `any`. A skill without
//! `result:` (or `feedback:`) has no known type there, and reads of its `event.data` are not
//! checked.

use super::diagnostic::{Diagnostics, Pos};
use super::yaml_tree::{parse_yaml, YNode};
use serde_json::{Map, Value};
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
    /// The catalogue's keyword for the type.
    pub fn keyword(self) -> &'static str {
        match self {
            Self::String => "string",
            Self::Number => "number",
            Self::Integer => "integer",
            Self::Boolean => "boolean",
            Self::Array => "array",
            Self::Object => "object",
            Self::Any => "any",
        }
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
    pub fn accepts(self, v: &Value) -> bool {
        match self {
            Self::String => v.is_string(),
            Self::Number => v.is_number(),
            Self::Integer => v.is_i64() || v.is_u64(),
            Self::Boolean => v.is_boolean(),
            Self::Array => v.is_array(),
            Self::Object => v.is_object(),
            Self::Any => true,
        }
    }
    /// Whether a value of type `found` fits where `self` is expected (an integer is a number).
    pub fn admits(self, found: FieldType) -> bool {
        self == Self::Any
            || found == Self::Any
            || self == found
            || self == Self::Number && found == Self::Integer
    }
}

/// One field of a goal, feedback or result, or the element of a list.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    pub ty: FieldType,
    /// A goal field that must be given; a result field that is always there.
    pub required: bool,
    /// `null` is a valid value too (an `Option` in Rust).
    pub nullable: bool,
    pub allowed: Option<Vec<Value>>,
    /// The fields of a mapping; `None`: any keys.
    pub fields: Option<Fields>,
    /// The element of a list; `None`: any elements.
    pub items: Option<Box<Field>>,
    pub description: Option<String>,
}

impl Field {
    pub fn of(ty: FieldType) -> Self {
        Field {
            ty,
            required: true,
            nullable: false,
            allowed: None,
            fields: None,
            items: None,
            description: None,
        }
    }
}

/// Fields by name.
pub type Fields = BTreeMap<String, Field>;

/// Where a skill's entry came from.
#[derive(Debug, Clone, PartialEq)]
pub enum Origin {
    /// Served by this build: its types are wire types.
    Build { goal_type: String, feedback_type: String, result_type: String },
    /// Declared in a catalogue file.
    File { file: String, pos: Pos },
}

#[derive(Debug, Clone, PartialEq)]
pub struct SkillSpec {
    pub description: Option<String>,
    pub goal: Fields,
    /// What `feedback.invoke.ID` carries; `None`: not known.
    pub feedback: Option<Fields>,
    /// What `done.invoke.ID` carries; `None`: not known.
    pub result: Option<Fields>,
    pub origin: Origin,
}

#[derive(Debug, Clone, Default)]
pub struct SkillCatalogue {
    pub skills: BTreeMap<String, SkillSpec>,
    /// The catalogue lists every skill a run can invoke: an unknown skill is then an error
    /// (else a warning).
    pub complete: bool,
}

/// The kinds of failure in `error.invoke.ID`'s `kind` (the bus's, the runner's and the
/// interpreter's own).
pub const ERROR_KINDS: &[&str] = &[
    "aborted",
    "rejected",
    "bad_goal",
    "cancelled",
    "timeout",
    "no_server",
    "server_vanished",
    "unknown_skill",
    "codec",
    "bus",
];

/// What `error.invoke.ID` carries as `event.data`: the reason and its kind.
pub fn error_fields() -> Fields {
    let mut f = Fields::new();
    let mut error = Field::of(FieldType::String);
    error.description = Some("why the skill failed, with what".into());
    f.insert("error".into(), error);
    let mut kind = Field::of(FieldType::String);
    kind.allowed = Some(ERROR_KINDS.iter().map(|k| Value::String(k.to_string())).collect());
    f.insert("kind".into(), kind);
    f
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
            if v.as_map().is_none() {
                d.error(
                    v.pos,
                    format!("skill `{name}` needs a mapping with `goal:` (and `result:`, `feedback:`)"),
                );
                continue;
            }
            if let Some(m) = v.as_map() {
                for (key, _) in m {
                    let key = key.as_str().unwrap_or_default();
                    if !matches!(key, "description" | "goal" | "result" | "feedback") {
                        d.error(key_pos(v, key), format!("skill `{name}` has an unknown key `{key}`; expected description, goal, result or feedback"));
                    }
                }
            }
            let section = |what: &str, d: &mut Diagnostics| -> Option<Fields> {
                let node = v.get(what)?;
                match node.as_map() {
                    Some(_) => Some(parse_fields(node, &format!("{what} of skill `{name}`"), d)),
                    None if node.to_json().is_null() => Some(Fields::new()),
                    None => {
                        d.error(
                            node.pos,
                            format!("the {what} of skill `{name}` is a mapping of field names to types"),
                        );
                        None
                    }
                }
            };
            let spec = SkillSpec {
                description: v.get("description").and_then(|x| x.as_str()).map(str::to_string),
                goal: section("goal", d).unwrap_or_default(),
                feedback: section("feedback", d),
                result: section("result", d),
                origin: Origin::File { file: d.file.clone(), pos: k.pos },
            };
            cat.skills.insert(name, spec);
        }
        Some(cat)
    }

    /// Adds a skill from the JSON schemas of its wire types (as `schemars` writes them).
    pub fn add_schemas(&mut self, name: &str, skill: BuildSkill<'_>) {
        let description = skill
            .description
            .map(|d| {
                d.trim_start_matches(&format!("`{name}`:"))
                    .trim_start_matches(&format!("`{name}`"))
                    .trim()
                    .to_string()
            })
            .filter(|d| !d.is_empty());
        let spec = SkillSpec {
            description,
            goal: fields_of_schema(skill.goal),
            feedback: Some(fields_of_schema(skill.feedback)),
            result: Some(fields_of_schema(skill.result)),
            origin: Origin::Build {
                goal_type: skill.goal_type.into(),
                feedback_type: skill.feedback_type.into(),
                result_type: skill.result_type.into(),
            },
        };
        self.skills.insert(name.to_string(), spec);
    }

    /// Adds the skills of a file catalogue. One this catalogue already has from the build is
    /// refused (its types are the wire types; a file cannot say otherwise).
    pub fn merge(&mut self, other: SkillCatalogue, d: &mut Diagnostics) {
        for (name, spec) in other.skills {
            if let (
                Some(SkillSpec { origin: Origin::Build { goal_type, feedback_type, result_type }, .. }),
                Origin::File { pos, .. },
            ) = (self.skills.get(&name), &spec.origin)
            {
                d.error(*pos, format!("skill `{name}` is served by this build, whose wire types give its goal, feedback and result ({goal_type}, {feedback_type}, {result_type}); remove it from the catalogue"));
                continue;
            }
            self.skills.insert(name, spec);
        }
    }

    /// The catalogue as YAML, in the format [`SkillCatalogue::from_yaml`] reads.
    pub fn to_yaml(&self) -> String {
        let mut out = String::from("skills:\n");
        for (name, spec) in &self.skills {
            out.push_str(&format!("  {name}:\n"));
            if let Origin::Build { goal_type, feedback_type, result_type } = &spec.origin {
                out.push_str(&format!(
                    "    # served by this build: {goal_type}, {feedback_type}, {result_type}\n"
                ));
            }
            if let Some(d) = &spec.description {
                out.push_str(&format!("    description: {}\n", yaml_string(d)));
            }
            let mut section = |what: &str, fields: &Fields| {
                if fields.is_empty() {
                    out.push_str(&format!("    {what}: {{}}\n"));
                    return;
                }
                out.push_str(&format!("    {what}:\n"));
                for (f, field) in fields {
                    if let Some(d) = &field.description {
                        out.push_str(&format!("      # {}\n", d.replace('\n', " ")));
                    }
                    out.push_str(&format!("      {f}: {}\n", field_yaml(field)));
                }
            };
            section("goal", &spec.goal);
            if let Some(r) = &spec.result {
                section("result", r);
            }
            if let Some(f) = &spec.feedback {
                section("feedback", f);
            }
        }
        out
    }
}

/// A skill of this build, as the registry describes it.
pub struct BuildSkill<'a> {
    pub description: Option<String>,
    pub goal_type: &'a str,
    pub feedback_type: &'a str,
    pub result_type: &'a str,
    pub goal: &'a Value,
    pub feedback: &'a Value,
    pub result: &'a Value,
}

fn key_pos(map: &YNode, key: &str) -> Pos {
    map.as_map()
        .and_then(|m| m.iter().find(|(k, _)| k.as_str() == Some(key)).map(|(k, _)| k.pos))
        .unwrap_or(map.pos)
}

fn parse_fields(node: &YNode, what: &str, d: &mut Diagnostics) -> Fields {
    let mut out = Fields::new();
    for (fk, fv) in node.as_map().into_iter().flatten() {
        let fname = fk.as_str().unwrap_or_default().to_string();
        if let Some(f) = parse_field(fv, &format!("field `{fname}` of the {what}"), d) {
            out.insert(fname, f);
        }
    }
    out
}

fn parse_field(fv: &YNode, what: &str, d: &mut Diagnostics) -> Option<Field> {
    let type_error = |d: &mut Diagnostics, pos: Pos| {
        d.error(pos, format!("{what} needs a type: string, number, integer, boolean, array, object or any"))
    };
    if fv.as_map().is_none() {
        let Some(ty) = fv.as_str().and_then(FieldType::parse) else {
            type_error(d, fv.pos);
            return None;
        };
        return Some(Field::of(ty));
    }
    for (key, _) in fv.as_map().into_iter().flatten() {
        let key = key.as_str().unwrap_or_default();
        if !matches!(key, "type" | "required" | "nullable" | "enum" | "fields" | "items" | "description") {
            d.error(key_pos(fv, key), format!("{what} has an unknown key `{key}`; expected type, required, nullable, enum, fields, items or description"));
        }
    }
    let Some(ty) = fv.get("type").and_then(|t| t.as_str()).and_then(FieldType::parse) else {
        type_error(d, fv.get("type").map(|t| t.pos).unwrap_or(fv.pos));
        return None;
    };
    let flag = |key: &str, default: bool| {
        fv.get(key).map(|r| r.to_json().as_bool().unwrap_or(default)).unwrap_or(default)
    };
    let mut field = Field::of(ty);
    field.required = flag("required", true);
    field.nullable = flag("nullable", false);
    field.allowed = fv.get("enum").map(|e| e.to_json().as_array().cloned().unwrap_or_default());
    field.description = fv.get("description").and_then(|x| x.as_str()).map(str::to_string);
    if let Some(fields) = fv.get("fields") {
        if ty != FieldType::Object {
            d.error(fields.pos, format!("{what}: only an `object` has `fields`"));
        }
        field.fields = Some(parse_fields(fields, what, d));
    }
    if let Some(items) = fv.get("items") {
        if ty != FieldType::Array {
            d.error(items.pos, format!("{what}: only an `array` has `items`"));
        }
        field.items = parse_field(items, &format!("the items of {what}"), d).map(Box::new);
    }
    Some(field)
}

fn yaml_string(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_default()
}

/// A field in the catalogue's flow style (`number`, `{ type: array, items: number }`).
fn field_yaml(f: &Field) -> String {
    let plain = f.required && !f.nullable && f.allowed.is_none() && f.fields.is_none() && f.items.is_none();
    if plain {
        return f.ty.keyword().to_string();
    }
    let mut parts = vec![format!("type: {}", f.ty.keyword())];
    if !f.required {
        parts.push("required: false".into());
    }
    if f.nullable {
        parts.push("nullable: true".into());
    }
    if let Some(a) = &f.allowed {
        let vals: Vec<String> = a.iter().map(|v| v.to_string()).collect();
        parts.push(format!("enum: [{}]", vals.join(", ")));
    }
    if let Some(fields) = &f.fields {
        let inner: Vec<String> = fields.iter().map(|(k, v)| format!("{k}: {}", field_yaml(v))).collect();
        parts.push(format!("fields: {{ {} }}", inner.join(", ")));
    }
    if let Some(items) = &f.items {
        parts.push(format!("items: {}", field_yaml(items)));
    }
    format!("{{ {} }}", parts.join(", "))
}

/// The fields of an object schema (empty for anything else).
fn fields_of_schema(schema: &Value) -> Fields {
    let defs = schema.get("$defs").and_then(Value::as_object).cloned().unwrap_or_default();
    field_of_schema(schema, &defs, 0).fields.unwrap_or_default()
}

fn field_of_schema(schema: &Value, defs: &Map<String, Value>, depth: usize) -> Field {
    let any = Field::of(FieldType::Any);
    if depth > 16 {
        return any;
    }
    let Some(obj) = schema.as_object() else {
        return any;
    };
    let description = obj.get("description").and_then(Value::as_str).map(str::to_string);
    let with_description = |mut f: Field| {
        if description.is_some() {
            f.description = description.clone();
        }
        f
    };
    if let Some(r) = obj.get("$ref").and_then(Value::as_str) {
        let name = r.rsplit('/').next().unwrap_or_default();
        return match defs.get(name) {
            Some(s) => with_description(field_of_schema(s, defs, depth + 1)),
            None => any,
        };
    }
    for key in ["anyOf", "oneOf"] {
        if let Some(alts) = obj.get(key).and_then(Value::as_array) {
            let is_null = |s: &Value| s.get("type").and_then(Value::as_str) == Some("null");
            let others: Vec<&Value> = alts.iter().filter(|s| !is_null(s)).collect();
            let mut f = match others.as_slice() {
                [one] => field_of_schema(one, defs, depth + 1),
                _ => Field::of(FieldType::Any),
            };
            f.nullable |= others.len() < alts.len();
            return with_description(f);
        }
    }
    let (ty_name, nullable) = match obj.get("type") {
        Some(Value::String(t)) => (Some(t.as_str()), false),
        Some(Value::Array(ts)) => {
            let names: Vec<&str> = ts.iter().filter_map(Value::as_str).filter(|t| *t != "null").collect();
            (if names.len() == 1 { Some(names[0]) } else { None }, names.len() < ts.len())
        }
        _ => (None, false),
    };
    let allowed = obj
        .get("enum")
        .and_then(Value::as_array)
        .map(|a| a.iter().filter(|v| !v.is_null()).cloned().collect::<Vec<_>>())
        .or_else(|| obj.get("const").map(|c| vec![c.clone()]));
    let ty = match ty_name {
        Some("string") => FieldType::String,
        Some("number") => FieldType::Number,
        Some("integer") => FieldType::Integer,
        Some("boolean") => FieldType::Boolean,
        Some("array") => FieldType::Array,
        Some("object") => FieldType::Object,
        _ => match allowed.as_deref() {
            Some([Value::String(_), ..]) => FieldType::String,
            _ => FieldType::Any,
        },
    };
    let mut f = Field::of(ty);
    f.nullable = nullable;
    f.allowed = allowed.filter(|a| !a.is_empty());
    f.description = description;
    if ty == FieldType::Object {
        if let Some(props) = obj.get("properties").and_then(Value::as_object) {
            let required: Vec<&str> = obj
                .get("required")
                .and_then(Value::as_array)
                .into_iter()
                .flatten()
                .filter_map(Value::as_str)
                .collect();
            let mut fields = Fields::new();
            for (k, s) in props {
                let mut field = field_of_schema(s, defs, depth + 1);
                field.required = required.contains(&k.as_str());
                fields.insert(k.clone(), field);
            }
            f.fields = Some(fields);
        } else if obj.get("additionalProperties") == Some(&Value::Bool(false)) {
            f.fields = Some(Fields::new());
        }
    }
    if ty == FieldType::Array {
        if let Some(items) = obj.get("items").filter(|i| i.is_object()) {
            f.items = Some(Box::new(field_of_schema(items, defs, depth + 1)));
        }
    }
    f
}

/// Where a path of field names leads in `fields`: `Ok(None)` when it leaves what is known (an
/// open mapping, `any`), `Err` with the reason when a name is not there.
pub fn lookup<'f>(fields: &'f Fields, path: &[&str]) -> Result<Option<&'f Field>, String> {
    let Some((first, rest)) = path.split_first() else {
        return Ok(None);
    };
    let Some(f) = fields.get(*first) else {
        let names: Vec<&str> = fields.keys().map(String::as_str).collect();
        return Err(format!(
            "has no field `{first}`{}",
            if names.is_empty() { String::new() } else { format!(" (it has {})", names.join(", ")) }
        ));
    };
    if rest.is_empty() {
        return Ok(Some(f));
    }
    match (&f.fields, f.ty) {
        (Some(inner), FieldType::Object) => lookup(inner, rest).map_err(|e| format!("`{first}` {e}")),
        (None, FieldType::Object | FieldType::Any) => Ok(None),
        _ => Err(format!("`{first}` is {}, which has no field `{}`", f.ty.name(), rest[0])),
    }
}

/// What is wrong with `value` as a value of `fields` (empty: it fits). `at` names the value in
/// the messages.
pub fn mismatches(fields: &Fields, value: &Value, at: &str) -> Vec<String> {
    let mut out = Vec::new();
    let Some(obj) = value.as_object() else {
        out.push(format!("{at} must be a mapping, found {value}"));
        return out;
    };
    for (k, v) in obj {
        match fields.get(k) {
            None => {
                let names: Vec<&str> = fields.keys().map(String::as_str).collect();
                out.push(format!("{at} has no field `{k}` (it has {})", names.join(", ")));
            }
            Some(f) => field_mismatches(f, v, &format!("{at}.{k}"), &mut out),
        }
    }
    for (k, f) in fields {
        if f.required && !f.nullable && !obj.contains_key(k) {
            out.push(format!("{at} lacks the field `{k}` ({})", f.ty.name()));
        }
    }
    out
}

fn field_mismatches(f: &Field, v: &Value, at: &str, out: &mut Vec<String>) {
    if v.is_null() && f.nullable {
        return;
    }
    if !f.ty.accepts(v) {
        out.push(format!("{at} must be {}, found {v}", f.ty.name()));
        return;
    }
    if let Some(allowed) = &f.allowed {
        if !allowed.contains(v) {
            let names: Vec<String> = allowed.iter().map(|a| a.to_string()).collect();
            out.push(format!("{at} must be one of {}, found {v}", names.join(", ")));
        }
    }
    if let (Some(inner), Value::Object(_)) = (&f.fields, v) {
        out.extend(mismatches(inner, v, at));
    }
    if let (Some(items), Value::Array(a)) = (&f.items, v) {
        for (i, x) in a.iter().enumerate() {
            field_mismatches(items, x, &format!("{at}[{i}]"), out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn schema() -> Value {
        json!({
            "type": "object",
            "properties": {
                "prototype": {"type": "string"},
                "touching": {"type": "array", "items": {"$ref": "#/$defs/Contact"}},
                "forces_n": {"type": "array", "items": {"type": "number"}, "minItems": 5, "maxItems": 5},
                "object": {"anyOf": [{"$ref": "#/$defs/Pose"}, {"type": "null"}]},
                "count": {"type": "integer", "format": "uint32", "minimum": 0},
                "voice": {"type": ["string", "null"]}
            },
            "required": ["prototype", "touching", "forces_n", "count"],
            "$defs": {
                "Contact": {"type": "object", "properties": {"finger": {"type": "string", "enum": ["thumb", "index"]}, "force_n": {"type": "number"}}, "required": ["finger", "force_n"]},
                "Pose": {"type": "object", "properties": {"x_m": {"type": "number"}}, "required": ["x_m"]}
            }
        })
    }

    #[test]
    fn schemas_become_fields() {
        let f = fields_of_schema(&schema());
        assert_eq!(f["prototype"].ty, FieldType::String);
        assert_eq!(f["count"].ty, FieldType::Integer);
        assert!(f["voice"].nullable && !f["voice"].required);
        let contact = f["touching"].items.as_ref().unwrap();
        assert_eq!(contact.fields.as_ref().unwrap()["finger"].allowed.as_ref().unwrap().len(), 2);
        assert!(f["object"].nullable);
        assert_eq!(lookup(&f, &["object", "x_m"]).unwrap().unwrap().ty, FieldType::Number);
        let e = lookup(&f, &["touchng"]).unwrap_err();
        assert!(e.contains("no field `touchng`") && e.contains("touching"), "{e}");
        let e = lookup(&f, &["count", "x"]).unwrap_err();
        assert!(e.contains("`count` is an integer"), "{e}");
    }

    #[test]
    fn values_are_checked_against_fields() {
        let f = fields_of_schema(&schema());
        let ok = json!({"prototype": "power", "touching": [{"finger": "thumb", "force_n": 1.0}], "forces_n": [0, 0, 0, 0, 0], "count": 2, "object": null});
        assert!(mismatches(&f, &ok, "result").is_empty(), "{:?}", mismatches(&f, &ok, "result"));
        let bad = json!({"prototype": 3, "touching": [{"finger": "toe", "force_n": 1.0}], "forces_n": [], "extra": 1});
        let m = mismatches(&f, &bad, "result").join("\n");
        for want in [
            "result.prototype must be a string",
            "result.touching[0].finger must be one of",
            "no field `extra`",
            "lacks the field `count`",
        ] {
            assert!(m.contains(want), "{want} not in {m}");
        }
    }

    #[test]
    fn the_yaml_written_reads_back_the_same() {
        let mut cat = SkillCatalogue::default();
        let s = schema();
        cat.add_schemas(
            "hand.grasp",
            BuildSkill {
                description: Some("`hand.grasp`: close a hand.".into()),
                goal_type: "hand.GraspGoal",
                feedback_type: "hand.GraspFeedback",
                result_type: "hand.GraspResult",
                goal: &s,
                feedback: &json!({"type": "object", "properties": {}}),
                result: &s,
            },
        );
        assert_eq!(cat.skills["hand.grasp"].description.as_deref(), Some("close a hand."));
        let yaml = cat.to_yaml();
        let mut d = Diagnostics::new("gen.yaml");
        let back = SkillCatalogue::from_yaml(&yaml, &mut d).unwrap();
        assert!(!d.has_errors(), "{:?}\n{yaml}", d.list);
        let (a, b) = (&cat.skills["hand.grasp"], &back.skills["hand.grasp"]);
        let strip = |f: &Fields| -> Fields {
            fn go(f: &Field) -> Field {
                Field {
                    description: None,
                    fields: f.fields.as_ref().map(|m| m.iter().map(|(k, v)| (k.clone(), go(v))).collect()),
                    items: f.items.as_ref().map(|i| Box::new(go(i))),
                    ..f.clone()
                }
            }
            f.iter().map(|(k, v)| (k.clone(), go(v))).collect()
        };
        assert_eq!(strip(&a.goal), strip(&b.goal), "{yaml}");
        assert_eq!(strip(a.result.as_ref().unwrap()), strip(b.result.as_ref().unwrap()), "{yaml}");
        assert_eq!(a.description, b.description);
    }

    #[test]
    fn a_file_cannot_redefine_a_build_skill() {
        let mut cat = SkillCatalogue::default();
        let s = schema();
        cat.add_schemas(
            "hand.grasp",
            BuildSkill {
                description: None,
                goal_type: "g",
                feedback_type: "f",
                result_type: "r",
                goal: &s,
                feedback: &s,
                result: &s,
            },
        );
        let mut d = Diagnostics::new("mine.yaml");
        let file = SkillCatalogue::from_yaml(
            "skills:\n  hand.grasp:\n    goal: { x: number }\n  my.skill:\n    goal: {}\n",
            &mut d,
        )
        .unwrap();
        cat.merge(file, &mut d);
        assert!(
            d.list.iter().any(|e| e.pos.line == 2 && e.message.contains("served by this build")),
            "{:?}",
            d.list
        );
        assert!(cat.skills.contains_key("my.skill"));
    }
}
