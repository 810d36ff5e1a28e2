//! Chart model → YAML text (used by `ambidex chart import`), written as a person would: block
//! mappings and lists, with short values (a target, `{ target: b, guard: "n > 2" }`) on one
//! line in YAML flow style, plain scalars where YAML reads them back as the same string, and
//! the shorthands `on_done`, `on_error` and `after` where they apply.
//! Mappings whose order is document order (states, `on`, `after`, `data`) are kept in
//! ordered vectors ([`Y::Map`]), so nothing depends on serde_json's map ordering; the loader
//! does not depend on key order inside transitions and actions.

use super::duration::format_duration_ms;
use super::model::*;
use serde_json::{json, Map, Value};

/// A YAML node to write: an ordered block mapping, a block list, or a value on one line.
enum Y {
    Map(Vec<(String, Y)>),
    Seq(Vec<Y>),
    Flow(Value),
}

/// Values longer than this on one line are written as block mappings and lists.
const FLOW_WIDTH: usize = 72;

fn put(m: &mut Vec<(String, Y)>, k: &str, v: Value) {
    m.push((k.to_string(), block(v)));
}

/// A value on one line when it is short, else as blocks (recursively).
fn block(v: Value) -> Y {
    if flow(&v, false).len() <= FLOW_WIDTH {
        return Y::Flow(v);
    }
    match v {
        Value::Object(m) => Y::Map(m.into_iter().map(|(k, v)| (k, block(v))).collect()),
        Value::Array(a) => Y::Seq(a.into_iter().map(block).collect()),
        v => Y::Flow(v),
    }
}

