//! The "experiment": a rougher replay of feasible paths standing in for the real setup.
//!
//! The seed feeds the simulated feasible paths to an automated setup whose recordings contain
//! what the quasistatic model leaves out. Here each commanded path is replayed through:
//! - a per-trial friction coefficient drawn around the nominal one (pads and objects vary),
//! - contact slip: when a contact's tangential force leaves the friction cone, that contact
//!   slides along the phalanx until the force is back on the cone (Coulomb sliding),
//! - motor backlash (a dead band between command and output) and positioning noise, and
//!   encoder quantisation of the recorded motor positions,
//! - tracker noise on the recorded object pose (trakSTAR: 1.4 mm and 0.5 degrees).
//!
//! A grasp lost on the way (no equilibrium, a contact that stops pressing) ends the trial.

use super::explore::{gauss, Sample, Trial};
use super::grasp::GraspStart;
use super::hand_model::HandModel;
use super::planar::{Disc, PlanarHand, Pose2};
use rand_chacha::ChaCha8Rng;

/// Parameters of the rough replay.
#[derive(Debug, Clone, Copy)]
pub struct ExperimentParams {
    /// Relative standard deviation of the per-trial friction coefficient.
    pub friction_rel_sd: f64,
    pub tracker_position_sd_m: f64,
    pub tracker_rotation_sd_rad: f64,
    /// Tracker and encoder samples per commanded motor step: the trakSTAR samples at 80 Hz and
    /// the motors take one 0.04 rad step per 0.1 s (0.4 rad/s), so 8. The quasistatic path is
    /// interpolated linearly between the equilibria of consecutive steps.
    pub samples_per_step: usize,
}

impl Default for ExperimentParams {
    fn default() -> Self {
        Self {
            friction_rel_sd: 0.25,
            tracker_position_sd_m: 0.0014,
            tracker_rotation_sd_rad: 0.5f64.to_radians(),
            samples_per_step: 8,
        }
    }
}

