//! Adaptive hands: the command line, Model O, the adaptive node, the pipeline.
//!
//! One test binary for the area (`cargo test --test adaptive`); each file below was a binary of
//! its own.

#[path = "../common/mod.rs"]
mod common;
use common::tempdir;

mod cli;
mod model_o;
mod node;
mod pipeline;
