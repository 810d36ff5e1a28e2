//! The vision node: `ambidex-vision`'s tracker on the bus.
//!
//! Frames come from the simulated camera on the bus (`--source bus`, `GrayFrame` on
//! `ambidex/<cell>/sim/camera`), a video file, an image folder or a V4L2 webcam. Tracking
//! events go out as statechart events `vision.OBJECT.visible|lost|moved|turned` (a `BusEvent`
//! from source `vision`), filtered poses as `ObjectPoseMsg` on
//! `ambidex/<cell>/vision/objects/OBJECT`. The chart tells the node when the robot reaches for
//! an object with `send: { event: reaching, target: vision, data: { object: jar, reaching: true } }`,
//! and starts a turn gauge afresh (`tracker.turn_gauges`: a lid's turn and rise on its jar) with
//! `send: { event: reset_gauge, target: vision, data: { object: lid } }`.

use std::path::PathBuf;
use std::sync::Arc;

use ambidex_vision::camera::CameraModel;
use ambidex_vision::config::VisionConfig;
use ambidex_vision::objects::ObjectSet;
use ambidex_vision::source::{self, ChannelSource, FrameSource, RawFrame};
use ambidex_vision::tracker::{TrackEvent, Tracker};
use tokio::sync::mpsc;

use serde::Deserialize;

use crate::bus::Node;
use crate::node_kind::{NodeEnv, NodeExit, NodeKind, Running, StopSignal};
use crate::wire::topics;
use crate::wire::vision::ObjectPose;

/// The vision node kind.
pub struct VisionNode;

/// Settings of the vision node (its `settings:` in the cell file).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VisionSettings {
    /// `bus` (the simulated camera), a video file, an image folder, `v4l2:N` or `/dev/videoN`.
    pub source: String,
    /// Camera, objects, detector and tracker settings, relative to the asset root.
    pub config: PathBuf,
    /// Frame rate assumed for folders and files without timestamps.
    pub fps: f64,
}

impl Default for VisionSettings {
    fn default() -> Self {
        VisionSettings { source: "bus".into(), config: PathBuf::from("config/vision.yaml"), fps: 30.0 }
    }
}

/// `ambidex node vision` flags (override the cell file's settings).
#[derive(clap::Args, Debug, Clone)]
pub struct VisionArgs {
    /// Where frames come from: `bus` (the simulated camera), a video file, an image folder,
    /// `v4l2:N` or `/dev/videoN` (default: bus).
    #[arg(long)]
    pub source: Option<String>,
    /// Camera, objects, detector and tracker settings (default: config/vision.yaml).
    #[arg(long)]
    pub vision_config: Option<PathBuf>,
    /// Frame rate assumed for files and folders (default: 30).
    #[arg(long)]
    pub fps: Option<f64>,
}

/// What the vision node loaded: checked configuration, camera and objects.
pub struct LoadedVision {
    source: String,
    fps: f64,
    cfg: VisionConfig,
    camera: CameraModel,
    objects: ObjectSet,
}

impl NodeKind for VisionNode {
    const KIND: &'static str = "vision";
    const ABOUT: &'static str =
        "Marker vision: tracks objects, publishes their poses and visible/lost/moved events.";
    type Settings = VisionSettings;
    type Args = VisionArgs;
    type Loaded = LoadedVision;

    fn apply_args(a: VisionArgs, s: &mut VisionSettings) {
        if let Some(v) = a.source {
            s.source = v;
        }
        if let Some(v) = a.vision_config {
            s.config = v;
        }
        if let Some(v) = a.fps {
            s.fps = v;
        }
    }

    fn load(s: &VisionSettings, env: &NodeEnv) -> anyhow::Result<LoadedVision> {
        if !(s.fps > 0.0 && s.fps.is_finite()) {
            anyhow::bail!("vision: fps must be a positive number, got {}", s.fps);
        }
        let cfg = VisionConfig::load(env.resolve(&s.config))?;
        let camera = CameraModel::load(env.resolve(&cfg.camera))?;
        let objects = ObjectSet::load(env.resolve(&cfg.objects))?;
        // Fail here, before joining, on a bad configuration (the tracker lives on its thread).
        drop(Tracker::new(cfg.detector.clone(), camera.clone(), objects.clone(), cfg.tracker.clone())?);
        Ok(LoadedVision { source: s.source.clone(), fps: s.fps, cfg, camera, objects })
    }

    async fn start(node: Arc<Node>, loaded: LoadedVision, stop: StopSignal) -> anyhow::Result<Running> {
        let run = prepare(&node, loaded).await?;
        Ok(Running::task(async move {
            let frames = run.run(node, stop.wait()).await?;
            eprintln!("vision: {frames} frame(s)");
            Ok(NodeExit::Finished { code: 0, summary: None })
        }))
    }
}

