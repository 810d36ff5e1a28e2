//! SCXML export → import (and YAML writing) keeps behaviour: the same run, step for step.

use ambidex::hsm::diagnostic::Diagnostics;
use ambidex::hsm::load::{load_file, load_str, SourceFormat};
use ambidex::hsm::model::Chart;
use ambidex::hsm::scxml;
use ambidex::hsm::sim::{run_simulated, Script};
use ambidex::hsm::trace::Effect;
use ambidex::hsm::yaml_writer::to_yaml;
use std::path::Path;
use std::sync::Arc;

const EXAMPLES: &[&str] = &["traffic_light", "pick_and_place", "bimanual_handover"];

fn example(name: &str) -> (Chart, Script) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("statecharts/examples");
    let chart = load_file(&dir.join(format!("{name}.yaml")), None).unwrap_or_else(|e| panic!("{e}")).chart;
    let text = std::fs::read_to_string(dir.join(format!("{name}.events"))).unwrap();
    (chart, Script::parse(&text, "events").unwrap())
}

/// What a run did, without the send/cancel plumbing that export uses for `after`.
fn behaviour(chart: Chart, script: &Script) -> Vec<String> {
    let out = run_simulated(Arc::new(chart), script, 3_600_000).unwrap();
    let mut v = Vec::new();
    for t in out.traces {
        v.push(format!(
            "t={} ev={:?} exit={:?} enter={:?}",
            t.time_ms,
            t.event.map(|e| e.name),
            t.exited,
            t.entered
        ));
        for a in t.actions {
            match a {
                Effect::Send { target: None, .. } | Effect::Cancel { .. } => {}
                other => v.push(format!("  {other:?}")),
            }
        }
    }
    v.push(format!("final={:?} config={:?}", out.final_state, out.configuration));
    v
}

#[test]
fn scxml_round_trip_keeps_behaviour() {
    for name in EXAMPLES {
        let (chart, script) = example(name);
        let xml = scxml::export(&chart);
        let back = load_str(&xml, "x.scxml", SourceFormat::Scxml, None)
            .unwrap_or_else(|e| panic!("{name}: {e}\n{xml}"))
            .chart;
        let a = behaviour(chart, &script);
        assert!(a.len() > 5, "{name}: the run does something");
        assert_eq!(a, behaviour(back, &script), "{name}");
    }
}

#[test]
fn yaml_writer_round_trip_keeps_behaviour() {
    for name in EXAMPLES {
        let (chart, script) = example(name);
        let yaml = to_yaml(&chart);
        let back = load_str(&yaml, "w.yaml", SourceFormat::Yaml, None)
            .unwrap_or_else(|e| panic!("{name}: {e}\n{yaml}"))
            .chart;
        assert_eq!(behaviour(chart, &script), behaviour(back, &script), "{name}");
    }
}

#[test]
fn imports_a_hand_written_scxml_document() {
    let xml = r#"<?xml version="1.0"?>
<scxml xmlns="http://www.w3.org/2005/07/scxml" version="1.0" datamodel="null" initial="idle">
  <datamodel><data id="n" expr="0"/></datamodel>
  <state id="idle">
    <onentry><log label="in" expr="'idle'"/></onentry>
    <transition event="go" target="busy"><assign location="n" expr="n + 1"/></transition>
  </state>
  <state id="busy">
    <initial><transition target="b2"/></initial>
    <onentry>
      <send event="tick" delay="2s" id="t"/>
      <if cond="n &gt; 5"><raise event="big"/><elseif cond="n == 1"/><raise event="one"/><else/><raise event="other"/></if>
    </onentry>
    <transition event="one" target="h" type="internal"/>
    <state id="b1"><transition event="tick" target="end"/></state>
    <state id="b2"><transition event="tick" target="end"/></state>
    <history id="h" type="deep"><transition target="b1"/></history>
  </state>
  <final id="end"/>
</scxml>"#;
    let mut d = Diagnostics::new("t.scxml");
    let chart = scxml::import_str(xml, "t.scxml", &mut d).unwrap();
    assert!(!d.has_errors(), "{:?}", d.list);
    let loaded = load_str(xml, "t.scxml", SourceFormat::Scxml, None).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.chart.states.len(), chart.states.len());
    let script = Script::parse("at 1s go\n", "e").unwrap();
    let out = run_simulated(Arc::new(loaded.chart), &script, 60_000).unwrap();
    assert_eq!(out.final_state.as_deref(), Some("end"));
    // go at 1s: busy/b2 entered, `one` raised, the internal transition to the deep history
    // (no value yet) enters its default b1; the tick sent on entry arrives at 3s.
    let steps: Vec<(u64, Vec<String>)> = out.traces.iter().map(|t| (t.time_ms, t.entered.clone())).collect();
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    assert_eq!(steps, vec![(0, s(&["idle"])), (1000, s(&["busy", "b2", "b1"])), (3000, s(&["end"]))]);
    assert_eq!(out.traces[1].exited, s(&["idle", "b2"]));
}

