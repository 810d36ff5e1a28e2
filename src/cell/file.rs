//! The cell file (`config/cell.yaml`): the cell's name and its nodes, each with its kind's
//! typed settings.
//!
//! ```yaml
//! cell: lab
//! nodes:
//!   - kind: speech
//!     settings: { output: wav }
//!   - kind: hand
//!     name: hand/right          # default: the kind's (here hand/<side>)
//!     settings: { side: right, backend: sim_world }
//! ```
//!
//! Errors name the file, line and column: an unknown kind (with the nearest one), a setting
//! the kind does not have, a value of the wrong type.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::de::{self, DeserializeSeed, MapAccess, Visitor};
use serde::{Deserialize, Deserializer};

use super::kinds::{AnySettings, KINDS};
use crate::config::{load_yaml, ConfigError};

/// One node of the cell.
#[derive(Debug, Clone)]
pub struct NodeSpec {
    /// Node name on the bus, e.g. `speech` or `hand/right`; default: the kind's.
    pub name: Option<String>,
    pub settings: AnySettings,
}

impl NodeSpec {
    /// A node of `kind` with default settings (`None` for a kind this build does not have).
    pub fn of_kind(kind: &str) -> Option<NodeSpec> {
        Some(NodeSpec { name: None, settings: AnySettings::default_for(kind)? })
    }

    /// The node's kind.
    pub fn kind(&self) -> &'static str {
        self.settings.kind()
    }

    /// The node's name on the bus.
    pub fn name(&self) -> String {
        self.name.clone().unwrap_or_else(|| self.settings.default_name())
    }
}

/// `config/cell.yaml`: the cell's name and its nodes.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellConfig {
    /// The cell name, the second chunk of every key (`ambidex/<cell>/...`).
    pub cell: String,
    #[serde(default)]
    pub description: String,
    pub nodes: Vec<NodeSpec>,
    /// The file this was read from.
    #[serde(skip)]
    pub source: PathBuf,
}

impl CellConfig {
    /// Loads and checks a cell file.
    pub fn load(path: &Path) -> Result<CellConfig, ConfigError> {
        let mut config: CellConfig = load_yaml(path)?;
        config.source = path.to_path_buf();
        config.check()?;
        Ok(config)
    }

    /// Parses and checks cell-file text; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<CellConfig, ConfigError> {
        let mut config: CellConfig = crate::config::parse_yaml(text, origin)?;
        config.source = PathBuf::from(origin);
        config.check()?;
        Ok(config)
    }

    fn check(&self) -> Result<(), ConfigError> {
        let invalid =
            |message: String| ConfigError::Invalid { path: self.source.display().to_string(), message };
        crate::bus::keys::check_cell(&self.cell).map_err(|e| invalid(format!("cell: {e}")))?;
        let mut seen = std::collections::HashSet::new();
        for (i, n) in self.nodes.iter().enumerate() {
            let name = n.name();
            crate::bus::keys::check_node(&name).map_err(|e| invalid(format!("nodes[{i}]: {e}")))?;
            if !seen.insert(name.clone()) {
                return Err(invalid(format!("nodes[{i}]: node name `{name}` is used twice")));
            }
        }
        Ok(())
    }

    /// The node named `name`.
    pub fn node(&self, name: &str) -> Option<&NodeSpec> {
        self.nodes.iter().find(|n| n.name() == name)
    }

    /// The node of `kind` (named `name`, when given) that `ambidex node KIND` runs.
    pub fn node_of_kind(&self, kind: &str, name: Option<&str>) -> Option<&NodeSpec> {
        self.nodes.iter().find(|n| n.kind() == kind && name.is_none_or(|want| n.name() == want))
    }
}

/// The keys of a node entry (an unknown one is an error located at the key).
#[derive(Deserialize)]
#[serde(field_identifier, rename_all = "lowercase")]
enum Field {
    Kind,
    Name,
    Settings,
}

/// A kind name this build has (an unknown one is an error located at the value).
struct KindName(String);

impl<'de> Deserialize<'de> for KindName {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let k = String::deserialize(d)?;
        if KINDS.contains(&k.as_str()) {
            Ok(KindName(k))
        } else {
            Err(de::Error::custom(unknown_kind(&k)))
        }
    }
}

impl<'de> Deserialize<'de> for NodeSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_map(NodeSpecVisitor)
    }
}

struct NodeSpecVisitor;

