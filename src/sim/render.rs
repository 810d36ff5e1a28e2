//! The camera renderer: grayscale images of the ArUco markers on the jar body and the lid at
//! their true poses, as the calibrated camera sees them, occluded by what stands in front.
//!
//! Per marker, the pixels inside the projection of its white-margined patch are traced: each
//! pixel is super-sampled 16 times (n-rooks pattern), each sample's ray (from the inverse distortion) is intersected
//! with the marker plane and takes the colour of the cell it hits (one white margin cell,
//! the black border, the `DICT_4X4_50` bits), so edges are area-weighted to a sixteenth of a
//! pixel along both image axes. A pixel whose central ray meets a collider (an arm, a finger, the other jar part)
//! before the marker shows the occluder instead (rays cast on a 4 px grid, refined per pixel
//! along occluder edges). Then the scenario's blur (Gaussian, around
//! the markers: the background is flat), exposure gain and additive Gaussian noise (from a
//! seeded table, so frames are deterministic) are applied. The background is a uniform grey.

use super::aruco::{cell_is_white, MARKER_CELLS};
use super::camera::CameraModel;
use nalgebra as na;
use rand::Rng;
use rapier3d::prelude::*;

/// An 8-bit grayscale image, row-major, `data.len() == width * height`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GrayImage {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

impl GrayImage {
    /// Pixel at column `u`, row `v`.
    pub fn get(&self, u: u32, v: u32) -> u8 {
        self.data[(v * self.width + u) as usize]
    }

    /// The image as binary PGM (P5), which OpenCV and most viewers read.
    pub fn to_pgm(&self) -> Vec<u8> {
        let mut out = format!("P5\n{} {}\n255\n", self.width, self.height).into_bytes();
        out.extend_from_slice(&self.data);
        out
    }
}

/// A marker to draw: where it is and which collider carries it (not an occluder of itself).
#[derive(Debug, Clone)]
pub struct MarkerView {
    pub id: u32,
    pub size_m: f64,
    pub world_from_marker: na::Isometry3<f64>,
    pub carrier: ColliderHandle,
}

/// Image defects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exposure {
    pub noise_sigma: f64,
    pub blur_sigma_px: f64,
    pub gain: f64,
}

/// Grid step of the precomputed inverse-distortion map (px).
const MAP_STEP: usize = 4;
/// Samples per pixel.
const SAMPLES: usize = 16;
const NOISE_TABLE: usize = 1 << 16;

/// A calibrated camera at a pose, ready to render.
pub struct Renderer {
    pub model: CameraModel,
    pub world_from_camera: na::Isometry3<f64>,
    /// Undistorted normalised (x, y) on a grid every `MAP_STEP` px.
    map: Vec<[f32; 2]>,
    map_w: usize,
    noise: Vec<f32>,
}

impl Renderer {
    /// Prepares the inverse-distortion map and the noise table (from `rng`).
    pub fn new(model: CameraModel, world_from_camera: na::Isometry3<f64>, rng: &mut impl Rng) -> Renderer {
        let map_w = model.width as usize / MAP_STEP + 2;
        let map_h = model.height as usize / MAP_STEP + 2;
        let mut map = Vec::with_capacity(map_w * map_h);
        for j in 0..map_h {
            for i in 0..map_w {
                let (x, y) = model.undistort((i * MAP_STEP) as f64 - 0.5, (j * MAP_STEP) as f64 - 0.5);
                map.push([x as f32, y as f32]);
            }
        }
        let noise = (0..NOISE_TABLE / 2)
            .flat_map(|_| {
                // Box-Muller: two normal samples per pair of uniforms.
                let u1: f64 = rng.gen_range(f64::EPSILON..1.0);
                let u2: f64 = rng.gen();
                let r = (-2.0 * u1.ln()).sqrt();
                let a = std::f64::consts::TAU * u2;
                [(r * a.cos()) as f32, (r * a.sin()) as f32]
            })
            .collect();
        Renderer { model, world_from_camera, map, map_w, noise }
    }

