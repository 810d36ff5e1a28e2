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
    /// The hand's actuated joints (below the flange), in the order of a hand posture.
    pub hand_joints: Vec<String>,
    /// `world_from_base`: the arm's base is bolted to the frame.
    base_pose: Frame,
    /// The joints below the base, parents before children, to pose every link of the side.
    tree: Vec<TreeJoint>,
    /// Number of link slots of the side (slot 0 is the base).
    slots: usize,
    /// Shapes of the arm and its hand: link slot, model link index, capsule in the link frame,
    /// and whether the link belongs to the hand.
    shapes: Vec<SideShape>,
    /// Pairs of `shapes` indices checked for self-collision: the hand against the shoulder
    /// and upper arm (links within three joints of the base). Nearer pairs touch by design.
    self_pairs: Vec<(usize, usize)>,
    pub rest_q: Vec<f64>,
    /// Chain variable of the elbow joint.
    pub elbow_var: usize,
    /// The grasp frame in the frame of the palm it is fixed to (the palm frame of the grasp
    /// prototypes).
    pub palm_from_grasp: nalgebra::Isometry3<f64>,
}

#[derive(Debug, Clone, Copy)]
enum JointSource {
    /// A variable of the arm chain.
    Arm(usize),
    /// A joint of the hand posture.
    Hand(usize),
    Fixed,
}

#[derive(Debug, Clone)]
struct TreeJoint {
    parent_slot: usize,
    child_slot: usize,
    parent_from_joint: Frame,
    axis: Vector3<f64>,
    kind: super::robot_model::JointKind,
    /// value = multiplier * source + offset (mimic joints follow their master's source).
    source: JointSource,
    multiplier: f64,
    offset: f64,
}

#[derive(Debug, Clone, Copy)]
struct SideShape {
    slot: usize,
    link: usize,
    capsule: Capsule,
    hand: bool,
}

impl CellArm {
    /// An IK solver of the arm's chain, pulled towards the rest posture with `rest_gain` in the
    /// null space, giving up on a pose after `timeout` (restarts until then).
    pub fn ik_solver(&self, rest_gain: f64, timeout: std::time::Duration) -> super::ik::IkSolver {
        use super::ik::{IkConfig, IkSolver, NullSpaceObjective};
        IkSolver::new(
            self.chain.clone(),
            IkConfig {
                null_space: vec![NullSpaceObjective::RestPosture {
                    q_rest: self.rest_q.clone(),
                    gain: rest_gain,
                }],
                timeout,
                ..IkConfig::default()
            },
        )
    }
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

    /// 0 for the right side, 1 for the left: where a side's entry is in a pair (`[right, left]`).
    pub fn index(self) -> usize {
        match self {
            Side::Right => 0,
            Side::Left => 1,
        }
    }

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
    env: Vec<Obstacle>,
}

/// A shape of the scene that is not an arm: the table, a frame bar, an object seen by vision.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    pub name: String,
    pub shape: ObstacleShape,
    /// The hands (right, left) that may touch it: the object a hand grasps. Its arm may not.
    pub touchable_by_hand: [bool; 2],
    /// The sides (right, left) that carry it: it moves with them, so it is no obstacle to any
    /// of their links.
    pub carried_by: [bool; 2],
    bounds: Bounds,
}

/// An obstacle's shape in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObstacleShape {
    Capsule(Capsule),
    Box(OrientedBox),
}

impl Obstacle {
    pub fn new(name: impl Into<String>, shape: ObstacleShape) -> Obstacle {
        let bounds = match &shape {
            ObstacleShape::Capsule(c) => Bounds::of_capsule(c),
            ObstacleShape::Box(b) => {
                let r = b.rot.abs() * b.half_extents;
                Bounds { min: b.center.coords - r, max: b.center.coords + r }
            }
        };
        Obstacle { name: name.into(), shape, touchable_by_hand: [false; 2], carried_by: [false; 2], bounds }
    }

