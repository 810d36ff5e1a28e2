//! Semantic checks of a loaded chart: names, structure, expressions, skills, reachability.
//! Every problem is pinned to the YAML (or SCXML) node it came from.

use super::diagnostic::{nearest, Diagnostics, Pos};
use super::expr::json_type;
use super::expr::Expr;
use super::model::*;
use super::skill_catalogue::{error_fields, lookup, mismatches, FieldType, Fields, SkillCatalogue};
use std::collections::{HashMap, HashSet};

pub fn check(chart: &Chart, catalogue: Option<&SkillCatalogue>, d: &mut Diagnostics) {
    let mut c = Checker { chart, d, ids: HashMap::new() };
    c.ids();
    c.structure();
    c.names_and_targets();
    c.expressions();
    if let Some(cat) = catalogue {
        c.skills(cat);
    }
    if !c.d.has_errors() {
        c.reachability();
    }
}

struct Checker<'a> {
    chart: &'a Chart,
    d: &'a mut Diagnostics,
    ids: HashMap<&'a str, StateIdx>,
}

impl<'a> Checker<'a> {
    fn ids(&mut self) {
        for (i, s) in self.chart.states.iter().enumerate().skip(1) {
            if let Some(&first) = self.ids.get(s.id.as_str()) {
                let p = self.chart.states[first].pos;
                self.d.error(
                    s.pos,
                    format!(
                        "duplicate state id `{}` (first defined at line {}, column {})",
                        s.id, p.line, p.col
                    ),
                );
            } else {
                self.ids.insert(&s.id, i);
            }
        }
    }

    fn is_descendant(&self, s: StateIdx, anc: StateIdx) -> bool {
        let mut p = self.chart.states[s].parent;
        while let Some(x) = p {
            if x == anc {
                return true;
            }
            p = self.chart.states[x].parent;
        }
        false
    }

    fn resolve(&mut self, t: &Target) -> Option<StateIdx> {
        match self.ids.get(t.name.as_str()) {
            Some(&i) => Some(i),
            None => {
                let hint = nearest(&t.name, self.ids.keys().copied());
                self.d.error_hint(t.pos, format!("unknown target `{}`", t.name), hint);
                None
            }
        }
    }

    fn structure(&mut self) {
        let ch = self.chart;
        for (i, s) in ch.states.iter().enumerate().skip(1) {
            let has_children =
                s.children.iter().any(|&c| !matches!(ch.states[c].kind, StateKind::History(_)));
            match s.kind {
                StateKind::History(kind) => {
                    let parent = s.parent.unwrap_or(ROOT);
                    if parent == ROOT {
                        self.d.error(s.pos, format!("history state `{}` must be inside a compound or parallel state, not at the top level", s.id));
                        continue;
                    }
                    let Some(t) = s.transitions.first() else {
                        continue;
                    };
                    if t.targets.is_empty() {
                        self.d.error(s.pos, format!("history state `{}` needs a default `target` (entered when its parent was never active)", s.id));
                    }
                    for tg in &t.targets {
                        let Some(&ti) = self.ids.get(tg.name.as_str()) else {
                            continue;
                        };
                        let ok = match kind {
                            HistoryKind::Shallow => ch.states[ti].parent == Some(parent),
                            HistoryKind::Deep => self.is_descendant(ti, parent),
                        };
                        if !ok {
                            let what = if kind == HistoryKind::Shallow { "a child" } else { "a descendant" };
                            self.d.error(
                                tg.pos,
                                format!(
                                    "default target `{}` of {} history `{}` must be {what} of `{}`",
                                    tg.name,
                                    if kind == HistoryKind::Shallow { "shallow" } else { "deep" },
                                    s.id,
                                    ch.states[parent].id
                                ),
                            );
                        }
                    }
                }
                StateKind::Parallel => {
                    if let Some(t) = s.initial.first() {
                        self.d.error(t.pos, format!("bad initial: parallel state `{}` enters all its regions; `initial` is not allowed", s.id));
                    }
                    if !has_children {
                        self.d.error(s.pos, format!("parallel state `{}` has no regions", s.id));
                    }
                }
                StateKind::Normal | StateKind::Final => {
                    if !has_children {
                        if let Some(t) = s.initial.first() {
                            self.d.error(t.pos, format!("bad initial: state `{}` has no child states", s.id));
                        }
                    }
                    if s.kind == StateKind::Final && !s.children.is_empty() {
                        self.d.error(s.pos, format!("final state `{}` cannot have child states", s.id));
                    }
                    if has_children {
                        for t in &s.initial {
                            if let Some(&ti) = self.ids.get(t.name.as_str()) {
                                if !self.is_descendant(ti, i) {
                                    self.d.error(
                                        t.pos,
                                        format!(
                                            "bad initial `{}` of state `{}`: it is not inside `{}`",
                                            t.name, s.id, s.id
                                        ),
                                    );
                                } else if let StateKind::History(_) = ch.states[ti].kind {
                                    // Allowed by SCXML: entering the history of the state.
                                }
                            }
                        }
                    }
                }
            }
        }
    }

