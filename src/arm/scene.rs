//! What the robot server knows of the cell beyond its own arms, as it arrives from the bus: the
//! hands' postures (`hand/<side>/joints`) and the jar and its lid as the vision node sees them
//! (`vision/objects/jar|lid`, camera frame). [`SceneInputs::scene`] turns it into the obstacles
//! that plans and the control loop check against:
//!
//! - the jar body: a capsule on the jar's axis (radius 4.5 cm, from its base to the thread:
//!   the 6.4 x 8.0 cm oval body, 9 cm tall, of `config/objects.yaml`);
//! - the lid: a sphere of 3.6 cm about the lid's centre (its 3.4 cm radius, 2 cm height);
//! - the person's hand: a capsule of 4 cm radius from 6 cm to 30 cm beyond the jar's mid-height
//!   along world +x (the person's side), while no hand of the robot holds the jar.
//!
//! An object is kept where it was last seen when vision loses it (it is still there, hidden).
//! The hand that reaches for an object may touch it, and the rest of its assembly (the jar with
//! its lid), until its arm retracts or reaches for something else; its arm and the other hand
//! may not.

use std::collections::HashMap;

use nalgebra::{Isometry3, Point3, Vector3};

use crate::kinematics::cell::{Cell, Obstacle, ObstacleShape, SceneState, Side};
use crate::kinematics::collision::Capsule;
use crate::kinematics::shadow_hand::{canonical_from_named, N_JOINTS};

/// Height of the lid frame above the jar frame when screwed on (`config/objects.yaml`).
pub const LID_ON_JAR_M: f64 = 0.09;

/// How far from the jar's axis, and from its seat along it, a lid may be seen and still be
/// taken as on the jar (m).
pub const SEATED_WITHIN_M: f64 = 0.01;

/// The lid seen at `lid`, put on the axis of the jar seen at `jar` (turned about the axis as
/// seen, at the height along it it was seen at); `None` when it is not on the jar.
fn lid_on_jar(jar: &Isometry3<f64>, lid: &Isometry3<f64>) -> Option<Isometry3<f64>> {
    let jar_from_lid = jar.inverse() * lid;
    let p = jar_from_lid.translation.vector;
    let axis_tilt = (jar_from_lid.rotation * Vector3::z()).angle(&Vector3::z());
    if p.xy().norm() > SEATED_WITHIN_M || (p.z - LID_ON_JAR_M).abs() > SEATED_WITHIN_M || axis_tilt > 0.2 {
        return None;
    }
    // The lid's turn about the jar's axis: its x axis in the jar's frame, projected.
    let x = jar_from_lid.rotation * Vector3::x();
    let turn = x.y.atan2(x.x);
    Some(
        jar * Isometry3::from_parts(
            nalgebra::Translation3::new(0.0, 0.0, p.z),
            nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), turn),
        ),
    )
}

/// The objects the robot server follows on `vision/objects/<object>`.
pub const SEEN_OBJECTS: [&str; 2] = ["jar", "lid"];

/// The parts that move together: grasping one lets the hand touch all of them.
fn assembly(object: &str) -> &'static [&'static str] {
    match object {
        "jar" | "lid" => &["jar", "lid", "person_hand"],
        _ => &[],
    }
}

/// The latest readings, and what the server's hands are after. Every change counts up
/// [`Self::revision`], so that the scene is rebuilt (and paths checked again) only when it moved.
#[derive(Debug, Clone)]
pub struct SceneInputs {
    world_from_camera: Isometry3<f64>,
    /// Each hand's joints in the Shadow hand's canonical order, as last published.
    hands: [Option<[f64; N_JOINTS]>; 2],
    /// Object -> world pose, when last seen.
    objects: HashMap<String, Isometry3<f64>>,
    /// The object each hand reached for (and may touch).
    grasped: [Option<String>; 2],
    /// The object each side carries (it moves with the arm: no obstacle to any of its links).
    carried: [Option<String>; 2],
    /// Object -> number of sightings so far.
    sightings: HashMap<String, u64>,
    revision: u64,
}

impl SceneInputs {
    pub fn new(world_from_camera: Isometry3<f64>) -> Self {
        SceneInputs {
            world_from_camera,
            hands: [None, None],
            objects: HashMap::new(),
            grasped: [None, None],
            carried: [None, None],
            sightings: HashMap::new(),
            revision: 0,
        }
    }

    /// Counts every change of the inputs.
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// A hand server's joint state (names with or without a side prefix, radians; joints it
    /// does not name are 0).
    pub fn hand_seen(&mut self, side: Side, names: &[String], position_rad: &[f64]) {
        let q = canonical_from_named(names.iter().map(String::as_str).zip(position_rad.iter().copied()));
        if self.hands[side.index()] != Some(q) {
            self.hands[side.index()] = Some(q);
            self.revision += 1;
        }
    }

