//! The CLI as a user runs it (through `cli::run`, as the `ambidex` binary dispatches it).

use crate::tempdir;
use ambidex::adaptive::cli::{run, Command};
use clap::Parser;
use tempdir::TempDir;

#[derive(Parser)]
struct Cli {
    #[command(subcommand)]
    cmd: Command,
}

fn go(args: &[&str]) -> anyhow::Result<i32> {
    let mut v = vec!["adaptive"];
    v.extend_from_slice(args);
    run(Cli::try_parse_from(v)?.cmd)
}

#[test]
fn explore_collect_primitives_eval_plot() {
    let dir = TempDir::new("adaptive-cli");
    let db = dir.join("t.sqlite");
    let db = db.to_str().unwrap();
    let common = ["--hand", "t42_pp", "--db", db, "--diameter-mm", "30"];
    let with =
        |extra: &[&str]| -> Vec<String> { common.iter().chain(extra).map(|s| s.to_string()).collect() };
    let call = |cmd: &str, extra: &[&str]| {
        let mut a = vec![cmd.to_string()];
        a.extend(with(extra));
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        go(&refs)
    };
    // Collect before explore is a clear error, not a panic.
    assert!(call("collect", &[]).is_err());
    assert_eq!(call("explore", &["--trials", "40"]).unwrap(), 0);
    assert_eq!(call("collect", &["--limit", "40"]).unwrap(), 0);
    let out = dir.join("t42_pp.yaml");
    assert_eq!(call("primitives", &["--out", out.to_str().unwrap()]).unwrap(), 0);
    let lib = ambidex::adaptive::primitives::SynergyLibrary::load(&out).unwrap();
    assert_eq!(lib.sizes.len(), 1);
    assert!(!lib.sizes[0].synergy_sets[0].ranges.is_empty());
    let png = dir.join("p.png");
    assert_eq!(call("plot", &["--out", png.to_str().unwrap()]).unwrap(), 0);
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    assert_eq!(call("eval", &["--folds", "3", "--trees", "5", "--json"]).unwrap(), 0);
    // The seed's protocol: a few paths executed repeatedly, evaluated per task too.
    assert_eq!(call("collect", &["--limit", "3", "--repeats", "10"]).unwrap(), 0);
    assert_eq!(call("eval", &["--folds", "3", "--trees", "5", "--json"]).unwrap(), 0);
    // An exploration of nothing is refused, and the stored paths are still there to replay.
    for (cmd, opt) in [("explore", "--trials"), ("collect", "--repeats"), ("collect", "--limit")] {
        let e = call(cmd, &[opt, "0"]).unwrap_err();
        assert!(format!("{e:#}").contains("must be at least 1"), "{cmd} {opt} 0: {e:#}");
    }
    assert_eq!(call("collect", &["--limit", "5"]).unwrap(), 0);
}

#[test]
fn unknown_hand_and_planar_only_commands_are_errors() {
    let dir = TempDir::new("adaptive-cli-err");
    let db = dir.join("t.sqlite");
    let db = db.to_str().unwrap();
    let e = go(&["explore", "--hand", "t43", "--db", db, "--trials", "1"]).unwrap_err();
    assert!(format!("{e:#}").contains("t42_pp"), "{e:#}");
    // The sim backend of `run` plays planar hands only.
    let e = go(&["run", "--hand", "model_o", "--db", db, "--diameter-mm", "40"]).unwrap_err();
    assert!(format!("{e:#}").contains("planar") || format!("{e:#}").contains("primitives"), "{e:#}");
    let e =
        go(&["explore", "--hand", "model_o", "--db", db, "--trials", "1", "--lock-motors", "9"]).unwrap_err();
    assert!(format!("{e:#}").contains("4 motors"), "{e:#}");
    // Cross-validation and forest sizes that cannot work are refused before anything runs.
    for (opt, v) in [("--folds", "0"), ("--folds", "1"), ("--trees", "0"), ("--min-leaf", "0")] {
        let e = go(&["eval", "--hand", "t42_pp", "--db", db, opt, v]).unwrap_err();
        let msg = format!("{e:#}");
        assert!(msg.contains(opt) && msg.contains(&format!("'{v}'")), "{opt} {v}: {msg}");
    }
}

