//! Bad charts: each asserts the exact message and location of what the checker reports.

use ambidex::hsm::diagnostic::Severity;
use ambidex::hsm::load::{load_str, SourceFormat};
use ambidex::hsm::skill_catalogue::SkillCatalogue;

fn errors(yaml: &str) -> Vec<String> {
    errors_with(yaml, None)
}

fn errors_with(yaml: &str, cat: Option<&SkillCatalogue>) -> Vec<String> {
    match load_str(yaml, "bad.yaml", SourceFormat::Yaml, cat) {
        Ok(_) => vec![],
        Err(e) => e.errors().map(|d| d.to_string()).collect(),
    }
}

fn warnings(yaml: &str) -> Vec<String> {
    let l = load_str(yaml, "w.yaml", SourceFormat::Yaml, None).unwrap_or_else(|e| panic!("{e}"));
    l.warnings.iter().filter(|d| d.severity == Severity::Warning).map(|d| d.to_string()).collect()
}

#[test]
fn unknown_target_names_the_nearest_state() {
    let e = errors("states:\n  grasp_lid:\n    on: { go: grasp_lod }\n");
    assert_eq!(e, vec!["bad.yaml:3:15: error: unknown target `grasp_lod` (did you mean `grasp_lid`?)"]);
}

#[test]
fn second_of_several_targets_is_located_by_column() {
    let e = errors("states:\n  p:\n    parallel: true\n    states:\n      a: {}\n      b: {}\n  q:\n    on: { go: a bx }\n");
    assert_eq!(e, vec!["bad.yaml:8:17: error: unknown target `bx` (did you mean `b`?)"]);
}

#[test]
fn ambiguous_targets_in_one_compound_state() {
    let e = errors("states:\n  c:\n    states:\n      a: {}\n      b: {}\n  q:\n    on: { go: a b }\n");
    assert_eq!(e, vec!["bad.yaml:7:17: error: ambiguous targets `a` and `b`: both are in state `c`, which has only one active child; targets must lie in different regions of a parallel state"]);
}

#[test]
fn duplicate_state_id() {
    let e = errors("states:\n  a:\n    states:\n      x: {}\n  b:\n    states:\n      x: {}\n");
    assert_eq!(e, vec!["bad.yaml:7:7: error: duplicate state id `x` (first defined at line 4, column 7)"]);
}

#[test]
fn bad_initial_outside_the_state() {
    let e = errors("states:\n  a:\n    initial: b\n    states:\n      a1: {}\n  b: {}\n");
    assert_eq!(e, vec!["bad.yaml:3:14: error: bad initial `b` of state `a`: it is not inside `a`"]);
}

#[test]
fn bad_initial_on_atomic_and_parallel_states() {
    let e = errors(
        "states:\n  a:\n    initial: b\n  b:\n    parallel: true\n    initial: r\n    states:\n      r: {}\n",
    );
    assert_eq!(
        e,
        vec![
            "bad.yaml:3:14: error: bad initial: state `a` has no child states",
            "bad.yaml:6:14: error: bad initial: parallel state `b` enters all its regions; `initial` is not allowed",
        ]
    );
}

#[test]
fn history_misuse() {
    let e = errors("states:\n  h: { history: deep, target: a }\n  a:\n    states:\n      hs: { history: shallow, target: deep1, on: { x: a } }\n      c:\n        states:\n          deep1: {}\n");
    assert_eq!(
        e,
        vec![
            "bad.yaml:5:46: error: history state `hs` holds only `history`, `target` and `actions`; `on` is not allowed".to_string(),
            "bad.yaml:2:3: error: history state `h` must be inside a compound or parallel state, not at the top level".into(),
            "bad.yaml:5:39: error: default target `deep1` of shallow history `hs` must be a child of `a`".into(),
        ]
    );
}

#[test]
fn children_under_a_final_state() {
    let e = errors("states:\n  a: { on: { go: f } }\n  f:\n    final: true\n    states:\n      x: {}\n");
    assert_eq!(e, vec!["bad.yaml:5:5: error: final state `f` cannot have child states"]);
}

#[test]
fn expression_syntax_errors_in_guard_and_assignment() {
    let e = errors("data: { n: 0 }\nstates:\n  a:\n    on:\n      go: { guard: \"n >\", target: a }\n      up: { actions: [ { assign: { n: \"(n + 1\" } } ] }\n");
    assert_eq!(e.len(), 2, "{e:?}");
    assert!(e[0].starts_with("bad.yaml:5:20: error: syntax error in guard `n >`: "), "{}", e[0]);
    assert!(
        e[1].starts_with("bad.yaml:6:39: error: syntax error in the value assigned to `n` `(n + 1`: "),
        "{}",
        e[1]
    );
}

