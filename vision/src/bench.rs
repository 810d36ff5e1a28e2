//! The detection benchmark: a rendered 1280x720 frame with two 4 cm markers at about 0.6 m (the
//! jar body and lid markers), timed single-threaded (`cv::setNumThreads(1)`) for detection
//! alone and for detection + object poses. Reports medians over the iterations.

use crate::camera::CameraModel;
use crate::detector::{Detector, DetectorConfig};
use crate::dictionary::DictionaryName;
use crate::error::{CvContext, VisionError};
use crate::objects::{MarkerMount, ObjectModel, ObjectSet};
use crate::pose::PoseEstimator;
use crate::synth::{self, Patch, RenderOptions, Texture};
use nalgebra::Isometry3;
use opencv::core::Mat;
use serde::Serialize;
use std::time::Instant;

/// Timings of one parameter set.
#[derive(Debug, Clone, Serialize)]
pub struct BenchResult {
    pub label: String,
    pub width: u32,
    pub height: u32,
    pub iterations: usize,
    pub threads: i32,
    pub markers_found: usize,
    pub detect_ms: f64,
    pub detect_pose_ms: f64,
    pub detect_ms_min: f64,
    pub detect_pose_ms_min: f64,
}

/// Marker ids with their `camera_from_marker` poses.
pub type MarkerTruth = Vec<(i32, Isometry3<f64>)>;

/// The benchmark frame and the two marker poses in it (ids 0 and 1 of 4x4_50, 4 cm).
pub fn bench_frame(camera: &CameraModel) -> Result<(Mat, MarkerTruth), VisionError> {
    let dict = DictionaryName::parse("4x4_50")?;
    let poses = vec![
        (0, synth::facing_pose([-0.08, 0.03, 0.6], 25.0, -15.0, 10.0)),
        (1, synth::facing_pose([0.07, -0.04, 0.62], -20.0, 30.0, -35.0)),
    ];
    let patches = poses
        .iter()
        .map(|(id, pose)| {
            Ok(Patch { camera_from_patch: *pose, texture: Texture::marker(dict, *id, 0.04, 0.01)? })
        })
        .collect::<Result<Vec<_>, VisionError>>()?;
    let img =
        synth::render(camera, &patches, &RenderOptions { noise_sigma: 2.0, seed: 7, ..Default::default() });
    let mat = synth::gray_mat(camera.width_px as usize, camera.height_px as usize, &img)?;
    Ok((mat, poses))
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Time `config` on `frame`; `iterations` >= 1.
pub fn bench_config(
    label: &str,
    config: &DetectorConfig,
    camera: &CameraModel,
    frame: &Mat,
    iterations: usize,
) -> Result<BenchResult, VisionError> {
    opencv::core::set_num_threads(1).cv("setNumThreads")?;
    let threads = opencv::core::get_num_threads().cv("getNumThreads")?;
    let detector = Detector::new(config.clone())?;
    let estimator = PoseEstimator::new(camera.clone())?;
    let objects = ObjectSet::new(
        config.dictionary,
        vec![
            ObjectModel {
                name: "a".into(),
                description: String::new(),
                markers: vec![MarkerMount {
                    id: 0,
                    length_m: 0.04,
                    object_from_marker: Isometry3::identity(),
                }],
            },
            ObjectModel {
                name: "b".into(),
                description: String::new(),
                markers: vec![MarkerMount {
                    id: 1,
                    length_m: 0.04,
                    object_from_marker: Isometry3::identity(),
                }],
            },
        ],
    )
    .map_err(VisionError::CalibrationFailed)?;
    let iterations = iterations.max(1);
    // Warm-up: first calls allocate OpenCV's buffers.
    let mut found = detector.detect(frame)?.len();
    let (mut det_ms, mut pose_ms) = (Vec::new(), Vec::new());
    for _ in 0..iterations {
        let t0 = Instant::now();
        let d = detector.detect(frame)?;
        det_ms.push(t0.elapsed().as_secs_f64() * 1e3);
        let t1 = Instant::now();
        let d2 = detector.detect(frame)?;
        let poses = estimator.object_poses(&d2, &objects)?;
        pose_ms.push(t1.elapsed().as_secs_f64() * 1e3);
        found = found.min(d.len()).min(poses.len());
    }
    let detect_ms_min = det_ms.iter().cloned().fold(f64::MAX, f64::min);
    let detect_pose_ms_min = pose_ms.iter().cloned().fold(f64::MAX, f64::min);
    Ok(BenchResult {
        label: label.into(),
        width: camera.width_px,
        height: camera.height_px,
        iterations,
        threads,
        markers_found: found,
        detect_ms: median(&mut det_ms),
        detect_pose_ms: median(&mut pose_ms),
        detect_ms_min,
        detect_pose_ms_min,
    })
}
