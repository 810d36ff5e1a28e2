//! Executable content (`raise`, `assign`, `log`, `say`, `if`, `send`, `cancel`) and the
//! evaluation of expressions against the context data, the current event and `In(state)`.

use super::super::duration::parse_duration_ms;
use super::super::expr::{flatten_into, json_to_value, value_to_json, Expr, Scope, Value};
use super::super::model::*;
use super::super::trace::{Effect, Event, MacrostepTrace};
use super::timers::TimerKind;
use super::Interpreter;

impl Interpreter {
    pub(super) fn set_event(&mut self, ev: &Event) {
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

    pub(super) fn eval_spec(&self, v: &ValueSpec) -> Result<serde_json::Value, String> {
        match v {
            ValueSpec::Literal(j) => Ok(j.clone()),
            ValueSpec::Expr(e) => self.eval(e).map(|v| value_to_json(&v)),
        }
    }

    pub(super) fn raise_error(&mut self, message: String, trace: &mut MacrostepTrace) {
        trace.actions.push(Effect::Error { message: message.clone() });
        self.internal
            .push_back(Event::with_data("error.execution", serde_json::json!({ "message": message })));
    }

    /// Runs a block of executable content; an error stops the block and raises `error.execution`.
    pub(super) fn execute_content(&mut self, actions: &[Action], trace: &mut MacrostepTrace) {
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
