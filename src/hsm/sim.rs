//! Headless runs on simulated time (`ambidex chart run`): delays elapse at once, in order.
//!
//! The events script has one command per line (`#` starts a comment):
//! - `at TIME EVENT [JSON]` — deliver EVENT (with JSON data) at simulated TIME (`1.5s`, `200ms`).
//! - `skill NAME done|error [after DURATION] [JSON]` — how the next invocation of skill NAME
//!   ends: `done.invoke.ID` or `error.invoke.ID` with JSON as data, DURATION after it started.
//!   Rules for one skill are used in order; the last one is reused once the others are used.
//!   A skill without a rule completes `done` after 1 s with no data.
//!
//! At equal times: due delayed events (`after`, `send` with delay, timeouts) first, then
//! script events in file order, then skill completions in start order.

use super::duration::parse_duration_ms;
use super::interpreter::{Interpreter, SkillRunner};
use super::model::Chart;
use super::skill_catalogue::{error_fields, mismatches, SkillCatalogue};
use super::skill_run::{RunEvent, RunOutcome as SkillOutcome, SkillRun};
use super::trace::{Event, MacrostepTrace};
use statig::blocking::{IntoStateMachineExt, StateMachine};
use std::collections::{BTreeMap, VecDeque};
use std::sync::Arc;