    /// Ray direction (camera frame, z = 1) through pixel position (u, v).
    fn ray(&self, u: f64, v: f64) -> na::Vector3<f64> {
        let gx = ((u + 0.5) / MAP_STEP as f64).max(0.0);
        let gy = ((v + 0.5) / MAP_STEP as f64).max(0.0);
        let i = (gx as usize).min(self.map_w - 2);
        let j = (gy as usize).min(self.map.len() / self.map_w - 2);
        let (fx, fy) = ((gx - i as f64) as f32, (gy - j as f64) as f32);
        let at = |i: usize, j: usize| self.map[j * self.map_w + i];
        let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
        let lerp = |k: usize| {
            let top = a[k] + (b[k] - a[k]) * fx;
            let bot = c[k] + (d[k] - c[k]) * fx;
            (top + (bot - top) * fy) as f64
        };
        na::Vector3::new(lerp(0), lerp(1), 1.0)
    }

    /// Renders the markers in `world` (for occlusion); `rng` picks this frame's noise.
    pub fn render(
        &self,
        world: &PhysicsWorld,
        markers: &[MarkerView],
        exp: Exposure,
        rng: &mut impl Rng,
    ) -> GrayImage {
        let (w, h) = (self.model.width as usize, self.model.height as usize);
        let level = |g: f64| (g * exp.gain).clamp(0.0, 255.0) as f32;
        let (white, black, background, occluder) = (level(230.0), level(25.0), level(110.0), level(70.0));
        let mut img = vec![background; w * h];
        let mut boxes = Vec::new();
        let cam_from_world = self.world_from_camera.inverse();
        for m in markers {
            let cam_from_marker = cam_from_world * m.world_from_marker;
            let n = cam_from_marker.rotation * na::Vector3::z();
            let p0 = cam_from_marker.translation.vector;
            if n.dot(&p0) >= 0.0 {
                continue; // seen from behind
            }
            let cell = m.size_m / (MARKER_CELLS as f64);
            let half_patch = 0.5 * m.size_m + cell;
            // Bounding box of the projected patch outline.
            let (mut u0, mut v0, mut u1, mut v1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
            let mut visible = true;
            for k in 0..16 {
                let s = -half_patch + 2.0 * half_patch * (k % 4) as f64 / 3.0;
                for (x, y) in [(s, -half_patch), (s, half_patch), (-half_patch, s), (half_patch, s)] {
                    let p = cam_from_marker * na::Point3::new(x, y, 0.0);
                    match self.model.project(&p) {
                        Some(px) => {
                            u0 = u0.min(px.x);
                            v0 = v0.min(px.y);
                            u1 = u1.max(px.x);
                            v1 = v1.max(px.y);
                        }
                        None => visible = false,
                    }
                }
            }
            if !visible || u1 < 0.0 || v1 < 0.0 || u0 > w as f64 || v0 > h as f64 {
                continue;
            }
            let (bu0, bv0) = ((u0 - 2.0).max(0.0) as usize, (v0 - 2.0).max(0.0) as usize);
            let (bu1, bv1) = (((u1 + 3.0) as usize).min(w), ((v1 + 3.0) as usize).min(h));
            boxes.push((bu0, bv0, bu1, bv1));
            let marker_from_cam = cam_from_marker.inverse();
            let nd0 = n.dot(&p0);
            let cam_origin_world = self.world_from_camera.translation.vector;
            let filter = QueryFilter::default().exclude_collider(m.carrier);
            let qp = world.query_pipeline_with_filter(filter);
            // Whether the ray through pixel (u, v) meets a collider before the marker plane.
            let occlude_at = |u: usize, v: usize| -> bool {
                let d_cam = self.ray(u as f64, v as f64);
                let nd = n.dot(&d_cam);
                if nd >= 0.0 {
                    return false;
                }
                let dist = nd0 / nd * d_cam.norm();
                let dir_world = self.world_from_camera.rotation * d_cam.normalize();
                let ray = Ray::new(
                    Vector::new(
                        cam_origin_world.x as f32,
                        cam_origin_world.y as f32,
                        cam_origin_world.z as f32,
                    ),
                    Vector::new(dir_world.x as f32, dir_world.y as f32, dir_world.z as f32),
                );
                qp.cast_ray(&ray, (dist - 1e-3) as f32, true).is_some()
            };
            let occ = OcclusionGrid::new(bu0, bv0, bu1, bv1, &occlude_at);
            for v in bv0..bv1 {
                for u in bu0..bu1 {
                    let mut sum = 0.0f32;
                    let mut hits = 0;
                    for j in 0..SAMPLES {
                        {
                            // n-rooks pattern: every sample on its own column and row of a
                            // 16x16 sub-grid, so straight edges are resolved to 1/16 px.
                            let uu = u as f64 - 0.5 + (j as f64 + 0.5) / SAMPLES as f64;
                            let vv = v as f64 - 0.5 + (((j * 5) % SAMPLES) as f64 + 0.5) / SAMPLES as f64;
                            let d = self.ray(uu, vv);
                            let nd = n.dot(&d);
                            let colour = if nd < 0.0 {
                                let t = nd0 / nd;
                                let q = marker_from_cam * na::Point3::from(d * t);
                                let col = ((q.x + half_patch) / cell).floor();
                                let row = ((half_patch - q.y) / cell).floor();
                                if (0.0..(MARKER_CELLS + 2) as f64).contains(&col)
                                    && (0.0..(MARKER_CELLS + 2) as f64).contains(&row)
                                {
                                    let (r, c) = (row as usize, col as usize);
                                    let is_white =
                                        if r == 0 || c == 0 || r == MARKER_CELLS + 1 || c == MARKER_CELLS + 1
                                        {
                                            true
                                        } else {
                                            cell_is_white(m.id, r - 1, c - 1).unwrap_or(true)
                                        };
                                    hits += 1;
                                    Some(if is_white { white } else { black })
                                } else {
                                    None
                                }
                            } else {
                                None
                            };
                            sum += colour.unwrap_or(img[v * w + u]);
                        }
                    }
                    if hits == 0 {
                        continue;
                    }
                    let mut value = sum / SAMPLES as f32;
                    if occ.occluded(u, v, &occlude_at) {
                        value = occluder;
                    }
                    img[v * w + u] = value;
                }
            }
        }
        if exp.blur_sigma_px > 0.0 {
            let pad = (3.0 * exp.blur_sigma_px).ceil() as usize + 1;
            for &(u0, v0, u1, v1) in &boxes {
                blur_region(
                    &mut img,
                    w,
                    h,
                    (u0.saturating_sub(pad), v0.saturating_sub(pad), (u1 + pad).min(w), (v1 + pad).min(h)),
                    exp.blur_sigma_px,
                );
            }
        }
        // Outside the marker boxes every pixel is the background plus noise: one lookup in a
        // per-frame table of quantised `background + noise`. Inside, the full computation.
        let (off, stride, s) = if exp.noise_sigma > 0.0 {
            (rng.gen_range(0..NOISE_TABLE), rng.gen_range(0..NOISE_TABLE / 2) * 2 + 1, exp.noise_sigma as f32)
        } else {
            (0, 1, 0.0)
        };
        let quantise = |x: f32, i: usize| -> u8 {
            let nz = self.noise[(off + i * stride) & (NOISE_TABLE - 1)];
            (x + s * nz).round().clamp(0.0, 255.0) as u8
        };
        let bg_lut: Vec<u8> =
            self.noise.iter().map(|nz| (background + s * nz).round().clamp(0.0, 255.0) as u8).collect();
        let mut data: Vec<u8> = (0..w * h).map(|i| bg_lut[(off + i * stride) & (NOISE_TABLE - 1)]).collect();
        let pad = if exp.blur_sigma_px > 0.0 { (3.0 * exp.blur_sigma_px).ceil() as usize + 1 } else { 0 };
        for &(u0, v0, u1, v1) in &boxes {
            for v in v0.saturating_sub(pad)..(v1 + pad).min(h) {
                for u in u0.saturating_sub(pad)..(u1 + pad).min(w) {
                    let i = v * w + u;
                    data[i] = quantise(img[i], i);
                }
            }
        }
        GrayImage { width: w as u32, height: h as u32, data }
    }

    /// Analytic pixel positions of marker `m`'s four corners in OpenCV's order (top-left,
    /// top-right, bottom-right, bottom-left as printed).
    pub fn marker_corners_px(&self, m: &MarkerView) -> Option<[na::Point2<f64>; 4]> {
        let cam_from_marker = self.world_from_camera.inverse() * m.world_from_marker;
        let s = 0.5 * m.size_m;
        let mut out = [na::Point2::origin(); 4];
        for (k, (x, y)) in [(-s, s), (s, s), (s, -s), (-s, -s)].into_iter().enumerate() {
            out[k] = self.model.project(&(cam_from_marker * na::Point3::new(x, y, 0.0)))?;
        }
        Some(out)
    }
}

/// Occlusion of a marker's pixels, ray-cast on a grid every `OCC_STEP` px: a pixel whose
/// block corners all agree takes their answer, one in a block on an occluder's edge is
/// ray-cast itself. Occluders thinner than `OCC_STEP` px can slip between grid rays; links and
/// fingers in front of the jar are tens of pixels wide.
struct OcclusionGrid {
    u0: usize,
    v0: usize,
    gw: usize,
    grid: Vec<bool>,
}

const OCC_STEP: usize = 4;

impl OcclusionGrid {
    fn new(u0: usize, v0: usize, u1: usize, v1: usize, cast: &dyn Fn(usize, usize) -> bool) -> OcclusionGrid {
        let gw = (u1 - u0) / OCC_STEP + 2;
        let gh = (v1 - v0) / OCC_STEP + 2;
        let mut grid = Vec::with_capacity(gw * gh);
        for j in 0..gh {
            for i in 0..gw {
                grid.push(cast(u0 + i * OCC_STEP, v0 + j * OCC_STEP));
            }
        }
        OcclusionGrid { u0, v0, gw, grid }
    }

