//! The robot server on the bus: `ambidex node arm`, both arms of the cell in one node (it owns
//! the scene model of both).
//!
//! Skills: `arm.move_joints`, `arm.move_pose`, `arm.reach_grasp`, `arm.handover`,
//! `arm.upright`, `arm.retract`, `arm.stop`, `arm.recover` ([`crate::wire::arm`]).
//! A goal is planned and its whole path checked before anything moves ([`super::planner`]);
//! a control loop then streams set-points at `control_hz` to the backend, checking
//! `horizon_s` ahead against the other arm ([`super::controller`]). Backends: `kinematic`
//! (the commanded posture is the measured one: tests and chart development) and `sim_world`
//! (the arms of `ambidex node sim` in the same cell, `sim/cmd/<side>_arm` and
//! `sim/joints/<side>_arm`); a real arm implements [`ArmDriver`].
//!
//! Deadman: when the commander of a motion vanishes (the caller token of its client's session
//! goes: its process died or its session closed), or, with the simulated world, when no
//! joint state of an arm has arrived for `deadman_ms`, the motion decelerates to a hold and
//! fails `deadman: ...`.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use tokio::sync::oneshot;

use super::controller::{ArmController, MotionEnd, StopReason};
use super::planner::{
    prototype_grasp, GraspTarget, PlanError, Planner, PoseTarget, CARRY_ACCELERATION_RAD_S2,
};
use super::scene::{SceneInputs, SEEN_OBJECTS};
use crate::bus::clock::ClockFollower;
use crate::bus::pubsub::{Delivery, Publisher};
use crate::bus::{GoalContext, Node, Skill, SkillFailure};
use crate::hand::grasp::GraspSet;
use crate::kinematics::cell::{Cell, SceneState, Side};
use crate::kinematics::symmetry::Strategy;
use crate::node_kind::{NodeEnv, NodeKind, Running, StopSignal};
use crate::sim::scenario::{CameraSpec, MountingFile, PoseSpec};
use crate::wire::arm::{self as wire, ArmSide, IkStrategy, PoseKind, ToolAxis};
use crate::wire::{topics, JointState};

/// The robot server kind.
pub struct ArmNode;

/// What the robot server drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum ArmBackendChoice {
    /// Commanded = measured, no physics.
    #[default]
    Kinematic,
    /// The arms of `ambidex node sim` (same cell) over the bus.
    SimWorld,
}

/// Settings of the robot server (its `settings:` in the cell file).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ArmSettings {
    pub backend: ArmBackendChoice,
    /// Set-points per second.
    pub control_hz: f64,
    /// Acceleration limit of every joint (rad/s^2); velocities are the URDF's.
    pub acceleration_rad_s2: f64,
    /// Acceleration limit of every joint of an arm that carries an object (rad/s^2): a jar
    /// hanging by its lid from fingertips swings with the hand.
    pub carry_acceleration_rad_s2: f64,
    /// Default fraction of the velocity limits.
    pub speed_scale: f64,
    /// How far ahead each set-point's posture is checked against the other arm (s).
    pub horizon_s: f64,
    /// With the simulated world: joint states older than this stop a motion (ms).
    pub deadman_ms: u64,
    /// With the simulated world: how long to wait for its first joint states (s).
    pub sim_wait_s: f64,
    /// A goal is reached when the measured joints are this near it (rad) ...
    pub settle_rad: f64,
    /// ... within this long after the last set-point (s).
    pub settle_s: f64,
    /// `arm.reach_grasp`: the grasp prototypes (relative to the repository root).
    pub grasps: std::path::PathBuf,
    /// `arm.reach_grasp`: the straight approach along the palm's normal (m) ...
    pub approach_m: f64,
    /// ... with an IK point at least every this far (m).
    pub line_step_m: f64,
    /// Objects that are the same turned about their z axis (a grasp may turn with them).
    pub symmetric_objects: Vec<String>,
    /// `world_from_camera` of the camera whose sightings `vision/objects/*` are (OpenCV
    /// camera frame); default: the simulated world's camera.
    pub camera_pose: PoseSpec,
    /// The cell's mounting file (relative to the repository root, as
    /// `config/camera_mounting.yaml`, which `ambidex vision calibrate-mounting -o` writes):
    /// its `world_from_camera` replaces `camera_pose`.
    pub camera_mounting: Option<std::path::PathBuf>,
}

impl Default for ArmSettings {
    fn default() -> Self {
        ArmSettings {
            backend: ArmBackendChoice::Kinematic,
            control_hz: 100.0,
            acceleration_rad_s2: 2.0,
            carry_acceleration_rad_s2: CARRY_ACCELERATION_RAD_S2,
            speed_scale: 0.5,
            horizon_s: 0.2,
            deadman_ms: 300,
            sim_wait_s: 30.0,
            settle_rad: 0.02,
            settle_s: 3.0,
            grasps: std::path::PathBuf::from(crate::hand::grasp::GRASPS_FILE),
            approach_m: 0.06,
            line_step_m: 0.01,
            symmetric_objects: vec!["lid".into()],
            camera_pose: CameraSpec::default().pose,
            camera_mounting: None,
        }
    }
}

/// `ambidex node arm` flags (override the cell file's settings).
#[derive(clap::Args, Debug, Clone)]
pub struct ArmArgs {
    /// Drive the arms of `ambidex node sim` (same cell) instead of the kinematic arms.
    #[arg(long)]
    pub sim_world: bool,
    /// Set-points per second (default 100).
    #[arg(long)]
    pub control_hz: Option<f64>,
    /// Default fraction of the velocity limits (default 0.5).
    #[arg(long)]
    pub speed_scale: Option<f64>,
    /// With the simulated world: stop a motion after this long without a joint state of the
    /// arm (ms; default 300).
    #[arg(long)]
    pub deadman_ms: Option<u64>,
}

