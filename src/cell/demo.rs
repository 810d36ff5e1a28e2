//! `ambidex demo jar`: every node of the jar cell in this process, the chart driving them; what
//! happens printed as it goes (state changes, skill calls with their durations, what the robot
//! says), and a summary at the end, judged against the simulated world.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::bus::Bus;
use crate::node_kind::{NodeEnv, NodeExit};

use super::{AnySettings, CellConfig};

/// What the user asked of the run.
#[derive(Debug, Clone, Default)]
pub struct JarDemoOptions {
    /// The scenario instead of the cell file's.
    pub scenario: Option<PathBuf>,
    pub seed: Option<u64>,
    pub lid_radius_m: Option<f64>,
    /// Print each skill's result and the ground truth at each state change.
    pub verbose: bool,
    /// The world at wall-clock pace, not in lockstep with the servers.
    pub realtime: bool,
}

/// How the run ended.
#[derive(Debug, Clone, serde::Serialize)]
pub struct JarDemoSummary {
    /// The chart ended in success and the simulated lid is off the jar (off the thread and
    /// lifted off its neck).
    pub opened: bool,
    pub final_state: String,
    /// The chart's outcome: `success`, `failure`, or none when it did not end.
    pub outcome: Option<String>,
    /// Turns of the lid against the jar (simulated world, positive = loosened).
    pub lid_turns: f64,
    /// Off the thread.
    pub lid_released: bool,
    /// Off the jar.
    pub lid_off: bool,
    pub sim_s: f64,
    pub wall_s: f64,
    /// Skill failures that were safety stops (`protective_stop`, `collision_predicted`,
    /// `deadman`).
    pub safety_stops: u32,
    /// Why the run failed: the `reason` a failure state of the chart logged, else the last
    /// skill failure's, if any.
    pub reason: Option<String>,
}

/// What the trace said went wrong, as the run goes.
#[derive(Debug, Clone, Default)]
struct Failures {
    /// Skill failures that were safety stops.
    safety_stops: u32,
    last_skill_failure: Option<String>,
    /// The `reason` a failure state of the chart logged.
    chart_reason: Option<String>,
}

/// Points the cell's simulated world at the scenario the options ask for (a copy under the data
/// directory when the seed or the lid change).
fn apply_scenario(cell: &mut CellConfig, opts: &JarDemoOptions) -> anyhow::Result<()> {
    let Some(sim) = cell.nodes.iter_mut().find_map(|n| match &mut n.settings {
        AnySettings::Sim(s) => Some(s),
        _ => None,
    }) else {
        anyhow::bail!("{}: the cell has no `sim` node", cell.source.display());
    };
    if let Some(path) = &opts.scenario {
        sim.scenario = path.clone();
    }
    if opts.realtime {
        sim.lockstep = false;
    }
    if opts.seed.is_none() && opts.lid_radius_m.is_none() {
        return Ok(());
    }
    let path = crate::assets::resolve(&sim.scenario);
    let mut scenario = crate::sim::Scenario::load(&path)?;
    if let Some(seed) = opts.seed {
        scenario.seed = seed;
    }
    if let Some(r) = opts.lid_radius_m {
        scenario.jar.lid_radius_m = r;
    }
    scenario.validate(&path)?;
    let dir = crate::assets::data_dir().join("demo");
    std::fs::create_dir_all(&dir)?;
    let out = dir.join(format!("jar_scenario_{}.yaml", std::process::id()));
    std::fs::write(&out, serde_yaml::to_string(&scenario)?)?;
    sim.scenario = out;
    Ok(())
}

