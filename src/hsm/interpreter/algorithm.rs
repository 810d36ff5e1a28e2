//! The W3C SCXML 1.0 Appendix D algorithm: macrosteps run to completion, microsteps take a
//! conflict-free set of enabled transitions (exit set, transition content, entry set), in
//! document order, internal events before external ones. Names follow the pseudo-code.

use super::super::expr::Scope;
use super::super::model::*;
use super::super::trace::{Effect, Event, MacrostepTrace, TransitionRecord};
use super::compile::Kind;
use super::timers::TimerKind;
use super::{Interpreter, SkillRunner, MAX_MICROSTEPS, NONE};

fn matches_descriptor(desc: &str, name: &str) -> bool {
    desc == "*"
        || (name.len() >= desc.len()
            && name.starts_with(desc)
            && (name.len() == desc.len() || name.as_bytes()[desc.len()] == b'.'))
}

fn push_unique(v: &mut Vec<usize>, s: usize) {
    if !v.contains(&s) {
        v.push(s);
    }
}

impl Interpreter {
    pub(super) fn macrostep(&mut self, ev: Event, runner: &mut dyn SkillRunner) -> MacrostepTrace {
        self.macrosteps += 1;
        let mut trace = MacrostepTrace { time_ms: self.now_ms, ..Default::default() };
        if self.tracing {
            trace.event = Some(ev.clone());
        }
        // Completion of an invocation: ignored unless it is still running (SCXML 6.4).
        for prefix in ["done.invoke.", "error.invoke."] {
            if let Some(id) = ev.name.strip_prefix(prefix) {
                match self.invoke_by_id.get(id).copied() {
                    Some(i) if self.inv[i].active => {
                        self.inv[i].active = false;
                        if let Some(seq) = self.inv[i].timeout_seq.take() {
                            self.timers.remove(&seq);
                        }
                    }
                    Some(i)
                        if ev.data.get("error") == Some(&serde_json::json!("timeout"))
                            && !self.inv[i].active => {}
                    _ => return trace,
                }
            }
        }
        self.set_event(&ev);
        let enabled = self.select_transitions(Some(&ev.name), &mut trace);
        if !enabled.is_empty() {
            self.microstep(&enabled, &mut trace, runner);
        }
        self.buf_enabled = enabled;
        self.run_to_stability(&mut trace, runner);
        trace
    }

    pub(super) fn run_to_stability(&mut self, trace: &mut MacrostepTrace, runner: &mut dyn SkillRunner) {
        let mut micro = 0usize;
        loop {
            while self.running {
                micro += 1;
                if micro > MAX_MICROSTEPS {
                    trace.actions.push(Effect::Error { message: format!("more than {MAX_MICROSTEPS} microsteps in one macrostep: the chart loops on eventless transitions or internal events; stopped") });
                    self.running = false;
                    break;
                }
                let mut enabled = self.select_transitions(None, trace);
                if enabled.is_empty() {
                    self.buf_enabled = enabled;
                    let Some(ev) = self.internal.pop_front() else {
                        break;
                    };
                    if self.tracing {
                        trace.internal_events.push(ev.name.clone());
                    }
                    self.set_event(&ev);
                    enabled = self.select_transitions(Some(&ev.name), trace);
                }
                if !enabled.is_empty() {
                    self.microstep(&enabled, trace, runner);
                }
                self.buf_enabled = enabled;
            }
            if !self.running {
                break;
            }
            let mut to_invoke = std::mem::take(&mut self.states_to_invoke);
            to_invoke.sort_unstable();
            for &s in &to_invoke {
                for k in 0..self.st[s].invokes.len() {
                    let i = self.st[s].invokes[k];
                    self.start_invoke(i, trace, runner);
                }
            }
            // Keep the buffer: one allocation less per macrostep.
            to_invoke.clear();
            self.states_to_invoke = to_invoke;
            if self.internal.is_empty() {
                break;
            }
        }
        if !self.running && self.started && !self.config.is_empty() {
            self.exit_interpreter(trace, runner);
        }
    }

    fn condition_match(&mut self, t: usize, trace: &mut MacrostepTrace) -> bool {
        let c = &self.tr[t];
        let Some(g) = &self.chart.states[c.source].transitions[c.state_slot].guard else {
            return true;
        };
        let active = &self.active;
        let ids = &self.id_map;
        let f = |s: &str| ids.get(s).is_some_and(|&i| active[i]);
        let scope = Scope { data: &self.data, event: &self.event_vars, in_state: &f };
        match g.eval_bool(&scope) {
            Ok(b) => b,
            Err(msg) => {
                let msg = format!("{msg} (line {})", g.pos.line);
                self.raise_error(msg, trace);
                false
            }
        }
    }

