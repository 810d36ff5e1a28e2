//! Scenario files (`config/scenarios/*.yaml`): the jar's geometry and thread, where the person
//! presents it and what the person does, the camera and its image defects, the physics rate.
//!
//! Every field has a default that makes a working cell, so a scenario states only what it
//! changes. Unknown fields are errors (a typo must not silently fall back to a default), and
//! every error names the file, line and column, or the field and the allowed range.
//! Frames: `world` is the cell's (`config/robots/ambidex_cell.urdf`): origin on the table top,
//! x from the robot towards the person, y to the robot's left, z up; lengths in metres, angles
//! in radians, masses in kilograms, torques in newton metres.

use super::error::SimError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A pose as written in YAML: translation and roll-pitch-yaw (extrinsic x, y, z).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    pub xyz_m: [f64; 3],
    #[serde(default)]
    pub rpy_rad: [f64; 3],
}

impl PoseSpec {
    /// The pose as an isometry (`parent_from_child`).
    pub fn isometry(&self) -> nalgebra::Isometry3<f64> {
        nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(self.xyz_m[0], self.xyz_m[1], self.xyz_m[2]),
            nalgebra::UnitQuaternion::from_euler_angles(self.rpy_rad[0], self.rpy_rad[1], self.rpy_rad[2]),
        )
    }
}

/// The cell camera's mounting file (`config/camera_mounting.yaml`, what `ambidex vision
/// calibrate-mounting -o` writes): `world_from_camera: {xyz_m, rpy_rad}`, the OpenCV camera
/// frame in the world. One file that the simulator (a scenario's `camera.mounting`) and the
/// robot server (which turns vision's camera-frame poses into the world's) both read.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountingFile {
    pub world_from_camera: PoseSpec,
}

impl MountingFile {
    /// Reads a mounting file; errors name the file and the line.
    pub fn load(path: &Path) -> Result<MountingFile, SimError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| SimError::Io { path: path.to_path_buf(), source })?;
        let m: MountingFile = serde_yaml::from_str(&text).map_err(|e| SimError::from_yaml(path, &e))?;
        let p = m.world_from_camera;
        if !p.xyz_m.iter().chain(&p.rpy_rad).all(|v| v.is_finite()) {
            return Err(SimError::invalid(path, "world_from_camera", "every number must be finite"));
        }
        Ok(m)
    }
}

/// Physics settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicsSpec {
    /// Physics steps per simulated second.
    pub rate_hz: f64,
    /// Solver iterations per step (rapier's substeps).
    pub solver_iterations: usize,
    /// Substeps per step for the jar, its lid and whatever touches them (a hand turning the
    /// lid): fingertip friction on a lid needs a converged contact solver, the rest of the cell
    /// does not (see `docs/sim.md`). At least `solver_iterations`.
    pub object_solver_iterations: usize,
    pub gravity_mps2: [f64; 3],
}

impl Default for PhysicsSpec {
    fn default() -> Self {
        PhysicsSpec {
            rate_hz: 500.0,
            solver_iterations: 4,
            object_solver_iterations: 12,
            gravity_mps2: [0.0, 0.0, -9.81],
        }
    }
}

/// The thread between jar and lid: a helix of `pitch_m` per turn, released after `turns`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ThreadSpec {
    /// Axial rise of the lid per full turn (m).
    pub pitch_m: f64,
    /// Turns (counter-clockwise about the jar's +z, i.e. unscrewing) after which the lid is free.
    pub turns_to_release: f64,
    /// Torque the thread holds before it starts to slip (N m).
    pub static_torque_nm: f64,
    /// Torque the thread resists with while turning (N m).
    pub dynamic_torque_nm: f64,
}

impl Default for ThreadSpec {
    fn default() -> Self {
        ThreadSpec { pitch_m: 0.003, turns_to_release: 1.5, static_torque_nm: 0.04, dynamic_torque_nm: 0.025 }
    }
}

