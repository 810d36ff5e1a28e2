//! `ambidex adaptive ...`: explore, collect, import, primitives, plot, eval.
//!
//! `Command` is a `clap::Subcommand`; the lead wires it as `ambidex adaptive <COMMAND>` and calls
//! [`run`], which returns the process exit code.

use super::experiment::{replay, replay_spatial, ExperimentParams, TrackerDistortion};
use super::explore::{explore, explore_spatial, ExploreParams, Trial};
use super::grasp::{grasp_start, GraspStart};
use super::grasp::{grasp_start_spatial, SpatialGraspStart};
use super::hand_model::HandKind;
use super::hand_model::HandModel;
use super::pca::angle_up_to_sign_deg;
use super::planar::{Disc, PlanarHand};
use super::primitives::{extract_synergies, primitive_range, primitive_range_spatial, SynergyLibrary};
use super::spatial::{SpatialHand, Sphere};
use super::store::{TrialSource, TrialStore};
use super::task_model::{cross_validate, cross_validate_per_task, unseen_slip, ForestParams, TaskModelError};
use anyhow::Context;
use clap::{Args, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};

/// Options shared by every subcommand.
#[derive(Args, Debug, Clone)]
pub struct Common {
    /// Hand name: a file config/adaptive/HAND.yaml (t42_pp, t42_pf, t42_ff, p3, model_o).
    #[arg(long, default_value = "t42_pp")]
    pub hand: String,
    /// Directory of hand files.
    #[arg(long)]
    pub config_dir: Option<PathBuf>,
    /// Trials database (SQLite).
    #[arg(long, default_value = "adaptive_trials.sqlite")]
    pub db: PathBuf,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Source {
    Explore,
    Experiment,
    Import,
}

impl From<Source> for TrialSource {
    fn from(s: Source) -> Self {
        match s {
            Source::Explore => TrialSource::Explore,
            Source::Experiment => TrialSource::Experiment,
            Source::Import => TrialSource::Import,
        }
    }
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Explore the manipulation workspace in the quasistatic model and store feasible paths.
    #[command(long_about = "Explore the manipulation workspace of a hand-object pair: grasp start \
(wrist offset from equal motor loads), then random motor perturbations until the grasp is less \
stable than the stability threshold; paths shorter than the length threshold are dropped.\n\n\
Example: ambidex adaptive explore --hand t42_pp --diameter-mm 50 --trials 1000 --db trials.sqlite")]
    Explore {
        #[command(flatten)]
        common: Common,
        /// Cylinder diameters (mm), one exploration each.
        #[arg(long, value_delimiter = ',', default_value = "50")]
        diameter_mm: Vec<f64>,
        /// Feasible trials to keep per diameter (at least 1; they replace the explored trials
        /// stored for that hand and diameter).
        #[arg(long, default_value_t = 1000, value_parser = at_least::<1>)]
        trials: usize,
        #[arg(long, default_value_t = 0.05)]
        stability_threshold: f64,
        #[arg(long, default_value_t = 4.0)]
        length_threshold_mm: f64,
        /// Motors held at their grasp position (indices), e.g. 3 for Model O's abduction.
        #[arg(long, value_delimiter = ',')]
        lock_motors: Vec<usize>,
    },
    /// Replay stored feasible paths through the rougher "experiment" model and store them.
    #[command(long_about = "Replay the explored paths through the experiment model (friction spread, \
slip outside the friction cone, backlash, motor noise, encoder ticks, tracker error: a repeatable \
distortion field of 1.4 mm / 0.5 deg RMS (trakSTAR static accuracy) plus 0.5 mm / 0.1 deg white jitter).\n\n\
Example: ambidex adaptive collect --hand t42_pp --diameter-mm 50 --db trials.sqlite")]
    Collect {
        #[command(flatten)]
        common: Common,
        #[arg(long, value_delimiter = ',', default_value = "50")]
        diameter_mm: Vec<f64>,
        /// Replay at most this many explored trials per diameter (at least 1).
        #[arg(long, value_parser = at_least::<1>)]
        limit: Option<usize>,
        /// Executions of every explored path (the seed's setup runs each feasible task "a
        /// predefined number of times"); repeats share the path id. At least 1.
        #[arg(long, default_value_t = 1, value_parser = at_least::<1>)]
        repeats: usize,
        /// Relative standard deviation of the per-trial friction coefficient.
        #[arg(long, default_value_t = 0.25)]
        friction_spread: f64,
        /// Tracker static accuracy, RMS of the repeatable position error field (mm); trakSTAR: 1.4.
        #[arg(long, default_value_t = 1.4)]
        tracker_position_mm: f64,
        /// Tracker static accuracy, RMS of the repeatable rotation error field (deg); trakSTAR: 0.5.
        #[arg(long, default_value_t = 0.5)]
        tracker_rotation_deg: f64,
        /// White per-sample tracker jitter, position SD (mm; chosen).
        #[arg(long, default_value_t = 0.5)]
        tracker_jitter_mm: f64,
        /// White per-sample tracker jitter, rotation SD (deg; chosen).
        #[arg(long, default_value_t = 0.1)]
        tracker_jitter_deg: f64,
    },
    /// Import recordings of a real setup from CSV (trial,slipped,m0_rad..,x_m,y_m,theta_rad).
    #[command(
        long_about = "Import recordings from CSV with header trial,slipped,m0_rad,m1_rad,x_m,y_m,theta_rad.\n\n\
Example: ambidex adaptive import --hand t42_pp --diameter-mm 50 --csv rec.csv --db trials.sqlite"
    )]
    Import {
        #[command(flatten)]
        common: Common,
        #[arg(long)]
        diameter_mm: f64,
        #[arg(long)]
        csv: PathBuf,
    },
    /// Extract synergy sets (k-means + PCA), print Tables I-III, write skills/primitives/HAND.yaml.
    #[command(long_about = "Cluster the stored trials, extract PCA synergy sets per cluster, measure the \