/// A driver of the cell's two arms: what a real arm's driver implements.
pub trait ArmDriver: Send {
    /// The measured joints of an arm (rad, chain order), and how old they are; `None` before
    /// the first reading.
    fn measured(&self, side: Side) -> Option<(Vec<f64>, Duration)>;
    /// Sends a set-point.
    fn command(&mut self, side: Side, q_rad: &[f64]);
    /// Why the arm's backend last refused a set-point, if it did after `since_s` (the server's
    /// clock; the simulated world's guard holds an arm where it is and says so).
    fn refused_since(&self, _side: Side, _since_s: f64) -> Option<String> {
        None
    }
    /// The clock the backend keeps, if not the wall's.
    fn clock(&self) -> Option<Clock> {
        None
    }
}

/// The server's time: the simulated world's (the world leads, the server follows: see
/// `crate::bus::clock`), or the wall clock's for the kinematic arms.
#[derive(Clone)]
pub enum Clock {
    Wall(Instant),
    /// The world's clock, and how long it may stand still before the server takes the world
    /// for stopped (the deadman's time): the time then runs on at wall pace, so that the
    /// deadman's stop decelerates the arm to its hold.
    World(Arc<ClockFollower>, Duration),
}

impl Clock {
    fn now_s(&self) -> f64 {
        match self {
            Clock::Wall(start) => start.elapsed().as_secs_f64(),
            Clock::World(c, silent) => c.now_or_wall_after(*silent),
        }
    }
}

/// Commanded = measured.
struct KinematicArms {
    q: [Vec<f64>; 2],
}

impl ArmDriver for KinematicArms {
    fn measured(&self, side: Side) -> Option<(Vec<f64>, Duration)> {
        Some((self.q[side.index()].clone(), Duration::ZERO))
    }
    fn command(&mut self, side: Side, q_rad: &[f64]) {
        self.q[side.index()] = q_rad.to_vec();
    }
}

/// The latest joint state of each arm and when it arrived (wall: the deadman's measure).
type Seen = Arc<Mutex<[Option<(Vec<f64>, Instant)>; 2]>>;

/// The latest refusal of each arm's set-points by the world, and when it arrived (the world's
/// time, s).
type Refused = Arc<Mutex<[Option<(String, f64)>; 2]>>;

/// The simulated world's arms over the bus.
struct SimArms {
    clock: Clock,
    seen: Seen,
    refused: Refused,
    publishers: [Arc<Publisher<JointState>>; 2],
    names: [Vec<String>; 2],
    seq: u64,
}

impl ArmDriver for SimArms {
    fn measured(&self, side: Side) -> Option<(Vec<f64>, Duration)> {
        let seen = self.seen.lock().unwrap_or_else(|p| p.into_inner());
        seen[side.index()].as_ref().map(|(q, at)| (q.clone(), at.elapsed()))
    }
    fn command(&mut self, side: Side, q_rad: &[f64]) {
        self.seq += 1;
        let msg = JointState {
            stamp_ns: 0,
            seq: self.seq,
            names: self.names[side.index()].clone(),
            position_rad: q_rad.to_vec(),
            velocity_rad_s: Vec::new(),
            effort_nm: Vec::new(),
        };
        let publisher = self.publishers[side.index()].clone();
        tokio::spawn(async move {
            if let Err(e) = publisher.put(&msg).await {
                tracing::debug!(error = %e, "set-point not published");
            }
        });
    }
    fn clock(&self) -> Option<Clock> {
        Some(self.clock.clone())
    }
    fn refused_since(&self, side: Side, since: f64) -> Option<String> {
        let refused = self.refused.lock().unwrap_or_else(|p| p.into_inner());
        refused[side.index()].as_ref().filter(|(_, at)| *at >= since).map(|(why, _)| why.clone())
    }
}

fn side_of(s: ArmSide) -> Side {
    match s {
        ArmSide::Right => Side::Right,
        ArmSide::Left => Side::Left,
    }
}

fn wire_side(s: Side) -> ArmSide {
    match s {
        Side::Right => ArmSide::Right,
        Side::Left => ArmSide::Left,
    }
}

/// The loaded cell and settings.
pub struct LoadedArms {
    planner: Planner,
    grasps: GraspSet,
    settings: ArmSettings,
}

impl NodeKind for ArmNode {
    const KIND: &'static str = "arm";
    const ABOUT: &'static str = "The robot server for both arms: arm.move_joints, arm.move_pose, arm.reach_grasp, arm.handover, arm.upright, arm.retract, arm.stop, arm.recover (checked paths, security box, deadman; --sim-world or kinematic).";
    type Settings = ArmSettings;
    type Args = ArmArgs;
    type Loaded = LoadedArms;

    fn apply_args(a: ArmArgs, s: &mut ArmSettings) {
        if a.sim_world {
            s.backend = ArmBackendChoice::SimWorld;
        }
        if let Some(v) = a.deadman_ms {
            s.deadman_ms = v;
        }
        if let Some(v) = a.control_hz {
            s.control_hz = v;
        }
        if let Some(v) = a.speed_scale {
            s.speed_scale = v;
        }
    }

    fn load(s: &ArmSettings, env: &NodeEnv) -> anyhow::Result<LoadedArms> {
        let check = |ok: bool, what: &str| if ok { Ok(()) } else { Err(anyhow::anyhow!("{what}")) };
        check(s.control_hz >= 1.0 && s.control_hz <= 2000.0, "control_hz must be within 1..=2000")?;
        check(
            s.acceleration_rad_s2 > 0.0 && s.acceleration_rad_s2 <= 50.0,
            "acceleration_rad_s2 must be within (0, 50]",
        )?;
        check(
            s.carry_acceleration_rad_s2 > 0.0 && s.carry_acceleration_rad_s2 <= 50.0,
            "carry_acceleration_rad_s2 must be within (0, 50]",
        )?;
        check(s.speed_scale > 0.0 && s.speed_scale <= 1.0, "speed_scale must be within (0, 1]")?;
        check(s.horizon_s >= 0.0 && s.horizon_s <= 5.0, "horizon_s must be within 0..=5")?;
        check(s.deadman_ms >= 10, "deadman_ms must be at least 10")?;
        check(s.sim_wait_s >= 0.0 && s.sim_wait_s <= 3600.0, "sim_wait_s must be within 0..=3600")?;
        check(s.approach_m >= 0.0 && s.approach_m <= 0.3, "approach_m must be within 0..=0.3")?;
        check(s.line_step_m >= 0.001 && s.line_step_m <= 0.1, "line_step_m must be within 0.001..=0.1")?;
        let cell = Arc::new(Cell::load(&env.root)?);
        let grasps = GraspSet::load(&env.resolve(&s.grasps))?;
        let mut settings = s.clone();
        if let Some(f) = &s.camera_mounting {
            settings.camera_pose = MountingFile::load(&env.resolve(f))?.world_from_camera;
        }
        let mut planner = Planner::new(cell, s.acceleration_rad_s2);
        planner.set_carry_acceleration(s.carry_acceleration_rad_s2);
        Ok(LoadedArms { planner, grasps, settings })
    }

