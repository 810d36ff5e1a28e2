//! The `ambidex` command line: a thin clap layer over the library.

mod arm_cmd;
mod bus_cmd;

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use clap::{Args, Parser, Subcommand};

use crate::bus::{Bus, BusOptions};
use crate::cell::{CellConfig, NodeEnv, NodeExit, NodeSpec};

#[derive(Parser, Debug)]
#[command(
    name = "ambidex",
    version,
    about = "Orchestrates a bimanual, dexterous robot: statecharts over Zenoh, arms, hands, simulation.",
    after_help = "Examples:\n  ambidex demo hello                     # every node in one process, then speak\n  ambidex launch config/launch/cell.yaml # the nodes as separate processes\n  ambidex bus list                       # who is alive and what they serve\n  ambidex bus call speech.say '{\"text\": \"Hello\"}'"
)]
pub struct Cli {
    #[command(flatten)]
    pub global: GlobalArgs,
    #[command(subcommand)]
    pub command: Command,
}

/// Options every command shares: where the shipped files are, which cell, and how to reach
/// its bus.
#[derive(Args, Debug, Clone)]
#[command(next_help_heading = "Cell, bus and files (every command)")]
pub struct GlobalArgs {
    /// Where config/, skills/ and statecharts/ are: relative paths in cell files, scenarios
    /// and defaults resolve against it (default: the current directory).
    #[arg(long, global = true, env = "AMBIDEX_ROOT")]
    pub root: Option<PathBuf>,
    /// Cell name (the `<cell>` of `ambidex/<cell>/...`); default: the cell file's, else `lab`.
    #[arg(long, global = true, env = "AMBIDEX_CELL")]
    pub cell: Option<String>,
    /// Cell configuration file (relative to the root).
    #[arg(
        long = "cell-config",
        global = true,
        env = "AMBIDEX_CELL_CONFIG",
        default_value = DEFAULT_CELL_CONFIG
    )]
    pub cell_config: PathBuf,
    /// Zenoh JSON5 configuration (default: the built-in loopback peer, config/zenoh/peer.json5).
    #[arg(long, global = true, env = "AMBIDEX_ZENOH_CONFIG")]
    pub zenoh: Option<PathBuf>,
    /// Well-known loopback port of the cell instead of 7447 (tests run side by side this way).
    #[arg(long, global = true, env = "AMBIDEX_PORT")]
    pub port: Option<u16>,
    /// Zenoh listen endpoint, e.g. tcp/127.0.0.1:7500 (repeatable; replaces the config's).
    #[arg(long, global = true, value_delimiter = ',', env = "AMBIDEX_LISTEN")]
    pub listen: Vec<String>,
    /// Zenoh connect endpoint (repeatable; replaces the config's).
    #[arg(long, global = true, value_delimiter = ',', env = "AMBIDEX_CONNECT")]
    pub connect: Vec<String>,
    /// More log output (-v info, -vv debug); RUST_LOG overrides.
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    pub verbose: u8,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run one node of the cell in this process (distributed mode).
    #[command(
        after_help = "Settings come from the node's entry in the cell file (--cell-config); the flags given override them.\n\nExamples:\n  ambidex node speech\n  ambidex --port 7600 node diag --name diag/2\n  ambidex node hand --side right --hold power\n  ambidex node hand --side right --sim-world   (with `ambidex node sim` running)\n  ambidex node adaptive --hand t42_pp --db trials.sqlite\n  ambidex node hand --help                     (that kind's flags)"
    )]
    Node(NodeArgs),
    /// Run a demo with every node of the cell in this process (embedded mode).
    #[command(after_help = "Example:\n  ambidex demo hello")]
    Demo(DemoArgs),
    /// Start the processes of a launch file; Ctrl-C stops them all.
    #[command(after_help = "Example:\n  ambidex launch config/launch/cell.yaml")]
    Launch(LaunchArgs),
    /// Run a Zenoh router (for cells spread over several machines).
    #[command(after_help = "Example:\n  ambidex --zenoh config/zenoh/router.json5 router")]
    Router,
    /// Speak a text once, without a bus.
    #[command(after_help = "Example:\n  ambidex say \"Please hand me the jar.\" --wav hello.wav")]
    Say(SayArgs),
    /// Inspect and use the bus: nodes, topics, skills.
    #[command(subcommand)]
    Bus(bus_cmd::BusCommand),
    /// The robot server's skills without a chart (`ambidex node arm` running), and its benchmark.
    #[command(subcommand)]
    Arm(arm_cmd::ArmCommand),
    /// Statecharts: check, run, render, import and export.
    #[command(subcommand)]
    Chart(crate::hsm::cli::Command),
    #[command(flatten)]
    Kinematics(crate::kinematics::cli::Command),
    #[command(flatten)]
    Hand(crate::hand::cli::Command),
    /// The simulated world: run scenarios with scripts, render the camera, benchmark.
    #[command(subcommand)]
    Sim(crate::sim::cli::Command),
    /// Adaptive hands: exploration, trials, primitives, task models.
    #[command(subcommand)]
    Adaptive(crate::adaptive::cli::Command),
    /// Marker vision: detect, print markers, calibrate, track, bench.
    #[cfg(feature = "vision")]
    #[command(subcommand)]
    Vision(ambidex_vision::cli::Command),
}

