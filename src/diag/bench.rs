//! `ambidex bus bench`: what the bus costs between two real processes on loopback.
//!
//! A child process (`ambidex node diag`) serves `bus.echo` and `bus.stream`; this process
//! measures the skill round trip, the jitter of a 1 kHz joint-state stream, the throughput of
//! a flood of joint states, and how long the watcher takes to report a SIGKILLed node.

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde::Serialize;

use crate::bus::keys;
use crate::bus::presence::{self, NodeWatcher, PresenceKind};
use crate::bus::skill::{CallOptions, SkillClient};
use crate::bus::{Bus, BusOptions};
use crate::wire::diag::{Echo, EchoGoal, Stream, StreamGoal};
use crate::wire::topics;

/// What to measure.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// The `ambidex` binary to run the peer processes with.
    pub exe: PathBuf,
    pub rtt_samples: usize,
    /// Messages of the 1 kHz stream.
    pub stream_count: u32,
    pub stream_hz: f64,
    /// Messages of the flood.
    pub flood_count: u32,
    pub vanish_trials: usize,
    /// A Zenoh JSON5 configuration for both processes (default: the built-in loopback peer).
    pub zenoh_config: Option<PathBuf>,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions {
            exe: std::env::current_exe().unwrap_or_else(|_| PathBuf::from("ambidex")),
            rtt_samples: 5000,
            stream_count: 3000,
            stream_hz: 1000.0,
            flood_count: 100_000,
            vanish_trials: 5,
            zenoh_config: None,
        }
    }
}

/// The figures, one JSON object.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    pub skill_rtt_p50_us: f64,
    pub skill_rtt_p99_us: f64,
    pub skill_rtt_samples: usize,
    /// The same round trip on bare Zenoh (get on a queryable that returns the payload).
    pub zenoh_query_rtt_p50_us: f64,
    pub zenoh_query_rtt_p99_us: f64,
    pub stream_hz: f64,
    pub stream_jitter_p50_us: f64,
    pub stream_jitter_p99_us: f64,
    pub stream_received: usize,
    pub stream_sent: u32,
    pub max_msgs_per_s: f64,
    pub flood_received: usize,
    pub flood_sent: u32,
    pub vanish_detect_ms: f64,
    pub vanish_detect_max_ms: f64,
    pub message_bytes: usize,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let idx = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[idx.min(sorted.len() - 1)]
}

struct ChildGuard(Child);
impl Drop for ChildGuard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn spawn_diag(options: &BenchOptions, cell: &str, port: u16, name: &str) -> anyhow::Result<ChildGuard> {
    let exe = &options.exe;
    let mut command = Command::new(exe);
    command.args(["--cell", cell, "--port", &port.to_string()]);
    if let Some(config) = &options.zenoh_config {
        command.arg("--zenoh").arg(config);
    }
    let child = command
        .args(["node", "diag", "--name", name])
        .env("RUST_LOG", "error")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| anyhow::anyhow!("cannot start {}: {e}", exe.display()))?;
    Ok(ChildGuard(child))
}

