//! The serving side of skills: a node answers each goal query with `Accepted`, feedback and one
//! `Done` or `Failed` ([`GoalContext`] is what the handler gets), and signals a goal's handler
//! when its `_cancel` queryable hears a [`CancelRequest`] for it.

use std::collections::HashMap;
use std::future::Future;
use std::marker::PhantomData;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use tokio::sync::watch;
use zenoh::query::Query;

use super::protocol::{too_large, CancelReply, CancelRequest, Skill, SkillFailure, SkillReply, SkillRequest};
use crate::bus::codec::{self, Message};
use crate::bus::keys;
use crate::bus::session::{Bus, BusError};

/// How long a cancelled handler may take to return before it is dropped.
pub const CANCEL_GRACE: Duration = Duration::from_millis(500);

/// How long a goal's caller token may take to be seen before the caller counts as gone.
pub const CALLER_WAIT: Duration = Duration::from_secs(2);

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
    bus: Bus,
    client: String,
    caller: String,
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

    /// The name the client gave itself.
    pub fn client(&self) -> &str {
        &self.client
    }

    /// Resolves when the caller is gone: its session closed or its process died, so that its
    /// session's caller token vanished (or was never seen within `CALLER_WAIT`). Never
    /// resolves while the caller's session lives, nor for a caller that sent no token id.
    pub async fn caller_vanished(&self) {
        if self.caller.is_empty() {
            return std::future::pending().await;
        }
        let key = keys::caller(self.bus.cell(), &self.caller);
        let liveliness = self.bus.session().liveliness();
        let sub = match liveliness.declare_subscriber(&key).history(true).await {
            Ok(s) => s,
            Err(e) => {
                tracing::warn!(skill = S::NAME, error = %e, "cannot follow the caller's liveliness");
                return std::future::pending().await;
            }
        };
        let mut seen = false;
        loop {
            let next = if seen {
                sub.recv_async().await.ok()
            } else {
                match tokio::time::timeout(CALLER_WAIT, sub.recv_async()).await {
                    Ok(s) => s.ok(),
                    Err(_) => None,
                }
            };
            match next {
                Some(sample) if sample.kind() == zenoh::sample::SampleKind::Put => seen = true,
                Some(_) => return,
                None if seen => return std::future::pending().await,
                None => return,
            }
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
    let bus_for_goals = bus.clone();
    let queryable = bus
        .session()
        .declare_queryable(reply_key.clone())
        .callback(move |query: Query| {
            let handler = handler.clone();
            let goals = goals.clone();
            let reply_key = reply_key.clone();
            let node_name = node_name.clone();
            on_query::<S, F, Fut>(query, reply_key, node_name, goals, handler, bus_for_goals.clone());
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
    bus: Bus,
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
        bus,
        client: request.client.clone(),
        caller: request.caller.clone(),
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
