//! `ambidex adaptive import`: recordings of a real setup, from CSV into the trial store.

use super::Common;
use crate::adaptive::hand_model::{HandKind, HandModel};
use crate::adaptive::store::TrialStore;
use std::path::PathBuf;

pub(super) fn run(common: Common, diameter_mm: f64, csv: PathBuf) -> anyhow::Result<i32> {
    let dir = common.config_dir.clone().unwrap_or_else(HandModel::default_dir);
    let model = HandModel::load_named(&dir, &common.hand)?;
    let yaml = std::fs::read_to_string(dir.join(format!("{}.yaml", common.hand)))?;
    let mut store = TrialStore::open(&common.db_path()?)?;
    let hid = store.upsert_hand(&model.hand, model.motors.len(), &yaml)?;
    let shape = if model.kind == HandKind::Spatial { "sphere" } else { "cylinder" };
    let oid = store.object_id(shape, diameter_mm * 1e-3)?;
    let n = store.import_csv(&csv, hid, oid, model.motors.len())?;
    println!("imported {n} trials from {}", csv.display());
    Ok(0)
}
