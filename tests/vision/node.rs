//! `ambidex node vision --source bus`: rendered camera frames over the bus in, real OpenCV on
//! real pixels, tracking events and poses out.
#![cfg(feature = "vision")]

use crate::common;

use std::time::Duration;

use ambidex::bus::BusEvent;
use ambidex::bus::Node;
use ambidex::wire::vision::ObjectPose as ObjectPoseMsg;
use ambidex::wire::GrayFrame;
use ambidex_vision::camera::{repo_path, CameraModel};
use ambidex_vision::config::VisionConfig;
use ambidex_vision::objects::ObjectSet;
use ambidex_vision::synth::{self, RenderOptions};
use common::*;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// The jar 0.6 m in front of the camera, seen from 30 degrees above.
fn jar_pose() -> Isometry3<f64> {
    let r0 =
        UnitQuaternion::from_matrix(&nalgebra::Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, -1.0, -1.0, 0.0, 0.0));
    let view = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 30f64.to_radians());
    let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), (-20f64).to_radians());
    Isometry3::from_parts(Translation3::new(0.0, 0.04, 0.6), view * r0 * yaw)
}

fn render(cam: &CameraModel, set: &ObjectSet, jar: Option<Isometry3<f64>>, seed: u64) -> Vec<u8> {
    let patches = match jar {
        Some(jar) => synth::object_patches(set, "jar", &jar).unwrap(),
        None => Vec::new(),
    };
    synth::render(cam, &patches, &RenderOptions { noise_sigma: 2.0, seed, ..Default::default() })
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn frames_from_the_bus_become_tracking_events() {
    let cfg = VisionConfig::load(repo_path("config/vision.yaml")).unwrap();
    let cam = CameraModel::load(repo_path(&cfg.camera)).unwrap();
    let set = ObjectSet::load(repo_path(&cfg.objects)).unwrap();
    let (w, h) = (cam.width_px, cam.height_px);
    let seen = render(&cam, &set, Some(jar_pose()), 1);
    let empty = render(&cam, &set, None, 2);

    let port = port();
    let bus = bus("tv", port).await;
    let sim = Node::join(&bus, "sim").await.unwrap();
    let camera = sim.publisher::<GrayFrame>("camera").await.unwrap();
    let events = sim.subscribe_key::<BusEvent>("ambidex/tv/events/vision/**").await.unwrap();
    let poses = sim.subscribe_key::<ObjectPoseMsg>("ambidex/tv/vision/objects/jar").await.unwrap();
    let _vision = spawn("tv", port, &["node", "vision", "--source", "bus"]);
    // Wait for the node to subscribe to the camera before sending frames.
    let deadline = std::time::Instant::now() + Duration::from_secs(60);
    let mut t = 0.0;
    let mut got = Vec::new();
    let mut pose = None;
    while std::time::Instant::now() < deadline && !got.iter().any(|e: &BusEvent| e.name == "jar.lost") {
        // 10 Hz: the jar for the first 2 s of frames after the node is up, then nothing.
        let visible_phase = !got.iter().any(|e: &BusEvent| e.name == "jar.visible") || t < 1.0;
        let data = if visible_phase { seen.clone() } else { empty.clone() };
        camera.put(&GrayFrame { t_s: t, width: w, height: h, stride_bytes: w, data }).await.unwrap();
        t += 0.1;
        tokio::time::sleep(Duration::from_millis(100)).await;
        while let Ok(Some(ev)) = tokio::time::timeout(Duration::from_millis(1), events.recv()).await {
            got.push(ev.msg);
        }
        while let Ok(Some(p)) = tokio::time::timeout(Duration::from_millis(1), poses.recv()).await {
            pose = Some(p.msg);
        }
    }
    let names: Vec<&str> = got.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(names.first(), Some(&"jar.visible"), "{names:?}");
    assert!(names.contains(&"jar.lost"), "{names:?}");
    assert!(got.iter().all(|e| e.source == "vision"));
    // The pose the node published is the rendered one (camera frame, metres).
    let p = pose.expect("a pose of the jar");
    let truth = jar_pose();
    let err = ((p.position_m[0] - truth.translation.x).powi(2)
        + (p.position_m[1] - truth.translation.y).powi(2)
        + (p.position_m[2] - truth.translation.z).powi(2))
    .sqrt();
    assert!(err < 0.002, "position error {err} m");
}