    fn occluded(&self, u: usize, v: usize, cast: &dyn Fn(usize, usize) -> bool) -> bool {
        let (i, j) = ((u - self.u0) / OCC_STEP, (v - self.v0) / OCC_STEP);
        let at = |i: usize, j: usize| self.grid[j * self.gw + i];
        let c = [at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)];
        if c.iter().all(|&x| x) {
            true
        } else if c.iter().all(|&x| !x) {
            false
        } else {
            cast(u, v)
        }
    }
}

/// Separable Gaussian blur of `img` inside `(u0, v0, u1, v1)`.
fn blur_region(
    img: &mut [f32],
    w: usize,
    _h: usize,
    (u0, v0, u1, v1): (usize, usize, usize, usize),
    sigma: f64,
) {
    let r = (3.0 * sigma).ceil() as isize;
    let k: Vec<f32> = (-r..=r).map(|i| (-(i * i) as f64 / (2.0 * sigma * sigma)).exp() as f32).collect();
    let ks: f32 = k.iter().sum();
    let k: Vec<f32> = k.iter().map(|x| x / ks).collect();
    let (bw, bh) = (u1 - u0, v1 - v0);
    let mut tmp = vec![0.0f32; bw * bh];
    for y in 0..bh {
        for x in 0..bw {
            let mut acc = 0.0;
            for (i, kv) in k.iter().enumerate() {
                let xx = (x as isize + i as isize - r).clamp(0, bw as isize - 1) as usize;
                acc += kv * img[(v0 + y) * w + u0 + xx];
            }
            tmp[y * bw + x] = acc;
        }
    }
    for y in 0..bh {
        for x in 0..bw {
            let mut acc = 0.0;
            for (i, kv) in k.iter().enumerate() {
                let yy = (y as isize + i as isize - r).clamp(0, bh as isize - 1) as usize;
                acc += kv * tmp[yy * bw + x];
            }
            img[(v0 + y) * w + u0 + x] = acc;
        }
    }
}