    async fn start(node: Arc<Node>, loaded: LoadedArms, stop: StopSignal) -> anyhow::Result<Running> {
        let LoadedArms { planner, grasps, settings } = loaded;
        let driver: Box<dyn ArmDriver> = match settings.backend {
            ArmBackendChoice::Kinematic => Box::new(KinematicArms {
                q: [
                    planner.cell().arm(Side::Right).rest_q.clone(),
                    planner.cell().arm(Side::Left).rest_q.clone(),
                ],
            }),
            ArmBackendChoice::SimWorld => Box::new(connect_sim(&node, &planner, &settings).await?),
        };
        let clock = driver.clock().unwrap_or_else(|| Clock::Wall(Instant::now()));
        let arms = {
            let start_q = |side| driver.measured(side).map(|(q, _)| q).unwrap_or_default();
            [
                ArmController::new(Side::Right, start_q(Side::Right)),
                ArmController::new(Side::Left, start_q(Side::Left)),
            ]
        };
        let server = Arc::new(Server {
            cell: planner.shared_cell(),
            check_step_rad: [planner.check_step_rad(Side::Right), planner.check_step_rad(Side::Left)],
            planner: Mutex::new(planner),
            state: Mutex::new(State {
                arms,
                driver,
                planning: [None, None],
                waiting: HashMap::new(),
                inputs: SceneInputs::new(settings.camera_pose.isometry()),
                scene: SceneState::default(),
            }),
            clock,
            grasps,
            settings,
        });
        follow_scene(&node, server.clone()).await?;
        serve(&node, server.clone()).await?;
        let control = tokio::spawn(control_loop(server.clone()));
        tracing::info!(node = %node.name(), backend = ?server.settings.backend, "serving both arms");
        Ok(Running::task(async move {
            stop.wait().await;
            control.abort();
            Ok(crate::node_kind::NodeExit::Stopped)
        }))
    }
}

async fn connect_sim(node: &Arc<Node>, planner: &Planner, s: &ArmSettings) -> anyhow::Result<SimArms> {
    let clock =
        Clock::World(ClockFollower::join(node, node.name()).await?, Duration::from_millis(s.deadman_ms));
    let seen: Seen = Arc::new(Mutex::new([None, None]));
    let mut publishers = Vec::new();
    let mut names = Vec::new();
    for side in [Side::Right, Side::Left] {
        let group = side.arm_group();
        let joints = node.subscribe(&topics::sim_joints(group)).await?;
        publishers.push(Arc::new(node.publisher_on(&topics::sim_cmd(group), Delivery::Latest).await?));
        names.push(planner.cell().arm(side).chain.joint_names().to_vec());
        let n = planner.cell().arm(side).joint_indices.len();
        let wait = Duration::from_secs_f64(s.sim_wait_s);
        let first = tokio::time::timeout(wait, joints.recv()).await.ok().flatten().ok_or_else(|| {
            anyhow::anyhow!(
                "no joint state of `{group}` on ambidex/{}/sim/joints/{group} within {wait:?}: is `ambidex node sim` running in cell `{}`?",
                node.cell(),
                node.cell()
            )
        })?;
        if first.msg.position_rad.len() != n {
            anyhow::bail!(
                "`sim/joints/{group}` has {} joints; the cell's {side} arm has {n}",
                first.msg.position_rad.len()
            );
        }
        seen.lock().unwrap_or_else(|p| p.into_inner())[side.index()] =
            Some((first.msg.position_rad, Instant::now()));
        let sink = seen.clone();
        tokio::spawn(async move {
            while let Some(r) = joints.recv().await {
                if r.msg.position_rad.len() == n {
                    sink.lock().unwrap_or_else(|p| p.into_inner())[side.index()] =
                        Some((r.msg.position_rad, Instant::now()));
                }
            }
        });
    }
    // The world's guard names the group it held: `group `right_arm`` or `of `right_arm``.
    let refused: Refused = Arc::new(Mutex::new([None, None]));
    let rejections = node.subscribe(&topics::sim_rejections()).await?;
    let sink = refused.clone();
    let c = clock.clone();
    tokio::spawn(async move {
        while let Some(r) = rejections.recv().await {
            let (why, sides) = refusal_of(&r.msg.data_json);
            for side in sides {
                sink.lock().unwrap_or_else(|p| p.into_inner())[side.index()] = Some((why.clone(), c.now_s()));
            }
        }
    });
    let publishers: [Arc<Publisher<JointState>>; 2] =
        publishers.try_into().map_err(|_| anyhow::anyhow!("two arms"))?;
    let names: [Vec<String>; 2] = names.try_into().map_err(|_| anyhow::anyhow!("two arms"))?;
    Ok(SimArms { clock, seen, refused, publishers, names, seq: 0 })
}

/// The world's refusal (`command.rejected`'s data, `{"error": ...}`) and the arms it held: those
/// whose joint group it names in backquotes.
fn refusal_of(data_json: &str) -> (String, Vec<Side>) {
    let why = serde_json::from_str::<serde_json::Value>(data_json)
        .ok()
        .and_then(|d| d["error"].as_str().map(str::to_string))
        .unwrap_or_else(|| data_json.to_string());
    let sides = Side::BOTH.into_iter().filter(|s| why.contains(&format!("`{}`", s.arm_group()))).collect();
    (why, sides)
}

