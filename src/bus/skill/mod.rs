//! Skills as actions, over Zenoh queries.
//!
//! A client starts a goal with one query on `ambidex/<cell>/**/_skill/<skill>`; the node that
//! serves the skill answers that query several times: `Accepted` (naming itself), any number of
//! `Feedback`, then one `Done` or `Failed`, and finally drops the query, which ends the
//! reply stream. Because the query is the goal's channel, several goals run at once without
//! any bookkeeping on the client, and a skill that nobody serves ends the stream at once with
//! no reply at all, so the client fails fast instead of waiting.
//!
//! Cancelling sends a `CancelRequest` query to `ambidex/<cell>/**/_cancel`; the serving node
//! signals the goal's [`GoalContext`], and the handler stops. A handler that ignores the
//! signal is dropped after [`CANCEL_GRACE`]. A client-side timeout cancels the goal the same way.
//!
//! The pieces, one file each:
//! - [`protocol`]: the typed [`Skill`] and what travels: [`SkillRequest`], [`SkillReply`],
//!   [`CancelRequest`], [`CancelReply`], the failures ([`FailureKind`], [`SkillFailure`]) and
//!   the client's [`SkillError`], goal ids and the size limit of one skill message.
//! - [`server`]: serving a skill on a node: [`GoalContext`] for the handler, the goals a node
//!   runs and its `_cancel` queryable.
//! - [`client`]: starting goals and following them: [`SkillClient`], [`CallOptions`],
//!   [`RawGoal`] and the typed [`Goal`].

pub mod client;
pub mod protocol;
pub mod server;

pub use client::{CallOptions, Goal, GoalEvent, RawEvent, RawGoal, SkillClient};
pub(crate) use protocol::new_goal_id;
pub use protocol::{
    CancelReply, CancelRequest, FailureKind, Skill, SkillError, SkillFailure, SkillReply, SkillRequest,
};
pub(crate) use server::{serve, serve_cancel, GoalTable};
pub use server::{GoalContext, SkillServer, CANCEL_GRACE};
