//! The vision node: `ambidex-vision`'s tracker on the bus.
//!
//! Frames come from the simulated camera on the bus (`--source bus`, `GrayFrame` on
//! `ambidex/<cell>/sim/camera`), a video file, an image folder or a V4L2 webcam. Tracking
//! events go out as statechart events `vision.OBJECT.visible|lost|moved` (a `BusEvent` from
//! source `vision`), filtered poses as `ObjectPoseMsg` on `ambidex/<cell>/vision/objects/OBJECT`.
//! The chart tells the node when the robot reaches for an object with
//! `send: { event: reaching, target: vision, data: { object: jar, reaching: true } }`.

use std::path::PathBuf;
use std::sync::Arc;

use ambidex_vision::camera::{repo_path, CameraModel};
use ambidex_vision::config::VisionConfig;
use ambidex_vision::objects::ObjectSet;
use ambidex_vision::source::{self, ChannelSource, FrameSource, RawFrame};
use ambidex_vision::tracker::{TrackEvent, Tracker};
use tokio::sync::mpsc;

use crate::bus::messages::{BusEvent, GrayFrame, ObjectPoseMsg};
use crate::bus::Node;

/// How to run the vision node.
#[derive(Debug, Clone)]
pub struct VisionOptions {
    /// `bus`, a video file, an image folder, `v4l2:N` or `/dev/videoN`.
    pub source: String,
    /// `config/vision.yaml`: camera, objects, detector and tracker settings.
    pub config: PathBuf,
    /// Frame rate assumed for folders and files without timestamps.
    pub fps: f64,
}

enum Out {
    Event(TrackEvent),
    Pose(ObjectPoseMsg),
    Ended(Result<u64, String>),
}

