//! A clock that a simulator leads and its controllers follow, over the bus.
//!
//! The leader (the simulated world) publishes its time on `ambidex/<cell>/_clock/time` after
//! each batch of steps. A follower (a node that drives the world: an arm server, a hand
//! server) reads its time from there instead of the wall clock, and before it waits for a
//! later time it says so on `ambidex/<cell>/_clock/wait` ([`ClockWait`]: who, and until when).
//!
//! - In **lockstep** the leader steps only up to the earliest time a follower waits for: a
//!   follower computes its set-points for time `t`, publishes them, then waits for `t + period`;
//!   the world does not pass `t + period` before it has them. A follower says it is idle
//!   ([`IDLE`]) when it has nothing to wait for; one whose wait has been reached and that sends
//!   no new one within the leader's lease is left out (and named in a warning) until it
//!   sends again, so a node that died does not stop the world.
//! - At **wall-clock pace** the leader ignores the waits; followers still keep simulated time,
//!   so a motion planned to last 2 s lasts 2 s of the world's time however it is paced.
//!
//! A follower's set-points and its wait go out in that order from the same session, and Zenoh
//! delivers them in that order, so the leader has the set-points before it steps past them.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use tokio::sync::watch;

use super::codec::Message;
use super::node::Node;
use super::pubsub::{Delivery, Publisher};
use super::session::BusError;

/// The leader's time: simulated nanoseconds since the world's start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClockTime {
    pub t_ns: u64,
}
impl Message for ClockTime {
    const TYPE_NAME: &'static str = "ambidex.ClockTime";
}

/// A follower waits for the leader's time to reach `until_ns` ([`IDLE`]: for nothing).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClockWait {
    /// The follower's name (its node's, as a rule).
    pub follower: String,
    pub until_ns: u64,
}
impl Message for ClockWait {
    const TYPE_NAME: &'static str = "ambidex.ClockWait";
}

/// `until_ns` of a follower that waits for nothing: the leader does not wait for it.
pub const IDLE: u64 = u64::MAX;

/// Key of the leader's time in `cell`.
pub fn time_key(cell: &str) -> String {
    format!("ambidex/{cell}/_clock/time")
}

/// Key of the followers' waits in `cell`.
pub fn wait_key(cell: &str) -> String {
    format!("ambidex/{cell}/_clock/wait")
}

fn ns(t_s: f64) -> u64 {
    (t_s.max(0.0) * 1e9).round() as u64
}

/// A node that keeps the leader's time.
pub struct ClockFollower {
    name: String,
    now_ns: watch::Receiver<Option<u64>>,
    /// When the leader's time last moved (wall).
    moved_at: Arc<std::sync::Mutex<Instant>>,
    waits: Publisher<ClockWait>,
    rt: tokio::runtime::Handle,
}

impl ClockFollower {
    /// Follows the clock of the node's cell as `name`.
    pub async fn join(node: &Node, name: &str) -> Result<Arc<Self>, BusError> {
        let cell = node.cell().to_string();
        let sub = node.subscribe_key::<ClockTime>(&time_key(&cell)).await?;
        let waits = Publisher::declare(node.bus(), wait_key(&cell), None, Delivery::Every).await?;
        let (tx, now_ns) = watch::channel(None);
        let moved_at = Arc::new(std::sync::Mutex::new(Instant::now()));
        let moved = moved_at.clone();
        tokio::spawn(async move {
            while let Some(r) = sub.recv().await {
                // The time only moves on (a sample overtaken by a later one is no news).
                let newer = tx.send_if_modified(|t| {
                    let newer = t.is_none_or(|t| r.msg.t_ns > t);
                    if newer {
                        *t = Some(r.msg.t_ns);
                    }
                    newer
                });
                if newer {
                    *moved.lock().unwrap_or_else(|p| p.into_inner()) = Instant::now();
                }
            }
        });
        Ok(Arc::new(ClockFollower {
            name: name.to_string(),
            now_ns,
            moved_at,
            waits,
            rt: tokio::runtime::Handle::current(),
        }))
    }

    /// The end of a control loop's next period of `period_s` on the world's time: one period
    /// after the last one's end, `last_s`, or, once the world is past that (it ran on while the
    /// loop paused), from `now_s` on; the first (`None`) one period from now.
    pub fn next_period(last_s: Option<f64>, now_s: f64, period_s: f64) -> f64 {
        last_s.map_or(now_s + period_s, |last| (last + period_s).max(now_s))
    }

    /// The leader's time (s), `None` before its first.
    pub fn now_s(&self) -> Option<f64> {
        (*self.now_ns.borrow()).map(|t| t as f64 * 1e-9)
    }

    /// The leader's time (s, 0 before its first), and once it has stood still longer than
    /// `silent` (a leader that died), that time plus the wall time since: a follower's own
    /// stop (a deceleration to a hold) can then run its course.
    pub fn now_or_wall_after(&self, silent: Duration) -> f64 {
        let still = self.moved_at.lock().unwrap_or_else(|p| p.into_inner()).elapsed();
        self.now_s().unwrap_or(0.0) + still.saturating_sub(silent).as_secs_f64()
    }

    /// Waits until the leader's time is at least `t_s`, telling the leader so first.
    pub async fn sleep_until(&self, t_s: f64) -> Result<(), BusError> {
        self.waits.put(&ClockWait { follower: self.name.clone(), until_ns: ns(t_s) }).await?;
        self.wait_until(t_s).await
    }

