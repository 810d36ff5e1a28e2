//! The jar's thread: a helical joint between jar body and lid.
//!
//! rapier has no helical joint, so the thread is a revolute joint about the jar's +z whose
//! axial anchor is slaved to the unwrapped lid angle: before every step the joint frame on the
//! body is re-based to `(z_seat + pitch * angle / 2pi, Rz(angle))`, so the joint holds the lid
//! at the height the helix dictates and the remaining free coordinate is the rotation about z.
//! Thread friction is Coulomb friction with stiction, as a two-state machine: while the lid
//! sticks, the rotation is locked too and the lock's reaction torque is read back each step;
//! when it exceeds the static torque the lid starts to slip. While it slips, the rotation is
//! free with a velocity motor (target 0) whose torque is capped at the dynamic torque; when
//! the relative spin falls below a threshold it sticks again. A lid screwed past its seat is
//! projected back onto it.
//! After `turns_to_release` turns the thread's joint is removed and the lid sits loose on the
//! jar's neck: a joint keeps it on the jar's axis and upright, free to turn and to rise but
//! not to sink below where the thread let go of it (it rests on the thread's crests), until
//! it has risen [`NECK_M`] off that: then it is off the jar, a free body. (Without the neck, a
//! freed lid on a tilted jar slid off its flat top as soon as the fingers opened.)

use super::scenario::ThreadSpec;
use rapier3d::prelude::*;
use std::f64::consts::TAU;

/// Relative angular speed (rad/s) below which the thread counts as sticking.
const STICK_SPEED_RAD_S: f64 = 0.02;

/// How far a freed lid rises off its place on the neck before it is off the jar (m).
pub const NECK_M: f64 = 0.006;

/// The thread's state.
#[derive(Debug, Clone)]
pub struct Thread {
    spec: ThreadSpec,
    /// Lid centre height above the body origin when seated (m).
    z_seat_m: f64,
    joint: Option<ImpulseJointHandle>,
    /// Once the thread let go: the loose lid on the neck, until it is lifted off.
    neck: Option<ImpulseJointHandle>,
    /// `body_from_lid` where the thread let go of the lid.
    freed_at: Option<Pose>,
    body: RigidBodyHandle,
    lid: RigidBodyHandle,
    /// Unwrapped lid angle about the jar's +z relative to the seated pose (rad); positive
    /// = unscrewing.
    angle_rad: f64,
    /// Multiplies the friction torques (the `thread_stuck` fault sets 10).
    pub friction_scale: f64,
    /// Whether the thread is sticking (rotation locked).
    sticking: bool,
    /// Angle at which it stuck: the lock holds this angle, so no creep accumulates.
    stick_angle_rad: f64,
}

impl Thread {
    /// Joins `lid` to `body` seated (angle 0). `z_seat_m` is the lid centre's height in the
    /// body frame when seated.
    pub fn new(
        world: &mut PhysicsWorld,
        body: RigidBodyHandle,
        lid: RigidBodyHandle,
        spec: ThreadSpec,
        z_seat_m: f64,
    ) -> Thread {
        let mut t = Thread {
            spec,
            z_seat_m,
            joint: None,
            neck: None,
            freed_at: None,
            body,
            lid,
            angle_rad: 0.0,
            friction_scale: 1.0,
            sticking: true,
            stick_angle_rad: 0.0,
        };
        let joint = t.joint_at(0.0, t.spec.dynamic_torque_nm);
        t.joint = Some(world.insert_impulse_joint(body, lid, joint));
        t
    }

    /// `body_from_lid` frame of the helix at `angle_rad`.
    fn helix_frame(&self, angle_rad: f64) -> Pose {
        let z = self.z_seat_m + self.spec.pitch_m * angle_rad / TAU;
        Pose::from_parts(Vector::new(0.0, 0.0, z as f32), Rotation::from_rotation_z(angle_rad as f32))
    }

    fn joint_at(&self, angle_rad: f64, friction_nm: f64) -> GenericJoint {
        GenericJointBuilder::new(JointAxesMask::LIN_AXES | JointAxesMask::ANG_X | JointAxesMask::ANG_Y)
            .local_frame1(self.helix_frame(angle_rad))
            .local_frame2(Pose::identity())
            .contacts_enabled(true)
            .motor_model(JointAxis::AngZ, MotorModel::ForceBased)
            .motor_velocity(JointAxis::AngZ, 0.0, 1.0e6)
            .motor_max_force(JointAxis::AngZ, friction_nm as f32)
            .build()
    }

    /// Lid angle relative to the body about the body's z, in (-pi, pi], and relative spin.
    fn measure(&self, world: &PhysicsWorld) -> (f64, f64) {
        let b = &world.bodies[self.body];
        let l = &world.bodies[self.lid];
        let rel = b.position().rotation.inverse() * l.position().rotation;
        let x = rel * Vector::X;
        let angle = (x.y as f64).atan2(x.x as f64);
        let axis = b.position().rotation * Vector::Z;
        let spin = (l.angvel() - b.angvel()).dot(axis) as f64;
        (angle, spin)
    }

