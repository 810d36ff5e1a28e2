//! YAML → chart model. Shape errors (wrong kinds of node, unknown keys, bad durations,
//! expression syntax) are reported here with the node's position; name resolution and the
//! semantic rules are the checker's.

use super::diagnostic::{nearest, Diagnostics, Pos};
use super::duration::parse_duration_ms;
use super::expr::Expr;
use super::model::*;
use super::yaml_tree::{parse_yaml, YKind, YNode};

const ROOT_KEYS: &[&str] = &["statechart", "version", "description", "initial", "data", "states"];
const STATE_KEYS: &[&str] = &[
    "description",
    "initial",
    "states",
    "parallel",
    "final",
    "history",
    "entry",
    "exit",
    "on",
    "always",
    "after",
    "invoke",
    "on_done",
    "on_error",
];
const HISTORY_KEYS: &[&str] = &["history", "target", "actions", "description"];
const TRANSITION_KEYS: &[&str] = &["target", "guard", "actions", "type"];
const INVOKE_KEYS: &[&str] = &["id", "skill", "with", "timeout", "node"];
const ACTION_KEYS: &[&str] = &["raise", "send", "cancel", "assign", "log", "say", "if"];
const SEND_KEYS: &[&str] = &["event", "target", "delay", "delayexpr", "id", "data"];

/// Parses YAML chart text. The chart is returned whenever the YAML itself parsed, even with
/// errors, so that the checker can report more; callers must look at the diagnostics.
pub fn load_yaml_str(text: &str, file: &str, d: &mut Diagnostics) -> Option<Chart> {
    let root = match parse_yaml(text) {
        Ok(r) => r,
        Err(e) => {
            d.error(e.pos, format!("YAML syntax: {}", e.message));
            return None;
        }
    };
    let mut l = Loader {
        d,
        chart: Chart {
            name: String::new(),
            description: None,
            file: file.to_string(),
            initial: Vec::new(),
            data: Vec::new(),
            states: vec![State::new("", root.pos, None, StateKind::Normal)],
        },
    };
    l.root(&root);
    Some(l.chart)
}

/// Whether `s` can name a data variable.
pub fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch.is_ascii_alphabetic() || ch == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

struct Loader<'a> {
    d: &'a mut Diagnostics,
    chart: Chart,
}

