//! Pinhole camera with OpenCV's distortion model, read from and written to OpenCV calibration
//! files (YAML or XML through `cv::FileStorage`, the format of OpenCV's calibration sample:
//! `image_width`, `image_height`, `camera_matrix`, `distortion_coefficients`).
//!
//! Frames: the camera frame has x right, y down, z forward (OpenCV's); pixels have the centre of
//! the top-left pixel at (0, 0). Units: pixels for the intrinsics, metres elsewhere.

use crate::error::{CvContext, VisionError};
use nalgebra::{Matrix3, Point2, Point3, Vector3};
use opencv::core::{self, FileStorage, Mat};
use opencv::prelude::*;
use std::path::{Path, PathBuf};

/// Intrinsics and distortion of one camera.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraModel {
    pub width_px: u32,
    pub height_px: u32,
    /// `[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]` in pixels.
    pub camera_matrix: Matrix3<f64>,
    /// OpenCV order: k1, k2, p1, p2[, k3[, k4, k5, k6]] (unitless). Empty = no distortion.
    pub distortion: Vec<f64>,
}

impl CameraModel {
    /// A camera without distortion.
    pub fn pinhole(width_px: u32, height_px: u32, fx: f64, fy: f64, cx: f64, cy: f64) -> Self {
        CameraModel {
            width_px,
            height_px,
            camera_matrix: Matrix3::new(fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0),
            distortion: Vec::new(),
        }
    }

    pub fn fx(&self) -> f64 {
        self.camera_matrix[(0, 0)]
    }
    pub fn fy(&self) -> f64 {
        self.camera_matrix[(1, 1)]
    }
    pub fn cx(&self) -> f64 {
        self.camera_matrix[(0, 2)]
    }
    pub fn cy(&self) -> f64 {
        self.camera_matrix[(1, 2)]
    }

