//! `ambidex launch`: the nodes of a cell as child processes, with prefixed logs, a clean stop
//! on Ctrl-C, and restarts of the ones that die when the launch file says so.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::Deserialize;

use crate::config::{load_yaml, ConfigError};

/// When a process that ended is started again.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Restart {
    #[default]
    Never,
    /// When it exits with a non-zero status or is killed by a signal.
    OnFailure,
    Always,
}

/// One process of a launch file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessSpec {
    /// Log prefix and name in messages.
    pub name: String,
    /// Arguments of the `ambidex` binary, e.g. `[node, speech]`.
    #[serde(default)]
    pub args: Vec<String>,
    /// Another program instead of `ambidex` (its `args` follow).
    #[serde(default)]
    pub program: Option<PathBuf>,
    #[serde(default)]
    pub restart: Restart,
    /// Give up restarting after this many restarts.
    #[serde(default = "default_max_restarts")]
    pub max_restarts: u32,
    #[serde(default)]
    pub env: BTreeMap<String, String>,
    /// When this process ends and is not restarted, the launch stops every other process and
    /// exits with its outcome (ROS's `required`): a demo's chart, whose end is the run's.
    #[serde(default)]
    pub ends_launch: bool,
}

fn default_max_restarts() -> u32 {
    5
}

/// `config/launch/*.yaml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaunchFile {
    #[serde(default)]
    pub description: String,
    /// Environment for every process (e.g. `RUST_LOG`).
    #[serde(default)]
    pub env: BTreeMap<String, String>,
    /// How long a process may take to stop after SIGTERM before it is killed.
    #[serde(default = "default_grace_ms")]
    pub stop_grace_ms: u64,
    pub processes: Vec<ProcessSpec>,
}

fn default_grace_ms() -> u64 {
    3000
}

impl LaunchFile {
    pub fn load(path: &Path) -> Result<LaunchFile, ConfigError> {
        let file: LaunchFile = load_yaml(path)?;
        let mut names = std::collections::HashSet::new();
        for (i, p) in file.processes.iter().enumerate() {
            if !names.insert(p.name.as_str()) {
                return Err(ConfigError::Invalid {
                    path: path.display().to_string(),
                    message: format!("processes[{i}]: the name `{}` is used twice", p.name),
                });
            }
        }
        if file.processes.is_empty() {
            return Err(ConfigError::Invalid {
                path: path.display().to_string(),
                message: "no processes".into(),
            });
        }
        Ok(file)
    }
}

struct Running {
    spec: ProcessSpec,
    child: Option<Child>,
    restarts: u32,
    next_start: Option<Instant>,
    backoff: Duration,
}

fn spawn(spec: &ProcessSpec, file: &LaunchFile, extra_env: &[(String, String)]) -> std::io::Result<Child> {
    let program = match &spec.program {
        Some(p) => p.clone(),
        None => std::env::current_exe()?,
    };
    let mut cmd = Command::new(program);
    cmd.args(&spec.args).stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    for (k, v) in extra_env.iter().cloned().chain(file.env.clone()).chain(spec.env.clone()) {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn()?;
    let prefix = format!("[{}]", spec.name);
    if let Some(out) = child.stdout.take() {
        pipe(out, prefix.clone(), false);
    }
    if let Some(err) = child.stderr.take() {
        pipe(err, prefix, true);
    }
    Ok(child)
}

fn pipe<R: std::io::Read + Send + 'static>(reader: R, prefix: String, to_stderr: bool) {
    std::thread::spawn(move || {
        for line in BufReader::new(reader).lines() {
            let Ok(line) = line else { break };
            if to_stderr {
                eprintln!("{prefix} {line}");
            } else {
                println!("{prefix} {line}");
            }
        }
    });
}

fn signal(child: &Child, sig: i32) {
    // SAFETY: kill(2) on a pid we spawned and have not reaped yet.
    unsafe {
        libc::kill(child.id() as libc::pid_t, sig);
    }
}