enum Out {
    Event(TrackEvent),
    Pose(ObjectPose),
    Ended(Result<u64, String>),
}

/// The vision node with its topics and subscriptions declared.
pub struct PreparedVision {
    loaded: LoadedVision,
    names: Vec<String>,
    pose_pubs: std::collections::HashMap<String, crate::bus::pubsub::Publisher<ObjectPose>>,
    from_bus: Option<ChannelSource>,
    frame_sub: Option<tokio::task::JoinHandle<()>>,
    told_rx: std::sync::mpsc::Receiver<Told>,
}

/// Declares the node's pose topics and its subscriptions (camera frames, its inbox).
pub async fn prepare(node: &Arc<Node>, loaded: LoadedVision) -> anyhow::Result<PreparedVision> {
    let names: Vec<String> = loaded.objects.objects.iter().map(|o| o.name.clone()).collect();
    let mut pose_pubs = std::collections::HashMap::new();
    for name in &names {
        let topic = topics::vision_object(name);
        pose_pubs.insert(name.clone(), node.publisher_on(&topic, Default::default()).await?);
    }

    // Frames from the bus go through a bounded channel: the tracker skips what it cannot keep up with.
    let mut frame_sub = None;
    let from_bus = if loaded.source == "bus" {
        let camera = topics::sim_camera();
        let (tx, src) = ChannelSource::new(camera.key(node.cell()), 2);
        let sub = node.subscribe(&camera).await?;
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
    // The chart says when the robot reaches for an object, and when a turn gauge starts afresh.
    let (told_tx, told_rx) = std::sync::mpsc::channel::<Told>();
    let inbox = node.subscribe(&topics::inbox(node.name())).await?;
    tokio::spawn(async move {
        while let Some(r) = inbox.recv().await {
            let data: serde_json::Value = serde_json::from_str(&r.msg.data_json).unwrap_or_default();
            let Some(object) = data["object"].as_str().map(str::to_string) else {
                tracing::warn!(event = %r.msg.name, "a message to vision without `object`");
                continue;
            };
            let told = match r.msg.name.as_str() {
                "reaching" => Told::Reaching(object, data["reaching"].as_bool().unwrap_or(true)),
                "reset_gauge" => Told::ResetGauge(object),
                other => {
                    tracing::warn!(event = %other, "vision takes `reaching` and `reset_gauge`");
                    continue;
                }
            };
            let _ = told_tx.send(told);
        }
    });

    Ok(PreparedVision { loaded, names, pose_pubs, from_bus, frame_sub, told_rx })
}

/// What a chart tells the vision node: the robot reaches for an object (or no longer does);
/// an object's turn gauge starts afresh.
#[derive(Debug)]
pub enum Told {
    Reaching(String, bool),
    ResetGauge(String),
}

impl PreparedVision {
    /// Tracks until the source ends (files, folders) or `shutdown` resolves; returns the
    /// number of frames processed.
    pub async fn run(
        self,
        node: Arc<Node>,
        shutdown: impl std::future::Future<Output = ()>,
    ) -> anyhow::Result<u64> {
        let PreparedVision { loaded, names, pose_pubs, from_bus, frame_sub, told_rx } = self;
        let LoadedVision { source: spec, fps, cfg, camera, objects } = loaded;
        node.bus().settle(std::time::Duration::from_secs(1)).await;
        let (out_tx, mut out_rx) = mpsc::unbounded_channel::<Out>();
        let shown = names.join(", ");
        // OpenCV works on a thread of its own; the async side only publishes. The count of
        // frames processed is shared: a shutdown does not wait for the thread's own tally.
        let processed = Arc::new(std::sync::atomic::AtomicU64::new(0));
        let counted = processed.clone();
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
            let result = loop {
                while let Ok(told) = told_rx.try_recv() {
                    let done = match &told {
                        Told::Reaching(object, reaching) => tracker.set_reaching(object, *reaching),
                        Told::ResetGauge(object) => tracker.reset_gauge(object),
                    };
                    if let Err(e) = done {
                        tracing::warn!(error = %e, ?told, "not done");
                    }
                }
                let frame = match src.next_frame() {
                    Ok(Some(f)) => f,
                    Ok(None) => break Ok(counted.load(std::sync::atomic::Ordering::Relaxed)),
                    Err(e) => break Err(e.to_string()),
                };
                counted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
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
                    let msg = ObjectPose {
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
                    None => break processed.load(std::sync::atomic::Ordering::Relaxed),
                },
                _ = &mut shutdown => break processed.load(std::sync::atomic::Ordering::Relaxed),
            }
        };
        if let Some(h) = frame_sub {
            h.abort();
        }
        Ok(frames)
    }
}
