//! The statechart interpreter: W3C SCXML 1.0 Appendix D, step for step.
//!
//! Pure and deterministic: it never reads a clock or talks to the network. The host feeds
//! external events ([`Interpreter::push_event`]), moves time ([`Interpreter::advance_to`],
//! which fires due delayed events in order) and gets back one [`MacrostepTrace`] per
//! macrostep. Skills go out through [`SkillRunner`]; their completions come back as the
//! events `done.invoke.ID` / `error.invoke.ID` with the result as data.
//!
//! Names follow the Appendix D pseudo-code (`select_transitions`, `compute_exit_set`,
//! `add_descendant_states_to_enter`, ...), so each piece can be checked against the spec.

use super::duration::parse_duration_ms;
use super::expr::{flatten_into, json_to_value, value_to_json, Expr, Scope, Value, Vars};
use super::model::*;
use super::trace::{Effect, Event, MacrostepTrace, TransitionRecord};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, VecDeque};
use std::sync::Arc;

/// Starts and cancels skills for the interpreter. The lead's implementation talks to the bus;
/// completion must come back later as an event `done.invoke.ID` / `error.invoke.ID`.
pub trait SkillRunner {
    fn start(&mut self, invoke_id: &str, skill: &str, args: &serde_json::Value);
    fn cancel(&mut self, invoke_id: &str);
}

/// A runner that does nothing (charts without skills, benchmarks).
pub struct NoSkills;
impl SkillRunner for NoSkills {
    fn start(&mut self, _: &str, _: &str, _: &serde_json::Value) {}
    fn cancel(&mut self, _: &str) {}
}

/// Time source for a host loop driving the interpreter (milliseconds since an epoch).
pub trait Clock {
    fn now_ms(&mut self) -> u64;
}

/// Real time since creation, for a node on real time.
pub struct SystemClock(std::time::Instant);
impl Default for SystemClock {
    fn default() -> Self {
        SystemClock(std::time::Instant::now())
    }
}
impl Clock for SystemClock {
    fn now_ms(&mut self) -> u64 {
        self.0.elapsed().as_millis() as u64
    }
}

/// Bound on microsteps in one macrostep, so a chart that loops on eventless transitions
/// stops with an error instead of hanging the node.
pub const MAX_MICROSTEPS: usize = 10_000;
const NONE: usize = usize::MAX;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Atomic,
    Compound,
    Parallel,
    Final,
    History(HistoryKind),
}

struct CState {
    parent: usize,
    /// Child states without history pseudo-states.
    children: Vec<usize>,
    history: Vec<usize>,
    kind: Kind,
    /// One past the last descendant in document order.
    end: usize,
    initial: Vec<usize>,
    transitions: Vec<usize>,
    /// (delay, event name) of `after:` transitions.
    after: Vec<(u64, String)>,
    invokes: Vec<usize>,
}

struct CTrans {
    source: usize,
    state_slot: usize,
    /// Descriptors without a trailing `.*`; `*` matches everything.
    events: Vec<String>,
    targets: Vec<usize>,
    internal: bool,
    /// The domain when no target is a history state (None = targetless).
    static_domain: Option<Option<usize>>,
}

struct CInvoke {
    state: usize,
    slot: usize,
    active: bool,
    timeout_seq: Option<u64>,
}

enum TimerKind {
    Event(Event),
    Timeout(usize),
}

struct Timer {
    kind: TimerKind,
    send_id: Option<String>,
}

