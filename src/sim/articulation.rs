//! Robots from URDF as chains of rigid bodies joined by position-controlled impulse joints.
//!
//! Each link is a dynamic body with the link's collision shapes; each revolute (or continuous)
//! joint is a rapier impulse joint whose free rotation has a position motor (spring-damper in
//! N m/rad and N m s/rad) capped at the URDF effort, so a posture commanded inside an object
//! gives a bounded torque and hence a bounded contact force. Impulse joints rather than a
//! reduced-coordinate multibody: rapier's multibody contacts misbehave (rapier issues 968, 656,
//! 907). The commanded target is approached by a set-point that moves at most at the URDF
//! velocity limit and stays inside the position limits. Fixed joints weld links; other joint
//! types are rejected with a located error.
//!
//! Frames: a link's body frame is its URDF link frame. A joint's rapier frame has its x axis
//! along the URDF joint axis, so the joint angle is the rotation about that x.

use super::convert::to_pose;
use super::error::SimError;
use super::jar::GROUP_OBJECT;
use super::probe::GROUP_ROBOT;
use super::world::GROUP_CELL;
use crate::kinematics::robot_model::{JointKind, Link, RobotModel, ShapeKind};
use crate::kinematics::urdf_loader::load_urdf_file;
use rapier3d::prelude::*;
use std::collections::HashMap;
use std::path::Path;

/// Motor gains of a group of joints. The gains are those of a joint with the default effort;
/// a joint with a larger effort limit (a wrist) gets gains scaled by its effort.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Position gain at the default effort (N m/rad).
    pub stiffness: f64,
    /// Velocity gain at the default effort (N m s/rad).
    pub damping: f64,
    /// Applied when the URDF gives no effort limit (N m).
    pub default_effort_nm: f64,
    /// Density for links without an URDF mass (kg/m^3).
    pub density_kg_m3: f64,
    /// Gravity on the links (0 = the servo compensates it, as the PA-10's controller does).
    pub gravity_scale: f64,
    /// Armature: inertia added to every link about each axis (kg m^2).
    pub min_inertia_kg_m2: f64,
    /// Integral action of the position loop (1/s): the set-point handed to the motor is
    /// corrected by this times the integrated error, so a servo holds its posture under a
    /// steady load (an arm carrying its hand) instead of sagging; 0 = a pure spring (the
    /// compliant fingers). The correction is at most [`MAX_INTEGRAL_RAD`].
    pub integral_per_s: f64,
}

/// Largest set-point correction the integral action adds (rad).
pub const MAX_INTEGRAL_RAD: f64 = 0.1;

/// How the root link is held.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseMode {
    /// Welded to the world (an arm on its mount).
    Fixed,
    /// Moved by the user (a hand on a test stand).
    Kinematic,
    /// A dynamic body the caller attaches (a hand welded to an arm's flange).
    Dynamic,
}

/// One actuated joint.
#[derive(Debug, Clone)]
pub struct ActuatedJoint {
    pub name: String,
    pub handle: ImpulseJointHandle,
    pub parent: RigidBodyHandle,
    pub child: RigidBodyHandle,
    /// `parent_from_joint` and `child_from_joint` (rapier joint frames).
    frame1: Pose,
    frame2: Pose,
    pub lower_rad: f64,
    pub upper_rad: f64,
    pub max_velocity_rad_s: f64,
    pub effort_nm: f64,
    /// Commanded target (rad).
    pub target_rad: f64,
    /// Position and velocity gains of this joint (N m/rad, N m s/rad).
    pub stiffness: f64,
    pub damping: f64,
    /// Rate-limited set-point the motor tracks (rad).
    pub setpoint_rad: f64,
    /// Integral action (1/s) and its current set-point correction (rad).
    pub integral_per_s: f64,
    pub integral_rad: f64,
    /// Measured, unwrapped angle (rad).
    pub position_rad: f64,
    pub velocity_rad_s: f64,
}

/// A robot built from URDF.
#[derive(Debug, Clone)]
pub struct Articulation {
    /// Group name, e.g. `right_arm`.
    pub group: String,
    pub root: RigidBodyHandle,
    pub joints: Vec<ActuatedJoint>,
    /// Bodies by URDF link name.
    pub links: HashMap<String, RigidBodyHandle>,
    /// Colliders by URDF link name.
    pub link_colliders: HashMap<String, Vec<ColliderHandle>>,
    /// The link farthest from the root along the first chain (the flange of an arm).
    pub tip_link: String,
    /// (parent body, child body) of every URDF joint, fixed ones included.
    edges: Vec<(RigidBodyHandle, RigidBodyHandle)>,
}

