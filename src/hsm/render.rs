//! Pictures of a chart: Graphviz dot (nested states as clusters, parallel regions dashed),
//! Mermaid `stateDiagram-v2`, and SVG through the `dot` program when it is installed.
//!
//! A state's box shows what it does, under its id: the skills it invokes (`⚙ hand.grasp
//! {prototype: power}`), its entry and exit actions (`entry / say "…"`); every compound state
//! has its initial arrow, from a dot inside it; a final state says its outcome.

use super::model::*;
use std::fmt::Write;

fn label(t: &Transition) -> String {
    let mut s = match t.after_ms {
        Some(ms) => format!("after {}", super::duration::format_duration_ms(ms)),
        None if t.events.is_empty() => String::new(),
        None => t.events.join(" "),
    };
    if let Some(g) = &t.guard {
        if !s.is_empty() {
            s.push(' ');
        }
        let _ = write!(s, "[{}]", g.source);
    }
    s
}

/// At most `n` characters of `s`, with `…` when cut.
fn clip(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        format!("{}…", s.chars().take(n - 1).collect::<String>())
    }
}

fn value_text(v: &ValueSpec) -> String {
    match v {
        ValueSpec::Literal(serde_json::Value::String(s)) => s.clone(),
        ValueSpec::Literal(l) => l.to_string(),
        ValueSpec::Expr(e) => e.source.clone(),
    }
}

fn action_text(a: &Action) -> String {
    match &a.kind {
        ActionKind::Raise { event } => format!("raise {event}"),
        ActionKind::Send { event, target, .. } => match target {
            Some(t) => format!("send {event} to {t}"),
            None => format!("send {event}"),
        },
        ActionKind::Cancel { id } => format!("cancel {id}"),
        ActionKind::Assign { location, value } => format!("{location} = {}", value_text(value)),
        ActionKind::Log { label, value } => match label {
            Some(l) => format!("log {l}: {}", value_text(value)),
            None => format!("log {}", value_text(value)),
        },
        ActionKind::If { branches, .. } => {
            format!("if {} …", branches.first().map(|(c, _)| c.source.as_str()).unwrap_or(""))
        }
        ActionKind::Say { text } => format!("say \"{text}\""),
    }
}

/// What a state does, one line each: invoked skills, entry and exit actions, its outcome.
pub fn state_lines(st: &State) -> Vec<String> {
    let mut out = Vec::new();
    for inv in &st.invokes {
        let with: Vec<String> = inv.with.iter().map(|(k, _, v)| format!("{k}: {}", value_text(v))).collect();
        let args = if with.is_empty() { String::new() } else { format!("{{{}}}", with.join(", ")) };
        let one_line = format!("⚙ {} {args}", inv.skill);
        if args.is_empty() || one_line.chars().count() <= 56 {
            out.push(one_line.trim_end().to_string());
        } else {
            out.push(format!("⚙ {}", inv.skill));
            out.push(clip(&format!("    {args}"), 64));
        }
    }
    for a in &st.entry {
        out.push(clip(&format!("entry / {}", action_text(a)), 48));
    }
    for a in &st.exit {
        out.push(clip(&format!("exit / {}", action_text(a)), 48));
    }
    if st.kind == StateKind::Final {
        if let Some(o) = st.outcome {
            out.push(format!("({})", o.as_str()));
        }
    }
    out
}

/// A dot label: the id centred, then the state's lines left-aligned.
fn dot_label(st: &State) -> String {
    let mut l = esc(&st.id);
    let lines = state_lines(st);
    if !lines.is_empty() {
        l.push_str("\\n");
        for line in lines {
            l.push_str(&esc(&line));
            l.push_str("\\l");
        }
    }
    l
}

