//! `calibrate_folder` on chessboard images rendered with a known camera recovers it, and the
//! file it writes is read back by `CameraModel::load`.

use ambidex_vision::calibrate::{calibrate_folder, Chessboard};
use ambidex_vision::camera::CameraModel;
use ambidex_vision::synth::{self, facing_pose, Patch, RenderOptions, Texture};
use rand::{Rng, SeedableRng};
#[path = "../../tests/support/tempdir.rs"]
mod tempdir;
use tempdir::TempDir;

#[test]
fn recovers_rendered_intrinsics() {
    let mut truth = CameraModel::pinhole(640, 480, 560.0, 560.0, 322.0, 236.0);
    truth.distortion = vec![-0.12, 0.06, 0.0, 0.0, 0.0];
    // 9 x 6 inner corners: 10 x 7 squares of 25 mm.
    let board = Chessboard { cols: 9, rows: 6, square_m: 0.025 };
    let texture = Texture::Chessboard { cols: 10, rows: 7, square_m: 0.025, margin_m: 0.02 };
    let dir = TempDir::new("vision-calib");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for k in 0..10 {
        let pose = facing_pose(
            [rng.gen_range(-0.06..0.06), rng.gen_range(-0.04..0.04), rng.gen_range(0.45..0.6)],
            rng.gen_range(-35.0..35.0),
            rng.gen_range(-35.0..35.0),
            rng.gen_range(-15.0..15.0),
        );
        let px = synth::render(
            &truth,
            &[Patch { camera_from_patch: pose, texture: texture.clone() }],
            &RenderOptions { supersampling: 3, noise_sigma: 1.5, seed: k, background: 90 },
        );
        let m = synth::gray_mat(640, 480, &px).unwrap();
        ambidex_vision::marker::write_image(&dir.join(format!("view_{k:02}.png")), &m).unwrap();
    }
    let cal = calibrate_folder(&dir, &board, true).unwrap();
    eprintln!(
        "rms {:.3} px, used {}, fx {:.2} fy {:.2} cx {:.2} cy {:.2} dist {:?}",
        cal.rms_px,
        cal.used.len(),
        cal.camera.fx(),
        cal.camera.fy(),
        cal.camera.cx(),
        cal.camera.cy(),
        cal.camera.distortion
    );
    assert!(cal.used.len() >= 10, "board found in {} of 12", cal.used.len());
    assert!(cal.rms_px < 0.3, "rms {}", cal.rms_px);
    assert!((cal.camera.fx() / truth.fx() - 1.0).abs() < 0.01);
    assert!((cal.camera.fy() / truth.fy() - 1.0).abs() < 0.01);
    assert!((cal.camera.cx() - truth.cx()).abs() < 3.0 && (cal.camera.cy() - truth.cy()).abs() < 3.0);
    assert!((cal.camera.distortion[0] - truth.distortion[0]).abs() < 0.03);
    // Image-space check: the calibrated model projects like the true one across the image.
    let mut worst = 0.0f64;
    for &(x, y) in &[(0.0, 0.0), (0.15, 0.1), (-0.15, 0.1), (0.15, -0.1), (-0.15, -0.1)] {
        let p = nalgebra::Point3::new(x, y, 0.5);
        worst = worst.max((cal.camera.project(&p).unwrap() - truth.project(&p).unwrap()).norm());
    }
    assert!(worst < 2.5, "projection differs by {worst} px");

    let out = dir.join("camera.yaml");
    cal.camera.save(&out, &[("rms_reprojection_px", cal.rms_px)]).unwrap();
    assert_eq!(CameraModel::load(&out).unwrap(), cal.camera);

    // Too few usable images is an error naming the problem.
    let few = dir.join("few");
    std::fs::create_dir_all(&few).unwrap();
    std::fs::copy(dir.join("view_00.png"), few.join("a.png")).unwrap();
    let e = calibrate_folder(&few, &board, true).unwrap_err().to_string();
    assert!(e.contains("need at least 3"), "{e}");
}
