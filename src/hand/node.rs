//! The hand server on the bus: `ambidex node hand --side right|left`.
//!
//! Serves `hand.grasp`, `hand.open` and `hand.ukr_cycle` ([`super::skills::HandSkills`]) and
//! publishes the measured posture on `ambidex/<cell>/hand/<side>/joints` (node `hand/<side>`;
//! JointState, the
//! canonical 24-joint order, radians) every control period while a skill runs and once a
//! second when idle. One skill runs at a time; a second goal waits for the first.
//!
//! Backends: the kinematic hand (commanded = measured, fingertips stopped by an optional rigid
//! object held in the palm), paced in real time; or, with `--sim-world`, the Shadow hand of
//! `ambidex node sim` over the bus ([`super::bus_sim::BusSimHand`]). In-process, the rapier
//! world is driven through [`super::sim_backend::SimHand`].

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use serde::Deserialize;

use super::backend::{ContactObject, HandBackend, KinematicHand, DEFAULT_CONTACT_STIFFNESS_N_PER_M};
use super::bus_sim::BusSimHand;
use super::cycle::{CycleFeedback, CycleOutcome, CycleParams};
use super::grasp::{FingerContact, GraspFeedback, GraspOutcome, GraspSet, RoutineConfig, GRASPS_FILE};
use super::model::{Finger, HandModel, RIGHT_HAND_URDF};
use super::posture::{HandPosture, JOINT_NAMES};
use super::skills::{HandSkills, OpenOutcome};
use super::ukr::UkrManifold;
use super::HandError;
use crate::bus::clock::ClockFollower;
use crate::bus::pubsub::{Delivery, Publisher};
use crate::bus::{BusError, GoalContext, Node, Skill, SkillFailure};
use crate::kinematics::Side;
use crate::node_kind::{NodeEnv, NodeKind, Running, StopSignal};
use crate::wire::hand::{self as wire, Grasp, Open, UkrCycle};
use crate::wire::{topics, JointState};

/// The Shadow hand server kind.
pub struct HandNode;

/// What the hand server drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HandBackendChoice {
    /// The kinematic hand (commanded = measured), paced in real time.
    #[default]
    Kinematic,
    /// The Shadow hand of the simulated world on the bus (`ambidex node sim`, same cell).
    SimWorld,
}

/// Settings of the hand server (its `settings:` in the cell file).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HandSettings {
    /// Which hand: the node is `hand/<side>`.
    pub side: Side,
    pub backend: HandBackendChoice,
    /// The kinematic hand holds the object of this grasp prototype (`power`, `pinch`, ...).
    pub hold: Option<String>,
    /// With the simulated world: how long to wait for its first joint state (s).
    pub sim_wait_s: f64,
}

impl Default for HandSettings {
    fn default() -> Self {
        HandSettings {
            side: Side::Right,
            backend: HandBackendChoice::Kinematic,
            hold: None,
            sim_wait_s: 30.0,
        }
    }
}

/// `ambidex node hand` flags (override the cell file's settings).
#[derive(clap::Args, Debug, Clone)]
pub struct HandArgs {
    /// Which Shadow hand, `right` or `left` (the node is `hand/<side>`; default right).
    #[arg(long)]
    pub side: Option<Side>,
    /// The kinematic hand holds the object of this grasp prototype (power, pinch, ...).
    #[arg(long)]
    pub hold: Option<String>,
    /// Drive the Shadow hand of `ambidex node sim` (same cell) over the bus instead of the
    /// kinematic hand.
    #[arg(long)]
    pub sim_world: bool,
    /// With --sim-world: how long to wait for the simulator's first joint state (s; default 30).
    #[arg(long)]
    pub sim_wait_s: Option<f64>,
}

/// The loaded hand and where it runs.
pub struct LoadedHand {
    server: LoadedHandServer,
    config: HandNodeConfig,
    backend: HandBackendChoice,
    sim_wait: Duration,
}

