//! Object tracking over time: per object a filtered pose and the events the state machine
//! listens to, `vision.OBJECT.visible`, `vision.OBJECT.lost` (not seen for `lost_after_s`) and
//! `vision.OBJECT.moved` (moved more than a threshold while the robot is reaching for it).
//!
//! `ObjectTracker` is the pure core (poses in, events out, time passed in as `t_s`);
//! `Tracker` adds detection and pose estimation on frames. Neither knows about the bus: the
//! vision node adapter publishes the returned events. Poses are `camera_from_object` (metres,
//! OpenCV camera frame); time is seconds on any monotonic clock the caller chooses.

use crate::camera::CameraModel;
use crate::detector::{Detection, Detector, DetectorConfig};
use crate::error::VisionError;
use crate::objects::ObjectSet;
use crate::pose::{ObjectPose, PoseEstimator};
use nalgebra::Isometry3;
use opencv::core::Mat;
use serde::{Deserialize, Serialize};

/// Tracking thresholds (the `tracker` section of `config/vision.yaml`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackerConfig {
    /// An object unseen for longer than this is lost, seconds.
    pub lost_after_s: f64,
    /// While reaching, a displacement above this is a move, metres.
    pub moved_threshold_m: f64,
    /// While reaching, a rotation above this is a move, degrees.
    pub moved_threshold_deg: f64,
    /// Consecutive observations beyond a threshold needed to report a move (rejects outliers).
    pub moved_confirm_frames: u32,
    /// Time constant of the pose low-pass filter, seconds (0 = no filtering).
    pub filter_time_constant_s: f64,
    /// A measurement further than this from the filtered pose resets the filter, metres.
    pub filter_reset_m: f64,
    /// Object poses with a larger RMS reprojection error are discarded, pixels.
    pub max_reprojection_px: f64,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        TrackerConfig {
            lost_after_s: 0.5,
            moved_threshold_m: 0.02,
            moved_threshold_deg: 10.0,
            moved_confirm_frames: 2,
            filter_time_constant_s: 0.05,
            filter_reset_m: 0.01,
            max_reprojection_px: 3.0,
        }
    }
}

/// What happened to an object.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum TrackEvent {
    Visible { object: String, t_s: f64 },
    Lost { object: String, t_s: f64, last_seen_s: f64 },
    Moved { object: String, t_s: f64, distance_m: f64, angle_deg: f64 },
}

impl TrackEvent {
    pub fn object(&self) -> &str {
        match self {
            TrackEvent::Visible { object, .. }
            | TrackEvent::Lost { object, .. }
            | TrackEvent::Moved { object, .. } => object,
        }
    }

    /// Event name for the state machine: `vision.OBJECT.visible|lost|moved`.
    pub fn name(&self) -> String {
        let kind = match self {
            TrackEvent::Visible { .. } => "visible",
            TrackEvent::Lost { .. } => "lost",
            TrackEvent::Moved { .. } => "moved",
        };
        format!("vision.{}.{kind}", self.object())
    }
}

/// State of one tracked object.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectTrack {
    pub name: String,
    pub visible: bool,
    pub last_seen_s: Option<f64>,
    /// Low-pass filtered pose (last known while lost).
    pub camera_from_object: Option<Isometry3<f64>>,
    pub reprojection_rms_px: f64,
    pub marker_ids: Vec<i32>,
    reaching: bool,
    reach_reference: Option<Isometry3<f64>>,
    beyond_count: u32,
}

/// The pure tracking core.
#[derive(Debug, Clone)]
pub struct ObjectTracker {
    config: TrackerConfig,
    tracks: Vec<ObjectTrack>,
}

impl ObjectTracker {
    pub fn new(config: TrackerConfig, object_names: &[String]) -> Self {
        let tracks = object_names
            .iter()
            .map(|n| ObjectTrack {
                name: n.clone(),
                visible: false,
                last_seen_s: None,
                camera_from_object: None,
                reprojection_rms_px: 0.0,
                marker_ids: Vec::new(),
                reaching: false,
                reach_reference: None,
                beyond_count: 0,
            })
            .collect();
        ObjectTracker { config, tracks }
    }

    pub fn tracks(&self) -> &[ObjectTrack] {
        &self.tracks
    }

    pub fn track(&self, name: &str) -> Option<&ObjectTrack> {
        self.tracks.iter().find(|t| t.name == name)
    }

    /// Tell the tracker whether the robot is reaching for `object`: while it is, a move of the
    /// object away from where it was when reaching started (or first seen since) is reported.
    pub fn set_reaching(&mut self, object: &str, reaching: bool) -> Result<(), VisionError> {
        let names: Vec<String> = self.tracks.iter().map(|t| t.name.clone()).collect();
        let t = self.tracks.iter_mut().find(|t| t.name == object).ok_or_else(|| VisionError::Source {
            source_name: "tracker".into(),
            why: format!("unknown object `{object}` (known: {})", names.join(", ")),
        })?;
        t.reaching = reaching;
        t.reach_reference = if reaching { t.camera_from_object } else { None };
        t.beyond_count = 0;
        Ok(())
    }

