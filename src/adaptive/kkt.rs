//! A small Newton-KKT solver for equality-constrained energy minimisation.
//!
//! Why not a crate: the quasistatic hand problems are tiny (7 to 25 variables) and are solved
//! hundreds of thousands of times during exploration, warm-started from the previous step. We
//! need the Lagrange multipliers (they are the contact forces and tendon tensions) and the
//! reduced Hessian (the stability test). `argmin` has no equality-constrained SQP, and
//! interior-point crates (clarabel, osqp) solve convex QPs, not this nonlinear problem. So this
//! is plain Newton on the KKT conditions, with exact energy Hessian, finite-difference
//! constraint Jacobians and constraint curvature (the Hessian of λ·c), step limiting, and a
//! small proximal regularisation that only affects the step, not the solution.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// An energy E(x) to minimise subject to c(x) = 0.
pub trait EqualityProblem {
    fn dim(&self) -> usize;
    fn n_constraints(&self) -> usize;
    /// Gradient of the energy.
    fn energy_gradient(&self, x: &[f64], g: &mut [f64]);
    /// Hessian of the energy (overwrite `h`).
    fn energy_hessian(&self, x: &[f64], h: &mut DMatrix<f64>);
    /// Constraint values c(x).
    fn constraints(&self, x: &[f64], c: &mut [f64]);
    /// Largest allowed change of each variable in one Newton step.
    fn max_step(&self, i: usize) -> f64;
}

/// Options of [`solve`].
#[derive(Debug, Clone, Copy)]
pub struct KktOptions {
    pub max_iterations: usize,
    /// Constraint residual tolerance (units of the constraints).
    pub constraint_tol: f64,
    /// Step tolerance.
    pub step_tol: f64,
    /// Finite-difference step for Jacobians.
    pub fd_step: f64,
}

impl Default for KktOptions {
    fn default() -> Self {
        Self { max_iterations: 40, constraint_tol: 1e-11, step_tol: 1e-10, fd_step: 1e-6 }
    }
}

/// A converged KKT point.
#[derive(Debug, Clone)]
pub struct KktSolution {
    pub x: Vec<f64>,
    /// Lagrange multipliers λ with ∇E + Jᵀλ = 0.
    pub multipliers: Vec<f64>,
    /// Smallest eigenvalue of the Hessian of the Lagrangian on the constraint null space
    /// (+inf when the null space is empty): > 0 means a strict local minimum.
    pub reduced_hessian_min_eig: f64,
    pub iterations: usize,
}

#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum KktError {
    #[error("KKT system singular at iteration {0}")]
    Singular(usize),
    #[error("no convergence after {iterations} iterations (constraint residual {residual:e})")]
    NoConvergence { iterations: usize, residual: f64 },
    #[error("non-finite values at iteration {0}")]
    NonFinite(usize),
}

fn jacobian<P: EqualityProblem>(p: &P, x: &[f64], h: f64, out: &mut DMatrix<f64>) {
    let n = p.dim();
    let m = p.n_constraints();
    let mut xp = x.to_vec();
    let mut cp = vec![0.0; m];
    let mut cm = vec![0.0; m];
    for j in 0..n {
        let x0 = xp[j];
        xp[j] = x0 + h;
        p.constraints(&xp, &mut cp);
        xp[j] = x0 - h;
        p.constraints(&xp, &mut cm);
        xp[j] = x0;
        for i in 0..m {
            out[(i, j)] = (cp[i] - cm[i]) / (2.0 * h);
        }
    }
}

/// Hessian of λ·c by central differences of the scalar function.
fn constraint_curvature<P: EqualityProblem>(
    p: &P,
    x: &[f64],
    lambda: &[f64],
    h: f64,
    out: &mut DMatrix<f64>,
) {
    let n = p.dim();
    let m = p.n_constraints();
    let mut c = vec![0.0; m];
    let mut xp = x.to_vec();
    let phi = |xp: &[f64], c: &mut [f64]| -> f64 {
        p.constraints(xp, c);
        c.iter().zip(lambda).map(|(a, b)| a * b).sum()
    };
    let f0 = phi(&xp, &mut c);
    for i in 0..n {
        // Diagonal.
        let xi = xp[i];
        xp[i] = xi + h;
        let fp = phi(&xp, &mut c);
        xp[i] = xi - h;
        let fm = phi(&xp, &mut c);
        xp[i] = xi;
        out[(i, i)] = (fp - 2.0 * f0 + fm) / (h * h);
        for j in (i + 1)..n {
            let xj = xp[j];
            let mut f = [0.0; 4];
            for (k, (si, sj)) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)].into_iter().enumerate()
            {
                xp[i] = xi + si * h;
                xp[j] = xj + sj * h;
                f[k] = phi(&xp, &mut c);
            }
            xp[i] = xi;
            xp[j] = xj;
            let v = (f[0] - f[1] - f[2] + f[3]) / (4.0 * h * h);
            out[(i, j)] = v;
            out[(j, i)] = v;
        }
    }
}

