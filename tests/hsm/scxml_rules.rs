//! One small chart per SCXML 1.0 rule, asserting the exact order of entries, exits and actions.

use ambidex::hsm::interpreter::{Interpreter, SkillRunner};
use ambidex::hsm::load::{load_str, SourceFormat};
use ambidex::hsm::trace::{Effect, Event, MacrostepTrace};
use std::sync::Arc;

#[derive(Default)]
struct Recorder {
    calls: Vec<String>,
}
impl SkillRunner for Recorder {
    fn start(&mut self, id: &str, skill: &str, _node: Option<&str>, args: &serde_json::Value) {
        self.calls.push(format!("start {id} {skill} {args}"));
    }
    fn cancel(&mut self, id: &str) {
        self.calls.push(format!("cancel {id}"));
    }
}

fn interp(yaml: &str) -> Interpreter {
    let loaded = load_str(yaml, "test.yaml", SourceFormat::Yaml, None).unwrap_or_else(|e| panic!("{e}"));
    Interpreter::new(Arc::new(loaded.chart)).unwrap()
}

/// Entries, exits and logged texts in the order they happened: `+s`, `-s`, `log`.
fn steps(t: &MacrostepTrace) -> Vec<String> {
    // Entries/exits are recorded per state, logs per action; rebuild one ordered list from the
    // logs that charts below write in entry/exit actions, and check entered/exited separately.
    t.actions
        .iter()
        .filter_map(|a| match a {
            Effect::Log { value, .. } => Some(value.as_str().unwrap_or_default().to_string()),
            Effect::Say { text } => Some(format!("say {text}")),
            Effect::Error { .. } => Some("error".into()),
            _ => None,
        })
        .collect()
}

fn send(i: &mut Interpreter, r: &mut Recorder, name: &str) -> MacrostepTrace {
    i.push_event(Event::new(name));
    i.step(r).expect("running")
}

/// Log calls in entry and exit of every state, so order is visible in one list.
const LOGGED: &str = r#"
statechart: t
states:
  a:
    entry: [ { log: +a } ]
    exit: [ { log: -a } ]
    initial: a2
    on:
      go: { target: b1, actions: [ { log: t } ] }
    states:
      a1:
        entry: [ { log: +a1 } ]
        exit: [ { log: -a1 } ]
      a2:
        entry: [ { log: +a2 } ]
        exit: [ { log: -a2 } ]
  b:
    entry: [ { log: +b } ]
    exit: [ { log: -b } ]
    states:
      b1:
        entry: [ { log: +b1 } ]
"#;

#[test]
fn initial_entry_in_document_order_with_explicit_initial() {
    let mut i = interp(LOGGED);
    let t = i.start(&mut Recorder::default());
    assert_eq!(t.entered, vec!["a", "a2"]);
    assert_eq!(steps(&t), vec!["+a", "+a2"]);
    assert_eq!(i.configuration(), vec!["a", "a2"]);
}

#[test]
fn exit_then_transition_content_then_entry_around_the_lcca() {
    let mut i = interp(LOGGED);
    let mut r = Recorder::default();
    i.start(&mut r);
    let t = send(&mut i, &mut r, "go");
    assert_eq!(t.exited, vec!["a2", "a"]);
    assert_eq!(t.entered, vec!["b", "b1"]);
    assert_eq!(steps(&t), vec!["-a2", "-a", "t", "+b", "+b1"]);
}

#[test]
fn external_self_transition_exits_and_reenters_internal_does_not() {
    let chart = r#"
states:
  p:
    entry: [ { log: +p } ]
    exit: [ { log: -p } ]
    on:
      ext: p
      int: { target: c2, type: internal }
    states:
      c1: { entry: [ { log: +c1 } ], exit: [ { log: -c1 } ] }
      c2: { entry: [ { log: +c2 } ], exit: [ { log: -c2 } ] }
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    let t = send(&mut i, &mut r, "ext");
    assert_eq!(steps(&t), vec!["-c1", "-p", "+p", "+c1"]);
    let t = send(&mut i, &mut r, "int");
    assert_eq!(steps(&t), vec!["-c1", "+c2"]);
    assert_eq!(t.exited, vec!["c1"]);
}

#[test]
fn targetless_transition_runs_content_without_exit_or_entry() {
    let chart = r#"
data: { n: 0 }
states:
  s:
    exit: [ { log: -s } ]
    on:
      tick: { actions: [ { assign: { n: "n + 1" } }, { log: { expr: "n" } } ] }
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    let t = send(&mut i, &mut r, "tick");
    assert!(t.exited.is_empty() && t.entered.is_empty());
    assert_eq!(t.actions.last(), Some(&Effect::Log { label: None, value: serde_json::json!(1) }));
    assert_eq!(i.data_json()["n"], serde_json::json!(1));
}

