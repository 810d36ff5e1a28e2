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
    /// Bring a hand to a grasp prototype's pose on an object, seen by vision or given
    /// (`arm.reach_grasp`).
    #[command(
        after_help = "Examples:\n  ambidex arm reach-grasp --side right --object lid --grasp precision --grasp-point 0,0,0.01\n  ambidex arm reach-grasp --side right --object lid --grasp precision --position 0.45,0,0.29"
    )]
    ReachGrasp {
        #[arg(long, value_parser = serde_arg::<ArmSide>)]
        side: ArmSide,
        /// The object, as the vision node names it.
        #[arg(long)]
        object: String,
        /// A prototype of skills/grasps.yaml.
        #[arg(long)]
        grasp: String,
        /// The object's position (m), x,y,z (default: where vision last saw it).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        position: Option<Vec<f64>>,
        /// The object's orientation as a unit quaternion x,y,z,w (with --position).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        quaternion: Option<Vec<f64>>,
        /// The point of the object frame the prototype's object frame goes to (m), x,y,z.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        grasp_point: Option<Vec<f64>>,
        /// classic, eq1 or search (about a symmetric object's axis).
        #[arg(long, value_parser = serde_arg::<IkStrategy>, default_value = "eq1")]
        strategy: IkStrategy,
        /// The straight approach along the palm's normal (m).
        #[arg(long)]
        approach: Option<f64>,
        #[arg(long)]
        speed: Option<f64>,
        #[command(flatten)]
        call: CallOpts,
    },
    /// Hand the object one hand holds to the other (`arm.handover`): at the cell's fixed
    /// hand-over pose, or a flexible one.
    #[command(after_help = "Example:\n  ambidex arm handover --holder right --object jar --mode flexible")]
    Handover {
        #[arg(long, value_parser = serde_arg::<ArmSide>, default_value = "right")]
        holder: ArmSide,
        #[arg(long, default_value = "jar")]
        object: String,
        /// fixed or flexible.
        #[arg(long, value_parser = serde_arg::<wire::HandoverKind>, default_value = "fixed")]
        mode: wire::HandoverKind,
        /// The receiving hand's prototype of skills/grasps.yaml.
        #[arg(long, default_value = "cup")]
        grasp: String,
        /// Where on the object (its frame, m) the prototype's object frame goes.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        grasp_point: Option<Vec<f64>>,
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
    /// Take an arm out of its protective stop once its posture is clear (`arm.recover`).
    #[command(after_help = "Example:\n  ambidex arm recover --side right")]
    Recover {
        #[arg(long, value_parser = serde_arg::<ArmSide>)]
        side: ArmSide,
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
        ArmCommand::ReachGrasp {
            side,
            object,
            grasp,
            position,
            quaternion,
            grasp_point,
            strategy,
            approach,
            speed,
            call,
        } => {
            let three = |v: &Option<Vec<f64>>, flag: &str| -> anyhow::Result<Option<[f64; 3]>> {
                match v {
                    None => Ok(None),
                    Some(v) if v.len() == 3 => Ok(Some([v[0], v[1], v[2]])),
                    Some(_) => anyhow::bail!("{flag} takes x,y,z (m)"),
                }
            };
            if quaternion.as_ref().is_some_and(|q| q.len() != 4)
                || (quaternion.is_some() && position.is_none())
            {
                anyhow::bail!("--quaternion takes x,y,z,w, and goes with --position");
            }
            let goal = wire::ReachGraspGoal {
                side,
                object,
                grasp,
                pose: three(&position, "--position")?.map(|position_m| wire::WorldPose {
                    position_m,
                    quaternion_xyzw: quaternion.map(|q| [q[0], q[1], q[2], q[3]]),
                }),
                grasp_point_m: three(&grasp_point, "--grasp-point")?,
                strategy,
                approach_m: approach,
                speed_scale: speed,
            };
            skill_call::<wire::ReachGrasp>(&goal, call)?
        }
        ArmCommand::Handover { holder, object, mode, grasp, grasp_point, speed, call } => {
            let grasp_point_m = match grasp_point {
                None => None,
                Some(v) if v.len() == 3 => Some([v[0], v[1], v[2]]),
                Some(_) => anyhow::bail!("--grasp-point takes x,y,z (m)"),
            };
            let goal = wire::HandoverGoal { holder, object, mode, grasp, grasp_point_m, speed_scale: speed };
            skill_call::<wire::Handover>(&goal, call)?
        }
        ArmCommand::Retract { side, speed, call } => skill_call::<wire::Retract>(
            &wire::RetractGoal { side, speed_scale: speed, back_off_m: None },
            call,
        )?,
        ArmCommand::Stop { side, call } => skill_call::<wire::Stop>(&wire::StopGoal { side }, call)?,
        ArmCommand::Recover { side, call } => skill_call::<wire::Recover>(&wire::RecoverGoal { side }, call)?,
        ArmCommand::Bench { repeats, json } => return bench(repeats, json),
    };
    call(bus, args).await
}
