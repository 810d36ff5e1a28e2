//! Tracking events on rendered frame sequences, fed through the frame sources the vision node
//! uses (raw grey buffers as from the bus, an image folder, a video file).

use ambidex_vision::camera::CameraModel;
use ambidex_vision::config::VisionConfig;
use ambidex_vision::objects::ObjectSet;
use ambidex_vision::source::{CaptureSource, ChannelSource, FrameSource, ImageFolderSource, RawFrame};
use ambidex_vision::synth::{self, RenderOptions};
use ambidex_vision::tracker::{TrackEvent, Tracker};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use opencv::prelude::*;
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

fn setup() -> (CameraModel, ObjectSet, VisionConfig) {
    let mut cfg = VisionConfig::load(repo_path("config/vision.yaml")).unwrap();
    // Keep the lost time off the 0.1 s frame grid so float rounding cannot move the event.
    cfg.tracker.lost_after_s = 0.45;
    let cam = CameraModel::load(repo_path(&cfg.camera)).unwrap();
    let set = ObjectSet::load(repo_path(&cfg.objects)).unwrap();
    (cam, set, cfg)
}

/// Jar (front marker towards the camera, seen from 30 degrees above) at `x_m` across the image.
fn jar_at(x_m: f64) -> Isometry3<f64> {
    let r0 =
        UnitQuaternion::from_matrix(&nalgebra::Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, -1.0, -1.0, 0.0, 0.0));
    let view = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 30f64.to_radians());
    let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), (-20f64).to_radians());
    Isometry3::from_parts(Translation3::new(x_m, 0.04, 0.6), view * r0 * yaw)
}

/// Grey pixels of a frame with the jar at `jar` (or an empty scene).
fn frame(cam: &CameraModel, set: &ObjectSet, jar: Option<Isometry3<f64>>, seed: u64) -> Vec<u8> {
    let patches = match jar {
        Some(jar) => synth::object_patches(set, "jar", &jar).unwrap(),
        None => Vec::new(),
    };
    synth::render(cam, &patches, &RenderOptions { noise_sigma: 2.0, seed, ..Default::default() })
}

/// The scripted sequence: (t_s, jar pose or hidden).
fn script() -> Vec<(f64, Option<Isometry3<f64>>)> {
    let mut s = Vec::new();
    for i in 0..4 {
        s.push((i as f64 * 0.1, Some(jar_at(0.0))));
    }
    // The person slides the jar 5 cm while the robot reaches.
    for i in 4..8 {
        s.push((i as f64 * 0.1, Some(jar_at(0.05))));
    }
    // Then the jar leaves the view.
    for i in 8..16 {
        s.push((i as f64 * 0.1, None));
    }
    s
}

fn run_events(source: &mut dyn FrameSource, tracker: &mut Tracker) -> Vec<(String, f64)> {
    let mut events = Vec::new();
    while let Some(f) = source.next_frame().unwrap() {
        if (f.t_s - 0.2).abs() < 1e-9 {
            tracker.set_reaching("jar", true).unwrap();
        }
        for e in tracker.update(&f.image, f.t_s).unwrap() {
            let t = match &e {
                TrackEvent::Visible { t_s, .. }
                | TrackEvent::Lost { t_s, .. }
                | TrackEvent::Moved { t_s, .. }
                | TrackEvent::Turned { t_s, .. } => *t_s,
            };
            events.push((e.name(), t));
        }
    }
    events
}

fn expected() -> Vec<(String, f64)> {
    // visible at the first frame; moved confirmed on the second frame after the slide (t=0.5);
    // lost at the first frame more than 0.45 s after the last sighting at t=0.7 (t=1.2).
    vec![
        ("vision.jar.visible".to_string(), 0.0),
        ("vision.jar.moved".to_string(), 0.5),
        ("vision.jar.lost".to_string(), 1.2),
    ]
}

fn assert_events(got: &[(String, f64)]) {
    let exp = expected();
    assert_eq!(got.len(), exp.len(), "{got:?}");
    for ((gn, gt), (en, et)) in got.iter().zip(&exp) {
        assert_eq!(gn, en, "{got:?}");
        assert!((gt - et).abs() < 1e-6, "{got:?}");
    }
}