    /// Waits until the leader's time is at least `t_s` without telling it: the leader does
    /// not wait for this (a loop that only keeps the world's time).
    pub async fn wait_until(&self, t_s: f64) -> Result<(), BusError> {
        let until = ns(t_s);
        let mut rx = self.now_ns.clone();
        rx.wait_for(|t| t.is_some_and(|t| t >= until))
            .await
            .map(|_| ())
            .map_err(|_| BusError::Zenoh("the clock's subscription ended".into()))
    }

    /// [`Self::sleep_until`] from a thread outside the async runtime (a motor loop).
    pub fn sleep_until_blocking(&self, t_s: f64) -> Result<(), BusError> {
        self.rt.block_on(self.sleep_until(t_s))
    }

    /// Tells the leader not to wait for this follower until it waits again.
    pub async fn idle(&self) -> Result<(), BusError> {
        self.waits.put(&ClockWait { follower: self.name.clone(), until_ns: IDLE }).await
    }

    /// [`Self::idle`] from a thread outside the async runtime.
    pub fn idle_blocking(&self) -> Result<(), BusError> {
        self.waits.put_blocking(&ClockWait { follower: self.name.clone(), until_ns: IDLE })
    }
}

/// Why the leader cannot go on.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ClockError {
    #[error("lockstep: no wait from {missing:?} within {waited:?} of the start: are those nodes running in this cell?")]
    NotJoined { missing: Vec<String>, waited: Duration },
}

/// One follower as the leader sees it.
#[derive(Debug, Clone)]
struct Waiting {
    until_ns: u64,
    /// When the leader reached `until_ns` (wall), if it has.
    reached_at: Option<Instant>,
    /// Left out after its lease ran out.
    lapsed: bool,
}

/// The leader's side: publishes the time, and in lockstep waits for the followers.
pub struct ClockLeader {
    time: Publisher<ClockTime>,
    waits: std::sync::mpsc::Receiver<ClockWait>,
    followers: HashMap<String, Waiting>,
    expected: Vec<String>,
    lease: Duration,
}

impl ClockLeader {
    /// Leads the clock of the node's cell. In lockstep the world waits for each of `expected`
    /// to send its first wait, and for any follower at most `lease` after its wait was reached.
    pub async fn new(node: &Node, expected: Vec<String>, lease: Duration) -> Result<Self, BusError> {
        let cell = node.cell().to_string();
        let time = Publisher::declare(node.bus(), time_key(&cell), None, Delivery::Every).await?;
        let sub = node.subscribe_key::<ClockWait>(&wait_key(&cell)).await?;
        let (tx, waits) = std::sync::mpsc::channel();
        tokio::spawn(async move {
            while let Some(r) = sub.recv().await {
                if tx.send(r.msg).is_err() {
                    break;
                }
            }
        });
        Ok(ClockLeader { time, waits, followers: HashMap::new(), expected, lease })
    }

    /// Publishes the world's time (from the world's thread), and takes the waits that came
    /// (at wall-clock pace too, where no one reads them otherwise).
    pub fn publish_blocking(&mut self, t_s: f64) {
        self.take_waits();
        if let Err(e) = self.time.put_blocking(&ClockTime { t_ns: ns(t_s) }) {
            tracing::warn!(error = %e, "clock time not published");
        }
    }

    fn record(&mut self, w: ClockWait) {
        let back = self.followers.get(&w.follower).is_some_and(|f| f.lapsed);
        if back {
            tracing::info!(follower = %w.follower, "lockstep: the follower is back");
        }
        self.followers.insert(w.follower, Waiting { until_ns: w.until_ns, reached_at: None, lapsed: false });
    }

    fn take_waits(&mut self) {
        while let Ok(w) = self.waits.try_recv() {
            self.record(w);
        }
    }

    /// Whether every expected follower has sent a wait; an error naming those missing once
    /// `elapsed` (since the leader started waiting) is past `waited`.
    pub fn joined(&mut self, elapsed: Duration, waited: Duration) -> Result<bool, ClockError> {
        self.take_waits();
        let missing: Vec<String> =
            self.expected.iter().filter(|e| !self.followers.contains_key(*e)).cloned().collect();
        if missing.is_empty() {
            Ok(true)
        } else if elapsed > waited {
            Err(ClockError::NotJoined { missing, waited })
        } else {
            Ok(false)
        }
    }

    /// In lockstep at time `now_s`: blocks until the world may step past it, and returns the
    /// time it may step to (the earliest a follower waits for; `f64::INFINITY` when none waits),
    /// or `None` if `stop` was set.
    pub fn step_until(&mut self, now_s: f64, stop: &AtomicBool) -> Option<f64> {
        let now = ns(now_s);
        loop {
            self.take_waits();
            let mut earliest = IDLE;
            let mut blocked = false;
            for (name, f) in self.followers.iter_mut() {
                if f.lapsed || f.until_ns == IDLE {
                    continue;
                }
                if f.until_ns > now {
                    earliest = earliest.min(f.until_ns);
                    continue;
                }
                let reached = *f.reached_at.get_or_insert_with(Instant::now);
                if reached.elapsed() > self.lease {
                    tracing::warn!(
                        follower = %name,
                        lease_ms = self.lease.as_millis() as u64,
                        "lockstep: no new wait within the lease: going on without it"
                    );
                    f.lapsed = true;
                    continue;
                }
                blocked = true;
            }
            if !blocked {
                return Some(if earliest == IDLE { f64::INFINITY } else { earliest as f64 * 1e-9 });
            }
            if stop.load(Ordering::Relaxed) {
                return None;
            }
            match self.waits.recv_timeout(Duration::from_millis(20)) {
                Ok(w) => self.record(w),
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => return None,
            }
        }
    }
}