/// Runs a launch file until `stop` is set (Ctrl-C) or every process has ended for good.
/// `extra_env` goes to every child (the bus options of the launcher). Returns the exit code.
pub fn run(file: &LaunchFile, extra_env: &[(String, String)], stop: Arc<AtomicBool>) -> i32 {
    let mut procs: Vec<Running> = file
        .processes
        .iter()
        .map(|spec| Running {
            spec: spec.clone(),
            child: None,
            restarts: 0,
            next_start: Some(Instant::now()),
            backoff: Duration::from_millis(250),
        })
        .collect();
    let mut failed = false;
    'run: while !stop.load(Ordering::SeqCst) {
        let now = Instant::now();
        for p in &mut procs {
            if p.child.is_none() && p.next_start.is_some_and(|t| t <= now) {
                p.next_start = None;
                match spawn(&p.spec, file, extra_env) {
                    Ok(child) => {
                        eprintln!("[launch] started {} (pid {})", p.spec.name, child.id());
                        p.child = Some(child);
                    }
                    Err(e) => {
                        eprintln!("[launch] cannot start {}: {e}", p.spec.name);
                        failed = true;
                    }
                }
            }
            let Some(child) = p.child.as_mut() else {
                continue;
            };
            let Ok(Some(status)) = child.try_wait() else {
                continue;
            };
            p.child = None;
            let failure = !status.success();
            eprintln!("[launch] {} exited: {status}", p.spec.name);
            let again = match p.spec.restart {
                Restart::Never => false,
                Restart::OnFailure => failure,
                Restart::Always => true,
            };
            if again && p.restarts < p.spec.max_restarts {
                p.restarts += 1;
                p.next_start = Some(Instant::now() + p.backoff);
                eprintln!(
                    "[launch] restarting {} in {:?} ({} of {})",
                    p.spec.name, p.backoff, p.restarts, p.spec.max_restarts
                );
                p.backoff = (p.backoff * 2).min(Duration::from_secs(5));
            } else {
                if again {
                    eprintln!("[launch] {} failed {} times; not restarting", p.spec.name, p.restarts + 1);
                }
                failed |= failure;
                if p.spec.ends_launch {
                    eprintln!("[launch] {} ended the launch", p.spec.name);
                    break 'run;
                }
            }
        }
        if procs.iter().all(|p| p.child.is_none() && p.next_start.is_none()) {
            eprintln!("[launch] every process has ended");
            return if failed { 1 } else { 0 };
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    eprintln!("[launch] stopping");
    for p in &procs {
        if let Some(child) = &p.child {
            signal(child, libc::SIGTERM);
        }
    }
    let deadline = Instant::now() + Duration::from_millis(file.stop_grace_ms);
    for p in &mut procs {
        let Some(child) = p.child.as_mut() else {
            continue;
        };
        loop {
            match child.try_wait() {
                Ok(Some(status)) => {
                    eprintln!("[launch] {} stopped: {status}", p.spec.name);
                    break;
                }
                Ok(None) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(10)),
                _ => {
                    eprintln!("[launch] {} did not stop in time; killing it", p.spec.name);
                    let _ = child.kill();
                    let _ = child.wait();
                    break;
                }
            }
        }
    }
    if failed {
        1
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_launch_files_load() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/launch");
        let mut n = 0;
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            LaunchFile::load(&path).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
        assert!(n >= 1);
    }

    #[test]
    fn bad_restart_policy_is_located() {
        let text = "processes:\n  - name: a\n    args: [node, speech]\n    restart: sometimes\n";
        let err = crate::config::parse_yaml::<LaunchFile>(text, "l.yaml").unwrap_err().to_string();
        assert!(err.starts_with("l.yaml:4:14: processes[0].restart: unknown variant `sometimes`"), "{err}");
    }
}
