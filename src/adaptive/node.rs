//! The adaptive-hand node: `ambidex node adaptive --hand HAND --backend sim|dynamixel`.
//!
//! Serves, for one hand and one object size:
//! - `adaptive.grasp`: close on the object at the grasp start (equal motor loads);
//! - `adaptive.primitive`: one principal component of a synergy set with an amplitude;
//! - `adaptive.move_object`: desired start and end object pose → classifier → task model →
//!   motor trajectory;
//! - `adaptive.release`: open the hand.
//!
//! Motor commands go out at the control rate (`period`), each a small step (at most 0.005 of a
//! motor's range), so a goal takes physical time and a cancel stops the hand within one period.
//! The planning and playing is [`PrimitiveExecutor`]'s; this file only puts it on the bus.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use super::executor::{
    BackendError, MotorBackend, MoveObjectGoal, PlayResult, PrimitiveExecutor, PrimitiveGoal, SimBackend,
};
use super::grasp::{grasp_start, GraspStart};
use super::hand_model::HandModel;
use super::planar::{Disc, PlanarHand, Pose2};
use super::primitives::SynergyLibrary;
use super::store::{TrialSource, TrialStore};
use super::task_model::{ForestParams, TaskModels};
use crate::bus::{BusError, GoalContext, Node, Skill, SkillFailure};
use crate::node_kind::{NodeEnv, NodeKind, Running, StopSignal};
use crate::wire::adaptive::{
    self as wire, Grasp, HandGoal, MotionFeedback, MotionResult, MoveObject, Primitive, Release,
};

// ---------------------------------------------------------------------------------------------
// The node kind

/// The adaptive-hand node kind.
pub struct AdaptiveNode;

/// Which motors the node drives, as the cell file and the command line say it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum AdaptiveBackend {
    /// The quasistatic model.
    #[default]
    Sim,
    /// Dynamixel servos on the serial port.
    Dynamixel,
}

/// Settings of the adaptive-hand node (its `settings:` in the cell file).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AdaptiveSettings {
    /// The hand (`config/adaptive/HAND.yaml`), e.g. `t42_pp`.
    pub hand: String,
    /// Diameter of the cylinder in the hand (mm); picks the synergy sets of the nearest size.
    pub diameter_mm: f64,
    pub backend: AdaptiveBackend,
    /// Serial port of the servos (backend `dynamixel`).
    pub serial_port: String,
    pub baud: u32,
    /// Synergy library (default `skills/primitives/HAND.yaml`).
    pub primitives: Option<PathBuf>,
    /// Trials database to train the task models for `adaptive.move_object` from.
    pub db: Option<PathBuf>,
    /// Motor command period (ms).
    pub period_ms: f64,
    /// Seed of the task models' forests.
    pub seed: u64,
}

impl Default for AdaptiveSettings {
    fn default() -> Self {
        AdaptiveSettings {
            hand: "t42_pp".into(),
            diameter_mm: 30.0,
            backend: AdaptiveBackend::Sim,
            serial_port: "/dev/ttyUSB0".into(),
            baud: 57600,
            primitives: None,
            db: None,
            period_ms: 10.0,
            seed: 0,
        }
    }
}

/// `ambidex node adaptive` flags (override the cell file's settings).
#[derive(clap::Args, Debug, Clone)]
pub struct AdaptiveArgs {
    /// The hand (`config/adaptive/HAND.yaml`), e.g. t42_pp (default t42_pp).
    #[arg(long)]
    pub hand: Option<String>,
    /// Diameter of the cylinder in the hand (mm; default 30); picks the synergy sets of the
    /// nearest size.
    #[arg(long)]
    pub diameter_mm: Option<f64>,
    /// `sim` (the quasistatic model) or `dynamixel` (servos on --serial-port).
    #[arg(long, value_enum)]
    pub hand_backend: Option<AdaptiveBackend>,
    /// Serial port of the servos (default /dev/ttyUSB0).
    #[arg(long)]
    pub serial_port: Option<String>,
    /// Baud rate of the servos (default 57600).
    #[arg(long)]
    pub baud: Option<u32>,
    /// Synergy library (default skills/primitives/HAND.yaml).
    #[arg(long)]
    pub primitives: Option<PathBuf>,
    /// Trials database to train the task models for `adaptive.move_object` from.
    #[arg(long)]
    pub db: Option<PathBuf>,
    /// Motor command period (ms; default 10).
    #[arg(long)]
    pub period_ms: Option<f64>,
    /// Seed of the task models' forests (default 0).
    #[arg(long)]
    pub seed: Option<u64>,
}

