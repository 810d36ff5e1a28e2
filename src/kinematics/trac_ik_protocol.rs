//! The IK benchmark protocol of TRAC-IK's published table: random configurations inside the
//! limits, forward kinematics, solve from the middle of the limits, success when each of
//! x, y, z, roll, pitch, yaw is within the tolerance. Used by `ambidex ik bench` and tests.

use std::time::Instant;

use nalgebra::Isometry3;

use super::frame::Frame;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::chain::SerialChain;
use super::ik::{IkSolver, IkStatus, IkTarget};

/// Summary of one protocol run (times in microseconds, wall clock per solve).
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchReport {
    pub samples: usize,
    pub success_rate: f64,
    pub mean_us: f64,
    pub median_us: f64,
    pub p99_us: f64,
    pub dof: usize,
    pub tolerance: f64,
    pub timeout_ms: f64,
    /// Failures by how they ended (`wrong`: said converged but failed the re-check).
    pub failures: Failures,
}

#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct Failures {
    pub timeout: usize,
    pub unreachable: usize,
    pub limits: usize,
    pub wrong: usize,
}

/// Random configurations within the (sampling) limits, deterministic by `seed`.
pub fn random_configurations(chain: &SerialChain, samples: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..samples).map(|_| random_configuration(chain, &mut rng)).collect()
}

/// One random configuration within the (sampling) limits, uniform per joint.
pub fn random_configuration(chain: &SerialChain, rng: &mut impl Rng) -> Vec<f64> {
    chain
        .limits()
        .iter()
        .map(|l| {
            let (a, b) = l.sampling_range();
            if b > a {
                rng.gen_range(a..=b)
            } else {
                a
            }
        })
        .collect()
}

/// TRAC-IK's success test: every component of the KDL-style twist difference (position
/// difference and rotation vector, base frame) is within `tol`.
pub fn within_tolerance(target: &Isometry3<f64>, reached: &Isometry3<f64>, tol: f64) -> bool {
    let d = target.translation.vector - reached.translation.vector;
    let r = target.rotation.to_rotation_matrix() * reached.rotation.to_rotation_matrix().inverse();
    let w = Frame::log_rotation(r.matrix());
    d.iter().chain(w.iter()).all(|c| c.abs() <= tol)
}

/// Runs the protocol with `solver` (whose config sets tolerance and timeout).
pub fn run(solver: &mut IkSolver, samples: usize, seed: u64) -> BenchReport {
    let chain = solver.chain().clone();
    let seed_q = chain.mid_configuration();
    let tol = solver.config.tolerance;
    let mut times = Vec::with_capacity(samples);
    let mut ok = 0usize;
    let mut failures = Failures::default();
    for q in random_configurations(&chain, samples, seed) {
        let target = chain.fk(&q);
        let t0 = Instant::now();
        let res = solver.solve(&IkTarget::Pose(target), &seed_q);
        let dt = t0.elapsed().as_secs_f64() * 1e6;
        times.push(dt);
        if let Ok(r) = res {
            let inside = r.q.iter().zip(chain.limits()).all(|(q, l)| l.contains(*q));
            match r.status {
                IkStatus::Converged if inside && within_tolerance(&target, &chain.fk(&r.q), tol) => ok += 1,
                IkStatus::Converged => failures.wrong += 1,
                IkStatus::Timeout => failures.timeout += 1,
                IkStatus::Unreachable => failures.unreachable += 1,
                IkStatus::Limits => failures.limits += 1,
            }
        }
    }
    let mut report = summarize(times, ok, chain.dof(), tol, solver.config.timeout.as_secs_f64() * 1e3);
    report.failures = failures;
    report
}

pub fn summarize(mut times: Vec<f64>, ok: usize, dof: usize, tol: f64, timeout_ms: f64) -> BenchReport {
    let n = times.len();
    times.sort_by(f64::total_cmp);
    let pick = |f: f64| {
        if n == 0 {
            0.0
        } else {
            times[((n as f64 - 1.0) * f).round() as usize]
        }
    };
    BenchReport {
        samples: n,
        success_rate: if n == 0 { 0.0 } else { ok as f64 / n as f64 },
        mean_us: if n == 0 { 0.0 } else { times.iter().sum::<f64>() / n as f64 },
        median_us: pick(0.5),
        p99_us: pick(0.99),
        dof,
        tolerance: tol,
        timeout_ms,
        failures: Failures::default(),
    }
}