/// Model O through the CLI: explore (abduction locked, as the seed's test), collect, eval, and
/// primitives with 4-D synergy vectors.
#[test]
fn model_o_explore_collect_eval_primitives() {
    let dir = TempDir::new("adaptive-cli-o");
    let db = dir.join("o.sqlite");
    let db = db.to_str().unwrap();
    let c = ["--hand", "model_o", "--db", db, "--diameter-mm", "40"];
    let args = |cmd: &str, extra: &[&str]| -> Vec<String> {
        std::iter::once(cmd).chain(c.iter().copied()).chain(extra.iter().copied()).map(String::from).collect()
    };
    let call = |cmd: &str, extra: &[&str]| {
        let a = args(cmd, extra);
        go(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    assert_eq!(call("explore", &["--trials", "12"]).unwrap(), 0);
    assert_eq!(call("collect", &[]).unwrap(), 0);
    assert_eq!(call("eval", &["--folds", "3", "--trees", "4", "--score-motors", "0,1,2"]).unwrap(), 0);
    let out = dir.join("model_o.yaml");
    assert_eq!(call("primitives", &["--out", out.to_str().unwrap(), "--skip-ranges"]).unwrap(), 0);
    let lib = ambidex::adaptive::primitives::SynergyLibrary::load(&out).unwrap();
    let f = &lib.sizes[0];
    assert!(f.synergy_sets[0].ranges.is_empty());
    assert_eq!(f.object_shape, "sphere");
    assert_eq!(f.synergy_sets[0].components[0].len(), 4);
}

/// Without `--db` and `--out`, what the commands make goes to the data directory
/// (`AMBIDEX_DATA`), not beside the shipped files of the checkout.
#[test]
fn default_outputs_go_to_the_data_directory_not_the_checkout() {
    let dir = TempDir::new("adaptive-data");
    let data = dir.join("data");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let shipped = root.join("skills/primitives/t42_pp.yaml");
    let before = std::fs::read(&shipped).unwrap();
    let listing = |d: &std::path::Path| {
        let mut v: Vec<_> = std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name()).collect();
        v.sort();
        v
    };
    let shipped_dir = listing(&root.join("skills/primitives"));
    let strays = ["adaptive_trials.sqlite", "adaptive_primitives.png"];
    let strays_before: Vec<bool> = strays.iter().map(|f| root.join(f).exists()).collect();
    for args in [
        vec!["explore", "--trials", "30"],
        vec!["collect", "--limit", "30"],
        vec!["primitives", "--skip-ranges"],
        vec!["plot"],
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_ambidex"))
            .arg("adaptive")
            .args(&args)
            .args(["--hand", "t42_pp", "--diameter-mm", "30"])
            .current_dir(root)
            .env("AMBIDEX_DATA", &data)
            .output()
            .unwrap();
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    }
    assert!(data.join("adaptive_trials.sqlite").is_file());
    let made =
        ambidex::adaptive::primitives::SynergyLibrary::load(&data.join("primitives/t42_pp.yaml")).unwrap();
    assert_eq!(made.hand, "t42_pp");
    assert!(data.join("plots/adaptive_primitives.png").is_file());
    assert_eq!(std::fs::read(&shipped).unwrap(), before, "the shipped library was overwritten");
    assert_eq!(listing(&root.join("skills/primitives")), shipped_dir);
    let strays_after: Vec<bool> = strays.iter().map(|f| root.join(f).exists()).collect();
    assert_eq!(strays_after, strays_before, "a default output was written into the checkout");
}
