//! Grasp prototypes (seed, Sec. III) and the routines that execute them on a
//! [`HandBackend`]: [`grasp`] (pre-shape, then close each finger towards the target until its
//! fingertip force reaches the threshold), [`open`] and the shared [`move_to`].
//!
//! Prototypes live in `skills/grasps.yaml`:
//!
//! ```yaml
//! prototypes:
//!   power:
//!     fingers: [thumb, index, middle, ring, little]   # the fingers that close on the object
//!     pre_shape_deg: {THJ4: 40, FFJ3: 10}              # joint name -> degrees; others 0
//!     target_deg: {THJ4: 70, FFJ3: 90, FFJ2: 90, FFJ1: 60}
//!     palm_from_object: {xyz_m: [0.0, -0.06, 0.07], rpy_rad: [0.0, 1.5708, 0.0]}
//!     force_threshold_n: 1.0
//!     min_touching_fingers: 3
//!     object: {cylinder: {radius_m: 0.035, half_length_m: 0.06}}  # optional nominal object
//! ```
//! Errors name the file, line and column, and what was expected (unknown joint names and
//! fingers included).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

use super::backend::{ContactShape, HandBackend};
use super::error::HandError;
use super::model::Finger;
use super::posture::{joint_index, HandPosture, JOINT_NAMES, N_JOINTS};
use super::trajectory::Trajectory;

/// A joint name checked while parsing (so that an unknown one is a located error).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct JointName(usize);