    /// Feed the object poses measured in one frame taken at `t_s`.
    pub fn observe(&mut self, poses: &[ObjectPose], t_s: f64) -> Vec<TrackEvent> {
        let cfg = self.config.clone();
        let mut events = Vec::new();
        for track in &mut self.tracks {
            let pose = poses
                .iter()
                .filter(|p| p.name == track.name && p.reprojection_rms_px <= cfg.max_reprojection_px)
                .min_by(|a, b| a.reprojection_rms_px.total_cmp(&b.reprojection_rms_px));
            match pose {
                Some(p) => {
                    let measured = p.camera_from_object;
                    let filtered = match (track.camera_from_object, track.last_seen_s) {
                        (Some(prev), Some(last))
                            if track.visible
                                && cfg.filter_time_constant_s > 0.0
                                && (prev.translation.vector - measured.translation.vector).norm()
                                    <= cfg.filter_reset_m =>
                        {
                            let dt = (t_s - last).max(0.0);
                            let alpha = 1.0 - (-dt / cfg.filter_time_constant_s).exp();
                            prev.lerp_slerp(&measured, alpha)
                        }
                        _ => measured,
                    };
                    track.camera_from_object = Some(filtered);
                    track.last_seen_s = Some(t_s);
                    track.reprojection_rms_px = p.reprojection_rms_px;
                    track.marker_ids = p.marker_ids.clone();
                    if !track.visible {
                        track.visible = true;
                        events.push(TrackEvent::Visible { object: track.name.clone(), t_s });
                    }
                    if track.reaching {
                        match track.reach_reference {
                            None => track.reach_reference = Some(filtered),
                            Some(reference) => {
                                // Compare the raw measurement: the filter would delay the event.
                                let d = (measured.translation.vector - reference.translation.vector).norm();
                                let a = measured.rotation.angle_to(&reference.rotation).to_degrees();
                                if d > cfg.moved_threshold_m || a > cfg.moved_threshold_deg {
                                    track.beyond_count += 1;
                                    if track.beyond_count >= cfg.moved_confirm_frames.max(1) {
                                        events.push(TrackEvent::Moved {
                                            object: track.name.clone(),
                                            t_s,
                                            distance_m: d,
                                            angle_deg: a,
                                        });
                                        track.reach_reference = Some(measured);
                                        track.camera_from_object = Some(measured);
                                        track.beyond_count = 0;
                                    }
                                } else {
                                    track.beyond_count = 0;
                                }
                            }
                        }
                    }
                }
                None => {
                    if let (true, Some(last)) = (track.visible, track.last_seen_s) {
                        if t_s - last > cfg.lost_after_s {
                            track.visible = false;
                            events.push(TrackEvent::Lost {
                                object: track.name.clone(),
                                t_s,
                                last_seen_s: last,
                            });
                        }
                    }
                }
            }
        }
        events
    }
}

/// Everything the vision node needs per frame: detection, poses, tracking.
pub struct Tracker {
    detector: Detector,
    estimator: PoseEstimator,
    objects: ObjectSet,
    core: ObjectTracker,
    last_detections: Vec<Detection>,
    last_poses: Vec<ObjectPose>,
}

impl Tracker {
    /// The detector's dictionary must be the objects' dictionary.
    pub fn new(
        detector: DetectorConfig,
        camera: CameraModel,
        objects: ObjectSet,
        config: TrackerConfig,
    ) -> Result<Self, VisionError> {
        if detector.dictionary != objects.dictionary {
            return Err(VisionError::BadParameter {
                name: "dictionary",
                value: detector.dictionary.to_string(),
                why: "the detector's dictionary differs from the one in objects.yaml",
            });
        }
        let names: Vec<String> = objects.objects.iter().map(|o| o.name.clone()).collect();
        Ok(Tracker {
            detector: Detector::new(detector)?,
            estimator: PoseEstimator::new(camera)?,
            objects,
            core: ObjectTracker::new(config, &names),
            last_detections: Vec::new(),
            last_poses: Vec::new(),
        })
    }

    /// Process one frame (8-bit grey or BGR) taken at `t_s`.
    pub fn update(&mut self, frame: &Mat, t_s: f64) -> Result<Vec<TrackEvent>, VisionError> {
        self.last_detections = self.detector.detect(frame)?;
        self.last_poses = self.estimator.object_poses(&self.last_detections, &self.objects)?;
        Ok(self.core.observe(&self.last_poses, t_s))
    }

    /// Process a raw grey frame (e.g. from the bus): `stride` bytes per row, `stride >= width`.
    pub fn update_gray(
        &mut self,
        data: &[u8],
        width: usize,
        height: usize,
        stride: usize,
        t_s: f64,
    ) -> Result<Vec<TrackEvent>, VisionError> {
        let frame = crate::source::RawFrame::new(data.to_vec(), width, height, stride, t_s)?;
        let mat = frame.to_mat()?;
        self.update(&mat, t_s)
    }

    pub fn set_reaching(&mut self, object: &str, reaching: bool) -> Result<(), VisionError> {
        self.core.set_reaching(object, reaching)
    }