#[test]
fn unknown_variable_and_unknown_in_state() {
    let e = errors("data: { turns: 0 }\nstates:\n  a:\n    on:\n      go: { guard: \"turn > 1 && In('b')\", target: a }\n");
    assert_eq!(
        e,
        vec![
            "bad.yaml:5:20: error: unknown variable `turn` in guard `turn > 1 && In('b')` (did you mean `turns`?)",
            "bad.yaml:5:20: error: `In('b')` names unknown state `b`",
        ]
    );
}

#[test]
fn unknown_keys_get_the_nearest_key() {
    let e = errors("states:\n  a:\n    entyr: [ { log: x } ]\n");
    assert_eq!(e, vec!["bad.yaml:3:5: error: unknown key `entyr` in state `a` (did you mean `entry`?)"]);
}

#[test]
fn yaml_syntax_error_has_a_location() {
    let e = errors("states:\n  a: [1, 2\n  b: {}\n");
    assert_eq!(e.len(), 1);
    assert!(e[0].starts_with("bad.yaml:3:"), "{}", e[0]);
    assert!(e[0].contains("error: YAML syntax:"), "{}", e[0]);
}

const CATALOGUE: &str = r#"
skills:
  arm.reach_grasp:
    goal:
      arm: { type: string, enum: [left, right] }
      object: string
      speed: { type: number, required: false }
  hand.close: {}
"#;

#[test]
fn skill_not_in_catalogue_and_arguments_that_do_not_fit() {
    let mut d = ambidex::hsm::diagnostic::Diagnostics::new("skills.yaml");
    let cat = SkillCatalogue::from_yaml(CATALOGUE, &mut d).unwrap();
    assert!(!d.has_errors());
    let chart = "states:\n  a:\n    invoke: { skill: arm.reach_grsp }\n  b:\n    invoke:\n      skill: arm.reach_grasp\n      with: { arm: rihgt, speed: fast, objet: jar }\n";
    let e = errors_with(chart, Some(&cat));
    assert_eq!(
        e,
        vec![
            "bad.yaml:3:22: error: skill `arm.reach_grsp` is not in the skill catalogue (did you mean `arm.reach_grasp`?)",
            "bad.yaml:7:15: error: goal field `arm` of skill `arm.reach_grasp` must be one of left, right, found \"rihgt\" (did you mean `right`?)",
            "bad.yaml:7:27: error: goal field `speed` of skill `arm.reach_grasp` must be a number, found \"fast\"",
            "bad.yaml:7:40: error: skill `arm.reach_grasp` has no goal field `objet` (did you mean `object`?)",
            "bad.yaml:6:14: error: invoke of skill `arm.reach_grasp` is missing goal field `object`",
        ]
    );
}

#[test]
fn unreachable_state_is_a_warning() {
    let w = warnings("states:\n  a: { on: { go: c } }\n  b:\n    states:\n      b1: {}\n  c: {}\n");
    assert_eq!(w, vec!["w.yaml:3:3: warning: state `b` is unreachable: no initial, default entry or transition enters it"]);
}

#[test]
fn unknown_done_state_event() {
    let e = errors("states:\n  grasp:\n    on: { done.state.grap: grasp }\n    states: { x: {} }\n");
    assert_eq!(e, vec!["bad.yaml:3:28: error: event `done.state.grap` names unknown state `grap` (did you mean `grasp`?)"]);
}

#[test]
fn deep_nesting_is_rejected_not_a_stack_overflow() {
    let deep = format!("states:\n  a: {}{}\n", "[".repeat(150), "]".repeat(150));
    let e = errors(&deep);
    assert_eq!(e.len(), 1);
    assert!(e[0].ends_with("error: YAML syntax: nesting deeper than 128 levels"), "{}", e[0]);
    let expr = format!(
        "data: {{ n: 0 }}\nstates:\n  a: {{ always: {{ guard: \"{}n{}\", target: a }} }}\n",
        "(".repeat(40),
        ")".repeat(40)
    );
    let e = errors(&expr);
    assert!(e[0].contains("parentheses nested deeper than 32 levels"), "{}", e[0]);
}
