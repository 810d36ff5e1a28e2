//! Inverse kinematics for (redundant) serial chains: damped, weighted least squares with
//! Chan-Dubey weighted-least-norm joint-limit avoidance, null-space objectives, step limits
//! and random restarts inside a time budget.
//!
//! One iteration: FK + Jacobian; task error `e` (3, 5 or 6 rows, base frame); joint weights
//! `W` ([`LimitWeights`]); `Jw = J W^-1/2`; damping `lambda^2 = lambda_max^2 (1 - (s/eps)^2)`
//! when the smallest singular value `s` of `Jw` is below `eps` (KDL's weighted DLS);
//! `dq = W^-1/2 Jw^T (Jw Jw^T + lambda^2 I)^-1 e` plus the projection of the null-space
//! objective's gradient; the task error and the joint step are clamped; `q` is clamped to the
//! limits. Buffers are owned by the solver, so iterations do not allocate.

use std::time::Duration;

use super::budget_clock::{BudgetClock, Stopwatch};

use nalgebra::{Cholesky, Isometry3, Matrix3, Matrix6, Unit, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::chain::{ChainWorkspace, SerialChain};
use super::error::KinematicsError;
use super::frame::Frame;
use super::robot_model::{JointKind, JointLimits};
use super::weighted_least_norm::LimitWeights;

/// What the tip should reach, in the chain's base frame.
#[derive(Debug, Clone, PartialEq)]
pub enum IkTarget {
    /// Full 6-D pose `base_from_tip`.
    Pose(Isometry3<f64>),
    /// Tip origin only (metres).
    Position(Vector3<f64>),
    /// A pose whose rotation about `tip_axis` (a unit axis in the tip frame) is free: only the
    /// position and the direction of that axis are constrained (a rotationally symmetric object).
    FreeAxis { base_from_tip: Isometry3<f64>, tip_axis: Unit<Vector3<f64>> },
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IkStatus {
    /// Within tolerance and within the joint limits.
    Converged,
    /// No joint configuration reaches the target (beyond reach, or every attempt ended in
    /// the same non-zero minimum).
    Unreachable,
    /// The time budget ran out first.
    Timeout,
    /// The target is reachable only outside the joint limits.
    Limits,
}

/// Result of a solve. `q` is the best configuration found (within the limits).
#[derive(Debug, Clone, serde::Serialize)]
pub struct IkResult {
    pub status: IkStatus,
    pub q: Vec<f64>,
    /// Norm of the position error (m) and angle of the rotation error (rad) of `q`.
    pub position_error_m: f64,
    pub rotation_error_rad: f64,
    /// Largest absolute component of the task error (m or rad): what the tolerance bounds.
    pub max_component_error: f64,
    pub iterations: usize,
    pub restarts: usize,
    pub elapsed_us: f64,
}

/// Null-space objectives, weighted against each other; they act only in the chain's redundancy.
#[derive(Debug, Clone, PartialEq)]
pub enum NullSpaceObjective {
    /// Pull towards a rest posture, each joint scaled by its range.
    RestPosture { q_rest: Vec<f64>, gain: f64 },
    /// Pull the frame of chain variable `var`'s joint (e.g. the elbow) towards a point.
    JointPosition { var: usize, base_point_m: Vector3<f64>, gain: f64 },
}

/// Tuning of the solver. Defaults suit 6-7 DOF arms of about a metre.
#[derive(Debug, Clone, PartialEq)]
pub struct IkConfig {
    /// Per-component tolerance on x, y, z (m) and the rotation vector (rad), as in TRAC-IK.
    pub tolerance: f64,
    pub timeout: Duration,
    /// Iterations of one attempt before a random restart.
    pub max_iterations: usize,
    /// Attempts after the first (random seeds within the limits); `usize::MAX`: until timeout.
    pub max_restarts: usize,
    /// Largest joint step per iteration (rad or m).
    pub max_joint_step: f64,
    /// Largest task error used in one step (m, rad): keeps far targets from overshooting.
    pub max_linear_step_m: f64,
    pub max_angular_step_rad: f64,
    /// KDL's damping: lambda_max and the singular-value threshold eps.
    pub lambda_max: f64,
    pub sigma_eps: f64,
    pub joint_limit_avoidance: bool,
    pub null_space: Vec<NullSpaceObjective>,
    /// Seed of the RNG for the restarts (deterministic).
    pub seed: u64,
    /// What the timeout measures: wall time (as TRAC-IK) or this thread's CPU time (so that
    /// a benchmark on a shared machine is not failed by the scheduler).
    pub clock: BudgetClock,
}

impl Default for IkConfig {
    fn default() -> Self {
        Self {
            tolerance: 1e-5,
            timeout: Duration::from_millis(5),
            max_iterations: 60,
            max_restarts: usize::MAX,
            max_joint_step: 0.5,
            max_linear_step_m: 0.2,
            max_angular_step_rad: 0.6,
            // Light damping: the TRAC-IK protocol puts many targets at the elbow's full
            // stretch, where heavier damping (e.g. 0.05 / 0.02) stalls convergence to 1e-5.
            lambda_max: 0.001,
            sigma_eps: 0.0003,
            joint_limit_avoidance: true,
            null_space: Vec::new(),
            seed: 0,
            clock: BudgetClock::Wall,
        }
    }
}

/// The scalar tuning of [`IkConfig`], copied out so the solver can borrow itself mutably.
#[derive(Debug, Clone, Copy)]
struct Tuning {
    tolerance: f64,
    timeout: Duration,
    max_iterations: usize,
    max_joint_step: f64,
    max_linear_step_m: f64,
    max_angular_step_rad: f64,
    lambda_max: f64,
    sigma_eps: f64,
    joint_limit_avoidance: bool,
}

impl IkConfig {
    fn clone_tuning(&self) -> Tuning {
        Tuning {
            tolerance: self.tolerance,
            timeout: self.timeout,
            max_iterations: self.max_iterations,
            max_joint_step: self.max_joint_step,
            max_linear_step_m: self.max_linear_step_m,
            max_angular_step_rad: self.max_angular_step_rad,
            lambda_max: self.lambda_max,
            sigma_eps: self.sigma_eps,
            joint_limit_avoidance: self.joint_limit_avoidance,
        }
    }
}

/// A reusable solver for one chain (owns its buffers and RNG).
pub struct IkSolver {
    chain: SerialChain,
    pub config: IkConfig,
    ws: ChainWorkspace,
    weights: LimitWeights,
    q: Vec<f64>,
    dq: Vec<f64>,
    zw: Vec<f64>,
    best_q: Vec<f64>,
    /// Task Jacobian rows, weighted: one 6-array per variable, `m` rows used.
    jw: Vec<[f64; 6]>,
    inv_sqrt_w: Vec<f64>,
    /// Limits as the weighted least norm sees them: a revolute joint whose range spans a
    /// full turn has every angle inside its range (modulo 2 pi), so it gets no weight.
    wln_limits: Vec<JointLimits>,
    rng: ChaCha8Rng,
    /// Upper bound on |tip - first joint origin| (m), if the chain has no prismatic joint.
    reach_m: Option<f64>,
    first_joint_m: Vector3<f64>,
}

/// ChaCha stream of the restart RNG (callers use stream 0).
const RESTART_STREAM: u64 = 0x1d_5eed;

/// Iterations without a 0.1% error reduction before an attempt is abandoned.
const STALL_ITERATIONS: usize = 8;

/// Task error and its rows for one configuration.
struct TaskError {
    rows: usize,
    e: Vector6<f64>,
    /// For the rotational part: maps base-frame angular velocity to the error rows used.
    ang_rows: [Vector3<f64>; 3],
    position_m: f64,
    rotation_rad: f64,
    max_component: f64,
}

fn rotation_vector(m: &Matrix3<f64>) -> Vector3<f64> {
    Frame::log_rotation(m)
}

impl IkSolver {
    pub fn new(chain: SerialChain, config: IkConfig) -> Self {
        let n = chain.dof();
        let rng = Self::restart_rng(config.seed);
        let (reach_m, first_joint_m) = Self::reach_bound(&chain);
        let wln_limits = Self::wln_limits(&chain);
        Self {
            wln_limits,
            ws: chain.workspace(),
            weights: LimitWeights::new(n),
            q: vec![0.0; n],
            dq: vec![0.0; n],
            zw: vec![0.0; n],
            best_q: vec![0.0; n],
            jw: vec![[0.0; 6]; n],
            inv_sqrt_w: vec![1.0; n],
            rng,
            reach_m,
            first_joint_m,
            chain,
            config,
        }
    }

    pub fn chain(&self) -> &SerialChain {
        &self.chain
    }

    fn wln_limits(chain: &SerialChain) -> Vec<JointLimits> {
        chain
            .limits()
            .iter()
            .zip(chain.joint_kinds())
            .map(|(l, k)| {
                if *k == JointKind::Revolute && l.upper - l.lower >= std::f64::consts::TAU {
                    JointLimits::UNLIMITED
                } else {
                    *l
                }
            })
            .collect()
    }

    /// Reseeds the restart RNG.
    pub fn reseed(&mut self, seed: u64) {
        self.rng = Self::restart_rng(seed);
    }

    /// The restarts draw from their own ChaCha stream, so a caller that samples targets with
    /// the same seed (as the benchmark does) never gets its own samples back as restarts.
    fn restart_rng(seed: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(RESTART_STREAM);
        rng
    }

    /// The distance between the first joint's origin and the tip is at most the sum of the
    /// distances between successive joint origins (each is rigid); sampled from the Jacobian
    /// points at q = 0, which is exact because those distances do not depend on q.
    fn reach_bound(chain: &SerialChain) -> (Option<f64>, Vector3<f64>) {
        use super::robot_model::JointKind;
        if chain.joint_kinds().contains(&JointKind::Prismatic) {
            return (None, Vector3::zeros());
        }
        let n = chain.dof();
        let q = vec![0.0; n];
        let mut pts: Vec<Vector3<f64>> = (0..n).map(|v| chain.joint_frame(&q, v).pos).collect();
        pts.push(chain.fk_frame(&q).pos);
        let reach = pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>();
        (Some(reach), pts[0])
    }

    fn task_error(target: &IkTarget, tip: &Frame) -> TaskError {
        let mut e = Vector6::zeros();
        let mut ang_rows = [Vector3::x(), Vector3::y(), Vector3::z()];
        let (rows, position_m, rotation_rad);
        match target {
            IkTarget::Position(p) => {
                let d = p - tip.pos;
                e.fixed_rows_mut::<3>(0).copy_from(&d);
                rows = 3;
                position_m = d.norm();
                rotation_rad = 0.0;
            }
            IkTarget::Pose(t) => {
                let d = t.translation.vector - tip.pos;
                let r_t = t.rotation.to_rotation_matrix();
                let w = rotation_vector(&(r_t.matrix() * tip.rot.transpose()));
                e.fixed_rows_mut::<3>(0).copy_from(&d);
                e.fixed_rows_mut::<3>(3).copy_from(&w);
                rows = 6;
                position_m = d.norm();
                rotation_rad = w.norm();
            }
            IkTarget::FreeAxis { base_from_tip, tip_axis } => {
                let d = base_from_tip.translation.vector - tip.pos;
                let a = tip.rot * tip_axis.into_inner();
                let b = base_from_tip.rotation * tip_axis.into_inner();
                let c = a.cross(&b);
                let angle = c.norm().atan2(a.dot(&b));
                let w = if c.norm() > 1e-300 {
                    c * (angle / c.norm())
                } else if a.dot(&b) < 0.0 {
                    // Opposite: any axis perpendicular to a.
                    a.cross(&Vector3::x())
                        .try_normalize(1e-9)
                        .unwrap_or_else(|| a.cross(&Vector3::y()).normalize())
                        * angle
                } else {
                    Vector3::zeros()
                };
                // Two directions perpendicular to the current axis: rotation about a is free.
                let u = a
                    .cross(&Vector3::x())
                    .try_normalize(1e-6)
                    .unwrap_or_else(|| a.cross(&Vector3::y()).normalize());
                let v = a.cross(&u);
                ang_rows = [u, v, a];
                e.fixed_rows_mut::<3>(0).copy_from(&d);
                e[3] = u.dot(&w);
                e[4] = v.dot(&w);
                rows = 5;
                position_m = d.norm();
                rotation_rad = angle;
            }
        }
        let max_component =
            e.iter().fold(0.0f64, |m, x| if x.is_nan() { f64::INFINITY } else { m.max(x.abs()) });
        TaskError { rows, e, ang_rows, position_m, rotation_rad, max_component }
    }

    fn random_configuration(&mut self) {
        for (qi, l) in self.q.iter_mut().zip(self.chain.limits()) {
            let (a, b) = l.sampling_range();
            *qi = if b > a { self.rng.gen_range(a..=b) } else { a };
        }
    }

    /// Solves from `seed_q`, restarting from random configurations until converged, the
    /// restarts are used up or the time budget is spent.
    pub fn solve(&mut self, target: &IkTarget, seed_q: &[f64]) -> Result<IkResult, KinematicsError> {
        self.chain.check_dof(seed_q.len())?;
        let start = Stopwatch::start(self.config.clock);
        Self::check_target(target)?;
        let tol = self.config.tolerance;

        if let (Some(reach), Some(p)) = (self.reach_m, Self::target_position(target)) {
            if (p - self.first_joint_m).norm() > reach + tol {
                let tip = self.chain.fk_frame(seed_q);
                let err = Self::task_error(target, &tip);
                return Ok(self.result(IkStatus::Unreachable, seed_q.to_vec(), &err, 0, 0, start));
            }
        }

        self.q.copy_from_slice(seed_q);
        for (qi, l) in self.q.iter_mut().zip(self.chain.limits()) {
            *qi = qi.clamp(l.lower, l.upper);
        }
        let mut best_err = f64::INFINITY;
        let mut iterations = 0;
        let mut restarts = 0;
        let mut stalled_residuals: Vec<f64> = Vec::new();
        loop {
            let (ok, err, attempt_best) = self.attempt(target, start, &mut iterations);
            if attempt_best.0 < best_err {
                best_err = attempt_best.0;
                self.best_q.copy_from_slice(&self.q);
            }
            if ok {
                let q = self.q.clone();
                return Ok(self.result(IkStatus::Converged, q, &err, iterations, restarts, start));
            }
            stalled_residuals.push(attempt_best.0);
            if start.elapsed() >= self.config.timeout || restarts >= self.config.max_restarts {
                break;
            }
            restarts += 1;
            self.random_configuration();
        }
        // Classify the failure: reachable without limits -> Limits; the same minimum from
        // every attempt -> Unreachable; else Timeout.
        let status = if self.reachable_without_limits(target) {
            IkStatus::Limits
        } else if stalled_residuals.len() >= 3 && {
            let lo = stalled_residuals.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = stalled_residuals.iter().cloned().fold(0.0, f64::max);
            lo > tol && hi <= 1.5 * lo + 1e-6
        } {
            IkStatus::Unreachable
        } else {
            IkStatus::Timeout
        };
        let q = self.best_q.clone();
        let tip = self.chain.fk_frame(&q);
        let err = Self::task_error(target, &tip);
        Ok(self.result(status, q, &err, iterations, restarts, start))
    }

    fn check_target(target: &IkTarget) -> Result<(), KinematicsError> {
        let finite = match target {
            IkTarget::Pose(t) => {
                t.translation.vector.iter().chain(t.rotation.coords.iter()).all(|v| v.is_finite())
            }
            IkTarget::Position(p) => p.iter().all(|v| v.is_finite()),
            IkTarget::FreeAxis { base_from_tip, tip_axis } => base_from_tip
                .translation
                .vector
                .iter()
                .chain(base_from_tip.rotation.coords.iter())
                .chain(tip_axis.iter())
                .all(|v| v.is_finite()),
        };
        if finite {
            Ok(())
        } else {
            Err(KinematicsError::InvalidTarget("the target has a NaN or infinite value".into()))
        }
    }

    fn target_position(target: &IkTarget) -> Option<Vector3<f64>> {
        match target {
            IkTarget::Pose(t) => Some(t.translation.vector),
            IkTarget::Position(p) => Some(*p),
            IkTarget::FreeAxis { base_from_tip, .. } => Some(base_from_tip.translation.vector),
        }
    }

    fn result(
        &self,
        status: IkStatus,
        q: Vec<f64>,
        err: &TaskError,
        iterations: usize,
        restarts: usize,
        start: Stopwatch,
    ) -> IkResult {
        IkResult {
            status,
            q,
            position_error_m: err.position_m,
            rotation_error_rad: err.rotation_rad,
            max_component_error: err.max_component,
            iterations,
            restarts,
            elapsed_us: start.elapsed().as_secs_f64() * 1e6,
        }
    }

    /// A short unconstrained attempt from the best configuration: does the target need the
    /// joints outside their limits?
    fn reachable_without_limits(&mut self, target: &IkTarget) -> bool {
        self.q.copy_from_slice(&self.best_q);
        let saved = self.config.clone();
        self.config.joint_limit_avoidance = false;
        self.config.null_space.clear();
        let mut it = 0;
        let far = Stopwatch::start(self.config.clock);
        let limits = self.chain.limits().to_vec();
        let mut free = self.chain.clone();
        let unl: Vec<_> = limits.iter().map(|_| JointLimits::UNLIMITED).collect();
        let _ = free.set_limits(&unl);
        std::mem::swap(&mut self.chain, &mut free);
        let saved_wln = std::mem::replace(&mut self.wln_limits, unl.clone());
        self.config.timeout = Duration::from_millis(2);
        let (ok, _, _) = self.attempt(target, far, &mut it);
        std::mem::swap(&mut self.chain, &mut free);
        self.wln_limits = saved_wln;
        self.config = saved;
        let within = self.q.iter().zip(&limits).all(|(q, l)| l.contains(*q));
        ok && !within
    }

    /// One attempt from `self.q`. Returns (converged, final error, (best max-component error,
    /// its position error, its rotation error)); on return `self.q` holds the attempt's best.
    fn attempt(
        &mut self,
        target: &IkTarget,
        start: Stopwatch,
        iterations: &mut usize,
    ) -> (bool, TaskError, (f64, f64, f64)) {
        let n = self.chain.dof();
        let cfg = self.config.clone_tuning();
        self.weights.reset(&self.q, &self.wln_limits);
        let mut best = (f64::INFINITY, 0.0, 0.0);
        let mut best_norm = f64::INFINITY;
        let mut since_improvement = 0;
        let mut q_best_local = [0.0f64; 32];
        let keep_local = n <= 32;
        let mut last_err = None;
        for it in 0..cfg.max_iterations {
            *iterations += 1;
            let tip = self.chain.fk_jacobian(&self.q, &mut self.ws);
            let err = Self::task_error(target, &tip);
            if err.max_component <= cfg.tolerance {
                let b = (err.max_component, err.position_m, err.rotation_rad);
                return (true, err, b);
            }
            let norm = err.e.norm();
            if norm < best_norm * (1.0 - 1e-3) {
                since_improvement = 0;
            } else {
                since_improvement += 1;
            }
            if norm < best_norm {
                best_norm = norm;
                best = (err.max_component, err.position_m, err.rotation_rad);
                if keep_local {
                    q_best_local[..n].copy_from_slice(&self.q);
                }
            }
            if since_improvement > STALL_ITERATIONS || (it % 4 == 3 && start.elapsed() >= cfg.timeout) {
                last_err = Some(err);
                break;
            }
            self.step(&err);
            last_err = Some(err);
        }
        if keep_local && best_norm.is_finite() {
            self.q.copy_from_slice(&q_best_local[..n]);
        }
        let err = last_err.unwrap_or_else(|| {
            let tip = self.chain.fk_frame(&self.q);
            Self::task_error(target, &tip)
        });
        (false, err, best)
    }

    /// One damped weighted least-squares step with null-space objectives, applied to `self.q`.
    /// A joint sitting at a limit whose step points outwards is taken out of the solve (its
    /// column zeroed) and the step recomputed, so the others make up for it instead of the
    /// clamp silently eating part of the step.
    fn step(&mut self, err: &TaskError) {
        let n = self.chain.dof();
        let cfg = self.config.clone_tuning();
        let m = err.rows;
        if cfg.joint_limit_avoidance {
            self.weights.update(&self.q, &self.wln_limits);
        }
        for i in 0..n {
            let w = if cfg.joint_limit_avoidance { self.weights.weights[i] } else { 1.0 };
            self.inv_sqrt_w[i] = 1.0 / w.sqrt();
        }
        // Clamp the task error so one step stays local.
        let mut e = err.e;
        let lin = e.fixed_rows::<3>(0).norm();
        if lin > cfg.max_linear_step_m {
            let s = cfg.max_linear_step_m / lin;
            for k in 0..3 {
                e[k] *= s;
            }
        }
        if m > 3 {
            let ang = e.rows(3, m - 3).norm();
            if ang > cfg.max_angular_step_rad {
                let s = cfg.max_angular_step_rad / ang;
                for k in 3..m {
                    e[k] *= s;
                }
            }
        }
        for k in m..6 {
            e[k] = 0.0;
        }
        for _pass in 0..3 {
            let Some(chol) = self.factor(err, m, &cfg) else {
                return;
            };
            let y = chol.solve(&e);
            for i in 0..n {
                let col = &self.jw[i];
                let mut s = 0.0;
                for r in 0..m {
                    s += col[r] * y[r];
                }
                self.dq[i] = s * self.inv_sqrt_w[i];
            }
            if !self.config.null_space.is_empty() && n > m {
                self.null_space_step(&chol, m);
            }
            let mut locked_more = false;
            for (i, l) in self.chain.limits().iter().enumerate() {
                let at_upper = self.q[i] >= l.upper && self.dq[i] > 0.0;
                let at_lower = self.q[i] <= l.lower && self.dq[i] < 0.0;
                if (at_upper || at_lower) && self.inv_sqrt_w[i] != 0.0 {
                    self.inv_sqrt_w[i] = 0.0;
                    self.dq[i] = 0.0;
                    locked_more = true;
                }
            }
            if !locked_more {
                break;
            }
        }
        let mut max = 0.0f64;
        for d in &self.dq {
            max = max.max(d.abs());
        }
        let s = if max > cfg.max_joint_step { cfg.max_joint_step / max } else { 1.0 };
        for (i, l) in self.chain.limits().iter().enumerate() {
            let next = self.q[i] + s * self.dq[i];
            self.q[i] = if self.chain.joint_kinds()[i] == JointKind::Revolute {
                project_revolute(next, l.lower, l.upper)
            } else {
                next.clamp(l.lower, l.upper)
            };
        }
    }

    /// Fills `jw` from the Jacobian, the task rows and `inv_sqrt_w`, and factors
    /// `Jw Jw^T + lambda^2 I` with KDL's damping.
    fn factor(&mut self, err: &TaskError, m: usize, cfg: &Tuning) -> Option<Cholesky<f64, nalgebra::U6>> {
        for i in 0..self.chain.dof() {
            let c = &self.ws.jacobian[i];
            let s = self.inv_sqrt_w[i];
            let mut row = [0.0; 6];
            row[0] = c[0] * s;
            row[1] = c[1] * s;
            row[2] = c[2] * s;
            if m > 3 {
                let wv = Vector3::new(c[3], c[4], c[5]);
                for k in 0..m - 3 {
                    row[3 + k] = err.ang_rows[k].dot(&wv) * s;
                }
            }
            self.jw[i] = row;
        }
        // A0 = Jw Jw^T (m x m), padded with a large diagonal so unused rows never matter.
        let mut a0 = Matrix6::<f64>::zeros();
        for col in &self.jw {
            for r in 0..m {
                for c in r..m {
                    a0[(r, c)] += col[r] * col[c];
                }
            }
        }
        for r in 0..6 {
            for c in 0..r {
                a0[(r, c)] = a0[(c, r)];
            }
        }
        let scale = a0.trace().max(1.0);
        for r in m..6 {
            a0[(r, r)] = 1e6 * scale;
        }
        let sigma_min = Self::smallest_singular_value(&a0);
        let lambda2 = if sigma_min < cfg.sigma_eps {
            let r = sigma_min / cfg.sigma_eps;
            cfg.lambda_max * cfg.lambda_max * (1.0 - r * r)
        } else {
            0.0
        };
        let mut a = a0;
        for r in 0..m {
            a[(r, r)] += lambda2.max(1e-12);
        }
        Cholesky::new(a)
    }

    /// Adds `W^-1/2 (I - Jw^T A^-1 Jw) W^-1/2 z` to `dq`, `z` the descent direction of the
    /// null-space objectives.
    fn null_space_step(&mut self, chol: &Cholesky<f64, nalgebra::U6>, m: usize) {
        let n = self.chain.dof();
        for z in self.zw.iter_mut() {
            *z = 0.0;
        }
        for obj in &self.config.null_space {
            match obj {
                NullSpaceObjective::RestPosture { q_rest, gain } => {
                    for (i, l) in self.chain.limits().iter().enumerate() {
                        let (a, b) = l.sampling_range();
                        let r = (b - a).max(1e-6);
                        self.zw[i] -=
                            gain * (self.q[i] - q_rest.get(i).copied().unwrap_or(0.0)) / (r * r) * 4.0;
                    }
                }
                NullSpaceObjective::JointPosition { var, base_point_m, gain } => {
                    // Gradient of 1/2 |p_var - target|^2 through the Jacobian of that joint
                    // frame: columns of the joints before it.
                    let f = self.chain.joint_frame(&self.q, *var);
                    let d = f.pos - base_point_m;
                    let n_before = *var;
                    // Reuse the tip Jacobian's axes: the position Jacobian of point f.pos is
                    // z_i x (f.pos - p_i), recovered as J_lin_i - z_i x (tip - f.pos).
                    let tip = self.chain.fk_frame(&self.q).pos;
                    for i in 0..n_before.min(n) {
                        let c = &self.ws.jacobian[i];
                        let z = Vector3::new(c[3], c[4], c[5]);
                        let lin = Vector3::new(c[0], c[1], c[2]) - z.cross(&(tip - f.pos));
                        self.zw[i] -= gain * lin.dot(&d);
                    }
                }
            }
        }
        for i in 0..n {
            self.zw[i] *= self.inv_sqrt_w[i];
        }
        let mut t = Vector6::zeros();
        for i in 0..n {
            for r in 0..m {
                t[r] += self.jw[i][r] * self.zw[i];
            }
        }
        let y = chol.solve(&t);
        for i in 0..n {
            let mut s = 0.0;
            for r in 0..m {
                s += self.jw[i][r] * y[r];
            }
            self.dq[i] += (self.zw[i] - s) * self.inv_sqrt_w[i];
        }
    }

    /// Estimate of the smallest singular value of Jw from A0 = Jw Jw^T by inverse iteration.
    fn smallest_singular_value(a0: &Matrix6<f64>) -> f64 {
        let Some(chol) = Cholesky::new(*a0) else {
            return 0.0;
        };
        let mut x = Vector6::from_element(1.0 / 6f64.sqrt());
        let mut lambda = 0.0;
        for _ in 0..6 {
            let y = chol.solve(&x);
            let ny = y.norm();
            if ny.is_nan() || ny <= 0.0 || !ny.is_finite() {
                return 0.0;
            }
            lambda = 1.0 / ny;
            x = y / ny;
        }
        // Rayleigh quotient of the final vector: an upper bound, tight once converged.
        let rq = x.dot(&(a0 * x));
        lambda.min(rq).max(0.0).sqrt()
    }
}

/// Brings a revolute joint value back into `[lo, hi]`: by whole turns if that lands inside
/// (the same physical angle, e.g. for the PA-10's +-255 deg wrist), else to the limit that is
/// angularly nearest. Plain clamping would pin a joint at +177 deg whose solution is at -178.
fn project_revolute(q: f64, lo: f64, hi: f64) -> f64 {
    use std::f64::consts::TAU;
    if q >= lo && q <= hi {
        return q;
    }
    let turns = ((lo - q) / TAU).ceil();
    let wrapped = q + turns * TAU;
    if wrapped <= hi {
        return wrapped;
    }
    let circ = |a: f64| {
        let d = (a - q).rem_euclid(TAU);
        d.min(TAU - d)
    };
    if circ(lo) < circ(hi) {
        lo
    } else {
        hi
    }
}

#[cfg(test)]
mod tests {
    use super::project_revolute;
    use std::f64::consts::PI;

    #[test]
    fn revolute_projection_wraps_or_takes_the_nearest_limit() {
        let (lo, hi) = (-177f64.to_radians(), 177f64.to_radians());
        assert_eq!(project_revolute(0.3, lo, hi), 0.3);
        // 190 deg = -170 deg: inside after one turn.
        assert!((project_revolute(190f64.to_radians(), lo, hi) - (-170f64).to_radians()).abs() < 1e-12);
        // 179 deg is 2 deg from +177 and 4 deg from -177.
        assert_eq!(project_revolute(179f64.to_radians(), lo, hi), hi);
        assert_eq!(project_revolute(182f64.to_radians(), lo, hi), lo);
        let (lo, hi) = (-255f64.to_radians(), 255f64.to_radians());
        assert!((project_revolute(300f64.to_radians(), lo, hi) - (-60f64).to_radians()).abs() < 1e-12);
        assert_eq!(project_revolute(-4.0 * PI, 0.0, 0.5), 0.0);
    }
}