impl NodeKind for AdaptiveNode {
    const KIND: &'static str = "adaptive";
    const ABOUT: &'static str =
        "An adaptive (underactuated) hand: adaptive.grasp, primitive, move_object, release (--hand t42_pp).";
    type Settings = AdaptiveSettings;
    type Args = AdaptiveArgs;
    type Loaded = LoadedHand;

    fn apply_args(a: AdaptiveArgs, s: &mut AdaptiveSettings) {
        if let Some(v) = a.hand {
            s.hand = v;
        }
        if let Some(v) = a.diameter_mm {
            s.diameter_mm = v;
        }
        if let Some(v) = a.hand_backend {
            s.backend = v;
        }
        if let Some(v) = a.serial_port {
            s.serial_port = v;
        }
        if let Some(v) = a.baud {
            s.baud = v;
        }
        if a.primitives.is_some() {
            s.primitives = a.primitives;
        }
        if a.db.is_some() {
            s.db = a.db;
        }
        if let Some(v) = a.period_ms {
            s.period_ms = v;
        }
        if let Some(v) = a.seed {
            s.seed = v;
        }
    }

    fn load(s: &AdaptiveSettings, env: &NodeEnv) -> anyhow::Result<LoadedHand> {
        let mut cfg = AdaptiveNodeConfig::new(&env.root, &s.hand);
        cfg.diameter_mm = s.diameter_mm;
        if let Some(p) = &s.primitives {
            cfg.primitives = env.resolve(p);
        }
        cfg.db = s.db.as_ref().map(|p| env.resolve(p));
        if !(s.period_ms > 0.0 && s.period_ms.is_finite()) {
            anyhow::bail!("period_ms must be a positive number, got {}", s.period_ms);
        }
        cfg.period = Duration::from_secs_f64(s.period_ms * 1e-3);
        cfg.seed = s.seed;
        cfg.backend = match s.backend {
            AdaptiveBackend::Sim => HandBackendKind::Sim,
            AdaptiveBackend::Dynamixel => {
                HandBackendKind::Dynamixel { port: s.serial_port.clone(), baud: s.baud }
            }
        };
        // Model, synergy and task-model errors are reported before joining the bus.
        let loaded = LoadedHand::load(&cfg)?;
        if !loaded.has_task_models() {
            tracing::info!(hand = %s.hand, "no task models (no trials database): adaptive.move_object will fail");
        }
        Ok(loaded)
    }

    async fn start(node: Arc<Node>, loaded: LoadedHand, stop: StopSignal) -> anyhow::Result<Running> {
        serve(&node, loaded).await?;
        Ok(Running::until_stopped(stop))
    }
}

impl From<Pose2> for wire::Pose2 {
    fn from(p: Pose2) -> Self {
        wire::Pose2 { x_m: p.x_m, y_m: p.y_m, theta_rad: p.theta_rad }
    }
}

impl From<wire::Pose2> for Pose2 {
    fn from(p: wire::Pose2) -> Self {
        Pose2 { x_m: p.x_m, y_m: p.y_m, theta_rad: p.theta_rad }
    }
}

// ---------------------------------------------------------------------------------------------
// Configuration

/// Which motors the node drives.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum HandBackendKind {
    /// The quasistatic model of `super::planar`.
    Sim,
    /// Dynamixel servos on a serial port.
    Dynamixel { port: String, baud: u32 },
}

/// Everything `ambidex node adaptive` needs.
#[derive(Debug, Clone)]
pub struct AdaptiveNodeConfig {
    /// Hand name, e.g. `t42_pp` (`config/adaptive/HAND.yaml`).
    pub hand: String,
    pub config_dir: PathBuf,
    pub diameter_mm: f64,
    pub backend: HandBackendKind,
    /// Synergy library; default `skills/primitives/HAND.yaml`.
    pub primitives: PathBuf,
    /// Trials database to train the task models from (experiment trials of this hand and
    /// size); without one, `adaptive.move_object` fails with a reason.
    pub db: Option<PathBuf>,
    /// Control period: one motor command per period.
    pub period: Duration,
    pub seed: u64,
}

