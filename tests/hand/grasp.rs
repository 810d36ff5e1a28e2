//! The Shadow hand as compliant position-controlled impulse joints: a power grasp closing on
//! the jar body holds it against gravity when the person lets go, an open hand does not, and
//! a posture commanded deep inside the object gives bounded forces.

use ambidex::hand::sim_backend::add_hand_at_palm;
use ambidex::sim::{Scenario, World};
use nalgebra as na;
use std::path::Path;

fn world_with_hand() -> World {
    let s =
        Scenario::parse("robot: {enabled: false}\ncamera: {noise_sigma: 0}\n", Path::new("t.yaml")).unwrap();
    let mut w = World::from_scenario(&s, Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap();
    let gt = w.ground_truth();
    let jar = gt.world_from_jar;
    let b = s.jar.body_semi_axes_m[1];
    // Palm across the jar: palm x along the jar axis (world z), fingers along world +x,
    // palm normal (-y of the palm) towards the jar (world +y); the knuckle line over the
    // jar's axis, the palm's face (from the URDF's palm box) 11 mm off the jar's -y face
    // (room for the thumb).
    let rot = na::Rotation3::from_matrix_unchecked(na::Matrix3::from_columns(&[
        na::Vector3::z(),
        -na::Vector3::y(),
        na::Vector3::x(),
    ]));
    let palm_centre = jar.translation.vector
        + na::Vector3::new(-0.095, -(b + palm_face_depth_m() + 0.011), 0.5 * s.jar.body_height_m - 0.015);
    let world_from_palm = na::Isometry3::from_parts(
        na::Translation3::from(palm_centre),
        na::UnitQuaternion::from_rotation_matrix(&rot),
    );
    add_hand_at_palm(&mut w, "test_hand", Path::new(HAND), &world_from_palm).unwrap();
    w
}

/// Depth of the palm's inner face below the palm origin (m), from the palm's box.
fn palm_face_depth_m() -> f64 {
    let robot = urdf_rs::read_file(Path::new(env!("CARGO_MANIFEST_DIR")).join(HAND)).unwrap();
    let palm = robot.links.iter().find(|l| l.name.ends_with("palm")).unwrap();
    palm.collision
        .iter()
        .filter_map(|c| match &c.geometry {
            urdf_rs::Geometry::Box { size } => Some(0.5 * size.0[1] - c.origin.xyz.0[1]),
            _ => None,
        })
        .fold(0.0, f64::max)
}

/// The simulation's own Shadow hand fixture (see its header); the power grasp is placed for
/// its geometry.
const HAND: &str = "config/robots/sim_fixtures/shadow_hand_right.urdf";

fn power_posture(flex_rad: f64) -> Vec<f64> {
    let mut q = vec![0.0; 24];
    for (j3, j2, j1) in [(3, 4, 5), (7, 8, 9), (11, 12, 13), (16, 17, 18)] {
        q[j3] = flex_rad;
        q[j2] = flex_rad;
        q[j1] = flex_rad;
    }
    // Thumb across the palm, opposing the fingers.
    q[20] = 1.1; // THJ4
    q[23] = 0.6; // THJ1
    q
}

fn jar_z(w: &World) -> f64 {
    w.ground_truth().world_from_jar.translation.vector.z
}

#[test]
fn power_grasp_holds_the_jar_when_the_person_lets_go() {
    let mut w = world_with_hand();
    w.run_until(0.2);
    w.set_joint_targets("test_hand", &power_posture(1.4)).unwrap();
    w.run_until(1.2);
    let forces = w.fingertip_forces().to_vec();
    let touching = forces.iter().filter(|f| f.touches_object).count();
    let total: f64 = forces.iter().map(|f| f.pressure_n).sum();
    let max = forces.iter().map(|f| f.pressure_n).fold(0.0, f64::max);
    println!("fingertips touching {touching}, total {total:.2} N, max {max:.2} N: {forces:?}");
    assert!(touching >= 3, "only {touching} fingertips touch the jar");
    // Compliance: commanded well inside the jar, the fingertips press with bounded force.
    assert!(max < 40.0, "fingertip force {max} N");
    let z0 = jar_z(&w);
    w.person_let_go();
    w.run_until(1.7);
    let drop_half = z0 - jar_z(&w);
    w.run_until(2.2);
    let drop = z0 - jar_z(&w);
    println!("jar dropped {drop_half:.4} m after 0.5 s and {drop:.4} m after 1 s once the person let go");
    // The compliant fingers give a little as they take the weight, then hold: the jar
    // settles within 2 cm and no longer moves (< 5 mm/s) in the second half-second.
    assert!(drop < 0.02, "the grasp let the jar slip {drop} m");
    assert!((drop - drop_half).abs() < 0.0025, "the jar is still slipping: {drop_half} -> {drop} m");
    let js = w.joint_states();
    let hand = js.iter().find(|g| g.group == "test_hand").unwrap();
    assert_eq!(hand.names.len(), 24);
    assert!(hand.position_rad.iter().all(|q| q.is_finite()));
}

#[test]
fn open_hand_does_not_hold_the_jar() {
    let mut w = world_with_hand();
    w.run_until(0.2);
    let z0 = jar_z(&w);
    w.person_let_go();
    w.run_until(1.2);
    let drop = z0 - jar_z(&w);
    assert!(drop > 0.1, "an open hand held the jar (drop {drop} m)");
}
