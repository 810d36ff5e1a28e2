//! Errors of the hand module: bad files (with file:line:col), bad models, cancelled routines.

use std::path::PathBuf;

/// Why a hand file, model or routine failed.
#[derive(Debug, thiserror::Error)]
pub enum HandError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A located problem in a text file (YAML, CSV): `line`/`column` are 1-based, 0 if unknown.
    #[error("{}:{line}:{column}: {reason}", path.display())]
    Parse { path: PathBuf, line: usize, column: usize, reason: String },
    /// The URDF does not describe a Shadow hand as this module needs it.
    #[error("{}: {reason}", path.display())]
    Model { path: PathBuf, reason: String },
    #[error(transparent)]
    Urdf(#[from] crate::kinematics::UrdfError),
    #[error(transparent)]
    Kinematics(#[from] crate::kinematics::KinematicsError),
    /// A `.ukr` manifold file that is not one, is from another version, or is damaged.
    #[error("{}: not a usable UKR manifold: {reason}", path.display())]
    Manifold { path: PathBuf, reason: String },
    /// A routine stopped because its cancel flag was set.
    #[error("cancelled after {elapsed_s:.3} s")]
    Cancelled { elapsed_s: f64 },
    /// A request that cannot be served (unknown prototype, bad parameter).
    #[error("{0}")]
    Invalid(String),
    /// A routine that ran to its end without achieving its goal (a grasp that does not hold).
    #[error("{0}")]
    NotAchieved(String),
}
