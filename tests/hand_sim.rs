//! The cap-turning manifold on the simulated Shadow hand: `ukr_cycle` over a lid held in place
//! (the person holds the jar) turns it by fingertip friction, for trained and unseen radii.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use ambidex::hand::cycle::{ukr_cycle, CycleParams};
use ambidex::hand::grasp::RoutineConfig;
use ambidex::hand::sim_backend::SimHand;
use ambidex::hand::ukr::UkrManifold;
use ambidex::hand::{HandBackend, HandModel};
use ambidex::kinematics::chain::SerialChain;
use ambidex::kinematics::urdf_loader::load_urdf_file;
use ambidex::sim::scenario::JarSpec;
use ambidex::sim::{Scenario, World};
use nalgebra as na;

const HAND: &str = "config/robots/shadow_hand_right.urdf";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A world with a jar of lid radius `radius_m` held by the person, and the right hand on a
/// stand above it, palm down, placed so that the demonstrations' lid circle
/// (`demos::LidGeometry::default`) lies on the lid's rim at mid-height.
///
/// The thread is the default jar's, closed with the same preload: a thread's friction torque
/// is the preload times the thread radius (times the friction and lead terms), so on a lid of
/// radius r it is the default's torques (0.04 N m to start turning, 0.025 N m while turning,
/// on the 3.4 cm lid) scaled by r / 3.4 cm. Either way the fingertips must push the same
/// tangential force at the rim (1.2 N to start it).
fn world_with_hand_over_lid(radius_m: f64) -> World {
    let default_jar = JarSpec::default();
    let scale = radius_m / default_jar.lid_radius_m;
    let (static_nm, dynamic_nm) =
        (default_jar.thread.static_torque_nm * scale, default_jar.thread.dynamic_torque_nm * scale);
    let yaml = format!(
        "robot: {{enabled: false}}\ncamera: {{noise_sigma: 0}}\njar: {{lid_radius_m: {radius_m}, thread: {{pitch_m: 0.002, turns_to_release: 3.0, static_torque_nm: {static_nm}, dynamic_torque_nm: {dynamic_nm}}}}}\n"
    );
    let s = Scenario::parse(&yaml, Path::new("t.yaml")).unwrap();
    let mut w = World::from_scenario(&s, &root()).unwrap();
    let lid = w.ground_truth().world_from_lid;
    let centre_world = lid * na::Point3::new(0.0, 0.0, 0.5 * s.jar.lid_height_m);
    // Palm frame: y up (the palm faces down, -y), fingers along world +x.
    let rot = na::Rotation3::from_matrix_unchecked(na::Matrix3::from_columns(&[
        na::Vector3::y(),
        na::Vector3::z(),
        na::Vector3::x(),
    ]));
    let rot = na::UnitQuaternion::from_rotation_matrix(&rot);
    let c_palm = ambidex::hand::demos::LidGeometry::default().centre_palm_m;
    let world_from_palm =
        na::Isometry3::from_parts(na::Translation3::from(centre_world.coords - (rot * c_palm)), rot);
    let model = load_urdf_file(root().join(HAND)).unwrap();
    let chain = SerialChain::new(&model, "forearm", "palm").unwrap();
    let root_from_palm = chain.fk(&vec![0.0; chain.dof()]);
    let world_from_root = world_from_palm * root_from_palm.inverse();
    w.add_hand_on_stand("right_hand", Path::new(HAND), &world_from_root).unwrap();
    w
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
    let params = CycleParams::new(radius_m, 0.25, cycles);
    let cancel = AtomicBool::new(false);
    let before = w.ground_truth().lid_turns;
    let mut max_force_n = 0.0f64;
    let mut feedback = |f: &ambidex::hand::cycle::CycleFeedback| {
        max_force_n = f.max_forces_n.iter().fold(max_force_n, |a, b| a.max(*b));
        println!("cycle {}: max forces {:?}", f.cycle, f.max_forces_n);
    };
    {
        let mut hand = SimHand::new(&mut w, "right_hand").unwrap();
        ukr_cycle(&mut hand, &ukr, &params, &cfg, &cancel, &mut feedback).unwrap();
        assert!(hand.last_error.is_none(), "{:?}", hand.last_error);
        let _ = hand.measured();
    }
    let lid_turns = w.ground_truth().lid_turns - before;
    Turned { turns_per_cycle_deg: lid_turns * 360.0 / cycles as f64, lid_turns, max_force_n }
}

/// The manifold turns every lid, the demonstrated 1.5, 2.5 and 3.5 cm and the unseen 2.2 cm,
/// by 30 degrees or more per cycle, with the default 5 mm squeeze at 0.25 Hz (over squeezes
/// of 3-6 mm and at 0.2 Hz they turn 31-44 deg, docs/hand.md).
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
