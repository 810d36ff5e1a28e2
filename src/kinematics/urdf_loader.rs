//! URDF files into [`RobotModel`]s, via `urdf-rs`, tolerant of what real-world files contain
//! (missing or partial `<limit>`, mimic and continuous joints, vendor tags such as `<gazebo>`
//! or `<transmission>`, a comment before the XML declaration, several arms in one tree) and
//! strict about what makes a model wrong (unknown links, cycles, zero axes, NaN, unknown joint
//! types), which it reports with file, line, column and element.
//!
//! A first pass with `roxmltree` records where every element is and which `<limit>`
//! attributes were written (urdf-rs cannot tell a missing limit from a zero one), and patches
//! the text so urdf-rs accepts it; urdf-rs then builds the structure; last, the tree is checked.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

use super::error::{Location, UrdfError};
use super::robot_model::{Joint, JointKind, JointLimits, Link, LinkShape, MimicRule, RobotModel, ShapeKind};

const JOINT_TYPES: [&str; 7] =
    ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical"];

/// Reads and checks a URDF file.
pub fn load_urdf_file(path: impl AsRef<Path>) -> Result<RobotModel, UrdfError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|source| UrdfError::Io { file: file.clone(), source })?;
    load_urdf_str(&text, &file)
}

/// What the first pass learnt about one joint.
#[derive(Default, Clone)]
struct JointSource {
    offset: usize,
    has_lower: bool,
    has_upper: bool,
}

struct SourceIndex<'a> {
    file: &'a str,
    text: String,
    links: HashMap<String, usize>,
    joints: HashMap<String, JointSource>,
}

