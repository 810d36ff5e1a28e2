//! Criterion benchmarks of the UKR kernel sums on the shipped cap-turning manifold and its
//! demonstrations (`skills/cap_turn/`): today's loops against dense matrix products with faer
//! (single-threaded, `Par::Seq`).
//!
//! - `loo`: the training objective's LOO error: kernel fill, `F = K Y` (the loops skip
//!   negligible kernel terms), row normalisation, error.
//! - `cost_grad`: the LOO error and its gradient with respect to the latents; the faer variant
//!   forms the pair products `P = E Y^T` as one product besides `F = K Y`.
//! - `recon_loo`: the model's leave-one-out reconstruction RMSE, as `ambidex ukr eval` reports.
//!
//! - `kernel_fill`: the kernel fill alone, the same code in both variants of `loo` and
//!   `cost_grad`, so that the time of the products can be told apart.
//!
//! Every faer variant is checked against the loops before it is timed.

// Index loops over rows and columns mirror the formulas in the library.
#![allow(clippy::needless_range_loop)]

use ambidex::hand::demos;
use ambidex::hand::ukr::bench::{fill_kernel, ObjectiveFixture};
use ambidex::hand::ukr::UkrManifold;
use criterion::{criterion_group, criterion_main, Criterion};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use std::path::Path;

fn shipped() -> (UkrManifold, ObjectiveFixture) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("skills/cap_turn");
    let m = UkrManifold::load(&dir.join("manifold.ukr")).expect("shipped manifold");
    let set = demos::load(&dir.join("demos")).expect("shipped demonstrations");
    let fixture = ObjectiveFixture::new(&set, &m).expect("the manifold's demonstrations");
    (m, fixture)
}

/// The training objective's buffers for the faer variants.
struct Dense {
    n: usize,
    d: usize,
    y: Vec<f64>,
    w: Vec<f64>,
    x: Vec<[f64; 2]>,
    h_t: f64,
    it2: f64,
    h_r: f64,
    k: Vec<f64>,
    f: Vec<f64>,
    e: Vec<f64>,
    p: Vec<f64>,
}

impl Dense {
    fn new(m: &UkrManifold) -> Self {
        let (n, d) = (m.len(), m.dim);
        Dense {
            n,
            d,
            y: m.y.clone(),
            w: m.weights.clone(),
            x: m.latents.clone(),
            h_t: m.h_t_rad,
            it2: 1.0 / (m.h_t_rad * m.h_t_rad),
            h_r: m.h_r_m,
            k: vec![0.0; n * n],
            f: vec![0.0; n * d],
            e: vec![0.0; n * d],
            p: vec![0.0; n * n],
        }
    }

    /// The training objective's kernel fill: the library's own.
    fn kernel(&mut self) {
        fill_kernel(&mut self.k, &self.x, &self.w, self.h_t, self.h_r);
    }

    /// `F = K Y` by faer, then the row normalisation and the error; the mean squared error.
    fn reconstruct(&mut self) -> f64 {
        let (n, d) = (self.n, self.d);
        matmul(
            MatMut::from_row_major_slice_mut(&mut self.f, n, d),
            Accum::Replace,
            MatRef::from_row_major_slice(&self.k, n, n),
            MatRef::from_row_major_slice(&self.y, n, d),
            1.0,
            Par::Seq,
        );
        let mut total = 0.0;
        for i in 0..n {
            let s: f64 = self.k[i * n..(i + 1) * n].iter().sum::<f64>().max(1e-300);
            for c in 0..d {
                self.f[i * d + c] /= s;
                let e = self.f[i * d + c] - self.y[i * d + c];
                self.e[i * d + c] = e;
                total += e * e;
            }
        }
        total / n as f64
    }

    fn loo(&mut self) -> f64 {
        self.kernel();
        self.reconstruct()
    }

    /// The LOO error and its gradient, the pair products `e_i . y_j` as `P = E Y^T`.
    fn cost_grad(&mut self, grad: &mut [[f64; 2]]) -> f64 {
        let (n, d) = (self.n, self.d);
        self.kernel();
        let loo = self.reconstruct();
        matmul(
            MatMut::from_row_major_slice_mut(&mut self.p, n, n),
            Accum::Replace,
            MatRef::from_row_major_slice(&self.e, n, d),
            MatRef::from_row_major_slice(&self.y, n, d).transpose(),
            1.0,
            Par::Seq,
        );
        let mut g = vec![0.0; n];
        let mut q = vec![0.0; n];
        for i in 0..n {
            let s: f64 = self.k[i * n..(i + 1) * n].iter().sum::<f64>().max(1e-300);
            g[i] = 2.0 / (n as f64 * s);
            q[i] = (0..d).map(|c| self.e[i * d + c] * self.f[i * d + c]).sum();
        }
        let (it2, ir2) = (self.it2, 1.0 / (self.h_r * self.h_r));
        let x = &self.x;
        let cs: Vec<(f64, f64)> = x.iter().map(|p| (p[0].cos(), p[0].sin())).collect();
        grad.iter_mut().for_each(|v| *v = [0.0; 2]);
        for i in 0..n {
            for j in (i + 1)..n {
                let (kij, kji) = (self.k[i * n + j], self.k[j * n + i]);
                if kij < 1e-14 && kji < 1e-14 {
                    continue;
                }
                let (pij, pji) = (self.p[i * n + j], self.p[j * n + i]);
                let w = kij * g[i] * (pij - q[i]) + kji * g[j] * (pji - q[j]);
                let sin_ij = cs[i].1 * cs[j].0 - cs[i].0 * cs[j].1;
                let dt = w * sin_ij * it2;
                let dr = w * (x[i][1] - x[j][1]) * ir2;
                grad[i][0] -= dt;
                grad[j][0] += dt;
                grad[i][1] -= dr;
                grad[j][1] += dr;
            }
        }
        loo
    }
}

