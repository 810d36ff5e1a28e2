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

use std::collections::HashMap;
use std::future::Future;
use std::marker::PhantomData;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use thiserror::Error;
use tokio::sync::watch;
use zenoh::handlers::FifoChannelHandler;
use zenoh::query::{ConsolidationMode, Query, Reply};

use super::codec::{self, CodecError, Message};
use super::fragment;
use super::keys;
use super::session::{Bus, BusError};

/// How long a cancelled handler may take to return before it is dropped.
pub const CANCEL_GRACE: Duration = Duration::from_millis(500);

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
}
impl Message for SkillRequest {
    const TYPE_NAME: &'static str = "ambidex.SkillRequest";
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

// ---------------------------------------------------------------------------------------------
// Server side

/// The running goals of one node, so that its `_cancel` queryable can reach them.
#[derive(Default)]
pub(crate) struct GoalTable {
    running: Mutex<HashMap<u64, watch::Sender<bool>>>,
}

impl GoalTable {
    fn insert(&self, goal_id: u64) -> watch::Receiver<bool> {
        let (tx, rx) = watch::channel(false);
        if let Ok(mut map) = self.running.lock() {
            map.insert(goal_id, tx);
        }
        rx
    }
    fn remove(&self, goal_id: u64) {
        if let Ok(mut map) = self.running.lock() {
            map.remove(&goal_id);
        }
    }
    /// Signals a goal; true when it runs here.
    pub(crate) fn cancel(&self, goal_id: u64) -> bool {
        match self.running.lock() {
            Ok(map) => map.get(&goal_id).map(|tx| tx.send(true).is_ok()).is_some(),
            Err(_) => false,
        }
    }
    /// Signals every goal (the node is shutting down).
    pub(crate) fn cancel_all(&self) {
        if let Ok(map) = self.running.lock() {
            for tx in map.values() {
                let _ = tx.send(true);
            }
        }
    }
}

/// What a skill handler gets besides its goal: feedback and cancellation.
pub struct GoalContext<S: Skill> {
    query: Arc<Query>,
    reply_key: zenoh::key_expr::KeyExpr<'static>,
    goal_id: u64,
    cancel: watch::Receiver<bool>,
    _skill: PhantomData<S>,
}

impl<S: Skill> GoalContext<S> {
    /// The goal's id, unique in the cell.
    pub fn goal_id(&self) -> u64 {
        self.goal_id
    }

    /// Streams one feedback message to the client.
    pub async fn feedback(&self, feedback: &S::Feedback) {
        let payload = codec::encode(feedback);
        if let Some(why) = too_large("feedback", Some(<S::Feedback as Message>::TYPE_NAME), payload.len()) {
            tracing::error!(skill = S::NAME, "feedback not sent: {why}");
            return;
        }
        let reply = SkillReply::Feedback { goal_id: self.goal_id, payload };
        if let Err(e) = self.query.reply(self.reply_key.clone(), codec::encode(&reply)).await {
            tracing::debug!(skill = S::NAME, error = %e, "feedback not delivered");
        }
    }

    /// Whether the client asked to cancel.
    pub fn is_cancelled(&self) -> bool {
        *self.cancel.borrow()
    }

    /// Runs blocking work `f` (motor loops, solvers) on a thread of the blocking pool: `f` gets
    /// a cancel flag, set when the client cancels, and a sink whose messages are streamed as
    /// feedback while it runs. Returns what `f` returns; a panic in `f` is an `Aborted` failure.
    pub async fn run_blocking<R, F>(&self, f: F) -> Result<R, SkillFailure>
    where
        R: Send + 'static,
        F: FnOnce(&AtomicBool, &mut dyn FnMut(S::Feedback)) -> Result<R, SkillFailure> + Send + 'static,
    {
        let cancel = Arc::new(AtomicBool::new(false));
        let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<S::Feedback>();
        let flag = cancel.clone();
        let mut work = tokio::task::spawn_blocking(move || {
            f(&flag, &mut |fb| {
                let _ = tx.send(fb);
            })
        });
        loop {
            tokio::select! {
                r = &mut work => {
                    while let Ok(fb) = rx.try_recv() {
                        self.feedback(&fb).await;
                    }
                    return r.map_err(|e| SkillFailure::aborted(format!("{}: {e}", S::NAME)))?;
                }
                Some(fb) = rx.recv() => self.feedback(&fb).await,
                _ = self.cancelled(), if !cancel.load(Ordering::SeqCst) => cancel.store(true, Ordering::SeqCst),
            }
        }
    }

