//! The `ambidex` command line: a thin clap layer over the library.

mod bus_cmd;

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use clap::{Args, Parser, Subcommand};

use crate::bus::{Bus, BusOptions};
use crate::config::{CellConfig, NodeKind, NodeSpec};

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

/// Options every command shares: which cell, and how to reach its bus.
#[derive(Args, Debug, Clone)]
pub struct GlobalArgs {
    /// Cell name (the `<cell>` of `ambidex/<cell>/...`); default: the cell file's, else `lab`.
    #[arg(long, global = true, env = "AMBIDEX_CELL")]
    pub cell: Option<String>,
    /// Cell configuration file.
    #[arg(
        long = "cell-config",
        global = true,
        env = "AMBIDEX_CELL_CONFIG",
        default_value = "config/cell.yaml"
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
        after_help = "Examples:\n  ambidex node speech\n  ambidex --port 7600 node diag --name diag/2\n  ambidex node hand --side right --hold power\n  ambidex node hand --side right --sim-world   (with `ambidex node sim` running)\n  ambidex node adaptive --hand t42_pp --db trials.sqlite"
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
    /// What the node does.
    #[arg(value_enum)]
    pub kind: NodeKindArg,
    /// Node name on the bus (default: the kind).
    #[arg(long)]
    pub name: Option<String>,
    /// hsm: the statechart to run (YAML or SCXML).
    #[arg(long, required_if_eq("kind", "hsm"))]
    pub chart: Option<PathBuf>,
    /// hsm: skill catalogue to check the chart's invokes against.
    #[arg(long)]
    pub skills: Option<PathBuf>,
    /// hsm: append every macrostep to this JSON-lines file.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// hsm: keep running after a top-level final state.
    #[arg(long)]
    pub keep_running: bool,
    /// vision: where frames come from: `bus` (the simulated camera), a video file, an image
    /// folder, `v4l2:N` or `/dev/videoN`.
    #[arg(long, default_value = "bus")]
    pub source: String,
    /// vision: camera, objects, detector and tracker settings.
    #[arg(long, default_value = "config/vision.yaml")]
    pub vision_config: PathBuf,
    /// vision: frame rate assumed for files and folders.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// sim: the scenario to simulate.
    #[arg(long, default_value = "config/scenarios/handover.yaml")]
    pub scenario: PathBuf,
    /// sim: step only when asked (`SimStep` on ambidex/<cell>/sim/step), deterministically.
    #[arg(long)]
    pub lockstep: bool,
    /// sim: camera frames per second of simulated time.
    #[arg(long, default_value_t = 10.0)]
    pub camera_hz: f64,
    /// hsm: how long an invoke waits for a node serving its skill before it fails.
    #[arg(long, default_value_t = 3000)]
    pub discover_ms: u64,
    /// adaptive: the hand (`config/adaptive/HAND.yaml`), e.g. t42_pp.
    #[arg(long, default_value = "t42_pp")]
    pub hand: String,
    /// adaptive: diameter of the cylinder in the hand (mm); picks the synergy sets of the
    /// nearest size.
    #[arg(long, default_value_t = 30.0)]
    pub diameter_mm: f64,
    /// adaptive: `sim` (the quasistatic model) or `dynamixel` (servos on --port).
    #[arg(long, value_enum, default_value = "sim")]
    pub hand_backend: crate::adaptive::cli::Backend,
    /// adaptive: serial port of the servos.
    #[arg(long, default_value = "/dev/ttyUSB0")]
    pub serial_port: String,
    #[arg(long, default_value_t = 57600)]
    pub baud: u32,
    /// adaptive: synergy library (default skills/primitives/HAND.yaml).
    #[arg(long)]
    pub primitives: Option<PathBuf>,
    /// adaptive: trials database to train the task models for `adaptive.move_object` from.
    #[arg(long)]
    pub db: Option<PathBuf>,
    /// adaptive: motor command period (ms).
    #[arg(long, default_value_t = 10.0)]
    pub period_ms: f64,
    /// adaptive: seed of the task models' forests.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// hand: which Shadow hand (the node is `hand/<side>`).
    #[arg(long, default_value = "right")]
    pub side: String,
    /// hand: the kinematic hand holds the object of this grasp prototype (power, pinch, ...).
    #[arg(long)]
    pub hold: Option<String>,
    /// hand: drive the Shadow hand of `ambidex node sim` (same cell) over the bus instead of
    /// the kinematic hand.
    #[arg(long)]
    pub sim_world: bool,
    /// hand --sim-world: how long to wait for the simulator's first joint state (s).
    #[arg(long, default_value_t = 30.0)]
    pub sim_wait_s: f64,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum NodeKindArg {
    Speech,
    Diag,
    /// The statechart (`--chart FILE`).
    Hsm,
    /// Marker vision (`--source bus|FILE|FOLDER|v4l2:N`).
    #[cfg(feature = "vision")]
    Vision,
    /// The simulated world (`--scenario FILE`, `--lockstep`).
    Sim,
    /// An adaptive hand (`--hand t42_pp --hand-backend sim|dynamixel`).
    Adaptive,
    /// A Shadow hand server (`--side right|left`, `--hold PROTOTYPE` or `--sim-world`).
    Hand,
}

impl From<NodeKindArg> for NodeKind {
    fn from(k: NodeKindArg) -> NodeKind {
        match k {
            NodeKindArg::Speech => NodeKind::Speech,
            NodeKindArg::Diag => NodeKind::Diag,
            NodeKindArg::Hsm => NodeKind::Hsm,
            #[cfg(feature = "vision")]
            NodeKindArg::Vision => NodeKind::Vision,
            NodeKindArg::Sim => NodeKind::Sim,
            NodeKindArg::Adaptive => NodeKind::Adaptive,
            NodeKindArg::Hand => NodeKind::Hand,
        }
    }
}

#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Which demo.
    #[arg(value_enum, default_value = "hello")]
    pub which: DemoKind,
    /// What the robot says.
    #[arg(long, default_value = "Hello, I am ambidex. Please hand me the jar.")]
    pub text: String,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum DemoKind {
    /// All nodes of the cell in one process; a client calls `speech.say` over the bus.
    Hello,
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
        if !self.cell_config.exists() && !explicit {
            let mut c = crate::config::parse_yaml::<CellConfig>(DEFAULT_CELL, "<built-in cell.yaml>")?;
            c.source = PathBuf::from("<built-in cell.yaml>");
            return Ok(c);
        }
        Ok(CellConfig::load(&self.cell_config)?)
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
        env.push(("AMBIDEX_CELL_CONFIG".into(), self.cell_config.display().to_string()));
        env
    }
}

