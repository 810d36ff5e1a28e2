//! `ambidex node hsm`: a chart on real time invoking skills of other processes over the bus,
//! taking events from the bus, and tracing every macrostep.

use crate::common;

use std::time::Duration;

use common::*;

const COUNT_CHART: &str = r#"statechart: count_then_wait
states:
  counting:
    invoke:
      id: c
      skill: bus.count
      with: { to: 3, period_ms: 20 }
    on:
      feedback.invoke.c: { actions: [ { assign: { seen: "seen + 1" } } ] }
      done.invoke.c: { target: waiting, guard: "event.data.counted == 3" }
      error.invoke.c: failed
  waiting:
    on:
      test.go: done
    after:
      20s: failed
  done: { final: true }
  failed: { final: true }
data:
  seen: 0
"#;

#[test]
fn chart_invokes_a_skill_in_another_process_and_takes_bus_events() {
    let dir = TempDir::new("hsm");
    let chart = dir.0.join("count.yaml");
    std::fs::write(&chart, COUNT_CHART).unwrap();
    let trace = dir.0.join("trace.jsonl");
    let port = port();
    let _diag = spawn("th", port, &["node", "diag"]);
    // Wait until the diag node serves, so the chart's invoke finds it.
    let (code, _, err) =
        run("th", port, &["bus", "call", "bus.echo", r#"{"seq": 1}"#, "--discover-ms", "30000"]);
    assert_eq!(code, 0, "{err}");
    let hsm = spawn(
        "th",
        port,
        &["node", "hsm", "--chart", chart.to_str().unwrap(), "--trace", trace.to_str().unwrap()],
    );
    // The chart reaches `waiting` after the skill's result; then a bus event moves it on.
    let deadline = std::time::Instant::now() + Duration::from_secs(30);
    loop {
        let text = std::fs::read_to_string(&trace).unwrap_or_default();
        if text.contains("\"entered\":[\"waiting\"]") {
            break;
        }
        assert!(std::time::Instant::now() < deadline, "never reached waiting:\n{text}");
        std::thread::sleep(Duration::from_millis(50));
    }
    let ev = r#"{"name": "go", "source": "test", "t_unix_ns": 0, "data_json": "{}"}"#;
    let (code, _, err) =
        run("th", port, &["bus", "pub", "ambidex/th/events/test/go", "--type", "ambidex.BusEvent", ev]);
    assert_eq!(code, 0, "{err}");
    let out = hsm.wait_for("\"final\"", Duration::from_secs(20)).expect("the chart ends");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["final"], "done", "{out}");
    let mut hsm = hsm;
    assert!(hsm.child.wait().unwrap().success());
    // The trace has every macrostep as a JSON line, in order.
    let lines: Vec<serde_json::Value> =
        std::fs::read_to_string(&trace).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines[0]["entered"], serde_json::json!(["counting"]));
    let starts = lines[0]["actions"].as_array().unwrap();
    assert!(starts.iter().any(|a| a["kind"] == "start_skill" && a["skill"] == "bus.count"), "{starts:?}");
    let names: Vec<&str> = lines.iter().filter_map(|l| l["event"]["name"].as_str()).collect();
    assert_eq!(names.iter().filter(|n| **n == "feedback.invoke.c").count(), 3, "{names:?}");
    assert!(names.contains(&"done.invoke.c") && names.last() == Some(&"test.go"), "{names:?}");
}

#[test]
fn an_invoke_nobody_serves_raises_error_invoke() {
    let dir = TempDir::new("hsm2");
    let chart = dir.0.join("nobody.yaml");
    std::fs::write(
        &chart,
        "statechart: nobody\nstates:\n  ask:\n    invoke: { id: s, skill: speech.say, with: { text: hello } }\n    on:\n      done.invoke.s: spoke\n      error.invoke.s: { target: failed, guard: \"event.data.kind == 'no_server'\" }\n  spoke: { final: success }\n  failed: { final: failure }\n",
    )
    .unwrap();
    let port = port();
    let mut hsm = spawn("th2", port, &["node", "hsm", "--chart", chart.to_str().unwrap()]);
    let out = hsm.wait_for("\"final\"", Duration::from_secs(30)).expect("the chart ends");
    assert!(out.contains("\"final\":\"failed\"") && out.contains("\"outcome\":\"failure\""), "{out}");
    // A failure final state is a failed run.
    assert_eq!(hsm.child.wait().unwrap().code(), Some(1));
}

#[test]
fn a_broken_chart_is_refused_before_joining_the_bus() {
    let dir = TempDir::new("hsm3");
    let chart = dir.0.join("broken.yaml");
    std::fs::write(
        &chart,
        "statechart: broken\nstates:\n  a:\n    on:\n      go: nowhere\n  b: { final: true }\n",
    )
    .unwrap();
    let (code, _, err) = run("th3", port(), &["node", "hsm", "--chart", chart.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("broken.yaml:5:"), "{err}");
    assert!(err.contains("nowhere"), "{err}");
    // The located line as the checker writes it, without a second `error:` in front.
    assert!(
        err.lines()
            .any(|l| l.ends_with("broken.yaml:5:11: error: unknown target `nowhere`")
                && !l.starts_with("error:")),
        "{err}"
    );
}
