//! One arm's motion controller, stepped at the control rate: it follows a checked trajectory,
//! checks a prediction horizon ahead against the other arm (its commanded and predicted
//! postures) and the scene, and decelerates along the path to a hold when the horizon is not
//! clear, when asked to stop, or when the deadman fires.

use super::trajectory::Trajectory;
use crate::kinematics::cell::{Cell, Side};

/// Why a motion ended before its goal.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// The commander cancelled, or `arm.stop` was called.
    Cancelled,
    /// The prediction horizon was not clear.
    CollisionPredicted(String),
    /// The joint states or the commander went away.
    Deadman(String),
}

/// How a motion ended.
#[derive(Debug, Clone, PartialEq)]
pub enum MotionEnd {
    /// The trajectory's end was commanded.
    Reached,
    /// Stopped on the path, at rest.
    Stopped(StopReason),
}

/// A motion in progress.
#[derive(Debug, Clone)]
pub struct Motion {
    pub goal_id: u64,
    pub traj: Trajectory,
    pub started_s: f64,
    /// Trajectory time at which a stop began, the clock then, and why.
    stop: Option<(f64, f64, StopReason)>,
}

/// The controller of one arm.
#[derive(Debug, Clone)]
pub struct ArmController {
    pub side: Side,
    pub commanded: Vec<f64>,
    motion: Option<Motion>,
    /// Path parameter commanded last (for progress).
    s: f64,
}

impl ArmController {
    pub fn new(side: Side, q: Vec<f64>) -> Self {
        ArmController { side, commanded: q, motion: None, s: 0.0 }
    }

    /// When the current motion started (clock, s).
    pub fn started_s(&self) -> Option<f64> {
        self.motion.as_ref().map(|m| m.started_s)
    }

    pub fn motion(&self) -> Option<&Motion> {
        self.motion.as_ref()
    }

    pub fn is_moving(&self) -> bool {
        self.motion.is_some()
    }

    /// Starts `traj` (which must start where the arm is commanded) at clock `now_s`.
    pub fn start(&mut self, goal_id: u64, traj: Trajectory, now_s: f64) {
        self.s = 0.0;
        self.motion = Some(Motion { goal_id, traj, started_s: now_s, stop: None });
    }

    /// Begins decelerating the current motion (if `goal_id` matches, or any with `None`).
    pub fn stop(&mut self, goal_id: Option<u64>, reason: StopReason, now_s: f64) -> bool {
        match &mut self.motion {
            Some(m) if goal_id.is_none_or(|g| g == m.goal_id) => {
                if m.stop.is_none() {
                    m.stop = Some(((now_s - m.started_s).max(0.0), now_s, reason));
                }
                true
            }
            _ => false,
        }
    }

    /// Fraction of the path commanded so far, and the largest joint distance to the goal.
    pub fn progress(&self) -> Option<(f64, f64)> {
        let m = self.motion.as_ref()?;
        let frac = if m.traj.length() > 0.0 { self.s / m.traj.length() } else { 1.0 };
        let dist = self.commanded.iter().zip(m.traj.end()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        Some((frac.clamp(0.0, 1.0), dist))
    }

    /// The posture this arm will be commanded `ahead_s` from `now_s` (its current one when idle).
    pub fn predicted(&self, now_s: f64, ahead_s: f64) -> Vec<f64> {
        match &self.motion {
            None => self.commanded.clone(),
            Some(m) => match &m.stop {
                None => m.traj.at(now_s - m.started_s + ahead_s),
                Some((t0, c0, _)) => m.traj.at_s(m.traj.stopping_s(*t0, now_s - c0 + ahead_s)),
            },
        }
    }

    /// One control period at clock `now_s`: the next command, and how the motion ended if it
    /// did. `other_now` / `other_ahead` are the other arm's commanded and predicted postures.
    pub fn tick(
        &mut self,
        now_s: f64,
        cell: &Cell,
        other_now: &[f64],
        other_ahead: &[f64],
        horizon_s: f64,
    ) -> Option<MotionEnd> {
        let m = self.motion.as_mut()?;
        if m.stop.is_none() {
            let t = now_s - m.started_s;
            let ahead = m.traj.at(t + horizon_s);
            let blocked = cell
                .check(self.side, &ahead, other_ahead)
                .and_then(|()| cell.check(self.side, &ahead, other_now));
            if let Err(why) = blocked {
                m.stop = Some((
                    t.max(0.0),
                    now_s,
                    StopReason::CollisionPredicted(format!("{why} within {horizon_s:.2} s")),
                ));
            } else {
                self.s = m.traj.s_at(t).0;
                self.commanded = m.traj.at(t);
                if t >= m.traj.duration_s() {
                    self.commanded = m.traj.end().to_vec();
                    self.s = m.traj.length();
                    self.motion = None;
                    return Some(MotionEnd::Reached);
                }
                return None;
            }
        }
        let (t0, c0, reason) = m.stop.clone().expect("stopping");
        let dt = now_s - c0;
        let (_, stop_s) = m.traj.stop_from(t0);
        self.s = m.traj.stopping_s(t0, dt);
        self.commanded = m.traj.at_s(self.s);
        if dt >= stop_s {
            self.motion = None;
            return Some(MotionEnd::Stopped(reason));
        }
        None
    }
}
