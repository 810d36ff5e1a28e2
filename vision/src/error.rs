//! Error type of the vision crate: every failure names the file or input and says why.

use std::path::PathBuf;

/// Errors of detection, calibration files, object configs, sources and rendering.
#[derive(Debug, thiserror::Error)]
pub enum VisionError {
    #[error("unknown ArUco dictionary `{name}`: expected one of {expected}")]
    UnknownDictionary { name: String, expected: String },

    #[error("marker id {id} is out of range for dictionary {dict} (it has {count} markers, ids 0..{count})")]
    MarkerIdOutOfRange { dict: String, id: i32, count: i32 },

    #[error("{path}: cannot read file: {cause}")]
    Io { path: PathBuf, cause: std::io::Error },

    #[error("{path}: the file is empty (0 bytes); expected an image")]
    EmptyFile { path: PathBuf },

    #[error("{path}: not a decodable image (corrupt or not an image format OpenCV reads: PNG, JPEG, BMP, TIFF, PGM, ...)")]
    NotAnImage { path: PathBuf },

    #[error("image is empty ({width}x{height}); expected a non-empty 8-bit image")]
    EmptyImage { width: i32, height: i32 },

    #[error("raw frame {width}x{height} with stride {stride} needs {needed} bytes, got {got}")]
    BadRawFrame { width: usize, height: usize, stride: usize, needed: usize, got: usize },

    #[error("{path}: calibration file: {why}")]
    Calibration { path: PathBuf, why: String },

    #[error("{path}: {why}")]
    Config { path: PathBuf, why: String },

    #[error("{path}: YAML error{}: {cause}", location.map(|(l, c)| format!(" at line {l}, column {c}")).unwrap_or_default())]
    Yaml { path: PathBuf, location: Option<(usize, usize)>, cause: serde_yaml::Error },

    #[error("invalid detector parameter `{name}` = {value}: {why}")]
    BadParameter { name: &'static str, value: String, why: &'static str },

    #[error("source `{source_name}`: {why}")]
    Source { source_name: String, why: String },

    #[error("calibration: {0}")]
    CalibrationFailed(String),

    #[error("OpenCV error in {context}: {cause}")]
    OpenCv { context: &'static str, cause: opencv::Error },
}

/// Attach a static context to an OpenCV error.
pub(crate) trait CvContext<T> {
    fn cv(self, context: &'static str) -> Result<T, VisionError>;
}

impl<T> CvContext<T> for opencv::Result<T> {
    fn cv(self, context: &'static str) -> Result<T, VisionError> {
        self.map_err(|cause| VisionError::OpenCv { context, cause })
    }
}

impl VisionError {
    pub(crate) fn yaml(path: impl Into<PathBuf>, source: serde_yaml::Error) -> Self {
        let location = source.location().map(|l| (l.line(), l.column()));
        VisionError::Yaml { path: path.into(), location, cause: source }
    }
}