#[derive(Args, Debug)]
pub struct NodeArgs {
    /// Node name on the bus (default: the cell file's, else the kind's).
    #[arg(long, global = true)]
    pub name: Option<String>,
    /// The kind of node, with its own flags.
    #[command(subcommand)]
    pub kind: crate::cell::NodeCommand,
}

#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Which demo.
    #[arg(value_enum, default_value = "hello")]
    pub which: DemoKind,
    /// What the robot says (`hello`).
    #[arg(long, default_value = "Hello, I am ambidex. Please hand me the jar.")]
    pub text: String,
    /// `jar`: the scenario of the simulated world (default: the jar cell's).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// `jar`: the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// `jar`: the lid's radius (m).
    #[arg(long)]
    pub lid_radius_m: Option<f64>,
    /// `jar`: the world at wall-clock pace (by default it runs in lockstep with the robot and
    /// hand servers, as fast as they keep up).
    #[arg(long)]
    pub realtime: bool,
    /// `jar`: the summary as one JSON object on the last line.
    #[arg(long)]
    pub json: bool,
    /// `jar`: also each skill's result and, at each state change, where the simulated world
    /// has the jar and the lid (ground truth, which the chart never sees).
    #[arg(long)]
    pub details: bool,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum DemoKind {
    /// All nodes of the cell in one process; a client calls `speech.say` over the bus.
    Hello,
    /// The jar-unscrew task: every node of `config/cells/jar.yaml` in one process, driven by
    /// `statecharts/jar_unscrew.yaml`; exits 0 only if the lid came off.
    Jar,
}

#[derive(Args, Debug)]
pub struct LaunchArgs {
    /// Launch file (config/launch/*.yaml).
    pub file: PathBuf,
}

#[derive(Args, Debug)]
pub struct SayArgs {
    /// What to say.
    pub text: String,
    /// WAV file to write.
    #[arg(long)]
    pub wav: PathBuf,
    /// espeak-ng voice.
    #[arg(long, default_value = "en")]
    pub voice: String,
    /// Words per minute.
    #[arg(long, default_value_t = 160)]
    pub wpm: u32,
}

impl GlobalArgs {
    /// The cell file if it exists (a missing default is fine; a missing explicit one is not).
    pub fn cell_config(&self) -> anyhow::Result<CellConfig> {
        let explicit = std::env::args().any(|a| a.starts_with("--cell-config"))
            || std::env::var_os("AMBIDEX_CELL_CONFIG").is_some();
        let path = crate::assets::resolve(&self.cell_config);
        if !path.exists() && !explicit {
            return Ok(CellConfig::parse(DEFAULT_CELL, "<built-in cell.yaml>")?);
        }
        Ok(CellConfig::load(&path)?)
    }

    pub fn bus_options(&self, cell: &CellConfig) -> BusOptions {
        BusOptions {
            cell: Some(self.cell.clone().unwrap_or_else(|| cell.cell.clone())),
            zenoh_config: self.zenoh.clone(),
            port: self.port,
            listen: self.listen.clone(),
            connect: self.connect.clone(),
        }
    }

