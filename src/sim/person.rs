//! The person who presents the jar: a kinematic hand joined to the jar by a compliant grip.
//!
//! The grip is a 6-DoF joint whose six axes are position motors (spring-dampers) with a force
//! cap, so the person holds the jar where the scenario says, yields when the robot pulls, and
//! can be outpulled. Moving the jar moves the kinematic hand along a straight line (slerp for
//! the rotation) over the event's duration. Letting go removes the joint.

use super::convert::to_pose;
use super::scenario::{PersonEvent, PersonSpec};
use rapier3d::prelude::*;

/// Where a move goes and when.
#[derive(Debug, Clone)]
struct Move {
    start_s: f64,
    duration_s: f64,
    from: Pose,
    to: Pose,
}

/// The person's state.
#[derive(Debug)]
pub struct Person {
    spec: PersonSpec,
    hand: RigidBodyHandle,
    grip: Option<ImpulseJointHandle>,
    /// `jar_from_grip`: the grip acts at the jar's mid-height so its springs do not couple.
    jar_from_grip: Pose,
    /// `world_from_grip` the kinematic hand is at now.
    world_from_grip: Pose,
    next_event: usize,
    active_move: Option<Move>,
    /// Time the robot has pressed the jar with at least `let_go_on_grasp_n` (s).
    grasped_for_s: f64,
    let_go_at_s: Option<f64>,
    /// The grip's force caps, per axis, at full strength (N, N m).
    grip_caps: [(JointAxis, f32); 6],
}

impl Person {
    /// The person holding the jar `body` at `world_from_jar`.
    pub fn new(
        world: &mut PhysicsWorld,
        spec: &PersonSpec,
        body: RigidBodyHandle,
        world_from_jar: Pose,
        jar_height_m: f64,
    ) -> Person {
        let jar_from_grip = Pose::translation(0.0, 0.0, (0.5 * jar_height_m) as f32);
        let world_from_grip = world_from_jar * jar_from_grip;
        let hand = world.insert_body(RigidBodyBuilder::kinematic_position_based().pose(world_from_grip));
        let mut b = GenericJointBuilder::new(JointAxesMask::empty())
            .local_frame1(Pose::identity())
            .local_frame2(jar_from_grip)
            .contacts_enabled(false);
        let k_lin = spec.grip_stiffness_n_per_m as f32;
        let k_ang = spec.grip_stiffness_nm_per_rad as f32;
        let f_lin = spec.grip_max_force_n as f32;
        // A hand of ~10 cm: the torque cap is the force cap times 5 cm.
        let f_ang = f_lin * 0.05;
        let axes = [
            (JointAxis::LinX, k_lin, f_lin),
            (JointAxis::LinY, k_lin, f_lin),
            (JointAxis::LinZ, k_lin, f_lin),
            (JointAxis::AngX, k_ang, f_ang),
            (JointAxis::AngY, k_ang, f_ang),
            (JointAxis::AngZ, k_ang, f_ang),
        ];
        for (axis, k, f) in axes {
            // Critically damped for a ~0.4 kg jar.
            let c = 2.0 * (k * 0.4).sqrt();
            b = b
                .motor_model(axis, MotorModel::ForceBased)
                .motor_position(axis, 0.0, k, c)
                .motor_max_force(axis, f);
        }
        let grip = world.insert_impulse_joint(hand, body, b.build());
        Person {
            spec: spec.clone(),
            hand,
            grip: Some(grip),
            jar_from_grip,
            world_from_grip,
            next_event: 0,
            active_move: None,
            grasped_for_s: 0.0,
            let_go_at_s: None,
            grip_caps: axes.map(|(a, _, f)| (a, f)),
        }
    }

    /// Advances the schedule to `time_s`; `robot_press_n` is the total fingertip force on the
    /// jar (body and lid) now.
    pub fn update(&mut self, world: &mut PhysicsWorld, time_s: f64, dt_s: f64, robot_press_n: f64) {
        while let Some(ev) = self.spec.schedule.get(self.next_event).cloned() {
            if ev.at_s > time_s {
                break;
            }
            self.start_event(world, &ev, time_s);
            self.next_event += 1;
        }
        if let Some(threshold) = self.spec.let_go_on_grasp_n {
            if robot_press_n >= threshold {
                self.grasped_for_s += dt_s;
            } else {
                self.grasped_for_s = 0.0;
            }
            if self.grasped_for_s >= self.spec.let_go_after_s {
                self.let_go(world, time_s);
            }
        }
        if let (Some(h), Some(from_s)) = (self.grip, self.let_go_at_s) {
            // Letting go over `release_s`: the grip's strength fades to nothing.
            let left = 1.0 - (time_s - from_s) / self.spec.release_s.max(1e-9);
            if left <= 0.0 {
                world.remove_impulse_joint(h);
                self.grip = None;
            } else if let Some(j) = world.impulse_joints.get_mut(h, true) {
                for (axis, f) in self.grip_caps {
                    j.data.set_motor_max_force(axis, f * left as f32);
                }
            }
        }
        if let Some(m) = &self.active_move {
            let s =
                if m.duration_s <= 0.0 { 1.0 } else { ((time_s - m.start_s) / m.duration_s).clamp(0.0, 1.0) };
            // Smooth start and stop, as a person moves.
            let s = (3.0 * s * s - 2.0 * s * s * s) as f32;
            self.world_from_grip = Pose::from_parts(
                m.from.translation.lerp(m.to.translation, s),
                m.from.rotation.slerp(m.to.rotation, s),
            );
            if s >= 1.0 {
                self.active_move = None;
            }
        }
        world.bodies[self.hand].set_next_kinematic_position(self.world_from_grip);
    }

    fn start_event(&mut self, world: &mut PhysicsWorld, ev: &PersonEvent, time_s: f64) {
        if let Some(to) = &ev.move_to {
            self.active_move = Some(Move {
                start_s: time_s,
                duration_s: ev.duration_s,
                from: self.world_from_grip,
                to: to_pose(&to.isometry()) * self.jar_from_grip,
            });
        }
        if ev.let_go {
            self.let_go(world, time_s);
        }
    }

    /// Lets go of the jar now.
    /// Lets go of the jar: at once, or over `release_s` (the grip fades from the next step).
    pub fn let_go(&mut self, world: &mut PhysicsWorld, time_s: f64) {
        if self.let_go_at_s.is_some() {
            return;
        }
        if let Some(h) = self.grip {
            self.let_go_at_s = Some(time_s);
            if self.spec.release_s <= 0.0 {
                world.remove_impulse_joint(h);
                self.grip = None;
            }
        }
    }

    /// Whether the person still holds the jar (while letting go too).
    pub fn holding(&self) -> bool {
        self.grip.is_some()
    }

    /// When the person began to let go, if they did.
    pub fn let_go_at_s(&self) -> Option<f64> {
        self.let_go_at_s
    }
}