#[test]
fn events_from_raw_bus_frames_with_stride() {
    let (cam, set, cfg) = setup();
    let mut tracker =
        Tracker::new(cfg.detector.clone(), cam.clone(), set.clone(), cfg.tracker.clone()).unwrap();
    let (tx, mut src) = ChannelSource::new("sim camera", 32);
    let (w, h) = (cam.width_px as usize, cam.height_px as usize);
    let stride = w + 64; // padded rows, as a GPU readback may deliver
    for (k, (t, jar)) in script().into_iter().enumerate() {
        let px = frame(&cam, &set, jar, k as u64);
        let mut padded = vec![0u8; stride * h];
        for r in 0..h {
            padded[r * stride..r * stride + w].copy_from_slice(&px[r * w..(r + 1) * w]);
        }
        tx.send(RawFrame::new(padded, w, h, stride, t).unwrap()).unwrap();
    }
    drop(tx);
    let events = run_events(&mut src, &mut tracker);
    assert_events(&events);
    // The filtered pose is the moved jar's, within 2 mm.
    let track = tracker.track("jar").unwrap();
    assert!(!track.visible);
    let p = track.camera_from_object.unwrap();
    let err = (p.translation.vector - jar_at(0.05).translation.vector).norm();
    assert!(
        err < 0.002,
        "last jar pose off by {err} m, markers {:?}, rms {}",
        track.marker_ids,
        track.reprojection_rms_px
    );
    assert!(tracker.track("lid").unwrap().last_seen_s.is_none());
}

#[test]
fn update_gray_takes_bus_buffers_directly() {
    let (cam, set, cfg) = setup();
    let mut tracker = Tracker::new(cfg.detector, cam.clone(), set.clone(), cfg.tracker).unwrap();
    let px = frame(&cam, &set, Some(jar_at(0.0)), 1);
    let (w, h) = (cam.width_px as usize, cam.height_px as usize);
    let ev = tracker.update_gray(&px, w, h, w, 3.0).unwrap();
    assert_eq!(ev.iter().map(|e| e.name()).collect::<Vec<_>>(), ["vision.jar.visible"]);
    assert!(tracker.update_gray(&px[..w * h - 1], w, h, w, 3.1).is_err());
}

#[test]
fn image_folder_and_video_file_sources() {
    let (cam, set, cfg) = setup();
    let dir = TempDir::new("vision-seq");
    let (w, h) = (cam.width_px as i32, cam.height_px as i32);
    let video = dir.join("seq.avi");
    let fourcc = opencv::videoio::VideoWriter::fourcc('M', 'J', 'P', 'G').unwrap();
    let mut writer = opencv::videoio::VideoWriter::new(
        video.to_str().unwrap(),
        fourcc,
        10.0,
        opencv::core::Size::new(w, h),
        true,
    )
    .unwrap();
    assert!(writer.is_opened().unwrap());
    for (k, (_, jar)) in script().into_iter().enumerate() {
        let px = frame(&cam, &set, jar, k as u64);
        let m = synth::gray_mat(w as usize, h as usize, &px).unwrap();
        ambidex_vision::marker::write_image(&dir.join(format!("frame_{k:03}.png")), &m).unwrap();
        let mut bgr = opencv::core::Mat::default();
        opencv::imgproc::cvt_color_def(&m, &mut bgr, opencv::imgproc::COLOR_GRAY2BGR).unwrap();
        writer.write(&bgr).unwrap();
    }
    writer.release().unwrap();

    let mut folder = ImageFolderSource::open(&dir, 10.0).unwrap();
    let mut tracker =
        Tracker::new(cfg.detector.clone(), cam.clone(), set.clone(), cfg.tracker.clone()).unwrap();
    assert_events(&run_events(&mut folder, &mut tracker));

    let mut file = CaptureSource::open_file(&video).unwrap();
    let mut tracker = Tracker::new(cfg.detector, cam, set, cfg.tracker).unwrap();
    assert_events(&run_events(&mut file, &mut tracker));

    let e = ImageFolderSource::open(dir.join("nothing-here"), 10.0).err().unwrap().to_string();
    assert!(e.contains("nothing-here"), "{e}");
}
