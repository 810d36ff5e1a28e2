//! Command line of the hand module: `ambidex demos synth|import`, `ambidex ukr
//! train|plot|eval`, `ambidex hand grasp|cycle` (on the kinematic hand). Wire as
//! `#[command(flatten)] Hand(crate::hand::cli::Command)` in the top-level command enum.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};

use super::backend::{ContactObject, KinematicHand, DEFAULT_CONTACT_STIFFNESS_N_PER_M};
use super::cycle::{ukr_cycle, CycleParams};
use super::demos::{self, SynthConfig, DEMOS_FILE};
use super::grasp::{grasp, GraspSet, RoutineConfig, GRASPS_FILE};
use super::model::{HandModel, RIGHT_HAND_URDF};
use super::plot::{plot_latent_grid, GridSpec};
use super::sim_backend::{cap_turning_world, SimHand, CAP_TURNING_HAND};
use super::ukr::{RadiusLatents, UkrConfig, UkrManifold};
use super::ukr_eval;
use crate::sim::scenario::JarSpec;

/// Subcommands of the hand module.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Cap-turning demonstrations: synthesise or import.
    #[command(subcommand)]
    Demos(DemosCommand),
    /// Structured UKR manifolds: train, plot, evaluate.
    #[command(subcommand)]
    Ukr(UkrCommand),
    /// Run hand routines on the kinematic hand (no simulator).
    #[command(subcommand)]
    Hand(HandCommand),
}

#[derive(Debug, clap::Subcommand)]
pub enum DemosCommand {
    /// Synthesise cap-turning demonstrations by fingertip IK (5 radii x 5 sequences).
    #[command(after_help = "Example:\n  ambidex demos synth --out skills/cap_turn/demos --seed 0")]
    Synth {
        /// Directory to write `cap_turn_demos.csv` into (created if missing).
        #[arg(long)]
        out: PathBuf,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        #[arg(value_parser = crate::assets::path_arg, long, default_value = RIGHT_HAND_URDF)]
        urdf: PathBuf,
    },
    /// Check recorded demonstrations (a CSV file or a directory of them) and summarise them.
    #[command(
        after_help = "Example:\n  ambidex demos import recordings/ --out skills/cap_turn/demos/recorded.csv"
    )]
    Import {
        /// CSV file or directory of CSV files.
        path: PathBuf,
        /// Write the checked set as one CSV here.
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(value_parser = crate::assets::path_arg, long, default_value = RIGHT_HAND_URDF)]
        urdf: PathBuf,
    },
}

#[derive(Debug, clap::Subcommand)]
pub enum UkrCommand {
    /// Train a structured UKR manifold on demonstrations.
    #[command(
        after_help = "Example:\n  ambidex ukr train skills/cap_turn/demos -o skills/cap_turn/manifold.ukr"
    )]
    Train {
        /// CSV file or directory of demonstrations.
        #[arg(value_parser = crate::assets::path_arg)]
        demos: PathBuf,
        #[arg(short, long)]
        out: PathBuf,
        /// Rprop iterations.
        #[arg(long, default_value_t = UkrConfig::default().iterations)]
        iterations: usize,
        /// The latent radius: one free value per real radius (shared), each sequence's real
        /// radius (fixed), or a free value per posture as in the seed (free; it generalises
        /// worse to unseen radii, docs/hand.md).
        #[arg(long, value_enum, default_value = "shared")]
        radius_latents: RadiusLatents,
        /// Start from equally spaced latent times instead of registering the sequences in time.
        #[arg(long)]
        no_registration: bool,
        /// Weight every posture 1 instead of by the latent time it spans in its sequence.
        #[arg(long)]
        no_balance: bool,
        /// Print the training summary as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Draw the latent grid (time x radius) as hand postures.
    #[command(after_help = "Example:\n  ambidex ukr plot skills/cap_turn/manifold.ukr -o ukr_grid.png")]
    Plot {
        #[arg(value_parser = crate::assets::path_arg)]
        manifold: PathBuf,
        #[arg(short, long)]
        out: PathBuf,
        #[arg(long, default_value_t = 10)]
        cols: usize,
        #[arg(long, default_value_t = 5)]
        rows: usize,
        #[arg(value_parser = crate::assets::path_arg, long, default_value = RIGHT_HAND_URDF)]
        urdf: PathBuf,
    },
    /// Evaluate a manifold: reconstruction, leave-one-radius-out vs PCA and interpolation, speed.
    #[command(
        after_help = "Example:\n  ambidex ukr eval skills/cap_turn/manifold.ukr --demos skills/cap_turn/demos --json"
    )]
    Eval {
        #[arg(value_parser = crate::assets::path_arg)]
        manifold: PathBuf,
        #[arg(value_parser = crate::assets::path_arg, long)]
        demos: PathBuf,
        #[arg(long)]
        json: bool,
        #[arg(value_parser = crate::assets::path_arg, long, default_value = RIGHT_HAND_URDF)]
        urdf: PathBuf,
    },
}

