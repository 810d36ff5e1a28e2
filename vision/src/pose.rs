//! 6-D poses from detections: single markers with `SOLVEPNP_IPPE_SQUARE`, objects by fusing all
//! of their visible markers in one Levenberg-Marquardt `solvePnP` over every corner, seeded with
//! each single-marker solution (IPPE's two-fold ambiguity is resolved by the fused residual).
//!
//! Frames: `camera_from_marker` / `camera_from_object` map marker/object coordinates (metres) to
//! the OpenCV camera frame (x right, y down, z forward). Reprojection errors are RMS over the
//! corners used, in pixels.

use crate::camera::CameraModel;
use crate::detector::Detection;
use crate::error::{CvContext, VisionError};
use crate::objects::ObjectSet;
use nalgebra::{Isometry3, Point2, Point3, Translation3, UnitQuaternion, Vector3};
use opencv::calib3d;
use opencv::core::{Mat, Point2d, Point3d, Vector};
use opencv::prelude::*;

/// Corners of a marker of side `length_m` in its own frame, OpenCV order.
pub fn marker_corners_m(length_m: f64) -> [Point3<f64>; 4] {
    let h = length_m / 2.0;
    [Point3::new(-h, h, 0.0), Point3::new(h, h, 0.0), Point3::new(h, -h, 0.0), Point3::new(-h, -h, 0.0)]
}

/// Default of [`PoseEstimator::set_max_obliquity_deg`].
pub const DEFAULT_MAX_OBLIQUITY_DEG: f64 = 65.0;

/// Angle between a marker's normal (+z) and the line of sight to its centre, radians.
pub fn obliquity_rad(camera_from_marker: &Isometry3<f64>) -> f64 {
    let normal = camera_from_marker.rotation * Vector3::z();
    let to_camera = -camera_from_marker.translation.vector;
    normal.angle(&to_camera)
}

/// Pose of one marker.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerPose {
    pub id: i32,
    pub camera_from_marker: Isometry3<f64>,
    pub reprojection_rms_px: f64,
}

/// Pose of an object from one or more of its markers.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectPose {
    pub name: String,
    pub camera_from_object: Isometry3<f64>,
    /// Ids of the markers that were fused, ascending.
    pub marker_ids: Vec<i32>,
    pub reprojection_rms_px: f64,
}

/// Pose estimation against one camera.
pub struct PoseEstimator {
    camera: CameraModel,
    max_obliquity_rad: f64,
    k: Mat,
    dist: Mat,
}

fn to_isometry(rvec: &Mat, tvec: &Mat) -> Result<Isometry3<f64>, VisionError> {
    let r = rvec.data_typed::<f64>().cv("rvec")?;
    let t = tvec.data_typed::<f64>().cv("tvec")?;
    Ok(Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_scaled_axis(Vector3::new(r[0], r[1], r[2])),
    ))
}

fn to_rt(pose: &Isometry3<f64>) -> Result<(Mat, Mat), VisionError> {
    let r = pose.rotation.scaled_axis();
    let t = pose.translation.vector;
    let rv = Mat::from_slice(&[r.x, r.y, r.z]).cv("rvec")?.t().cv("t")?.to_mat().cv("rvec")?;
    let tv = Mat::from_slice(&[t.x, t.y, t.z]).cv("tvec")?.t().cv("t")?.to_mat().cv("tvec")?;
    Ok((rv, tv))
}

impl PoseEstimator {
    pub fn new(camera: CameraModel) -> Result<Self, VisionError> {
        let k = camera.camera_matrix_mat()?;
        let dist = camera.distortion_mat()?;
        Ok(PoseEstimator { camera, max_obliquity_rad: DEFAULT_MAX_OBLIQUITY_DEG.to_radians(), k, dist })
    }

    /// Markers seen more obliquely than this (angle between the marker's normal and the line
    /// of sight) are left out of an object's fusion when a less oblique one is visible: their
    /// corners are the least accurate. Degrees.
    pub fn set_max_obliquity_deg(&mut self, deg: f64) {
        self.max_obliquity_rad = deg.to_radians();
    }

    pub fn camera(&self) -> &CameraModel {
        &self.camera
    }

    /// Project points given in a frame `camera_from_frame` (metres) to pixels with OpenCV.
    pub fn project(
        &self,
        camera_from_frame: &Isometry3<f64>,
        points_m: &[Point3<f64>],
    ) -> Result<Vec<Point2<f64>>, VisionError> {
        let obj: Vector<Point3d> = points_m.iter().map(|p| Point3d::new(p.x, p.y, p.z)).collect();
        let (rv, tv) = to_rt(camera_from_frame)?;
        let mut img: Vector<Point2d> = Vector::new();
        calib3d::project_points_def(&obj, &rv, &tv, &self.k, &self.dist, &mut img).cv("projectPoints")?;
        Ok(img.iter().map(|p| Point2::new(p.x, p.y)).collect())
    }

    fn rms(
        &self,
        camera_from_frame: &Isometry3<f64>,
        points_m: &[Point3<f64>],
        pixels: &[Point2<f64>],
    ) -> Result<f64, VisionError> {
        let proj = self.project(camera_from_frame, points_m)?;
        let ss: f64 = proj.iter().zip(pixels).map(|(a, b)| (a - b).norm_squared()).sum();
        Ok((ss / pixels.len().max(1) as f64).sqrt())
    }

