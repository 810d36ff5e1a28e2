//! `ambidex chart ...`: check, run, render, schema, bench, import and export statecharts.
//!
//! [`Command`] is a `clap::Subcommand` enum; [`run`] returns the process exit code.

use super::duration::parse_duration_ms;
use super::load::load_file;
use super::node::catalogue_with;
use super::sim::{run_simulated, Script};
use anyhow::Context;
use clap::{Subcommand, ValueEnum};
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum RenderFormat {
    Dot,
    Mermaid,
    Svg,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check charts: every problem with file:line:col; exit 1 on any error.
    #[command(
        long_about = "Check YAML (or .scxml) statecharts and report every problem with file, line and column.\nInvokes of the skills this build serves are checked against their wire types: goal fields, and what guards and assignments read of `event.data` in `done.invoke.ID`, `feedback.invoke.ID` and `error.invoke.ID`. With --skills, the catalogue adds the skills served elsewhere, and any other skill is an error.\n\nExample:\n  ambidex chart check statecharts/examples/pick_and_place.yaml --skills skills/catalogue.yaml"
    )]
    Check {
        #[arg(value_parser = crate::assets::path_arg, required = true)]
        files: Vec<PathBuf>,
        /// Skill catalogue (YAML) of the skills served outside this build; with it, a skill in
        /// neither is an error.
        #[arg(value_parser = crate::assets::path_arg, long)]
        skills: Option<PathBuf>,
        /// Print diagnostics as JSON lines.
        #[arg(long)]
        json: bool,
    },
    /// Run a chart headless on simulated time and print the final configuration.
    #[command(
        long_about = "Run a chart headless on simulated time (delays elapse at once, in order), feeding events from a script of `at TIME EVENT [JSON]` lines; invoked skills complete per `skill NAME done|error [after DURATION] [JSON]` lines (default: done after 1s, with no data).\nThe chart is checked as `chart check` does (with --skills, against that catalogue too), and each `skill` line's JSON against the skill's result type (`done`) or the failure's fields `error` and `kind` (`error`).\nExit 0 when a success final state is reached, 1 for a failure final state or none, 2 on a load error.\n\nExample:\n  ambidex chart run statecharts/examples/traffic_light.yaml --events events.txt --max-time 5m --json"
    )]
    Run {
        #[arg(value_parser = crate::assets::path_arg)]
        file: PathBuf,
        /// Events script.
        #[arg(value_parser = crate::assets::path_arg, long)]
        events: Option<PathBuf>,
        /// Skill catalogue (YAML) of the skills served outside this build; with it, a skill in
        /// neither is an error.
        #[arg(value_parser = crate::assets::path_arg, long)]
        skills: Option<PathBuf>,
        /// Simulated time limit (e.g. 90s, 10m). Default 1h.
        #[arg(long, default_value = "1h")]
        max_time: String,
        /// Print each macrostep as a JSON line; the last line is the summary.
        #[arg(long)]
        json: bool,
    },
    /// Print the skill catalogue: this build's skills with goal, result and feedback types.
    #[command(
        long_about = "Print the skill catalogue as YAML: every skill this build serves, with the goal it takes, the result `done.invoke.ID` carries as `event.data` and the feedback of `feedback.invoke.ID`, all taken from the wire types; with --skills, the skills that catalogue adds.\n\nExample:\n  ambidex chart skills hand.grasp"
    )]
    Skills {
        /// Only these skills.
        names: Vec<String>,
        /// Skill catalogue (YAML) to add.
        #[arg(value_parser = crate::assets::path_arg, long)]
        skills: Option<PathBuf>,
    },
    /// Draw a chart as Graphviz dot, Mermaid or SVG.
    #[command(
        long_about = "Draw a chart: nested states as clusters, parallel regions marked, transitions labelled `event [guard]`.\n\nExample:\n  ambidex chart render statecharts/examples/pick_and_place.yaml --format svg -o pick_and_place.svg"
    )]
    Render {
        #[arg(value_parser = crate::assets::path_arg)]
        file: PathBuf,
        #[arg(long, value_enum, default_value = "dot")]
        format: RenderFormat,
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Print the JSON Schema of the YAML chart format.
    #[command(
        long_about = "Print the JSON Schema of the YAML chart format, for editors.\n\nExample:\n  ambidex chart schema > statechart.schema.json"
    )]
    Schema,
    /// Measure interpreter throughput (and hand-written statig machines of the same shapes).
    #[command(
        long_about = "Measure transitions per second on flat, nested (3 levels, entry/exit actions) and parallel (4 regions) charts, next to hand-written statig machines of the same shapes. Use a release build.\n\nExample:\n  ambidex chart bench --json"
    )]
    Bench {
        #[arg(long)]
        json: bool,
        /// Events per shape and run.
        #[arg(long, default_value_t = 1_000_000)]
        events: u64,
        #[arg(long, default_value_t = 3)]
        repeats: u32,
    },
    /// Convert an SCXML document to a YAML chart.
    #[command(
        long_about = "Convert an SCXML document to a YAML chart.\n\nExample:\n  ambidex chart import door.scxml -o statecharts/door.yaml"
    )]
    Import {
        #[arg(value_parser = crate::assets::path_arg)]
        file: PathBuf,
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Convert a YAML chart to SCXML.
    #[command(
        long_about = "Convert a YAML chart to an SCXML document.\n\nExample:\n  ambidex chart export statecharts/examples/pick_and_place.yaml -o pick_and_place.scxml"
    )]
    Export {
        #[arg(value_parser = crate::assets::path_arg)]
        file: PathBuf,
        #[arg(short, long)]
        output: PathBuf,
    },
}

