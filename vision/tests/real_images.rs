//! Real photographs shipped by Debian's `opencv-doc` 4.6.0 package (Apache-2.0, see
//! tests/data/opencv-doc/README.md): the ArUco tutorial's photo of six printed 6x6_250 markers,
//! and OpenCV's `left01..14.jpg` chessboard calibration photos with OpenCV's own calibration
//! result for them.

use ambidex_vision::calibrate::{calibrate_folder, Chessboard};
use ambidex_vision::camera::CameraModel;
use ambidex_vision::detector::{CornerRefinement, Detector, DetectorConfig};
use ambidex_vision::dictionary::DictionaryName;
use ambidex_vision::pose::PoseEstimator;
use ambidex_vision::source::read_gray;
use nalgebra::Vector3;
use opencv::prelude::*;
use std::path::PathBuf;

fn data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/opencv-doc").join(rel)
}

fn detector(refine: CornerRefinement) -> Detector {
    Detector::new(DetectorConfig {
        dictionary: DictionaryName::parse("6x6_250").unwrap(),
        corner_refinement: refine,
        ..Default::default()
    })
    .unwrap()
}

#[test]
fn aruco_tutorial_photo_finds_its_six_markers() {
    let img = read_gray(data("singlemarkersoriginal.jpg")).unwrap();
    let mut per_method = Vec::new();
    for refine in [CornerRefinement::EdgeFit, CornerRefinement::Subpix, CornerRefinement::None] {
        let found = detector(refine).detect(&img).unwrap();
        let ids: Vec<i32> = found.iter().map(|d| d.id).collect();
        // The ids the OpenCV ArUco tutorial reports for this photo.
        assert_eq!(ids, [23, 40, 62, 98, 124, 203], "{refine:?}");
        per_method.push(found);
    }
    // Edge-fit and cornerSubPix corners agree to within a pixel on real edges.
    let mut worst = 0.0f64;
    for (a, b) in per_method[0].iter().zip(&per_method[1]) {
        for (p, q) in a.corners_px.iter().zip(&b.corners_px) {
            worst = worst.max((p - q).norm());
        }
    }
    eprintln!("edge_fit vs subpix: worst corner difference {worst:.3} px");
    assert!(worst < 1.5);
}

/// The six markers are printed on one flat sheet, so their normals must agree. The photo's
/// intrinsics are unknown (a phone photo scaled to 640x480): search the focal length that makes
/// the normals agree best, then require a small spread. Wrong corners cannot agree at any f.
#[test]
fn aruco_tutorial_photo_markers_are_coplanar() {
    let img = read_gray(data("singlemarkersoriginal.jpg")).unwrap();
    let (w, h) = (img.cols() as u32, img.rows() as u32);
    let spread = |refine: CornerRefinement| -> (f64, f64) {
        let found = detector(refine).detect(&img).unwrap();
        let mut best = (f64::MAX, 0.0);
        let mut f = 300.0;
        while f <= 1500.0 {
            let cam = CameraModel::pinhole(w, h, f, f, (w as f64 - 1.0) / 2.0, (h as f64 - 1.0) / 2.0);
            let est = PoseEstimator::new(cam).unwrap();
            let normals: Vec<Vector3<f64>> = found
                .iter()
                .map(|d| est.marker_pose(d, 0.05).unwrap().camera_from_marker.rotation * Vector3::z())
                .collect();
            let mean = normals.iter().sum::<Vector3<f64>>().normalize();
            let worst = normals.iter().map(|n| n.angle(&mean).to_degrees()).fold(0.0, f64::max);
            if worst < best.0 {
                best = (worst, f);
            }
            f += 10.0;
        }
        best
    };
    let (edge_deg, edge_f) = spread(CornerRefinement::EdgeFit);
    let (subpix_deg, _) = spread(CornerRefinement::Subpix);
    let (none_deg, _) = spread(CornerRefinement::None);
    eprintln!(
        "normal spread: edge_fit {edge_deg:.2} deg (at f = {edge_f} px), subpix {subpix_deg:.2} deg, none {none_deg:.2} deg"
    );
    assert!(edge_deg < 5.0, "edge_fit normals spread {edge_deg} deg");
}

#[test]
fn calibrating_opencvs_chessboard_photos_matches_opencvs_result() {
    let reference = CameraModel::load(data("left/left_intrinsics.yml")).unwrap();
    let board = Chessboard { cols: 9, rows: 6, square_m: 0.025 };
    let cal = calibrate_folder(&data("left"), &board, false).unwrap();
    eprintln!(
        "used {} skipped {:?}: rms {:.3} px fx {:.2} fy {:.2} cx {:.2} cy {:.2} (OpenCV's: fx=fy {:.2} cx {:.2} cy {:.2})",
        cal.used.len(), cal.skipped, cal.rms_px, cal.camera.fx(), cal.camera.fy(), cal.camera.cx(), cal.camera.cy(),
        reference.fx(), reference.cx(), reference.cy()
    );
    assert!(cal.used.len() >= 12);
    assert!(cal.rms_px < 0.5);
    assert!((cal.camera.fx() / reference.fx() - 1.0).abs() < 0.02);
    assert!((cal.camera.fy() / reference.fy() - 1.0).abs() < 0.02);
    assert!((cal.camera.cx() - reference.cx()).abs() < 5.0 && (cal.camera.cy() - reference.cy()).abs() < 5.0);
}