impl SourceIndex<'_> {
    fn location(&self, offset: usize) -> Location {
        let before = &self.text[..offset.min(self.text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
        Location { file: self.file.to_string(), line: line as u32, column: column as u32 }
    }
    fn joint_error(&self, joint: &str, reason: impl Into<String>) -> UrdfError {
        let offset = self.joints.get(joint).map_or(0, |j| j.offset);
        UrdfError::Invalid {
            location: self.location(offset),
            element: format!("<joint name=\"{joint}\">"),
            reason: reason.into(),
        }
    }
    fn link_error(&self, link: &str, reason: impl Into<String>) -> UrdfError {
        let offset = self.links.get(link).copied().unwrap_or(0);
        UrdfError::Invalid {
            location: self.location(offset),
            element: format!("<link name=\"{link}\">"),
            reason: reason.into(),
        }
    }
}

/// Reads and checks URDF text; `file` names it in errors.
pub fn load_urdf_str(text: &str, file: &str) -> Result<RobotModel, UrdfError> {
    let (index, patched) = first_pass(text, file)?;
    let robot = urdf_rs::read_from_string(&patched)
        .map_err(|e| UrdfError::Parse { file: file.to_string(), reason: e.to_string() })?;
    build_model(&robot, &index)
}

/// Blanks out the XML declaration (keeping byte offsets), so that a comment or whitespace
/// before it is accepted, and a BOM.
fn blank_declaration(text: &str) -> String {
    let mut s = text.trim_start_matches('\u{feff}').to_string();
    if let Some(start) = s.find("<?xml") {
        if let Some(len) = s[start..].find("?>") {
            let blank: String =
                s[start..start + len + 2].chars().map(|c| if c == '\n' { '\n' } else { ' ' }).collect();
            s.replace_range(start..start + len + 2, &blank);
        }
    }
    s
}

fn first_pass<'a>(text: &str, file: &'a str) -> Result<(SourceIndex<'a>, String), UrdfError> {
    let clean = blank_declaration(text);
    let mut index = SourceIndex { file, text: clean.clone(), links: HashMap::new(), joints: HashMap::new() };
    let doc = roxmltree::Document::parse(&clean).map_err(|e| {
        let pos = e.pos();
        UrdfError::Xml {
            location: Location { file: file.to_string(), line: pos.row, column: pos.col },
            reason: e.to_string(),
        }
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(UrdfError::Invalid {
            location: index.location(root.range().start),
            element: format!("<{}>", root.tag_name().name()),
            reason: "the root element of a URDF must be <robot>".into(),
        });
    }
    // (byte offset, text to insert), applied back to front.
    let mut inserts: Vec<(usize, &'static str)> = Vec::new();
    for node in root.children().filter(|n| n.is_element()) {
        let start = node.range().start;
        let here = index.location(start);
        let invalid =
            |element: String, reason: String| UrdfError::Invalid { location: here.clone(), element, reason };
        match node.tag_name().name() {
            "link" => {
                let name = node
                    .attribute("name")
                    .ok_or_else(|| invalid("<link>".into(), "a link needs a name attribute".into()))?;
                if index.links.insert(name.to_string(), start).is_some() {
                    return Err(invalid(
                        format!("<link name=\"{name}\">"),
                        "a second link with this name".into(),
                    ));
                }
            }
            "joint" => {
                let name = node
                    .attribute("name")
                    .ok_or_else(|| invalid("<joint>".into(), "a joint needs a name attribute".into()))?;
                let element = format!("<joint name=\"{name}\">");
                let kind = node
                    .attribute("type")
                    .ok_or_else(|| invalid(element.clone(), "a joint needs a type attribute".into()))?;
                if !JOINT_TYPES.contains(&kind) {
                    return Err(invalid(
                        element,
                        format!("unknown joint type `{kind}` (expected one of {})", JOINT_TYPES.join(", ")),
                    ));
                }
                for tag in ["parent", "child"] {
                    let ok =
                        node.children().any(|c| c.tag_name().name() == tag && c.attribute("link").is_some());
                    if !ok {
                        return Err(invalid(element.clone(), format!("missing <{tag} link=\"...\"/>")));
                    }
                }
                let mut src = JointSource { offset: start, ..Default::default() };
                if let Some(limit) = node.children().find(|c| c.tag_name().name() == "limit") {
                    src.has_lower = limit.has_attribute("lower");
                    src.has_upper = limit.has_attribute("upper");
                    if !limit.has_attribute("velocity") {
                        // urdf-rs requires it for URDF < 1.2; it does not matter to kinematics.
                        inserts.push((limit.range().start + "<limit".len(), " velocity=\"0\""));
                    }
                }
                if index.joints.insert(name.to_string(), src).is_some() {
                    return Err(invalid(element, "a second joint with this name".into()));
                }
            }
            _ => {}
        }
    }
    let mut patched = clean;
    inserts.sort_by_key(|&(at, _)| std::cmp::Reverse(at));
    for (at, s) in inserts {
        patched.insert_str(at, s);
    }
    Ok((index, patched))
}

fn pose(p: &urdf_rs::Pose) -> Option<Isometry3<f64>> {
    if p.xyz.iter().chain(p.rpy.iter()).any(|v| !v.is_finite()) {
        return None;
    }
    Some(Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    ))
}

fn build_model(robot: &urdf_rs::Robot, index: &SourceIndex) -> Result<RobotModel, UrdfError> {
    let mut links: Vec<Link> = Vec::with_capacity(robot.links.len());
    let mut by_name: HashMap<&str, usize> = HashMap::new();
    for l in &robot.links {
        let mut collisions = Vec::new();
        for c in &l.collision {
            let link_from_shape = pose(&c.origin)
                .ok_or_else(|| index.link_error(&l.name, "a <collision> origin is not finite"))?;
            let shape = match &c.geometry {
                urdf_rs::Geometry::Sphere { radius } => ShapeKind::Sphere { radius: *radius },
                urdf_rs::Geometry::Box { size } => {
                    ShapeKind::Box { size: Vector3::new(size[0], size[1], size[2]) }
                }
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    ShapeKind::Cylinder { radius: *radius, length: *length }
                }
                urdf_rs::Geometry::Capsule { radius, length } => {
                    ShapeKind::Capsule { radius: *radius, length: *length }
                }
                urdf_rs::Geometry::Mesh { filename, .. } => ShapeKind::Mesh { filename: filename.clone() },
            };
            collisions.push(LinkShape { link_from_shape, shape });
        }
        by_name.insert(l.name.as_str(), links.len());
        let mass_kg = Some(l.inertial.mass.value).filter(|m| m.is_finite() && *m > 0.0);
        links.push(Link {
            name: l.name.clone(),
            parent_joint: None,
            child_joints: Vec::new(),
            collisions,
            mass_kg,
        });
    }
    let mut joints: Vec<Joint> = Vec::with_capacity(robot.joints.len());
    for (ji, j) in robot.joints.iter().enumerate() {
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            urdf_rs::JointType::Floating => JointKind::Floating,
            urdf_rs::JointType::Planar => JointKind::Planar,
            urdf_rs::JointType::Spherical => JointKind::Spherical,
        };
        let link_of = |name: &str, tag: &str| {
            by_name.get(name).copied().ok_or_else(|| {
                index.joint_error(
                    &j.name,
                    format!("<{tag} link=\"{name}\"/> names a link that does not exist"),
                )
            })
        };
        let parent_link = link_of(&j.parent.link, "parent")?;
        let child_link = link_of(&j.child.link, "child")?;
        if parent_link == child_link {
            return Err(index.joint_error(&j.name, "parent and child are the same link"));
        }
        if let Some(other) = links[child_link].parent_joint {
            return Err(index.joint_error(
                &j.name,
                format!(
                    "link `{}` is already the child of joint `{}`: a link has one parent",
                    j.child.link, robot.joints[other].name
                ),
            ));
        }
        let parent_from_joint = pose(&j.origin)
            .ok_or_else(|| index.joint_error(&j.name, "<origin> has a non-finite (NaN or infinite) value"))?;
        let a = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
        if a.iter().any(|v| !v.is_finite()) {
            return Err(index.joint_error(&j.name, "<axis> has a non-finite (NaN or infinite) value"));
        }
        let axis = if kind == JointKind::Fixed {
            Unit::try_new(a, 1e-12).unwrap_or(Vector3::z_axis())
        } else {
            Unit::try_new(a, 1e-9).ok_or_else(|| {
                index.joint_error(
                    &j.name,
                    format!(
                        "<axis xyz=\"{} {} {}\"/> is zero: a moving joint needs a direction",
                        a.x, a.y, a.z
                    ),
                )
            })?
        };
        let src = index.joints.get(&j.name).cloned().unwrap_or_default();
        let limits = match kind {
            JointKind::Revolute | JointKind::Prismatic => {
                let lower = if src.has_lower { j.limit.lower } else { f64::NEG_INFINITY };
                let upper = if src.has_upper { j.limit.upper } else { f64::INFINITY };
                if lower.is_nan() || upper.is_nan() {
                    return Err(index.joint_error(&j.name, "<limit> has a NaN bound"));
                }
                if lower > upper {
                    return Err(
                        index.joint_error(&j.name, format!("<limit> lower {lower} is above upper {upper}"))
                    );
                }
                JointLimits { lower, upper }
            }
            _ => JointLimits::UNLIMITED,
        };
        links[child_link].parent_joint = Some(ji);
        links[parent_link].child_joints.push(ji);
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            parent_link,
            child_link,
            parent_from_joint,
            axis,
            limits,
            effort: Some(j.limit.effort).filter(|e| e.is_finite() && *e > 0.0),
            max_velocity: Some(j.limit.velocity).filter(|v| v.is_finite() && *v > 0.0),
            mimic: None,
        });
    }
    check_acyclic(&links, &joints, robot, index)?;
    resolve_mimics(robot, &mut joints, index)?;
    Ok(RobotModel { name: robot.name.clone(), links, joints })
}

