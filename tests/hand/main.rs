//! The Shadow hand: the cap-turning cycle, demonstrations, grasps, the hand node, prototypes, the simulated hand, the UKR manifold.
//!
//! One test binary for the area (`cargo test --test hand`); each file below was a binary of
//! its own.

#[path = "../common/mod.rs"]
mod common;
#[path = "../hand_common/mod.rs"]
mod hand_common;

mod cycle;
mod demos;
mod grasp;
mod node;
mod prototypes;
mod sim;
mod ukr;