impl<'de> Deserialize<'de> for JointName {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        joint_index(&s).map(JointName).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "unknown joint `{s}`; expected one of {}",
                JOINT_NAMES.join(", ")
            ))
        })
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TransformSpec {
    xyz_m: [f64; 3],
    #[serde(default)]
    rpy_rad: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereSpec {
    radius_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CylinderSpec {
    radius_m: f64,
    half_length_m: f64,
}

/// `{sphere: {...}}` or `{cylinder: {...}}` (serde_yaml wants tags for enums, people do not).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectSpec {
    sphere: Option<SphereSpec>,
    cylinder: Option<CylinderSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PrototypeSpec {
    #[serde(default)]
    description: String,
    fingers: Vec<Finger>,
    pre_shape_deg: BTreeMap<JointName, f64>,
    target_deg: BTreeMap<JointName, f64>,
    palm_from_object: TransformSpec,
    force_threshold_n: f64,
    min_touching_fingers: usize,
    #[serde(default)]
    squeeze_deg: f64,
    #[serde(default)]
    object: Option<ObjectSpec>,
    #[serde(default)]
    upright: bool,
    #[serde(default)]
    lost_after_s: Option<f64>,
    #[serde(default)]
    hold_max_n: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GraspFile {
    prototypes: BTreeMap<String, PrototypeSpec>,
}

/// One grasp prototype: pre-shape and target postures, where the object sits in the palm
/// frame, and when the grasp counts as holding.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspPrototype {
    pub name: String,
    pub description: String,
    /// The fingers that close on the object (the others go straight to the target).
    pub fingers: Vec<Finger>,
    pub pre_shape: HandPosture,
    pub target: HandPosture,
    /// The hand-object transform: the object's frame in the palm frame (m).
    pub palm_from_object: Isometry3<f64>,
    /// Fingertip force (N) at which a finger stops closing and counts as touching.
    pub force_threshold_n: f64,
    pub min_touching_fingers: usize,
    /// How far a finger that touched closes further once every finger has stopped (rad, its
    /// joint that moves most): the compliant joints then press with stiffness x squeeze, a
    /// grip that carries the object, not the touch that detected it. 0 = stop at the touch.
    pub squeeze_rad: f64,
    /// The object the prototype is made for, if the file names one (for tests and demos).
    pub object: Option<ContactShape>,
    /// Made for the object standing upright (its weight resting on the hand): a hand taking
    /// the object over aims its grasp as if the object's axis were vertical, turned about the
    /// object frame's origin (where a jar stands: its base), and the object settles into it as
    /// the other hand lets go.
    pub upright: bool,
    /// How long a kept grip may have too few fingers pressing before it counts as lost (s;
    /// default [`GRIP_LOST_AFTER_S`]): longer for an object that rests on the palm, whose
    /// fingertips may lift off it as it settles.
    pub lost_after_s: f64,
    /// A kept grip opens a finger that presses more than this (N; default
    /// [`GRIP_HOLD_MAX_N`]).
    pub hold_max_n: f64,
}

/// The prototypes of a grasp file.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspSet {
    pub prototypes: Vec<GraspPrototype>,
}

/// Default repository path of the grasp prototypes.
pub const GRASPS_FILE: &str = "skills/grasps.yaml";

fn posture_from_deg(map: &BTreeMap<JointName, f64>) -> HandPosture {
    let mut p = HandPosture::ZERO;
    for (j, v) in map {
        p.q_rad[j.0] = v.to_radians();
    }
    p
}

impl GraspSet {
    /// Reads a grasp file.
    pub fn load(path: &Path) -> Result<Self, HandError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| HandError::Io { path: path.to_path_buf(), source })?;
        Self::parse(&text, path)
    }

    /// Parses grasp YAML (`path` names it in errors).
    pub fn parse(text: &str, path: &Path) -> Result<Self, HandError> {
        let file: GraspFile = serde_yaml::from_str(text).map_err(|e| {
            let (line, column) = e.location().map(|l| (l.line(), l.column())).unwrap_or((0, 0));
            let msg = e.to_string();
            let reason = msg.split(" at line ").next().unwrap_or(&msg).to_string();
            HandError::Parse { path: path.to_path_buf(), line, column, reason }
        })?;
        let locate = |name: &str| -> (usize, usize) {
            text.lines()
                .position(|l| l.trim_start().starts_with(&format!("{name}:")))
                .map(|i| (i + 1, text.lines().nth(i).map_or(1, |l| l.len() - l.trim_start().len() + 1)))
                .unwrap_or((0, 0))
        };
        let mut prototypes = Vec::new();
        for (name, s) in file.prototypes {
            let bad = |reason: String| {
                let (line, column) = locate(&name);
                HandError::Parse {
                    path: path.to_path_buf(),
                    line,
                    column,
                    reason: format!("prototype `{name}`: {reason}"),
                }
            };
            if !(s.force_threshold_n > 0.0 && s.force_threshold_n.is_finite()) {
                return Err(bad(format!(
                    "force_threshold_n must be a positive number of newtons, got {}",
                    s.force_threshold_n
                )));
            }
            if s.fingers.is_empty() {
                return Err(bad("fingers must name at least one finger".into()));
            }
            if !(0.0..=45.0).contains(&s.squeeze_deg) {
                return Err(bad(format!(
                    "squeeze_deg must be between 0 and 45 degrees, got {}",
                    s.squeeze_deg
                )));
            }
            if s.min_touching_fingers == 0 || s.min_touching_fingers > s.fingers.len() {
                return Err(bad(format!(
                    "min_touching_fingers must be between 1 and the {} listed fingers, got {}",
                    s.fingers.len(),
                    s.min_touching_fingers
                )));
            }
            let all = s.pre_shape_deg.values().chain(s.target_deg.values());
            if let Some(v) = all.clone().find(|v| !v.is_finite()) {
                return Err(bad(format!("joint angles must be finite, got {v}")));
            }
            let t = &s.palm_from_object;
            if t.xyz_m.iter().chain(&t.rpy_rad).any(|v| !v.is_finite()) {
                return Err(bad("palm_from_object must be finite".into()));
            }
            let lost_after_s = s.lost_after_s.unwrap_or(GRIP_LOST_AFTER_S);
            if !(lost_after_s > 0.0 && lost_after_s.is_finite()) {
                return Err(bad(format!(
                    "lost_after_s must be a positive number of seconds, got {lost_after_s}"
                )));
            }
            let hold_max_n = s.hold_max_n.unwrap_or(GRIP_HOLD_MAX_N);
            let min_n = hold_min_n(s.force_threshold_n);
            if !(hold_max_n > min_n && hold_max_n.is_finite()) {
                return Err(bad(format!(
                    "hold_max_n must be finite and above twice force_threshold_n ({min_n} N, what a kept grip presses at least), got {hold_max_n}"
                )));
            }
            let object = match &s.object {
                None => None,
                Some(ObjectSpec { sphere: Some(sp), cylinder: None }) if sp.radius_m > 0.0 => {
                    Some(ContactShape::Sphere { radius_m: sp.radius_m })
                }
                Some(ObjectSpec { sphere: None, cylinder: Some(c) }) if c.radius_m > 0.0 && c.half_length_m > 0.0 => {
                    Some(ContactShape::Cylinder { radius_m: c.radius_m, half_length_m: c.half_length_m })
                }
                Some(_) => {
                    return Err(bad(
                        "object must be exactly one of `sphere: {radius_m}` or `cylinder: {radius_m, half_length_m}` with positive sizes".into(),
                    ))
                }
            };
            prototypes.push(GraspPrototype {
                name,
                description: s.description,
                fingers: s.fingers,
                pre_shape: posture_from_deg(&s.pre_shape_deg),
                target: posture_from_deg(&s.target_deg),
                palm_from_object: Isometry3::from_parts(
                    Translation3::new(t.xyz_m[0], t.xyz_m[1], t.xyz_m[2]),
                    UnitQuaternion::from_euler_angles(t.rpy_rad[0], t.rpy_rad[1], t.rpy_rad[2]),
                ),
                force_threshold_n: s.force_threshold_n,
                min_touching_fingers: s.min_touching_fingers,
                squeeze_rad: s.squeeze_deg.to_radians(),
                object,
                upright: s.upright,
                lost_after_s,
                hold_max_n,
            });
        }
        Ok(Self { prototypes })
    }

    /// The prototype called `name`.
    pub fn get(&self, name: &str) -> Result<&GraspPrototype, HandError> {
        self.prototypes.iter().find(|p| p.name == name).ok_or_else(|| {
            let names: Vec<&str> = self.prototypes.iter().map(|p| p.name.as_str()).collect();
            HandError::Invalid(format!("unknown grasp prototype `{name}` (have: {})", names.join(", ")))
        })
    }
}

