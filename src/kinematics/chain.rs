//! Serial chains between any two links of a [`RobotModel`], with forward kinematics and the
//! geometric Jacobian that do not allocate (the caller owns a [`ChainWorkspace`]).
//!
//! All poses are `base_from_*`: expressed in the base link's frame. The path may go up the tree
//! (from the base towards the root) and then down (to the tip), so a chain from one hand to the
//! other through a torso works; joints traversed upwards move with the opposite sign.
//! Mimic joints whose master is on the chain add to the master's Jacobian column; a mimic joint
//! whose master is not on the chain stays at its offset.

use nalgebra::{Isometry3, Matrix6xX, Vector3};

use super::error::KinematicsError;
use super::frame::Frame;
use super::robot_model::{JointKind, JointLimits, RobotModel};

#[derive(Debug, Clone)]
struct Segment {
    /// Pose of this joint's frame in the previous moving joint's (moved) frame.
    prev_from_joint: Frame,
    /// Unit axis in the joint frame, sign-adjusted for joints traversed upwards.
    axis: Vector3<f64>,
    prismatic: bool,
    /// Index of the chain variable that drives this joint, or `None` (fixed at `offset`).
    var: Option<usize>,
    multiplier: f64,
    offset: f64,
    /// `prev_from_joint` has an identity rotation (true for most URDFs): compose cheaply.
    pure_translation: bool,
    /// The axis is +-x, +-y or +-z: index and sign, for a rotation of two columns only.
    principal_axis: Option<(usize, f64)>,
}

#[inline]
fn compose_segment(t: &mut Frame, seg: &Segment) {
    if seg.pure_translation {
        t.pos += t.rot * seg.prev_from_joint.pos;
    } else {
        *t = t.compose(&seg.prev_from_joint);
    }
}

/// A serial kinematic chain from `base_link` to `tip_link`.
#[derive(Debug, Clone)]
pub struct SerialChain {
    base_link: String,
    tip_link: String,
    segments: Vec<Segment>,
    last_from_tip: Frame,
    joint_names: Vec<String>,
    limits: Vec<JointLimits>,
    kinds: Vec<JointKind>,
    /// For each variable, the index of its first segment (its joint frame).
    var_segment: Vec<usize>,
}

/// Preallocated buffers for [`SerialChain::fk_jacobian`].
#[derive(Debug, Clone)]
pub struct ChainWorkspace {
    axes_base: Vec<Vector3<f64>>,
    points_base: Vec<Vector3<f64>>,
    /// Geometric Jacobian, one `[vx, vy, vz, wx, wy, wz]` column per variable, in the base frame,
    /// for the tip origin.
    pub jacobian: Vec<[f64; 6]>,
}

impl SerialChain {
    /// The chain of joints between two named links.
    pub fn new(model: &RobotModel, base_link: &str, tip_link: &str) -> Result<Self, KinematicsError> {
        Self::new_with_locked(model, base_link, tip_link, &[])
    }