/// Follows the hands' joint states and the vision node's sightings into the scene inputs.
async fn follow_scene(node: &Arc<Node>, server: Arc<Server>) -> Result<(), crate::bus::BusError> {
    for side in Side::BOTH {
        let sub = node.subscribe(&topics::hand_joints(side.name())).await?;
        let s = server.clone();
        tokio::spawn(async move {
            while let Some(r) = sub.recv().await {
                s.lock().inputs.hand_seen(side, &r.msg.names, &r.msg.position_rad);
            }
        });
    }
    for object in SEEN_OBJECTS {
        let sub = node.subscribe(&topics::vision_object(object)).await?;
        let s = server.clone();
        tokio::spawn(async move {
            while let Some(r) = sub.recv().await {
                let m = &r.msg;
                let [qx, qy, qz, qw] = m.quaternion_xyzw;
                let q = Quaternion::new(qw, qx, qy, qz);
                if !m.position_m.iter().chain(&m.quaternion_xyzw).all(|v| v.is_finite()) || q.norm() < 0.5 {
                    tracing::warn!(object, "a sighting with a non-finite pose or no rotation is ignored");
                    continue;
                }
                let [x, y, z] = m.position_m;
                let pose =
                    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_quaternion(q));
                s.lock().inputs.object_seen(object, m.visible, pose);
            }
        });
    }
    Ok(())
}

struct State {
    arms: [ArmController; 2],
    /// The goal each arm is being planned for (an arm takes one goal at a time), and whether
    /// a stop came for it meanwhile.
    planning: [Option<(u64, bool)>; 2],
    driver: Box<dyn ArmDriver>,
    /// Goal id -> who waits for its end.
    waiting: HashMap<u64, oneshot::Sender<MotionEnd>>,
    /// The hands' postures and the objects seen, as they arrive.
    inputs: SceneInputs,
    /// The scene the plans and the control loop check against (from `inputs`).
    scene: SceneState,
}

impl State {
    /// Rebuilds the scene when its inputs changed since.
    fn refresh_scene(&mut self, cell: &Cell) {
        if self.scene.revision != self.inputs.revision() {
            self.scene = self.inputs.scene(cell);
        }
    }
}

/// The node's shared parts: the scene (read by the control loop), the planner (used by one goal
/// at a time, on the blocking pool), and the controllers with the driver (locked briefly, never
/// across a plan).
struct Server {
    cell: Arc<Cell>,
    /// The planner's sample spacing of each arm (rad, summed over the joints).
    check_step_rad: [f64; 2],
    planner: Mutex<Planner>,
    state: Mutex<State>,
    clock: Clock,
    grasps: GraspSet,
    settings: ArmSettings,
}

impl Server {
    fn now_s(&self) -> f64 {
        self.clock.now_s()
    }
    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }
}

async fn control_loop(server: Arc<Server>) {
    let period = Duration::from_secs_f64(1.0 / server.settings.control_hz);
    let mut tick = tokio::time::interval(period);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let deadman = Duration::from_millis(server.settings.deadman_ms);
    let mut next_s = Some(server.now_s());
    let mut moving_since: [Option<(u64, Instant)>; 2] = [None, None];
    loop {
        match &server.clock {
            Clock::Wall(_) => {
                tick.tick().await;
            }
            Clock::World(c, _) => {
                // A period of the world's time; after a gap (the world paused), from now on. A
                // world that stops stops its clock: the loop then ticks at the deadman's wall
                // period, which stops the arm.
                let next = ClockFollower::next_period(next_s, server.now_s(), period.as_secs_f64());
                next_s = Some(next);
                match tokio::time::timeout(deadman, c.sleep_until(next)).await {
                    Ok(Ok(())) | Err(_) => {}
                    Ok(Err(e)) => {
                        tracing::error!("the control loop lost the world's clock: {e}");
                        return;
                    }
                }
            }
        }
        let now = server.now_s();
        let mut st = server.lock();
        let st = &mut *st;
        st.refresh_scene(&server.cell);
        for side in [Side::Right, Side::Left] {
            let i = side.index();
            if !st.arms[i].is_moving() {
                continue;
            }
            // Wall time since this motion's first tick: a stopped world stops its clock too.
            let goal = st.arms[i].motion().map(|m| m.goal_id);
            if moving_since[i].as_ref().map(|(g, _)| *g) != goal {
                moving_since[i] = goal.map(|g| (g, Instant::now()));
            }
            let since_start = moving_since[i].as_ref().map_or(Duration::ZERO, |(_, t)| t.elapsed());
            if let Some((_, age)) = st.driver.measured(side) {
                if age > deadman && since_start > deadman {
                    let why = format!("no joint state of the {side} arm for {} ms", age.as_millis());
                    st.arms[i].stop(None, StopReason::Deadman(why), now);
                }
            }
            let other = &st.arms[1 - i];
            let (other_now, other_ahead) =
                (other.commanded.clone(), other.predicted(now, server.settings.horizon_s));
            let goal_id = st.arms[i].motion().map(|m| m.goal_id);
            let end = st.arms[i].tick(
                now,
                &server.cell,
                &st.scene,
                &other_now,
                &other_ahead,
                server.settings.horizon_s,
                server.check_step_rad[i],
            );
            let q = st.arms[i].commanded.clone();
            st.driver.command(side, &q);
            if let (Some(end), Some(id)) = (end, goal_id) {
                if let Some(tx) = st.waiting.remove(&id) {
                    let _ = tx.send(end);
                }
            }
        }
    }
}