/// One ArUco marker glued on the jar body or the lid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerSpec {
    /// `DICT_4X4_50` id, 0..49.
    pub id: u32,
    /// Side of the black square (m).
    pub size_m: f64,
    /// `body` or `lid`.
    pub on: String,
    /// `part_from_marker` (part frames as in `config/objects.yaml`: the body's base centre,
    /// the lid's underside centre): marker origin at its centre, z out of the printed face,
    /// x to the right and y up as printed (OpenCV's first corner is top-left: (-s/2, +s/2, 0)).
    pub pose: PoseSpec,
}

/// The jar: an oval (elliptic) body and a round lid on a thread.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JarSpec {
    /// Half-axes of the body's ellipse along its x and y (m).
    pub body_semi_axes_m: [f64; 2],
    pub body_height_m: f64,
    pub body_mass_kg: f64,
    /// Lid radius (m), 0.015 to 0.035 as the cap-turning skill is trained for.
    pub lid_radius_m: f64,
    pub lid_height_m: f64,
    pub lid_mass_kg: f64,
    /// Coulomb friction coefficient of the lid rim and the body surface.
    pub friction: f64,
    pub thread: ThreadSpec,
    /// Markers; empty means those of `markers_file`, or without one a built-in set (one on
    /// each of the body's +-y faces, one on the lid top).
    pub markers: Vec<MarkerSpec>,
    /// The vision crate's objects file (relative to the repository root) with the `jar` and
    /// `lid` markers; `null` for the built-in set.
    pub markers_file: Option<PathBuf>,
}

impl Default for JarSpec {
    fn default() -> Self {
        JarSpec {
            // The hazelnut-spread jar of config/objects.yaml: 0.064 m deep (x) by 0.080 m wide
            // (y), 0.090 m to the thread, lid 0.068 m across and 0.020 m high.
            body_semi_axes_m: [0.032, 0.040],
            body_height_m: 0.09,
            body_mass_kg: 0.35,
            lid_radius_m: 0.034,
            lid_height_m: 0.02,
            lid_mass_kg: 0.03,
            friction: 1.0,
            thread: ThreadSpec::default(),
            markers: Vec::new(),
            markers_file: Some(PathBuf::from("config/objects.yaml")),
        }
    }
}

impl JarSpec {
    /// This jar's thread closed with the same preload on a lid of `lid_radius_m`: a thread's
    /// friction torque is the preload times the thread radius (times friction and lead
    /// terms), so both torques scale with the lid radius, and the fingertips must push the same
    /// tangential force at any rim to turn it.
    pub fn thread_for_lid_radius(&self, lid_radius_m: f64) -> ThreadSpec {
        let scale = lid_radius_m / self.lid_radius_m;
        ThreadSpec {
            static_torque_nm: self.thread.static_torque_nm * scale,
            dynamic_torque_nm: self.thread.dynamic_torque_nm * scale,
            ..self.thread.clone()
        }
    }

    /// The markers to put on the jar: the scenario's, or the default set.
    pub fn markers_or_default(&self) -> Vec<MarkerSpec> {
        if !self.markers.is_empty() {
            return self.markers.clone();
        }
        let h = self.body_height_m;
        let b = self.body_semi_axes_m[1];
        let half_pi = std::f64::consts::FRAC_PI_2;
        vec![
            // On the body's -y face (towards the default camera), printed upright (marker y =
            // jar z), 0.5 mm proud of the surface.
            MarkerSpec {
                id: 1,
                size_m: 0.03,
                on: "body".into(),
                pose: PoseSpec { xyz_m: [0.0, -b - 0.0005, 0.5 * h], rpy_rad: [half_pi, 0.0, 0.0] },
            },
            // On the +y face.
            MarkerSpec {
                id: 2,
                size_m: 0.03,
                on: "body".into(),
                pose: PoseSpec {
                    xyz_m: [0.0, b + 0.0005, 0.5 * h],
                    rpy_rad: [half_pi, 0.0, std::f64::consts::PI],
                },
            },
            // On the lid's top face.
            MarkerSpec {
                id: 3,
                size_m: (self.lid_radius_m * 1.1).min(0.03),
                on: "lid".into(),
                pose: PoseSpec { xyz_m: [0.0, 0.0, self.lid_height_m + 0.0005], rpy_rad: [0.0, 0.0, 0.0] },
            },
        ]
    }
}

