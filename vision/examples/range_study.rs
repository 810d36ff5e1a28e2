//! Detection range of a configuration: a 4 cm marker at distances 0.12..1.5 m (dev tool).
use ambidex_vision::camera::{repo_path, CameraModel};
use ambidex_vision::config::VisionConfig;
use ambidex_vision::detector::{Detector, DetectorConfig};
use ambidex_vision::synth::{self, facing_pose, Patch, RenderOptions, Texture};
fn main() {
    let cam = CameraModel::load(repo_path("config/camera.yaml")).unwrap();
    let cfg = VisionConfig::load(repo_path("config/vision.yaml")).unwrap().detector;
    for (name, c) in [
        ("config", cfg.clone()),
        ("opencv default", DetectorConfig { dictionary: cfg.dictionary, ..Default::default() }),
    ] {
        let det = Detector::new(c).unwrap();
        let mut line = format!("{name:<15}");
        for z in [0.12, 0.15, 0.2, 0.3, 0.45, 0.6, 0.8, 1.0, 1.1, 1.2, 1.5] {
            let p = facing_pose([0.0, 0.0, z], 25.0, 15.0, 10.0);
            let px = synth::render(
                &cam,
                &[Patch {
                    camera_from_patch: p,
                    texture: Texture::marker(cfg.dictionary, 4, 0.04, 0.04 / 6.0).unwrap(),
                }],
                &RenderOptions { noise_sigma: 2.0, ..Default::default() },
            );
            let n = det.detect(&synth::gray_mat(1280, 720, &px).unwrap()).unwrap().len();
            line += &format!(" {z}m:{}", if n == 1 { "ok" } else { "--" });
        }
        println!("{line}");
    }
}
