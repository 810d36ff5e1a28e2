//! What one macrostep did, as a serde record: the lead's node publishes these on
//! `ambidex/<cell>/hsm/trace` and writes them as JSON lines.

use serde::Serialize;

/// An event as it entered the interpreter.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Event {
    pub name: String,
    #[serde(default, skip_serializing_if = "serde_json::Value::is_null")]
    pub data: serde_json::Value,
}

impl Event {
    pub fn new(name: impl Into<String>) -> Self {
        Event { name: name.into(), data: serde_json::Value::Null }
    }
    pub fn with_data(name: impl Into<String>, data: serde_json::Value) -> Self {
        Event { name: name.into(), data }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TransitionRecord {
    pub source: String,
    /// The event descriptors of the transition; None for an eventless one.
    pub event: Option<String>,
    pub targets: Vec<String>,
}

/// Executable content that ran, and effects for the world outside the interpreter.
/// `Say`, `Send` (with a target) and `Log` are the effects the node must carry out;
/// skill starts and cancels also go through [`super::interpreter::SkillRunner`].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Effect {
    Raise {
        event: String,
    },
    /// `target` None: to this chart's own external queue (possibly delayed).
    Send {
        event: String,
        target: Option<String>,
        delay_ms: u64,
        data: serde_json::Value,
    },
    Cancel {
        send_id: String,
    },
    Assign {
        location: String,
        value: serde_json::Value,
    },
    Log {
        label: Option<String>,
        value: serde_json::Value,
    },
    Say {
        text: String,
    },
    StartSkill {
        invoke_id: String,
        skill: String,
        args: serde_json::Value,
    },
    CancelSkill {
        invoke_id: String,
    },
    /// An `error.execution` (or a runaway step) with its message.
    Error {
        message: String,
    },
}

/// One macrostep: everything between taking an external event (or starting) and being stable.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct MacrostepTrace {
    pub time_ms: u64,
    /// The external event that started it; None for the start of the chart.
    pub event: Option<Event>,
    /// Internal events taken during the macrostep, in order.
    pub internal_events: Vec<String>,
    pub transitions: Vec<TransitionRecord>,
    pub exited: Vec<String>,
    pub entered: Vec<String>,
    pub actions: Vec<Effect>,
}
