//! The right arm, planned by the robot server's planner (the lid turned by Eq. 1, the straight
//! approach), brings its arm-mounted hand to the precision prototype on the lid of the jar the
//! person holds; the grasp routine closes on the lid and squeezes; the person lets go (the
//! hand-over scenario's person, once the fingers press firmly) and the hand holds the jar by
//! its lid, and keeps it as the arm carries it.

use ambidex::arm::planner::{prototype_grasp, GraspTarget, Planner};
use ambidex::hand::backend::HandBackend;
use ambidex::hand::grasp::{grasp, GraspOutcome, GraspSet, GripHold, RoutineConfig};
use ambidex::hand::sim_backend::SimHand;
use ambidex::hand::HandModel;
use ambidex::kinematics::cell::{Cell, Side};
use ambidex::kinematics::symmetry::Strategy;
use ambidex::sim::{GroundTruth, Scenario, World};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

struct Held {
    grasp: GraspOutcome,
    /// When the grasp ended.
    at_grasp: GroundTruth,
    /// Two seconds later.
    after: GroundTruth,
    /// The grasp frame's distance from the planned one when the arm settled (m).
    tool_error_m: f64,
    forces_after: Vec<f64>,
    /// How far the lid moved in the palm's frame while the arm carried it (m), and for how
    /// long the arm moved (s).
    carried_m: f64,
    carry_s: f64,
}

/// The hand-over scenario with `seed` (the jar where the person's jitter puts it), the reach,
/// the grasp, two seconds more.
fn reach_and_grasp_lid(seed: u64, hold: bool) -> Held {
    let mut s = Scenario::load(&root().join("config/scenarios/handover.yaml")).unwrap();
    s.seed = seed;
    let mut w = World::from_scenario(&s, root()).unwrap();
    w.run_until(0.2);
    let cell = Arc::new(Cell::load(root()).unwrap());
    let mut planner = Planner::new(cell.clone(), 2.0);
    let proto = GraspSet::load(&root().join("skills/grasps.yaml")).unwrap().get("precision").unwrap().clone();
    // The chart's grasp point: the lid's centre, 1 cm above its underside.
    let (object_from_tool, tool_palm_normal) =
        prototype_grasp(&proto.palm_from_object, [0.0, 0.0, 0.01], &cell.palm_from_grasp(Side::Right));
    let target = GraspTarget {
        world_from_object: w.ground_truth().world_from_lid,
        object_from_tool,
        tool_palm_normal,
        symmetric: true,
        strategy: Strategy::Eq1,
        approach_m: 0.06,
        line_step_m: 0.01,
    };
    let start = cell.arm(Side::Right).rest_q.clone();
    let other = cell.arm(Side::Left).rest_q.clone();
    let plan = planner.plan_grasp(Side::Right, &target, &start, &other, 0.5).unwrap();
    // Streamed at 100 Hz, as the robot server does, then a second to settle.
    let t0 = w.time_s();
    while w.time_s() - t0 < plan.traj.duration_s() {
        w.set_joint_targets("right_arm", &plan.traj.at(w.time_s() - t0)).unwrap();
        let until = w.time_s() + 0.01;
        w.run_until(until);
    }
    w.set_joint_targets("right_arm", plan.traj.end()).unwrap();
    let until = w.time_s() + 1.0;
    w.run_until(until);
    assert!(w.ground_truth().person_holding, "the reach pushed the jar out of the person's hand");
    let palm = w.link_pose("right_hand", "right_palm").expect("the cell hand's palm");
    let tool_error_m = ((palm * cell.palm_from_grasp(Side::Right)).translation.vector
        - plan.world_from_tool.translation.vector)
        .norm();
    let model = HandModel::load(root().join("config/robots/shadow_hand_right.urdf")).unwrap();
    let cfg = RoutineConfig::new(model.max_speed_rad_s);
    let mut hand = SimHand::new(&mut w, "right_hand").unwrap();
    let grasp = grasp(&mut hand, &proto, &cfg, &AtomicBool::new(false), &mut |_| {}).unwrap();
    assert!(hand.last_error.is_none(), "{:?}", hand.last_error);
    // With `hold`, the grip is kept from here on, as the hand server does after a grasp.
    let mut grip = hold.then(|| GripHold::new(&proto, grasp.commanded.expect("the grasp's last command")));
    let dt = cfg.control_period_s;
    let mut run = |hand: &mut SimHand, seconds: f64, arm: &dyn Fn(f64) -> Option<Vec<f64>>| {
        let t0 = hand.world.time_s();
        while hand.world.time_s() - t0 < seconds {
            if let Some(q) = arm(hand.world.time_s() - t0) {
                hand.world.set_joint_targets("right_arm", &q).unwrap();
            }
            if let Some(g) = grip.as_mut() {
                g.step(hand, dt);
            }
            hand.step(dt);
        }
    };
    let at_grasp = hand.world.ground_truth();
    run(&mut hand, 2.0, &|_| None);
    let after = hand.world.ground_truth();
    let forces_after = hand.world.fingertip_forces().iter().take(5).map(|f| f.pressure_n).collect();
    // Then the arm carries it: the first two joints turn by 0.4 and -0.2 rad at half speed.
    let palm_from_lid = |w: &World| {
        let palm = w.link_pose("right_hand", "right_palm").expect("the cell hand's palm");
        (palm.inverse() * w.ground_truth().world_from_lid).translation.vector
    };
    let held_at = palm_from_lid(hand.world);
    let from = plan.traj.end().to_vec();
    let mut to = from.clone();
    to[0] += 0.4;
    to[1] -= 0.2;
    let carry = planner.plan_joints(Side::Right, &from, &to, &other, 0.5).unwrap();
    run(&mut hand, carry.duration_s() + 1.0, &|t| Some(carry.at(t)));
    let carried_m = (palm_from_lid(hand.world) - held_at).norm();
    Held { grasp, at_grasp, after, tool_error_m, forces_after, carried_m, carry_s: carry.duration_s() }
}