/// How the routines run: control period and joint speed limits.
#[derive(Debug, Clone, PartialEq)]
pub struct RoutineConfig {
    pub control_period_s: f64,
    pub max_speed_rad_s: [f64; N_JOINTS],
    /// Longest time the hand may take to reach a commanded posture after the last command.
    pub settle_timeout_s: f64,
}

impl RoutineConfig {
    /// A 100 Hz loop at the model's speed limits.
    pub fn new(max_speed_rad_s: [f64; N_JOINTS]) -> Self {
        Self { control_period_s: 0.01, max_speed_rad_s, settle_timeout_s: 0.5 }
    }
}

/// Contact of one finger.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FingerContact {
    pub finger: Finger,
    pub force_n: f64,
}

/// Progress of a grasp, sent every control period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspFeedback {
    /// `pre_shape` or `closing`.
    pub phase: String,
    pub elapsed_s: f64,
    pub forces_n: [f64; 5],
    pub touching: usize,
}

/// How a grasp ended (also when it failed to hold: `success` false and a `reason`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspOutcome {
    pub prototype: String,
    pub success: bool,
    /// Fingers at or above the force threshold, with their force.
    pub touching: Vec<FingerContact>,
    pub forces_n: [f64; 5],
    pub reason: Option<String>,
    pub elapsed_s: f64,
    /// The posture the grasp left commanded (squeezed): where a [`GripHold`] starts.
    #[serde(skip)]
    pub commanded: Option<HandPosture>,
}

/// Keeps a grasp's grip as the load on it shifts (a jar hanging from a lid the person let go
/// of, an arm that carries it): every control period, each finger of the prototype that
/// presses less than `min_n` closes further along its closing direction (from pre-shape to
/// target) at `rate_rad_s`, and one that presses more than `max_n` opens, never more than
/// `max_extra_rad` past where the grasp left it, nor back beyond it by as much.
#[derive(Debug, Clone)]
pub struct GripHold {
    base: HandPosture,
    /// Per finger of the prototype: its joints and their unit closing direction.
    fingers: Vec<(Finger, Vec<(usize, f64)>)>,
    /// How far each finger has moved past `base` (rad, along its direction; negative = opened).
    extra_rad: Vec<f64>,
    pub min_n: f64,
    pub max_n: f64,
    pub rate_rad_s: f64,
    pub max_extra_rad: f64,
    /// The prototype held, its contact threshold and how many fingers must press it.
    pub prototype: String,
    threshold_n: f64,
    min_touching: usize,
    /// How long fewer than `min_touching` fingers have pressed the threshold (s), and how
    /// long they may before the grip is lost.
    lost_s: f64,
    lost_after_s: f64,
}

/// How long a kept grip may have too few fingers on the object before it counts as lost (s):
/// longer than a finger's slip and re-press, shorter than a fall.
pub const GRIP_LOST_AFTER_S: f64 = 0.3;

/// The force above which a kept grip opens a finger (N), unless its prototype says otherwise.
pub const GRIP_HOLD_MAX_N: f64 = 8.0;

