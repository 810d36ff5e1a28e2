//! `ambidex node hsm --chart FILE`: the statechart on real time, driving the cell over the bus.
//!
//! The interpreter stays pure; this adapter feeds it and carries out what it asks:
//! - events in: every `BusEvent` on `ambidex/<cell>/events/**` becomes the statechart event
//!   `<source>.<name>` (a source `arm/right` reads `arm.right`), nodes appearing and vanishing
//!   become `node.<name>.appear` / `node.<name>.vanish`, and skill completions become
//!   `done.invoke.ID` / `error.invoke.ID` (with the result or `{"error", "kind"}` as data);
//!   feedback arrives as `feedback.invoke.ID`;
//! - effects out: invoked skills start and cancel over the bus ([`BusSkillRunner`]), `say`
//!   calls `speech.say`, `send` with a target publishes on `ambidex/<cell>/<target>/inbox`;
//! - every macrostep is published on `ambidex/<cell>/hsm/trace` and appended to a JSON-lines
//!   trace file.

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use serde::Deserialize;
use tokio::sync::{mpsc, oneshot};

use super::diagnostic::{Diagnostics, LoadError};
use super::interpreter::{Clock, Interpreter, SkillRunner, SystemClock};
use super::model::Chart;
use super::skill_catalogue::{BuildSkill, Origin, SkillCatalogue, SkillSpec};
use super::trace::{Effect, Event, MacrostepTrace};
use crate::bus::clock::ClockFollower;
use crate::bus::presence::{NodeWatcher, PresenceKind};
use crate::bus::pubsub::Delivery;
use crate::bus::skill::{CallOptions, RawEvent, SkillClient, SkillError};
use crate::bus::{codec, BusEvent, Node};
use crate::node_kind::{NodeEnv, NodeExit, NodeKind, Running, StopSignal};
use crate::wire::hsm::TraceRecord;
use crate::wire::topics;

/// The statechart node kind.
pub struct HsmNode;

/// Settings of the statechart node (its `settings:` in the cell file).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HsmSettings {
    /// The statechart to run (YAML or SCXML), relative to the asset root.
    pub chart: Option<PathBuf>,
    /// Skill catalogue to check `invoke`s against before running.
    pub skills: Option<PathBuf>,
    /// JSON-lines trace file (appended).
    pub trace: Option<PathBuf>,
    /// Keep running after a top-level final state.
    pub keep_running: bool,
    /// How long an invoke waits for a node serving its skill before it fails (ms).
    pub discover_ms: u64,
    /// What the chart's timers (`after`, invoke timeouts) count: `wall` time, or the simulated
    /// `world`'s time (the cell's clock, `ambidex::bus::clock`), so that "2 s" is two seconds
    /// of the world's however fast it runs. On `world` with no world publishing its time, the
    /// chart counts wall time after 1 s of silence.
    pub clock: ChartClockKind,
}

/// What a chart's timers count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChartClockKind {
    #[default]
    Wall,
    World,
}

impl Default for HsmSettings {
    fn default() -> Self {
        HsmSettings {
            chart: None,
            skills: None,
            trace: None,
            keep_running: false,
            discover_ms: 3000,
            clock: ChartClockKind::Wall,
        }
    }
}

/// `ambidex node hsm` flags (override the cell file's settings).
#[derive(clap::Args, Debug, Clone)]
pub struct HsmArgs {
    /// The statechart to run (YAML or SCXML).
    #[arg(long)]
    pub chart: Option<PathBuf>,
    /// Skill catalogue to check the chart's invokes against.
    #[arg(long)]
    pub skills: Option<PathBuf>,
    /// Append every macrostep to this JSON-lines file.
    #[arg(long)]
    pub trace: Option<PathBuf>,
    /// Keep running after a top-level final state.
    #[arg(long)]
    pub keep_running: bool,
    /// How long an invoke waits for a node serving its skill before it fails (ms; default 3000).
    #[arg(long)]
    pub discover_ms: Option<u64>,
    /// What the chart's timers count: `wall` time (default) or the simulated `world`'s.
    #[arg(long, value_parser = ["wall", "world"])]
    pub clock: Option<String>,
}

/// What [`HsmNode::load`] read: the checked chart and how to run it.
pub struct LoadedChart {
    pub chart: Chart,
    pub path: PathBuf,
    pub trace_file: Option<PathBuf>,
    pub exit_on_final: bool,
    pub discover: Duration,
    pub clock: ChartClockKind,
}

