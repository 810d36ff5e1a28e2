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
/// 20 deg into its fingers (`arm.upright`), and the right hand unscrews the lid as the chart
/// does ([`unscrew`]): grasp, one manifold cycle at a time, stalls grasped again, the loose lid
/// grasped and lifted 6 cm.
///
/// On 2026-12-25 the left hand had the jar 1.5 s after the right arm was back at rest at seeds
/// 1, 6, 7, 8 and 10 (settled 5-15 mm onto the palm, tilted 18-43 deg); the cup's fingers met
/// no jar at 4 and 5, the jar fell off the cup at 2 and tipped in it at 3, and at 9 the left
/// arm had no way to its grasp. The lid then turned while the left hand held the jar at 6 and
/// 10, and the jar opened at 6 (25 cycles, 1.53 turns, one stall re-grasp). At 10 the lid
/// stalled twice at 0.85 turns and the third reach was not clear of the left forearm; at 1 and
/// 7 the grasp closed with the thumb or the index alone and no second reach was clear of it; at
/// 8 the jar left the cup in the first cycle. `RIG_TRACE=1` prints the jar and the fingertip
/// forces every 0.1 s of simulated time; with `RIG_SNAP=DIR` too, snapshots every 0.1 s while
/// an arm moves (after `RIG_SNAP_AFTER` s). `RIG_CYCLES`, `RIG_STALL_REGRASPS`: the chart's 40
/// and 3.
#[test]
fn the_left_hand_takes_the_jar_and_the_right_turns_its_lid() {
    let mut kept = Vec::new();
    let mut turned = Vec::new();
    let mut opened = Vec::new();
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
        // After each cycle: whether the jar is still in the left hand (within 3 cm of where it
        // was, tipped less than 45 deg).
        let held = |t: &ambidex::sim::GroundTruth| {
            (t.world_from_jar.translation.vector - before.world_from_jar.translation.vector).norm() < 0.03
                && t.jar_tilt_deg() < 45.0
        };
        let u = unscrew(&mut r, &held);
        for l in &u.log {
            println!("  {l}");
        }
        println!(
            "  -> {} after {} cycles, lid turns {:.3} (from {:.3})",
            u.end, u.cycles, u.turns, before.lid_turns
        );
        if u.turned_held - before.lid_turns >= 0.1 {
            turned.push(seed);
        }
        if u.end == "opened" {
            opened.push(seed);
        }
    }
    println!(
        "the left hand kept the jar at seeds {kept:?}; the lid turned in it at seeds {turned:?}; opened at {opened:?}"
    );
    assert!(kept.len() >= 4, "the left hand kept the jar at seeds {kept:?} only");
    assert!(turned.len() >= 2, "the lid turned in the left hand's jar at seeds {turned:?} only");
    assert!(!opened.is_empty(), "the jar opened at no seed");
}

/// `RIG_SEEDS` (comma-separated), else `default`: the seeds a test runs, to trace one.
fn seeds(default: Vec<u64>) -> Vec<u64> {
    match std::env::var("RIG_SEEDS") {
        Ok(v) => v.split(',').map(|s| s.trim().parse().expect("RIG_SEEDS: seeds, comma-separated")).collect(),
        Err(_) => default,
    }
}

/// How the unscrewing ended, as the chart's.
struct Unscrewed {
    log: Vec<String>,
    /// `opened`, or the failure state and its reason.
    end: String,
    cycles: u32,
    /// The lid's turns at the end.
    turns: f64,
    /// The most the lid had turned while the jar was held.
    turned_held: f64,
}

/// The chart's `reopen_on_lid` and `back_off_lid`: the right hand opens flat, the arm retracts,
/// and the world runs on for a second (`relocalise`).
fn reopen_and_back_off(r: &mut Rig) -> Result<(), String> {
    r.open(Side::Right, "flat");
    r.retract(Side::Right)?;
    r.wait(1.0);
    Ok(())
}

