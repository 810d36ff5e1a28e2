//! Kinematics: chains and IK, the robots and the cell, URDF loading.
//!
//! One test binary for the area (`cargo test --test kinematics`); each file below was a binary of
//! its own.

#[path = "../support/tempdir.rs"]
mod tempdir;

mod chain_and_ik;
mod robots_and_cell;
mod urdf_loading;
