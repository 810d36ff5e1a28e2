//! The hand-over in one process: the right hand takes the jar by its lid from the person, the
//! arms pass it to the left hand, which grasps the body; the right hand lets go and retracts.

use super::rig::Rig;
use ambidex::hand::cycle::CycleParams;
use ambidex::kinematics::cell::Side;

/// The jar after the hand-over: in the left hand, or where it fell.
struct Passed {
    log: Vec<String>,
    /// Where each step failed, if one did.
    failed: Option<String>,
    /// How far the jar moved in the left hand from its grasp until 1 s after the right arm
    /// retracted (m).
    moved_in_left_m: f64,
    /// How far it moved in the left hand over that last second (m): still once settled.
    drift_m: f64,
    tilt_deg: f64,
}

fn pass_jar_in(r: &mut Rig) -> Passed {
    let mut log = Vec::new();
    let mut failed = None;
    let mut moved_in_left_m = f64::NAN;
    let mut drift_m = f64::NAN;
    'run: {
        // `RIG_LID_GRASP`: another prototype for the right hand's grasp of the lid (the chart's is `lid`).
        let lid_grasp = std::env::var("RIG_LID_GRASP").unwrap_or_else(|_| "lid".into());
        if let Err(e) = r.reach_grasp(Side::Right, "lid", &lid_grasp, [0.0, 0.0, 0.01], true) {
            failed = Some(format!("reach lid: {e}"));
            break 'run;
        }
        let g = r.grasp(Side::Right, &lid_grasp);
        log.push(format!("lid grasp {} {:.1?}", g.success, g.forces_n));
        if !g.success {
            failed = Some(format!("lid grasp: {:?}", g.reason));
            break 'run;
        }
        r.wait(2.5);
        let t = r.truth();
        log.push(format!("after let-go: person {} jar tilt {:.1} deg", t.person_holding, t.jar_tilt_deg()));
        let jar_before = r.truth().world_from_jar.translation.vector;
        let holder_before = r.arm_q[0].clone();
        // `RIG_RECEIVER` (a prototype) and `RIG_RECEIVER_Z` (its grasp point on the jar's axis,
        // m) try another grasp for the left hand; the chart's is `wrap` at 0.03 m.
        let recv = std::env::var("RIG_RECEIVER").unwrap_or_else(|_| "cup".into());
        let z: f64 = std::env::var("RIG_RECEIVER_Z").ok().and_then(|v| v.parse().ok()).unwrap_or(0.045);
        match r.handover(Side::Right, &recv, [0.0, 0.0, z]) {
            Ok(p) => log.push(format!(
                "hand-over from {:.3?} at {:.3?}, turn {:.2}, tried {}, holder travel {:.2} rad",
                jar_before.as_slice(),
                p.world_from_object.translation.vector.as_slice(),
                p.solved.receiver_turn_rad,
                p.solved.tried,
                p.solved.holder_q.iter().zip(&holder_before).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
            )),
            Err(e) => {
                failed = Some(format!("hand-over: {e}"));
                break 'run;
            }
        }
        let t = r.truth();
        log.push(format!(
            "at the hand-over: jar at {:.3?} tilt {:.1} deg; right forces {:.1?}",
            t.world_from_jar.translation.vector.as_slice(),
            t.jar_tilt_deg(),
            r.forces_n(Side::Right)
        ));
        // The body's centre and axis in the left palm's frame, before and after its grasp.
        let in_palm = |r: &Rig| {
            let (c, ax) = r.in_palm(Side::Left, &r.truth().world_from_jar, [0.0, 0.0, 0.045]);
            format!("centre {:.3?} m, axis {:.2?}", c.as_slice(), ax.as_slice())
        };
        log.push(format!("the jar in the left palm before its grasp: {}", in_palm(r)));
        r.snap("1_before_left_grasp");
        let g = r.grasp(Side::Left, &recv);
        r.snap("2_after_left_grasp");
        log.push(format!("the jar in the left palm after its grasp: {}", in_palm(r)));
        log.push(format!("{recv} grasp {} {:.1?} {:?}", g.success, g.forces_n, g.reason));
        if !g.success {
            failed = Some(format!("{recv} grasp: {:?}", g.reason));
            break 'run;
        }
        let jar_at_grasp = r.in_hand_m(Side::Left, &r.truth().world_from_jar);
        // `RIG_OPEN`: the prototype whose pre-shape the right hand opens to (the chart's is the
        // flat hand, `flat`: the precision pre-shape leaves the thumb on the lid).
        let open_to = std::env::var("RIG_OPEN").unwrap_or_else(|_| "flat".into());
        r.open(Side::Right, &open_to);
        r.snap("3_right_open");
        let t = r.truth();
        log.push(format!(
            "right open: jar tilt {:.1} deg, moved {:.1} mm in the left hand; left forces {:.1?}",
            t.jar_tilt_deg(),
            (r.in_hand_m(Side::Left, &t.world_from_jar) - jar_at_grasp).norm() * 1e3,
            r.forces_n(Side::Left)
        ));
        if let Err(e) = r.retract(Side::Right) {
            failed = Some(format!("retract: {e}"));
            break 'run;
        }
        r.wait(0.5);
        let settled = r.in_hand_m(Side::Left, &r.truth().world_from_jar);
        r.wait(1.0);
        r.snap("4_retracted");
        let now = r.in_hand_m(Side::Left, &r.truth().world_from_jar);
        moved_in_left_m = (now - jar_at_grasp).norm();
        drift_m = (now - settled).norm();
        log.push(format!("retracted: left forces {:.1?}", r.forces_n(Side::Left)));
    }
    if let Some(e) = r.refused.take() {
        failed.get_or_insert(format!("the world refused a set-point: {e}"));
    }
    Passed { log, failed, moved_in_left_m, drift_m, tilt_deg: r.truth().jar_tilt_deg() }
}

