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

/// A chart that greets, says goodbye and ends in success, run live on `node speech` and `node
/// hsm` as a user runs them (no RUST_LOG): it prints no warning or error, in either process,
/// and the last words are spoken before the hsm leaves (their WAV is whole).
#[test]
fn a_clean_run_is_quiet_and_ends_after_its_last_words() {
    use std::process::{Command, Stdio};
    let dir = TempDir::new("hsm-quiet");
    let wav = dir.0.join("wav");
    let cell = dir.0.join("cell.yaml");
    std::fs::write(
        &cell,
        format!(
            "cell: quiet\nnodes:\n  - kind: speech\n    settings: {{ output: wav, wav_dir: {}, realtime: true }}\n",
            wav.display()
        ),
    )
    .unwrap();
    let chart = dir.0.join("greet.yaml");
    std::fs::write(
        &chart,
        concat!(
            "statechart: greet\n",
            "states:\n",
            "  hello:\n",
            "    invoke: { id: s, skill: speech.say, with: { text: Hello. } }\n",
            "    on_done: bye\n",
            "    on_error: failed\n",
            "  bye:\n",
            "    entry: [ { say: \"Goodbye, and thank you for the jar.\" } ]\n",
            "    always: done\n",
            "  done: { final: success }\n",
            "  failed: { final: failure }\n",
        ),
    )
    .unwrap();
    let port = port().to_string();
    let ambidex = |args: &[&str]| {
        let mut c = Command::new(exe());
        c.args(["--cell", "quiet", "--port", &port, "--cell-config", cell.to_str().unwrap()])
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .env_remove("RUST_LOG")
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        c
    };
    let speech = ambidex(&["node", "speech"]).spawn().unwrap();
    let speech = Proc { child: speech, lines: None };
    let hsm = ambidex(&["node", "hsm", "--chart", chart.to_str().unwrap()]).output().unwrap();
    let hsm_err = String::from_utf8_lossy(&hsm.stderr);
    assert_eq!(hsm.status.code(), Some(0), "{hsm_err}\n{}", String::from_utf8_lossy(&hsm.stdout));
    // The goodbye was spoken to its end: its WAV is as long as the whole sentence.
    let files: Vec<_> = std::fs::read_dir(&wav).unwrap().map(|e| e.unwrap().path()).collect();
    let bye =
        files.iter().find(|p| p.to_string_lossy().contains("goodbye")).unwrap_or_else(|| panic!("{files:?}"));
    let whole = dir.0.join("whole.wav");
    let (code, _, err) =
        run("quiet", 1, &["say", "Goodbye, and thank you for the jar.", "--wav", whole.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let secs = |p: &std::path::Path| ambidex::speech::wav::read_info(p).unwrap().duration_s();
    assert!((secs(bye) - secs(&whole)).abs() < 0.02, "spoken {} s of {} s", secs(bye), secs(&whole));
    speech.signal(libc::SIGTERM);
    let mut speech = speech;
    let _ = speech.child.wait();
    let mut out = String::new();
    if let Some(mut e) = speech.child.stderr.take() {
        use std::io::Read;
        let _ = e.read_to_string(&mut out);
    }
    for (who, err) in [("hsm", hsm_err.to_string()), ("speech", out)] {
        let noisy: Vec<&str> = err.lines().filter(|l| l.contains("WARN") || l.contains("ERROR")).collect();
        assert!(noisy.is_empty(), "{who} printed:\n{}", noisy.join("\n"));
    }
}
