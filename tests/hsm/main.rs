//! Statecharts: the command line, located errors, SCXML round trips and rules, the chart node, shipped charts.
//!
//! One test binary for the area (`cargo test --test hsm`); each file below was a binary of
//! its own.

#[path = "../common/mod.rs"]
mod common;
use common::tempdir;

mod chart_cli;
mod check_errors;
mod node;
mod roundtrip;
mod scxml_rules;
mod shipped_charts;
