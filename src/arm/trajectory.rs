//! Joint-space trajectories: a polyline through joint waypoints, timed by one trapezoidal
//! profile of its path parameter, synchronised across the joints.
//!
//! The path parameter `s` is "seconds at full speed": a segment's length is the time its
//! slowest joint needs at its velocity limit (`max_j |dq_j| / v_j`). The profile keeps
//! `ds/dt <= speed_scale` and `|d2s/dt2|` below what every joint's acceleration limit allows on
//! every segment (`a_j * ds_k / |dq_jk|`), so no joint exceeds its velocity or acceleration limit
//! (at waypoints where the polyline turns, the joint velocities change direction with the profile
//! still moving: waypoints of an approach line are close, so the turns are small).
//!
//! A stop decelerates `s` at the profile's deceleration: the arm stays on the path it was
//! checked on, and halts within `ds/dt / d2s_max` seconds.

/// Velocity and acceleration limits per joint (rad/s, rad/s^2).
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimitsRate {
    pub velocity_rad_s: Vec<f64>,
    pub acceleration_rad_s2: Vec<f64>,
}

/// Why a trajectory cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    #[error("a path needs at least one waypoint")]
    Empty,
    #[error("waypoint {index} has {found} joints, the arm {expected}")]
    Dof { index: usize, found: usize, expected: usize },
    #[error("waypoint {index} is not finite")]
    NotFinite { index: usize },
    #[error("the velocity and acceleration limits must be positive and finite (joint {joint})")]
    Limits { joint: usize },
    #[error("the speed scale must be in (0, 1], got {0}")]
    Speed(f64),
}

/// A timed joint path.
#[derive(Debug, Clone)]
pub struct Trajectory {
    waypoints: Vec<Vec<f64>>,
    /// Path parameter at each waypoint (`cum[0] = 0`).
    cum: Vec<f64>,
    profile: Profile,
}

/// A trapezoidal (or triangular) profile of `s` from 0 to `length`, starting at rest.
#[derive(Debug, Clone, Copy)]
struct Profile {
    length: f64,
    v: f64,
    a: f64,
    /// Accelerate until `t1`, cruise until `t2`, brake until `t3`.
    t1: f64,
    t2: f64,
    t3: f64,
}

impl Profile {
    fn new(length: f64, v_max: f64, a_max: f64) -> Self {
        if length <= 0.0 {
            return Profile { length: 0.0, v: v_max, a: a_max, t1: 0.0, t2: 0.0, t3: 0.0 };
        }
        let t_acc = v_max / a_max;
        let d_acc = 0.5 * a_max * t_acc * t_acc;
        if 2.0 * d_acc >= length {
            // Triangular: the top speed is never reached.
            let t = (length / a_max).sqrt();
            Profile { length, v: a_max * t, a: a_max, t1: t, t2: t, t3: 2.0 * t }
        } else {
            let cruise = (length - 2.0 * d_acc) / v_max;
            Profile { length, v: v_max, a: a_max, t1: t_acc, t2: t_acc + cruise, t3: 2.0 * t_acc + cruise }
        }
    }

    /// (s, ds/dt) at time `t`.
    fn at(&self, t: f64) -> (f64, f64) {
        let t = t.clamp(0.0, self.t3);
        if t < self.t1 {
            (0.5 * self.a * t * t, self.a * t)
        } else if t < self.t2 {
            (0.5 * self.a * self.t1 * self.t1 + self.v * (t - self.t1), self.v)
        } else {
            let left = self.t3 - t;
            (self.length - 0.5 * self.a * left * left, self.a * left)
        }
    }
}

impl Trajectory {
    /// A trajectory through `waypoints` (the first is the start), at `speed_scale` of the
    /// velocity limits, starting and ending at rest.
    pub fn new(
        waypoints: Vec<Vec<f64>>,
        limits: &JointLimitsRate,
        speed_scale: f64,
    ) -> Result<Self, TrajectoryError> {
        let n = limits.velocity_rad_s.len();
        if waypoints.is_empty() {
            return Err(TrajectoryError::Empty);
        }
        if !(speed_scale > 0.0 && speed_scale <= 1.0) {
            return Err(TrajectoryError::Speed(speed_scale));
        }
        for j in 0..n {
            let (v, a) =
                (limits.velocity_rad_s[j], limits.acceleration_rad_s2.get(j).copied().unwrap_or(f64::NAN));
            if !(v > 0.0 && v.is_finite() && a > 0.0 && a.is_finite()) {
                return Err(TrajectoryError::Limits { joint: j });
            }
        }
        for (index, w) in waypoints.iter().enumerate() {
            if w.len() != n {
                return Err(TrajectoryError::Dof { index, found: w.len(), expected: n });
            }
            if w.iter().any(|x| !x.is_finite()) {
                return Err(TrajectoryError::NotFinite { index });
            }
        }
        let mut cum = vec![0.0];
        let mut a_max = f64::INFINITY;
        for w in waypoints.windows(2) {
            let ds = (0..n).map(|j| (w[1][j] - w[0][j]).abs() / limits.velocity_rad_s[j]).fold(0.0, f64::max);
            for ((x0, x1), a) in w[0].iter().zip(&w[1]).zip(&limits.acceleration_rad_s2) {
                let dq = (x1 - x0).abs();
                if dq > 0.0 {
                    a_max = a_max.min(a * ds / dq);
                }
            }
            cum.push(cum.last().unwrap() + ds);
        }
        let length = *cum.last().unwrap();
        let a_max = if a_max.is_finite() { a_max } else { 1.0 };
        Ok(Trajectory { waypoints, cum, profile: Profile::new(length, speed_scale, a_max) })
    }