impl Loader<'_> {
    fn map<'n>(&mut self, n: &'n YNode, what: &str) -> Option<&'n [(YNode, YNode)]> {
        match n.as_map() {
            Some(m) => Some(m),
            None => {
                self.d.error(n.pos, format!("{what} must be a mapping, found {}", n.kind_name()));
                None
            }
        }
    }

    fn key<'n>(&mut self, k: &'n YNode) -> Option<&'n str> {
        match &k.kind {
            YKind::Scalar { text, .. } => Some(text),
            _ => {
                self.d.error(k.pos, "mapping keys must be plain names");
                None
            }
        }
    }

    fn unknown_key(&mut self, k: &YNode, allowed: &[&str], what: &str) {
        let name = k.as_str().unwrap_or_default();
        self.d.error_hint(
            k.pos,
            format!("unknown key `{name}` in {what}"),
            nearest(name, allowed.iter().copied()),
        );
    }

    fn string(&mut self, n: &YNode, what: &str) -> Option<String> {
        match &n.kind {
            YKind::Scalar { text, .. } if !n.is_null() => Some(text.clone()),
            _ => {
                self.d.error(n.pos, format!("{what} must be a text, found {}", n.kind_name()));
                None
            }
        }
    }

    fn duration(&mut self, n: &YNode, what: &str) -> Option<u64> {
        let s = self.string(n, what)?;
        match parse_duration_ms(&s) {
            Ok(v) => Some(v),
            Err(e) => {
                self.d.error(n.pos, format!("{what}: {e}"));
                None
            }
        }
    }

    fn expr(&mut self, n: &YNode, what: &str) -> Option<Expr> {
        let src = match &n.kind {
            YKind::Scalar { text, .. } if !n.is_null() => text.clone(),
            _ => {
                self.d.error(n.pos, format!("{what} must be an expression, found {}", n.kind_name()));
                return None;
            }
        };
        match Expr::parse(&src, n.pos) {
            Ok(e) => Some(e),
            Err(msg) => {
                self.d.error(n.pos, format!("syntax error in {what} `{src}`: {msg}"));
                None
            }
        }
    }

    /// Strings are expressions; other scalars and collections are literal values.
    fn value_spec(&mut self, n: &YNode, what: &str) -> Option<ValueSpec> {
        match &n.kind {
            YKind::Scalar { text, .. } if n.to_json().is_string() => {
                let _ = text;
                self.expr(n, what).map(ValueSpec::Expr)
            }
            _ => Some(ValueSpec::Literal(n.to_json())),
        }
    }

    fn targets(&mut self, n: &YNode) -> Vec<Target> {
        let mut out = Vec::new();
        let items: Vec<&YNode> = match &n.kind {
            YKind::Seq(s) => s.iter().collect(),
            _ => vec![n],
        };
        for it in items {
            let Some(text) = self.string(it, "a target") else {
                continue;
            };
            let plain = matches!(it.kind, YKind::Scalar { plain: true, .. });
            let mut offset = 0usize;
            for word in text.split_whitespace() {
                let at = text[offset..].find(word).map(|i| i + offset).unwrap_or(0);
                offset = at + word.len();
                let col = if plain { it.pos.col + at as u32 } else { it.pos.col };
                out.push(Target { name: word.to_string(), pos: Pos::new(it.pos.line, col) });
            }
        }
        out
    }

    fn root(&mut self, n: &YNode) {
        let Some(m) = self.map(n, "a statechart") else {
            return;
        };
        let mut states = None;
        for (k, v) in m {
            let Some(key) = self.key(k) else { continue };
            match key {
                "statechart" => {
                    self.chart.name = self.string(v, "`statechart` (the chart's name)").unwrap_or_default()
                }
                "version" => {
                    if v.to_json() != serde_json::json!(1) {
                        self.d.error(
                            v.pos,
                            format!(
                                "unsupported format version `{}`; this is version 1",
                                v.as_str().unwrap_or("?")
                            ),
                        );
                    }
                }
                "description" => self.chart.description = self.string(v, "`description`"),
                "initial" => self.chart.initial = self.targets(v),
                "data" => self.data(v),
                "states" => states = Some(v),
                _ => self.unknown_key(k, ROOT_KEYS, "the chart"),
            }
        }
        match states {
            Some(s) => self.children(s, ROOT),
            None => self.d.error(n.pos, "the chart has no `states`"),
        }
        if self.chart.name.is_empty() {
            self.chart.name = std::path::Path::new(&self.chart.file)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "chart".into());
        }
    }

    fn data(&mut self, n: &YNode) {
        if n.is_null() {
            return;
        }
        let Some(m) = self.map(n, "`data`") else {
            return;
        };
        for (k, v) in m {
            let Some(name) = self.key(k) else { continue };
            if !is_identifier(name) || name == "event" || name == "In" {
                self.d.error(
                    k.pos,
                    format!(
                        "`{name}` cannot name a variable: use letters, digits and `_`, not `event` or `In`"
                    ),
                );
                continue;
            }
            if self.chart.data.iter().any(|x| x.name == name) {
                self.d.error(k.pos, format!("duplicate variable `{name}`"));
                continue;
            }
            self.chart.data.push(DataDecl { name: name.to_string(), value: v.to_json(), pos: k.pos });
        }
    }

    fn children(&mut self, n: &YNode, parent: StateIdx) {
        let Some(m) = self.map(n, "`states`") else {
            return;
        };
        if m.is_empty() {
            self.d.error(n.pos, "`states` is empty");
        }
        for (k, v) in m {
            let Some(id) = self.key(k) else { continue };
            self.state(id, k.pos, v, parent);
        }
    }

    fn state(&mut self, id: &str, pos: Pos, body: &YNode, parent: StateIdx) {
        if id.is_empty() || id.chars().any(char::is_whitespace) {
            self.d.error(pos, format!("state id `{id}` must be non-empty and without spaces"));
        }
        let idx = self.chart.states.len();
        self.chart.states.push(State::new(id, pos, Some(parent), StateKind::Normal));
        self.chart.states[parent].children.push(idx);
        if body.is_null() {
            return;
        }
        let Some(m) = self.map(body, &format!("state `{id}`")) else {
            return;
        };
        let flag = |key: &str| m.iter().find(|(k, _)| k.as_str() == Some(key));
        let is_true = |n: &YNode| n.to_json() == serde_json::json!(true);
        let parallel = flag("parallel").is_some_and(|(_, v)| is_true(v));
        let outcome_of = |n: &YNode| match n.as_str() {
            Some("success") => Some(Outcome::Success),
            Some("failure") => Some(Outcome::Failure),
            _ => None,
        };
        let final_ = flag("final").is_some_and(|(_, v)| is_true(v) || outcome_of(v).is_some());
        let outcome = flag("final").and_then(|(_, v)| outcome_of(v));
        let history = flag("history");
        let kind = match (parallel, final_, history) {
            (_, _, Some((_, h))) => match h.as_str() {
                Some("shallow") => StateKind::History(HistoryKind::Shallow),
                Some("deep") => StateKind::History(HistoryKind::Deep),
                _ => {
                    self.d.error(h.pos, "`history` is `shallow` or `deep`");
                    StateKind::History(HistoryKind::Shallow)
                }
            },
            (true, true, _) => {
                self.d.error(pos, format!("state `{id}` cannot be both parallel and final"));
                StateKind::Normal
            }
            (true, _, _) => StateKind::Parallel,
            (_, true, _) => StateKind::Final,
            _ => StateKind::Normal,
        };
        self.chart.states[idx].kind = kind;
        if kind == StateKind::Final {
            self.chart.states[idx].outcome = outcome;
        }
        if let StateKind::History(_) = kind {
            let mut t = Transition::new(pos);
            for (k, v) in m {
                match k.as_str().unwrap_or_default() {
                    "history" => {}
                    "description" => self.chart.states[idx].description = self.string(v, "`description`"),
                    "target" => {
                        t.pos = v.pos;
                        t.targets = self.targets(v);
                    }
                    "actions" => t.actions = self.actions(v),
                    "states" => self.d.error(k.pos, format!("history state `{id}` cannot have child states")),
                    other if STATE_KEYS.contains(&other) || ["parallel", "final"].contains(&other) => self.d.error(
                        k.pos,
                        format!("history state `{id}` holds only `history`, `target` and `actions`; `{other}` is not allowed"),
                    ),
                    _ => self.unknown_key(k, HISTORY_KEYS, &format!("history state `{id}`")),
                }
            }
            self.chart.states[idx].transitions.push(t);
            return;
        }
        let mut on_done = None;
        let mut on_error = None;
        for (k, v) in m {
            let Some(key) = self.key(k) else { continue };
            match key {
                "parallel" => {
                    if !matches!(v.to_json(), serde_json::Value::Bool(_)) {
                        self.d.error(v.pos, "`parallel` is true or false");
                    }
                }
                "final" => {
                    if !matches!(v.to_json(), serde_json::Value::Bool(_)) && outcome_of(v).is_none() {
                        self.d.error(v.pos, "`final` is true (a success), `success`, `failure` or false");
                    }
                }
                "description" => self.chart.states[idx].description = self.string(v, "`description`"),
                "initial" => {
                    let t = self.targets(v);
                    self.chart.states[idx].initial = t;
                }
                "states" => {
                    if kind == StateKind::Final {
                        self.d.error(k.pos, format!("final state `{id}` cannot have child states"));
                    } else {
                        self.children(v, idx);
                    }
                }
                "entry" => {
                    let a = self.actions(v);
                    self.chart.states[idx].entry = a;
                }
                "exit" => {
                    let a = self.actions(v);
                    self.chart.states[idx].exit = a;
                }
                "on" | "always" | "after" | "invoke" | "on_done" | "on_error" if kind == StateKind::Final => {
                    self.d.error(
                        k.pos,
                        format!("final state `{id}` cannot have `{key}`: nothing leaves a final state"),
                    );
                }
                "on" => {
                    if v.is_null() {
                        continue;
                    }
                    let Some(evs) = self.map(v, "`on`") else {
                        continue;
                    };
                    for (ek, ev) in evs {
                        let Some(name) = self.key(ek) else { continue };
                        let events: Vec<String> = name.split_whitespace().map(str::to_string).collect();
                        if events.is_empty() {
                            self.d.error(ek.pos, "empty event name");
                            continue;
                        }
                        let ts = self.transition_list(events, ev, None);
                        self.chart.states[idx].transitions.extend(ts);
                    }
                }
                "always" => {
                    let ts = self.transition_list(Vec::new(), v, None);
                    self.chart.states[idx].transitions.extend(ts);
                }
                "after" => {
                    let Some(ds) = self.map(v, "`after`") else {
                        continue;
                    };
                    for (dk, dv) in ds {
                        let Some(ms) = self.duration(dk, "an `after` delay") else {
                            continue;
                        };
                        let ts = self.transition_list(vec![after_event(id, ms)], dv, Some(ms));
                        self.chart.states[idx].transitions.extend(ts);
                    }
                }
                "invoke" => {
                    let items: Vec<&YNode> = match &v.kind {
                        YKind::Seq(s) => s.iter().collect(),
                        _ => vec![v],
                    };
                    let n = items.len();
                    for (i, it) in items.into_iter().enumerate() {
                        let default_id = if n == 1 { id.to_string() } else { format!("{id}.{}", i + 1) };
                        if let Some(inv) = self.invoke(it, default_id) {
                            self.chart.states[idx].invokes.push(inv);
                        }
                    }
                }
                "on_done" => on_done = Some((k, v)),
                "on_error" => on_error = Some((k, v)),
                _ => self.unknown_key(k, STATE_KEYS, &format!("state `{id}`")),
            }
        }
        for (sugar, prefix) in [(on_done, "done.invoke."), (on_error, "error.invoke.")] {
            let Some((k, v)) = sugar else { continue };
            let invokes = &self.chart.states[idx].invokes;
            if invokes.len() != 1 {
                self.d.error(
                    k.pos,
                    format!(
                        "`{}` needs exactly one `invoke` in state `{id}`, found {}; use `on: {{ {prefix}ID: ... }}`",
                        k.as_str().unwrap_or_default(),
                        invokes.len()
                    ),
                );
                continue;
            }
            let ev = format!("{prefix}{}", invokes[0].id);
            let ts = self.transition_list(vec![ev], v, None);
            self.chart.states[idx].transitions.extend(ts);
        }
    }

    fn transition_list(&mut self, events: Vec<String>, n: &YNode, after: Option<u64>) -> Vec<Transition> {
        match &n.kind {
            YKind::Seq(items) => {
                items.iter().filter_map(|it| self.transition(events.clone(), it, after)).collect()
            }
            _ => self.transition(events, n, after).into_iter().collect(),
        }
    }

    fn transition(&mut self, events: Vec<String>, n: &YNode, after: Option<u64>) -> Option<Transition> {
        let mut t = Transition::new(n.pos);
        t.events = events;
        t.after_ms = after;
        match &n.kind {
            _ if n.is_null() => {}
            YKind::Scalar { .. } => t.targets = self.targets(n),
            YKind::Map(m) => {
                for (k, v) in m {
                    let Some(key) = self.key(k) else { continue };
                    match key {
                        "target" => t.targets = self.targets(v),
                        "guard" => t.guard = self.expr(v, "guard"),
                        "actions" => t.actions = self.actions(v),
                        "type" => match v.as_str() {
                            Some("internal") => t.internal = true,
                            Some("external") => t.internal = false,
                            _ => self.d.error(v.pos, "transition `type` is `internal` or `external`"),
                        },
                        _ => self.unknown_key(k, TRANSITION_KEYS, "a transition"),
                    }
                }
            }
            YKind::Seq(_) => {
                self.d.error(n.pos, "a transition must be a target or a mapping, found a list inside a list");
                return None;
            }
        }
        Some(t)
    }

    fn invoke(&mut self, n: &YNode, default_id: String) -> Option<Invoke> {
        let m = self.map(n, "`invoke`")?;
        let mut inv = Invoke {
            pos: n.pos,
            id: default_id,
            skill: String::new(),
            skill_pos: n.pos,
            with: Vec::new(),
            timeout_ms: None,
            node: None,
        };
        for (k, v) in m {
            let Some(key) = self.key(k) else { continue };
            match key {
                "id" => inv.id = self.string(v, "invoke `id`").unwrap_or(inv.id),
                "skill" => {
                    inv.skill = self.string(v, "`skill`").unwrap_or_default();
                    inv.skill_pos = v.pos;
                }
                "with" => {
                    if v.is_null() {
                        continue;
                    }
                    let Some(args) = self.map(v, "`with`") else {
                        continue;
                    };
                    for (ak, av) in args {
                        let Some(name) = self.key(ak) else { continue };
                        let spec = match av.as_str().and_then(|s| s.strip_prefix('=')) {
                            Some(src) if av.to_json().is_string() => match Expr::parse(src, av.pos) {
                                Ok(e) => ValueSpec::Expr(e),
                                Err(msg) => {
                                    self.d.error(
                                        av.pos,
                                        format!("syntax error in argument `{name}` `{src}`: {msg}"),
                                    );
                                    continue;
                                }
                            },
                            _ => ValueSpec::Literal(av.to_json()),
                        };
                        inv.with.push((name.to_string(), ak.pos, spec));
                    }
                }
                "timeout" => inv.timeout_ms = self.duration(v, "`timeout`"),
                "node" => inv.node = self.string(v, "invoke `node`"),
                _ => self.unknown_key(k, INVOKE_KEYS, "`invoke`"),
            }
        }
        if inv.skill.is_empty() {
            self.d.error(n.pos, "`invoke` needs a `skill`");
            return None;
        }
        Some(inv)
    }

    fn actions(&mut self, n: &YNode) -> Vec<Action> {
        if n.is_null() {
            return Vec::new();
        }
        match &n.kind {
            YKind::Seq(items) => items.iter().flat_map(|it| self.action(it)).collect(),
            YKind::Map(_) => self.action(n),
            _ => {
                self.d.error(n.pos, format!("actions must be a list of actions, found {}", n.kind_name()));
                Vec::new()
            }
        }
    }

    /// One list item; `assign` with several variables gives one action per variable.
    fn action(&mut self, n: &YNode) -> Vec<Action> {
        let Some(m) = self.map(n, "an action") else {
            return Vec::new();
        };
        let Some((k, v)) = m.first() else {
            self.d.error(n.pos, "empty action");
            return Vec::new();
        };
        let Some(key) = self.key(k) else {
            return Vec::new();
        };
        if key == "if" || m.iter().any(|(k, _)| k.as_str() == Some("if")) {
            return self.if_action(n, m).into_iter().collect();
        }
        if m.len() > 1 {
            self.d.error(
                m[1].0.pos,
                format!(
                    "one action per list item: `{}` follows `{key}`; start a new `- ` item",
                    m[1].0.as_str().unwrap_or_default()
                ),
            );
        }
        let pos = k.pos;
        let kind = match key {
            "raise" => {
                ActionKind::Raise { event: self.string(v, "`raise` (an event name)").unwrap_or_default() }
            }
            "say" => {
                ActionKind::Say { text: self.string(v, "`say` (the text to speak)").unwrap_or_default() }
            }
            "cancel" => ActionKind::Cancel { id: self.string(v, "`cancel` (a send id)").unwrap_or_default() },
            "log" => match &v.kind {
                YKind::Map(lm) => {
                    let mut label = None;
                    let mut value = ValueSpec::Literal(serde_json::Value::Null);
                    for (lk, lv) in lm {
                        match lk.as_str().unwrap_or_default() {
                            "label" => label = self.string(lv, "log `label`"),
                            "expr" => {
                                if let Some(e) = self.expr(lv, "log `expr`") {
                                    value = ValueSpec::Expr(e)
                                }
                            }
                            _ => self.unknown_key(lk, &["label", "expr"], "`log`"),
                        }
                    }
                    ActionKind::Log { label, value }
                }
                _ => ActionKind::Log { label: None, value: ValueSpec::Literal(v.to_json()) },
            },
            "assign" => {
                let Some(am) = self.map(v, "`assign`") else {
                    return Vec::new();
                };
                let mut out = Vec::new();
                for (ak, av) in am {
                    let Some(loc) = self.key(ak) else { continue };
                    if let Some(value) = self.value_spec(av, &format!("the value assigned to `{loc}`")) {
                        out.push(Action {
                            pos: ak.pos,
                            kind: ActionKind::Assign { location: loc.to_string(), value },
                        });
                    }
                }
                return out;
            }
            "send" => {
                if let YKind::Scalar { .. } = v.kind {
                    ActionKind::Send {
                        event: self.string(v, "`send`").unwrap_or_default(),
                        target: None,
                        delay: None,
                        id: None,
                        data: Vec::new(),
                    }
                } else {
                    let Some(sm) = self.map(v, "`send`") else {
                        return Vec::new();
                    };
                    let (mut event, mut target, mut delay, mut id, mut data) =
                        (String::new(), None, None, None, Vec::new());
                    for (sk, sv) in sm {
                        match sk.as_str().unwrap_or_default() {
                            "event" => event = self.string(sv, "send `event`").unwrap_or_default(),
                            "target" => target = self.string(sv, "send `target`"),
                            "delay" => delay = self.duration(sv, "send `delay`").map(Delay::Ms),
                            "delayexpr" => delay = self.expr(sv, "send `delayexpr`").map(Delay::Expr),
                            "id" => id = self.string(sv, "send `id`"),
                            "data" => {
                                if let Some(dm) = self.map(sv, "send `data`") {
                                    for (dk, dv) in dm {
                                        let Some(name) = self.key(dk) else { continue };
                                        if let Some(spec) =
                                            self.value_spec(dv, &format!("send data `{name}`"))
                                        {
                                            data.push((name.to_string(), spec));
                                        }
                                    }
                                }
                            }
                            _ => self.unknown_key(sk, SEND_KEYS, "`send`"),
                        }
                    }
                    if event.is_empty() {
                        self.d.error(v.pos, "`send` needs an `event`");
                    }
                    ActionKind::Send { event, target, delay, id, data }
                }
            }
            _ => {
                self.unknown_key(k, ACTION_KEYS, "actions");
                return Vec::new();
            }
        };
        vec![Action { pos, kind }]
    }

    fn if_action(&mut self, n: &YNode, m: &[(YNode, YNode)]) -> Option<Action> {
        let mut branches = Vec::new();
        let mut otherwise = Vec::new();
        let mut cond = None;
        let mut then = Vec::new();
        let mut elifs = Vec::new();
        for (k, v) in m {
            match k.as_str().unwrap_or_default() {
                "if" => cond = self.expr(v, "`if` condition"),
                "then" => then = self.actions(v),
                "else" => otherwise = self.actions(v),
                "elif" => {
                    let items: Vec<&YNode> = match &v.kind {
                        YKind::Seq(s) => s.iter().collect(),
                        _ => vec![v],
                    };
                    for it in items {
                        let Some(em) = self.map(it, "an `elif` branch") else {
                            continue;
                        };
                        let mut c = None;
                        let mut t = Vec::new();
                        for (ek, evv) in em {
                            match ek.as_str().unwrap_or_default() {
                                "if" => c = self.expr(evv, "`elif` condition"),
                                "then" => t = self.actions(evv),
                                _ => self.unknown_key(ek, &["if", "then"], "an `elif` branch"),
                            }
                        }
                        match c {
                            Some(c) => elifs.push((c, t)),
                            None => self.d.error(it.pos, "an `elif` branch needs an `if` condition"),
                        }
                    }
                }
                _ => self.unknown_key(k, &["if", "then", "elif", "else"], "`if`"),
            }
        }
        branches.push((cond?, then));
        branches.extend(elifs);
        Some(Action { pos: n.pos, kind: ActionKind::If { branches, otherwise } })
    }
}

/// The internal event name of an `after` transition.
pub fn after_event(state: &str, ms: u64) -> String {
    format!("after.{ms}ms.{state}")
}
