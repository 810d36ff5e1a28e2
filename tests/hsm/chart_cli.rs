//! `ambidex chart ...` exercised through the library CLI entry point, as the binary does.

use crate::tempdir;
use ambidex::hsm::cli::{run, Command, RenderFormat};
use std::path::{Path, PathBuf};
use std::process::Command as Proc;
use tempdir::TempDir;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn tmp(dir: &TempDir, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn check_accepts_the_shipped_examples_with_the_catalogue() {
    let files: Vec<PathBuf> = std::fs::read_dir(repo("statecharts/examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    assert!(files.len() >= 3);
    let code =
        run(Command::Check { files, skills: Some(repo("skills/catalogue.yaml")), json: false }).unwrap();
    assert_eq!(code, 0);
}

#[test]
fn check_fails_on_a_bad_chart() {
    let dir = TempDir::new("chart-cli");
    let p = tmp(&dir, "bad.yaml", "states:\n  a: { on: { go: nowhere } }\n");
    assert_eq!(run(Command::Check { files: vec![p], skills: None, json: true }).unwrap(), 1);
}

#[test]
fn run_exit_codes_final_not_final_and_load_error() {
    let dir = TempDir::new("chart-cli");
    let ok = run(Command::Run {
        file: repo("statecharts/examples/pick_and_place.yaml"),
        events: Some(repo("statecharts/examples/pick_and_place.events")),
        skills: None,
        max_time: "1h".into(),
        json: true,
    });
    assert_eq!(ok.unwrap(), 0);
    let stuck = tmp(&dir, "stuck.yaml", "states:\n  a: { on: { go: b } }\n  b: { final: true }\n");
    assert_eq!(
        run(Command::Run { file: stuck, events: None, skills: None, max_time: "10s".into(), json: false })
            .unwrap(),
        1
    );
    let broken = tmp(&dir, "broken.yaml", "states:\n  a: { on: { go: c } }\n");
    assert_eq!(
        run(Command::Run { file: broken, events: None, skills: None, max_time: "10s".into(), json: false })
            .unwrap(),
        2
    );
    // A failure final state is a failed run: the same chart with the place failing ends in
    // `failed` and exits 1.
    let failing = tmp(
        &dir,
        "fail.events",
        "skill arm.reach_grasp done after 1s\nskill hand.close_until_contact done after 1s {\"width_m\": 0.0}\nskill arm.place done after 1s\n",
    );
    let code = run(Command::Run {
        file: repo("statecharts/examples/pick_and_place.yaml"),
        events: Some(failing),
        skills: None,
        max_time: "1h".into(),
        json: true,
    });
    assert_eq!(code.unwrap(), 1);
    // `final:` takes true, success, failure or false; anything else is a located error.
    let bad = tmp(&dir, "bad-final.yaml", "states:\n  a: { on: { go: b } }\n  b: { final: maybe }\n");
    assert_eq!(
        run(Command::Run { file: bad, events: None, skills: None, max_time: "10s".into(), json: false })
            .unwrap(),
        2
    );
}

#[test]
fn max_time_stops_a_run_before_a_late_event() {
    let dir = TempDir::new("chart-cli");
    let chart = tmp(&dir, "late.yaml", "states:\n  a: { on: { go: b } }\n  b: { final: true }\n");
    let ev = tmp(&dir, "late.events", "at 2m go\n");
    assert_eq!(
        run(Command::Run {
            file: chart.clone(),
            events: Some(ev.clone()),
            skills: None,
            max_time: "1m".into(),
            json: false
        })
        .unwrap(),
        1
    );
    assert_eq!(
        run(Command::Run { file: chart, events: Some(ev), skills: None, max_time: "3m".into(), json: false })
            .unwrap(),
        0
    );
}

/// The binary's stdout: the last line of `--json` is the documented summary.
#[test]
fn binary_json_summary_is_the_last_line() {
    let Some(bin) = option_env!("CARGO_BIN_EXE_ambidex") else {
        return;
    };
    let out = Proc::new(bin)
        .args(["chart", "run"])
        .arg(repo("statecharts/examples/traffic_light.yaml"))
        .arg("--events")
        .arg(repo("statecharts/examples/traffic_light.events"))
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8(out.stdout).unwrap();
    let last = stdout.lines().last().unwrap();
    assert_eq!(last, r#"{"final":"done","outcome":"success","configuration":["done"],"macrosteps":6}"#);
}

#[test]
fn render_dot_and_mermaid() {
    let dir = TempDir::new("chart-cli");
    let chart = ambidex::hsm::load::load_file(&repo("statecharts/examples/bimanual_handover.yaml"), None)
        .unwrap()
        .chart;
    let dot = ambidex::hsm::render::to_dot(&chart);
    assert!(dot.contains("subgraph \"cluster_both_arms\""));
    assert!(dot.contains("label=\"both_arms (parallel)\"; labeljust=l; style=dashed;"), "{dot}");
    assert!(dot.contains("label=\"right.reached [In('left_hold') || In('left_done')]\""), "{dot}");
    let mm = ambidex::hsm::render::to_mermaid(&chart);
    assert!(mm.starts_with("stateDiagram-v2\n"));
    assert!(mm.contains("state both_arms {"));
    assert!(
        mm.contains("  right_reach --> right_ready : right.reached [In('left_hold') || In('left_done')]"),
        "{mm}"
    );
    let out = tmp(&dir, "r.dot", "");
    assert_eq!(
        run(Command::Render {
            file: repo("statecharts/examples/bimanual_handover.yaml"),
            format: RenderFormat::Dot,
            output: Some(out.clone())
        })
        .unwrap(),
        0
    );
    assert_eq!(std::fs::read_to_string(out).unwrap(), dot);
}

#[test]
fn render_svg_when_graphviz_is_installed() {
    if Proc::new("dot").arg("-V").output().is_err() {
        eprintln!("graphviz not installed: svg not tested");
        return;
    }
    let chart =
        ambidex::hsm::load::load_file(&repo("statecharts/examples/traffic_light.yaml"), None).unwrap().chart;
    let svg = ambidex::hsm::render::to_svg(&chart).unwrap();
    assert!(svg.contains("<svg"));
    assert!(svg.contains("button.pressed"));
}

#[test]
fn import_and_export_commands_round_trip() {
    let dir = TempDir::new("chart-cli");
    let xml = tmp(&dir, "t.scxml", "");
    let yaml = tmp(&dir, "t.yaml", "");
    assert_eq!(
        run(Command::Export { file: repo("statecharts/examples/traffic_light.yaml"), output: xml.clone() })
            .unwrap(),
        0
    );
    assert_eq!(run(Command::Import { file: xml, output: yaml.clone() }).unwrap(), 0);
    assert_eq!(run(Command::Check { files: vec![yaml], skills: None, json: false }).unwrap(), 0);
}

/// The binary run from a directory without `config/`: shipped files are found through
/// `--root` or `AMBIDEX_ROOT`, and without either the error names the missing file.
#[test]
fn the_binary_finds_shipped_files_from_another_directory() {
    let dir = TempDir::new("chart-root");
    let exe = env!("CARGO_BIN_EXE_ambidex");
    let root = env!("CARGO_MANIFEST_DIR");
    let check =
        ["chart", "check", "statecharts/examples/pick_and_place.yaml", "--skills", "skills/catalogue.yaml"];
    let out = Proc::new(exe)
        .current_dir(&dir.0)
        .env_remove("AMBIDEX_ROOT")
        .args(["--root", root])
        .args(check)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let out = Proc::new(exe).current_dir(&dir.0).env("AMBIDEX_ROOT", root).args(check).output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let out = Proc::new(exe).current_dir(&dir.0).env_remove("AMBIDEX_ROOT").args(check).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_ne!(out.status.code(), Some(0));
    assert!(err.contains("skills/catalogue.yaml") && err.contains("cannot read"), "{err}");
    // A defaulted input resolves under the root too: the simulated world's cell geometry.
    let out = Proc::new(exe)
        .current_dir(&dir.0)
        .env_remove("AMBIDEX_ROOT")
        .args([
            "--root",
            root,
            "sim",
            "run",
            "config/scenarios/handover.yaml",
            "--script",
            "config/scenarios/scripts/close_right_hand.yaml",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let out = Proc::new(exe)
        .current_dir(&dir.0)
        .args(["--root", "/nonexistent/root", "chart", "check"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--root /nonexistent/root: not a directory"));
}

/// A render shows what each state does: the skills it invokes (with their arguments), its entry
/// actions, the outcome of a final state, and the initial arrow inside a compound state.
#[test]
fn a_render_shows_invoked_skills_entry_actions_and_initial_arrows() {
    let dir = TempDir::new("chart-render");
    let svg = dir.0.join("pick_and_place.svg");
    assert_eq!(
        run(Command::Render {
            file: repo("statecharts/examples/pick_and_place.yaml"),
            format: RenderFormat::Svg,
            output: Some(svg.clone())
        })
        .unwrap(),
        0
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    for want in [
        "⚙ arm.reach_grasp",
        "{side: right, object: cube, grasp: pinch}",
        "⚙ hand.close_until_contact",
        "{hand: right, grasp: pinch, force_n: 2.0 + attempts}",
        "⚙ arm.place {arm: right, at: tray}",
        "entry / attempts = attempts + 1",
        "entry / say &quot;I could not move the cube.&quot;",
        "(failure)",
    ] {
        assert!(text.contains(want), "the SVG lacks {want:?}");
    }
    // Every compound (non-parallel) state has its initial arrow from a dot inside it.
    let chart = ambidex::hsm::load::load_file(&repo("statecharts/examples/bimanual_handover.yaml"), None)
        .unwrap()
        .chart;
    let dot = ambidex::hsm::render::to_dot(&chart);
    for (compound, first) in [("work", "both_arms"), ("left", "left_reach"), ("right", "right_reach")] {
        assert!(dot.contains(&format!("\"__init_{compound}\" [shape=point")), "{dot}");
        assert!(dot.contains(&format!("\"__init_{compound}\" -> \"s_{first}\"")), "{dot}");
    }
    assert!(!dot.contains("\"__init_both_arms\""), "a parallel state has no initial arrow");
}

/// `chart run --skills` checks the chart as `chart check` does and the script's completions
/// against the result types, with the script's line; a skill the script gives no rule whose
/// result a transition reads is a warning.
#[test]
fn chart_run_checks_scripted_completions_against_result_types() {
    let dir = TempDir::new("chart-run-skills");
    let exe = env!("CARGO_BIN_EXE_ambidex");
    let chart = repo("statecharts/examples/pick_and_place.yaml");
    let catalogue = repo("skills/catalogue.yaml");
    let go = |events: Option<&std::path::Path>| {
        let mut c = Proc::new(exe);
        c.args(["chart", "run", chart.to_str().unwrap(), "--skills", catalogue.to_str().unwrap()]);
        if let Some(e) = events {
            c.args(["--events", e.to_str().unwrap()]);
        }
        let out = c.output().unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let bad = tmp(
        &dir,
        "bad.events",
        "skill arm.reach_grasp done\nskill hand.close_until_contact done {\"width\": 0.04}\n",
    );
    let (code, err) = go(Some(&bad));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("bad.events:2:1: error: `skill hand.close_until_contact`: result has no field `width` (it has width_m)"), "{err}");
    let (code, err) = go(None);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("warning: no `skill hand.close_until_contact` line: invoke `grasp` completes `done` with no result"), "{err}");
    // Without the catalogue, the skills served elsewhere are unknown to this build: warnings,
    // not errors.
    let out = Proc::new(exe).args(["chart", "run", chart.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning: skill `arm.place` is not served by this build"), "{err}");
    let typo = tmp(&dir, "typo.yaml", "states:\n  a:\n    invoke: { skill: arm.reach_grasp, with: { side: middle, object: cube, grasp: pinch } }\n    on_done: b\n  b: { final: success }\n");
    let out = Proc::new(exe)
        .args(["chart", "run", typo.to_str().unwrap(), "--skills", catalogue.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains(
            "typo.yaml:3:47: error: goal field `side` of skill `arm.reach_grasp` must be one of right, left"
        ),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
