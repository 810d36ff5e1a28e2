//! The robot of the cell, from `config/cell_geometry.yaml` and the cell URDF it names (the
//! files the kinematics read): two ceiling-mounted PA-10 arms, each with a Shadow hand welded
//! to its flange, as joint groups `right_arm`, `left_arm` (7 joints each, URDF order) and
//! `right_hand`, `left_hand` (24 joints each, canonical Shadow order).
//!
//! The arms' links do not feel gravity: the PA-10's servo controller compensates it, and
//! the stiff position motors stand for its high-gain joint loops; the hands do feel it.
//! Robot links collide with objects and the cell but not with each other: the safety
//! controller ([`super::safety`]) keeps the arms clear of each other and of their shoulders.

use super::articulation::{fixed_pose_from_root, load_model, shape_of, Articulation, BaseMode, Gains};
use super::convert::to_pose;
use super::error::SimError;
use super::hand::{ShadowHand, SHADOW_JOINTS};
use super::jar::GROUP_OBJECT;
use super::probe::GROUP_ROBOT;
use super::scenario::RobotSpec;
use super::world::GROUP_CELL;
use crate::kinematics::cell::{CellGeometry, Side};
use crate::kinematics::robot_model::{JointKind, RobotModel};
use rapier3d::prelude::*;
use std::path::{Path, PathBuf};

