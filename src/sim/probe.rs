//! Fingertip probes: a minimal kinematic finger rig for physics tests and for users checking
//! contact behaviour before a hand exists.
//!
//! A probe is a ball-shaped fingertip (dynamic, weightless) tied to a kinematic anchor by a
//! stiff-but-bounded translational spring (position motors with a force cap) with its rotation
//! locked. Script the anchor; the tip follows it until it meets something, then presses with a
//! force bounded by the cap, as a compliant position-controlled finger does.

use super::jar::GROUP_OBJECT;
use rapier3d::prelude::*;

/// Collision group of the robot's links and probes.
pub const GROUP_ROBOT: Group = Group::GROUP_1;

/// Settings of one probe.
#[derive(Debug, Clone, Copy)]
pub struct ProbeSpec {
    pub radius_m: f64,
    pub stiffness_n_per_m: f64,
    pub max_force_n: f64,
    pub friction: f64,
}

impl Default for ProbeSpec {
    fn default() -> Self {
        ProbeSpec { radius_m: 0.008, stiffness_n_per_m: 800.0, max_force_n: 10.0, friction: 1.0 }
    }
}

/// A probe in the world.
#[derive(Debug, Clone)]
pub struct Probe {
    pub name: String,
    pub anchor: RigidBodyHandle,
    pub tip: RigidBodyHandle,
    pub tip_collider: ColliderHandle,
}

impl Probe {
    /// Adds a probe whose anchor (and tip) start at `world_from_anchor`.
    pub fn insert(world: &mut PhysicsWorld, name: &str, spec: ProbeSpec, world_from_anchor: Pose) -> Probe {
        let anchor = world.insert_body(RigidBodyBuilder::kinematic_position_based().pose(world_from_anchor));
        let groups = InteractionGroups::new(GROUP_ROBOT, GROUP_OBJECT, InteractionTestMode::And);
        let (tip, tip_collider) = world.insert(
            RigidBodyBuilder::dynamic().pose(world_from_anchor).gravity_scale(0.0).can_sleep(false),
            ColliderBuilder::ball(spec.radius_m as f32)
                .mass(0.02)
                .friction(spec.friction as f32)
                .collision_groups(groups),
        );
        let k = spec.stiffness_n_per_m as f32;
        let c = 2.0 * (k * 0.02).sqrt();
        let mut b = GenericJointBuilder::new(JointAxesMask::ANG_AXES).contacts_enabled(false);
        for axis in [JointAxis::LinX, JointAxis::LinY, JointAxis::LinZ] {
            b = b
                .motor_model(axis, MotorModel::ForceBased)
                .motor_position(axis, 0.0, k, c)
                .motor_max_force(axis, spec.max_force_n as f32);
        }
        world.insert_impulse_joint(anchor, tip, b.build());
        Probe { name: name.to_string(), anchor, tip, tip_collider }
    }
}