/// The force below which a kept grip closes a finger (N): twice the prototype's threshold.
fn hold_min_n(force_threshold_n: f64) -> f64 {
    2.0 * force_threshold_n
}

impl GripHold {
    /// Holding `proto`'s grasp from the posture the grasp commanded.
    pub fn new(proto: &GraspPrototype, commanded: HandPosture) -> Self {
        let fingers: Vec<(Finger, Vec<(usize, f64)>)> = proto
            .fingers
            .iter()
            .map(|f| {
                let d: Vec<(usize, f64)> =
                    f.joints().map(|j| (j, proto.target.q_rad[j] - proto.pre_shape.q_rad[j])).collect();
                let stretch = d.iter().map(|(_, v)| v.abs()).fold(0.0, f64::max);
                let unit =
                    d.into_iter().map(|(j, v)| (j, if stretch > 0.0 { v / stretch } else { 0.0 })).collect();
                (*f, unit)
            })
            .collect();
        let n = fingers.len();
        GripHold {
            base: commanded,
            fingers,
            extra_rad: vec![0.0; n],
            min_n: hold_min_n(proto.force_threshold_n),
            max_n: proto.hold_max_n,
            rate_rad_s: 0.3,
            max_extra_rad: 15f64.to_radians(),
            prototype: proto.name.clone(),
            threshold_n: proto.force_threshold_n,
            min_touching: proto.min_touching_fingers,
            lost_s: 0.0,
            lost_after_s: proto.lost_after_s,
        }
    }

    /// The object is gone from the grip: fewer than the prototype's `min_touching_fingers`
    /// have pressed its threshold for its `lost_after_s` ([`GRIP_LOST_AFTER_S`] by default).
    pub fn lost(&self) -> bool {
        self.lost_s >= self.lost_after_s
    }

    /// One control period of `dt_s`: reads the fingertip forces, commands the adjusted posture
    /// (the caller steps the hand).
    pub fn step(&mut self, hand: &mut dyn HandBackend, dt_s: f64) {
        let forces = hand.fingertip_forces_n();
        let touching = self.fingers.iter().filter(|(f, _)| forces[f.index()] >= self.threshold_n).count();
        self.lost_s = if touching < self.min_touching { self.lost_s + dt_s } else { 0.0 };
        let step = self.rate_rad_s * dt_s;
        for (k, (finger, _)) in self.fingers.iter().enumerate() {
            let f = forces[finger.index()];
            if f < self.min_n {
                self.extra_rad[k] = (self.extra_rad[k] + step).min(self.max_extra_rad);
            } else if f > self.max_n {
                self.extra_rad[k] = (self.extra_rad[k] - step).max(-self.max_extra_rad);
            }
        }
        hand.command(self.commanded());
    }

    /// The posture this hold commands now.
    pub fn commanded(&self) -> HandPosture {
        let mut q = self.base;
        for (k, (_, dirs)) in self.fingers.iter().enumerate() {
            for (j, u) in dirs {
                q.q_rad[*j] += u * self.extra_rad[k];
            }
        }
        q
    }
}

fn check_cancel(cancel: &AtomicBool, elapsed_s: f64) -> Result<(), HandError> {
    if cancel.load(Ordering::SeqCst) {
        Err(HandError::Cancelled { elapsed_s })
    } else {
        Ok(())
    }
}

/// Moves the hand from its measured posture to `goal` within the speed limits, one command per
/// control period, then waits (up to the settle timeout) until it is there. Checks `cancel`
/// before every command. Returns the time taken (s).
pub fn move_to(
    hand: &mut dyn HandBackend,
    goal: &HandPosture,
    cfg: &RoutineConfig,
    cancel: &AtomicBool,
    on_period: &mut dyn FnMut(f64, &dyn HandBackend),
) -> Result<f64, HandError> {
    let dt = cfg.control_period_s;
    let traj = Trajectory::new(hand.measured(), *goal, &cfg.max_speed_rad_s);
    let mut elapsed_s = 0.0;
    for p in traj.samples(dt) {
        check_cancel(cancel, elapsed_s)?;
        hand.command(p);
        hand.step(dt);
        elapsed_s += dt;
        on_period(elapsed_s, &*hand);
    }
    let mut settle = 0.0;
    while settle < cfg.settle_timeout_s && hand.measured().max_abs_diff(goal) > 1e-3 {
        check_cancel(cancel, elapsed_s)?;
        hand.command(*goal);
        hand.step(dt);
        elapsed_s += dt;
        settle += dt;
        on_period(elapsed_s, &*hand);
    }
    Ok(elapsed_s)
}