fn esc(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

fn node_name(c: &Chart, s: StateIdx) -> String {
    format!("\"s_{}\"", esc(&c.states[s].id))
}

/// Graphviz dot. Compound states are clusters; edges into a cluster end at its anchor point.
pub fn to_dot(c: &Chart) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "digraph \"{}\" {{\n  compound=true; rankdir=LR; fontname=Helvetica; node [shape=box, style=rounded, fontname=Helvetica]; edge [fontname=Helvetica, fontsize=10];", esc(&c.name));
    let _ = writeln!(o, "  \"__start\" [shape=point, width=0.15];");
    fn emit(c: &Chart, s: StateIdx, depth: usize, o: &mut String) {
        let st = &c.states[s];
        let pad = "  ".repeat(depth + 1);
        if st.children.is_empty() {
            let shape = match st.kind {
                StateKind::Final => {
                    let failure = st.outcome == Some(Outcome::Failure);
                    // A double-bordered box: a circle grows with its label.
                    format!(
                        "peripheries=2, style=\"rounded{}\", label=\"{}\"{}",
                        if failure { ",bold" } else { "" },
                        dot_label(st),
                        if failure { ", color=firebrick" } else { "" }
                    )
                }
                StateKind::History(HistoryKind::Shallow) => {
                    "shape=circle, style=\"\", label=\"H\"".to_string()
                }
                StateKind::History(HistoryKind::Deep) => "shape=circle, style=\"\", label=\"H*\"".to_string(),
                _ => format!("label=\"{}\"", dot_label(st)),
            };
            let _ = writeln!(o, "{pad}{} [{shape}];", node_name(c, s));
            return;
        }
        let par = st.kind == StateKind::Parallel;
        let _ = writeln!(o, "{pad}subgraph \"cluster_{}\" {{", esc(&st.id));
        let mut title = st.clone();
        title.id = format!("{}{}", st.id, if par { " (parallel)" } else { "" });
        let _ = writeln!(
            o,
            "{pad}  label=\"{}\"; labeljust=l; style={};",
            dot_label(&title),
            if par { "dashed" } else { "rounded" }
        );
        let _ = writeln!(o, "{pad}  {} [shape=point, style=invis, width=0];", node_name(c, s));
        if !par {
            // The initial arrow of a compound state: from a dot inside it to its initial child.
            let _ = writeln!(o, "{pad}  \"__init_{}\" [shape=point, width=0.1];", esc(&st.id));
        }
        for &ch in &st.children {
            emit(c, ch, depth + 1, o);
        }
        let _ = writeln!(o, "{pad}}}");
    }
    for &ch in &c.states[ROOT].children {
        emit(c, ch, 0, &mut o);
    }
    let edge = |o: &mut String, from: StateIdx, to: StateIdx, lbl: &str, style: &str| {
        let mut attrs = vec![format!("label=\"{}\"", esc(lbl))];
        if !c.states[from].children.is_empty() {
            attrs.push(format!("ltail=\"cluster_{}\"", esc(&c.states[from].id)));
        }
        if !c.states[to].children.is_empty() {
            attrs.push(format!("lhead=\"cluster_{}\"", esc(&c.states[to].id)));
        }
        if !style.is_empty() {
            attrs.push(style.to_string());
        }
        let _ = writeln!(o, "  {} -> {} [{}];", node_name(c, from), node_name(c, to), attrs.join(", "));
    };
    let first = c
        .initial
        .first()
        .and_then(|t| c.index_of(&t.name))
        .or_else(|| c.states[ROOT].children.first().copied());
    if let Some(f) = first {
        let lhead = if c.states[f].children.is_empty() {
            String::new()
        } else {
            format!(" [lhead=\"cluster_{}\"]", esc(&c.states[f].id))
        };
        let _ = writeln!(o, "  \"__start\" -> {}{lhead};", node_name(c, f));
    }
    for (i, st) in c.states.iter().enumerate().skip(1) {
        if st.children.is_empty() || st.kind == StateKind::Parallel {
            continue;
        }
        let init = st.initial.first().and_then(|t| c.index_of(&t.name)).or_else(|| {
            st.children.iter().copied().find(|&x| !matches!(c.states[x].kind, StateKind::History(_)))
        });
        if let Some(to) = init {
            let lhead = if c.states[to].children.is_empty() {
                String::new()
            } else {
                format!(" [lhead=\"cluster_{}\"]", esc(&c.states[to].id))
            };
            let _ = writeln!(o, "  \"__init_{}\" -> {}{lhead};", esc(&c.states[i].id), node_name(c, to));
        }
    }
    for (s, t) in c.transitions() {
        if s == ROOT {
            continue;
        }
        let style = if matches!(c.states[s].kind, StateKind::History(_)) { "style=dashed" } else { "" };
        if t.targets.is_empty() {
            edge(&mut o, s, s, &format!("{} (targetless)", label(t)), "style=dotted");
        }
        for tg in &t.targets {
            if let Some(ti) = c.index_of(&tg.name) {
                edge(&mut o, s, ti, &label(t), style);
            }
        }
    }
    o.push_str("}\n");
    o
}

