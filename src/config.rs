//! Located loading of YAML files: errors name the file, line and column.

use std::path::Path;

use serde::de::DeserializeOwned;
use thiserror::Error;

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

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Probe {
        name: String,
        size_m: f64,
    }

    #[test]
    fn errors_are_located() {
        let msg = parse_yaml::<Probe>(
            "name: a
size: 1
",
            "p.yaml",
        )
        .unwrap_err()
        .to_string();
        assert!(msg.starts_with("p.yaml:2:1: unknown field `size`"), "{msg}");
        let msg = parse_yaml::<Probe>(
            "name: a
size_m: big
",
            "p.yaml",
        )
        .unwrap_err()
        .to_string();
        assert!(msg.starts_with("p.yaml:2:9: size_m: invalid type"), "{msg}");
        let err = load_yaml::<Probe>(Path::new("/nonexistent/p.yaml")).unwrap_err();
        assert!(err.to_string().starts_with("/nonexistent/p.yaml: cannot read"), "{err}");
    }
}
