//! `ambidex bus ...`: inspect and use the bus, like `ros2 topic` and `ros2 action`.

use std::time::{Duration, Instant};

use clap::{Args, Subcommand};

use super::GlobalArgs;
use crate::bus::presence::{self, NodeWatcher};
use crate::bus::skill::{CallOptions, RawEvent, SkillClient};
use crate::bus::Bus;
use crate::cell::CellConfig;
use crate::wire::registry;

#[derive(Subcommand, Debug)]
pub enum BusCommand {
    /// Live nodes, their skills and topics.
    #[command(after_help = "Example:\n  ambidex bus list --json")]
    List {
        #[arg(long)]
        json: bool,
        /// How long to collect answers.
        #[arg(long, default_value_t = 1000)]
        timeout_ms: u64,
    },
    /// Print samples on a key expression, decoded.
    #[command(
        after_help = "Examples:\n  ambidex bus echo 'ambidex/lab/**'\n  ambidex bus echo ambidex/lab/diag/stream --count 10 --json"
    )]
    Echo {
        key_expr: String,
        /// Stop after this many samples.
        #[arg(long)]
        count: Option<usize>,
        #[arg(long)]
        json: bool,
    },
    /// Publish one message (or raw bytes) on a key.
    #[command(
        after_help = "Examples:\n  ambidex bus pub ambidex/lab/test/js --type ambidex.JointState '{\"stamp_ns\":0,\"seq\":1,\"names\":[\"a\"],\"position_rad\":[0.1],\"velocity_rad_s\":[0],\"effort_nm\":[0]}'\n  ambidex bus pub ambidex/lab/test/js --raw 'not an ambidex message'"
    )]
    Pub(PubArgs),
    /// Start a skill goal, print its feedback and result.
    #[command(
        after_help = "Examples:\n  ambidex bus call speech.say '{\"text\": \"Please hand me the jar.\"}'\n  ambidex bus call bus.count '{\"to\": 3, \"period_ms\": 100}' --timeout 2"
    )]
    Call(CallArgs),
    /// One line per node appearing or vanishing.
    #[command(name = "watch-nodes", after_help = "Example:\n  ambidex bus watch-nodes --json")]
    WatchNodes {
        #[arg(long)]
        json: bool,
        /// Stop after this many events.
        #[arg(long)]
        count: Option<usize>,
    },
    /// Measure the bus between two processes on loopback; prints one JSON object.
    #[command(after_help = "Example:\n  ambidex bus bench --json")]
    Bench {
        #[arg(long)]
        json: bool,
        #[arg(long, default_value_t = 5000)]
        rtt_samples: usize,
        #[arg(long, default_value_t = 3000)]
        stream_count: u32,
    },
}

#[derive(Args, Debug)]
pub struct PubArgs {
    pub key: String,
    /// Message type (see `ambidex bus pub --list-types`), with the message as JSON.
    #[arg(long, requires = "json")]
    pub r#type: Option<String>,
    /// The message as JSON.
    pub json: Option<String>,
    /// Publish these bytes as they are (to try how subscribers cope with foreign payloads).
    #[arg(long, conflicts_with = "type")]
    pub raw: Option<String>,
    /// List the message types this build knows.
    #[arg(long)]
    pub list_types: bool,
    /// How long to wait for a subscriber before publishing.
    #[arg(long, default_value_t = 2000)]
    pub wait_ms: u64,
}

#[derive(Args, Debug)]
pub struct CallArgs {
    /// Skill name, e.g. speech.say.
    pub skill: String,
    /// The goal as JSON.
    #[arg(default_value = "{}")]
    pub goal: String,
    /// Cancel and fail after this many seconds.
    #[arg(long)]
    pub timeout: Option<f64>,
    /// How long to wait for a node serving the skill to be seen.
    #[arg(long, default_value_t = 2000)]
    pub discover_ms: u64,
    /// Ask this node only (e.g. hand/right).
    #[arg(long)]
    pub node: Option<String>,
    /// Cancel the goal after this many seconds (to try cancelling).
    #[arg(long)]
    pub cancel_after: Option<f64>,
    /// JSON lines instead of text.
    #[arg(long)]
    pub json: bool,
}

fn nearest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    candidates.map(|c| (strsim::levenshtein(name, c), c)).filter(|(d, _)| *d <= 3).min().map(|(_, c)| c)
}

