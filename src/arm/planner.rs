//! Planning one arm's motion in the cell: a joint goal (given, or solved by IK from a tool
//! pose with the seed's redundancy strategies), a synchronised trajectory to it, and a check of
//! the whole path against the scene before anything moves.
//!
//! The scene is the kinematics' [`Cell`]: both arms' and hands' links as capsules, the table and
//! the frame bars, the security box, with `clearance_m` of margin. The path is checked at
//! samples close enough that no point of the arm moves more than `clearance_m` between two of
//! them: a point at distance `r` from a joint's axis moves `r |dq|`, so with `r_max` the arm's
//! reach from its first joint (plus the hand) a step of `clearance_m / r_max` summed over the
//! joints bounds every point's motion. A link clear by `clearance_m` at every sample therefore
//! cannot touch an obstacle between two of them, whatever its thickness.

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use super::trajectory::{JointLimitsRate, Trajectory, TrajectoryError};
use crate::kinematics::cell::{Cell, Infeasible, SceneState, Side};
use crate::kinematics::handover::{self, FlexibleSearch, Handover, HandoverGrasps, HandoverMode, NoHandover};
use crate::kinematics::ik::{IkSolver, IkStatus, IkTarget};
use crate::kinematics::symmetry::{eq1_frame, rotate_about_object_z, Strategy};

/// Why a motion is refused before it starts.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The goal makes no sense (wrong number of joints, not finite, a bad speed).
    #[error("{0}")]
    BadGoal(String),
    /// The goal is outside a joint's limits.
    #[error("unreachable: joint `{joint}` goal {value_rad:.3} rad is outside its limits [{lower_rad:.3}, {upper_rad:.3}]")]
    JointLimit { joint: String, value_rad: f64, lower_rad: f64, upper_rad: f64 },
    /// No joint configuration reaches the tool pose.
    #[error("unreachable: {0}")]
    Ik(String),
    /// The goal posture itself is not clear (box, obstacle, the other arm).
    #[error("unreachable: at the goal, {0}")]
    Goal(Infeasible),
    /// Somewhere along the path the arm would leave the box or come too near something.
    #[error("collision_predicted: at {percent:.0}% of the path ({t_s:.2} s after the start), {why}")]
    Path { percent: f64, t_s: f64, why: Infeasible },
    /// No grasp frame of several had a clear way: the last one's reason, and how many failed
    /// for what.
    #[error("{last} ({summary})")]
    Grasp { last: Box<PlanError>, summary: String },
}

/// Why one grasp frame failed, in words shared by frames that failed alike (without the
/// figures that differ between them).
fn grasp_failure(e: &PlanError) -> String {
    match e {
        PlanError::Ik(m) if m.starts_with("the straight approach") => {
            "the straight approach has no continuous joint path".into()
        }
        PlanError::Ik(_) => "no joint configuration reaches the grasp".into(),
        PlanError::Goal(why) => format!("at the goal, {why}"),
        PlanError::Path { why, .. } => format!("on the way, {why}"),
        e => e.to_string(),
    }
}

impl PlanError {
    /// The failure's kind, as a chart reads it at the start of the reason.
    pub fn code(&self) -> &'static str {
        match self {
            PlanError::BadGoal(_) => "bad_goal",
            PlanError::JointLimit { .. } | PlanError::Ik(_) | PlanError::Goal(_) => "unreachable",
            PlanError::Path { .. } => "collision_predicted",
            PlanError::Grasp { last, .. } => last.code(),
        }
    }
}

impl From<TrajectoryError> for PlanError {
    fn from(e: TrajectoryError) -> Self {
        PlanError::BadGoal(e.to_string())
    }
}

/// What a tool pose goal constrains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoseTarget {
    /// Position and orientation.
    Full,
    /// Position only.
    Position,
    /// Position and the direction of one tool axis; the rotation about it is free.
    FreeAxis(Unit<Vector3<f64>>),
}

/// What `arm.reach_grasp` is to reach: an object's pose and how the hand holds it.
#[derive(Debug, Clone)]
pub struct GraspTarget {
    pub world_from_object: Isometry3<f64>,
    /// The grasp frame of the hand in the object frame: the prototype's hand-object transform.
    pub object_from_tool: Isometry3<f64>,
    /// The palm's normal (out of its face) in the tool frame.
    pub tool_palm_normal: Unit<Vector3<f64>>,
    /// The object is the same turned about its z axis: the grasp may turn with it.
    pub symmetric: bool,
    pub strategy: Strategy,
    /// How far from the grasp, back along the palm's normal, the straight line starts (m).
    pub approach_m: f64,
    /// Largest tool step between two IK points of the line (m).
    pub line_step_m: f64,
    /// Where the grasp's IK starts (a posture known to reach it clear: the receiver's at a
    /// hand-over); else the arm's start.
    pub goal_seed: Option<Vec<f64>>,
}

/// How a hand holds an object by a grasp prototype: the hand's grasp frame in the object frame
/// (the prototype's object frame at `grasp_point_m` of the object's, `palm_from_object`
/// inverted, then the hand's `palm_from_grasp`), and the palm's normal in the grasp frame (the
/// palm's face looks along its -y, `skills/grasps.yaml`).
pub fn prototype_grasp(
    palm_from_object: &Isometry3<f64>,
    grasp_point_m: [f64; 3],
    palm_from_grasp: &Isometry3<f64>,
) -> (Isometry3<f64>, Unit<Vector3<f64>>) {
    let [x, y, z] = grasp_point_m;
    let object_from_tool = Translation3::new(x, y, z) * palm_from_object.inverse() * palm_from_grasp;
    (object_from_tool, palm_normal_in_grasp(palm_from_grasp))
}

