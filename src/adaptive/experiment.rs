//! The "experiment": a rougher replay of feasible paths standing in for the real setup.
//!
//! The seed feeds the simulated feasible paths to an automated setup whose recordings contain
//! what the quasistatic model leaves out. Here each commanded path is replayed through:
//! - a per-trial friction coefficient drawn around the nominal one (pads and objects vary),
//! - contact slip: when a contact's tangential force leaves the friction cone, that contact
//!   slides along the phalanx until the force is back on the cone (Coulomb sliding),
//! - motor backlash (a dead band between command and output) and positioning noise, and
//!   encoder quantisation of the recorded motor positions,
//! - tracker error on the recorded object pose, in two parts: the static accuracy of the
//!   seed's trakSTAR (1.4 mm and 0.5 deg RMS) as a smooth, repeatable distortion of the
//!   workspace ([`TrackerDistortion`]: the same error every time the object passes the same
//!   place, which is what a magnetic tracker's accuracy figure describes), and a white
//!   per-sample jitter (chosen: 0.5 mm and 0.1 deg).
//!
//! A grasp lost on the way (no equilibrium, a contact that stops pressing) ends the trial.

use super::explore::{gauss, spatial_sample, Sample, Trial};
use super::grasp::{GraspStart, SpatialGraspStart};
use super::hand_model::HandModel;
use super::planar::{Disc, PlanarHand, Pose2};
use super::spatial::{Pose3, SpatialEquilibrium, SpatialHand, Sphere};
use rand_chacha::ChaCha8Rng;

/// Number of plane waves per distorted pose coordinate.
const DISTORTION_MODES: usize = 6;

/// A smooth, repeatable distortion of the tracker's measurement over the workspace: each pose
/// coordinate (x, y, z, rx, ry, rz) is offset by a sum of plane waves of the true object
/// position with wavelengths 5-20 cm, scaled to a given RMS. One field per setup (seed), the
/// same for every trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerDistortion {
    wave_per_m: [[[f64; 3]; DISTORTION_MODES]; 6],
    phase_rad: [[f64; DISTORTION_MODES]; 6],
    amplitude: [f64; 6],
}

impl TrackerDistortion {
    /// A field with the given RMS position (m) and rotation (rad) errors, drawn from `seed`.
    pub fn new(position_rms_m: f64, rotation_rms_rad: f64, seed: u64) -> Self {
        use rand::{Rng, SeedableRng};
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7A5C_57A2);
        let mut wave_per_m = [[[0.0; 3]; DISTORTION_MODES]; 6];
        let mut phase_rad = [[0.0; DISTORTION_MODES]; 6];
        for c in 0..6 {
            for k in 0..DISTORTION_MODES {
                let d = [gauss(&mut rng), gauss(&mut rng), gauss(&mut rng)];
                let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-12);
                let wavelength_m = rng.gen_range(0.05..0.2);
                let kk = std::f64::consts::TAU / wavelength_m;
                wave_per_m[c][k] = [kk * d[0] / n, kk * d[1] / n, kk * d[2] / n];
                phase_rad[c][k] = rng.gen_range(0.0..std::f64::consts::TAU);
            }
        }
        // A sum of K unit sines with random phases has RMS sqrt(K / 2).
        let a = (2.0 / DISTORTION_MODES as f64).sqrt();
        let amplitude = [
            position_rms_m * a,
            position_rms_m * a,
            position_rms_m * a,
            rotation_rms_rad * a,
            rotation_rms_rad * a,
            rotation_rms_rad * a,
        ];
        Self { wave_per_m, phase_rad, amplitude }
    }

    /// Offsets (x, y, z in m; rx, ry, rz in rad) of the measurement at true position `p_m`.
    pub fn offset(&self, p_m: [f64; 3]) -> [f64; 6] {
        let mut out = [0.0; 6];
        for (c, o) in out.iter_mut().enumerate() {
            let s: f64 = (0..DISTORTION_MODES)
                .map(|k| {
                    let w = &self.wave_per_m[c][k];
                    (w[0] * p_m[0] + w[1] * p_m[1] + w[2] * p_m[2] + self.phase_rad[c][k]).sin()
                })
                .sum();
            *o = self.amplitude[c] * s;
        }
        out
    }
}

