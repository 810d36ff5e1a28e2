//! Presence: which nodes are alive, which skills and topics they offer, and a watcher that
//! turns liveliness tokens appearing and vanishing into events.

use std::collections::BTreeMap;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use serde::Serialize;
use zenoh::handlers::FifoChannelHandler;
use zenoh::sample::{Sample, SampleKind};

use super::keys::{self, TokenKind};
use super::session::{Bus, BusError};

/// A node appeared or vanished.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct PresenceEvent {
    pub event: PresenceKind,
    pub node: String,
    pub t_unix_ns: u64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PresenceKind {
    Appear,
    Vanish,
}

pub(crate) fn unix_ns() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_nanos() as u64).unwrap_or(0)
}

/// Watches the nodes of a cell come and go.
pub struct NodeWatcher {
    inner: zenoh::pubsub::Subscriber<FifoChannelHandler<Sample>>,
}

impl NodeWatcher {
    /// Starts watching; nodes alive now are reported first as `appear`.
    pub async fn new(bus: &Bus) -> Result<Self, BusError> {
        let inner = bus
            .session()
            .liveliness()
            .declare_subscriber(keys::all_alive(bus.cell()))
            .history(true)
            .await
            .map_err(BusError::zenoh)?;
        Ok(NodeWatcher { inner })
    }

    /// The next appear or vanish event; `None` when the session closed.
    pub async fn next(&self) -> Option<PresenceEvent> {
        loop {
            let sample = self.inner.recv_async().await.ok()?;
            let t_unix_ns = unix_ns();
            let Some((_, node, TokenKind::Alive)) = keys::parse_token(sample.key_expr().as_str()) else {
                continue;
            };
            let event = match sample.kind() {
                SampleKind::Put => PresenceKind::Appear,
                SampleKind::Delete => PresenceKind::Vanish,
            };
            return Some(PresenceEvent { event, node, t_unix_ns });
        }
    }
}

/// A live node and what it offers.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct NodeInfo {
    pub node: String,
    pub alive: bool,
    pub skills: Vec<String>,
    pub topics: Vec<String>,
}

/// Asks the cell which nodes are alive and what they serve and publish.
pub async fn list_nodes(bus: &Bus, timeout: Duration) -> Result<Vec<NodeInfo>, BusError> {
    bus.settle(timeout.min(Duration::from_secs(1))).await;
    let replies = bus
        .session()
        .liveliness()
        .get(keys::all_tokens(bus.cell()))
        .timeout(timeout)
        .await
        .map_err(BusError::zenoh)?;
    let mut nodes: BTreeMap<String, NodeInfo> = BTreeMap::new();
    while let Ok(reply) = replies.recv_async().await {
        let Ok(sample) = reply.result() else { continue };
        let Some((_, node, kind)) = keys::parse_token(sample.key_expr().as_str()) else {
            continue;
        };
        let info = nodes.entry(node.clone()).or_insert_with(|| NodeInfo { node, ..Default::default() });
        match kind {
            TokenKind::Alive => info.alive = true,
            TokenKind::Skill(s) => info.skills.push(s),
            TokenKind::Topic(t) => info.topics.push(t),
        }
    }
    let mut out: Vec<NodeInfo> = nodes.into_values().collect();
    for n in &mut out {
        n.skills.sort();
        n.skills.dedup();
        n.topics.sort();
        n.topics.dedup();
    }
    Ok(out)
}

/// Waits until some node of the cell serves `skill`; false after `timeout`.
pub async fn wait_for_skill(bus: &Bus, skill: &str, timeout: Duration) -> Result<bool, BusError> {
    let sub = bus
        .session()
        .liveliness()
        .declare_subscriber(keys::skill_any_node(bus.cell(), skill))
        .history(true)
        .await
        .map_err(BusError::zenoh)?;
    let found = tokio::time::timeout(timeout, async {
        while let Ok(sample) = sub.recv_async().await {
            if sample.kind() == SampleKind::Put {
                return true;
            }
        }
        false
    })
    .await;
    Ok(found.unwrap_or(false))
}
