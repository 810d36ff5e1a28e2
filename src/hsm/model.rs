//! The chart model: what YAML and SCXML documents load into, and what the checker, the
//! interpreter, the renderers and the SCXML exporter read.
//!
//! States sit in one vector in document order (pre-order), index 0 being the chart's root
//! (SCXML's `<scxml>` element). Every element keeps the position of the node it came from.

use super::diagnostic::Pos;
use super::expr::Expr;

pub type StateIdx = usize;
pub const ROOT: StateIdx = 0;

#[derive(Debug, Clone)]
pub struct Chart {
    pub name: String,
    pub description: Option<String>,
    /// File the chart came from, for messages.
    pub file: String,
    /// Targets of the chart's initial transition; empty = the first top-level state.
    pub initial: Vec<Target>,
    pub data: Vec<DataDecl>,
    pub states: Vec<State>,
}

#[derive(Debug, Clone)]
pub struct DataDecl {
    pub name: String,
    pub value: serde_json::Value,
    pub pos: Pos,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HistoryKind {
    Shallow,
    Deep,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateKind {
    /// Atomic when it has no children, compound otherwise.
    Normal,
    Parallel,
    Final,
    History(HistoryKind),
}

/// What a top-level final state says about the run: the chart achieved its goal, or not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    Success,
    Failure,
}

impl Outcome {
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::Failure => "failure",
        }
    }
}

#[derive(Debug, Clone)]
pub struct State {
    pub id: String,
    pub pos: Pos,
    pub parent: Option<StateIdx>,
    pub children: Vec<StateIdx>,
    pub kind: StateKind,
    /// `initial:` of a compound state; empty = first child in document order.
    pub initial: Vec<Target>,
    pub entry: Vec<Action>,
    pub exit: Vec<Action>,
    /// For a history state: exactly its default transition (no event, no guard).
    pub transitions: Vec<Transition>,
    pub invokes: Vec<Invoke>,
    /// A final state's outcome as written (`final: success | failure`); `None` for `final:
    /// true` (a success) and for every other state.
    pub outcome: Option<Outcome>,
    pub description: Option<String>,
}

impl State {
    pub fn new(id: &str, pos: Pos, parent: Option<StateIdx>, kind: StateKind) -> Self {
        State {
            id: id.to_string(),
            pos,
            parent,
            children: Vec::new(),
            kind,
            initial: Vec::new(),
            entry: Vec::new(),
            exit: Vec::new(),
            transitions: Vec::new(),
            invokes: Vec::new(),
            outcome: None,
            description: None,
        }
    }
}

impl State {
    /// The outcome of a run that ends in this final state: as marked, else a success.
    pub fn final_outcome(&self) -> Outcome {
        self.outcome.unwrap_or(Outcome::Success)
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Target {
    pub name: String,
    pub pos: Pos,
}

#[derive(Debug, Clone)]
pub struct Transition {
    pub pos: Pos,
    /// Event descriptors; empty = eventless (`always`).
    pub events: Vec<String>,
    pub guard: Option<Expr>,
    /// Empty = targetless.
    pub targets: Vec<Target>,
    pub internal: bool,
    pub actions: Vec<Action>,
    /// Set for `after:` transitions: the delay after entry of the source state.
    pub after_ms: Option<u64>,
}

impl Transition {
    pub fn new(pos: Pos) -> Self {
        Transition {
            pos,
            events: Vec::new(),
            guard: None,
            targets: Vec::new(),
            internal: false,
            actions: Vec::new(),
            after_ms: None,
        }
    }
}

/// A literal value or an expression evaluated when the content runs.
#[derive(Debug, Clone)]
pub enum ValueSpec {
    Literal(serde_json::Value),
    Expr(Expr),
}

#[derive(Debug, Clone)]
pub enum Delay {
    Ms(u64),
    Expr(Expr),
}

#[derive(Debug, Clone)]
pub struct Action {
    pub pos: Pos,
    pub kind: ActionKind,
}

#[derive(Debug, Clone)]
pub enum ActionKind {
    Raise {
        event: String,
    },
    /// Without target and delay: to this chart's external queue; with a target: to that node.
    Send {
        event: String,
        target: Option<String>,
        delay: Option<Delay>,
        id: Option<String>,
        data: Vec<(String, ValueSpec)>,
    },
    Cancel {
        id: String,
    },
    Assign {
        location: String,
        value: ValueSpec,
    },
    Log {
        label: Option<String>,
        value: ValueSpec,
    },
    If {
        branches: Vec<(Expr, Vec<Action>)>,
        otherwise: Vec<Action>,
    },
    Say {
        text: String,
    },
}

#[derive(Debug, Clone)]
pub struct Invoke {
    pub pos: Pos,
    pub id: String,
    pub skill: String,
    pub skill_pos: Pos,
    /// Goal arguments: literals, or expressions written as `"=EXPR"`.
    pub with: Vec<(String, Pos, ValueSpec)>,
    pub timeout_ms: Option<u64>,
    /// The node to ask (e.g. `hand/right`), when several serve the skill; default: any.
    pub node: Option<String>,
}

impl Chart {
    pub fn is_compound(&self, s: StateIdx) -> bool {
        s == ROOT || (self.states[s].kind == StateKind::Normal && !self.states[s].children.is_empty())
    }
    pub fn index_of(&self, id: &str) -> Option<StateIdx> {
        self.states.iter().skip(1).position(|s| s.id == id).map(|i| i + 1)
    }
    /// Every transition with its source state, in document order.
    pub fn transitions(&self) -> impl Iterator<Item = (StateIdx, &Transition)> {
        self.states.iter().enumerate().flat_map(|(i, s)| s.transitions.iter().map(move |t| (i, t)))
    }
}
