#![cfg(feature = "vision")]
//! The vision node on the bus (needs the `vision` feature).
//!
//! One test binary for the area (`cargo test --test vision`); each file below was a binary of
//! its own.

#[path = "../common/mod.rs"]
mod common;

mod mounting;
mod node;
