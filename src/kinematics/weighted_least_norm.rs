//! Chan & Dubey's weighted least-norm joint-limit avoidance (IEEE T-RA 11(2), 1995).
//!
//! The performance criterion `H(q) = sum_i (qmax_i - qmin_i)^2 / (4 (qmax_i - q_i)(q_i - qmin_i))`
//! is 1 per joint at the middle of the range and grows without bound at a limit. Each joint's
//! weight is `w_i = 1 + |dH/dq_i|` while `|dH/dq_i|` grows (the joint moves towards a limit)
//! and 1 otherwise, so a joint is slowed only on its way into a limit, never out of it.
//! The IK step is `qdot = W^-1/2 (J W^-1/2)^+ xdot`.

use super::robot_model::JointLimits;

/// `dH/dq_i` for one joint; 0 for a joint without finite limits.
#[inline]
pub fn criterion_gradient(q: f64, limits: &JointLimits) -> f64 {
    if !limits.is_bounded() {
        return 0.0;
    }
    let (lo, hi) = (limits.lower, limits.upper);
    let range = hi - lo;
    // Clamp inside the open interval so the gradient stays finite at the limit.
    let eps = 1e-9 * range.max(1e-9);
    let q = q.clamp(lo + eps, hi - eps);
    let (a, b) = (hi - q, q - lo);
    range * range * (2.0 * q - hi - lo) / (4.0 * a * a * b * b)
}

/// `H(q) / n`: 1 at the middle of every range, growing towards the limits.
pub fn criterion(q: &[f64], limits: &[JointLimits]) -> f64 {
    let mut h = 0.0;
    let mut n = 0;
    for (&qi, l) in q.iter().zip(limits) {
        if l.is_bounded() {
            let (a, b) = (l.upper - qi, qi - l.lower);
            let r = l.upper - l.lower;
            h += if a > 0.0 && b > 0.0 { r * r / (4.0 * a * b) } else { f64::INFINITY };
            n += 1;
        }
    }
    if n == 0 {
        1.0
    } else {
        h / n as f64
    }
}

/// Joint weights of the weighted least-norm method, with the previous `|dH/dq|` kept between
/// calls (preallocated; no allocation per step).
#[derive(Debug, Clone)]
pub struct LimitWeights {
    prev_abs_grad: Vec<f64>,
    pub weights: Vec<f64>,
}

impl LimitWeights {
    pub fn new(dof: usize) -> Self {
        Self { prev_abs_grad: vec![0.0; dof], weights: vec![1.0; dof] }
    }

    /// Forget the history (a new attempt from a new seed).
    pub fn reset(&mut self, q: &[f64], limits: &[JointLimits]) {
        for i in 0..q.len() {
            self.prev_abs_grad[i] = criterion_gradient(q[i], &limits[i]).abs();
        }
    }

    /// Updates `weights` for configuration `q`.
    pub fn update(&mut self, q: &[f64], limits: &[JointLimits]) {
        for i in 0..q.len() {
            let g = criterion_gradient(q[i], &limits[i]).abs();
            self.weights[i] = if g > self.prev_abs_grad[i] { 1.0 + g } else { 1.0 };
            self.prev_abs_grad[i] = g;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_matches_finite_difference_of_criterion() {
        let l = JointLimits { lower: -1.0, upper: 2.0 };
        for &q in &[-0.9, -0.2, 0.5, 1.3, 1.95] {
            let h = |x: f64| criterion(&[x], &[l]);
            let d = 1e-6;
            let fd = (h(q + d) - h(q - d)) / (2.0 * d);
            let g = criterion_gradient(q, &l);
            assert!((fd - g).abs() <= 1e-4 * g.abs().max(1.0), "q {q}: fd {fd} vs {g}");
        }
        assert_eq!(criterion_gradient(0.5, &l), 0.0);
    }

    #[test]
    fn weight_grows_only_towards_a_limit() {
        let l = [JointLimits { lower: -1.0, upper: 1.0 }];
        let mut w = LimitWeights::new(1);
        w.reset(&[0.5], &l);
        w.update(&[0.8], &l);
        assert!(w.weights[0] > 1.5);
        w.update(&[0.6], &l);
        assert_eq!(w.weights[0], 1.0);
    }
}
