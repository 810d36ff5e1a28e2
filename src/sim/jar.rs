//! The jar: an oval body (convex hull of an elliptic prism) and a round lid on its thread,
//! with the ArUco markers glued on them.
//!
//! Frames: `jar` (the body) has its origin at the bottom centre, z along the axis towards the
//! lid, x along the ellipse's first half-axis. `lid` has its origin at the lid's centre.

use super::convert::to_pose;
use super::scenario::{JarSpec, MarkerSpec};
use super::thread::Thread;
use rapier3d::prelude::*;

/// Collision group of objects (jar body and lid).
pub const GROUP_OBJECT: Group = Group::GROUP_2;

/// Gap between the seated lid's collider and the body's top (m).
pub const SEAT_GAP_M: f64 = 0.001;

/// Which part a marker is glued on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Part {
    Body,
    Lid,
}

/// A marker on a jar part.
#[derive(Debug, Clone)]
pub struct Marker {
    pub id: u32,
    pub size_m: f64,
    pub part: Part,
    pub part_from_marker: Pose,
}

/// The jar's bodies and thread.
#[derive(Debug)]
pub struct Jar {
    pub spec: JarSpec,
    pub body: RigidBodyHandle,
    pub lid: RigidBodyHandle,
    pub body_collider: ColliderHandle,
    pub lid_collider: ColliderHandle,
    pub thread: Thread,
    pub markers: Vec<Marker>,
}

impl Jar {
    /// Builds the jar seated at `world_from_jar` with `markers` (see [`JarSpec::markers`]);
    /// its bodies' islands run `extra_substeps` more solver substeps than the rest.
    pub fn build(
        world: &mut PhysicsWorld,
        spec: &JarSpec,
        markers: &[MarkerSpec],
        world_from_jar: Pose,
        extra_substeps: usize,
    ) -> Jar {
        let [a, b] = spec.body_semi_axes_m;
        let h = spec.body_height_m;
        let n = 32;
        let mut pts = Vec::with_capacity(2 * n);
        for i in 0..n {
            let t = i as f64 / n as f64 * std::f64::consts::TAU;
            for z in [0.0, h] {
                pts.push(Vector::new((a * t.cos()) as f32, (b * t.sin()) as f32, z as f32));
            }
        }
        let groups = InteractionGroups::new(GROUP_OBJECT, Group::ALL, InteractionTestMode::And);
        let body_col = ColliderBuilder::convex_hull(&pts)
            .expect("an ellipse prism with positive axes has a hull")
            .mass(spec.body_mass_kg as f32)
            .friction(spec.friction as f32)
            .collision_groups(groups);
        // The jar's island (and whatever touches it) gets extra substeps: see
        // `PhysicsSpec::object_solver_iterations`.
        let jar_body = |pose: Pose| {
            RigidBodyBuilder::dynamic()
                .pose(pose)
                .can_sleep(false)
                .additional_solver_iterations(extra_substeps)
        };
        let (body, body_collider) = world.insert(jar_body(world_from_jar), body_col);
        let z_seat = h + 0.5 * spec.lid_height_m;
        let lid_pose = world_from_jar * Pose::translation(0.0, 0.0, z_seat as f32);
        // rapier's cylinders are along y: turn it onto the lid's z. The lid's collider stops
        // SEAT_GAP_M above the body's top when seated, so lid and body never touch while the
        // thread holds the lid (the thread alone carries it and sets its friction) and do
        // touch once it is free. (Disabling joint contacts instead would persist after the
        // thread joint is removed: rapier keeps the filtered contact pair.)
        let lid_col = ColliderBuilder::cylinder(
            (0.5 * (spec.lid_height_m - SEAT_GAP_M)) as f32,
            spec.lid_radius_m as f32,
        )
        .position(Pose::from_parts(
            Vector::new(0.0, 0.0, (0.5 * SEAT_GAP_M) as f32),
            Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2),
        ))
        .mass(spec.lid_mass_kg as f32)
        .friction(spec.friction as f32)
        .collision_groups(groups);
        let (lid, lid_collider) = world.insert(jar_body(lid_pose), lid_col);
        let thread = Thread::new(world, body, lid, spec.thread.clone(), z_seat);
        // Lid marker poses are given from the lid's underside; the lid body sits at its centre.
        let lid_body_from_underside = Pose::translation(0.0, 0.0, (-0.5 * spec.lid_height_m) as f32);
        let markers = markers
            .iter()
            .map(|m: &MarkerSpec| {
                let on_lid = m.on == "lid";
                let pose = to_pose(&m.pose.isometry());
                Marker {
                    id: m.id,
                    size_m: m.size_m,
                    part: if on_lid { Part::Lid } else { Part::Body },
                    part_from_marker: if on_lid { lid_body_from_underside * pose } else { pose },
                }
            })
            .collect();
        Jar { spec: spec.clone(), body, lid, body_collider, lid_collider, thread, markers }
    }

    /// `world_from_marker` of marker `m` now.
    pub fn world_from_marker(&self, world: &PhysicsWorld, m: &Marker) -> Pose {
        let part = match m.part {
            Part::Body => self.body,
            Part::Lid => self.lid,
        };
        *world.bodies[part].position() * m.part_from_marker
    }
}
