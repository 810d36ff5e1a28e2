//! The whole cell: the right arm, solved by the kinematics' IK, brings its Shadow hand (the
//! cell URDF's) to the power prototype's hand-object transform on the jar the person holds;
//! the grasp routine closes the simulated fingers until they touch and squeezes, and the hand
//! carries the jar when the person lets go. An open hand in the same place does not.

use ambidex::hand::grasp::{grasp, GraspSet, RoutineConfig};
use ambidex::hand::sim_backend::SimHand;
use ambidex::hand::HandModel;
use ambidex::kinematics::cell::{Cell, Side};
use ambidex::kinematics::ik::{IkConfig, IkSolver, IkStatus, IkTarget, NullSpaceObjective};
use ambidex::sim::script::{run_script, Script};
use ambidex::sim::{Scenario, World};
use nalgebra as na;
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// World, and the right arm's joint targets (rad) for the pre-grasp (palm 6 cm off the jar)
/// and the grasp.
fn cell_at_the_jar() -> (World, Vec<f64>, Vec<f64>) {
    let s = Scenario::parse("camera: {noise_sigma: 0}\n", Path::new("t.yaml")).unwrap();
    let w = World::from_scenario(&s, root()).unwrap();
    let cell = Cell::load(root()).unwrap();
    let proto = GraspSet::load(&root().join("skills/grasps.yaml")).unwrap().get("power").unwrap().clone();
    let jar = w.ground_truth().world_from_jar;
    // The prototype's object (a cylinder, z its axis) on the jar's axis at mid-height.
    let centre = jar * na::Point3::new(0.0, 0.0, 0.5 * s.jar.body_height_m);
    // Palm beside the jar on the robot's right, its face (-y) towards the jar (world +y), its
    // fingers (z) down along the jar's axis, the thumb (x) towards the person (world +x).
    let rot = na::UnitQuaternion::from_rotation_matrix(&na::Rotation3::from_matrix_unchecked(
        na::Matrix3::from_columns(&[na::Vector3::x(), -na::Vector3::y(), -na::Vector3::z()]),
    ));
    let palm_pos = centre.coords - rot * proto.palm_from_object.translation.vector;
    let world_from_palm = na::Isometry3::from_parts(na::Translation3::from(palm_pos), rot);
    // The cell's own URDF model (loaded by `Cell::load`), not a second read of the file.
    let model = &cell.model;
    let palm_from_grasp = model.joints[model.joint_index("right_grasp_joint").unwrap()].parent_from_joint;
    let arm = cell.arm(Side::Right);
    let left_rest = cell.arm(Side::Left).rest_q.clone();
    let pre_palm = na::Translation3::new(0.0, -0.06, 0.0) * world_from_palm;
    // The arm is redundant: pull towards the rest posture in the null space, and take the
    // first solution (over the solver's seeded restarts) that the cell's check passes:
    // within limits, inside the security box, clear of the table, the frame and the other arm.
    let config = IkConfig {
        null_space: vec![
            NullSpaceObjective::RestPosture { q_rest: arm.rest_q.clone(), gain: 0.2 },
            // Elbow out to the side and forward, as a person reaching beside a jar.
            NullSpaceObjective::JointPosition {
                var: arm.elbow_var,
                base_point_m: na::Vector3::new(0.25, -0.65, 0.7),
                gain: 1.0,
            },
        ],
        // Bounded by restarts, not by the clock: the same solution in debug and release.
        timeout: std::time::Duration::from_secs(10),
        max_restarts: 50,
        ..IkConfig::default()
    };
    let mut ik = IkSolver::new(arm.chain.clone(), config);
    for seed in 0..20u64 {
        ik.reseed(seed);
        let solve = |ik: &mut IkSolver, palm: na::Isometry3<f64>, from: &[f64]| {
            let r = ik.solve(&IkTarget::Pose(palm * palm_from_grasp), from).unwrap();
            (r.status == IkStatus::Converged && cell.check(Side::Right, &r.q, &left_rest).is_ok())
                .then_some(r.q)
        };
        let Some(q_pre) = solve(&mut ik, pre_palm, &arm.rest_q) else { continue };
        let Some(q_grasp) = solve(&mut ik, world_from_palm, &q_pre) else { continue };
        println!("seed {seed}: pre-grasp {q_pre:.3?}, grasp {q_grasp:.3?}");
        return (w, q_pre, q_grasp);
    }
    panic!("no feasible IK solution for the power grasp at the hand-over pose");
}

/// Moves the right arm to `q_pre`, then in to `q_grasp`, the hand open.
fn reach(w: &mut World, q_pre: &[f64], q_grasp: &[f64]) {
    w.set_joint_targets("right_arm", q_pre).unwrap();
    let t = w.time_s();
    w.run_until(t + 3.0);
    w.set_joint_targets("right_arm", q_grasp).unwrap();
    let t = w.time_s();
    w.run_until(t + 1.5);
}

fn jar_z(w: &World) -> f64 {
    w.ground_truth().world_from_jar.translation.vector.z
}

