//! [`HandBackend`] on the simulated world: the Shadow hand of a joint group of
//! [`crate::sim::World`], commanded by posture, stepped with the physics, its fingertip forces
//! read from the contact graph.

use super::backend::HandBackend;
use super::model::Finger;
use super::posture::{HandPosture, N_JOINTS};
use crate::sim::World;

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
