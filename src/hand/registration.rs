//! Time registration of periodic demonstrations: the initial latent times of a structured UKR.
//!
//! Demonstrations of one cyclic motion run at uneven speeds (one demonstrator turns faster
//! and opens slower than another), so equally spaced latent times put unlike postures at the
//! same latent time, and Nadaraya-Watson then averages them into a blur. This module estimates,
//! for every posture, its phase on a common time axis:
//!
//! 1. Each sequence is resampled at `M` equally spaced phases of its own sample index
//!    (periodic linear interpolation) and described by its joint velocities (central
//!    differences): velocities mark *when* a motion happens and are less sensitive than the
//!    postures to *how far* it goes (a wider turn, a bigger opening).
//! 2. Against every other sequence: the best circular shift, then dynamic time warping (DTW,
//!    squared distance, steps (1,1), (1,0), (0,1)); each resampled phase of the sequence maps
//!    to the mean phase it is matched to in the other one.
//! 3. The sequence's phase deviation is the circular mean of those mappings (the sequence
//!    itself counting with zero deviation), so that no single reference's own speed profile
//!    becomes the time axis; then a periodic Gaussian smoothing of `smoothing_cycles` (a
//!    fraction of a cycle), since a demonstrator's speed changes smoothly and a DTW path is
//!    jagged.
//! 4. Latent time of posture `k` of `n`: `2 pi (k / n + deviation(k / n))`, kept increasing
//!    (each step at least a quarter of `2 pi / n`).
//!
//! Cost: `S (S - 1)` alignments of `M x M` cells (`S` sequences), well under a second for the
//! 25 sequences of the cap-turning demonstrations.

// The DTW recurrence reads its table by row and column.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::TAU;

use super::demos::DemoSet;
use super::posture::{HandPosture, N_JOINTS};
use super::ukr::wrap_pi;

/// Phases per resampled sequence.
const M: usize = 100;

/// Registered latent times (rad, one cycle = 2 pi, increasing) of every posture, per sequence
/// of `set` in order. `smoothing_cycles` is the standard deviation of the smoothing of the
/// phase deviation, as a fraction of a cycle (0 = none).
pub fn register(set: &DemoSet, smoothing_cycles: f64) -> Vec<Vec<f64>> {
    let velocities: Vec<Vec<[f64; N_JOINTS]>> = set
        .sequences
        .iter()
        .map(|s| {
            let q = HandPosture::resample_cycle(&s.postures, M);
            (0..M)
                .map(|k| std::array::from_fn(|j| q[(k + 1) % M].q_rad[j] - q[(k + M - 1) % M].q_rad[j]))
                .collect()
        })
        .collect();
    let mut dtw = Dtw::new();
    set.sequences
        .iter()
        .enumerate()
        .map(|(s, seq)| {
            // Sum of (cos, sin) of the phase deviation at each resampled phase.
            let mut acc = vec![(1.0, 0.0); M];
            for r in (0..velocities.len()).filter(|&r| r != s) {
                let mapped = dtw.mapped_phases(&velocities[s], &velocities[r]);
                for (k, (c, sn)) in acc.iter_mut().enumerate() {
                    let d = TAU * (mapped[k] - k as f64 / M as f64);
                    *c += d.cos();
                    *sn += d.sin();
                }
            }
            let deviation: Vec<f64> = acc.iter().map(|(c, s)| s.atan2(*c)).collect();
            let deviation = smooth_periodic(&deviation, smoothing_cycles * M as f64);
            let n = seq.postures.len();
            let min_step = 0.25 * TAU / n as f64;
            let mut times: Vec<f64> = Vec::with_capacity(n);
            for k in 0..n {
                let u = k as f64 / n as f64 * M as f64;
                let i = u.floor() as usize % M;
                let w = u - u.floor();
                let d = deviation[i] + w * wrap_pi(deviation[(i + 1) % M] - deviation[i]);
                let mut t = TAU * k as f64 / n as f64 + d;
                if let Some(&prev) = times.last() {
                    t = t.max(prev + min_step);
                }
                times.push(t);
            }
            times
        })
        .collect()
}

/// Reusable DTW tables.
struct Dtw {
    cost: Vec<f64>,
    from: Vec<u8>,
}

impl Dtw {
    fn new() -> Self {
        Self { cost: vec![0.0; M * M], from: vec![0; M * M] }
    }

