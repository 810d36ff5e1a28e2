//! Where shipped files are found: config, skills and statecharts, relative to one root.
//!
//! The root is `--root DIR` (which the command line exports as `AMBIDEX_ROOT`), else
//! `AMBIDEX_ROOT`, else the current directory. A relative path in a cell file, a scenario or a
//! command-line default (`config/vision.yaml`, `skills/grasps.yaml`) is resolved against it;
//! an absolute path, or a relative one that exists from the current directory, is taken as
//! given. The vision crate resolves its own files by the same rule.

use std::path::{Path, PathBuf};

/// The environment variable that names the root.
pub const ROOT_ENV: &str = "AMBIDEX_ROOT";

/// The asset root: `AMBIDEX_ROOT`, else the current directory.
pub fn root() -> PathBuf {
    match std::env::var_os(ROOT_ENV) {
        Some(r) if !r.is_empty() => PathBuf::from(r),
        _ => std::env::current_dir().unwrap_or_else(|_| PathBuf::from(".")),
    }
}

/// `rel` resolved against the root (absolute paths, and relative ones that exist from the
/// current directory, as given).
pub fn resolve(rel: impl AsRef<Path>) -> PathBuf {
    let rel = rel.as_ref();
    if rel.is_absolute() || rel.exists() {
        return rel.to_path_buf();
    }
    root().join(rel)
}

/// A clap value parser for an input file: [`resolve`]d, so that `config/...` defaults and
/// arguments work from any directory.
pub fn path_arg(s: &str) -> Result<PathBuf, String> {
    if s.is_empty() {
        return Err("an empty path".into());
    }
    Ok(resolve(s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absolute_paths_stay() {
        assert_eq!(resolve("/etc/hostname"), PathBuf::from("/etc/hostname"));
        let missing = resolve("no/such/file.yaml");
        assert!(missing.ends_with("no/such/file.yaml"));
        assert!(missing.is_absolute() || std::env::var_os(ROOT_ENV).is_some());
    }
}
