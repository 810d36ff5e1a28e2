//! The one abstraction every node kind implements.
//!
//! A kind has a name (`KIND`), typed settings read from the cell file (serde), command-line
//! flags that override them, a `load` that does everything that can fail before the node
//! joins the bus (files read and checked), and a `start` that declares its skills and topics
//! on a [`Node`] and starts its work. Opening the bus, announcing the node once `start`
//! returns, waiting for a stop and shutting down are written once, in `crate::cell` (which
//! lists the kinds of this build) and the command line. The trait sits below the nodes and the
//! cell sits above them, so that no node depends on the list of kinds.

use std::fmt::Debug;
use std::future::Future;
use std::path::PathBuf;
use std::sync::Arc;

use serde::de::DeserializeOwned;
use tokio::sync::watch;
use tokio::task::JoinHandle;

use crate::bus::Node;

/// A kind of node: what a cell file's `kind:` and `ambidex node KIND` name.
pub trait NodeKind: 'static {
    /// The kind's name in cell files and on the command line (`hand`).
    const KIND: &'static str;
    /// One line for `ambidex node --help`.
    const ABOUT: &'static str;
    /// The `settings:` of a node entry in the cell file. Every field has a default.
    type Settings: DeserializeOwned + Default + Clone + Debug + Send + Sync + 'static;
    /// The flags of `ambidex node KIND`; those given override the cell file's settings.
    type Args: clap::Args + Clone + Debug + Send + 'static;
    /// What [`NodeKind::load`] read, ready to start.
    type Loaded: Send + 'static;

    /// Applies the flags that were given.
    fn apply_args(args: Self::Args, settings: &mut Self::Settings);

    /// The node's name on the bus when the cell file and the command line give none.
    fn default_name(_settings: &Self::Settings) -> String {
        Self::KIND.to_string()
    }

    /// Reads and checks everything the node needs, before it joins the bus; errors name the
    /// file and the reason.
    fn load(settings: &Self::Settings, env: &NodeEnv) -> anyhow::Result<Self::Loaded>;

    /// Declares the node's skills, topics and subscriptions on `node` and starts its work.
    /// The node is announced when this returns; it runs until `stop` fires or its work ends.
    fn start(
        node: Arc<Node>,
        loaded: Self::Loaded,
        stop: StopSignal,
    ) -> impl Future<Output = anyhow::Result<Running>> + Send;
}

/// What every node is given besides its settings.
#[derive(Debug, Clone)]
pub struct NodeEnv {
    /// The asset root that relative paths are resolved against (`crate::assets`).
    pub root: PathBuf,
}

impl NodeEnv {
    /// The environment of this process (`AMBIDEX_ROOT`, else the current directory).
    pub fn from_process() -> Self {
        NodeEnv { root: crate::assets::root() }
    }

    /// `path` resolved against the root, unless absolute or a file that exists from the
    /// current directory (the rule of [`crate::assets::resolve`]: `node hsm --chart my.yaml`
    /// takes the user's file).
    pub fn resolve(&self, path: &std::path::Path) -> PathBuf {
        if path.is_absolute() || path.exists() {
            path.to_path_buf()
        } else {
            self.root.join(path)
        }
    }
}

/// Fires once when the node is asked to stop. Clones share the signal.
#[derive(Debug, Clone)]
pub struct StopSignal(watch::Receiver<bool>);

/// The sending side of a [`StopSignal`].
#[derive(Debug)]
pub struct StopSender(watch::Sender<bool>);

/// A new stop signal and its sender.
pub fn stop_signal() -> (StopSender, StopSignal) {
    let (tx, rx) = watch::channel(false);
    (StopSender(tx), StopSignal(rx))
}

impl StopSender {
    /// Asks every holder of the signal to stop.
    pub fn stop(&self) {
        let _ = self.0.send(true);
    }
}

impl StopSignal {
    /// Resolves once the node is asked to stop (or its sender is gone).
    pub async fn wait(&self) {
        let mut rx = self.0.clone();
        let _ = rx.wait_for(|s| *s).await;
    }

    /// Whether the node was asked to stop.
    pub fn is_set(&self) -> bool {
        *self.0.borrow()
    }
}

/// How a node's work ended.
#[derive(Debug, Clone, PartialEq)]
pub enum NodeExit {
    /// It was asked to stop.
    Stopped,
    /// Its work came to an end by itself (a chart reached a final state, a video ended),
    /// with the process exit code it asks for and a summary for the command line.
    Finished { code: i32, summary: Option<serde_json::Value> },
}

/// A node's work in progress.
pub struct Running(pub(crate) JoinHandle<anyhow::Result<NodeExit>>);

impl Running {
    /// Work that runs until the node is asked to stop: a server whose skills and topics were
    /// declared in `start`.
    pub fn until_stopped(stop: StopSignal) -> Running {
        Running(tokio::spawn(async move {
            stop.wait().await;
            Ok(NodeExit::Stopped)
        }))
    }

    /// Work of its own, which watches the stop signal itself.
    pub fn task(work: impl Future<Output = anyhow::Result<NodeExit>> + Send + 'static) -> Running {
        Running(tokio::spawn(work))
    }
}
