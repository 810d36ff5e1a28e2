//! `ambidex node diag`: serves `bus.echo` (answers at once), `bus.count` (streams feedback and
//! can be cancelled) and `bus.stream` (publishes joint states at a rate), and a bare Zenoh
//! queryable that echoes its payload, the baseline `ambidex bus bench` compares the skill round
//! trip with.

use std::sync::Arc;
use std::time::Duration;

use serde::Deserialize;

use crate::bus::pubsub::{Delivery, Publisher};
use crate::bus::{keys, BusError, Node, SkillFailure};
use crate::node_kind::{NodeEnv, NodeKind, Running, StopSignal};
use crate::wire::diag::{
    Count, CountFeedback, CountResult, Echo, EchoResult, Stream, StreamGoal, StreamResult,
};
use crate::wire::{topics, JointState};

/// The diagnostic node kind.
pub struct DiagNode;

/// Settings of a diagnostic node: none.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiagSettings {}

/// `ambidex node diag` has no flags of its own.
#[derive(clap::Args, Debug, Clone)]
pub struct DiagArgs {}

impl NodeKind for DiagNode {
    const KIND: &'static str = "diag";
    const ABOUT: &'static str =
        "Diagnostics: serves bus.echo, bus.count and bus.stream (for bus bench and tests).";
    type Settings = DiagSettings;
    type Args = DiagArgs;
    type Loaded = ();

    fn apply_args(_args: DiagArgs, _settings: &mut DiagSettings) {}

    fn load(_settings: &DiagSettings, _env: &NodeEnv) -> anyhow::Result<()> {
        Ok(())
    }

    async fn start(node: Arc<Node>, _loaded: (), stop: StopSignal) -> anyhow::Result<Running> {
        serve_diag(&node).await?;
        Ok(Running::until_stopped(stop))
    }
}

/// The diagnostic skills: `bus.echo` answers at once, `bus.count` streams and can be cancelled.
pub async fn serve_diag(node: &Node) -> Result<(), BusError> {
    node.serve::<Echo, _, _>(|goal, _ctx| async move { Ok(EchoResult { seq: goal.seq }) }).await?;
    // A bare Zenoh queryable that returns its payload: the baseline `bus bench` compares the
    // skill round trip with, to show what the framework adds on top of Zenoh.
    let key = keys::raw_echo(node.cell(), node.name());
    let reply_key = key.clone();
    node.bus()
        .session()
        .declare_queryable(key)
        .callback(move |query| {
            use zenoh::Wait;
            let payload = query.payload().map(|p| p.to_bytes().into_owned()).unwrap_or_default();
            let _ = query.reply(reply_key.clone(), payload).wait();
        })
        .background()
        .await
        .map_err(BusError::zenoh)?;
    node.serve::<Count, _, _>(|goal, ctx| async move {
        if goal.period_ms == 0 && goal.to > 1000 {
            return Err(SkillFailure::bad_goal("period_ms = 0 allows at most 1000 counts"));
        }
        let mut tick = tokio::time::interval(Duration::from_millis(goal.period_ms.max(1)));
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        tick.tick().await;
        for n in 1..=goal.to {
            tokio::select! {
                _ = tick.tick() => {}
                _ = ctx.cancelled() => return Err(SkillFailure::cancelled()),
            }
            ctx.feedback(&CountFeedback { n }).await;
        }
        Ok(CountResult { counted: goal.to })
    })
    .await?;
    let stream = topics::diag_stream(node.name());
    let latest = Arc::new(node.publisher_on(&stream, Delivery::Latest).await?);
    let every = Arc::new(node.publisher_on(&stream, Delivery::Every).await?);
    node.serve::<Stream, _, _>(move |goal, ctx| {
        let publisher = if goal.every { every.clone() } else { latest.clone() };
        async move {
            if !(goal.hz >= 0.0 && goal.hz <= 100_000.0) || goal.joints > 1024 {
                return Err(SkillFailure::bad_goal("hz must be in 0..=100000 and joints at most 1024"));
            }
            let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
            let worker = {
                let stop = stop.clone();
                let publisher = publisher.clone();
                // A thread of its own: the runtime's timers are too coarse for a steady 1 kHz.
                tokio::task::spawn_blocking(move || stream_joint_states(&publisher, &goal, &stop))
            };
            tokio::pin!(worker);
            let outcome = tokio::select! {
                r = &mut worker => r,
                _ = ctx.cancelled() => {
                    stop.store(true, std::sync::atomic::Ordering::Relaxed);
                    let _ = worker.await;
                    return Err(SkillFailure::cancelled());
                }
            };
            let (sent, elapsed_s) = outcome.map_err(|e| SkillFailure::aborted(e.to_string()))?;
            Ok(StreamResult { sent, key: publisher.key().to_string(), elapsed_s })
        }
    })
    .await
}

/// Publishes `goal.count` joint states at `goal.hz` on absolute deadlines (sleep, then spin
/// the last 150 us). Returns how many were sent and how long it took.
fn stream_joint_states(
    publisher: &Publisher<JointState>,
    goal: &StreamGoal,
    stop: &std::sync::atomic::AtomicBool,
) -> (u32, f64) {
    let n = goal.joints as usize;
    let mut msg = JointState {
        stamp_ns: 0,
        seq: 0,
        names: (0..n).map(|i| format!("joint_{}", i + 1)).collect(),
        position_rad: vec![0.0; n],
        velocity_rad_s: vec![0.0; n],
        effort_nm: vec![0.0; n],
    };
    let period = if goal.hz > 0.0 { Some(Duration::from_secs_f64(1.0 / goal.hz)) } else { None };
    let start = std::time::Instant::now();
    let mut sent = 0;
    for i in 0..goal.count {
        if stop.load(std::sync::atomic::Ordering::Relaxed) {
            break;
        }
        if let Some(period) = period {
            let due = start + period * i;
            loop {
                let now = std::time::Instant::now();
                if now >= due {
                    break;
                }
                let left = due - now;
                if left > Duration::from_micros(150) {
                    std::thread::sleep(left - Duration::from_micros(150));
                } else {
                    std::hint::spin_loop();
                }
            }
        }
        msg.seq = i as u64;
        msg.stamp_ns = crate::bus::presence::unix_ns();
        for (j, p) in msg.position_rad.iter_mut().enumerate() {
            *p = (i as f64 * 1e-3 + j as f64).sin();
        }
        if publisher.put_blocking(&msg).is_ok() {
            sent += 1;
        }
    }
    (sent, start.elapsed().as_secs_f64())
}
