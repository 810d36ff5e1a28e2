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
use crate::kinematics::cell::{Cell, Infeasible, Side};
use crate::kinematics::ik::{IkConfig, IkSolver, IkStatus, IkTarget, NullSpaceObjective};
use crate::kinematics::symmetry::{eq1_frame, Strategy};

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
}

impl PlanError {
    /// The failure's kind, as a chart reads it at the start of the reason.
    pub fn code(&self) -> &'static str {
        match self {
            PlanError::BadGoal(_) => "bad_goal",
            PlanError::JointLimit { .. } | PlanError::Ik(_) | PlanError::Goal(_) => "unreachable",
            PlanError::Path { .. } => "collision_predicted",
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

/// Plans the motions of both arms of one cell.
pub struct Planner {
    cell: std::sync::Arc<Cell>,
    limits: [JointLimitsRate; 2],
    /// Largest summed joint step between two checked samples (rad).
    step_rad: [f64; 2],
    solvers: [IkSolver; 2],
}

fn index(side: Side) -> usize {
    match side {
        Side::Right => 0,
        Side::Left => 1,
    }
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
            let reach = (tip - first).norm() + 0.12 + 0.05;
            cell.geometry.clearance_m.max(1e-3) / reach
        };
        let solver_of = |side: Side| {
            let arm = cell.arm(side);
            IkSolver::new(
                arm.chain.clone(),
                IkConfig {
                    null_space: vec![NullSpaceObjective::RestPosture {
                        q_rest: arm.rest_q.clone(),
                        gain: 0.1,
                    }],
                    ..IkConfig::default()
                },
            )
        };
        let limits = [limits_of(Side::Right), limits_of(Side::Left)];
        let step_rad = [step_of(Side::Right), step_of(Side::Left)];
        let solvers = [solver_of(Side::Right), solver_of(Side::Left)];
        Planner { cell, limits, step_rad, solvers }
    }

    pub fn cell(&self) -> &Cell {
        &self.cell
    }

    /// The scene, to share with a control loop.
    pub fn shared_cell(&self) -> std::sync::Arc<Cell> {
        self.cell.clone()
    }

    pub fn limits(&self, side: Side) -> &JointLimitsRate {
        &self.limits[index(side)]
    }

    /// The summed joint step between two checked samples (rad).
    pub fn check_step_rad(&self, side: Side) -> f64 {
        self.step_rad[index(side)]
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
        let i = index(side);
        let mut last = PlanError::Ik("no candidate pose".into());
        for (k, c) in candidates.iter().enumerate() {
            self.solvers[i].reseed(k as u64);
            match self.solvers[i].solve(c, seed_q) {
                Ok(r) if r.status == IkStatus::Converged => match self.cell.check(side, &r.q, other_q) {
                    Ok(()) => return Ok(r.q),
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

    /// Checks every sample of `t` (see the module docs) against the scene, the other arm at
    /// `other_q`. The goal is checked first, so that an unreachable goal is said as such.
    pub fn check_path(&self, side: Side, t: &Trajectory, other_q: &[f64]) -> Result<(), PlanError> {
        self.cell.check(side, t.end(), other_q).map_err(PlanError::Goal)?;
        let samples = t.samples(self.check_step_rad(side));
        let length = t.length().max(f64::MIN_POSITIVE);
        // The last sample is the goal, checked above.
        for &s in &samples[..samples.len() - 1] {
            if let Err(why) = self.cell.check(side, &t.at_s(s), other_q) {
                return Err(PlanError::Path { percent: 100.0 * s / length, t_s: time_at_s(t, s), why });
            }
        }
        Ok(())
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
