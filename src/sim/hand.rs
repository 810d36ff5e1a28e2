//! The Shadow Dexterous Hand: 24 joints in the canonical order, the J1/J2 tendon coupling,
//! its compliance and its fingertips.
//!
//! Commands and states use the canonical order WRJ2, WRJ1, FFJ4..FFJ1, MFJ4..MFJ1,
//! RFJ4..RFJ1, LFJ5..LFJ1, THJ5..THJ1 (radians), whatever order the URDF lists them in.
//! Coupling: J1 and J2 of each finger are pulled by one tendon pair ("J0" = J1 + J2) with
//! J1 <= J2; a command with J1 > J2 is redistributed to J1 = J2 = (J1 + J2) / 2, keeping J0.
//! Compliance: the joint motors are springs with a torque cap (see [`super::articulation`]),
//! which is what makes a posture commanded inside an object press with a bounded force.

use super::articulation::{Articulation, BaseMode, Gains};
use super::error::SimError;
use crate::kinematics::robot_model::RobotModel;
use rapier3d::prelude::*;
use std::path::Path;

/// Joint names in the canonical order (one home: [`crate::kinematics::shadow_hand`]).
pub use crate::kinematics::shadow_hand::JOINT_NAMES as SHADOW_JOINTS;

/// Motor gains of the hand's joints: soft, like the tendon-driven real hand.
pub const HAND_GAINS: Gains = Gains {
    stiffness: 1.5,
    damping: 0.02,
    default_effort_nm: 0.6,
    density_kg_m3: 1000.0,
    gravity_scale: 1.0,
    min_inertia_kg_m2: 2.0e-5,
    integral_per_s: 0.0,
};

/// Least position gain of the two wrist joints (N m/rad): a 0.5 kg hand sags ~0.04 rad.
pub const WRIST_STIFFNESS_NM_PER_RAD: f64 = 12.5;
/// Least velocity gain of the wrist joints (N m s/rad).
pub const WRIST_DAMPING_NMS_PER_RAD: f64 = 0.17;
/// Integral action of the wrist servos (1/s): they hold the hand's posture under its weight.
pub const WRIST_INTEGRAL_PER_S: f64 = 1.0;

/// A Shadow hand in the world.
#[derive(Debug, Clone)]
pub struct ShadowHand {
    pub art: Articulation,
    /// `order[i]` = index in `art.joints` of canonical joint i.
    order: Vec<usize>,
    /// (link name, colliders) of the five distal links.
    pub fingertips: Vec<(String, Vec<ColliderHandle>)>,
}

impl ShadowHand {
    /// Builds the hand of `urdf_path` with its root link at `world_from_root`.
    pub fn build(
        world: &mut PhysicsWorld,
        urdf_path: &Path,
        group: &str,
        world_from_root: Pose,
        base: BaseMode,
    ) -> Result<ShadowHand, SimError> {
        let art = Articulation::build(world, urdf_path, group, world_from_root, base, HAND_GAINS)?;
        ShadowHand::from_articulation(art, urdf_path)
    }

    /// Builds the hand whose forearm is link `root` of `model` (a hand of the cell URDF),
    /// with that link at `world_from_root`.
    pub fn build_subtree(
        world: &mut PhysicsWorld,
        model: &RobotModel,
        urdf_path: &Path,
        root: usize,
        group: &str,
        world_from_root: Pose,
        base: BaseMode,
    ) -> Result<ShadowHand, SimError> {
        let art = Articulation::build_subtree(
            world,
            model,
            urdf_path,
            root,
            &[],
            group,
            world_from_root,
            base,
            HAND_GAINS,
        )?;
        ShadowHand::from_articulation(art, urdf_path)
    }