#[test]
fn the_arm_brings_the_cell_hand_to_the_jar_and_the_power_grasp_carries_it() {
    let (mut w, q_pre, q_grasp) = cell_at_the_jar();
    reach(&mut w, &q_pre, &q_grasp);
    assert!(w.ground_truth().person_holding);
    let proto = GraspSet::load(&root().join("skills/grasps.yaml")).unwrap().get("power").unwrap().clone();
    let model = HandModel::load(root().join("config/robots/shadow_hand_right.urdf")).unwrap();
    let cfg = RoutineConfig::new(model.max_speed_rad_s);
    let cancel = AtomicBool::new(false);
    let outcome = {
        let mut hand = SimHand::new(&mut w, "right_hand").unwrap();
        let o = grasp(&mut hand, &proto, &cfg, &cancel, &mut |_| {}).unwrap();
        assert!(hand.last_error.is_none(), "{:?}", hand.last_error);
        o
    };
    println!("grasp: {outcome:?}");
    // The grasp touches with three or more fingers and squeezes: every touching finger
    // presses with more than the 1 N that stopped it.
    assert!(outcome.success, "{outcome:?}");
    assert!(outcome.touching.len() >= 3, "{outcome:?}");
    assert!(outcome.touching.iter().all(|c| c.force_n > 1.0), "{outcome:?}");
    assert!(outcome.forces_n.iter().all(|f| f.is_finite() && *f < 40.0), "{outcome:?}");
    // The hand did not fling the jar: the person still holds it within a few centimetres of
    // where it was presented.
    let jar = w.ground_truth().world_from_jar;
    assert!(w.ground_truth().person_holding);
    assert!((jar.translation.vector - na::Vector3::new(0.45, 0.0, 0.20)).norm() < 0.1, "jar at {jar:?}");
    // The person lets go: the hand carries the jar. The compliant fingers give a little as
    // they take its weight, then hold it still, upright.
    let z0 = jar_z(&w);
    w.person_let_go();
    let t = w.time_s();
    w.run_until(t + 1.0);
    let drop_1s = z0 - jar_z(&w);
    w.run_until(t + 2.0);
    let drop_2s = z0 - jar_z(&w);
    let after = w.ground_truth();
    let tilt_deg = after.jar_tilt_deg();
    println!("jar dropped {drop_1s:.4} m after 1 s, {drop_2s:.4} m after 2 s; tilted {tilt_deg:.1} deg");
    assert!(!after.person_holding);
    assert!(drop_2s.abs() < 0.02, "the hand let the jar move {drop_2s} m");
    assert!((drop_2s - drop_1s).abs() < 0.0025, "the jar is still moving: {drop_1s} -> {drop_2s} m");
    assert!(tilt_deg < 15.0, "the jar tipped {tilt_deg} deg in the hand");
}

#[test]
fn an_open_cell_hand_at_the_jar_lets_it_fall() {
    let (mut w, q_pre, q_grasp) = cell_at_the_jar();
    reach(&mut w, &q_pre, &q_grasp);
    let z0 = jar_z(&w);
    w.person_let_go();
    let t = w.time_s();
    w.run_until(t + 1.0);
    let drop = z0 - jar_z(&w);
    assert!(drop > 0.1, "an open hand held the jar (drop {drop} m)");
}

#[test]
fn the_shipped_power_grasp_script_carries_the_jar() {
    // `ambidex sim run config/scenarios/power_grasp.yaml --script
    // config/scenarios/scripts/power_grasp.yaml`: the script's arm postures are this test's
    // IK solutions (to the 3 decimals it prints), so it moves to the prototype's pose.
    let (_, q_pre, q_grasp) = cell_at_the_jar();
    let script = Script::load(&root().join("config/scenarios/scripts/power_grasp.yaml")).unwrap();
    let arm: Vec<&Vec<f64>> = script
        .commands
        .iter()
        .filter(|c| c.group.as_deref() == Some("right_arm"))
        .map(|c| &c.q_rad)
        .collect();
    for (shipped, solved) in arm.iter().zip([&q_pre, &q_grasp]) {
        let off = shipped.iter().zip(solved).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(off < 1.5e-3, "the script's arm posture {shipped:?} is not the IK's {solved:.3?}");
    }
    let s = Scenario::load(&root().join("config/scenarios/power_grasp.yaml")).unwrap();
    let mut w = World::from_scenario(&s, root()).unwrap();
    let report = run_script(&mut w, &script, None, |_, _| {}).unwrap();
    assert!(report.safety_stops.is_empty(), "{:?}", report.safety_stops);
    let at = |t: f64| {
        report.samples.iter().find(|smp| (smp.time_s - t).abs() < 1e-6).unwrap().ground_truth.clone()
    };
    let (late, last) = (at(8.0), at(script.duration_s - script.sample_every_s));
    assert!(!last.person_holding && report.person_let_go_at_s.is_some());
    let jar = last.world_from_jar;
    let tilt_deg = last.jar_tilt_deg();
    println!(
        "jar at {:.4?}, tilted {tilt_deg:.1} deg, {:.1} s after the person let go",
        jar.translation.vector,
        last.time_s - 6.0
    );
    assert!((jar.translation.vector - na::Vector3::new(0.45, 0.0, 0.20)).norm() < 0.05, "jar at {jar:?}");
    assert!(tilt_deg < 10.0, "the jar tipped {tilt_deg} deg");
    let creep = (late.world_from_jar.translation.vector - jar.translation.vector).norm();
    assert!(creep < 0.003, "the jar still moves: {creep} m in the last {} s", last.time_s - late.time_s);
}
