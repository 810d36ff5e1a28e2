//! Loading a chart from a file or text (YAML, or SCXML by extension) and checking it.

use super::checker::check;
use super::diagnostic::{Diagnostic, Diagnostics, LoadError, Pos, Severity};
use super::model::Chart;
use super::skill_catalogue::SkillCatalogue;
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceFormat {
    Yaml,
    Scxml,
}

impl SourceFormat {
    pub fn of_path(p: &Path) -> Self {
        match p.extension().and_then(|e| e.to_str()) {
            Some("scxml") | Some("xml") => SourceFormat::Scxml,
            _ => SourceFormat::Yaml,
        }
    }
}

/// A chart that loaded and checked without errors, with the warnings found.
#[derive(Debug, Clone)]
pub struct Loaded {
    pub chart: Chart,
    pub warnings: Vec<Diagnostic>,
}

/// Loads and checks chart text. `file` is used in messages only.
pub fn load_str(
    text: &str,
    file: &str,
    format: SourceFormat,
    catalogue: Option<&SkillCatalogue>,
) -> Result<Loaded, LoadError> {
    let mut d = Diagnostics::new(file);
    let chart = match format {
        SourceFormat::Yaml => super::yaml_loader::load_yaml_str(text, file, &mut d),
        SourceFormat::Scxml => super::scxml::import_str(text, file, &mut d),
    };
    if let Some(c) = &chart {
        check(c, catalogue, &mut d);
    }
    match chart {
        Some(chart) if !d.has_errors() => Ok(Loaded { chart, warnings: d.list }),
        _ => Err(LoadError { diagnostics: d.list }),
    }
}

/// Loads and checks a chart file (`.scxml`/`.xml` as SCXML, anything else as YAML).
pub fn load_file(path: &Path, catalogue: Option<&SkillCatalogue>) -> Result<Loaded, LoadError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| LoadError {
        diagnostics: vec![Diagnostic {
            severity: Severity::Error,
            file: file.clone(),
            pos: Pos::new(1, 1),
            message: format!("cannot read the chart: {e}"),
            hint: None,
        }],
    })?;
    load_str(&text, &file, SourceFormat::of_path(path), catalogue)
}

/// Loads a skill catalogue file.
pub fn load_catalogue(path: &Path) -> Result<SkillCatalogue, LoadError> {
    let file = path.display().to_string();
    let mut d = Diagnostics::new(&file);
    let text = std::fs::read_to_string(path).map_err(|e| LoadError {
        diagnostics: vec![Diagnostic {
            severity: Severity::Error,
            file: file.clone(),
            pos: Pos::new(1, 1),
            message: format!("cannot read the skill catalogue: {e}"),
            hint: None,
        }],
    })?;
    match SkillCatalogue::from_yaml(&text, &mut d) {
        Some(c) if !d.has_errors() => Ok(c),
        _ => Err(LoadError { diagnostics: d.list }),
    }
}
