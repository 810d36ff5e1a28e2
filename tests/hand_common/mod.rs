//! Helpers shared by the hand tests: the CLI as the binary dispatches it, the right hand's
//! model, and a scratch directory.
#![allow(dead_code)]

use std::path::Path;

use ambidex::hand::HandModel;
use clap::Parser;

#[derive(Parser)]
struct Cli {
    #[command(subcommand)]
    cmd: ambidex::hand::cli::Command,
}

/// `ambidex ARGS...` for the hand commands (`demos`, `ukr`, `hand`); returns the exit code.
pub fn run(args: &[&str]) -> anyhow::Result<i32> {
    let cli = Cli::try_parse_from(std::iter::once("ambidex").chain(args.iter().copied()))?;
    ambidex::hand::cli::run(cli.cmd)
}

/// The right Shadow hand of `config/robots/shadow_hand_right.urdf`.
pub fn model() -> HandModel {
    HandModel::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("config/robots/shadow_hand_right.urdf"))
        .unwrap()
}

/// An empty directory under the system's temp dir, removed when the returned guard drops.
pub fn scratch_dir(name: &str) -> TempDir {
    TempDir::new(&format!("hand-{name}"))
}

pub use crate::common::TempDir;