impl NodeKind for HandNode {
    const KIND: &'static str = "hand";
    const ABOUT: &'static str =
        "A Shadow hand server: hand.grasp, hand.open, hand.ukr_cycle (--side right|left, --hold or --sim-world).";
    type Settings = HandSettings;
    type Args = HandArgs;
    type Loaded = LoadedHand;

    fn apply_args(a: HandArgs, s: &mut HandSettings) {
        if let Some(v) = a.side {
            s.side = v;
        }
        if a.hold.is_some() {
            s.hold = a.hold;
        }
        if a.sim_world {
            s.backend = HandBackendChoice::SimWorld;
        }
        if let Some(v) = a.sim_wait_s {
            s.sim_wait_s = v;
        }
    }

    fn default_name(s: &HandSettings) -> String {
        topics::hand_node(s.side.name())
    }

    fn load(s: &HandSettings, env: &NodeEnv) -> anyhow::Result<LoadedHand> {
        if s.backend == HandBackendChoice::SimWorld && s.hold.is_some() {
            anyhow::bail!(
                "hold is for the kinematic hand; in the simulated world the hand touches what is there"
            );
        }
        if !(s.sim_wait_s >= 0.0 && s.sim_wait_s <= 3600.0) {
            anyhow::bail!("sim_wait_s must be within 0..=3600 s, got {}", s.sim_wait_s);
        }
        let mut config = HandNodeConfig::new(&env.root, s.side);
        config.hold = s.hold.clone();
        // Model, grasp and manifold errors are reported before joining the bus.
        let server = LoadedHandServer::load(&config)?;
        Ok(LoadedHand { server, config, backend: s.backend, sim_wait: Duration::from_secs_f64(s.sim_wait_s) })
    }

    async fn start(node: Arc<Node>, loaded: LoadedHand, stop: StopSignal) -> anyhow::Result<Running> {
        let LoadedHand { server, config, backend, sim_wait } = loaded;
        let server = match backend {
            HandBackendChoice::SimWorld => server.on_sim_world(&config, &node, sim_wait).await?,
            HandBackendChoice::Kinematic => server,
        };
        serve(&node, server).await?;
        let what = match backend {
            HandBackendChoice::SimWorld => "the simulated world's Shadow hand",
            HandBackendChoice::Kinematic => "kinematic Shadow hand",
        };
        tracing::info!(node = %node.name(), "serving the {what}");
        Ok(Running::until_stopped(stop))
    }
}

// Core types to their wire form: a change to a core type cannot change the wire unnoticed.

impl From<Finger> for wire::Finger {
    fn from(f: Finger) -> Self {
        match f {
            Finger::Thumb => wire::Finger::Thumb,
            Finger::Index => wire::Finger::Index,
            Finger::Middle => wire::Finger::Middle,
            Finger::Ring => wire::Finger::Ring,
            Finger::Little => wire::Finger::Little,
        }
    }
}

impl From<&FingerContact> for wire::FingerContact {
    fn from(c: &FingerContact) -> Self {
        wire::FingerContact { finger: c.finger.into(), force_n: c.force_n }
    }
}

impl From<HandPosture> for wire::HandPosture {
    fn from(p: HandPosture) -> Self {
        wire::HandPosture { q_rad: p.q_rad }
    }
}

impl From<&GraspFeedback> for wire::GraspFeedback {
    fn from(f: &GraspFeedback) -> Self {
        wire::GraspFeedback {
            phase: f.phase.clone(),
            elapsed_s: f.elapsed_s,
            forces_n: f.forces_n,
            touching: f.touching,
        }
    }
}

impl From<GraspOutcome> for wire::GraspResult {
    fn from(o: GraspOutcome) -> Self {
        wire::GraspResult {
            prototype: o.prototype,
            touching: o.touching.iter().map(Into::into).collect(),
            forces_n: o.forces_n,
            elapsed_s: o.elapsed_s,
        }
    }
}

impl From<OpenOutcome> for wire::OpenResult {
    fn from(o: OpenOutcome) -> Self {
        wire::OpenResult { posture: o.posture.into(), elapsed_s: o.elapsed_s }
    }
}