object motion range of each primitive in the model, and print the tables.\n\n\
Example: ambidex adaptive primitives --hand t42_pp --diameter-mm 30,50,70,90 --db trials.sqlite")]
    Primitives {
        #[command(flatten)]
        common: Common,
        #[arg(long, value_delimiter = ',', default_value = "50")]
        diameter_mm: Vec<f64>,
        #[arg(long, value_enum, default_value = "experiment")]
        source: Source,
        /// Output file (default skills/primitives/HAND.yaml).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not measure the ranges of object motion (Table II), which drives every component
        /// through the model.
        #[arg(long)]
        skip_ranges: bool,
    },
    /// Draw the motor samples, clusters and principal components as a PNG.
    #[command(
        long_about = "Plot the normalised motor samples coloured by cluster with each synergy set's PCs.\n\n\
Example: ambidex adaptive plot --hand t42_pp --diameter-mm 50 --db trials.sqlite --out t42_pp.png"
    )]
    Plot {
        #[command(flatten)]
        common: Common,
        #[arg(long, default_value_t = 50.0)]
        diameter_mm: f64,
        #[arg(long, value_enum, default_value = "experiment")]
        source: Source,
        #[arg(long, default_value = "adaptive_primitives.png")]
        out: PathBuf,
    },
    /// Execute one primitive from skills/primitives/HAND.yaml on the simulated or the real hand.
    #[command(long_about = "Plan a primitive (synergy set, component, amplitude) from the grasp start \
and play it on a backend: the quasistatic model (sim) or the servos (dynamixel).\n\n\
Example: ambidex adaptive run --hand t42_pp --diameter-mm 30 --set S1 --component 1 --amplitude 0.05 --backend sim")]
    Run {
        #[command(flatten)]
        common: Common,
        #[arg(long, default_value_t = 30.0)]
        diameter_mm: f64,
        #[arg(long, default_value = "S1")]
        set: String,
        #[arg(long, default_value_t = 1)]
        component: usize,
        #[arg(long, default_value_t = 0.05)]
        amplitude: f64,
        #[arg(long, value_enum, default_value = "sim")]
        backend: Backend,
        /// Serial port of the servos (dynamixel backend).
        #[arg(long, default_value = "/dev/ttyUSB0")]
        port: String,
        #[arg(long, default_value_t = 57600)]
        baud: u32,
        /// Synergy library (default skills/primitives/HAND.yaml).
        #[arg(long)]
        primitives: Option<PathBuf>,
    },
    /// 10-fold cross-validated similarity of the random-forest task models, and unseen slip.
    #[command(long_about = "Evaluate the task-specific models: S = 100 (1 - RMS(pa-pe)/RMS(pa)) %, \
