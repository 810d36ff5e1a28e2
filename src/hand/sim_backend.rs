//! [`HandBackend`] on the simulated world: the Shadow hand of a joint group of
//! [`crate::sim::World`], commanded by posture, stepped with the physics, its fingertip forces
//! read from the contact graph.

use std::path::Path;

use nalgebra as na;

use super::backend::HandBackend;
use super::demos::LidGeometry;
use super::error::HandError;
use super::model::{matches_name, Finger};
use super::posture::{HandPosture, N_JOINTS};
use crate::kinematics::chain::SerialChain;
use crate::kinematics::urdf_loader::load_urdf_file;
use crate::sim::scenario::JarSpec;
use crate::sim::{Scenario, World};

/// Joint group of the hand in [`cap_turning_world`].
pub const CAP_TURNING_HAND: &str = "right_hand";

/// A world for turning a lid: the jar of `jar` held by the person (no robot, a noise-free
/// camera), and the Shadow hand of `hand_urdf` (relative to `repo_root`) as joint group
/// [`CAP_TURNING_HAND`] on a stand above it, palm down, placed so that the demonstrations' lid
/// circle ([`LidGeometry::default`]) lies on the lid's rim at mid-height, fingers along the
/// world's +x. `tests/hand/sim.rs` and `ambidex hand cycle --sim` run the cap-turning skill in
/// it.
pub fn cap_turning_world(repo_root: &Path, hand_urdf: &Path, jar: JarSpec) -> Result<World, HandError> {
    let mut s = Scenario { name: "cap_turning".into(), jar, ..Scenario::default() };
    s.robot.enabled = false;
    s.camera.noise_sigma = 0.0;
    let sim_err = |e: crate::sim::SimError| HandError::Invalid(e.to_string());
    s.validate(Path::new("the cap-turning world")).map_err(sim_err)?;
    let mut w = World::from_scenario(&s, repo_root).map_err(sim_err)?;
    let lid = w.ground_truth().world_from_lid;
    let centre_world = lid * na::Point3::new(0.0, 0.0, 0.5 * s.jar.lid_height_m);
    // Palm frame: y up (the palm faces down, -y), fingers along world +x.
    let rot = na::Rotation3::from_matrix_unchecked(na::Matrix3::from_columns(&[
        na::Vector3::y(),
        na::Vector3::z(),
        na::Vector3::x(),
    ]));
    let rot = na::UnitQuaternion::from_rotation_matrix(&rot);
    let c_palm = LidGeometry::default().centre_palm_m;
    let world_from_palm =
        na::Isometry3::from_parts(na::Translation3::from(centre_world.coords - (rot * c_palm)), rot);
    add_hand_at_palm(&mut w, CAP_TURNING_HAND, hand_urdf, &world_from_palm)?;
    Ok(w)
}

/// Puts the Shadow hand of `hand_urdf` (relative to the world's repository root) on a stand
/// as joint group `group`, with its palm frame at `world_from_palm` when the wrist is at zero
/// (the stand holds the URDF's root, `forearm` or `*_forearm`; the palm's offset, to `palm` or
/// `*_palm`, comes from the URDF).
pub fn add_hand_at_palm(
    world: &mut World,
    group: &str,
    hand_urdf: &Path,
    world_from_palm: &na::Isometry3<f64>,
) -> Result<(), HandError> {
    let path = world.repo_root().join(hand_urdf);
    let model = load_urdf_file(&path)?;
    let link = |name: &str| {
        model.links.iter().find(|l| matches_name(&l.name, name)).map(|l| l.name.clone()).ok_or_else(|| {
            HandError::Model { path: path.clone(), reason: format!("link `{name}` not found") }
        })
    };
    let chain = SerialChain::new(&model, &link("forearm")?, &link("palm")?)?;
    let root_from_palm = chain.fk(&vec![0.0; chain.dof()]);
    let world_from_root = world_from_palm * root_from_palm.inverse();
    world.add_hand_on_stand(group, hand_urdf, &world_from_root).map_err(|e| HandError::Invalid(e.to_string()))
}

/// A Shadow hand of `world`, joint group `group` (canonical 24-joint order).
pub struct SimHand<'w> {
    pub world: &'w mut World,
    group: String,
    /// Index into the world's fingertip readings of thumb, index, middle, ring, little.
    tips: [Option<usize>; 5],
    /// The last command that the world refused (e.g. a NaN), for the caller to inspect.
    pub last_error: Option<String>,
}

/// Which finger a fingertip link belongs to, from its name (`rh_thdistal`, `FFdistal`, ...).
pub fn finger_of_link(name: &str) -> Option<Finger> {
    let n = name.to_ascii_lowercase();
    let n = n.rsplit('_').next().unwrap_or(&n);
    let prefix = n.strip_suffix("distal").or_else(|| n.strip_suffix("tip"))?;
    match prefix.get(prefix.len().saturating_sub(2)..)? {
        "th" => Some(Finger::Thumb),
        "ff" => Some(Finger::Index),
        "mf" => Some(Finger::Middle),
        "rf" => Some(Finger::Ring),
        "lf" => Some(Finger::Little),
        _ => None,
    }
}

/// Which finger (index into [`Finger::ALL`]: thumb, index, middle, ring, little) a fingertip
/// reading of the world belongs to, if it is one of hand `group`'s (`<group>/<link>`).
pub fn finger_index_of_reading(reading: &str, group: &str) -> Option<usize> {
    let link = reading.strip_prefix(group)?.strip_prefix('/')?;
    let finger = finger_of_link(link)?;
    Finger::ALL.iter().position(|x| *x == finger)
}

impl<'w> SimHand<'w> {
    /// The hand of `group`; fails when the world has no such hand group.
    pub fn new(world: &'w mut World, group: &str) -> Result<Self, String> {
        let states = world.joint_states();
        let g = states
            .iter()
            .find(|g| g.group == group)
            .ok_or_else(|| format!("the world has no joint group '{group}' (it has {:?})", world.groups()))?;
        if g.position_rad.len() != N_JOINTS {
            return Err(format!(
                "group '{group}' has {} joints, a Shadow hand has {N_JOINTS}",
                g.position_rad.len()
            ));
        }
        let mut tips = [None; 5];
        for (i, f) in world.fingertip_forces().iter().enumerate() {
            if let Some(k) = finger_index_of_reading(&f.name, group) {
                tips[k] = Some(i);
            }
        }
        Ok(SimHand { world, group: group.to_string(), tips, last_error: None })
    }
}

impl HandBackend for SimHand<'_> {
    fn command(&mut self, posture: HandPosture) {
        if let Err(e) = self.world.set_joint_targets(&self.group, &posture.q_rad) {
            self.last_error = Some(e.to_string());
        }
    }

    fn measured(&self) -> HandPosture {
        self.world
            .joint_states()
            .into_iter()
            .find(|g| g.group == self.group)
            .and_then(|g| HandPosture::from_slice(&g.position_rad))
            .unwrap_or_default()
    }

    fn fingertip_forces_n(&self) -> [f64; 5] {
        let readings = self.world.fingertip_forces();
        self.tips.map(|i| i.and_then(|i| readings.get(i)).map_or(0.0, |f| f.pressure_n))
    }

    fn step(&mut self, dt_s: f64) {
        let until = self.world.time_s() + dt_s;
        self.world.run_until(until);
    }
}