impl From<&CycleFeedback> for wire::UkrCycleFeedback {
    fn from(f: &CycleFeedback) -> Self {
        wire::UkrCycleFeedback {
            cycle: f.cycle,
            cycles: f.cycles,
            latent_t_rad: f.latent_t_rad,
            elapsed_s: f.elapsed_s,
            max_forces_n: f.max_forces_n,
        }
    }
}

impl From<CycleOutcome> for wire::UkrCycleResult {
    fn from(o: CycleOutcome) -> Self {
        wire::UkrCycleResult {
            cycles_done: o.cycles_done,
            latent_radius_m: o.latent_radius_m,
            elapsed_s: o.elapsed_s,
        }
    }
}

/// The cycle parameters of a `hand.ukr_cycle` goal.
pub fn cycle_params(goal: &wire::UkrCycleGoal) -> CycleParams {
    let mut params = CycleParams::new(goal.radius_m, goal.speed, goal.cycles);
    if let Some(s) = goal.squeeze_m {
        params.squeeze_m = s;
    }
    params
}

/// What `ambidex node hand` loads.
#[derive(Debug, Clone)]
pub struct HandNodeConfig {
    pub side: Side,
    pub urdf: PathBuf,
    pub grasps: PathBuf,
    pub manifold: PathBuf,
    /// The kinematic hand holds the object of this grasp prototype (its shape at its
    /// hand-object transform); `None`: nothing to touch.
    pub hold: Option<String>,
    /// Run in real time (sleep one control period per step); off only in tests.
    pub realtime: bool,
}

impl HandNodeConfig {
    /// Defaults relative to the asset root `root`.
    pub fn new(root: &Path, side: Side) -> Self {
        HandNodeConfig {
            side,
            urdf: root.join(match side {
                Side::Left => "config/robots/shadow_hand_left.urdf",
                Side::Right => RIGHT_HAND_URDF,
            }),
            grasps: root.join(GRASPS_FILE),
            manifold: root.join("skills/cap_turn/manifold.ukr"),
            hold: None,
            realtime: true,
        }
    }
}

/// A backend that sleeps through each step (real time) and records the posture for the
/// publisher.
struct Paced {
    inner: KinematicHand,
    realtime: bool,
    latest: Arc<Mutex<HandPosture>>,
}

impl HandBackend for Paced {
    fn command(&mut self, posture: HandPosture) {
        self.inner.command(posture)
    }
    fn measured(&self) -> HandPosture {
        self.inner.measured()
    }
    fn fingertip_forces_n(&self) -> [f64; 5] {
        self.inner.fingertip_forces_n()
    }
    fn step(&mut self, dt_s: f64) {
        self.inner.step(dt_s);
        if let Ok(mut l) = self.latest.lock() {
            *l = self.inner.measured();
        }
        if self.realtime {
            std::thread::sleep(Duration::from_secs_f64(dt_s));
        }
    }
}

/// The loaded hand, ready to serve.
pub struct LoadedHandServer {
    skills: HandSkills,
    latest: Arc<Mutex<HandPosture>>,
    pub side: Side,
    period: Duration,
    /// The world's clock, on the simulator's hand: the kept grip runs on its time.
    clock: Option<Arc<ClockFollower>>,
}