    /// The same obstacle, which the hand of `side` may touch.
    pub fn touchable_by(mut self, side: Side) -> Obstacle {
        self.touchable_by_hand[side.index()] = true;
        self
    }

    fn clearance(&self, c: &Capsule) -> f64 {
        match &self.shape {
            ObstacleShape::Capsule(o) => capsule_capsule_clearance(c, o),
            ObstacleShape::Box(b) => capsule_box_clearance(c, b),
        }
    }
}

/// An axis-aligned bound of a shape (world, metres), for culling pairs that are far apart.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Bounds {
    min: Vector3<f64>,
    max: Vector3<f64>,
}

impl Bounds {
    fn of_capsule(c: &Capsule) -> Bounds {
        let r = Vector3::repeat(c.radius);
        Bounds { min: c.a.coords.inf(&c.b.coords) - r, max: c.a.coords.sup(&c.b.coords) + r }
    }
    const EMPTY: Bounds = Bounds {
        min: Vector3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY),
        max: Vector3::new(f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
    };
    fn union(&self, o: &Bounds) -> Bounds {
        Bounds { min: self.min.inf(&o.min), max: self.max.sup(&o.max) }
    }
    /// A lower bound of the distance between anything inside `self` and inside `o`.
    fn distance(&self, o: &Bounds) -> f64 {
        let mut d2 = 0.0;
        for k in 0..3 {
            let gap = (o.min[k] - self.max[k]).max(self.min[k] - o.max[k]);
            if gap > 0.0 {
                d2 += gap * gap;
            }
        }
        d2.sqrt()
    }
}

/// What of the scene changes while the cell runs: the hands' postures (from the hand
/// servers) and the objects seen (the jar, the person's hand), beside the fixed table, frame
/// and security box of the [`Cell`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneState {
    /// Each hand's joints (right, left), in [`CellArm::hand_joints`] order; missing = 0.
    pub hand_q: [Vec<f64>; 2],
    pub objects: Vec<Obstacle>,
    /// Which state of its producer's inputs this is: two scenes of one producer with the same
    /// revision are the same (0: the empty scene).
    pub revision: u64,
}

impl SceneState {
    pub fn hand(&self, side: Side) -> &[f64] {
        &self.hand_q[side.index()]
    }
}

/// One side (arm and hand) posed in the world: its link capsules.
#[derive(Debug, Clone)]
pub struct SidePose {
    pub side: Side,
    /// Per shape of the side's [`CellArm`]: its world capsule and bound.
    capsules: Vec<(Capsule, Bounds)>,
    bounds: Bounds,
}

/// How far a checked posture is from the nearest way to fail (m): no point of the side may
/// move more than this before a check could change its verdict. Capped at [`MARGIN_CAP_M`].
pub type Margin = f64;

