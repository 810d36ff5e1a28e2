//! Shipped scenarios load and build; bad scenario files are located errors.

use ambidex::sim::{Scenario, SimError, World};
use std::path::Path;

#[test]
fn shipped_scenarios_build() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = root.join("config/scenarios");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) != Some("yaml") {
            continue;
        }
        let mut s = Scenario::load(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        s.robot.enabled = false; // the full cell is exercised by the determinism test
        let mut w = World::from_scenario(&s, root).unwrap();
        w.step();
        n += 1;
    }
    assert!(n >= 3);
}

#[test]
fn bad_scenario_file_is_a_located_error() {
    let dir = std::env::temp_dir().join(format!("ambidex-sim-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("bad.yaml");
    std::fs::write(&p, "name: bad\njar:\n  lid_radius_m: 0.02\n  thread: {pich_m: 0.003}\n").unwrap();
    let e = Scenario::load(&p).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, SimError::Parse { line: 4, .. }), "{msg}");
    assert!(msg.contains("bad.yaml:4:") && msg.contains("pich_m"), "{msg}");
    let e = Scenario::load(&dir.join("missing.yaml")).unwrap_err();
    assert!(matches!(e, SimError::Io { .. }), "{e}");
    // A scenario naming a missing URDF fails with the path, not a panic.
    let s = Scenario::parse("robot: {arm_urdf: config/robots/nope.urdf}", &p).unwrap();
    let e = World::from_scenario(&s, Path::new(env!("CARGO_MANIFEST_DIR"))).err().unwrap();
    assert!(e.to_string().contains("nope.urdf"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