fn urdf_err(path: &Path, message: impl Into<String>) -> SimError {
    SimError::Urdf { path: path.to_path_buf(), message: message.into() }
}

/// Rotation taking x onto `axis` (unit).
fn x_to(axis: Vector) -> Rotation {
    Rotation::from_rotation_arc(Vector::X, axis)
}

/// Reads an URDF with the kinematics' loader (located errors: file, line, joint or link).
pub fn load_model(urdf_path: &Path) -> Result<RobotModel, SimError> {
    load_urdf_file(urdf_path).map_err(|e| urdf_err(urdf_path, e.to_string()))
}

/// `world_from_link` of a link that fixed joints alone attach to a root of `model` (a mount).
pub fn fixed_pose_from_root(model: &RobotModel, path: &Path, link: usize) -> Result<Pose, SimError> {
    let mut pose = Pose::IDENTITY;
    for j in model.joints_from_root(link) {
        let joint = &model.joints[j];
        if joint.kind != JointKind::Fixed {
            return Err(urdf_err(
                path,
                format!(
                    "link `{}` must be bolted to the world by fixed joints, but joint `{}` is {}",
                    model.links[link].name,
                    joint.name,
                    joint.kind.name()
                ),
            ));
        }
        pose *= to_pose(&joint.parent_from_joint);
    }
    Ok(pose)
}

impl Articulation {
    /// Reads `urdf_path` (one tree) and builds the whole robot with its root link at
    /// `world_from_root`.
    pub fn build(
        world: &mut PhysicsWorld,
        urdf_path: &Path,
        group: &str,
        world_from_root: Pose,
        base: BaseMode,
        gains: Gains,
    ) -> Result<Articulation, SimError> {
        let model = load_model(urdf_path)?;
        let roots: Vec<usize> = model.roots().collect();
        let [root] = roots.as_slice() else {
            return Err(urdf_err(urdf_path, format!("expected one root link, found {}", roots.len())));
        };
        Articulation::build_subtree(world, &model, urdf_path, *root, &[], group, world_from_root, base, gains)
    }

