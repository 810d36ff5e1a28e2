//! Error values of the kinematics module: where a robot description is wrong and why, and
//! why a chain or a target cannot be built.

use std::fmt;

/// A place in a robot description file: path plus 1-based line and column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub file: String,
    pub line: u32,
    pub column: u32,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// Why a URDF could not be turned into a kinematic tree.
#[derive(Debug, thiserror::Error)]
pub enum UrdfError {
    #[error("{file}: cannot read the file: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{location}: the XML is not well-formed: {reason}")]
    Xml { location: Location, reason: String },
    /// A specific element is wrong (unknown parent link, cycle, zero axis, NaN, ...).
    #[error("{location}: {element}: {reason}")]
    Invalid {
        location: Location,
        /// The element, e.g. `<joint name="elbow">`.
        element: String,
        reason: String,
    },
    /// urdf-rs rejected the file after our own checks passed (no position available).
    #[error("{file}: urdf-rs could not read the robot: {reason}")]
    Parse { file: String, reason: String },
}

/// Why a chain, a configuration or a target is not usable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    #[error("no link named `{0}` in the robot (check --base/--tip against the URDF's <link> names)")]
    UnknownLink(String),
    #[error("no joint named `{0}` in the robot")]
    UnknownJoint(String),
    #[error("links `{base}` and `{tip}` are not connected by joints (they are in different trees)")]
    NoPath { base: String, tip: String },
    #[error("the chain from `{base}` to `{tip}` passes joint `{joint}` of type {kind}, which a serial chain cannot model")]
    UnsupportedJoint { base: String, tip: String, joint: String, kind: String },
    #[error("the chain from `{base}` to `{tip}` has no moving joint")]
    NoDof { base: String, tip: String },
    #[error("expected {expected} joint values, got {got}")]
    DofMismatch { expected: usize, got: usize },
    #[error("invalid target: {0}")]
    InvalidTarget(String),
}