10-fold cross-validated over experiment trials (when `collect --repeats` executed paths more than \
once, also with all executions of a path in one fold: paths never seen, and per task as the seed's \
Table I did: each task's model trained on the other executions of that task, beside a playback of \
the task's mean motor trajectory), and trained without slipping trials, tested on them.\n\n\
Example: ambidex adaptive eval --hand t42_pp --diameter-mm 50 --db trials.sqlite --json")]
    Eval {
        #[command(flatten)]
        common: Common,
        #[arg(long, default_value_t = 50.0)]
        diameter_mm: f64,
        /// Use at most this many trials (at least 1).
        #[arg(long, value_parser = at_least::<1>)]
        limit: Option<usize>,
        /// Folds of the cross-validations (at least 2).
        #[arg(long, default_value_t = 10, value_parser = at_least::<2>)]
        folds: usize,
        /// Trees per forest (at least 1).
        #[arg(long, default_value_t = 40, value_parser = at_least::<1>)]
        trees: usize,
        /// Minimum samples per leaf of the regression trees (at least 1).
        #[arg(long, default_value_t = 2, value_parser = at_least::<1>)]
        min_leaf: usize,
        /// Motors scored by S (indices; default all), e.g. 0,1,2 for Model O with its abduction
        /// locked.
        #[arg(long, value_delimiter = ',')]
        score_motors: Vec<usize>,
        #[arg(long)]
        json: bool,
    },
}

/// A count option that must be at least `MIN`.
fn at_least<const MIN: usize>(s: &str) -> Result<usize, String> {
    let n: usize = s.parse().map_err(|e| format!("{e}"))?;
    if n < MIN {
        return Err(format!("must be at least {MIN}"));
    }
    Ok(n)
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Backend {
    Sim,
    Dynamixel,
}

/// The simulated hand: planar (T42, P3, holding a cylinder seen end-on) or spatial (Model O,
/// holding a sphere).
enum Sim {
    Planar(PlanarHand),
    Spatial(SpatialHand),
}

/// Everything a run needs.
struct Setup {
    model: HandModel,
    yaml: String,
    sim: Sim,
}

impl Setup {
    /// The object shape of this hand's trials in the store.
    fn shape(&self) -> &'static str {
        match self.sim {
            Sim::Planar(_) => "cylinder",
            Sim::Spatial(_) => "sphere",
        }
    }

    fn planar(&self) -> anyhow::Result<&PlanarHand> {
        match &self.sim {
            Sim::Planar(h) => Ok(h),
            Sim::Spatial(_) => {
                anyhow::bail!(
                    "hand '{}': this command simulates planar hands (T42, P3) only",
                    self.model.hand
                )
            }
        }
    }
}

/// The grasp start for one object size.
enum Start {
    Planar(Disc, GraspStart),
    Spatial(Sphere, SpatialGraspStart),
}

impl Start {
    fn motors_rad(&self) -> &[f64] {
        match self {
            Start::Planar(_, g) => &g.motors_rad,
            Start::Spatial(_, g) => &g.motors_rad,
        }
    }
}

fn setup(common: &Common) -> anyhow::Result<Setup> {
    let dir = common.config_dir.clone().unwrap_or_else(HandModel::default_dir);
    let model = HandModel::load_named(&dir, &common.hand)?;
    let yaml = std::fs::read_to_string(dir.join(format!("{}.yaml", common.hand)))?;
    let sim = match model.kind {
        HandKind::Planar => Sim::Planar(PlanarHand::new(&model)?),
        HandKind::Spatial => Sim::Spatial(
            SpatialHand::new(&model).with_context(|| format!("hand '{}': spatial model", model.hand))?,
        ),
    };
    Ok(Setup { model, yaml, sim })
}

fn grasp_for(s: &Setup, diameter_mm: f64) -> anyhow::Result<(Disc, GraspStart)> {
    let disc = Disc { radius_m: diameter_mm * 1e-3 / 2.0 };
    let g = grasp_start(s.planar()?, &disc, s.model.grasp_preload_n)
        .with_context(|| format!("grasp start for a {diameter_mm} mm cylinder"))?;
    Ok((disc, g))
}

