//! Command line of the kinematics module (`ambidex ik ...`, `ambidex reach-map`).

use std::path::PathBuf;
use std::time::Duration;

use anyhow::{bail, Context};
use nalgebra::{Isometry3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};

use super::budget_clock::BudgetClock;
use super::cell::{Cell, Side};
use super::chain::SerialChain;
use super::handover::HandoverMode;
use super::ik::{IkConfig, IkSolver, IkStatus, IkTarget};
use super::reach_map::{self, ReachMapConfig};
use super::symmetry::Strategy;
use super::trac_ik_protocol;
use super::urdf_loader::load_urdf_file;

/// Subcommands of the kinematics module; wire as `ambidex ik ...` and `ambidex reach-map`.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Inverse kinematics: benchmark and single solves.
    #[command(subcommand)]
    Ik(IkCommand),
    /// The seed's Fig. 7 reachability map on the bimanual cell.
    #[command(
        about = "Reachability map of jar poses for the right arm (e.g. `ambidex reach-map --strategy search --out reach_search.png --json`)",
        long_about = "Jar positions on a grid over the table, rotations about the jar axis every 30 deg, heights 0/15/30 cm: can the right arm pick the lid (IK within limits, security box, no collision) and bring the jar to the hand-over pose. Draws the map like the seed's Fig. 7 and prints the counts (and every pose with --json).\n\nExample:\n  ambidex reach-map --strategy eq1 --out reach_eq1.png --json"
    )]
    ReachMap(ReachMapArgs),
}

#[derive(Debug, clap::Args)]
pub struct ReachMapArgs {
    /// How the free rotation about the jar axis is chosen.
    #[arg(long, value_enum)]
    pub strategy: Strategy,
    /// PNG to write.
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Judge the hand-over with both arms, the left taking the jar with `--receiver-grasp`:
    /// at the fixed hand-over pose, or flexible (the jar's pose searched around it). Without
    /// it: the right arm alone brings the jar to the fixed pose.
    #[arg(long, value_enum)]
    pub handover: Option<HandoverMode>,
    /// The left hand's grasp prototype of skills/grasps.yaml for the hand-over.
    #[arg(long, default_value = "wrap")]
    pub receiver_grasp: String,
    /// Where on the jar (its frame, m) the prototype's object frame goes: the body's centre.
    #[arg(long, value_delimiter = ',', default_value = "0,0,0.045")]
    pub receiver_grasp_point: Vec<f64>,
    /// Print the full result (every pose) as one JSON object; otherwise a summary line.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, clap::Subcommand)]
pub enum IkCommand {
    /// Benchmark IK on the TRAC-IK protocol for any URDF chain.
    #[command(
        about = "Benchmark IK on the TRAC-IK protocol (e.g. `ambidex ik bench --urdf config/robots/pa10.urdf --base base_link --tip flange --json`)",
        long_about = "Random joint configurations inside the limits -> FK -> IK from the middle of the limits; success when x, y, z, roll, pitch, yaw are each within --tol.\n\nExample:\n  ambidex ik bench --urdf config/robots/pa10.urdf --base base_link --tip flange --samples 10000 --timeout-ms 5 --tol 1e-5 --json"
    )]
    Bench(BenchArgs),
    /// Solve IK for one pose.
    #[command(
        about = "Solve IK for one pose (e.g. `ambidex ik solve --urdf config/robots/pa10.urdf --base base_link --tip flange --pose '0.4 0 0.6 0 1 0 0' --json`)",
        long_about = "Solves for the tip pose `x y z qx qy qz qw` (metres, unit quaternion) in the base link's frame, from the middle of the limits or --seed-q. --position `x y z` solves for the tip origin only; --free-axis `ax ay az` with --pose leaves the rotation about that tip axis free.\nExit code 0 when converged, 1 otherwise.\n\nExamples:\n  ambidex ik solve --urdf config/robots/pa10.urdf --base base_link --tip flange --pose '0.4 0 0.6 0 1 0 0' --json\n  ambidex ik solve --urdf config/robots/pa10.urdf --base base_link --tip flange --position '0.4 0 0.6' --json\n  ambidex ik solve --urdf config/robots/pa10.urdf --base base_link --tip flange --pose '0.4 0 0.6 0 1 0 0' --free-axis '0 0 1' --json"
    )]
    Solve(SolveArgs),
}

