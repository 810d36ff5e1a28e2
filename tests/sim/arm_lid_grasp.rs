//! The right arm, planned by the robot server's planner (the lid turned by Eq. 1, the straight
//! approach), brings its arm-mounted hand to the precision prototype on the lid of the jar the
//! person holds; the grasp routine closes on the lid and squeezes; the person lets go (the
//! hand-over scenario's person, once the fingers press firmly) and the hand holds the jar by
//! its lid, and keeps it as the arm carries it.

use super::rig::Rig;
use ambidex::hand::grasp::GraspOutcome;
use ambidex::kinematics::cell::Side;
use ambidex::sim::GroundTruth;

struct Held {
    grasp: GraspOutcome,
    /// When the grasp ended.
    at_grasp: GroundTruth,
    /// Two seconds later.
    after: GroundTruth,
    /// The grasp frame's distance from the planned one when the arm settled (m).
    tool_error_m: f64,
    forces_after: Vec<f64>,
    /// How far the lid moved in the hand while the arm carried it (m), and for how long the
    /// arm moved (s).
    carried_m: f64,
    carry_s: f64,
}

/// The hand-over scenario with `seed` (the jar where the person's jitter puts it), the reach
/// (the lid's centre, 1 cm above its underside, as the chart asks), the grasp, two seconds
/// more, then the arm carries it: its first two joints turn by 0.4 and -0.2 rad at half speed.
/// With `hold`, the grip is kept from the grasp on, as the hand server does.
fn reach_and_grasp_lid(seed: u64, hold: bool) -> Held {
    let mut r = Rig::at_handover_scenario(seed);
    let plan = r.reach_grasp(Side::Right, "lid", "precision", [0.0, 0.0, 0.01], true).unwrap();
    assert!(r.truth().person_holding, "the reach pushed the jar out of the person's hand");
    let tool_error_m =
        (r.tool(Side::Right).translation.vector - plan.world_from_tool.translation.vector).norm();
    let grasp = r.grasp(Side::Right, "precision");
    if !hold {
        r.holds = [None, None];
    }
    let at_grasp = r.truth();
    r.wait(2.0);
    let after = r.truth();
    let forces_after = r.forces_n(Side::Right).to_vec();
    let held_at = r.in_hand_m(Side::Right, &r.truth().world_from_lid);
    let from = r.arm_q[Side::Right.index()].clone();
    let mut to = from.clone();
    to[0] += 0.4;
    to[1] -= 0.2;
    let carry = r.planner.plan_joints(Side::Right, &from, &to, &r.arm_q[Side::Left.index()], 0.5).unwrap();
    let carry_s = carry.duration_s();
    r.follow(Side::Right, carry, 1.0);
    let carried_m = (r.in_hand_m(Side::Right, &r.truth().world_from_lid) - held_at).norm();
    Held { grasp, at_grasp, after, tool_error_m, forces_after, carried_m, carry_s }
}

#[test]
fn the_arm_mounted_hand_takes_the_jar_by_its_lid_and_holds_it_when_the_person_lets_go() {
    // Seeds 1-3 on 2026-12-24: every grasp held, the lid 3.6-9.0 mm higher after 2 s (the
    // jar swings up as the person lets go), the jar hanging tipped 1.7-15.6 deg.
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
        assert!(h.after.jar_tilt_deg() < 20.0, "seed {seed}: the jar tipped {} deg", h.after.jar_tilt_deg());
        // The jar swings as the person lets go and twists on its thread a little (0.06 turns
        // at seed 1), still seated.
        assert!(!h.after.lid_released && h.after.lid_turns.abs() < 0.15, "seed {seed}: {:?}", h.after);
    }
}

/// With the grip kept (the hand server's hold after a grasp), the hand keeps the jar as the
/// arm carries it: the lid moves 1.2-8.2 mm in the hand over seeds 1-10 (2026-12-24). Without
/// the hold it also kept it at every seed since the lid's friction is the seed's (2, not 1:
/// then seeds 2 and 8 dropped it without the hold, seed 8 with it).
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