impl LoadedHandServer {
    /// Loads model, grasps and manifold; errors name the file and the reason.
    pub fn load(cfg: &HandNodeConfig) -> anyhow::Result<Self> {
        use anyhow::Context;
        let model = HandModel::load(&cfg.urdf)?;
        let grasps = GraspSet::load(&cfg.grasps)?;
        let manifold = UkrManifold::load(&cfg.manifold)
            .with_context(|| format!("loading the cap-turning manifold {}", cfg.manifold.display()))?;
        let config = RoutineConfig::new(model.max_speed_rad_s);
        let mut hand = KinematicHand::new(model, HandPosture::ZERO);
        if let Some(name) = &cfg.hold {
            let proto = grasps.get(name)?;
            let shape = proto
                .object
                .ok_or_else(|| anyhow::anyhow!("grasp prototype `{name}` describes no object to hold"))?;
            hand = hand.with_object(ContactObject {
                palm_from_object: proto.palm_from_object,
                shape,
                stiffness_n_per_m: DEFAULT_CONTACT_STIFFNESS_N_PER_M,
            });
        }
        let latest = Arc::new(Mutex::new(hand.measured()));
        let paced = Paced { inner: hand, realtime: cfg.realtime, latest: latest.clone() };
        let period = Duration::from_secs_f64(config.control_period_s);
        let skills =
            HandSkills { hand: Box::new(paced), grasps, manifold: Some(manifold), config, hold: None };
        Ok(LoadedHandServer { skills, latest, side: cfg.side, period, clock: None })
    }

    /// The same server on the Shadow hand `side` of the simulator on the bus (`ambidex node
    /// sim`) instead of the kinematic hand; waits up to `wait` for the simulator's first joint
    /// state. The files stay as [`LoadedHandServer::load`] loaded them.
    pub async fn on_sim_world(
        mut self,
        cfg: &HandNodeConfig,
        node: &Arc<Node>,
        wait: Duration,
    ) -> anyhow::Result<Self> {
        if cfg.hold.is_some() {
            anyhow::bail!(
                "--hold is for the kinematic hand; in the simulated world the hand touches what is there"
            );
        }
        let hand = BusSimHand::connect(node, self.side, wait).await?;
        self.latest = hand.latest.clone();
        self.clock = Some(hand.clock.clone());
        self.skills.hand = Box::new(hand);
        Ok(self)
    }
}

fn joint_state(p: &HandPosture, seq: u64) -> JointState {
    JointState {
        stamp_ns: std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(0),
        seq,
        names: JOINT_NAMES.iter().map(|n| n.to_string()).collect(),
        position_rad: p.q_rad.to_vec(),
        velocity_rad_s: Vec::new(),
        effort_nm: Vec::new(),
    }
}

/// Runs one routine on the blocking pool (see [`GoalContext::run_blocking`]).
async fn run_routine<S, F>(
    skills: Arc<Mutex<HandSkills>>,
    busy: Arc<AtomicBool>,
    ctx: GoalContext<S>,
    routine: F,
) -> Result<S::Result, SkillFailure>
where
    S: Skill,
    S::Feedback: Clone,
    F: FnOnce(
            &mut HandSkills,
            &AtomicBool,
            &mut dyn FnMut(&S::Feedback),
        ) -> Result<S::Result, super::HandError>
        + Send
        + 'static,
{
    ctx.run_blocking(move |cancel, feedback| {
        let mut skills =
            skills.lock().map_err(|_| SkillFailure::aborted("hand state poisoned by a panic"))?;
        busy.store(true, Ordering::SeqCst);
        let r = routine(&mut skills, cancel, &mut |f: &S::Feedback| feedback(f.clone()));
        skills.hand.idle();
        busy.store(false, Ordering::SeqCst);
        r.map_err(|e| match e {
            super::HandError::Cancelled { .. } => SkillFailure::cancelled(),
            super::HandError::Invalid(m) => SkillFailure::bad_goal(m),
            other => SkillFailure::aborted(other.to_string()),
        })
    })
    .await
}