#[test]
fn parallel_regions_enter_in_document_order_exit_in_reverse_and_done_state() {
    let chart = r#"
states:
  par:
    parallel: true
    entry: [ { log: +par } ]
    exit: [ { log: -par } ]
    on:
      done.state.par: end
    states:
      r1:
        entry: [ { log: +r1 } ]
        exit: [ { log: -r1 } ]
        states:
          x: { entry: [ { log: +x } ], exit: [ { log: -x } ], on: { fin: xf } }
          xf: { final: true, entry: [ { log: +xf } ], exit: [ { log: -xf } ] }
      r2:
        entry: [ { log: +r2 } ]
        exit: [ { log: -r2 } ]
        states:
          y: { entry: [ { log: +y } ], exit: [ { log: -y } ], on: { fin: yf } }
          yf: { final: true, entry: [ { log: +yf } ], exit: [ { log: -yf } ] }
  end: { final: true, entry: [ { log: +end } ] }
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    let t = i.start(&mut r);
    assert_eq!(steps(&t), vec!["+par", "+r1", "+x", "+r2", "+y"]);
    let t = send(&mut i, &mut r, "fin");
    assert_eq!(t.internal_events, vec!["done.state.r1", "done.state.r2", "done.state.par"]);
    assert_eq!(steps(&t), vec!["-y", "-x", "+xf", "+yf", "-yf", "-r2", "-xf", "-r1", "-par", "+end"]);
    assert_eq!(i.final_state(), Some("end"));
    assert!(!i.is_running());
}

#[test]
fn done_state_of_compound_when_final_child_entered() {
    let chart = r#"
states:
  c:
    on: { done.state.c: next }
    states:
      a: { on: { go: f } }
      f: { final: true }
  next: { entry: [ { log: next } ] }
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    let t = send(&mut i, &mut r, "go");
    assert_eq!(t.internal_events, vec!["done.state.c"]);
    assert_eq!(t.entered, vec!["f", "next"]);
    assert_eq!(i.configuration(), vec!["next"]);
}

const HISTORY: &str = r#"
states:
  m:
    on: { out: away }
    states:
      h: { history: shallow, target: m1 }
      hd: { history: deep, target: m1 }
      m1: { on: { next: m2 } }
      m2:
        initial: m2a
        states:
          m2a: { on: { next: m2b } }
          m2b: {}
  away:
    on: { back: h, backdeep: hd }
"#;

#[test]
fn shallow_history_restores_child_with_default_descendants() {
    let mut i = interp(HISTORY);
    let mut r = Recorder::default();
    i.start(&mut r);
    send(&mut i, &mut r, "back");
    // not yet through history: m1 active
    assert_eq!(i.configuration(), vec!["m", "m1"]);
    send(&mut i, &mut r, "next");
    send(&mut i, &mut r, "next");
    assert_eq!(i.configuration(), vec!["m", "m2", "m2b"]);
    send(&mut i, &mut r, "out");
    let t = send(&mut i, &mut r, "back");
    assert_eq!(t.entered, vec!["m", "m2", "m2a"]);
}

#[test]
fn deep_history_restores_the_atomic_descendants() {
    let mut i = interp(HISTORY);
    let mut r = Recorder::default();
    i.start(&mut r);
    send(&mut i, &mut r, "next");
    send(&mut i, &mut r, "next");
    send(&mut i, &mut r, "out");
    let t = send(&mut i, &mut r, "backdeep");
    assert_eq!(t.entered, vec!["m", "m2", "m2b"]);
}

#[test]
fn history_default_target_used_before_first_exit() {
    let mut i = interp(HISTORY);
    let mut r = Recorder::default();
    i.start(&mut r);
    send(&mut i, &mut r, "out");
    // m was exited from m1: history is m1 either way; force the default path with a fresh run
    let mut j = interp(&HISTORY.replace("states:\n  m:", "initial: away\nstates:\n  m:"));
    j.start(&mut r);
    let t = send(&mut j, &mut r, "backdeep");
    assert_eq!(t.entered, vec!["m", "m1"]);
}

#[test]
fn eventless_transitions_and_internal_events_run_to_completion() {
    let chart = r#"
data: { n: 0 }
states:
  a:
    on: { go: b }
  b:
    entry: [ { raise: inner }, { log: +b } ]
    always: { guard: "n >= 2", target: d }
    on:
      inner: { target: c, actions: [ { log: inner } ] }
  c:
    entry: [ { assign: { n: 2 } }, { log: +c } ]
    always: d
  d: { entry: [ { log: +d } ] }
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    let t = send(&mut i, &mut r, "go");
    assert_eq!(steps(&t), vec!["+b", "inner", "+c", "+d"]);
    assert_eq!(t.entered, vec!["b", "c", "d"]);
    assert_eq!(i.macrosteps(), 2);
}