/// Runs the benchmark (a few seconds) and returns the figures.
pub async fn run(options: &BenchOptions) -> anyhow::Result<BenchReport> {
    let cell = "bench";
    let port = crate::bus::session::free_port()?;
    let _peer = spawn_diag(options, cell, port, "bench/peer")?;
    let bus_options =
        BusOptions { zenoh_config: options.zenoh_config.clone(), ..BusOptions::loopback(cell, port) };
    let bus = Bus::open(&bus_options).await?;
    if !presence::wait_for_skill(&bus, "bus.stream", Duration::from_secs(20)).await? {
        anyhow::bail!("the peer process did not come up on port {port}");
    }
    let client = SkillClient::new(&bus, "bench");

    // Skill round trip: start a trivial goal and wait for its result.
    for seq in 0..200 {
        client.call::<Echo>(&EchoGoal { seq }, CallOptions::timeout(Duration::from_secs(5))).await?;
    }
    let mut rtt_us = Vec::with_capacity(options.rtt_samples);
    for seq in 0..options.rtt_samples as u64 {
        let t0 = Instant::now();
        let r = client.call::<Echo>(&EchoGoal { seq }, CallOptions::timeout(Duration::from_secs(5))).await?;
        rtt_us.push(t0.elapsed().as_secs_f64() * 1e6);
        anyhow::ensure!(r.seq == seq, "echo returned {} for {seq}", r.seq);
    }
    rtt_us.sort_by(f64::total_cmp);

    // The same round trip on bare Zenoh (a queryable that returns the payload), same processes.
    let raw_key = keys::raw_echo(cell, "bench/peer");
    let mut raw_us = Vec::with_capacity(options.rtt_samples);
    for i in 0..(options.rtt_samples + 200) {
        let t0 = Instant::now();
        let replies = bus
            .session()
            .get(&raw_key)
            .payload(vec![1u8; 24])
            .consolidation(zenoh::query::ConsolidationMode::None)
            .express(true)
            .await
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        replies.recv_async().await.map_err(|e| anyhow::anyhow!("raw echo: {e}"))?;
        if i >= 200 {
            raw_us.push(t0.elapsed().as_secs_f64() * 1e6);
        }
    }
    raw_us.sort_by(f64::total_cmp);

    // Streams: arrival times are taken in zenoh's receive callback.
    let arrivals: Arc<Mutex<Vec<Instant>>> = Arc::default();
    let sink = arrivals.clone();
    let mut message_bytes = 0;
    let bytes_seen: Arc<Mutex<usize>> = Arc::default();
    let bytes_sink = bytes_seen.clone();
    let _sub = bus
        .session()
        .declare_subscriber(topics::diag_stream("bench/peer").key(cell))
        .callback(move |sample| {
            let now = Instant::now();
            if let Ok(mut v) = sink.lock() {
                v.push(now);
            }
            if let Ok(mut b) = bytes_sink.lock() {
                *b = sample.payload().len();
            }
        })
        .await
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    tokio::time::sleep(Duration::from_millis(300)).await;

    let stream_goal =
        StreamGoal { hz: options.stream_hz, count: options.stream_count, joints: 7, every: false };
    let long = CallOptions::timeout(Duration::from_secs(120));
    let stream = client.call::<Stream>(&stream_goal, long.clone()).await?;
    tokio::time::sleep(Duration::from_millis(200)).await;
    let stream_times = std::mem::take(&mut *arrivals.lock().map_err(|_| anyhow::anyhow!("poisoned"))?);
    let period_us = 1e6 / options.stream_hz;
    let mut jitter_us: Vec<f64> =
        stream_times.windows(2).map(|w| ((w[1] - w[0]).as_secs_f64() * 1e6 - period_us).abs()).collect();
    jitter_us.sort_by(f64::total_cmp);
    let stream_hz = if stream_times.len() > 1 {
        (stream_times.len() - 1) as f64
            / (stream_times[stream_times.len() - 1] - stream_times[0]).as_secs_f64()
    } else {
        0.0
    };
    if let Ok(b) = bytes_seen.lock() {
        message_bytes = *b;
    }

    let flood = client
        .call::<Stream>(&StreamGoal { hz: 0.0, count: options.flood_count, joints: 7, every: true }, long)
        .await?;
    tokio::time::sleep(Duration::from_millis(500)).await;
    let flood_times = std::mem::take(&mut *arrivals.lock().map_err(|_| anyhow::anyhow!("poisoned"))?);
    let max_msgs_per_s = if flood_times.len() > 1 {
        (flood_times.len() - 1) as f64 / (flood_times[flood_times.len() - 1] - flood_times[0]).as_secs_f64()
    } else {
        0.0
    };

    // Vanish: SIGKILL a node and time the watcher's report.
    let watcher = NodeWatcher::new(&bus).await?;
    let mut vanish_ms = Vec::new();
    for k in 0..options.vanish_trials {
        let name = format!("bench/victim-{k}");
        let mut victim = spawn_diag(options, cell, port, &name)?;
        let appeared = tokio::time::timeout(Duration::from_secs(20), async {
            while let Some(ev) = watcher.next().await {
                if ev.node == name && ev.event == PresenceKind::Appear {
                    return true;
                }
            }
            false
        })
        .await
        .unwrap_or(false);
        anyhow::ensure!(appeared, "victim {name} never appeared");
        tokio::time::sleep(Duration::from_millis(200)).await;
        let t0 = Instant::now();
        victim.0.kill()?; // SIGKILL: no chance to say goodbye.
        let vanished = tokio::time::timeout(Duration::from_secs(20), async {
            while let Some(ev) = watcher.next().await {
                if ev.node == name && ev.event == PresenceKind::Vanish {
                    return true;
                }
            }
            false
        })
        .await
        .unwrap_or(false);
        anyhow::ensure!(vanished, "the vanish of {name} was not reported within 20 s");
        vanish_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        let _ = victim.0.wait();
    }
    vanish_ms.sort_by(f64::total_cmp);
    bus.close().await.ok();

    Ok(BenchReport {
        skill_rtt_p50_us: percentile(&rtt_us, 0.50),
        skill_rtt_p99_us: percentile(&rtt_us, 0.99),
        skill_rtt_samples: rtt_us.len(),
        zenoh_query_rtt_p50_us: percentile(&raw_us, 0.50),
        zenoh_query_rtt_p99_us: percentile(&raw_us, 0.99),
        stream_hz,
        stream_jitter_p50_us: percentile(&jitter_us, 0.50),
        stream_jitter_p99_us: percentile(&jitter_us, 0.99),
        stream_received: stream_times.len(),
        stream_sent: stream.sent,
        max_msgs_per_s,
        flood_received: flood_times.len(),
        flood_sent: flood.sent,
        vanish_detect_ms: percentile(&vanish_ms, 0.5),
        vanish_detect_max_ms: vanish_ms.last().copied().unwrap_or(f64::NAN),
        message_bytes,
    })
}
