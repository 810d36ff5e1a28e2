//! The simulated cell is the kinematics' cell: the same URDF and geometry file, the same world
//! frame. An arm commanded to a posture puts its hand's grasp frame where the kinematics' FK
//! says, and at rest nothing of the robot is below the table top or outside the security box.
//! The simulator's safety controller refuses unsafe arm targets and stops unsafe paths.

use ambidex::kinematics::cell::{Cell, Infeasible, Side};
use ambidex::sim::{Scenario, World};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn world() -> World {
    let s = Scenario::parse("camera: {noise_sigma: 0}\n", Path::new("t.yaml")).unwrap();
    World::from_scenario(&s, root()).unwrap()
}

#[test]
fn simulated_grasp_frames_match_the_kinematics_fk() {
    let cell = Cell::load(root()).unwrap();
    let mut w = world();
    // A posture away from rest, reached within the velocity limits (1 rad/s) in under 2 s.
    let q = [1.2, 0.5, 0.2, 1.3, -0.2, 0.6, 0.3];
    for side in ["right", "left"] {
        w.set_joint_targets(&format!("{side}_arm"), &q).unwrap();
    }
    w.run_until(2.5);
    for (side, s) in [("right", Side::Right), ("left", Side::Left)] {
        let arm = cell.arm(s);
        let expected = arm.chain.fk(&q);
        let grasp = arm.chain.tip_link().to_string();
        let sim = w.link_pose(&format!("{side}_hand"), &grasp).expect("grasp link in the simulated hand");
        let dp = (sim.translation.vector - expected.translation.vector).norm();
        let da = sim.rotation.angle_to(&expected.rotation);
        println!(
            "{side}: sim {:?} fk {:?}: {dp:.4} m, {:.2} deg",
            sim.translation.vector,
            expected.translation.vector,
            da.to_degrees()
        );
        // The servos' integral action holds the posture under the hand's weight: within 3 mm
        // and 0.9 deg (without it the arm sagged 2 cm and 2.4 deg).
        assert!(dp < 0.003, "{side} grasp frame {dp} m from the kinematics' FK");
        assert!(da < 0.015, "{side} grasp frame turned {da} rad from the kinematics' FK");
    }
}

#[test]
fn at_rest_the_robot_is_above_the_table_and_inside_the_security_box() {
    let cell = Cell::load(root()).unwrap();
    let bx = cell.geometry.security_box;
    let mut w = world();
    w.run_until(1.0);
    let mut lowest = f64::INFINITY;
    for side in ["right", "left"] {
        for link in ["palm", "FFdistal", "THdistal", "LFdistal", "forearm"] {
            let p =
                w.link_pose(&format!("{side}_hand"), &format!("{side}_{link}")).unwrap().translation.vector;
            lowest = lowest.min(p.z);
            for k in 0..3 {
                assert!(
                    p[k] > bx.min_m[k] && p[k] < bx.max_m[k],
                    "{side}_{link} at {p:?} outside the security box"
                );
            }
        }
    }
    assert!(lowest > 0.05, "a hand link is {lowest} m above the table top");
    // The jar is where the person holds it: the cell's hand-over pose.
    let jar = w.ground_truth().world_from_jar.translation.vector;
    let h = cell.geometry.handover.jar_position_m;
    assert!((jar - nalgebra::Vector3::new(h[0], h[1], h[2])).norm() < 0.01, "jar at {jar:?}");
}

/// Finds, by a seeded search around the rest posture, two safe postures of the right arm whose
/// joint-space path leaves the security box or collides on the way.
fn unsafe_path(cell: &Cell) -> (Vec<f64>, Vec<f64>) {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let rest = cell.arm(Side::Right).rest_q.clone();
    let left = cell.arm(Side::Left).rest_q.clone();
    let safe = |q: &[f64]| cell.check(Side::Right, q, &left).is_ok();
    for _ in 0..20_000 {
        let a: Vec<f64> = rest.iter().map(|r| r + rng.gen_range(-1.2..1.2)).collect();
        let b: Vec<f64> = rest.iter().map(|r| r + rng.gen_range(-1.2..1.2)).collect();
        if !safe(&a) || !safe(&b) {
            continue;
        }
        let mid: Vec<f64> = a.iter().zip(&b).map(|(x, y)| 0.5 * (x + y)).collect();
        if !safe(&mid) {
            return (a, b);
        }
    }
    panic!("no unsafe path found");
}

#[test]
fn the_safety_controller_refuses_unsafe_targets_and_stops_unsafe_paths() {
    let cell = Cell::load(root()).unwrap();
    let mut w = world();
    w.run_until(0.2);
    // Straight down from the shoulder: through the table and out of the box.
    let down = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let e = w.set_joint_targets("right_arm", &down).unwrap_err().to_string();
    assert!(e.contains("right_arm") && e.contains("refused"), "{e}");
    assert!(e.contains("security box") || e.contains("clearance"), "{e}");
    let e = w.teleport_joints("right_arm", &down).unwrap_err().to_string();
    assert!(e.contains("refused"), "{e}");
    // The hand stays where it was.
    w.run_until(0.5);
    let q = w.joint_states().into_iter().find(|g| g.group == "right_arm").unwrap().position_rad;
    let rest = &cell.arm(Side::Right).rest_q;
    assert!(q.iter().zip(rest).all(|(a, b)| (a - b).abs() < 0.01), "{q:?}");

    // Two safe postures whose path is not: the arm stops on the way, and is safe at every step.
    let (a, b) = unsafe_path(&cell);
    w.teleport_joints("right_arm", &a).unwrap();
    w.run_until(0.7);
    w.set_joint_targets("right_arm", &b).unwrap();
    let left = cell.arm(Side::Left).rest_q.clone();
    let mut stops = Vec::new();
    let t = w.time_s();
    while w.time_s() < t + 3.0 {
        w.step();
        stops.extend(w.take_safety_stops());
        let q = w.joint_states().into_iter().find(|g| g.group == "right_arm").unwrap().position_rad;
        // Never out of the security box (the measured posture lags the checked set-point by
        // far less than the clearance).
        let out = matches!(cell.check(Side::Right, &q, &left), Err(Infeasible::OutsideSecurityBox { .. }));
        assert!(
            !out,
            "outside the security box at {q:?} (t {:.3}, a {a:.3?}, b {b:.3?}, stops {stops:?}): {:?}",
            w.time_s(),
            cell.check(Side::Right, &q, &left)
        );
    }
    let q = w.joint_states().into_iter().find(|g| g.group == "right_arm").unwrap().position_rad;
    assert!(cell.check(Side::Right, &q, &left).is_ok(), "stopped at an unsafe posture {q:?}");
    println!("{stops:?}");
    assert_eq!(stops.len(), 1, "{stops:?}");
    assert!(stops[0].contains("safety stop of `right_arm`"), "{stops:?}");
    let q = w.joint_states().into_iter().find(|g| g.group == "right_arm").unwrap().position_rad;
    let dist_b: f64 = q.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(dist_b > 0.05, "the arm reached the target through an unsafe path");
}