/// One step of the person's schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PersonEvent {
    /// Scenario time at which the event starts (s).
    pub at_s: f64,
    /// Move the held jar to this `world_from_jar` pose over `duration_s`.
    #[serde(default)]
    pub move_to: Option<PoseSpec>,
    #[serde(default)]
    pub duration_s: f64,
    /// Let go of the jar.
    #[serde(default)]
    pub let_go: bool,
}

/// The person who presents the jar.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PersonSpec {
    /// `world_from_jar` where the person holds the jar at the start (jar frame: origin at the
    /// body's bottom centre, z along the axis towards the lid).
    pub hold: PoseSpec,
    /// Random offset added to `hold`, uniform in +- these (m), drawn from the scenario seed.
    pub hold_jitter_m: [f64; 3],
    /// Random yaw offset about the jar axis, uniform in +- this (rad).
    pub hold_jitter_yaw_rad: f64,
    /// Stiffness of the person's grip, translational (N/m) and rotational (N m/rad).
    pub grip_stiffness_n_per_m: f64,
    pub grip_stiffness_nm_per_rad: f64,
    /// Largest force the person's grip exerts (N); the robot can pull the jar out of it.
    pub grip_max_force_n: f64,
    /// Let go once the robot's fingers press the jar with at least this total force (N)
    /// for `let_go_after_s`; `None` = only on the schedule.
    pub let_go_on_grasp_n: Option<f64>,
    pub let_go_after_s: f64,
    /// How long letting go takes (s): the grip fades to nothing over it, as a hand opens;
    /// 0 = at once.
    pub release_s: f64,
    pub schedule: Vec<PersonEvent>,
}

impl Default for PersonSpec {
    fn default() -> Self {
        PersonSpec {
            // The hand-over pose of config/cell_geometry.yaml, the jar's -y face (its first
            // marker) turned towards the camera.
            hold: PoseSpec { xyz_m: [0.45, 0.0, 0.20], rpy_rad: [0.0, 0.0, std::f64::consts::FRAC_PI_2] },
            hold_jitter_m: [0.0; 3],
            hold_jitter_yaw_rad: 0.0,
            grip_stiffness_n_per_m: 2000.0,
            grip_stiffness_nm_per_rad: 20.0,
            grip_max_force_n: 30.0,
            let_go_on_grasp_n: None,
            let_go_after_s: 0.5,
            release_s: 0.0,
            schedule: Vec::new(),
        }
    }
}

/// The camera: calibration file and mounting, and the image defects.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraSpec {
    /// OpenCV calibration YAML, relative to the repository root.
    pub calibration: PathBuf,
    /// `world_from_camera`, OpenCV camera frame (x right, y down, z forward).
    pub pose: PoseSpec,
    /// A mounting file (relative to the repository root, as `config/camera_mounting.yaml`)
    /// whose `world_from_camera` replaces `pose` when the world is built.
    pub mounting: Option<PathBuf>,
    /// Standard deviation of additive Gaussian pixel noise (grey levels, 0..255).
    pub noise_sigma: f64,
    /// Gaussian blur standard deviation (px); 0 = sharp.
    pub blur_sigma_px: f64,
    /// Exposure gain: 1 maps white paper to 230 grey levels.
    pub exposure: f64,
}

impl Default for CameraSpec {
    fn default() -> Self {
        CameraSpec {
            calibration: PathBuf::from("config/camera.yaml"),
            // Beyond the hand-over area on the person's side, 0.65 m from the jar and 0.4 m
            // above it, looking back at the robot along -x and 25 deg down.
            pose: PoseSpec {
                xyz_m: [1.10, 0.0, 0.60],
                rpy_rad: [
                    -std::f64::consts::FRAC_PI_2 - 25f64.to_radians(),
                    0.0,
                    std::f64::consts::FRAC_PI_2,
                ],
            },
            mounting: None,
            noise_sigma: 2.0,
            blur_sigma_px: 0.0,
            exposure: 1.0,
        }
    }
}