/// The largest margin [`Cell::check_in`] reports (m): pairs further apart are not measured.
pub const MARGIN_CAP_M: f64 = 0.25;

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
            let locked: Vec<&str> = model.joints_from_root(grasp)[flange_depth..]
                .iter()
                .map(|&j| model.joints[j].name.as_str())
                .collect();
            let chain = SerialChain::new_with_locked(&model, &root_name, &g.grasp_link, &locked)?;
            let palm_from_grasp = match model.links[grasp].parent_joint.map(|j| &model.joints[j]) {
                Some(j) if j.kind == super::robot_model::JointKind::Fixed => j.parent_from_joint,
                _ => anyhow::bail!("grasp link `{}` must hang from its palm by a fixed joint", g.grasp_link),
            };
            chain.check_dof(g.rest_q_rad.len())?;
            let joint_indices =
                chain.joint_names().iter().map(|n| model.joint_index(n)).collect::<Result<Vec<_>, _>>()?;
            let elbow_var = chain
                .variable_index(&g.elbow_joint)
                .ok_or_else(|| anyhow::anyhow!("elbow joint `{}` is not on the arm chain", g.elbow_joint))?;
            // The side's links: the subtree below its base (the base itself is bolted to the
            // frame), posed joint by joint from the base, parents first.
            let zero_poses = model.link_poses(&vec![0.0; model.joints.len()]);
            let mut slot_of = std::collections::HashMap::from([(base, 0usize)]);
            let mut links = vec![base];
            let mut tree_joints = Vec::new();
            let mut k = 0;
            while k < links.len() {
                let l = links[k];
                for &j in &model.links[l].child_joints {
                    let child = model.joints[j].child_link;
                    slot_of.insert(child, links.len());
                    links.push(child);
                    tree_joints.push(j);
                }
                k += 1;
            }
            // The hand's actuated joints: below the flange, not on the chain, not mimics.
            let below_flange = |l: usize| {
                let mut l = l;
                loop {
                    if l == flange {
                        return true;
                    }
                    match model.links[l].parent_joint {
                        Some(j) if l != base => l = model.joints[j].parent_link,
                        _ => return false,
                    }
                }
            };
            let hand_joint_ids: Vec<usize> = tree_joints
                .iter()
                .copied()
                .filter(|&j| {
                    let joint = &model.joints[j];
                    joint.kind.is_single_dof()
                        && joint.mimic.is_none()
                        && below_flange(joint.child_link)
                        && !joint_indices.contains(&j)
                })
                .collect();
            let hand_joints: Vec<String> =
                hand_joint_ids.iter().map(|&j| model.joints[j].name.clone()).collect();
            let source = |j: usize| {
                if let Some(v) = joint_indices.iter().position(|&k| k == j) {
                    JointSource::Arm(v)
                } else if let Some(h) = hand_joint_ids.iter().position(|&h| h == j) {
                    JointSource::Hand(h)
                } else {
                    JointSource::Fixed
                }
            };
            let tree = tree_joints
                .iter()
                .map(|&j| {
                    let joint = &model.joints[j];
                    let (source, multiplier, offset) = match joint.mimic {
                        Some(m) => (source(m.master), m.multiplier, m.offset),
                        None => (source(j), 1.0, 0.0),
                    };
                    TreeJoint {
                        parent_slot: slot_of[&joint.parent_link],
                        child_slot: slot_of[&joint.child_link],
                        parent_from_joint: Frame::from_isometry(&joint.parent_from_joint),
                        axis: joint.axis.into_inner(),
                        kind: joint.kind,
                        source,
                        multiplier,
                        offset,
                    }
                })
                .collect();
            let mut shapes = Vec::new();
            for &l in &links[1..] {
                for s in &model.links[l].collisions {
                    if let Some(c) = shape_capsule(&Frame::from_isometry(&s.link_from_shape), &s.shape) {
                        shapes.push(SideShape {
                            slot: slot_of[&l],
                            link: l,
                            capsule: c,
                            hand: below_flange(l),
                        });
                    }
                }
            }
            let base_depth = model.joints_from_root(base).len();
            let depth = |l: usize| model.joints_from_root(l).len() - base_depth;
            let mut self_pairs = Vec::new();
            for (i, si) in shapes.iter().enumerate() {
                for (k, sk) in shapes.iter().enumerate() {
                    if depth(si.link) > flange_depth - base_depth && depth(sk.link) <= 3 {
                        self_pairs.push((i, k));
                    }
                }
            }
            Ok(CellArm {
                chain,
                joint_indices,
                hand_joints,
                base_pose: zero_poses[base],
                tree,
                slots: links.len(),
                shapes,
                self_pairs,
                rest_q: g.rest_q_rad.clone(),
                elbow_var,
                palm_from_grasp,
            })
        };
        let right = arm(&geometry.arms.right)?;
        let left = arm(&geometry.arms.left)?;
        // Everything that is not part of an arm is environment (table, frame), at q = 0.
        let poses = model.link_poses(&vec![0.0; model.joints.len()]);
        let arm_links: Vec<usize> = right.shapes.iter().chain(&left.shapes).map(|s| s.link).collect();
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
                    ShapeKind::Box { size } => ObstacleShape::Box(OrientedBox {
                        center: Point3::from(f.pos),
                        rot: f.rot,
                        half_extents: size * 0.5,
                    }),
                    other => match shape_capsule(&f, other) {
                        Some(c) => ObstacleShape::Capsule(c),
                        None => continue,
                    },
                };
                env.push(Obstacle::new(link.name.clone(), shape));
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

    /// Poses every link of `side` for arm joints `arm_q` (chain order) and hand joints
    /// `hand_q` ([`CellArm::hand_joints`] order; missing entries are 0).
    pub fn side_pose(&self, side: Side, arm_q: &[f64], hand_q: &[f64]) -> SidePose {
        use super::robot_model::JointKind;
        let arm = self.arm(side);
        let mut frames = vec![Frame::IDENTITY; arm.slots];
        frames[0] = arm.base_pose;
        for j in &arm.tree {
            let source = match j.source {
                JointSource::Arm(v) => arm_q.get(v).copied().unwrap_or(0.0),
                JointSource::Hand(h) => hand_q.get(h).copied().unwrap_or(0.0),
                JointSource::Fixed => 0.0,
            };
            let value = j.multiplier * source + j.offset;
            let mut t = frames[j.parent_slot].compose(&j.parent_from_joint);
            match j.kind {
                JointKind::Revolute | JointKind::Continuous => t.rot *= Frame::rotation_about(&j.axis, value),
                JointKind::Prismatic => t.pos += t.rot * (j.axis * value),
                _ => {}
            }
            frames[j.child_slot] = t;
        }
        let mut bounds = Bounds::EMPTY;
        let capsules = arm
            .shapes
            .iter()
            .map(|s| {
                let c = transform_capsule(&frames[s.slot], &s.capsule);
                let b = Bounds::of_capsule(&c);
                bounds = bounds.union(&b);
                (c, b)
            })
            .collect();
        SidePose { side, capsules, bounds }
    }

    /// Feasibility of `q` of arm `side` with the other arm at `other_q`, hands open: inside
    /// the security box and clear (by `clearance_m`) of the environment and of the other arm
    /// and hand.
    pub fn check(&self, side: Side, q: &[f64], other_q: &[f64]) -> Result<(), Infeasible> {
        let me = self.side_pose(side, q, &[]);
        let other = self.side_pose(side.other(), other_q, &[]);
        self.check_poses(&me, &other, &[]).map(|_| ())
    }

    /// [`Self::check`] in a scene: the hands at their postures, the objects seen.
    /// A hand posture of `side` in [`CellArm::hand_joints`] order, from one in the canonical
    /// order of [`super::shadow_hand::JOINT_NAMES`] (a joint it lacks is 0).
    pub fn hand_q(&self, side: Side, canonical_q: &[f64]) -> Vec<f64> {
        self.arm(side)
            .hand_joints
            .iter()
            .map(|n| {
                super::shadow_hand::joint_index(n).and_then(|i| canonical_q.get(i).copied()).unwrap_or(0.0)
            })
            .collect()
    }

    /// Whether `link` (a model link name) is a link of the hand of `side`.
    pub fn is_hand_link(&self, side: Side, link: &str) -> bool {
        self.arm(side).shapes.iter().any(|s| s.hand && self.model.links[s.link].name == link)
    }

    pub fn check_in(
        &self,
        scene: &SceneState,
        side: Side,
        q: &[f64],
        other_q: &[f64],
    ) -> Result<Margin, Infeasible> {
        let me = self.side_pose(side, q, scene.hand(side));
        let other = self.side_pose(side.other(), other_q, scene.hand(side.other()));
        self.check_poses(&me, &other, &scene.objects)
    }

    /// Checks side `me` against the security box, itself, the environment, `objects` and the
    /// side `other`. When clear, returns its margin: by how much the nearest pair is clearer
    /// than `clearance_m`, or the nearest wall of the box is away (at most [`MARGIN_CAP_M`]).
    /// Pairs whose bounds are further apart than the margin found so far are not measured.
    pub fn check_poses(
        &self,
        me: &SidePose,
        other: &SidePose,
        objects: &[Obstacle],
    ) -> Result<Margin, Infeasible> {
        let arm = self.arm(me.side);
        let clearance = self.geometry.clearance_m;
        let name =
            |shape: usize, side: Side| self.model.links[self.arm(side).shapes[shape].link].name.clone();
        let sb = &self.geometry.security_box;
        let mut margin = MARGIN_CAP_M;
        for (i, (c, _)) in me.capsules.iter().enumerate() {
            for p in [c.a, c.b] {
                for k in 0..3 {
                    let inside = (p[k] - c.radius - sb.min_m[k]).min(sb.max_m[k] - p[k] - c.radius);
                    if inside < 0.0 {
                        return Err(Infeasible::OutsideSecurityBox { link: name(i, me.side) });
                    }
                    margin = margin.min(inside);
                }
            }
        }
        for &(i, k) in &arm.self_pairs {
            let ((ci, bi), (ck, bk)) = (&me.capsules[i], &me.capsules[k]);
            if bi.distance(bk) - clearance >= margin {
                continue;
            }
            let d = capsule_capsule_clearance(ci, ck) - clearance;
            if d < 0.0 {
                return Err(Infeasible::Collision { link: name(i, me.side), with: name(k, me.side) });
            }
            margin = margin.min(d);
        }
        let slot = me.side.index();
        for obstacles in [&self.env[..], objects] {
            for o in obstacles {
                if o.carried_by[slot] || me.bounds.distance(&o.bounds) - clearance >= margin {
                    continue;
                }
                for (i, (c, b)) in me.capsules.iter().enumerate() {
                    if arm.shapes[i].hand && o.touchable_by_hand[slot] {
                        continue;
                    }
                    if b.distance(&o.bounds) - clearance >= margin {
                        continue;
                    }
                    let d = o.clearance(c) - clearance;
                    if d < 0.0 {
                        return Err(Infeasible::Collision { link: name(i, me.side), with: o.name.clone() });
                    }
                    margin = margin.min(d);
                }
            }
        }
        if me.bounds.distance(&other.bounds) - clearance < margin {
            for (i, (c, b)) in me.capsules.iter().enumerate() {
                if b.distance(&other.bounds) - clearance >= margin {
                    continue;
                }
                for (k, (co, bo)) in other.capsules.iter().enumerate() {
                    if b.distance(bo) - clearance >= margin {
                        continue;
                    }
                    let d = capsule_capsule_clearance(c, co) - clearance;
                    if d < 0.0 {
                        return Err(Infeasible::Collision {
                            link: name(i, me.side),
                            with: name(k, other.side),
                        });
                    }
                    margin = margin.min(d);
                }
            }
        }
        Ok(margin)
    }

    /// The grasp frame of `side`'s hand in its palm frame.
    pub fn palm_from_grasp(&self, side: Side) -> nalgebra::Isometry3<f64> {
        self.arm(side).palm_from_grasp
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::trac_ik_protocol::random_configurations;

    fn cell() -> Cell {
        Cell::load(Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap()
    }

    /// The side's own forward kinematics (arm and hand) agrees with the whole model's.
    #[test]
    fn side_poses_agree_with_the_models_link_poses() {
        let cell = cell();
        for side in Side::BOTH {
            let arm = cell.arm(side);
            assert!(arm.hand_joints.len() >= 18, "{} hand joints", arm.hand_joints.len());
            for (n, q) in random_configurations(&arm.chain, 20, 5).into_iter().enumerate() {
                let hand_q: Vec<f64> =
                    (0..arm.hand_joints.len()).map(|k| 0.02 * ((n + k) % 20) as f64).collect();
                let mut q_all = vec![0.0; cell.model.joints.len()];
                for (v, &j) in arm.joint_indices.iter().enumerate() {
                    q_all[j] = q[v];
                }
                for (h, name) in arm.hand_joints.iter().enumerate() {
                    q_all[cell.model.joint_index(name).unwrap()] = hand_q[h];
                }
                let poses = cell.model.link_poses(&q_all);
                let pose = cell.side_pose(side, &q, &hand_q);
                for (s, (c, _)) in arm.shapes.iter().zip(&pose.capsules) {
                    let want = transform_capsule(&poses[s.link], &s.capsule);
                    assert!((want.a - c.a).norm() < 1e-9 && (want.b - c.b).norm() < 1e-9, "{}", s.link);
                }
            }
        }
    }

    /// Culling far pairs never changes a verdict: the same as measuring every pair.
    #[test]
    fn culled_checks_agree_with_measuring_every_pair() {
        let cell = cell();
        let clearance = cell.geometry.clearance_m;
        let left = cell.arm(Side::Left).rest_q.clone();
        let (mut ok, mut bad) = (0, 0);
        for q in random_configurations(&cell.arm(Side::Right).chain, 3000, 9) {
            let me = cell.side_pose(Side::Right, &q, &[]);
            let other = cell.side_pose(Side::Left, &left, &[]);
            let arm = cell.arm(Side::Right);
            let inside = me.capsules.iter().all(|(c, _)| cell.geometry.security_box.contains_capsule(c));
            let self_clear = arm
                .self_pairs
                .iter()
                .all(|&(i, k)| capsule_capsule_clearance(&me.capsules[i].0, &me.capsules[k].0) >= clearance);
            let mut nearest = f64::INFINITY;
            for (c, _) in &me.capsules {
                for o in &cell.env {
                    nearest = nearest.min(o.clearance(c));
                }
                for (co, _) in &other.capsules {
                    nearest = nearest.min(capsule_capsule_clearance(c, co));
                }
            }
            let brute = inside && self_clear && nearest >= clearance;
            match cell.check_poses(&me, &other, &[]) {
                Ok(margin) => {
                    assert!(brute, "culled check passed an unclear posture {q:?}");
                    assert!(
                        margin <= nearest - clearance + 1e-12,
                        "margin {margin} > {}",
                        nearest - clearance
                    );
                    ok += 1;
                }
                Err(_) => {
                    assert!(!brute, "culled check refused a clear posture {q:?}");
                    bad += 1;
                }
            }
        }
        assert!(ok > 100 && bad > 100, "{ok} clear, {bad} not");
    }

    /// An object seen in the scene blocks the arm, unless it is what the hand may touch.
    #[test]
    fn objects_block_the_arm_but_not_the_hand_that_may_touch_them() {
        let cell = cell();
        let rest = cell.arm(Side::Right).rest_q.clone();
        let left = cell.arm(Side::Left).rest_q.clone();
        let grasp = cell.arm(Side::Right).chain.fk(&rest).translation.vector;
        let ball = |name: &str| {
            Obstacle::new(
                name,
                ObstacleShape::Capsule(Capsule {
                    a: Point3::from(grasp),
                    b: Point3::from(grasp),
                    radius: 0.02,
                }),
            )
        };
        let mut scene = SceneState::default();
        assert!(cell.check_in(&scene, Side::Right, &rest, &left).is_ok());
        scene.objects = vec![ball("jar")];
        let e = cell.check_in(&scene, Side::Right, &rest, &left).unwrap_err();
        assert!(matches!(&e, Infeasible::Collision { with, .. } if with == "jar"), "{e}");
        scene.objects = vec![ball("jar").touchable_by(Side::Right)];
        assert!(cell.check_in(&scene, Side::Right, &rest, &left).is_ok());
        scene.objects = vec![ball("jar").touchable_by(Side::Left)];
        assert!(cell.check_in(&scene, Side::Right, &rest, &left).is_err());
        // What the right arm carries is no obstacle to it, only to the other arm.
        let mut carried = ball("jar");
        carried.carried_by = [true, false];
        scene.objects = vec![carried];
        assert!(cell.check_in(&scene, Side::Right, &rest, &left).is_ok());
    }
}
