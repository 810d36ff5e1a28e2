//! Where shipped files are found: config, skills and statecharts, relative to one root.
//!
//! The root is `--root DIR` (which the command line exports as `AMBIDEX_ROOT`), else
//! `AMBIDEX_ROOT`, else the current directory. A relative path in a cell file, a scenario or a
//! command-line default (`config/vision.yaml`, `skills/grasps.yaml`) is resolved against it;
//! an absolute path, or a relative one that exists from the current directory, is taken as
//! given. The vision crate resolves its own files by the same rule.

use std::path::{Path, PathBuf};

/// The environment variable that names the data directory.
pub const DATA_ENV: &str = "AMBIDEX_DATA";

/// Where commands write what they make when not told where (trial stores, primitives, plots):
/// `AMBIDEX_DATA`, else `$XDG_DATA_HOME/ambidex`, else `~/.local/share/ambidex`, else
/// `ambidex` in the temporary directory. Never the checkout, so that nothing made lands beside
/// the shipped files. The directory is not created here.
pub fn data_dir() -> PathBuf {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty()).map(PathBuf::from);
    if let Some(d) = var(DATA_ENV) {
        return d;
    }
    if let Some(x) = var("XDG_DATA_HOME").filter(|p| p.is_absolute()) {
        return x.join("ambidex");
    }
    match var("HOME") {
        Some(h) => h.join(".local/share/ambidex"),
        None => std::env::temp_dir().join("ambidex"),
    }
}

/// A file under [`data_dir`], its folder created (an error says which folder could not be).
pub fn data_file(rel: impl AsRef<Path>) -> std::io::Result<PathBuf> {
    let p = data_dir().join(rel);
    if let Some(dir) = p.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| std::io::Error::new(e.kind(), format!("cannot create {}: {e}", dir.display())))?;
    }
    Ok(p)
}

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