/// Replays the commanded motor path of `explored` and records what the setup would see.
pub fn replay(
    model: &HandModel,
    hand: &PlanarHand,
    disc: &Disc,
    start: &GraspStart,
    explored: &Trial,
    params: &ExperimentParams,
    rng: &mut ChaCha8Rng,
) -> Trial {
    let mut hand = hand.clone();
    hand.friction = (model.friction * (1.0 + params.friction_rel_sd * gauss(rng))).max(0.05);
    let nm = hand.n_motors();
    let mut output = start.motors_rad.clone();
    let mut state = start.equilibrium.state.clone();
    let mut refs = start.refs.clone();
    let mut slipped = false;
    let mut dropped = false;
    let mut samples = Vec::with_capacity(explored.samples.len() * params.samples_per_step);
    let mut prev: Option<(Vec<f64>, Pose2)> = None;
    for cmd in &explored.samples {
        // Backlash: the output follows the command only once the dead band is taken up.
        let mut actual = vec![0.0; nm];
        for m in 0..nm {
            let half = 0.5 * model.motors[m].backlash_rad;
            let c = cmd.motors_rad[m];
            if c - output[m] > half {
                output[m] = c - half;
            } else if output[m] - c > half {
                output[m] = c + half;
            }
            actual[m] = output[m] + model.motors[m].noise_rad * gauss(rng);
        }
        let all = vec![true; hand.n_fingers()];
        let mut eq = match hand.equilibrium(disc, &actual, &state, &refs, &all) {
            Ok(eq) => eq,
            Err(_) => {
                dropped = true;
                break;
            }
        };
        // Slip (Coulomb, quasistatic): a contact outside its cone slides along the phalanx
        // until its tangential force is back on the cone boundary. The sliding distance is
        // found by a secant search on the contact's rolling reference.
        for i in 0..hand.n_fingers() {
            let excess = |e: &super::planar::Equilibrium| {
                let c = &e.contacts[i];
                c.tangential_n.abs() - hand.friction * c.normal_n
            };
            if excess(&eq) <= 0.0 {
                continue;
            }
            slipped = true;
            let base = refs[i].s_m;
            let sign = -eq.contacts[i].tangential_n.signum();
            let (mut d0, mut f0) = (0.0, excess(&eq));
            let mut d1 = 1e-4 * sign;
            let mut ok = false;
            for _ in 0..12 {
                refs[i].s_m = base + d1;
                let Ok(e1) = hand.equilibrium(disc, &actual, &eq.state, &refs, &all) else {
                    break;
                };
                let f1 = excess(&e1);
                if f1.abs() < 1e-4 {
                    eq = e1;
                    ok = true;
                    break;
                }
                let d2 = if (f1 - f0).abs() > 1e-12 { d1 - f1 * (d1 - d0) / (f1 - f0) } else { d1 * 2.0 };
                (d0, f0) = (d1, f1);
                d1 = d2.clamp(-0.01, 0.01);
            }
            if !ok {
                dropped = true;
                break;
            }
        }
        if dropped {
            break;
        }
        if eq.contacts.iter().any(|c| c.normal_n <= 0.0)
            || eq.reduced_hessian_min_eig.is_nan()
            || eq.reduced_hessian_min_eig <= 0.0
        {
            dropped = true;
            break;
        }
        state = eq.state;
        refs = hand.rolling_refs(&state, disc);
        let (m0, p0) = prev.take().unwrap_or_else(|| (actual.clone(), state.object));
        let n_sub = if samples.is_empty() { 1 } else { params.samples_per_step.max(1) };
        for k in 1..=n_sub {
            let a = k as f64 / n_sub as f64;
            let lerp = |x: f64, y: f64| x + a * (y - x);
            let recorded_motors = (0..nm)
                .map(|m| {
                    let tick = std::f64::consts::TAU / model.motors[m].ticks_per_rev as f64;
                    (lerp(m0[m], actual[m]) / tick).round() * tick
                })
                .collect();
            let o = &state.object;
            samples.push(Sample {
                motors_rad: recorded_motors,
                object: Pose2 {
                    x_m: lerp(p0.x_m, o.x_m) + params.tracker_position_sd_m * gauss(rng),
                    y_m: lerp(p0.y_m, o.y_m) + params.tracker_position_sd_m * gauss(rng),
                    theta_rad: lerp(p0.theta_rad, o.theta_rad) + params.tracker_rotation_sd_rad * gauss(rng),
                },
                stability: f64::NAN,
            });
        }
        prev = Some((actual, state.object));
    }
    Trial { samples, slipped, dropped }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adaptive::explore::{explore, ExploreParams};
    use crate::adaptive::grasp::grasp_start;
    use rand::SeedableRng;

    #[test]
    fn replay_adds_noise_and_slip_is_recorded() {
        let model = HandModel::load_named(&HandModel::default_dir(), "t42_pp").unwrap();
        let hand = PlanarHand::new(&model).unwrap();
        let disc = Disc { radius_m: 0.025 };
        let start = grasp_start(&hand, &disc, model.grasp_preload_n).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (trials, _) =
            explore(&model, &hand, &disc, &start, &ExploreParams::default(), 10, 300, &mut rng, |_, _| {});
        let mut slips = 0;
        for t in &trials {
            let r = replay(&model, &hand, &disc, &start, t, &ExperimentParams::default(), &mut rng);
            assert!(!r.samples.is_empty());
            assert!(r.samples.len() <= 1 + 8 * (t.samples.len() - 1));
            // Tracker noise: recorded poses differ from the simulated ones.
            assert!(r.samples[0].object != t.samples[0].object);
            slips += r.slipped as usize;
        }
        // With a quarter friction spread some paths must leave the cone, not all.
        assert!(slips < trials.len(), "{slips}");
    }
}
