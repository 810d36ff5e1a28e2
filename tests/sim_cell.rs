//! The simulated cell is the kinematics' cell: the same URDF and geometry file, the same world
//! frame. An arm commanded to a posture puts its hand's grasp frame where the kinematics' FK
//! says, and at rest nothing of the robot is below the table top or outside the security box.

use ambidex::kinematics::cell::{Cell, Side};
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
