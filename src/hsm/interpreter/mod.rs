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
//!
//! The pieces, one file each:
//! - `compile.rs`: the checked chart turned into index tables (states in document order with
//!   their subtree ranges, transitions with resolved targets and static domains, invocations).
//! - `algorithm.rs`: the Appendix D algorithm proper: macrostep and microstep, transition
//!   selection and conflicts, exit and entry sets, history, `done.state.ID` events.
//! - `executable.rs`: executable content (`raise`, `assign`, `log`, `say`, `if`, `send`,
//!   `cancel`) and the evaluation of expressions against the context data.
//! - `invoke.rs`: skills bound to states, started after a macrostep and cancelled on exit.
//! - `timers.rs`: delayed events (`send` with a delay, `after:` transitions) and invoke timeouts.
//!
//! This file holds the interpreter's state and what the host calls.

mod algorithm;
mod compile;
mod executable;
mod invoke;
mod timers;

use super::expr::{value_to_json, Vars};
use super::model::*;
use super::trace::{Event, MacrostepTrace};
use compile::{CInvoke, CState, CTrans};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, VecDeque};
use std::sync::Arc;
use timers::{Timer, TimerKind};

/// Starts and cancels skills for the interpreter. The lead's implementation talks to the bus;
/// completion must come back later as an event `done.invoke.ID` / `error.invoke.ID`.
pub trait SkillRunner {
    /// Starts `skill` with the goal `args`, on `node` when the chart names one.
    fn start(&mut self, invoke_id: &str, skill: &str, node: Option<&str>, args: &serde_json::Value);
    fn cancel(&mut self, invoke_id: &str);
}

/// A runner that does nothing (charts without skills, benchmarks).
pub struct NoSkills;
impl SkillRunner for NoSkills {
    fn start(&mut self, _: &str, _: &str, _: Option<&str>, _: &serde_json::Value) {}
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

impl Interpreter {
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
    /// The outcome of the top-level final state reached (`final: success | failure`; `final:
    /// true` is a success), `None` while none is.
    pub fn outcome(&self) -> Option<crate::hsm::model::Outcome> {
        self.final_state.map(|s| self.chart.states[s].final_outcome())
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
}
