//! The bimanual cell: the cell URDF (two ceiling-mounted PA-10s with Shadow hands, frame, table)
//! plus `config/cell_geometry.yaml` (security box, rest postures, hand-over pose), with the
//! feasibility test the reach map uses: within limits, inside the security box, and clear of
//! the table, the frame bars and the other arm. Collision shapes come from the URDF's
//! `<collision>` primitives, turned into capsules (cylinders along their axis, boxes along their
//! longest side); meshes are ignored. Self-collision within one arm is checked between the
//! hand and the shoulder / upper arm only.

use std::path::Path;

use nalgebra::{Matrix3, Point3, Vector3};

use super::chain::SerialChain;
use super::collision::{capsule_box_clearance, capsule_capsule_clearance, Aabb, Capsule, OrientedBox};
use super::frame::Frame;
use super::robot_model::{RobotModel, ShapeKind};
use super::urdf_loader::load_urdf_file;

#[derive(Debug, Clone, serde::Deserialize)]
pub struct ArmGeometry {
    pub base_link: String,
    pub flange_link: String,
    pub grasp_link: String,
    pub elbow_joint: String,
    pub rest_q_rad: Vec<f64>,
}

#[derive(Debug, Clone, serde::Deserialize)]
pub struct ArmsGeometry {
    pub right: ArmGeometry,
    pub left: ArmGeometry,
}

#[derive(Debug, Clone, serde::Deserialize)]
pub struct JarGeometry {
    pub lid_height_m: f64,
}

#[derive(Debug, Clone, serde::Deserialize)]
pub struct HandoverGeometry {
    pub jar_position_m: [f64; 3],
    pub jar_yaw_rad: f64,
}

#[derive(Debug, Clone, serde::Deserialize)]
pub struct GraspGeometry {
    /// Rotation of the hand's grasp frame about its y axis relative to the lid frame.
    pub pitch_rad: f64,
}

/// `config/cell_geometry.yaml`.
#[derive(Debug, Clone, serde::Deserialize)]
pub struct CellGeometry {
    pub urdf: String,
    pub security_box: Aabb,
    pub arms: ArmsGeometry,
    pub jar: JarGeometry,
    pub handover: HandoverGeometry,
    pub grasp: GraspGeometry,
    pub clearance_m: f64,
}

/// One arm (with its hand) in the cell.
#[derive(Debug, Clone)]
pub struct CellArm {
    /// `world` to the hand's grasp frame, hand joints locked at 0: 7 variables.
    pub chain: SerialChain,
    /// Model joint index of each chain variable.
    pub joint_indices: Vec<usize>,
    /// Links of the arm and its hand, and their capsules in the link frame.
    shapes: Vec<(usize, Capsule)>,
    /// Pairs of `shapes` indices checked for self-collision: the hand against the shoulder
    /// and upper arm (links within three joints of the base). Nearer pairs touch by design.
    self_pairs: Vec<(usize, usize)>,
    pub rest_q: Vec<f64>,
    /// Chain variable of the elbow joint.
    pub elbow_var: usize,
}

/// One of the cell's two sides: an arm and the hand it carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Right,
    Left,
}

impl std::str::FromStr for Side {
    type Err = String;
    fn from_str(s: &str) -> Result<Side, String> {
        match s {
            "right" => Ok(Side::Right),
            "left" => Ok(Side::Left),
            other => Err(format!("a side is `right` or `left`, not `{other}`")),
        }
    }
}

impl std::fmt::Display for Side {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Side {
    /// Both sides, right first.
    pub const BOTH: [Side; 2] = [Side::Right, Side::Left];

    /// The other arm's side.
    pub fn other(self) -> Side {
        match self {
            Side::Right => Side::Left,
            Side::Left => Side::Right,
        }
    }

    /// `right` or `left`, as in `config/cell_geometry.yaml`'s `arms`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Right => "right",
            Side::Left => "left",
        }
    }

    /// The joint group of this side's arm (`right_arm`), as the simulated world and its
    /// topics name it.
    pub fn arm_group(self) -> &'static str {
        match self {
            Side::Right => "right_arm",
            Side::Left => "left_arm",
        }
    }

    /// The joint group of the hand on this side's flange (`right_hand`).
    pub fn hand_group(self) -> &'static str {
        match self {
            Side::Right => "right_hand",
            Side::Left => "left_hand",
        }
    }

    /// The side of an arm group (`right_arm`, `left_arm`).
    pub fn of_arm_group(group: &str) -> Option<Side> {
        Side::BOTH.into_iter().find(|s| s.arm_group() == group)
    }
}