/// The palm's normal (the way its face looks, its -y) in the hand's grasp frame.
pub fn palm_normal_in_grasp(palm_from_grasp: &Isometry3<f64>) -> Unit<Vector3<f64>> {
    Unit::new_normalize(palm_from_grasp.inverse_transform_vector(&-Vector3::y()))
}

/// A planned grasp.
#[derive(Debug, Clone)]
pub struct GraspPlan {
    /// From the start to the pre-grasp in joint space, then along the line to the grasp.
    pub traj: Trajectory,
    pub pre_grasp_q: Vec<f64>,
    /// The tool pose at the grasp (world).
    pub world_from_tool: Isometry3<f64>,
    /// The chosen turn of the object frame about its axis (rad).
    pub angle_rad: f64,
}

/// IK from `seed` alone, without random restarts: the nearby solution or none.
fn solve_local(solver: &mut IkSolver, target: &IkTarget, seed: &[f64]) -> Option<Vec<f64>> {
    let keep = solver.config.max_restarts;
    solver.config.max_restarts = 0;
    let r = solver.solve(target, seed);
    solver.config.max_restarts = keep;
    match r {
        Ok(r) if r.status == IkStatus::Converged => Some(r.q),
        _ => None,
    }
}

/// Random restarts of the planner's IK after its seeded attempt (each of `max_iterations`).
pub const IK_RESTARTS: usize = 40;

/// How far above the pre-grasp a grasp's path may pass on its way there (m).
pub const VIA_RISE_M: f64 = 0.15;

/// How far a retract first backs the hand straight away from what it let go of (m).
pub const DEPART_M: f64 = 0.06;

/// A tool pose raised `VIA_RISE_M` along world z.
fn raised(t: &Isometry3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(t.translation.vector + Vector3::z() * VIA_RISE_M), t.rotation)
}

/// Joints along tool poses `poses` from the posture `from`, each solved seeded at the one
/// before and none more than 0.25 rad from it (a continuous path, not a jump to another
/// branch of the IK): `from` and then one posture per pose; else the index of the pose where
/// the path breaks.
fn continuous_line(
    solver: &mut IkSolver,
    from: Vec<f64>,
    poses: &[Isometry3<f64>],
) -> Result<Vec<Vec<f64>>, usize> {
    let mut qs = vec![from];
    for (k, pose) in poses.iter().enumerate() {
        let prev = qs.last().expect("a posture");
        match solve_local(solver, &IkTarget::Pose(*pose), prev) {
            Some(q) if jump(&q, prev) <= 0.25 => qs.push(q),
            _ => return Err(k),
        }
    }
    Ok(qs)
}