    /// The hand of `side` reaches for `object` (it may touch it), or for nothing.
    pub fn set_grasped(&mut self, side: Side, object: Option<&str>) {
        self.grasped[side.index()] = object.map(str::to_string);
        self.revision += 1;
    }

    /// The arm of `side` carries `object`, or nothing.
    pub fn set_carried(&mut self, side: Side, object: Option<&str>) {
        self.carried[side.index()] = object.map(str::to_string);
        self.revision += 1;
    }

    /// A sighting of `object` (`camera_from_object`); ignored when not visible.
    pub fn object_seen(&mut self, object: &str, visible: bool, camera_from_object: Isometry3<f64>) {
        if visible {
            self.object_at(object, self.world_from_camera * camera_from_object);
            *self.sightings.entry(object.to_string()).or_default() += 1;
        }
    }

    /// How many times vision has seen `object` so far.
    pub fn sightings(&self, object: &str) -> u64 {
        self.sightings.get(object).copied().unwrap_or(0)
    }

    /// Sets an object's world pose directly (a goal that gives it).
    pub fn object_at(&mut self, object: &str, world_from_object: Isometry3<f64>) {
        self.objects.insert(object.to_string(), world_from_object);
        self.revision += 1;
    }

    /// Moves `object` to `world_from_object`, and the rest of its assembly with it (the lid
    /// with its jar).
    pub fn move_assembly(&mut self, object: &str, world_from_object: Isometry3<f64>) {
        let Some(old) = self.world_pose(object) else {
            self.object_at(object, world_from_object);
            return;
        };
        let delta = world_from_object * old.inverse();
        for part in assembly(object) {
            if let Some(p) = self.objects.get_mut(*part) {
                *p = delta * *p;
            }
        }
        self.object_at(object, world_from_object);
    }

    /// Where `object` was last seen (world); the jar from its lid when only the lid was (the
    /// lid sits `LID_ON_JAR_M` up the jar's axis).
    ///
    /// A lid seen on its jar (within [`SEATED_WITHIN_M`] of the jar's axis at the seat) is put
    /// on the jar's axis, turned as seen about it, at the height along it that it was seen at:
    /// the jar's pose comes from its larger body markers and is several times more precise
    /// than the small lid marker's (a 3 mm lateral error of the lid's alone defeats the
    /// precision grasp).
    pub fn world_pose(&self, object: &str) -> Option<Isometry3<f64>> {
        if object == "lid" {
            if let (Some(lid), Some(jar)) = (self.objects.get("lid"), self.objects.get("jar")) {
                return Some(lid_on_jar(jar, lid).unwrap_or(*lid));
            }
        }
        self.objects.get(object).copied().or_else(|| match object {
            "jar" => {
                self.objects.get("lid").map(|lid| lid * nalgebra::Translation3::new(0.0, 0.0, -LID_ON_JAR_M))
            }
            _ => None,
        })
    }

