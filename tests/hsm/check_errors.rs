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
    let mut cat = SkillCatalogue::from_yaml(CATALOGUE, &mut d).unwrap();
    assert!(!d.has_errors());
    cat.complete = true;
    let chart = "states:\n  a:\n    invoke: { skill: arm.reach_grsp }\n  b:\n    invoke:\n      skill: arm.reach_grasp\n      with: { arm: rihgt, speed: fast, objet: jar }\n";
    let e = errors_with(chart, Some(&cat));
    assert_eq!(
        e,
        vec![
            "bad.yaml:3:22: error: skill `arm.reach_grsp` is not served by this build nor in the skill catalogue (did you mean `arm.reach_grasp`?)",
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

/// The build's skills come with their result types: a guard or an assignment that reads a field
/// the event cannot carry is an error on its line, and so is an expression-valued goal field of
/// the wrong type.
#[test]
fn reads_of_event_data_and_goal_expressions_are_checked_against_the_wire_types() {
    let cat = ambidex::hsm::node::build_catalogue();
    let chart = concat!(
        "data: { radius_m: 0.03, n: 0, k: 2 }\n",
        "states:\n",
        "  grasp:\n",
        "    invoke: { id: g, skill: hand.grasp, with: { prototype: power } }\n",
        "    on:\n",
        "      done.invoke.g: { target: turn, guard: \"event.data.success\" }\n",
        "      error.invoke.g: { target: failed, guard: \"event.data.kind == 'aborted'\", actions: [ { assign: { n: \"event.data.reason\" } } ] }\n",
        "      feedback.invoke.g: { actions: [ { log: { expr: \"event.data.touching + event.data.phase\" } } ] }\n",
        "  turn:\n",
        "    invoke: { id: t, skill: hand.ukr_cycle, with: { radius_m: \"=radius_m\", speed: 0.2, cycles: \"=radius_m * 100\" } }\n",
        "    on_done: { target: again, actions: [ { assign: { k: \"event.data.cycles_done\" } } ] }\n",
        "  again:\n",
        "    invoke: { id: t2, skill: hand.ukr_cycle, with: { radius_m: 0.03, speed: 0.2, cycles: \"=k + 1\" } }\n",
        "    on_done: ok\n",
        "  ok: { final: success }\n",
        "  failed: { final: failure }\n",
    );
    let e = errors_with(chart, Some(&cat));
    assert_eq!(
        e,
        vec![
            "bad.yaml:10:88: error: goal field `cycles` of skill `hand.ukr_cycle` must be an integer, but `radius_m * 100` gives a number",
            "bad.yaml:6:45: error: guard `event.data.success` reads `event.data.success`, but the result of `hand.grasp` (done.invoke.g) has no field `success` (it has elapsed_s, forces_n, prototype, touching)",
            "bad.yaml:7:106: error: assignment `event.data.reason` reads `event.data.reason`, but the failure of invoke `g` (error.invoke.g) has no field `reason` (it has error, kind)",
        ],
        "{e:#?}"
    );
}

/// Without `--skills`, a skill this build does not serve is a warning; with a catalogue, an
/// error; and a catalogue cannot redefine a skill whose types are wire types.
#[test]
fn unknown_skills_warn_without_a_catalogue_and_a_catalogue_cannot_redefine_the_build() {
    let cat = ambidex::hsm::node::build_catalogue();
    let chart = "states:\n  a:\n    invoke: { skill: hand.grsp, with: { prototype: power } }\n    on_done: b\n  b: { final: success }\n";
    let l = load_str(chart, "w.yaml", SourceFormat::Yaml, Some(&cat)).unwrap_or_else(|e| panic!("{e}"));
    let w: Vec<String> = l.warnings.iter().map(|d| d.to_string()).collect();
    assert!(w.iter().any(|w| w.contains("skill `hand.grsp` is not served by this build (did you mean `hand.grasp`?)")), "{w:?}");
    let dir = std::env::temp_dir().join(format!("ambidex-cat-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("mine.yaml");
    std::fs::write(
        &file,
        "skills:\n  my.wave:\n    goal: { times: integer }\n  hand.grasp:\n    goal: { prototype: number }\n",
    )
    .unwrap();
    let e = ambidex::hsm::node::catalogue_with(Some(&file), true).unwrap_err().to_string();
    assert!(e.contains("mine.yaml:4:3: error: skill `hand.grasp` is served by this build, whose wire types give its goal, feedback and result (hand.GraspGoal, hand.GraspFeedback, hand.GraspResult)"), "{e}");
    std::fs::write(&file, "skills:\n  my.wave:\n    goal: { times: integer }\n").unwrap();
    let full = ambidex::hsm::node::catalogue_with(Some(&file), true).unwrap();
    let e = errors_with(chart, Some(&full));
    assert!(
        e[0].contains("error: skill `hand.grsp` is not served by this build nor in the skill catalogue"),
        "{e:?}"
    );
    let wave = "states:\n  a:\n    invoke: { skill: my.wave, with: { times: 1.5 } }\n";
    let e = errors_with(wave, Some(&full));
    assert!(e[0].contains("goal field `times` of skill `my.wave` must be an integer, found 1.5"), "{e:?}");
    std::fs::remove_dir_all(&dir).ok();
}
