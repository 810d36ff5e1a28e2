//! The `ambidex sim` commands as the binary calls them.

use crate::tempdir;
use ambidex::sim::cli::{bench, run, Command};
use ambidex::sim::Scenario;
use std::path::{Path, PathBuf};
use tempdir::TempDir;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `ambidex sim run config/scenarios/handover.yaml --script SCRIPT --json`.
fn run_handover(script: PathBuf) -> anyhow::Result<i32> {
    run(Command::Run {
        scenario: root().join("config/scenarios/handover.yaml"),
        script,
        json: true,
        seed: None,
        frames: None,
        frame_every_s: 0.5,
        snapshot: None,
    })
}

#[test]
fn run_with_a_script_exits_zero_and_bad_script_is_an_error() {
    let dir = TempDir::new("sim-cli");
    let snap = dir.join("end.png");
    let code = run(Command::Run {
        scenario: root().join("config/scenarios/small_lid_stuck.yaml"),
        script: root().join("config/scenarios/scripts/close_right_hand.yaml"),
        json: false,
        seed: Some(4),
        frames: None,
        frame_every_s: 0.5,
        snapshot: Some(snap.clone()),
    })
    .unwrap();
    assert_eq!(code, 0);
    // `--snapshot`: a PNG of four 400 x 300 views side by side (its IHDR chunk).
    let png = std::fs::read(&snap).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let be = |i: usize| u32::from_be_bytes(png[i..i + 4].try_into().unwrap());
    assert_eq!((be(16), be(20)), (1600, 300));
    let bad = dir.join("bad_script.yaml");
    std::fs::write(&bad, "duration_s: 1\ncommands:\n  - {at_s: 0, group: right_hand, q_rad: [0.1]}\n")
        .unwrap();
    let e = run_handover(bad).unwrap_err();
    assert!(e.to_string().contains("commands[0]") && e.to_string().contains("24"), "{e}");
    // An arm posture through the table is refused by the safety controller, with the reason.
    let unsafe_arm = dir.join("unsafe_arm.yaml");
    std::fs::write(
        &unsafe_arm,
        "duration_s: 1\ncommands:\n  - {at_s: 0, group: right_arm, q_rad: [0, 0, 0, 0, 0, 0, 0]}\n",
    )
    .unwrap();
    let e = run_handover(unsafe_arm).unwrap_err().to_string();
    assert!(e.contains("commands[0]: group `right_arm`") && e.contains("refused"), "{e}");
    assert!(e.contains("security box") || e.contains("clearance"), "{e}");
}

#[test]
fn bench_reports_its_figures() {
    let b = bench(&Scenario::default(), Path::new(&root()), 0.05, 1).unwrap();
    assert!(b.realtime_factor > 0.0 && b.render_ms > 0.0);
    assert_eq!((b.width, b.height), (1280, 720));
    assert_eq!(b.physics_rate_hz, 500.0);
}

/// `ambidex demo jar` with a scenario that is not there, or a lid outside the scenario's range:
/// a clear error naming the file or the field, exit code 2, before the robot moves.
#[test]
fn the_jar_demo_refuses_a_missing_scenario_and_a_bad_lid() {
    let port = crate::common::port().to_string();
    let demo = |args: &[&str]| {
        std::process::Command::new(crate::common::exe())
            .args(["--port", &port, "demo", "jar"])
            .args(args)
            .current_dir(root())
            .env("RUST_LOG", "off")
            .output()
            .unwrap()
    };
    let o = demo(&["--scenario", "no/such/scenario.yaml"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("no/such/scenario.yaml") && err.contains("did not start"), "{err}");
    let o = demo(&["--lid-radius-m=0.5"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("`jar.lid_radius_m`: 0.5 is outside"), "{err}");
}
