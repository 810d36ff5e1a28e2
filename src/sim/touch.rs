//! Touch: per-fingertip contact force read from the contact graph, as the Shadow hand's
//! fingertip sensors give it.
//!
//! The force on a fingertip is the sum over its contact pairs of the normal impulse the solver
//! applied in the last step divided by the step (friction is not sensed, as with the real
//! pressure sensors). World frame, newtons, acting on the fingertip.

use rapier3d::prelude::*;
use serde::Serialize;

/// The contact force on one fingertip.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FingertipForce {
    /// `<group>/<distal link>`, e.g. `right_hand/FFdistal`, or a probe's name.
    pub name: String,
    /// Net normal contact force on the fingertip, world frame (N).
    pub force_world_n: [f64; 3],
    /// Sum of the contact normal force magnitudes (N): what a pressure sensor reads.
    pub pressure_n: f64,
    /// Whether the fingertip touches the jar body or lid.
    pub touches_object: bool,
}

/// Reads the fingertip forces of `tips` (name, colliders) after a step of length `dt_s`.
/// `objects` are the colliders counted as the object for `touches_object`.
pub fn fingertip_forces(
    world: &PhysicsWorld,
    tips: &[(String, Vec<ColliderHandle>)],
    objects: &[ColliderHandle],
    dt_s: f64,
) -> Vec<FingertipForce> {
    tips.iter()
        .map(|(name, tip_colliders)| {
            let mut f = Vector::ZERO;
            let mut pressure = 0.0f64;
            let mut touches = false;
            for tip in tip_colliders {
                for pair in world.contact_pairs_with(*tip) {
                    if !pair.has_any_active_contact() {
                        continue;
                    }
                    let imp = pair.total_impulse();
                    // The manifold normal points out of collider1: collider2 is pushed along it.
                    let on_tip = if pair.collider1 == *tip { -imp } else { imp };
                    f += on_tip;
                    pressure += pair.total_impulse_magnitude() as f64 / dt_s;
                    let other = if pair.collider1 == *tip { pair.collider2 } else { pair.collider1 };
                    if objects.contains(&other) && pair.total_impulse_magnitude() > 0.0 {
                        touches = true;
                    }
                }
            }
            let f = f / dt_s as f32;
            FingertipForce {
                name: name.clone(),
                force_world_n: [f.x as f64, f.y as f64, f.z as f64],
                pressure_n: pressure,
                touches_object: touches,
            }
        })
        .collect()
}