/// Why a configuration is not feasible (outside the security box, or too near an obstacle).
#[derive(Debug, Clone, PartialEq)]
pub enum Infeasible {
    OutsideSecurityBox { link: String },
    Collision { link: String, with: String },
}

impl std::fmt::Display for Infeasible {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Infeasible::OutsideSecurityBox { link } => {
                write!(f, "link `{link}` would leave the security box")
            }
            Infeasible::Collision { link, with } => {
                write!(f, "link `{link}` would come within the clearance of `{with}`")
            }
        }
    }
}

pub struct Cell {
    pub model: RobotModel,
    pub geometry: CellGeometry,
    pub right: CellArm,
    pub left: CellArm,
    env: Vec<(String, EnvShape)>,
}

enum EnvShape {
    Capsule(Capsule),
    Box(OrientedBox),
}

fn shape_capsule(frame: &Frame, kind: &ShapeKind) -> Option<Capsule> {
    let (half, radius, axis) = match kind {
        ShapeKind::Sphere { radius } => (0.0, *radius, 2),
        ShapeKind::Cylinder { radius, length } | ShapeKind::Capsule { radius, length } => {
            ((0.5 * length - radius).max(0.0), *radius, 2)
        }
        ShapeKind::Box { size } => {
            let k = size.imax();
            let others: Vec<f64> = (0..3).filter(|&i| i != k).map(|i| 0.5 * size[i]).collect();
            let r = others[0].hypot(others[1]);
            ((0.5 * size[k] - r).max(0.0), r, k)
        }
        ShapeKind::Mesh { .. } => return None,
    };
    let dir = frame.rot.column(axis).into_owned() * half;
    Some(Capsule { a: Point3::from(frame.pos - dir), b: Point3::from(frame.pos + dir), radius })
}

fn transform_capsule(f: &Frame, c: &Capsule) -> Capsule {
    Capsule {
        a: Point3::from(f.rot * c.a.coords + f.pos),
        b: Point3::from(f.rot * c.b.coords + f.pos),
        radius: c.radius,
    }
}

impl Cell {
    /// Loads `config/cell_geometry.yaml` (and the URDF it names) below `root` (the repo root).
    pub fn load(root: &Path) -> anyhow::Result<Self> {
        use anyhow::Context;
        let path = root.join("config/cell_geometry.yaml");
        let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
        let geometry: CellGeometry =
            serde_yaml::from_str(&text).with_context(|| format!("{}", path.display()))?;
        let model = load_urdf_file(root.join(&geometry.urdf))?;
        Self::new(model, geometry)
    }

    pub fn new(model: RobotModel, geometry: CellGeometry) -> anyhow::Result<Self> {
        let root = model.roots().next().ok_or_else(|| anyhow::anyhow!("the cell URDF has no links"))?;
        let root_name = model.links[root].name.clone();
        let arm = |g: &ArmGeometry| -> anyhow::Result<CellArm> {
            let base = model.link_index(&g.base_link)?;
            let grasp = model.link_index(&g.grasp_link)?;
            // Joints below the flange (the hand's) are locked.
            let flange = model.link_index(&g.flange_link)?;
            let flange_depth = model.joints_from_root(flange).len();
            let hand_joints: Vec<&str> = model.joints_from_root(grasp)[flange_depth..]
                .iter()
                .map(|&j| model.joints[j].name.as_str())
                .collect();
            let chain = SerialChain::new_with_locked(&model, &root_name, &g.grasp_link, &hand_joints)?;
            chain.check_dof(g.rest_q_rad.len())?;
            let joint_indices =
                chain.joint_names().iter().map(|n| model.joint_index(n)).collect::<Result<Vec<_>, _>>()?;
            let elbow_var = chain
                .variable_index(&g.elbow_joint)
                .ok_or_else(|| anyhow::anyhow!("elbow joint `{}` is not on the arm chain", g.elbow_joint))?;
            // The arm's links: the subtree below its base (the base itself is bolted to the frame).
            let mut shapes = Vec::new();
            let mut stack = vec![base];
            while let Some(l) = stack.pop() {
                if l != base {
                    for s in &model.links[l].collisions {
                        if let Some(c) = shape_capsule(&Frame::from_isometry(&s.link_from_shape), &s.shape) {
                            shapes.push((l, c));
                        }
                    }
                }
                stack.extend(model.links[l].child_joints.iter().map(|&j| model.joints[j].child_link));
            }
            let base_depth = model.joints_from_root(base).len();
            let depth = |l: usize| model.joints_from_root(l).len() - base_depth;
            let mut self_pairs = Vec::new();
            for (i, (li, _)) in shapes.iter().enumerate() {
                for (k, (lk, _)) in shapes.iter().enumerate() {
                    if depth(*li) > flange_depth - base_depth && depth(*lk) <= 3 {
                        self_pairs.push((i, k));
                    }
                }
            }
            Ok(CellArm { chain, joint_indices, shapes, self_pairs, rest_q: g.rest_q_rad.clone(), elbow_var })
        };
        let right = arm(&geometry.arms.right)?;
        let left = arm(&geometry.arms.left)?;
        // Everything that is not part of an arm is environment (table, frame), at q = 0.
        let poses = model.link_poses(&vec![0.0; model.joints.len()]);
        let arm_links: Vec<usize> = right.shapes.iter().chain(&left.shapes).map(|(l, _)| *l).collect();
        let bases = [
            model.link_index(&geometry.arms.right.base_link)?,
            model.link_index(&geometry.arms.left.base_link)?,
        ];
        let mut env = Vec::new();
        for (l, link) in model.links.iter().enumerate() {
            if arm_links.contains(&l) || bases.contains(&l) {
                continue;
            }
            for s in &link.collisions {
                let f = poses[l].compose(&Frame::from_isometry(&s.link_from_shape));
                let shape = match &s.shape {
                    ShapeKind::Box { size } => EnvShape::Box(OrientedBox {
                        center: Point3::from(f.pos),
                        rot: f.rot,
                        half_extents: size * 0.5,
                    }),
                    other => match shape_capsule(&f, other) {
                        Some(c) => EnvShape::Capsule(c),
                        None => continue,
                    },
                };
                env.push((link.name.clone(), shape));
            }
        }
        Ok(Self { model, geometry, right, left, env })
    }

