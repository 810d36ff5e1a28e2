//! A small ray-casting renderer for test images with known ground truth: planar patches
//! (markers with a white quiet zone, chessboards) seen by a `CameraModel`, distortion included,
//! anti-aliased by supersampling every pixel on a regular n x n grid, with optional seeded
//! Gaussian noise. Independent of OpenCV's geometry code, so that tests compare OpenCV's
//! detection and pose against an independent model (OpenCV only supplies the marker bit
//! patterns).
//!
//! Frames: a patch frame has x right, y up along the printed face and z out of it; its origin is
//! the patch centre. `camera_from_patch` maps it into the OpenCV camera frame. Units: metres.

use crate::camera::CameraModel;
use crate::dictionary::DictionaryName;
use crate::error::{CvContext, VisionError};
use crate::objects::ObjectSet;
use nalgebra::{Isometry3, Point2, Point3};
use opencv::core::{Mat, Ptr};
use opencv::prelude::*;
use rand::{Rng, SeedableRng};

/// What is printed on a patch (grey levels 0..=255 as f32).
#[derive(Debug, Clone)]
pub enum Texture {
    /// An ArUco marker of side `length_m` (black border included) on white paper extending
    /// `margin_m` beyond it. `cells[r][c]`: true = white, row 0 at the top (+y).
    Marker { cells: Vec<Vec<bool>>, length_m: f64, margin_m: f64 },
    /// `cols` x `rows` squares of `square_m`, top-left square black, with a white margin.
    Chessboard { cols: u32, rows: u32, square_m: f64, margin_m: f64 },
}

const BLACK: f32 = 20.0;
const WHITE: f32 = 235.0;

impl Texture {
    /// Bits of marker `id` of `dict` (OpenCV's `drawMarker` with one pixel per cell).
    pub fn marker(dict: DictionaryName, id: i32, length_m: f64, margin_m: f64) -> Result<Self, VisionError> {
        dict.check_id(id)?;
        let d: Ptr<opencv::aruco::Dictionary> = dict.load()?;
        let n = d.marker_size() + 2;
        let mut img = Mat::default();
        opencv::aruco::draw_marker(&d, id, n, &mut img, 1).cv("aruco::drawMarker")?;
        let mut cells = Vec::with_capacity(n as usize);
        for r in 0..n {
            let mut row = Vec::with_capacity(n as usize);
            for c in 0..n {
                row.push(*img.at_2d::<u8>(r, c).cv("Mat::at")? > 127);
            }
            cells.push(row);
        }
        Ok(Texture::Marker { cells, length_m, margin_m })
    }

    /// Half extents (x, y) of the printed area, metres.
    pub fn half_extent_m(&self) -> (f64, f64) {
        match self {
            Texture::Marker { length_m, margin_m, .. } => {
                (length_m / 2.0 + margin_m, length_m / 2.0 + margin_m)
            }
            Texture::Chessboard { cols, rows, square_m, margin_m } => {
                (*cols as f64 * square_m / 2.0 + margin_m, *rows as f64 * square_m / 2.0 + margin_m)
            }
        }
    }

    /// Grey level at patch coordinates (x right, y up, metres); `None` off the patch.
    fn sample(&self, x: f64, y: f64) -> Option<f32> {
        let (hx, hy) = self.half_extent_m();
        if x.abs() > hx || y.abs() > hy {
            return None;
        }
        match self {
            Texture::Marker { cells, length_m, .. } => {
                let h = length_m / 2.0;
                if x.abs() >= h || y.abs() >= h {
                    return Some(WHITE);
                }
                let n = cells.len();
                let c = (((x + h) / length_m) * n as f64).floor() as usize;
                let r = (((h - y) / length_m) * n as f64).floor() as usize;
                Some(if cells[r.min(n - 1)][c.min(n - 1)] { WHITE } else { BLACK })
            }
            Texture::Chessboard { cols, rows, square_m, .. } => {
                let w = *cols as f64 * square_m / 2.0;
                let hgt = *rows as f64 * square_m / 2.0;
                if x.abs() >= w || y.abs() >= hgt {
                    return Some(WHITE);
                }
                let c = ((x + w) / square_m).floor() as i64;
                let r = ((hgt - y) / square_m).floor() as i64;
                Some(if (r + c) % 2 == 0 { BLACK } else { WHITE })
            }
        }
    }
}

