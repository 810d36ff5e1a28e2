//! The simulator's safety controller checks an arm against the other hand with its fingers where
//! they are: a closed hand's fingers are not taken for stretched out.

use ambidex::kinematics::cell::{Cell, Infeasible, Side};
use ambidex::kinematics::{IkConfig, IkSolver, IkStatus, IkTarget};
use ambidex::sim::safety::SafetyGuard;
use ambidex::sim::{Scenario, World};
use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};
use std::path::Path;
use std::time::Duration;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The right palm is laid against where the left index fingertip is when the left hand is flat;
/// the left hand then closes into a fist. The guard that takes hands for open refuses that right
/// arm posture (the stretched finger would be inside the right palm); the world's guard, which
/// sees the fist, takes it.
#[test]
fn the_guard_sees_a_closed_hand_closed() {
    let s = Scenario::load(&root().join("config/scenarios/handover.yaml")).unwrap();
    let mut w = World::from_scenario(&s, root()).unwrap();
    w.run_until(0.2);
    let cell = Cell::load(root()).unwrap();
    let counted = || IkConfig { timeout: Duration::from_secs(600), max_restarts: 50, ..IkConfig::default() };
    // The left hand flat above the table in front of the robot, its fingers pointing right
    // (-y), the palm down.
    let left = cell.arm(Side::Left);
    let palm_down_pointing_right = Rotation3::from_basis_unchecked(&[
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(0.0, -1.0, 0.0),
    ]);
    let world_from_left_palm = Isometry3::from_parts(
        Translation3::new(0.40, 0.16, 0.30),
        UnitQuaternion::from_rotation_matrix(&palm_down_pointing_right),
    );
    let r = IkSolver::new(left.chain.clone(), counted())
        .solve(&IkTarget::Pose(world_from_left_palm * cell.palm_from_grasp(Side::Left)), &left.rest_q)
        .unwrap();
    assert_eq!(r.status, IkStatus::Converged, "the left arm does not reach its test posture");
    let left_q = r.q;
    w.set_joint_targets("left_arm", &left_q).unwrap();
    w.run_until(6.0);
    let left_palm = w.link_pose("left_hand", "left_palm").unwrap();
    let tip = w.link_pose("left_hand", "left_FFtip").unwrap().translation.vector;
    let along = (tip - left_palm.translation.vector).normalize();
    // Close the left hand: every finger's J3, J2, J1 well flexed.
    let hand = w.joint_states().into_iter().find(|g| g.group == "left_hand").unwrap();
    let fist: Vec<f64> = hand
        .names
        .iter()
        .map(|n| {
            let j = n.trim_start_matches("left_");
            match &j[2..] {
                "J3" if !j.starts_with("TH") => 1.5,
                "J2" | "J1" if !j.starts_with("TH") => 1.4,
                _ => 0.0,
            }
        })
        .collect();
    w.set_joint_targets("left_hand", &fist).unwrap();
    w.run_until(8.0);
    let curled = w.link_pose("left_hand", "left_FFtip").unwrap().translation.vector;
    assert!(
        (curled - tip).norm() > 0.08,
        "the fist left the fingertip {:.3} m from where it was",
        (curled - tip).norm()
    );

    // The right palm's face (2 cm in front of its origin, along -y) on the stretched fingertip,
    // the palm facing the left hand; tried at turns about that direction until the arm reaches.
    let right = cell.arm(Side::Right);
    let open_guard = SafetyGuard::new(Cell::load(root()).unwrap());
    let mut ik = IkSolver::new(right.chain.clone(), counted());
    let mut tried = Vec::new();
    for k in 0..12 {
        let y = along;
        let z0 = y.cross(&Vector3::z()).normalize();
        let z = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(y), k as f64 * 0.5236) * z0;
        let rot = Rotation3::from_basis_unchecked(&[y.cross(&z), y, z]);
        let world_from_palm = Isometry3::from_parts(
            Translation3::from(tip + along * 0.02),
            UnitQuaternion::from_rotation_matrix(&rot),
        );
        let target = world_from_palm * cell.palm_from_grasp(Side::Right);
        let Ok(r) = ik.solve(&IkTarget::Pose(target), &right.rest_q) else { continue };
        if r.status != IkStatus::Converged {
            tried.push(format!("turn {k}: {:?} {:.3} m off", r.status, r.position_error_m));
            continue;
        }
        let open = open_guard.check(Side::Right, &r.q, &left_q, &Default::default());
        let seen = w.set_joint_targets("right_arm", &r.q);
        tried.push(format!("turn {k}: open hands {open:?}; the world {seen:?}"));
        if let Err(Infeasible::Collision { link, with }) = &open {
            if with.starts_with("left_FF") || link.starts_with("left_FF") {
                assert!(seen.is_ok(), "the world refused the right arm beside the fist: {seen:?}");
                return;
            }
        }
    }
    panic!("no right-arm posture put the palm on the stretched fingertip at {tip:.3?} (the finger along {along:.2?}): {tried:#?}");
}
