//! ambidex: orchestration of a bimanual, dexterous robot.
//!
//! A central statechart drives distributed nodes over Zenoh. The modules mirror the design's
//! layers, from the bottom up:
//! - [`bus`]: Zenoh sessions, keys, the codec, skills, presence; no domain type.
//! - [`wire`]: every message and skill type, one file per node family, and the typed topics.
//! - cores: [`kinematics`], [`hsm`], [`hand`], [`adaptive`], [`sim`], [`speech`] (each with
//!   its node, a thin adapter to the bus), [`vision`] (the node over `ambidex-vision`),
//!   [`diag`] (the diagnostic node and the bus benchmark).
//! - [`node_kind`]: the trait every node kind implements, below the nodes.
//! - [`cell`]: the kinds of this build, the cell file, embedded and
//!   distributed start-up; [`launch`]: child processes of a launch file.
//! - [`cli`]: the `ambidex` command. [`config`] and [`assets`]: located YAML and asset paths.

pub mod adaptive;
pub mod arm;
pub mod assets;
pub mod bus;
pub mod cell;
pub mod cli;
pub mod config;
pub mod diag;
pub mod hand;
pub mod hsm;
pub mod kinematics;
pub mod launch;
#[cfg(test)]
mod layers;
pub mod node_kind;
pub mod sim;
pub mod speech;
#[cfg(feature = "vision")]
pub mod vision;
pub mod wire;
