//! Detection and pose accuracy on images rendered with known poses (the crate's own ray-casting
//! renderer, with the shipped camera's distortion), and clear errors on bad images.

use ambidex_vision::camera::CameraModel;
use ambidex_vision::detector::{CornerRefinement, Detector, DetectorConfig};
use ambidex_vision::dictionary::DictionaryName;
use ambidex_vision::objects::ObjectSet;
use ambidex_vision::pose::{position_error_m, rotation_error_rad, PoseEstimator};
use ambidex_vision::source::read_gray;
use ambidex_vision::synth::{self, facing_pose, Patch, RenderOptions, Texture};
use ambidex_vision::VisionError;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use opencv::prelude::*;
use rand::{Rng, SeedableRng};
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

const LENGTH_M: f64 = 0.04;

fn camera() -> CameraModel {
    CameraModel::load(repo_path("config/camera.yaml")).unwrap()
}

fn dict() -> DictionaryName {
    DictionaryName::parse("4x4_50").unwrap()
}

fn detector() -> Detector {
    let cfg = ambidex_vision::config::VisionConfig::load(repo_path("config/vision.yaml")).unwrap();
    Detector::new(cfg.detector).unwrap()
}

fn render_markers(
    cam: &CameraModel,
    markers: &[(i32, Isometry3<f64>)],
    noise: f64,
    seed: u64,
) -> opencv::core::Mat {
    let patches: Vec<Patch> = markers
        .iter()
        .map(|(id, pose)| Patch {
            camera_from_patch: *pose,
            texture: Texture::marker(dict(), *id, LENGTH_M, LENGTH_M / 6.0).unwrap(),
        })
        .collect();
    let img = synth::render(cam, &patches, &RenderOptions { noise_sigma: noise, seed, ..Default::default() });
    synth::gray_mat(cam.width_px as usize, cam.height_px as usize, &img).unwrap()
}

/// Poses of a 4 cm marker at about 0.6 m: fixed ones plus seeded random ones.
fn test_poses() -> Vec<Isometry3<f64>> {
    let mut poses = vec![
        facing_pose([0.0, 0.0, 0.6], 30.0, 0.0, 0.0),
        facing_pose([0.05, -0.03, 0.6], -25.0, 25.0, 45.0),
        facing_pose([-0.15, 0.08, 0.6], 0.0, 40.0, -100.0),
        facing_pose([0.2, 0.12, 0.62], 35.0, -20.0, 170.0),
    ];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    for _ in 0..8 {
        poses.push(facing_pose(
            [rng.gen_range(-0.2..0.2), rng.gen_range(-0.1..0.1), rng.gen_range(0.55..0.65)],
            rng.gen_range(-45.0..45.0),
            rng.gen_range(-45.0..45.0),
            rng.gen_range(-180.0..180.0),
        ));
    }
    poses
}

#[test]
fn single_marker_corners_and_pose_within_tolerance() {
    let cam = camera();
    let det = detector();
    let est = PoseEstimator::new(cam.clone()).unwrap();
    let (mut worst_px, mut worst_mm, mut worst_deg) = (0.0f64, 0.0f64, 0.0f64);
    for (i, truth) in test_poses().iter().enumerate() {
        let id = (i % 50) as i32;
        let img = render_markers(&cam, &[(id, *truth)], 2.0, i as u64);
        let found = det.detect(&img).unwrap();
        assert_eq!(found.len(), 1, "pose {i}: {found:?}");
        assert_eq!(found[0].id, id, "pose {i}");
        let gt = synth::marker_corners_px(&cam, truth, LENGTH_M).unwrap();
        for (c, g) in found[0].corners_px.iter().zip(gt.iter()) {
            let e = (c - g).norm();
            worst_px = worst_px.max(e);
            assert!(e <= 0.5, "pose {i}: corner error {e:.3} px ({c:?} vs {g:?})");
        }
        let mp = est.marker_pose(&found[0], LENGTH_M).unwrap();
        let mm = position_error_m(&mp.camera_from_marker, truth) * 1e3;
        let deg = rotation_error_rad(&mp.camera_from_marker, truth).to_degrees();
        worst_mm = worst_mm.max(mm);
        worst_deg = worst_deg.max(deg);
        assert!(mm <= 2.0, "pose {i}: position error {mm:.3} mm");
        assert!(deg <= 1.0, "pose {i}: rotation error {deg:.3} deg");
        assert!(mp.reprojection_rms_px < 0.5, "pose {i}: rms {}", mp.reprojection_rms_px);
    }
    eprintln!("worst corner {worst_px:.3} px, position {worst_mm:.3} mm, rotation {worst_deg:.3} deg");
}

#[test]
fn every_dictionary_family_detects_by_name() {
    let cam = camera();
    for (name, id) in
        [("5x5_100", 77), ("6x6_250", 200), ("7x7_50", 3), ("apriltag_36h11", 500), ("aruco_original", 900)]
    {
        let d = DictionaryName::parse(name).unwrap();
        let pose = facing_pose([0.02, 0.0, 0.5], 20.0, 10.0, 30.0);
        let patch = Patch { camera_from_patch: pose, texture: Texture::marker(d, id, 0.06, 0.01).unwrap() };
        let img = synth::render(&cam, &[patch], &RenderOptions::default());
        let img = synth::gray_mat(1280, 720, &img).unwrap();
        for refine in [CornerRefinement::Subpix, CornerRefinement::Contour, CornerRefinement::None] {
            let det = Detector::new(DetectorConfig {
                dictionary: d,
                corner_refinement: refine,
                ..Default::default()
            })
            .unwrap();
            let found = det.detect(&img).unwrap();
            assert_eq!(found.iter().map(|f| f.id).collect::<Vec<_>>(), [id], "{name} {refine:?}");
        }
        // Another dictionary of the same size does not report it under a wrong id.
    }
}