    /// Single-marker pose with IPPE_SQUARE.
    pub fn marker_pose(&self, det: &Detection, length_m: f64) -> Result<MarkerPose, VisionError> {
        let obj: Vector<Point3d> =
            marker_corners_m(length_m).iter().map(|p| Point3d::new(p.x, p.y, p.z)).collect();
        let img: Vector<Point2d> = det.corners_px.iter().map(|p| Point2d::new(p.x, p.y)).collect();
        let mut rv = Mat::default();
        let mut tv = Mat::default();
        let ok = calib3d::solve_pnp(
            &obj,
            &img,
            &self.k,
            &self.dist,
            &mut rv,
            &mut tv,
            false,
            calib3d::SOLVEPNP_IPPE_SQUARE,
        )
        .cv("solvePnP(IPPE_SQUARE)")?;
        if !ok {
            return Err(VisionError::OpenCv {
                context: "solvePnP(IPPE_SQUARE)",
                cause: opencv::Error::new(0, format!("no solution for marker {}", det.id)),
            });
        }
        let pose = to_isometry(&rv, &tv)?;
        let rms = self.rms(&pose, &marker_corners_m(length_m), &det.corners_px)?;
        Ok(MarkerPose { id: det.id, camera_from_marker: pose, reprojection_rms_px: rms })
    }

    /// Poses of every object of `objects` with at least one detected marker. Detections of
    /// ids no object carries are ignored.
    pub fn object_poses(
        &self,
        detections: &[Detection],
        objects: &ObjectSet,
    ) -> Result<Vec<ObjectPose>, VisionError> {
        let mut out = Vec::new();
        for object in &objects.objects {
            // (id, seed object pose, corners in the object frame, image corners, obliquity)
            type Seen = (i32, Isometry3<f64>, Vec<Point3<f64>>, [Point2<f64>; 4], f64);
            let mut seen: Vec<Seen> = Vec::new();
            for det in detections {
                let Some(mount) = object.markers.iter().find(|m| m.id == det.id) else {
                    continue;
                };
                if seen.iter().any(|s| s.0 == det.id) {
                    continue; // the same id twice in one image: keep the first
                }
                let mp = self.marker_pose(det, mount.length_m)?;
                let corners =
                    marker_corners_m(mount.length_m).iter().map(|c| mount.object_from_marker * c).collect();
                seen.push((
                    det.id,
                    mp.camera_from_marker * mount.object_from_marker.inverse(),
                    corners,
                    det.corners_px,
                    obliquity_rad(&mp.camera_from_marker),
                ));
            }
            if seen.iter().any(|s| s.4 <= self.max_obliquity_rad) {
                seen.retain(|s| s.4 <= self.max_obliquity_rad);
            }
            let mut obj_pts: Vec<Point3<f64>> = Vec::new();
            let mut img_pts: Vec<Point2<f64>> = Vec::new();
            let mut seeds: Vec<Isometry3<f64>> = Vec::new();
            let mut ids = Vec::new();
            for (id, seed, corners, px, _) in seen {
                obj_pts.extend(corners);
                img_pts.extend_from_slice(&px);
                seeds.push(seed);
                ids.push(id);
            }
            if ids.is_empty() {
                continue;
            }
            let mut best: Option<(f64, Isometry3<f64>)> = None;
            if ids.len() == 1 {
                let rms = self.rms(&seeds[0], &obj_pts, &img_pts)?;
                best = Some((rms, seeds[0]));
            } else {
                for seed in &seeds {
                    let pose = self.refine(seed, &obj_pts, &img_pts)?;
                    let rms = self.rms(&pose, &obj_pts, &img_pts)?;
                    if best.is_none_or(|(b, _)| rms < b) {
                        best = Some((rms, pose));
                    }
                }
            }
            let Some((rms, pose)) = best else {
                continue;
            };
            let mut sorted = ids.clone();
            sorted.sort_unstable();
            out.push(ObjectPose {
                name: object.name.clone(),
                camera_from_object: pose,
                marker_ids: sorted,
                reprojection_rms_px: rms,
            });
        }
        Ok(out)
    }

    /// Levenberg-Marquardt refinement over all corners from a seed pose.
    fn refine(
        &self,
        seed: &Isometry3<f64>,
        obj_pts: &[Point3<f64>],
        img_pts: &[Point2<f64>],
    ) -> Result<Isometry3<f64>, VisionError> {
        let obj: Vector<Point3d> = obj_pts.iter().map(|p| Point3d::new(p.x, p.y, p.z)).collect();
        let img: Vector<Point2d> = img_pts.iter().map(|p| Point2d::new(p.x, p.y)).collect();
        let (mut rv, mut tv) = to_rt(seed)?;
        calib3d::solve_pnp_refine_lm_def(&obj, &img, &self.k, &self.dist, &mut rv, &mut tv)
            .cv("solvePnPRefineLM")?;
        to_isometry(&rv, &tv)
    }
}

/// Angle of the relative rotation between two poses, radians.
pub fn rotation_error_rad(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    a.rotation.angle_to(&b.rotation)
}

/// Distance between the origins of two poses, metres.
pub fn position_error_m(a: &Isometry3<f64>, b: &Isometry3<f64>) -> f64 {
    (a.translation.vector - b.translation.vector).norm()
}