/// Serves the hand's skills on `node` and publishes its posture until the node shuts down.
pub async fn serve(node: &Arc<Node>, loaded: LoadedHandServer) -> Result<(), BusError> {
    let LoadedHandServer { skills, latest, side, period, clock } = loaded;
    let skills = Arc::new(Mutex::new(skills));
    let busy = Arc::new(AtomicBool::new(false));
    let (s, b) = (skills.clone(), busy.clone());
    node.serve::<Grasp, _, _>(move |goal: wire::GraspGoal, ctx| {
        let (s, b) = (s.clone(), b.clone());
        run_routine(s, b, ctx, move |h, c, f| {
            let o = h.run_grasp(&goal.prototype, c, &mut |fb| f(&fb.into()))?;
            // A grasp that does not hold is a failure of the skill, not a result.
            if !o.success {
                let why = o.reason.as_deref().unwrap_or("too few fingers touched");
                return Err(HandError::NotAchieved(format!("grasp `{}` does not hold: {why}", o.prototype)));
            }
            Ok(o.into())
        })
    })
    .await?;
    let (s, b) = (skills.clone(), busy.clone());
    node.serve::<Open, _, _>(move |goal: wire::OpenGoal, ctx| {
        let (s, b) = (s.clone(), b.clone());
        run_routine(s, b, ctx, move |h, c, f| {
            let o = h.run_open(goal.prototype.as_deref(), c)?;
            f(&wire::OpenFeedback { elapsed_s: o.elapsed_s });
            Ok(o.into())
        })
    })
    .await?;
    let (s, b) = (skills.clone(), busy.clone());
    node.serve::<UkrCycle, _, _>(move |goal: wire::UkrCycleGoal, ctx| {
        let (s, b) = (s.clone(), b.clone());
        run_routine(s, b, ctx, move |h, c, f| {
            h.run_ukr_cycle(&cycle_params(&goal), c, &mut |fb| f(&fb.into())).map(Into::into)
        })
    })
    .await?;
    // Between skills, the grip of the last grasp that held is kept (its fingers pressing as
    // the load shifts), at the control period, while no skill holds the hand.
    // When the object leaves the grip, the chart hears `hand.<side>.grip.lost` (data: the
    // prototype held, the fingertip forces).
    let holding = Arc::downgrade(&skills);
    let hold_period = skills.lock().map(|s| s.config.control_period_s).unwrap_or(0.01);
    let events = node.clone();
    tokio::spawn(async move {
        let mut next_s = clock.as_ref().map(|c| c.now_s().unwrap_or(0.0));
        loop {
            // On the simulator's hand, a period of the world's time. While the grip is kept
            // the world waits for it as for a routine's steps (in lockstep): the fingers must
            // answer the load as it shifts, not when the world lets them; otherwise (a routine
            // runs, or nothing is held) it only keeps the world's time.
            match &clock {
                Some(c) => {
                    let next = ClockFollower::next_period(next_s, c.now_s().unwrap_or(0.0), hold_period);
                    next_s = Some(next);
                    let keeping = holding.upgrade().and_then(|s| s.try_lock().ok().map(|s| s.holding()));
                    let waited = if keeping == Some(true) {
                        c.sleep_until(next).await
                    } else {
                        c.wait_until(next).await
                    };
                    if waited.is_err() {
                        break;
                    }
                }
                None => tokio::time::sleep(std::time::Duration::from_secs_f64(hold_period)).await,
            }
            let Some(skills) = holding.upgrade() else { break };
            let lost = skills.try_lock().ok().and_then(|mut s| s.hold_step());
            if let Some((prototype, forces_n)) = lost {
                // Nothing to keep: the world need not wait for this hand.
                if let Some(c) = &clock {
                    let _ = c.idle().await;
                }
                tracing::warn!(%prototype, ?forces_n, "the grip lost its object");
                let data = serde_json::json!({ "prototype": prototype, "forces_n": forces_n });
                if let Err(e) = events.emit_event("grip.lost", &data).await {
                    tracing::warn!("grip.lost not sent: {e}");
                }
            }
        }
    });
    let publisher: Publisher<JointState> =
        node.publisher_on(&topics::hand_joints(side.name()), Delivery::Latest).await?;
    tokio::spawn(async move {
        let mut seq = 0u64;
        let mut idle = 0u32;
        loop {
            tokio::time::sleep(period).await;
            let moving = busy.load(Ordering::SeqCst);
            idle = if moving { 0 } else { idle + 1 };
            if moving || idle % 100 == 1 {
                let p = latest.lock().map(|p| *p).unwrap_or_default();
                seq += 1;
                if publisher.put(&joint_state(&p, seq)).await.is_err() {
                    break;
                }
            }
        }
    });
    Ok(())
}
