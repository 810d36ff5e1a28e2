//! The camera model: pinhole intrinsics and OpenCV's distortion model (k1, k2, p1, p2[, k3[,
//! k4, k5, k6]]), read from OpenCV's YAML calibration format (`cv::FileStorage`), with the
//! forward projection and its inverse (OpenCV's iterative undistortion).
//!
//! Frames: the OpenCV camera frame (x right, y down, z forward, metres); pixel coordinates
//! with (0, 0) at the centre of the top-left pixel, as OpenCV uses.

use super::error::SimError;
use nalgebra as na;
use std::path::Path;

/// Intrinsics and distortion of a camera.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraModel {
    pub width: u32,
    pub height: u32,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    /// k1, k2, p1, p2, k3, k4, k5, k6 (missing ones are 0).
    pub dist: [f64; 8],
}

impl CameraModel {
    /// Reads an OpenCV calibration YAML (`image_width`, `image_height`, `camera_matrix`,
    /// `distortion_coefficients`, as written by `cv::FileStorage` or the calibration tools).
    pub fn load(path: &Path) -> Result<CameraModel, SimError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| SimError::Io { path: path.to_path_buf(), source })?;
        CameraModel::parse(&text, path)
    }

    /// Parses OpenCV calibration YAML; `path` is for error messages.
    pub fn parse(text: &str, path: &Path) -> Result<CameraModel, SimError> {
        // OpenCV writes `%YAML:1.0` (not valid YAML 1.2) and tags matrices `!!opencv-matrix`;
        // blank both out without moving line numbers.
        let cleaned: String = text
            .lines()
            .map(|l| {
                if l.trim_start().starts_with('%') {
                    String::new()
                } else {
                    l.replace("!!opencv-matrix", "")
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        let v: serde_yaml::Value =
            serde_yaml::from_str(&cleaned).map_err(|e| SimError::from_yaml(path, &e))?;
        let num = |key: &str| -> Result<f64, SimError> {
            v.get(key)
                .and_then(|x| x.as_f64())
                .ok_or_else(|| SimError::invalid(path, key, "missing or not a number"))
        };
        let matrix = |keys: &[&str]| -> Result<(String, Vec<f64>, usize, usize), SimError> {
            let (key, m) = keys
                .iter()
                .find_map(|k| v.get(*k).map(|m| (k.to_string(), m)))
                .ok_or_else(|| SimError::invalid(path, keys[0], "missing"))?;
            let rows = m.get("rows").and_then(|x| x.as_u64()).unwrap_or(0) as usize;
            let cols = m.get("cols").and_then(|x| x.as_u64()).unwrap_or(0) as usize;
            let data: Vec<f64> = m
                .get("data")
                .and_then(|d| d.as_sequence())
                .ok_or_else(|| SimError::invalid(path, &format!("{key}.data"), "missing list"))?
                .iter()
                .map(|x| x.as_f64())
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| SimError::invalid(path, &format!("{key}.data"), "non-numeric entry"))?;
            if data.len() != rows * cols {
                return Err(SimError::invalid(
                    path,
                    &format!("{key}.data"),
                    format!("{} values for a {rows}x{cols} matrix", data.len()),
                ));
            }
            Ok((key, data, rows, cols))
        };
        let width = num("image_width")?;
        let height = num("image_height")?;
        let (kkey, k, r, c) = matrix(&["camera_matrix", "K"])?;
        if (r, c) != (3, 3) {
            return Err(SimError::invalid(path, &kkey, "expected a 3x3 matrix"));
        }
        let (dkey, d, _, _) = matrix(&["distortion_coefficients", "dist_coeffs", "D"])?;
        if ![4, 5, 8].contains(&d.len()) {
            return Err(SimError::invalid(
                path,
                &dkey,
                format!("expected 4, 5 or 8 coefficients, got {}", d.len()),
            ));
        }
        let mut dist = [0.0; 8];
        dist[..d.len()].copy_from_slice(&d);
        let m = CameraModel {
            width: width as u32,
            height: height as u32,
            fx: k[0],
            fy: k[4],
            cx: k[2],
            cy: k[5],
            dist,
        };
        if !(m.fx > 0.0 && m.fy > 0.0) || m.width == 0 || m.height == 0 {
            return Err(SimError::invalid(path, &kkey, "focal lengths and image size must be positive"));
        }
        Ok(m)
    }

    /// Distorts normalised image coordinates (x/z, y/z).
    pub fn distort(&self, x: f64, y: f64) -> (f64, f64) {
        let [k1, k2, p1, p2, k3, k4, k5, k6] = self.dist;
        let r2 = x * x + y * y;
        let radial = (1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1.0 + r2 * (k4 + r2 * (k5 + r2 * k6)));
        (
            x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
            y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y,
        )
    }

    /// Projects a point in the camera frame to pixels; `None` behind the camera.
    pub fn project(&self, p_cam: &na::Point3<f64>) -> Option<na::Point2<f64>> {
        if p_cam.z <= 1e-9 {
            return None;
        }
        let (xd, yd) = self.distort(p_cam.x / p_cam.z, p_cam.y / p_cam.z);
        Some(na::Point2::new(self.fx * xd + self.cx, self.fy * yd + self.cy))
    }

    /// Normalised undistorted coordinates of pixel (u, v): OpenCV's fixed-point iteration.
    pub fn undistort(&self, u: f64, v: f64) -> (f64, f64) {
        let xd = (u - self.cx) / self.fx;
        let yd = (v - self.cy) / self.fy;
        let [k1, k2, p1, p2, k3, k4, k5, k6] = self.dist;
        let (mut x, mut y) = (xd, yd);
        for _ in 0..20 {
            let r2 = x * x + y * y;
            let icdist = (1.0 + r2 * (k4 + r2 * (k5 + r2 * k6))) / (1.0 + r2 * (k1 + r2 * (k2 + r2 * k3)));
            let dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
            let dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
            x = (xd - dx) * icdist;
            y = (yd - dy) * icdist;
        }
        (x, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const YAML: &str = "%YAML:1.0\n---\nimage_width: 1280\nimage_height: 720\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 900., 0., 640., 0., 900., 360., 0., 0., 1. ]\ndistortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ -0.1, 0.05, 0.001, -0.0005, 0. ]\n";

    #[test]
    fn parses_opencv_yaml_and_undistort_inverts_distort() {
        let m = CameraModel::parse(YAML, Path::new("c.yaml")).unwrap();
        assert_eq!((m.width, m.height), (1280, 720));
        for (u, v) in [(10.0, 10.0), (640.0, 360.0), (1200.0, 700.0)] {
            let (x, y) = m.undistort(u, v);
            let p = m.project(&na::Point3::new(x, y, 1.0)).unwrap();
            assert!((p.x - u).abs() < 1e-6 && (p.y - v).abs() < 1e-6, "{u},{v} -> {p}");
        }
    }

    #[test]
    fn bad_matrix_is_located() {
        let bad = YAML.replace("0., 0., 1. ]", "0., 1. ]");
        let e = CameraModel::parse(&bad, Path::new("c.yaml")).unwrap_err();
        assert!(e.to_string().contains("camera_matrix.data"), "{e}");
    }
}
