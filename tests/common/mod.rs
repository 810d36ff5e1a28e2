//! Helpers for tests that run the `ambidex` binary as real processes on loopback.
#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use ambidex::bus::{Bus, BusOptions};

/// A child process killed when the test ends, whatever happens.
pub struct Proc {
    pub child: Child,
    pub lines: Option<mpsc::Receiver<String>>,
}

impl Proc {
    pub fn pid(&self) -> i32 {
        self.child.id() as i32
    }
    /// Next line of stdout+stderr within `timeout`.
    pub fn line(&self, timeout: Duration) -> Option<String> {
        self.lines.as_ref()?.recv_timeout(timeout).ok()
    }
    /// Waits for a line containing `needle`; returns it.
    pub fn wait_for(&self, needle: &str, timeout: Duration) -> Option<String> {
        let deadline = std::time::Instant::now() + timeout;
        while let Some(left) = deadline.checked_duration_since(std::time::Instant::now()) {
            match self.line(left) {
                Some(l) if l.contains(needle) => return Some(l),
                Some(_) => continue,
                None => return None,
            }
        }
        None
    }
    pub fn signal(&self, sig: i32) {
        unsafe {
            libc::kill(self.pid(), sig);
        }
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

pub fn exe() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_ambidex"))
}

/// A port for one test's cell; tests run in parallel on distinct ports.
pub fn port() -> u16 {
    ambidex::bus::session::free_port().expect("a free loopback port")
}

/// `ambidex --cell CELL --port PORT ARGS...` with stdout and stderr collected line by line.
pub fn spawn(cell: &str, port: u16, args: &[&str]) -> Proc {
    spawn_with(cell, port, args, &[])
}

pub fn spawn_with(cell: &str, port: u16, args: &[&str], env: &[(&str, &str)]) -> Proc {
    let mut cmd = Command::new(exe());
    cmd.args(["--cell", cell, "--port", &port.to_string()])
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("RUST_LOG", "warn")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for (k, v) in env {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn().expect("spawn ambidex");
    let (tx, rx) = mpsc::channel();
    for stream in [
        child.stdout.take().map(|s| Box::new(s) as Box<dyn std::io::Read + Send>),
        child.stderr.take().map(|s| Box::new(s) as Box<dyn std::io::Read + Send>),
    ]
    .into_iter()
    .flatten()
    {
        let tx = tx.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stream).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
    }
    Proc { child, lines: Some(rx) }
}

/// Runs `ambidex ARGS...` to completion: (exit code, stdout, stderr).
pub fn run(cell: &str, port: u16, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(exe())
        .args(["--cell", cell, "--port", &port.to_string()])
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("RUST_LOG", "warn")
        .stdin(Stdio::null())
        .output()
        .expect("run ambidex");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

pub async fn bus(cell: &str, port: u16) -> Bus {
    Bus::open(&BusOptions::loopback(cell, port)).await.expect("open bus")
}

/// Waits until some node serves `skill`.
pub async fn wait_skill(bus: &Bus, skill: &str) {
    assert!(
        ambidex::bus::presence::wait_for_skill(bus, skill, Duration::from_secs(30)).await.unwrap(),
        "no node served {skill} within 30 s"
    );
}

/// A temporary directory removed at the end of the test.
#[path = "../support/tempdir.rs"]
pub mod tempdir;
#[allow(unused_imports)]
pub use tempdir::TempDir;
