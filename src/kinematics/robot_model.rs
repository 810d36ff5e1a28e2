//! The kinematic tree of a robot: links connected by joints, as read from a URDF
//! (see [`crate::kinematics::urdf_loader`]). Frames follow URDF: each joint's origin is the
//! pose of the joint frame in its parent link's frame (`parent_from_joint`), the joint moves
//! about/along `axis` given in the joint frame, and the child link frame is the moved joint frame.

use nalgebra::{Isometry3, Unit, Vector3};

use super::error::KinematicsError;

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about `axis` with position limits.
    Revolute,
    /// Rotation about `axis` without position limits.
    Continuous,
    /// Translation along `axis` (metres).
    Prismatic,
    Fixed,
    /// Loaded so the tree is complete, but not usable inside a serial chain.
    Floating,
    Planar,
    Spherical,
}

impl JointKind {
    /// True for the single-variable joints a serial chain can model.
    pub fn is_single_dof(self) -> bool {
        matches!(self, Self::Revolute | Self::Continuous | Self::Prismatic)
    }
    pub fn name(self) -> &'static str {
        match self {
            Self::Revolute => "revolute",
            Self::Continuous => "continuous",
            Self::Prismatic => "prismatic",
            Self::Fixed => "fixed",
            Self::Floating => "floating",
            Self::Planar => "planar",
            Self::Spherical => "spherical",
        }
    }
}

/// Position limits of one joint (radians or metres). A side without a limit is infinite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    pub lower: f64,
    pub upper: f64,
}

impl JointLimits {
    pub const UNLIMITED: Self = Self { lower: f64::NEG_INFINITY, upper: f64::INFINITY };
    pub fn is_bounded(&self) -> bool {
        self.lower.is_finite() && self.upper.is_finite()
    }
    /// A finite range for sampling and for the "middle of the limits": infinite sides are
    /// replaced by +-pi (a full turn for revolute joints; +-pi m would be silly for a
    /// prismatic joint but such joints always carry limits in practice).
    pub fn sampling_range(&self) -> (f64, f64) {
        let lo = if self.lower.is_finite() { self.lower } else { -std::f64::consts::PI };
        let hi = if self.upper.is_finite() { self.upper } else { std::f64::consts::PI };
        (lo, hi.max(lo))
    }
    pub fn contains(&self, q: f64) -> bool {
        q >= self.lower && q <= self.upper
    }
}

/// `q_this = multiplier * q_master + offset` (URDF `<mimic>`), resolved to a non-mimic master.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MimicRule {
    pub master: usize,
    pub multiplier: f64,
    pub offset: f64,
}

/// A simple collision shape in its link's frame (metres).
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeKind {
    Sphere {
        radius: f64,
    },
    /// Full side lengths.
    Box {
        size: Vector3<f64>,
    },
    /// Along the shape's z axis, centred.
    Cylinder {
        radius: f64,
        length: f64,
    },
    Capsule {
        radius: f64,
        length: f64,
    },
    /// Meshes are kept by name only; collision checking uses the primitive shapes.
    Mesh {
        filename: String,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct LinkShape {
    pub link_from_shape: Isometry3<f64>,
    pub shape: ShapeKind,
}

#[derive(Debug, Clone)]
pub struct Link {
    pub name: String,
    /// Index of the joint whose child this link is; `None` for a root.
    pub parent_joint: Option<usize>,
    pub child_joints: Vec<usize>,
    pub collisions: Vec<LinkShape>,
    /// `<inertial><mass>` (kg), when the URDF gives a positive one.
    pub mass_kg: Option<f64>,
}

#[derive(Debug, Clone)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub parent_link: usize,
    pub child_link: usize,
    pub parent_from_joint: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    pub limits: JointLimits,
    /// `<limit effort>` (N m or N) and `<limit velocity>` (rad/s or m/s), when positive.
    pub effort: Option<f64>,
    pub max_velocity: Option<f64>,
    pub mimic: Option<MimicRule>,
}

/// A robot as a forest of links (normally one tree). Built by the URDF loader, which checks
/// that every link has at most one parent and that there are no cycles.
#[derive(Debug, Clone)]
pub struct RobotModel {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
}

impl RobotModel {
    pub fn link_index(&self, name: &str) -> Result<usize, KinematicsError> {
        self.links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| KinematicsError::UnknownLink(name.to_string()))
    }
    pub fn joint_index(&self, name: &str) -> Result<usize, KinematicsError> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| KinematicsError::UnknownJoint(name.to_string()))
    }
    /// Links without a parent joint.
    pub fn roots(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.links.len()).filter(|&i| self.links[i].parent_joint.is_none())
    }
    /// Joints from the root down to `link` (root first).
    pub fn joints_from_root(&self, link: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut l = link;
        while let Some(j) = self.links[l].parent_joint {
            path.push(j);
            l = self.joints[j].parent_link;
        }
        path.reverse();
        path
    }
    /// Names of the joints that are independent variables (single-DOF, not mimic).
    pub fn actuated_joints(&self) -> impl Iterator<Item = &Joint> + '_ {
        self.joints.iter().filter(|j| j.kind.is_single_dof() && j.mimic.is_none())
    }
}

impl RobotModel {
    /// Pose of every link in the frame of its tree's root (`root_from_link`), for joint values
    /// indexed by joint (mimic joints follow their masters; other joints' entries are ignored).
    /// Allocates; meant for collision checking and drawing, not for the IK loop.
    pub fn link_poses(&self, q_by_joint: &[f64]) -> Vec<super::frame::Frame> {
        use super::frame::Frame;
        let mut poses = vec![Frame::IDENTITY; self.links.len()];
        let mut stack: Vec<usize> = self.roots().collect();
        while let Some(l) = stack.pop() {
            for &j in &self.links[l].child_joints {
                let joint = &self.joints[j];
                let value = match joint.mimic {
                    Some(m) => m.multiplier * q_by_joint.get(m.master).copied().unwrap_or(0.0) + m.offset,
                    None => q_by_joint.get(j).copied().unwrap_or(0.0),
                };
                let mut t = poses[l].compose(&Frame::from_isometry(&joint.parent_from_joint));
                match joint.kind {
                    JointKind::Revolute | JointKind::Continuous => {
                        t.rot *= Frame::rotation_about(&joint.axis, value)
                    }
                    JointKind::Prismatic => t.pos += t.rot * (joint.axis.into_inner() * value),
                    _ => {}
                }
                poses[joint.child_link] = t;
                stack.push(joint.child_link);
            }
        }
        poses
    }
}