/// A problem in an events script, with its line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}:{col}: error: {message}")]
pub struct ScriptError {
    pub file: String,
    pub line: u32,
    pub col: u32,
    pub message: String,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ScriptEvent {
    pub time_ms: u64,
    pub event: Event,
}

#[derive(Debug, Clone, PartialEq)]
pub struct SkillRule {
    /// The script line it came from (1-based; 0 for the default rule).
    pub line: u32,
    pub ok: bool,
    pub after_ms: u64,
    pub data: serde_json::Value,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Script {
    /// Sorted by time (stable: file order at equal times).
    pub events: Vec<ScriptEvent>,
    pub skills: BTreeMap<String, Vec<SkillRule>>,
}

pub const DEFAULT_SKILL_MS: u64 = 1000;

impl Script {
    pub fn parse(text: &str, file: &str) -> Result<Script, ScriptError> {
        let mut s = Script::default();
        for (n, raw) in text.lines().enumerate() {
            let line = raw.split_once('#').map_or(raw, |(a, _)| a);
            let err = |col: usize, message: String| ScriptError {
                file: file.to_string(),
                line: n as u32 + 1,
                col: col as u32 + 1,
                message,
            };
            let words: Vec<(usize, &str)> = word_spans(line);
            let Some(&(c0, cmd)) = words.first() else {
                continue;
            };
            let json_at = |k: usize| -> Result<serde_json::Value, ScriptError> {
                match words.get(k) {
                    None => Ok(serde_json::Value::Null),
                    Some(&(c, _)) => serde_json::from_str(line[c..].trim())
                        .map_err(|e| err(c, format!("bad JSON data: {e}"))),
                }
            };
            match cmd {
                "at" => {
                    let (tc, t) =
                        *words.get(1).ok_or_else(|| err(c0, "expected `at TIME EVENT [JSON]`".into()))?;
                    let time_ms = parse_duration_ms(t).map_err(|m| err(tc, m))?;
                    let (_, name) = *words
                        .get(2)
                        .ok_or_else(|| err(tc, "expected an event name after the time".into()))?;
                    let data = json_at(3)?;
                    s.events.push(ScriptEvent { time_ms, event: Event::with_data(name, data) });
                }
                "skill" => {
                    let (nc, name) = *words.get(1).ok_or_else(|| {
                        err(c0, "expected `skill NAME done|error [after DURATION] [JSON]`".into())
                    })?;
                    let (oc, outcome) = *words
                        .get(2)
                        .ok_or_else(|| err(nc, "expected `done` or `error` after the skill name".into()))?;
                    let ok = match outcome {
                        "done" => true,
                        "error" => false,
                        _ => return Err(err(oc, format!("expected `done` or `error`, found `{outcome}`"))),
                    };
                    let mut k = 3;
                    let mut after_ms = 0;
                    if words.get(3).map(|w| w.1) == Some("after") {
                        let (dc, d) = *words
                            .get(4)
                            .ok_or_else(|| err(words[3].0, "expected a duration after `after`".into()))?;
                        after_ms = parse_duration_ms(d).map_err(|m| err(dc, m))?;
                        k = 5;
                    }
                    let data = json_at(k)?;
                    s.skills.entry(name.to_string()).or_default().push(SkillRule {
                        line: n as u32 + 1,
                        ok,
                        after_ms,
                        data,
                    });
                }
                _ => return Err(err(c0, format!("unknown command `{cmd}`; expected `at` or `skill`"))),
            }
        }
        s.events.sort_by_key(|e| e.time_ms);
        Ok(s)
    }
}

impl Script {
    /// Checks the `skill` rules against a catalogue: a `done` rule's data against the skill's
    /// result type, an `error` rule's against the failure's fields (`error`, `kind`), and, when
    /// the catalogue is complete, that the skill exists. Errors and warnings (`FILE:LINE:1:
    /// warning: ...`) name the script line.
    pub fn validate(&self, catalogue: &SkillCatalogue, file: &str) -> (Vec<ScriptError>, Vec<String>) {
        let mut out = Vec::new();
        let mut warnings = Vec::new();
        let mut errors = error_fields();
        for f in errors.values_mut() {
            f.required = false;
        }
        for (name, rules) in &self.skills {
            let spec = catalogue.skills.get(name);
            for r in rules {
                let err =
                    |message: String| ScriptError { file: file.to_string(), line: r.line, col: 1, message };
                let Some(spec) = spec else {
                    if catalogue.complete {
                        out.push(err(format!(
                            "skill `{name}` is not served by this build nor in the skill catalogue"
                        )));
                    }
                    break;
                };
                let (fields, what) =
                    if r.ok { (spec.result.as_ref(), "result") } else { (Some(&errors), "failure") };
                let Some(fields) = fields else { continue };
                if r.data.is_null() {
                    if r.ok && fields.values().any(|f| f.required) {
                        let names: Vec<&str> = fields.keys().map(String::as_str).collect();
                        warnings.push(format!(
                            "{file}:{}:1: warning: `skill {name} done` gives no result, but `{name}` always returns one ({}); give it as JSON so that what the chart reads of it is checked",
                            r.line,
                            names.join(", ")
                        ));
                    }
                    continue;
                }
                for m in mismatches(fields, &r.data, what) {
                    out.push(err(format!("`skill {name}`: {m}")));
                }
            }
        }
        out.sort_by_key(|e| e.line);
        (out, warnings)
    }
}

fn word_spans(line: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in line.char_indices() {
        match (c.is_whitespace(), start) {
            (true, Some(s)) => {
                out.push((s, &line[s..i]));
                start = None;
            }
            (false, None) => start = Some(i),
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, &line[s..]));
    }
    out
}

/// Skill runner on simulated time: completes invocations per the script's `skill` rules.
#[derive(Default)]
pub struct SimSkillRunner {
    /// Lifecycle of each invocation (statig): a cancelled run cannot complete afterwards.
    runs: BTreeMap<String, StateMachine<SkillRun>>,
    rules: BTreeMap<String, VecDeque<SkillRule>>,
    /// (due time, start order, invoke id, completion event)
    pending: Vec<(u64, u64, String, Event)>,
    seq: u64,
    pub now_ms: u64,
    /// Log of `start ID SKILL ARGS` / `cancel ID`.
    pub calls: Vec<String>,
}

impl SimSkillRunner {
    pub fn new(script: &Script) -> Self {
        SimSkillRunner {
            rules: script.skills.iter().map(|(k, v)| (k.clone(), v.iter().cloned().collect())).collect(),
            ..Default::default()
        }
    }
    pub fn next_due_ms(&self) -> Option<u64> {
        self.pending.iter().map(|p| p.0).min()
    }
    /// Completions due at or before `t_ms`, in (due, start) order.
    pub fn take_due(&mut self, t_ms: u64) -> Vec<Event> {
        self.pending.sort_by_key(|p| (p.0, p.1));
        let n = self.pending.iter().take_while(|p| p.0 <= t_ms).count();
        let due: Vec<_> = self.pending.drain(..n).collect();
        let mut out = Vec::new();
        for (_, _, id, ev) in due {
            let Some(run) = self.runs.get_mut(&id) else {
                continue;
            };
            let ok = ev.name.starts_with("done.");
            run.handle(&if ok { RunEvent::Succeed } else { RunEvent::Fail });
            let want = if ok { SkillOutcome::Succeeded } else { SkillOutcome::Failed };
            if run.inner().outcome == Some(want) {
                out.push(ev);
            }
        }
        out
    }
}

impl SkillRunner for SimSkillRunner {
    fn start(&mut self, invoke_id: &str, skill: &str, node: Option<&str>, args: &serde_json::Value) {
        let on = node.map(|n| format!(" on {n}")).unwrap_or_default();
        self.calls.push(format!("start {invoke_id} {skill}{on} {args}"));
        let mut run = SkillRun::default().state_machine();
        run.handle(&RunEvent::Start);
        self.runs.insert(invoke_id.to_string(), run);
        let rule = match self.rules.get_mut(skill) {
            Some(q) if q.len() > 1 => q.pop_front(),
            Some(q) => q.front().cloned(),
            None => None,
        }
        .unwrap_or(SkillRule {
            line: 0,
            ok: true,
            after_ms: DEFAULT_SKILL_MS,
            data: serde_json::Value::Null,
        });
        let name = format!("{}.invoke.{invoke_id}", if rule.ok { "done" } else { "error" });
        self.seq += 1;
        self.pending.push((
            self.now_ms + rule.after_ms,
            self.seq,
            invoke_id.to_string(),
            Event::with_data(name, rule.data),
        ));
    }
    fn cancel(&mut self, invoke_id: &str) {
        self.calls.push(format!("cancel {invoke_id}"));
        if let Some(run) = self.runs.get_mut(invoke_id) {
            run.handle(&RunEvent::Cancel);
        }
        self.pending.retain(|p| p.2 != invoke_id);
    }
}

/// How a simulated run ended.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    pub final_state: Option<String>,
    /// The final state's outcome; `None` when none was reached.
    pub outcome: Option<super::model::Outcome>,
    pub configuration: Vec<String>,
    pub macrosteps: u64,
    pub time_ms: u64,
    pub traces: Vec<MacrostepTrace>,
    pub skill_calls: Vec<String>,
}