    /// Filtered state of every object.
    pub fn tracks(&self) -> &[ObjectTrack] {
        self.core.tracks()
    }

    pub fn track(&self, name: &str) -> Option<&ObjectTrack> {
        self.core.track(name)
    }

    /// Raw detections and object poses of the last frame.
    pub fn last_detections(&self) -> &[Detection] {
        &self.last_detections
    }

    pub fn last_poses(&self) -> &[ObjectPose] {
        &self.last_poses
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    fn pose(x: f64, yaw_deg: f64) -> ObjectPose {
        ObjectPose {
            name: "jar".into(),
            camera_from_object: Isometry3::from_parts(
                Translation3::new(x, 0.0, 0.6),
                UnitQuaternion::from_euler_angles(0.0, 0.0, yaw_deg.to_radians()),
            ),
            marker_ids: vec![0],
            reprojection_rms_px: 0.2,
        }
    }

    fn names(events: &[TrackEvent]) -> Vec<String> {
        events.iter().map(|e| e.name()).collect()
    }

    #[test]
    fn visible_then_lost_after_timeout_then_visible_again() {
        let mut t = ObjectTracker::new(TrackerConfig::default(), &["jar".into(), "lid".into()]);
        assert_eq!(names(&t.observe(&[pose(0.0, 0.0)], 0.0)), ["vision.jar.visible"]);
        assert!(t.observe(&[pose(0.0, 0.0)], 0.033).is_empty());
        assert!(t.observe(&[], 0.3).is_empty(), "not lost before lost_after_s");
        assert!(t.observe(&[], 0.5).is_empty());
        let e = t.observe(&[], 0.54);
        assert_eq!(names(&e), ["vision.jar.lost"]);
        assert!(matches!(e[0], TrackEvent::Lost { last_seen_s, .. } if last_seen_s == 0.033));
        assert!(t.observe(&[], 1.0).is_empty(), "lost once");
        assert_eq!(names(&t.observe(&[pose(0.0, 0.0)], 1.1)), ["vision.jar.visible"]);
    }

    #[test]
    fn moved_only_while_reaching_and_confirmed() {
        let mut t = ObjectTracker::new(TrackerConfig::default(), &["jar".into()]);
        t.observe(&[pose(0.0, 0.0)], 0.0);
        assert!(t.observe(&[pose(0.1, 0.0)], 0.1).is_empty(), "not reaching: no move");
        t.set_reaching("jar", true).unwrap();
        assert!(t.observe(&[pose(0.1, 0.0)], 0.2).is_empty());
        assert!(t.observe(&[pose(0.11, 0.0)], 0.3).is_empty(), "below threshold");
        assert!(t.observe(&[pose(0.2, 0.0)], 0.4).is_empty(), "one outlier frame is not a move");
        assert!(t.observe(&[pose(0.1, 0.0)], 0.5).is_empty());
        assert!(t.observe(&[pose(0.1, 15.0)], 0.6).is_empty());
        let e = t.observe(&[pose(0.1, 15.0)], 0.7);
        assert_eq!(names(&e), ["vision.jar.moved"]);
        match &e[0] {
            TrackEvent::Moved { angle_deg, distance_m, .. } => {
                assert!((angle_deg - 15.0).abs() < 1e-6 && *distance_m < 1e-9)
            }
            other => panic!("{other:?}"),
        }
        assert!(t.observe(&[pose(0.1, 15.0)], 0.8).is_empty(), "new reference after a move");
        t.set_reaching("jar", false).unwrap();
        assert!(t.observe(&[pose(0.3, 15.0)], 0.9).is_empty());
        assert!(t.observe(&[pose(0.3, 15.0)], 1.0).is_empty());
        assert!(t.set_reaching("cup", true).unwrap_err().to_string().contains("cup"));
    }

    #[test]
    fn filter_smooths_jitter_and_resets_on_jumps() {
        let cfg = TrackerConfig::default();
        let mut t = ObjectTracker::new(cfg.clone(), &["jar".into()]);
        t.observe(&[pose(0.0, 0.0)], 0.0);
        t.observe(&[pose(0.002, 0.0)], 0.01);
        let x = t.track("jar").unwrap().camera_from_object.unwrap().translation.x;
        let alpha = 1.0 - (-0.01f64 / cfg.filter_time_constant_s).exp();
        assert!((x - 0.002 * alpha).abs() < 1e-12, "{x}");
        t.observe(&[pose(0.05, 0.0)], 0.02);
        let x = t.track("jar").unwrap().camera_from_object.unwrap().translation.x;
        assert_eq!(x, 0.05, "a jump beyond filter_reset_m is taken as is");
    }

    #[test]
    fn bad_reprojection_is_ignored() {
        let mut t = ObjectTracker::new(TrackerConfig::default(), &["jar".into()]);
        let mut p = pose(0.0, 0.0);
        p.reprojection_rms_px = 10.0;
        assert!(t.observe(&[p], 0.0).is_empty());
        assert!(!t.track("jar").unwrap().visible);
    }
}
