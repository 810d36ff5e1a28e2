//! [`HandBackend`] over the bus: a Shadow hand of `ambidex node sim` (another process, or the
//! same one), driven by its joint-command topic and read from its joint states and fingertip
//! readings. The hand keeps the world's time (`crate::bus::clock`): `step` waits for the
//! world's clock to pass one period, and a world in lockstep waits for the hand's step.
//!
//! Topics (`crate::wire::topics`): commands on `sim/cmd/<side>_hand` (24 targets, canonical
//! order, rad), the measured posture from `sim/joints/<side>_hand`, and the readings of
//! `<side>_hand/<link>` from `sim/fingertips`.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use super::backend::HandBackend;
use super::posture::{HandPosture, JOINT_NAMES, N_JOINTS};
use super::sim_backend::finger_index_of_reading;
use crate::bus::clock::ClockFollower;
use crate::bus::pubsub::{Delivery, Publisher};
use crate::bus::{BusError, Node};
use crate::kinematics::Side;
use crate::wire::{topics, JointState};

/// What the subscriptions saw last.
#[derive(Debug, Clone, Default)]
struct Seen {
    measured: Option<HandPosture>,
    tips_n: [f64; 5],
}

/// The Shadow hand of joint group `<side>_hand` of the simulator on the bus.
pub struct BusSimHand {
    group: String,
    commands: Publisher<JointState>,
    seen: Arc<Mutex<Seen>>,
    commanded: HandPosture,
    seq: u64,
    /// Set after each step to the measured posture, for the hand node's own joint topic.
    pub latest: Arc<Mutex<HandPosture>>,
    /// The world's clock.
    pub clock: Arc<ClockFollower>,
    /// The world's time the last step waited for (s); `None` while idle.
    next_s: Option<f64>,
}

/// Why the simulated hand is not there.
#[derive(Debug, thiserror::Error)]
pub enum BusSimHandError {
    #[error(transparent)]
    Bus(#[from] BusError),
    #[error(
        "no joint state of `{group}` on ambidex/{cell}/sim/joints/{group} within {waited:?}: is `ambidex node sim` running in cell `{cell}` with the robot enabled?"
    )]
    NoSimulator { cell: String, group: String, waited: Duration },
    #[error("`ambidex/{cell}/sim/joints/{group}` has {found} joints; a Shadow hand has {N_JOINTS}")]
    NotAHand { cell: String, group: String, found: usize },
}

impl BusSimHand {
    /// Subscribes to the simulator's hand `side` (`right` or `left`) and waits up to `wait`
    /// for its first joint state.
    pub async fn connect(node: &Arc<Node>, side: Side, wait: Duration) -> Result<Self, BusSimHandError> {
        let cell = node.cell().to_string();
        let group = side.hand_group().to_string();
        let clock = ClockFollower::join(node, node.name()).await?;
        let seen = Arc::new(Mutex::new(Seen::default()));
        let joints = node.subscribe(&topics::sim_joints(&group)).await?;
        let fingertips = node.subscribe(&topics::sim_fingertips()).await?;
        let commands = node.publisher_on(&topics::sim_cmd(&group), Delivery::Latest).await?;

        // The first joint state says whether there is a hand at all.
        let first = tokio::time::timeout(wait, joints.recv()).await.ok().flatten().ok_or_else(|| {
            BusSimHandError::NoSimulator { cell: cell.clone(), group: group.clone(), waited: wait }
        })?;
        let Some(q0) = HandPosture::from_slice(&first.msg.position_rad) else {
            return Err(BusSimHandError::NotAHand { cell, group, found: first.msg.position_rad.len() });
        };
        {
            let mut s = seen.lock().unwrap_or_else(|p| p.into_inner());
            s.measured = Some(q0);
        }
        let sink = seen.clone();
        tokio::spawn(async move {
            while let Some(r) = joints.recv().await {
                if let Some(q) = HandPosture::from_slice(&r.msg.position_rad) {
                    sink.lock().unwrap_or_else(|p| p.into_inner()).measured = Some(q);
                }
            }
        });
        let sink = seen.clone();
        let g = group.clone();
        tokio::spawn(async move {
            while let Some(r) = fingertips.recv().await {
                let mut tips_n = [0.0; 5];
                for tip in &r.msg.tips {
                    if let Some(k) = finger_index_of_reading(&tip.name, &g) {
                        tips_n[k] = tip.pressure_n;
                    }
                }
                sink.lock().unwrap_or_else(|p| p.into_inner()).tips_n = tips_n;
            }
        });
        // Idle until its first routine: a world in lockstep need not wait for it.
        clock.idle().await?;
        Ok(BusSimHand {
            group,
            commands,
            seen,
            commanded: q0,
            seq: 0,
            latest: Arc::new(Mutex::new(q0)),
            clock,
            next_s: None,
        })
    }

    /// The joint group this hand is, e.g. `right_hand`.
    pub fn group(&self) -> &str {
        &self.group
    }

    fn seen(&self) -> Seen {
        self.seen.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }
}

impl HandBackend for BusSimHand {
    fn command(&mut self, posture: HandPosture) {
        self.commanded = posture;
        self.seq += 1;
        let msg = JointState {
            stamp_ns: 0,
            seq: self.seq,
            names: JOINT_NAMES.iter().map(|n| n.to_string()).collect(),
            position_rad: posture.q_rad.to_vec(),
            velocity_rad_s: Vec::new(),
            effort_nm: Vec::new(),
        };
        if let Err(e) = self.commands.put_blocking(&msg) {
            tracing::warn!(group = %self.group, error = %e, "hand command not sent");
        }
    }

    fn measured(&self) -> HandPosture {
        self.seen().measured.unwrap_or(self.commanded)
    }

    fn fingertip_forces_n(&self) -> [f64; 5] {
        self.seen().tips_n
    }

    fn step(&mut self, dt_s: f64) {
        if dt_s <= 0.0 {
            // No time to wait for (the kept grip's update beside the world's pace).
            let measured = self.measured();
            *self.latest.lock().unwrap_or_else(|p| p.into_inner()) = measured;
            return;
        }
        // One period of the world's time after the last (from now, after a pause).
        let now = self.clock.now_s().unwrap_or(0.0);
        let next = ClockFollower::next_period(self.next_s.filter(|n| *n + dt_s >= now), now, dt_s);
        self.next_s = Some(next);
        if let Err(e) = self.clock.sleep_until_blocking(next) {
            tracing::warn!(group = %self.group, error = %e, "the world's clock is gone; waiting the wall time");
            std::thread::sleep(Duration::from_secs_f64(dt_s));
        }
        let measured = self.measured();
        *self.latest.lock().unwrap_or_else(|p| p.into_inner()) = measured;
    }

    fn idle(&mut self) {
        self.next_s = None;
        if let Err(e) = self.clock.idle_blocking() {
            tracing::warn!(group = %self.group, error = %e, "idle not sent to the world's clock");
        }
    }
}