    /// Resolves when the client asks to cancel (never, if it does not).
    pub async fn cancelled(&self) {
        let mut rx = self.cancel.clone();
        if *rx.borrow() {
            return;
        }
        while rx.changed().await.is_ok() {
            if *rx.borrow() {
                return;
            }
        }
        std::future::pending::<()>().await
    }
}

/// A skill being served. Dropping it stops serving (running goals finish).
pub struct SkillServer {
    _queryable: zenoh::query::Queryable<()>,
    _token: zenoh::liveliness::LivelinessToken,
}

pub(crate) async fn serve<S, F, Fut>(
    bus: &Bus,
    node: &str,
    goals: Arc<GoalTable>,
    handler: F,
) -> Result<SkillServer, BusError>
where
    S: Skill,
    F: Fn(S::Goal, GoalContext<S>) -> Fut + Send + Sync + 'static,
    Fut: Future<Output = Result<S::Result, SkillFailure>> + Send + 'static,
{
    keys::check_skill(S::NAME)?;
    let key = keys::skill(bus.cell(), node, S::NAME);
    let reply_key: zenoh::key_expr::KeyExpr<'static> =
        zenoh::key_expr::KeyExpr::new(key.clone()).map_err(BusError::zenoh)?;
    let handler = Arc::new(handler);
    let node_name = node.to_string();
    let queryable = bus
        .session()
        .declare_queryable(reply_key.clone())
        .callback(move |query: Query| {
            let handler = handler.clone();
            let goals = goals.clone();
            let reply_key = reply_key.clone();
            let node_name = node_name.clone();
            on_query::<S, F, Fut>(query, reply_key, node_name, goals, handler);
        })
        .await
        .map_err(BusError::zenoh)?;
    // The token goes out after the queryable, so whoever sees it can call the skill.
    let token = bus.session().liveliness().declare_token(key).await.map_err(BusError::zenoh)?;
    Ok(SkillServer { _queryable: queryable, _token: token })
}

/// Handles one goal query, in zenoh's callback. Decoding, starting the handler and, for a goal
/// that finishes on its first poll, the reply all happen right here: no task, no `Accepted`
/// (the result's key names the node). Only goals that wait go on in a task of their own.
fn on_query<S, F, Fut>(
    query: Query,
    reply_key: zenoh::key_expr::KeyExpr<'static>,
    node: String,
    goals: Arc<GoalTable>,
    handler: Arc<F>,
) where
    S: Skill,
    F: Fn(S::Goal, GoalContext<S>) -> Fut + Send + Sync + 'static,
    Fut: Future<Output = Result<S::Result, SkillFailure>> + Send + 'static,
{
    use zenoh::Wait;
    let query = Arc::new(query);
    let send_now = |reply: SkillReply| {
        if let Err(e) = query.reply(reply_key.clone(), codec::encode(&reply)).wait() {
            tracing::debug!(skill = S::NAME, error = %e, "reply not delivered");
        }
    };
    let request = match query.payload().map(|p| codec::decode::<SkillRequest>(&p.to_bytes())) {
        Some(Ok(r)) => r,
        Some(Err(e)) => {
            tracing::warn!(skill = S::NAME, error = %e, "rejected a malformed skill request");
            let failure = SkillFailure::bad_goal(format!("malformed request: {e}"));
            send_now(SkillReply::Failed { goal_id: 0, failure });
            return;
        }
        None => {
            let failure = SkillFailure::bad_goal("request without payload");
            send_now(SkillReply::Failed { goal_id: 0, failure });
            return;
        }
    };
    let goal_id = request.goal_id;
    let goal = match codec::decode::<S::Goal>(&request.goal) {
        Ok(g) => g,
        Err(e) => {
            tracing::warn!(skill = S::NAME, client = %request.client, error = %e, "rejected a goal");
            send_now(SkillReply::Failed { goal_id, failure: SkillFailure::bad_goal(e.to_string()) });
            return;
        }
    };
    let cancel = goals.insert(goal_id);
    tracing::debug!(skill = S::NAME, goal_id, client = %request.client, "goal started");
    let ctx = GoalContext::<S> {
        query: query.clone(),
        reply_key: reply_key.clone(),
        goal_id,
        cancel: cancel.clone(),
        _skill: PhantomData,
    };
    let mut run = Box::pin(handler(goal, ctx));
    // The first poll happens here with a waker that does nothing: if the handler is not done,
    // the task below polls it again at once, so no wake-up is lost.
    let mut cx = std::task::Context::from_waker(std::task::Waker::noop());
    let outcome = match run.as_mut().poll(&mut cx) {
        std::task::Poll::Ready(outcome) => outcome,
        std::task::Poll::Pending => {
            tokio::spawn(async move {
                let accepted = SkillReply::Accepted { goal_id, node };
                if let Err(e) = query.reply(reply_key.clone(), codec::encode(&accepted)).await {
                    tracing::debug!(skill = S::NAME, error = %e, "reply not delivered");
                }
                let outcome = tokio::select! {
                    r = &mut run => r,
                    _ = wait_cancelled_then_grace(cancel) => {
                        tracing::warn!(skill = S::NAME, goal_id, "handler ignored cancel for {CANCEL_GRACE:?}; dropped it");
                        Err(SkillFailure::cancelled())
                    }
                };
                goals.remove(goal_id);
                if let Err(e) = query.reply(reply_key, codec::encode(&final_reply(goal_id, outcome))).await {
                    tracing::debug!(skill = S::NAME, error = %e, "reply not delivered");
                }
                // Dropping the last reference to the query ends the client's reply stream.
            });
            return;
        }
    };
    goals.remove(goal_id);
    drop(run);
    send_now(final_reply(goal_id, outcome));
}

fn final_reply<R: Message>(goal_id: u64, outcome: Result<R, SkillFailure>) -> SkillReply {
    match outcome {
        Ok(result) => {
            let payload = codec::encode(&result);
            match too_large("result", Some(R::TYPE_NAME), payload.len()) {
                None => SkillReply::Done { goal_id, payload },
                Some(why) => SkillReply::Failed { goal_id, failure: SkillFailure::aborted(why) },
            }
        }
        Err(failure) => SkillReply::Failed { goal_id, failure },
    }
}

/// Room a goal, feedback or result leaves for the reply envelope in one bus message.
const ENVELOPE_ROOM: usize = 256;

/// Why a goal, feedback or result of `len` encoded bytes cannot travel, if it cannot: a skill
/// message is one Zenoh message, at most [`fragment::MAX_PAYLOAD`] bytes with its envelope.
fn too_large(what: &str, type_name: Option<&str>, len: usize) -> Option<String> {
    let limit = fragment::MAX_PAYLOAD - ENVELOPE_ROOM;
    let type_name = type_name.map(|t| format!(" (`{t}`)")).unwrap_or_default();
    (len > limit)
        .then(|| format!("the {what}{type_name} is {len} bytes; a skill message carries at most {limit}"))
}

async fn wait_cancelled_then_grace(mut rx: watch::Receiver<bool>) {
    loop {
        if *rx.borrow() {
            break;
        }
        if rx.changed().await.is_err() {
            std::future::pending::<()>().await;
        }
    }
    tokio::time::sleep(CANCEL_GRACE).await;
}

/// Serves the `_cancel` queryable of a node.
pub(crate) async fn serve_cancel(
    bus: &Bus,
    node: &str,
    goals: Arc<GoalTable>,
) -> Result<zenoh::query::Queryable<()>, BusError> {
    let key = keys::cancel(bus.cell(), node);
    let node = node.to_string();
    let reply_key = key.clone();
    bus.session()
        .declare_queryable(key)
        .callback(move |query: Query| {
            let Some(Ok(req)) = query.payload().map(|p| codec::decode::<CancelRequest>(&p.to_bytes())) else {
                tracing::warn!("ignored a malformed cancel request");
                return;
            };
            if goals.cancel(req.goal_id) {
                let reply = CancelReply { goal_id: req.goal_id, node: node.clone() };
                let key = reply_key.clone();
                tokio::spawn(async move {
                    let _ = query.reply(key, codec::encode(&reply)).await;
                });
            }
        })
        .await
        .map_err(BusError::zenoh)
}

// ---------------------------------------------------------------------------------------------
// Client side

/// Options of one skill call.
#[derive(Debug, Clone, Default)]
pub struct CallOptions {
    /// Cancel the goal and fail with [`SkillError::Timeout`] after this long.
    pub timeout: Option<Duration>,
    /// Ask this node only (e.g. `hand/right`); default: whichever node serves the skill.
    /// When several nodes serve it and none is named, the first to answer runs the goal and
    /// the others are cancelled.
    pub node: Option<String>,
}

impl CallOptions {
    pub fn timeout(timeout: Duration) -> Self {
        CallOptions { timeout: Some(timeout), node: None }
    }
    /// Targets one node.
    pub fn on_node(mut self, node: &str) -> Self {
        self.node = Some(node.to_string());
        self
    }
}

/// Starts goals of skills served anywhere in the cell.
#[derive(Clone)]
pub struct SkillClient {
    bus: Bus,
    name: String,
}

/// One event of a running goal, still encoded.
#[derive(Debug, Clone, PartialEq)]
pub enum RawEvent {
    Feedback(Vec<u8>),
    Done(Vec<u8>),
}

/// Sends the goal query.
async fn query(
    bus: &Bus,
    skill: &str,
    selector: String,
    payload: Vec<u8>,
    timeout: Duration,
) -> Result<FifoChannelHandler<Reply>, SkillError> {
    bus.session()
        .get(selector)
        .payload(payload)
        .consolidation(ConsolidationMode::None)
        // Replies travel with the query's QoS: send each at once, unbatched.
        .express(true)
        .timeout(timeout)
        .await
        .map_err(|e| SkillError::Bus { skill: skill.into(), reason: e.to_string() })
}

/// A goal in flight whose messages are not decoded (tools use it with the registry).
pub struct RawGoal {
    bus: Bus,
    skill: String,
    goal_id: u64,
    node: Option<String>,
    /// The caller asked for whichever node serves the skill.
    any_node: bool,
    replies: FifoChannelHandler<Reply>,
    /// The goal went to the skill's last server by its exact key: the request to send to every
    /// node if that query ends without a single reply, and the query's timeout.
    retry_any_node: Option<(Vec<u8>, Duration)>,
    /// Some reply arrived.
    replied: bool,
    started: Instant,
    deadline: Option<Instant>,
    finished: bool,
}

impl SkillClient {
    /// A client that names itself `name` in the servers' logs.
    pub fn new(bus: &Bus, name: &str) -> Self {
        SkillClient { bus: bus.clone(), name: name.to_string() }
    }

