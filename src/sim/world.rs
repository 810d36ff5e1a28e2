//! The simulated world: the cell (table, frame bars, two arms with Shadow hands), the jar on
//! its thread, the person, fingertip probes, the camera, all stepped by rapier.
//!
//! The API is synchronous and deterministic: the same scenario and seed give bit-identical
//! trajectories. A node (`ambidex node sim`) wraps it: it calls [`World::step`] in lockstep or
//! on a real-time clock, feeds [`World::set_joint_targets`] from the bus and publishes
//! [`World::joint_states`], [`World::fingertip_forces`], [`World::render_camera`] and
//! [`World::ground_truth`].
//! Frames: `world` is the cell's (`config/robots/ambidex_cell.urdf`, the kinematics' too):
//! origin on the table top, x from the robot towards the person, y to the robot's left, z up;
//! SI units.

use super::articulation::BaseMode;
use super::camera::CameraModel;
use super::convert::{to_isometry, to_pose};
use super::error::SimError;
use super::hand::ShadowHand;
use super::jar::{Jar, Part};
use super::person::Person;
use super::probe::{Probe, ProbeSpec};
use super::render::{Exposure, GrayImage, MarkerView, Renderer};
use super::robot::{build_robot, build_static_cell, CellModel, JointGroup, JointGroupState};
use super::safety::SafetyGuard;
use super::scenario::Scenario;
use super::touch::{fingertip_forces, FingertipForce};
use crate::kinematics::cell::{Cell, Side};
use nalgebra as na;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Collision group of the static cell (table, frame bars).
pub const GROUP_CELL: Group = Group::GROUP_3;

/// How far ahead along its motion the safety controller checks a moving arm (s).
pub const SAFETY_LOOKAHEAD_S: f64 = 0.05;

/// The true state of the objects, for tests and recording only: a controller must use the
/// vision node's estimate instead.
#[derive(Debug, Clone, Serialize, serde::Deserialize, PartialEq)]
pub struct GroundTruth {
    /// Always true: marks the message as ground truth.
    pub ground_truth: bool,
    pub time_s: f64,
    /// The jar body: origin at the base centre, z up its axis (as in `config/objects.yaml`).
    pub world_from_jar: na::Isometry3<f64>,
    /// The lid: origin at the centre of its underside, z out of its top (as in
    /// `config/objects.yaml`); when seated, `jar_from_lid` = (0, 0, body height).
    pub world_from_lid: na::Isometry3<f64>,
    /// Lid turns unscrewed (positive = loosened).
    pub lid_turns: f64,
    /// Lid rise above its seat along the jar axis (m).
    pub lid_rise_m: f64,
    /// Off the thread (it may still sit on the jar's neck).
    pub lid_released: bool,
    /// Off the jar: off the thread and lifted off the neck.
    #[serde(default)]
    pub lid_off: bool,
    pub person_holding: bool,
}

impl GroundTruth {
    /// Angle between the jar's axis and the world's up (deg): how far it is tipped over.
    pub fn jar_tilt_deg(&self) -> f64 {
        (self.world_from_jar.rotation * na::Vector3::z()).angle(&na::Vector3::z()).to_degrees()
    }
}

/// The simulated world.
pub struct World {
    scenario: Scenario,
    repo_root: PathBuf,
    pub(crate) phys: PhysicsWorld,
    pub(crate) jar: Jar,
    person: Person,
    probes: Vec<Probe>,
    /// Joint groups (arms, hands) in the order they were built.
    pub(crate) groups: Vec<JointGroup>,
    /// (name, colliders) of every fingertip (hand fingertips and probes).
    tips: Vec<(String, Vec<ColliderHandle>)>,
    forces: Vec<FingertipForce>,
    dt_s: f64,
    steps: u64,
    faults_applied: Vec<bool>,
    pub(crate) camera_blackout: bool,
    renderer: Renderer,
    /// Pixel noise has its own stream so that rendering or not does not change the physics.
    camera_rng: ChaCha8Rng,
    /// The arms' safety controller (with the robot enabled).
    safety: Option<SafetyGuard>,
    /// Safety stops not yet taken by [`World::take_safety_stops`].
    safety_stops: Vec<String>,
    /// The markers of the scenario's board: paper on the table, no collider of their own.
    board: Vec<MarkerView>,
}

