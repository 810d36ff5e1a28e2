//! `config/vision.yaml`: detector parameters, tracking thresholds and the paths of the camera
//! calibration and object files (relative paths are taken from the repository root).

use crate::detector::DetectorConfig;
use crate::error::VisionError;
use crate::tracker::TrackerConfig;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VisionConfig {
    pub camera: PathBuf,
    pub objects: PathBuf,
    pub detector: DetectorConfig,
    pub tracker: TrackerConfig,
}

impl Default for VisionConfig {
    fn default() -> Self {
        VisionConfig {
            camera: "config/camera.yaml".into(),
            objects: "config/objects.yaml".into(),
            detector: DetectorConfig::default(),
            tracker: TrackerConfig::default(),
        }
    }
}

impl VisionConfig {
    pub fn load(path: impl AsRef<Path>) -> Result<Self, VisionError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|source| VisionError::Io { path: path.to_path_buf(), cause: source })?;
        let cfg: VisionConfig = serde_yaml::from_str(&text).map_err(|e| VisionError::yaml(path, e))?;
        cfg.detector
            .validate()
            .map_err(|e| VisionError::Config { path: path.to_path_buf(), why: format!("detector: {e}") })?;
        Ok(cfg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    /// The repository's copy of a shipped file (tests run in `vision/`).
    fn repo_path(rel: impl AsRef<std::path::Path>) -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
    }

    #[test]
    fn shipped_config_loads_and_points_at_shipped_files() {
        let cfg = VisionConfig::load(repo_path("config/vision.yaml")).unwrap();
        assert!(repo_path(&cfg.camera).is_file());
        assert!(repo_path(&cfg.objects).is_file());
        let objects = crate::objects::ObjectSet::load(repo_path(&cfg.objects)).unwrap();
        assert_eq!(objects.dictionary, cfg.detector.dictionary);
    }

    #[test]
    fn bad_parameter_names_line_and_field() {
        let dir = crate::tempdir::TempDir::new("vision-cfg");
        let p = dir.join("v.yaml");
        std::fs::write(&p, "detector:\n  corner_refinement: subpixel\n").unwrap();
        let e = VisionConfig::load(&p).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("subpixel"), "{e}");
        std::fs::write(&p, "detector:\n  adaptive_thresh_win_size_min: 1\n").unwrap();
        let e = VisionConfig::load(&p).unwrap_err().to_string();
        assert!(e.contains("adaptive_thresh_win_size_min"), "{e}");
    }
}