fn start_for(s: &Setup, diameter_mm: f64) -> anyhow::Result<Start> {
    match &s.sim {
        Sim::Planar(_) => {
            let (d, g) = grasp_for(s, diameter_mm)?;
            Ok(Start::Planar(d, g))
        }
        Sim::Spatial(h) => {
            let sphere = Sphere { radius_m: diameter_mm * 1e-3 / 2.0 };
            let g = grasp_start_spatial(h, &sphere, s.model.grasp_preload_n)
                .with_context(|| format!("grasp start for a {diameter_mm} mm sphere"))?;
            Ok(Start::Spatial(sphere, g))
        }
    }
}

fn bar(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} ({per_sec}, eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}

fn seed_for(seed: u64, diameter_mm: f64) -> u64 {
    seed ^ (diameter_mm * 1000.0).round() as u64
}

/// Runs a subcommand; returns the exit code.
pub fn run(cmd: Command) -> anyhow::Result<i32> {
    match cmd {
        Command::Explore {
            common,
            diameter_mm,
            trials,
            stability_threshold,
            length_threshold_mm,
            lock_motors,
        } => {
            let s = setup(&common)?;
            if let Some(m) = lock_motors.iter().find(|m| **m >= s.model.motors.len()) {
                anyhow::bail!(
                    "--lock-motors {m}: hand '{}' has {} motors",
                    s.model.hand,
                    s.model.motors.len()
                );
            }
            let mut store = TrialStore::open(&common.db)?;
            let hid = store.upsert_hand(&s.model.hand, s.model.motors.len(), &s.yaml)?;
            let params = ExploreParams {
                stability_threshold,
                length_threshold_m: length_threshold_mm * 1e-3,
                locked_mask: lock_motors.iter().fold(0, |a, m| a | (1 << m)),
                ..Default::default()
            };
            for d in diameter_mm {
                let start = start_for(&s, d)?;
                let (offset, load, qdc, stab) = match &start {
                    Start::Planar(_, g) => {
                        (g.wrist_offset_m, g.contact_load_n, g.q_dc_m, g.equilibrium.stability)
                    }
                    Start::Spatial(_, g) => {
                        (g.wrist_offset_m, g.contact_load_n, g.q_dc_m, g.equilibrium.stability)
                    }
                };
                println!(
                    "{} / {d} mm {}: wrist offset {:.1} mm, contact load {:.3} N, Q_DC {:.2} mm, motors {:?} rad, stability {:.3}",
                    s.model.hand,
                    s.shape(),
                    offset * 1e3,
                    load,
                    qdc * 1e3,
                    start.motors_rad().iter().map(|m| (m * 1e3).round() / 1e3).collect::<Vec<_>>(),
                    stab
                );
                let pb = bar(trials as u64, &format!("explore {d} mm"));
                let mut rng = ChaCha8Rng::seed_from_u64(seed_for(common.seed, d));
                let t0 = std::time::Instant::now();
                let progress = |k: usize, _| pb.set_position(k as u64);
                let (kept, attempts) = match (&s.sim, &start) {
                    (Sim::Planar(h), Start::Planar(disc, g)) => {
                        explore(&s.model, h, disc, g, &params, trials, trials * 20, &mut rng, progress)
                    }
                    (Sim::Spatial(h), Start::Spatial(sphere, g)) => explore_spatial(
                        &s.model,
                        h,
                        sphere,
                        g,
                        &params,
                        trials,
                        trials * 20,
                        &mut rng,
                        progress,
                    ),
                    _ => unreachable!("the start is built for the hand's kind"),
                };
                let secs = t0.elapsed().as_secs_f64();
                pb.finish_and_clear();
                let oid = store.object_id(s.shape(), d * 1e-3)?;
                store.replace_trials(hid, oid, TrialSource::Explore, Some(common.seed), &kept)?;
                let samples: usize = kept.iter().map(|t| t.samples.len()).sum();
                println!(
                    "  kept {} of {attempts} attempts ({samples} equilibria) in {secs:.2} s ({:.0} trials/s)",
                    kept.len(),
                    kept.len() as f64 / secs
                );
            }
            Ok(0)
        }
        Command::Collect {
            common,
            diameter_mm,
            limit,
            repeats,
            friction_spread,
            tracker_position_mm,
            tracker_rotation_deg,
            tracker_jitter_mm,
            tracker_jitter_deg,
        } => {
            let s = setup(&common)?;
            let mut store = TrialStore::open(&common.db)?;
            let hid = store.hand_id(&s.model.hand)?;
            for d in diameter_mm {
                let start = start_for(&s, d)?;
                let oid = store.object_id(s.shape(), d * 1e-3)?;
                let mut explored =
                    store.load_trials(hid, oid, Some(TrialSource::Explore), s.model.motors.len())?;
                if explored.is_empty() {
                    anyhow::bail!(
                        "no explored trials for {} / {d} mm in {}: run `ambidex adaptive explore` first",
                        s.model.hand,
                        common.db.display()
                    );
                }
                if let Some(l) = limit {
                    explored.truncate(l);
                }
                let pb = bar(explored.len() as u64, &format!("collect {d} mm"));
                let mut rng = ChaCha8Rng::seed_from_u64(seed_for(common.seed, d) ^ 0xC011EC7);
                let params = ExperimentParams {
                    friction_rel_sd: friction_spread,
                    tracker_position_sd_m: tracker_jitter_mm * 1e-3,
                    tracker_rotation_sd_rad: tracker_jitter_deg.to_radians(),
                    distortion: TrackerDistortion::new(
                        tracker_position_mm * 1e-3,
                        tracker_rotation_deg.to_radians(),
                        common.seed,
                    ),
                    ..Default::default()
                };
                let mut out = Vec::with_capacity(explored.len() * repeats.max(1));
                for (i, t) in explored.iter().enumerate() {
                    for _ in 0..repeats.max(1) {
                        let mut r = match (&s.sim, &start) {
                            (Sim::Planar(h), Start::Planar(disc, g)) => {
                                replay(&s.model, h, disc, g, t, &params, &mut rng)
                            }
                            (Sim::Spatial(h), Start::Spatial(sphere, g)) => {
                                replay_spatial(&s.model, h, sphere, g, t, &params, &mut rng)
                            }
                            _ => unreachable!("the start is built for the hand's kind"),
                        };
                        r.path = Some(i as u32);
                        out.push(r);
                    }
                    pb.inc(1);
                }
                pb.finish_and_clear();
                store.replace_trials(hid, oid, TrialSource::Experiment, Some(common.seed), &out)?;
                println!(
                    "{} / {d} mm: {} experiment trials, {} slipped, {} dropped the object",
                    s.model.hand,
                    out.len(),
                    out.iter().filter(|t| t.slipped).count(),
                    out.iter().filter(|t| t.dropped).count()
                );
            }
            Ok(0)
        }
        Command::Import { common, diameter_mm, csv } => {
            let dir = common.config_dir.clone().unwrap_or_else(HandModel::default_dir);
            let model = HandModel::load_named(&dir, &common.hand)?;
            let yaml = std::fs::read_to_string(dir.join(format!("{}.yaml", common.hand)))?;
            let mut store = TrialStore::open(&common.db)?;
            let hid = store.upsert_hand(&model.hand, model.motors.len(), &yaml)?;
            let shape = if model.kind == HandKind::Spatial { "sphere" } else { "cylinder" };
            let oid = store.object_id(shape, diameter_mm * 1e-3)?;
            let n = store.import_csv(&csv, hid, oid, model.motors.len())?;
            println!("imported {n} trials from {}", csv.display());
            Ok(0)
        }
        Command::Primitives { common, diameter_mm, source, out, skip_ranges } => {
            primitives(&common, &diameter_mm, source.into(), out, skip_ranges)
        }
        Command::Plot { common, diameter_mm, source, out } => {
            let s = setup(&common)?;
            let store = TrialStore::open(&common.db)?;
            let (trials, g) = load(&s, &store, &common, diameter_mm, source.into())?;
            let mut rng = ChaCha8Rng::seed_from_u64(common.seed);
            let file = extract_synergies(
                &s.model,
                &trials,
                diameter_mm * 1e-3,
                source_name(source.into()),
                g.motors_rad(),
                &mut rng,
            )?;
            let (_, clustering, _) = super::primitives::cluster_trials(
                &s.model,
                &trials,
                &mut ChaCha8Rng::seed_from_u64(common.seed),
            )?;
            super::plot::plot_synergies(&out, &s.model, &trials, &clustering.labels, &file)?;
            println!("wrote {}", out.display());
            Ok(0)
        }
        Command::Run { common, diameter_mm, set, component, amplitude, backend, port, baud, primitives } => {
            use super::executor::{MotorBackend, PrimitiveExecutor, PrimitiveGoal, SimBackend};
            let s = setup(&common)?;
            let path = primitives.unwrap_or_else(|| {
                Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("skills/primitives/{}.yaml", s.model.hand))
            });
            let lib = SynergyLibrary::load(&path).map_err(anyhow::Error::msg)?;
            let file = lib
                .nearest_size(diameter_mm * 1e-3)
                .with_context(|| format!("{}: no synergy sets", path.display()))?
                .clone();
            let exec = PrimitiveExecutor::new(file, None);
            let goal = PrimitiveGoal { synergy_set: set, component, amplitude };
            let traj = exec.plan_primitive(&goal)?;
            let cancel = std::sync::atomic::AtomicBool::new(false);
            match backend {
                Backend::Sim => {
                    let (disc, g) = grasp_for(&s, diameter_mm)?;
                    let mut sim = SimBackend::new(s.model.clone(), s.planar()?.clone(), disc, &g);
                    let before = sim.object();
                    let r = exec.play(&mut sim, &traj, &cancel, |_, _| {})?;
                    let after = sim.object();
                    println!(
                        "{} steps; object moved by x {:.2} mm, y {:.2} mm, theta {:.2} deg; motors {:?}",
                        r.steps_sent,
                        (after.x_m - before.x_m) * 1e3,
                        (after.y_m - before.y_m) * 1e3,
                        (after.theta_rad - before.theta_rad).to_degrees(),
                        r.final_positions
                    );
                }
                Backend::Dynamixel => {
                    let mut dxl = super::dynamixel::DynamixelBackend::open(&port, baud, &s.model)?;
                    let grasp = exec.grasp_positions().to_vec();
                    dxl.command(&grasp)?;
                    let r = exec.play(&mut dxl, &traj, &cancel, |_, _| {})?;
                    println!("{} steps sent; motors at {:?}", r.steps_sent, r.final_positions);
                }
            }
            Ok(0)
        }
        Command::Eval { common, diameter_mm, limit, folds, trees, min_leaf, score_motors, json } => {
            let s = setup(&common)?;
            let store = TrialStore::open(&common.db)?;
            let (mut trials, _) = load(&s, &store, &common, diameter_mm, TrialSource::Experiment)?;
            if let Some(l) = limit {
                trials.truncate(l);
            }
            let mut rng = ChaCha8Rng::seed_from_u64(common.seed);
            if let Some(m) = score_motors.iter().find(|m| **m >= s.model.motors.len()) {
                anyhow::bail!(
                    "--score-motors {m}: hand '{}' has {} motors",
                    s.model.hand,
                    s.model.motors.len()
                );
            }
            let params = ForestParams {
                n_trees: trees,
                min_samples_leaf: min_leaf,
                scored_motors_mask: score_motors.iter().fold(0, |a, m| a | (1 << m)),
                ..Default::default()
            };
            let t0 = std::time::Instant::now();
            let cv = cross_validate(&s.model, &trials, folds, &params, false, &mut rng)?;
            let repeated = {
                let mut paths: Vec<u32> = trials.iter().filter_map(|t| t.path).collect();
                let n = paths.len();
                paths.sort_unstable();
                paths.dedup();
                paths.len() < n
            };
            let cv_new = if repeated {
                Some(cross_validate(&s.model, &trials, folds, &params, true, &mut rng)?)
            } else {
                None
            };
            // The seed's Table I protocol, when paths were executed repeatedly: the models of
            // one task, trained on the other executions of that task. Tasks executed too few
            // times are skipped; with none left there is no per-task figure.
            let per_task = if repeated {
                match cross_validate_per_task(&s.model, &trials, folds, &params.for_one_task(), &mut rng) {
                    Ok(r) => Some(r),
                    Err(TaskModelError::NoRepeatedTask { .. }) => None,
                    Err(e) => return Err(e.into()),
                }
            } else {
                None
            };
            let per_task_slip = per_task.and_then(|p| p.unseen_slip);
            let slip = unseen_slip(&s.model, &trials, &params, &mut rng).ok();
            let out = serde_json::json!({
                "hand": s.model.hand,
                "object_diameter_mm": diameter_mm,
                "trials": cv.trials,
                "folds": cv.folds,
                "scored_motors": if score_motors.is_empty() { (0..s.model.motors.len()).collect() } else { score_motors.clone() },
                "similarity_pct": cv.similarity_pct,
                "similarity_sd_pct": cv.similarity_sd_pct,
                "similarity_sd_over_trials_pct": cv.similarity_sd_over_trials_pct,
                "similarity_new_paths_pct": cv_new.map(|c| c.similarity_pct),
                "similarity_new_paths_sd_pct": cv_new.map(|c| c.similarity_sd_pct),
                "similarity_per_task_pct": per_task.map(|p| p.similarity_pct),
                "similarity_per_task_sd_pct": per_task.map(|p| p.similarity_sd_over_tasks_pct),
                "similarity_per_task_playback_pct": per_task.map(|p| p.playback_similarity_pct),
                "tasks": per_task.map(|p| p.tasks),
                "similarity_per_task_unseen_slip_pct": per_task_slip.map(|s| s.0),
                "similarity_per_task_unseen_slip_sd_pct": per_task_slip.map(|s| s.1),
                "per_task_slipping_trials": per_task_slip.map(|s| s.2),
                "similarity_unseen_slip_pct": slip.map(|s| s.0),
                "similarity_unseen_slip_sd_pct": slip.map(|s| s.1),
                "slipping_trials": slip.map(|s| s.2),
                "seconds": t0.elapsed().as_secs_f64(),
            });
            if json {
                println!("{}", serde_json::to_string_pretty(&out)?);
            } else {
                println!("{} / {diameter_mm} mm, {} experiment trials:", s.model.hand, cv.trials);
                println!(
                    "  S = {:.2} % (SD {:.2} %), {}-fold CV over trials",
                    cv.similarity_pct, cv.similarity_sd_pct, cv.folds
                );
                if let Some(c) = cv_new {
                    println!(
                        "  paths never seen: S = {:.2} % (SD {:.2} %)",
                        c.similarity_pct, c.similarity_sd_pct
                    );
                }
                if let Some(p) = per_task {
                    println!(
                        "  per task (the seed's protocol, {} tasks): S = {:.2} % (SD {:.2} %); playback of each \
                         task's mean motor trajectory: {:.2} %",
                        p.tasks, p.similarity_pct, p.similarity_sd_over_tasks_pct, p.playback_similarity_pct
                    );
                }
                println!(
                    "  unseen slip: S = {}{}",
                    slip.map_or("n/a (no slipping trials)".into(), |s| format!(
                        "{:.2} % (SD {:.2} %, {} trials)",
                        s.0, s.1, s.2
                    )),
                    per_task_slip.map_or(String::new(), |s| format!(
                        "; per task {:.2} % (SD {:.2} %, {} trials)",
                        s.0, s.1, s.2
                    ))
                );
            }
            Ok(0)
        }
    }
}

