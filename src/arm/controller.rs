//! One arm's motion controller, stepped at the control rate: it follows a checked trajectory
//! and decelerates along the path to a hold when what lies ahead is not clear, when asked to
//! stop, or when the deadman fires.
//!
//! What lies ahead: every period, the stretch of path from where the arm is to where it would
//! come to rest if it began to stop `horizon_s` from now is checked (at the planner's sample
//! spacing) against the scene and the other arm, both where it is commanded and where it will be
//! `horizon_s` ahead. A stretch that is not clear starts the stop at once, and the stop ends
//! inside the stretch verified one period earlier: with the other arm still, the arm never
//! reaches an unclear posture. While the other arm moves, its motion is known only `horizon_s`
//! ahead. Against a still other arm only the newly reached part of the path is checked.

use statig::blocking::{IntoStateMachineExt, StateMachine};

use super::mode::{ArmMode, ModeEvent, State as Mode};
use super::trajectory::Trajectory;
use crate::kinematics::cell::{Cell, SceneState, Side};

/// Why a motion ended before its goal.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// The commander cancelled, or `arm.stop` was called.
    Cancelled,
    /// The prediction horizon was not clear.
    CollisionPredicted(String),
    /// The joint states stopped coming.
    Deadman(String),
    /// The commander of the motion vanished (no fault of the arm's: it holds, unlatched).
    CommanderVanished(String),
}

impl StopReason {
    /// The mode machine's event for this stop: a fault latches a protective stop.
    fn event(&self) -> ModeEvent {
        match self {
            StopReason::Cancelled | StopReason::CommanderVanished(_) => ModeEvent::Cancel,
            StopReason::CollisionPredicted(why) => ModeEvent::Fault(format!("collision_predicted: {why}")),
            StopReason::Deadman(why) => ModeEvent::Fault(format!("deadman: {why}")),
        }
    }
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
pub struct ArmController {
    pub side: Side,
    pub commanded: Vec<f64>,
    motion: Option<Motion>,
    /// Path parameter commanded last (for progress).
    s: f64,
    /// How far along the path it is verified clear, against which other-arm posture and scene
    /// revision.
    verified: Option<(f64, Vec<f64>, u64)>,
    mode: StateMachine<ArmMode>,
}

impl ArmController {
    pub fn new(side: Side, q: Vec<f64>) -> Self {
        ArmController {
            side,
            commanded: q,
            motion: None,
            s: 0.0,
            verified: None,
            mode: ArmMode::default().state_machine(),
        }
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

    /// The operating mode.
    pub fn mode(&self) -> &Mode {
        self.mode.state()
    }

    /// Why the arm takes no motion now: latched in a protective stop (or recovering from one).
    pub fn refusal(&self) -> Option<String> {
        match self.mode.state() {
            Mode::ProtectiveStop {} | Mode::StoppingForFault {} | Mode::Recovering {} => Some(format!(
                "protective_stop: the {} arm stopped for {}; call arm.recover",
                self.side,
                self.mode.inner().fault.as_deref().unwrap_or("a fault")
            )),
            _ => None,
        }
    }

    /// Leaves a protective stop when `clear` passes for the commanded posture; returns the
    /// mode it was in.
    pub fn recover(
        &mut self,
        clear: impl FnOnce(&[f64]) -> Result<(), String>,
    ) -> Result<&'static str, String> {
        let was = self.mode.state().name();
        match self.mode.state() {
            Mode::ProtectiveStop {} => {}
            Mode::Idle {} | Mode::Holding {} => return Ok(was),
            _ => return Err(format!("the {} arm is {was}: wait for it to come to rest", self.side)),
        }
        self.mode.handle(&ModeEvent::Recover);
        match clear(&self.commanded) {
            Ok(()) => {
                self.mode.handle(&ModeEvent::Recovered);
                Ok(was)
            }
            Err(why) => {
                self.mode.handle(&ModeEvent::StillUnclear(why.clone()));
                Err(format!("protective_stop: the {} arm is still not clear: {why}", self.side))
            }
        }
    }