async fn serve(node: &Arc<Node>, server: Arc<Server>) -> Result<(), crate::bus::BusError> {
    let s = server.clone();
    node.serve::<wire::MoveJoints, _, _>(move |goal: wire::MoveJointsGoal, ctx| {
        let s = s.clone();
        async move {
            let side = side_of(goal.side);
            let speed = goal.speed_scale.unwrap_or(s.settings.speed_scale);
            run_motion(s, &ctx, side, move |p, start, other| {
                p.plan_joints(side, start, &goal.q_rad, other, speed)
            })
            .await
        }
    })
    .await?;
    let s = server.clone();
    node.serve::<wire::MovePose, _, _>(move |goal: wire::MovePoseGoal, ctx| {
        let s = s.clone();
        async move {
            let side = side_of(goal.side);
            let speed = goal.speed_scale.unwrap_or(s.settings.speed_scale);
            let pose = pose_of(&goal)?;
            let target = match goal.kind {
                PoseKind::Full => PoseTarget::Full,
                PoseKind::Position => PoseTarget::Position,
                PoseKind::FreeAxis => PoseTarget::FreeAxis(match goal.free_axis {
                    ToolAxis::X => Vector3::x_axis(),
                    ToolAxis::Y => Vector3::y_axis(),
                    ToolAxis::Z => Vector3::z_axis(),
                }),
            };
            let strategy = strategy_of(goal.strategy);
            run_motion(s, &ctx, side, move |p, start, other| {
                let q = p.solve_pose(side, &pose, target, strategy, start, other)?;
                p.plan_joints(side, start, &q, other, speed)
            })
            .await
        }
    })
    .await?;
    let s = server.clone();
    node.serve::<wire::ReachGrasp, _, _>(move |goal: wire::ReachGraspGoal, ctx| {
        let s = s.clone();
        async move {
            let side = side_of(goal.side);
            let speed = goal.speed_scale.unwrap_or(s.settings.speed_scale);
            if goal.pose.is_none() {
                await_sighting(&s, &goal.object).await;
            }
            let target = grasp_target(&s, &goal)?;
            {
                let mut st = s.lock();
                if let Some(pose) = &goal.pose {
                    st.inputs.object_at(&goal.object, world_pose(pose)?);
                }
                st.inputs.set_grasped(side, Some(&goal.object));
            }
            run_motion(s, &ctx, side, move |p, start, other| {
                p.plan_grasp(side, &target, start, other, speed).map(|g| {
                    tracing::info!(side = %side, angle_deg = g.angle_rad.to_degrees(), "arm.reach_grasp: the grasp's turn about the object's axis");
                    g.traj
                })
            })
            .await
        }
    })
    .await?;
    let s = server.clone();
    node.serve::<wire::Handover, _, _>(move |goal: wire::HandoverGoal, ctx| {
        let s = s.clone();
        async move { handover(s, goal, &ctx).await }
    })
    .await?;
    let s = server.clone();
    node.serve::<wire::Retract, _, _>(move |goal: wire::RetractGoal, ctx| {
        let s = s.clone();
        async move {
            let side = side_of(goal.side);
            let speed = goal.speed_scale.unwrap_or(s.settings.speed_scale);
            s.lock().inputs.set_carried(side, None);
            let back_off = goal.back_off_m;
            let done = run_motion(s.clone(), &ctx, side, move |p, start, other| match back_off {
                Some(d) => p.plan_back_off(side, start, d, other, speed),
                None => {
                    let rest = p.cell().arm(side).rest_q.clone();
                    p.plan_retract(side, start, &rest, other, speed)
                }
            })
            .await;
            // Back at rest, the hand is done with what it reached for.
            if done.is_ok() && back_off.is_none() {
                s.lock().inputs.set_grasped(side, None);
            }
            done
        }
    })
    .await?;
    let s = server.clone();
    node.serve::<wire::Upright, _, _>(move |goal: wire::UprightGoal, ctx| {
        let s = s.clone();
        async move {
            let side = side_of(goal.side);
            let speed = goal.speed_scale.unwrap_or(s.settings.speed_scale);
            let point = grasp_point(goal.point_m, [0.0, 0.0, 0.045])?;
            let lean = goal.lean_rad.unwrap_or(0.0);
            if !(lean.is_finite() && lean.abs() <= std::f64::consts::FRAC_PI_4) {
                return Err(SkillFailure::bad_goal(format!(
                    "lean_rad must be within [-pi/4, pi/4] (the object on its way over, not up), got {lean}"
                )));
            }
            // Where the object stands now, as vision sees it once settled in the hand.
            let at = match fresh_sighting(&s, &goal.object).await {
                Some(at) => at,
                None => seen_in(&s.lock().inputs, &goal.object, &format!(": what is in the {side} hand?"))?,
            };
            s.lock().inputs.set_carried(side, Some(&goal.object));
            run_motion(s.clone(), &ctx, side, move |p, start, other| {
                p.plan_upright(side, start, other, &at, point.into(), lean, speed)
            })
            .await
        }
    })
    .await?;
    let s = server.clone();
    node.serve::<wire::Recover, _, _>(move |goal: wire::RecoverGoal, _ctx| {
        let s = s.clone();
        async move {
            let side = side_of(goal.side);
            let mut st = s.lock();
            let st = &mut *st;
            let other = st.arms[1 - side.index()].commanded.clone();
            let scene = st.inputs.scene(&s.cell);
            let cell = s.cell.clone();
            let was = st.arms[side.index()]
                .recover(|q| cell.check_in(&scene, side, q, &other).map(|_| ()).map_err(|e| e.to_string()))
                .map_err(SkillFailure::rejected)?;
            Ok(wire::RecoverResult { side: goal.side, was: was.to_string() })
        }
    })
    .await?;
    let s = server;
    node.serve::<wire::Stop, _, _>(move |goal: wire::StopGoal, _ctx| {
        let s = s.clone();
        async move {
            let sides: Vec<Side> = match goal.side {
                Some(side) => vec![side_of(side)],
                None => vec![Side::Right, Side::Left],
            };
            let mut stopped = Vec::new();
            {
                let now = s.now_s();
                let mut st = s.lock();
                for &side in &sides {
                    let planned = match &mut st.planning[side.index()] {
                        Some((_, stop)) => {
                            *stop = true;
                            true
                        }
                        None => false,
                    };
                    if st.arms[side.index()].stop(None, StopReason::Cancelled, now) || planned {
                        stopped.push(wire_side(side));
                    }
                }
            }
            // Done once they are at rest.
            while sides.iter().any(|&side| {
                let st = s.lock();
                st.arms[side.index()].is_moving() || st.planning[side.index()].is_some()
            }) {
                tokio::time::sleep(Duration::from_millis(10)).await;
            }
            Ok(wire::StopResult { stopped })
        }
    })
    .await?;
    Ok(())
}