    /// Re-bases the joint on the current angle and sets stick or slip; call before a step.
    pub fn before_step(&mut self, world: &mut PhysicsWorld) {
        let Some(h) = self.joint else { return };
        let frame = self.helix_frame(if self.sticking { self.stick_angle_rad } else { self.angle_rad });
        let dynamic = self.spec.dynamic_torque_nm * self.friction_scale;
        let sticking = self.sticking;
        if let Some(j) = world.impulse_joints.get_mut(h, false) {
            j.data.set_local_frame1(frame);
            j.data.set_motor_max_force(JointAxis::AngZ, dynamic as f32);
            j.data.locked_axes = if sticking {
                JointAxesMask::LOCKED_FIXED_AXES
            } else {
                JointAxesMask::LIN_AXES | JointAxesMask::ANG_X | JointAxesMask::ANG_Y
            };
        }
    }

    /// Torque the thread transmitted about the axis in the last step (N m).
    ///
    /// rapier runs `n` substeps of `dt / n` per step (`num_solver_iterations` plus the lid's
    /// additional ones, see `PhysicsSpec::object_solver_iterations`) and writes back the
    /// impulse of a joint's last substep only (contacts write back the sum); the impulse of an
    /// angular row is measured against the rotation's quaternion vector, whose rate is half
    /// the angular velocity, so it is twice the torque impulse. Hence torque = impulse /
    /// (2 dt / n), measured against applied torques at 1, 4 and 12 substeps. (Reading it as
    /// impulse / dt had put the static torque at n / 2 times the spec's.)
    fn reaction_nm(&self, world: &PhysicsWorld) -> f64 {
        let p = &world.integration_parameters;
        let extra = world.bodies.get(self.lid).map_or(0, |b| b.additional_solver_iterations());
        let substep_s = p.dt as f64 / (p.num_solver_iterations + extra).max(1) as f64;
        self.joint
            .and_then(|h| world.impulse_joints.get(h))
            .map(|j| j.impulses[5] as f64 / (2.0 * substep_s))
            .unwrap_or(0.0)
    }

    /// Tracks the unwrapped angle, keeps the lid from screwing past its seat, and releases it
    /// after the set turns; call after a step.
    pub fn after_step(&mut self, world: &mut PhysicsWorld) {
        if self.joint.is_none() {
            self.after_step_on_neck(world);
            return;
        }
        let (raw, spin) = self.measure(world);
        let prev_wrapped = wrap(self.angle_rad);
        self.angle_rad += wrap(raw - prev_wrapped);
        if self.sticking {
            if self.reaction_nm(world).abs() > self.spec.static_torque_nm * self.friction_scale {
                self.sticking = false;
            }
        } else if spin.abs() < STICK_SPEED_RAD_S {
            self.sticking = true;
            self.stick_angle_rad = self.angle_rad;
        }
        if self.angle_rad < 0.0 {
            // Seated: the lid cannot screw further down. Put it back and stop its spin.
            self.angle_rad = 0.0;
            self.stick_angle_rad = 0.0;
            let body_pose = *world.bodies[self.body].position();
            let body_w = world.bodies[self.body].angvel();
            let seat = body_pose * self.helix_frame(0.0);
            let lid = &mut world.bodies[self.lid];
            lid.set_position(seat, true);
            lid.set_angvel(body_w, true);
        }
        if self.turns() >= self.spec.turns_to_release {
            if let Some(h) = self.joint.take() {
                world.remove_impulse_joint(h);
                let at = self.helix_frame(self.angle_rad);
                let neck = GenericJointBuilder::new(
                    JointAxesMask::LIN_X | JointAxesMask::LIN_Y | JointAxesMask::ANG_X | JointAxesMask::ANG_Y,
                )
                .local_frame1(at)
                .local_frame2(Pose::identity())
                .limits(JointAxis::LinZ, [0.0, (2.0 * NECK_M) as f32])
                .contacts_enabled(true)
                .build();
                self.neck = Some(world.insert_impulse_joint(self.body, self.lid, neck));
                self.freed_at = Some(at);
            }
        }
    }

    /// The loose lid: its turn is still tracked; risen `NECK_M` off the neck, it is off the jar.
    fn after_step_on_neck(&mut self, world: &mut PhysicsWorld) {
        let (Some(h), Some(at)) = (self.neck, self.freed_at) else { return };
        let (raw, _) = self.measure(world);
        self.angle_rad += wrap(raw - wrap(self.angle_rad));
        let b = world.bodies[self.body].position();
        let l = world.bodies[self.lid].position();
        let rise = (b.inv_mul(l).translation.z - at.translation.z) as f64;
        if rise >= NECK_M {
            world.remove_impulse_joint(h);
            self.neck = None;
        }
    }

    /// Whether the lid is off the jar: freed from the thread and lifted off the neck.
    pub fn off(&self) -> bool {
        self.joint.is_none() && self.neck.is_none()
    }

    /// Turns unscrewed so far (positive = loosened).
    pub fn turns(&self) -> f64 {
        self.angle_rad / TAU
    }

    /// Unwrapped lid angle (rad).
    pub fn angle_rad(&self) -> f64 {
        self.angle_rad
    }

    /// Whether the lid has come off the thread.
    pub fn released(&self) -> bool {
        self.joint.is_none()
    }

    /// Whether the thread is sticking now.
    pub fn sticking(&self) -> bool {
        self.sticking
    }

    pub fn spec(&self) -> &ThreadSpec {
        &self.spec
    }
}

/// Wraps an angle to (-pi, pi].
fn wrap(a: f64) -> f64 {
    let mut a = a % TAU;
    if a > std::f64::consts::PI {
        a -= TAU;
    } else if a <= -std::f64::consts::PI {
        a += TAU;
    }
    a
}
