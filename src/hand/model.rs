//! The Shadow hand's kinematic model, loaded from its URDF through [`crate::kinematics`]:
//! joint limits and velocity limits in the canonical order, and one serial chain per finger
//! from the `palm` link to the fingertip (`FFtip`, ..., `THtip`) for forward kinematics,
//! finger drawings and position-only fingertip IK.
//!
//! The URDF models the J1/J2 coupling as `<mimic>` J1 = J2 (the equal split). A
//! [`HandPosture`] is more general (J1 <= J2), so the FK chains are built from a copy of the
//! model with those mimic tags removed (J1 an independent variable); the IK chains keep them,
//! so that an IK solution has J1 = J2, which satisfies the coupling.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use super::error::HandError;
use super::posture::{HandPosture, JOINT_NAMES, N_JOINTS};
use crate::kinematics::{
    load_urdf_file, IkConfig, IkSolver, IkTarget, JointLimits, NullSpaceObjective, RobotModel, SerialChain,
};

/// The five fingers, in the order of fingertip arrays (`[f64; 5]` forces, tips).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Finger {
    Thumb,
    Index,
    Middle,
    Ring,
    Little,
}

impl Finger {
    pub const ALL: [Finger; 5] = [Finger::Thumb, Finger::Index, Finger::Middle, Finger::Ring, Finger::Little];

    /// Position in fingertip arrays.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Joint-name prefix (`TH`, `FF`, `MF`, `RF`, `LF`).
    pub fn prefix(self) -> &'static str {
        match self {
            Finger::Thumb => "TH",
            Finger::Index => "FF",
            Finger::Middle => "MF",
            Finger::Ring => "RF",
            Finger::Little => "LF",
        }
    }

    /// Lower-case name as in files and messages.
    pub fn name(self) -> &'static str {
        match self {
            Finger::Thumb => "thumb",
            Finger::Index => "index",
            Finger::Middle => "middle",
            Finger::Ring => "ring",
            Finger::Little => "little",
        }
    }

    /// The canonical indices of this finger's joints.
    pub fn joints(self) -> std::ops::Range<usize> {
        match self {
            Finger::Index => 2..6,
            Finger::Middle => 6..10,
            Finger::Ring => 10..14,
            Finger::Little => 14..19,
            Finger::Thumb => 19..24,
        }
    }
}

/// One finger's chains with the canonical index of each chain variable.
#[derive(Debug, Clone)]
struct FingerKinematics {
    /// J1 independent: for FK of any posture.
    fk: SerialChain,
    fk_canon: Vec<usize>,
    /// J1 mimics J2: for IK.
    ik: SerialChain,
    ik_canon: Vec<usize>,
}

/// A Shadow hand: limits, speeds and fingertip kinematics in the palm frame.
#[derive(Debug, Clone)]
pub struct HandModel {
    pub urdf_path: PathBuf,
    /// Position limits in the canonical order (rad).
    pub limits: [JointLimits; N_JOINTS],
    /// Velocity limits in the canonical order (rad/s), from the URDF's `<limit velocity>`.
    pub max_speed_rad_s: [f64; N_JOINTS],
    fingers: Vec<FingerKinematics>,
}

/// Default repository path of the right hand's URDF.
pub const RIGHT_HAND_URDF: &str = "config/robots/shadow_hand_right.urdf";

pub(crate) fn matches_name(candidate: &str, name: &str) -> bool {
    candidate == name || candidate.strip_suffix(name).is_some_and(|p| p.ends_with('_'))
}

