//! Shipped scenarios load and build; bad scenario files are located errors.

use crate::tempdir;
use ambidex::sim::{Scenario, SimError, World};
use std::path::Path;
use tempdir::TempDir;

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
    let dir = TempDir::new("sim-test");
    let p = dir.join("bad.yaml");
    std::fs::write(&p, "name: bad\njar:\n  lid_radius_m: 0.02\n  thread: {pich_m: 0.003}\n").unwrap();
    let e = Scenario::load(&p).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, SimError::Parse { line: 4, .. }), "{msg}");
    assert!(msg.contains("bad.yaml:4:") && msg.contains("pich_m"), "{msg}");
    // The jar's substeps cannot be fewer than the cell's.
    let e = Scenario::parse("physics: {solver_iterations: 8, object_solver_iterations: 4}", &p).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("physics.object_solver_iterations") && msg.contains("8..=50"), "{msg}");
    let e = Scenario::load(&dir.join("missing.yaml")).unwrap_err();
    assert!(matches!(e, SimError::Io { .. }), "{e}");
    // A scenario naming a missing cell file, or a cell whose URDF is missing or broken, fails
    // with the path, not a panic.
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let s = Scenario::parse("robot: {cell: config/nope.yaml}", &p).unwrap();
    let e = World::from_scenario(&s, repo).err().unwrap();
    assert!(e.to_string().contains("nope.yaml"), "{e}");
    let geometry = std::fs::read_to_string(repo.join("config/cell_geometry.yaml")).unwrap();
    let cell = dir.join("cell.yaml");
    std::fs::write(&cell, geometry.replace("config/robots/ambidex_cell.urdf", "config/robots/nope.urdf"))
        .unwrap();
    let s = Scenario::parse(&format!("robot: {{cell: {}}}", cell.display()), &p).unwrap();
    let e = World::from_scenario(&s, repo).err().unwrap();
    assert!(e.to_string().contains("nope.urdf"), "{e}");
    let urdf = dir.join("broken.urdf");
    let text = std::fs::read_to_string(repo.join("config/robots/ambidex_cell.urdf")).unwrap();
    std::fs::write(&urdf, text.replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 0\"/>", 1)).unwrap();
    std::fs::write(&cell, geometry.replace("config/robots/ambidex_cell.urdf", &urdf.display().to_string()))
        .unwrap();
    let e = World::from_scenario(&s, repo).err().unwrap();
    // The kinematics' loader locates it: the file, the line and the joint.
    let msg = e.to_string();
    assert!(msg.contains("broken.urdf") && msg.contains("right_j1") && msg.contains("zero"), "{msg}");
    // The robot off, the same broken cell still fails: the table and frame come from it.
    let s = Scenario::parse(&format!("robot: {{enabled: false, cell: {}}}", cell.display()), &p).unwrap();
    assert!(World::from_scenario(&s, repo).is_err());
    // A cell geometry naming a link the URDF lacks names the field.
    std::fs::write(&cell, geometry.replace("flange_link: right_flange", "flange_link: right_flang")).unwrap();
    let s = Scenario::parse(&format!("robot: {{cell: {}}}", cell.display()), &p).unwrap();
    let msg = World::from_scenario(&s, repo).err().unwrap().to_string();
    assert!(msg.contains("arms.right.flange_link") && msg.contains("right_flang"), "{msg}");
}
