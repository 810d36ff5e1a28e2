//! `ambidex node sim`: the world of [`super::node::run_node`] on the bus.
//!
//! Its topics are `crate::wire::sim`'s (`sim/joints/<group>`, `sim/fingertips`, `sim/camera`,
//! `sim/ground_truth`; in: `sim/cmd/<group>`, `sim/step`).
//!
//! Groups: `right_arm`, `left_arm` (7 joints), `right_hand`, `left_hand` (24).

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::Duration;

use serde::Deserialize;

use super::node::{run_node, JointCommand, Pacing, SimBus};
use super::render::GrayImage;
use super::robot::JointGroupState;
use super::touch::FingertipForce;
use super::world::{GroundTruth, World};
use crate::bus::clock::ClockLeader;
use crate::bus::pubsub::{Delivery, Publisher};
use crate::bus::{BusError, Node};
use crate::node_kind::{NodeEnv, NodeExit, NodeKind, Running, StopSignal};
use crate::wire::sim::{FingertipForces, FingertipReading, GroundTruth as GroundTruthMsg, Step};
use crate::wire::{topics, GrayFrame, JointState};

/// The simulated-world node kind.
pub struct SimNode;

/// Settings of the simulated world (its `settings:` in the cell file).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSettings {
    /// The scenario to simulate, relative to the asset root.
    pub scenario: PathBuf,
    /// Step only when asked: by `sim/step` requests (deterministically), or, with
    /// `followers`, as far as the nodes that follow the world's clock let it. Else follow the
    /// wall clock.
    pub lockstep: bool,
    /// In lockstep, the nodes whose first wait the world waits for before it starts (e.g.
    /// `[arm, hand/right, hand/left]`); each then holds the world until it has sent its
    /// set-points (see `crate::bus::clock`).
    pub followers: Vec<String>,
    /// Camera frames per second of simulated time.
    pub camera_hz: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            scenario: PathBuf::from("config/scenarios/handover.yaml"),
            lockstep: false,
            followers: Vec::new(),
            camera_hz: 10.0,
        }
    }
}

/// `ambidex node sim` flags (override the cell file's settings).
#[derive(clap::Args, Debug, Clone)]
pub struct SimArgs {
    /// The scenario to simulate (default: config/scenarios/handover.yaml).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Step only when asked (`Step` on ambidex/<cell>/sim/step), deterministically.
    #[arg(long)]
    pub lockstep: bool,
    /// Camera frames per second of simulated time (default: 10).
    #[arg(long)]
    pub camera_hz: Option<f64>,
}

/// The world built from the scenario, and how to pace it.
pub struct LoadedWorld {
    world: World,
    scenario: PathBuf,
    pacing: Pacing,
    camera_hz: f64,
    followers: Vec<String>,
}

impl NodeKind for SimNode {
    const KIND: &'static str = "sim";
    const ABOUT: &'static str = "The simulated world: physics, camera, touch (--scenario FILE, --lockstep).";
    type Settings = SimSettings;
    type Args = SimArgs;
    type Loaded = LoadedWorld;

    fn apply_args(a: SimArgs, s: &mut SimSettings) {
        if let Some(v) = a.scenario {
            s.scenario = v;
        }
        s.lockstep |= a.lockstep;
        if let Some(v) = a.camera_hz {
            s.camera_hz = v;
        }
    }

    fn load(s: &SimSettings, env: &NodeEnv) -> anyhow::Result<LoadedWorld> {
        if !(s.camera_hz >= 0.0 && s.camera_hz.is_finite()) {
            anyhow::bail!("sim: camera_hz must be 0 or more, got {}", s.camera_hz);
        }
        let scenario = env.resolve(&s.scenario);
        let world = World::from_scenario_file(&scenario, &env.root)?;
        let pacing = match (s.lockstep, s.followers.is_empty()) {
            (false, _) => Pacing::RealTime,
            (true, true) => Pacing::Lockstep,
            (true, false) => Pacing::Followed,
        };
        Ok(LoadedWorld { world, scenario, pacing, camera_hz: s.camera_hz, followers: s.followers.clone() })
    }

    async fn start(node: Arc<Node>, loaded: LoadedWorld, stop: StopSignal) -> anyhow::Result<Running> {
        let LoadedWorld { mut world, scenario, pacing, camera_hz, followers } = loaded;
        let flag = Arc::new(AtomicBool::new(false));
        let mut sim_bus = ZenohSimBus::new(node.clone(), flag.clone(), followers).await?;
        eprintln!("node {} simulating {} in cell {}", node.name(), scenario.display(), node.cell());
        Ok(Running::task(async move {
            let run =
                tokio::task::spawn_blocking(move || run_node(&mut world, &mut sim_bus, pacing, camera_hz));
            tokio::pin!(run);
            let steps = tokio::select! {
                r = &mut run => r?,
                _ = stop.wait() => {
                    flag.store(true, Ordering::SeqCst);
                    run.await?
                }
            }
            .map_err(|e| anyhow::anyhow!("sim: {e}"))?;
            eprintln!("sim: {steps} steps");
            Ok(NodeExit::Stopped)
        }))
    }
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
    clock: ClockLeader,
    started: std::time::Instant,
    /// The last error logged (without its time) and how often it came again since.
    last_error: Option<(String, u64)>,
}