    /// Starts `traj` (which must start where the arm is commanded) at clock `now_s`.
    /// `checked_against`: the other arm's posture and the scene the whole path was already
    /// checked against (by the planner), so that only a change of them makes the path be
    /// checked again.
    pub fn start(
        &mut self,
        goal_id: u64,
        traj: Trajectory,
        now_s: f64,
        checked_against: Option<(Vec<f64>, SceneState)>,
    ) {
        self.s = 0.0;
        self.verified = checked_against.map(|(other, scene)| (traj.length(), other, scene.revision));
        self.mode.handle(&ModeEvent::Start);
        self.motion = Some(Motion { goal_id, traj, started_s: now_s, stop: None });
    }

    /// Begins decelerating the current motion (if `goal_id` matches, or any with `None`).
    pub fn stop(&mut self, goal_id: Option<u64>, reason: StopReason, now_s: f64) -> bool {
        match &mut self.motion {
            Some(m) if goal_id.is_none_or(|g| g == m.goal_id) => {
                if m.stop.is_none() {
                    self.mode.handle(&reason.event());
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
    #[allow(clippy::too_many_arguments)]
    pub fn tick(
        &mut self,
        now_s: f64,
        cell: &Cell,
        scene: &SceneState,
        other_now: &[f64],
        other_ahead: &[f64],
        horizon_s: f64,
        step_rad: f64,
    ) -> Option<MotionEnd> {
        let m = self.motion.as_mut()?;
        if m.stop.is_none() {
            let t = now_s - m.started_s;
            let s_now = m.traj.s_at(t).0;
            let (s_rest, _) = m.traj.stop_from(t + horizon_s);
            let still = other_now == other_ahead;
            let from = match &self.verified {
                Some((upto, against, seen))
                    if still && against.as_slice() == other_now && *seen == scene.revision =>
                {
                    upto.max(s_now)
                }
                _ => s_now,
            };
            let mut blocked = Ok(());
            if s_rest > from || self.verified.is_none() {
                for s in m.traj.samples_between(from, s_rest, step_rad) {
                    let q = m.traj.at_s(s);
                    blocked = cell.check_in(scene, self.side, &q, other_now).map(|_| ());
                    if blocked.is_ok() && !still {
                        blocked = cell.check_in(scene, self.side, &q, other_ahead).map(|_| ());
                    }
                    if blocked.is_err() {
                        break;
                    }
                }
            }
            if blocked.is_ok() {
                self.verified = Some((s_rest.max(from), other_now.to_vec(), scene.revision));
            }
            if let Err(why) = blocked {
                let reason = StopReason::CollisionPredicted(format!(
                    "{why}, ahead on the path (within its stopping distance)"
                ));
                self.mode.handle(&reason.event());
                m.stop = Some((t.max(0.0), now_s, reason));
            } else {
                self.s = m.traj.s_at(t).0;
                self.commanded = m.traj.at(t);
                if t >= m.traj.duration_s() {
                    self.commanded = m.traj.end().to_vec();
                    self.s = m.traj.length();
                    self.motion = None;
                    self.mode.handle(&ModeEvent::Reached);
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
            self.mode.handle(&ModeEvent::Halted);
            return Some(MotionEnd::Stopped(reason));
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::trajectory::JointLimitsRate;
    use crate::kinematics::cell::Infeasible;
    use crate::kinematics::trac_ik_protocol::random_configurations;

    fn cell() -> Cell {
        Cell::load(std::path::Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap()
    }

    fn limits() -> JointLimitsRate {
        JointLimitsRate { velocity_rad_s: vec![1.0; 7], acceleration_rad_s2: vec![2.0; 7] }
    }

    /// A trajectory that runs into the other arm (built without the planner, which would refuse
    /// it): the horizon check stops the arm on its path before any commanded posture is unclear.
    #[test]
    fn a_predicted_collision_stops_the_arm_before_it_happens() {
        let cell = cell();
        let rest = cell.arm(Side::Right).rest_q.clone();
        let left = cell.arm(Side::Left).rest_q.clone();
        let mut stopped = 0;
        for goal in random_configurations(&cell.arm(Side::Right).chain, 20_000, 5) {
            match cell.check(Side::Right, &goal, &left) {
                Err(Infeasible::Collision { with, .. }) if with.starts_with("left_") => {}
                _ => continue,
            }
            let traj = Trajectory::new(vec![rest.clone(), goal], &limits(), 1.0).unwrap();
            // Only paths that start clear and stay clear for the first horizon.
            if cell.check(Side::Right, &traj.at(0.25), &left).is_err() {
                continue;
            }
            let mut c = ArmController::new(Side::Right, rest.clone());
            c.start(1, traj, 0.0, None);
            let mut end = None;
            let mut t = 0.0;
            while end.is_none() && t < 60.0 {
                t += 0.01;
                end = c.tick(t, &cell, &SceneState::default(), &left, &left, 0.2, 0.005);
                assert!(
                    cell.check(Side::Right, &c.commanded, &left).is_ok(),
                    "commanded into the other arm at {t:.2} s"
                );
            }
            match end {
                Some(MotionEnd::Stopped(StopReason::CollisionPredicted(why))) => {
                    assert!(why.contains("ahead on the path"), "{why}");
                    // A fault latches: no motion until recovered, and not while unclear.
                    let refusal = c.refusal().expect("a protective stop");
                    assert!(
                        refusal.starts_with("protective_stop: the right arm stopped for collision_predicted"),
                        "{refusal}"
                    );
                    assert!(c.recover(|_| Err("still near left_link4".into())).is_err());
                    assert_eq!(c.mode().name(), "protective_stop");
                    assert_eq!(c.recover(|_| Ok(())), Ok("protective_stop"));
                    assert!(c.refusal().is_none());
                    stopped += 1;
                }
                other => panic!("ended {other:?}"),
            }
            if stopped == 3 {
                return;
            }
        }
        panic!("found only {stopped} paths into the left arm");
    }

    #[test]
    fn a_stop_ends_at_rest_on_the_path_and_reports_why() {
        let cell = cell();
        let rest = cell.arm(Side::Right).rest_q.clone();
        let left = cell.arm(Side::Left).rest_q.clone();
        let mut goal = rest.clone();
        goal[0] -= 0.6;
        let traj = Trajectory::new(vec![rest.clone(), goal.clone()], &limits(), 0.5).unwrap();
        let mut c = ArmController::new(Side::Right, rest.clone());
        c.start(7, traj.clone(), 10.0, Some((left.clone(), SceneState::default())));
        assert!(c.tick(10.5, &cell, &SceneState::default(), &left, &left, 0.2, 0.005).is_none());
        assert!(!c.stop(Some(8), StopReason::Cancelled, 10.5), "another goal's stop");
        assert!(c.stop(Some(7), StopReason::Cancelled, 10.5));
        let mut t = 10.5;
        let end = loop {
            t += 0.01;
            if let Some(e) = c.tick(t, &cell, &SceneState::default(), &left, &left, 0.2, 0.005) {
                break e;
            }
        };
        assert_eq!(end, MotionEnd::Stopped(StopReason::Cancelled));
        // A cancel is no fault: the arm holds and takes the next goal.
        assert_eq!((c.mode().name(), c.refusal()), ("holding", None));
        // Stopped within the profile's deceleration time, short of the goal, on the path.
        let (_, stop_s) = traj.stop_from(0.5);
        assert!(t - 10.5 <= stop_s + 0.011, "{} s > {stop_s} s", t - 10.5);
        assert!(c.commanded[0] < rest[0] && c.commanded[0] > goal[0]);
        assert_eq!(&c.commanded[1..], &rest[1..]);
        assert!(!c.is_moving());
    }
}