#[test]
fn internal_queue_before_external_queue() {
    let chart = r#"
states:
  a:
    entry: [ { send: ext }, { raise: int } ]
    on:
      int: { target: b, actions: [ { log: got-int } ] }
      ext: { target: z }
  b:
    on: { ext: { target: c, actions: [ { log: got-ext } ] } }
  c: {}
  z: {}
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    let t = i.start(&mut r);
    assert_eq!(steps(&t), vec!["got-int"]);
    let t = i.step(&mut r).unwrap();
    assert_eq!(t.event.as_ref().unwrap().name, "ext");
    assert_eq!(steps(&t), vec!["got-ext"]);
    assert_eq!(i.configuration(), vec!["c"]);
}

#[test]
fn event_descriptors_match_by_token_prefix_and_star() {
    let chart = r#"
states:
  a:
    on:
      vision.jar: { target: b }
  b:
    on:
      "*": { target: c }
  c:
    on:
      error: d
  d: {}
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    let t = send(&mut i, &mut r, "vision.jarx");
    assert!(t.transitions.is_empty(), "prefix must end at a token boundary");
    send(&mut i, &mut r, "vision.jar.visible");
    assert_eq!(i.configuration(), vec!["b"]);
    send(&mut i, &mut r, "anything");
    assert_eq!(i.configuration(), vec!["c"]);
    send(&mut i, &mut r, "error.platform.x");
    assert_eq!(i.configuration(), vec!["d"]);
}

#[test]
fn first_transition_in_document_order_and_child_before_parent() {
    let chart = r#"
states:
  p:
    on: { e: x }
    states:
      c:
        on:
          e:
            - { guard: "false", target: y }
            - { target: z }
            - { target: y }
  x: {}
  y: {}
  z: {}
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    send(&mut i, &mut r, "e");
    assert_eq!(i.configuration(), vec!["z"]);
}

#[test]
fn conflicting_transitions_in_parallel_regions_first_in_document_order_wins() {
    let chart = r#"
states:
  par:
    parallel: true
    states:
      r1: { states: { a: { on: { e: { target: out1, actions: [ { log: t1 } ] } } } } }
      r2: { states: { b: { on: { e: { target: out2, actions: [ { log: t2 } ] } } } } }
  out1: {}
  out2: {}
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    let t = send(&mut i, &mut r, "e");
    assert_eq!(steps(&t), vec!["t1"]);
    assert_eq!(i.configuration(), vec!["out1"]);
}

#[test]
fn non_conflicting_transitions_in_parallel_regions_both_run() {
    let chart = r#"
states:
  par:
    parallel: true
    states:
      r1: { states: { a: { on: { e: { target: a2, actions: [ { log: t1 } ] } } }, a2: {} } }
      r2: { states: { b: { on: { e: { target: b2, actions: [ { log: t2 } ] } } }, b2: {} } }
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    let t = send(&mut i, &mut r, "e");
    assert_eq!(t.exited, vec!["b", "a"]);
    assert_eq!(steps(&t), vec!["t1", "t2"]);
    assert_eq!(t.entered, vec!["a2", "b2"]);
}

#[test]
fn failing_expression_raises_error_execution_and_stops_the_block() {
    let chart = r#"
data: { n: 0 }
states:
  a:
    entry: [ { log: one }, { assign: { n: "n + missing_fn(1)" } }, { log: never } ]
    on:
      error.execution: { target: b, actions: [ { log: { expr: "event.name" } } ] }
  b: {}
"#;
    // missing_fn is a function, not a variable, so the checker lets it through to run time.
    let mut i = interp(chart);
    let t = i.start(&mut Recorder::default());
    assert_eq!(steps(&t), vec!["one", "error", "error.execution"]);
    assert_eq!(i.configuration(), vec!["b"]);
}

#[test]
fn guard_that_is_not_boolean_is_false_and_raises_error_execution() {
    let chart = r#"
data: { n: 1 }
states:
  a:
    on:
      go: [ { guard: "n + 1", target: b }, { target: c } ]
      error.execution: d
  b: {}
  c: {}
  d: {}
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    let t = send(&mut i, &mut r, "go");
    assert_eq!(t.internal_events, vec!["error.execution"]);
    assert_eq!(i.configuration(), vec!["c"]);
}

#[test]
fn after_fires_at_its_time_and_is_cancelled_on_exit() {
    let chart = r#"
states:
  a:
    after:
      2s: b
    on: { skip: c }
  b: { after: { 500ms: a } }
  c: {}
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    assert_eq!(i.next_timer_ms(), Some(2000));
    assert!(i.advance_to(1999, &mut r).is_empty());
    let ts = i.advance_to(2600, &mut r);
    assert_eq!(ts.iter().map(|t| t.time_ms).collect::<Vec<_>>(), vec![2000, 2500]);
    assert_eq!(i.configuration(), vec!["a"]);
    send(&mut i, &mut r, "skip");
    assert_eq!(i.next_timer_ms(), None, "the after timer of a is cancelled on exit");
}