    /// Builds the links of `model` from `root` down, not descending into the links of `stop`
    /// (a hand below an arm's flange is its own articulation), with `root` at
    /// `world_from_root`. `path` names the file in errors.
    #[allow(clippy::too_many_arguments)]
    pub fn build_subtree(
        world: &mut PhysicsWorld,
        model: &RobotModel,
        path: &Path,
        root: usize,
        stop: &[usize],
        group: &str,
        world_from_root: Pose,
        base: BaseMode,
        gains: Gains,
    ) -> Result<Articulation, SimError> {
        let groups = InteractionGroups::new(GROUP_ROBOT, GROUP_OBJECT | GROUP_CELL, InteractionTestMode::And);
        let root_link = &model.links[root];
        let mut art = Articulation {
            group: group.to_string(),
            root: RigidBodyHandle::invalid(),
            joints: Vec::new(),
            links: HashMap::new(),
            link_colliders: HashMap::new(),
            tip_link: root_link.name.clone(),
            edges: Vec::new(),
        };
        let insert_link = |world: &mut PhysicsWorld, link: &Link, pose: Pose, mode: BaseMode| {
            let rb = match mode {
                BaseMode::Fixed => RigidBodyBuilder::fixed(),
                BaseMode::Kinematic => RigidBodyBuilder::kinematic_position_based(),
                BaseMode::Dynamic => RigidBodyBuilder::dynamic(),
            }
            .pose(pose)
            .gravity_scale(gains.gravity_scale as f32)
            .can_sleep(false);
            let h = world.insert_body(rb);
            let shapes: Vec<(SharedShape, Pose)> = link
                .collisions
                .iter()
                .filter_map(|c| shape_of(&c.shape).map(|s| (s.0, to_pose(&c.link_from_shape) * s.1)))
                .collect();
            let volume: f64 = shapes.iter().map(|(s, _)| s.mass_properties(1.0).mass() as f64).sum();
            let mut cols = Vec::new();
            for (shape, p) in &shapes {
                let v = shape.mass_properties(1.0).mass() as f64;
                let m = match link.mass_kg {
                    Some(mass) => mass * v / volume.max(1e-12),
                    None => v * gains.density_kg_m3,
                };
                let c = ColliderBuilder::new(shape.clone())
                    .position(*p)
                    .mass(m as f32)
                    .friction(1.0)
                    .collision_groups(groups);
                cols.push(world.colliders.insert_with_parent(c, h, &mut world.bodies));
            }
            // Armature: every link gets at least `min_inertia` about each axis. A real joint's
            // motor and transmission add reflected inertia; without it the centimetre finger
            // links (~1e-7 kg m^2) in a chain with a 0.3 kg palm make the impulse solver ring.
            let arm = gains.min_inertia_kg_m2 as f32;
            if shapes.is_empty() {
                // A link without shapes still needs inertia: a 1 cm ball of the URDF mass.
                let m = link.mass_kg.unwrap_or(0.01);
                let mp = MassProperties::from_ball(1.0, 0.01);
                let scale = (m / mp.mass() as f64) as f32;
                world.bodies[h].set_additional_mass_properties(
                    MassProperties::new(
                        Vector::ZERO,
                        m as f32,
                        mp.principal_inertia() * scale + Vector::splat(arm),
                    ),
                    true,
                );
            } else if arm > 0.0 {
                world.bodies[h].set_additional_mass_properties(
                    MassProperties::new(Vector::ZERO, 0.0, Vector::splat(arm)),
                    true,
                );
            }
            (h, cols)
        };
        let (root_h, root_cols) = insert_link(world, root_link, world_from_root, base);
        art.root = root_h;
        art.links.insert(root_link.name.clone(), root_h);
        art.link_colliders.insert(root_link.name.clone(), root_cols);

        // Depth-first over the tree, in URDF joint order.
        let mut stack: Vec<(usize, Pose, usize)> = vec![(root, world_from_root, 0)];
        let mut deepest = 0;
        while let Some((parent, world_from_parent, depth)) = stack.pop() {
            for &ji in model.links[parent].child_joints.iter().rev() {
                let j = &model.joints[ji];
                if stop.contains(&j.child_link) {
                    continue;
                }
                let child = &model.links[j.child_link];
                let parent_from_child = to_pose(&j.parent_from_joint);
                let world_from_child = world_from_parent * parent_from_child;
                let (ch, cols) = insert_link(world, child, world_from_child, BaseMode::Dynamic);
                art.links.insert(child.name.clone(), ch);
                art.link_colliders.insert(child.name.clone(), cols);
                if depth + 1 > deepest {
                    deepest = depth + 1;
                    art.tip_link = child.name.clone();
                }
                let ph = art.links[&model.links[parent].name];
                art.edges.push((ph, ch));
                match j.kind {
                    JointKind::Fixed => {
                        let fj = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
                            .local_frame1(parent_from_child)
                            .contacts_enabled(false)
                            .build();
                        world.insert_impulse_joint(ph, ch, fj);
                    }
                    JointKind::Revolute | JointKind::Continuous => {
                        let a = j.axis.into_inner();
                        let axis = Vector::new(a.x as f32, a.y as f32, a.z as f32);
                        let r = x_to(axis.normalize());
                        let frame1 = parent_from_child * Pose::from_rotation(r);
                        let frame2 = Pose::from_rotation(r);
                        let continuous = j.kind == JointKind::Continuous;
                        let (lo, hi) =
                            if continuous || !j.limits.is_bounded() || j.limits.lower >= j.limits.upper {
                                (f64::NEG_INFINITY, f64::INFINITY)
                            } else {
                                (j.limits.lower, j.limits.upper)
                            };
                        let effort = j.effort.unwrap_or(gains.default_effort_nm);
                        let vel = j.max_velocity.unwrap_or(1.0);
                        let scale = effort / gains.default_effort_nm;
                        let (k, c) = (gains.stiffness * scale, gains.damping * scale);
                        let mut b = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                            .local_frame1(frame1)
                            .local_frame2(frame2)
                            .contacts_enabled(false)
                            .motor_model(JointAxis::AngX, MotorModel::ForceBased)
                            .motor_position(JointAxis::AngX, 0.0, k as f32, c as f32)
                            .motor_max_force(JointAxis::AngX, effort as f32);
                        if lo.is_finite() && lo > -3.1 && hi < 3.1 {
                            b = b.limits(JointAxis::AngX, [lo as f32, hi as f32]);
                        }
                        let handle = world.insert_impulse_joint(ph, ch, b.build());
                        let zero = 0.0f64.clamp(lo, hi);
                        art.joints.push(ActuatedJoint {
                            name: j.name.clone(),
                            handle,
                            parent: ph,
                            child: ch,
                            frame1,
                            frame2,
                            lower_rad: lo,
                            upper_rad: hi,
                            max_velocity_rad_s: vel,
                            effort_nm: effort,
                            stiffness: k,
                            damping: c,
                            target_rad: zero,
                            setpoint_rad: 0.0,
                            integral_per_s: gains.integral_per_s,
                            integral_rad: 0.0,
                            position_rad: 0.0,
                            velocity_rad_s: 0.0,
                        });
                    }
                    other => {
                        return Err(urdf_err(
                            path,
                            format!(
                                "joint `{}`: type {} is not supported (revolute, continuous, fixed)",
                                j.name,
                                other.name()
                            ),
                        ))
                    }
                }
                stack.push((j.child_link, world_from_child, depth + 1));
            }
        }
        Ok(art)
    }