const DEFAULT_CELL: &str = include_str!("../../config/cell.yaml");

fn init_tracing(verbose: u8) {
    let default = match verbose {
        0 => "warn",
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
/// (`tests/bus_processes.rs::several_goals_run_at_once`). See docs/bus.md for the figures.
pub const ZENOH_RUNTIME_DEFAULT: &str =
    "(rx: (handover: app), net: (handover: app), acc: (handover: app), app: (worker_threads: 2))";

/// Runs the command line; returns the process exit code.
pub fn main() -> i32 {
    // Zenoh reads this when it starts its first runtime; here the process has one thread.
    if std::env::var_os("ZENOH_RUNTIME").is_none() {
        std::env::set_var("ZENOH_RUNTIME", ZENOH_RUNTIME_DEFAULT);
    }
    let cli = Cli::parse();
    init_tracing(cli.global.verbose);
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            2
        }
    }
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
            let kind: NodeKind = args.kind.into();
            let spec = cell
                .nodes
                .iter()
                .find(|n| n.kind == kind && args.name.as_ref().is_none_or(|name| &n.name() == name))
                .cloned()
                .map(|mut s| {
                    if args.name.is_some() {
                        s.name = args.name.clone();
                    }
                    s
                })
                .unwrap_or(NodeSpec {
                    name: args.name.clone(),
                    kind,
                    backend: Default::default(),
                    chart: None,
                });
            if kind == NodeKind::Hsm {
                let chart = args
                    .chart
                    .clone()
                    .or(spec.chart.clone())
                    .ok_or_else(|| anyhow::anyhow!("node hsm needs --chart FILE"))?;
                let options = crate::hsm::node::HsmOptions {
                    chart,
                    skills: args.skills.clone(),
                    trace_file: args.trace.clone(),
                    exit_on_final: !args.keep_running,
                    discover: std::time::Duration::from_millis(args.discover_ms),
                };
                // Load errors are reported before joining the bus.
                crate::hsm::node::load_chart(&options.chart, options.skills.as_deref())?;
                return runtime()?.block_on(async {
                    let bus = Bus::open(&global.bus_options(&cell)).await?;
                    let node = crate::cell::start_node(&bus, &spec, &cell).await?;
                    eprintln!(
                        "node {} running {} in cell {}",
                        node.name(),
                        options.chart.display(),
                        bus.cell()
                    );
                    let outcome =
                        crate::hsm::node::run(node.clone(), &options, crate::cell::shutdown_signal()).await?;
                    println!(
                        "{}",
                        serde_json::json!({"final": outcome.final_state, "macrosteps": outcome.macrosteps})
                    );
                    node.shutdown();
                    bus.close().await.ok();
                    Ok(if outcome.final_state.is_some() { 0 } else { 1 })
                });
            }
            if kind == NodeKind::Sim {
                let root = std::env::current_dir()?;
                // Scenario errors are reported before joining the bus.
                let mut world = crate::sim::World::from_scenario_file(&args.scenario, &root)?;
                let pacing = if args.lockstep {
                    crate::sim::node::Pacing::Lockstep
                } else {
                    crate::sim::node::Pacing::RealTime
                };
                let camera_hz = args.camera_hz;
                return runtime()?.block_on(async {
                    let bus = Bus::open(&global.bus_options(&cell)).await?;
                    let node = crate::cell::start_node(&bus, &spec, &cell).await?;
                    let stop = Arc::new(AtomicBool::new(false));
                    let mut sim_bus =
                        crate::sim::bus_adapter::ZenohSimBus::new(node.clone(), stop.clone()).await?;
                    node.announce().await?;
                    eprintln!(
                        "node {} simulating {} in cell {}",
                        node.name(),
                        args.scenario.display(),
                        bus.cell()
                    );
                    let run = tokio::task::spawn_blocking(move || {
                        crate::sim::node::run_node(&mut world, &mut sim_bus, pacing, camera_hz)
                    });
                    tokio::pin!(run);
                    let steps = tokio::select! {
                        r = &mut run => r?,
                        _ = crate::cell::shutdown_signal() => {
                            stop.store(true, std::sync::atomic::Ordering::SeqCst);
                            run.await?
                        }
                    };
                    eprintln!("sim: {steps} steps");
                    node.shutdown();
                    bus.close().await.ok();
                    Ok(0)
                });
            }
            if kind == NodeKind::Hand {
                use crate::hand::node::{HandNodeConfig, LoadedHandServer};
                let root = std::env::current_dir()?;
                let mut cfg = HandNodeConfig::new(&root, &args.side);
                cfg.hold = args.hold.clone();
                let sim_world = args.sim_world;
                // Model, grasp and manifold errors are reported before joining the bus.
                let loaded = LoadedHandServer::load(&cfg)?;
                let sim_wait = std::time::Duration::from_secs_f64(args.sim_wait_s.clamp(0.0, 3600.0));
                let mut spec = spec.clone();
                if args.name.is_none() {
                    spec.name = Some(format!("hand/{}", cfg.side));
                }
                return runtime()?.block_on(async {
                    let bus = Bus::open(&global.bus_options(&cell)).await?;
                    let node = crate::cell::start_node(&bus, &spec, &cell).await?;
                    let loaded =
                        if sim_world { loaded.on_sim_world(&cfg, &node, sim_wait).await? } else { loaded };
                    crate::hand::node::serve(&node, loaded).await?;
                    node.announce().await?;
                    let what =
                        if sim_world { "the simulated world's Shadow hand" } else { "kinematic Shadow hand" };
                    eprintln!("node {} ({what}) in cell {}; Ctrl-C stops it", node.name(), bus.cell());
                    crate::cell::shutdown_signal().await;
                    node.shutdown();
                    bus.close().await.ok();
                    Ok(0)
                });
            }
            if kind == NodeKind::Adaptive {
                use crate::adaptive::node::{AdaptiveNodeConfig, HandBackendKind, LoadedHand};
                let root = std::env::current_dir()?;
                let mut cfg = AdaptiveNodeConfig::new(&root, &args.hand);
                cfg.diameter_mm = args.diameter_mm;
                if let Some(p) = &args.primitives {
                    cfg.primitives = p.clone();
                }
                cfg.db = args.db.clone();
                if !(args.period_ms > 0.0 && args.period_ms.is_finite()) {
                    anyhow::bail!("--period-ms must be a positive number, got {}", args.period_ms);
                }
                cfg.period = std::time::Duration::from_secs_f64(args.period_ms * 1e-3);
                cfg.seed = args.seed;
                cfg.backend = match args.hand_backend {
                    crate::adaptive::cli::Backend::Sim => HandBackendKind::Sim,
                    crate::adaptive::cli::Backend::Dynamixel => {
                        HandBackendKind::Dynamixel { port: args.serial_port.clone(), baud: args.baud }
                    }
                };
                // Model, synergy and task-model errors are reported before joining the bus.
                let loaded = LoadedHand::load(&cfg)?;
                let move_object = loaded.has_task_models();
                return runtime()?.block_on(async {
                    let bus = Bus::open(&global.bus_options(&cell)).await?;
                    let node = crate::cell::start_node(&bus, &spec, &cell).await?;
                    crate::adaptive::node::serve(&node, loaded).await?;
                    node.announce().await?;
                    eprintln!(
                        "node {} drives {} ({} mm object{}) in cell {}; Ctrl-C stops it",
                        node.name(),
                        cfg.hand,
                        cfg.diameter_mm,
                        if move_object { ", task models trained" } else { ", no task models: pass --db" },
                        bus.cell()
                    );
                    crate::cell::shutdown_signal().await;
                    node.shutdown();
                    bus.close().await.ok();
                    Ok(0)
                });
            }
            #[cfg(feature = "vision")]
            if kind == NodeKind::Vision {
                let options = crate::vision::VisionOptions {
                    source: args.source.clone(),
                    config: args.vision_config.clone(),
                    fps: args.fps,
                };
                return runtime()?.block_on(async {
                    let bus = Bus::open(&global.bus_options(&cell)).await?;
                    let node = crate::cell::start_node(&bus, &spec, &cell).await?;
                    let frames =
                        crate::vision::run(node.clone(), &options, crate::cell::shutdown_signal()).await?;
                    eprintln!("vision: {frames} frame(s)");
                    node.shutdown();
                    bus.close().await.ok();
                    Ok(0)
                });
            }
            runtime()?.block_on(async {
                let bus = Bus::open(&global.bus_options(&cell)).await?;
                let node = crate::cell::start_node(&bus, &spec, &cell).await?;
                eprintln!("node {} up in cell {}; Ctrl-C stops it", node.name(), bus.cell());
                crate::cell::shutdown_signal().await;
                node.shutdown();
                bus.close().await.ok();
                Ok(0)
            })
        }
        Command::Demo(args) => {
            let cell = global.cell_config()?;
            runtime()?.block_on(demo_hello(&global, &cell, &args))
        }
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
    }
}

async fn demo_hello(global: &GlobalArgs, cell: &CellConfig, args: &DemoArgs) -> anyhow::Result<i32> {
    use crate::speech::{Say, SayGoal};
    let bus = Bus::open(&global.bus_options(cell)).await?;
    let watcher = crate::bus::presence::NodeWatcher::new(&bus).await?;
    let nodes = crate::cell::start_all(&bus, cell).await?;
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
                    r.spoken_s,
                    r.output,
                    r.wav.as_deref().map(|w| format!(" ({w})")).unwrap_or_default()
                );
            }
        }
    }
    for n in &nodes {
        n.shutdown();
    }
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