/// YAML flow style: `{ target: b, guard: "n > 2" }`, `[a, b]`, plain scalars where safe.
fn flow(v: &Value, in_flow: bool) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(_) | Value::Number(_) => v.to_string(),
        Value::String(s) => scalar(s, in_flow),
        Value::Array(a) if a.is_empty() => "[]".into(),
        Value::Array(a) => format!("[{}]", a.iter().map(|x| flow(x, true)).collect::<Vec<_>>().join(", ")),
        Value::Object(m) if m.is_empty() => "{}".into(),
        Value::Object(m) => format!(
            "{{ {} }}",
            m.iter().map(|(k, x)| format!("{}: {}", key(k), flow(x, true))).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// A string as a plain scalar where the loader reads it back as the same string, else quoted.
fn scalar(s: &str, in_flow: bool) -> String {
    let reads_back = matches!(super::yaml_tree::plain_scalar_json(s), Value::String(ref x) if x == s);
    let plain = !s.is_empty()
        && reads_back
        && s.trim() == s
        && !s.starts_with(|c: char| "-?:,[]{}#&*!|>'\"%@`=".contains(c))
        && !s.contains(": ")
        && !s.contains(" #")
        && !s.ends_with(':')
        && !s.chars().any(|c| c.is_control())
        && !(in_flow && s.contains(|c: char| ",[]{}".contains(c)))
        && !["yes", "no", "on", "off", "y", "n"].contains(&s.to_ascii_lowercase().as_str());
    if plain {
        s.to_string()
    } else {
        serde_json::to_string(s).unwrap_or_default()
    }
}

pub fn to_yaml(c: &Chart) -> String {
    let mut root = Vec::new();
    put(&mut root, "statechart", json!(c.name));
    put(&mut root, "version", json!(1));
    if let Some(d) = &c.description {
        put(&mut root, "description", json!(d));
    }
    if !c.initial.is_empty() {
        put(&mut root, "initial", targets(&c.initial));
    }
    if !c.data.is_empty() {
        root.push((
            "data".into(),
            Y::Map(c.data.iter().map(|d| (d.name.clone(), Y::Flow(d.value.clone()))).collect()),
        ));
    }
    root.push(("states".into(), children(c, ROOT)));
    let mut out = String::new();
    emit(&root, 0, &mut out);
    out
}

fn targets(t: &[Target]) -> Value {
    json!(t.iter().map(|x| x.name.as_str()).collect::<Vec<_>>().join(" "))
}

/// An expression written so that the loader reads it back as the same expression.
fn expr_text(v: &ValueSpec) -> Value {
    match v {
        ValueSpec::Expr(e) => json!(e.source),
        ValueSpec::Literal(Value::String(s)) => {
            json!(format!("{}", serde_json::to_string(s).unwrap_or_default()))
        }
        ValueSpec::Literal(l) => l.clone(),
    }
}

pub fn actions(a: &[Action]) -> Value {
    Value::Array(a.iter().map(action).collect())
}

fn action(a: &Action) -> Value {
    match &a.kind {
        ActionKind::Raise { event } => json!({ "raise": event }),
        ActionKind::Say { text } => json!({ "say": text }),
        ActionKind::Cancel { id } => json!({ "cancel": id }),
        ActionKind::Assign { location, value } => {
            json!({ "assign": { location.clone(): expr_text(value) } })
        }
        ActionKind::Log { label, value } => {
            let mut m = Map::new();
            if let Some(l) = label {
                m.insert("label".into(), json!(l));
            }
            match value {
                ValueSpec::Literal(Value::Null) => {}
                v => {
                    m.insert("expr".into(), expr_text(v));
                }
            }
            json!({ "log": m })
        }
        ActionKind::If { branches, otherwise } => {
            let mut m = Map::new();
            if let Some((c, body)) = branches.first() {
                m.insert("if".into(), json!(c.source));
                m.insert("then".into(), actions(body));
            }
            if branches.len() > 1 {
                m.insert(
                    "elif".into(),
                    Value::Array(
                        branches[1..]
                            .iter()
                            .map(|(c, b)| json!({ "if": c.source, "then": actions(b) }))
                            .collect(),
                    ),
                );
            }
            if !otherwise.is_empty() {
                m.insert("else".into(), actions(otherwise));
            }
            Value::Object(m)
        }
        ActionKind::Send { event, target, delay, id, data } => {
            let mut m = Map::new();
            m.insert("event".into(), json!(event));
            if let Some(t) = target {
                m.insert("target".into(), json!(t));
            }
            match delay {
                Some(Delay::Ms(ms)) => {
                    m.insert("delay".into(), json!(format_duration_ms(*ms)));
                }
                Some(Delay::Expr(e)) => {
                    m.insert("delayexpr".into(), json!(e.source));
                }
                None => {}
            }
            if let Some(i) = id {
                m.insert("id".into(), json!(i));
            }
            if !data.is_empty() {
                m.insert(
                    "data".into(),
                    Value::Object(data.iter().map(|(k, v)| (k.clone(), expr_text(v))).collect()),
                );
            }
            json!({ "send": m })
        }
    }
}

fn transition(t: &Transition) -> Value {
    if t.guard.is_none() && t.actions.is_empty() && !t.internal {
        if t.targets.is_empty() {
            return Value::Null;
        }
        return targets(&t.targets);
    }
    let mut m = Map::new();
    if !t.targets.is_empty() {
        m.insert("target".into(), targets(&t.targets));
    }
    if let Some(g) = &t.guard {
        m.insert("guard".into(), json!(g.source));
    }
    if !t.actions.is_empty() {
        m.insert("actions".into(), actions(&t.actions));
    }
    if t.internal {
        m.insert("type".into(), json!("internal"));
    }
    Value::Object(m)
}

/// SCXML's event descriptor match: `*`, the name itself, or a prefix of it by whole tokens
/// (`done`, `done.invoke`, `done.*`).
fn descriptor_matches(descriptor: &str, name: &str) -> bool {
    let d = descriptor.trim_end_matches(".*");
    descriptor == "*" || name == d || name.starts_with(&format!("{d}."))
}

/// A grouped transition value, laid out once its group is complete.
fn reflow(y: Y) -> Y {
    match y {
        Y::Flow(v) => block(v),
        y => y,
    }
}

fn children(c: &Chart, s: StateIdx) -> Y {
    Y::Map(c.states[s].children.iter().map(|&ch| (c.states[ch].id.clone(), state(c, ch))).collect())
}

/// Transitions of one event (or delay) in document order: one value, or a list of them.
fn push_grouped(m: &mut Vec<(String, Y)>, key: String, v: Value) {
    match m.iter_mut().find(|(k, _)| *k == key) {
        // A single transition is never an array, so an array here is a group already.
        Some((_, Y::Flow(Value::Array(list)))) => list.push(v),
        Some((_, Y::Flow(existing))) => {
            let first = existing.take();
            *existing = Value::Array(vec![first, v]);
        }
        Some((_, Y::Map(_) | Y::Seq(_))) => {}
        None => m.push((key, Y::Flow(v))),
    }
}

fn state(c: &Chart, s: StateIdx) -> Y {
    let st = &c.states[s];
    let mut m: Vec<(String, Y)> = Vec::new();
    if let Some(d) = &st.description {
        put(&mut m, "description", json!(d));
    }
    match st.kind {
        StateKind::History(h) => {
            put(&mut m, "history", json!(if h == HistoryKind::Deep { "deep" } else { "shallow" }));
            if let Some(t) = st.transitions.first() {
                if !t.targets.is_empty() {
                    put(&mut m, "target", targets(&t.targets));
                }
                if !t.actions.is_empty() {
                    put(&mut m, "actions", actions(&t.actions));
                }
            }
            return Y::Map(m);
        }
        StateKind::Parallel => put(&mut m, "parallel", json!(true)),
        StateKind::Final => match st.outcome {
            Some(o) => put(&mut m, "final", json!(o.as_str())),
            None => put(&mut m, "final", json!(true)),
        },
        StateKind::Normal => {}
    }
    if !st.initial.is_empty() {
        put(&mut m, "initial", targets(&st.initial));
    }
    if !st.entry.is_empty() {
        put(&mut m, "entry", actions(&st.entry));
    }
    if !st.exit.is_empty() {
        put(&mut m, "exit", actions(&st.exit));
    }
    if !st.invokes.is_empty() {
        let mut list: Vec<Value> = st
            .invokes
            .iter()
            .map(|i| {
                let mut im = Map::new();
                im.insert("id".into(), json!(i.id));
                im.insert("skill".into(), json!(i.skill));
                if !i.with.is_empty() {
                    let with = i.with.iter().map(|(k, _, v)| {
                        (
                            k.clone(),
                            match v {
                                ValueSpec::Literal(l) => l.clone(),
                                ValueSpec::Expr(e) => json!(format!("={}", e.source)),
                            },
                        )
                    });
                    im.insert("with".into(), Value::Object(with.collect()));
                }
                if let Some(t) = i.timeout_ms {
                    im.insert("timeout".into(), json!(format_duration_ms(t)));
                }
                if let Some(n) = &i.node {
                    im.insert("node".into(), json!(n));
                }
                Value::Object(im)
            })
            .collect();
        let v = if list.len() == 1 { list.remove(0) } else { Value::Array(list) };
        put(&mut m, "invoke", v);
    }
    let mut on = Vec::new();
    let mut after = Vec::new();
    let mut always = Vec::new();
    // `on_done` / `on_error`: the completion of a state's one invoke.
    let mut done = Vec::new();
    let mut failed = Vec::new();
    // The shorthand puts the completion's transitions after the others (as the loader reads
    // them), so it is used only when no other transition of the state takes the same event.
    let sole = match st.invokes.as_slice() {
        [one] => {
            let takes = |name: &str| {
                st.transitions
                    .iter()
                    .filter(|t| t.events.len() != 1 || t.events[0] != name)
                    .any(|t| t.events.iter().any(|d| descriptor_matches(d, name)))
            };
            let id = one.id.as_str();
            Some((id, !takes(&format!("done.invoke.{id}")), !takes(&format!("error.invoke.{id}"))))
        }
        _ => None,
    };
    for t in &st.transitions {
        let completion = |prefix: &str| match (sole, t.events.as_slice()) {
            (Some((id, done_ok, error_ok)), [e]) => {
                let ok = if prefix == "done.invoke." { done_ok } else { error_ok };
                ok && t.after_ms.is_none() && e.strip_prefix(prefix) == Some(id)
            }
            _ => false,
        };
        if completion("done.invoke.") {
            done.push(transition(t));
        } else if completion("error.invoke.") {
            failed.push(transition(t));
        } else if let Some(ms) = t.after_ms {
            push_grouped(&mut after, format_duration_ms(ms), transition(t));
        } else if t.events.is_empty() {
            always.push(transition(t));
        } else {
            push_grouped(&mut on, t.events.join(" "), transition(t));
        }
    }
    let one_or_list = |mut v: Vec<Value>| if v.len() == 1 { v.remove(0) } else { Value::Array(v) };
    if !done.is_empty() {
        put(&mut m, "on_done", one_or_list(done));
    }
    if !failed.is_empty() {
        put(&mut m, "on_error", one_or_list(failed));
    }
    if !on.is_empty() {
        m.push(("on".into(), Y::Map(on.into_iter().map(|(k, y)| (k, reflow(y))).collect())));
    }
    if !always.is_empty() {
        put(&mut m, "always", if always.len() == 1 { always.remove(0) } else { Value::Array(always) });
    }
    if !after.is_empty() {
        m.push(("after".into(), Y::Map(after.into_iter().map(|(k, y)| (k, reflow(y))).collect())));
    }
    if !st.children.is_empty() {
        m.push(("states".into(), children(c, s)));
    }
    Y::Map(m)
}

fn key(k: &str) -> String {
    let plain = !k.is_empty()
        && k.chars().all(|c| c.is_ascii_alphanumeric() || "_.-".contains(c))
        && !k.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '.')
        && !["true", "false", "null", "yes", "no", "on", "off", "y", "n", "True", "False"].contains(&k);
    if plain {
        k.to_string()
    } else {
        serde_json::to_string(k).unwrap_or_default()
    }
}