    fn names_and_targets(&mut self) {
        let ch = self.chart;
        for t in &ch.initial {
            self.resolve(t);
        }
        for s in &ch.states {
            for t in &s.initial {
                self.resolve(t);
            }
            for tr in &s.transitions {
                let resolved: Vec<(StateIdx, &Target)> =
                    tr.targets.iter().filter_map(|t| self.resolve(t).map(|i| (i, t))).collect();
                self.check_conflicts(&resolved);
                for ev in &tr.events {
                    self.check_event_name(ev, tr.pos);
                }
            }
        }
        let targets_all: Vec<&Target> = ch.initial.iter().collect();
        let resolved: Vec<(StateIdx, &Target)> =
            targets_all.iter().filter_map(|t| self.ids.get(t.name.as_str()).map(|&i| (i, *t))).collect();
        self.check_conflicts(&resolved);
        let mut invoke_ids: HashMap<&str, Pos> = HashMap::new();
        for s in &ch.states {
            for inv in &s.invokes {
                if let Some(p) = invoke_ids.insert(&inv.id, inv.pos) {
                    self.d.error(
                        inv.pos,
                        format!(
                            "duplicate invoke id `{}` (first at line {}, column {})",
                            inv.id, p.line, p.col
                        ),
                    );
                }
            }
        }
    }

    /// `done.state.X`, `done.invoke.X` and `error.invoke.X` must name something that exists.
    fn check_event_name(&mut self, ev: &str, pos: Pos) {
        let ch = self.chart;
        if let Some(id) = ev.strip_prefix("done.state.") {
            let id = id.trim_end_matches(".*");
            if !self.ids.contains_key(id) {
                let hint = nearest(id, self.ids.keys().copied());
                self.d.error_hint(pos, format!("event `{ev}` names unknown state `{id}`"), hint);
            }
        }
        for prefix in ["done.invoke.", "error.invoke."] {
            if let Some(id) = ev.strip_prefix(prefix) {
                let id = id.trim_end_matches(".*");
                let known: Vec<&str> =
                    ch.states.iter().flat_map(|s| s.invokes.iter().map(|i| i.id.as_str())).collect();
                if !known.contains(&id) {
                    self.d.error_hint(
                        pos,
                        format!("event `{ev}` names unknown invoke `{id}`"),
                        nearest(id, known.iter().copied()),
                    );
                }
            }
        }
    }

    /// Several targets must be able to be active together: pairwise in different regions.
    fn check_conflicts(&mut self, ts: &[(StateIdx, &Target)]) {
        let ch = self.chart;
        for (a_i, &(a, ta)) in ts.iter().enumerate() {
            for &(b, tb) in &ts[a_i + 1..] {
                if a == b || self.is_descendant(a, b) || self.is_descendant(b, a) {
                    continue;
                }
                let mut lca = ch.states[a].parent;
                while let Some(x) = lca {
                    if self.is_descendant(b, x) {
                        break;
                    }
                    lca = ch.states[x].parent;
                }
                let lca = lca.unwrap_or(ROOT);
                if ch.states[lca].kind != StateKind::Parallel {
                    let name = if lca == ROOT {
                        "the chart".to_string()
                    } else {
                        format!("state `{}`", ch.states[lca].id)
                    };
                    self.d.error(tb.pos, format!("ambiguous targets `{}` and `{}`: both are in {name}, which has only one active child; targets must lie in different regions of a parallel state", ta.name, tb.name));
                }
            }
        }
    }