/// `arm.handover`: where (fixed, or searched), the holder there, then the receiver along its
/// approach to its grasp on the object.
async fn handover(
    s: Arc<Server>,
    goal: wire::HandoverGoal,
    ctx: &GoalContext<wire::Handover>,
) -> Result<wire::HandoverResult, SkillFailure> {
    use super::handover::{plan_handover, HandoverPlan, HandoverRequest};
    use crate::kinematics::handover::HandoverMode;
    let holder = side_of(goal.holder);
    let receiver = holder.other();
    let speed = goal.speed_scale.unwrap_or(s.settings.speed_scale);
    let prototype = prototype(&s, &goal.grasp)?;
    let point = grasp_point(goal.grasp_point_m, [0.0, 0.0, 0.045])?;
    let (object_from_receiver_tool, tool_palm_normal) =
        prototype_grasp(&prototype.palm_from_object, point, &s.cell.palm_from_grasp(receiver));
    await_sighting(&s, &goal.object).await;
    let (world_from_object, holder_q, receiver_q) = {
        let st = s.lock();
        let at = seen_in(&st.inputs, &goal.object, &format!(": where is it in the {holder} hand?"))?;
        (at, st.arms[holder.index()].commanded.clone(), st.arms[receiver.index()].commanded.clone())
    };
    let request = HandoverRequest {
        holder,
        mode: match goal.mode {
            wire::HandoverKind::Fixed => HandoverMode::Fixed,
            wire::HandoverKind::Flexible => HandoverMode::Flexible,
        },
        world_from_object,
        world_from_holder_tool: s.cell.arm(holder).chain.fk(&holder_q),
        holder_q: holder_q.clone(),
        receiver_q,
        object_from_receiver_tool,
        tool_palm_normal,
        // An oval jar is the same half a turn about its axis.
        receiver_turns_rad: vec![0.0, std::f64::consts::PI],
        approach_m: s.settings.approach_m,
        line_step_m: s.settings.line_step_m,
        speed_scale: speed,
    };
    // The search sees the hands at their postures and every object but the one handed over,
    // which is between the hands wherever the candidate puts it.
    let scene = {
        let st = s.lock();
        let mut inputs = st.inputs.clone();
        inputs.set_carried(holder, Some(&goal.object));
        inputs.set_carried(receiver, Some(&goal.object));
        inputs.scene(&s.cell)
    };
    let planning = s.clone();
    let req = request.clone();
    let HandoverPlan { solved, world_from_object: predicted } = tokio::task::spawn_blocking(move || {
        let mut p = planning.planner.lock().unwrap_or_else(|p| p.into_inner());
        p.scene = scene;
        plan_handover(&mut p, &req)
    })
    .await
    .map_err(|e| SkillFailure::aborted(format!("the planner failed: {e}")))?
    .map_err(|e| SkillFailure::rejected(format!("unreachable: {e}")))?;
    let start_q = holder_q;
    tracing::info!(
        tried = solved.tried,
        object_m = ?solved.world_from_object.translation.vector.as_slice(),
        holder_travel_rad = solved.holder_q.iter().zip(&start_q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max),
        receiver_turn_rad = solved.receiver_turn_rad,
        "hand-over pose"
    );
    // 1. The holder brings the object, which it carries.
    s.lock().inputs.set_carried(holder, Some(&goal.object));
    let target = solved.holder_q.clone();
    let held = run_motion(s.clone(), ctx, holder, move |p, start, other| {
        p.plan_joints_routed(holder, start, &target, other, speed)
    })
    .await?;
    // 2. The receiver's grasp on the object where it now is: as vision sees it once the holder
    // has stopped (fresh sightings), else where the holder's hand put it as it hung.
    let at = fresh_sighting(&s, &goal.object).await.unwrap_or(predicted);
    {
        let mut st = s.lock();
        st.inputs.move_assembly(&goal.object, at);
        st.inputs.set_grasped(receiver, Some(&goal.object));
    }
    let aim = super::handover::receiver_aim(&at, prototype.upright);
    let targets = request.receiver_targets(aim, solved.receiver_turn_rad, Some(&solved.receiver_q));
    let received = run_motion(s.clone(), ctx, receiver, move |p, start, other| {
        let mut first = None;
        for target in &targets {
            match p.plan_grasp(receiver, target, start, other, speed) {
                Ok(g) => return Ok(g.traj),
                Err(e) => {
                    first.get_or_insert(e);
                }
            }
        }
        Err(first.expect("at least one turn"))
    })
    .await?;
    let q = at.rotation.coords;
    Ok(wire::HandoverResult {
        mode: goal.mode,
        object: wire::WorldPose {
            position_m: at.translation.vector.into(),
            quaternion_xyzw: Some([q[0], q[1], q[2], q[3]]),
        },
        tried: solved.tried as u32,
        holder: held,
        receiver: received,
    })
}

/// A grasp prototype of the server's grasp file, or a bad goal that lists them.
fn prototype<'a>(s: &'a Server, name: &str) -> Result<&'a crate::hand::grasp::GraspPrototype, SkillFailure> {
    s.grasps.prototypes.iter().find(|p| p.name == name).ok_or_else(|| {
        let names: Vec<&str> = s.grasps.prototypes.iter().map(|p| p.name.as_str()).collect();
        SkillFailure::bad_goal(format!(
            "unknown grasp prototype `{name}` (the prototypes of {}: {})",
            s.settings.grasps.display(),
            names.join(", ")
        ))
    })
}