    /// Sets the targets of all actuated joints (rad), clamped to the limits.
    pub fn set_targets(&mut self, targets_rad: &[f64]) -> Result<(), SimError> {
        let clamped = self.clamped_targets(targets_rad)?;
        for (j, t) in self.joints.iter_mut().zip(clamped) {
            j.target_rad = t;
        }
        Ok(())
    }

    /// The set-points [`Articulation::before_step`] would move to next (rad).
    pub fn next_setpoints(&self, dt_s: f64) -> Vec<f64> {
        self.joints
            .iter()
            .map(|j| {
                let max = j.max_velocity_rad_s * dt_s;
                j.setpoint_rad + (j.target_rad - j.setpoint_rad).clamp(-max, max)
            })
            .collect()
    }

    /// Current targets (rad).
    pub fn targets(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.target_rad).collect()
    }

    /// Current set-points (rad).
    pub fn setpoints(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.setpoint_rad).collect()
    }

    /// True while some set-point has not reached its target.
    pub fn is_moving(&self) -> bool {
        self.joints.iter().any(|j| j.setpoint_rad != j.target_rad)
    }

    /// Targets clamped into the position limits, as [`Articulation::set_targets`] would set
    /// them; the same errors for a wrong count or a non-finite value.
    pub fn clamped_targets(&self, targets_rad: &[f64]) -> Result<Vec<f64>, SimError> {
        if targets_rad.len() != self.joints.len() {
            return Err(SimError::Command(format!(
                "group `{}` has {} joints, got {} targets",
                self.group,
                self.joints.len(),
                targets_rad.len()
            )));
        }
        if let Some(i) = targets_rad.iter().position(|t| !t.is_finite()) {
            return Err(SimError::Command(format!(
                "group `{}`: target of `{}` is not finite",
                self.group, self.joints[i].name
            )));
        }
        Ok(self.joints.iter().zip(targets_rad).map(|(j, t)| t.clamp(j.lower_rad, j.upper_rad)).collect())
    }

    /// Stops where the set-points are now: they become the targets.
    pub fn hold(&mut self) {
        for j in &mut self.joints {
            j.target_rad = j.setpoint_rad;
        }
    }

    /// Moves the set-points towards the targets within the velocity limits and hands them to
    /// the motors; call before a step.
    pub fn before_step(&mut self, world: &mut PhysicsWorld, dt_s: f64) {
        for j in &mut self.joints {
            let max = j.max_velocity_rad_s * dt_s;
            let step = (j.target_rad - j.setpoint_rad).clamp(-max, max);
            j.setpoint_rad += step;
            // Integrate only while the set-point rests: the lag of a moving joint is not a load
            // to hold, and integrating it would wind up and overshoot when the joint stops.
            if step == 0.0 {
                j.integral_rad = (j.integral_rad
                    + j.integral_per_s * dt_s * (j.setpoint_rad - j.position_rad))
                    .clamp(-MAX_INTEGRAL_RAD, MAX_INTEGRAL_RAD);
            }
            // The motor works on the wrapped angle; keep its target next to the measured one.
            let motor_target = j.setpoint_rad + j.integral_rad - (j.position_rad - wrap(j.position_rad));
            if let Some(ij) = world.impulse_joints.get_mut(j.handle, false) {
                ij.data.set_motor_position(
                    JointAxis::AngX,
                    motor_target as f32,
                    j.stiffness as f32,
                    j.damping as f32,
                );
            }
        }
    }

    /// Measures joint angles and speeds; call after a step.
    pub fn after_step(&mut self, world: &PhysicsWorld) {
        for j in &mut self.joints {
            let p = world.bodies[j.parent].position();
            let c = world.bodies[j.child].position();
            let f1 = *p * j.frame1;
            let f2 = *c * j.frame2;
            let rel = f1.rotation.inverse() * f2.rotation;
            let raw = 2.0 * (rel.x as f64).atan2(rel.w as f64);
            j.position_rad += wrap(raw - wrap(j.position_rad));
            let axis = f1.rotation * Vector::X;
            j.velocity_rad_s =
                (world.bodies[j.child].angvel() - world.bodies[j.parent].angvel()).dot(axis) as f64;
        }
    }

    /// Torque each motor applies now (N m): the spring-damper law, capped at the effort.
    pub fn efforts_nm(&self) -> Vec<f64> {
        self.joints
            .iter()
            .map(|j| {
                (j.stiffness * (j.setpoint_rad + j.integral_rad - j.position_rad)
                    - j.damping * j.velocity_rad_s)
                    .clamp(-j.effort_nm, j.effort_nm)
            })
            .collect()
    }

    /// Puts every joint at `q_rad` at once (bodies teleported), e.g. a start posture.
    pub fn set_targets_now(&mut self, world: &mut PhysicsWorld, q_rad: &[f64]) -> Result<(), SimError> {
        self.set_targets(q_rad)?;
        // Forward kinematics over the joints in tree order (parents come first).
        for k in 0..self.joints.len() {
            let j = &mut self.joints[k];
            j.setpoint_rad = j.target_rad;
            j.position_rad = j.target_rad;
            j.integral_rad = 0.0;
            let p = *world.bodies[j.parent].position();
            let c = p
                * j.frame1
                * Pose::from_rotation(Rotation::from_rotation_x(j.target_rad as f32))
                * j.frame2.inverse();
            let delta = c * world.bodies[j.child].position().inverse();
            // Move the whole subtree rigidly with the child.
            let sub = self.subtree(self.joints[k].child);
            for h in sub {
                let np = delta * *world.bodies[h].position();
                world.bodies[h].set_position(np, true);
                world.bodies[h].set_linvel(Vector::ZERO, true);
                world.bodies[h].set_angvel(Vector::ZERO, true);
            }
        }
        Ok(())
    }

    /// Bodies of `h` and every link below it.
    fn subtree(&self, h: RigidBodyHandle) -> Vec<RigidBodyHandle> {
        let mut out = vec![h];
        let mut i = 0;
        while i < out.len() {
            let cur = out[i];
            for (p, c) in &self.edges {
                if *p == cur && !out.contains(c) {
                    out.push(*c);
                }
            }
            i += 1;
        }
        out
    }
}