    fn expressions(&mut self) {
        let ch = self.chart;
        let mut vars: HashSet<String> = HashSet::new();
        for dd in &ch.data {
            let mut m = super::expr::Vars::default();
            super::expr::flatten_into(&dd.name, &dd.value, &mut m);
            vars.extend(m.into_keys());
        }
        let data_names: Vec<&str> = ch.data.iter().map(|x| x.name.as_str()).collect();
        let mut exprs: Vec<(&Expr, &str)> = Vec::new();
        let mut assigned = Vec::new();
        for s in &ch.states {
            collect_exprs(&s.entry, &mut exprs, &mut assigned);
            collect_exprs(&s.exit, &mut exprs, &mut assigned);
            for t in &s.transitions {
                if let Some(g) = &t.guard {
                    exprs.push((g, "guard"));
                }
                collect_exprs(&t.actions, &mut exprs, &mut assigned);
            }
            for inv in &s.invokes {
                for (_, _, v) in &inv.with {
                    if let ValueSpec::Expr(e) = v {
                        exprs.push((e, "skill argument"));
                    }
                }
            }
        }
        for (loc, pos, _) in assigned {
            if !data_names.contains(&loc) {
                self.d.error_hint(
                    pos,
                    format!("assignment to undeclared variable `{loc}`; declare it under `data:`"),
                    nearest(loc, data_names.iter().copied()),
                );
            }
        }
        for (e, what) in exprs {
            for v in e.variables() {
                let known = vars.contains(&v)
                    || v == "event.name"
                    || v == "event.data"
                    || v.starts_with("event.data.");
                if !known {
                    let hint =
                        nearest(&v, vars.iter().map(String::as_str).chain(["event.name", "event.data"]));
                    self.d.error_hint(
                        e.pos,
                        format!("unknown variable `{v}` in {what} `{}`", e.source),
                        hint,
                    );
                }
            }
            for st in e.in_arguments() {
                if !self.ids.contains_key(st.as_str()) {
                    let hint = nearest(&st, self.ids.keys().copied());
                    self.d.error_hint(e.pos, format!("`In('{st}')` names unknown state `{st}`"), hint);
                }
            }
        }
    }

    fn skills(&mut self, cat: &SkillCatalogue) {
        let var_types = self.variable_types(cat);
        let var = |v: &str| var_types.get(v).copied().unwrap_or(FieldType::Any);
        for s in &self.chart.states {
            for inv in &s.invokes {
                let Some(spec) = cat.skills.get(&inv.skill) else {
                    let hint = nearest(&inv.skill, cat.skills.keys().map(String::as_str));
                    if cat.complete {
                        self.d.error_hint(
                            inv.skill_pos,
                            format!(
                                "skill `{}` is not served by this build nor in the skill catalogue",
                                inv.skill
                            ),
                            hint,
                        );
                    } else {
                        self.d.warning(
                            inv.skill_pos,
                            format!(
                                "skill `{}` is not served by this build{}; give the catalogue that declares it with --skills to check its goal",
                                inv.skill,
                                hint.map(|h| format!(" (did you mean `{h}`?)")).unwrap_or_default()
                            ),
                        );
                    }
                    continue;
                };
                for (name, pos, value) in &inv.with {
                    let Some(field) = spec.goal.get(name) else {
                        let hint = nearest(name, spec.goal.keys().map(String::as_str));
                        self.d.error_hint(
                            *pos,
                            format!("skill `{}` has no goal field `{name}`", inv.skill),
                            hint,
                        );
                        continue;
                    };
                    let v = match value {
                        ValueSpec::Literal(v) => v,
                        ValueSpec::Expr(e) => {
                            let found = e.static_type(&var);
                            if !field.ty.admits(found) {
                                self.d.error(
                                    *pos,
                                    format!(
                                        "goal field `{name}` of skill `{}` must be {}, but `{}` gives {}",
                                        inv.skill,
                                        field.ty.name(),
                                        e.source,
                                        found.name()
                                    ),
                                );
                            }
                            continue;
                        }
                    };
                    if v.is_null() && field.nullable {
                        continue;
                    }
                    if !field.ty.accepts(v) {
                        self.d.error(
                            *pos,
                            format!(
                                "goal field `{name}` of skill `{}` must be {}, found {v}",
                                inv.skill,
                                field.ty.name()
                            ),
                        );
                    } else if let Some(allowed) = &field.allowed {
                        if !allowed.contains(v) {
                            let names: Vec<String> = allowed
                                .iter()
                                .map(|a| a.as_str().map(str::to_string).unwrap_or_else(|| a.to_string()))
                                .collect();
                            let hint = v.as_str().and_then(|s| nearest(s, names.iter().map(String::as_str)));
                            self.d.error_hint(
                                *pos,
                                format!(
                                    "goal field `{name}` of skill `{}` must be one of {}, found {v}",
                                    inv.skill,
                                    names.join(", ")
                                ),
                                hint,
                            );
                        }
                    } else if let Some(inner) = &field.fields {
                        for m in mismatches(inner, v, name) {
                            self.d.error(*pos, format!("goal of skill `{}`: {m}", inv.skill));
                        }
                    }
                }
                for (fname, f) in &spec.goal {
                    if f.required && !inv.with.iter().any(|(n, _, _)| n == fname) {
                        self.d.error(
                            inv.skill_pos,
                            format!("invoke of skill `{}` is missing goal field `{fname}`", inv.skill),
                        );
                    }
                }
            }
        }
        self.event_data_reads(cat);
    }

