//! `ambidex launch`: child processes, prefixed logs, restarts, a clean stop.

use crate::common;

use std::time::Duration;

use common::*;

#[test]
fn launch_restarts_a_killed_node_and_stops_all_on_sigint() {
    let dir = TempDir::new("launch");
    let file = dir.0.join("launch.yaml");
    std::fs::write(
        &file,
        "processes:\n  - name: diag\n    args: [node, diag]\n    restart: always\n    max_restarts: 3\n  - name: other\n    args: [node, diag, --name, other]\n",
    )
    .unwrap();
    let port = port();
    let launcher = spawn("tl", port, &["launch", file.to_str().unwrap()]);
    let started =
        launcher.wait_for("[launch] started diag (pid ", Duration::from_secs(30)).expect("diag started");
    let pid: i32 = started.rsplit("pid ").next().unwrap().trim_end_matches(')').parse().unwrap();
    // The node's own log lines come prefixed.
    launcher.wait_for("[diag] node diag up in cell tl", Duration::from_secs(30)).expect("prefixed log");
    unsafe {
        libc::kill(pid, libc::SIGKILL);
    }
    launcher.wait_for("[launch] restarting diag", Duration::from_secs(10)).expect("restart announced");
    let again = launcher.wait_for("[launch] started diag (pid ", Duration::from_secs(10)).expect("restarted");
    assert!(!again.contains(&format!("pid {pid})")));
    launcher.wait_for("[diag] node diag up", Duration::from_secs(30)).expect("restarted node up");
    launcher.signal(libc::SIGINT);
    launcher.wait_for("[launch] stopping", Duration::from_secs(10)).expect("stopping");
    let mut launcher = launcher;
    let status = launcher.child.wait().unwrap();
    assert!(status.success(), "{status}");
    // Nothing of the cell is left alive.
    let (code, out, _) = run("tl", port, &["bus", "list", "--json"]);
    assert_eq!(code, 0);
    assert_eq!(out.trim(), "[]");
}

#[test]
fn broken_launch_and_cell_files_are_located_errors() {
    let dir = TempDir::new("launchbad");
    let file = dir.0.join("bad.yaml");
    std::fs::write(&file, "processes:\n  - name: a\n    argz: [node]\n").unwrap();
    let (code, _, err) = run("x", port(), &["launch", file.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("bad.yaml:3:5: processes[0]: unknown field `argz`"), "{err}");
    let cell = dir.0.join("cell.yaml");
    std::fs::write(&cell, "cell: lab\nnodes:\n  - kind: speech\n    settings:\n      realtime: 3\n").unwrap();
    let (code, _, err) = run("x", port(), &["--cell-config", cell.to_str().unwrap(), "node", "speech"]);
    assert_eq!(code, 2);
    assert!(err.contains("cell.yaml:5:17: nodes[0].settings.realtime: invalid type"), "{err}");
    let (code, _, err) = run("x", port(), &["--cell-config", "/nonexistent/cell.yaml", "bus", "list"]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/cell.yaml: cannot read"), "{err}");
}

/// A process marked `ends_launch` ends the launch when it exits: the others are stopped and
/// the launch exits with its outcome.
#[test]
fn a_process_that_ends_the_launch_stops_the_others_with_its_outcome() {
    let dir = TempDir::new("launchend");
    let file = dir.0.join("launch.yaml");
    // `ambidex nosuchcommand` exits at once with a usage error, ending the launch.
    std::fs::write(
        &file,
        "processes:\n  - name: diag\n    args: [node, diag]\n  - name: brief\n    args: [nosuchcommand]\n    ends_launch: true\n",
    )
    .unwrap();
    let port = port();
    let launcher = spawn("te", port, &["launch", file.to_str().unwrap()]);
    launcher.wait_for("[launch] brief ended the launch", Duration::from_secs(60)).expect("ended");
    launcher.wait_for("[launch] diag stopped", Duration::from_secs(10)).expect("the other stopped");
    let mut launcher = launcher;
    let status = launcher.child.wait().unwrap();
    assert_eq!(status.code(), Some(1), "{status}");
}
