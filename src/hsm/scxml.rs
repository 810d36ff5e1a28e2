//! SCXML import (`quick-xml`) and export.
//!
//! Import reads the datamodels `null` and `ambidex` (expressions in the project's language;
//! simple ECMAScript-style expressions such as `x + 1 > 2 && In('s')` read the same) and the
//! elements `<state> <parallel> <final> <history> <initial> <transition> <onentry> <onexit>
//! <datamodel>/<data> <raise> <send> (event, target, delay/delayexpr, id, <param>) <cancel>
//! <log> <assign> <if>/<elseif>/<else>`, plus ambidex's `<invoke type="ambidex:skill"
//! src="SKILL">` with `<param>`s, `ambidex:timeout` and `ambidex:node`, and `<ambidex:say>`.
//! Export writes the same subset; `after:` becomes a delayed `<send>` on entry, cancelled on
//! exit, so the exported document runs the same in any SCXML 1.0 processor.

use super::diagnostic::{Diagnostics, Pos};
use super::duration::{format_duration_ms, parse_duration_ms};
use super::expr::Expr;
use super::model::*;
use quick_xml::events::Event as XEvent;
use quick_xml::Reader;

pub const SCXML_NS: &str = "http://www.w3.org/2005/07/scxml";
pub const AMBIDEX_NS: &str = "urn:ambidex:statechart";

#[derive(Debug, Clone, Default)]
struct El {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<El>,
    text: String,
    pos: Pos,
}

impl El {
    fn attr(&self, k: &str) -> Option<&str> {
        self.attrs.iter().find(|(a, _)| a == k).map(|(_, v)| v.as_str())
    }
}

fn line_col(text: &str, offset: usize) -> Pos {
    let offset = offset.min(text.len());
    let before = &text.as_bytes()[..offset];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let col = offset - before.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1) + 1;
    Pos::new(line as u32, col as u32)
}

fn parse_xml(text: &str) -> Result<El, (Pos, String)> {
    let mut reader = Reader::from_str(text);
    let mut stack: Vec<El> = Vec::new();
    let mut root: Option<El> = None;
    loop {
        let at = reader.buffer_position() as usize;
        let ev = reader
            .read_event()
            .map_err(|e| (line_col(text, reader.error_position() as usize), format!("XML: {e}")))?;
        let start = |e: &quick_xml::events::BytesStart| -> Result<El, (Pos, String)> {
            // quick-xml's offsets can fall inside a skipped BOM: never slice at them unchecked.
            let pos = line_col(text, at + text.get(at..).and_then(|t| t.find('<')).unwrap_or(0));
            let name = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
            let mut attrs = Vec::new();
            for a in e.attributes() {
                let a = a.map_err(|err| (pos, format!("XML attribute: {err}")))?;
                let k = String::from_utf8_lossy(a.key.local_name().as_ref()).into_owned();
                let v = a
                    .unescape_value()
                    .map_err(|err| (pos, format!("XML attribute `{k}`: {err}")))?
                    .into_owned();
                attrs.push((k, v));
            }
            Ok(El { name, attrs, pos, ..Default::default() })
        };
        match ev {
            XEvent::Start(e) => {
                if stack.len() >= super::yaml_tree::MAX_DEPTH {
                    return Err((
                        line_col(text, at),
                        format!("elements nested deeper than {} levels", super::yaml_tree::MAX_DEPTH),
                    ));
                }
                stack.push(start(&e)?)
            }
            XEvent::Empty(e) => {
                let el = start(&e)?;
                match stack.last_mut() {
                    Some(p) => p.children.push(el),
                    None => root = root.or(Some(el)),
                }
            }
            XEvent::End(_) => {
                let Some(el) = stack.pop() else {
                    return Err((line_col(text, at), "unmatched closing tag".into()));
                };
                match stack.last_mut() {
                    Some(p) => p.children.push(el),
                    None => root = root.or(Some(el)),
                }
            }
            XEvent::Text(t) => {
                if let Some(p) = stack.last_mut() {
                    p.text.push_str(&t.decode().map_err(|e| (line_col(text, at), format!("XML text: {e}")))?);
                }
            }
            XEvent::CData(t) => {
                if let Some(p) = stack.last_mut() {
                    p.text.push_str(&String::from_utf8_lossy(&t));
                }
            }
            XEvent::GeneralRef(r) => {
                let name = String::from_utf8_lossy(&r).into_owned();
                let ch = match name.as_str() {
                    "lt" => Some('<'),
                    "gt" => Some('>'),
                    "amp" => Some('&'),
                    "quot" => Some('"'),
                    "apos" => Some('\''),
                    _ => r.resolve_char_ref().ok().flatten(),
                };
                match (ch, stack.last_mut()) {
                    (Some(c), Some(p)) => p.text.push(c),
                    (None, _) => return Err((line_col(text, at), format!("unknown XML entity `&{name};`"))),
                    _ => {}
                }
            }
            XEvent::Eof => break,
            _ => {}
        }
    }
    if !stack.is_empty() {
        return Err((
            line_col(text, text.len()),
            format!("unclosed element <{}>", stack.last().map(|e| e.name.as_str()).unwrap_or("")),
        ));
    }
    root.ok_or((Pos::new(1, 1), "no root element".into()))
}