/// With one parent per link, a cycle is a set of links that no root reaches.
fn check_acyclic(
    links: &[Link],
    joints: &[Joint],
    robot: &urdf_rs::Robot,
    index: &SourceIndex,
) -> Result<(), UrdfError> {
    let mut reached = vec![false; links.len()];
    let mut stack: Vec<usize> = (0..links.len()).filter(|&i| links[i].parent_joint.is_none()).collect();
    if stack.is_empty() && !links.is_empty() {
        let j = links[0].parent_joint.unwrap_or(0);
        return Err(index.joint_error(&robot.joints[j].name, "the joints form a cycle: no link is a root"));
    }
    while let Some(l) = stack.pop() {
        reached[l] = true;
        stack.extend(links[l].child_joints.iter().map(|&j| joints[j].child_link));
    }
    if let Some(l) = reached.iter().position(|r| !r) {
        let mut cycle = Vec::new();
        let mut cur = l;
        // Walk up until a link repeats: those joints are the cycle.
        let mut seen = vec![false; links.len()];
        while !seen[cur] {
            seen[cur] = true;
            let Some(j) = links[cur].parent_joint else {
                break;
            };
            cycle.push(joints[j].name.clone());
            cur = joints[j].parent_link;
        }
        cycle.reverse();
        let first = cycle.first().cloned().unwrap_or_default();
        return Err(index.joint_error(&first, format!("the joints form a cycle: {}", cycle.join(" -> "))));
    }
    Ok(())
}

fn resolve_mimics(
    robot: &urdf_rs::Robot,
    joints: &mut [Joint],
    index: &SourceIndex,
) -> Result<(), UrdfError> {
    let by_name: HashMap<&str, usize> =
        joints.iter().enumerate().map(|(i, j)| (j.name.as_str(), i)).collect();
    let direct: Vec<Option<(usize, f64, f64)>> = robot
        .joints
        .iter()
        .map(|j| {
            let Some(m) = &j.mimic else { return Ok(None) };
            let master = *by_name.get(m.joint.as_str()).ok_or_else(|| {
                index.joint_error(
                    &j.name,
                    format!("<mimic joint=\"{}\"/> names a joint that does not exist", m.joint),
                )
            })?;
            let mul = m.multiplier.unwrap_or(1.0);
            let off = m.offset.unwrap_or(0.0);
            if !mul.is_finite() || !off.is_finite() {
                return Err(index.joint_error(&j.name, "<mimic> multiplier or offset is not finite"));
            }
            Ok(Some((master, mul, off)))
        })
        .collect::<Result<_, _>>()?;
    for i in 0..joints.len() {
        let Some((mut master, mut mul, mut off)) = direct[i] else {
            continue;
        };
        let mut hops = 0;
        // A mimic of a mimic composes: q = m2 (m1 q0 + o1) + o2.
        while let Some((m2, mul2, off2)) = direct[master] {
            hops += 1;
            if hops > joints.len() {
                return Err(index.joint_error(&joints[i].name, "the <mimic> joints form a cycle"));
            }
            off += mul * off2;
            mul *= mul2;
            master = m2;
        }
        if master == i {
            return Err(index.joint_error(&joints[i].name, "a joint cannot mimic itself"));
        }
        if !joints[master].kind.is_single_dof() {
            return Err(index.joint_error(
                &joints[i].name,
                format!("<mimic> master `{}` is not a single-DOF joint", joints[master].name),
            ));
        }
        joints[i].mimic = Some(MimicRule { master, multiplier: mul, offset: off });
    }
    Ok(())
}
