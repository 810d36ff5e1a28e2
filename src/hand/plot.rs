//! The latent grid of a UKR manifold drawn as hands (like the seed's Fig. 5): a grid over
//! latent time (columns, 0 to 2 pi left to right) and latent radius (rows, smallest at the
//! top), each cell the posture `f(t, r)` drawn as the finger links from forward kinematics,
//! projected obliquely (palm x to the right, fingers up, the palm normal towards the viewer
//! and down). Colours: thumb red, index blue, middle green, ring orange, little purple, palm
//! grey; the dot in each cell's corner is darker for a larger latent radius.

use std::f64::consts::TAU;
use std::path::Path;

use nalgebra::Vector3;
use plotters::prelude::*;

use super::error::HandError;
use super::model::{Finger, HandModel};
use super::ukr::UkrManifold;

/// Grid size and cell size of the drawing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSpec {
    pub cols: usize,
    pub rows: usize,
    pub cell_px: u32,
}

impl Default for GridSpec {
    fn default() -> Self {
        Self { cols: 10, rows: 5, cell_px: 130 }
    }
}

fn project(p: &Vector3<f64>) -> (f64, f64) {
    (p.x - 0.45 * p.y, p.z - 0.35 * p.y)
}

/// Draws the grid into a PNG.
pub fn plot_latent_grid(
    ukr: &UkrManifold,
    model: &HandModel,
    spec: GridSpec,
    out: &Path,
) -> Result<(), HandError> {
    let fail = |e: String| HandError::Invalid(format!("{}: cannot draw: {e}", out.display()));
    let (w, h) = (spec.cols as u32 * spec.cell_px, spec.rows as u32 * spec.cell_px);
    let root = BitMapBackend::new(out, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let radii: Vec<f64> = ukr.sequence_radii().iter().map(|s| s.2).collect();
    let (lo, hi) = radii.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| (a.min(*r), b.max(*r)));
    let colours = [RED, BLUE, GREEN, RGBColor(230, 140, 0), RGBColor(140, 0, 160)];
    // Extent of the drawing in the projection (m), around the palm and the curled fingers.
    let (u0, u1, v0, v1): (f64, f64, f64, f64) = (-0.06, 0.13, -0.005, 0.235);
    let scale = (spec.cell_px as f64 - 8.0) / (u1 - u0).max(v1 - v0);
    for row in 0..spec.rows {
        let r = if spec.rows > 1 {
            lo + (hi - lo) * row as f64 / (spec.rows - 1) as f64
        } else {
            0.5 * (lo + hi)
        };
        for col in 0..spec.cols {
            let t = TAU * col as f64 / spec.cols as f64;
            let posture = ukr.eval(t, r);
            let (ox, oy) = (col as f64 * spec.cell_px as f64, (row + 1) as f64 * spec.cell_px as f64);
            let px = |p: &Vector3<f64>| -> (i32, i32) {
                let (u, v) = project(p);
                ((ox + 4.0 + (u - u0) * scale) as i32, (oy - 4.0 - (v - v0) * scale) as i32)
            };
            let palm = [
                Vector3::new(-0.045, 0.0, 0.0),
                Vector3::new(0.045, 0.0, 0.0),
                Vector3::new(0.045, 0.0, 0.1),
                Vector3::new(-0.045, 0.0, 0.1),
                Vector3::new(-0.045, 0.0, 0.0),
            ];
            root.draw(&PathElement::new(palm.iter().map(px).collect::<Vec<_>>(), RGBColor(150, 150, 150)))
                .map_err(|e| fail(e.to_string()))?;
            for f in Finger::ALL {
                let pts: Vec<(i32, i32)> = model.finger_points_m(&posture, f).iter().map(px).collect();
                root.draw(&PathElement::new(pts, colours[f.index()].stroke_width(2)))
                    .map_err(|e| fail(e.to_string()))?;
            }
            let shade = (220.0 - 200.0 * (row as f64 / spec.rows.max(2).saturating_sub(1) as f64)) as u8;
            root.draw(&Circle::new(
                (ox as i32 + 8, (oy - spec.cell_px as f64) as i32 + 8),
                4,
                RGBColor(shade, shade, shade).filled(),
            ))
            .map_err(|e| fail(e.to_string()))?;
        }
    }
    root.present().map_err(|e| fail(e.to_string()))?;
    Ok(())
}