fn source_name(s: TrialSource) -> &'static str {
    s.as_str()
}

fn load(
    s: &Setup,
    store: &TrialStore,
    common: &Common,
    diameter_mm: f64,
    source: TrialSource,
) -> anyhow::Result<(Vec<Trial>, Start)> {
    let hid = store.hand_id(&s.model.hand)?;
    let oid = store.object_id(s.shape(), diameter_mm * 1e-3)?;
    let trials = store.load_trials(hid, oid, Some(source), s.model.motors.len())?;
    if trials.is_empty() {
        anyhow::bail!(
            "no {} trials for {} / {diameter_mm} mm {} in {}",
            source.as_str(),
            s.model.hand,
            s.shape(),
            common.db.display()
        );
    }
    Ok((trials, start_for(s, diameter_mm)?))
}

/// Table I of the seed (S1-PC1, S2-PC1), for the angle report. Model O's S2-PC1 in the seed
/// has two entries (two of the fingers), so only its S1-PC1 is compared.
fn table_one(hand: &str) -> Option<Vec<Vec<f64>>> {
    match hand {
        "t42_pp" => Some(vec![vec![0.7085, -0.7056], vec![-0.4694, 0.8829]]),
        "t42_pf" => Some(vec![vec![0.7072, -0.7070], vec![-0.4756, 0.8797]]),
        "p3" => Some(vec![vec![0.6842, -0.7292]]),
        "model_o" => Some(vec![vec![0.2708, 0.4282, 0.8370, 0.2067]]),
        _ => None,
    }
}

