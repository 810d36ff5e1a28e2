//! Camera calibration from a folder of chessboard images: `findChessboardCorners` +
//! `cornerSubPix` per image, then `calibrateCamera` (k1, k2, p1, p2, k3). The result is written
//! as an OpenCV calibration file that `CameraModel::load` reads.

use crate::camera::CameraModel;
use crate::error::{CvContext, VisionError};
use crate::source::{list_images, read_gray};
use nalgebra::Matrix3;
use opencv::core::{self, Mat, Point2f, Point3f, Size, TermCriteria, Vector};
use opencv::prelude::*;
use opencv::{calib3d, imgproc};
use std::path::{Path, PathBuf};

/// The chessboard: inner corners per row (`cols`) and per column (`rows`), square side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chessboard {
    pub cols: u32,
    pub rows: u32,
    pub square_m: f64,
}

/// Outcome of a calibration.
#[derive(Debug, Clone)]
pub struct Calibration {
    pub camera: CameraModel,
    /// RMS reprojection error over all corners, pixels.
    pub rms_px: f64,
    pub used: Vec<PathBuf>,
    pub skipped: Vec<PathBuf>,
}

/// Find the inner chessboard corners in one grey image, refined to subpixel.
pub fn find_corners(gray: &Mat, board: &Chessboard) -> Result<Option<Vector<Point2f>>, VisionError> {
    let size = Size::new(board.cols as i32, board.rows as i32);
    let mut corners: Vector<Point2f> = Vector::new();
    let found = calib3d::find_chessboard_corners(
        gray,
        size,
        &mut corners,
        calib3d::CALIB_CB_ADAPTIVE_THRESH | calib3d::CALIB_CB_NORMALIZE_IMAGE,
    )
    .cv("findChessboardCorners")?;
    if !found {
        return Ok(None);
    }
    let criteria =
        TermCriteria::new(core::TermCriteria_EPS + core::TermCriteria_COUNT, 50, 1e-4).cv("TermCriteria")?;
    imgproc::corner_sub_pix(gray, &mut corners, Size::new(5, 5), Size::new(-1, -1), criteria)
        .cv("cornerSubPix")?;
    Ok(Some(corners))
}

/// Calibrate from every image of `dir` in which the whole board is found (at least 3 needed).
///
/// `fix_k3`: hold k3 at 0 (`CALIB_FIX_K3`), which keeps k1/k2/k3 from trading off against each
/// other when the views do not reach the image corners (typical for few, central views).
pub fn calibrate_folder(dir: &Path, board: &Chessboard, fix_k3: bool) -> Result<Calibration, VisionError> {
    if board.cols < 2 || board.rows < 2 || board.cols == board.rows || board.square_m <= 0.0 {
        return Err(VisionError::BadParameter {
            name: "board",
            value: format!("{}x{} inner corners, {} m", board.cols, board.rows, board.square_m),
            why: "need >= 2 inner corners each way, cols != rows (so the board's orientation is unique) and a square side > 0",
        });
    }
    let files = list_images(dir)?;
    if files.is_empty() {
        return Err(VisionError::CalibrationFailed(format!("no images in {}", dir.display())));
    }
    let mut object_points: Vector<Vector<Point3f>> = Vector::new();
    let mut image_points: Vector<Vector<Point2f>> = Vector::new();
    let board_pts: Vector<Point3f> = (0..board.rows)
        .flat_map(|r| {
            (0..board.cols).map(move |c| {
                Point3f::new((c as f64 * board.square_m) as f32, (r as f64 * board.square_m) as f32, 0.0)
            })
        })
        .collect();
    let (mut used, mut skipped) = (Vec::new(), Vec::new());
    let mut size: Option<Size> = None;
    for f in files {
        let gray = read_gray(&f)?;
        let s = gray.size().cv("Mat::size")?;
        if let Some(prev) = size {
            if prev != s {
                return Err(VisionError::CalibrationFailed(format!(
                    "{}: size {}x{} differs from the first image's {}x{}",
                    f.display(),
                    s.width,
                    s.height,
                    prev.width,
                    prev.height
                )));
            }
        }
        size = Some(s);
        match find_corners(&gray, board)? {
            Some(c) => {
                image_points.push(c);
                object_points.push(board_pts.clone());
                used.push(f);
            }
            None => skipped.push(f),
        }
    }
    if used.len() < 3 {
        return Err(VisionError::CalibrationFailed(format!(
            "the {}x{} board was found in {} image(s) of {}; need at least 3",
            board.cols,
            board.rows,
            used.len(),
            dir.display()
        )));
    }
    let size = size.expect("at least one image");
    let mut k = Mat::default();
    let mut dist = Mat::default();
    let mut rvecs: Vector<Mat> = Vector::new();
    let mut tvecs: Vector<Mat> = Vector::new();
    let criteria = TermCriteria::new(core::TermCriteria_EPS + core::TermCriteria_COUNT, 100, 1e-12)
        .cv("TermCriteria")?;
    let rms = calib3d::calibrate_camera(
        &object_points,
        &image_points,
        size,
        &mut k,
        &mut dist,
        &mut rvecs,
        &mut tvecs,
        if fix_k3 { calib3d::CALIB_FIX_K3 } else { 0 },
        criteria,
    )
    .cv("calibrateCamera")?;
    let kv: Vec<f64> = k.data_typed::<f64>().cv("K")?.to_vec();
    let dv: Vec<f64> = dist.data_typed::<f64>().cv("dist")?.to_vec();
    Ok(Calibration {
        camera: CameraModel {
            width_px: size.width as u32,
            height_px: size.height as u32,
            camera_matrix: Matrix3::from_row_slice(&kv),
            distortion: dv,
        },
        rms_px: rms,
        used,
        skipped,
    })
}