fn pose_of(goal: &wire::MovePoseGoal) -> Result<Isometry3<f64>, SkillFailure> {
    world_pose(&wire::WorldPose { position_m: goal.position_m, quaternion_xyzw: goal.quaternion_xyzw })
}

/// How long a goal waits for a first sighting of an object vision has not reported yet (a
/// chart may start a reach on the first `vision.jar.visible` event, before the pose of the lid
/// on it has arrived here).
const FIRST_SIGHTING_WAIT: std::time::Duration = std::time::Duration::from_millis(1500);

/// How many new sightings of an object make it seen afresh after a motion (vision runs at
/// about 10 Hz: a few tenths of a second, the object settled).
const FRESH_SIGHTINGS: u64 = 3;

/// The object's pose from [`FRESH_SIGHTINGS`] sightings after now, waiting up to
/// [`FIRST_SIGHTING_WAIT`]; `None` if vision did not see it that often.
async fn fresh_sighting(s: &Server, object: &str) -> Option<Isometry3<f64>> {
    let from = s.lock().inputs.sightings(object);
    let until = tokio::time::Instant::now() + FIRST_SIGHTING_WAIT;
    while tokio::time::Instant::now() < until {
        {
            let st = s.lock();
            if st.inputs.sightings(object) >= from + FRESH_SIGHTINGS {
                return st.inputs.world_pose(object);
            }
        }
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
    }
    None
}

/// Waits up to [`FIRST_SIGHTING_WAIT`] until `object` has a pose.
async fn await_sighting(s: &Server, object: &str) {
    let until = tokio::time::Instant::now() + FIRST_SIGHTING_WAIT;
    while s.lock().inputs.world_pose(object).is_none() && tokio::time::Instant::now() < until {
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
    }
}

/// Where vision last saw `object` (world), else the refusal: it has not been seen, and `why`.
fn seen_in(inputs: &SceneInputs, object: &str, why: &str) -> Result<Isometry3<f64>, SkillFailure> {
    inputs.world_pose(object).ok_or_else(|| {
        SkillFailure::rejected(format!(
            "unreachable: `{object}` has not been seen on vision/objects/{object}{why}"
        ))
    })
}

/// What `arm.reach_grasp` reaches: the object where the goal puts it or vision last saw it, the
/// prototype's hand-object transform, the approach.
fn grasp_target(s: &Server, goal: &wire::ReachGraspGoal) -> Result<GraspTarget, SkillFailure> {
    let prototype = prototype(s, &goal.grasp)?;
    let world_from_object = match &goal.pose {
        Some(p) => world_pose(p)?,
        None => seen_in(
            &s.lock().inputs,
            &goal.object,
            &format!(" (waited {FIRST_SIGHTING_WAIT:?}) and the goal gives no pose"),
        )?,
    };
    let approach_m = goal.approach_m.unwrap_or(s.settings.approach_m);
    if !(0.0..=0.3).contains(&approach_m) {
        return Err(SkillFailure::bad_goal(format!("approach_m must be within 0..=0.3 m, got {approach_m}")));
    }
    let point = grasp_point(goal.grasp_point_m, [0.0; 3])?;
    let (object_from_tool, tool_palm_normal) =
        prototype_grasp(&prototype.palm_from_object, point, &s.cell.palm_from_grasp(side_of(goal.side)));
    Ok(GraspTarget {
        world_from_object,
        object_from_tool,
        tool_palm_normal,
        symmetric: s.settings.symmetric_objects.contains(&goal.object),
        strategy: strategy_of(goal.strategy),
        approach_m,
        line_step_m: s.settings.line_step_m,
        goal_seed: None,
    })
}

/// A goal's grasp point on its object (m, object frame), or `default`.
fn grasp_point(point: Option<[f64; 3]>, default: [f64; 3]) -> Result<[f64; 3], SkillFailure> {
    let point = point.unwrap_or(default);
    if !point.iter().all(|v| v.is_finite() && v.abs() <= 1.0) {
        return Err(SkillFailure::bad_goal("grasp_point_m must be finite and within 1 m of the object"));
    }
    Ok(point)
}

fn strategy_of(s: IkStrategy) -> Strategy {
    match s {
        IkStrategy::Classic => Strategy::Classic,
        IkStrategy::Eq1 => Strategy::Eq1,
        IkStrategy::Search => Strategy::Search,
    }
}

fn world_pose(pose: &wire::WorldPose) -> Result<Isometry3<f64>, SkillFailure> {
    let [x, y, z] = pose.position_m;
    let [qx, qy, qz, qw] = pose.quaternion_xyzw.unwrap_or([0.0, 0.0, 0.0, 1.0]);
    let q = Quaternion::new(qw, qx, qy, qz);
    let norm = q.norm();
    if ![x, y, z, qx, qy, qz, qw].iter().all(|v| v.is_finite()) || !(0.9..=1.1).contains(&norm) {
        return Err(SkillFailure::bad_goal(format!(
            "the pose needs a finite position and a unit quaternion (x, y, z, w), got norm {norm:.3}"
        )));
    }
    Ok(Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_quaternion(q)))
}

/// Marks an arm as being planned for a goal until dropped.
struct PlanningMark {
    server: Arc<Server>,
    i: usize,
    goal_id: u64,
}

impl Drop for PlanningMark {
    fn drop(&mut self) {
        let mut st = self.server.lock();
        if st.planning[self.i].is_some_and(|(g, _)| g == self.goal_id) {
            st.planning[self.i] = None;
        }
    }
}