impl HandModel {
    /// Loads a Shadow hand URDF (joint names `WRJ2` or prefixed `rh_WRJ2`, links `palm` and
    /// `FFtip`..`THtip`).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, HandError> {
        let path = path.as_ref();
        let model = load_urdf_file(path)?;
        let err = |reason: String| HandError::Model { path: path.to_path_buf(), reason };
        let find_joint = |name: &str| -> Result<usize, HandError> {
            let found: Vec<usize> =
                (0..model.joints.len()).filter(|&j| matches_name(&model.joints[j].name, name)).collect();
            match found.as_slice() {
                [j] => Ok(*j),
                [] => {
                    Err(err(format!("Shadow hand joint `{name}` not found (named `{name}` or `*_{name}`)")))
                }
                _ => Err(err(format!("Shadow hand joint `{name}` is ambiguous"))),
            }
        };
        let find_link = |name: &str| -> Result<String, HandError> {
            model
                .links
                .iter()
                .find(|l| matches_name(&l.name, name))
                .map(|l| l.name.clone())
                .ok_or_else(|| err(format!("link `{name}` not found")))
        };
        let mut limits = [JointLimits::UNLIMITED; N_JOINTS];
        // A joint without a velocity limit moves at most 2 rad/s.
        let mut max_speed_rad_s = [2.0; N_JOINTS];
        for (i, name) in JOINT_NAMES.iter().enumerate() {
            let j = find_joint(name)?;
            limits[i] = model.joints[j].limits;
            if !limits[i].is_bounded() {
                return Err(err(format!("joint `{name}` has no position limits")));
            }
            if let Some(v) = model.joints[j].max_velocity {
                max_speed_rad_s[i] = v;
            }
        }
        let mut free_j1: RobotModel = model.clone();
        for j in free_j1.joints.iter_mut() {
            if ["FFJ1", "MFJ1", "RFJ1", "LFJ1"].iter().any(|n| matches_name(&j.name, n)) {
                j.mimic = None;
            }
        }
        let palm = find_link("palm")?;
        let canon_of = |chain: &SerialChain| -> Result<Vec<usize>, HandError> {
            chain
                .joint_names()
                .iter()
                .map(|n| {
                    super::posture::joint_index(n)
                        .ok_or_else(|| err(format!("chain joint `{n}` is not a Shadow hand joint")))
                })
                .collect()
        };
        let mut fingers = Vec::with_capacity(5);
        for f in Finger::ALL {
            let tip = find_link(&format!("{}tip", f.prefix()))?;
            let fk = SerialChain::new(&free_j1, &palm, &tip)?;
            let ik = SerialChain::new(&model, &palm, &tip)?;
            let fk_canon = canon_of(&fk)?;
            let ik_canon = canon_of(&ik)?;
            fingers.push(FingerKinematics { fk, fk_canon, ik, ik_canon });
        }
        Ok(Self { urdf_path: path.to_path_buf(), limits, max_speed_rad_s, fingers })
    }

    /// Fingertip position of `finger` in the palm frame (m). The wrist does not move the palm
    /// frame, so it plays no part.
    pub fn fingertip_m(&self, posture: &HandPosture, finger: Finger) -> Vector3<f64> {
        let k = &self.fingers[finger.index()];
        let mut q = [0.0; 6];
        for (v, &c) in q.iter_mut().zip(&k.fk_canon) {
            *v = posture.q_rad[c];
        }
        k.fk.fk_frame(&q[..k.fk_canon.len()]).pos
    }

    /// All five fingertips (thumb, index, middle, ring, little) in the palm frame (m).
    pub fn fingertips_m(&self, posture: &HandPosture) -> [Vector3<f64>; 5] {
        Finger::ALL.map(|f| self.fingertip_m(posture, f))
    }

    /// The points of a finger's drawing in the palm frame: the origin of each joint, then the
    /// tip (m).
    pub fn finger_points_m(&self, posture: &HandPosture, finger: Finger) -> Vec<Vector3<f64>> {
        let k = &self.fingers[finger.index()];
        let q: Vec<f64> = k.fk_canon.iter().map(|&c| posture.q_rad[c]).collect();
        let mut pts: Vec<Vector3<f64>> = (0..q.len()).map(|v| k.fk.joint_frame(&q, v).pos).collect();
        pts.push(k.fk.fk_frame(&q).pos);
        pts
    }

    /// A position-only fingertip IK solver per finger; redundancy (the thumb's) is resolved
    /// towards `rest`, so that solutions do not depend on the path that led to them.
    pub fn fingertip_ik(&self, rest: &HandPosture) -> FingertipIk {
        let solvers = self
            .fingers
            .iter()
            .map(|k| {
                let config = IkConfig {
                    tolerance: 2e-5,
                    timeout: std::time::Duration::from_secs(1),
                    max_iterations: 200,
                    max_restarts: 4,
                    ..IkConfig::default()
                };
                (IkSolver::new(k.ik.clone(), config), k.ik_canon.clone())
            })
            .collect();
        FingertipIk { solvers, rest: *rest }
    }
}

/// Position-only IK for each fingertip (palm frame), one solver per finger. The J1 = J2
/// split of the URDF's mimic keeps the solution coupled; the thumb's redundancy is resolved
/// towards the seed posture.
pub struct FingertipIk {
    solvers: Vec<(IkSolver, Vec<usize>)>,
    rest: HandPosture,
}

impl FingertipIk {
    /// Moves `posture`'s joints of `finger` so that its tip reaches `target_palm_m`, starting
    /// from the rest posture (so the result does not depend on `posture`'s previous values),
    /// then from the posture if that fails. Returns the remaining position error (m); the
    /// posture is updated with the best solution found (within the limits).
    pub fn solve(
        &mut self,
        finger: Finger,
        target_palm_m: &Vector3<f64>,
        posture: &mut HandPosture,
    ) -> Result<f64, HandError> {
        let (solver, canon) = &mut self.solvers[finger.index()];
        // From the rest posture first: the solution is then a function of the target alone.
        // If that attempt ends in a local minimum, try again from the posture's own values.
        let q_rest: Vec<f64> = canon.iter().map(|&c| self.rest.q_rad[c]).collect();
        solver.config.null_space =
            vec![NullSpaceObjective::RestPosture { q_rest: q_rest.clone(), gain: 0.05 }];
        let mut r = solver.solve(&IkTarget::Position(*target_palm_m), &q_rest)?;
        if r.position_error_m > 1e-4 {
            let warm: Vec<f64> = canon.iter().map(|&c| posture.q_rad[c]).collect();
            let again = solver.solve(&IkTarget::Position(*target_palm_m), &warm)?;
            if again.position_error_m < r.position_error_m {
                r = again;
            }
        }
        for (&c, v) in canon.iter().zip(&r.q) {
            posture.q_rad[c] = *v;
        }
        if finger != Finger::Thumb {
            // The mimic J1 follows J2.
            let j = finger.joints();
            posture.q_rad[j.end - 1] = posture.q_rad[j.end - 2];
        }
        Ok(r.position_error_m)
    }
}