    /// Like [`Self::new`], with the named joints locked at zero (e.g. a hand's wrist joints in
    /// an arm chain that ends at a grasp frame of the hand).
    pub fn new_with_locked(
        model: &RobotModel,
        base_link: &str,
        tip_link: &str,
        locked: &[&str],
    ) -> Result<Self, KinematicsError> {
        for name in locked {
            model.joint_index(name)?;
        }
        let b = model.link_index(base_link)?;
        let t = model.link_index(tip_link)?;
        let up_b = model.joints_from_root(b);
        let up_t = model.joints_from_root(t);
        let root_of =
            |link: usize, path: &[usize]| path.first().map_or(link, |&j| model.joints[j].parent_link);
        if root_of(b, &up_b) != root_of(t, &up_t) {
            return Err(KinematicsError::NoPath { base: base_link.into(), tip: tip_link.into() });
        }
        let common = up_b.iter().zip(&up_t).take_while(|(x, y)| x == y).count();
        // (joint, traversed downwards?)
        let path: Vec<(usize, bool)> = up_b[common..]
            .iter()
            .rev()
            .map(|&j| (j, false))
            .chain(up_t[common..].iter().map(|&j| (j, true)))
            .collect();

        let mut joint_names = Vec::new();
        let mut limits = Vec::new();
        let mut kinds = Vec::new();
        let mut var_of_joint = std::collections::HashMap::new();
        for &(j, _) in &path {
            let joint = &model.joints[j];
            if matches!(joint.kind, JointKind::Floating | JointKind::Planar | JointKind::Spherical) {
                return Err(KinematicsError::UnsupportedJoint {
                    base: base_link.into(),
                    tip: tip_link.into(),
                    joint: joint.name.clone(),
                    kind: joint.kind.name().into(),
                });
            }
            if joint.kind.is_single_dof() && joint.mimic.is_none() && !locked.contains(&joint.name.as_str()) {
                var_of_joint.insert(j, joint_names.len());
                joint_names.push(joint.name.clone());
                limits.push(joint.limits);
                kinds.push(joint.kind);
            }
        }
        if joint_names.is_empty() {
            return Err(KinematicsError::NoDof { base: base_link.into(), tip: tip_link.into() });
        }

        let mut segments = Vec::new();
        let mut var_segment = vec![usize::MAX; joint_names.len()];
        let mut pending = Frame::IDENTITY;
        for &(j, down) in &path {
            let joint = &model.joints[j];
            let origin = Frame::from_isometry(&joint.parent_from_joint);
            if !joint.kind.is_single_dof() {
                pending = pending.compose(&if down { origin } else { origin.inverse() });
                continue;
            }
            let (var, multiplier, offset) = match joint.mimic {
                None => (var_of_joint.get(&j).copied(), 1.0, 0.0),
                Some(m) => (var_of_joint.get(&m.master).copied(), m.multiplier, m.offset),
            };
            let sign = if down { 1.0 } else { -1.0 };
            if down {
                pending = pending.compose(&origin);
            }
            if let Some(v) = var {
                if var_segment[v] == usize::MAX {
                    var_segment[v] = segments.len();
                }
            }
            let pure_translation = (pending.rot - nalgebra::Matrix3::identity()).abs().max() == 0.0;
            let a = joint.axis.into_inner() * sign;
            let principal_axis = (0..3).find_map(|k| {
                let others_zero = (0..3).all(|o| o == k || a[o] == 0.0);
                (others_zero && a[k].abs() == 1.0).then(|| (k, a[k]))
            });
            segments.push(Segment {
                pure_translation,
                principal_axis,
                prev_from_joint: pending,
                axis: joint.axis.into_inner() * sign,
                prismatic: joint.kind == JointKind::Prismatic,
                var,
                multiplier,
                offset,
            });
            pending = if down { Frame::IDENTITY } else { origin.inverse() };
        }
        Ok(Self {
            base_link: base_link.into(),
            tip_link: tip_link.into(),
            segments,
            last_from_tip: pending,
            joint_names,
            limits,
            kinds,
            var_segment,
        })
    }

    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }
    pub fn base_link(&self) -> &str {
        &self.base_link
    }
    pub fn tip_link(&self) -> &str {
        &self.tip_link
    }
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }
    pub fn limits(&self) -> &[JointLimits] {
        &self.limits
    }
    pub fn joint_kinds(&self) -> &[JointKind] {
        &self.kinds
    }

    /// Index of the variable driven by the named joint.
    pub fn variable_index(&self, joint: &str) -> Option<usize> {
        self.joint_names.iter().position(|n| n == joint)
    }

    /// Replaces the position limits (e.g. tighter software limits of a cell).
    pub fn set_limits(&mut self, limits: &[JointLimits]) -> Result<(), KinematicsError> {
        self.check_dof(limits.len())?;
        self.limits.copy_from_slice(limits);
        Ok(())
    }

    /// The middle of the limits (TRAC-IK's seed); infinite sides count as +-pi.
    pub fn mid_configuration(&self) -> Vec<f64> {
        self.limits
            .iter()
            .map(|l| {
                let (a, b) = l.sampling_range();
                0.5 * (a + b)
            })
            .collect()
    }

    pub fn check_dof(&self, n: usize) -> Result<(), KinematicsError> {
        if n == self.dof() {
            Ok(())
        } else {
            Err(KinematicsError::DofMismatch { expected: self.dof(), got: n })
        }
    }

    pub fn workspace(&self) -> ChainWorkspace {
        ChainWorkspace {
            axes_base: vec![Vector3::zeros(); self.segments.len()],
            points_base: vec![Vector3::zeros(); self.segments.len()],
            jacobian: vec![[0.0; 6]; self.dof()],
        }
    }

    #[inline]
    fn joint_value(seg: &Segment, q: &[f64]) -> f64 {
        match seg.var {
            Some(v) => seg.multiplier * q[v] + seg.offset,
            None => seg.offset,
        }
    }

    #[inline]
    fn advance(t: &mut Frame, seg: &Segment, value: f64) {
        if seg.prismatic {
            t.pos += t.rot * (seg.axis * value);
        } else if let Some((k, sign)) = seg.principal_axis {
            // R * Rot_k(theta) mixes the two columns other than k.
            let (s, c) = (sign * value).sin_cos();
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let ci = t.rot.column(i).into_owned();
            let cj = t.rot.column(j).into_owned();
            t.rot.set_column(i, &(ci * c + cj * s));
            t.rot.set_column(j, &(cj * c - ci * s));
        } else {
            t.rot *= Frame::rotation_about(&seg.axis, value);
        }
    }

    /// `base_from_tip` for joint values `q` (radians / metres), as a [`Frame`]. Panics if `q`
    /// is shorter than [`Self::dof`]; use [`Self::check_dof`] on user input.
    #[inline]
    pub fn fk_frame(&self, q: &[f64]) -> Frame {
        let mut t = Frame::IDENTITY;
        for seg in &self.segments {
            compose_segment(&mut t, seg);
            Self::advance(&mut t, seg, Self::joint_value(seg, q));
        }
        t.compose(&self.last_from_tip)
    }

    /// `base_from_tip` for joint values `q`.
    pub fn fk(&self, q: &[f64]) -> Isometry3<f64> {
        self.fk_frame(q).to_isometry()
    }

    /// Pose of the frame of variable `var`'s joint (after its motion) in the base frame, e.g.
    /// the elbow. Does not allocate.
    pub fn joint_frame(&self, q: &[f64], var: usize) -> Frame {
        let stop = self.var_segment[var];
        let mut t = Frame::IDENTITY;
        for seg in &self.segments[..=stop] {
            compose_segment(&mut t, seg);
            Self::advance(&mut t, seg, Self::joint_value(seg, q));
        }
        t
    }

    /// Forward kinematics and the geometric Jacobian in one pass, into `ws.jacobian`. Returns
    /// `base_from_tip`. Does not allocate.
    #[inline]
    pub fn fk_jacobian(&self, q: &[f64], ws: &mut ChainWorkspace) -> Frame {
        let mut t = Frame::IDENTITY;
        let n = self.segments.len();
        let (axes, points) = (&mut ws.axes_base[..n], &mut ws.points_base[..n]);
        for ((seg, axis), point) in self.segments.iter().zip(axes.iter_mut()).zip(points.iter_mut()) {
            compose_segment(&mut t, seg);
            *axis = match seg.principal_axis {
                Some((k, sign)) => t.rot.column(k) * sign,
                None => t.rot * seg.axis,
            };
            *point = t.pos;
            Self::advance(&mut t, seg, Self::joint_value(seg, q));
        }
        let tip = t.compose(&self.last_from_tip);
        for c in ws.jacobian.iter_mut() {
            *c = [0.0; 6];
        }
        for (i, seg) in self.segments.iter().enumerate() {
            let Some(v) = seg.var else { continue };
            let z = ws.axes_base[i] * seg.multiplier;
            let c = &mut ws.jacobian[v];
            if seg.prismatic {
                c[0] += z.x;
                c[1] += z.y;
                c[2] += z.z;
            } else {
                let lin = z.cross(&(tip.pos - ws.points_base[i]));
                c[0] += lin.x;
                c[1] += lin.y;
                c[2] += lin.z;
                c[3] += z.x;
                c[4] += z.y;
                c[5] += z.z;
            }
        }
        tip
    }

    /// The Jacobian of the last [`Self::fk_jacobian`] call as a matrix (allocates).
    pub fn jacobian_matrix(ws: &ChainWorkspace) -> Matrix6xX<f64> {
        Matrix6xX::from_fn(ws.jacobian.len(), |r, c| ws.jacobian[c][r])
    }
}
