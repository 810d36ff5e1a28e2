//! The bus: Zenoh sessions, key expressions, typed messages, skills as actions and presence.
//!
//! - [`session`]: opening a session for a cell (`config/zenoh/*.json5`, `--port`, endpoints).
//! - [`keys`]: the key expressions `ambidex/<cell>/<node>/<topic>` and the reserved `_` keys.
//! - [`codec`]: the one versioned binary encoding; [`registry`]: types and skills by name, a
//!   value its callers fill (the wire layer above lists every type of ambidex).
//! - [`topic`]: a typed key; [`pubsub`]: typed publishers and subscribers; [`fragment`]: big
//!   messages in pieces.
//! - [`event`]: the envelope of an event for the statechart.
//! - [`skill`]: long-running actions with goal, feedback, result, cancel and timeout.
//! - [`presence`]: liveliness tokens, the node watcher and `bus list`.
//! - [`node`]: what a node holds: its name, token, topics and skills.
//! - [`clock`]: a clock a simulator leads and the nodes that drive it follow (lockstep).
//!
//! The same node code runs embedded (several nodes sharing one session in one process) and
//! distributed (`ambidex node KIND`, one process each). The bus knows no domain type: message
//! types live in `crate::wire`, above it.

pub mod clock;
pub mod codec;
pub mod event;
pub mod fragment;
pub mod keys;
pub mod node;
pub mod presence;
pub mod pubsub;
pub mod registry;
pub mod session;
pub mod skill;
pub mod topic;

pub use codec::Message;
pub use event::BusEvent;
pub use node::Node;
pub use session::{Bus, BusError, BusOptions};
pub use skill::{
    CallOptions, FailureKind, GoalContext, GoalEvent, Skill, SkillClient, SkillError, SkillFailure,
};
pub use topic::Topic;