/// The largest joint difference (rad).
fn jump(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

use super::rrt::RrtConfig;

/// The robot server's default acceleration of an arm that carries an object (rad/s^2, against
/// 2 for the rest): a jar hanging by its lid swings with the hand's acceleration.
pub const CARRY_ACCELERATION_RAD_S2: f64 = 0.5;

/// Plans the motions of both arms of one cell.
pub struct Planner {
    cell: std::sync::Arc<Cell>,
    limits: [JointLimitsRate; 2],
    /// The same with [`Planner::set_carry_acceleration`]'s acceleration: an arm carrying an
    /// object moves by these.
    carry_limits: [JointLimitsRate; 2],
    /// Largest summed joint step between two checked samples when a link is at the clearance
    /// (rad).
    step_rad: [f64; 2],
    /// Bound of any point's distance from the arm's first joint axis (m).
    reach_m: [f64; 2],
    solvers: [IkSolver; 2],
    /// The hands' postures and the objects seen, as the plans are to see them.
    pub scene: SceneState,
}

impl Planner {
    /// A planner for `cell` with the URDF's velocity limits and `acceleration_rad_s2` on every
    /// joint.
    pub fn new(cell: std::sync::Arc<Cell>, acceleration_rad_s2: f64) -> Self {
        let limits_of = |side: Side| {
            let arm = cell.arm(side);
            let velocity_rad_s = arm
                .joint_indices
                .iter()
                .map(|&j| cell.model.joints[j].max_velocity.unwrap_or(1.0))
                .collect::<Vec<_>>();
            let n = velocity_rad_s.len();
            JointLimitsRate { velocity_rad_s, acceleration_rad_s2: vec![acceleration_rad_s2; n] }
        };
        let step_of = |side: Side| {
            let arm = cell.arm(side);
            let q = &arm.rest_q;
            let first = arm.chain.joint_frame(q, 0).pos;
            let tip = arm.chain.fk_frame(q).pos;
            // The hand's fingers reach about 0.12 m beyond the grasp frame.
            (tip - first).norm() + 0.12 + 0.05
        };
        // A plan may take tens of milliseconds: no pose is given up for lack of time. The
        // restarts are counted, not timed, so that a plan is the same on a loaded machine, in
        // a debug build and in a release one (the second only a bound on a runaway).
        let solver_of = |side: Side| {
            let mut ik = cell.arm(side).ik_solver(0.1, std::time::Duration::from_secs(2));
            ik.config.max_restarts = IK_RESTARTS;
            ik
        };
        let limits = [limits_of(Side::Right), limits_of(Side::Left)];
        let reach_m = [step_of(Side::Right), step_of(Side::Left)];
        let step_rad = reach_m.map(|r| cell.geometry.clearance_m.max(1e-3) / r);
        let solvers = [solver_of(Side::Right), solver_of(Side::Left)];
        let carry_limits = limits.clone();
        Planner { cell, limits, carry_limits, step_rad, reach_m, solvers, scene: SceneState::default() }
    }

    /// The acceleration of every joint of an arm that carries an object (rad/s^2; the scene's
    /// objects `carried_by` it), as `new`'s for the rest: a jar hanging from fingertips on its
    /// lid swings with the hand's acceleration.
    pub fn set_carry_acceleration(&mut self, acceleration_rad_s2: f64) {
        for l in &mut self.carry_limits {
            l.acceleration_rad_s2.iter_mut().for_each(|a| *a = acceleration_rad_s2);
        }
    }

    pub fn cell(&self) -> &Cell {
        &self.cell
    }

    /// The scene, to share with a control loop.
    pub fn shared_cell(&self) -> std::sync::Arc<Cell> {
        self.cell.clone()
    }

    /// The limits arm `side` moves by now: the carrying ones while the scene has it carry an
    /// object.
    pub fn limits(&self, side: Side) -> &JointLimitsRate {
        if self.scene.objects.iter().any(|o| o.carried_by[side.index()]) {
            &self.carry_limits[side.index()]
        } else {
            &self.limits[side.index()]
        }
    }

    /// The summed joint step between two checked samples (rad).
    pub fn check_step_rad(&self, side: Side) -> f64 {
        self.step_rad[side.index()]
    }

    /// A checked trajectory of arm `side` from `start` to `goal` (joints, rad) with the other
    /// arm held at `other_q`.
    pub fn plan_joints(
        &self,
        side: Side,
        start: &[f64],
        goal: &[f64],
        other_q: &[f64],
        speed_scale: f64,
    ) -> Result<Trajectory, PlanError> {
        self.within_limits(side, goal)?;
        let t = Trajectory::new(vec![start.to_vec(), goal.to_vec()], self.limits(side), speed_scale)?;
        self.check_path(side, &t, other_q)?;
        Ok(t)
    }

    /// A checked trajectory to a joint goal by whatever route is clear: straight in joint
    /// space; else up first (the tool raised `VIA_RISE_M`), then to the goal; else up, over
    /// to above the goal, and down.
    pub fn plan_joints_routed(
        &mut self,
        side: Side,
        start: &[f64],
        goal: &[f64],
        other_q: &[f64],
        speed_scale: f64,
    ) -> Result<Trajectory, PlanError> {
        let direct = self.plan_joints(side, start, goal, other_q, speed_scale);
        let Err(PlanError::Path { .. }) = direct else { return direct };
        let i = side.index();
        let chain = &self.cell.arm(side).chain;
        let (up_from_start, up_from_goal) = (raised(&chain.fk(start)), raised(&chain.fk(goal)));
        let lift = solve_local(&mut self.solvers[i], &IkTarget::Pose(up_from_start), start);
        let above = solve_local(&mut self.solvers[i], &IkTarget::Pose(up_from_goal), goal);
        let mut routes = Vec::new();
        if let Some(l) = &lift {
            routes.push(vec![start.to_vec(), l.clone(), goal.to_vec()]);
            if let Some(a) = &above {
                routes.push(vec![start.to_vec(), l.clone(), a.clone(), goal.to_vec()]);
            }
        }
        for r in routes {
            if let Ok(t) = self.plan_waypoints(side, r, other_q, speed_scale) {
                return Ok(t);
            }
        }
        if let Some(r) = self.rrt_route(side, start, goal, other_q) {
            if let Ok(t) = self.plan_waypoints(side, r, other_q, speed_scale) {
                return Ok(t);
            }
        }
        direct
    }

    /// A checked trajectory of arm `side` from `start` to `goal` (its rest) that first backs
    /// the hand [`DEPART_M`] straight away from what it let go of, back along its palm's
    /// normal, so that the opened fingers do not drag it along; then on by whatever route
    /// [`Self::plan_joints_routed`] finds. Without that line (no continuous joint path, or not
    /// clear), the routed trajectory from `start`.
    pub fn plan_retract(
        &mut self,
        side: Side,
        start: &[f64],
        goal: &[f64],
        other_q: &[f64],
        speed_scale: f64,
    ) -> Result<Trajectory, PlanError> {
        if let Ok(mut line) = self.back_off_line(side, start, DEPART_M) {
            let back = line.last().expect("a posture").clone();
            if let Ok(on) = self.plan_joints_routed(side, &back, goal, other_q, speed_scale) {
                line.extend(on.waypoints().iter().skip(1).cloned());
                if let Ok(t) = self.plan_waypoints(side, line, other_q, speed_scale) {
                    return Ok(t);
                }
            }
        }
        self.plan_joints_routed(side, start, goal, other_q, speed_scale)
    }

    /// Postures from `start` that move the hand `distance_m` straight out of its palm, 1 cm
    /// apart, the hand's orientation kept.
    fn back_off_line(
        &mut self,
        side: Side,
        start: &[f64],
        distance_m: f64,
    ) -> Result<Vec<Vec<f64>>, PlanError> {
        let tool = self.cell.arm(side).chain.fk(start);
        let away = -(tool.rotation * palm_normal_in_grasp(&self.cell.palm_from_grasp(side)).into_inner());
        let n = (distance_m / 0.01).ceil().max(1.0) as usize;
        let poses: Vec<Isometry3<f64>> = (1..=n)
            .map(|j| {
                let t = tool.translation.vector + away * (distance_m * j as f64 / n as f64);
                Isometry3::from_parts(Translation3::from(t), tool.rotation)
            })
            .collect();
        continuous_line(&mut self.solvers[side.index()], start.to_vec(), &poses).map_err(|k| {
            PlanError::Ik(format!(
                "the hand cannot back off {distance_m:.3} m straight out of its palm: no continuous posture {:.2} m out",
                distance_m * (k + 1) as f64 / n as f64
            ))
        })
    }

    /// A checked trajectory of arm `side` whose hand backs off `distance_m` straight out of its
    /// palm and stays there (`arm.retract` with `back_off_m`: lifting a lid off its jar).
    pub fn plan_back_off(
        &mut self,
        side: Side,
        start: &[f64],
        distance_m: f64,
        other_q: &[f64],
        speed_scale: f64,
    ) -> Result<Trajectory, PlanError> {
        if !(distance_m > 0.0 && distance_m <= 0.2) {
            return Err(PlanError::BadGoal(format!(
                "back_off_m must be within (0, 0.2] m, got {distance_m}"
            )));
        }
        let line = self.back_off_line(side, start, distance_m)?;
        self.plan_waypoints(side, line, other_q, speed_scale)
    }

    /// A checked trajectory of arm `side` that stands what its hand holds upright: seen at
    /// `world_from_object`, it turns by the least rotation that makes its z axis vertical, or
    /// `lean_rad` from it towards where the hand's fingers point (a jar standing on an
    /// upturned palm leans into the fingers curled round it), about its point `pivot_m`
    /// (object frame, m), and the hand with it.
    #[allow(clippy::too_many_arguments)]
    pub fn plan_upright(
        &mut self,
        side: Side,
        start: &[f64],
        other_q: &[f64],
        world_from_object: &Isometry3<f64>,
        pivot_m: Point3<f64>,
        lean_rad: f64,
        speed_scale: f64,
    ) -> Result<Trajectory, PlanError> {
        let tool = self.cell.arm(side).chain.fk(start);
        let world_from_palm = tool * self.cell.palm_from_grasp(side).inverse();
        let fingers = world_from_palm.rotation * Vector3::z();
        let towards = Vector3::new(fingers.x, fingers.y, 0.0);
        let axis = if towards.norm() > 1e-6 && lean_rad != 0.0 {
            Unit::new_normalize(Vector3::z() * lean_rad.cos() + towards.normalize() * lean_rad.sin())
        } else {
            Vector3::z_axis()
        };
        let upright = crate::kinematics::symmetry::turned_about(world_from_object, pivot_m, &axis);
        let goal_tool = upright * world_from_object.inverse() * tool;
        let q = self.solve_pose(side, &goal_tool, PoseTarget::Full, Strategy::Classic, start, other_q)?;
        self.plan_joints(side, start, &q, other_q, speed_scale)
    }

    /// Joint waypoints from `start` to `goal` round whatever is in the way (RRT-Connect over
    /// the planner's posture check, seeded by the two postures), or none found.
    pub fn rrt_route(
        &self,
        side: Side,
        start: &[f64],
        goal: &[f64],
        other_q: &[f64],
    ) -> Option<Vec<Vec<f64>>> {
        let chain = &self.cell.arm(side).chain;
        let sample = |r: &mut rand_chacha::ChaCha8Rng| {
            crate::kinematics::trac_ik_protocol::random_configuration(chain, r)
        };
        let clear = |q: &[f64]| self.check(side, q, other_q).is_ok();
        let seed = start.iter().chain(goal).fold(0u64, |h, v| h.rotate_left(7) ^ v.to_bits());
        let cfg =
            RrtConfig { edge_step_rad: self.check_step_rad(side).max(0.01), seed, ..RrtConfig::default() };
        super::rrt::connect(start, goal, sample, clear, &cfg)
    }

    /// A checked trajectory along several waypoints (the first is the start).
    pub fn plan_waypoints(
        &self,
        side: Side,
        waypoints: Vec<Vec<f64>>,
        other_q: &[f64],
        speed_scale: f64,
    ) -> Result<Trajectory, PlanError> {
        for w in waypoints.iter().skip(1) {
            self.within_limits(side, w)?;
        }
        let t = Trajectory::new(waypoints, self.limits(side), speed_scale)?;
        self.check_path(side, &t, other_q)?;
        Ok(t)
    }

    /// Joints that put the tool of arm `side` at `world_from_tool`, as far as `target` and
    /// `strategy` constrain it, seeded at `seed_q`; checked clear of the scene. `search` tries
    /// rotations about the free axis from Eq. 1's outwards and takes the first that is clear.
    pub fn solve_pose(
        &mut self,
        side: Side,
        world_from_tool: &Isometry3<f64>,
        target: PoseTarget,
        strategy: Strategy,
        seed_q: &[f64],
        other_q: &[f64],
    ) -> Result<Vec<f64>, PlanError> {
        let candidates: Vec<IkTarget> = match (target, strategy) {
            (PoseTarget::Full, _) => vec![IkTarget::Pose(*world_from_tool)],
            (PoseTarget::Position, _) => vec![IkTarget::Position(world_from_tool.translation.vector)],
            (PoseTarget::FreeAxis(axis), Strategy::Classic) => {
                vec![IkTarget::FreeAxis { base_from_tip: *world_from_tool, tip_axis: axis }]
            }
            (PoseTarget::FreeAxis(axis), Strategy::Eq1 | Strategy::Search) => {
                // Eq. 1 turns a frame about its z: map the free axis onto z, turn, map back.
                let to_z = UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
                    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                });
                let object = world_from_tool * Isometry3::from_parts(Translation3::identity(), to_z);
                let elbow: Point3<f64> = self.cell.elbow_position(side, &self.cell.arm(side).rest_q);
                let base = eq1_frame(&object, &elbow);
                let steps: usize = if strategy == Strategy::Search { 12 } else { 1 };
                (0..steps)
                    .map(|k| {
                        let s = k.div_ceil(2) as f64;
                        let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
                        let turn = UnitQuaternion::from_axis_angle(
                            &Vector3::z_axis(),
                            sign * s * std::f64::consts::TAU / steps as f64,
                        );
                        let frame = base * Isometry3::from_parts(Translation3::identity(), turn);
                        IkTarget::Pose(
                            frame * Isometry3::from_parts(Translation3::identity(), to_z.inverse()),
                        )
                    })
                    .collect()
            }
        };
        let i = side.index();
        let mut last = PlanError::Ik("no candidate pose".into());
        for (k, c) in candidates.iter().enumerate() {
            self.solvers[i].reseed(k as u64);
            match self.solvers[i].solve(c, seed_q) {
                Ok(r) if r.status == IkStatus::Converged => match self.check(side, &r.q, other_q) {
                    Ok(_) => return Ok(r.q),
                    Err(why) => last = PlanError::Goal(why),
                },
                Ok(r) => {
                    last = PlanError::Ik(format!(
                        "no joint configuration reaches the tool pose ({:?}: {:.1} mm, {:.2} deg off)",
                        r.status,
                        r.position_error_m * 1e3,
                        r.rotation_error_rad.to_degrees()
                    ))
                }
                Err(e) => last = PlanError::Ik(e.to_string()),
            }
        }
        Err(last)
    }

    /// A grasp of an object: candidate tool frames (from the object's symmetry and the
    /// strategy), for each the grasp posture by IK, the pre-grasp `approach_m` back along the
    /// palm's normal, and the straight tool line between them in steps of at most
    /// `line_step_m`; the first candidate whose whole path from `start` is clear. The path:
    /// joint space to the pre-grasp, then the line.
    #[allow(clippy::too_many_arguments)]
    pub fn plan_grasp(
        &mut self,
        side: Side,
        grasp: &GraspTarget,
        start: &[f64],
        other_q: &[f64],
        speed_scale: f64,
    ) -> Result<GraspPlan, PlanError> {
        let elbow = self.cell.elbow_position(side, &self.cell.arm(side).rest_q);
        let frames: Vec<Isometry3<f64>> = if !grasp.symmetric || grasp.strategy == Strategy::Classic {
            vec![grasp.world_from_object]
        } else {
            let base = eq1_frame(&grasp.world_from_object, &elbow);
            let steps: usize = if grasp.strategy == Strategy::Search { 12 } else { 1 };
            (0..steps)
                .map(|k| {
                    let s = k.div_ceil(2) as f64;
                    let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
                    rotate_about_object_z(&base, sign * s * std::f64::consts::TAU / steps as f64)
                })
                .collect()
        };
        let i = side.index();
        // The scene with nothing the hand of `side` may touch.
        let strict = {
            let mut scene = self.scene.clone();
            for o in &mut scene.objects {
                o.touchable_by_hand[i] = false;
            }
            scene
        };
        let mut last = PlanError::Ik("no candidate grasp frame".into());
        // How many frames failed for what, for the error when none is clear.
        let mut failed: Vec<(String, usize)> = Vec::new();
        let mut count = |e: &PlanError| {
            let why = grasp_failure(e);
            match failed.iter_mut().find(|(w, _)| *w == why) {
                Some((_, n)) => *n += 1,
                None => failed.push((why, 1)),
            }
        };
        for (k, world_from_object) in frames.iter().enumerate() {
            if k > 0 {
                count(&last);
            }
            let world_from_tool = world_from_object * grasp.object_from_tool;
            // The palm's normal (-y of the palm) in the tool frame, and back along it.
            let away = -(world_from_tool.rotation * grasp.tool_palm_normal.into_inner());
            let line: Vec<Isometry3<f64>> = {
                let n = (grasp.approach_m / grasp.line_step_m.max(1e-3)).ceil().max(1.0) as usize;
                (0..=n)
                    .map(|j| {
                        let back = grasp.approach_m * (n - j) as f64 / n as f64;
                        Isometry3::from_parts(
                            Translation3::from(world_from_tool.translation.vector + away * back),
                            world_from_tool.rotation,
                        )
                    })
                    .collect()
            };
            // The grasp first (its own IK, seeded at the start), then the line backwards from
            // it, each point seeded at its neighbour, so that the line is continuous.
            self.solvers[i].reseed(k as u64);
            let seed = grasp.goal_seed.as_deref().unwrap_or(start);
            let goal = match self.solvers[i].solve(&IkTarget::Pose(*line.last().expect("a point")), seed) {
                Ok(r) if r.status == IkStatus::Converged => r.q,
                Ok(r) => {
                    last = PlanError::Ik(format!(
                        "no joint configuration reaches the grasp ({:?}: {:.1} mm, {:.2} deg off)",
                        r.status,
                        r.position_error_m * 1e3,
                        r.rotation_error_rad.to_degrees()
                    ));
                    continue;
                }
                Err(e) => {
                    last = PlanError::Ik(e.to_string());
                    continue;
                }
            };
            if let Err(why) = self.check(side, &goal, other_q) {
                last = PlanError::Goal(why);
                continue;
            }
            let back: Vec<Isometry3<f64>> = line.iter().rev().skip(1).copied().collect();
            let mut qs = match continuous_line(&mut self.solvers[i], goal.clone(), &back) {
                Ok(qs) => qs,
                Err(k) => {
                    last = PlanError::Ik(format!(
                        "the straight approach to the grasp has no continuous joint path ({:.0} mm before it)",
                        (back[k].translation.vector - world_from_tool.translation.vector).norm() * 1e3
                    ));
                    continue;
                }
            };
            qs.reverse();
            let pre_grasp = qs[0].clone();
            // Straight to the pre-grasp in joint space; else by way of the pre-grasp raised
            // `VIA_RISE_M` (world z), so that the forearm comes over what it would sweep through.
            let mut routes = vec![vec![start.to_vec()]];
            if let Some(via) =
                solve_local(&mut self.solvers[i], &IkTarget::Pose(raised(&line[0])), &pre_grasp)
            {
                routes.push(vec![start.to_vec(), via.clone()]);
                // And up from the start first, over to above the pre-grasp, down.
                let up = raised(&self.cell.arm(side).chain.fk(start));
                if let Some(lift) = solve_local(&mut self.solvers[i], &IkTarget::Pose(up), start) {
                    routes.push(vec![start.to_vec(), lift, via]);
                }
            }
            let plan = |traj| {
                let rel = grasp.world_from_object.inverse() * world_from_object;
                GraspPlan {
                    traj,
                    pre_grasp_q: pre_grasp.clone(),
                    world_from_tool,
                    angle_rad: rel.rotation.euler_angles().2,
                }
            };
            for mut waypoints in routes {
                // The hand may touch what it grasps on the straight approach, not on its way
                // to the pre-grasp (it would sweep through the object).
                let mut transit = waypoints.clone();
                transit.push(pre_grasp.clone());
                let loose = std::mem::replace(&mut self.scene, strict.clone());
                let clear = self.plan_waypoints(side, transit, other_q, speed_scale);
                self.scene = loose;
                if let Err(e) = clear {
                    last = e;
                    continue;
                }
                waypoints.extend(qs.iter().cloned());
                match self.plan_waypoints(side, waypoints, other_q, speed_scale) {
                    Ok(traj) => return Ok(plan(traj)),
                    Err(e) => last = e,
                }
            }
            // Last, a way round what is in the way (the hand touching nothing on it).
            let loose = std::mem::replace(&mut self.scene, strict.clone());
            let round = self.rrt_route(side, start, &pre_grasp, other_q);
            self.scene = loose;
            if let Some(mut waypoints) = round {
                waypoints.pop();
                waypoints.extend(qs.iter().cloned());
                if let Ok(traj) = self.plan_waypoints(side, waypoints, other_q, speed_scale) {
                    return Ok(plan(traj));
                }
            }
        }
        count(&last);
        if frames.len() < 2 {
            return Err(last);
        }
        // "6 no joint configuration reaches the grasp; 5 at the goal, link ...".
        let summary: Vec<String> = failed.iter().map(|(why, n)| format!("{n} {why}")).collect();
        Err(PlanError::Grasp {
            last: Box::new(last),
            summary: format!("of {} grasp frames: {}", frames.len(), summary.join("; ")),
        })
    }

    /// Both arms' joints at a hand-over ([`handover::solve`]) with the planner's IK solvers, in
    /// its scene.
    pub fn solve_handover(
        &mut self,
        grasps: &HandoverGrasps,
        mode: HandoverMode,
        search: &FlexibleSearch,
        holder_seed: &[f64],
        receiver_seed: &[f64],
    ) -> Result<Handover, NoHandover> {
        let [right, left] = &mut self.solvers;
        let solvers = match grasps.holder {
            Side::Right => [right, left],
            Side::Left => [left, right],
        };
        handover::solve(&self.cell, &self.scene, solvers, grasps, mode, search, holder_seed, receiver_seed)
    }

    fn within_limits(&self, side: Side, q: &[f64]) -> Result<(), PlanError> {
        let arm = self.cell.arm(side);
        if q.len() != arm.joint_indices.len() {
            return Err(PlanError::BadGoal(format!(
                "the {side} arm has {} joints, the goal {}",
                arm.joint_indices.len(),
                q.len()
            )));
        }
        if q.iter().any(|x| !x.is_finite()) {
            return Err(PlanError::BadGoal("a joint goal is not finite".into()));
        }
        for ((&x, l), name) in q.iter().zip(arm.chain.limits()).zip(arm.chain.joint_names()) {
            if !l.contains(x) {
                return Err(PlanError::JointLimit {
                    joint: name.clone(),
                    value_rad: x,
                    lower_rad: l.lower,
                    upper_rad: l.upper,
                });
            }
        }
        Ok(())
    }

    /// One posture of arm `side` in the planner's scene; its margin when clear.
    pub fn check(&self, side: Side, q: &[f64], other_q: &[f64]) -> Result<f64, Infeasible> {
        self.cell.check_in(&self.scene, side, q, other_q)
    }

    /// Checks `t` against the scene, the other arm at `other_q`, at samples no further apart
    /// than the margin of the last one allows (see the module docs); returns how many it
    /// checked. The goal is checked first, so that an unreachable goal is said as such.
    ///
    /// The step after a sample with margin `m` (the nearest pair is `clearance_m + m` apart, the
    /// box `m` away) moves no point of the arm more than `max(m, clearance_m)`: by at most `m`
    /// nothing can come within the clearance; by at most the clearance a link clear by it at
    /// both ends cannot pass through anything in between.
    pub fn check_path(&self, side: Side, t: &Trajectory, other_q: &[f64]) -> Result<usize, PlanError> {
        let cell = &self.cell;
        let other = cell.side_pose(side.other(), other_q, self.scene.hand(side.other()));
        let check = |q: &[f64]| {
            let me = cell.side_pose(side, q, self.scene.hand(side));
            cell.check_poses(&me, &other, &self.scene.objects)
        };
        check(t.end()).map_err(PlanError::Goal)?;
        let length = t.length();
        let (floor, reach) = (self.check_step_rad(side), self.reach_m[side.index()]);
        let (mut s, mut n) = (0.0, 1);
        while s < length {
            n += 1;
            match check(&t.at_s(s)) {
                Ok(margin) => s = t.advance_s(s, (margin / reach).max(floor)),
                Err(why) => {
                    return Err(PlanError::Path {
                        percent: 100.0 * s / length.max(f64::MIN_POSITIVE),
                        t_s: time_at_s(t, s),
                        why,
                    })
                }
            }
        }
        Ok(n)
    }
}

