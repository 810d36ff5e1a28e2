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
    tilt_deg: f64,
}

fn pass_jar(seed: u64) -> Passed {
    pass_jar_in(&mut Rig::at_handover_scenario(seed))
}

fn pass_jar_in(r: &mut Rig) -> Passed {
    let mut log = Vec::new();
    let mut failed = None;
    let mut moved_in_left_m = f64::NAN;
    'run: {
        if let Err(e) = r.reach_grasp(Side::Right, "lid", "precision", [0.0, 0.0, 0.01], true) {
            failed = Some(format!("reach lid: {e}"));
            break 'run;
        }
        let g = r.grasp(Side::Right, "precision");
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
        let recv = std::env::var("RIG_RECEIVER").unwrap_or_else(|_| "wrap".into());
        let z: f64 = std::env::var("RIG_RECEIVER_Z").ok().and_then(|v| v.parse().ok()).unwrap_or(0.03);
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
        // `RIG_OPEN`: the prototype whose pre-shape the right hand opens to (the chart's is
        // `precision`).
        let open_to = std::env::var("RIG_OPEN").unwrap_or_else(|_| "precision".into());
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
        r.wait(1.0);
        moved_in_left_m = (r.in_hand_m(Side::Left, &r.truth().world_from_jar) - jar_at_grasp).norm();
        log.push(format!("retracted: left forces {:.1?}", r.forces_n(Side::Left)));
    }
    if let Some(e) = r.refused.take() {
        failed.get_or_insert(format!("the world refused a set-point: {e}"));
    }
    Passed { log, failed, moved_in_left_m, tilt_deg: r.truth().jar_tilt_deg() }
}

/// Over seeds 1-10 on 2026-12-24 the left hand had the jar, 1 s after the right arm was back
/// at rest, at seeds 1, 3 and 9 (it moved 7.3-9.2 mm in the hand). Elsewhere: the jar slipped
/// from the fingertips on the lid as the holder carried it to a hand-over pose 0.24-0.26 rad
/// of joint travel away (2, 6), or from the left hand as the right let go or retracted (4, 8),
/// or the left arm found no way to its grasp (5, 7, 10). `RIG_TRACE=1` prints the jar and the
/// fingertip forces every 0.1 s of simulated time.
#[test]
fn the_left_hand_takes_the_jar_from_the_right_and_keeps_it() {
    let mut kept = Vec::new();
    // `RIG_SEEDS`: the seeds to run (comma-separated), to trace one.
    let seeds: Vec<u64> = match std::env::var("RIG_SEEDS") {
        Ok(v) => v.split(',').map(|s| s.trim().parse().expect("RIG_SEEDS: seeds, comma-separated")).collect(),
        Err(_) => (1..=10).collect(),
    };
    for seed in seeds {
        let p = pass_jar(seed);
        println!("seed {seed}:");
        for l in &p.log {
            println!("  {l}");
        }
        println!(
            "  -> {}; moved {:.1} mm in the left hand, tilt {:.1} deg",
            p.failed.as_deref().unwrap_or("through"),
            p.moved_in_left_m * 1e3,
            p.tilt_deg
        );
        if p.failed.is_none() && p.moved_in_left_m < 0.01 && p.tilt_deg < 45.0 {
            kept.push(seed);
        }
    }
    println!("the left hand kept the jar at seeds {kept:?}");
    assert!(kept.len() >= 3, "the left hand kept the jar at seeds {kept:?} only");
}

/// After the hand-over, the right arm brings its hand to the lid where it now is (the
/// precision prototype at the lid's mid-height: the manifold's lid circle on its rim, the turn
/// about the lid searched from Eq. 1's) and the hand cycles the manifold six times: the lid
/// turns while the left hand holds the jar. On 2026-12-24, of the seeds through the
/// hand-over, seed 3 turned it 0.06-0.07 turns in each of the first three cycles, 0.21 in all,
/// with the jar in the left hand; then the jar fell out of it. At seed 1 the first cycle pushed
/// the jar out of the left hand; at seed 9 the right arm found no clear way to the lid (its
/// thumb by the left little finger).
#[test]
fn the_right_hand_turns_the_lid_of_the_jar_the_left_hand_holds() {
    let mut turned = Vec::new();
    for seed in [1, 3, 9] {
        let mut r = Rig::at_handover_scenario(seed);
        let p = pass_jar_in(&mut r);
        assert!(p.failed.is_none(), "seed {seed}: {:?}", p.failed);
        let before = r.truth();
        if let Err(e) = r.reach_grasp(Side::Right, "lid", "precision", [0.0, 0.0, 0.01], true) {
            println!("seed {seed}: no reach: {e}");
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
        println!("seed {seed}: lid turns after each cycle {log:?} (from {:.3})", before.lid_turns);
        let turned_held =
            cycles.iter().filter(|t| held(t)).map(|t| t.lid_turns).fold(before.lid_turns, f64::max);
        if turned_held - before.lid_turns >= 0.1 {
            turned.push(seed);
        }
    }
    println!("the lid turned in the left hand's jar at seeds {turned:?}");
    assert!(!turned.is_empty(), "the lid turned at no seed");
}