#[derive(Debug, clap::Subcommand)]
pub enum HandCommand {
    /// Execute a grasp prototype on the kinematic hand, with its nominal object or without.
    #[command(after_help = "Example:\n  ambidex hand grasp power --json")]
    Grasp {
        /// Prototype name (power, pinch, precision).
        prototype: String,
        /// Grasp nothing (the prototype's object is left out).
        #[arg(long)]
        empty: bool,
        #[arg(value_parser = crate::assets::path_arg, long, default_value = GRASPS_FILE)]
        grasps: PathBuf,
        #[arg(value_parser = crate::assets::path_arg, long, default_value = RIGHT_HAND_URDF)]
        urdf: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Run cap-turning cycles of a manifold on the kinematic hand, or with --sim on the
    /// simulated Shadow hand over a jar's lid.
    #[command(
        after_help = "Examples:\n  ambidex hand cycle skills/cap_turn/manifold.ukr --radius-m 0.025 --speed 0.25 --cycles 3\n  ambidex hand cycle skills/cap_turn/manifold.ukr --radius-m 0.015 --cycles 2 --sim"
    )]
    Cycle {
        #[arg(value_parser = crate::assets::path_arg)]
        manifold: PathBuf,
        #[arg(long)]
        radius_m: f64,
        /// Cycles per second (a speed beyond a joint's velocity limit is refused with the
        /// highest feasible one; about 0.28 Hz at 2.5 cm).
        #[arg(long, default_value_t = 0.2)]
        speed: f64,
        #[arg(long, default_value_t = 1)]
        cycles: u32,
        /// Put the synthetic demonstrations' lid (a disc of --radius-m at the synthesiser's
        /// lid centre) in the hand, so that the fingertips report contact forces.
        #[arg(long)]
        lid: bool,
        /// Run in the simulated world instead: the hand on a stand over the lid of a jar the
        /// person holds (lid radius --radius-m), the lid's thread the default jar's at the same
        /// preload (torques scaled by the lid radius); prints how far the lid turned.
        #[arg(long, conflicts_with = "lid")]
        sim: bool,
        /// With --sim: the default jar's thread torques unscaled (0.04 / 0.025 N m).
        #[arg(long, requires = "sim")]
        fixed_thread: bool,
        /// Squeeze: the latent radius is this much smaller than the lid's (m).
        #[arg(long)]
        squeeze_m: Option<f64>,
        #[arg(value_parser = crate::assets::path_arg, long, default_value = RIGHT_HAND_URDF)]
        urdf: PathBuf,
    },
}

fn bar(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} {elapsed_precise}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    pb.set_message(what.to_string());
    pb
}

