//! A started node, as the cell runner hands it out.

use std::sync::Arc;

use tokio::task::JoinHandle;

use crate::bus::Node;
use crate::node_kind::{NodeExit, Running, StopSender};

/// A started node: stop it with [`NodeHandle::stop`], or wait for its work to end.
pub struct NodeHandle {
    node: Arc<Node>,
    kind: &'static str,
    stop: StopSender,
    /// `None` once the work was awaited to its end.
    work: Option<JoinHandle<anyhow::Result<NodeExit>>>,
}

impl NodeHandle {
    pub(super) fn new(node: Arc<Node>, kind: &'static str, stop: StopSender, work: Running) -> Self {
        NodeHandle { node, kind, stop, work: Some(work.0) }
    }

    /// The node on the bus.
    pub fn node(&self) -> &Arc<Node> {
        &self.node
    }

    /// Its name on the bus.
    pub fn name(&self) -> &str {
        self.node.name()
    }

    /// Its kind.
    pub fn kind(&self) -> &'static str {
        self.kind
    }

    /// Resolves when the node's work ends by itself, with how it ended; the node then leaves
    /// the cell. Cancel-safe: dropping the future leaves the work running.
    pub async fn finished(&mut self) -> anyhow::Result<NodeExit> {
        let Some(work) = self.work.as_mut() else { return Ok(NodeExit::Stopped) };
        let r = work.await;
        self.work = None;
        self.node.shutdown();
        r.map_err(|e| anyhow::anyhow!("node {} panicked: {e}", self.node.name()))?
    }

    /// Asks the node to stop, waits for its work to end, and leaves the cell.
    pub async fn stop(mut self) -> anyhow::Result<NodeExit> {
        self.stop.stop();
        self.finished().await
    }
}
