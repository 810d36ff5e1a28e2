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

use super::backend::{ContactObject, HandBackend, KinematicHand, DEFAULT_CONTACT_STIFFNESS_N_PER_M};
use super::bus_sim::BusSimHand;
use super::grasp::{GraspSet, RoutineConfig, GRASPS_FILE};
use super::model::{HandModel, RIGHT_HAND_URDF};
use super::posture::{HandPosture, JOINT_NAMES};
use super::skills::{
    GraspGoal, GraspResult, GraspSkillFeedback, HandSkills, OpenFeedback, OpenGoal, OpenResult,
    UkrCycleFeedback, UkrCycleGoal, UkrCycleResult,
};
use super::ukr::UkrManifold;
use crate::bus::messages::JointState;
use crate::bus::pubsub::Publisher;
use crate::bus::{BusError, GoalContext, Message, Node, Skill, SkillFailure};

/// `hand.grasp`.
pub struct Grasp;
/// `hand.open`.
pub struct Open;
/// `hand.ukr_cycle`.
pub struct UkrCycle;

impl Message for GraspGoal {
    const TYPE_NAME: &'static str = "hand.GraspGoal";
}
impl Message for GraspSkillFeedback {
    const TYPE_NAME: &'static str = "hand.GraspFeedback";
}
impl Message for GraspResult {
    const TYPE_NAME: &'static str = "hand.GraspResult";
}
impl Message for OpenGoal {
    const TYPE_NAME: &'static str = "hand.OpenGoal";
}
impl Message for OpenFeedback {
    const TYPE_NAME: &'static str = "hand.OpenFeedback";
}
impl Message for OpenResult {
    const TYPE_NAME: &'static str = "hand.OpenResult";
}
impl Message for UkrCycleGoal {
    const TYPE_NAME: &'static str = "hand.UkrCycleGoal";
}
impl Message for UkrCycleFeedback {
    const TYPE_NAME: &'static str = "hand.UkrCycleFeedback";
}
impl Message for UkrCycleResult {
    const TYPE_NAME: &'static str = "hand.UkrCycleResult";
}
impl Skill for Grasp {
    const NAME: &'static str = super::skills::SKILL_GRASP;
    type Goal = GraspGoal;
    type Feedback = GraspSkillFeedback;
    type Result = GraspResult;
}
impl Skill for Open {
    const NAME: &'static str = super::skills::SKILL_OPEN;
    type Goal = OpenGoal;
    type Feedback = OpenFeedback;
    type Result = OpenResult;
}
impl Skill for UkrCycle {
    const NAME: &'static str = super::skills::SKILL_UKR_CYCLE;
    type Goal = UkrCycleGoal;
    type Feedback = UkrCycleFeedback;
    type Result = UkrCycleResult;
}

/// What `ambidex node hand` loads.
#[derive(Debug, Clone)]
pub struct HandNodeConfig {
    /// `right` or `left`.
    pub side: String,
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
    /// Defaults relative to the repository root `root`.
    pub fn new(root: &Path, side: &str) -> Self {
        HandNodeConfig {
            side: side.to_string(),
            urdf: root.join(if side == "left" {
                "config/robots/shadow_hand_left.urdf"
            } else {
                RIGHT_HAND_URDF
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
    /// `right` or `left`.
    pub side: String,
    period: Duration,
}

impl LoadedHandServer {
    /// Loads model, grasps and manifold; errors name the file and the reason.
    pub fn load(cfg: &HandNodeConfig) -> anyhow::Result<Self> {
        use anyhow::Context;
        if cfg.side != "right" && cfg.side != "left" {
            anyhow::bail!("--side must be `right` or `left`, got `{}`", cfg.side);
        }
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
        let skills = HandSkills { hand: Box::new(paced), grasps, manifold: Some(manifold), config };
        Ok(LoadedHandServer { skills, latest, side: cfg.side.clone(), period })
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
        let hand = BusSimHand::connect(node, &self.side, wait).await?;
        self.latest = hand.latest.clone();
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
    let LoadedHandServer { skills, latest, side: _, period } = loaded;
    let skills = Arc::new(Mutex::new(skills));
    let busy = Arc::new(AtomicBool::new(false));
    let (s, b) = (skills.clone(), busy.clone());
    node.serve::<Grasp, _, _>(move |goal: GraspGoal, ctx| {
        let (s, b) = (s.clone(), b.clone());
        run_routine(s, b, ctx, move |h, c, f| h.run_grasp(&goal, c, f))
    })
    .await?;
    let (s, b) = (skills.clone(), busy.clone());
    node.serve::<Open, _, _>(move |goal: OpenGoal, ctx| {
        let (s, b) = (s.clone(), b.clone());
        run_routine(s, b, ctx, move |h, c, f| h.run_open(&goal, c, f))
    })
    .await?;
    let (s, b) = (skills.clone(), busy.clone());
    node.serve::<UkrCycle, _, _>(move |goal: UkrCycleGoal, ctx| {
        let (s, b) = (s.clone(), b.clone());
        run_routine(s, b, ctx, move |h, c, f| h.run_ukr_cycle(&goal, c, f))
    })
    .await?;
    let publisher: Publisher<JointState> = node.publisher("joints").await?;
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