/// Runs a hand subcommand; returns the exit code.
pub fn run(cmd: Command) -> anyhow::Result<i32> {
    match cmd {
        Command::Demos(DemosCommand::Synth { out, seed, urdf }) => {
            let model = HandModel::load(&urdf)?;
            let set = demos::synthesize(&model, &SynthConfig { seed, ..SynthConfig::default() })?;
            std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
            let file = out.join(DEMOS_FILE);
            demos::write_csv(&set, &file)?;
            println!(
                "{}",
                serde_json::json!({
                    "file": file.display().to_string(),
                    "sequences": set.sequences.len(),
                    "postures": set.len(),
                    "radii_m": set.radii_m(),
                })
            );
            Ok(0)
        }
        Command::Demos(DemosCommand::Import { path, out, urdf }) => {
            let set = demos::load(&path)?;
            let model = HandModel::load(&urdf)?;
            let outside: usize = set
                .sequences
                .iter()
                .flat_map(|s| &s.postures)
                .filter(|p| !p.is_valid(&model.limits, 1e-6))
                .count();
            if let Some(out) = &out {
                demos::write_csv(&set, out)?;
            }
            println!(
                "{}",
                serde_json::json!({
                    "sequences": set.sequences.len(),
                    "postures": set.len(),
                    "radii_m": set.radii_m(),
                    "postures_outside_limits_or_coupling": outside,
                })
            );
            Ok(0)
        }
        Command::Ukr(UkrCommand::Train {
            demos: path,
            out,
            iterations,
            radius_latents,
            no_registration,
            no_balance,
            json,
        }) => {
            let set = demos::load(&path)?;
            let cfg = UkrConfig {
                iterations,
                radius_latents,
                register_times: !no_registration,
                balance_sequences: !no_balance,
                ..UkrConfig::default()
            };
            let pb = bar(iterations as u64, "training UKR");
            let start = std::time::Instant::now();
            let ukr = UkrManifold::train(&set, &cfg, &mut |i, _, cost| {
                pb.set_position(i as u64);
                pb.set_message(format!("training UKR (cost {cost:.5})"));
            })?;
            pb.finish_and_clear();
            let train_s = start.elapsed().as_secs_f64();
            ukr.save(&out)?;
            let summary = serde_json::json!({
                "file": out.display().to_string(),
                "postures": ukr.len(),
                "h_t_rad": ukr.h_t_rad,
                "h_r_m": ukr.h_r_m,
                "loo_rmse_deg_initial": (ukr.loo_initial / ukr.dim as f64).sqrt().to_degrees(),
                "loo_rmse_deg_final": (ukr.loo_final / ukr.dim as f64).sqrt().to_degrees(),
                "train_s": train_s,
                "radius_table_m": ukr.radius_table,
            });
            if json {
                println!("{summary}");
            } else {
                println!(
                    "trained {} postures in {train_s:.1} s: LOO RMSE {:.3} -> {:.3} deg; wrote {}",
                    ukr.len(),
                    summary["loo_rmse_deg_initial"].as_f64().unwrap_or(f64::NAN),
                    summary["loo_rmse_deg_final"].as_f64().unwrap_or(f64::NAN),
                    out.display()
                );
            }
            Ok(0)
        }
        Command::Ukr(UkrCommand::Plot { manifold, out, cols, rows, urdf }) => {
            let ukr = UkrManifold::load(&manifold)?;
            let model = HandModel::load(&urdf)?;
            if cols == 0 || rows == 0 {
                anyhow::bail!("--cols and --rows must be at least 1");
            }
            plot_latent_grid(&ukr, &model, GridSpec { cols, rows, ..GridSpec::default() }, &out)?;
            println!("wrote {}", out.display());
            Ok(0)
        }
        Command::Ukr(UkrCommand::Eval { manifold, demos: path, json, urdf }) => {
            let ukr = UkrManifold::load(&manifold)?;
            let set = demos::load(&path)?;
            let model = HandModel::load(&urdf)?;
            let radii = set.radii_m().len().saturating_sub(2) as u64;
            let pb = bar(radii, "leave-one-radius-out");
            let report = ukr_eval::evaluate(&ukr, &set, &model, &demos::LidGeometry::default(), &mut |m| {
                pb.set_message(m.to_string());
                pb.inc(1);
            })?;
            pb.finish_and_clear();
            if json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                println!(
                    "recon {:.3} deg, LOO {:.3} deg, LORO {:.3} deg (PCA {:.3}, interpolation {:.3}), f(x) {:.2} us",
                    report.recon_rmse_deg,
                    report.loo_rmse_deg,
                    report.loro_rmse_deg,
                    report.loro_rmse_deg_pca,
                    report.loro_rmse_deg_interp,
                    report.eval_us
                );
            }
            Ok(0)
        }
        Command::Hand(HandCommand::Grasp { prototype, empty, grasps, urdf, json }) => {
            let set = GraspSet::load(&grasps)?;
            let proto = set.get(&prototype)?.clone();
            let model = HandModel::load(&urdf)?;
            let cfg = RoutineConfig::new(model.max_speed_rad_s);
            let mut hand = KinematicHand::new(model, proto.pre_shape);
            if let (false, Some(shape)) = (empty, proto.object) {
                hand = hand.with_object(ContactObject {
                    palm_from_object: proto.palm_from_object,
                    shape,
                    stiffness_n_per_m: DEFAULT_CONTACT_STIFFNESS_N_PER_M,
                });
            }
            let outcome = grasp(&mut hand, &proto, &cfg, &AtomicBool::new(false), &mut |_| {})?;
            if json {
                println!("{}", serde_json::to_string(&outcome)?);
            } else {
                match &outcome.reason {
                    None => println!(
                        "{}: holding with {} fingers ({})",
                        outcome.prototype,
                        outcome.touching.len(),
                        outcome
                            .touching
                            .iter()
                            .map(|c| format!("{} {:.2} N", c.finger.name(), c.force_n))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                    Some(r) => println!("{}: failed: {r}", outcome.prototype),
                }
            }
            Ok(if outcome.success { 0 } else { 1 })
        }
        Command::Hand(HandCommand::Cycle {
            manifold,
            radius_m,
            speed,
            cycles,
            lid,
            sim,
            fixed_thread,
            squeeze_m,
            urdf,
        }) => {
            let ukr = UkrManifold::load(&manifold)?;
            let model = HandModel::load(&urdf)?;
            let cfg = RoutineConfig::new(model.max_speed_rad_s);
            let mut params = CycleParams::new(radius_m, speed, cycles);
            if let Some(sq) = squeeze_m {
                params.squeeze_m = sq;
            }
            let mut print_feedback = |f: &super::cycle::CycleFeedback| {
                println!("{}", serde_json::to_string(f).unwrap_or_default())
            };
            if sim {
                let default_jar = JarSpec::default();
                let thread = if fixed_thread {
                    default_jar.thread.clone()
                } else {
                    default_jar.thread_for_lid_radius(radius_m)
                };
                let jar = JarSpec { lid_radius_m: radius_m, thread: thread.clone(), ..default_jar };
                let mut world = cap_turning_world(&crate::sim::cli::repo_root(), &urdf, jar)?;
                world.run_until(0.1);
                let before = world.ground_truth().lid_turns;
                let outcome = {
                    let mut hand = SimHand::new(&mut world, CAP_TURNING_HAND).map_err(anyhow::Error::msg)?;
                    let o = ukr_cycle(
                        &mut hand,
                        &ukr,
                        &params,
                        &cfg,
                        &AtomicBool::new(false),
                        &mut print_feedback,
                    )?;
                    if let Some(e) = hand.last_error.take() {
                        anyhow::bail!("the simulated hand refused a command: {e}");
                    }
                    o
                };
                println!("{}", serde_json::to_string(&outcome)?);
                let turned_deg = (world.ground_truth().lid_turns - before) * 360.0;
                println!(
                    "{}",
                    serde_json::json!({
                        "lid_radius_m": radius_m,
                        "lid_turned_deg": turned_deg,
                        "lid_turned_per_cycle_deg": turned_deg / cycles.max(1) as f64,
                        "thread_static_torque_nm": thread.static_torque_nm,
                        "thread_dynamic_torque_nm": thread.dynamic_torque_nm,
                        "simulated_s": world.time_s(),
                    })
                );
                return Ok(0);
            }
            let mut hand = KinematicHand::new(model, super::posture::HandPosture::ZERO);
            if lid {
                // The lid's axis is the palm normal: the cylinder's z axis along palm -y. The
                // demonstrations put the fingertip points on the rim, so the surface the pads
                // (spheres about those points) touch is one pad radius inside it.
                let centre = demos::LidGeometry::default().centre_palm_m;
                let pad_m = hand.fingertip_radius_m;
                hand = hand.with_object(ContactObject {
                    palm_from_object: nalgebra::Isometry3::from_parts(
                        nalgebra::Translation3::from(centre),
                        nalgebra::UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0),
                    ),
                    shape: super::backend::ContactShape::Cylinder {
                        radius_m: radius_m - pad_m,
                        half_length_m: 0.01,
                    },
                    stiffness_n_per_m: DEFAULT_CONTACT_STIFFNESS_N_PER_M,
                });
            }
            let o = ukr_cycle(&mut hand, &ukr, &params, &cfg, &AtomicBool::new(false), &mut print_feedback)?;
            println!("{}", serde_json::to_string(&o)?);
            Ok(0)
        }
    }
}
