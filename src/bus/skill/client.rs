//! The calling side of skills: [`SkillClient`] starts a goal with one query and follows its
//! replies ([`RawGoal`], typed [`Goal`]), with a timeout, a choice of node and cancellation.

use std::marker::PhantomData;
use std::time::{Duration, Instant};

use tokio::sync::mpsc::{unbounded_channel, UnboundedReceiver};
use zenoh::query::{ConsolidationMode, Reply};

use super::protocol::{new_goal_id, too_large, CancelRequest, Skill, SkillError, SkillReply, SkillRequest};
use crate::bus::codec;
use crate::bus::keys;
use crate::bus::session::Bus;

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

/// The replies to a goal's query, in order; the channel closes when the query ends.
type Replies = UnboundedReceiver<Reply>;

/// Sends the goal query. Its replies go to a channel whose sender ignores a reader that has
/// gone (a goal dropped while its server still sends feedback), where zenoh's own handler
/// would log an error for every reply.
async fn query(
    bus: &Bus,
    skill: &str,
    selector: String,
    payload: Vec<u8>,
    timeout: Duration,
) -> Result<Replies, SkillError> {
    let (tx, rx) = unbounded_channel();
    bus.session()
        .get(selector)
        .payload(payload)
        .consolidation(ConsolidationMode::None)
        // Replies travel with the query's QoS: send each at once, unbatched.
        .express(true)
        .timeout(timeout)
        .callback(move |reply| {
            let _ = tx.send(reply);
        })
        .await
        .map_err(|e| SkillError::Bus { skill: skill.into(), reason: e.to_string() })?;
    Ok(rx)
}

/// A goal in flight whose messages are not decoded (tools use it with the registry).
pub struct RawGoal {
    bus: Bus,
    skill: String,
    goal_id: u64,
    node: Option<String>,
    /// The caller asked for whichever node serves the skill.
    any_node: bool,
    replies: Replies,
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
        let caller = self.bus.caller_id().await.unwrap_or_default();
        let request = SkillRequest { goal_id, client: self.name.clone(), goal, caller };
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
                Some(deadline) => match tokio::time::timeout_at(deadline.into(), self.replies.recv()).await {
                    Ok(r) => r,
                    Err(_) => {
                        self.finished = true;
                        self.send_cancel(self.node.clone().as_deref()).await;
                        return Some(Err(SkillError::Timeout {
                            skill: self.skill.clone(),
                            after: self.started.elapsed(),
                        }));
                    }
                },
                None => self.replies.recv().await,
            };
            let Some(reply) = reply else {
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
            None => keys::cancel_any_node(self.bus.cell()),
        };
        let sent = self
            .bus
            .session()
            .get(key)
            .payload(codec::encode(&request))
            .consolidation(ConsolidationMode::None)
            .timeout(Duration::from_secs(2))
            // The acknowledgement is not awaited: the goal's own replies say how it ended.
            .callback(|_| {})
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
