//! Running the nodes of a cell: one node (distributed mode) or all of them in one process
//! (embedded mode), with the same node code.

use std::sync::Arc;
use std::time::Duration;

use crate::bus::messages::{
    Count, CountFeedback, CountResult, Echo, EchoResult, JointState, Stream, StreamResult,
};
use crate::bus::{Bus, BusError, Node, SkillFailure};
use crate::config::{CellConfig, NodeKind, NodeSpec};

/// Starts the node `spec` on `bus`: declares its skills and topics, then announces it.
/// The node serves until the returned handle is shut down or dropped.
pub async fn start_node(bus: &Bus, spec: &NodeSpec, cell: &CellConfig) -> Result<Arc<Node>, BusError> {
    let node = Node::join(bus, &spec.name()).await?;
    match spec.kind {
        NodeKind::Speech => crate::speech::node::serve(&node, cell.speech.clone()).await?,
        NodeKind::Diag => serve_diag(&node).await?,
        // These run in the foreground (`hsm::node::run`, `vision::run`, `sim::node::run_node`,
        // `adaptive::node::serve` after loading the hand); they declare their own skills.
        NodeKind::Hsm | NodeKind::Vision | NodeKind::Sim | NodeKind::Adaptive | NodeKind::Hand => {}
    }
    // Nodes that run in the foreground announce themselves once their subscriptions are
    // declared, so that whoever sees them appear can talk to them at once.
    if !matches!(
        spec.kind,
        NodeKind::Hsm | NodeKind::Vision | NodeKind::Sim | NodeKind::Adaptive | NodeKind::Hand
    ) {
        node.announce().await?;
    }
    tracing::info!(node = %node.name(), kind = spec.kind.as_str(), "node up");
    Ok(node)
}

/// Starts every node of the cell in this process (embedded mode), sharing one session.
pub async fn start_all(bus: &Bus, cell: &CellConfig) -> Result<Vec<Arc<Node>>, BusError> {
    let mut nodes = Vec::new();
    for spec in &cell.nodes {
        nodes.push(start_node(bus, spec, cell).await?);
    }
    Ok(nodes)
}

/// The diagnostic skills: `bus.echo` answers at once, `bus.count` streams and can be cancelled.
pub async fn serve_diag(node: &Node) -> Result<(), BusError> {
    node.serve::<Echo, _, _>(|goal, _ctx| async move { Ok(EchoResult { seq: goal.seq }) }).await?;
    // A bare Zenoh queryable that returns its payload: the baseline `bus bench` compares the
    // skill round trip with, to show what the framework adds on top of Zenoh.
    let key = format!("ambidex/{}/{}/_raw_echo", node.cell(), node.name());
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
    let latest = Arc::new(node.publisher::<JointState>("stream").await?);
    let every =
        Arc::new(node.publisher_with::<JointState>("stream", crate::bus::pubsub::Delivery::Every).await?);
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
    publisher: &crate::bus::pubsub::Publisher<JointState>,
    goal: &crate::bus::messages::StreamGoal,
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