/// Imports an SCXML document into the chart model (the checker runs afterwards).
pub fn import_str(text: &str, file: &str, d: &mut Diagnostics) -> Option<Chart> {
    let root = match parse_xml(text) {
        Ok(r) => r,
        Err((pos, msg)) => {
            d.error(pos, msg);
            return None;
        }
    };
    if root.name != "scxml" {
        d.error(root.pos, format!("the root element must be <scxml>, found <{}>", root.name));
        return None;
    }
    match root.attr("datamodel") {
        None | Some("null") | Some("ambidex") => {}
        Some(other) => d.warning(root.pos, format!("datamodel `{other}` is read as ambidex's expression language (evalexpr); expressions beyond it fail the check")),
    }
    let name = root.attr("name").map(str::to_string).unwrap_or_else(|| {
        std::path::Path::new(file).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
    });
    let mut im = Importer {
        d,
        chart: Chart {
            name,
            description: None,
            file: file.to_string(),
            initial: Vec::new(),
            data: Vec::new(),
            states: vec![State::new("", root.pos, None, StateKind::Normal)],
        },
        auto: 0,
    };
    if let Some(i) = root.attr("initial") {
        im.chart.initial = targets(i, root.pos);
    }
    im.children(&root, ROOT);
    Some(im.chart)
}

fn targets(s: &str, pos: Pos) -> Vec<Target> {
    s.split_whitespace().map(|w| Target { name: w.to_string(), pos }).collect()
}

struct Importer<'a> {
    d: &'a mut Diagnostics,
    chart: Chart,
    auto: usize,
}

