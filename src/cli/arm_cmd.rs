//! `ambidex arm ...`: the robot server's skills without a chart, and its benchmark.

use clap::{Args, Subcommand};

use super::bus_cmd::{call, CallArgs};
use crate::bus::Bus;
use crate::wire::arm::{self as wire, ArmSide, IkStrategy, PoseKind, ToolAxis};

#[derive(Debug, Subcommand)]
pub enum ArmCommand {
    /// Move an arm to a joint goal (`arm.move_joints` of `ambidex node arm`).
    #[command(after_help = "Example:\n  ambidex arm move-joints --side right --q 1.2,0.5,0,1.3,0,0.6,0")]
    MoveJoints {
        #[arg(long, value_parser = serde_arg::<ArmSide>)]
        side: ArmSide,
        /// Joint goal (rad), comma-separated, in the arm's URDF order.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, required = true)]
        q: Vec<f64>,
        /// Fraction of the velocity limits (default: the server's).
        #[arg(long)]
        speed: Option<f64>,
        #[command(flatten)]
        call: CallOpts,
    },
    /// Move an arm's hand to a pose in the world frame (`arm.move_pose`).
    #[command(
        after_help = "Example:\n  ambidex arm move-pose --side right --position 0.55,-0.2,0.35 --kind free-axis --strategy eq1"
    )]
    MovePose {
        #[arg(long, value_parser = serde_arg::<ArmSide>)]
        side: ArmSide,
        /// Position of the grasp frame (m), x,y,z.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, required = true)]
        position: Vec<f64>,
        /// Orientation as a unit quaternion x,y,z,w (default identity).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        quaternion: Option<Vec<f64>>,
        /// full, position or free-axis.
        #[arg(long, value_parser = serde_arg::<PoseKind>, default_value = "full")]
        kind: PoseKind,
        /// The free axis of a free-axis pose: x, y or z.
        #[arg(long, value_parser = serde_arg::<ToolAxis>, default_value = "z")]
        axis: ToolAxis,
        /// classic, eq1 or search.
        #[arg(long, value_parser = serde_arg::<IkStrategy>, default_value = "eq1")]
        strategy: IkStrategy,
        #[arg(long)]
        speed: Option<f64>,
        #[command(flatten)]
        call: CallOpts,
    },
    /// Move an arm to its rest posture (`arm.retract`).
    #[command(after_help = "Example:\n  ambidex arm retract --side right")]
    Retract {
        #[arg(long, value_parser = serde_arg::<ArmSide>)]
        side: ArmSide,
        #[arg(long)]
        speed: Option<f64>,
        #[command(flatten)]
        call: CallOpts,
    },
    /// Decelerate an arm, or both, to a hold (`arm.stop`).
    #[command(after_help = "Example:\n  ambidex arm stop")]
    Stop {
        #[arg(long, value_parser = serde_arg::<ArmSide>)]
        side: Option<ArmSide>,
        #[command(flatten)]
        call: CallOpts,
    },
    /// Time a reach's planning (IK, trajectory, whole-path check) and one full-cell check.
    #[command(after_help = "Example:\n  cargo run --release -- arm bench --json")]
    Bench {
        #[arg(long, default_value_t = 50)]
        repeats: usize,
        #[arg(long)]
        json: bool,
    },
}

/// A wire enum from its name (`right`, `free-axis`): the wire types' own spelling, so the
/// command line cannot drift from them.
fn serde_arg<T: serde::de::DeserializeOwned>(s: &str) -> Result<T, String> {
    serde_json::from_value(serde_json::Value::String(s.replace('-', "_"))).map_err(|e| e.to_string())
}

/// How a skill is called.
#[derive(Debug, Args)]
pub struct CallOpts {
    /// How long to wait for `ambidex node arm` to be seen (ms).
    #[arg(long, default_value_t = 5000)]
    pub discover_ms: u64,
    /// JSON lines instead of text.
    #[arg(long)]
    pub json: bool,
}

impl ArmCommand {
    /// Whether the command talks to the bus.
    pub fn needs_bus(&self) -> bool {
        !matches!(self, ArmCommand::Bench { .. })
    }
}

fn skill_call<S: crate::bus::Skill>(goal: &S::Goal, opts: CallOpts) -> anyhow::Result<CallArgs> {
    Ok(CallArgs {
        skill: S::NAME.to_string(),
        goal: serde_json::to_string(goal)?,
        timeout: None,
        discover_ms: opts.discover_ms,
        node: None,
        cancel_after: None,
        json: opts.json,
    })
}

/// Runs the benchmark (no bus).
pub fn bench(repeats: usize, json: bool) -> anyhow::Result<i32> {
    let r = crate::arm::bench::run(&crate::assets::root(), repeats)?;
    if json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!(
            "{} build, {} repeats: plan {:.2} ms p50 ({:.2} p90; {} path samples, a {:.2} s reach), full-cell check {:.1} us p50 ({:.1} p90)",
            r.build, r.repeats, r.plan_ms_p50, r.plan_ms_p90, r.path_samples, r.trajectory_s, r.check_us_p50, r.check_us_p90
        );
    }
    Ok(0)
}

/// Calls the skill the command names.
pub async fn run(cmd: ArmCommand, bus: &Bus) -> anyhow::Result<i32> {
    let args = match cmd {
        ArmCommand::MoveJoints { side, q, speed, call } => skill_call::<wire::MoveJoints>(
            &wire::MoveJointsGoal { side, q_rad: q, speed_scale: speed },
            call,
        )?,
        ArmCommand::MovePose { side, position, quaternion, kind, axis, strategy, speed, call } => {
            if position.len() != 3 || quaternion.as_ref().is_some_and(|q| q.len() != 4) {
                anyhow::bail!("--position takes x,y,z (m) and --quaternion x,y,z,w");
            }
            let goal = wire::MovePoseGoal {
                side,
                position_m: [position[0], position[1], position[2]],
                quaternion_xyzw: quaternion.map(|q| [q[0], q[1], q[2], q[3]]),
                kind,
                free_axis: axis,
                strategy,
                speed_scale: speed,
            };
            skill_call::<wire::MovePose>(&goal, call)?
        }
        ArmCommand::Retract { side, speed, call } => {
            skill_call::<wire::Retract>(&wire::RetractGoal { side, speed_scale: speed }, call)?
        }
        ArmCommand::Stop { side, call } => skill_call::<wire::Stop>(&wire::StopGoal { side }, call)?,
        ArmCommand::Bench { repeats, json } => return bench(repeats, json),
    };
    call(bus, args).await
}