fn emit(m: &[(String, Y)], indent: usize, out: &mut String) {
    let pad = " ".repeat(indent);
    for (k, y) in m {
        match y {
            Y::Map(inner) if inner.is_empty() => out.push_str(&format!("{pad}{}: {{}}\n", key(k))),
            Y::Map(inner) => {
                out.push_str(&format!("{pad}{}:\n", key(k)));
                emit(inner, indent + 2, out);
            }
            Y::Seq(items) => {
                out.push_str(&format!("{pad}{}:\n", key(k)));
                emit_seq(items, indent + 2, out);
            }
            Y::Flow(Value::Null) => out.push_str(&format!("{pad}{}:\n", key(k))),
            Y::Flow(v) => out.push_str(&format!("{pad}{}: {}\n", key(k), flow(v, false))),
        }
    }
}

/// A block list: `- value`, or `- key: ...` with the rest of the mapping under it.
fn emit_seq(items: &[Y], indent: usize, out: &mut String) {
    let pad = " ".repeat(indent);
    for y in items {
        match y {
            Y::Map(inner) if !inner.is_empty() => {
                let mut first = String::new();
                emit(&inner[..1], indent + 2, &mut first);
                out.push_str(&format!("{pad}- {}", first.trim_start()));
                emit(&inner[1..], indent + 2, out);
            }
            Y::Map(_) => out.push_str(&format!("{pad}- {{}}\n")),
            Y::Seq(inner) => {
                out.push_str(&format!("{pad}-\n"));
                emit_seq(inner, indent + 2, out);
            }
            Y::Flow(v) => out.push_str(&format!("{pad}- {}\n", flow(v, false))),
        }
    }
}