/// An error's text without its leading `t = 12.345 s: `, to tell a repeat from news.
fn without_time(message: &str) -> &str {
    match message.strip_prefix("t = ").and_then(|m| m.split_once(" s: ")) {
        Some((_, rest)) => rest,
        None => message,
    }
}

/// How long the world waits for its followers' first waits.
const FOLLOWERS_JOIN_WAIT: Duration = Duration::from_secs(60);
/// How long the world waits for a follower whose wait it has reached before it goes on
/// without it (wall time): below the robot server's deadman (300 ms), which a world that
/// stands still trips.
const FOLLOWER_LEASE: Duration = Duration::from_millis(200);

impl ZenohSimBus {
    /// Declares the node's topics and subscriptions. `stop` ends the run when set; in
    /// lockstep the world waits for `followers` to join.
    pub async fn new(
        node: Arc<Node>,
        stop: Arc<AtomicBool>,
        followers: Vec<String>,
    ) -> Result<Self, BusError> {
        let mut joints = HashMap::new();
        for group in ["right_arm", "left_arm", "right_hand", "left_hand"] {
            let topic = topics::sim_joints(group);
            joints.insert(group.to_string(), node.publisher_on(&topic, Delivery::Latest).await?);
        }
        let (cmd_tx, commands) = mpsc::channel();
        let cmd_sub = node.subscribe(&topics::sim_cmd_any()).await?;
        tokio::spawn(async move {
            while let Some(r) = cmd_sub.recv().await {
                let group = r.key.rsplit('/').next().unwrap_or_default().to_string();
                if cmd_tx.send(JointCommand { group, q_rad: r.msg.position_rad }).is_err() {
                    break;
                }
            }
        });
        let (step_tx, steps) = mpsc::channel();
        let step_sub = node.subscribe::<Step>(&topics::sim_step()).await?;
        tokio::spawn(async move {
            while let Some(r) = step_sub.recv().await {
                if step_tx.send(r.msg.n).is_err() {
                    break;
                }
            }
        });
        Ok(ZenohSimBus {
            fingertips: node.publisher_on(&topics::sim_fingertips(), Delivery::Latest).await?,
            truth: node.publisher_on(&topics::sim_ground_truth(), Delivery::Latest).await?,
            camera: node.publisher_on(&topics::sim_camera(), Delivery::Latest).await?,
            rt: tokio::runtime::Handle::current(),
            clock: ClockLeader::new(&node, followers, FOLLOWER_LEASE).await?,
            started: std::time::Instant::now(),
            node,
            joints,
            commands,
            steps,
            stop,
            seq: 0,
            last_error: None,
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

    fn followers_joined(&mut self) -> Result<bool, String> {
        self.clock.joined(self.started.elapsed(), FOLLOWERS_JOIN_WAIT).map_err(|e| e.to_string())
    }

    fn followers_allow(&mut self, now_s: f64) -> Option<f64> {
        self.clock.step_until(now_s, &self.stop)
    }

    fn publish_time(&mut self, time_s: f64) {
        self.clock.publish_blocking(time_s);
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
        // A controller streams on for a while after a stop: the same refusal every period. Log
        // it once, and how often it came when something else comes (every one is an event).
        let what = without_time(message);
        match &mut self.last_error {
            Some((last, repeats)) if last == what => *repeats += 1,
            last => {
                if let Some((_, repeats)) = last.as_ref().filter(|(_, n)| *n > 0) {
                    tracing::error!("the last joint command refusal came {repeats} more time(s)");
                }
                *last = Some((what.to_string(), 0));
                tracing::error!(%message, "joint command rejected");
            }
        }
        let node = self.node.clone();
        let message = message.to_string();
        self.rt.spawn(async move {
            let _ = node.emit_event("command.rejected", &serde_json::json!({ "error": message })).await;
        });
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_refusal_repeated_at_a_later_time_is_the_same_refusal() {
        let a = "t = 50.592 s: safety stop of `right_arm` at [1.294]: link `right_link3` would leave the security box";
        let b = "t = 50.602 s: safety stop of `right_arm` at [1.294]: link `right_link3` would leave the security box";
        assert_eq!(super::without_time(a), super::without_time(b));
        assert_eq!(super::without_time("group `x` has 7 joints"), "group `x` has 7 joints");
    }
}
