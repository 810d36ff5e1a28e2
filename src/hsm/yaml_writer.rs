//! Chart model → YAML text (used by `ambidex chart import`). States are block mappings;
//! transitions, actions and values are written in JSON flow style, which is valid YAML.
//! Mappings whose order is document order (states, `on`, `after`, `data`) are kept in
//! ordered vectors ([`Y::Map`]), so nothing depends on serde_json's map ordering; the loader
//! does not depend on key order inside transitions and actions.

use super::duration::format_duration_ms;
use super::model::*;
use serde_json::{json, Map, Value};

/// A YAML node to write: an ordered block mapping, or a value written in flow style.
enum Y {
    Map(Vec<(String, Y)>),
    Flow(Value),
}

fn put(m: &mut Vec<(String, Y)>, k: &str, v: Value) {
    m.push((k.to_string(), Y::Flow(v)));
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
        Some((_, Y::Map(_))) => {}
        None => put(m, &key, v),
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
    let mut on = Vec::new();
    let mut after = Vec::new();
    let mut always = Vec::new();
    for t in &st.transitions {
        if let Some(ms) = t.after_ms {
            push_grouped(&mut after, format_duration_ms(ms), transition(t));
        } else if t.events.is_empty() {
            always.push(transition(t));
        } else {
            push_grouped(&mut on, t.events.join(" "), transition(t));
        }
    }
    if !on.is_empty() {
        m.push(("on".into(), Y::Map(on)));
    }
    if !always.is_empty() {
        put(&mut m, "always", if always.len() == 1 { always.remove(0) } else { Value::Array(always) });
    }
    if !after.is_empty() {
        m.push(("after".into(), Y::Map(after)));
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
                Value::Object(im)
            })
            .collect();
        let v = if list.len() == 1 { list.remove(0) } else { Value::Array(list) };
        put(&mut m, "invoke", v);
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
            Y::Flow(Value::Null) => out.push_str(&format!("{pad}{}:\n", key(k))),
            Y::Flow(v) => {
                out.push_str(&format!("{pad}{}: {}\n", key(k), serde_json::to_string(v).unwrap_or_default()))
            }
        }
    }
}