/// Newton's method on the KKT conditions from the initial guess `x0`.
pub fn solve<P: EqualityProblem>(
    p: &P,
    x0: &[f64],
    lambda0: Option<&[f64]>,
    opts: &KktOptions,
) -> Result<KktSolution, KktError> {
    let n = p.dim();
    let m = p.n_constraints();
    let mut x = x0.to_vec();
    let mut lambda = lambda0.map(|l| l.to_vec()).unwrap_or_else(|| vec![0.0; m]);
    let mut g = vec![0.0; n];
    let mut c = vec![0.0; m];
    let mut j = DMatrix::zeros(m, n);
    let mut he = DMatrix::zeros(n, n);
    let mut hc = DMatrix::zeros(n, n);
    let hess_step = 1e-4;
    for it in 0..opts.max_iterations {
        p.energy_gradient(&x, &mut g);
        p.constraints(&x, &mut c);
        jacobian(p, &x, opts.fd_step, &mut j);
        p.energy_hessian(&x, &mut he);
        let mut h = he.clone();
        if lambda.iter().any(|l| *l != 0.0) {
            constraint_curvature(p, &x, &lambda, hess_step, &mut hc);
            h += &hc;
        }
        let mut k = DMatrix::zeros(n + m, n + m);
        k.view_mut((0, 0), (n, n)).copy_from(&h);
        for d in 0..n {
            k[(d, d)] += 1e-9;
        }
        k.view_mut((0, n), (n, m)).copy_from(&j.transpose());
        k.view_mut((n, 0), (m, n)).copy_from(&j);
        let mut rhs = DVector::zeros(n + m);
        for d in 0..n {
            rhs[d] = -g[d];
        }
        for d in 0..m {
            rhs[n + d] = -c[d];
        }
        let sol = k.lu().solve(&rhs).ok_or(KktError::Singular(it))?;
        if sol.iter().any(|v| !v.is_finite()) {
            return Err(KktError::NonFinite(it));
        }
        // Scale the step so that no variable moves more than allowed.
        let mut scale: f64 = 1.0;
        for d in 0..n {
            let lim = p.max_step(d);
            if sol[d].abs() * scale > lim {
                scale = lim / sol[d].abs();
            }
        }
        let mut step_norm: f64 = 0.0;
        for d in 0..n {
            x[d] += scale * sol[d];
            step_norm = step_norm.max((scale * sol[d]).abs());
        }
        for d in 0..m {
            lambda[d] =
                if scale == 1.0 { sol[n + d] } else { (1.0 - scale) * lambda[d] + scale * sol[n + d] };
        }
        let residual = c.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if scale == 1.0 && step_norm < opts.step_tol && residual < opts.constraint_tol.max(1e-9) {
            let min_eig = reduced_min_eig(&h, &j);
            return Ok(KktSolution {
                x,
                multipliers: lambda,
                reduced_hessian_min_eig: min_eig,
                iterations: it + 1,
            });
        }
    }
    p.constraints(&x, &mut c);
    Err(KktError::NoConvergence {
        iterations: opts.max_iterations,
        residual: c.iter().fold(0.0f64, |a, v| a.max(v.abs())),
    })
}

/// Smallest eigenvalue of H on the null space of J, via P H P + α (I - P).
fn reduced_min_eig(h: &DMatrix<f64>, j: &DMatrix<f64>) -> f64 {
    let n = h.nrows();
    let m = j.nrows();
    if m >= n {
        return f64::INFINITY;
    }
    let jjt = j * j.transpose();
    let Some(inv) = jjt.try_inverse() else {
        return f64::NAN;
    };
    let proj = DMatrix::identity(n, n) - j.transpose() * inv * j;
    let alpha = 1e6;
    let a = &proj * h * &proj + (DMatrix::identity(n, n) - &proj) * alpha;
    let a = (&a + a.transpose()) * 0.5;
    let eig = SymmetricEigen::new(a);
    eig.eigenvalues.iter().cloned().fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Minimise x² + y² on the circle (x-2)² + y² = 1: solution (1, 0), λ = 1.
    struct Circle;
    impl EqualityProblem for Circle {
        fn dim(&self) -> usize {
            2
        }
        fn n_constraints(&self) -> usize {
            1
        }
        fn energy_gradient(&self, x: &[f64], g: &mut [f64]) {
            g[0] = 2.0 * x[0];
            g[1] = 2.0 * x[1];
        }
        fn energy_hessian(&self, _x: &[f64], h: &mut DMatrix<f64>) {
            h.fill(0.0);
            h[(0, 0)] = 2.0;
            h[(1, 1)] = 2.0;
        }
        fn constraints(&self, x: &[f64], c: &mut [f64]) {
            c[0] = (x[0] - 2.0).powi(2) + x[1] * x[1] - 1.0;
        }
        fn max_step(&self, _i: usize) -> f64 {
            0.5
        }
    }

    #[test]
    fn circle_minimum_and_multiplier() {
        let s = solve(&Circle, &[1.5, 0.6], None, &KktOptions::default()).unwrap();
        assert!((s.x[0] - 1.0).abs() < 1e-8 && s.x[1].abs() < 1e-8, "{:?}", s.x);
        // ∇E + λ∇c = 0 at (1,0): 2 + λ(-2) = 0.
        assert!((s.multipliers[0] - 1.0).abs() < 1e-6);
        assert!(s.reduced_hessian_min_eig > 0.0);
    }

    #[test]
    fn circle_maximum_is_not_a_minimum() {
        // Started near (3, 0), Newton converges to the constrained maximum.
        let s = solve(&Circle, &[2.9, 0.05], None, &KktOptions::default()).unwrap();
        assert!((s.x[0] - 3.0).abs() < 1e-8);
        assert!(s.reduced_hessian_min_eig < 0.0);
    }
}