    /// The bus options as environment variables, for child processes.
    pub fn child_env(&self, cell: &CellConfig) -> Vec<(String, String)> {
        let o = self.bus_options(cell);
        let mut env = vec![("AMBIDEX_CELL".to_string(), o.cell().to_string())];
        if let Some(z) = &o.zenoh_config {
            env.push(("AMBIDEX_ZENOH_CONFIG".into(), z.display().to_string()));
        }
        if let Some(p) = o.port {
            env.push(("AMBIDEX_PORT".into(), p.to_string()));
        }
        if !o.listen.is_empty() {
            env.push(("AMBIDEX_LISTEN".into(), o.listen.join(",")));
        }
        if !o.connect.is_empty() {
            env.push(("AMBIDEX_CONNECT".into(), o.connect.join(",")));
        }
        env.push((
            "AMBIDEX_CELL_CONFIG".into(),
            crate::assets::resolve(&self.cell_config).display().to_string(),
        ));
        env.push((crate::assets::ROOT_ENV.into(), crate::assets::root().display().to_string()));
        env
    }
}

const DEFAULT_CELL: &str = include_str!("../../config/cell.yaml");

fn init_tracing(verbose: u8) {
    // Zenoh's own warnings at shutdown ("sending on a closed channel") and start-up are not the
    // user's problems; what fails to connect comes back as our own error.
    let default = match verbose {
        0 => "warn,zenoh=error",
        1 => "info,zenoh=warn",
        _ => "debug,zenoh=info",
    };
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default));
    let _ = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).try_init();
}

/// How Zenoh's runtimes share threads unless `ZENOH_RUNTIME` says otherwise: the receive,
/// network and accept work runs on the application pool of two threads instead of pools of
/// their own, which saves a thread hand-over (and a wake-up of an idle core) per message.
/// The transmit runtime keeps its own thread: handing it over too deadlocks concurrent goals
/// (`tests/bus/processes.rs::several_goals_run_at_once`). See docs/bus.md for the figures.
pub const ZENOH_RUNTIME_DEFAULT: &str =
    "(rx: (handover: app), net: (handover: app), acc: (handover: app), app: (worker_threads: 2))";

/// Runs the command line; returns the process exit code.
pub fn main() -> i32 {
    // Zenoh reads this when it starts its first runtime; here the process has one thread.
    if std::env::var_os("ZENOH_RUNTIME").is_none() {
        std::env::set_var("ZENOH_RUNTIME", ZENOH_RUNTIME_DEFAULT);
    }
    // One asset root for this process and its children, set before the arguments are parsed
    // (their defaults resolve against it); here the process has one thread.
    if let Some(root) = root_arg(std::env::args()) {
        match std::fs::canonicalize(&root) {
            Ok(abs) if abs.is_dir() => std::env::set_var(crate::assets::ROOT_ENV, abs),
            _ => {
                eprintln!("error: --root {root}: not a directory");
                return 2;
            }
        }
    }
    let cli = Cli::parse();
    init_tracing(cli.global.verbose);
    // Decoding errors of this process name the type a payload holds.
    crate::wire::registry();
    match run(cli) {
        Ok(code) => code,
        // Chart problems carry their own `FILE:LINE:COL: error:` prefixes.
        Err(e) if e.downcast_ref::<crate::hsm::node::Located>().is_some() => {
            eprintln!("{e:#}");
            2
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            2
        }
    }
}

/// The value of `--root DIR` or `--root=DIR`, wherever it stands.
fn root_arg(args: impl Iterator<Item = String>) -> Option<String> {
    let mut args = args.skip(1);
    while let Some(a) = args.next() {
        if a == "--" {
            break;
        }
        if a == "--root" {
            return args.next();
        }
        if let Some(v) = a.strip_prefix("--root=") {
            return Some(v.to_string());
        }
    }
    None
}

fn runtime() -> anyhow::Result<tokio::runtime::Runtime> {
    Ok(tokio::runtime::Builder::new_multi_thread().enable_all().build()?)
}

