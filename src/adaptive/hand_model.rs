//! Adaptive-hand descriptions loaded from `config/adaptive/*.yaml`.
//!
//! A hand is a set of tendon-driven, spring-loaded fingers, each driven by one motor through a
//! pulley. Planar hands (T42 variants, P3) have fingers in the hand's x-y plane; the hand frame
//! has its origin at the palm centre, +y pointing from the palm towards the fingertips and +x
//! to the hand's right. Units: metres, radians, newtons, newton-metres.
//!
//! Loading never panics: a malformed file yields a [`HandModelError`] naming the file and the
//! line/column (YAML syntax or type errors) or the element (`fingers[1].phalanges[0]`) and why.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Why a hand file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum HandModelError {
    #[error("{path}: cannot read: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}:{line}:{column}: {message}")]
    Syntax { path: PathBuf, line: usize, column: usize, message: String },
    #[error("{path}: {element}: {message}")]
    Invalid { path: PathBuf, element: String, message: String },
    #[error("no hand named '{name}' in {dir} (known: {known})")]
    Unknown { name: String, dir: PathBuf, known: String },
}

/// How a finger joint is built. A flexure with `flexure_length_m` bends with constant
/// curvature over that length (the smooth-curvature model at its lowest order, planar hands);
/// without it, it is lumped into a pin at the phalanx base with the flexure's bending stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JointKind {
    Pin,
    Flexure,
}

/// Which side of the palm a planar finger sits on; it flexes towards the palm centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Left,
    Right,
}

/// One phalanx and the joint at its base.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Phalanx {
    pub length_m: f64,
    pub joint: JointKind,
    pub stiffness_nm_per_rad: f64,
    /// Moment arm of the tendon about this joint.
    pub tendon_radius_m: f64,
    /// Spring rest angle (flexion, 0 = straight).
    #[serde(default)]
    pub rest_rad: f64,
    /// Flexion limits [min, max].
    pub limits_rad: [f64; 2],
    /// Planar hands: length of a flexure joint's bending strip, modelled with constant curvature
    /// (the first part of the phalanx); without it the flexure is a pin at the phalanx base.
    #[serde(default)]
    pub flexure_length_m: Option<f64>,
    /// Spatial hands: the out-of-plane (lateral) bending stiffness of a flexure joint.
    #[serde(default)]
    pub lateral_stiffness_nm_per_rad: Option<f64>,
    /// Spatial hands: the largest lateral bend of a flexure (default 0.3 rad).
    #[serde(default)]
    pub lateral_limit_rad: Option<f64>,
}

/// One finger: base position in the hand frame, side, phalanges from the palm outwards.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Finger {
    pub name: String,
    /// Base (first joint) position in the hand frame, [x, y] for planar hands, [x, y, z] for
    /// spatial ones.
    pub base_m: Vec<f64>,
    #[serde(default)]
    pub side: Option<Side>,
    /// For spatial hands: the finger's flexion plane azimuth about the palm normal.
    #[serde(default)]
    pub azimuth_rad: f64,
    /// Index into `motors` of the motor that pulls this finger's tendon.
    pub motor: usize,
    /// Index into `motors` of the abduction motor rotating this finger's base, if any.
    #[serde(default)]
    pub abduction_motor: Option<usize>,
    /// Sign of this finger's base rotation for positive abduction motor motion.
    #[serde(default = "one")]
    pub abduction_sign: f64,
    pub phalanges: Vec<Phalanx>,
    /// Where on the distal phalanx (fraction of its length) the grasp should touch.
    pub pad_fraction: f64,
    /// Spatial hands: half the width of the distal pad (default 0.01 m).
    #[serde(default)]
    pub pad_half_width_m: Option<f64>,
    /// Spatial hands: normal stiffness of the soft distal pad (default 1500 N/m).
    #[serde(default)]
    pub pad_stiffness_n_per_m: Option<f64>,
    /// Spatial hands: shear stiffness of the soft distal pad, per tangential direction
    /// (default 500 N/m).
    #[serde(default)]
    pub pad_shear_stiffness_n_per_m: Option<f64>,
}

