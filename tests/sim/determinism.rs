//! Same scenario and seed => bit-identical trajectories; a different seed => a different
//! jar pose (the person's jitter).

use ambidex::sim::script::{run_script, Script};
use ambidex::sim::{Scenario, World};
use std::path::Path;

fn trajectory(seed: u64) -> Vec<u64> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut s = Scenario::load(&root.join("config/scenarios/handover.yaml")).unwrap();
    s.seed = seed;
    let script = Script::load(&root.join("config/scenarios/scripts/close_right_hand.yaml")).unwrap();
    let mut script = script;
    script.duration_s = 0.6;
    script.sample_every_s = 0.02;
    let mut w = World::from_scenario(&s, root).unwrap();
    let report = run_script(&mut w, &script, Some(0.3), |_, _| {}).unwrap();
    let mut bits = Vec::new();
    for smp in &report.samples {
        let gt = &smp.ground_truth;
        bits.extend(gt.world_from_jar.translation.vector.iter().map(|v| v.to_bits()));
        bits.extend(gt.world_from_lid.rotation.coords.iter().map(|v| v.to_bits()));
        for g in &smp.joint_states {
            bits.extend(g.position_rad.iter().map(|v| v.to_bits()));
        }
        for f in &smp.fingertip_forces {
            bits.push(f.pressure_n.to_bits());
        }
    }
    bits
}

#[test]
fn same_seed_gives_bit_identical_trajectories() {
    let a = trajectory(11);
    let b = trajectory(11);
    assert!(a.len() > 100);
    assert_eq!(a, b);
    let c = trajectory(12);
    assert_ne!(a, c);
}