/// The robot in the cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotSpec {
    /// Build the two arms and hands (false: jar, person, table and frame only).
    pub enabled: bool,
    /// The cell geometry (relative to the repository root): its URDF gives the table, the
    /// frame, the two arms on their mounts and the hands on their flanges, in the cell's
    /// world frame; the same file the kinematics and the reach map read.
    pub cell: PathBuf,
    /// Posture both arms start in (rad, URDF joint order); `null` = each arm's `rest_q_rad`
    /// of the cell geometry.
    pub arm_start_q_rad: Option<Vec<f64>>,
}

impl Default for RobotSpec {
    fn default() -> Self {
        RobotSpec { enabled: true, cell: PathBuf::from("config/cell_geometry.yaml"), arm_start_q_rad: None }
    }
}

/// A fault injected into the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    pub at_s: f64,
    /// `camera_blackout` (frames are black from then on) or `thread_stuck` (static torque x10).
    pub kind: String,
}

/// A whole scenario.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    pub name: String,
    /// Seed of every random choice of the run (pose jitter, pixel noise).
    pub seed: u64,
    pub physics: PhysicsSpec,
    pub jar: JarSpec,
    pub person: PersonSpec,
    pub camera: CameraSpec,
    pub robot: RobotSpec,
    pub faults: Vec<FaultSpec>,
    /// A marker board lying on the table (relative to the repository root; the format of
    /// `config/objects.yaml` with one object, the world: `config/boards/table.yaml`), drawn by
    /// the camera; `ambidex vision calibrate-mounting` measures the camera's mounting from it.
    pub board: Option<PathBuf>,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, SimError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| SimError::Io { path: path.to_path_buf(), source })?;
        Scenario::parse(&text, path)
    }

    /// Parses and validates scenario YAML; `path` is used in error messages only.
    pub fn parse(text: &str, path: &Path) -> Result<Scenario, SimError> {
        let s: Scenario = serde_yaml::from_str(text).map_err(|e| SimError::from_yaml(path, &e))?;
        s.validate(path)?;
        Ok(s)
    }

    /// Checks every field's range (what [`Scenario::parse`] checks); `path` names the source
    /// in errors.
    pub fn validate(&self, path: &Path) -> Result<(), SimError> {
        let range = |field: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(SimError::invalid(path, field, format!("{v} is outside [{lo}, {hi}]")))
            }
        };
        range("physics.rate_hz", self.physics.rate_hz, 100.0, 10_000.0)?;
        if self.physics.solver_iterations == 0 || self.physics.solver_iterations > 50 {
            return Err(SimError::invalid(path, "physics.solver_iterations", "expected 1..=50"));
        }
        let base = self.physics.solver_iterations;
        if self.physics.object_solver_iterations < base || self.physics.object_solver_iterations > 50 {
            return Err(SimError::invalid(
                path,
                "physics.object_solver_iterations",
                format!("expected {base}..=50 (at least physics.solver_iterations)"),
            ));
        }
        let j = &self.jar;
        range("jar.lid_radius_m", j.lid_radius_m, 0.015, 0.035)?;
        range("jar.lid_height_m", j.lid_height_m, 0.005, 0.05)?;
        range("jar.body_semi_axes_m[0]", j.body_semi_axes_m[0], 0.02, 0.1)?;
        range("jar.body_semi_axes_m[1]", j.body_semi_axes_m[1], 0.02, 0.1)?;
        range("jar.body_height_m", j.body_height_m, 0.03, 0.3)?;
        range("jar.body_mass_kg", j.body_mass_kg, 0.01, 5.0)?;
        range("jar.lid_mass_kg", j.lid_mass_kg, 0.001, 1.0)?;
        range("jar.friction", j.friction, 0.0, 3.0)?;
        range("jar.thread.pitch_m", j.thread.pitch_m, 1e-4, 0.02)?;
        range("jar.thread.turns_to_release", j.thread.turns_to_release, 0.05, 20.0)?;
        range("jar.thread.static_torque_nm", j.thread.static_torque_nm, 0.0, 10.0)?;
        range("jar.thread.dynamic_torque_nm", j.thread.dynamic_torque_nm, 0.0, j.thread.static_torque_nm)?;
        for (i, m) in j.markers.iter().enumerate() {
            if m.id >= 50 {
                return Err(SimError::invalid(
                    path,
                    &format!("jar.markers[{i}].id"),
                    "DICT_4X4_50 has ids 0..49",
                ));
            }
            range(&format!("jar.markers[{i}].size_m"), m.size_m, 0.005, 0.2)?;
            if m.on != "body" && m.on != "lid" {
                return Err(SimError::invalid(
                    path,
                    &format!("jar.markers[{i}].on"),
                    format!("expected `body` or `lid`, got `{}`", m.on),
                ));
            }
        }
        let p = &self.person;
        range("person.grip_max_force_n", p.grip_max_force_n, 0.0, 1000.0)?;
        range("person.let_go_after_s", p.let_go_after_s, 0.0, 1e6)?;
        range("person.release_s", p.release_s, 0.0, 60.0)?;
        for (i, e) in p.schedule.iter().enumerate() {
            range(&format!("person.schedule[{i}].at_s"), e.at_s, 0.0, 1e6)?;
            range(&format!("person.schedule[{i}].duration_s"), e.duration_s, 0.0, 1e6)?;
            if e.move_to.is_none() && !e.let_go {
                return Err(SimError::invalid(
                    path,
                    &format!("person.schedule[{i}]"),
                    "an event needs `move_to` or `let_go: true`",
                ));
            }
        }
        range("camera.noise_sigma", self.camera.noise_sigma, 0.0, 100.0)?;
        range("camera.blur_sigma_px", self.camera.blur_sigma_px, 0.0, 10.0)?;
        range("camera.exposure", self.camera.exposure, 0.01, 10.0)?;
        for (i, f) in self.faults.iter().enumerate() {
            if f.kind != "camera_blackout" && f.kind != "thread_stuck" {
                return Err(SimError::invalid(
                    path,
                    &format!("faults[{i}].kind"),
                    format!("unknown fault `{}`; expected camera_blackout or thread_stuck", f.kind),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped mounting file is the simulated cell's camera; a broken one names its line.
    #[test]
    fn the_mounting_file_is_the_cell_camera_and_errors_name_the_line() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let m = MountingFile::load(&root.join("config/camera_mounting.yaml")).unwrap().world_from_camera;
        let d = CameraSpec::default().pose;
        let off = (m.isometry().inverse() * d.isometry()).translation.vector.norm();
        assert!(
            off < 1e-9 && m.isometry().rotation.angle_to(&d.isometry().rotation) < 1e-9,
            "{m:?} vs {d:?}"
        );
        let dir = std::env::temp_dir().join(format!("ambidex-mounting-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("m.yaml");
        std::fs::write(&bad, "# a comment\nworld_from_camera: {xyz_m: [1.0, 0.0], rpy_rad: [0, 0, 0]}\n")
            .unwrap();
        let e = MountingFile::load(&bad).unwrap_err().to_string();
        assert!(e.contains("m.yaml") && e.contains("line 2"), "{e}");
        std::fs::write(&bad, "world_from_camera: {xyz_m: [.nan, 0.0, 0.0]}\n").unwrap();
        let e = MountingFile::load(&bad).unwrap_err().to_string();
        assert!(e.contains("world_from_camera") && e.contains("finite"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn empty_scenario_is_the_default_cell() {
        let s = Scenario::parse("{}", Path::new("x.yaml")).unwrap();
        assert_eq!(s.physics.rate_hz, 500.0);
        assert_eq!(s.jar.markers_or_default().len(), 3);
    }

    #[test]
    fn typo_is_located() {
        let e = Scenario::parse("jar:\n  lid_radius: 0.02\n", Path::new("s.yaml")).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("s.yaml:2:"), "{msg}");
        assert!(msg.contains("lid_radius"), "{msg}");
    }

    #[test]
    fn out_of_range_lid_names_the_field() {
        let e = Scenario::parse("jar:\n  lid_radius_m: 0.05\n", Path::new("s.yaml")).unwrap_err();
        assert!(e.to_string().contains("jar.lid_radius_m"), "{e}");
        let e = Scenario::parse("faults:\n  - {at_s: 1, kind: meteor}\n", Path::new("s.yaml")).unwrap_err();
        assert!(e.to_string().contains("faults[0].kind"), "{e}");
    }
}