impl Importer<'_> {
    fn children(&mut self, el: &El, parent: StateIdx) {
        for c in &el.children {
            match c.name.as_str() {
                "state" | "parallel" | "final" | "history" => self.state(c, parent),
                "datamodel" => {
                    for dd in &c.children {
                        self.data(dd);
                    }
                }
                "initial" if parent != ROOT => {
                    for t in c.children.iter().filter(|t| t.name == "transition") {
                        self.chart.states[parent].initial = targets(t.attr("target").unwrap_or(""), t.pos);
                        if !t.children.is_empty() {
                            self.d.error(t.pos, "executable content in <initial> is not supported; move it to <onentry> of the target");
                        }
                    }
                }
                "onentry" if parent != ROOT => {
                    let a = self.actions(c);
                    self.chart.states[parent].entry.extend(a);
                }
                "onexit" if parent != ROOT => {
                    let a = self.actions(c);
                    self.chart.states[parent].exit.extend(a);
                }
                "transition" if parent != ROOT => {
                    if let Some(t) = self.transition(c) {
                        self.chart.states[parent].transitions.push(t);
                    }
                }
                "invoke" if parent != ROOT => {
                    if let Some(i) = self.invoke(c, parent) {
                        self.chart.states[parent].invokes.push(i);
                    }
                }
                "script" => {
                    self.d.error(c.pos, "<script> is not supported: put the logic in <assign> and guards")
                }
                "donedata" => self.d.error(c.pos, "<donedata> is not supported"),
                other => self.d.error(c.pos, format!("unsupported element <{other}> inside <{}>", el.name)),
            }
        }
    }

    fn data(&mut self, el: &El) {
        let Some(id) = el.attr("id") else {
            self.d.error(el.pos, "<data> needs an `id`");
            return;
        };
        let src = el.attr("expr").map(str::to_string).unwrap_or_else(|| el.text.trim().to_string());
        let value = if src.is_empty() {
            serde_json::Value::Null
        } else {
            match literal(&src) {
                Some(v) => v,
                None => {
                    self.d.error(
                        el.pos,
                        format!(
                            "<data id=\"{id}\">: only literal initial values are supported, found `{src}`"
                        ),
                    );
                    return;
                }
            }
        };
        self.chart.data.push(DataDecl { name: id.to_string(), value, pos: el.pos });
    }

    fn state(&mut self, el: &El, parent: StateIdx) {
        let kind = match el.name.as_str() {
            "parallel" => StateKind::Parallel,
            "final" => StateKind::Final,
            "history" => StateKind::History(if el.attr("type") == Some("deep") {
                HistoryKind::Deep
            } else {
                HistoryKind::Shallow
            }),
            _ => StateKind::Normal,
        };
        let id = match el.attr("id") {
            Some(i) => i.to_string(),
            None => {
                self.auto += 1;
                format!("_state{}", self.auto)
            }
        };
        let idx = self.chart.states.len();
        self.chart.states.push(State::new(&id, el.pos, Some(parent), kind));
        self.chart.states[parent].children.push(idx);
        if let Some(i) = el.attr("initial") {
            self.chart.states[idx].initial = targets(i, el.pos);
        }
        if kind == StateKind::Final {
            // `<final ambidex:outcome="failure">`: the run did not achieve its goal.
            self.chart.states[idx].outcome = match el.attr("outcome") {
                None => None,
                Some("success") => Some(Outcome::Success),
                Some("failure") => Some(Outcome::Failure),
                Some(other) => {
                    self.d
                        .error(el.pos, format!("`ambidex:outcome` is `success` or `failure`, not `{other}`"));
                    None
                }
            };
        }
        if let StateKind::History(_) = kind {
            let mut t = Transition::new(el.pos);
            for c in &el.children {
                if c.name == "transition" {
                    t.targets = targets(c.attr("target").unwrap_or(""), c.pos);
                    t.actions = self.actions(c);
                } else {
                    self.d.error(c.pos, format!("<history> holds only a <transition>, found <{}>", c.name));
                }
            }
            self.chart.states[idx].transitions.push(t);
            return;
        }
        self.children(el, idx);
    }

    fn transition(&mut self, el: &El) -> Option<Transition> {
        let mut t = Transition::new(el.pos);
        t.events =
            el.attr("event").map(|e| e.split_whitespace().map(str::to_string).collect()).unwrap_or_default();
        if let Some(c) = el.attr("cond") {
            t.guard = self.expr(c, el.pos, "cond");
        }
        t.targets = targets(el.attr("target").unwrap_or(""), el.pos);
        t.internal = el.attr("type") == Some("internal");
        if let Some(ms) = el.attr("after") {
            t.after_ms = parse_duration_ms(ms).ok();
        }
        t.actions = self.actions(el);
        Some(t)
    }

    fn invoke(&mut self, el: &El, state: StateIdx) -> Option<Invoke> {
        let skill = el.attr("src").or(el.attr("skill")).unwrap_or("").to_string();
        if skill.is_empty() {
            self.d.error(el.pos, "<invoke> needs `src` naming the skill (type=\"ambidex:skill\")");
            return None;
        }
        let n = self.chart.states[state].invokes.len();
        let id = el.attr("id").map(str::to_string).unwrap_or_else(|| {
            if n == 0 {
                self.chart.states[state].id.clone()
            } else {
                format!("{}.{}", self.chart.states[state].id, n + 1)
            }
        });
        let mut with = Vec::new();
        for p in &el.children {
            if p.name != "param" {
                if p.name != "finalize" && p.name != "content" {
                    self.d.error(p.pos, format!("unsupported element <{}> in <invoke>", p.name));
                }
                continue;
            }
            let Some(name) = p.attr("name") else { continue };
            let src = p.attr("expr").or(p.attr("location")).unwrap_or("");
            let spec = match literal(src) {
                Some(v) => ValueSpec::Literal(v),
                None => match self.expr(src, p.pos, "param expr") {
                    Some(e) => ValueSpec::Expr(e),
                    None => continue,
                },
            };
            with.push((name.to_string(), p.pos, spec));
        }
        let timeout_ms = el.attr("timeout").and_then(|t| parse_duration_ms(t).ok());
        let node = el.attr("node").map(str::to_string);
        Some(Invoke { pos: el.pos, id, skill, skill_pos: el.pos, with, timeout_ms, node })
    }

    fn expr(&mut self, src: &str, pos: Pos, what: &str) -> Option<Expr> {
        match Expr::parse(src, pos) {
            Ok(e) => Some(e),
            Err(m) => {
                self.d.error(pos, format!("syntax error in {what} `{src}`: {m}"));
                None
            }
        }
    }

    fn value(&mut self, src: &str, pos: Pos, what: &str) -> Option<ValueSpec> {
        match literal(src) {
            Some(v) if !v.is_string() => Some(ValueSpec::Literal(v)),
            _ => self.expr(src, pos, what).map(ValueSpec::Expr),
        }
    }

    fn actions(&mut self, el: &El) -> Vec<Action> {
        let mut out = Vec::new();
        // <if> children are split into branches at <elseif>/<else>.
        for c in &el.children {
            if let Some(a) = self.action(c) {
                out.push(a);
            }
        }
        out
    }

    fn action(&mut self, c: &El) -> Option<Action> {
        let pos = c.pos;
        let kind = match c.name.as_str() {
            "raise" => ActionKind::Raise { event: c.attr("event").unwrap_or("").to_string() },
            "say" => ActionKind::Say {
                text: c.attr("text").map(str::to_string).unwrap_or_else(|| c.text.trim().to_string()),
            },
            "cancel" => ActionKind::Cancel { id: c.attr("sendid").unwrap_or("").to_string() },
            "log" => {
                let value = match c.attr("expr") {
                    Some(e) => self.value(e, pos, "log expr")?,
                    None => ValueSpec::Literal(serde_json::Value::Null),
                };
                ActionKind::Log { label: c.attr("label").map(str::to_string), value }
            }
            "assign" => {
                let location = c.attr("location").unwrap_or("").to_string();
                let src = c.attr("expr").map(str::to_string).unwrap_or_else(|| c.text.trim().to_string());
                ActionKind::Assign { location, value: self.value(&src, pos, "assign expr")? }
            }
            "send" => {
                if c.attr("eventexpr").is_some()
                    || c.attr("targetexpr").is_some()
                    || c.attr("idlocation").is_some()
                    || c.attr("namelist").is_some()
                {
                    self.d.error(
                        pos,
                        "<send> with eventexpr, targetexpr, idlocation or namelist is not supported",
                    );
                    return None;
                }
                let delay = match (c.attr("delay"), c.attr("delayexpr")) {
                    (Some(dl), _) => match parse_duration_ms(dl) {
                        Ok(ms) => Some(Delay::Ms(ms)),
                        Err(m) => {
                            self.d.error(pos, format!("<send delay>: {m}"));
                            None
                        }
                    },
                    (None, Some(e)) => self.expr(e, pos, "delayexpr").map(Delay::Expr),
                    _ => None,
                };
                let mut data = Vec::new();
                for p in c.children.iter().filter(|p| p.name == "param") {
                    if let (Some(n), Some(e)) = (p.attr("name"), p.attr("expr")) {
                        if let Some(v) = self.value(e, p.pos, "param expr") {
                            data.push((n.to_string(), v));
                        }
                    }
                }
                ActionKind::Send {
                    event: c.attr("event").unwrap_or("").to_string(),
                    target: c.attr("target").map(str::to_string),
                    delay,
                    id: c.attr("id").map(str::to_string),
                    data,
                }
            }
            "if" => {
                let mut branches = Vec::new();
                let mut otherwise = Vec::new();
                let mut cond = self.expr(c.attr("cond").unwrap_or(""), pos, "if cond")?;
                let mut body = Vec::new();
                let mut in_else = false;
                for x in &c.children {
                    match x.name.as_str() {
                        "elseif" => {
                            branches.push((cond, std::mem::take(&mut body)));
                            cond = self.expr(x.attr("cond").unwrap_or(""), x.pos, "elseif cond")?;
                        }
                        "else" => in_else = true,
                        _ => {
                            if let Some(a) = self.action(x) {
                                if in_else {
                                    otherwise.push(a)
                                } else {
                                    body.push(a)
                                }
                            }
                        }
                    }
                }
                branches.push((cond, body));
                ActionKind::If { branches, otherwise }
            }
            other => {
                self.d.error(pos, format!("unsupported executable content <{other}>"));
                return None;
            }
        };
        Some(Action { pos, kind })
    }
}

