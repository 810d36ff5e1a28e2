//! `ambidex vision calibrate-mounting`'s core on the simulated camera's pixels: the camera's
//! mounting (world_from_camera) measured from the marker board on the table
//! (`config/boards/table.yaml`, drawn by the simulator where the file says), for the cell's
//! mounting and for a camera moved and turned, over seeds (pixel noise and the jar's place).
#![cfg(feature = "vision")]

use crate::common;
use ambidex::sim::{Scenario, World};
use ambidex_vision::camera::CameraModel;
use ambidex_vision::config::VisionConfig;
use ambidex_vision::detector::{Detector, DetectorConfig};
use ambidex_vision::mounting::{measure_mounting, Mounting};
use ambidex_vision::objects::ObjectSet;
use ambidex_vision::pose::{position_error_m, rotation_error_rad};
use ambidex_vision::source::RawFrame;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn measure(scenario: &Scenario) -> Result<Mounting, ambidex_vision::VisionError> {
    let mut w = World::from_scenario(scenario, &root()).unwrap();
    w.run_until(0.2);
    let img = w.render_camera();
    let (width, height) = (img.width as usize, img.height as usize);
    let mat = RawFrame::new(img.data, width, height, width, 0.0).unwrap().to_mat().unwrap();
    let board = ObjectSet::load(root().join("config/boards/table.yaml")).unwrap();
    let cfg = VisionConfig::load(root().join("config/vision.yaml")).unwrap();
    let camera = CameraModel::load(root().join(&cfg.camera)).unwrap();
    let detector = Detector::new(DetectorConfig { dictionary: board.dictionary, ..cfg.detector }).unwrap();
    measure_mounting(&mat, camera, &detector, &board)
}

fn handover() -> Scenario {
    Scenario::load(&root().join("config/scenarios/handover.yaml")).unwrap()
}

/// Over the cell's mounting and one 6 cm off and turned by 3 and 5 degrees, seeds 1 to 4 each
/// (on 2026-12-24: 0.29-0.32 mm and 0.04 deg from all four markers at the cell's mounting,
/// 0.22-0.67 mm and 0.011-0.037 deg from the two the moved camera sees; `--nocapture` prints
/// them). The margins are three times the worst.
#[test]
fn the_camera_mounting_is_measured_from_the_board_on_the_table() {
    let cell = handover();
    assert!(cell.board.is_some(), "the hand-over cell has its board on the table");
    let mounted =
        ambidex::sim::scenario::MountingFile::load(&root().join(cell.camera.mounting.as_ref().unwrap()))
            .unwrap()
            .world_from_camera;
    let mut moved = mounted;
    moved.xyz_m = [moved.xyz_m[0] - 0.04, moved.xyz_m[1] + 0.04, moved.xyz_m[2] + 0.02];
    moved.rpy_rad =
        [moved.rpy_rad[0] + 3f64.to_radians(), moved.rpy_rad[1], moved.rpy_rad[2] - 5f64.to_radians()];
    let (mut worst_mm, mut worst_deg, mut worst_px) = (0.0f64, 0.0f64, 0.0f64);
    for (name, pose) in [("cell", mounted), ("moved", moved)] {
        for seed in 1..=4 {
            let mut s = cell.clone();
            s.seed = seed;
            s.camera.mounting = None;
            s.camera.pose = pose;
            let m = measure(&s).unwrap_or_else(|e| panic!("{name} seed {seed}: {e}"));
            let truth = pose.isometry();
            let mm = position_error_m(&m.world_from_camera, &truth) * 1e3;
            let deg = rotation_error_rad(&m.world_from_camera, &truth).to_degrees();
            println!(
                "{name} seed {seed}: markers {:?}, {mm:.2} mm, {deg:.3} deg, RMS {:.3} px",
                m.marker_ids, m.reprojection_rms_px
            );
            assert!(m.marker_ids.len() >= 2, "{name} seed {seed}: only markers {:?}", m.marker_ids);
            worst_mm = worst_mm.max(mm);
            worst_deg = worst_deg.max(deg);
            worst_px = worst_px.max(m.reprojection_rms_px);
        }
    }
    println!("worst: {worst_mm:.2} mm, {worst_deg:.3} deg, RMS {worst_px:.3} px");
    assert!(worst_mm < MAX_POSITION_MM, "the mounting measured {worst_mm:.2} mm off");
    assert!(worst_deg < MAX_ROTATION_DEG, "the mounting measured {worst_deg:.3} deg off");
}

const MAX_POSITION_MM: f64 = 2.0;
const MAX_ROTATION_DEG: f64 = 0.12;

/// A camera that does not see the board fails, saying which markers it saw and which it needs.
#[test]
fn without_the_board_in_view_the_mounting_fails_and_says_why() {
    let mut s = handover();
    s.board = None;
    let e = measure(&s).unwrap_err().to_string();
    assert!(e.contains("sees 0 of the board's markers [10, 11, 12, 13]") && e.contains("at least 2"), "{e}");
    // The jar's markers are seen, and named as not the board's.
    assert!(e.contains("other markers: [") && !e.contains("other markers: []"), "{e}");
}

/// As a user runs it: `ambidex sim render` writes the hand-over cell's frame, `ambidex vision
/// calibrate-mounting` reads it and prints and writes the mounting, which loads as the cell's
/// mounting file; a frame without the board exits non-zero and says why.
#[test]
fn calibrate_mounting_from_a_rendered_frame_on_the_command_line() {
    use common::{exe, TempDir};
    use std::process::Command;
    let dir = TempDir::new("mounting-cli");
    let frame = dir.0.join("frame.pgm");
    let run = |args: &[&str]| {
        let out = Command::new(exe()).args(args).current_dir(root()).output().unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).to_string(),
            String::from_utf8_lossy(&out.stderr).to_string(),
        )
    };
    let (code, _, err) =
        run(&["sim", "render", "config/scenarios/handover.yaml", "--out", frame.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let written = dir.0.join("mounting.yaml");
    let (code, out, err) = run(&[
        "vision",
        "calibrate-mounting",
        frame.to_str().unwrap(),
        "-o",
        written.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(out.lines().last().unwrap()).unwrap();
    assert_eq!(v["marker_ids"], serde_json::json!([10, 11, 12, 13]), "{v}");
    let measured = ambidex::sim::scenario::MountingFile::load(&written).unwrap().world_from_camera;
    let truth = ambidex::sim::scenario::MountingFile::load(&root().join("config/camera_mounting.yaml"))
        .unwrap()
        .world_from_camera;
    let mm = position_error_m(&measured.isometry(), &truth.isometry()) * 1e3;
    let deg = rotation_error_rad(&measured.isometry(), &truth.isometry()).to_degrees();
    assert!(mm < MAX_POSITION_MM && deg < MAX_ROTATION_DEG, "{mm:.2} mm, {deg:.3} deg: {v}");

    // The jar's scenario without its board: the jar's markers only.
    let scenario = dir.0.join("no_board.yaml");
    let text = std::fs::read_to_string(root().join("config/scenarios/handover.yaml")).unwrap();
    std::fs::write(&scenario, text.replace("board: config/boards/table.yaml", "")).unwrap();
    let (code, _, err) =
        run(&["sim", "render", scenario.to_str().unwrap(), "--out", frame.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = run(&["vision", "calibrate-mounting", frame.to_str().unwrap()]);
    assert_ne!(code, Some(0));
    assert!(err.contains("frame.pgm") && err.contains("sees 0 of the board's markers"), "{err}");
}