/// rapier shape of an URDF geometry, with the shape's own offset (cylinders are along y in
/// rapier, along z in URDF). Meshes are skipped (no mesh loader in the simulation).
pub(crate) fn shape_of(g: &ShapeKind) -> Option<(SharedShape, Pose)> {
    let to_z = Pose::from_rotation(Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2));
    match g {
        ShapeKind::Box { size } => Some((
            SharedShape::cuboid(0.5 * size.x as f32, 0.5 * size.y as f32, 0.5 * size.z as f32),
            Pose::identity(),
        )),
        ShapeKind::Cylinder { radius, length } => {
            Some((SharedShape::cylinder(0.5 * *length as f32, *radius as f32), to_z))
        }
        ShapeKind::Capsule { radius, length } => {
            Some((SharedShape::capsule_z(0.5 * *length as f32, *radius as f32), Pose::identity()))
        }
        ShapeKind::Sphere { radius } => Some((SharedShape::ball(*radius as f32), Pose::identity())),
        ShapeKind::Mesh { .. } => None,
    }
}

/// Wraps an angle to (-pi, pi].
pub(crate) fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut a = a % t;
    if a > std::f64::consts::PI {
        a -= t;
    } else if a <= -std::f64::consts::PI {
        a += t;
    }
    a
}