impl NodeKind for HsmNode {
    const KIND: &'static str = "hsm";
    const ABOUT: &'static str = "The statechart that coordinates the cell (--chart FILE).";
    type Settings = HsmSettings;
    type Args = HsmArgs;
    type Loaded = LoadedChart;

    fn apply_args(a: HsmArgs, s: &mut HsmSettings) {
        if a.chart.is_some() {
            s.chart = a.chart;
        }
        if a.skills.is_some() {
            s.skills = a.skills;
        }
        if a.trace.is_some() {
            s.trace = a.trace;
        }
        s.keep_running |= a.keep_running;
        if let Some(ms) = a.discover_ms {
            s.discover_ms = ms;
        }
        match a.clock.as_deref() {
            Some("world") => s.clock = ChartClockKind::World,
            Some("wall") => s.clock = ChartClockKind::Wall,
            _ => {}
        }
    }

    fn load(s: &HsmSettings, env: &NodeEnv) -> anyhow::Result<LoadedChart> {
        let path = s.chart.as_ref().map(|c| env.resolve(c)).ok_or_else(|| {
            anyhow::anyhow!("node hsm needs a chart: --chart FILE, or `chart:` in its settings")
        })?;
        let skills = s.skills.as_ref().map(|p| env.resolve(p));
        let chart = load_chart(&path, skills.as_deref())?;
        Ok(LoadedChart {
            chart,
            path,
            trace_file: s.trace.clone(),
            exit_on_final: !s.keep_running,
            discover: Duration::from_millis(s.discover_ms),
            clock: s.clock,
        })
    }

    async fn start(node: Arc<Node>, loaded: LoadedChart, stop: StopSignal) -> anyhow::Result<Running> {
        let prepared = prepare(&node, loaded).await?;
        Ok(Running::task(async move {
            let outcome = run_prepared(node, prepared, stop.wait()).await?;
            // 0 only for a success final state; a failure final state or none reached is 1.
            let code = if outcome.outcome == Some(super::model::Outcome::Success) { 0 } else { 1 };
            let summary = serde_json::json!({
                "final": outcome.final_state,
                "outcome": outcome.outcome,
                "macrosteps": outcome.macrosteps,
            });
            Ok(NodeExit::Finished { code, summary: Some(summary) })
        }))
    }
}

/// What the run ended with.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HsmOutcome {
    pub final_state: Option<String>,
    /// The final state's outcome; `None` when none was reached.
    pub outcome: Option<super::model::Outcome>,
    pub macrosteps: u64,
}

/// The statechart event name of a bus event from `source`.
pub fn event_name(source: &str, name: &str) -> String {
    format!("{}.{}", source.replace('/', "."), name)
}

/// Starts and cancels invoked skills over the bus; completions come back as events.
pub struct BusSkillRunner {
    client: SkillClient,
    client_bus: crate::bus::Bus,
    events: mpsc::UnboundedSender<Event>,
    running: HashMap<String, oneshot::Sender<()>>,
    /// How long an invoke waits for a node serving its skill before `error.invoke.ID`.
    discover: Duration,
}

impl BusSkillRunner {
    pub fn new(node: &Node, events: mpsc::UnboundedSender<Event>, discover: Duration) -> Self {
        BusSkillRunner {
            client: node.client(),
            client_bus: node.bus().clone(),
            events,
            running: HashMap::new(),
            discover,
        }
    }
}