    pub fn arm(&self, side: Side) -> &CellArm {
        match side {
            Side::Right => &self.right,
            Side::Left => &self.left,
        }
    }

    fn world_capsules(arm: &CellArm, poses: &[Frame]) -> Vec<(usize, Capsule)> {
        arm.shapes.iter().map(|(l, c)| (*l, transform_capsule(&poses[*l], c))).collect()
    }

    /// Feasibility of `q` of arm `side` with the other arm at `other_q`: inside the security
    /// box and clear (by `clearance_m`) of the environment and of the other arm and hand.
    pub fn check(&self, side: Side, q: &[f64], other_q: &[f64]) -> Result<(), Infeasible> {
        let (me, other) = match side {
            Side::Right => (&self.right, &self.left),
            Side::Left => (&self.left, &self.right),
        };
        let mut q_all = vec![0.0; self.model.joints.len()];
        for (v, &j) in me.joint_indices.iter().enumerate() {
            q_all[j] = q[v];
        }
        for (v, &j) in other.joint_indices.iter().enumerate() {
            q_all[j] = other_q[v];
        }
        // One forward kinematics of the whole cell for both arms.
        let poses = self.model.link_poses(&q_all);
        let mine = Self::world_capsules(me, &poses);
        let theirs = Self::world_capsules(other, &poses);
        let clearance = self.geometry.clearance_m;
        let name = |l: usize| self.model.links[l].name.clone();
        for (l, c) in &mine {
            if !self.geometry.security_box.contains_capsule(c) {
                return Err(Infeasible::OutsideSecurityBox { link: name(*l) });
            }
        }
        for &(i, k) in &me.self_pairs {
            if capsule_capsule_clearance(&mine[i].1, &mine[k].1) < clearance {
                return Err(Infeasible::Collision { link: name(mine[i].0), with: name(mine[k].0) });
            }
        }
        for (l, c) in &mine {
            for (what, e) in &self.env {
                let d = match e {
                    EnvShape::Capsule(ec) => capsule_capsule_clearance(c, ec),
                    EnvShape::Box(b) => capsule_box_clearance(c, b),
                };
                if d < clearance {
                    return Err(Infeasible::Collision { link: name(*l), with: what.clone() });
                }
            }
            for (lo, co) in &theirs {
                if capsule_capsule_clearance(c, co) < clearance {
                    return Err(Infeasible::Collision { link: name(*l), with: name(*lo) });
                }
            }
        }
        Ok(())
    }

    /// World position of an arm's elbow joint for joint values `q`.
    pub fn elbow_position(&self, side: Side, q: &[f64]) -> Point3<f64> {
        let arm = self.arm(side);
        Point3::from(arm.chain.joint_frame(q, arm.elbow_var).pos)
    }
}

/// World rotation about z by `yaw_rad`.
pub fn yaw_rotation(yaw_rad: f64) -> Matrix3<f64> {
    Frame::rotation_about(&Vector3::z(), yaw_rad)
}