    /// Starts a goal from an already encoded goal message.
    pub async fn start_raw(
        &self,
        skill: &str,
        goal: Vec<u8>,
        options: CallOptions,
    ) -> Result<RawGoal, SkillError> {
        keys::check_skill(skill)
            .map_err(|e| SkillError::Bus { skill: skill.into(), reason: e.to_string() })?;
        if let Some(reason) = too_large("goal", None, goal.len()) {
            return Err(SkillError::Bus { skill: skill.into(), reason });
        }
        let goal_id = new_goal_id();
        let request = SkillRequest { goal_id, client: self.name.clone(), goal };
        // The query outlives the goal's own timeout so that our timeout, which cancels, fires first.
        let query_timeout =
            options.timeout.map(|t| t + Duration::from_secs(5)).unwrap_or(Duration::from_secs(7 * 86_400));
        let started = Instant::now();
        let payload = codec::encode(&request);
        // A goal for any node goes first to the node that served this skill last, by its exact
        // key; if that query gets no reply at all (the node is gone or no longer serves the
        // skill), `next` asks every node.
        let (selector, retry) = match &options.node {
            Some(node) => {
                keys::check_node(node)
                    .map_err(|e| SkillError::Bus { skill: skill.into(), reason: e.to_string() })?;
                (keys::skill(self.bus.cell(), node, skill), None)
            }
            None => match self.bus.last_server(skill) {
                Some(node) => (keys::skill(self.bus.cell(), &node, skill), Some(payload.clone())),
                None => (keys::skill_any_node(self.bus.cell(), skill), None),
            },
        };
        let replies = query(&self.bus, skill, selector, payload, query_timeout).await?;
        Ok(RawGoal {
            bus: self.bus.clone(),
            skill: skill.to_string(),
            goal_id,
            node: None,
            any_node: options.node.is_none(),
            replies,
            retry_any_node: retry.map(|payload| (payload, query_timeout)),
            replied: false,
            started,
            deadline: options.timeout.map(|t| started + t),
            finished: false,
        })
    }