pub async fn run(cmd: BusCommand, global: &GlobalArgs, cell: &CellConfig) -> anyhow::Result<i32> {
    if let BusCommand::Bench { json, rtt_samples, stream_count } = cmd {
        let options = crate::diag::bench::BenchOptions {
            rtt_samples,
            stream_count,
            zenoh_config: global.zenoh.clone(),
            ..Default::default()
        };
        let report = crate::diag::bench::run(&options).await?;
        if json {
            println!("{}", serde_json::to_string(&report)?);
        } else {
            println!("{}", serde_json::to_string_pretty(&report)?);
        }
        return Ok(0);
    }
    if let BusCommand::Pub(PubArgs { list_types: true, .. }) = cmd {
        for t in registry().types() {
            println!("{}", t.name);
        }
        return Ok(0);
    }
    let bus = Bus::open(&global.bus_options(cell)).await?;
    let code = match cmd {
        BusCommand::List { json, timeout_ms } => {
            let nodes = presence::list_nodes(&bus, Duration::from_millis(timeout_ms)).await?;
            if json {
                println!("{}", serde_json::to_string(&nodes)?);
            } else if nodes.is_empty() {
                println!("no live nodes in cell `{}`", bus.cell());
            } else {
                for n in &nodes {
                    println!("{}{}", n.node, if n.alive { "" } else { " (no node token)" });
                    for s in &n.skills {
                        println!("  skill  {s}");
                    }
                    for t in &n.topics {
                        println!("  topic  ambidex/{}/{}/{t}", bus.cell(), n.node);
                    }
                }
            }
            0
        }
        BusCommand::Echo { key_expr, count, json } => {
            let sub = bus
                .session()
                .declare_subscriber(key_expr.clone())
                .await
                .map_err(|e| anyhow::anyhow!("cannot subscribe to `{key_expr}`: {e}"))?;
            eprintln!("listening on {key_expr}");
            let mut n = 0;
            let mut fragments = crate::bus::fragment::Reassembler::default();
            while count.is_none_or(|c| n < c) {
                let Ok(sample) = sub.recv_async().await else {
                    break;
                };
                let key = sample.key_expr().as_str().to_string();
                let payload = sample.payload().to_bytes();
                let decoded = match fragments.push(&key, &payload) {
                    Ok(None) => continue,
                    Ok(Some(whole)) => registry().to_json(&whole),
                    Err(e) => Err(e),
                };
                n += 1;
                match decoded {
                    Ok((ty, value)) if json => {
                        println!("{}", serde_json::json!({"key": key, "type": ty, "data": value}))
                    }
                    Ok((ty, value)) => println!("{key} [{ty}] {value}"),
                    Err(e) if json => println!("{}", serde_json::json!({"key": key, "error": e.to_string()})),
                    Err(e) => {
                        println!("{key} <undecodable: {e}>");
                        tracing::error!(%key, error = %e, "undecodable sample");
                    }
                }
            }
            0
        }
        BusCommand::Pub(args) => {
            let bytes = match (&args.r#type, &args.raw) {
                (_, Some(raw)) => raw.as_bytes().to_vec(),
                (Some(ty), None) => {
                    let entry = registry().type_named(ty).ok_or_else(|| {
                        let hint = nearest(ty, registry().types().iter().map(|t| t.name))
                            .map(|n| format!("; did you mean `{n}`?"))
                            .unwrap_or_default();
                        anyhow::anyhow!("unknown message type `{ty}`{hint} (see --list-types)")
                    })?;
                    let value: serde_json::Value = serde_json::from_str(args.json.as_deref().unwrap_or("{}"))
                        .map_err(|e| anyhow::anyhow!("the message is not JSON: {e}"))?;
                    entry.encode_json(value).map_err(|e| anyhow::anyhow!("not a valid `{ty}`: {e}"))?
                }
                (None, None) => anyhow::bail!("give --type TYPE 'JSON' or --raw TEXT"),
            };
            let publisher = bus
                .session()
                .declare_publisher(args.key.clone())
                .await
                .map_err(|e| anyhow::anyhow!("cannot publish on `{}`: {e}", args.key))?;
            let deadline = Instant::now() + Duration::from_millis(args.wait_ms);
            while Instant::now() < deadline {
                let matching = publisher.matching_status().await.map(|s| s.matching()).unwrap_or(false);
                if matching {
                    break;
                }
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
            publisher.put(bytes).await.map_err(|e| anyhow::anyhow!("{e}"))?;
            // Let the sample leave before the session closes.
            tokio::time::sleep(Duration::from_millis(100)).await;
            0
        }
        BusCommand::Call(args) => call(&bus, args).await?,
        BusCommand::WatchNodes { json, count } => {
            let watcher = NodeWatcher::new(&bus).await?;
            let mut n = 0;
            while count.is_none_or(|c| n < c) {
                let Some(ev) = watcher.next().await else {
                    break;
                };
                n += 1;
                if json {
                    println!("{}", serde_json::to_string(&ev)?);
                } else {
                    println!("{:?} {}", ev.event, ev.node);
                }
            }
            0
        }
        BusCommand::Bench { .. } => unreachable!("handled above"),
    };
    bus.close().await.ok();
    Ok(code)
}

pub(super) async fn call(bus: &Bus, args: CallArgs) -> anyhow::Result<i32> {
    let Some(entry) = registry().skill(&args.skill) else {
        let hint = nearest(&args.skill, registry().skills().iter().map(|s| s.name))
            .map(|n| format!("; did you mean `{n}`?"))
            .unwrap_or_default();
        let known: Vec<&str> = registry().skills().iter().map(|s| s.name).collect();
        anyhow::bail!("unknown skill `{}`{hint} (known: {})", args.skill, known.join(", "));
    };
    let goal: serde_json::Value =
        serde_json::from_str(&args.goal).map_err(|e| anyhow::anyhow!("the goal is not JSON: {e}"))?;
    let goal = entry.encode_goal(goal).map_err(|e| {
        anyhow::anyhow!(
            "not a valid goal for `{}` ({}): {e}; example: {}",
            entry.name,
            entry.goal_type,
            entry.goal_example
        )
    })?;
    if !presence::wait_for_skill(bus, entry.name, Duration::from_millis(args.discover_ms)).await? {
        let live = presence::list_nodes(bus, Duration::from_millis(300)).await.unwrap_or_default();
        let live: Vec<String> =
            live.iter().map(|n| format!("{} [{}]", n.node, n.skills.join(", "))).collect();
        eprintln!(
            "error: no node of cell `{}` serves `{}` (waited {} ms); live nodes: {}",
            bus.cell(),
            entry.name,
            args.discover_ms,
            if live.is_empty() { "none".to_string() } else { live.join("; ") }
        );
        return Ok(1);
    }
    let options = CallOptions { timeout: args.timeout.map(Duration::from_secs_f64), node: args.node.clone() };
    let client = SkillClient::new(bus, "cli");
    let started = Instant::now();
    let mut goal = client.start_raw(entry.name, goal, options).await?;
    let cancel_at = args.cancel_after.map(|s| started + Duration::from_secs_f64(s));
    let mut cancel_sent = false;
    loop {
        let next = match cancel_at {
            Some(at) if !cancel_sent => match tokio::time::timeout_at(at.into(), goal.next()).await {
                Ok(n) => n,
                Err(_) => {
                    cancel_sent = true;
                    goal.cancel().await;
                    eprintln!("cancel sent");
                    continue;
                }
            },
            _ => goal.next().await,
        };
        let Some(event) = next else { break };
        match event {
            Ok(RawEvent::Feedback(bytes)) => {
                let v = registry().to_json(&bytes).map(|(_, v)| v).unwrap_or(serde_json::Value::Null);
                if args.json {
                    println!("{}", serde_json::json!({"feedback": v}));
                } else {
                    println!("feedback: {v}");
                }
            }
            Ok(RawEvent::Done(bytes)) => {
                let v = registry().to_json(&bytes).map(|(_, v)| v).unwrap_or(serde_json::Value::Null);
                let node = goal.node().unwrap_or("?").to_string();
                let ms = started.elapsed().as_secs_f64() * 1e3;
                if args.json {
                    println!("{}", serde_json::json!({"result": v, "node": node, "elapsed_ms": ms}));
                } else {
                    println!("result ({node}, {ms:.1} ms): {v}");
                }
                return Ok(0);
            }
            Err(e) => {
                if args.json {
                    println!("{}", serde_json::json!({"error": e.to_string(), "kind": e.kind()}));
                }
                eprintln!("error: {e}");
                return Ok(1);
            }
        }
    }
    Ok(1)
}