    /// Read an OpenCV calibration file (`.yaml`, `.yml`, `.xml`, `.json`).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, VisionError> {
        let path = path.as_ref();
        let err = |why: String| VisionError::Calibration { path: path.to_path_buf(), why };
        if !path.is_file() {
            return Err(VisionError::Io {
                path: path.to_path_buf(),
                cause: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
            });
        }
        let name = path.to_str().ok_or_else(|| err("path is not UTF-8".into()))?;
        // FileStorage throws on malformed files: turn that into a message naming the file.
        let fs = FileStorage::new_def(name, core::FileStorage_Mode::READ as i32)
            .map_err(|e| err(format!("not a valid OpenCV YAML/XML file: {}", e.message)))?;
        if !fs.is_opened().cv("FileStorage::isOpened")? {
            return Err(err("OpenCV could not open it as YAML/XML".into()));
        }
        let read_mat = |key: &str, alt: &str| -> Result<Mat, VisionError> {
            for k in [key, alt] {
                let node = fs.get(k).cv("FileStorage::operator[]")?;
                if !node.empty().cv("FileNode::empty")? {
                    return node.mat().map_err(|e| err(format!("`{k}` is not a matrix: {}", e.message)));
                }
            }
            Err(err(format!("missing `{key}` (expected an !!opencv-matrix node)")))
        };
        let read_int = |key: &str| -> Result<Option<u32>, VisionError> {
            let node = fs.get(key).cv("FileStorage::operator[]")?;
            if node.empty().cv("FileNode::empty")? {
                return Ok(None);
            }
            if !node.is_int().cv("FileNode::isInt")? {
                return Err(err(format!("`{key}` must be an integer")));
            }
            let v = node.to_i32().cv("FileNode::operator int")?;
            if v <= 0 {
                return Err(err(format!("`{key}` must be > 0, got {v}")));
            }
            Ok(Some(v as u32))
        };
        let k = read_mat("camera_matrix", "cameraMatrix")?;
        if k.rows() != 3 || k.cols() != 3 {
            return Err(err(format!("`camera_matrix` must be 3x3, got {}x{}", k.rows(), k.cols())));
        }
        let k = mat_to_f64(&k).map_err(|e| err(format!("`camera_matrix`: {e}")))?;
        let camera_matrix = Matrix3::from_row_slice(&k);
        let d = read_mat("distortion_coefficients", "distCoeffs")?;
        let distortion = if d.empty() {
            Vec::new()
        } else {
            if d.rows() != 1 && d.cols() != 1 {
                return Err(err(format!(
                    "`distortion_coefficients` must be a vector, got {}x{}",
                    d.rows(),
                    d.cols()
                )));
            }
            mat_to_f64(&d).map_err(|e| err(format!("`distortion_coefficients`: {e}")))?
        };
        if ![0, 4, 5, 8, 12, 14].contains(&distortion.len()) {
            return Err(err(format!(
                "`distortion_coefficients` must have 4, 5, 8, 12 or 14 entries, got {}",
                distortion.len()
            )));
        }
        let width_px = read_int("image_width")?.ok_or_else(|| err("missing `image_width`".into()))?;
        let height_px = read_int("image_height")?.ok_or_else(|| err("missing `image_height`".into()))?;
        let cam = CameraModel { width_px, height_px, camera_matrix, distortion };
        cam.validate().map_err(err)?;
        Ok(cam)
    }

    fn validate(&self) -> Result<(), String> {
        let k = &self.camera_matrix;
        if !(k[(0, 0)] > 0.0 && k[(1, 1)] > 0.0) {
            return Err(format!("focal lengths must be > 0, got fx={} fy={}", k[(0, 0)], k[(1, 1)]));
        }
        if k[(2, 0)] != 0.0 || k[(2, 1)] != 0.0 || k[(2, 2)] != 1.0 || k[(1, 0)] != 0.0 {
            return Err("camera_matrix last row must be [0, 0, 1] and K[1][0] = 0".into());
        }
        if k.iter().chain(self.distortion.iter()).any(|v| !v.is_finite()) {
            return Err("non-finite value in the intrinsics".into());
        }
        Ok(())
    }

    /// Write an OpenCV calibration file (format chosen by the extension: .yaml/.yml/.xml).
    pub fn save(&self, path: impl AsRef<Path>, extra: &[(&str, f64)]) -> Result<(), VisionError> {
        let path = path.as_ref();
        let err = |why: String| VisionError::Calibration { path: path.to_path_buf(), why };
        let name = path.to_str().ok_or_else(|| err("path is not UTF-8".into()))?;
        let mut fs = FileStorage::new_def(name, core::FileStorage_Mode::WRITE as i32)
            .map_err(|e| err(format!("cannot write: {}", e.message)))?;
        if !fs.is_opened().cv("FileStorage::isOpened")? {
            return Err(err("cannot open for writing".into()));
        }
        fs.write_i32("image_width", self.width_px as i32).cv("FileStorage::write")?;
        fs.write_i32("image_height", self.height_px as i32).cv("FileStorage::write")?;
        fs.write_mat("camera_matrix", &self.camera_matrix_mat()?).cv("FileStorage::write")?;
        fs.write_mat("distortion_coefficients", &self.distortion_mat()?).cv("FileStorage::write")?;
        for (k, v) in extra {
            fs.write_f64(k, *v).cv("FileStorage::write")?;
        }
        fs.release().cv("FileStorage::release")?;
        Ok(())
    }

    /// K as a 3x3 CV_64F Mat.
    pub fn camera_matrix_mat(&self) -> Result<Mat, VisionError> {
        let rows: Vec<[f64; 3]> = (0..3)
            .map(|r| [self.camera_matrix[(r, 0)], self.camera_matrix[(r, 1)], self.camera_matrix[(r, 2)]])
            .collect();
        Mat::from_slice_2d(&rows).cv("Mat::from_slice_2d")
    }

    /// Distortion as a 1xN CV_64F Mat (1x5 zeros when there is none).
    pub fn distortion_mat(&self) -> Result<Mat, VisionError> {
        let d = if self.distortion.is_empty() { vec![0.0; 5] } else { self.distortion.clone() };
        Mat::from_slice(&d).cv("Mat::from_slice")?.try_clone().cv("Mat::clone")
    }

    fn coeffs(&self) -> [f64; 8] {
        let mut c = [0.0; 8];
        for (i, v) in self.distortion.iter().take(8).enumerate() {
            c[i] = *v;
        }
        c
    }

    /// Whether the pure-Rust projection below models this distortion exactly (up to 8 terms).
    pub fn rust_model_is_exact(&self) -> bool {
        self.distortion.len() <= 8 || self.distortion[8..].iter().all(|v| *v == 0.0)
    }

    /// Distort normalised coordinates (x/z, y/z) with OpenCV's rational + tangential model.
    pub fn distort_normalized(&self, xn: f64, yn: f64) -> (f64, f64) {
        let [k1, k2, p1, p2, k3, k4, k5, k6] = self.coeffs();
        let r2 = xn * xn + yn * yn;
        let r4 = r2 * r2;
        let r6 = r4 * r2;
        let radial = (1.0 + k1 * r2 + k2 * r4 + k3 * r6) / (1.0 + k4 * r2 + k5 * r4 + k6 * r6);
        let xd = xn * radial + 2.0 * p1 * xn * yn + p2 * (r2 + 2.0 * xn * xn);
        let yd = yn * radial + p1 * (r2 + 2.0 * yn * yn) + 2.0 * p2 * xn * yn;
        (xd, yd)
    }

    /// Project a point in the camera frame (metres) to pixels; `None` behind the camera.
    pub fn project(&self, p_camera_m: &Point3<f64>) -> Option<Point2<f64>> {
        if p_camera_m.z <= 1e-9 {
            return None;
        }
        let (xd, yd) = self.distort_normalized(p_camera_m.x / p_camera_m.z, p_camera_m.y / p_camera_m.z);
        let k = &self.camera_matrix;
        Some(Point2::new(k[(0, 0)] * xd + k[(0, 1)] * yd + k[(0, 2)], k[(1, 1)] * yd + k[(1, 2)]))
    }

    /// Viewing ray (z = 1) through a pixel: undistortion by fixed-point iteration as in
    /// OpenCV's `undistortPoints`, refined with Newton steps on the forward model.
    pub fn unproject(&self, pixel: &Point2<f64>) -> Vector3<f64> {
        let k = &self.camera_matrix;
        let yd = (pixel.y - k[(1, 2)]) / k[(1, 1)];
        let xd = (pixel.x - k[(0, 2)] - k[(0, 1)] * yd) / k[(0, 0)];
        if self.distortion.iter().all(|v| *v == 0.0) {
            return Vector3::new(xd, yd, 1.0);
        }
        let (mut x, mut y) = (xd, yd);
        for _ in 0..20 {
            // Newton with a numerical Jacobian: converges in a few steps for sane lenses.
            let (fx, fy) = self.distort_normalized(x, y);
            let (ex, ey) = (fx - xd, fy - yd);
            if ex.abs() < 1e-13 && ey.abs() < 1e-13 {
                break;
            }
            let h = 1e-7;
            let (ax, ay) = self.distort_normalized(x + h, y);
            let (bx, by) = self.distort_normalized(x, y + h);
            let (j00, j10, j01, j11) = ((ax - fx) / h, (ay - fy) / h, (bx - fx) / h, (by - fy) / h);
            let det = j00 * j11 - j01 * j10;
            if det.abs() < 1e-12 {
                break;
            }
            x -= (j11 * ex - j01 * ey) / det;
            y -= (-j10 * ex + j00 * ey) / det;
        }
        Vector3::new(x, y, 1.0)
    }
}