impl AdaptiveNodeConfig {
    /// Defaults for `hand` relative to the repository root `root`.
    pub fn new(root: &std::path::Path, hand: &str) -> Self {
        AdaptiveNodeConfig {
            hand: hand.to_string(),
            config_dir: root.join("config/adaptive"),
            diameter_mm: 30.0,
            backend: HandBackendKind::Sim,
            primitives: root.join(format!("skills/primitives/{hand}.yaml")),
            db: None,
            period: Duration::from_millis(10),
            seed: 0,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The node

/// The hand, its plans and whether it holds the object.
struct Hand {
    name: String,
    model: HandModel,
    planar: Option<(PlanarHand, Disc, GraspStart)>,
    backend_kind: HandBackendKind,
    backend: Option<Box<dyn ObservedBackend>>,
    executor: PrimitiveExecutor,
    grasped: bool,
}

/// A motor backend that may also observe the object.
trait ObservedBackend: MotorBackend + Send {
    fn object(&self) -> Option<Pose2>;
    fn release(&mut self) -> Result<(), BackendError>;
}

impl ObservedBackend for SimBackend {
    fn object(&self) -> Option<Pose2> {
        self.holding.then(|| SimBackend::object(self))
    }
    fn release(&mut self) -> Result<(), BackendError> {
        self.holding = false;
        Ok(())
    }
}

impl ObservedBackend for super::dynamixel::DynamixelBackend {
    fn object(&self) -> Option<Pose2> {
        None
    }
    fn release(&mut self) -> Result<(), BackendError> {
        let n = self.n_motors();
        self.command(&vec![0.0; n])
    }
}

fn failure(e: impl std::fmt::Display) -> SkillFailure {
    SkillFailure::aborted(e.to_string())
}

impl Hand {
    fn load(cfg: &AdaptiveNodeConfig) -> anyhow::Result<Hand> {
        use anyhow::Context;
        let model = HandModel::load_named(&cfg.config_dir, &cfg.hand)?;
        let lib = SynergyLibrary::load(&cfg.primitives).map_err(anyhow::Error::msg)?;
        let file = lib
            .nearest_size(cfg.diameter_mm * 1e-3)
            .with_context(|| format!("{}: no synergy sets", cfg.primitives.display()))?
            .clone();
        let planar = match PlanarHand::new(&model) {
            Ok(hand) => {
                let disc = Disc { radius_m: cfg.diameter_mm * 1e-3 / 2.0 };
                let start = grasp_start(&hand, &disc, model.grasp_preload_n)
                    .with_context(|| format!("grasp start for a {} mm cylinder", cfg.diameter_mm))?;
                Some((hand, disc, start))
            }
            Err(e) if cfg.backend == HandBackendKind::Sim => {
                anyhow::bail!("hand '{}' has no simulation: {e}", cfg.hand)
            }
            Err(_) => None,
        };
        let task_models = match &cfg.db {
            None => None,
            Some(db) => {
                let store = TrialStore::open(db)?;
                let hid = store.hand_id(&model.hand)?;
                let oid = store.object_id("cylinder", cfg.diameter_mm * 1e-3)?;
                let trials =
                    store.load_trials(hid, oid, Some(TrialSource::Experiment), model.motors.len())?;
                if trials.is_empty() {
                    anyhow::bail!(
                        "{}: no experiment trials of {} / {} mm (run `ambidex adaptive explore` and `collect`)",
                        db.display(),
                        model.hand,
                        cfg.diameter_mm
                    );
                }
                let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
                let params = ForestParams::default();
                Some(TaskModels::train(&model, &trials, &params, &mut rng)?)
            }
        };
        Ok(Hand {
            name: cfg.hand.clone(),
            model,
            planar,
            backend_kind: cfg.backend.clone(),
            backend: None,
            executor: PrimitiveExecutor::new(file, task_models),
            grasped: false,
        })
    }

    fn check_hand(&self, hand: &Option<String>) -> Result<(), SkillFailure> {
        match hand {
            Some(h) if *h != self.name => Err(SkillFailure::bad_goal(format!(
                "this node drives hand '{}', the goal is for '{h}'",
                self.name
            ))),
            _ => Ok(()),
        }
    }

    /// A fresh backend at the open hand (sim: the object held at the grasp start).
    fn connect(&mut self) -> Result<(), SkillFailure> {
        if self.backend.is_some() && !matches!(self.backend_kind, HandBackendKind::Sim) {
            return Ok(());
        }
        let backend: Box<dyn ObservedBackend> = match &self.backend_kind {
            HandBackendKind::Sim => {
                let (hand, disc, start) = self.planar.as_ref().ok_or_else(|| failure("no simulation"))?;
                Box::new(SimBackend::new(self.model.clone(), hand.clone(), *disc, start))
            }
            HandBackendKind::Dynamixel { port, baud } => {
                Box::new(super::dynamixel::DynamixelBackend::open(port, *baud, &self.model).map_err(failure)?)
            }
        };
        self.backend = Some(backend);
        Ok(())
    }
}

/// A backend that waits one control period after each command, so that motion takes time.
struct Paced<'a> {
    inner: &'a mut dyn ObservedBackend,
    period: Duration,
}

impl MotorBackend for Paced<'_> {
    fn n_motors(&self) -> usize {
        self.inner.n_motors()
    }
    fn command(&mut self, positions: &[f64]) -> Result<(), BackendError> {
        self.inner.command(positions)?;
        std::thread::sleep(self.period);
        Ok(())
    }
    fn read(&mut self) -> Result<Vec<f64>, BackendError> {
        self.inner.read()
    }
}

/// Points from `from` (exclusive) towards `to` (exclusive) so that no motor moves more than
/// `max_step` between two commands.
fn ramp(from: &[f64], to: &[f64], max_step: f64) -> Vec<Vec<f64>> {
    let biggest = from.iter().zip(to).fold(0.0f64, |a, (f, t)| a.max((t - f).abs()));
    let n = (biggest / max_step.max(1e-6)).ceil() as usize;
    (1..n)
        .map(|k| {
            let a = k as f64 / n as f64;
            from.iter().zip(to).map(|(f, t)| f + a * (t - f)).collect()
        })
        .collect()
}

/// What a motion goal asks for.
enum Motion {
    Grasp,
    Release,
    Primitive(PrimitiveGoal),
    MoveObject(MoveObjectGoal),
}

/// Plays `motion` on the hand in a blocking thread, forwarding feedback and cancel.
async fn run_motion<S>(
    hand: Arc<Mutex<Hand>>,
    period: Duration,
    motion: Motion,
    ctx: GoalContext<S>,
) -> Result<MotionResult, SkillFailure>
where
    S: Skill<Feedback = MotionFeedback, Result = MotionResult>,
{
    ctx.run_blocking(move |worker_cancel, fb_tx| -> Result<MotionResult, SkillFailure> {
        let mut hand = hand.lock().map_err(|_| failure("hand state poisoned by an earlier panic"))?;
        let hand = &mut *hand;
        let trajectory: Vec<Vec<f64>> = match &motion {
            Motion::Grasp => {
                hand.connect()?;
                hand.grasped = true;
                // The grasp start itself (sim: the backend starts there).
                vec![hand.executor.grasp_positions().to_vec()]
            }
            Motion::Release => Vec::new(),
            Motion::Primitive(goal) => {
                if !hand.grasped {
                    return Err(failure("not grasping: call adaptive.grasp first"));
                }
                hand.executor.plan_primitive(goal).map_err(|e| SkillFailure::bad_goal(e.to_string()))?
            }
            Motion::MoveObject(goal) => {
                if !hand.grasped {
                    return Err(failure("not grasping: call adaptive.grasp first"));
                }
                let dist_m = ((goal.end.x_m - goal.start.x_m).powi(2)
                    + (goal.end.y_m - goal.start.y_m).powi(2))
                .sqrt()
                    + 0.02 * (goal.end.theta_rad - goal.start.theta_rad).abs();
                // About one sample per 0.1 mm of object motion.
                let samples = ((dist_m / 1e-4).ceil() as usize).clamp(10, 2000);
                hand.executor.plan_move_object(goal, samples).map_err(|e| failure(e.to_string()))?
            }
        };
        let backend =
            hand.backend.as_deref_mut().ok_or_else(|| failure("not grasping: call adaptive.grasp first"))?;
        if let Motion::Release = motion {
            backend.release().map_err(failure)?;
            let final_positions = backend.read().map_err(failure)?;
            hand.grasped = false;
            return Ok(MotionResult {
                hand: hand.name.clone(),
                steps_sent: 0,
                final_positions,
                object: None,
            });
        }
        // No jumps: ramp from where the motors are to the plan's first point.
        let trajectory = match (backend.read(), trajectory.first()) {
            (Ok(now), Some(first)) if now.len() == first.len() => {
                let mut ramped = ramp(&now, first, hand.executor.max_step);
                ramped.extend(trajectory);
                ramped
            }
            _ => trajectory,
        };
        let steps = trajectory.len();
        let mut paced = Paced { inner: backend, period };
        let played = hand.executor.play(&mut paced, &trajectory, worker_cancel, |step, p| {
            if step % 5 == 0 || step == steps {
                fb_tx(MotionFeedback { step, steps, positions: p.to_vec() });
            }
        });
        let object = backend.object();
        let PlayResult { steps_sent, cancelled, final_positions } = match played {
            Ok(r) => r,
            Err(e) => {
                // The simulated hand knows when it dropped the object.
                if hand.backend_kind == HandBackendKind::Sim {
                    hand.grasped = object.is_some();
                }
                return Err(failure(e));
            }
        };
        if cancelled {
            return Err(SkillFailure::cancelled());
        }
        Ok(MotionResult {
            hand: hand.name.clone(),
            steps_sent,
            final_positions,
            object: object.map(Into::into),
        })
    })
    .await
}

/// A hand loaded for the node: model, synergy sets, grasp start and task models.
pub struct LoadedHand {
    hand: Hand,
    period: Duration,
}

impl LoadedHand {
    /// Loads everything `cfg` names; errors name the file and the reason. Nothing touches the
    /// motors yet (that happens at the first `adaptive.grasp`).
    pub fn load(cfg: &AdaptiveNodeConfig) -> anyhow::Result<LoadedHand> {
        Ok(LoadedHand { hand: Hand::load(cfg)?, period: cfg.period })
    }