    /// The scene for the checks: the hands' postures in the cell's hand-joint order and the
    /// objects' shapes, of this revision.
    pub fn scene(&self, cell: &Cell) -> SceneState {
        let mut scene = SceneState { revision: self.revision, ..SceneState::default() };
        for side in Side::BOTH {
            if let Some(q) = &self.hands[side.index()] {
                scene.hand_q[side.index()] = cell.hand_q(side, q);
            }
        }
        let capsule = |pose: &Isometry3<f64>, a: Vector3<f64>, b: Vector3<f64>, radius: f64| {
            ObstacleShape::Capsule(Capsule { a: pose * Point3::from(a), b: pose * Point3::from(b), radius })
        };
        let mut objects = Vec::new();
        if let Some(jar) = self.world_pose("jar").as_ref() {
            objects.push(Obstacle::new(
                "jar",
                capsule(jar, Vector3::new(0.0, 0.0, 0.04), Vector3::new(0.0, 0.0, 0.05), 0.045),
            ));
            let held =
                self.grasped.iter().chain(&self.carried).flatten().any(|o| assembly(o).contains(&"jar"));
            if !held {
                let mid = jar * Point3::new(0.0, 0.0, 0.045);
                objects.push(Obstacle::new(
                    "person_hand",
                    ObstacleShape::Capsule(Capsule {
                        a: mid + Vector3::x() * 0.06,
                        b: mid + Vector3::x() * 0.30,
                        radius: 0.04,
                    }),
                ));
            }
        }
        let lid = self.objects.get("lid").copied().or_else(|| {
            self.objects.get("jar").map(|jar| jar * nalgebra::Translation3::new(0.0, 0.0, LID_ON_JAR_M))
        });
        if let Some(lid) = lid {
            let c = Vector3::new(0.0, 0.0, 0.01);
            objects.push(Obstacle::new("lid", capsule(&lid, c, c, 0.036)));
        }
        for o in &mut objects {
            let part_of =
                |g: &Option<String>| g.as_deref().is_some_and(|g| assembly(g).contains(&o.name.as_str()));
            for side in Side::BOTH {
                o.touchable_by_hand[side.index()] = part_of(&self.grasped[side.index()]);
                o.carried_by[side.index()] = part_of(&self.carried[side.index()]);
            }
        }
        scene.objects = objects;
        scene
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sightings_become_obstacles_in_the_world_and_the_grasping_hand_may_touch_them() {
        let cell = Cell::load(std::path::Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap();
        let camera = Isometry3::translation(1.0, 0.0, 0.5);
        let mut inputs = SceneInputs::new(camera);
        assert!(inputs.scene(&cell).objects.is_empty());
        inputs.object_seen("jar", true, Isometry3::translation(-0.55, 0.0, -0.3));
        inputs.object_seen("lid", false, Isometry3::translation(9.0, 9.0, 9.0));
        let jar = inputs.world_pose("jar").unwrap();
        assert!((jar.translation.vector - Vector3::new(0.45, 0.0, 0.2)).norm() < 1e-12);
        let scene = inputs.scene(&cell);
        let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, ["jar", "person_hand", "lid"]);
        assert!(scene.objects.iter().all(|o| o.touchable_by_hand == [false, false]));
        inputs.set_grasped(Side::Right, Some("lid"));
        let scene = inputs.scene(&cell);
        let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, ["jar", "lid"], "the person's hand is gone once the robot holds the jar");
        assert!(scene.objects.iter().all(|o| o.touchable_by_hand == [true, false]));
        assert!(scene.objects.iter().all(|o| o.carried_by == [false, false]));
        // Carried by the left arm (handed over to it): no obstacle to any of its links.
        inputs.set_carried(Side::Left, Some("jar"));
        let scene = inputs.scene(&cell);
        assert!(scene.objects.iter().all(|o| o.carried_by == [false, true]), "{:?}", scene.objects);
        inputs.set_carried(Side::Left, None);
        // Hand joints by name, into the cell's order; J1 follows J2 in the URDF (mimic).
        inputs.hand_seen(Side::Left, &["lh_FFJ3".to_string(), "THJ1".to_string()], &[0.5, 0.7]);
        let scene = inputs.scene(&cell);
        let names = &cell.arm(Side::Left).hand_joints;
        let at = |j: &str| scene.hand(Side::Left)[names.iter().position(|n| n.ends_with(j)).unwrap()];
        assert_eq!((at("FFJ3"), at("THJ1"), at("MFJ3")), (0.5, 0.7, 0.0));
        assert!(scene.hand(Side::Right).is_empty());
    }

    #[test]
    fn a_lid_seen_on_its_jar_is_put_on_the_jar_axis_and_one_seen_off_it_is_where_it_was_seen() {
        use nalgebra::{Translation3, UnitQuaternion};
        let mut inputs = SceneInputs::new(Isometry3::identity());
        let jar = Isometry3::from_parts(
            Translation3::new(0.45, 0.0, 0.2),
            UnitQuaternion::from_euler_angles(0.02, -0.01, 0.7),
        );
        inputs.object_at("jar", jar);
        // Seen 3 mm off the axis, 1 mm above the seat, tipped 0.8 degrees, turned 0.3 rad.
        let seen = jar
            * Isometry3::from_parts(
                Translation3::new(0.003, 0.0, LID_ON_JAR_M + 0.001),
                UnitQuaternion::from_euler_angles(0.014, 0.0, 0.3),
            );
        inputs.object_at("lid", seen);
        let lid = inputs.world_pose("lid").unwrap();
        let on = jar.inverse() * lid;
        assert!(
            (on.translation.vector - Vector3::new(0.0, 0.0, LID_ON_JAR_M + 0.001)).norm() < 1e-9,
            "{on:?}"
        );
        assert!((on.rotation * Vector3::z()).angle(&Vector3::z()) < 1e-9);
        let x = on.rotation * Vector3::x();
        assert!((x.y.atan2(x.x) - 0.3).abs() < 1e-3, "{x:?}");
        // Off the jar (in the other hand, say): the lid where it was seen.
        let off = jar * Isometry3::translation(0.0, 0.05, LID_ON_JAR_M + 0.04);
        inputs.object_at("lid", off);
        assert_eq!(inputs.world_pose("lid").unwrap(), off);
        // No jar seen: the lid as seen.
        let mut alone = SceneInputs::new(Isometry3::identity());
        alone.object_at("lid", seen);
        assert_eq!(alone.world_pose("lid").unwrap(), seen);
    }
}
