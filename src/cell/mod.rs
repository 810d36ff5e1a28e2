//! Running the nodes of a cell: one node (distributed mode, `ambidex node KIND`) or all of a
//! cell file's nodes in one process (embedded mode, `ambidex demo`), with the same node code.
//!
//! - `crate::node_kind`: the [`NodeKind`] trait every kind implements (below the nodes);
//!   [`handle`]: the running [`NodeHandle`] a start returns.
//! - [`kinds`]: the list of kinds of this build (adding a kind is one line there).
//! - [`file`]: the cell file, each node with its kind's typed settings.

pub mod demo;
pub mod file;
pub mod handle;
pub mod kinds;

use std::sync::Arc;

pub use crate::node_kind::{stop_signal, NodeEnv, NodeExit, NodeKind, Running, StopSignal};
pub use file::{CellConfig, NodeSpec};
pub use handle::NodeHandle;
pub use kinds::{AnySettings, NodeCommand, KINDS};

use crate::bus::{Bus, Node};

/// Loads the node of kind `K` (before it joins, so that file errors come first), joins the
/// cell as `name`, starts it and announces it.
pub async fn start_kind<K: NodeKind>(
    bus: &Bus,
    name: &str,
    settings: &K::Settings,
    env: &NodeEnv,
) -> anyhow::Result<NodeHandle> {
    let loaded = K::load(settings, env)?;
    let node: Arc<Node> = Node::join(bus, name).await?;
    let (stop_tx, stop) = stop_signal();
    let work = match K::start(node.clone(), loaded, stop).await {
        Ok(w) => w,
        Err(e) => {
            node.shutdown();
            return Err(e);
        }
    };
    // Announced once its skills and topics are declared, so that whoever sees it appear can
    // talk to it at once.
    node.announce().await?;
    tracing::info!(node = %node.name(), kind = K::KIND, "node up");
    Ok(NodeHandle::new(node, K::KIND, stop_tx, work))
}

/// Starts the node `spec` on `bus`.
pub async fn start_node(bus: &Bus, spec: &NodeSpec, env: &NodeEnv) -> anyhow::Result<NodeHandle> {
    kinds::load_and_start(bus, &spec.name(), &spec.settings, env).await
}

/// Starts every node of the cell in this process (embedded mode), sharing one session, in
/// the order of the cell file. If one fails to start, those already started are stopped.
pub async fn start_all(bus: &Bus, cell: &CellConfig, env: &NodeEnv) -> anyhow::Result<Vec<NodeHandle>> {
    let mut nodes = Vec::new();
    for (i, spec) in cell.nodes.iter().enumerate() {
        match start_node(bus, spec, env).await {
            Ok(h) => nodes.push(h),
            Err(e) => {
                stop_all(nodes).await;
                return Err(e.context(format!(
                    "{}: nodes[{i}] ({} `{}`) did not start",
                    cell.source.display(),
                    spec.kind(),
                    spec.name()
                )));
            }
        }
    }
    Ok(nodes)
}

/// Stops nodes in the reverse order of their start.
pub async fn stop_all(nodes: Vec<NodeHandle>) {
    for n in nodes.into_iter().rev() {
        let name = n.name().to_string();
        if let Err(e) = n.stop().await {
            tracing::warn!(node = %name, error = %e, "node ended with an error");
        }
    }
}

/// Resolves on Ctrl-C or SIGTERM.
pub async fn shutdown_signal() {
    let ctrl_c = tokio::signal::ctrl_c();
    #[cfg(unix)]
    {
        let mut term = match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(t) => t,
            Err(_) => {
                let _ = ctrl_c.await;
                return;
            }
        };
        tokio::select! {
            _ = ctrl_c => {}
            _ = term.recv() => {}
        }
    }
    #[cfg(not(unix))]
    {
        let _ = ctrl_c.await;
    }
}