/// Motor gains of the PA-10's joints.
pub const ARM_GAINS: Gains = Gains {
    stiffness: 3000.0,
    damping: 120.0,
    default_effort_nm: 100.0,
    density_kg_m3: 700.0,
    gravity_scale: 0.0,
    min_inertia_kg_m2: 0.02,
    // The PA-10's joint loops hold their posture under load.
    integral_per_s: 2.0,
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
                // The canonical names without the URDF's side prefix: the group names the hand.
                names: SHADOW_JOINTS.iter().map(|n| n.to_string()).collect(),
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

/// The cell of `spec.cell`: its geometry file and the URDF that file names.
pub struct CellModel {
    pub geometry_path: PathBuf,
    pub geometry: CellGeometry,
    pub urdf_path: PathBuf,
    pub model: RobotModel,
}

impl CellModel {
    /// Reads the cell geometry and its URDF (paths relative to `repo_root`).
    pub fn load(spec: &RobotSpec, repo_root: &Path) -> Result<CellModel, SimError> {
        let geometry_path = repo_root.join(&spec.cell);
        let text = std::fs::read_to_string(&geometry_path)
            .map_err(|source| SimError::Io { path: geometry_path.clone(), source })?;
        let geometry: CellGeometry =
            serde_yaml::from_str(&text).map_err(|e| SimError::from_yaml(&geometry_path, &e))?;
        let urdf_path = repo_root.join(&geometry.urdf);
        let model = load_model(&urdf_path)?;
        Ok(CellModel { geometry_path, geometry, urdf_path, model })
    }

    fn link(&self, name: &str, field: &str) -> Result<usize, SimError> {
        self.model.link_index(name).map_err(|_| {
            SimError::invalid(
                &self.geometry_path,
                field,
                format!("link `{name}` is not in {}", self.urdf_path.display()),
            )
        })
    }

    /// Base links of both arms.
    fn arm_bases(&self) -> Result<Vec<usize>, SimError> {
        let a = &self.geometry.arms;
        Ok(vec![
            self.link(&a.right.base_link, "arms.right.base_link")?,
            self.link(&a.left.base_link, "arms.left.base_link")?,
        ])
    }
}

/// Collision group of the static cell (table, frame bars).
fn cell_groups() -> InteractionGroups {
    InteractionGroups::new(GROUP_CELL, GROUP_OBJECT | GROUP_ROBOT, InteractionTestMode::And)
}

/// The static cell: every link of the cell URDF that fixed joints attach to the world (table,
/// frame), except the arms' bases, as fixed bodies.
pub fn build_static_cell(world: &mut PhysicsWorld, cell: &CellModel) -> Result<(), SimError> {
    let bases = cell.arm_bases()?;
    for (i, link) in cell.model.links.iter().enumerate() {
        if bases.contains(&i) || link.collisions.is_empty() {
            continue;
        }
        let path = cell.model.joints_from_root(i);
        if path.iter().any(|&j| cell.model.joints[j].kind != JointKind::Fixed)
            || path.iter().any(|&j| bases.contains(&cell.model.joints[j].parent_link))
        {
            continue;
        }
        let pose = fixed_pose_from_root(&cell.model, &cell.urdf_path, i)?;
        let h = world.insert_body(RigidBodyBuilder::fixed().pose(pose));
        for c in &link.collisions {
            if let Some((shape, offset)) = shape_of(&c.shape) {
                let col = ColliderBuilder::new(shape)
                    .position(to_pose(&c.link_from_shape) * offset)
                    .friction(0.8)
                    .collision_groups(cell_groups());
                world.colliders.insert_with_parent(col, h, &mut world.bodies);
            }
        }
    }
    Ok(())
}

/// Builds both arms and hands of the cell: each arm from its base link (on its mount) to its
/// flange, each hand from the link its flange carries; the hand is welded to the flange as the
/// URDF's mount joint says.
pub fn build_robot(
    world: &mut PhysicsWorld,
    spec: &RobotSpec,
    cell: &CellModel,
) -> Result<Vec<JointGroup>, SimError> {
    let mut groups = Vec::new();
    let m = &cell.model;
    for (side, g) in [(Side::Right, &cell.geometry.arms.right), (Side::Left, &cell.geometry.arms.left)] {
        // The field paths of `config/cell_geometry.yaml`, for errors.
        let field = |name: &str| format!("arms.{}.{name}", side.name());
        let base = cell.link(&g.base_link, &field("base_link"))?;
        let flange = cell.link(&g.flange_link, &field("flange_link"))?;
        let mounts = &m.links[flange].child_joints;
        let [mount] = mounts.as_slice() else {
            return Err(SimError::invalid(
                &cell.geometry_path,
                &field("flange_link"),
                format!(
                    "flange `{}` must carry exactly one hand (one child joint), has {}",
                    g.flange_link,
                    mounts.len()
                ),
            ));
        };
        let mount = &m.joints[*mount];
        let hand_root = mount.child_link;
        let world_from_base = fixed_pose_from_root(m, &cell.urdf_path, base)?;
        let mut arm = Articulation::build_subtree(
            world,
            m,
            &cell.urdf_path,
            base,
            &[hand_root],
            side.arm_group(),
            world_from_base,
            BaseMode::Fixed,
            ARM_GAINS,
        )?;
        if arm.joints.len() != g.rest_q_rad.len() {
            return Err(SimError::invalid(
                &cell.geometry_path,
                &field("rest_q_rad"),
                format!("{} values for an arm of {} joints", g.rest_q_rad.len(), arm.joints.len()),
            ));
        }
        // Start posture first, so the hand is built on the flange where it will be.
        let start = spec.arm_start_q_rad.as_deref().unwrap_or(&g.rest_q_rad);
        arm.set_targets_now(world, start)
            .map_err(|e| SimError::invalid(&cell.geometry_path, "robot.arm_start_q_rad", e.to_string()))?;
        let flange_h = arm.links[&g.flange_link];
        let world_from_flange = *world.bodies[flange_h].position();
        let flange_from_hand = to_pose(&mount.parent_from_joint);
        let hand = ShadowHand::build_subtree(
            world,
            m,
            &cell.urdf_path,
            hand_root,
            side.hand_group(),
            world_from_flange * flange_from_hand,
            BaseMode::Dynamic,
        )?;
        let weld = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
            .local_frame1(flange_from_hand)
            .contacts_enabled(false)
            .build();
        world.insert_impulse_joint(flange_h, hand.art.root, weld);
        groups.push(JointGroup::Arm(arm));
        groups.push(JointGroup::Hand(hand));
    }
    Ok(groups)
}
