//! Errors of the simulated world: every one names the file or element and what was expected.

use std::path::PathBuf;

/// An error building or driving the simulated world.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A YAML file (scenario, camera calibration, script) did not parse or had a bad value.
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        path: PathBuf,
        /// 1-based line, 0 when unknown.
        line: usize,
        /// 1-based column, 0 when unknown.
        column: usize,
        message: String,
    },
    /// A value parsed but is outside what the simulation supports.
    #[error("{path}: `{field}`: {message}")]
    Invalid { path: PathBuf, field: String, message: String },
    /// A URDF file was unreadable or described something the simulation cannot build.
    #[error("URDF {path}: {message}")]
    Urdf { path: PathBuf, message: String },
    /// A command named an unknown joint group or gave the wrong number of values.
    #[error("command: {0}")]
    Command(String),
}

impl SimError {
    /// A parse error located by serde_yaml, if it knows where.
    pub(crate) fn from_yaml(path: &std::path::Path, e: &serde_yaml::Error) -> Self {
        let (line, column) = e.location().map(|l| (l.line(), l.column())).unwrap_or((0, 0));
        SimError::Parse { path: path.to_path_buf(), line, column, message: e.to_string() }
    }

    pub(crate) fn invalid(path: &std::path::Path, field: &str, message: impl Into<String>) -> Self {
        SimError::Invalid { path: path.to_path_buf(), field: field.to_string(), message: message.into() }
    }
}
