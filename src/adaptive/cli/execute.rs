//! `ambidex adaptive run`: plan one primitive of a synergy library and play it on the simulated
//! hand or on the servos.

use super::setup::{grasp_for, setup};
use super::{Backend, Common};
use crate::adaptive::primitives::SynergyLibrary;
use anyhow::Context;
use std::path::PathBuf;

#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    common: Common,
    diameter_mm: f64,
    set: String,
    component: usize,
    amplitude: f64,
    backend: Backend,
    port: String,
    baud: u32,
    primitives: Option<PathBuf>,
) -> anyhow::Result<i32> {
    use crate::adaptive::executor::{MotorBackend, PrimitiveExecutor, PrimitiveGoal, SimBackend};
    let s = setup(&common)?;
    let path = primitives
        .unwrap_or_else(|| crate::assets::resolve(format!("skills/primitives/{}.yaml", s.model.hand)));
    let lib = SynergyLibrary::load(&path).map_err(anyhow::Error::msg)?;
    let file = lib
        .nearest_size(diameter_mm * 1e-3)
        .with_context(|| format!("{}: no synergy sets", path.display()))?
        .clone();
    let exec = PrimitiveExecutor::new(file, None);
    let goal = PrimitiveGoal { synergy_set: set, component, amplitude };
    let traj = exec.plan_primitive(&goal)?;
    let cancel = std::sync::atomic::AtomicBool::new(false);
    match backend {
        Backend::Sim => {
            let (disc, g) = grasp_for(&s, diameter_mm)?;
            let mut sim = SimBackend::new(s.model.clone(), s.planar()?.clone(), disc, &g);
            let before = sim.object();
            let r = exec.play(&mut sim, &traj, &cancel, |_, _| {})?;
            let after = sim.object();
            println!(
                "{} steps; object moved by x {:.2} mm, y {:.2} mm, theta {:.2} deg; motors {:?}",
                r.steps_sent,
                (after.x_m - before.x_m) * 1e3,
                (after.y_m - before.y_m) * 1e3,
                (after.theta_rad - before.theta_rad).to_degrees(),
                r.final_positions
            );
        }
        Backend::Dynamixel => {
            let mut dxl = crate::adaptive::dynamixel::DynamixelBackend::open(&port, baud, &s.model)?;
            let grasp = exec.grasp_positions().to_vec();
            dxl.command(&grasp)?;
            let r = exec.play(&mut dxl, &traj, &cancel, |_, _| {})?;
            println!("{} steps sent; motors at {:?}", r.steps_sent, r.final_positions);
        }
    }
    Ok(0)
}