    /// Starts a typed goal.
    pub async fn start<S: Skill>(&self, goal: &S::Goal, options: CallOptions) -> Result<Goal<S>, SkillError> {
        let raw = self.start_raw(S::NAME, codec::encode(goal), options).await?;
        Ok(Goal { raw, _skill: PhantomData })
    }

    /// Starts a goal and waits for its result, ignoring feedback.
    pub async fn call<S: Skill>(
        &self,
        goal: &S::Goal,
        options: CallOptions,
    ) -> Result<S::Result, SkillError> {
        self.start::<S>(goal, options).await?.result().await
    }
}

impl RawGoal {
    /// The goal's id.
    pub fn goal_id(&self) -> u64 {
        self.goal_id
    }

    /// The node that accepted the goal, once it has.
    pub fn node(&self) -> Option<&str> {
        self.node.as_deref()
    }

    /// The next feedback or the result; `Err` when the goal failed, timed out or nobody serves
    /// the skill; `None` after the result has been returned.
    pub async fn next(&mut self) -> Option<Result<RawEvent, SkillError>> {
        if self.finished {
            return None;
        }
        loop {
            let reply = match self.deadline {
                Some(deadline) => {
                    match tokio::time::timeout_at(deadline.into(), self.replies.recv_async()).await {
                        Ok(r) => r,
                        Err(_) => {
                            self.finished = true;
                            self.send_cancel(self.node.clone().as_deref()).await;
                            return Some(Err(SkillError::Timeout {
                                skill: self.skill.clone(),
                                after: self.started.elapsed(),
                            }));
                        }
                    }
                }
                None => self.replies.recv_async().await,
            };
            let Ok(reply) = reply else {
                // The stream ended without a result.
                if !self.replied {
                    if let Some((payload, timeout)) = self.retry_any_node.take() {
                        // Nobody answered at the last server's key: ask every node.
                        self.bus.forget_server(&self.skill);
                        let selector = keys::skill_any_node(self.bus.cell(), &self.skill);
                        match query(&self.bus, &self.skill, selector, payload, timeout).await {
                            Ok(replies) => {
                                self.replies = replies;
                                continue;
                            }
                            Err(e) => {
                                self.finished = true;
                                return Some(Err(e));
                            }
                        }
                    }
                }
                if self.any_node {
                    self.bus.forget_server(&self.skill);
                }
                self.finished = true;
                return Some(Err(match &self.node {
                    None => SkillError::NoServer { cell: self.bus.cell().into(), skill: self.skill.clone() },
                    Some(node) => {
                        SkillError::ServerVanished { skill: self.skill.clone(), node: node.clone() }
                    }
                }));
            };
            self.replied = true;
            let sample = match reply.result() {
                Ok(sample) => sample,
                Err(e) => {
                    tracing::debug!(skill = %self.skill, "error reply: {:?}", e.payload().to_bytes());
                    continue;
                }
            };
            let msg = match codec::decode::<SkillReply>(&sample.payload().to_bytes()) {
                Ok(m) => m,
                Err(error) => {
                    self.finished = true;
                    return Some(Err(SkillError::Codec { skill: self.skill.clone(), error }));
                }
            };
            match msg {
                SkillReply::Accepted { goal_id, node } if goal_id == self.goal_id => {
                    match &self.node {
                        None => {
                            if self.any_node {
                                self.bus.remember_server(&self.skill, &node);
                            }
                            self.node = Some(node)
                        }
                        Some(first) if *first != node => {
                            // A second server took the same goal: the first one keeps it.
                            tracing::warn!(skill = %self.skill, first = %first, second = %node, "skill served twice; cancelling the second");
                            self.send_cancel(Some(&node)).await;
                        }
                        Some(_) => {}
                    }
                }
                SkillReply::Feedback { goal_id, payload } if goal_id == self.goal_id => {
                    if self.node.as_deref().is_some_and(|n| n != node_of_key(sample.key_expr().as_str())) {
                        continue;
                    }
                    return Some(Ok(RawEvent::Feedback(payload)));
                }
                SkillReply::Done { goal_id, payload } if goal_id == self.goal_id => {
                    let from = node_of_key(sample.key_expr().as_str());
                    if self.node.as_deref().is_some_and(|n| n != from) {
                        continue;
                    }
                    self.finished = true;
                    if self.any_node {
                        self.bus.remember_server(&self.skill, &from);
                    }
                    self.node = Some(from);
                    return Some(Ok(RawEvent::Done(payload)));
                }
                SkillReply::Failed { goal_id, failure } if goal_id == self.goal_id || goal_id == 0 => {
                    let from = node_of_key(sample.key_expr().as_str());
                    if self.node.as_deref().is_some_and(|n| n != from) {
                        // The end of a duplicate server's goal, which we cancelled.
                        continue;
                    }
                    self.finished = true;
                    let node = from;
                    return Some(Err(SkillError::Failed { skill: self.skill.clone(), node, failure }));
                }
                _ => continue,
            }
        }
    }