    /// How long it takes (s).
    pub fn duration_s(&self) -> f64 {
        self.profile.t3
    }

    /// The path's length in "seconds at full speed".
    pub fn length(&self) -> f64 {
        self.profile.length
    }

    pub fn start(&self) -> &[f64] {
        &self.waypoints[0]
    }

    pub fn end(&self) -> &[f64] {
        self.waypoints.last().unwrap()
    }

    pub fn waypoints(&self) -> &[Vec<f64>] {
        &self.waypoints
    }

    /// The joints at path parameter `s` (clamped to the path).
    pub fn at_s(&self, s: f64) -> Vec<f64> {
        let s = s.clamp(0.0, self.profile.length);
        let k = match self.cum.iter().position(|&c| c >= s) {
            Some(0) | None => {
                return self.waypoints[if s <= 0.0 { 0 } else { self.waypoints.len() - 1 }].clone()
            }
            Some(k) => k,
        };
        let (s0, s1) = (self.cum[k - 1], self.cum[k]);
        let f = if s1 > s0 { (s - s0) / (s1 - s0) } else { 1.0 };
        self.waypoints[k - 1].iter().zip(&self.waypoints[k]).map(|(a, b)| a + f * (b - a)).collect()
    }

    /// Path parameter and its rate at time `t_s`.
    pub fn s_at(&self, t_s: f64) -> (f64, f64) {
        self.profile.at(t_s)
    }

    /// The joints at time `t_s`.
    pub fn at(&self, t_s: f64) -> Vec<f64> {
        self.at_s(self.profile.at(t_s).0)
    }

    /// Where a stop begun at `t_s` ends (s), decelerating at the profile's rate, and how long
    /// it takes (s).
    pub fn stop_from(&self, t_s: f64) -> (f64, f64) {
        let (s, v) = self.profile.at(t_s);
        let t = v / self.profile.a;
        ((s + 0.5 * v * t).min(self.profile.length), t)
    }

    /// The path parameter during a stop begun at `t0_s`, `dt_s` after it began.
    pub fn stopping_s(&self, t0_s: f64, dt_s: f64) -> f64 {
        let (s, v) = self.profile.at(t0_s);
        let t = (v / self.profile.a).min(dt_s.max(0.0));
        (s + v * t - 0.5 * self.profile.a * t * t).min(self.profile.length)
    }

    /// The path parameter from which the joints have moved `step_rad` (summed over the
    /// joints) further along the path than at `s`; the path's end if they cannot.
    pub fn advance_s(&self, s: f64, step_rad: f64) -> f64 {
        let (mut s, mut left) = (s.max(0.0), step_rad.max(0.0));
        for (k, w) in self.waypoints.windows(2).enumerate() {
            let (c0, c1) = (self.cum[k], self.cum[k + 1]);
            if s >= c1 {
                continue;
            }
            let l1: f64 = w[0].iter().zip(&w[1]).map(|(x, y)| (y - x).abs()).sum();
            if c1 <= c0 || l1 <= 0.0 {
                s = c1;
                continue;
            }
            let rate = l1 / (c1 - c0);
            let room = (c1 - s) * rate;
            if room >= left {
                return s + left / rate;
            }
            left -= room;
            s = c1;
        }
        self.profile.length
    }

    /// Samples of the path between `s0` and `s1` (ascending, both included) such that the
    /// joints move at most `max_step_rad` (summed) between two of them.
    pub fn samples_between(&self, s0: f64, s1: f64, max_step_rad: f64) -> Vec<f64> {
        let (s0, s1) = (s0.clamp(0.0, self.profile.length), s1.clamp(0.0, self.profile.length));
        let mut out = vec![s0];
        for (k, w) in self.waypoints.windows(2).enumerate() {
            let (c0, c1) = (self.cum[k], self.cum[k + 1]);
            let (a, b) = (s0.max(c0), s1.min(c1));
            if b <= a || c1 <= c0 {
                continue;
            }
            let l1: f64 = w[0].iter().zip(&w[1]).map(|(x, y)| (y - x).abs()).sum();
            let n = ((b - a) / (c1 - c0) * l1 / max_step_rad).ceil().max(1.0) as usize;
            for i in 1..=n {
                out.push(a + (b - a) * i as f64 / n as f64);
            }
        }
        out
    }

