//! Drawing detections for people: marker outlines and ids (OpenCV's `drawDetectedMarkers`)
//! and pose axes (`drawFrameAxes`: x red, y green, z blue).

use crate::camera::CameraModel;
use crate::detector::Detection;
use crate::error::{CvContext, VisionError};
use nalgebra::Isometry3;
use opencv::core::{Mat, Point2f, Scalar, Vector};
use opencv::prelude::*;
use opencv::{aruco, calib3d, imgproc};

/// A BGR copy of `image` with the detections (and, given a camera, the poses as axes of
/// `axis_length_m`) drawn on it.
pub fn draw_detections(
    image: &Mat,
    detections: &[Detection],
    poses: &[(Isometry3<f64>, f64)],
    camera: Option<&CameraModel>,
) -> Result<Mat, VisionError> {
    let mut bgr = Mat::default();
    if image.channels() == 1 {
        imgproc::cvt_color_def(image, &mut bgr, imgproc::COLOR_GRAY2BGR).cv("cvtColor")?;
    } else {
        bgr = image.try_clone().cv("Mat::clone")?;
    }
    let corners: Vector<Vector<Point2f>> = detections
        .iter()
        .map(|d| {
            d.corners_px.iter().map(|p| Point2f::new(p.x as f32, p.y as f32)).collect::<Vector<Point2f>>()
        })
        .collect();
    let ids: Vector<i32> = detections.iter().map(|d| d.id).collect();
    aruco::draw_detected_markers(&mut bgr, &corners, &ids, Scalar::new(0.0, 255.0, 0.0, 0.0))
        .cv("drawDetectedMarkers")?;
    if let Some(cam) = camera {
        let k = cam.camera_matrix_mat()?;
        let dist = cam.distortion_mat()?;
        for (pose, axis_m) in poses {
            let r = pose.rotation.scaled_axis();
            let t = pose.translation.vector;
            let rv = Mat::from_slice(&[r.x, r.y, r.z]).cv("rvec")?.try_clone().cv("rvec")?;
            let tv = Mat::from_slice(&[t.x, t.y, t.z]).cv("tvec")?.try_clone().cv("tvec")?;
            calib3d::draw_frame_axes(&mut bgr, &k, &dist, &rv, &tv, *axis_m as f32, 2).cv("drawFrameAxes")?;
        }
    }
    Ok(bgr)
}