    /// Whether `adaptive.move_object` can run (task models were trained).
    pub fn has_task_models(&self) -> bool {
        self.hand.executor.has_task_models()
    }
}

/// Serves the hand's four skills on `node`.
pub async fn serve(node: &Node, loaded: LoadedHand) -> Result<(), BusError> {
    let LoadedHand { hand, period } = loaded;
    let hand = Arc::new(Mutex::new(hand));
    let check = |hand: &Arc<Mutex<Hand>>, h: &Option<String>| -> Result<(), SkillFailure> {
        hand.lock().map_err(|_| failure("hand state poisoned"))?.check_hand(h)
    };
    let h = hand.clone();
    node.serve::<Grasp, _, _>(move |goal: HandGoal, ctx| {
        let h = h.clone();
        async move {
            check(&h, &goal.hand)?;
            run_motion(h, period, Motion::Grasp, ctx).await
        }
    })
    .await?;
    let h = hand.clone();
    node.serve::<Release, _, _>(move |goal: HandGoal, ctx| {
        let h = h.clone();
        async move {
            check(&h, &goal.hand)?;
            run_motion(h, period, Motion::Release, ctx).await
        }
    })
    .await?;
    let h = hand.clone();
    node.serve::<Primitive, _, _>(move |goal: wire::PrimitiveGoal, ctx| {
        let h = h.clone();
        async move {
            check(&h, &goal.hand)?;
            let g = PrimitiveGoal {
                synergy_set: goal.synergy_set,
                component: goal.component,
                amplitude: goal.amplitude,
            };
            run_motion(h, period, Motion::Primitive(g), ctx).await
        }
    })
    .await?;
    let h = hand.clone();
    node.serve::<MoveObject, _, _>(move |goal: wire::MoveObjectGoal, ctx| {
        let h = h.clone();
        async move {
            check(&h, &goal.hand)?;
            run_motion(
                h,
                period,
                Motion::MoveObject(MoveObjectGoal { start: goal.start.into(), end: goal.end.into() }),
                ctx,
            )
            .await
        }
    })
    .await?;
    Ok(())
}
