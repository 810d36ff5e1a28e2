//! `ambidex node sim`: the world of [`super::node::run_node`] on the bus.
//!
//! | key (under `ambidex/<cell>/sim/`) | message | direction |
//! | --- | --- | --- |
//! | `joints/<group>` | `JointState` (rad, rad/s, N m) every step | out |
//! | `fingertips` | `FingertipForces` (N, world frame) every step | out |
//! | `ground_truth` | `GroundTruthMsg`, marked as ground truth, for tests | out |
//! | `camera` | `GrayFrame` at the camera rate | out |
//! | `cmd/<group>` | `JointState` whose `position_rad` are the targets | in |
//! | `step` | `SimStep { n }`: advance n steps (lockstep) | in |
//!
//! Groups: `right_arm`, `left_arm` (7 joints), `right_hand`, `left_hand` (24).

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::Duration;

use serde::{Deserialize, Serialize};

use super::node::{JointCommand, SimBus};
use super::render::GrayImage;
use super::robot::JointGroupState;
use super::touch::FingertipForce;
use super::world::GroundTruth;
use crate::bus::messages::{GrayFrame, JointState};
use crate::bus::pubsub::Publisher;
use crate::bus::{BusError, Message, Node};

/// Advance a lockstep simulation by `n` steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimStep {
    pub n: u64,
}
impl Message for SimStep {
    const TYPE_NAME: &'static str = "sim.Step";
}

/// One fingertip's touch reading.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FingertipReading {
    pub name: String,
    /// Net normal contact force, world frame, newtons.
    pub force_world_n: [f64; 3],
    /// Sum of contact normal force magnitudes, newtons (what a pressure sensor reads).
    pub pressure_n: f64,
    pub touches_object: bool,
}

/// Every fingertip's reading at one time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FingertipForces {
    pub t_s: f64,
    pub tips: Vec<FingertipReading>,
}
impl Message for FingertipForces {
    const TYPE_NAME: &'static str = "sim.FingertipForces";
}

/// The simulator's true object poses (JSON of `sim::world::GroundTruth`), for tests only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundTruthMsg {
    pub ground_truth: bool,
    pub t_s: f64,
    pub json: String,
}
impl Message for GroundTruthMsg {
    const TYPE_NAME: &'static str = "sim.GroundTruth";
}

/// [`SimBus`] over Zenoh. Its methods block: run it on a thread of its own.
pub struct ZenohSimBus {
    node: Arc<Node>,
    rt: tokio::runtime::Handle,
    joints: HashMap<String, Publisher<JointState>>,
    fingertips: Publisher<FingertipForces>,
    truth: Publisher<GroundTruthMsg>,
    camera: Publisher<GrayFrame>,
    commands: mpsc::Receiver<JointCommand>,
    steps: mpsc::Receiver<u64>,
    stop: Arc<AtomicBool>,
    seq: u64,
}

impl ZenohSimBus {
    /// Declares the node's topics and subscriptions. `stop` ends the run when set.
    pub async fn new(node: Arc<Node>, stop: Arc<AtomicBool>) -> Result<Self, BusError> {
        let mut joints = HashMap::new();
        for group in ["right_arm", "left_arm", "right_hand", "left_hand"] {
            joints.insert(group.to_string(), node.publisher::<JointState>(&format!("joints/{group}")).await?);
        }
        let (cmd_tx, commands) = mpsc::channel();
        let cmd_sub =
            node.subscribe::<JointState>(&format!("ambidex/{}/{}/cmd/*", node.cell(), node.name())).await?;
        tokio::spawn(async move {
            while let Some(r) = cmd_sub.recv().await {
                let group = r.key.rsplit('/').next().unwrap_or_default().to_string();
                if cmd_tx.send(JointCommand { group, q_rad: r.msg.position_rad }).is_err() {
                    break;
                }
            }
        });
        let (step_tx, steps) = mpsc::channel();
        let step_sub =
            node.subscribe::<SimStep>(&format!("ambidex/{}/{}/step", node.cell(), node.name())).await?;
        tokio::spawn(async move {
            while let Some(r) = step_sub.recv().await {
                if step_tx.send(r.msg.n).is_err() {
                    break;
                }
            }
        });
        Ok(ZenohSimBus {
            fingertips: node.publisher("fingertips").await?,
            truth: node.publisher("ground_truth").await?,
            camera: node.publisher("camera").await?,
            node,
            rt: tokio::runtime::Handle::current(),
            joints,
            commands,
            steps,
            stop,
            seq: 0,
        })
    }
}

impl SimBus for ZenohSimBus {
    fn take_joint_commands(&mut self) -> Vec<JointCommand> {
        self.commands.try_iter().collect()
    }

    fn wait_step_requests(&mut self) -> u64 {
        loop {
            if self.stop.load(Ordering::Relaxed) {
                return 0;
            }
            match self.steps.recv_timeout(Duration::from_millis(50)) {
                Ok(n) if n > 0 => return n + self.steps.try_iter().sum::<u64>(),
                Ok(_) => continue,
                Err(mpsc::RecvTimeoutError::Timeout) => continue,
                Err(mpsc::RecvTimeoutError::Disconnected) => return 0,
            }
        }
    }

    fn stop_requested(&mut self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    fn publish_joint_states(&mut self, time_s: f64, states: &[JointGroupState]) {
        self.seq += 1;
        for s in states {
            let Some(publisher) = self.joints.get(&s.group) else { continue };
            let msg = JointState {
                stamp_ns: (time_s * 1e9) as u64,
                seq: self.seq,
                names: s.names.clone(),
                position_rad: s.position_rad.clone(),
                velocity_rad_s: s.velocity_rad_s.clone(),
                effort_nm: s.effort_nm.clone(),
            };
            if let Err(e) = publisher.put_blocking(&msg) {
                tracing::warn!(error = %e, "joint state not published");
            }
        }
    }

    fn publish_fingertip_forces(&mut self, time_s: f64, forces: &[FingertipForce]) {
        let tips = forces
            .iter()
            .map(|f| FingertipReading {
                name: f.name.clone(),
                force_world_n: f.force_world_n,
                pressure_n: f.pressure_n,
                touches_object: f.touches_object,
            })
            .collect();
        let _ = self.fingertips.put_blocking(&FingertipForces { t_s: time_s, tips });
    }

    fn publish_ground_truth(&mut self, truth: &GroundTruth) {
        let msg = GroundTruthMsg {
            ground_truth: true,
            t_s: truth.time_s,
            json: serde_json::to_string(truth).unwrap_or_default(),
        };
        let _ = self.truth.put_blocking(&msg);
    }

    fn publish_camera_frame(&mut self, time_s: f64, frame: &GrayImage) {
        let msg = GrayFrame {
            t_s: time_s,
            width: frame.width,
            height: frame.height,
            stride_bytes: frame.width,
            data: frame.data.clone(),
        };
        let _ = self.camera.put_blocking(&msg);
    }

    fn report_error(&mut self, message: &str) {
        tracing::error!(%message, "joint command rejected");
        let node = self.node.clone();
        let message = message.to_string();
        self.rt.spawn(async move {
            let _ = node.emit_event("command.rejected", &serde_json::json!({ "error": message })).await;
        });
    }
}
