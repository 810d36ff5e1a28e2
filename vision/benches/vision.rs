//! Detection and detection + pose on the rendered 1280x720 two-marker frame, one OpenCV thread,
//! with the shipped detector parameters (`config/vision.yaml`) and OpenCV's defaults.
use ambidex_vision::bench::bench_frame;
use ambidex_vision::camera::CameraModel;
use ambidex_vision::config::VisionConfig;
use ambidex_vision::detector::{CornerRefinement, Detector, DetectorConfig};
use ambidex_vision::objects::ObjectSet;
use ambidex_vision::pose::PoseEstimator;
use criterion::{criterion_group, criterion_main, Criterion};

/// The repository's copy of a shipped file (the tests run in `vision/`).
fn repo_path(rel: impl AsRef<std::path::Path>) -> std::path::PathBuf {
    let rel = rel.as_ref();
    if rel.is_absolute() {
        return rel.to_path_buf();
    }
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

fn detect(c: &mut Criterion) {
    opencv::core::set_num_threads(1).unwrap();
    let cfg = VisionConfig::load(repo_path("config/vision.yaml")).unwrap();
    let cam = CameraModel::load(repo_path(&cfg.camera)).unwrap();
    let objects = ObjectSet::load(repo_path(&cfg.objects)).unwrap();
    let (frame, _) = bench_frame(&cam).unwrap();
    let est = PoseEstimator::new(cam).unwrap();
    let opencv_default = DetectorConfig {
        dictionary: cfg.detector.dictionary,
        corner_refinement: CornerRefinement::None,
        ..Default::default()
    };
    for (name, dc) in [("config", cfg.detector.clone()), ("opencv_default", opencv_default)] {
        let det = Detector::new(dc).unwrap();
        assert_eq!(det.detect(&frame).unwrap().len(), 2);
        c.bench_function(&format!("detect_1280x720_two_markers/{name}"), |b| {
            b.iter(|| det.detect(&frame).unwrap())
        });
        c.bench_function(&format!("detect_pose_1280x720_two_markers/{name}"), |b| {
            b.iter(|| {
                let d = det.detect(&frame).unwrap();
                est.object_poses(&d, &objects).unwrap()
            })
        });
    }
}

criterion_group!(benches, detect);
criterion_main!(benches);
