//! PNG plots of synergy sets (plotters, bitmap backend): the normalised motor samples of every
//! trial coloured by cluster, and each synergy set's principal components drawn from its mean.

use super::explore::Trial;
use super::hand_model::HandModel;
use super::primitives::SynergyFile;
use plotters::prelude::*;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("plotting needs a hand with at least two motors")]
    Motors,
    #[error("drawing {path}: {message}")]
    Draw { path: String, message: String },
}

/// Draws motor 0 against motor 1 (normalised) for every sample, coloured by trial cluster.
pub fn plot_synergies(
    path: &Path,
    model: &HandModel,
    trials: &[Trial],
    labels: &[usize],
    file: &SynergyFile,
) -> Result<(), PlotError> {
    if model.motors.len() < 2 {
        return Err(PlotError::Motors);
    }
    let err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let pts: Vec<(f64, f64, usize)> = trials
        .iter()
        .zip(labels)
        .flat_map(|(t, &l)| {
            t.samples
                .iter()
                .map(move |s| (model.normalise(0, s.motors_rad[0]), model.normalise(1, s.motors_rad[1]), l))
        })
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y, _) in &pts {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    let pad = 0.05 * ((x1 - x0).max(y1 - y0)).max(1e-3);
    let root = BitMapBackend::new(path, (900, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    // No text: the bitmap backend is built without a font engine (the CLI prints the legend).
    let mut chart = ChartBuilder::on(&root)
        .margin(15)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), (y0 - pad)..(y1 + pad))
        .map_err(|e| err(&e))?;
    chart.configure_mesh().x_labels(0).y_labels(0).draw().map_err(|e| err(&e))?;
    for (x, y, l) in &pts {
        let c = Palette99::pick(*l).mix(0.35);
        chart.draw_series(std::iter::once(Circle::new((*x, *y), 2, c.filled()))).map_err(|e| err(&e))?;
    }
    let len = 0.5 * (x1 - x0).max(y1 - y0);
    for set in &file.synergy_sets {
        for (pi, c) in set.components.iter().enumerate().take(2) {
            let l = len * set.explained_variance[pi].sqrt();
            let (mx, my) = (set.mean[0], set.mean[1]);
            let style = if pi == 0 { BLACK.stroke_width(3) } else { BLACK.stroke_width(1) };
            chart
                .draw_series(LineSeries::new(
                    vec![(mx - l * c[0], my - l * c[1]), (mx + l * c[0], my + l * c[1])],
                    style,
                ))
                .map_err(|e| err(&e))?;
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
