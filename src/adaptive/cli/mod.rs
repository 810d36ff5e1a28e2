//! `ambidex adaptive ...`: explore, collect, import, primitives, plot, eval.
//!
//! `Command` is a `clap::Subcommand`; the lead wires it as `ambidex adaptive <COMMAND>` and calls
//! [`run`], which returns the process exit code.
//!
//! One file per subcommand (`explore.rs`, `collect.rs`, `import.rs`, `primitives.rs`, `plot.rs`,
//! `execute.rs` for `run`, `eval.rs`); `setup.rs` holds what they share: the hand model and its
//! simulation, the grasp start for an object size, the stored trials.

mod collect;
mod eval;
mod execute;
mod explore;
mod import;
mod plot;
mod primitives;
mod setup;

use super::store::TrialSource;
use clap::{Args, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Options shared by every subcommand.
#[derive(Args, Debug, Clone)]
pub struct Common {
    /// Hand name: a file config/adaptive/HAND.yaml (t42_pp, t42_pf, t42_ff, p3, model_o).
    #[arg(long, default_value = "t42_pp")]
    pub hand: String,
    /// Directory of hand files.
    #[arg(long)]
    pub config_dir: Option<PathBuf>,
    /// Trials database (SQLite); default: adaptive_trials.sqlite in the data directory
    /// (AMBIDEX_DATA, else ~/.local/share/ambidex).
    #[arg(long)]
    pub db: Option<PathBuf>,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

impl Common {
    /// The trials database: `--db`, else adaptive_trials.sqlite in the data directory (created).
    pub fn db_path(&self) -> anyhow::Result<PathBuf> {
        match &self.db {
            Some(p) => Ok(p.clone()),
            None => Ok(crate::assets::data_file("adaptive_trials.sqlite")?),
        }
    }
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
        /// Output file (default: primitives/HAND.yaml in the data directory, AMBIDEX_DATA or
        /// ~/.local/share/ambidex; the shipped library is skills/primitives/HAND.yaml).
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
        /// Output PNG (default: plots/adaptive_primitives.png in the data directory).
        #[arg(long)]
        out: Option<PathBuf>,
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
        } => explore::run(common, diameter_mm, trials, stability_threshold, length_threshold_mm, lock_motors),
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
        } => collect::run(
            common,
            diameter_mm,
            limit,
            repeats,
            friction_spread,
            tracker_position_mm,
            tracker_rotation_deg,
            tracker_jitter_mm,
            tracker_jitter_deg,
        ),
        Command::Import { common, diameter_mm, csv } => import::run(common, diameter_mm, csv),
        Command::Primitives { common, diameter_mm, source, out, skip_ranges } => {
            primitives::run(&common, &diameter_mm, source.into(), out, skip_ranges)
        }
        Command::Plot { common, diameter_mm, source, out } => plot::run(common, diameter_mm, source, out),
        Command::Run { common, diameter_mm, set, component, amplitude, backend, port, baud, primitives } => {
            execute::run(common, diameter_mm, set, component, amplitude, backend, port, baud, primitives)
        }
        Command::Eval { common, diameter_mm, limit, folds, trees, min_leaf, score_motors, json } => {
            eval::run(common, diameter_mm, limit, folds, trees, min_leaf, score_motors, json)
        }
    }
}
