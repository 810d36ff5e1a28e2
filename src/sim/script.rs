//! Scripts of joint targets for `ambidex sim run`: time-stamped commands, no state machine.
//!
//! ```yaml
//! duration_s: 3.0
//! sample_every_s: 0.1
//! commands:
//!   - {at_s: 0.0, group: right_hand, q_rad: [0, 0, ...24 values]}
//!   - {at_s: 1.5, let_go: true}          # the person lets go of the jar
//! ```

use super::error::SimError;
use super::render::GrayImage;
use super::robot::JointGroupState;
use super::touch::FingertipForce;
use super::world::{GroundTruth, World};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One command of a script.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScriptCommand {
    pub at_s: f64,
    #[serde(default)]
    pub group: Option<String>,
    #[serde(default)]
    pub q_rad: Vec<f64>,
    /// Make the person let go of the jar.
    #[serde(default)]
    pub let_go: bool,
}

/// A script.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Script {
    pub duration_s: f64,
    #[serde(default = "default_sample")]
    pub sample_every_s: f64,
    #[serde(default)]
    pub commands: Vec<ScriptCommand>,
}

fn default_sample() -> f64 {
    0.1
}

impl Script {
    pub fn load(path: &Path) -> Result<Script, SimError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| SimError::Io { path: path.to_path_buf(), source })?;
        Script::parse(&text, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<Script, SimError> {
        let s: Script = serde_yaml::from_str(text).map_err(|e| SimError::from_yaml(path, &e))?;
        if !(s.duration_s.is_finite() && s.duration_s > 0.0 && s.duration_s <= 3600.0) {
            return Err(SimError::invalid(path, "duration_s", "expected (0, 3600] s"));
        }
        if !(s.sample_every_s.is_finite() && s.sample_every_s > 0.0) {
            return Err(SimError::invalid(path, "sample_every_s", "expected > 0 s"));
        }
        for (i, c) in s.commands.iter().enumerate() {
            if c.group.is_none() && !c.let_go {
                return Err(SimError::invalid(
                    path,
                    &format!("commands[{i}]"),
                    "needs `group` and `q_rad`, or `let_go: true`",
                ));
            }
            if !(c.at_s.is_finite() && c.at_s >= 0.0) {
                return Err(SimError::invalid(path, &format!("commands[{i}].at_s"), "expected >= 0"));
            }
        }
        Ok(s)
    }
}

/// What a run sampled.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Sample {
    pub time_s: f64,
    pub ground_truth: GroundTruth,
    pub joint_states: Vec<JointGroupState>,
    pub fingertip_forces: Vec<FingertipForce>,
}

/// The outcome of a run.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RunReport {
    pub scenario: String,
    pub seed: u64,
    pub physics_rate_hz: f64,
    pub steps: u64,
    pub samples: Vec<Sample>,
    pub final_state: Sample,
    /// Time the person let go, if they did (s).
    pub person_let_go_at_s: Option<f64>,
    /// Time the lid came off its thread, if it did (s).
    pub lid_released_at_s: Option<f64>,
    pub max_fingertip_pressure_n: f64,
    /// Arms the safety controller stopped, when and why ([`super::safety`]).
    pub safety_stops: Vec<String>,
}

/// Runs `script` on `world`; `on_frame` gets a camera frame every `frame_every_s` if given.
pub fn run_script(
    world: &mut World,
    script: &Script,
    frame_every_s: Option<f64>,
    mut on_frame: impl FnMut(f64, GrayImage),
) -> Result<RunReport, SimError> {
    let mut cmds = script.commands.clone();
    cmds.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
    let mut next = 0;
    let mut samples = Vec::new();
    let mut next_sample = 0.0;
    let mut next_frame = 0.0;
    let mut steps = 0u64;
    let mut let_go_at = None;
    let mut released_at = None;
    let mut max_p = 0.0f64;
    let mut safety_stops = Vec::new();
    let sample = |w: &World| Sample {
        time_s: w.time_s(),
        ground_truth: w.ground_truth(),
        joint_states: w.joint_states(),
        fingertip_forces: w.fingertip_forces().to_vec(),
    };
    while world.time_s() + 0.5 * world.dt_s() < script.duration_s {
        while next < cmds.len() && cmds[next].at_s <= world.time_s() + 1e-12 {
            let c = &cmds[next];
            if let Some(g) = &c.group {
                world.set_joint_targets(g, &c.q_rad).map_err(|e| {
                    let why = match e {
                        SimError::Command(m) => m,
                        other => other.to_string(),
                    };
                    SimError::Command(format!("script commands[{next}]: {why}"))
                })?;
            }
            if c.let_go {
                world.person_let_go();
            }
            next += 1;
        }
        if world.time_s() + 1e-9 >= next_sample {
            samples.push(sample(world));
            next_sample += script.sample_every_s;
        }
        if let Some(every) = frame_every_s {
            if world.time_s() + 1e-9 >= next_frame {
                let img = world.render_camera();
                on_frame(world.time_s(), img);
                next_frame += every;
            }
        }
        world.step();
        safety_stops.extend(world.take_safety_stops());
        steps += 1;
        let gt = world.ground_truth();
        if let_go_at.is_none() && !gt.person_holding {
            let_go_at = Some(gt.time_s);
        }
        if released_at.is_none() && gt.lid_released {
            released_at = Some(gt.time_s);
        }
        max_p = world.fingertip_forces().iter().map(|f| f.pressure_n).fold(max_p, f64::max);
    }
    Ok(RunReport {
        scenario: world.scenario().name.clone(),
        seed: world.scenario().seed,
        physics_rate_hz: world.scenario().physics.rate_hz,
        steps,
        final_state: sample(world),
        samples,
        person_let_go_at_s: let_go_at,
        lid_released_at_s: released_at,
        max_fingertip_pressure_n: max_p,
        safety_stops,
    })
}