/// Plans with `plan` (from the commanded posture, the other arm where it is commanded), runs
/// the motion, streams feedback, and ends it as the skill's result or failure.
async fn run_motion<S, P>(
    server: Arc<Server>,
    ctx: &GoalContext<S>,
    side: Side,
    plan: P,
) -> Result<wire::MotionResult, SkillFailure>
where
    S: Skill<Feedback = wire::MotionFeedback>,
    P: FnOnce(&mut Planner, &[f64], &[f64]) -> Result<super::trajectory::Trajectory, PlanError>
        + Send
        + 'static,
{
    let goal_id = ctx.goal_id();
    let (end_tx, mut end_rx) = oneshot::channel();
    let i = side.index();
    let (start, other, scene) = {
        let mut st = server.lock();
        if let Some(why) = st.arms[i].refusal() {
            return Err(SkillFailure::rejected(why));
        }
        if let Some(busy) = st.arms[i].motion().map(|m| m.goal_id).or(st.planning[i].map(|(g, _)| g)) {
            return Err(SkillFailure::rejected(format!(
                "the {side} arm is busy with goal {busy}; stop it first"
            )));
        }
        st.planning[i] = Some((goal_id, false));
        st.refresh_scene(&server.cell);
        (st.arms[i].commanded.clone(), st.arms[1 - i].commanded.clone(), st.scene.clone())
    };
    // However this handler ends (a failure, or dropped after a cancel), the arm is free again.
    let _planning = PlanningMark { server: server.clone(), i, goal_id };
    // Plans take milliseconds to tens of them (IK, the whole-path check): off the async threads.
    let planning = server.clone();
    let from = start.clone();
    let against = other.clone();
    let seen = scene.clone();
    let planned = tokio::task::spawn_blocking(move || {
        let mut p = planning.planner.lock().unwrap_or_else(|p| p.into_inner());
        p.scene = seen;
        plan(&mut p, &from, &against)
    })
    .await;
    let planned = planned.map_err(|e| SkillFailure::aborted(format!("the planner failed: {e}")))?;
    let traj = planned.map_err(|e| match e {
        PlanError::BadGoal(m) => SkillFailure::bad_goal(m),
        e => SkillFailure::rejected(e.to_string()),
    })?;
    let goal_q = traj.end().to_vec();
    let moved_at = server.now_s();
    let started = {
        let mut st = server.lock();
        if let Some((_, true)) = st.planning[i].take() {
            // `arm.stop` came while this goal was planned: it never moves.
            return Err(SkillFailure::cancelled());
        }
        let now = server.now_s();
        st.arms[i].start(goal_id, traj, now, Some((other, scene)));
        st.waiting.insert(goal_id, end_tx);
        now
    };
    let mut feedback = tokio::time::interval(Duration::from_millis(100));
    let mut cancel_sent = false;
    let vanished = ctx.caller_vanished();
    tokio::pin!(vanished);
    let end = loop {
        tokio::select! {
            end = &mut end_rx => break end.unwrap_or(MotionEnd::Stopped(StopReason::Cancelled)),
            _ = ctx.cancelled(), if !cancel_sent => {
                cancel_sent = true;
                server.lock().arms[side.index()].stop(Some(goal_id), StopReason::Cancelled, server.now_s());
            }
            _ = &mut vanished, if !cancel_sent => {
                cancel_sent = true;
                let why = format!("the commander `{}` of goal {goal_id} vanished", ctx.client());
                tracing::warn!(%side, "{why}: stopping the arm");
                server.lock().arms[side.index()].stop(Some(goal_id), StopReason::CommanderVanished(why), server.now_s());
            }
            _ = feedback.tick() => {
                let p = server.lock().arms[side.index()].progress();
                if let Some((progress, distance_rad)) = p {
                    ctx.feedback(&wire::MotionFeedback { progress, distance_rad, t_s: server.now_s() - started }).await;
                }
            }
        }
    };
    match end {
        MotionEnd::Stopped(StopReason::Cancelled) => return Err(SkillFailure::cancelled()),
        MotionEnd::Stopped(StopReason::CollisionPredicted(why)) => {
            return Err(SkillFailure::aborted(format!(
                "collision_predicted: {why}; the arm stopped on its path"
            )))
        }
        MotionEnd::Stopped(StopReason::Deadman(why) | StopReason::CommanderVanished(why)) => {
            return Err(SkillFailure::aborted(format!("deadman: {why}; the arm stopped on its path")))
        }
        MotionEnd::Reached => {}
    }
    // The last set-point is out: wait for the measured joints to settle at the goal.
    let deadline = server.now_s() + server.settings.settle_s;
    loop {
        let measured = server.lock().driver.measured(side).map(|(q, _)| q).unwrap_or_default();
        let err = measured.iter().zip(&goal_q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        if measured.len() == goal_q.len() && err <= server.settings.settle_rad {
            let tool_error_m = {
                let chain = &server.cell.arm(side).chain;
                (chain.fk(&measured).translation.vector - chain.fk(&goal_q).translation.vector).norm()
            };
            return Ok(wire::MotionResult {
                side: wire_side(side),
                q_rad: measured,
                joint_error_rad: err,
                tool_error_m,
                duration_s: server.now_s() - started,
            });
        }
        if server.now_s() > deadline {
            // Held by the world's guard on the way: that is why, not the settling.
            if let Some(why) = server.lock().driver.refused_since(side, moved_at) {
                return Err(SkillFailure::aborted(format!(
                    "protective_stop: the world held the {side} arm {err:.3} rad short of its goal: {why}"
                )));
            }
            return Err(SkillFailure::aborted(format!(
                "the {side} arm did not settle at its goal within {:.1} s (largest joint error {err:.3} rad)",
                server.settings.settle_s
            )));
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refusal_of_the_world_names_the_arm_it_held() {
        let (why, sides) = refusal_of(
            r#"{"error": "safety stop of `right_arm` at [0.2, 0.0]: link `right_link5` would come within the clearance of `table`"}"#,
        );
        assert!(why.starts_with("safety stop of `right_arm`"), "{why}");
        assert_eq!(sides, vec![Side::Right]);
        // A link of the other arm named in the reason is not that arm's group.
        let (_, sides) = refusal_of(
            r#"{"error": "command: group `left_arm`: target [1.6] refused: link `left_LFmiddle` would come within the clearance of `right_link4`"}"#,
        );
        assert_eq!(sides, vec![Side::Left]);
        // Not JSON: the text itself, and no arm.
        assert_eq!(refusal_of("garbled"), ("garbled".to_string(), vec![]));
    }
}