pub fn run(cmd: Command) -> anyhow::Result<i32> {
    match cmd {
        Command::Check { files, skills, json } => {
            let cat = match catalogue_with(skills.as_deref(), skills.is_some()) {
                Ok(c) => Some(c),
                Err(e) => {
                    eprintln!("{e}");
                    return Ok(1);
                }
            };
            let mut failed = false;
            for f in &files {
                let diags = match load_file(f, cat.as_ref()) {
                    Ok(l) => {
                        if !json {
                            let n = l.chart.states.len() - 1;
                            let t = l.chart.transitions().count();
                            println!(
                                "{}: ok ({n} states, {t} transitions, {} warnings)",
                                f.display(),
                                l.warnings.len()
                            );
                        }
                        l.warnings
                    }
                    Err(e) => {
                        failed = true;
                        e.diagnostics
                    }
                };
                for d in diags {
                    if json {
                        println!("{}", serde_json::to_string(&d)?);
                    } else {
                        eprintln!("{d}");
                    }
                }
            }
            Ok(if failed { 1 } else { 0 })
        }
        Command::Run { file, events, skills, max_time, json } => {
            let cat = match catalogue_with(skills.as_deref(), skills.is_some()) {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("{e}");
                    return Ok(2);
                }
            };
            let loaded = match load_file(&file, Some(&cat)) {
                Ok(l) => l,
                Err(e) => {
                    eprintln!("{e}");
                    return Ok(2);
                }
            };
            for w in &loaded.warnings {
                eprintln!("{w}");
            }
            let script = match &events {
                Some(p) => {
                    let text = std::fs::read_to_string(p)
                        .with_context(|| format!("reading events script {}", p.display()));
                    let text = match text {
                        Ok(t) => t,
                        Err(e) => {
                            eprintln!("error: {e:#}");
                            return Ok(2);
                        }
                    };
                    let name = p.display().to_string();
                    let script = match Script::parse(&text, &name) {
                        Ok(s) => s,
                        Err(e) => {
                            eprintln!("{e}");
                            return Ok(2);
                        }
                    };
                    let (errors, warnings) = script.validate(&cat, &name);
                    for w in warnings {
                        eprintln!("{w}");
                    }
                    if !errors.is_empty() {
                        for e in errors {
                            eprintln!("{e}");
                        }
                        return Ok(2);
                    }
                    script
                }
                None => Script::default(),
            };
            for w in unscripted_reads(&loaded.chart, &script, &cat, &file.display().to_string()) {
                eprintln!("{w}");
            }
            let max_ms = match parse_duration_ms(&max_time) {
                Ok(m) => m,
                Err(e) => {
                    eprintln!("error: --max-time: {e}");
                    return Ok(2);
                }
            };
            let out = match run_simulated(Arc::new(loaded.chart), &script, max_ms) {
                Ok(o) => o,
                Err(e) => {
                    eprintln!("error: {e}");
                    return Ok(2);
                }
            };
            for t in &out.traces {
                if json {
                    println!("{}", serde_json::to_string(t)?);
                } else {
                    let ev = t.event.as_ref().map_or("(start)".to_string(), |e| e.name.clone());
                    print!("[{:>9.3}s] {ev}", t.time_ms as f64 / 1000.0);
                    if !t.exited.is_empty() {
                        print!("  exit {}", t.exited.join(","));
                    }
                    if !t.entered.is_empty() {
                        print!("  enter {}", t.entered.join(","));
                    }
                    println!();
                    for a in &t.actions {
                        match a {
                            super::trace::Effect::Say { text } => {
                                println!("             say: {text}")
                            }
                            super::trace::Effect::Log { label, value } => println!(
                                "             log{}: {value}",
                                label.as_ref().map(|l| format!(" {l}")).unwrap_or_default()
                            ),
                            super::trace::Effect::StartSkill { invoke_id, skill, args } => {
                                println!("             start {skill} as {invoke_id} {args}")
                            }
                            super::trace::Effect::CancelSkill { invoke_id } => {
                                println!("             cancel {invoke_id}")
                            }
                            super::trace::Effect::Error { message } => {
                                println!("             error: {message}")
                            }
                            super::trace::Effect::Send { event, target: Some(t), .. } => {
                                println!("             send {event} to {t}")
                            }
                            _ => {}
                        }
                    }
                }
            }
            if json {
                #[derive(serde::Serialize)]
                struct Summary<'a> {
                    #[serde(rename = "final")]
                    final_state: Option<&'a str>,
                    outcome: Option<super::model::Outcome>,
                    configuration: &'a [String],
                    macrosteps: u64,
                }
                let summary = Summary {
                    final_state: out.final_state.as_deref(),
                    outcome: out.outcome,
                    configuration: &out.configuration,
                    macrosteps: out.macrosteps,
                };
                println!("{}", serde_json::to_string(&summary)?);
            } else {
                match (&out.final_state, out.outcome) {
                    (Some(f), Some(o)) => println!("final: {f} ({})", o.as_str()),
                    _ => println!("final: (none)"),
                }
                println!("configuration: {}", out.configuration.join(" "));
                println!(
                    "macrosteps: {}  simulated time: {:.3}s",
                    out.macrosteps,
                    out.time_ms as f64 / 1000.0
                );
            }
            // 0 only for a success final state; a failure final state or none reached is 1.
            Ok(if out.outcome == Some(super::model::Outcome::Success) { 0 } else { 1 })
        }
        Command::Skills { names, skills } => {
            let mut cat = match catalogue_with(skills.as_deref(), false) {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("{e}");
                    return Ok(1);
                }
            };
            for n in &names {
                if !cat.skills.contains_key(n) {
                    let hint = super::diagnostic::nearest(n, cat.skills.keys().map(String::as_str));
                    eprintln!(
                        "error: no skill `{n}`{}; this build serves {}",
                        hint.map(|h| format!(" (did you mean `{h}`?)")).unwrap_or_default(),
                        cat.skills.keys().cloned().collect::<Vec<_>>().join(", ")
                    );
                    return Ok(1);
                }
            }
            if !names.is_empty() {
                cat.skills.retain(|k, _| names.contains(k));
            }
            print!("{}", cat.to_yaml());
            Ok(0)
        }
        Command::Render { file, format, output } => {
            let loaded = match load_file(&file, None) {
                Ok(l) => l,
                Err(e) => {
                    eprintln!("{e}");
                    return Ok(2);
                }
            };
            let text = match format {
                RenderFormat::Dot => super::render::to_dot(&loaded.chart),
                RenderFormat::Mermaid => super::render::to_mermaid(&loaded.chart),
                RenderFormat::Svg => match super::render::to_svg(&loaded.chart) {
                    Ok(s) => s,
                    Err(e) => {
                        eprintln!("error: {e}");
                        return Ok(1);
                    }
                },
            };
            match output {
                Some(p) => std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?,
                None => print!("{text}"),
            }
            Ok(0)
        }
        Command::Schema => {
            print!("{}", super::schema::CHART_SCHEMA);
            Ok(0)
        }
        Command::Bench { json, events, repeats } => {
            let r = super::bench::run_bench(events, repeats);
            if json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!("build: {}  events per shape: {}", r.build, r.events_per_shape);
                println!("{:<10} {:>16} {:>16}", "shape", "ambidex tr/s", "statig tr/s");
                println!(
                    "{:<10} {:>16.0} {:>16.0}",
                    "flat", r.flat_transitions_per_s, r.statig_flat_transitions_per_s
                );
                println!(
                    "{:<10} {:>16.0} {:>16.0}",
                    "nested", r.nested_transitions_per_s, r.statig_nested_transitions_per_s
                );
                println!(
                    "{:<10} {:>16.0} {:>16.0}",
                    "parallel", r.parallel_transitions_per_s, r.statig_parallel_transitions_per_s
                );
            }
            Ok(0)
        }
        Command::Import { file, output } => {
            let loaded = match load_file(&file, None) {
                Ok(l) => l,
                Err(e) => {
                    eprintln!("{e}");
                    return Ok(2);
                }
            };
            std::fs::write(&output, super::yaml_writer::to_yaml(&loaded.chart))
                .with_context(|| format!("writing {}", output.display()))?;
            Ok(0)
        }
        Command::Export { file, output } => {
            let loaded = match load_file(&file, None) {
                Ok(l) => l,
                Err(e) => {
                    eprintln!("{e}");
                    return Ok(2);
                }
            };
            std::fs::write(&output, super::scxml::export(&loaded.chart))
                .with_context(|| format!("writing {}", output.display()))?;
            Ok(0)
        }
    }
}

