//! The bus: real processes on loopback, embedded nodes, launch files, speech.
//!
//! One test binary for the area (`cargo test --test bus`); each file below was a binary of
//! its own.

#[path = "../common/mod.rs"]
mod common;

mod clock;
mod embedded;
mod launch;
mod processes;
mod speech;