fn run(cli: Cli) -> anyhow::Result<i32> {
    let global = cli.global;
    match cli.command {
        Command::Say(args) => runtime()?.block_on(async {
            let voice = crate::speech::espeak::Voice { name: args.voice, words_per_minute: args.wpm };
            let info = crate::speech::espeak::synthesize(&args.text, &voice, &args.wav).await?;
            println!("{}: {:.2} s, {} Hz", args.wav.display(), info.duration_s(), info.sample_rate_hz);
            Ok(0)
        }),
        Command::Node(args) => {
            let cell = global.cell_config()?;
            let kind = args.kind.kind();
            // Without --name: the entry of that kind whose name is the one its settings give with
            // the flags applied (`node hand --side left` runs the cell's `hand/left`, not its
            // first hand as a second `hand/right`); else the first entry of that kind.
            let base = match args.name.as_deref() {
                Some(name) => cell.node_of_kind(kind, Some(name)),
                None => cell
                    .nodes
                    .iter()
                    .filter(|n| n.kind() == kind)
                    .find(|n| {
                        n.name.as_deref()
                            == Some(args.kind.clone().apply(Some(n.settings.clone())).default_name().as_str())
                    })
                    .or_else(|| cell.node_of_kind(kind, None)),
            };
            let settings = args.kind.apply(base.map(|b| b.settings.clone()));
            let name = args
                .name
                .clone()
                .or_else(|| base.and_then(|b| b.name.clone()))
                .unwrap_or_else(|| settings.default_name());
            let spec = NodeSpec { name: Some(name), settings };
            let env = NodeEnv::from_process();
            runtime()?.block_on(async {
                let bus = Bus::open(&global.bus_options(&cell)).await?;
                let mut handle = match crate::cell::start_node(&bus, &spec, &env).await {
                    Ok(h) => h,
                    Err(e) => {
                        bus.close().await.ok();
                        return Err(e);
                    }
                };
                let article = if kind.starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" };
                eprintln!(
                    "node {} up in cell {} ({article} {kind} node); Ctrl-C stops it",
                    handle.name(),
                    bus.cell()
                );
                let ended = tokio::select! {
                    r = handle.finished() => Some(r),
                    _ = crate::cell::shutdown_signal() => None,
                };
                let exit = match ended {
                    Some(r) => r,
                    None => handle.stop().await,
                };
                bus.close().await.ok();
                match exit? {
                    NodeExit::Stopped => Ok(0),
                    NodeExit::Finished { code, summary } => {
                        if let Some(s) = summary {
                            println!("{s}");
                        }
                        Ok(code)
                    }
                }
            })
        }
        Command::Demo(args) => match args.which {
            DemoKind::Hello => {
                let cell = global.cell_config()?;
                runtime()?.block_on(demo_hello(&global, &cell, &args))
            }
            DemoKind::Jar => runtime()?.block_on(demo_jar(&global, &args)),
        },
        Command::Launch(args) => {
            let cell = global.cell_config()?;
            let file = crate::launch::LaunchFile::load(&args.file)?;
            let stop = Arc::new(AtomicBool::new(false));
            let flag = stop.clone();
            let rt = runtime()?;
            rt.spawn(async move {
                crate::cell::shutdown_signal().await;
                flag.store(true, std::sync::atomic::Ordering::SeqCst);
            });
            Ok(crate::launch::run(&file, &global.child_env(&cell), stop))
        }
        Command::Router => {
            let cell = global.cell_config()?;
            runtime()?.block_on(async {
                let bus = Bus::open(&global.bus_options(&cell)).await?;
                eprintln!("zenoh router {} up; Ctrl-C stops it", bus.session().zid());
                crate::cell::shutdown_signal().await;
                bus.close().await.ok();
                Ok(0)
            })
        }
        Command::Chart(cmd) => crate::hsm::cli::run(cmd),
        Command::Kinematics(cmd) => crate::kinematics::cli::run(cmd),
        Command::Hand(cmd) => crate::hand::cli::run(cmd),
        Command::Adaptive(cmd) => crate::adaptive::cli::run(cmd),
        Command::Sim(cmd) => crate::sim::cli::run(cmd),
        #[cfg(feature = "vision")]
        Command::Vision(cmd) => ambidex_vision::cli::run(cmd),
        Command::Bus(cmd) => {
            let cell = global.cell_config()?;
            runtime()?.block_on(bus_cmd::run(cmd, &global, &cell))
        }
        Command::Arm(arm_cmd::ArmCommand::Bench { repeats, json }) => arm_cmd::bench(repeats, json),
        Command::Arm(cmd) => {
            let cell = global.cell_config()?;
            runtime()?.block_on(async {
                let bus = Bus::open(&global.bus_options(&cell)).await?;
                let code = arm_cmd::run(cmd, &bus).await;
                bus.close().await.ok();
                code
            })
        }
    }
}