/// A textured rectangle placed in the camera frame.
#[derive(Debug, Clone)]
pub struct Patch {
    pub camera_from_patch: Isometry3<f64>,
    pub texture: Texture,
}

/// Render settings.
#[derive(Debug, Clone)]
pub struct RenderOptions {
    pub background: u8,
    /// Samples per pixel along each axis (n x n per pixel).
    pub supersampling: u32,
    /// Standard deviation of additive Gaussian noise, grey levels (0 = none).
    pub noise_sigma: f64,
    pub seed: u64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions { background: 110, supersampling: 4, noise_sigma: 0.0, seed: 0 }
    }
}

/// Render patches (painter's order) into a `width x height` grey image, row-major.
pub fn render(camera: &CameraModel, patches: &[Patch], opts: &RenderOptions) -> Vec<u8> {
    let (w, h) = (camera.width_px as usize, camera.height_px as usize);
    let mut img = vec![opts.background as f32; w * h];
    let n = opts.supersampling.max(1) as usize;
    for patch in patches {
        let Some((x0, y0, x1, y1)) = bbox_px(camera, patch) else {
            continue;
        };
        let patch_from_camera = patch.camera_from_patch.inverse();
        let normal = patch.camera_from_patch.rotation * nalgebra::Vector3::z();
        let origin = patch.camera_from_patch.translation.vector;
        let plane_d = normal.dot(&origin);
        if plane_d >= 0.0 {
            continue; // back face (or edge-on): the printed side looks away from the camera
        }
        // Viewing rays at the pixel corners, interpolated bilinearly for the samples inside a
        // pixel: one (iterative) undistortion per pixel instead of one per sample.
        let gw = x1 - x0 + 2;
        let mut grid = Vec::with_capacity(gw * (y1 - y0 + 2));
        for gy in y0..=y1 + 1 {
            for gx in x0..=x1 + 1 {
                let r = camera.unproject(&Point2::new(gx as f64 - 0.5, gy as f64 - 0.5));
                grid.push((r.x, r.y));
            }
        }
        for py in y0..=y1 {
            for px in x0..=x1 {
                let gi = (py - y0) * gw + (px - x0);
                let (a, b, c, d) = (grid[gi], grid[gi + 1], grid[gi + gw], grid[gi + gw + 1]);
                let (mut sum, mut hits) = (0.0f32, 0usize);
                for sy in 0..n {
                    let fy = (sy as f64 + 0.5) / n as f64;
                    for sx in 0..n {
                        let fx = (sx as f64 + 0.5) / n as f64;
                        let rx =
                            (a.0 * (1.0 - fx) + b.0 * fx) * (1.0 - fy) + (c.0 * (1.0 - fx) + d.0 * fx) * fy;
                        let ry =
                            (a.1 * (1.0 - fx) + b.1 * fx) * (1.0 - fy) + (c.1 * (1.0 - fx) + d.1 * fx) * fy;
                        let ray = nalgebra::Vector3::new(rx, ry, 1.0);
                        let denom = normal.dot(&ray);
                        if denom.abs() < 1e-12 {
                            continue;
                        }
                        let s = plane_d / denom;
                        if s <= 0.0 {
                            continue;
                        }
                        let p = patch_from_camera * Point3::from(ray * s);
                        if let Some(g) = patch.texture.sample(p.x, p.y) {
                            sum += g;
                            hits += 1;
                        }
                    }
                }
                if hits > 0 {
                    let cover = hits as f32 / (n * n) as f32;
                    let i = py * w + px;
                    img[i] = img[i] * (1.0 - cover) + sum / (n * n) as f32;
                }
            }
        }
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(opts.seed);
    img.iter()
        .map(|&g| {
            let noise = if opts.noise_sigma > 0.0 {
                // Box-Muller: one standard normal from two uniforms.
                let u1: f64 = rng.gen_range(f64::EPSILON..1.0f64);
                let u2: f64 = rng.gen();
                opts.noise_sigma * (-2.0f64 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
            } else {
                0.0
            };
            (g as f64 + noise).round().clamp(0.0, 255.0) as u8
        })
        .collect()
}

/// Pixel bounding box of a patch, from its projected outline (dense, so distortion is covered).
fn bbox_px(camera: &CameraModel, patch: &Patch) -> Option<(usize, usize, usize, usize)> {
    let (hx, hy) = patch.texture.half_extent_m();
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    let steps = 64;
    for i in 0..=steps {
        let t = -1.0 + 2.0 * i as f64 / steps as f64;
        for (x, y) in [(t * hx, hy), (t * hx, -hy), (hx, t * hy), (-hx, t * hy)] {
            let p = patch.camera_from_patch * Point3::new(x, y, 0.0);
            let q = camera.project(&p)?;
            x0 = x0.min(q.x);
            y0 = y0.min(q.y);
            x1 = x1.max(q.x);
            y1 = y1.max(q.y);
        }
    }
    let (w, h) = (camera.width_px as f64, camera.height_px as f64);
    let (x0, y0) = ((x0 - 2.0).floor().max(0.0), (y0 - 2.0).floor().max(0.0));
    let (x1, y1) = ((x1 + 2.0).ceil().min(w - 1.0), (y1 + 2.0).ceil().min(h - 1.0));
    if x0 > x1 || y0 > y1 {
        return None;
    }
    Some((x0 as usize, y0 as usize, x1 as usize, y1 as usize))
}

/// A grey `Mat` (CV_8UC1) holding a copy of `data` (row-major, `width` bytes per row).
pub fn gray_mat(width: usize, height: usize, data: &[u8]) -> Result<Mat, VisionError> {
    if data.len() != width * height || width == 0 || height == 0 {
        return Err(VisionError::BadRawFrame {
            width,
            height,
            stride: width,
            needed: width * height,
            got: data.len(),
        });
    }
    let m = Mat::new_rows_cols_with_data(height as i32, width as i32, data).cv("Mat from data")?;
    m.try_clone().cv("Mat::clone")
}

/// Ground-truth image corners of a marker of side `length_m` at `camera_from_marker`.
pub fn marker_corners_px(
    camera: &CameraModel,
    camera_from_marker: &Isometry3<f64>,
    length_m: f64,
) -> Option<[Point2<f64>; 4]> {
    let c = crate::pose::marker_corners_m(length_m);
    Some([
        camera.project(&(camera_from_marker * c[0]))?,
        camera.project(&(camera_from_marker * c[1]))?,
        camera.project(&(camera_from_marker * c[2]))?,
        camera.project(&(camera_from_marker * c[3]))?,
    ])
}

/// A camera-from-patch pose looking at the patch: patch centre at `position_m` (camera frame),
/// patch tilted about its own x then y axes by `tilt_x_deg`, `tilt_y_deg` and spun about its
/// normal by `spin_deg`, starting from facing the camera upright (patch z towards the camera,
/// patch y up in the image).
pub fn facing_pose(position_m: [f64; 3], tilt_x_deg: f64, tilt_y_deg: f64, spin_deg: f64) -> Isometry3<f64> {
    use nalgebra::{Translation3, UnitQuaternion, Vector3};
    // Facing the camera: patch x = camera x, patch y = -camera y, patch z = -camera z.
    let facing = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), tilt_x_deg.to_radians())
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt_y_deg.to_radians())
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), spin_deg.to_radians());
    Isometry3::from_parts(Translation3::new(position_m[0], position_m[1], position_m[2]), facing * tilt)
}

/// The marker patches of object `name` of `set` at `camera_from_object` (metres), each marker
/// with a white quiet zone of one sixth of its side, ready for [`render`].
pub fn object_patches(
    set: &ObjectSet,
    name: &str,
    camera_from_object: &Isometry3<f64>,
) -> Result<Vec<Patch>, VisionError> {
    let object = set.object(name).ok_or_else(|| VisionError::BadParameter {
        name: "object",
        value: name.to_string(),
        why: "not an object of objects.yaml",
    })?;
    object
        .markers
        .iter()
        .map(|m| {
            Ok(Patch {
                camera_from_patch: camera_from_object * m.object_from_marker,
                texture: Texture::marker(set.dictionary, m.id, m.length_m, m.length_m / 6.0)?,
            })
        })
        .collect()
}