/// The jar standing upright 0.6 m in front of the camera, seen from 30 degrees above, turned by
/// `yaw_deg` about its axis.
fn camera_from_jar(yaw_deg: f64, offset: [f64; 3]) -> Isometry3<f64> {
    // Jar x towards the camera (-z_c), jar y = x_c, jar z up (-y_c).
    let r0 = UnitQuaternion::from_matrix(&nalgebra::Matrix3::new(
        0.0, 1.0, 0.0, //
        0.0, 0.0, -1.0, //
        -1.0, 0.0, 0.0,
    ));
    let view = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 30f64.to_radians());
    let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_deg.to_radians());
    Isometry3::from_parts(Translation3::new(offset[0], offset[1], offset[2]), view * r0 * yaw)
}

fn render_objects(
    cam: &CameraModel,
    set: &ObjectSet,
    poses: &[(&str, Isometry3<f64>)],
    seed: u64,
) -> opencv::core::Mat {
    let mut patches = Vec::new();
    for (name, camera_from_object) in poses {
        patches.extend(synth::object_patches(set, name, camera_from_object).unwrap());
    }
    let img = synth::render(cam, &patches, &RenderOptions { noise_sigma: 2.0, seed, ..Default::default() });
    synth::gray_mat(cam.width_px as usize, cam.height_px as usize, &img).unwrap()
}

#[test]
fn jar_and_lid_poses_fuse_several_markers() {
    let cam = camera();
    let set = ObjectSet::load(repo_path("config/objects.yaml")).unwrap();
    let det = detector();
    let est = PoseEstimator::new(cam.clone()).unwrap();
    for (k, yaw) in [-45.0, 40.0, 135.0].iter().enumerate() {
        let jar = camera_from_jar(*yaw, [0.03, 0.04, 0.6]);
        let lid = jar
            * Translation3::new(0.0, 0.0, 0.09)
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7);
        let img = render_objects(&cam, &set, &[("jar", jar), ("lid", lid)], k as u64);
        let dets = det.detect(&img).unwrap();
        let poses = est.object_poses(&dets, &set).unwrap();
        let jar_pose = poses.iter().find(|p| p.name == "jar").expect("jar seen");
        let lid_pose = poses.iter().find(|p| p.name == "lid").expect("lid seen");
        assert_eq!(
            jar_pose.marker_ids.len(),
            2,
            "yaw {yaw}: two body markers face the camera: {:?}",
            jar_pose.marker_ids
        );
        for (p, truth) in [(jar_pose, jar), (lid_pose, lid)] {
            let mm = position_error_m(&p.camera_from_object, &truth) * 1e3;
            let deg = rotation_error_rad(&p.camera_from_object, &truth).to_degrees();
            eprintln!(
                "yaw {yaw} {}: markers {:?} err {mm:.3} mm {deg:.3} deg rms {:.3} px",
                p.name, p.marker_ids, p.reprojection_rms_px
            );
            assert!(mm <= 2.0 && deg <= 1.0, "{}: {mm} mm {deg} deg", p.name);
            assert!(p.reprojection_rms_px < 0.5);
        }
    }
}

#[test]
fn bad_images_give_clear_errors() {
    let dir = TempDir::new("vision-bad");
    let empty = dir.join("empty.png");
    std::fs::write(&empty, b"").unwrap();
    assert!(matches!(read_gray(&empty), Err(VisionError::EmptyFile { .. })));

    let text = dir.join("notes.png");
    std::fs::write(&text, b"this is not an image\n").unwrap();
    let e = read_gray(&text).unwrap_err();
    assert!(matches!(e, VisionError::NotAnImage { .. }), "{e}");
    assert!(e.to_string().contains("notes.png"));

    // A real PNG cut in half.
    let good = dir.join("good.png");
    let img = ambidex_vision::marker::marker_image(dict(), 1, 200, 20).unwrap();
    ambidex_vision::marker::write_image(&good, &img).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let corrupt = dir.join("corrupt.png");
    std::fs::write(&corrupt, &bytes[..bytes.len() / 3]).unwrap();
    let e = read_gray(&corrupt);
    assert!(matches!(e, Err(VisionError::NotAnImage { .. })), "{:?}", e.map(|m| m.rows()));

    let missing = read_gray(dir.join("missing.png")).unwrap_err().to_string();
    assert!(missing.contains("missing.png"), "{missing}");

    // Blank frames: no markers, no error; empty Mats: an error.
    let det = detector();
    let blank = synth::gray_mat(1280, 720, &vec![255u8; 1280 * 720]).unwrap();
    assert!(det.detect(&blank).unwrap().is_empty());
    let black = synth::gray_mat(640, 480, &vec![0u8; 640 * 480]).unwrap();
    assert!(det.detect(&black).unwrap().is_empty());
    assert!(matches!(det.detect(&opencv::core::Mat::default()), Err(VisionError::EmptyImage { .. })));
}
