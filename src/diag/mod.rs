//! The diagnostic node (`ambidex node diag`): `bus.echo`, `bus.count` and `bus.stream`, and
//! `ambidex bus bench`, which measures the bus against it.

pub mod bench;
pub mod node;

pub use node::DiagNode;
