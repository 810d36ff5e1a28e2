//! A Shadow hand posture: 24 joint angles (rad) in the canonical order and the J1/J2 tendon
//! coupling of [`crate::kinematics::shadow_hand`], which the simulator uses too.

use crate::kinematics::JointLimits;
use serde::{Deserialize, Serialize};

pub use crate::kinematics::shadow_hand::{joint_index, COUPLED, JOINT_NAMES, N_JOINTS};

/// 24 joint angles (rad) in the canonical order. Plain data: use [`HandPosture::clamped`] to
/// bring one into the limits and the coupling before commanding it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HandPosture {
    pub q_rad: [f64; N_JOINTS],
}

impl Default for HandPosture {
    fn default() -> Self {
        Self::ZERO
    }
}

impl HandPosture {
    /// All joints at zero: the flat, open hand.
    pub const ZERO: Self = Self { q_rad: [0.0; N_JOINTS] };

    pub fn new(q_rad: [f64; N_JOINTS]) -> Self {
        Self { q_rad }
    }

    /// From a slice of 24 values; `None` for another length.
    pub fn from_slice(q_rad: &[f64]) -> Option<Self> {
        let q: [f64; N_JOINTS] = q_rad.try_into().ok()?;
        Some(Self { q_rad: q })
    }

    /// The angle of a named joint.
    pub fn get(&self, name: &str) -> Option<f64> {
        joint_index(name).map(|i| self.q_rad[i])
    }

    /// Sets a named joint; false for an unknown name.
    pub fn set(&mut self, name: &str, value_rad: f64) -> bool {
        match joint_index(name) {
            Some(i) => {
                self.q_rad[i] = value_rad;
                true
            }
            None => false,
        }
    }

    /// Applies the J1 <= J2 coupling (see the module docs).
    pub fn coupled(mut self) -> Self {
        crate::kinematics::shadow_hand::couple(&mut self.q_rad);
        self
    }

    /// Clamps every joint into `limits` (canonical order) and applies the coupling. J1 and
    /// J2 share their limits on the Shadow hand, so the result is inside both.
    pub fn clamped(mut self, limits: &[JointLimits; N_JOINTS]) -> Self {
        for (q, l) in self.q_rad.iter_mut().zip(limits) {
            *q = if q.is_nan() { l.lower.max(0.0).min(l.upper) } else { q.clamp(l.lower, l.upper) };
        }
        self.coupled()
    }

    /// True when within `limits` (with `tol_rad` slack) and J1 <= J2 for every coupled pair.
    pub fn is_valid(&self, limits: &[JointLimits; N_JOINTS], tol_rad: f64) -> bool {
        let in_limits = self
            .q_rad
            .iter()
            .zip(limits)
            .all(|(q, l)| q.is_finite() && *q >= l.lower - tol_rad && *q <= l.upper + tol_rad);
        in_limits && COUPLED.iter().all(|&(j2, j1)| self.q_rad[j1] <= self.q_rad[j2] + tol_rad)
    }

    /// `self + s (other - self)`, joint by joint.
    pub fn lerp(&self, other: &Self, s: f64) -> Self {
        let mut q = self.q_rad;
        for (a, b) in q.iter_mut().zip(&other.q_rad) {
            *a += s * (b - *a);
        }
        Self { q_rad: q }
    }

    /// A cyclic sequence of postures resampled at `m` equally spaced phases of its own sample
    /// index (periodic linear interpolation: the last posture runs into the first).
    pub fn resample_cycle(postures: &[Self], m: usize) -> Vec<Self> {
        let n = postures.len();
        (0..m)
            .map(|k| {
                let u = k as f64 / m as f64 * n as f64;
                let i = u.floor() as usize % n;
                postures[i].lerp(&postures[(i + 1) % n], u - u.floor())
            })
            .collect()
    }

    /// Largest absolute joint difference (rad).
    pub fn max_abs_diff(&self, other: &Self) -> f64 {
        self.q_rad.iter().zip(&other.q_rad).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
    }

    /// The posture in degrees (for files and people).
    pub fn to_degrees(&self) -> [f64; N_JOINTS] {
        self.q_rad.map(f64::to_degrees)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_coupling() {
        assert_eq!(joint_index("FFJ3"), Some(3));
        assert_eq!(joint_index("rh_THJ1"), Some(23));
        assert_eq!(joint_index("XFJ3"), None);
        let mut p = HandPosture::ZERO;
        p.set("FFJ2", 0.2);
        p.set("FFJ1", 0.8);
        p.set("MFJ2", 0.9);
        p.set("MFJ1", 0.3);
        let c = p.coupled();
        assert!((c.q_rad[4] - 0.5).abs() < 1e-12 && (c.q_rad[5] - 0.5).abs() < 1e-12);
        assert_eq!((c.q_rad[8], c.q_rad[9]), (0.9, 0.3));
    }
}
