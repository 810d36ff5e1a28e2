//! The robot of the cell: two ceiling-mounted PA-10 arms, each with a Shadow hand welded to
//! its flange, as joint groups `right_arm`, `left_arm` (7 joints each, URDF order) and
//! `right_hand`, `left_hand` (24 joints each, canonical Shadow order).
//!
//! The arms' links do not feel gravity: the PA-10's servo controller compensates it, and
//! the stiff position motors stand for its high-gain joint loops; the hands do feel it.
//! Robot links collide with objects and the cell but not with each other (the arm server
//! predicts self- and arm-arm collisions before it moves).

use super::articulation::{Articulation, BaseMode, Gains};
use super::convert::to_pose;
use super::error::SimError;
use super::hand::ShadowHand;
use super::scenario::RobotSpec;
use rapier3d::prelude::*;
use std::path::Path;

/// Motor gains of the PA-10's joints.
pub const ARM_GAINS: Gains = Gains {
    stiffness: 3000.0,
    damping: 120.0,
    default_effort_nm: 100.0,
    density_kg_m3: 700.0,
    gravity_scale: 0.0,
    min_inertia_kg_m2: 0.02,
};

/// A joint group: an arm or a hand.
#[derive(Debug, Clone)]
pub enum JointGroup {
    Arm(Articulation),
    Hand(ShadowHand),
}

impl JointGroup {
    pub fn art(&self) -> &Articulation {
        match self {
            JointGroup::Arm(a) => a,
            JointGroup::Hand(h) => &h.art,
        }
    }

    pub fn art_mut(&mut self) -> &mut Articulation {
        match self {
            JointGroup::Arm(a) => a,
            JointGroup::Hand(h) => &mut h.art,
        }
    }

    pub fn name(&self) -> &str {
        &self.art().group
    }

    /// Sets the group's targets (rad), in the group's order.
    pub fn set_targets(&mut self, q_rad: &[f64]) -> Result<(), SimError> {
        match self {
            JointGroup::Arm(a) => a.set_targets(q_rad),
            JointGroup::Hand(h) => h.set_targets(q_rad),
        }
    }

    /// Joint names, positions, velocities and efforts in the group's order.
    pub fn state(&self) -> JointGroupState {
        let a = self.art();
        let names: Vec<String> = a.joints.iter().map(|j| j.name.clone()).collect();
        let pos: Vec<f64> = a.joints.iter().map(|j| j.position_rad).collect();
        let vel: Vec<f64> = a.joints.iter().map(|j| j.velocity_rad_s).collect();
        let eff = a.efforts_nm();
        match self {
            JointGroup::Arm(_) => JointGroupState {
                group: a.group.clone(),
                names,
                position_rad: pos,
                velocity_rad_s: vel,
                effort_nm: eff,
            },
            JointGroup::Hand(h) => JointGroupState {
                group: a.group.clone(),
                names: h
                    .canonical(&(0..names.len()).collect::<Vec<_>>())
                    .iter()
                    .map(|&i| names[i].clone())
                    .collect(),
                position_rad: h.canonical(&pos),
                velocity_rad_s: h.canonical(&vel),
                effort_nm: h.canonical(&eff),
            },
        }
    }
}

/// Measured state of a joint group.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct JointGroupState {
    pub group: String,
    pub names: Vec<String>,
    pub position_rad: Vec<f64>,
    pub velocity_rad_s: Vec<f64>,
    pub effort_nm: Vec<f64>,
}

/// Builds both arms and hands of `spec`; paths relative to `repo_root`.
pub fn build_robot(
    world: &mut PhysicsWorld,
    spec: &RobotSpec,
    repo_root: &Path,
) -> Result<Vec<JointGroup>, SimError> {
    let mut groups = Vec::new();
    for (side, mount, hand_urdf) in [
        ("right", &spec.right_mount, &spec.right_hand_urdf),
        ("left", &spec.left_mount, &spec.left_hand_urdf),
    ] {
        let mut arm = Articulation::build(
            world,
            &repo_root.join(&spec.arm_urdf),
            &format!("{side}_arm"),
            to_pose(&mount.isometry()),
            BaseMode::Fixed,
            ARM_GAINS,
        )?;
        // Start posture first, so the hand is built on the flange where it will be.
        arm.set_targets_now(world, &spec.arm_start_q_rad).map_err(|e| SimError::Invalid {
            path: repo_root.join(&spec.arm_urdf),
            field: "robot.arm_start_q_rad".into(),
            message: e.to_string(),
        })?;
        let flange = arm.links[&arm.tip_link];
        let world_from_flange = *world.bodies[flange].position();
        let flange_from_hand = to_pose(&spec.flange_from_hand.isometry());
        let hand = ShadowHand::build(
            world,
            &repo_root.join(hand_urdf),
            &format!("{side}_hand"),
            world_from_flange * flange_from_hand,
            BaseMode::Dynamic,
        )?;
        let weld = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
            .local_frame1(flange_from_hand)
            .contacts_enabled(false)
            .build();
        world.insert_impulse_joint(flange, hand.art.root, weld);
        groups.push(JointGroup::Arm(arm));
        groups.push(JointGroup::Hand(hand));
    }
    Ok(groups)
}