/// Runs the jar demo on `bus`; the summary, and the process exit code (0 only if opened).
pub async fn run_jar(
    bus: &Bus,
    mut cell: CellConfig,
    opts: &JarDemoOptions,
) -> anyhow::Result<(JarDemoSummary, i32)> {
    use crate::wire::topics;
    let started = Instant::now();
    apply_scenario(&mut cell, opts)?;
    let me = crate::bus::Node::join(bus, "demo").await?;
    let truth: Arc<Mutex<Option<serde_json::Value>>> = Arc::default();
    let gt = me.subscribe(&topics::sim_ground_truth()).await?;
    let sink = truth.clone();
    tokio::spawn(async move {
        while let Some(s) = gt.recv().await {
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(&s.msg.json) {
                *sink.lock().unwrap_or_else(|p| p.into_inner()) = Some(v);
            }
        }
    });
    let failures = Arc::new(Mutex::new(Failures::default()));
    let trace = me.subscribe(&topics::hsm_trace()).await?;
    let stops = failures.clone();
    let verbose = opts.verbose;
    let seen = truth.clone();
    let printer = tokio::spawn(async move {
        // Each running skill and when it started, on the chart's clock (the world's seconds
        // on a chart with `clock: world`, as the stamps are).
        let mut skill_started: HashMap<String, (String, f64)> = HashMap::new();
        while let Some(s) = trace.recv().await {
            let Ok(m) = serde_json::from_str::<serde_json::Value>(&s.msg.json) else { continue };
            let t = m["time_ms"].as_f64().unwrap_or(0.0) / 1000.0;
            let event = m["event"]["name"].as_str().unwrap_or("");
            if let Some(id) = event.strip_prefix("done.invoke.").or(event.strip_prefix("error.invoke.")) {
                if let Some((skill, at)) = skill_started.remove(id) {
                    let ok = event.starts_with("done.");
                    let why = m["event"]["data"]["error"].as_str().unwrap_or("");
                    println!(
                        "[{t:7.2} s]   {skill} {} after {:.2} s{}",
                        if ok { "done" } else { "failed" },
                        t - at,
                        if ok { String::new() } else { format!(": {why}") }
                    );
                    if ok && verbose {
                        println!("[{t:7.2} s]     result {}", m["event"]["data"]);
                    }
                    if !ok {
                        let mut st = stops.lock().unwrap_or_else(|p| p.into_inner());
                        if ["protective_stop", "collision_predicted", "deadman"]
                            .iter()
                            .any(|k| why.contains(k))
                        {
                            st.safety_stops += 1;
                        }
                        st.last_skill_failure = Some(why.to_string());
                    }
                }
            }
            let entered: Vec<&str> =
                m["entered"].as_array().into_iter().flatten().filter_map(|v| v.as_str()).collect();
            if !entered.is_empty() {
                println!(
                    "[{t:7.2} s] {} -> {}",
                    if event.is_empty() { "start" } else { event },
                    entered.join(", ")
                );
                if verbose {
                    if let Some(g) = seen.lock().unwrap_or_else(|p| p.into_inner()).as_ref() {
                        println!("[{t:7.2} s]     world: {}", truth_line(g));
                    }
                }
            }
            for a in m["actions"].as_array().into_iter().flatten() {
                match a["kind"].as_str() {
                    Some("say") => println!("[{t:7.2} s]   says: {}", a["text"].as_str().unwrap_or("")),
                    // A failure state logs why (`log: {label: reason}`): the summary's reason.
                    Some("log") if a["label"].as_str() == Some("reason") => {
                        let why = log_value(&a["value"]);
                        println!("[{t:7.2} s]   reason: {why}");
                        stops.lock().unwrap_or_else(|p| p.into_inner()).chart_reason = Some(why);
                    }
                    // What else the chart logs (the lid's turn per unscrewing cycle, re-grasps).
                    Some("log") => {
                        println!(
                            "[{t:7.2} s]   {}: {}",
                            a["label"].as_str().unwrap_or("log"),
                            log_value(&a["value"])
                        )
                    }
                    Some("start_skill") => {
                        let id = a["invoke_id"].as_str().unwrap_or("").to_string();
                        let skill = a["skill"].as_str().unwrap_or("").to_string();
                        println!("[{t:7.2} s]   {skill} {}", a["args"]);
                        skill_started.insert(id, (skill, t));
                    }
                    _ => {}
                }
            }
        }
    });
    let mut nodes = super::start_all(bus, &cell, &NodeEnv::from_process()).await?;
    println!("cell `{}`: {} nodes in this process", bus.cell(), nodes.len());
    let Some(chart) = nodes.iter().position(|n| n.kind() == "hsm") else {
        super::stop_all(nodes).await;
        anyhow::bail!("{}: the cell has no `hsm` node to drive it", cell.source.display());
    };
    // The chart's end, or the world's if it stops first (a follower it waits for never came).
    let exit = match nodes.iter().position(|n| n.kind() == "sim") {
        Some(sim) => {
            let (c, w) = if chart < sim {
                let (l, r) = nodes.split_at_mut(sim);
                (&mut l[chart], &mut r[0])
            } else {
                let (l, r) = nodes.split_at_mut(chart);
                (&mut r[0], &mut l[sim])
            };
            tokio::select! {
                e = c.finished() => e,
                w = w.finished() => Err(match w {
                    Err(e) => anyhow::anyhow!("the simulated world stopped before the chart ended: {e:#}"),
                    Ok(x) => anyhow::anyhow!("the simulated world stopped before the chart ended ({x:?})"),
                }),
            }
        }
        None => nodes[chart].finished().await,
    };
    // The last trace records and sightings arrive before the nodes go.
    tokio::time::sleep(Duration::from_millis(300)).await;
    super::stop_all(nodes).await;
    printer.abort();
    let (final_state, outcome) = match exit? {
        NodeExit::Finished { summary: Some(s), .. } => {
            (s["final"].as_str().unwrap_or("").to_string(), s["outcome"].as_str().map(str::to_string))
        }
        NodeExit::Finished { summary: None, .. } | NodeExit::Stopped => (String::new(), None),
    };
    let gt = truth.lock().unwrap_or_else(|p| p.into_inner()).clone().unwrap_or_default();
    let Failures { safety_stops, last_skill_failure, chart_reason } =
        failures.lock().unwrap_or_else(|p| p.into_inner()).clone();
    let reason = chart_reason.filter(|r| !r.is_empty()).or(last_skill_failure);
    let lid_released = gt["lid_released"].as_bool().unwrap_or(false);
    let lid_off = gt["lid_off"].as_bool().unwrap_or(false);
    let opened = outcome.as_deref() == Some("success") && lid_off;
    let summary = JarDemoSummary {
        opened,
        final_state,
        outcome,
        lid_turns: gt["lid_turns"].as_f64().unwrap_or(0.0),
        lid_released,
        lid_off,
        sim_s: gt["time_s"].as_f64().unwrap_or(0.0),
        wall_s: started.elapsed().as_secs_f64(),
        safety_stops,
        reason,
    };
    Ok((summary, if opened { 0 } else { 1 }))
}

/// The jar and the lid where the simulated world has them, in one line.
fn truth_line(g: &serde_json::Value) -> String {
    let Ok(g) = serde_json::from_value::<crate::sim::GroundTruth>(g.clone()) else {
        return "(unreadable ground truth)".to_string();
    };
    let at = |p: &nalgebra::Isometry3<f64>| {
        let v = p.translation.vector;
        format!("({:.3}, {:.3}, {:.3}) m", v.x, v.y, v.z)
    };
    format!(
        "jar {}, lid {}, tilted {:.1} deg, lid turns {:.3}, person holding {}",
        at(&g.world_from_jar),
        at(&g.world_from_lid),
        g.jar_tilt_deg(),
        g.lid_turns,
        g.person_holding
    )
}

/// A value the chart logged, as the demo prints it: text as it is, numbers to 4 decimals.
fn log_value(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) => format!("{:.4}", n.as_f64().unwrap_or(f64::NAN)),
        serde_json::Value::String(s) => s.clone(),
        v => v.to_string(),
    }
}