impl World {
    /// Reads a scenario file and builds its world; paths in it are relative to `repo_root`.
    pub fn from_scenario_file(path: &Path, repo_root: &Path) -> Result<World, SimError> {
        let s = Scenario::load(path)?;
        World::from_scenario(&s, repo_root)
    }

    /// Builds the world of `scenario`; paths in it are relative to `repo_root`.
    pub fn from_scenario(scenario: &Scenario, repo_root: &Path) -> Result<World, SimError> {
        let mut rng = ChaCha8Rng::seed_from_u64(scenario.seed);
        let mut phys = PhysicsWorld::new();
        let g = scenario.physics.gravity_mps2;
        phys.gravity = Vector::new(g[0] as f32, g[1] as f32, g[2] as f32);
        let dt_s = 1.0 / scenario.physics.rate_hz;
        phys.integration_parameters.dt = dt_s as f32;
        phys.integration_parameters.num_solver_iterations = scenario.physics.solver_iterations;
        // Fingertips and lids are centimetre-sized: scale rapier's tolerances (slop 0.25 mm,
        // contact prediction 1 mm) instead of the metre-scale defaults (5 mm, 20 mm), which
        // would let fingertips 3 mm off the rim push it.
        phys.integration_parameters.length_unit = 0.05;

        let cell = CellModel::load(&scenario.robot, repo_root)?;
        build_static_cell(&mut phys, &cell)?;

        let p = &scenario.person;
        let mut hold = p.hold.isometry();
        let j = p.hold_jitter_m;
        hold.translation.vector += na::Vector3::new(
            rng.gen_range(-1.0..=1.0) * j[0],
            rng.gen_range(-1.0..=1.0) * j[1],
            rng.gen_range(-1.0..=1.0) * j[2],
        );
        let yaw = rng.gen_range(-1.0..=1.0) * p.hold_jitter_yaw_rad;
        hold.rotation *= na::UnitQuaternion::from_euler_angles(0.0, 0.0, yaw);
        let world_from_jar = to_pose(&hold);
        let markers = match (&scenario.jar.markers_file, scenario.jar.markers.is_empty()) {
            (Some(f), true) => super::objects::load_jar_markers(&repo_root.join(f))?,
            _ => scenario.jar.markers_or_default(),
        };
        // (A scenario built in code may skip `Scenario::validate`: never underflow.)
        let extra_substeps =
            scenario.physics.object_solver_iterations.saturating_sub(scenario.physics.solver_iterations);
        let jar = Jar::build(&mut phys, &scenario.jar, &markers, world_from_jar, extra_substeps);
        let person =
            Person::new(&mut phys, &scenario.person, jar.body, world_from_jar, scenario.jar.body_height_m);
        let (groups, safety) = if scenario.robot.enabled {
            let groups = build_robot(&mut phys, &scenario.robot, &cell)?;
            let kin = Cell::new(cell.model.clone(), cell.geometry.clone())
                .map_err(|e| SimError::invalid(&cell.geometry_path, "arms", e.to_string()))?;
            let guard = SafetyGuard::new(kin);
            // The start postures must be safe too.
            let q =
                |side: Side| groups.iter().find(|g| g.name() == side.arm_group()).map(|g| g.art().targets());
            for side in Side::BOTH {
                if let (Some(me), Some(other)) = (q(side), q(side.other())) {
                    guard.check(side, &me, &other, &Default::default()).map_err(|e| {
                        SimError::invalid(
                            &cell.geometry_path,
                            "robot.arm_start_q_rad",
                            format!("the start posture of `{}` is not safe: {}", side.arm_group(), e),
                        )
                    })?;
                }
            }
            (groups, Some(guard))
        } else {
            (Vec::new(), None)
        };

        let mut tips = Vec::new();
        for g in &groups {
            if let JointGroup::Hand(h) = g {
                tips.extend(h.fingertips.iter().cloned());
            }
        }
        let faults_applied = vec![false; scenario.faults.len()];
        let model = CameraModel::load(&repo_root.join(&scenario.camera.calibration))?;
        let mut camera_rng = ChaCha8Rng::seed_from_u64(scenario.seed ^ 0x5eed_ca3e_0000_0001);
        let mut scenario = scenario.clone();
        if let Some(f) = &scenario.camera.mounting {
            scenario.camera.pose = super::scenario::MountingFile::load(&repo_root.join(f))?.world_from_camera;
        }
        let renderer = Renderer::new(model, scenario.camera.pose.isometry(), &mut camera_rng);
        let board = match &scenario.board {
            Some(f) => super::objects::load_board_markers(&repo_root.join(f))?
                .into_iter()
                .map(|m| MarkerView {
                    id: m.id,
                    size_m: m.size_m,
                    world_from_marker: m.pose.isometry(),
                    // Nothing to leave out of the occlusion test: the table under the paper
                    // is behind its plane.
                    carrier: ColliderHandle::invalid(),
                })
                .collect(),
            None => Vec::new(),
        };
        Ok(World {
            scenario,
            repo_root: repo_root.to_path_buf(),
            phys,
            jar,
            person,
            probes: Vec::new(),
            groups,
            tips,
            forces: Vec::new(),
            dt_s,
            steps: 0,
            faults_applied,
            camera_blackout: false,
            renderer,
            camera_rng,
            safety,
            safety_stops: Vec::new(),
            board,
        })
    }

