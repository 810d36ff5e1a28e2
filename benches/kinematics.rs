//! FK, Jacobian and IK of the PA-10 (ours), and the `k` crate on the same chain, targets and
//! tolerance in the same run. Before the timing groups it prints the TRAC-IK-protocol success
//! rate of both solvers (each given random restarts within the same 5 ms budget).

use std::hint::black_box;
use std::time::{Duration, Instant};

use ambidex::kinematics::{
    load_urdf_file, trac_ik_protocol, IkConfig, IkSolver, IkStatus, IkTarget, SerialChain,
};
use criterion::{criterion_group, criterion_main, Criterion};
use k::prelude::*;
use nalgebra::Isometry3;
use rand::{Rng, SeedableRng};

const URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/config/robots/pa10.urdf");
const TOL: f64 = 1e-5;
const TARGETS: usize = 1000;

fn ours() -> SerialChain {
    let m = load_urdf_file(URDF).expect("pa10.urdf loads");
    SerialChain::new(&m, "base_link", "flange").expect("chain")
}

fn k_arm() -> k::SerialChain<f64> {
    let chain = k::Chain::<f64>::from_urdf_file(URDF).expect("k loads pa10.urdf");
    let end = chain.find_link("flange").expect("flange").clone();
    k::SerialChain::from_end(&end)
}

fn to_k(iso: &Isometry3<f64>) -> k::Isometry3<f64> {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion().coords;
    k::Isometry3::from_parts(
        k::Translation3::new(t.x, t.y, t.z),
        k::UnitQuaternion::from_quaternion(k::nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)),
    )
}

fn from_k(iso: &k::Isometry3<f64>) -> Isometry3<f64> {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion().coords;
    Isometry3::from_parts(
        nalgebra::Translation3::new(t.x, t.y, t.z),
        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)),
    )
}

/// `k`'s Jacobian IK, restarted from random configurations until the 5 ms budget is spent.
fn k_solve(
    arm: &k::SerialChain<f64>,
    solver: &k::JacobianIkSolver<f64>,
    target: &k::Isometry3<f64>,
    mid: &[f64],
    rng: &mut rand_chacha::ChaCha8Rng,
    limits: &[(f64, f64)],
) -> bool {
    let start = Instant::now();
    let mut seed = mid.to_vec();
    loop {
        arm.set_joint_positions_clamped(&seed);
        if solver.solve(arm, target).is_ok() {
            return true;
        }
        if start.elapsed() >= Duration::from_millis(5) {
            return false;
        }
        for (s, (a, b)) in seed.iter_mut().zip(limits) {
            *s = rng.gen_range(*a..=*b);
        }
    }
}

fn success_rates() {
    let chain = ours();
    let targets: Vec<_> =
        trac_ik_protocol::random_configurations(&chain, TARGETS, 1).iter().map(|q| chain.fk(q)).collect();
    let mid = chain.mid_configuration();
    let mut solver = IkSolver::new(chain.clone(), IkConfig { tolerance: TOL, ..IkConfig::default() });
    let t0 = Instant::now();
    let ok = targets
        .iter()
        .filter(|t| {
            let r = solver.solve(&IkTarget::Pose(**t), &mid).expect("valid target");
            r.status == IkStatus::Converged && trac_ik_protocol::within_tolerance(t, &chain.fk(&r.q), TOL)
        })
        .count();
    let ours_us = t0.elapsed().as_secs_f64() * 1e6 / TARGETS as f64;

    let arm = k_arm();
    let limits: Vec<(f64, f64)> = chain.limits().iter().map(|l| l.sampling_range()).collect();
    let ksolver = k::JacobianIkSolver::new(TOL, TOL, 0.5, 100);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let t0 = Instant::now();
    let kok = targets
        .iter()
        .filter(|t| {
            k_solve(&arm, &ksolver, &to_k(t), &mid, &mut rng, &limits)
                && trac_ik_protocol::within_tolerance(t, &from_k(&arm.end_transform()), TOL)
        })
        .count();
    let k_us = t0.elapsed().as_secs_f64() * 1e6 / TARGETS as f64;
    eprintln!(
        "TRAC-IK protocol, PA-10, {TARGETS} targets, tol {TOL}, 5 ms: ambidex success {:.4} mean {:.1} us | k success {:.4} mean {:.1} us",
        ok as f64 / TARGETS as f64,
        ours_us,
        kok as f64 / TARGETS as f64,
        k_us
    );
}

fn bench(c: &mut Criterion) {
    success_rates();
    let chain = ours();
    let mut ws = chain.workspace();
    let qs = trac_ik_protocol::random_configurations(&chain, 64, 5);
    let mut i = 0;
    c.bench_function("pa10_fk", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(chain.fk_frame(black_box(&qs[i])))
        })
    });
    c.bench_function("pa10_fk_jacobian", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(chain.fk_jacobian(black_box(&qs[i]), &mut ws).pos)
        })
    });
    let arm = k_arm();
    c.bench_function("k_pa10_fk_jacobian", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            arm.set_joint_positions_unchecked(&qs[i]);
            arm.update_transforms();
            black_box(k::jacobian(&arm))
        })
    });

    let targets: Vec<_> =
        trac_ik_protocol::random_configurations(&chain, 256, 1).iter().map(|q| chain.fk(q)).collect();
    let mid = chain.mid_configuration();
    let mut solver = IkSolver::new(chain.clone(), IkConfig::default());
    c.bench_function("pa10_ik_trac_protocol", |b| {
        b.iter(|| {
            i = (i + 1) % targets.len();
            black_box(solver.solve(&IkTarget::Pose(targets[i]), &mid).map(|r| r.status))
        })
    });
    let ksolver = k::JacobianIkSolver::new(TOL, TOL, 0.5, 100);
    let limits: Vec<(f64, f64)> = chain.limits().iter().map(|l| l.sampling_range()).collect();
    let ktargets: Vec<_> = targets.iter().map(to_k).collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let mut g = c.benchmark_group("k");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("k_pa10_ik_trac_protocol", |b| {
        b.iter(|| {
            i = (i + 1) % ktargets.len();
            black_box(k_solve(&arm, &ksolver, &ktargets[i], &mid, &mut rng, &limits))
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
