//! Snapshots of the simulated world for a person to look at: every collider as the physics
//! has it, ray-cast from a chosen eye point, shaded by its surface normal and coloured by what
//! it belongs to (the jar body, the lid, each hand, each arm, the rest of the cell). Not the
//! camera the vision node sees ([`super::render`]): a debugging view of contacts and grips.

use super::world::World;
use nalgebra as na;
use rapier3d::prelude::*;
use std::collections::HashMap;

/// A pinhole view: from `eye` towards `target` (world frame, m), `up` roughly up in the image.
#[derive(Debug, Clone)]
pub struct View {
    pub eye_m: na::Point3<f64>,
    pub target_m: na::Point3<f64>,
    pub up: na::Vector3<f64>,
    pub fov_deg: f64,
    pub width: u32,
    pub height: u32,
}

impl View {
    /// A view of `target_m` from `distance_m` away along `from` (a direction, world frame),
    /// 400 x 300 px, 40 deg wide.
    pub fn looking_at(target_m: na::Point3<f64>, from: na::Vector3<f64>, distance_m: f64) -> View {
        let from = from.normalize();
        let up =
            if from.cross(&na::Vector3::z()).norm() < 1e-3 { na::Vector3::x() } else { na::Vector3::z() };
        View { eye_m: target_m + from * distance_m, target_m, up, fov_deg: 40.0, width: 400, height: 300 }
    }
}

/// An 8-bit RGB image, row-major.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbImage {
    pub width: u32,
    pub height: u32,
    pub data: Vec<[u8; 3]>,
}

impl RgbImage {
    /// The image as binary PPM (P6).
    pub fn to_ppm(&self) -> Vec<u8> {
        let mut out = format!("P6\n{} {}\n255\n", self.width, self.height).into_bytes();
        for px in &self.data {
            out.extend_from_slice(px);
        }
        out
    }

    /// Writes the image as PNG.
    pub fn save_png(&self, path: &std::path::Path) -> Result<(), String> {
        use plotters::prelude::*;
        let mut b = BitMapBackend::new(path, (self.width, self.height));
        for v in 0..self.height {
            for u in 0..self.width {
                let [r, g, bl] = self.data[(v * self.width + u) as usize];
                b.draw_pixel((u as i32, v as i32), RGBColor(r, g, bl).to_backend_color())
                    .map_err(|e| format!("{}: {e}", path.display()))?;
            }
        }
        b.present().map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Images side by side, top-aligned (the background where one is shorter).
    pub fn beside(images: &[RgbImage]) -> RgbImage {
        let width = images.iter().map(|i| i.width).sum();
        let height = images.iter().map(|i| i.height).max().unwrap_or(0);
        let mut data = vec![BACKGROUND; (width * height) as usize];
        let mut u0 = 0;
        for img in images {
            for v in 0..img.height {
                for u in 0..img.width {
                    data[(v * width + u0 + u) as usize] = img.data[(v * img.width + u) as usize];
                }
            }
            u0 += img.width;
        }
        RgbImage { width, height, data }
    }
}

const BACKGROUND: [u8; 3] = [235, 235, 235];

/// The colour of what a collider belongs to.
fn colour_of(owner: &str) -> [f64; 3] {
    match owner {
        "jar" => [60.0, 110.0, 220.0],
        "lid" => [40.0, 180.0, 70.0],
        "left_hand" => [240.0, 150.0, 30.0],
        "right_hand" => [220.0, 50.0, 50.0],
        "left_arm" => [170.0, 140.0, 100.0],
        "right_arm" => [150.0, 110.0, 110.0],
        _ => [150.0, 150.0, 150.0],
    }
}

impl World {
    /// The jar and what holds it, 0.3 m away, from four sides side by side: from the person
    /// (+x), from the robot's left, from above and from the robot's right.
    pub fn snapshot_of_jar(&self) -> RgbImage {
        let c = self.ground_truth().world_from_jar * na::Point3::new(0.0, 0.0, 0.06);
        let views: Vec<_> = [
            na::Vector3::x(),
            na::Vector3::new(0.0, 1.0, 0.3),
            na::Vector3::new(0.3, 0.0, 1.0),
            na::Vector3::new(0.0, -1.0, 0.3),
        ]
        .into_iter()
        .map(|from| self.snapshot(&View::looking_at(c, from, 0.3)))
        .collect();
        RgbImage::beside(&views)
    }

    /// The world's colliders seen through `view`: the jar body blue, the lid green, the left
    /// hand orange, the right hand red, the arms brown, anything else grey.
    pub fn snapshot(&self, view: &View) -> RgbImage {
        let mut owner: HashMap<ColliderHandle, &str> = HashMap::new();
        owner.insert(self.jar.body_collider, "jar");
        owner.insert(self.jar.lid_collider, "lid");
        for g in &self.groups {
            for cols in g.art().link_colliders.values() {
                for c in cols {
                    owner.insert(*c, g.name());
                }
            }
        }
        let fwd = (view.target_m - view.eye_m).normalize();
        let right = fwd.cross(&view.up).normalize();
        let up = right.cross(&fwd);
        let f = 0.5 * view.width as f64 / (0.5 * view.fov_deg.to_radians()).tan();
        let light = (-fwd + 0.5 * up + 0.3 * right).normalize();
        let qp = self.phys.query_pipeline();
        let eye = Vector::new(view.eye_m.x as f32, view.eye_m.y as f32, view.eye_m.z as f32);
        let mut data = Vec::with_capacity((view.width * view.height) as usize);
        for v in 0..view.height {
            for u in 0..view.width {
                let x = (u as f64 + 0.5 - 0.5 * view.width as f64) / f;
                let y = (0.5 * view.height as f64 - v as f64 - 0.5) / f;
                let d = (fwd + x * right + y * up).normalize();
                let ray = Ray::new(eye, Vector::new(d.x as f32, d.y as f32, d.z as f32));
                let px = match qp.cast_ray_and_get_normal(&ray, 10.0, true) {
                    Some((h, hit)) => {
                        let n =
                            na::Vector3::new(hit.normal.x as f64, hit.normal.y as f64, hit.normal.z as f64);
                        let shade = 0.35 + 0.65 * n.dot(&light).abs();
                        let c = colour_of(owner.get(&h).copied().unwrap_or(""));
                        [(c[0] * shade) as u8, (c[1] * shade) as u8, (c[2] * shade) as u8]
                    }
                    None => BACKGROUND,
                };
                data.push(px);
            }
        }
        RgbImage { width: view.width, height: view.height, data }
    }
}