    /// Waits for the result, skipping feedback.
    pub async fn result(mut self) -> Result<Vec<u8>, SkillError> {
        while let Some(event) = self.next().await {
            match event? {
                RawEvent::Feedback(_) => continue,
                RawEvent::Done(payload) => return Ok(payload),
            }
        }
        Err(SkillError::Bus { skill: self.skill.clone(), reason: "result already taken".into() })
    }

    /// Asks the serving node to cancel; the goal then ends with a `Cancelled` failure,
    /// which [`RawGoal::next`] returns.
    pub async fn cancel(&self) {
        self.send_cancel(self.node.as_deref()).await;
    }

    /// Cancels on `node`, or on every node when it is not known yet.
    async fn send_cancel(&self, node: Option<&str>) {
        let request = CancelRequest { goal_id: self.goal_id };
        let key = match node {
            Some(node) => keys::cancel(self.bus.cell(), node),
            None => format!("ambidex/{}/**/_cancel", self.bus.cell()),
        };
        let sent = self
            .bus
            .session()
            .get(key)
            .payload(codec::encode(&request))
            .consolidation(ConsolidationMode::None)
            .timeout(Duration::from_secs(2))
            .await;
        if let Err(e) = sent {
            tracing::warn!(skill = %self.skill, error = %e, "could not send cancel");
        }
    }
}

fn node_of_key(key: &str) -> String {
    keys::parse_token(key).map(|(_, node, _)| node).unwrap_or_else(|| key.to_string())
}

/// A typed goal in flight.
pub struct Goal<S: Skill> {
    raw: RawGoal,
    _skill: PhantomData<S>,
}

/// One typed event of a running goal.
pub enum GoalEvent<S: Skill> {
    Feedback(S::Feedback),
    Done(S::Result),
}

impl<S: Skill> std::fmt::Debug for GoalEvent<S>
where
    S::Feedback: std::fmt::Debug,
    S::Result: std::fmt::Debug,
{
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GoalEvent::Feedback(x) => f.debug_tuple("Feedback").field(x).finish(),
            GoalEvent::Done(x) => f.debug_tuple("Done").field(x).finish(),
        }
    }
}