/// The model's leave-one-out reconstruction RMSE (rad) with `F = K Y` by faer; the kernel as
/// the model fills it (every ordered pair, the posture itself left out).
fn recon_loo_faer(m: &UkrManifold, k: &mut [f64], f: &mut [f64]) -> f64 {
    let (n, d) = (m.len(), m.dim);
    let it2 = 1.0 / (m.h_t_rad * m.h_t_rad);
    let ir2 = 0.5 / (m.h_r_m * m.h_r_m);
    let cache: Vec<[f64; 4]> =
        m.latents.iter().zip(&m.weights).map(|(x, w)| [x[0].cos(), x[0].sin(), x[1], *w]).collect();
    for i in 0..n {
        for (j, p) in cache.iter().enumerate() {
            if j == i {
                k[i * n + j] = 0.0;
                continue;
            }
            let dr = cache[i][2] - p[2];
            let a = (1.0 - (cache[i][0] * p[0] + cache[i][1] * p[1])) * it2 + dr * dr * ir2;
            k[i * n + j] = (-a).exp() * p[3];
        }
    }
    matmul(
        MatMut::from_row_major_slice_mut(f, n, d),
        Accum::Replace,
        MatRef::from_row_major_slice(k, n, n),
        MatRef::from_row_major_slice(&m.y, n, d),
        1.0,
        Par::Seq,
    );
    let mut total = 0.0;
    for i in 0..n {
        let s: f64 = k[i * n..(i + 1) * n].iter().sum::<f64>().max(1e-300);
        total += (0..d).map(|q| (f[i * d + q] / s - m.y[i * d + q]).powi(2)).sum::<f64>();
    }
    (total / (n * d) as f64).sqrt()
}

fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs())), "{what}: loops {a} vs faer {b}");
}

fn kernels(c: &mut Criterion) {
    let (m, fixture) = shipped();
    let n = m.len();
    let mut loops = fixture.objective();
    let mut dense = Dense::new(&m);

    // The faer variants compute what the loops compute.
    close(loops.loo(), dense.loo(), "LOO error");
    let (mut g_loops, mut g_dense) = (vec![[0.0; 2]; n], vec![[0.0; 2]; n]);
    close(loops.cost_grad(&mut g_loops), dense.cost_grad(&mut g_dense), "cost");
    let scale = g_loops.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    for (a, b) in g_loops.iter().flatten().zip(g_dense.iter().flatten()) {
        assert!((a - b).abs() <= 1e-9 * scale, "gradient: loops {a} vs faer {b}");
    }
    let (mut k, mut f) = (vec![0.0; n * n], vec![0.0; n * m.dim]);
    close(m.reconstruction_rmse_rad(true), recon_loo_faer(&m, &mut k, &mut f), "LOO RMSE");

    // What both variants share: the kernel fill (one `exp` per pair of postures).
    let mut g = c.benchmark_group("ukr_kernel_fill");
    g.bench_function("shared", |b| b.iter(|| dense.kernel()));
    g.finish();

    let mut g = c.benchmark_group("ukr_loo");
    g.bench_function("loops", |b| b.iter(|| loops.loo()));
    g.bench_function("faer", |b| b.iter(|| dense.loo()));
    g.finish();

    let mut g = c.benchmark_group("ukr_cost_grad");
    g.bench_function("loops", |b| b.iter(|| loops.cost_grad(&mut g_loops)));
    g.bench_function("faer", |b| b.iter(|| dense.cost_grad(&mut g_dense)));
    g.finish();

    let mut g = c.benchmark_group("ukr_recon_loo");
    g.bench_function("loops", |b| b.iter(|| m.reconstruction_rmse_rad(true)));
    g.bench_function("faer", |b| b.iter(|| recon_loo_faer(&m, &mut k, &mut f)));
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = kernels
}
criterion_main!(benches);