/// Executes a grasp prototype: move to the pre-shape, then close every listed finger from the
/// pre-shape towards the target at the speed limits, stopping each finger as soon as its
/// fingertip force reaches the threshold; the other joints go to the target. Succeeds when at
/// least `min_touching_fingers` fingers are at the threshold.
pub fn grasp(
    hand: &mut dyn HandBackend,
    proto: &GraspPrototype,
    cfg: &RoutineConfig,
    cancel: &AtomicBool,
    feedback: &mut dyn FnMut(&GraspFeedback),
) -> Result<GraspOutcome, HandError> {
    let dt = cfg.control_period_s;
    if dt.is_nan() || dt <= 0.0 {
        return Err(HandError::Invalid(format!("control period must be positive, got {dt}")));
    }
    let threshold = proto.force_threshold_n;
    let count = |f: &[f64; 5]| proto.fingers.iter().filter(|x| f[x.index()] >= threshold).count();
    let mut elapsed_s = move_to(hand, &proto.pre_shape, cfg, cancel, &mut |t, h| {
        let forces_n = h.fingertip_forces_n();
        feedback(&GraspFeedback {
            phase: "pre_shape".into(),
            elapsed_s: t,
            forces_n,
            touching: count(&forces_n),
        })
    })?;
    // Groups of joints that close together: each listed finger, and the rest.
    let mut groups: Vec<(Option<Finger>, Vec<usize>)> =
        proto.fingers.iter().map(|f| (Some(*f), f.joints().collect())).collect();
    let rest: Vec<usize> = (0..N_JOINTS).filter(|j| !groups.iter().any(|g| g.1.contains(j))).collect();
    groups.push((None, rest));
    let rate: Vec<f64> = groups
        .iter()
        .map(|(_, js)| {
            js.iter()
                .map(|&j| {
                    let d = (proto.target.q_rad[j] - proto.pre_shape.q_rad[j]).abs();
                    if d > 0.0 {
                        cfg.max_speed_rad_s[j] * dt / d
                    } else {
                        f64::INFINITY
                    }
                })
                .fold(f64::INFINITY, f64::min)
                .min(1.0)
        })
        .collect();
    // The posture with each group at its fraction `s[g]` of the way from pre-shape to target
    // (beyond 1 past the target).
    let posture_at = |s: &[f64]| {
        let mut q = proto.pre_shape;
        for ((_, js), s_g) in groups.iter().zip(s) {
            for &j in js {
                q.q_rad[j] =
                    proto.pre_shape.q_rad[j] + s_g * (proto.target.q_rad[j] - proto.pre_shape.q_rad[j]);
            }
        }
        q
    };
    let mut s = vec![0.0f64; groups.len()];
    let mut last_command: HandPosture;
    let mut stopped = vec![false; groups.len()];
    let mut settle_s = 0.0;
    loop {
        check_cancel(cancel, elapsed_s)?;
        let forces = hand.fingertip_forces_n();
        for (g, (finger, _)) in groups.iter().enumerate() {
            if let Some(f) = finger {
                if forces[f.index()] >= threshold {
                    stopped[g] = true;
                }
            }
            if !stopped[g] {
                s[g] = (s[g] + rate[g]).min(1.0);
            }
        }
        let cmd = posture_at(&s);
        last_command = cmd;
        hand.command(cmd);
        hand.step(dt);
        elapsed_s += dt;
        let forces = hand.fingertip_forces_n();
        feedback(&GraspFeedback {
            phase: "closing".into(),
            elapsed_s,
            forces_n: forces,
            touching: count(&forces),
        });
        let closing_done = groups.iter().enumerate().all(|(g, _)| stopped[g] || s[g] >= 1.0);
        if closing_done {
            // Let the hand arrive (it lags the command by up to a period) before judging.
            let arrived = hand.measured().max_abs_diff(&cmd) < 1e-3
                || groups.iter().enumerate().all(|(g, (f, _))| f.is_none() || stopped[g]);
            if arrived || settle_s >= cfg.settle_timeout_s {
                break;
            }
            settle_s += dt;
        }
    }
    if proto.squeeze_rad > 0.0 {
        // Every finger that touched closes `squeeze` further along its closing direction; the
        // others stay. The hand cannot arrive (the object is in the way): move_to gives up
        // after the settle timeout, with the compliant joints pressing.
        let s_squeezed: Vec<f64> = groups
            .iter()
            .enumerate()
            .map(|(g, (finger, js))| {
                let stretch = js
                    .iter()
                    .map(|&j| (proto.target.q_rad[j] - proto.pre_shape.q_rad[j]).abs())
                    .fold(0.0, f64::max);
                let touched = finger.is_some() && stopped[g] && stretch > 0.0;
                s[g] + if touched { proto.squeeze_rad / stretch } else { 0.0 }
            })
            .collect();
        // The backend clamps the command into the joint limits.
        let squeezed = posture_at(&s_squeezed);
        last_command = squeezed;
        let start_s = elapsed_s;
        elapsed_s += move_to(hand, &squeezed, cfg, cancel, &mut |t, h| {
            let forces_n = h.fingertip_forces_n();
            feedback(&GraspFeedback {
                phase: "squeeze".into(),
                elapsed_s: start_s + t,
                forces_n,
                touching: count(&forces_n),
            })
        })?;
    }
    let forces_n = hand.fingertip_forces_n();
    let touching: Vec<FingerContact> = proto
        .fingers
        .iter()
        .filter(|f| forces_n[f.index()] >= threshold)
        .map(|f| FingerContact { finger: *f, force_n: forces_n[f.index()] })
        .collect();
    let success = touching.len() >= proto.min_touching_fingers;
    let reason = (!success).then(|| {
        let names: Vec<String> =
            touching.iter().map(|c| format!("{} {:.2} N", c.finger.name(), c.force_n)).collect();
        format!(
            "closed fully, only {} of {} required fingers touched{} (threshold {:.2} N)",
            touching.len(),
            proto.min_touching_fingers,
            if names.is_empty() { String::new() } else { format!(": {}", names.join(", ")) },
            threshold
        )
    });
    Ok(GraspOutcome {
        prototype: proto.name.clone(),
        success,
        touching,
        forces_n,
        reason,
        elapsed_s,
        commanded: Some(last_command),
    })
}