fn one() -> f64 {
    1.0
}

/// One Dynamixel servo.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motor {
    pub name: String,
    /// Servo model, e.g. "MX-28".
    pub model: String,
    /// Bus id.
    pub id: u8,
    /// Dynamixel protocol version (1 for RX/MX on protocol 1 firmware, 2 for X series).
    pub protocol: u8,
    /// Tendon spool radius.
    pub spool_radius_m: f64,
    /// Usable travel [min, max] of the output shaft, measured from the fingers-open zero.
    pub range_rad: [f64; 2],
    pub stall_torque_nm: f64,
    /// Encoder ticks per revolution (4096 for MX/X, 1024 for RX).
    pub ticks_per_rev: u32,
    /// Gear backlash of the output shaft (used by the rougher experiment model).
    pub backlash_rad: f64,
    /// Position noise, standard deviation (experiment model).
    pub noise_rad: f64,
}

/// Geometry of the hand: planar (x-y plane) or spatial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HandKind {
    Planar,
    Spatial,
}

/// A whole hand description.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandModel {
    pub hand: String,
    pub description: String,
    pub kind: HandKind,
    /// Coulomb friction between finger pads and object.
    pub friction: f64,
    pub fingers: Vec<Finger>,
    pub motors: Vec<Motor>,
    /// Extra tendon tension above the wrist-offset load, applied to secure the grasp.
    pub grasp_preload_n: f64,
    /// Fraction of stall torque the driver allows (0.4 in the public OpenHand driver).
    #[serde(default = "default_torque_fraction")]
    pub torque_limit_fraction: f64,
    /// Where each number came from (free text per field group).
    #[serde(default)]
    pub sources: std::collections::BTreeMap<String, String>,
}

fn default_torque_fraction() -> f64 {
    0.4
}

impl HandModel {
    /// Parses a hand from YAML text; `path` is used in error messages only.
    pub fn from_yaml_str(text: &str, path: &Path) -> Result<Self, HandModelError> {
        let hand: HandModel = serde_yaml::from_str(text).map_err(|e| {
            let (line, column) = e.location().map(|l| (l.line(), l.column())).unwrap_or((0, 0));
            HandModelError::Syntax { path: path.to_path_buf(), line, column, message: e.to_string() }
        })?;
        hand.validate(path)?;
        Ok(hand)
    }

