//! ambidex: orchestration of a bimanual, dexterous robot.
//!
//! A central statechart drives distributed nodes over Zenoh. The modules mirror the design:
//! [`bus`] (Zenoh sessions, typed messages, skills, presence), [`speech`] (text to speech),
//! [`config`] (the cell file), [`cell`] (running nodes embedded or one per process),
//! [`launch`] (child processes of a launch file), and [`cli`] (the `ambidex` command).

pub mod adaptive;
pub mod bus;
pub mod cell;
pub mod cli;
pub mod config;
pub mod hand;
pub mod hsm;
pub mod kinematics;
pub mod launch;
pub mod sim;
pub mod speech;
#[cfg(feature = "vision")]
pub mod vision;