impl SkillRunner for BusSkillRunner {
    fn start(&mut self, invoke_id: &str, skill: &str, node: Option<&str>, args: &serde_json::Value) {
        let events = self.events.clone();
        let error = move |id: &str, kind: &str, message: String| {
            let _ = events.send(Event::with_data(
                format!("error.invoke.{id}"),
                serde_json::json!({"error": message, "kind": kind}),
            ));
        };
        let Some(entry) = crate::wire::registry().skill(skill) else {
            error(invoke_id, "unknown_skill", format!("this build knows no skill `{skill}`"));
            return;
        };
        let goal = match entry.encode_goal(args.clone()) {
            Ok(g) => g,
            Err(e) => {
                error(invoke_id, "bad_goal", format!("not a valid goal for `{skill}`: {e}"));
                return;
            }
        };
        let (cancel_tx, mut cancel_rx) = oneshot::channel();
        self.running.insert(invoke_id.to_string(), cancel_tx);
        let client = self.client.clone();
        let events = self.events.clone();
        let id = invoke_id.to_string();
        let skill = skill.to_string();
        let bus = self.client_bus.clone();
        let discover = self.discover;
        let opts = CallOptions { node: node.map(str::to_string), ..CallOptions::default() };
        tokio::spawn(async move {
            // A node that is starting up may not be known yet: give it a moment to appear.
            if let Ok(false) = crate::bus::presence::wait_for_skill(&bus, &skill, discover).await {
                let cell = bus.cell().to_string();
                let e = SkillError::NoServer { cell, skill: skill.clone() };
                error(&id, e.kind(), format!("{e} (waited {discover:?})"));
                return;
            }
            let mut goal = match client.start_raw(&skill, goal, opts).await {
                Ok(g) => g,
                Err(e) => {
                    error(&id, e.kind(), e.to_string());
                    return;
                }
            };
            loop {
                let next = tokio::select! {
                    n = goal.next() => n,
                    _ = &mut cancel_rx => {
                        // The interpreter has left the invoking state: it ignores what follows.
                        goal.cancel().await;
                        return;
                    }
                };
                let Some(next) = next else { return };
                let json = |bytes: &[u8]| {
                    crate::wire::registry().to_json(bytes).map(|(_, v)| v).unwrap_or(serde_json::Value::Null)
                };
                match next {
                    Ok(RawEvent::Feedback(bytes)) => {
                        let _ = events.send(Event::with_data(format!("feedback.invoke.{id}"), json(&bytes)));
                    }
                    Ok(RawEvent::Done(bytes)) => {
                        let _ = events.send(Event::with_data(format!("done.invoke.{id}"), json(&bytes)));
                        return;
                    }
                    Err(e) => {
                        error(&id, e.kind(), e.to_string());
                        return;
                    }
                }
            }
        });
    }

    fn cancel(&mut self, invoke_id: &str) {
        if let Some(tx) = self.running.remove(invoke_id) {
            let _ = tx.send(());
        }
    }
}

struct TraceSink {
    chart: String,
    file: Option<std::fs::File>,
    publisher: crate::bus::pubsub::Publisher<TraceRecord>,
}

impl TraceSink {
    async fn emit(&mut self, trace: &MacrostepTrace) {
        let json = serde_json::to_string(trace).unwrap_or_default();
        if let Some(f) = &mut self.file {
            if let Err(e) = writeln!(f, "{json}").and_then(|_| f.flush()) {
                tracing::error!(error = %e, "cannot write the trace file");
            }
        }
        let record = TraceRecord { chart: self.chart.clone(), json };
        if let Err(e) = self.publisher.put(&record).await {
            tracing::warn!(error = %e, "trace not published");
        }
    }
}

/// Carries out the effects of a macrostep that leave the interpreter.
/// Utterances and sends still on their way are tracked in `in_flight`, so that a run that ends
/// waits for the last `say` to be spoken instead of cutting it off.
fn perform(node: &Node, effects: &[Effect], in_flight: &mut tokio::task::JoinSet<()>) {
    for effect in effects {
        match effect {
            Effect::Say { text } => {
                let client = node.client();
                let goal = crate::wire::speech::SayGoal {
                    text: text.clone(),
                    voice: None,
                    priority: 0,
                    interrupt: false,
                };
                in_flight.spawn(async move {
                    let opts = CallOptions::timeout(Duration::from_secs(120));
                    match client.call::<crate::wire::speech::Say>(&goal, opts).await {
                        Ok(_) => {}
                        // A cell without a speech node is a choice: the chart's words are in its
                        // trace and the log, not lost.
                        Err(e @ SkillError::NoServer { .. }) => {
                            tracing::info!(text = %goal.text, "not spoken: {e}")
                        }
                        Err(e) => tracing::warn!(error = %e, text = %goal.text, "could not say"),
                    }
                });
            }
            Effect::Send { event, target: Some(target), data, .. } => {
                let key = topics::inbox(target).key(node.cell());
                let msg = BusEvent {
                    name: event.clone(),
                    source: node.name().to_string(),
                    t_unix_ns: 0,
                    data_json: data.to_string(),
                };
                let session = node.bus().session().clone();
                in_flight.spawn(async move {
                    if let Err(e) = session.put(key.clone(), codec::encode(&msg)).await {
                        tracing::warn!(error = %e, %key, "send not delivered");
                    }
                });
            }
            Effect::Log { label, value } => {
                tracing::info!(label = label.as_deref().unwrap_or(""), value = %value, "chart log");
            }
            Effect::Error { message } => tracing::warn!(%message, "chart error"),
            _ => {}
        }
    }
}