#[derive(Debug, clap::Args)]
pub struct ChainArgs {
    /// URDF file.
    #[arg(value_parser = crate::assets::path_arg, long)]
    pub urdf: PathBuf,
    /// Base link of the chain.
    #[arg(long)]
    pub base: String,
    /// Tip link of the chain.
    #[arg(long)]
    pub tip: String,
}

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub chain: ChainArgs,
    #[arg(long, default_value_t = 10_000)]
    pub samples: usize,
    #[arg(long, default_value_t = 5.0)]
    pub timeout_ms: f64,
    #[arg(long, default_value_t = 1e-5)]
    pub tol: f64,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// What --timeout-ms measures: `wall` (TRAC-IK's choice) or `thread-cpu` (immune to other
    /// processes on a shared machine).
    #[arg(long, value_enum, default_value_t = BudgetClock::Wall)]
    pub clock: BudgetClock,
    /// Print one JSON object (otherwise a human-readable line).
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, clap::Args)]
pub struct SolveArgs {
    #[command(flatten)]
    pub chain: ChainArgs,
    /// Target `x y z qx qy qz qw` of the tip in the base frame (metres, unit quaternion).
    #[arg(
        long,
        allow_hyphen_values = true,
        required_unless_present = "position",
        conflicts_with = "position"
    )]
    pub pose: Option<String>,
    /// Position-only target `x y z` of the tip origin in the base frame (metres).
    #[arg(long, allow_hyphen_values = true)]
    pub position: Option<String>,
    /// With --pose: leave the rotation about this tip-frame axis `ax ay az` free (a rotationally
    /// symmetric object): only the position and that axis' direction are constrained.
    #[arg(long, allow_hyphen_values = true, requires = "pose")]
    pub free_axis: Option<String>,
    /// Start configuration (space-separated, radians); default: middle of the limits.
    #[arg(long, allow_hyphen_values = true)]
    pub seed_q: Option<String>,
    #[arg(long, default_value_t = 5.0)]
    pub timeout_ms: f64,
    #[arg(long, default_value_t = 1e-5)]
    pub tol: f64,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[arg(long)]
    pub json: bool,
}

pub fn run(cmd: Command) -> anyhow::Result<i32> {
    match cmd {
        Command::Ik(IkCommand::Bench(a)) => bench(a),
        Command::Ik(IkCommand::Solve(a)) => solve(a),
        Command::ReachMap(a) => reach_map_cmd(a),
    }
}

fn reach_map_cmd(a: ReachMapArgs) -> anyhow::Result<i32> {
    // The cell geometry under the asset root (`--root`, `AMBIDEX_ROOT`).
    let cell = Cell::load(&crate::assets::root())?;
    let handover = match a.handover {
        None => None,
        Some(mode) => {
            let path = crate::assets::root().join(crate::hand::grasp::GRASPS_FILE);
            let grasps = crate::hand::grasp::GraspSet::load(&path)?;
            let [x, y, z] = <[f64; 3]>::try_from(a.receiver_grasp_point.as_slice())
                .map_err(|_| anyhow::anyhow!("--receiver-grasp-point takes x,y,z (m)"))?;
            let located = |e: crate::hand::HandError| anyhow::anyhow!("{e} (in {})", path.display());
            let receiving = grasps.get(&a.receiver_grasp).map_err(located)?;
            // The right hand closed on the lid, the left open in its prototype's pre-shape.
            let holding = grasps.get("precision").map_err(located)?;
            Some(reach_map::HandoverCheck::new(
                &cell,
                mode,
                &receiving.palm_from_object,
                [x, y, z],
                &holding.target.q_rad,
                &receiving.pre_shape.q_rad,
            ))
        }
    };
    let cfg = ReachMapConfig { seed: a.seed, handover, ..ReachMapConfig::default() };
    let map = reach_map::run(&cell, a.strategy, &cfg);
    let shoulder = |side| {
        let arm = cell.arm(side);
        let p = arm.chain.joint_frame(&arm.rest_q, 1).pos;
        (p.x, p.y)
    };
    reach_map::draw_png(&map, &cfg, [shoulder(Side::Right), shoulder(Side::Left)], &a.out)
        .with_context(|| format!("writing {}", a.out.display()))?;
    if a.json {
        println!("{}", serde_json::to_string(&map)?);
    } else {
        println!(
            "{:?}{}: {} poses, pick {} , pick+handover {}, (position, height) cells with some rotation picked {}/{}, with all rotations {}",
            map.strategy,
            a.handover.map(|m| format!(" (hand-over {m:?}, both arms)")).unwrap_or_default(),
            map.total, map.pick_ok, map.handover_ok, map.cells_pick_any_rotation, map.cells, map.cells_pick_all_rotations
        );
    }
    Ok(0)
}

fn load_chain(a: &ChainArgs) -> anyhow::Result<SerialChain> {
    let model = load_urdf_file(&a.urdf)?;
    Ok(SerialChain::new(&model, &a.base, &a.tip)?)
}