/// Parameters of the rough replay.
#[derive(Debug, Clone, Copy)]
pub struct ExperimentParams {
    /// Relative standard deviation of the per-trial friction coefficient.
    pub friction_rel_sd: f64,
    /// White per-sample tracker jitter, standard deviation (position, m).
    pub tracker_position_sd_m: f64,
    /// White per-sample tracker jitter, standard deviation (rotation, rad).
    pub tracker_rotation_sd_rad: f64,
    /// The tracker's static (repeatable) error field.
    pub distortion: TrackerDistortion,
    /// Tracker and encoder samples per commanded motor step: the trakSTAR samples at 80 Hz and
    /// the motors take one 0.04 rad step per 0.1 s (0.4 rad/s), so 8. The quasistatic path is
    /// interpolated linearly between the equilibria of consecutive steps.
    pub samples_per_step: usize,
}

impl Default for ExperimentParams {
    fn default() -> Self {
        Self {
            friction_rel_sd: 0.25,
            tracker_position_sd_m: 0.0005,
            tracker_rotation_sd_rad: 0.1f64.to_radians(),
            distortion: TrackerDistortion::new(0.0014, 0.5f64.to_radians(), 0),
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
            let slid = secant_slide(excess(&eq), 1e-4 * sign, excess, |d| {
                refs[i].s_m = base + d;
                hand.equilibrium(disc, &actual, &eq.state, &refs, &all).ok()
            });
            match slid {
                Some(e) => eq = e,
                None => {
                    dropped = true;
                    break;
                }
            }
        }
        if dropped {
            break;
        }
        if lost_or_unstable(eq.contacts.iter().map(|c| c.normal_n), eq.reduced_hessian_min_eig) {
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
            let (x, y) = (lerp(p0.x_m, o.x_m), lerp(p0.y_m, o.y_m));
            let d = params.distortion.offset([x, y, 0.0]);
            samples.push(Sample {
                motors_rad: recorded_motors,
                object: Pose2 {
                    x_m: x + d[0] + params.tracker_position_sd_m * gauss(rng),
                    y_m: y + d[1] + params.tracker_position_sd_m * gauss(rng),
                    theta_rad: lerp(p0.theta_rad, o.theta_rad)
                        + d[5]
                        + params.tracker_rotation_sd_rad * gauss(rng),
                },
                out_of_plane: None,
                stability: f64::NAN,
            });
        }
        prev = Some((actual, state.object));
    }
    Trial { samples, slipped, dropped, path: None }
}

/// [`replay`] for a spatial hand and a sphere: the same rough setup in 3-D. A contact outside
/// its friction cone slides on the pad, along the tangential force, until the force is back on
/// the cone (a secant search on the distance); the tracker error applies to all six pose
/// coordinates.
pub fn replay_spatial(
    model: &HandModel,
    hand: &SpatialHand,
    sphere: &Sphere,
    start: &SpatialGraspStart,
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
    let (mut slipped, mut dropped) = (false, false);
    let mut samples = Vec::with_capacity(explored.samples.len() * params.samples_per_step);
    let mut prev: Option<(Vec<f64>, Pose3)> = None;
    for cmd in &explored.samples {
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
        let Ok(mut eq) = hand.equilibrium(sphere, &actual, &state, &refs) else {
            dropped = true;
            break;
        };
        for i in 0..hand.n_fingers() {
            let excess = |e: &SpatialEquilibrium| {
                let c = &e.contacts[i];
                c.tangential_n[0].hypot(c.tangential_n[1]) - hand.friction * c.normal_n
            };
            if excess(&eq) <= 0.0 {
                continue;
            }
            slipped = true;
            let t = eq.contacts[i].tangential_n;
            let tn = t[0].hypot(t[1]).max(1e-12);
            let dir = [-t[0] / tn, -t[1] / tn];
            let base = refs[i];
            let slid = secant_slide(excess(&eq), 1e-4, excess, |d| {
                refs[i].s_m = base.s_m + d * dir[0];
                refs[i].w_m = base.w_m + d * dir[1];
                hand.equilibrium(sphere, &actual, &eq.state, &refs).ok()
            });
            match slid {
                Some(e) => eq = e,
                None => {
                    dropped = true;
                    break;
                }
            }
        }
        if dropped {
            break;
        }
        if lost_or_unstable(eq.contacts.iter().map(|c| c.normal_n), eq.reduced_hessian_min_eig) {
            dropped = true;
            break;
        }
        state = eq.state;
        refs = hand.rolling_refs(&state, &actual, sphere);
        let (m0, p0) = prev.take().unwrap_or_else(|| (actual.clone(), state.object));
        let n_sub = if samples.is_empty() { 1 } else { params.samples_per_step.max(1) };
        for k in 1..=n_sub {
            let a = k as f64 / n_sub as f64;
            let lerp = |x: f64, y: f64| x + a * (y - x);
            let recorded: Vec<f64> = (0..nm)
                .map(|m| {
                    let tick = std::f64::consts::TAU / model.motors[m].ticks_per_rev as f64;
                    (lerp(m0[m], actual[m]) / tick).round() * tick
                })
                .collect();
            let o = &state.object;
            let pos: [f64; 3] = std::array::from_fn(|c| lerp(p0.position_m[c], o.position_m[c]));
            let d = params.distortion.offset(pos);
            let measured = Pose3 {
                position_m: std::array::from_fn(|c| {
                    pos[c] + d[c] + params.tracker_position_sd_m * gauss(rng)
                }),
                rotation_rad: std::array::from_fn(|c| {
                    lerp(p0.rotation_rad[c], o.rotation_rad[c])
                        + d[3 + c]
                        + params.tracker_rotation_sd_rad * gauss(rng)
                }),
            };
            samples.push(spatial_sample(&recorded, &measured, f64::NAN));
        }
        prev = Some((actual, state.object));
    }
    Trial { samples, slipped, dropped, path: None }
}

