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
    /// Parts screwed on a base (a lid on its jar) whose turn and rise relative to it are
    /// reported as `vision.PART.turned`.
    pub turn_gauges: Vec<TurnGaugeSpec>,
    /// A gauge reports again once its turn changed by this much, degrees,
    pub turn_report_deg: f64,
    /// or its rise by this much, metres.
    pub turn_report_m: f64,
    /// A gauge measures its part against the base's pose in the same frame, or else the last
    /// one seen up to this long before, seconds: the hand that holds a jar still covers its
    /// labels while the other turns the lid (the lid's own marker is what the gauge needs).
    pub turn_base_hold_s: f64,
}

/// A part tracked relative to the base it is screwed on (both objects of the tracker).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TurnGaugeSpec {
    pub object: String,
    pub relative_to: String,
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
            turn_gauges: Vec::new(),
            turn_report_deg: 2.0,
            turn_report_m: 0.0005,
            turn_base_hold_s: 60.0,
        }
    }
}

/// What happened to an object.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum TrackEvent {
    Visible {
        object: String,
        t_s: f64,
    },
    Lost {
        object: String,
        t_s: f64,
        last_seen_s: f64,
    },
    Moved {
        object: String,
        t_s: f64,
        distance_m: f64,
        angle_deg: f64,
    },
    /// How far `object` turned about `relative_to`'s z axis (rad, unwrapped across turns,
    /// positive counter-clockwise seen from its top: unscrewing a right-hand thread) and rose
    /// along it (m), since the gauge was last reset.
    Turned {
        object: String,
        relative_to: String,
        t_s: f64,
        turn_rad: f64,
        rise_m: f64,
    },
}

impl TrackEvent {
    pub fn object(&self) -> &str {
        match self {
            TrackEvent::Visible { object, .. }
            | TrackEvent::Lost { object, .. }
            | TrackEvent::Moved { object, .. }
            | TrackEvent::Turned { object, .. } => object,
        }
    }

    /// Event name for the state machine: `vision.OBJECT.visible|lost|moved|turned`.
    pub fn name(&self) -> String {
        let kind = match self {
            TrackEvent::Visible { .. } => "visible",
            TrackEvent::Lost { .. } => "lost",
            TrackEvent::Moved { .. } => "moved",
            TrackEvent::Turned { .. } => "turned",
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
    gauges: Vec<TurnGauge>,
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
        let gauges = config.turn_gauges.iter().map(|g| TurnGauge::new(&g.object, &g.relative_to)).collect();
        ObjectTracker { config, tracks, gauges }
    }

    /// Starts `object`'s turn gauge afresh: its next turn and rise count from where it is.
    pub fn reset_gauge(&mut self, object: &str) -> Result<(), VisionError> {
        let have: Vec<String> = self.gauges.iter().map(|g| g.object.clone()).collect();
        let g = self.gauges.iter_mut().find(|g| g.object == object).ok_or_else(|| VisionError::Source {
            source_name: "tracker".into(),
            why: format!("no turn gauge for `{object}` (have: {})", have.join(", ")),
        })?;
        g.reset();
        Ok(())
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
        let (step_rad, step_m) = (cfg.turn_report_deg.to_radians(), cfg.turn_report_m);
        for g in &mut self.gauges {
            let seen = |name: &str, within_s: f64| {
                self.tracks
                    .iter()
                    .find(|t| t.name == name && t.last_seen_s.is_some_and(|s| t_s - s <= within_s))
            };
            let part = seen(&g.object, 0.0).filter(|t| t.visible);
            let (Some(part), Some(base)) = (part, seen(&g.relative_to, cfg.turn_base_hold_s)) else {
                continue;
            };
            let (Some(cam_from_part), Some(cam_from_base)) =
                (part.camera_from_object, base.camera_from_object)
            else {
                continue;
            };
            if let Some((turn_rad, rise_m)) =
                g.observe(&(cam_from_base.inverse() * cam_from_part), step_rad, step_m)
            {
                events.push(TrackEvent::Turned {
                    object: g.object.clone(),
                    relative_to: g.relative_to.clone(),
                    t_s,
                    turn_rad,
                    rise_m,
                });
            }
        }
        events
    }
}

/// A part's turn about its base's z axis, unwrapped across turns, and its rise along it,
/// from where it was at the first sighting after a reset (pure: poses in, figures out).
#[derive(Debug, Clone)]
pub struct TurnGauge {
    pub object: String,
    pub relative_to: String,
    /// The height along z at the reference; the last angle; the unwrapped turn since it.
    reference_height_m: Option<f64>,
    last_angle_rad: f64,
    turn_rad: f64,
    reported: Option<(f64, f64)>,
}

impl TurnGauge {
    pub fn new(object: &str, relative_to: &str) -> Self {
        TurnGauge {
            object: object.into(),
            relative_to: relative_to.into(),
            reference_height_m: None,
            last_angle_rad: 0.0,
            turn_rad: 0.0,
            reported: None,
        }
    }

    pub fn reset(&mut self) {
        self.reference_height_m = None;
        self.reported = None;
    }