#[test]
fn delayed_send_and_cancel_by_id() {
    let chart = r#"
states:
  a:
    entry:
      - send: { event: late, delay: 1s, id: t1 }
      - send: { event: later, delay: 2s, id: t2 }
      - cancel: t1
    on: { late: b, later: c }
  b: {}
  c: {}
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    i.advance_to(5000, &mut r);
    assert_eq!(i.configuration(), vec!["c"]);
}

#[test]
fn invoke_starts_after_entry_cancels_on_exit_and_done_carries_data() {
    let chart = r#"
data: { r: 0.03, got: 0 }
states:
  reach:
    invoke: { id: reach_lid, skill: arm.reach, with: { arm: right, radius: "=r - 0.01" } }
    on_done: { target: close, actions: [ { assign: { got: "event.data.distance_m" } } ] }
  close:
    entry: [ { log: +close } ]
    invoke: { skill: hand.close }
    on: { abort: reach }
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    assert_eq!(r.calls, vec![r#"start reach_lid arm.reach {"arm":"right","radius":0.019999999999999997}"#]);
    i.push_event(Event::with_data("done.invoke.reach_lid", serde_json::json!({"distance_m": 0.5})));
    i.step(&mut r);
    assert_eq!(i.data_json()["got"], serde_json::json!(0.5));
    assert_eq!(r.calls[1], "start close hand.close {}");
    send(&mut i, &mut r, "abort");
    assert_eq!(r.calls[2], "cancel close");
    // a late completion of the cancelled invocation is ignored
    i.push_event(Event::new("done.invoke.close"));
    let t = i.step(&mut r).unwrap();
    assert!(t.transitions.is_empty());
}

#[test]
fn invoke_in_state_left_in_the_same_macrostep_never_starts() {
    let chart = r#"
states:
  a:
    invoke: { skill: s }
    always: b
  b: {}
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    assert!(r.calls.is_empty());
}

#[test]
fn invoke_timeout_cancels_and_raises_error_invoke() {
    let chart = r#"
states:
  a:
    invoke: { id: slow, skill: s, timeout: 3s }
    on_error: { target: b, actions: [ { log: { expr: "event.data.error" } } ] }
  b: {}
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    let ts = i.advance_to(10_000, &mut r);
    assert_eq!(ts.len(), 1);
    assert_eq!(ts[0].time_ms, 3000);
    assert_eq!(steps(&ts[0]), vec!["timeout"]);
    assert_eq!(r.calls, vec!["start slow s {}", "cancel slow"]);
}

#[test]
fn in_predicate_sees_other_regions() {
    let chart = r#"
states:
  par:
    parallel: true
    states:
      arm: { states: { moving: { on: { stop: idle } }, idle: {} } }
      hand:
        states:
          open:
            on:
              close: [ { guard: "In('idle')", target: closed }, { actions: [ { log: refused } ] } ]
          closed: {}
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    let t = send(&mut i, &mut r, "close");
    assert_eq!(steps(&t), vec!["refused"]);
    send(&mut i, &mut r, "stop");
    send(&mut i, &mut r, "close");
    assert!(i.is_active("closed"));
}

#[test]
fn if_elif_else_and_say() {
    let chart = r#"
data: { n: 2 }
states:
  a:
    entry:
      - if: "n == 1"
        then: [ { say: one } ]
        elif: [ { if: "n == 2", then: [ { say: two } ] } ]
        else: [ { say: many } ]
"#;
    let mut i = interp(chart);
    let t = i.start(&mut Recorder::default());
    assert_eq!(steps(&t), vec!["say two"]);
}

#[test]
fn top_level_final_halts_and_exits_remaining_states() {
    let chart = r#"
states:
  a: { exit: [ { log: -a } ], on: { go: done } }
  done: { final: true, exit: [ { log: -done } ] }
"#;
    let mut i = interp(chart);
    let mut r = Recorder::default();
    i.start(&mut r);
    let t = send(&mut i, &mut r, "go");
    assert_eq!(steps(&t), vec!["-a", "-done"]);
    assert_eq!(i.final_state(), Some("done"));
    assert_eq!(i.configuration(), vec!["done"]);
    i.push_event(Event::new("go"));
    assert!(i.step(&mut r).is_none());
}

#[test]
fn eventless_loop_is_stopped_with_an_error() {
    let chart = r#"
data: { n: 0 }
states:
  a: { always: { target: b } }
  b: { always: { target: a } }
"#;
    let mut i = interp(chart);
    let t = i.start(&mut Recorder::default());
    assert!(matches!(t.actions.last(), Some(Effect::Error { .. })));
    assert!(!i.is_running());
}