/// A running chart.
pub struct Interpreter {
    chart: Arc<Chart>,
    st: Vec<CState>,
    tr: Vec<CTrans>,
    inv: Vec<CInvoke>,
    invoke_by_id: HashMap<String, usize>,
    id_map: HashMap<String, usize>,
    active: Vec<bool>,
    /// The configuration, sorted in document order.
    config: Vec<usize>,
    history_value: HashMap<usize, Vec<usize>>,
    states_to_invoke: Vec<usize>,
    internal: VecDeque<Event>,
    external: VecDeque<Event>,
    timers: HashMap<u64, Timer>,
    heap: BinaryHeap<Reverse<(u64, u64)>>,
    state_timers: Vec<Vec<u64>>,
    next_seq: u64,
    now_ms: u64,
    data: Vars,
    event_vars: Vars,
    uses_event_vars: bool,
    running: bool,
    started: bool,
    final_state: Option<usize>,
    final_config: Vec<usize>,
    tracing: bool,
    macrosteps: u64,
    transitions_taken: u64,
    /// Reused buffers: the hot path allocates nothing once they have grown.
    buf_enabled: Vec<usize>,
    buf_exit: Vec<usize>,
    buf_enter: Vec<usize>,
    buf_default: Vec<usize>,
}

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
    /// Prepares a checked chart. Fails on an unresolved name (an unchecked chart).
    pub fn new(chart: Arc<Chart>) -> Result<Self, String> {
        let n = chart.states.len();
        let mut id_map = HashMap::new();
        for (i, s) in chart.states.iter().enumerate().skip(1) {
            id_map.insert(s.id.clone(), i);
        }
        let resolve = |t: &Target| {
            id_map
                .get(&t.name)
                .copied()
                .ok_or_else(|| format!("unknown state `{}` at line {}", t.name, t.pos.line))
        };
        let mut st = Vec::with_capacity(n);
        for (i, s) in chart.states.iter().enumerate() {
            let is_hist = |c: &usize| matches!(chart.states[*c].kind, StateKind::History(_));
            let children: Vec<usize> = s.children.iter().copied().filter(|c| !is_hist(c)).collect();
            let history: Vec<usize> = s.children.iter().copied().filter(is_hist).collect();
            let kind = match s.kind {
                StateKind::Parallel => Kind::Parallel,
                StateKind::Final => Kind::Final,
                StateKind::History(h) => Kind::History(h),
                StateKind::Normal if i == ROOT || !children.is_empty() => Kind::Compound,
                StateKind::Normal => Kind::Atomic,
            };
            let initial_targets = if i == ROOT { &chart.initial } else { &s.initial };
            let initial = if kind == Kind::Compound {
                if initial_targets.is_empty() {
                    children.first().copied().into_iter().collect()
                } else {
                    initial_targets.iter().map(resolve).collect::<Result<Vec<_>, _>>()?
                }
            } else {
                Vec::new()
            };
            let mut after: Vec<(u64, String)> = Vec::new();
            for t in &s.transitions {
                if let (Some(ms), Some(ev)) = (t.after_ms, t.events.first()) {
                    if !after.iter().any(|(_, e)| e == ev) {
                        after.push((ms, ev.clone()));
                    }
                }
            }
            st.push(CState {
                parent: s.parent.unwrap_or(NONE),
                children,
                history,
                kind,
                end: i + 1,
                initial,
                transitions: Vec::new(),
                after,
                invokes: Vec::new(),
            });
        }
        // Subtree ends: states are in pre-order, so a parent's range covers its children's.
        for i in (1..n).rev() {
            let p = st[i].parent;
            if p != NONE {
                st[p].end = st[p].end.max(st[i].end);
            }
        }
        let mut tr = Vec::new();
        let mut inv = Vec::new();
        let mut invoke_by_id = HashMap::new();
        for (i, s) in chart.states.iter().enumerate() {
            for (k, t) in s.transitions.iter().enumerate() {
                let targets = t.targets.iter().map(resolve).collect::<Result<Vec<_>, _>>()?;
                let events = t
                    .events
                    .iter()
                    .map(|e| e.strip_suffix(".*").unwrap_or(e).trim_end_matches('.').to_string())
                    .collect();
                st[i].transitions.push(tr.len());
                tr.push(CTrans {
                    source: i,
                    state_slot: k,
                    events,
                    targets,
                    internal: t.internal,
                    static_domain: None,
                });
            }
            for (k, v) in s.invokes.iter().enumerate() {
                invoke_by_id.insert(v.id.clone(), inv.len());
                st[i].invokes.push(inv.len());
                inv.push(CInvoke { state: i, slot: k, active: false, timeout_seq: None });
            }
        }
        let mut data = Vars::default();
        for d in &chart.data {
            flatten_into(&d.name, &d.value, &mut data);
        }
        let uses_event_vars = uses_event(&chart);
        let mut me = Interpreter {
            st,
            tr,
            inv,
            invoke_by_id,
            id_map,
            active: vec![false; n],
            config: Vec::new(),
            history_value: HashMap::new(),
            states_to_invoke: Vec::new(),
            internal: VecDeque::new(),
            external: VecDeque::new(),
            timers: HashMap::new(),
            heap: BinaryHeap::new(),
            state_timers: vec![Vec::new(); n],
            next_seq: 0,
            now_ms: 0,
            data,
            event_vars: Vars::default(),
            uses_event_vars,
            running: false,
            started: false,
            final_state: None,
            final_config: Vec::new(),
            tracing: true,
            macrosteps: 0,
            transitions_taken: 0,
            buf_enabled: Vec::new(),
            buf_exit: Vec::new(),
            buf_enter: Vec::new(),
            buf_default: Vec::new(),
            chart,
        };
        for t in 0..me.tr.len() {
            let has_history = me.tr[t].targets.iter().any(|&s| matches!(me.st[s].kind, Kind::History(_)));
            if !has_history {
                me.tr[t].static_domain = Some(me.transition_domain(t));
            }
        }
        Ok(me)
    }

    /// Turns the per-macrostep records of entries, exits, transitions and content on or off.
    /// Effects for the outside (say, send to a node, log, skills, errors) are always recorded.
    pub fn set_tracing(&mut self, on: bool) {
        self.tracing = on;
    }
    pub fn chart(&self) -> &Chart {
        &self.chart
    }
    pub fn now_ms(&self) -> u64 {
        self.now_ms
    }
    pub fn is_running(&self) -> bool {
        self.running
    }
    pub fn macrosteps(&self) -> u64 {
        self.macrosteps
    }
    /// Transitions taken so far (microstep transitions, summed).
    pub fn transitions_taken(&self) -> u64 {
        self.transitions_taken
    }
    /// The top-level final state reached, if any.
    pub fn final_state(&self) -> Option<&str> {
        self.final_state.map(|s| self.chart.states[s].id.as_str())
    }
    /// Active states in document order (at halt: the configuration when the final state was entered).
    pub fn configuration(&self) -> Vec<&str> {
        let c = if self.final_state.is_some() { &self.final_config } else { &self.config };
        c.iter().map(|&s| self.chart.states[s].id.as_str()).collect()
    }
    pub fn is_active(&self, id: &str) -> bool {
        self.id_map.get(id).is_some_and(|&i| self.active[i])
    }
    /// The context data as JSON (flattened names for objects).
    pub fn data_json(&self) -> serde_json::Map<String, serde_json::Value> {
        let mut keys: Vec<&String> = self.data.keys().collect();
        keys.sort();
        keys.into_iter().map(|k| (k.clone(), value_to_json(&self.data[k]))).collect()
    }
    /// When the next delayed event is due.
    pub fn next_timer_ms(&self) -> Option<u64> {
        self.heap.iter().filter(|Reverse((_, s))| self.timers.contains_key(s)).map(|Reverse((t, _))| *t).min()
    }

    /// Enters the initial configuration and runs the first macrostep.
    pub fn start(&mut self, runner: &mut dyn SkillRunner) -> MacrostepTrace {
        let mut trace = MacrostepTrace { time_ms: self.now_ms, ..Default::default() };
        if self.started {
            return trace;
        }
        self.started = true;
        self.running = true;
        self.macrosteps += 1;
        let mut to_enter = Vec::new();
        let mut default_entry = Vec::new();
        let mut hist_content = Vec::new();
        let initial = self.st[ROOT].initial.clone();
        for &s in &initial {
            self.add_descendant_states_to_enter(s, &mut to_enter, &mut default_entry, &mut hist_content);
        }
        for &s in &initial {
            self.add_ancestor_states_to_enter(s, ROOT, &mut to_enter, &mut default_entry, &mut hist_content);
        }
        self.enter_state_set(to_enter, hist_content, &mut trace);
        self.run_to_stability(&mut trace, runner);
        trace
    }

    /// Queues an external event (a bus event, a skill completion).
    pub fn push_event(&mut self, ev: Event) {
        self.external.push_back(ev);
    }

    /// Takes one external event, if any, and runs its macrostep.
    pub fn step(&mut self, runner: &mut dyn SkillRunner) -> Option<MacrostepTrace> {
        if !self.running {
            self.external.clear();
            return None;
        }
        let ev = self.external.pop_front()?;
        Some(self.macrostep(ev, runner))
    }

    /// Runs macrosteps until the external queue is empty.
    pub fn run_pending(&mut self, runner: &mut dyn SkillRunner) -> Vec<MacrostepTrace> {
        let mut out = Vec::new();
        while let Some(t) = self.step(runner) {
            out.push(t);
        }
        out
    }

    /// Moves time to `t_ms`: queued events run first, then each due delayed event in order
    /// of due time (then of scheduling), each at its own due time and as its own macrostep.
    pub fn advance_to(&mut self, t_ms: u64, runner: &mut dyn SkillRunner) -> Vec<MacrostepTrace> {
        let mut out = self.run_pending(runner);
        while self.running {
            let Some(&Reverse((due, seq))) = self.heap.peek() else {
                break;
            };
            if due > t_ms {
                break;
            }
            self.heap.pop();
            let Some(timer) = self.timers.remove(&seq) else {
                continue;
            };
            self.now_ms = self.now_ms.max(due);
            let ev = match timer.kind {
                TimerKind::Event(e) => e,
                TimerKind::Timeout(i) => {
                    if !self.inv[i].active {
                        continue;
                    }
                    self.inv[i].active = false;
                    self.inv[i].timeout_seq = None;
                    let id = self.invoke(i).id.clone();
                    runner.cancel(&id);
                    Event::with_data(format!("error.invoke.{id}"), serde_json::json!({"error": "timeout"}))
                }
            };
            self.external.push_back(ev);
            out.extend(self.run_pending(runner));
        }
        self.now_ms = self.now_ms.max(t_ms);
        out
    }

    fn invoke(&self, i: usize) -> &Invoke {
        &self.chart.states[self.inv[i].state].invokes[self.inv[i].slot]
    }

    fn macrostep(&mut self, ev: Event, runner: &mut dyn SkillRunner) -> MacrostepTrace {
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

    fn run_to_stability(&mut self, trace: &mut MacrostepTrace, runner: &mut dyn SkillRunner) {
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

    fn set_event(&mut self, ev: &Event) {
        if self.uses_event_vars {
            self.event_vars.clear();
            self.event_vars.insert("event.name".into(), Value::String(ev.name.clone()));
            flatten_into("event.data", &ev.data, &mut self.event_vars);
        }
    }

    fn eval(&self, e: &Expr) -> Result<Value, String> {
        let active = &self.active;
        let ids = &self.id_map;
        let f = |s: &str| ids.get(s).is_some_and(|&i| active[i]);
        let scope = Scope { data: &self.data, event: &self.event_vars, in_state: &f };
        e.eval(&scope).map_err(|err| format!("`{}` (line {}): {err}", e.source, e.pos.line))
    }

    fn eval_spec(&self, v: &ValueSpec) -> Result<serde_json::Value, String> {
        match v {
            ValueSpec::Literal(j) => Ok(j.clone()),
            ValueSpec::Expr(e) => self.eval(e).map(|v| value_to_json(&v)),
        }
    }

    fn raise_error(&mut self, message: String, trace: &mut MacrostepTrace) {
        trace.actions.push(Effect::Error { message: message.clone() });
        self.internal
            .push_back(Event::with_data("error.execution", serde_json::json!({ "message": message })));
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

    fn transition_domain(&self, t: usize) -> Option<usize> {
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

    fn enter_state_set(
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

    fn add_descendant_states_to_enter(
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

    fn add_ancestor_states_to_enter(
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

    fn schedule(&mut self, delay_ms: u64, kind: TimerKind, send_id: Option<String>) -> u64 {
        let seq = self.next_seq;
        self.next_seq += 1;
        self.heap.push(Reverse((self.now_ms.saturating_add(delay_ms), seq)));
        self.timers.insert(seq, Timer { kind, send_id });
        seq
    }

    fn start_invoke(&mut self, i: usize, trace: &mut MacrostepTrace, runner: &mut dyn SkillRunner) {
        let chart = self.chart.clone();
        let inv = &chart.states[self.inv[i].state].invokes[self.inv[i].slot];
        let mut args = serde_json::Map::new();
        for (name, _, spec) in &inv.with {
            match self.eval_spec(spec) {
                Ok(v) => {
                    args.insert(name.clone(), v);
                }
                Err(msg) => {
                    self.raise_error(format!("invoke `{}`: {msg}", inv.id), trace);
                    return;
                }
            }
        }
        let args = serde_json::Value::Object(args);
        runner.start(&inv.id, &inv.skill, &args);
        trace.actions.push(Effect::StartSkill { invoke_id: inv.id.clone(), skill: inv.skill.clone(), args });
        self.inv[i].active = true;
        if let Some(ms) = inv.timeout_ms {
            self.inv[i].timeout_seq = Some(self.schedule(ms, TimerKind::Timeout(i), None));
        }
    }

    fn cancel_invoke(&mut self, i: usize, trace: &mut MacrostepTrace, runner: &mut dyn SkillRunner) {
        if !self.inv[i].active {
            return;
        }
        self.inv[i].active = false;
        if let Some(seq) = self.inv[i].timeout_seq.take() {
            self.timers.remove(&seq);
        }
        let id = self.invoke(i).id.clone();
        runner.cancel(&id);
        trace.actions.push(Effect::CancelSkill { invoke_id: id });
    }

    /// Runs a block of executable content; an error stops the block and raises `error.execution`.
    fn execute_content(&mut self, actions: &[Action], trace: &mut MacrostepTrace) {
        for a in actions {
            if let Err(msg) = self.execute(a, trace) {
                self.raise_error(msg, trace);
                return;
            }
        }
    }

    fn execute(&mut self, a: &Action, trace: &mut MacrostepTrace) -> Result<(), String> {
        match &a.kind {
            ActionKind::Raise { event } => {
                self.internal.push_back(Event::new(event.clone()));
                if self.tracing {
                    trace.actions.push(Effect::Raise { event: event.clone() });
                }
            }
            ActionKind::Assign { location, value } => {
                let v = match value {
                    ValueSpec::Literal(j) => {
                        flatten_into(location, j, &mut self.data);
                        json_to_value(j)
                    }

                    ValueSpec::Expr(e) => {
                        let v = self.eval(e)?;
                        self.data.insert(location.clone(), v.clone());
                        v
                    }
                };
                if self.tracing {
                    trace
                        .actions
                        .push(Effect::Assign { location: location.clone(), value: value_to_json(&v) });
                }
            }
            ActionKind::Log { label, value } => {
                let v = self.eval_spec(value)?;
                trace.actions.push(Effect::Log { label: label.clone(), value: v });
            }
            ActionKind::Say { text } => trace.actions.push(Effect::Say { text: text.clone() }),
            ActionKind::If { branches, otherwise } => {
                for (cond, body) in branches {
                    match self.eval(cond)? {
                        Value::Boolean(true) => {
                            self.execute_content(body, trace);
                            return Ok(());
                        }
                        Value::Boolean(false) => {}
                        v => {
                            return Err(format!(
                                "condition `{}` gave {} instead of true or false",
                                cond.source,
                                value_to_json(&v)
                            ))
                        }
                    }
                }
                self.execute_content(otherwise, trace);
            }
            ActionKind::Cancel { id } => {
                let seqs: Vec<u64> = self
                    .timers
                    .iter()
                    .filter(|(_, t)| t.send_id.as_deref() == Some(id))
                    .map(|(s, _)| *s)
                    .collect();
                for s in seqs {
                    self.timers.remove(&s);
                }
                if self.tracing {
                    trace.actions.push(Effect::Cancel { send_id: id.clone() });
                }
            }
            ActionKind::Send { event, target, delay, id, data } => {
                let mut obj = serde_json::Map::new();
                for (k, v) in data {
                    obj.insert(k.clone(), self.eval_spec(v)?);
                }
                let data =
                    if obj.is_empty() { serde_json::Value::Null } else { serde_json::Value::Object(obj) };
                let delay_ms = match delay {
                    None => 0,
                    Some(Delay::Ms(ms)) => *ms,
                    Some(Delay::Expr(e)) => match self.eval(e)? {
                        Value::String(s) => {
                            parse_duration_ms(&s).map_err(|m| format!("delayexpr `{}`: {m}", e.source))?
                        }
                        Value::Int(i) if i >= 0 => i as u64,
                        Value::Float(f) if f >= 0.0 && f.is_finite() => f as u64,
                        v => {
                            return Err(format!(
                                "delayexpr `{}` gave {} instead of a duration",
                                e.source,
                                value_to_json(&v)
                            ))
                        }
                    },
                };
                let ev = Event { name: event.clone(), data: data.clone() };
                match target.as_deref() {
                    None | Some("#_external") => {
                        if delay.is_some() {
                            self.schedule(delay_ms, TimerKind::Event(ev), id.clone());
                        } else {
                            self.external.push_back(ev);
                        }
                        if self.tracing {
                            trace.actions.push(Effect::Send {
                                event: event.clone(),
                                target: None,
                                delay_ms,
                                data,
                            });
                        }
                    }
                    Some("#_internal") => {
                        self.internal.push_back(ev);
                        if self.tracing {
                            trace.actions.push(Effect::Send {
                                event: event.clone(),
                                target: target.clone(),
                                delay_ms,
                                data,
                            });
                        }
                    }
                    Some(node) => trace.actions.push(Effect::Send {
                        event: event.clone(),
                        target: Some(node.to_string()),
                        delay_ms,
                        data,
                    }),
                }
            }
        }
        Ok(())
    }
}

fn uses_event(chart: &Chart) -> bool {
    fn acts(a: &[Action]) -> bool {
        a.iter().any(|a| match &a.kind {
            ActionKind::Assign { value: ValueSpec::Expr(e), .. }
            | ActionKind::Log { value: ValueSpec::Expr(e), .. } => e.source.contains("event"),
            ActionKind::If { branches, otherwise } => {
                branches.iter().any(|(c, b)| c.source.contains("event") || acts(b)) || acts(otherwise)
            }
            ActionKind::Send { data, delay, .. } => {
                data.iter().any(|(_, v)| matches!(v, ValueSpec::Expr(e) if e.source.contains("event")))
                    || matches!(delay, Some(Delay::Expr(e)) if e.source.contains("event"))
            }
            _ => false,
        })
    }
    chart.states.iter().any(|s| {
        acts(&s.entry)
            || acts(&s.exit)
            || s.transitions
                .iter()
                .any(|t| t.guard.as_ref().is_some_and(|g| g.source.contains("event")) || acts(&t.actions))
            || s.invokes.iter().any(|i| {
                i.with.iter().any(|(_, _, v)| matches!(v, ValueSpec::Expr(e) if e.source.contains("event")))
            })
    })
}