fn env_or<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// The chart's unscrewing from the lid grasp on: the right arm reaches the lid where vision
/// sees it, the hand grasps it (a miss opens flat, backs off and reaches again; 3 grasps in
/// all), then one manifold cycle at a time, each judged by the lid's turn and rise (ground
/// truth here, vision's gauge in the chart): loose (turned 0.3 rad over the cycle at one
/// height, after 2 mm of rise) -> grasp it and lift it 6 cm; turned at least 0.1 rad -> go on
/// (`RIG_CYCLES`, the chart's 40, at most); no progress twice -> open, back off, grasp again
/// (`RIG_STALL_REGRASPS`, the chart's 3); then the lift must raise the lid 2 cm off the jar.
fn unscrew(r: &mut Rig, held: &dyn Fn(&ambidex::sim::GroundTruth) -> bool) -> Unscrewed {
    // `RIG_TURN_GRASP`: another prototype for the grasp that turns the lid.
    let turn_grasp = std::env::var("RIG_TURN_GRASP").unwrap_or_else(|_| "precision".into());
    let max_cycles: u32 = env_or("RIG_CYCLES", 40);
    let max_stall_regrasps: u32 = env_or("RIG_STALL_REGRASPS", 3);
    let (max_lid_grasps, max_stalled, min_turn_rad) = (3u32, 2u32, 0.1);
    // The lid is free when, over a cycle, it turned `moved_rad` at least and its height moved
    // by less than `free_slope` of the thread's (rise / turn so far), having risen
    // `thread_rise_m` on the thread before: on the thread, a lid that turns rises or sinks.
    let (moved_rad, free_slope, thread_rise_m) = (0.3, 0.3, 0.002);
    let t0 = r.truth();
    let (turn0, rise0) = (t0.lid_turns, t0.lid_rise_m);
    let radius = r.w.scenario().jar.lid_radius_m;
    let mut log = Vec::new();
    let mut lid_grasps = 0u32;
    let mut cycles = 0u32;
    let mut stalled = 0u32;
    let mut stall_regrasps = 0u32;
    let mut turned_held = r.truth().lid_turns;
    let mut per_cycle = Vec::new();
    let end = |r: &mut Rig, log: Vec<String>, end: String, cycles: u32, turned_held: f64| Unscrewed {
        log,
        end,
        cycles,
        turns: r.truth().lid_turns,
        turned_held,
    };
    'grasp: loop {
        // regrasp_lid, close_on_lid, reopen_on_lid, back_off_lid.
        loop {
            if let Err(e) = r.reach_grasp(Side::Right, "lid", &turn_grasp, [0.0, 0.0, 0.01], true) {
                return end(r, log, format!("failed_reach: {e}"), cycles, turned_held);
            }
            lid_grasps += 1;
            let g = r.grasp(Side::Right, &turn_grasp);
            log.push(format!("lid grasp {lid_grasps}: {} {:.1?} {:?}", g.success, g.forces_n, g.reason));
            if g.success {
                break;
            }
            if lid_grasps >= max_lid_grasps {
                return end(r, log, format!("failed_grasp: {:?}", g.reason), cycles, turned_held);
            }
            if let Err(e) = reopen_and_back_off(r) {
                return end(r, log, format!("failed_reach: back-off: {e}"), cycles, turned_held);
            }
        }
        loop {
            cycles += 1;
            let before = r.truth().lid_turns;
            r.lid_samples.clear();
            if let Err(e) = r.ukr_cycle(Side::Right, &CycleParams::new(radius, 0.2, 1)) {
                return end(r, log, format!("failed_unscrew: {e}"), cycles, turned_held);
            }
            r.wait(0.5);
            // `RIG_SEE=1`: the markers the camera shows after the cycle (the lid's is id 3).
            #[cfg(feature = "vision")]
            if std::env::var_os("RIG_SEE").is_some() {
                log.push(format!("cycle {cycles}: the camera shows markers {:?}", r.markers_seen()));
            }
            let t = r.truth();
            if !held(&t) {
                log.push(format!("turns per cycle {per_cycle:.2?}"));
                return end(r, log, format!("failed_dropped at cycle {cycles}"), cycles, turned_held);
            }
            turned_held = turned_held.max(t.lid_turns);
            let turn_rad = (t.lid_turns - before) * std::f64::consts::TAU;
            let range = |f: fn(&(f64, f64)) -> f64| {
                let v = r.lid_samples.iter().map(f);
                v.clone().fold(f64::NEG_INFINITY, f64::max) - v.fold(f64::INFINITY, f64::min)
            };
            let (turn_range_rad, rise_range_m) = (range(|s| s.0) * std::f64::consts::TAU, range(|s| s.1));
            let (turned_rad, risen_m) = ((t.lid_turns - turn0) * std::f64::consts::TAU, t.lid_rise_m - rise0);
            let slope = if turned_rad > 1.0 { risen_m / turned_rad } else { f64::NAN };
            per_cycle.push((
                t.lid_turns - before,
                t.lid_rise_m * 1e3,
                turn_range_rad,
                rise_range_m * 1e3,
                t.lid_released,
            ));
            if risen_m >= thread_rise_m
                && turn_range_rad >= moved_rad
                && rise_range_m < free_slope * slope * turn_range_rad
            {
                log.push(format!("turns per cycle {per_cycle:.2?}"));
                break 'grasp;
            }
            if turn_rad >= min_turn_rad && cycles < max_cycles {
                stalled = 0;
                continue;
            }
            if turn_rad >= min_turn_rad {
                log.push(format!("turns per cycle {per_cycle:.2?}"));
                return end(r, log, "failed_unscrew: turned but not free".into(), cycles, turned_held);
            }
            if stalled + 1 < max_stalled && cycles < max_cycles {
                stalled += 1;
                continue;
            }
            if stall_regrasps < max_stall_regrasps && cycles < max_cycles {
                stalled = 0;
                stall_regrasps += 1;
                lid_grasps = 0;
                log.push(format!("stalled at cycle {cycles}: grasp again; turns per cycle {per_cycle:.2?}"));
                per_cycle.clear();
                if let Err(e) = reopen_and_back_off(r) {
                    return end(r, log, format!("failed_reach: back-off: {e}"), cycles, turned_held);
                }
                continue 'grasp;
            }
            log.push(format!("turns per cycle {per_cycle:.2?}"));
            return end(r, log, "failed_unscrew: the lid does not turn".into(), cycles, turned_held);
        }
    }
    // take_free_lid, lift, check_lifted.
    let g = r.grasp(Side::Right, &turn_grasp);
    log.push(format!("the free lid grasped: {} {:.1?} {:?}", g.success, g.forces_n, g.reason));
    if !g.success {
        return end(r, log, format!("failed_grasp: the free lid: {:?}", g.reason), cycles, turned_held);
    }
    // The chart's lift: 6 cm straight out of the palm at 0.3 of the speed limits.
    if let Err(e) = r.back_off(Side::Right, 0.06, 0.3) {
        return end(r, log, format!("failed_unscrew: lift: {e}"), cycles, turned_held);
    }
    r.wait(1.0);
    let t = r.truth();
    let rise = t.lid_rise_m;
    if rise >= 0.02 && t.lid_off && r.in_hand_m(Side::Right, &t.world_from_lid).norm() < 0.15 {
        end(r, log, "opened".into(), cycles, turned_held)
    } else {
        end(
            r,
            log,
            format!("failed_unscrew: the lid stayed on the jar (rise {:.1} mm)", rise * 1e3),
            cycles,
            turned_held,
        )
    }
}