fn primitives(
    common: &Common,
    diameters: &[f64],
    source: TrialSource,
    out: Option<PathBuf>,
    skip_ranges: bool,
) -> anyhow::Result<i32> {
    let s = setup(common)?;
    let store = TrialStore::open(&common.db)?;
    let mut files = Vec::new();
    for &d in diameters {
        let (trials, start) = load(&s, &store, common, d, source)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed_for(common.seed, d));
        let mut file =
            extract_synergies(&s.model, &trials, d * 1e-3, source.as_str(), start.motors_rad(), &mut rng)?;
        file.object_shape = s.shape().into();
        let threshold = ExploreParams::default().stability_threshold;
        for set in file.synergy_sets.iter_mut().filter(|_| !skip_ranges) {
            set.ranges = set
                .components
                .iter()
                .map(|c| match (&s.sim, &start) {
                    (Sim::Planar(h), Start::Planar(disc, g)) => {
                        primitive_range(&s.model, h, disc, g, c, threshold)
                    }
                    (Sim::Spatial(h), Start::Spatial(sphere, g)) => {
                        primitive_range_spatial(&s.model, h, sphere, g, c, threshold)
                    }
                    _ => unreachable!("the start is built for the hand's kind"),
                })
                .collect();
        }
        files.push(file);
    }
    // Table I analogue.
    println!("Synergy sets of {} ({} trials)", s.model.hand, source.as_str());
    println!(
        "{:>8} {:>4} {:>6} {:>3} {:>28} {:>8} {:>12}",
        "size", "set", "trials", "PC", "component", "var %", "vs Table I"
    );
    for f in &files {
        println!(
            "{:>8} k={} (chosen by best silhouette, silhouette {:?})",
            format!("{:.0} mm", f.object_diameter_m * 1e3),
            f.k,
            f.k_scores.iter().map(|(k, s)| format!("{k}:{s:.3}")).collect::<Vec<_>>()
        );
        for (si, set) in f.synergy_sets.iter().enumerate() {
            for (pi, c) in set.components.iter().enumerate() {
                let vs = table_one(&s.model.hand)
                    .and_then(|t| {
                        (pi == 0 && si < t.len() && t[si].len() == c.len())
                            .then(|| angle_up_to_sign_deg(c, &t[si]))
                    })
                    .map_or(String::new(), |a| format!("{a:.1} deg"));
                println!(
                    "{:>8} {:>4} {:>6} {:>3} {:>28} {:>8.1} {:>12}",
                    "",
                    set.name,
                    set.trials,
                    pi + 1,
                    format!("{:.4?}", c),
                    100.0 * set.explained_variance[pi],
                    vs
                );
            }
        }
    }
    // Table II analogue.
    println!("\nRanges of object motion per primitive (from the grasp start, x/y mm, theta deg)");
    for f in &files {
        for set in &f.synergy_sets {
            for (pi, r) in set.ranges.iter().enumerate() {
                println!(
                    "{:>6.0} mm {}-PC{}: x [{:7.2}, {:7.2}]  y [{:7.2}, {:7.2}]  theta [{:7.2}, {:7.2}]",
                    f.object_diameter_m * 1e3,
                    set.name,
                    pi + 1,
                    r.x_mm[0],
                    r.x_mm[1],
                    r.y_mm[0],
                    r.y_mm[1],
                    r.theta_deg[0],
                    r.theta_deg[1]
                );
            }
        }
    }
    // Table III analogue.
    println!("\nPC1 coefficients across object sizes");
    for f in &files {
        let pcs: Vec<String> =
            f.synergy_sets.iter().map(|set| format!("{}-PC1 {:.4?}", set.name, set.components[0])).collect();
        println!("{:>6.0} mm  {}", f.object_diameter_m * 1e3, pcs.join("  "));
    }
    let path = out.unwrap_or_else(|| {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("skills/primitives/{}.yaml", s.model.hand))
    });
    if let Some(p) = path.parent() {
        std::fs::create_dir_all(p)?;
    }
    let lib = SynergyLibrary { hand: s.model.hand.clone(), sizes: files };
    std::fs::write(&path, serde_yaml::to_string(&lib)?)?;
    println!("\nwrote {}", path.display());
    Ok(0)
}
