//! The skill protocol: the typed [`Skill`], the messages of a goal's query and of a cancel
//! (the `Wire:` types), why a goal fails, what a client sees go wrong, goal ids, and how large
//! one skill message may be.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::bus::codec::{CodecError, Message};
use crate::bus::fragment;

/// A long-running action with typed goal, feedback and result.
pub trait Skill: Send + Sync + 'static {
    /// The skill's name, e.g. `speech.say`: one key chunk, `.` to group.
    const NAME: &'static str;
    type Goal: Message;
    type Feedback: Message;
    type Result: Message;
}

/// Wire: the query payload that starts a goal.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SkillRequest {
    pub goal_id: u64,
    /// Who asks, for logs.
    pub client: String,
    /// The encoded goal message.
    pub goal: Vec<u8>,
    /// The id of the caller's session token (`keys::caller`); empty: none.
    pub caller: String,
}
impl Message for SkillRequest {
    const TYPE_NAME: &'static str = "ambidex.SkillRequest";
    const SCHEMA_VERSION: u16 = 2;
}

/// Why a goal did not produce a result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FailureKind {
    /// The goal could not be decoded or does not make sense.
    BadGoal,
    /// The server refused the goal (busy, not ready, out of limits).
    Rejected,
    /// The skill started and failed.
    Aborted,
    /// The goal was cancelled.
    Cancelled,
}

/// A failure reported by the serving node.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, Error)]
#[error("{kind:?}: {message}")]
pub struct SkillFailure {
    pub kind: FailureKind,
    pub message: String,
}

impl SkillFailure {
    pub fn bad_goal(message: impl Into<String>) -> Self {
        SkillFailure { kind: FailureKind::BadGoal, message: message.into() }
    }
    pub fn rejected(message: impl Into<String>) -> Self {
        SkillFailure { kind: FailureKind::Rejected, message: message.into() }
    }
    pub fn aborted(message: impl Into<String>) -> Self {
        SkillFailure { kind: FailureKind::Aborted, message: message.into() }
    }
    pub fn cancelled() -> Self {
        SkillFailure { kind: FailureKind::Cancelled, message: "cancelled by the client".into() }
    }
}

/// Wire: one reply to a goal query.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum SkillReply {
    Accepted { goal_id: u64, node: String },
    Feedback { goal_id: u64, payload: Vec<u8> },
    Done { goal_id: u64, payload: Vec<u8> },
    Failed { goal_id: u64, failure: SkillFailure },
}
impl Message for SkillReply {
    const TYPE_NAME: &'static str = "ambidex.SkillReply";
}

/// Wire: cancel a goal, sent to every node's `_cancel` queryable.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CancelRequest {
    pub goal_id: u64,
}
impl Message for CancelRequest {
    const TYPE_NAME: &'static str = "ambidex.CancelRequest";
}
/// Wire: the answer of the node that ran the goal.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CancelReply {
    pub goal_id: u64,
    pub node: String,
}
impl Message for CancelReply {
    const TYPE_NAME: &'static str = "ambidex.CancelReply";
}

/// What can go wrong on the client side of a skill call.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SkillError {
    #[error("no node of cell `{cell}` serves the skill `{skill}`")]
    NoServer { cell: String, skill: String },
    #[error("skill `{skill}` timed out after {after:?} (the goal was cancelled)")]
    Timeout { skill: String, after: Duration },
    #[error("skill `{skill}` on node `{node}` failed: {failure}")]
    Failed { skill: String, node: String, failure: SkillFailure },
    #[error("node `{node}` stopped answering before skill `{skill}` finished (it vanished or closed)")]
    ServerVanished { skill: String, node: String },
    #[error("skill `{skill}`: undecodable reply: {error}")]
    Codec { skill: String, error: CodecError },
    #[error("skill `{skill}`: {reason}")]
    Bus { skill: String, reason: String },
}

impl SkillError {
    /// A short machine-readable name of the failure (`no_server`, `timeout`, `bad_goal`,
    /// `rejected`, `aborted`, `cancelled`, `server_vanished`, `codec`, `bus`), for JSON output
    /// and statechart guards on `error.invoke.ID`.
    pub fn kind(&self) -> &'static str {
        match self {
            SkillError::NoServer { .. } => "no_server",
            SkillError::Timeout { .. } => "timeout",
            SkillError::Failed { failure, .. } => match failure.kind {
                FailureKind::BadGoal => "bad_goal",
                FailureKind::Rejected => "rejected",
                FailureKind::Aborted => "aborted",
                FailureKind::Cancelled => "cancelled",
            },
            SkillError::ServerVanished { .. } => "server_vanished",
            SkillError::Codec { .. } => "codec",
            SkillError::Bus { .. } => "bus",
        }
    }

    /// Whether the goal ended because it was cancelled.
    pub fn is_cancelled(&self) -> bool {
        matches!(self, SkillError::Failed { failure, .. } if failure.kind == FailureKind::Cancelled)
    }
}

pub(crate) fn new_goal_id() -> u64 {
    static COUNTER: AtomicU64 = AtomicU64::new(1);
    static BASE: std::sync::OnceLock<u64> = std::sync::OnceLock::new();
    let base = *BASE.get_or_init(|| {
        let t = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(0);
        // Process id and start time: unique across the processes of a cell.
        (t ^ ((std::process::id() as u64) << 40)).rotate_left(17)
    });
    base.wrapping_add(COUNTER.fetch_add(1, Ordering::Relaxed).wrapping_mul(0x9e37_79b9_7f4a_7c15))
}

/// Room a goal, feedback or result leaves for the reply envelope in one bus message.
const ENVELOPE_ROOM: usize = 256;

/// Why a goal, feedback or result of `len` encoded bytes cannot travel, if it cannot: a skill
/// message is one Zenoh message, at most [`fragment::MAX_PAYLOAD`] bytes with its envelope.
pub(super) fn too_large(what: &str, type_name: Option<&str>, len: usize) -> Option<String> {
    let limit = fragment::MAX_PAYLOAD - ENVELOPE_ROOM;
    let type_name = type_name.map(|t| format!(" (`{t}`)")).unwrap_or_default();
    (len > limit)
        .then(|| format!("the {what}{type_name} is {len} bytes; a skill message carries at most {limit}"))
}