/// The skills this build serves, with their goal, feedback and result types taken from the
/// wire types (the registry's JSON schemas of them).
pub fn build_catalogue() -> SkillCatalogue {
    let mut cat = SkillCatalogue::default();
    for s in crate::wire::registry().skills() {
        let schemas = s.schemas();
        cat.add_schemas(
            s.name,
            BuildSkill {
                description: s.description(),
                goal_type: s.goal_type,
                feedback_type: s.feedback_type,
                result_type: s.result_type,
                goal: &schemas.goal,
                feedback: &schemas.feedback,
                result: &schemas.result,
            },
        );
    }
    cat
}

/// This build's skills plus those a catalogue file declares. `complete`: a skill in neither
/// is an error when a chart invokes it (else a warning).
pub fn catalogue_with(file: Option<&Path>, complete: bool) -> Result<SkillCatalogue, LoadError> {
    let mut cat = build_catalogue();
    if let Some(p) = file {
        let extra = super::load::load_catalogue(p)?;
        let mut d = Diagnostics::new(&p.display().to_string());
        cat.merge(extra, &mut d);
        if d.has_errors() {
            return Err(LoadError { diagnostics: d.list });
        }
    }
    cat.complete = complete;
    Ok(cat)
}

/// Loads a chart (YAML or SCXML) for a live run, checked against the skills this build can
/// invoke (and the declarations of `skills`, if given); the error lists every problem with
/// file, line and column.
pub fn load_chart(path: &Path, skills: Option<&Path>) -> anyhow::Result<Chart> {
    let catalogue = catalogue_with(skills, true).map_err(|e| Located(e.to_string()))?;
    let loaded = super::load::load_file(path, Some(&catalogue)).map_err(|e| Located(e.to_string()))?;
    // A skill only a file declares has no wire type here: the bus runner could not send its goal.
    let mut d = Diagnostics::new(&path.display().to_string());
    for inv in loaded.chart.states.iter().flat_map(|s| &s.invokes) {
        if let Some(SkillSpec { origin: Origin::File { file, .. }, .. }) = catalogue.skills.get(&inv.skill) {
            d.error(
                inv.skill_pos,
                format!("this build cannot invoke skill `{}` (declared in {file}, served by no wire type of this build)", inv.skill),
            );
        }
    }
    if d.has_errors() {
        return Err(Located(LoadError { diagnostics: d.list }.to_string()).into());
    }
    for w in &loaded.warnings {
        tracing::warn!("{w}");
    }
    Ok(loaded.chart)
}

/// Problems that each already say where and what (`FILE:LINE:COL: error: ...`, one a line):
/// the command line prints them as they are.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Located(pub String);

/// A chart with its subscriptions declared, ready to run.
pub struct Prepared {
    it: Interpreter,
    runner: BusSkillRunner,
    sink: TraceSink,
    rx: mpsc::UnboundedReceiver<Event>,
    exit_on_final: bool,
    clock: ChartClock,
}

/// The chart's time: the wall's, or the simulated world's (milliseconds, never backwards).
enum ChartClock {
    Wall(SystemClock),
    World { follower: Arc<ClockFollower>, last_ms: u64 },
}

/// How long the world's clock may stand still before the chart counts wall time on from it.
const WORLD_SILENT: Duration = Duration::from_secs(1);

impl ChartClock {
    fn now_ms(&mut self) -> u64 {
        match self {
            ChartClock::Wall(c) => c.now_ms(),
            ChartClock::World { follower, last_ms } => {
                // A world that starts after the fallback began sets its time back: hold until
                // it catches up.
                let now = (follower.now_or_wall_after(WORLD_SILENT) * 1e3) as u64;
                *last_ms = (*last_ms).max(now);
                *last_ms
            }
        }
    }

    /// Waits until the chart's time is `due_ms` or later (on the world's clock: until the
    /// world's time is, or the next look at a silent world's).
    async fn sleep_until(&mut self, due_ms: u64) {
        match self {
            ChartClock::Wall(c) => {
                tokio::time::sleep(Duration::from_millis(due_ms.saturating_sub(c.now_ms()))).await
            }
            ChartClock::World { follower, .. } => {
                tokio::select! {
                    _ = follower.wait_until(due_ms as f64 * 1e-3) => {}
                    _ = tokio::time::sleep(Duration::from_millis(50)) => {}
                }
            }
        }
    }
}

