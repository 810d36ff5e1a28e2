//! Opening a Zenoh session for a cell: configuration files, defaults and overrides.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use thiserror::Error;

use super::keys;

/// The loopback peer configuration (`config/zenoh/peer.json5`), built in so that the binary
/// works from any directory.
pub const DEFAULT_PEER_JSON5: &str = include_str!("../../config/zenoh/peer.json5");
/// The well-known port of the default peer configuration.
pub const DEFAULT_PORT: u16 = 7447;

/// How to join the bus. Every field has a default that works on one machine.
#[derive(Debug, Clone, Default)]
pub struct BusOptions {
    /// Cell name, the second chunk of every key (`ambidex/<cell>/...`). Default `lab`.
    pub cell: Option<String>,
    /// A Zenoh JSON5 configuration file; default: the built-in loopback peer.
    pub zenoh_config: Option<PathBuf>,
    /// Replace the well-known port 7447 of the loopback peer configuration.
    pub port: Option<u16>,
    /// Replace the listen endpoints (e.g. `tcp/127.0.0.1:7500`).
    pub listen: Vec<String>,
    /// Replace the connect endpoints.
    pub connect: Vec<String>,
}

impl BusOptions {
    /// Options from the environment: `AMBIDEX_CELL`, `AMBIDEX_ZENOH_CONFIG`, `AMBIDEX_PORT`,
    /// `AMBIDEX_LISTEN`, `AMBIDEX_CONNECT` (comma-separated endpoints).
    pub fn from_env() -> Self {
        let list = |name: &str| -> Vec<String> {
            std::env::var(name)
                .ok()
                .map(|v| v.split(',').map(str::trim).filter(|s| !s.is_empty()).map(String::from).collect())
                .unwrap_or_default()
        };
        BusOptions {
            cell: std::env::var("AMBIDEX_CELL").ok().filter(|s| !s.is_empty()),
            zenoh_config: std::env::var_os("AMBIDEX_ZENOH_CONFIG").map(PathBuf::from),
            port: std::env::var("AMBIDEX_PORT").ok().and_then(|p| p.parse().ok()),
            listen: list("AMBIDEX_LISTEN"),
            connect: list("AMBIDEX_CONNECT"),
        }
    }

    /// A loopback peer on its own well-known port, for tests that run side by side.
    pub fn loopback(cell: &str, port: u16) -> Self {
        BusOptions { cell: Some(cell.to_string()), port: Some(port), ..Default::default() }
    }

    /// The cell name, `lab` by default.
    pub fn cell(&self) -> &str {
        self.cell.as_deref().unwrap_or("lab")
    }

    /// The Zenoh configuration these options describe, before the cell-port scheme
    /// (see `config/zenoh/peer.json5`) fills in endpoints the user did not set.
    pub fn zenoh_config(&self) -> Result<zenoh::Config, BusError> {
        let mut config = match &self.zenoh_config {
            Some(path) => load_zenoh_config(path)?,
            None => zenoh::Config::from_json5(DEFAULT_PEER_JSON5).map_err(|e| BusError::Config {
                path: "<built-in peer.json5>".into(),
                reason: e.to_string(),
            })?,
        };
        if !self.listen.is_empty() {
            set_endpoints(&mut config, "listen/endpoints", &self.listen)?;
        }
        if !self.connect.is_empty() {
            set_endpoints(&mut config, "connect/endpoints", &self.connect)?;
        }
        Ok(config)
    }

    /// The cell port, when the endpoints are left to ambidex.
    fn scheme_port(&self, config: &zenoh::Config) -> Option<u16> {
        if !self.listen.is_empty() || !self.connect.is_empty() {
            return None;
        }
        let default = zenoh::Config::default();
        let untouched = |key: &str| config.get_json(key).ok() == default.get_json(key).ok();
        (untouched("listen/endpoints") && untouched("connect/endpoints"))
            .then(|| self.port.unwrap_or(DEFAULT_PORT))
    }
}

fn set_endpoints(config: &mut zenoh::Config, key: &str, endpoints: &[String]) -> Result<(), BusError> {
    let json = serde_json::to_string(endpoints).unwrap_or_default();
    config
        .insert_json5(key, &json)
        .map_err(|e| BusError::Config { path: format!("endpoints {key} = {json}"), reason: e.to_string() })
}

fn port_is_free(port: u16) -> bool {
    std::net::TcpListener::bind(("127.0.0.1", port)).is_ok()
}

fn load_zenoh_config(path: &Path) -> Result<zenoh::Config, BusError> {
    if !path.exists() {
        return Err(BusError::Config {
            path: path.display().to_string(),
            reason: "no such file (the shipped ones are in config/zenoh/)".into(),
        });
    }
    zenoh::Config::from_file(path)
        .map_err(|e| BusError::Config { path: path.display().to_string(), reason: e.to_string() })
}

