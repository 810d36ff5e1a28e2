//! What the subcommands share: the hand model and its simulation (planar or spatial), the grasp
//! start for an object size, a progress bar, per-size seeds and the stored trials.

use super::Common;
use crate::adaptive::explore::Trial;
use crate::adaptive::grasp::{grasp_start, GraspStart};
use crate::adaptive::grasp::{grasp_start_spatial, SpatialGraspStart};
use crate::adaptive::hand_model::HandKind;
use crate::adaptive::hand_model::HandModel;
use crate::adaptive::planar::{Disc, PlanarHand};
use crate::adaptive::spatial::{SpatialHand, Sphere};
use crate::adaptive::store::{TrialSource, TrialStore};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

/// The simulated hand: planar (T42, P3, holding a cylinder seen end-on) or spatial (Model O,
/// holding a sphere).
pub(super) enum Sim {
    Planar(PlanarHand),
    Spatial(SpatialHand),
}

/// Everything a run needs.
pub(super) struct Setup {
    pub(super) model: HandModel,
    pub(super) yaml: String,
    pub(super) sim: Sim,
}

impl Setup {
    /// The object shape of this hand's trials in the store.
    pub(super) fn shape(&self) -> &'static str {
        match self.sim {
            Sim::Planar(_) => "cylinder",
            Sim::Spatial(_) => "sphere",
        }
    }

    pub(super) fn planar(&self) -> anyhow::Result<&PlanarHand> {
        match &self.sim {
            Sim::Planar(h) => Ok(h),
            Sim::Spatial(_) => {
                anyhow::bail!(
                    "hand '{}': this command simulates planar hands (T42, P3) only",
                    self.model.hand
                )
            }
        }
    }
}

/// The grasp start for one object size.
pub(super) enum Start {
    Planar(Disc, GraspStart),
    Spatial(Sphere, SpatialGraspStart),
}

impl Start {
    pub(super) fn motors_rad(&self) -> &[f64] {
        match self {
            Start::Planar(_, g) => &g.motors_rad,
            Start::Spatial(_, g) => &g.motors_rad,
        }
    }
}

pub(super) fn setup(common: &Common) -> anyhow::Result<Setup> {
    let dir = common.config_dir.clone().unwrap_or_else(HandModel::default_dir);
    let model = HandModel::load_named(&dir, &common.hand)?;
    let yaml = std::fs::read_to_string(dir.join(format!("{}.yaml", common.hand)))?;
    let sim = match model.kind {
        HandKind::Planar => Sim::Planar(PlanarHand::new(&model)?),
        HandKind::Spatial => Sim::Spatial(
            SpatialHand::new(&model).with_context(|| format!("hand '{}': spatial model", model.hand))?,
        ),
    };
    Ok(Setup { model, yaml, sim })
}

pub(super) fn grasp_for(s: &Setup, diameter_mm: f64) -> anyhow::Result<(Disc, GraspStart)> {
    let disc = Disc { radius_m: diameter_mm * 1e-3 / 2.0 };
    let g = grasp_start(s.planar()?, &disc, s.model.grasp_preload_n)
        .with_context(|| format!("grasp start for a {diameter_mm} mm cylinder"))?;
    Ok((disc, g))
}

pub(super) fn start_for(s: &Setup, diameter_mm: f64) -> anyhow::Result<Start> {
    match &s.sim {
        Sim::Planar(_) => {
            let (d, g) = grasp_for(s, diameter_mm)?;
            Ok(Start::Planar(d, g))
        }
        Sim::Spatial(h) => {
            let sphere = Sphere { radius_m: diameter_mm * 1e-3 / 2.0 };
            let g = grasp_start_spatial(h, &sphere, s.model.grasp_preload_n)
                .with_context(|| format!("grasp start for a {diameter_mm} mm sphere"))?;
            Ok(Start::Spatial(sphere, g))
        }
    }
}

pub(super) fn bar(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} ({per_sec}, eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}

pub(super) fn seed_for(seed: u64, diameter_mm: f64) -> u64 {
    seed ^ (diameter_mm * 1000.0).round() as u64
}

pub(super) fn source_name(s: TrialSource) -> &'static str {
    s.as_str()
}

pub(super) fn load(
    s: &Setup,
    store: &TrialStore,
    common: &Common,
    diameter_mm: f64,
    source: TrialSource,
) -> anyhow::Result<(Vec<Trial>, Start)> {
    let hid = store.hand_id(&s.model.hand)?;
    let oid = store.object_id(s.shape(), diameter_mm * 1e-3)?;
    let trials = store.load_trials(hid, oid, Some(source), s.model.motors.len())?;
    if trials.is_empty() {
        anyhow::bail!(
            "no {} trials for {} / {diameter_mm} mm {} in {}",
            source.as_str(),
            s.model.hand,
            s.shape(),
            common.db_path()?.display()
        );
    }
    Ok((trials, start_for(s, diameter_mm)?))
}