/// The chart's steps in one process, at seeds 1-10: the right hand takes the jar from the
/// person by its lid (`lid`), the arms pass it to the left hand's `cup` (under it, palm up),
/// the right hand opens flat and retracts; the left arm stands the jar up in the cup, leaning
/// 20 deg into its fingers (`arm.upright`), the right arm brings its hand to the lid where it
/// now is (the precision prototype at the lid's mid-height, the turn about the lid searched
/// from Eq. 1's), the hand grasps it (a miss opens flat, backs off and reaches again, up to 3
/// grasps) and cycles the manifold six times.
///
/// On 2026-12-25 the left hand had the jar 1.5 s after the right arm was back at rest at seeds
/// 1, 6, 7, 8 and 10 (settled 5-15 mm onto the palm, tilted 18-43 deg; 1.3-4.4 mm of creep in
/// the last second); the cup's fingers met no jar at 4 and 5, the jar fell off the cup at 2
/// and tipped in it at 3, and at 9 the left arm had no way to its grasp. The lid then turned
/// while the left hand held the jar at 6 and 10 (by 0.27 and 0.32 turns in six cycles). At 1
/// and 7 the grasp closed with the thumb or the index alone and no second reach was clear of
/// the left forearm; at 8 the second grasp held and the jar then left the cup. (Cycling after
/// those failed grasps, as this test did before it grasped again, turned the lid at 1 and 7
/// too.) The weak steps: the cup's fingers finding the jar, and the lid grasp on a jar that
/// moves in the cup while the arm reaches. `RIG_TRACE=1` prints the jar and the fingertip forces every 0.1 s of simulated
/// time; with `RIG_SNAP=DIR` too, snapshots every 0.1 s while an arm moves.
#[test]
fn the_left_hand_takes_the_jar_and_the_right_turns_its_lid() {
    let mut kept = Vec::new();
    let mut turned = Vec::new();
    for seed in seeds((1..=10).collect()) {
        let mut r = Rig::at_handover_scenario(seed);
        let p = pass_jar_in(&mut r);
        println!("seed {seed}:");
        for l in &p.log {
            println!("  {l}");
        }
        println!(
            "  -> {}; moved {:.1} mm in the left hand ({:.1} mm in its last second), tilt {:.1} deg",
            p.failed.as_deref().unwrap_or("through"),
            p.moved_in_left_m * 1e3,
            p.drift_m * 1e3,
            p.tilt_deg
        );
        // The jar settles onto the cup's palm as the right hand lets go (5-15 mm, tilting by
        // the palm's pitch); kept means still in the hand, not tipped in it.
        if p.failed.is_some() || !(p.moved_in_left_m < 0.03 && p.tilt_deg < 45.0) {
            continue;
        }
        kept.push(seed);
        // As the chart: the left arm stands the jar up in the cup.
        let tilt = r.truth().jar_tilt_deg();
        // `RIG_NO_UPRIGHT`: the lid grasped where the jar leans in the cup.
        if std::env::var_os("RIG_NO_UPRIGHT").is_some() {
        } else if let Err(e) = r.upright(Side::Left, [0.0, 0.0, 0.045]) {
            println!("  not upright: {e}");
            continue;
        }
        r.wait(0.5);
        r.snap("4b_upright");
        println!("  stood up: tilt {tilt:.1} -> {:.1} deg", r.truth().jar_tilt_deg());
        let before = r.truth();
        // `RIG_TURN_GRASP`: another prototype for the grasp that turns the lid.
        let turn_grasp = std::env::var("RIG_TURN_GRASP").unwrap_or_else(|_| "precision".into());
        if let Err(e) = r.reach_grasp(Side::Right, "lid", &turn_grasp, [0.0, 0.0, 0.01], true) {
            println!("  no reach: {e}");
            continue;
        }
        // As the chart: the precision grasp on the lid (a miss opens flat, backs off and reaches
        // again where the lid now is, up to 3 grasps), then the cycles.
        let mut g = r.grasp(Side::Right, &turn_grasp);
        println!("  the lid grasp {} {:.1?} {:?}", g.success, g.forces_n, g.reason);
        for _ in 1..3 {
            if g.success {
                break;
            }
            r.open(Side::Right, "flat");
            if let Err(e) = r.retract(Side::Right) {
                println!("  no back-off: {e}");
                break;
            }
            if let Err(e) = r.reach_grasp(Side::Right, "lid", &turn_grasp, [0.0, 0.0, 0.01], true) {
                println!("  no reach again: {e}");
                break;
            }
            g = r.grasp(Side::Right, &turn_grasp);
            println!("  the lid grasp again {} {:.1?} {:?}", g.success, g.forces_n, g.reason);
        }
        r.snap("5_on_lid");
        let t = r.truth();
        println!(
            "  on the lid, the jar moved {:.1} mm, tilt {:.1} deg",
            (t.world_from_jar.translation.vector - before.world_from_jar.translation.vector).norm() * 1e3,
            t.jar_tilt_deg()
        );
        if !g.success {
            println!("  no grasp of the lid");
            continue;
        }
        let radius = r.w.scenario().jar.lid_radius_m;
        let cycles = r.ukr_cycle(Side::Right, &CycleParams::new(radius, 0.2, 6)).unwrap();
        // After each cycle: the lid's turns, and whether the jar is still in the left hand
        // (within 3 cm of where it was, tipped less than 45 deg).
        let held = |t: &ambidex::sim::GroundTruth| {
            (t.world_from_jar.translation.vector - before.world_from_jar.translation.vector).norm() < 0.03
                && t.jar_tilt_deg() < 45.0
        };
        let log: Vec<String> = cycles
            .iter()
            .map(|t| format!("{:.3}{}", t.lid_turns, if held(t) { "" } else { " (dropped)" }))
            .collect();
        println!("  lid turns after each cycle {log:?} (from {:.3})", before.lid_turns);
        let turned_held =
            cycles.iter().filter(|t| held(t)).map(|t| t.lid_turns).fold(before.lid_turns, f64::max);
        if turned_held - before.lid_turns >= 0.1 {
            turned.push(seed);
        }
    }
    println!("the left hand kept the jar at seeds {kept:?}; the lid turned in it at seeds {turned:?}");
    assert!(kept.len() >= 4, "the left hand kept the jar at seeds {kept:?} only");
    assert!(turned.len() >= 2, "the lid turned in the left hand's jar at seeds {turned:?} only");
}

/// `RIG_SEEDS` (comma-separated), else `default`: the seeds a test runs, to trace one.
fn seeds(default: Vec<u64>) -> Vec<u64> {
    match std::env::var("RIG_SEEDS") {
        Ok(v) => v.split(',').map(|s| s.trim().parse().expect("RIG_SEEDS: seeds, comma-separated")).collect(),
        Err(_) => default,
    }
}