/// Errors of the bus layer.
#[derive(Debug, Error)]
pub enum BusError {
    #[error("zenoh configuration {path}: {reason}")]
    Config { path: String, reason: String },
    #[error("could not open the zenoh session: {0}")]
    Open(String),
    #[error(transparent)]
    Name(#[from] keys::NameError),
    #[error("zenoh: {0}")]
    Zenoh(String),
}

impl BusError {
    pub(crate) fn zenoh(e: impl std::fmt::Display) -> Self {
        BusError::Zenoh(e.to_string())
    }
}

/// An open Zenoh session bound to a cell. Cheap to clone: clones share the session.
#[derive(Clone)]
pub struct Bus {
    session: zenoh::Session,
    cell: String,
    /// The node that last served each skill, so that the next call asks it by its exact key
    /// (a wildcard query costs Zenoh a route computation each time). See `skill/client.rs`.
    pub(crate) skill_servers: Arc<Mutex<HashMap<String, String>>>,
    /// This session's caller token (`keys::caller`), declared with the first goal it sends:
    /// a skill's server sees the caller vanish when it goes.
    caller: Arc<tokio::sync::OnceCell<Option<(String, zenoh::liveliness::LivelinessToken)>>>,
}

impl Bus {
    /// The id of this session's caller token, declared on first use (`None` if it could not
    /// be declared: servers then cannot see this caller vanish).
    pub(crate) async fn caller_id(&self) -> Option<String> {
        let held = self
            .caller
            .get_or_init(|| async {
                let id = self.session.zid().to_string();
                match self.session.liveliness().declare_token(keys::caller(&self.cell, &id)).await {
                    Ok(token) => Some((id, token)),
                    Err(e) => {
                        tracing::warn!(error = %e, "no caller token: servers cannot see this session vanish");
                        None
                    }
                }
            })
            .await;
        held.as_ref().map(|(id, _)| id.clone())
    }

    /// Opens a session as the options say.
    pub async fn open(options: &BusOptions) -> Result<Bus, BusError> {
        let cell = options.cell().to_string();
        keys::check_cell(&cell)?;
        let mut config = options.zenoh_config()?;
        let open = |config: zenoh::Config| async move {
            zenoh::open(config).await.map_err(|e| BusError::Open(e.to_string()))
        };
        let Some(port) = options.scheme_port(&config) else {
            return Ok(Bus::new(open(config).await?, cell));
        };
        let cell_port = [format!("tcp/127.0.0.1:{port}")];
        if port_is_free(port) {
            let mut first = config.clone();
            set_endpoints(&mut first, "listen/endpoints", &cell_port)?;
            set_endpoints(&mut first, "connect/endpoints", &[])?;
            // Fail rather than run without the cell port, so that we can join instead.
            first.insert_json5("listen/exit_on_failure", "true").map_err(|e| BusError::Config {
                path: "listen/exit_on_failure".into(),
                reason: e.to_string(),
            })?;
            match open(first).await {
                Ok(session) => {
                    tracing::debug!(port, "first process of the cell: listening on its port");
                    return Ok(Bus::new(session, cell));
                }
                // Another process took the port between the probe and the bind: join it.
                Err(e) => tracing::debug!(port, error = %e, "lost the race for the cell port"),
            }
        }
        set_endpoints(&mut config, "listen/endpoints", &["tcp/127.0.0.1:0".to_string()])?;
        set_endpoints(&mut config, "connect/endpoints", &cell_port)?;
        Ok(Bus::new(open(config).await?, cell))
    }

    fn new(session: zenoh::Session, cell: String) -> Bus {
        Bus { session, cell, skill_servers: Arc::default(), caller: Arc::default() }
    }

    /// The node that served `skill` last, if it is remembered.
    pub(crate) fn last_server(&self, skill: &str) -> Option<String> {
        self.skill_servers.lock().ok()?.get(skill).cloned()
    }

    pub(crate) fn remember_server(&self, skill: &str, node: &str) {
        if let Ok(mut map) = self.skill_servers.lock() {
            if map.get(skill).map(String::as_str) != Some(node) {
                map.insert(skill.to_string(), node.to_string());
            }
        }
    }

    pub(crate) fn forget_server(&self, skill: &str) {
        if let Ok(mut map) = self.skill_servers.lock() {
            map.remove(skill);
        }
    }

    /// The cell this bus is bound to.
    pub fn cell(&self) -> &str {
        &self.cell
    }

    /// The underlying Zenoh session, for what the typed layer does not cover.
    pub fn session(&self) -> &zenoh::Session {
        &self.session
    }

    /// Waits until this session's set of peers stops growing (at most `max`). A fresh process
    /// learns about most peers of its cell by gossip just after it opened; one-shot queries
    /// (`bus list`) wait for that so that they see everyone.
    pub async fn settle(&self, max: std::time::Duration) {
        let deadline = tokio::time::Instant::now() + max;
        let mut last = usize::MAX;
        let mut stable = 0;
        while tokio::time::Instant::now() < deadline && stable < 3 {
            let peers = self.session.info().peers_zid().await.count();
            if peers == last {
                stable += 1;
            } else {
                stable = 0;
                last = peers;
            }
            tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        }
    }

    /// Closes the session: its liveliness tokens vanish at once for the other processes.
    pub async fn close(&self) -> Result<(), BusError> {
        self.session.close().await.map_err(BusError::zenoh)
    }
}
/// A TCP port on loopback that nothing listens on right now, and that this process has not
/// handed out before.
///
/// The ports come from 20000-32767, below Linux's ephemeral range (32768-60999): a port the
/// kernel picks for `bind(0)` can be taken again, between this check and the node binding it,
/// as the source port of any outgoing connection (every Zenoh peer of a test run makes some),
/// or handed to a test running in parallel. Each process walks the range from its own offset.
pub fn free_port() -> std::io::Result<u16> {
    use std::sync::atomic::{AtomicU32, Ordering};
    const LO: u32 = 20_000;
    const SPAN: u32 = 12_768;
    static NEXT: AtomicU32 = AtomicU32::new(0);
    let offset = std::process::id().wrapping_mul(2_654_435_761) % SPAN;
    for _ in 0..SPAN {
        let k = NEXT.fetch_add(1, Ordering::Relaxed);
        let port = (LO + (offset + k) % SPAN) as u16;
        if std::net::TcpListener::bind(("127.0.0.1", port)).is_ok() {
            return Ok(port);
        }
    }
    Ok(std::net::TcpListener::bind("127.0.0.1:0")?.local_addr()?.port())
}