/// A literal in expression syntax (`3`, `0.5`, `true`, `'text'`, `"text"`), as JSON.
fn literal(src: &str) -> Option<serde_json::Value> {
    let s = src.trim();
    if let Some(inner) = s.strip_prefix('\'').and_then(|x| x.strip_suffix('\'')) {
        if !inner.contains('\'') {
            return Some(serde_json::Value::String(inner.to_string()));
        }
    }
    match serde_json::from_str::<serde_json::Value>(s) {
        Ok(
            v @ (serde_json::Value::Number(_)
            | serde_json::Value::Bool(_)
            | serde_json::Value::String(_)
            | serde_json::Value::Null),
        ) => Some(v),
        _ => None,
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A value as an SCXML expression in ambidex's language.
fn expr_of(v: &ValueSpec) -> String {
    match v {
        ValueSpec::Expr(e) => e.source.clone(),
        ValueSpec::Literal(serde_json::Value::String(s)) => serde_json::to_string(s).unwrap_or_default(),
        ValueSpec::Literal(l) => l.to_string(),
    }
}

/// Exports the chart as an SCXML document (datamodel "ambidex").
pub fn export(c: &Chart) -> String {
    let mut o = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    o.push_str(&format!("<scxml xmlns=\"{SCXML_NS}\" xmlns:ambidex=\"{AMBIDEX_NS}\" version=\"1.0\" datamodel=\"ambidex\" name=\"{}\"", esc(&c.name)));
    if !c.initial.is_empty() {
        o.push_str(&format!(" initial=\"{}\"", esc(&names(&c.initial))));
    }
    o.push_str(">\n");
    if !c.data.is_empty() {
        o.push_str("  <datamodel>\n");
        for d in &c.data {
            o.push_str(&format!(
                "    <data id=\"{}\" expr=\"{}\"/>\n",
                esc(&d.name),
                esc(&expr_of(&ValueSpec::Literal(d.value.clone())))
            ));
        }
        o.push_str("  </datamodel>\n");
    }
    for &s in &c.states[ROOT].children {
        export_state(c, s, 1, &mut o);
    }
    o.push_str("</scxml>\n");
    o
}

fn names(t: &[Target]) -> String {
    t.iter().map(|x| x.name.as_str()).collect::<Vec<_>>().join(" ")
}

fn export_state(c: &Chart, s: StateIdx, depth: usize, o: &mut String) {
    let st = &c.states[s];
    let pad = "  ".repeat(depth);
    let tag = match st.kind {
        StateKind::Parallel => "parallel",
        StateKind::Final => "final",
        StateKind::History(_) => "history",
        StateKind::Normal => "state",
    };
    o.push_str(&format!("{pad}<{tag} id=\"{}\"", esc(&st.id)));
    if let (StateKind::Final, Some(outcome)) = (st.kind, st.outcome) {
        o.push_str(&format!(" ambidex:outcome=\"{}\"", outcome.as_str()));
    }
    if let StateKind::History(h) = st.kind {
        o.push_str(&format!(" type=\"{}\">\n", if h == HistoryKind::Deep { "deep" } else { "shallow" }));
        if let Some(t) = st.transitions.first() {
            o.push_str(&format!("{pad}  <transition target=\"{}\">\n", esc(&names(&t.targets))));
            export_actions(&t.actions, depth + 2, o);
            o.push_str(&format!("{pad}  </transition>\n"));
        }
        o.push_str(&format!("{pad}</history>\n"));
        return;
    }
    if !st.initial.is_empty() {
        o.push_str(&format!(" initial=\"{}\"", esc(&names(&st.initial))));
    }
    o.push_str(">\n");
    let afters: Vec<(u64, &str)> = {
        let mut v: Vec<(u64, &str)> = Vec::new();
        for t in &st.transitions {
            if let (Some(ms), Some(e)) = (t.after_ms, t.events.first()) {
                if !v.iter().any(|(_, x)| *x == e) {
                    v.push((ms, e));
                }
            }
        }
        v
    };
    if !st.entry.is_empty() || !afters.is_empty() {
        o.push_str(&format!("{pad}  <onentry>\n"));
        export_actions(&st.entry, depth + 2, o);
        for (ms, e) in &afters {
            o.push_str(&format!(
                "{pad}    <send event=\"{}\" delay=\"{}\" id=\"{}\"/>\n",
                esc(e),
                format_duration_ms(*ms),
                esc(e)
            ));
        }
        o.push_str(&format!("{pad}  </onentry>\n"));
    }
    if !st.exit.is_empty() || !afters.is_empty() {
        o.push_str(&format!("{pad}  <onexit>\n"));
        export_actions(&st.exit, depth + 2, o);
        for (_, e) in &afters {
            o.push_str(&format!("{pad}    <cancel sendid=\"{}\"/>\n", esc(e)));
        }
        o.push_str(&format!("{pad}  </onexit>\n"));
    }
    for t in &st.transitions {
        o.push_str(&format!("{pad}  <transition"));
        if !t.events.is_empty() {
            o.push_str(&format!(" event=\"{}\"", esc(&t.events.join(" "))));
        }
        if let Some(g) = &t.guard {
            o.push_str(&format!(" cond=\"{}\"", esc(&g.source)));
        }
        if !t.targets.is_empty() {
            o.push_str(&format!(" target=\"{}\"", esc(&names(&t.targets))));
        }
        if t.internal {
            o.push_str(" type=\"internal\"");
        }
        if t.actions.is_empty() {
            o.push_str("/>\n");
        } else {
            o.push_str(">\n");
            export_actions(&t.actions, depth + 2, o);
            o.push_str(&format!("{pad}  </transition>\n"));
        }
    }
    for i in &st.invokes {
        o.push_str(&format!(
            "{pad}  <invoke type=\"ambidex:skill\" src=\"{}\" id=\"{}\"",
            esc(&i.skill),
            esc(&i.id)
        ));
        if let Some(t) = i.timeout_ms {
            o.push_str(&format!(" ambidex:timeout=\"{}\"", format_duration_ms(t)));
        }
        if let Some(n) = &i.node {
            o.push_str(&format!(" ambidex:node=\"{}\"", esc(n)));
        }
        o.push_str(">\n");
        for (k, _, v) in &i.with {
            o.push_str(&format!("{pad}    <param name=\"{}\" expr=\"{}\"/>\n", esc(k), esc(&expr_of(v))));
        }
        o.push_str(&format!("{pad}  </invoke>\n"));
    }
    for &ch in &st.children {
        export_state(c, ch, depth + 1, o);
    }
    o.push_str(&format!("{pad}</{tag}>\n"));
}

fn export_actions(a: &[Action], depth: usize, o: &mut String) {
    let pad = "  ".repeat(depth);
    for x in a {
        match &x.kind {
            ActionKind::Raise { event } => o.push_str(&format!("{pad}<raise event=\"{}\"/>\n", esc(event))),
            ActionKind::Say { text } => {
                o.push_str(&format!("{pad}<ambidex:say>{}</ambidex:say>\n", esc(text)))
            }
            ActionKind::Cancel { id } => o.push_str(&format!("{pad}<cancel sendid=\"{}\"/>\n", esc(id))),
            ActionKind::Assign { location, value } => o.push_str(&format!(
                "{pad}<assign location=\"{}\" expr=\"{}\"/>\n",
                esc(location),
                esc(&expr_of(value))
            )),
            ActionKind::Log { label, value } => {
                o.push_str(&format!("{pad}<log"));
                if let Some(l) = label {
                    o.push_str(&format!(" label=\"{}\"", esc(l)));
                }
                if !matches!(value, ValueSpec::Literal(serde_json::Value::Null)) {
                    o.push_str(&format!(" expr=\"{}\"", esc(&expr_of(value))));
                }
                o.push_str("/>\n");
            }
            ActionKind::Send { event, target, delay, id, data } => {
                o.push_str(&format!("{pad}<send event=\"{}\"", esc(event)));
                if let Some(t) = target {
                    o.push_str(&format!(" target=\"{}\"", esc(t)));
                }
                match delay {
                    Some(Delay::Ms(ms)) => o.push_str(&format!(" delay=\"{}\"", format_duration_ms(*ms))),
                    Some(Delay::Expr(e)) => o.push_str(&format!(" delayexpr=\"{}\"", esc(&e.source))),
                    None => {}
                }
                if let Some(i) = id {
                    o.push_str(&format!(" id=\"{}\"", esc(i)));
                }
                if data.is_empty() {
                    o.push_str("/>\n");
                } else {
                    o.push_str(">\n");
                    for (k, v) in data {
                        o.push_str(&format!(
                            "{pad}  <param name=\"{}\" expr=\"{}\"/>\n",
                            esc(k),
                            esc(&expr_of(v))
                        ));
                    }
                    o.push_str(&format!("{pad}</send>\n"));
                }
            }
            ActionKind::If { branches, otherwise } => {
                for (k, (cond, body)) in branches.iter().enumerate() {
                    if k == 0 {
                        o.push_str(&format!("{pad}<if cond=\"{}\">\n", esc(&cond.source)));
                    } else {
                        o.push_str(&format!("{pad}  <elseif cond=\"{}\"/>\n", esc(&cond.source)));
                    }
                    export_actions(body, depth + 1, o);
                }
                if !otherwise.is_empty() {
                    o.push_str(&format!("{pad}  <else/>\n"));
                    export_actions(otherwise, depth + 1, o);
                }
                o.push_str(&format!("{pad}</if>\n"));
            }
        }
    }
}