fn mid(id: &str) -> String {
    id.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect()
}

/// Mermaid stateDiagram-v2; parallel regions are separated by `--`.
pub fn to_mermaid(c: &Chart) -> String {
    let mut o = String::from("stateDiagram-v2\n");
    fn emit(c: &Chart, parent: StateIdx, depth: usize, o: &mut String) {
        let pad = "  ".repeat(depth + 1);
        let st = &c.states[parent];
        let regions: Vec<StateIdx> = st.children.clone();
        let init = if parent == ROOT {
            c.initial.first().and_then(|t| c.index_of(&t.name))
        } else {
            st.initial.first().and_then(|t| c.index_of(&t.name))
        }
        .or_else(|| regions.iter().copied().find(|&x| !matches!(c.states[x].kind, StateKind::History(_))));
        if st.kind != StateKind::Parallel {
            if let Some(i) = init {
                let _ = writeln!(o, "{pad}[*] --> {}", mid(&c.states[i].id));
            }
        }
        for (k, &ch) in regions.iter().enumerate() {
            let cs = &c.states[ch];
            if st.kind == StateKind::Parallel && k > 0 {
                let _ = writeln!(o, "{pad}--");
            }
            match cs.kind {
                StateKind::History(h) => {
                    let _ = writeln!(
                        o,
                        "{pad}state \"{}\" as {}",
                        if h == HistoryKind::Deep { "H*" } else { "H" },
                        mid(&cs.id)
                    );
                }
                // Declared inside its parent's block so Mermaid nests it there.
                _ if cs.children.is_empty() && parent != ROOT => {
                    let _ = writeln!(o, "{pad}{}", mid(&cs.id));
                }
                _ if cs.children.is_empty() => {}
                _ if !cs.children.is_empty() => {
                    let _ = writeln!(o, "{pad}state {} {{", mid(&cs.id));
                    emit(c, ch, depth + 1, o);
                    let _ = writeln!(o, "{pad}}}");
                }
                _ => {}
            }
            if cs.kind == StateKind::Final {
                let _ = writeln!(o, "{pad}{} --> [*]", mid(&cs.id));
            }
        }
    }
    emit(c, ROOT, 0, &mut o);
    for st in c.states.iter().skip(1) {
        // Mermaid shows descriptions on simple states only.
        if matches!(st.kind, StateKind::History(_)) || !st.children.is_empty() {
            continue;
        }
        for line in state_lines(st) {
            let _ = writeln!(o, "  {} : {}", mid(&st.id), line.replace(':', "#58;"));
        }
    }
    for (s, t) in c.transitions() {
        let lbl = label(t);
        let tail = if lbl.is_empty() { String::new() } else { format!(" : {}", lbl.replace(':', "#58;")) };
        let from = mid(&c.states[s].id);
        if t.targets.is_empty() {
            let _ = writeln!(o, "  {from} --> {from}{tail}");
        }
        for tg in &t.targets {
            let _ = writeln!(o, "  {from} --> {}{tail}", mid(&tg.name));
        }
    }
    o
}

/// SVG via Graphviz `dot -Tsvg`.
pub fn to_svg(c: &Chart) -> Result<String, String> {
    use std::io::Write as _;
    use std::process::{Command, Stdio};
    let mut child = Command::new("dot")
        .arg("-Tsvg")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run Graphviz `dot` ({e}); install it with `apt-get install graphviz`, or use --format dot"))?;
    child
        .stdin
        .take()
        .ok_or("no stdin for dot")?
        .write_all(to_dot(c).as_bytes())
        .map_err(|e| e.to_string())?;
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(format!("dot failed: {}", String::from_utf8_lossy(&out.stderr)));
    }
    String::from_utf8(out.stdout).map_err(|e| e.to_string())
}