    /// The scenario this world was built from.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Repository root that scenario paths are relative to.
    pub fn repo_root(&self) -> &Path {
        &self.repo_root
    }

    /// Physics step (s).
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.dt_s
    }

    /// Advances the world by one physics step.
    pub fn step(&mut self) {
        let t = self.time_s();
        self.apply_faults(t);
        let press: f64 = self.forces.iter().filter(|f| f.touches_object).map(|f| f.pressure_n).sum();
        self.person.update(&mut self.phys, t, self.dt_s, press);
        self.jar.thread.before_step(&mut self.phys);
        self.guard_arm_motion();
        for g in &mut self.groups {
            g.art_mut().before_step(&mut self.phys, self.dt_s);
        }
        self.phys.step();
        self.jar.thread.after_step(&mut self.phys);
        for g in &mut self.groups {
            g.art_mut().after_step(&self.phys);
        }
        self.steps += 1;
        let objects = [self.jar.body_collider, self.jar.lid_collider];
        self.forces = fingertip_forces(&self.phys, &self.tips, &objects, self.dt_s);
    }

    /// Stops an arm whose next set-point the safety controller refuses (see [`super::safety`]).
    fn guard_arm_motion(&mut self) {
        let Some(guard) = &self.safety else { return };
        let arm = |side: Side| self.groups.iter().position(|g| g.name() == side.arm_group());
        let (Some(r), Some(l)) = (arm(Side::Right), arm(Side::Left)) else { return };
        if !self.groups[r].art().is_moving() && !self.groups[l].art().is_moving() {
            return;
        }
        let next: Vec<Vec<f64>> =
            [r, l].iter().map(|&i| self.groups[i].art().next_setpoints(self.dt_s)).collect();
        let now: Vec<Vec<f64>> = [r, l].iter().map(|&i| self.groups[i].art().setpoints()).collect();
        let hands = self.hand_postures(guard);
        let mut stop = Vec::new();
        // Check where the set-point will be a stopping time ahead at its present speed, not
        // only the next step: the joints lag and overshoot their set-points a little.
        let ahead = SAFETY_LOOKAHEAD_S / self.dt_s;
        let ahead: Vec<Vec<f64>> =
            (0..2).map(|k| now[k].iter().zip(&next[k]).map(|(a, b)| a + (b - a) * ahead).collect()).collect();
        for (k, (idx, side)) in [(r, Side::Right), (l, Side::Left)].into_iter().enumerate() {
            if next[k] == now[k] {
                continue;
            }
            if let Err(e) = guard.check(side, &ahead[k], &next[1 - k], &hands) {
                stop.push((idx, e.to_string()));
            }
        }
        let t = self.time_s();
        for (idx, why) in stop {
            let g = self.groups[idx].art_mut();
            g.hold();
            let at = g.setpoints();
            self.safety_stops.push(format!("t = {t:.3} s: safety stop of `{}` at {at:.3?}: {why}", g.group));
        }
    }

    /// Safety stops since the last call: an arm the safety controller stopped, and why.
    pub fn take_safety_stops(&mut self) -> Vec<String> {
        std::mem::take(&mut self.safety_stops)
    }

    /// Steps until `time_s` has passed `until_s`.
    pub fn run_until(&mut self, until_s: f64) {
        while self.time_s() + 0.5 * self.dt_s < until_s {
            self.step();
        }
    }

    fn apply_faults(&mut self, t: f64) {
        for (i, f) in self.scenario.faults.iter().enumerate() {
            if !self.faults_applied[i] && t >= f.at_s {
                self.faults_applied[i] = true;
                match f.kind.as_str() {
                    "camera_blackout" => self.camera_blackout = true,
                    "thread_stuck" => self.jar.thread.friction_scale = 10.0,
                    _ => {}
                }
            }
        }
    }

    /// The markers on the jar at their true poses now, and those of the board on the table.
    pub fn marker_views(&self) -> Vec<MarkerView> {
        self.jar
            .markers
            .iter()
            .map(|m| MarkerView {
                id: m.id,
                size_m: m.size_m,
                world_from_marker: to_isometry(&self.jar.world_from_marker(&self.phys, m)),
                carrier: match m.part {
                    Part::Body => self.jar.body_collider,
                    Part::Lid => self.jar.lid_collider,
                },
            })
            .chain(self.board.iter().cloned())
            .collect()
    }

    /// Renders the camera image now (grayscale, the calibration's size).
    pub fn render_camera(&mut self) -> GrayImage {
        let c = &self.scenario.camera;
        let exp = Exposure {
            noise_sigma: c.noise_sigma,
            blur_sigma_px: c.blur_sigma_px,
            gain: if self.camera_blackout { 0.0 } else { c.exposure },
        };
        let markers = self.marker_views();
        self.renderer.render(&self.phys, &markers, exp, &mut self.camera_rng)
    }

    /// The camera's renderer (model and pose).
    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    /// Contact force on each fingertip after the last step.
    pub fn fingertip_forces(&self) -> &[FingertipForce] {
        &self.forces
    }

    /// True object poses and thread state (marked as ground truth).
    pub fn ground_truth(&self) -> GroundTruth {
        let body = self.phys.bodies[self.jar.body].position();
        let lid = self.phys.bodies[self.jar.lid].position();
        let jar_from_lid = body.inv_mul(lid);
        let seat = self.scenario.jar.body_height_m + 0.5 * self.scenario.jar.lid_height_m;
        GroundTruth {
            ground_truth: true,
            time_s: self.time_s(),
            world_from_jar: to_isometry(body),
            world_from_lid: to_isometry(
                &(*lid * Pose::translation(0.0, 0.0, (-0.5 * self.scenario.jar.lid_height_m) as f32)),
            ),
            lid_turns: self.jar.thread.turns(),
            lid_rise_m: jar_from_lid.translation.z as f64 - seat,
            lid_released: self.jar.thread.released(),
            lid_off: self.jar.thread.off(),
            person_holding: self.person.holding(),
        }
    }

    /// The person lets go of the jar now.
    pub fn person_let_go(&mut self) {
        let t = self.time_s();
        self.person.let_go(&mut self.phys, t);
    }

    /// Adds a fingertip probe at `world_from_anchor`; returns its index.
    pub fn add_probe(
        &mut self,
        name: &str,
        spec: ProbeSpec,
        world_from_anchor: &na::Isometry3<f64>,
    ) -> usize {
        let p = Probe::insert(&mut self.phys, name, spec, to_pose(world_from_anchor));
        self.tips.push((name.to_string(), vec![p.tip_collider]));
        self.probes.push(p);
        self.probes.len() - 1
    }

    /// Moves probe `index`'s anchor to `world_from_anchor` over the next step.
    pub fn set_probe_anchor(
        &mut self,
        index: usize,
        world_from_anchor: &na::Isometry3<f64>,
    ) -> Result<(), SimError> {
        let p = self.probes.get(index).ok_or_else(|| SimError::Command(format!("no probe {index}")))?;
        self.phys.bodies[p.anchor].set_next_kinematic_position(to_pose(world_from_anchor));
        Ok(())
    }

    /// Position of probe `index`'s tip centre (world, m).
    pub fn probe_tip_m(&self, index: usize) -> Option<na::Point3<f64>> {
        let p = self.probes.get(index)?;
        let t = self.phys.bodies[p.tip].translation();
        Some(na::Point3::new(t.x as f64, t.y as f64, t.z as f64))
    }

    /// Names of the joint groups (`right_arm`, `right_hand`, `left_arm`, `left_hand`, and
    /// hands added with [`World::add_hand_on_stand`]).
    pub fn groups(&self) -> Vec<String> {
        self.groups.iter().map(|g| g.name().to_string()).collect()
    }

    /// Commands joint targets (rad) of `group`: 7 for an arm (URDF order), 24 for a hand
    /// (canonical Shadow order). Targets are clamped to the limits and approached within the
    /// velocity limits.
    /// An arm target that would leave the security box or come too near the table, the frame
    /// or the other arm is refused ([`super::safety`]); the arm keeps its previous target.
    pub fn set_joint_targets(&mut self, group: &str, q_rad: &[f64]) -> Result<(), SimError> {
        if Side::of_arm_group(group).is_some() {
            let q = self.group(group)?.art().clamped_targets(q_rad)?;
            self.guard_target(group, &q)?;
        }
        self.group_mut(group)?.set_targets(q_rad)
    }

    /// Refuses an arm target (clamped into the limits) that the safety controller does not
    /// pass with the other arm at its target.
    fn guard_target(&self, group: &str, q_rad: &[f64]) -> Result<(), SimError> {
        if let (Some(guard), Some(side)) = (&self.safety, Side::of_arm_group(group)) {
            let other_q = self.group(side.other().arm_group())?.art().targets();
            guard.check_command(group, side, q_rad, &other_q, &self.hand_postures(guard))?;
        }
        Ok(())
    }

    /// Both hands' measured postures (right, left) for the safety controller; a cell without
    /// a hand has it open.
    fn hand_postures(&self, guard: &SafetyGuard) -> [Vec<f64>; 2] {
        Side::BOTH.map(|side| {
            self.groups
                .iter()
                .find(|g| g.name() == side.hand_group())
                .map(|g| {
                    guard.hand_posture(side, g.art().joints.iter().map(|j| (j.name.as_str(), j.position_rad)))
                })
                .unwrap_or_default()
        })
    }

    fn group(&self, group: &str) -> Result<&JointGroup, SimError> {
        self.groups
            .iter()
            .find(|g| g.name() == group)
            .ok_or_else(|| SimError::Command(format!("no joint group `{group}`")))
    }

    /// Puts `group` at `q_rad` at once (a start posture), without dynamics.
    pub fn teleport_joints(&mut self, group: &str, q_rad: &[f64]) -> Result<(), SimError> {
        let idx = self
            .groups
            .iter()
            .position(|g| g.name() == group)
            .ok_or_else(|| SimError::Command(format!("no joint group `{group}`")))?;
        let q = match &self.groups[idx] {
            JointGroup::Hand(h) => {
                let c = super::hand::couple(q_rad);
                let mut art_q = vec![0.0; c.len()];
                h.set_targets_check(&c)?;
                for (i, v) in c.iter().enumerate() {
                    art_q[h.order()[i]] = *v;
                }
                art_q
            }
            JointGroup::Arm(a) => {
                let q = a.clamped_targets(q_rad)?;
                self.guard_target(group, &q)?;
                q
            }
        };
        let tip = |w: &World| {
            let a = w.groups[idx].art();
            *w.phys.bodies[a.links[&a.tip_link]].position()
        };
        let before = tip(self);
        self.groups[idx].art_mut().set_targets_now(&mut self.phys, &q)?;
        // The hand welded to an arm's flange moves with it.
        if let Some(hand) = Side::of_arm_group(group).map(Side::hand_group) {
            let delta = tip(self) * before.inverse();
            if let Some(h) = self.groups.iter().find(|g| g.name() == hand) {
                for &b in h.art().links.values() {
                    let body = &mut self.phys.bodies[b];
                    let p = delta * *body.position();
                    body.set_position(p, true);
                    body.set_linvel(Vector::ZERO, true);
                    body.set_angvel(Vector::ZERO, true);
                }
            }
        }
        Ok(())
    }

    fn group_mut(&mut self, group: &str) -> Result<&mut JointGroup, SimError> {
        self.groups
            .iter_mut()
            .find(|g| g.name() == group)
            .ok_or_else(|| SimError::Command(format!("no joint group `{group}`")))
    }

    /// Measured joint states of every group.
    pub fn joint_states(&self) -> Vec<JointGroupState> {
        self.groups.iter().map(|g| g.state()).collect()
    }

    /// Adds a Shadow hand from `urdf` (relative to the repository root) on a kinematic stand
    /// at `world_from_hand_root`, as joint group `group`; its fingertips are sensed.
    pub fn add_hand_on_stand(
        &mut self,
        group: &str,
        urdf: &Path,
        world_from_hand_root: &na::Isometry3<f64>,
    ) -> Result<(), SimError> {
        let h = ShadowHand::build(
            &mut self.phys,
            &self.repo_root.join(urdf),
            group,
            to_pose(world_from_hand_root),
            BaseMode::Kinematic,
        )?;
        self.tips.extend(h.fingertips.iter().cloned());
        self.groups.push(JointGroup::Hand(h));
        Ok(())
    }

    /// `world_from_link` of URDF link `link` of joint group `group`, now.
    pub fn link_pose(&self, group: &str, link: &str) -> Option<na::Isometry3<f64>> {
        let g = self.groups.iter().find(|g| g.name() == group)?;
        let h = g.art().links.get(link)?;
        Some(to_isometry(self.phys.bodies[*h].position()))
    }

    /// Number of rigid bodies and impulse joints (for benchmarks and reports).
    pub fn counts(&self) -> (usize, usize) {
        (self.phys.bodies.len(), self.phys.impulse_joints.len())
    }

    /// Applies a torque about the jar's axis to the lid for the next step (N m), e.g. to test
    /// the thread's friction without fingers.
    pub fn apply_lid_torque(&mut self, torque_nm: f64) {
        let axis = self.phys.bodies[self.jar.body].position().rotation * Vector::Z;
        let lid = &mut self.phys.bodies[self.jar.lid];
        lid.reset_torques(true);
        lid.add_torque(axis * torque_nm as f32, true);
    }

    /// Applies a constant force (world frame, N) at the lid's centre of mass until changed.
    pub fn set_lid_force_world(&mut self, force_n: na::Vector3<f64>) {
        let lid = &mut self.phys.bodies[self.jar.lid];
        lid.reset_forces(true);
        lid.add_force(super::convert::to_vec(&force_n), true);
    }

    /// Clears torques applied with [`World::apply_lid_torque`].
    pub fn clear_lid_torque(&mut self) {
        self.phys.bodies[self.jar.lid].reset_torques(true);
    }
}
