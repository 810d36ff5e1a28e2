//! The simulated world: camera, jar thread, the cell and its grasps, the command line, determinism, the node, the person, scenarios.
//!
//! One test binary for the area (`cargo test --test sim`); each file below was a binary of
//! its own.

#[path = "../common/mod.rs"]
mod common;
use common::tempdir;

mod arm_lid_grasp;
mod arm_node;
mod camera_render;
mod cell;
mod cell_grasp;
mod cli;
mod determinism;
mod jar_handover;
mod jar_thread;
mod node;
mod person;
mod rig;
mod safety_hands;
mod scenarios;