    /// What `event.data` holds in a transition, where its events say: the result of the skill
    /// of `done.invoke.ID`, its feedback for `feedback.invoke.ID`, the failure for
    /// `error.invoke.ID`. `None` where it is not known or the events disagree.
    fn event_fields(&self, tr: &Transition, cat: &SkillCatalogue) -> Option<(Fields, String)> {
        let mut found: Option<(Fields, String)> = None;
        for ev in &tr.events {
            let (fields, what) = if let Some(id) = ev.strip_prefix("error.invoke.") {
                self.invoke_skill(id)?;
                (error_fields(), format!("the failure of invoke `{id}` ({ev})"))
            } else {
                let (id, feedback) =
                    match (ev.strip_prefix("done.invoke."), ev.strip_prefix("feedback.invoke.")) {
                        (Some(id), _) => (id, false),
                        (_, Some(id)) => (id, true),
                        _ => return None,
                    };
                let skill = self.invoke_skill(id)?;
                let spec = cat.skills.get(skill)?;
                let fields = if feedback { spec.feedback.clone()? } else { spec.result.clone()? };
                let part = if feedback { "feedback" } else { "result" };
                (fields, format!("the {part} of `{skill}` ({ev})"))
            };
            match &found {
                Some((f, _)) if *f != fields => return None,
                Some(_) => {}
                None => found = Some((fields, what)),
            }
        }
        found
    }