fn config(timeout_ms: f64, tol: f64, seed: u64) -> anyhow::Result<IkConfig> {
    if !(timeout_ms > 0.0 && timeout_ms.is_finite()) {
        bail!("--timeout-ms must be a positive number, got {timeout_ms}");
    }
    if !(tol > 0.0 && tol.is_finite()) {
        bail!("--tol must be a positive number, got {tol}");
    }
    Ok(IkConfig {
        tolerance: tol,
        timeout: Duration::from_secs_f64(timeout_ms * 1e-3),
        seed,
        ..IkConfig::default()
    })
}

fn bench(a: BenchArgs) -> anyhow::Result<i32> {
    let chain = load_chain(&a.chain)?;
    if a.samples == 0 {
        bail!("--samples must be at least 1");
    }
    let mut cfg = config(a.timeout_ms, a.tol, a.seed)?;
    cfg.clock = a.clock;
    let mut solver = IkSolver::new(chain, cfg);
    let report = trac_ik_protocol::run(&mut solver, a.samples, a.seed);
    if a.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!(
            "{} samples, {} dof: success {:.4}, mean {:.1} us, median {:.1} us, p99 {:.1} us",
            report.samples, report.dof, report.success_rate, report.mean_us, report.median_us, report.p99_us
        );
    }
    Ok(0)
}

fn parse_numbers(s: &str, what: &str) -> anyhow::Result<Vec<f64>> {
    s.split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .map(|t| {
            let v: f64 = t.parse().with_context(|| format!("{what}: `{t}` is not a number"))?;
            if v.is_finite() {
                Ok(v)
            } else {
                bail!("{what}: `{t}` is not finite")
            }
        })
        .collect()
}

/// `x y z qx qy qz qw` into `base_from_tip`.
pub fn parse_pose(s: &str) -> anyhow::Result<Isometry3<f64>> {
    let v = parse_numbers(s, "--pose")?;
    if v.len() != 7 {
        bail!("--pose needs 7 numbers `x y z qx qy qz qw`, got {}", v.len());
    }
    let q = Quaternion::new(v[6], v[3], v[4], v[5]);
    if q.norm() < 1e-9 {
        bail!("--pose: the quaternion is zero");
    }
    Ok(Isometry3::from_parts(Translation3::new(v[0], v[1], v[2]), UnitQuaternion::from_quaternion(q)))
}

/// `ax ay az` into a unit axis.
fn parse_axis(s: &str) -> anyhow::Result<Unit<Vector3<f64>>> {
    let v = parse_numbers(s, "--free-axis")?;
    if v.len() != 3 {
        bail!("--free-axis needs 3 numbers `ax ay az`, got {}", v.len());
    }
    let axis = Vector3::new(v[0], v[1], v[2]);
    if axis.norm() < 1e-9 {
        bail!("--free-axis: the axis is zero");
    }
    Ok(Unit::new_normalize(axis))
}

fn solve(a: SolveArgs) -> anyhow::Result<i32> {
    let chain = load_chain(&a.chain)?;
    let target = match (&a.pose, &a.position) {
        (Some(pose), None) => {
            let base_from_tip = parse_pose(pose)?;
            match &a.free_axis {
                None => IkTarget::Pose(base_from_tip),
                Some(axis) => IkTarget::FreeAxis { base_from_tip, tip_axis: parse_axis(axis)? },
            }
        }
        (None, Some(position)) => {
            let v = parse_numbers(position, "--position")?;
            if v.len() != 3 {
                bail!("--position needs 3 numbers `x y z`, got {}", v.len());
            }
            IkTarget::Position(Vector3::new(v[0], v[1], v[2]))
        }
        _ => bail!("give exactly one of --pose and --position"),
    };
    let seed_q = match &a.seed_q {
        Some(s) => parse_numbers(s, "--seed-q")?,
        None => chain.mid_configuration(),
    };
    chain.check_dof(seed_q.len()).context("--seed-q")?;
    let names = chain.joint_names().to_vec();
    let mut solver = IkSolver::new(chain, config(a.timeout_ms, a.tol, a.seed)?);
    let r = solver.solve(&target, &seed_q)?;
    if a.json {
        let out = serde_json::json!({
            "status": r.status,
            "joint_names": names,
            "q": r.q,
            "position_error_m": r.position_error_m,
            "rotation_error_rad": r.rotation_error_rad,
            "max_component_error": r.max_component_error,
            "iterations": r.iterations,
            "restarts": r.restarts,
            "elapsed_us": r.elapsed_us,
        });
        println!("{out}");
    } else {
        println!("{:?} after {:.1} us ({} restarts)", r.status, r.elapsed_us, r.restarts);
        for (n, q) in names.iter().zip(&r.q) {
            println!("  {n} = {q:.6}");
        }
    }
    Ok(if r.status == IkStatus::Converged { 0 } else { 1 })
}