impl<'de> Visitor<'de> for NodeSpecVisitor {
    type Value = NodeSpec;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a node: `kind`, optionally `name` and `settings`")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<NodeSpec, A::Error> {
        let mut name: Option<String> = None;
        let mut settings: Option<AnySettings> = None;
        let mut kind: Option<String> = None;
        while let Some(key) = map.next_key::<Field>()? {
            match key {
                Field::Name => name = Some(map.next_value()?),
                Field::Kind => kind = Some(map.next_value::<KindName>()?.0),
                Field::Settings => {
                    let Some(k) = &kind else {
                        return Err(de::Error::custom(
                            "`kind` must come before `settings` (the kind says which settings there are)",
                        ));
                    };
                    settings = Some(map.next_value_seed(SettingsSeed(k))?);
                }
            }
        }
        let kind = kind.ok_or_else(|| de::Error::missing_field("kind"))?;
        let settings = match settings {
            Some(s) => s,
            None => AnySettings::default_for(&kind).ok_or_else(|| de::Error::custom(unknown_kind(&kind)))?,
        };
        Ok(NodeSpec { name, settings })
    }
}

struct SettingsSeed<'a>(&'a str);

impl<'de> DeserializeSeed<'de> for SettingsSeed<'_> {
    type Value = AnySettings;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<AnySettings, D::Error> {
        AnySettings::deserialize_for(self.0, d)
    }
}

/// "unknown node kind `hnad` (did you mean `hand`?); kinds: ..."
pub fn unknown_kind(kind: &str) -> String {
    let nearest = KINDS
        .iter()
        .map(|k| (strsim::levenshtein(kind, k), *k))
        .filter(|(d, _)| *d <= 2)
        .min()
        .map(|(_, k)| format!(" (did you mean `{k}`?)"))
        .unwrap_or_default();
    format!("unknown node kind `{kind}`{nearest}; this build has: {}", KINDS.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::parse_yaml;

    #[test]
    fn wrong_key_is_located() {
        let text = "cell: lab\nnodes:\n  - kind: speech\n    bakend: sim\n";
        let msg = parse_yaml::<CellConfig>(text, "cell.yaml").unwrap_err().to_string();
        assert!(msg.starts_with("cell.yaml:4:5: nodes[0]: unknown field `bakend`"), "{msg}");
        assert!(msg.contains("expected one of `kind`, `name`, `settings`"), "{msg}");
    }

    #[test]
    fn wrong_setting_is_located() {
        let text = "cell: lab\nnodes:\n  - kind: speech\n    settings:\n      realtime: maybe\n";
        let msg = parse_yaml::<CellConfig>(text, "c.yaml").unwrap_err().to_string();
        assert!(msg.starts_with("c.yaml:5:17: nodes[0].settings.realtime: invalid type"), "{msg}");
        let text = "cell: lab\nnodes:\n  - kind: hand\n    settings:\n      sied: left\n";
        let msg = parse_yaml::<CellConfig>(text, "c.yaml").unwrap_err().to_string();
        assert!(msg.starts_with("c.yaml:5:7: nodes[0].settings: unknown field `sied`"), "{msg}");
    }

    #[test]
    fn unknown_kind_is_located_with_the_nearest() {
        let text = "cell: lab\nnodes:\n  - kind: hnad\n";
        let msg = parse_yaml::<CellConfig>(text, "c.yaml").unwrap_err().to_string();
        assert!(msg.starts_with("c.yaml:3:"), "{msg}");
        assert!(msg.contains("unknown node kind `hnad` (did you mean `hand`?)"), "{msg}");
        let text = "cell: lab\nnodes:\n  - settings: {}\n    kind: hand\n";
        let msg = parse_yaml::<CellConfig>(text, "c.yaml").unwrap_err().to_string();
        assert!(msg.contains("`kind` must come before `settings`"), "{msg}");
    }

    #[test]
    fn settings_reach_the_kind() {
        let text = "cell: lab\nnodes:\n  - kind: hand\n    settings: { side: left }\n  - kind: speech\n";
        let cell = CellConfig::parse(text, "c.yaml").unwrap();
        assert_eq!(cell.nodes[0].name(), "hand/left");
        assert_eq!(cell.nodes[1].name(), "speech");
        assert!(cell.node_of_kind("hand", None).is_some());
        assert!(cell.node_of_kind("hand", Some("hand/right")).is_none());
    }

    #[test]
    fn missing_file_and_duplicate_names() {
        let err = CellConfig::load(Path::new("/nonexistent/cell.yaml")).unwrap_err();
        assert!(err.to_string().starts_with("/nonexistent/cell.yaml: cannot read"), "{err}");
        let err = CellConfig::parse("cell: lab\nnodes:\n  - kind: speech\n  - kind: speech\n", "c.yaml")
            .unwrap_err()
            .to_string();
        assert!(err.ends_with("nodes[1]: node name `speech` is used twice"), "{err}");
    }

    #[test]
    fn shipped_cells_load() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("config");
        let cell = CellConfig::load(&dir.join("cell.yaml")).unwrap();
        assert_eq!(cell.cell, "lab");
        assert!(cell.node("speech").is_some());
    }
}