/// Runs the node until the source ends (files, folders) or `shutdown` resolves.
pub async fn run(
    node: Arc<Node>,
    options: &VisionOptions,
    shutdown: impl std::future::Future<Output = ()>,
) -> anyhow::Result<u64> {
    let cfg = VisionConfig::load(repo_path(&options.config))?;
    let camera = CameraModel::load(repo_path(&cfg.camera))?;
    let objects = ObjectSet::load(repo_path(&cfg.objects))?;
    let names: Vec<String> = objects.objects.iter().map(|o| o.name.clone()).collect();
    // Fail here, before joining, on a bad configuration (the tracker itself lives on its thread).
    drop(Tracker::new(cfg.detector.clone(), camera.clone(), objects.clone(), cfg.tracker.clone())?);
    let mut pose_pubs = std::collections::HashMap::new();
    for name in &names {
        pose_pubs.insert(name.clone(), node.publisher::<ObjectPoseMsg>(&format!("objects/{name}")).await?);
    }

    // Frames from the bus go through a bounded channel: the tracker skips what it cannot keep up with.
    let mut frame_sub = None;
    let from_bus = if options.source == "bus" {
        let (tx, src) = ChannelSource::new(format!("ambidex/{}/sim/camera", node.cell()), 2);
        let sub = node.subscribe::<GrayFrame>(&format!("ambidex/{}/sim/camera", node.cell())).await?;
        frame_sub = Some(tokio::spawn(async move {
            while let Some(r) = sub.recv().await {
                let f = r.msg;
                let raw = RawFrame::new(
                    f.data,
                    f.width as usize,
                    f.height as usize,
                    f.stride_bytes as usize,
                    f.t_s,
                );
                match raw {
                    Ok(raw) => {
                        if let Err(std::sync::mpsc::TrySendError::Disconnected(_)) = tx.try_send(raw) {
                            break;
                        }
                    }
                    Err(e) => tracing::error!(error = %e, "dropped a malformed camera frame"),
                }
            }
        }));
        Some(src)
    } else {
        None
    };
    let (spec, fps) = (options.source.clone(), options.fps);

    // The chart says when the robot reaches for an object.
    let (reach_tx, reach_rx) = std::sync::mpsc::channel::<(String, bool)>();
    let inbox = node.subscribe::<BusEvent>(&format!("ambidex/{}/{}/inbox", node.cell(), node.name())).await?;
    tokio::spawn(async move {
        while let Some(r) = inbox.recv().await {
            if r.msg.name != "reaching" {
                continue;
            }
            let data: serde_json::Value = serde_json::from_str(&r.msg.data_json).unwrap_or_default();
            if let Some(object) = data["object"].as_str() {
                let _ = reach_tx.send((object.to_string(), data["reaching"].as_bool().unwrap_or(true)));
            }
        }
    });

    node.announce().await?;
    node.bus().settle(std::time::Duration::from_secs(1)).await;
    let (out_tx, mut out_rx) = mpsc::unbounded_channel::<Out>();
    let shown = names.join(", ");
    // OpenCV works on a thread of its own; the async side only publishes.
    std::thread::spawn(move || {
        let opened = match from_bus {
            Some(src) => Ok(Box::new(src) as Box<dyn FrameSource>),
            None => source::open(&spec, fps),
        };
        let built = Tracker::new(cfg.detector, camera, objects, cfg.tracker);
        let (mut src, mut tracker) = match (opened, built) {
            (Ok(s), Ok(t)) => (s, t),
            (Err(e), _) | (_, Err(e)) => {
                let _ = out_tx.send(Out::Ended(Err(e.to_string())));
                return;
            }
        };
        eprintln!("vision: tracking {shown} from {}", src.describe());
        let mut frames = 0u64;
        let result = loop {
            while let Ok((object, reaching)) = reach_rx.try_recv() {
                if let Err(e) = tracker.set_reaching(&object, reaching) {
                    tracing::warn!(error = %e, "reaching: unknown object");
                }
            }
            let frame = match src.next_frame() {
                Ok(Some(f)) => f,
                Ok(None) => break Ok(frames),
                Err(e) => break Err(e.to_string()),
            };
            frames += 1;
            match tracker.update(&frame.image, frame.t_s) {
                Ok(events) => {
                    for e in events {
                        if out_tx.send(Out::Event(e)).is_err() {
                            return;
                        }
                    }
                }
                Err(e) => {
                    tracing::error!(error = %e, "frame not processed");
                    continue;
                }
            }
            for t in tracker.tracks() {
                let Some(pose) = t.camera_from_object else { continue };
                let q = pose.rotation.quaternion();
                let msg = ObjectPoseMsg {
                    t_s: frame.t_s,
                    object: t.name.clone(),
                    visible: t.visible,
                    position_m: [pose.translation.x, pose.translation.y, pose.translation.z],
                    quaternion_xyzw: [q.i, q.j, q.k, q.w],
                };
                if out_tx.send(Out::Pose(msg)).is_err() {
                    return;
                }
            }
        };
        let _ = out_tx.send(Out::Ended(result));
    });

    tokio::pin!(shutdown);
    let frames = loop {
        tokio::select! {
            out = out_rx.recv() => match out {
                Some(Out::Event(e)) => {
                    let name = e.name();
                    // `vision.jar.visible` from source `vision`: the event is `jar.visible`.
                    let short = name.strip_prefix("vision.").unwrap_or(&name).to_string();
                    let data = serde_json::to_value(&e).unwrap_or_default();
                    tracing::info!(event = %name, "tracking event");
                    node.emit_event(&short, &data).await?;
                }
                Some(Out::Pose(p)) => {
                    if let Some(publisher) = pose_pubs.get(&p.object) {
                        publisher.put(&p).await?;
                    }
                }
                Some(Out::Ended(r)) => break r.map_err(|e| anyhow::anyhow!("vision source: {e}"))?,
                None => break 0,
            },
            _ = &mut shutdown => break 0,
        }
    };
    if let Some(h) = frame_sub {
        h.abort();
    }
    Ok(frames)
}
