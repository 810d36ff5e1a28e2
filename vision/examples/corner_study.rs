//! Corner and pose errors of each refinement setting on rendered markers (dev tool).
use ambidex_vision::camera::{repo_path, CameraModel};
use ambidex_vision::detector::{CornerRefinement, Detector, DetectorConfig};
use ambidex_vision::dictionary::DictionaryName;
use ambidex_vision::pose::{position_error_m, rotation_error_rad, PoseEstimator};
use ambidex_vision::synth::{self, facing_pose, Patch, RenderOptions, Texture};
use rand::{Rng, SeedableRng};

fn main() {
    let cam = CameraModel::load(repo_path("config/camera.yaml")).unwrap();
    let d = DictionaryName::parse("4x4_50").unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    let mut poses =
        vec![facing_pose([0.0, 0.0, 0.6], 30.0, 0.0, 0.0), facing_pose([0.0, 0.0, 0.6], 60.0, 0.0, 0.0)];
    for _ in 0..20 {
        poses.push(facing_pose(
            [rng.gen_range(-0.2..0.2), rng.gen_range(-0.1..0.1), rng.gen_range(0.55..0.65)],
            rng.gen_range(-45.0..45.0),
            rng.gen_range(-45.0..45.0),
            rng.gen_range(-180.0..180.0),
        ));
    }
    let imgs: Vec<_> = poses
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let px = synth::render(
                &cam,
                &[Patch { camera_from_patch: *p, texture: Texture::marker(d, 1, 0.04, 0.04 / 6.0).unwrap() }],
                &RenderOptions { noise_sigma: 2.0, seed: i as u64, ..Default::default() },
            );
            synth::gray_mat(1280, 720, &px).unwrap()
        })
        .collect();
    let est = PoseEstimator::new(cam.clone()).unwrap();
    let settings: Vec<(&str, DetectorConfig)> = vec![
        ("none", DetectorConfig { corner_refinement: CornerRefinement::None, ..Default::default() }),
        (
            "subpix w5",
            DetectorConfig {
                corner_refinement: CornerRefinement::Subpix,
                corner_refinement_win_size: 5,
                ..Default::default()
            },
        ),
        (
            "subpix w3",
            DetectorConfig {
                corner_refinement: CornerRefinement::Subpix,
                corner_refinement_win_size: 3,
                ..Default::default()
            },
        ),
        (
            "subpix w2",
            DetectorConfig {
                corner_refinement: CornerRefinement::Subpix,
                corner_refinement_win_size: 2,
                ..Default::default()
            },
        ),
        (
            "subpix w5 acc.01",
            DetectorConfig {
                corner_refinement: CornerRefinement::Subpix,
                corner_refinement_min_accuracy: 0.01,
                ..Default::default()
            },
        ),
        ("edge_fit", DetectorConfig { corner_refinement: CornerRefinement::EdgeFit, ..Default::default() }),
        ("contour", DetectorConfig { corner_refinement: CornerRefinement::Contour, ..Default::default() }),
        ("apriltag", DetectorConfig { corner_refinement: CornerRefinement::Apriltag, ..Default::default() }),
    ];
    for (name, cfg) in settings {
        let det = Detector::new(cfg).unwrap();
        let (mut max_px, mut sum_px, mut n, mut max_mm, mut max_deg, mut bias) =
            (0.0f64, 0.0, 0, 0.0f64, 0.0f64, 0.0);
        let mut miss = 0;
        for (p, img) in poses.iter().zip(&imgs) {
            let f = det.detect(img).unwrap();
            if f.len() != 1 {
                miss += 1;
                continue;
            }
            let gt = synth::marker_corners_px(&cam, p, 0.04).unwrap();
            let cx = gt.iter().map(|q| q.coords).sum::<nalgebra::Vector2<f64>>() / 4.0;
            for (c, g) in f[0].corners_px.iter().zip(&gt) {
                let e = (c - g).norm();
                max_px = max_px.max(e);
                sum_px += e;
                n += 1;
                // Positive = corner found outside the true one (marker looks larger).
                bias += (c.coords - cx).norm() - (g.coords - cx).norm();
            }
            let mp = est.marker_pose(&f[0], 0.04).unwrap();
            max_mm = max_mm.max(position_error_m(&mp.camera_from_marker, p) * 1e3);
            max_deg = max_deg.max(rotation_error_rad(&mp.camera_from_marker, p).to_degrees());
        }
        println!("{name:<18} miss {miss} corner mean {:.3} max {:.3} px radial bias {:+.3} px | pose max {max_mm:.2} mm {max_deg:.2} deg", sum_px / n as f64, max_px, bias / n as f64);
    }
}