/// The time at which `t` passes path parameter `s` (bisection on the monotonic profile).
pub fn time_at_s(t: &Trajectory, s: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, t.duration_s());
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if t.s_at(mid).0 < s {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::cell::Infeasible;
    use crate::kinematics::trac_ik_protocol::random_configurations;

    fn planner() -> Planner {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        Planner::new(std::sync::Arc::new(Cell::load(root).unwrap()), 2.0)
    }

    #[test]
    fn an_arm_that_carries_an_object_moves_by_the_carrying_acceleration() {
        use crate::kinematics::cell::{Obstacle, ObstacleShape};
        use crate::kinematics::collision::Capsule;
        let mut p = planner();
        p.set_carry_acceleration(0.5);
        let jar = Obstacle::new(
            "jar",
            ObstacleShape::Capsule(Capsule {
                a: Point3::new(0.45, 0.0, 0.2),
                b: Point3::new(0.45, 0.0, 0.3),
                radius: 0.03,
            }),
        );
        p.scene.objects = vec![jar];
        let (start, goal) = (p.cell().arm(Side::Right).rest_q.clone(), {
            let mut q = p.cell().arm(Side::Right).rest_q.clone();
            q[0] += 0.05;
            q
        });
        let free =
            p.plan_joints(Side::Right, &start, &goal, &p.cell().arm(Side::Left).rest_q.clone(), 1.0).unwrap();
        p.scene.objects[0].carried_by = [true, false];
        assert_eq!(p.limits(Side::Right).acceleration_rad_s2, vec![0.5; 7]);
        assert_eq!(p.limits(Side::Left).acceleration_rad_s2, vec![2.0; 7]);
        let carrying =
            p.plan_joints(Side::Right, &start, &goal, &p.cell().arm(Side::Left).rest_q.clone(), 1.0).unwrap();
        // A short move at a quarter of the acceleration, never at full speed: twice as long.
        assert!(
            (carrying.duration_s() / free.duration_s() - 2.0).abs() < 1e-6,
            "{} vs {}",
            carrying.duration_s(),
            free.duration_s()
        );
    }

    #[test]
    fn a_goal_that_hits_the_other_arm_is_refused_naming_both_links() {
        let p = planner();
        let left_rest = p.cell().arm(Side::Left).rest_q.clone();
        let right_rest = p.cell().arm(Side::Right).rest_q.clone();
        let mut found = 0;
        for q in random_configurations(&p.cell().arm(Side::Right).chain, 20_000, 7) {
            if let Err(Infeasible::Collision { link, with }) = p.cell().check(Side::Right, &q, &left_rest) {
                if !with.starts_with("left_") {
                    continue;
                }
                let e = p.plan_joints(Side::Right, &right_rest, &q, &left_rest, 1.0).unwrap_err();
                assert_eq!(
                    e,
                    PlanError::Goal(Infeasible::Collision { link: link.clone(), with: with.clone() })
                );
                let msg = e.to_string();
                assert!(
                    msg.starts_with("unreachable: at the goal") && msg.contains(&link) && msg.contains(&with),
                    "{msg}"
                );
                found += 1;
                if found == 3 {
                    return;
                }
            }
        }
        panic!("no posture of the right arm found that hits the left arm ({found})");
    }

    /// Start and goal are clear, the straight joint path between them is not: refused with
    /// where on the path and why, before anything moves.
    #[test]
    fn a_path_whose_middle_is_not_clear_is_refused() {
        let p = planner();
        let left_rest = p.cell().arm(Side::Left).rest_q.clone();
        let clear: Vec<Vec<f64>> = random_configurations(&p.cell().arm(Side::Right).chain, 2_000, 11)
            .into_iter()
            .filter(|q| p.cell().check(Side::Right, q, &left_rest).is_ok())
            .take(24)
            .collect();
        let (mut boxed, mut blocked) = (0, 0);
        // Pairs whose midpoint is not clear (one check each), then the planner on them.
        'pairs: for (i, a) in clear.iter().enumerate() {
            for b in &clear[i + 1..] {
                let mid: Vec<f64> = a.iter().zip(b).map(|(x, y)| 0.5 * (x + y)).collect();
                match p.cell().check(Side::Right, &mid, &left_rest) {
                    Err(Infeasible::OutsideSecurityBox { .. }) if boxed == 0 => {}
                    Err(Infeasible::Collision { .. }) if blocked == 0 => {}
                    _ => continue,
                }
                match p.plan_joints(Side::Right, a, b, &left_rest, 1.0) {
                    Err(PlanError::Path { percent, t_s, why }) => {
                        assert!(percent > 0.0 && percent < 100.0, "{percent}");
                        let t =
                            Trajectory::new(vec![a.clone(), b.clone()], p.limits(Side::Right), 1.0).unwrap();
                        assert!(t_s > 0.0 && t_s < t.duration_s());
                        match why {
                            Infeasible::OutsideSecurityBox { .. } => boxed += 1,
                            Infeasible::Collision { .. } => blocked += 1,
                        }
                    }
                    other => panic!(
                        "a path through an unclear midpoint was not refused: {:?}",
                        other.map(|t| t.duration_s())
                    ),
                }
                if boxed > 0 && blocked > 0 {
                    break 'pairs;
                }
            }
        }
        // A short accepted path: every sample clear.
        let a = &clear[0];
        let b: Vec<f64> = a.iter().map(|x| x + 0.05).collect();
        if let Ok(t) = p.plan_joints(Side::Right, a, &b, &left_rest, 1.0) {
            for s in t.samples(p.check_step_rad(Side::Right)) {
                assert!(p.cell().check(Side::Right, &t.at_s(s), &left_rest).is_ok());
            }
        }
        assert!(boxed > 0, "no path left the security box in its middle");
        assert!(blocked > 0, "no path was blocked in its middle");
    }

    #[test]
    fn goals_outside_the_limits_or_malformed_are_refused() {
        let p = planner();
        let rest = p.cell().arm(Side::Right).rest_q.clone();
        let left = p.cell().arm(Side::Left).rest_q.clone();
        let mut far = rest.clone();
        far[1] = 3.0;
        let e = p.plan_joints(Side::Right, &rest, &far, &left, 0.5).unwrap_err();
        assert!(matches!(e, PlanError::JointLimit { ref joint, .. } if joint == "right_j2"), "{e}");
        assert_eq!(e.code(), "unreachable");
        assert!(matches!(
            p.plan_joints(Side::Right, &rest, &rest[..3], &left, 0.5),
            Err(PlanError::BadGoal(_))
        ));
        assert!(matches!(p.plan_joints(Side::Right, &rest, &rest, &left, 0.0), Err(PlanError::BadGoal(_))));
        let mut nan = rest.clone();
        nan[0] = f64::NAN;
        assert!(matches!(p.plan_joints(Side::Right, &rest, &nan, &left, 0.5), Err(PlanError::BadGoal(_))));
    }

    /// The lid of a jar held by the person at the hand-over scenario's jittered poses: grasped
    /// with the precision prototype, Eq. 1 about the lid's axis, in the scene with the jar, the
    /// lid and the person's hand as obstacles. Every failure is said with its reason.
    #[test]
    fn the_lid_is_reached_at_jittered_hand_over_poses() {
        use crate::arm::scene::SceneInputs;
        use crate::hand::grasp::GraspSet;
        use rand::{Rng, SeedableRng};
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut p = planner();
        let grasps = GraspSet::load(&root.join("skills/grasps.yaml")).unwrap();
        let precision = grasps.prototypes.iter().find(|g| g.name == "precision").unwrap();
        let (object_from_tool, tool_palm_normal) = prototype_grasp(
            &precision.palm_from_object,
            [0.0, 0.0, 0.01],
            &p.cell().palm_from_grasp(Side::Right),
        );
        let rest = p.cell().arm(Side::Right).rest_q.clone();
        let left = p.cell().arm(Side::Left).rest_q.clone();
        let mut rng = rand::rngs::StdRng::seed_from_u64(20);
        let n = 200;
        let mut failures = Vec::new();
        for k in 0..n {
            let jitter = |r: &mut rand::rngs::StdRng, a: f64| r.gen_range(-a..=a);
            let world_from_jar = Isometry3::from_parts(
                Translation3::new(
                    0.45 + jitter(&mut rng, 0.02),
                    jitter(&mut rng, 0.02),
                    0.20 + jitter(&mut rng, 0.01),
                ),
                UnitQuaternion::from_axis_angle(
                    &Vector3::z_axis(),
                    std::f64::consts::FRAC_PI_2 + jitter(&mut rng, 0.3),
                ),
            );
            let world_from_lid = world_from_jar * Translation3::new(0.0, 0.0, 0.09);
            let mut inputs = SceneInputs::new(Isometry3::identity());
            inputs.object_at("jar", world_from_jar);
            inputs.object_at("lid", world_from_lid);
            inputs.set_grasped(Side::Right, Some("lid"));
            p.scene = inputs.scene(p.cell());
            let target = GraspTarget {
                world_from_object: world_from_lid,
                object_from_tool,
                tool_palm_normal,
                symmetric: true,
                strategy: Strategy::Eq1,
                approach_m: 0.06,
                line_step_m: 0.01,
                goal_seed: None,
            };
            match p.plan_grasp(Side::Right, &target, &rest, &left, 0.5) {
                Ok(plan) => {
                    // The hand ends on the grasp, and the last 6 cm are a straight tool line.
                    let tip = p.cell().arm(Side::Right).chain.fk(plan.traj.end());
                    assert!((tip.translation.vector - plan.world_from_tool.translation.vector).norm() < 1e-3);
                    let pre = p.cell().arm(Side::Right).chain.fk(&plan.pre_grasp_q);
                    let d = (pre.translation.vector - tip.translation.vector).norm();
                    assert!((d - 0.06).abs() < 1e-3, "pre-grasp {d} m from the grasp");
                }
                Err(e) => failures.push(format!("pose {k}: {e}")),
            }
        }
        eprintln!("reached the lid at {} of {n} poses", n - failures.len());
        assert!(failures.len() * 100 <= n, "{} of {n} failed:\n{}", failures.len(), failures.join("\n"));
    }

    /// The step bound of the module docs: between two checked samples no point of the arm
    /// moves more than the clearance (measured on the link capsules' ends of many paths).
    #[test]
    fn no_point_of_the_arm_moves_more_than_the_clearance_between_samples() {
        let p = planner();
        let arm = p.cell().arm(Side::Right);
        let clearance = p.cell().geometry.clearance_m;
        let qs = random_configurations(&arm.chain, 100, 3);
        for pair in qs.chunks(2) {
            let (a, b) = (pair[0].clone(), pair[1].clone());
            let t = Trajectory::new(vec![a, b], p.limits(Side::Right), 1.0).unwrap();
            let s = t.samples(p.check_step_rad(Side::Right));
            for w in s.windows(2) {
                let (x0, x1) = (arm.chain.fk(&t.at_s(w[0])), arm.chain.fk(&t.at_s(w[1])));
                // The grasp frame and a point 0.12 m beyond it along each axis (the fingers).
                for off in [Vector3::zeros(), Vector3::x() * 0.12, Vector3::y() * 0.12, Vector3::z() * 0.12] {
                    let d = (x0 * nalgebra::Point3::from(off) - x1 * nalgebra::Point3::from(off)).norm();
                    assert!(d <= clearance * 1.0001, "{d} m > {clearance} m");
                }
            }
        }
    }
}