    /// Samples of the path (s values, ascending, both ends included) such that no joint moves
    /// more than `max_step_rad` (summed over the joints) between two of them.
    pub fn samples(&self, max_step_rad: f64) -> Vec<f64> {
        let mut out = vec![0.0];
        for (k, w) in self.waypoints.windows(2).enumerate() {
            let l1: f64 = w[0].iter().zip(&w[1]).map(|(a, b)| (b - a).abs()).sum();
            let n = (l1 / max_step_rad).ceil().max(1.0) as usize;
            let (s0, s1) = (self.cum[k], self.cum[k + 1]);
            for i in 1..=n {
                out.push(s0 + (s1 - s0) * i as f64 / n as f64);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> JointLimitsRate {
        JointLimitsRate { velocity_rad_s: vec![1.0, 2.0], acceleration_rad_s2: vec![2.0, 2.0] }
    }

    #[test]
    fn the_profile_respects_every_joints_limits_and_ends_at_the_goal() {
        let t = Trajectory::new(vec![vec![0.0, 0.0], vec![1.5, -3.0]], &limits(), 1.0).unwrap();
        let dt = 1e-3;
        let mut prev = t.at(0.0);
        let mut prev_v = [0.0, 0.0];
        let mut k = 1;
        while (k as f64) * dt <= t.duration_s() + dt {
            let q = t.at(k as f64 * dt);
            for j in 0..2 {
                let v = (q[j] - prev[j]) / dt;
                assert!(v.abs() <= limits().velocity_rad_s[j] * 1.001, "joint {j} at {v} rad/s");
                let a = (v - prev_v[j]) / dt;
                assert!(a.abs() <= limits().acceleration_rad_s2[j] * 1.01 + 1e-6, "joint {j} at {a} rad/s2");
                prev_v[j] = v;
            }
            prev = q;
            k += 1;
        }
        assert_eq!(t.at(t.duration_s() + 1.0), vec![1.5, -3.0]);
        // Joint 1 (3 rad at 2 rad/s) and joint 0 (1.5 rad at 1 rad/s) need the same time: both
        // are at their limit while cruising.
        let mid = t.duration_s() / 2.0;
        let (a, b) = (t.at(mid - 1e-3), t.at(mid + 1e-3));
        assert!(((b[0] - a[0]) / 2e-3 - 1.0).abs() < 1e-6 && ((b[1] - a[1]) / 2e-3 + 2.0).abs() < 1e-6);
    }

    #[test]
    fn a_stop_stays_on_the_path_and_halts_in_time() {
        let t =
            Trajectory::new(vec![vec![0.0, 0.0], vec![2.0, 0.0], vec![2.0, 2.0]], &limits(), 0.5).unwrap();
        let t0 = 1.5;
        let (s_end, t_stop) = t.stop_from(t0);
        let (_, v) = t.s_at(t0);
        assert!((t_stop - v / t.profile.a).abs() < 1e-12);
        assert!((t.stopping_s(t0, t_stop + 1.0) - s_end).abs() < 1e-9);
        assert!(s_end < t.length());
        let samples = t.samples(0.05);
        assert_eq!(samples.first(), Some(&0.0));
        assert!((samples.last().unwrap() - t.length()).abs() < 1e-12);
        for w in samples.windows(2) {
            let (a, b) = (t.at_s(w[0]), t.at_s(w[1]));
            let step: f64 = a.iter().zip(&b).map(|(x, y)| (y - x).abs()).sum();
            assert!(step <= 0.05 + 1e-12, "{step}");
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let l = limits();
        assert_eq!(Trajectory::new(vec![], &l, 1.0).unwrap_err(), TrajectoryError::Empty);
        assert!(matches!(Trajectory::new(vec![vec![0.0]], &l, 1.0), Err(TrajectoryError::Dof { .. })));
        assert!(matches!(
            Trajectory::new(vec![vec![0.0, f64::NAN]], &l, 1.0),
            Err(TrajectoryError::NotFinite { index: 0 })
        ));
        assert_eq!(Trajectory::new(vec![vec![0.0, 0.0]], &l, 1.5).unwrap_err(), TrajectoryError::Speed(1.5));
        let zero = Trajectory::new(vec![vec![0.3, 0.3]], &l, 1.0).unwrap();
        assert_eq!(zero.duration_s(), 0.0);
        assert_eq!(zero.at(1.0), vec![0.3, 0.3]);
    }
}