    /// For each of `a`'s resampled phases (fraction of a cycle), the mean phase of `b` it is
    /// matched to (may leave [0, 1): it includes `b`'s best circular shift).
    fn mapped_phases(&mut self, a: &[[f64; N_JOINTS]], b: &[[f64; N_JOINTS]]) -> Vec<f64> {
        let d2 = |p: &[f64; N_JOINTS], q: &[f64; N_JOINTS]| {
            p.iter().zip(q).map(|(x, y)| (x - y) * (x - y)).sum::<f64>()
        };
        let shift = (0..M)
            .map(|c| ((0..M).map(|k| d2(&a[k], &b[(k + c) % M])).sum::<f64>(), c))
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .map(|x| x.1)
            .unwrap_or(0);
        for i in 0..M {
            for j in 0..M {
                let local = d2(&a[i], &b[(j + shift) % M]);
                let idx = i * M + j;
                if i == 0 && j == 0 {
                    self.cost[idx] = local;
                    continue;
                }
                let mut best = (f64::INFINITY, 0u8);
                if i > 0 && j > 0 && self.cost[idx - M - 1] < best.0 {
                    best = (self.cost[idx - M - 1], 0);
                }
                if i > 0 && self.cost[idx - M] < best.0 {
                    best = (self.cost[idx - M], 1);
                }
                if j > 0 && self.cost[idx - 1] < best.0 {
                    best = (self.cost[idx - 1], 2);
                }
                self.cost[idx] = best.0 + local;
                self.from[idx] = best.1;
            }
        }
        let mut sum = vec![(0.0, 0.0); M];
        let (mut i, mut j) = (M - 1, M - 1);
        loop {
            sum[i].0 += j as f64;
            sum[i].1 += 1.0;
            if i == 0 && j == 0 {
                break;
            }
            match self.from[i * M + j] {
                0 => {
                    i -= 1;
                    j -= 1;
                }
                1 => i -= 1,
                _ => j -= 1,
            }
        }
        sum.iter().map(|(s, c)| (s / c + shift as f64) / M as f64).collect()
    }
}

/// Periodic Gaussian smoothing of angles (rad) with standard deviation `sigma` samples.
fn smooth_periodic(v: &[f64], sigma: f64) -> Vec<f64> {
    if sigma <= 0.0 {
        return v.to_vec();
    }
    let n = v.len() as i64;
    let half = (3.0 * sigma).ceil() as i64;
    (0..n)
        .map(|k| {
            let (mut c, mut s) = (0.0, 0.0);
            for d in -half..=half {
                let w = (-(d * d) as f64 / (2.0 * sigma * sigma)).exp();
                let a = v[(k + d).rem_euclid(n) as usize];
                c += w * a.cos();
                s += w * a.sin();
            }
            s.atan2(c)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hand::demos::DemoSequence;

    /// A smooth cyclic motion with a sharp event, sampled at warped phases.
    fn cycle(phases: &[f64]) -> Vec<HandPosture> {
        phases
            .iter()
            .map(|p| {
                let mut q = [0.0; N_JOINTS];
                for (j, v) in q.iter_mut().enumerate() {
                    let a = TAU * p + j as f64 * 0.3;
                    *v = 0.5 * a.sin() + 0.3 * (-(20.0 * (TAU * p).cos().powi(2))).exp() * (j % 3) as f64;
                }
                HandPosture::new(q)
            })
            .collect()
    }

    #[test]
    fn registration_recovers_a_time_warp() {
        let mut sequences = Vec::new();
        let mut truth = Vec::new();
        for (s, (n, warp, ph)) in
            [(34usize, 0.3, 0.5), (40, 0.2, 2.5), (31, 0.25, 4.0), (43, 0.0, 0.0)].into_iter().enumerate()
        {
            let phases: Vec<f64> = (0..n)
                .map(|k| {
                    let u = k as f64 / n as f64;
                    u + warp / TAU * (TAU * u + ph).sin()
                })
                .collect();
            sequences.push(DemoSequence {
                seq: s as u32,
                radius_m: 0.02,
                t_s: (0..n).map(|k| k as f64 * 0.1).collect(),
                postures: cycle(&phases),
            });
            truth.push(phases);
        }
        let set = DemoSet { sequences };
        let times = register(&set, 0.05);
        // Misalignment: the latent time minus the true phase, after the one common offset.
        let rms = |est: &dyn Fn(usize, usize) -> f64| {
            let d: Vec<f64> = truth
                .iter()
                .enumerate()
                .flat_map(|(s, p)| (0..p.len()).map(move |k| (s, k)))
                .map(|(s, k)| wrap_pi(est(s, k) - TAU * truth[s][k]))
                .collect();
            let (c, sn) = d.iter().fold((0.0, 0.0), |(c, s), v| (c + v.cos(), s + v.sin()));
            let m = sn.atan2(c);
            (d.iter().map(|v| wrap_pi(v - m).powi(2)).sum::<f64>() / d.len() as f64).sqrt() / TAU
        };
        let before = rms(&|s, k| TAU * k as f64 / truth[s].len() as f64);
        let after = rms(&|s, k| times[s][k]);
        assert!(after < 0.4 * before, "misalignment {before:.4} -> {after:.4} cycles");
        for t in &times {
            assert!(t.windows(2).all(|w| w[1] > w[0]), "latent times must increase");
        }
    }
}