    /// Loads and validates a hand file.
    pub fn load(path: &Path) -> Result<Self, HandModelError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| HandModelError::Io { path: path.to_path_buf(), source })?;
        Self::from_yaml_str(&text, path)
    }

    /// Loads `DIR/NAME.yaml`, listing the known names when it does not exist.
    pub fn load_named(dir: &Path, name: &str) -> Result<Self, HandModelError> {
        let path = dir.join(format!("{name}.yaml"));
        if !path.exists() {
            let mut known: Vec<String> = std::fs::read_dir(dir)
                .map(|rd| {
                    rd.filter_map(|e| e.ok())
                        .filter_map(|e| {
                            let p = e.path();
                            if p.extension()? != "yaml" {
                                return None;
                            }
                            Some(p.file_stem()?.to_string_lossy().into_owned())
                        })
                        .collect()
                })
                .unwrap_or_default();
            known.sort();
            return Err(HandModelError::Unknown {
                name: name.to_string(),
                dir: dir.to_path_buf(),
                known: known.join(", "),
            });
        }
        Self::load(&path)
    }

    /// The default directory of hand files: `config/adaptive` under the asset root.
    pub fn default_dir() -> PathBuf {
        crate::assets::resolve("config/adaptive")
    }

    fn validate(&self, path: &Path) -> Result<(), HandModelError> {
        let bad = |element: String, message: String| HandModelError::Invalid {
            path: path.to_path_buf(),
            element,
            message,
        };
        if !(self.friction > 0.0 && self.friction.is_finite()) {
            return Err(bad("friction".into(), format!("must be > 0, got {}", self.friction)));
        }
        if self.fingers.is_empty() {
            return Err(bad("fingers".into(), "at least one finger is needed".into()));
        }
        if self.motors.is_empty() {
            return Err(bad("motors".into(), "at least one motor is needed".into()));
        }
        if !(self.torque_limit_fraction > 0.0 && self.torque_limit_fraction <= 1.0) {
            return Err(bad(
                "torque_limit_fraction".into(),
                format!("must be in (0, 1], got {}", self.torque_limit_fraction),
            ));
        }
        let dim = match self.kind {
            HandKind::Planar => 2,
            HandKind::Spatial => 3,
        };
        for (i, f) in self.fingers.iter().enumerate() {
            let el = format!("fingers[{i}] ({})", f.name);
            if f.base_m.len() != dim {
                return Err(bad(
                    format!("{el}.base_m"),
                    format!("needs {dim} coordinates for a {:?} hand, got {}", self.kind, f.base_m.len()),
                ));
            }
            if self.kind == HandKind::Planar && f.side.is_none() {
                return Err(bad(format!("{el}.side"), "planar fingers need side: left|right".into()));
            }
            if f.motor >= self.motors.len() {
                return Err(bad(
                    format!("{el}.motor"),
                    format!("index {} but only {} motors", f.motor, self.motors.len()),
                ));
            }
            if let Some(a) = f.abduction_motor {
                if a >= self.motors.len() {
                    return Err(bad(
                        format!("{el}.abduction_motor"),
                        format!("index {a} but only {} motors", self.motors.len()),
                    ));
                }
            }
            if f.phalanges.is_empty() {
                return Err(bad(format!("{el}.phalanges"), "at least one phalanx".into()));
            }
            if !(f.pad_fraction > 0.0 && f.pad_fraction < 1.0) {
                return Err(bad(
                    format!("{el}.pad_fraction"),
                    format!("must be in (0, 1), got {}", f.pad_fraction),
                ));
            }
            if self.kind == HandKind::Spatial {
                if f.phalanges.len() != 2 {
                    return Err(bad(
                        format!("{el}.phalanges"),
                        format!("spatial fingers need exactly 2 phalanges, got {}", f.phalanges.len()),
                    ));
                }
                if !f
                    .phalanges
                    .iter()
                    .any(|p| p.joint == JointKind::Flexure && p.lateral_stiffness_nm_per_rad.is_some())
                {
                    return Err(bad(
                        format!("{el}.phalanges"),
                        "spatial fingers need a flexure with lateral_stiffness_nm_per_rad (its out-of-plane bend)"
                            .into(),
                    ));
                }
                for (name, v) in [
                    ("pad_half_width_m", f.pad_half_width_m),
                    ("pad_stiffness_n_per_m", f.pad_stiffness_n_per_m),
                    ("pad_shear_stiffness_n_per_m", f.pad_shear_stiffness_n_per_m),
                ] {
                    if let Some(v) = v {
                        if !(v > 0.0 && v.is_finite()) {
                            return Err(bad(format!("{el}.{name}"), format!("must be > 0, got {v}")));
                        }
                    }
                }
            }
            for (j, p) in f.phalanges.iter().enumerate() {
                let pel = format!("{el}.phalanges[{j}]");
                if let Some(lf) = p.flexure_length_m {
                    if !(lf > 0.0 && lf < p.length_m) {
                        return Err(bad(
                            format!("{pel}.flexure_length_m"),
                            format!("must be in (0, length_m = {}), got {lf}", p.length_m),
                        ));
                    }
                    if p.joint != JointKind::Flexure {
                        return Err(bad(
                            format!("{pel}.flexure_length_m"),
                            "only flexure joints have one".into(),
                        ));
                    }
                }
                for (name, v) in [
                    ("lateral_stiffness_nm_per_rad", p.lateral_stiffness_nm_per_rad),
                    ("lateral_limit_rad", p.lateral_limit_rad),
                ] {
                    if let Some(v) = v {
                        if !(v > 0.0 && v.is_finite()) {
                            return Err(bad(format!("{pel}.{name}"), format!("must be > 0, got {v}")));
                        }
                    }
                }
                for (name, v) in [
                    ("length_m", p.length_m),
                    ("stiffness_nm_per_rad", p.stiffness_nm_per_rad),
                    ("tendon_radius_m", p.tendon_radius_m),
                ] {
                    if !(v > 0.0 && v.is_finite()) {
                        return Err(bad(format!("{pel}.{name}"), format!("must be > 0, got {v}")));
                    }
                }
                if p.limits_rad[0] >= p.limits_rad[1] {
                    return Err(bad(
                        format!("{pel}.limits_rad"),
                        format!("min {} must be below max {}", p.limits_rad[0], p.limits_rad[1]),
                    ));
                }
            }
        }
        for (i, m) in self.motors.iter().enumerate() {
            let el = format!("motors[{i}] ({})", m.name);
            if m.protocol != 1 && m.protocol != 2 {
                return Err(bad(format!("{el}.protocol"), format!("must be 1 or 2, got {}", m.protocol)));
            }
            if m.range_rad[0] >= m.range_rad[1] {
                return Err(bad(
                    format!("{el}.range_rad"),
                    format!("min {} must be below max {}", m.range_rad[0], m.range_rad[1]),
                ));
            }
            if m.spool_radius_m.is_nan()
                || m.spool_radius_m <= 0.0
                || m.stall_torque_nm.is_nan()
                || m.stall_torque_nm <= 0.0
                || m.ticks_per_rev == 0
            {
                return Err(bad(el, "spool_radius_m, stall_torque_nm and ticks_per_rev must be > 0".into()));
            }
        }
        Ok(())
    }

    /// Motor angle (rad) to the OpenHand driver's normalised command in [0, 1].
    pub fn normalise(&self, motor: usize, angle_rad: f64) -> f64 {
        let [lo, hi] = self.motors[motor].range_rad;
        (angle_rad - lo) / (hi - lo)
    }

    /// All motors' angles (rad, motor order) to normalised commands ([`HandModel::normalise`]).
    pub fn normalise_all(&self, angles_rad: &[f64]) -> Vec<f64> {
        angles_rad.iter().enumerate().map(|(m, v)| self.normalise(m, *v)).collect()
    }

    /// Normalised command in [0, 1] back to a motor angle (rad).
    pub fn denormalise(&self, motor: usize, fraction: f64) -> f64 {
        let [lo, hi] = self.motors[motor].range_rad;
        lo + fraction * (hi - lo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_hands_load() {
        let dir = HandModel::default_dir();
        for name in ["t42_pp", "t42_pf", "t42_ff", "p3", "model_o"] {
            let h = HandModel::load_named(&dir, name).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(h.hand, name);
        }
    }

    #[test]
    fn syntax_error_has_location() {
        let err = HandModelError::to_string(
            &HandModel::from_yaml_str("hand: x\nkind: [\n", Path::new("bad.yaml")).unwrap_err(),
        );
        assert!(err.starts_with("bad.yaml:"), "{err}");
        assert!(err.contains(":2:") || err.contains(":3:"), "{err}");
    }

    #[test]
    fn invalid_value_names_element() {
        let dir = HandModel::default_dir();
        let text = std::fs::read_to_string(dir.join("t42_pp.yaml")).unwrap();
        let broken = text.replacen("motor: 1", "motor: 7", 1);
        let err = HandModel::from_yaml_str(&broken, Path::new("t.yaml")).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("fingers[1]") && msg.contains("motor"), "{msg}");
    }

    #[test]
    fn unknown_hand_lists_known() {
        let err = HandModel::load_named(&HandModel::default_dir(), "t43").unwrap_err();
        assert!(err.to_string().contains("t42_pp"), "{err}");
    }
}
