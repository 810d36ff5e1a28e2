//! The `vision detect` / `vision marker` commands as a user runs them: JSON shape, poses,
//! `--draw`, and errors.

use ambidex_vision::camera::CameraModel;
use ambidex_vision::cli::{detect_report, run, Command, DetectArgs};
use ambidex_vision::synth::{self, facing_pose, Patch, RenderOptions, Texture};
use std::path::PathBuf;
#[path = "../../tests/support/tempdir.rs"]
mod tempdir;
use tempdir::TempDir;

/// The repository's copy of a shipped file (the tests run in `vision/`).
fn repo_path(rel: impl AsRef<std::path::Path>) -> std::path::PathBuf {
    let rel = rel.as_ref();
    if rel.is_absolute() {
        return rel.to_path_buf();
    }
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

fn tmp() -> TempDir {
    TempDir::new("vision-cli")
}

fn args(image: PathBuf) -> DetectArgs {
    DetectArgs {
        image,
        dict: Some("4x4_50".into()),
        camera: None,
        marker_length: None,
        objects: None,
        refine: None,
        config: repo_path("config/vision.yaml"),
        draw: None,
        json: true,
    }
}

#[test]
fn marker_then_detect_json_matches_the_spec() {
    let dir = tmp();
    let png = dir.join("m7.png");
    let code =
        run(Command::Marker { dict: "4x4_50".into(), id: 7, px: 240, margin: None, output: png.clone() })
            .unwrap();
    assert_eq!(code, 0);
    let (out, n) = detect_report(&args(png)).unwrap();
    assert_eq!(n, 1);
    let keys: Vec<&String> = out.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["markers", "detect_ms"], "the order of the spec");
    let m = &out["markers"][0];
    assert_eq!(m["id"], 7);
    let corners = m["corners"].as_array().unwrap();
    assert_eq!(corners.len(), 4);
    // 240 px marker in a 40 px quiet zone: corners at the black square's outer edges, in
    // OpenCV's order TL, TR, BR, BL.
    let expect = [[39.5, 39.5], [279.5, 39.5], [279.5, 279.5], [39.5, 279.5]];
    for (c, e) in corners.iter().zip(expect) {
        let (x, y) = (c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
        assert!((x - e[0]).abs() < 1.0 && (y - e[1]).abs() < 1.0, "{c} vs {e:?}");
    }
    assert!(m.get("pose").is_none());
    assert!(out["detect_ms"].as_f64().unwrap() > 0.0);
}

#[test]
fn detect_with_camera_prints_pose_and_draws() {
    let dir = tmp();
    let cam = CameraModel::load(repo_path("config/camera.yaml")).unwrap();
    let truth = facing_pose([0.03, -0.02, 0.6], 20.0, -30.0, 15.0);
    let d = ambidex_vision::dictionary::DictionaryName::parse("4x4_50").unwrap();
    let px = synth::render(
        &cam,
        &[Patch { camera_from_patch: truth, texture: Texture::marker(d, 3, 0.04, 0.007).unwrap() }],
        &RenderOptions::default(),
    );
    let img = dir.join("scene.png");
    ambidex_vision::marker::write_image(&img, &synth::gray_mat(1280, 720, &px).unwrap()).unwrap();
    let drawn = dir.join("drawn.png");
    let mut a = args(img);
    a.camera = Some(repo_path("config/camera.yaml"));
    a.marker_length = Some(0.04);
    a.draw = Some(drawn.clone());
    let (out, _) = detect_report(&a).unwrap();
    let pose = &out["markers"][0]["pose"];
    let p: Vec<f64> = pose["position_m"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let t = truth.translation.vector;
    assert!(((p[0] - t.x).powi(2) + (p[1] - t.y).powi(2) + (p[2] - t.z).powi(2)).sqrt() < 0.002, "{pose}");
    assert!(pose["reprojection_rms_px"].as_f64().unwrap() < 0.5);
    let back = ambidex_vision::source::read_gray(&drawn).unwrap();
    assert_eq!(
        (opencv::prelude::MatTraitConst::cols(&back), opencv::prelude::MatTraitConst::rows(&back)),
        (1280, 720)
    );
}

#[test]
fn detect_errors_are_clear() {
    let dir = tmp();
    let bad = dir.join("bad.jpg");
    std::fs::write(&bad, b"\xff\xd8\xff garbage").unwrap();
    let e = format!("{:#}", detect_report(&args(bad)).unwrap_err());
    assert!(e.contains("bad.jpg") && e.contains("not a decodable image"), "{e}");
    let mut a = args(dir.join("x.png"));
    a.dict = Some("4x4_5O".into());
    let e = format!("{:#}", detect_report(&a).unwrap_err());
    assert!(e.contains("unknown ArUco dictionary"), "{e}");
    let mut a = args(dir.join("x.png"));
    a.marker_length = Some(0.04);
    let e = format!("{:#}", detect_report(&a).unwrap_err());
    assert!(e.contains("--camera"), "{e}");
}