    /// The skill invoked under `id` (an exact id, no wildcard).
    fn invoke_skill(&self, id: &str) -> Option<&'a str> {
        if id.contains('*') {
            return None;
        }
        self.chart.states.iter().flat_map(|s| &s.invokes).find(|i| i.id == id).map(|i| i.skill.as_str())
    }

    /// Guards and actions that read a field of `event.data` that the event cannot carry.
    fn event_data_reads(&mut self, cat: &SkillCatalogue) {
        for s in &self.chart.states {
            for tr in &s.transitions {
                let Some((fields, what)) = self.event_fields(tr, cat) else {
                    continue;
                };
                let mut exprs: Vec<(&Expr, &str)> = Vec::new();
                if let Some(g) = &tr.guard {
                    exprs.push((g, "guard"));
                }
                let mut assigned = Vec::new();
                collect_exprs(&tr.actions, &mut exprs, &mut assigned);
                for (e, kind) in exprs {
                    for v in e.variables() {
                        let Some(path) = v.strip_prefix("event.data.") else {
                            continue;
                        };
                        let parts: Vec<&str> = path.split('.').collect();
                        if let Err(why) = lookup(&fields, &parts) {
                            self.d
                                .error(e.pos, format!("{kind} `{}` reads `{v}`, but {what} {why}", e.source));
                        }
                    }
                }
            }
        }
    }

    /// The type of each variable: its initial value's, joined with what every assignment
    /// stores (`any` where they disagree or cannot be told).
    fn variable_types(&self, cat: &SkillCatalogue) -> HashMap<String, FieldType> {
        let mut types: HashMap<String, FieldType> = HashMap::new();
        for dd in &self.chart.data {
            let mut flat = vec![(dd.name.clone(), &dd.value)];
            let mut i = 0;
            while i < flat.len() {
                if let serde_json::Value::Object(o) = flat[i].1 {
                    let base = flat[i].0.clone();
                    flat.extend(o.iter().map(|(k, v)| (format!("{base}.{k}"), v)));
                }
                i += 1;
            }
            for (name, v) in flat {
                types.insert(name, json_type(v));
            }
        }
        // Assignments, with the event data their transition carries.
        let mut stores: Vec<(&str, &ValueSpec, Option<Fields>)> = Vec::new();
        for s in &self.chart.states {
            let mut plain = Vec::new();
            collect_exprs(&s.entry, &mut Vec::new(), &mut plain);
            collect_exprs(&s.exit, &mut Vec::new(), &mut plain);
            stores.extend(plain.into_iter().map(|(l, _, v)| (l, v, None)));
            for tr in &s.transitions {
                let fields = self.event_fields(tr, cat).map(|(f, _)| f);
                let mut assigned = Vec::new();
                collect_exprs(&tr.actions, &mut Vec::new(), &mut assigned);
                stores.extend(assigned.into_iter().map(|(l, _, v)| (l, v, fields.clone())));
            }
        }
        for _ in 0..4 {
            let mut changed = false;
            for (loc, value, fields) in &stores {
                let found = match value {
                    ValueSpec::Literal(v) => json_type(v),
                    ValueSpec::Expr(e) => e.static_type(&|v| {
                        if let (Some(path), Some(f)) = (v.strip_prefix("event.data."), fields) {
                            let parts: Vec<&str> = path.split('.').collect();
                            return match lookup(f, &parts) {
                                Ok(Some(field)) if !field.nullable => field.ty,
                                _ => FieldType::Any,
                            };
                        }
                        types.get(v).copied().unwrap_or(FieldType::Any)
                    }),
                };
                let joined = match types.get(*loc).copied() {
                    None => found,
                    Some(t) if t == found => t,
                    Some(FieldType::Integer | FieldType::Number)
                        if matches!(found, FieldType::Integer | FieldType::Number) =>
                    {
                        FieldType::Number
                    }
                    Some(_) => FieldType::Any,
                };
                if types.get(*loc) != Some(&joined) {
                    types.insert(loc.to_string(), joined);
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        types
    }

    /// Warns about states that no initial, default entry or transition can enter.
    fn reachability(&mut self) {
        let ch = self.chart;
        let n = ch.states.len();
        let mut reached = vec![false; n];
        let mut work = vec![ROOT];
        let idx = |t: &Target| self.ids.get(t.name.as_str()).copied();
        let mark = |s: StateIdx, reached: &mut Vec<bool>, work: &mut Vec<StateIdx>| {
            let mut x = Some(s);
            while let Some(i) = x {
                if !reached[i] {
                    reached[i] = true;
                    work.push(i);
                }
                x = ch.states[i].parent;
            }
        };
        while let Some(s) = work.pop() {
            let st = &ch.states[s];
            let regions =
                st.children.iter().copied().filter(|&c| !matches!(ch.states[c].kind, StateKind::History(_)));
            let initial = if s == ROOT { &ch.initial } else { &st.initial };
            match st.kind {
                StateKind::Parallel => regions.for_each(|c| mark(c, &mut reached, &mut work)),
                StateKind::History(_) => {}
                _ if !initial.is_empty() => {
                    for t in initial {
                        if let Some(i) = idx(t) {
                            mark(i, &mut reached, &mut work);
                        }
                    }
                }
                _ => {
                    if let Some(c) = regions.clone().next() {
                        mark(c, &mut reached, &mut work);
                    }
                }
            }
            for tr in &st.transitions {
                for t in &tr.targets {
                    if let Some(i) = idx(t) {
                        mark(i, &mut reached, &mut work);
                    }
                }
            }
        }
        for (i, s) in ch.states.iter().enumerate().skip(1) {
            let parent_reached = s.parent.is_none_or(|p| reached[p]);
            if !reached[i] && parent_reached && !matches!(s.kind, StateKind::History(_)) {
                self.d.warning(
                    s.pos,
                    format!(
                        "state `{}` is unreachable: no initial, default entry or transition enters it",
                        s.id
                    ),
                );
            }
        }
    }
}

/// The expressions of some actions (with what they are, for messages), and the assignments
/// (location, position, value) among them.
pub(super) fn collect_exprs<'c>(
    acts: &'c [Action],
    exprs: &mut Vec<(&'c Expr, &'static str)>,
    assigned: &mut Vec<(&'c str, Pos, &'c ValueSpec)>,
) {
    for a in acts {
        match &a.kind {
            ActionKind::Assign { location, value } => {
                assigned.push((location, a.pos, value));
                if let ValueSpec::Expr(e) = value {
                    exprs.push((e, "assignment"));
                }
            }
            ActionKind::Log { value: ValueSpec::Expr(e), .. } => exprs.push((e, "log expression")),
            ActionKind::Send { delay, data, .. } => {
                if let Some(Delay::Expr(e)) = delay {
                    exprs.push((e, "delay expression"));
                }
                for (_, v) in data {
                    if let ValueSpec::Expr(e) = v {
                        exprs.push((e, "send data"));
                    }
                }
            }
            ActionKind::If { branches, otherwise } => {
                for (c, body) in branches {
                    exprs.push((c, "condition"));
                    collect_exprs(body, exprs, assigned);
                }
                collect_exprs(otherwise, exprs, assigned);
            }
            _ => {}
        }
    }
}