    fn is_atomic(&self, s: usize) -> bool {
        matches!(self.st[s].kind, Kind::Atomic | Kind::Final)
    }

    /// Proper descendant: `s` lies strictly inside `anc`.
    fn is_descendant(&self, s: usize, anc: usize) -> bool {
        s > anc && s < self.st[anc].end
    }

    fn select_transitions(&mut self, event: Option<&str>, trace: &mut MacrostepTrace) -> Vec<usize> {
        let mut enabled = std::mem::take(&mut self.buf_enabled);
        enabled.clear();
        for ci in 0..self.config.len() {
            let state = self.config[ci];
            if !self.is_atomic(state) {
                continue;
            }
            let mut s = state;
            'outer: while s != NONE {
                for k in 0..self.st[s].transitions.len() {
                    let t = self.st[s].transitions[k];
                    let ct = &self.tr[t];
                    let event_ok = match event {
                        None => ct.events.is_empty(),
                        Some(name) => ct.events.iter().any(|d| matches_descriptor(d, name)),
                    };
                    if event_ok && self.condition_match(t, trace) {
                        push_unique(&mut enabled, t);
                        break 'outer;
                    }
                }
                s = self.st[s].parent;
            }
        }
        if enabled.len() > 1 {
            enabled = self.remove_conflicting_transitions(enabled);
        }
        enabled
    }

    fn remove_conflicting_transitions(&self, enabled: Vec<usize>) -> Vec<usize> {
        let mut filtered: Vec<usize> = Vec::new();
        for t1 in enabled {
            let mut preempted = false;
            let mut to_remove = Vec::new();
            let e1 = self.compute_exit_set(&[t1]);
            for &t2 in &filtered {
                let e2 = self.compute_exit_set(&[t2]);
                if e1.iter().any(|s| e2.contains(s)) {
                    if self.is_descendant(self.tr[t1].source, self.tr[t2].source) {
                        to_remove.push(t2);
                    } else {
                        preempted = true;
                        break;
                    }
                }
            }
            if !preempted {
                filtered.retain(|t| !to_remove.contains(t));
                filtered.push(t1);
            }
        }
        filtered
    }

    fn microstep(&mut self, enabled: &[usize], trace: &mut MacrostepTrace, runner: &mut dyn SkillRunner) {
        self.transitions_taken += enabled.len() as u64;
        if self.tracing {
            for &t in enabled {
                let m = &self.chart.states[self.tr[t].source].transitions[self.tr[t].state_slot];
                trace.transitions.push(TransitionRecord {
                    source: self.chart.states[self.tr[t].source].id.clone(),
                    event: if m.events.is_empty() { None } else { Some(m.events.join(" ")) },
                    targets: m.targets.iter().map(|x| x.name.clone()).collect(),
                });
            }
        }
        self.exit_states(enabled, trace, runner);
        let chart = self.chart.clone();
        for &t in enabled {
            let m = &chart.states[self.tr[t].source].transitions[self.tr[t].state_slot];
            self.execute_content(&m.actions, trace);
        }
        self.enter_states(enabled, trace);
    }

    fn compute_exit_set(&self, ts: &[usize]) -> Vec<usize> {
        let mut out = Vec::new();
        self.compute_exit_set_into(ts, &mut out);
        out
    }

    fn compute_exit_set_into(&self, ts: &[usize], out: &mut Vec<usize>) {
        out.clear();
        for &t in ts {
            if self.tr[t].targets.is_empty() {
                continue;
            }
            let Some(domain) = self.domain(t) else {
                continue;
            };
            // Descendants of the domain form one contiguous range of the sorted configuration.
            let lo = self.config.partition_point(|&s| s <= domain);
            let hi = self.config.partition_point(|&s| s < self.st[domain].end);
            for &s in &self.config[lo..hi] {
                push_unique(out, s);
            }
        }
    }

    fn domain(&self, t: usize) -> Option<usize> {
        match self.tr[t].static_domain {
            Some(d) => d,
            None => self.transition_domain(t),
        }
    }

    pub(super) fn transition_domain(&self, t: usize) -> Option<usize> {
        let ct = &self.tr[t];
        let targets = self.effective_target_states(t);
        if targets.is_empty() {
            return None;
        }
        if ct.internal
            && self.st[ct.source].kind == Kind::Compound
            && targets.iter().all(|&s| self.is_descendant(s, ct.source))
        {
            return Some(ct.source);
        }
        let mut list = vec![ct.source];
        list.extend(targets);
        Some(self.find_lcca(&list))
    }

    fn find_lcca(&self, list: &[usize]) -> usize {
        let mut anc = self.st[list[0]].parent;
        while anc != NONE {
            if matches!(self.st[anc].kind, Kind::Compound)
                && list[1..].iter().all(|&s| self.is_descendant(s, anc))
            {
                return anc;
            }
            anc = self.st[anc].parent;
        }
        ROOT
    }

    fn effective_target_states(&self, t: usize) -> Vec<usize> {
        let mut out = Vec::new();
        for &s in &self.tr[t].targets {
            self.effective_targets_of(s, &mut out);
        }
        out
    }

    fn effective_targets_of(&self, s: usize, out: &mut Vec<usize>) {
        if let Kind::History(_) = self.st[s].kind {
            if let Some(hv) = self.history_value.get(&s) {
                for &x in hv {
                    push_unique(out, x);
                }
            } else {
                for &t in &self.st[s].transitions {
                    for &x in &self.tr[t].targets {
                        self.effective_targets_of(x, out);
                    }
                }
            }
        } else {
            push_unique(out, s);
        }
    }

    fn exit_states(&mut self, enabled: &[usize], trace: &mut MacrostepTrace, runner: &mut dyn SkillRunner) {
        let mut to_exit = std::mem::take(&mut self.buf_exit);
        self.compute_exit_set_into(enabled, &mut to_exit);
        if to_exit.is_empty() {
            self.buf_exit = to_exit;
            return;
        }
        self.states_to_invoke.retain(|s| !to_exit.contains(s));
        to_exit.sort_unstable_by(|a, b| b.cmp(a));
        for &s in &to_exit {
            for k in 0..self.st[s].history.len() {
                let h = self.st[s].history[k];
                let deep = self.st[h].kind == Kind::History(HistoryKind::Deep);
                let v: Vec<usize> = self
                    .config
                    .iter()
                    .copied()
                    .filter(|&x| {
                        if deep {
                            self.is_atomic(x) && self.is_descendant(x, s)
                        } else {
                            self.st[x].parent == s
                        }
                    })
                    .collect();
                self.history_value.insert(h, v);
            }
        }
        let chart = self.chart.clone();
        for &s in &to_exit {
            self.execute_content(&chart.states[s].exit, trace);
            for k in 0..self.st[s].invokes.len() {
                let i = self.st[s].invokes[k];
                self.cancel_invoke(i, trace, runner);
            }
            for k in 0..self.state_timers[s].len() {
                let seq = self.state_timers[s][k];
                self.timers.remove(&seq);
            }
            self.state_timers[s].clear();
            self.active[s] = false;
            if let Ok(pos) = self.config.binary_search(&s) {
                self.config.remove(pos);
            }
            if self.tracing {
                trace.exited.push(chart.states[s].id.clone());
            }
        }
        self.buf_exit = to_exit;
    }

    fn enter_states(&mut self, enabled: &[usize], trace: &mut MacrostepTrace) {
        let mut to_enter = std::mem::take(&mut self.buf_enter);
        to_enter.clear();
        let mut default_entry = std::mem::take(&mut self.buf_default);
        default_entry.clear();
        let mut hist_content = Vec::new();
        for &t in enabled {
            let targets = self.tr[t].targets.clone();
            for &s in &targets {
                self.add_descendant_states_to_enter(s, &mut to_enter, &mut default_entry, &mut hist_content);
            }
            let Some(ancestor) = self.domain(t) else {
                continue;
            };
            if self.tr[t].static_domain.is_some() {
                // No history target: the effective targets are the targets.
                for k in 0..self.tr[t].targets.len() {
                    let s = self.tr[t].targets[k];
                    self.add_ancestor_states_to_enter(
                        s,
                        ancestor,
                        &mut to_enter,
                        &mut default_entry,
                        &mut hist_content,
                    );
                }
                continue;
            }
            for s in self.effective_target_states(t) {
                self.add_ancestor_states_to_enter(
                    s,
                    ancestor,
                    &mut to_enter,
                    &mut default_entry,
                    &mut hist_content,
                );
            }
        }
        self.buf_default = default_entry;
        self.enter_state_set(to_enter, hist_content, trace);
    }

    pub(super) fn enter_state_set(
        &mut self,
        mut to_enter: Vec<usize>,
        hist_content: Vec<(usize, usize)>,
        trace: &mut MacrostepTrace,
    ) {
        to_enter.sort_unstable();
        let chart = self.chart.clone();
        for &s in &to_enter {
            if let Err(pos) = self.config.binary_search(&s) {
                self.config.insert(pos, s);
            }
            self.active[s] = true;
            self.states_to_invoke.push(s);
            if self.tracing {
                trace.entered.push(chart.states[s].id.clone());
            }
            self.execute_content(&chart.states[s].entry, trace);
            for k in 0..self.st[s].after.len() {
                let (ms, name) = self.st[s].after[k].clone();
                let seq = self.schedule(ms, TimerKind::Event(Event::new(name)), None);
                self.state_timers[s].push(seq);
            }
            for &(parent, h) in &hist_content {
                if parent == s {
                    self.execute_content(&chart.states[h].transitions[0].actions, trace);
                }
            }
            if self.st[s].kind == Kind::Final {
                let parent = self.st[s].parent;
                if parent == ROOT {
                    self.running = false;
                    self.final_state = Some(s);
                    self.final_config = self.config.clone();
                } else {
                    self.internal.push_back(Event::new(format!("done.state.{}", chart.states[parent].id)));
                    let gp = self.st[parent].parent;
                    if gp != NONE
                        && self.st[gp].kind == Kind::Parallel
                        && self.st[gp].children.iter().all(|&c| self.is_in_final_state(c))
                    {
                        self.internal.push_back(Event::new(format!("done.state.{}", chart.states[gp].id)));
                    }
                }
            }
        }
        self.buf_enter = to_enter;
    }

    fn is_in_final_state(&self, s: usize) -> bool {
        match self.st[s].kind {
            Kind::Compound => {
                self.st[s].children.iter().any(|&c| self.st[c].kind == Kind::Final && self.active[c])
            }
            Kind::Parallel => self.st[s].children.iter().all(|&c| self.is_in_final_state(c)),
            _ => false,
        }
    }

    pub(super) fn add_descendant_states_to_enter(
        &self,
        s: usize,
        to_enter: &mut Vec<usize>,
        default_entry: &mut Vec<usize>,
        hist: &mut Vec<(usize, usize)>,
    ) {
        if let Kind::History(_) = self.st[s].kind {
            let parent = self.st[s].parent;
            let targets: Vec<usize> = match self.history_value.get(&s) {
                Some(hv) => hv.clone(),
                None => {
                    hist.push((parent, s));
                    self.st[s].transitions.iter().flat_map(|&t| self.tr[t].targets.iter().copied()).collect()
                }
            };
            for &x in &targets {
                self.add_descendant_states_to_enter(x, to_enter, default_entry, hist);
            }
            for &x in &targets {
                self.add_ancestor_states_to_enter(x, parent, to_enter, default_entry, hist);
            }
            return;
        }
        push_unique(to_enter, s);
        match self.st[s].kind {
            Kind::Compound => {
                push_unique(default_entry, s);
                for &x in &self.st[s].initial {
                    self.add_descendant_states_to_enter(x, to_enter, default_entry, hist);
                }
                for &x in &self.st[s].initial {
                    self.add_ancestor_states_to_enter(x, s, to_enter, default_entry, hist);
                }
            }
            Kind::Parallel => {
                for &c in &self.st[s].children {
                    if !to_enter.iter().any(|&e| self.is_descendant(e, c)) {
                        self.add_descendant_states_to_enter(c, to_enter, default_entry, hist);
                    }
                }
            }
            _ => {}
        }
    }

    pub(super) fn add_ancestor_states_to_enter(
        &self,
        s: usize,
        ancestor: usize,
        to_enter: &mut Vec<usize>,
        default_entry: &mut Vec<usize>,
        hist: &mut Vec<(usize, usize)>,
    ) {
        let mut anc = self.st[s].parent;
        while anc != NONE && anc != ancestor {
            push_unique(to_enter, anc);
            if self.st[anc].kind == Kind::Parallel {
                for &c in &self.st[anc].children {
                    if !to_enter.iter().any(|&e| self.is_descendant(e, c)) {
                        self.add_descendant_states_to_enter(c, to_enter, default_entry, hist);
                    }
                }
            }
            anc = self.st[anc].parent;
        }
    }

    fn exit_interpreter(&mut self, trace: &mut MacrostepTrace, runner: &mut dyn SkillRunner) {
        let mut to_exit = std::mem::take(&mut self.config);
        to_exit.sort_unstable_by(|a, b| b.cmp(a));
        let chart = self.chart.clone();
        for s in to_exit {
            self.execute_content(&chart.states[s].exit, trace);
            for k in 0..self.st[s].invokes.len() {
                let i = self.st[s].invokes[k];
                self.cancel_invoke(i, trace, runner);
            }
            self.active[s] = false;
            if self.tracing {
                trace.exited.push(chart.states[s].id.clone());
            }
        }
        self.timers.clear();
        self.heap.clear();
    }
}