#[test]
fn bad_scxml_reports_line_and_column() {
    let xml = "<scxml xmlns=\"http://www.w3.org/2005/07/scxml\">\n  <state id=\"a\">\n    <transition event=\"go\" target=\"nowhere\"/>\n  </state>\n</scxml>\n";
    let e = load_str(xml, "bad.scxml", SourceFormat::Scxml, None).unwrap_err();
    let msgs: Vec<String> = e.errors().map(|d| d.to_string()).collect();
    assert_eq!(msgs, vec!["bad.scxml:3:5: error: unknown target `nowhere`"]);
    let e =
        load_str("<scxml><state id=\"a\"></scxml>", "broken.scxml", SourceFormat::Scxml, None).unwrap_err();
    assert!(e.to_string().starts_with("broken.scxml:1:"), "{e}");
}

/// Found by `cargo fuzz run scxml_import`: a BOM made a position fall inside a character.
#[test]
fn byte_order_mark_and_garbage_do_not_panic() {
    let input = b"\xef\xbb\xbfe/<e/ml\rve[\x00\x009\x00i<>x";
    let text = std::str::from_utf8(input).unwrap();
    assert!(load_str(text, "f.scxml", SourceFormat::Scxml, None).is_err());
    let ok = "\u{feff}<scxml xmlns=\"http://www.w3.org/2005/07/scxml\"><final id=\"f\"/></scxml>";
    assert!(load_str(ok, "bom.scxml", SourceFormat::Scxml, None).is_ok());
}

/// A final state's outcome survives SCXML export and import and YAML writing.
#[test]
fn final_outcomes_round_trip() {
    let (chart, _) = example("pick_and_place");
    let outcome_of = |c: &Chart, id: &str| c.states.iter().find(|s| s.id == id).unwrap().outcome;
    use ambidex::hsm::model::Outcome;
    assert_eq!(outcome_of(&chart, "failed"), Some(Outcome::Failure));
    assert_eq!(outcome_of(&chart, "done"), Some(Outcome::Success));
    let xml = scxml::export(&chart);
    assert!(xml.contains("<final id=\"failed\" ambidex:outcome=\"failure\""), "{xml}");
    let back = load_str(&xml, "x.scxml", SourceFormat::Scxml, None).unwrap_or_else(|e| panic!("{e}")).chart;
    assert_eq!(outcome_of(&back, "failed"), Some(Outcome::Failure));
    let yaml = to_yaml(&back);
    assert!(yaml.contains("final: failure"), "{yaml}");
    let again = load_str(&yaml, "w.yaml", SourceFormat::Yaml, None).unwrap_or_else(|e| panic!("{e}")).chart;
    assert_eq!(outcome_of(&again, "failed"), Some(Outcome::Failure));
    assert_eq!(outcome_of(&again, "done"), Some(Outcome::Success));
    // An outcome SCXML cannot say is a located error.
    let bad = r#"<scxml xmlns="http://www.w3.org/2005/07/scxml" xmlns:ambidex="urn:ambidex:statechart" version="1.0"><final id="f" ambidex:outcome="meh"/></scxml>"#;
    let e = load_str(bad, "bad.scxml", SourceFormat::Scxml, None).unwrap_err().to_string();
    assert!(
        e.contains("bad.scxml:1:") && e.contains("`ambidex:outcome` is `success` or `failure`, not `meh`"),
        "{e}"
    );
}

/// An invoke's `node` (which of several servers to ask) survives SCXML and YAML round trips.
#[test]
fn an_invokes_node_round_trips() {
    let src = "statechart: two_hands\ninitial: close\nstates:\n  close:\n    invoke: { skill: hand.grasp, with: { prototype: wrap }, node: hand/left }\n    on_done: done\n  done: { final: success }\n";
    let chart = load_str(src, "n.yaml", SourceFormat::Yaml, None).unwrap_or_else(|e| panic!("{e}")).chart;
    let node =
        |c: &Chart| c.states.iter().flat_map(|s| &s.invokes).map(|i| i.node.clone()).collect::<Vec<_>>();
    assert_eq!(node(&chart), vec![Some("hand/left".to_string())]);
    let xml = scxml::export(&chart);
    let back =
        load_str(&xml, "n.scxml", SourceFormat::Scxml, None).unwrap_or_else(|e| panic!("{e}\n{xml}")).chart;
    assert_eq!(node(&back), node(&chart), "{xml}");
    let yaml = to_yaml(&chart);
    let back =
        load_str(&yaml, "w.yaml", SourceFormat::Yaml, None).unwrap_or_else(|e| panic!("{e}\n{yaml}")).chart;
    assert_eq!(node(&back), node(&chart), "{yaml}");
    let bad = src.replace("node: hand/left", "nodes: hand/left");
    let e = load_str(&bad, "b.yaml", SourceFormat::Yaml, None).unwrap_err().to_string();
    assert!(e.contains("nodes") && e.contains("node"), "{e}");
}