/// Runs `chart` on simulated time until a top-level final state, until nothing more can
/// happen, or until `max_time_ms`.
pub fn run_simulated(chart: Arc<Chart>, script: &Script, max_time_ms: u64) -> Result<RunOutcome, String> {
    let mut it = Interpreter::new(chart)?;
    let mut runner = SimSkillRunner::new(script);
    let mut traces = vec![it.start(&mut runner)];
    let mut si = 0;
    while it.is_running() {
        let next = [script.events.get(si).map(|e| e.time_ms), runner.next_due_ms(), it.next_timer_ms()]
            .into_iter()
            .flatten()
            .min();
        let Some(t) = next else { break };
        if t > max_time_ms {
            break;
        }
        runner.now_ms = t;
        traces.extend(it.advance_to(t, &mut runner));
        while let Some(e) = script.events.get(si).filter(|e| e.time_ms == t) {
            it.push_event(e.event.clone());
            si += 1;
        }
        traces.extend(it.run_pending(&mut runner));
        for ev in runner.take_due(t) {
            it.push_event(ev);
        }
        traces.extend(it.run_pending(&mut runner));
    }
    Ok(RunOutcome {
        final_state: it.final_state().map(str::to_string),
        outcome: it.outcome(),
        configuration: it.configuration().into_iter().map(str::to_string).collect(),
        macrosteps: it.macrosteps(),
        time_ms: it.now_ms(),
        traces,
        skill_calls: runner.calls,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cancelled_skill_never_completes_and_rules_are_used_in_order() {
        let script =
            Script::parse("skill s error after 1s\nskill s done after 2s {\"v\": 1}\n", "e").unwrap();
        let mut r = SimSkillRunner::new(&script);
        r.start("a", "s", None, &serde_json::Value::Null);
        r.start("b", "s", None, &serde_json::Value::Null);
        r.start("c", "s", None, &serde_json::Value::Null);
        r.cancel("b");
        assert_eq!(r.next_due_ms(), Some(1000));
        let evs = r.take_due(10_000);
        assert_eq!(
            evs,
            vec![
                Event::new("error.invoke.a"),
                Event::with_data("done.invoke.c", serde_json::json!({"v": 1}))
            ]
        );
        r.now_ms = 5000;
        r.start("d", "other", None, &serde_json::Value::Null);
        assert_eq!(r.take_due(5999), vec![]);
        assert_eq!(r.take_due(6000), vec![Event::new("done.invoke.d")]);
    }

    #[test]
    fn script_parses_and_reports_bad_lines() {
        let s = Script::parse("# demo\nat 2s vision.jar.visible {\"x\": 1}\nat 500ms go\nskill arm.reach error after 3s {\"why\": \"blocked\"}\n", "e.txt").unwrap();
        assert_eq!(s.events[0].time_ms, 500);
        assert_eq!(s.events[1].event.data, serde_json::json!({"x": 1}));
        assert_eq!(
            s.skills["arm.reach"][0],
            SkillRule { line: 4, ok: false, after_ms: 3000, data: serde_json::json!({"why": "blocked"}) }
        );
        let e = Script::parse("at soon go\n", "e.txt").unwrap_err();
        assert_eq!((e.line, e.col), (1, 4));
        let e = Script::parse("\n  jump 1s x\n", "e.txt").unwrap_err();
        assert_eq!(e.to_string(), "e.txt:2:3: error: unknown command `jump`; expected `at` or `skill`");
    }
}
