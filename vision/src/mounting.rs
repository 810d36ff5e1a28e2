//! The camera's mounting, `world_from_camera`, measured from a marker board lying in the cell:
//! the board is an objects file (as `config/objects.yaml`) with one object whose frame is the
//! world, so its markers' `object_from_marker` are their poses in the world frame. The markers
//! seen are fitted together (every corner, Levenberg-Marquardt from each marker's own pose, the
//! best kept: [`PoseEstimator::object_poses`]) into `camera_from_world`, and inverted.

use crate::camera::CameraModel;
use crate::detector::{Detection, Detector};
use crate::error::VisionError;
use crate::objects::ObjectSet;
use crate::pose::PoseEstimator;
use nalgebra::Isometry3;
use opencv::core::Mat;

/// Fewest board markers a mounting is measured from: one marker's pose is ambiguous when it
/// is seen obliquely, as a table is.
pub const MIN_BOARD_MARKERS: usize = 2;

/// A measured mounting.
#[derive(Debug, Clone, PartialEq)]
pub struct Mounting {
    /// The camera's pose in the world (OpenCV camera frame: x right, y down, z forward).
    pub world_from_camera: Isometry3<f64>,
    /// Board markers the fit used, sorted.
    pub marker_ids: Vec<i32>,
    /// RMS reprojection error of their corners (px).
    pub reprojection_rms_px: f64,
}

/// The board's one object: its frame is the world's.
fn board_object(board: &ObjectSet) -> Result<&crate::objects::ObjectModel, VisionError> {
    match board.objects.as_slice() {
        [one] => Ok(one),
        other => Err(VisionError::CalibrationFailed(format!(
            "a mounting board has exactly one object (the world, its markers' poses in the world \
             frame), this one has {}",
            other.len()
        ))),
    }
}

/// Measures the mounting from `detections` in an image of the board (the camera's
/// calibration in `estimator`). Fails, naming the markers, when fewer than
/// [`MIN_BOARD_MARKERS`] of the board's are seen.
pub fn mounting_from_detections(
    estimator: &PoseEstimator,
    detections: &[Detection],
    board: &ObjectSet,
) -> Result<Mounting, VisionError> {
    let object = board_object(board)?;
    let board_ids: Vec<i32> = object.markers.iter().map(|m| m.id).collect();
    let mut seen: Vec<i32> = detections.iter().map(|d| d.id).filter(|id| board_ids.contains(id)).collect();
    seen.sort_unstable();
    seen.dedup();
    if seen.len() < MIN_BOARD_MARKERS {
        let others: Vec<i32> = detections.iter().map(|d| d.id).filter(|id| !board_ids.contains(id)).collect();
        return Err(VisionError::CalibrationFailed(format!(
            "the camera sees {} of the board's markers {board_ids:?} ({seen:?}; other markers: \
             {others:?}); a mounting needs at least {MIN_BOARD_MARKERS}: is the board in view, lit \
             and unoccluded?",
            seen.len()
        )));
    }
    let poses = estimator.object_poses(detections, board)?;
    let pose = poses.into_iter().find(|p| p.name == object.name).ok_or_else(|| {
        VisionError::CalibrationFailed(format!(
            "no pose of the board `{}` from markers {seen:?}",
            object.name
        ))
    })?;
    Ok(Mounting {
        world_from_camera: pose.camera_from_object.inverse(),
        marker_ids: pose.marker_ids,
        reprojection_rms_px: pose.reprojection_rms_px,
    })
}

/// Detects the board in `image` (8-bit grey) and measures the mounting.
pub fn measure_mounting(
    image: &Mat,
    camera: CameraModel,
    detector: &Detector,
    board: &ObjectSet,
) -> Result<Mounting, VisionError> {
    let detections = detector.detect(image)?;
    let estimator = PoseEstimator::new(camera)?;
    mounting_from_detections(&estimator, &detections, board)
}

/// Roll, pitch and yaw (rad) of a rotation, fixed axes (URDF: R = Rz(yaw) Ry(pitch) Rx(roll)),
/// as the cell's configuration files write poses.
pub fn rpy_rad(pose: &Isometry3<f64>) -> [f64; 3] {
    let (r, p, y) = pose.rotation.euler_angles();
    [r, p, y]
}