/// The cell file every command reads unless told another.
const DEFAULT_CELL_CONFIG: &str = "config/cell.yaml";

async fn demo_jar(global: &GlobalArgs, args: &DemoArgs) -> anyhow::Result<i32> {
    // The jar cell, unless a cell file was named.
    let cell = if global.cell_config == std::path::Path::new(DEFAULT_CELL_CONFIG) {
        CellConfig::load(&crate::assets::resolve(std::path::Path::new("config/cells/jar.yaml")))?
    } else {
        global.cell_config()?
    };
    let bus = Bus::open(&global.bus_options(&cell)).await?;
    let opts = crate::cell::demo::JarDemoOptions {
        scenario: args.scenario.clone(),
        seed: args.seed,
        lid_radius_m: args.lid_radius_m,
        verbose: args.details,
        realtime: args.realtime,
    };
    let (s, code) = crate::cell::demo::run_jar(&bus, cell, &opts).await?;
    println!(
        "{}: final state `{}`, lid turned {:.2} turns{}, {:.1} s simulated, {:.1} s wall, {} safety stops{}",
        if s.opened { "opened" } else { "not opened" },
        s.final_state,
        s.lid_turns,
        if s.lid_off {
            " and off the jar"
        } else if s.lid_released {
            " and off the thread"
        } else {
            ""
        },
        s.sim_s,
        s.wall_s,
        s.safety_stops,
        s.reason.as_deref().map(|r| format!("; because {r}")).unwrap_or_default()
    );
    if args.json {
        println!("{}", serde_json::to_string(&s)?);
    }
    bus.close().await.ok();
    Ok(code)
}

async fn demo_hello(global: &GlobalArgs, cell: &CellConfig, args: &DemoArgs) -> anyhow::Result<i32> {
    use crate::wire::speech::{Say, SayGoal};
    let bus = Bus::open(&global.bus_options(cell)).await?;
    let watcher = crate::bus::presence::NodeWatcher::new(&bus).await?;
    let nodes = crate::cell::start_all(&bus, cell, &NodeEnv::from_process()).await?;
    println!("cell `{}`: {} nodes in this process", bus.cell(), nodes.len());
    for n in crate::bus::presence::list_nodes(&bus, std::time::Duration::from_millis(500)).await? {
        println!("  {:<12} skills: {}", n.node, n.skills.join(", "));
    }
    let client = crate::bus::SkillClient::new(&bus, "demo");
    let goal = SayGoal { text: args.text.clone(), voice: None, priority: 0, interrupt: false };
    println!("calling speech.say: {:?}", goal.text);
    let mut run = client
        .start::<Say>(&goal, crate::bus::CallOptions::timeout(std::time::Duration::from_secs(60)))
        .await?;
    while let Some(ev) = run.next().await {
        match ev? {
            crate::bus::skill::GoalEvent::Feedback(f) => {
                println!("  feedback: {}", serde_json::to_string(&f)?)
            }
            crate::bus::skill::GoalEvent::Done(r) => {
                println!(
                    "  spoke {:.2} s to {}{}",
                    r.utterance_s,
                    r.output,
                    r.wav.as_deref().map(|w| format!(" ({w})")).unwrap_or_default()
                );
            }
        }
    }
    crate::cell::stop_all(nodes).await;
    // The watcher saw the nodes come and go over the bus.
    let mut seen = Vec::new();
    while let Ok(Some(ev)) = tokio::time::timeout(std::time::Duration::from_millis(300), watcher.next()).await
    {
        seen.push(format!("{:?} {}", ev.event, ev.node).to_lowercase());
    }
    println!("presence: {}", seen.join(", "));
    bus.close().await.ok();
    Ok(0)
}
