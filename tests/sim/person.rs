//! The person: holds the jar where the scenario says, moves it on the schedule (the
//! "relocated during grasping" case), lets go on the schedule or once the robot grasps it.

use ambidex::sim::{Scenario, World};
use nalgebra as na;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn person_moves_the_jar_on_schedule_and_lets_go() {
    let mut s = Scenario::load(&root().join("config/scenarios/relocated_during_grasping.yaml")).unwrap();
    s.robot.enabled = false;
    let mut w = World::from_scenario(&s, root()).unwrap();
    w.run_until(0.9);
    let start = w.ground_truth().world_from_jar.translation.vector;
    assert!((start - na::Vector3::new(0.45, 0.0, 0.20)).norm() < 0.005, "held at {start}");
    w.run_until(3.0);
    let gt = w.ground_truth();
    let moved = gt.world_from_jar.translation.vector;
    // Target (0.42, 0.08, 0.22), yaw 1.9708; the grip's sag under the jar's weight is ~2 mm.
    assert!((moved - na::Vector3::new(0.42, 0.08, 0.22)).norm() < 0.005, "moved to {moved}");
    let (_, _, yaw) = gt.world_from_jar.rotation.euler_angles();
    assert!((yaw - 1.9708).abs() < 0.02, "yaw {yaw}");
    assert!(gt.person_holding);
    w.run_until(6.6);
    let gt = w.ground_truth();
    assert!(!gt.person_holding);
    // Dropped onto the table (its top is the world's z = 0): upright (base at 0) or tipped
    // over (base centre a half-width above the table).
    let z = gt.world_from_jar.translation.z;
    assert!((-0.005..0.05).contains(&z), "jar at z = {z}");
}

#[test]
fn person_lets_go_once_the_robot_presses_the_jar() {
    let s = Scenario::parse(
        "robot: {enabled: false}\nperson: {let_go_on_grasp_n: 5.0, let_go_after_s: 0.3}",
        Path::new("t.yaml"),
    )
    .unwrap();
    let mut w = World::from_scenario(&s, root()).unwrap();
    // Two probes squeezing the jar body from both sides.
    let jar = w.ground_truth().world_from_jar;
    let b = s.jar.body_semi_axes_m[1];
    let a = w.add_probe("a", Default::default(), &(jar * na::Translation3::new(0.0, -(b + 0.012), 0.05)));
    let c = w.add_probe("c", Default::default(), &(jar * na::Translation3::new(0.0, b + 0.012, 0.05)));
    w.run_until(0.5);
    assert!(w.ground_truth().person_holding, "let go before any grasp");
    w.set_probe_anchor(a, &(jar * na::Translation3::new(0.0, -(b + 0.002), 0.05))).unwrap();
    w.set_probe_anchor(c, &(jar * na::Translation3::new(0.0, b + 0.002, 0.05))).unwrap();
    w.run_until(0.6);
    assert!(w.ground_truth().person_holding, "let go too early");
    w.run_until(1.2);
    assert!(!w.ground_truth().person_holding, "still holding after a 0.3 s grasp");
}

/// A person who lets go over `release_s` opens the hand gradually: the jar sinks as the grip
/// weakens, not all at once, and falls when the grip is gone.
#[test]
fn person_lets_go_over_the_release_time() {
    let s = Scenario::parse(
        "robot: {enabled: false}\nperson: {release_s: 0.6, schedule: [{at_s: 0.5, let_go: true}]}",
        Path::new("t.yaml"),
    )
    .unwrap();
    let mut w = World::from_scenario(&s, root()).unwrap();
    w.run_until(0.5);
    let z0 = w.ground_truth().world_from_jar.translation.z;
    w.run_until(0.7);
    let early = w.ground_truth();
    // A third of the way: the grip still carries the jar (it sags a few millimetres).
    assert!(early.person_holding, "gone after 0.2 s of 0.6");
    assert!(
        z0 - early.world_from_jar.translation.z < 0.01,
        "fell at once: {}",
        early.world_from_jar.translation.z
    );
    w.run_until(1.5);
    let late = w.ground_truth();
    assert!(!late.person_holding, "still holding 1 s after letting go over 0.6 s");
    assert!(
        late.world_from_jar.translation.z < 0.1,
        "the jar did not fall: {}",
        late.world_from_jar.translation.z
    );
    // A negative release time is refused with its field named.
    let e = Scenario::parse("person: {release_s: -1}", Path::new("t.yaml")).unwrap_err().to_string();
    assert!(e.contains("person.release_s"), "{e}");
}