#[test]
fn the_arm_mounted_hand_takes_the_jar_by_its_lid_and_holds_it_when_the_person_lets_go() {
    // Over 10 seeds on 2026-12-24 every grasp held, the lid 1.4 mm higher to 3.7 mm lower
    // after 2 s, the jar hanging tipped 8.8-14.2 deg; 3 seeds here.
    for seed in 1..=3 {
        let h = reach_and_grasp_lid(seed, false);
        let lid_drop_m = h.at_grasp.world_from_lid.translation.z - h.after.world_from_lid.translation.z;
        println!(
            "seed {seed}: tool {:.1} mm off, grasp {:?} {:.2?} N; after 2 s: person holding {}, lid dropped {:.1} mm, jar tilted {:.1} deg",
            h.tool_error_m * 1e3,
            h.grasp.reason,
            h.grasp.forces_n,
            h.after.person_holding,
            lid_drop_m * 1e3,
            h.after.jar_tilt_deg()
        );
        println!(
            "  forces after {:.2?}; carried {:.1} s, the lid moved {:.1} mm in the hand",
            h.forces_after,
            h.carry_s,
            h.carried_m * 1e3
        );
        assert!(h.tool_error_m < 0.005, "seed {seed}: the hand settled {} m from the plan", h.tool_error_m);
        assert!(h.grasp.success && h.grasp.touching.len() == 3, "seed {seed}: {:?}", h.grasp);
        // The person let go only once the grasp was done.
        assert!(h.at_grasp.person_holding, "seed {seed}: the person let go while the fingers closed");
        assert!(!h.after.person_holding, "seed {seed}: the person never let go");
        // The hand carries the jar by its lid: it gives a few millimetres, it does not fall.
        assert!(lid_drop_m.abs() < 0.01, "seed {seed}: the lid dropped {lid_drop_m} m");
        assert!(h.after.jar_tilt_deg() < 15.0, "seed {seed}: the jar tipped {} deg", h.after.jar_tilt_deg());
        // The jar swings as the person lets go and twists on its thread a little (0.06 turns
        // at seed 1), still seated.
        assert!(!h.after.lid_released && h.after.lid_turns.abs() < 0.15, "seed {seed}: {:?}", h.after);
    }
}

/// With the grip kept (the hand server's hold after a grasp), the hand keeps the jar as the
/// arm carries it: the lid moves a few millimetres in the hand. Without it, the jar slips out
/// at seed 2 (the index finger left pressing 1.1 N once the jar hangs), at half speed and at a
/// fifth; squeezing 20 or 25 deg instead of 15 loses it sooner.
#[test]
fn the_arm_mounted_hand_keeps_the_jar_as_the_arm_carries_it() {
    let mut dropped = Vec::new();
    for seed in 1..=10 {
        let h = reach_and_grasp_lid(seed, true);
        println!(
            "seed {seed}: the lid moved {:.1} mm in the hand over {:.1} s",
            h.carried_m * 1e3,
            h.carry_s
        );
        if h.carried_m >= 0.01 {
            dropped.push(seed);
        }
    }
    println!("dropped at seeds {dropped:?}");
    assert!(dropped.len() <= 1, "the hand lost the jar at seeds {dropped:?}");
}
