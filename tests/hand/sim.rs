//! The cap-turning manifold on the simulated Shadow hand: `ukr_cycle` over a lid held in place
//! (the person holds the jar) turns it by fingertip friction, for trained and unseen radii.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use ambidex::hand::cycle::{ukr_cycle, CycleParams};
use ambidex::hand::grasp::RoutineConfig;
use ambidex::hand::sim_backend::{cap_turning_world, SimHand, CAP_TURNING_HAND};
use ambidex::hand::ukr::UkrManifold;
use ambidex::hand::{HandBackend, HandModel};
use ambidex::sim::scenario::{JarSpec, ThreadSpec};
use ambidex::sim::World;

const HAND: &str = "config/robots/shadow_hand_right.urdf";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The cap-turning world (`hand::sim_backend::cap_turning_world`) for a lid of `radius_m`:
/// the hand on a stand over the lid of a jar the person holds.
///
/// The thread is the default jar's closed with the same preload
/// (`JarSpec::thread_for_lid_radius`): the default's torques (0.04 N m to start turning,
/// 0.025 N m while turning, on the 3.4 cm lid) scaled by r / 3.4 cm, so that the fingertips must
/// push the same tangential force at every rim (1.2 N to start it).
fn world_with_hand_over_lid(radius_m: f64) -> World {
    let default_jar = JarSpec::default();
    let thread =
        ThreadSpec { pitch_m: 0.002, turns_to_release: 3.0, ..default_jar.thread_for_lid_radius(radius_m) };
    let jar = JarSpec { lid_radius_m: radius_m, thread, ..default_jar };
    cap_turning_world(&root(), Path::new(HAND), jar).unwrap()
}

struct Turned {
    turns_per_cycle_deg: f64,
    lid_turns: f64,
    max_force_n: f64,
}

fn turn_lid(radius_m: f64, cycles: u32) -> Turned {
    let mut w = world_with_hand_over_lid(radius_m);
    w.run_until(0.1);
    let ukr = UkrManifold::load(&root().join("skills/cap_turn/manifold.ukr")).unwrap();
    let model = HandModel::load(root().join(HAND)).unwrap();
    let cfg = RoutineConfig::new(model.max_speed_rad_s);
    // The default squeeze, 5 mm.
    let params = CycleParams::new(radius_m, 0.2, cycles);
    let cancel = AtomicBool::new(false);
    let before = w.ground_truth().lid_turns;
    let mut max_force_n = 0.0f64;
    let mut feedback = |f: &ambidex::hand::cycle::CycleFeedback| {
        max_force_n = f.max_forces_n.iter().fold(max_force_n, |a, b| a.max(*b));
        println!("cycle {}: max forces {:?}", f.cycle, f.max_forces_n);
    };
    {
        let mut hand = SimHand::new(&mut w, CAP_TURNING_HAND).unwrap();
        ukr_cycle(&mut hand, &ukr, &params, &cfg, &cancel, &mut feedback).unwrap();
        assert!(hand.last_error.is_none(), "{:?}", hand.last_error);
        let _ = hand.measured();
    }
    let lid_turns = w.ground_truth().lid_turns - before;
    Turned { turns_per_cycle_deg: lid_turns * 360.0 / cycles as f64, lid_turns, max_force_n }
}

/// The manifold turns every lid, the demonstrated 1.5, 2.5 and 3.5 cm and the unseen 2.2 cm,
/// by 30 degrees or more per cycle, with the default 5 mm squeeze at 0.2 Hz (34.6-41.2 deg on
/// 2026-12-17, docs/hand.md).
#[test]
fn ukr_cycle_turns_lids_in_the_simulated_world() {
    let mut per_cycle = Vec::new();
    for radius_m in [0.025, 0.035, 0.015, 0.022] {
        let t = turn_lid(radius_m, 2);
        println!(
            "radius {:.1} cm: lid turned {:.1} deg per cycle ({:.4} turns in 2 cycles), max fingertip force {:.2} N",
            radius_m * 100.0,
            t.turns_per_cycle_deg,
            t.lid_turns,
            t.max_force_n
        );
        assert!(t.max_force_n.is_finite() && t.max_force_n < 40.0, "radius {radius_m}: {} N", t.max_force_n);
        // The thread only unscrews: the lid never turns backwards past its seat.
        assert!(t.lid_turns >= -1e-6, "radius {radius_m}: {} turns", t.lid_turns);
        per_cycle.push((radius_m, t.turns_per_cycle_deg));
    }
    for (radius_m, deg) in &per_cycle {
        assert!(*deg >= 30.0, "radius {radius_m}: {deg:.1} deg per cycle, expected >= 30");
    }
}

/// `ambidex hand cycle --sim` runs the same world from the command line and reports the lid's
/// turn; a lid radius the jar cannot have is an error naming the field.
#[test]
fn hand_cycle_sim_reports_the_lid_turn() {
    let exe = env!("CARGO_BIN_EXE_ambidex");
    let out = std::process::Command::new(exe)
        .args([
            "hand",
            "cycle",
            "skills/cap_turn/manifold.ukr",
            "--radius-m",
            "0.015",
            "--cycles",
            "1",
            "--sim",
        ])
        .current_dir(root())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    let last: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
    let deg = last["lid_turned_per_cycle_deg"].as_f64().unwrap();
    println!("{last}");
    assert!(deg >= 30.0, "{last}");
    assert!(
        (last["thread_static_torque_nm"].as_f64().unwrap() - 0.04 * 0.015 / 0.034).abs() < 1e-9,
        "{last}"
    );
    let out = std::process::Command::new(exe)
        .args(["hand", "cycle", "skills/cap_turn/manifold.ukr", "--radius-m", "0.05", "--sim"])
        .current_dir(root())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("jar.lid_radius_m") && stderr.contains("0.05"), "{stderr}");
}

/// The precision prototype (`hand.grasp precision`) holds lids of 2.5, 3 and 3.4 cm on the
/// simulated hand: thumb, index and middle each press with at least the threshold after the
/// squeeze (without it, a finger that stopped at the first touch relaxes below it).
#[test]
fn the_precision_grasp_holds_lids_in_the_simulated_world() {
    use ambidex::hand::grasp::{grasp, GraspSet};
    let proto = GraspSet::load(&root().join("skills/grasps.yaml")).unwrap().get("precision").unwrap().clone();
    assert!(proto.squeeze_rad > 0.0);
    let model = HandModel::load(root().join(HAND)).unwrap();
    let cfg = RoutineConfig::new(model.max_speed_rad_s);
    for r in [0.025, 0.03, 0.034] {
        let mut w = world_with_hand_over_lid(r);
        w.run_until(0.1);
        let mut hand = SimHand::new(&mut w, CAP_TURNING_HAND).unwrap();
        let o = grasp(&mut hand, &proto, &cfg, &AtomicBool::new(false), &mut |_| {}).unwrap();
        println!("lid {r} m: {:?}", o.forces_n);
        assert!(o.success && o.touching.len() == 3, "lid {r} m: {o:?}");
        assert!(o.forces_n.iter().all(|f| f.is_finite() && *f < 10.0), "lid {r} m: {o:?}");
    }
}