/// Opens the hand: moves to `posture` (e.g. a prototype's pre-shape, or the flat hand).
pub fn open(
    hand: &mut dyn HandBackend,
    posture: &HandPosture,
    cfg: &RoutineConfig,
    cancel: &AtomicBool,
) -> Result<f64, HandError> {
    move_to(hand, posture, cfg, cancel, &mut |_, _| {})
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand whose fingertip forces the test sets.
    struct Pressed {
        forces_n: [f64; 5],
        commanded: HandPosture,
    }

    impl HandBackend for Pressed {
        fn command(&mut self, posture: HandPosture) {
            self.commanded = posture;
        }
        fn measured(&self) -> HandPosture {
            self.commanded
        }
        fn fingertip_forces_n(&self) -> [f64; 5] {
            self.forces_n
        }
        fn step(&mut self, _dt_s: f64) {}
    }

    #[test]
    fn a_kept_grip_closes_fingers_that_press_too_little_and_is_lost_when_too_few_press() {
        let set =
            GraspSet::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("skills/grasps.yaml"))
                .unwrap();
        let proto = set.get("precision").unwrap().clone();
        let mut hand = Pressed { forces_n: [3.0, 3.0, 3.0, 0.0, 0.0], commanded: proto.target };
        let mut hold = GripHold::new(&proto, proto.target);
        // Thumb, index and middle press 3 N: more than twice the 1 N threshold, nothing moves.
        for _ in 0..100 {
            hold.step(&mut hand, 0.01);
        }
        assert!(!hold.lost());
        assert!(hand.commanded.max_abs_diff(&proto.target) < 1e-12);
        // The index presses 1.5 N: it closes, the others stay; two fingers still press.
        hand.forces_n = [3.0, 1.5, 3.0, 0.0, 0.0];
        hold.step(&mut hand, 0.01);
        let j = Finger::Index.joints().next().unwrap();
        assert!(hand.commanded.q_rad[j] != proto.target.q_rad[j]);
        // Only the thumb presses: lost after GRIP_LOST_AFTER_S, not before.
        hand.forces_n = [3.0, 0.5, 0.2, 0.0, 0.0];
        let mut t = 0.0;
        while !hold.lost() {
            hold.step(&mut hand, 0.01);
            t += 0.01;
            assert!(t < 1.0, "never lost");
        }
        assert!((t - GRIP_LOST_AFTER_S).abs() < 0.015, "lost after {t} s");
        // Pressing again resets it.
        hand.forces_n = [3.0, 3.0, 3.0, 0.0, 0.0];
        hold.step(&mut hand, 0.01);
        assert!(!hold.lost());
    }
}