    /// The part seen at `base_from_part`: its (turn, rise) since the reference when they
    /// changed by `step_rad` or `step_m` since last reported (and at the first sighting).
    /// A step of more than half a turn between two sightings is taken the short way round.
    pub fn observe(
        &mut self,
        base_from_part: &Isometry3<f64>,
        step_rad: f64,
        step_m: f64,
    ) -> Option<(f64, f64)> {
        let x = base_from_part.rotation * nalgebra::Vector3::x();
        let angle = x.y.atan2(x.x);
        let height = base_from_part.translation.vector.z;
        let Some(h0) = self.reference_height_m else {
            self.reference_height_m = Some(height);
            self.last_angle_rad = angle;
            self.turn_rad = 0.0;
            self.reported = Some((0.0, 0.0));
            return Some((0.0, 0.0));
        };
        let mut d = angle - self.last_angle_rad;
        d -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
        self.turn_rad += d;
        self.last_angle_rad = angle;
        let now = (self.turn_rad, height - h0);
        let (t0, r0) = self.reported.unwrap_or((f64::NAN, f64::NAN));
        if !((now.0 - t0).abs() < step_rad && (now.1 - r0).abs() < step_m) {
            self.reported = Some(now);
            return Some(now);
        }
        None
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
        for (i, g) in config.turn_gauges.iter().enumerate() {
            for n in [&g.object, &g.relative_to] {
                if !names.contains(n) {
                    return Err(VisionError::Source {
                        source_name: "tracker".into(),
                        why: format!("turn_gauges[{i}]: unknown object `{n}` (known: {})", names.join(", ")),
                    });
                }
            }
        }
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

    pub fn reset_gauge(&mut self, object: &str) -> Result<(), VisionError> {
        self.core.reset_gauge(object)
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

    /// The jar tilted and turned in the camera; its lid `turn_deg` about the jar's axis and
    /// `rise_m` up it.
    fn jar_and_lid(turn_deg: f64, rise_m: f64) -> [ObjectPose; 2] {
        let jar = Isometry3::from_parts(
            Translation3::new(0.05, -0.02, 0.6),
            UnitQuaternion::from_euler_angles(0.4, -0.2, 1.0),
        );
        let lid = jar
            * Isometry3::from_parts(
                Translation3::new(0.0, 0.0, 0.1 + rise_m),
                UnitQuaternion::from_euler_angles(0.0, 0.0, turn_deg.to_radians()),
            );
        let p = |name: &str, at| ObjectPose {
            name: name.into(),
            camera_from_object: at,
            marker_ids: vec![0],
            reprojection_rms_px: 0.2,
        };
        [p("jar", jar), p("lid", lid)]
    }

    #[test]
    fn the_turn_gauge_unwraps_the_lid_turn_on_its_jar_and_reports_each_step() {
        let cfg = TrackerConfig {
            filter_time_constant_s: 0.0,
            turn_gauges: vec![TurnGaugeSpec { object: "lid".into(), relative_to: "jar".into() }],
            ..TrackerConfig::default()
        };
        let mut t = ObjectTracker::new(cfg, &["jar".into(), "lid".into()]);
        let turned = |e: &[TrackEvent]| {
            e.iter()
                .filter_map(|e| match e {
                    TrackEvent::Turned { turn_rad, rise_m, .. } => Some((*turn_rad, *rise_m)),
                    _ => None,
                })
                .collect::<Vec<_>>()
        };
        // From 170 degrees: the first sighting is the reference (0, 0).
        let e = t.observe(&jar_and_lid(170.0, 0.0), 0.0);
        assert_eq!(turned(&e), [(0.0, 0.0)]);
        assert!(names(&e).contains(&"vision.lid.turned".to_string()));
        // A degree is less than a report's step: nothing.
        assert!(turned(&t.observe(&jar_and_lid(171.0, 0.0), 0.1)).is_empty());
        // One and a half turns in 10 degree steps, rising 3 mm a turn: unwrapped across +-180.
        let mut last = (0.0, 0.0);
        for k in 1..=54 {
            let deg = 170.0 + 10.0 * k as f64;
            let e = t.observe(&jar_and_lid(deg, 0.003 * (deg - 170.0) / 360.0), 0.1 + 0.1 * k as f64);
            let r = turned(&e);
            assert_eq!(r.len(), 1, "step {k}: {e:?}");
            last = r[0];
        }
        assert!((last.0 - 3.0 * std::f64::consts::PI).abs() < 1e-9, "{last:?}");
        assert!((last.1 - 0.0045).abs() < 1e-9, "{last:?}");
        // Turning back (screwing on) is negative; a reset starts from where the lid is.
        let e = t.observe(&jar_and_lid(170.0 + 540.0 - 90.0, 0.0045), 6.0);
        assert!((turned(&e)[0].0 - 2.5 * std::f64::consts::PI).abs() < 1e-9);
        t.reset_gauge("lid").unwrap();
        assert_eq!(turned(&t.observe(&jar_and_lid(20.0, 0.002), 6.1)), [(0.0, 0.0)]);
        let e = t.observe(&jar_and_lid(50.0, 0.002), 6.2);
        assert!((turned(&e)[0].0 - 30f64.to_radians()).abs() < 1e-9);
        // The jar unseen (its labels in the holding hand): against where it was last seen,
        // up to `turn_base_hold_s` before; after that, no reading.
        let e = t.observe(&jar_and_lid(90.0, 0.002)[1..], 6.3);
        assert!((turned(&e)[0].0 - 70f64.to_radians()).abs() < 1e-9, "{e:?}");
        assert!(turned(&t.observe(&jar_and_lid(120.0, 0.002)[1..], 6.2 + 60.5)).is_empty());
        // An unknown gauge: an error that names the ones there are.
        let e = t.reset_gauge("cap").unwrap_err().to_string();
        assert!(e.contains("`cap`") && e.contains("lid"), "{e}");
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