/// Elements of a CV_32F or CV_64F matrix, row-major, as f64.
fn mat_to_f64(m: &Mat) -> Result<Vec<f64>, String> {
    let mut d = Mat::default();
    m.convert_to_def(&mut d, core::CV_64F).map_err(|e| format!("cannot convert to double: {}", e.message))?;
    let d = if d.is_continuous() { d } else { d.try_clone().map_err(|e| e.message)? };
    let v = d.data_typed::<f64>().map_err(|e| format!("unexpected element type: {}", e.message))?;
    Ok(v.to_vec())
}

/// Resolve a path given relative to the repository root (where `config/` lives), by the rule
/// of the `ambidex` crate's assets: as given when it is absolute or exists from the working
/// directory, else under `AMBIDEX_ROOT`, else under the working directory.
pub fn repo_path(rel: impl AsRef<Path>) -> PathBuf {
    let rel = rel.as_ref();
    if rel.is_absolute() || rel.exists() {
        return rel.to_path_buf();
    }
    match std::env::var_os("AMBIDEX_ROOT") {
        Some(r) if !r.is_empty() => PathBuf::from(r).join(rel),
        _ => rel.to_path_buf(),
    }
}

#[cfg(test)]
mod tests {
    /// The repository's copy of a shipped file (tests run in `vision/`).
    fn repo_path(rel: impl AsRef<std::path::Path>) -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
    }
    use super::*;
    use crate::tempdir::TempDir;

    fn tmp(dir: &TempDir, name: &str) -> PathBuf {
        dir.join(name)
    }

    fn sample() -> CameraModel {
        let mut c = CameraModel::pinhole(1280, 720, 920.0, 921.0, 641.5, 359.25);
        c.distortion = vec![-0.05, 0.02, 0.001, -0.0005, 0.003];
        c
    }

    #[test]
    fn yaml_and_xml_round_trip() {
        let dir = TempDir::new("vision-camera");
        for ext in ["yaml", "xml"] {
            let p = tmp(&dir, &format!("cam.{ext}"));
            let c = sample();
            c.save(&p, &[("rms_px", 0.25)]).unwrap();
            let back = CameraModel::load(&p).unwrap();
            assert_eq!(back, c, "{ext}");
        }
    }

    #[test]
    fn shipped_camera_file_loads() {
        let c = CameraModel::load(repo_path("config/camera.yaml")).unwrap();
        assert_eq!((c.width_px, c.height_px), (1280, 720));
        assert!(c.fx() > 500.0 && c.fx() < 2000.0);
    }

    #[test]
    fn bad_files_give_clear_errors() {
        let dir = TempDir::new("vision-camera");
        let missing = CameraModel::load(tmp(&dir, "nope.yaml")).unwrap_err().to_string();
        assert!(missing.contains("nope.yaml") && missing.contains("no such file"), "{missing}");

        let garbage = tmp(&dir, "garbage.yaml");
        std::fs::write(&garbage, "%YAML:1.0\n---\ncamera_matrix: [1, 2\n").unwrap();
        let e = CameraModel::load(&garbage).unwrap_err().to_string();
        assert!(e.contains("garbage.yaml"), "{e}");

        let no_k = tmp(&dir, "nok.yaml");
        std::fs::write(&no_k, "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n").unwrap();
        let e = CameraModel::load(&no_k).unwrap_err().to_string();
        assert!(e.contains("camera_matrix"), "{e}");

        let bad_k = tmp(&dir, "badk.yaml");
        std::fs::write(
            &bad_k,
            "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [1, 0, 0, 1]\ndistortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [0, 0, 0, 0, 0]\n",
        )
        .unwrap();
        let e = CameraModel::load(&bad_k).unwrap_err().to_string();
        assert!(e.contains("3x3"), "{e}");
    }

    #[test]
    fn rust_projection_matches_opencv() {
        use opencv::core::{Point3d, Vector};
        let c = sample();
        let pts = [Point3::new(0.1, -0.05, 0.6), Point3::new(-0.3, 0.2, 0.9), Point3::new(0.0, 0.0, 1.0)];
        let obj: Vector<Point3d> = pts.iter().map(|p| Point3d::new(p.x, p.y, p.z)).collect();
        let mut img: Vector<core::Point2d> = Vector::new();
        let zero = Mat::from_slice(&[0.0f64; 3]).unwrap().try_clone().unwrap();
        opencv::calib3d::project_points_def(
            &obj,
            &zero,
            &zero,
            &c.camera_matrix_mat().unwrap(),
            &c.distortion_mat().unwrap(),
            &mut img,
        )
        .unwrap();
        for (p, q) in pts.iter().zip(img.iter()) {
            let r = c.project(p).unwrap();
            assert!((r.x - q.x).abs() < 1e-9 && (r.y - q.y).abs() < 1e-9);
            let ray = c.unproject(&r);
            assert!((ray.x - p.x / p.z).abs() < 1e-9 && (ray.y - p.y / p.z).abs() < 1e-9);
        }
    }
}