impl<S: Skill> Goal<S> {
    pub fn goal_id(&self) -> u64 {
        self.raw.goal_id
    }
    pub fn node(&self) -> Option<&str> {
        self.raw.node()
    }

    /// The next feedback or the result (see [`RawGoal::next`]).
    pub async fn next(&mut self) -> Option<Result<GoalEvent<S>, SkillError>> {
        let skill = S::NAME.to_string();
        Some(match self.raw.next().await? {
            Ok(RawEvent::Feedback(p)) => codec::decode::<S::Feedback>(&p)
                .map(GoalEvent::Feedback)
                .map_err(|error| SkillError::Codec { skill, error }),
            Ok(RawEvent::Done(p)) => codec::decode::<S::Result>(&p)
                .map(GoalEvent::Done)
                .map_err(|error| SkillError::Codec { skill, error }),
            Err(e) => Err(e),
        })
    }

    /// Waits for the result, skipping feedback.
    pub async fn result(self) -> Result<S::Result, SkillError> {
        let payload = self.raw.result().await?;
        codec::decode::<S::Result>(&payload)
            .map_err(|error| SkillError::Codec { skill: S::NAME.into(), error })
    }

    /// Asks the serving node to cancel.
    pub async fn cancel(&self) {
        self.raw.cancel().await
    }
}
