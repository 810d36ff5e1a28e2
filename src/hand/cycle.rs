//! The cap-turning cycle (seed, Sec. V): walk a UKR manifold's latent time at a fixed latent
//! radius and command `f(t, r)` every control period.
//!
//! The latent radius is the manifold's latent radius of the real cap radius minus a small
//! squeeze (the seed chooses it "slightly smaller than the real cap radius" so that the
//! compliant fingers keep contact). The routine first moves to the cycle's start within the
//! speed limits, then advances the phase by `2 pi speed_hz dt` per period and commands
//! `f(t(phase), r)` (latent time through [`UkrManifold::time_at_phase`], so the cycle keeps
//! the demonstrations' timing); `cancel` is checked before every command, so a cancel stops
//! the hand within one control period.

use std::f64::consts::TAU;
use std::sync::atomic::{AtomicBool, Ordering};

use serde::{Deserialize, Serialize};

use super::backend::HandBackend;
use super::error::HandError;
use super::grasp::{move_to, RoutineConfig};
use super::posture::{JOINT_NAMES, N_JOINTS};
use super::ukr::UkrManifold;

/// Default squeeze of [`CycleParams`] (m): latent radius = that of the cap radius minus this.
pub const DEFAULT_SQUEEZE_M: f64 = 0.005;

/// What to turn.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleParams {
    /// Real cap radius (m).
    pub radius_m: f64,
    /// Cycles per second.
    pub speed_hz: f64,
    pub cycles: u32,
    /// Latent radius = latent radius of (`radius_m` - `squeeze_m`).
    pub squeeze_m: f64,
    /// Phase to start from (rad, one cycle = 2 pi); 0 is where the demonstrations start.
    pub start_phase_rad: f64,
}

impl CycleParams {
    /// `cycles` turns of a cap of `radius_m` at `speed_hz`, with a 5 mm squeeze. The seed
    /// only says "slightly smaller"; in the simulated world 2 mm turned the 2.5 cm lid 16.9 deg
    /// per cycle and the 2.2 cm one not at all, 5 mm 30.4 and 27.0 deg (docs/hand.md).
    pub fn new(radius_m: f64, speed_hz: f64, cycles: u32) -> Self {
        Self { radius_m, speed_hz, cycles, squeeze_m: DEFAULT_SQUEEZE_M, start_phase_rad: 0.0 }
    }
}

/// Sent after each completed cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleFeedback {
    pub cycle: u32,
    pub cycles: u32,
    pub latent_t_rad: f64,
    pub elapsed_s: f64,
    /// Largest fingertip forces during the cycle (N, thumb..little).
    pub max_forces_n: [f64; 5],
}

/// How the cycles ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleOutcome {
    pub cycles_done: u32,
    pub latent_radius_m: f64,
    pub elapsed_s: f64,
    /// Periods commanded along the manifold (after the approach).
    pub commands: u64,
}

/// The fastest joint of the latent walk at `speed_hz` (rad/s) and its canonical index.
pub fn peak_joint_speed(ukr: &UkrManifold, latent_radius_m: f64, speed_hz: f64) -> (f64, usize) {
    let n = 400;
    let mut best = (0.0, 0);
    let mut prev = ukr.eval(ukr.time_at_phase(0.0), latent_radius_m);
    for k in 1..=n {
        let p = ukr.eval(ukr.time_at_phase(TAU * k as f64 / n as f64), latent_radius_m);
        for j in 0..N_JOINTS {
            let v = (p.q_rad[j] - prev.q_rad[j]).abs() * n as f64 * speed_hz;
            if v > best.0 {
                best = (v, j);
            }
        }
        prev = p;
    }
    best
}

/// Runs the cycles (see the module docs).
pub fn ukr_cycle(
    hand: &mut dyn HandBackend,
    ukr: &UkrManifold,
    params: &CycleParams,
    cfg: &RoutineConfig,
    cancel: &AtomicBool,
    feedback: &mut dyn FnMut(&CycleFeedback),
) -> Result<CycleOutcome, HandError> {
    let dt = cfg.control_period_s;
    if dt.is_nan()
        || dt <= 0.0
        || params.speed_hz.is_nan()
        || params.speed_hz <= 0.0
        || params.speed_hz.is_infinite()
    {
        return Err(HandError::Invalid(format!(
            "ukr_cycle needs a positive speed and control period, got {} Hz and {dt} s",
            params.speed_hz
        )));
    }
    if params.radius_m.is_nan() || params.radius_m <= params.squeeze_m {
        return Err(HandError::Invalid(format!(
            "cap radius {} m must exceed the squeeze {} m",
            params.radius_m, params.squeeze_m
        )));
    }
    let r = ukr.latent_radius_for(params.radius_m - params.squeeze_m);
    let (peak, joint) = peak_joint_speed(ukr, r, params.speed_hz);
    if peak > cfg.max_speed_rad_s[joint] * 1.0001 {
        return Err(HandError::Invalid(format!(
            "{} Hz needs {peak:.2} rad/s on {} (limit {:.2} rad/s); at most {:.3} Hz",
            params.speed_hz,
            JOINT_NAMES[joint],
            cfg.max_speed_rad_s[joint],
            params.speed_hz * cfg.max_speed_rad_s[joint] / peak
        )));
    }
    let start = ukr.eval(ukr.time_at_phase(params.start_phase_rad), r);
    let mut elapsed_s = move_to(hand, &start, cfg, cancel, &mut |_, _| {})?;
    let per_period = params.speed_hz * dt;
    let total = (params.cycles as f64 / per_period).round() as u64;
    let mut max_forces_n = [0.0f64; 5];
    let mut cycles_done = 0;
    let mut commands = 0;
    for k in 1..=total {
        if cancel.load(Ordering::SeqCst) {
            return Err(HandError::Cancelled { elapsed_s });
        }
        let t = ukr.time_at_phase(params.start_phase_rad + TAU * per_period * k as f64);
        hand.command(ukr.eval(t, r));
        hand.step(dt);
        commands += 1;
        elapsed_s += dt;
        for (m, f) in max_forces_n.iter_mut().zip(hand.fingertip_forces_n()) {
            *m = m.max(f);
        }
        // The last period completes the last cycle, whatever the rounding of `total`.
        let done = if k == total { params.cycles } else { ((k as f64 * per_period) + 1e-9).floor() as u32 };
        if done > cycles_done {
            cycles_done = done.min(params.cycles);
            feedback(&CycleFeedback {
                cycle: cycles_done,
                cycles: params.cycles,
                latent_t_rad: t,
                elapsed_s,
                max_forces_n,
            });
            max_forces_n = [0.0; 5];
        }
    }
    Ok(CycleOutcome { cycles_done, latent_radius_m: r, elapsed_s, commands })
}
