//! Time-parameterised moves between two postures within the joints' velocity limits.
//!
//! A [`Trajectory`] is a synchronised straight line in joint space: every joint starts and
//! arrives together, and the duration is set by the joint that needs longest at its maximum
//! speed, so no joint exceeds its limit. Sampled at a control period it gives the postures to
//! command, the last one exactly the goal.

use super::posture::{HandPosture, N_JOINTS};

/// A move from `from` to `to` at the speed limits `max_speed_rad_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub from: HandPosture,
    pub to: HandPosture,
    /// Duration of the move (s); 0 when `from == to`.
    pub duration_s: f64,
}

impl Trajectory {
    /// The fastest synchronised move within the speed limits (non-positive limits are treated
    /// as 1e-6 rad/s so that a bad limit cannot give an instantaneous jump).
    pub fn new(from: HandPosture, to: HandPosture, max_speed_rad_s: &[f64; N_JOINTS]) -> Self {
        let duration_s = (0..N_JOINTS)
            .map(|i| (to.q_rad[i] - from.q_rad[i]).abs() / max_speed_rad_s[i].max(1e-6))
            .fold(0.0, f64::max);
        Self { from, to, duration_s }
    }

    /// The posture at time `t_s` after the start (clamped to the move's ends).
    pub fn at(&self, t_s: f64) -> HandPosture {
        if self.duration_s <= 0.0 || t_s >= self.duration_s {
            return self.to;
        }
        self.from.lerp(&self.to, (t_s / self.duration_s).max(0.0))
    }

    /// Number of control periods the move takes.
    pub fn steps(&self, period_s: f64) -> usize {
        (self.duration_s / period_s).ceil() as usize
    }

    /// The postures to command at each control period: at `period_s`, `2 period_s`, ...;
    /// the last one is `to`. Empty for a zero-length move.
    pub fn samples(&self, period_s: f64) -> Vec<HandPosture> {
        (1..=self.steps(period_s)).map(|k| self.at(k as f64 * period_s)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_respect_speed_and_end_at_goal() {
        let a = HandPosture::ZERO;
        let mut b = HandPosture::ZERO;
        b.q_rad[3] = 1.2;
        b.q_rad[20] = -0.4;
        let speeds = [2.0; N_JOINTS];
        let t = Trajectory::new(a, b, &speeds);
        assert!((t.duration_s - 0.6).abs() < 1e-12);
        let s = t.samples(0.01);
        assert_eq!(s.len(), 60);
        assert_eq!(*s.last().unwrap(), b);
        let mut prev = a;
        for p in &s {
            assert!(p.max_abs_diff(&prev) <= 2.0 * 0.01 + 1e-12);
            prev = *p;
        }
    }
}