/// A replayed step loses the object when a contact lets go (no normal force) or the grasp is
/// no longer a strict energy minimum (the reduced Hessian's smallest eigenvalue, NaN included).
fn lost_or_unstable(normals_n: impl IntoIterator<Item = f64>, reduced_hessian_min_eig: f64) -> bool {
    normals_n.into_iter().any(|n| n <= 0.0)
        || reduced_hessian_min_eig.is_nan()
        || reduced_hessian_min_eig <= 0.0
}

/// Secant search for the slide `d` (m) of a contact along its surface at which `excess`
/// (tangential force beyond the friction cone) vanishes, from `(0, f0)` and a first step `d1`.
/// `solve(d)` is the equilibrium with the contact slid by `d` (`None` if it fails). At most 12
/// steps, slides within +-1 cm; `None` when the search fails.
fn secant_slide<E>(
    f0: f64,
    d1: f64,
    excess: impl Fn(&E) -> f64,
    mut solve: impl FnMut(f64) -> Option<E>,
) -> Option<E> {
    let (mut d0, mut f0, mut d1) = (0.0, f0, d1);
    for _ in 0..12 {
        let e1 = solve(d1)?;
        let f1 = excess(&e1);
        if f1.abs() < 1e-4 {
            return Some(e1);
        }
        let d2 = if (f1 - f0).abs() > 1e-12 { d1 - f1 * (d1 - d0) / (f1 - f0) } else { d1 * 2.0 };
        (d0, f0) = (d1, f1);
        d1 = d2.clamp(-0.01, 0.01);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distortion_has_the_asked_rms_and_is_repeatable() {
        let d = TrackerDistortion::new(0.0014, 0.01, 5);
        let mut sum = [0.0; 6];
        let n = 4000;
        for i in 0..n {
            let p = [(i % 20) as f64 * 0.01 - 0.1, (i / 20 % 20) as f64 * 0.01, (i / 400) as f64 * 0.01];
            let o = d.offset(p);
            assert_eq!(o, d.offset(p));
            for c in 0..6 {
                sum[c] += o[c] * o[c];
            }
        }
        let rms: Vec<f64> = sum.iter().map(|s| (s / n as f64).sqrt()).collect();
        for c in 0..3 {
            assert!((rms[c] / 0.0014 - 1.0).abs() < 0.35, "{rms:?}");
            assert!((rms[c + 3] / 0.01 - 1.0).abs() < 0.35, "{rms:?}");
        }
        assert_ne!(d, TrackerDistortion::new(0.0014, 0.01, 6));
    }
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
            // Tracker error: recorded poses differ from the simulated ones.
            assert!(r.samples[0].object != t.samples[0].object);
            slips += r.slipped as usize;
        }
        // With a quarter friction spread some paths must leave the cone, not all.
        assert!(slips < trials.len(), "{slips}");
    }
}