/// Warnings for invoked skills that the script gives no rule: they complete `done` with no
/// data, so what a transition on their `done.invoke.ID` reads of `event.data` is not there.
fn unscripted_reads(
    chart: &super::model::Chart,
    script: &Script,
    cat: &super::skill_catalogue::SkillCatalogue,
    file: &str,
) -> Vec<String> {
    let mut out = Vec::new();
    for inv in chart.states.iter().flat_map(|s| &s.invokes) {
        if script.skills.contains_key(&inv.skill) {
            continue;
        }
        let done = format!("done.invoke.{}", inv.id);
        let reads = chart.transitions().filter(|(_, t)| t.events.contains(&done)).any(|(_, t)| {
            let mut exprs: Vec<(&super::expr::Expr, &str)> = t.guard.iter().map(|g| (g, "guard")).collect();
            super::checker::collect_exprs(&t.actions, &mut exprs, &mut Vec::new());
            exprs.iter().any(|(e, _)| e.variables().iter().any(|v| v.starts_with("event.data")))
        });
        let has_result =
            cat.skills.get(&inv.skill).and_then(|s| s.result.as_ref()).is_some_and(|r| !r.is_empty());
        if reads && has_result {
            out.push(format!(
                "{file}: warning: no `skill {}` line: invoke `{}` completes `done` with no result, and what its `{done}` transitions read of `event.data` will not be there",
                inv.skill, inv.id
            ));
        }
    }
    out
}
