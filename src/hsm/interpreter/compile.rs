//! Compiling a checked chart into the interpreter's index tables: states in document order
//! (pre-order) with their kind, subtree range, initial states, transitions, `after:` delays and
//! invocations; transitions with resolved targets and, when no target is a history state, their
//! domain computed once.

use super::super::expr::{flatten_into, Vars};
use super::super::model::*;
use super::{Interpreter, NONE};
use std::collections::{BinaryHeap, HashMap, VecDeque};
use std::sync::Arc;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    Atomic,
    Compound,
    Parallel,
    Final,
    History(HistoryKind),
}

pub(super) struct CState {
    pub(super) parent: usize,
    /// Child states without history pseudo-states.
    pub(super) children: Vec<usize>,
    pub(super) history: Vec<usize>,
    pub(super) kind: Kind,
    /// One past the last descendant in document order.
    pub(super) end: usize,
    pub(super) initial: Vec<usize>,
    pub(super) transitions: Vec<usize>,
    /// (delay, event name) of `after:` transitions.
    pub(super) after: Vec<(u64, String)>,
    pub(super) invokes: Vec<usize>,
}

pub(super) struct CTrans {
    pub(super) source: usize,
    pub(super) state_slot: usize,
    /// Descriptors without a trailing `.*`; `*` matches everything.
    pub(super) events: Vec<String>,
    pub(super) targets: Vec<usize>,
    pub(super) internal: bool,
    /// The domain when no target is a history state (None = targetless).
    pub(super) static_domain: Option<Option<usize>>,
}

pub(super) struct CInvoke {
    pub(super) state: usize,
    pub(super) slot: usize,
    pub(super) active: bool,
    pub(super) timeout_seq: Option<u64>,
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
