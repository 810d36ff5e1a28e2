//! The CLI as a user runs it (through `cli::run`, as the `ambidex` binary dispatches it).

use ambidex::adaptive::cli::{run, Command};
use clap::Parser;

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
    let dir = std::env::temp_dir().join(format!("ambidex_adaptive_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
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
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn spatial_hand_and_unknown_hand_are_errors() {
    let db = std::env::temp_dir().join(format!("ambidex_adaptive_cli_err_{}.sqlite", std::process::id()));
    let db = db.to_str().unwrap();
    let e = go(&["explore", "--hand", "model_o", "--db", db, "--trials", "1"]).unwrap_err();
    assert!(format!("{e:#}").contains("planar"), "{e:#}");
    let e = go(&["explore", "--hand", "t43", "--db", db, "--trials", "1"]).unwrap_err();
    assert!(format!("{e:#}").contains("t42_pp"), "{e:#}");
    std::fs::remove_file(db).ok();
}
