//! The cell configuration (`config/cell.yaml`) and the located loading of YAML files.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Deserialize;
use thiserror::Error;

use crate::speech::SpeechConfig;

/// A configuration file that could not be used.
#[derive(Debug, Error)]
pub enum ConfigError {
    #[error("{path}: cannot read: {source}")]
    Read { path: String, source: std::io::Error },
    #[error("{path}:{line}:{column}: {message}")]
    Parse { path: String, line: usize, column: usize, message: String },
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
}

/// Reads a YAML file into `T`, reporting errors with file, line and column.
pub fn load_yaml<T: DeserializeOwned>(path: &Path) -> Result<T, ConfigError> {
    let text = std::fs::read_to_string(path)
        .map_err(|source| ConfigError::Read { path: path.display().to_string(), source })?;
    parse_yaml(&text, &path.display().to_string())
}

/// Parses YAML text into `T`; `origin` names it in errors.
pub fn parse_yaml<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T, ConfigError> {
    serde_yaml::from_str(text).map_err(|e| {
        let (line, column) = e.location().map(|l| (l.line(), l.column())).unwrap_or((1, 1));
        // serde_yaml appends " at line L column C"; the prefix already says where.
        let mut message = e.to_string();
        if let Some(cut) = message.find(" at line ") {
            message.truncate(cut);
        }
        ConfigError::Parse { path: origin.to_string(), line, column, message }
    })
}

/// What a node does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NodeKind {
    /// Text to speech (`speech.say`).
    Speech,
    /// Diagnostics: serves `bus.echo`, `bus.count` and `bus.stream`.
    Diag,
    /// The statechart that coordinates the cell.
    Hsm,
    /// Marker vision: objects' poses and visible/lost/moved events.
    Vision,
    /// The simulated world.
    Sim,
    /// An adaptive (underactuated) hand: primitives and task models.
    Adaptive,
    /// A Shadow hand: grasp prototypes and the cap-turning manifold.
    Hand,
}

impl NodeKind {
    pub const ALL: [NodeKind; 7] = [
        NodeKind::Speech,
        NodeKind::Diag,
        NodeKind::Hsm,
        NodeKind::Vision,
        NodeKind::Sim,
        NodeKind::Adaptive,
        NodeKind::Hand,
    ];
    pub fn as_str(self) -> &'static str {
        match self {
            NodeKind::Speech => "speech",
            NodeKind::Diag => "diag",
            NodeKind::Hsm => "hsm",
            NodeKind::Vision => "vision",
            NodeKind::Sim => "sim",
            NodeKind::Adaptive => "adaptive",
            NodeKind::Hand => "hand",
        }
    }
}

/// What a node drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// The simulated world.
    #[default]
    Sim,
    /// Real hardware.
    Hardware,
}

/// One node of the cell.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeSpec {
    /// Node name on the bus, e.g. `speech` or `arm/right`; default: the kind.
    #[serde(default)]
    pub name: Option<String>,
    pub kind: NodeKind,
    #[serde(default)]
    pub backend: Backend,
    /// hsm: the statechart to run.
    #[serde(default)]
    pub chart: Option<PathBuf>,
}

impl NodeSpec {
    pub fn name(&self) -> String {
        self.name.clone().unwrap_or_else(|| self.kind.as_str().to_string())
    }
}

/// `config/cell.yaml`: the cell's name, its nodes, and per-kind settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellConfig {
    /// The cell name, the second chunk of every key (`ambidex/<cell>/...`).
    pub cell: String,
    #[serde(default)]
    pub description: String,
    pub nodes: Vec<NodeSpec>,
    #[serde(default)]
    pub speech: SpeechConfig,
    /// The file this was read from; relative paths inside are relative to the repo root.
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
}

/// The repo's default cell file, `config/cell.yaml`, if the current directory has one.
pub fn default_cell_path() -> Option<PathBuf> {
    let p = PathBuf::from("config/cell.yaml");
    p.exists().then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrong_key_is_located() {
        let text = "cell: lab\nnodes:\n  - kind: speech\n    bakend: sim\n";
        let err = parse_yaml::<CellConfig>(text, "cell.yaml").unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with("cell.yaml:4:5: nodes[0]: unknown field `bakend`"), "{msg}");
        assert!(msg.contains("expected one of `name`, `kind`, `backend`"), "{msg}");
    }

    #[test]
    fn wrong_type_is_located() {
        let text = "cell: lab\nnodes:\n  - kind: speech\nspeech:\n  realtime: maybe\n";
        let msg = parse_yaml::<CellConfig>(text, "c.yaml").unwrap_err().to_string();
        assert!(msg.starts_with("c.yaml:5:13: speech.realtime: invalid type"), "{msg}");
        let text = "cell: lab\nnodes:\n  - kind: lidar\n";
        let msg = parse_yaml::<CellConfig>(text, "c.yaml").unwrap_err().to_string();
        assert!(msg.contains("c.yaml:3:11: nodes[0].kind: unknown variant `lidar`"), "{msg}");
    }

    #[test]
    fn missing_file_and_duplicate_names() {
        let err = CellConfig::load(Path::new("/nonexistent/cell.yaml")).unwrap_err();
        assert!(err.to_string().starts_with("/nonexistent/cell.yaml: cannot read"), "{err}");
        let dir = std::env::temp_dir().join(format!("ambidex-cfg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("cell.yaml");
        std::fs::write(&p, "cell: lab\nnodes:\n  - kind: speech\n  - kind: speech\n").unwrap();
        let err = CellConfig::load(&p).unwrap_err().to_string();
        assert!(err.ends_with("nodes[1]: node name `speech` is used twice"), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn shipped_cell_loads() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/cell.yaml");
        let cell = CellConfig::load(&p).unwrap();
        assert_eq!(cell.cell, "lab");
        assert!(cell.node("speech").is_some());
    }
}