/// Declares the chart node's trace topic and its subscriptions to the cell's events and
/// presence.
pub async fn prepare(node: &Arc<Node>, loaded: LoadedChart) -> anyhow::Result<Prepared> {
    let LoadedChart { chart, path, trace_file, exit_on_final, discover, clock } = loaded;
    let name = chart.name.clone();
    let it = Interpreter::new(Arc::new(chart)).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let (tx, rx) = mpsc::unbounded_channel::<Event>();
    let runner = BusSkillRunner::new(node, tx.clone(), discover);
    let file = match &trace_file {
        Some(p) => {
            if let Some(dir) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)?;
            }
            Some(std::fs::OpenOptions::new().create(true).append(true).open(p)?)
        }
        None => None,
    };
    let publisher = node.publisher_on(&topics::hsm_trace(), Delivery::Latest).await?;
    let sink = TraceSink { chart: name, file, publisher };

    // Bus events and presence become statechart events.
    let events = node.subscribe(&topics::events_any()).await?;
    let tx_events = tx.clone();
    let own = node.name().to_string();
    tokio::spawn(async move {
        while let Some(r) = events.recv().await {
            let ev = r.msg;
            let data = serde_json::from_str(&ev.data_json).unwrap_or(serde_json::Value::Null);
            if tx_events.send(Event::with_data(event_name(&ev.source, &ev.name), data)).is_err() {
                break;
            }
        }
    });
    let watcher = NodeWatcher::new(node.bus()).await?;
    let tx_presence = tx;
    tokio::spawn(async move {
        while let Some(p) = watcher.next().await {
            if p.node == own {
                continue;
            }
            let what = match p.event {
                PresenceKind::Appear => "appear",
                PresenceKind::Vanish => "vanish",
            };
            let ev = Event::with_data(
                format!("node.{}.{what}", p.node.replace('/', ".")),
                serde_json::json!({"node": p.node}),
            );
            if tx_presence.send(ev).is_err() {
                break;
            }
        }
    });
    let clock = match clock {
        ChartClockKind::Wall => ChartClock::Wall(SystemClock::default()),
        // It only reads the world's time: the world does not wait for the chart.
        ChartClockKind::World => {
            ChartClock::World { follower: ClockFollower::join(node, node.name()).await?, last_ms: 0 }
        }
    };
    Ok(Prepared { it, runner, sink, rx, exit_on_final, clock })
}

/// Runs a prepared chart on `node` (announced) until a final state (if asked), the shutdown
/// future, or forever.
pub async fn run_prepared(
    node: Arc<Node>,
    prepared: Prepared,
    shutdown: impl std::future::Future<Output = ()>,
) -> anyhow::Result<HsmOutcome> {
    let Prepared { mut it, mut runner, mut sink, mut rx, exit_on_final, mut clock } = prepared;
    // Learn about the cell's other processes before the first invoke.
    node.bus().settle(Duration::from_secs(2)).await;
    let mut in_flight = tokio::task::JoinSet::new();
    let first = it.start(&mut runner);
    perform(&node, &first.actions, &mut in_flight);
    sink.emit(&first).await;
    tokio::pin!(shutdown);
    let mut stopped = false;
    loop {
        if !it.is_running() || (exit_on_final && it.final_state().is_some()) {
            break;
        }
        let due = it.next_timer_ms();
        let mut traces = Vec::new();
        tokio::select! {
            ev = rx.recv() => {
                let Some(ev) = ev else { break };
                traces.extend(it.advance_to(clock.now_ms(), &mut runner));
                it.push_event(ev);
                // Take whatever else arrived at the same moment in the same pass.
                while let Ok(more) = rx.try_recv() {
                    it.push_event(more);
                }
                traces.extend(it.run_pending(&mut runner));
            }
            _ = async { match due { Some(due) => clock.sleep_until(due).await, None => std::future::pending().await } } => {
                traces.extend(it.advance_to(clock.now_ms(), &mut runner));
            }
            _ = &mut shutdown => {
                stopped = true;
                break;
            }
        }
        for t in &traces {
            perform(&node, &t.actions, &mut in_flight);
            sink.emit(t).await;
        }
        while in_flight.try_join_next().is_some() {}
    }
    // The chart ended: let the last words be spoken (and sends leave) before the node does,
    // unless the node is being stopped.
    if stopped {
        in_flight.abort_all();
    } else if !in_flight.is_empty() {
        tokio::select! {
            _ = async { while in_flight.join_next().await.is_some() {} } => {}
            _ = &mut shutdown => in_flight.abort_all(),
        }
    }
    Ok(HsmOutcome {
        final_state: it.final_state().map(str::to_string),
        outcome: it.outcome(),
        macrosteps: it.macrosteps(),
    })
}

#[cfg(test)]
mod tests {
    use super::event_name;

    #[test]
    fn bus_event_names() {
        assert_eq!(event_name("vision", "jar.visible"), "vision.jar.visible");
        assert_eq!(event_name("arm/right", "reached"), "arm.right.reached");
    }
}