    /// Finds the 24 Shadow joints and the five fingertips of a built articulation.
    fn from_articulation(mut art: Articulation, urdf_path: &Path) -> Result<ShadowHand, SimError> {
        let group = art.group.clone();
        // The wrist is a stiff position servo on the real hand, not a tendon-compliant finger
        // joint: it must hold the hand against gravity whatever effort the URDF states.
        for j in art.joints.iter_mut().filter(|j| j.name.ends_with("WRJ1") || j.name.ends_with("WRJ2")) {
            j.stiffness = j.stiffness.max(WRIST_STIFFNESS_NM_PER_RAD);
            j.damping = j.damping.max(WRIST_DAMPING_NMS_PER_RAD);
            j.integral_per_s = WRIST_INTEGRAL_PER_S;
        }
        let mut order = Vec::with_capacity(24);
        for name in SHADOW_JOINTS {
            let found: Vec<usize> = art
                .joints
                .iter()
                .enumerate()
                .filter(|(_, j)| j.name == name || j.name.ends_with(&format!("_{name}")))
                .map(|(i, _)| i)
                .collect();
            match found.as_slice() {
                [i] => order.push(*i),
                [] => {
                    return Err(SimError::Urdf {
                        path: urdf_path.to_path_buf(),
                        message: format!(
                        "Shadow hand joint `{name}` not found (revolute joint named `{name}` or `*_{name}`)"
                    ),
                    })
                }
                _ => {
                    return Err(SimError::Urdf {
                        path: urdf_path.to_path_buf(),
                        message: format!("Shadow hand joint `{name}` is ambiguous"),
                    })
                }
            }
        }
        let mut fingertips: Vec<(String, Vec<ColliderHandle>)> = art
            .link_colliders
            .iter()
            .filter(|(n, c)| n.ends_with("distal") && !c.is_empty())
            // `<group>/<link>`: both hands of the cell have the same link names.
            .map(|(n, c)| (format!("{group}/{n}"), c.clone()))
            .collect();
        fingertips.sort_by(|a, b| a.0.cmp(&b.0));
        if fingertips.len() != 5 {
            return Err(SimError::Urdf {
                path: urdf_path.to_path_buf(),
                message: format!(
                    "expected 5 `*distal` links with collision shapes, found {}",
                    fingertips.len()
                ),
            });
        }
        Ok(ShadowHand { art, order, fingertips })
    }

    /// Sets the 24 joint targets (canonical order, rad), applying the J1/J2 coupling.
    pub fn set_targets(&mut self, q_rad: &[f64]) -> Result<(), SimError> {
        if q_rad.len() != 24 {
            return Err(SimError::Command(format!(
                "group `{}`: a Shadow hand takes 24 targets, got {}",
                self.art.group,
                q_rad.len()
            )));
        }
        let coupled = couple(q_rad);
        let mut art_q = vec![0.0; 24];
        for (i, &k) in self.order.iter().enumerate() {
            art_q[k] = coupled[i];
        }
        self.art.set_targets(&art_q)
    }

    /// Checks a canonical 24-vector without applying it.
    pub fn set_targets_check(&self, q_rad: &[f64]) -> Result<(), SimError> {
        if q_rad.len() != 24 || q_rad.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Command(format!(
                "group `{}`: a Shadow hand takes 24 finite targets, got {}",
                self.art.group,
                q_rad.len()
            )));
        }
        Ok(())
    }

    /// `order()[i]` = index in the articulation of canonical joint i.
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// Values of the articulation's joints in canonical order.
    pub fn canonical<T: Copy>(&self, art_values: &[T]) -> Vec<T> {
        self.order.iter().map(|&k| art_values[k]).collect()
    }
}

/// Applies the J1 <= J2 tendon coupling to a canonical 24-vector.
pub fn couple(q_rad: &[f64]) -> Vec<f64> {
    let mut q = q_rad.to_vec();
    crate::kinematics::shadow_hand::couple(&mut q);
    q
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coupling_keeps_j0_and_orders_j1_below_j2() {
        let mut q = vec![0.0; 24];
        q[4] = 0.2; // FFJ2
        q[5] = 0.8; // FFJ1
        q[8] = 0.9;
        q[9] = 0.3;
        let c = couple(&q);
        assert!((c[4] - 0.5).abs() < 1e-12 && (c[5] - 0.5).abs() < 1e-12);
        assert_eq!((c[8], c[9]), (0.9, 0.3));
    }
}
