//! `ambidex node adaptive`: the adaptive-hand skills served by a real process, called over the
//! bus, and the shipped chart `statecharts/adaptive_primitives.yaml` run against it.

use crate::common;

use std::time::Duration;

use ambidex::bus::{CallOptions, FailureKind, GoalEvent, SkillClient, SkillError};
use ambidex::wire::adaptive::{
    Grasp, HandGoal, MoveObject, MoveObjectGoal as MoveObjectSkillGoal, Pose2, Primitive,
    PrimitiveGoal as PrimitiveSkillGoal, Release,
};
use common::*;

fn opts() -> CallOptions {
    CallOptions::timeout(Duration::from_secs(30))
}

fn failed_kind(e: &SkillError) -> Option<FailureKind> {
    match e {
        SkillError::Failed { failure, .. } => Some(failure.kind),
        _ => None,
    }
}

/// A small trials database with experiment trials of t42_pp / 30 mm, for the task models.
fn trials_db(dir: &TempDir) -> String {
    use ambidex::adaptive::cli::{run, Command};
    use clap::Parser;
    #[derive(Parser)]
    struct Cli {
        #[command(subcommand)]
        cmd: Command,
    }
    let db = dir.0.join("trials.sqlite").to_str().unwrap().to_string();
    for args in [vec!["explore", "--trials", "120"], vec!["collect"]] {
        let mut v = vec!["adaptive"];
        v.extend(args);
        v.extend(["--hand", "t42_pp", "--db", &db, "--diameter-mm", "30"]);
        let code = run(Cli::try_parse_from(v).unwrap().cmd).unwrap();
        assert_eq!(code, 0);
    }
    db
}

#[test]
fn primitives_move_the_object_cancel_stops_and_bad_goals_fail_cleanly() {
    let dir = TempDir::new("adaptive-node");
    let db = trials_db(&dir);
    let port = port();
    let node = spawn(
        "an",
        port,
        &["node", "adaptive", "--hand", "t42_pp", "--diameter-mm", "30", "--db", &db, "--period-ms", "5"],
    );
    let rt = tokio::runtime::Runtime::new().unwrap();
    rt.block_on(async {
        let bus = bus("an", port).await;
        wait_skill(&bus, "adaptive.move_object").await;
        let client = SkillClient::new(&bus, "test");

        // Before the grasp, nothing moves.
        let goal = |amplitude| PrimitiveSkillGoal {
            hand: Some("t42_pp".into()),
            synergy_set: "S1".into(),
            component: 1,
            amplitude,
        };
        let e = client.call::<Primitive>(&goal(0.04), opts()).await.unwrap_err();
        assert!(e.to_string().contains("adaptive.grasp first"), "{e}");

        let g = client.call::<Grasp>(&HandGoal { hand: Some("t42_pp".into()) }, opts()).await.unwrap();
        let start = g.object.expect("the simulated hand sees the object");

        // S1-PC1 moves the object sideways; feedback comes while it runs.
        let mut running = client.start::<Primitive>(&goal(0.04), opts()).await.unwrap();
        let mut feedback = 0;
        let done = loop {
            match running.next().await.expect("a result") {
                Ok(GoalEvent::Feedback(f)) => {
                    feedback += 1;
                    assert!(f.step <= f.steps && f.positions.iter().all(|p| (0.0..=1.0).contains(p)));
                }
                Ok(GoalEvent::Done(r)) => break r,
                Err(e) => panic!("primitive failed: {e}"),
            }
        };
        assert!(feedback >= 1);
        let moved = done.object.unwrap();
        assert!((moved.x_m - start.x_m).abs() > 0.002, "{start:?} -> {moved:?}");

        // A long primitive, cancelled: it stops early.
        let long = client.start::<Primitive>(&goal(-0.3), opts()).await.unwrap();
        tokio::time::sleep(Duration::from_millis(60)).await;
        long.cancel().await;
        let e = long.result().await.unwrap_err();
        assert_eq!(failed_kind(&e), Some(FailureKind::Cancelled), "{e}");

        // Bad goals: another hand, an unknown synergy set, a component that does not exist.
        let e = client.call::<Grasp>(&HandGoal { hand: Some("model_o".into()) }, opts()).await.unwrap_err();
        assert_eq!(failed_kind(&e), Some(FailureKind::BadGoal), "{e}");
        assert!(e.to_string().contains("t42_pp"), "{e}");
        let e = client
            .call::<Primitive>(&PrimitiveSkillGoal { synergy_set: "S9".into(), ..goal(0.01) }, opts())
            .await
            .unwrap_err();
        assert!(e.to_string().contains("S9"), "{e}");
        let e = client
            .call::<Primitive>(&PrimitiveSkillGoal { component: 7, ..goal(0.01) }, opts())
            .await
            .unwrap_err();
        assert!(e.to_string().contains("component 7"), "{e}");

        // Task model: the chart's motion, 10 mm to the right. (From the grasp's own pose,
        // y = 89.3 mm, the models trained on these 120 trials lose the object: see docs.)
        let g = client.call::<Grasp>(&HandGoal { hand: None }, opts()).await.unwrap();
        assert!(g.object.is_some());
        let (from, to) = (
            Pose2 { x_m: 0.0, y_m: 0.0873, theta_rad: 0.0 },
            Pose2 { x_m: 0.01, y_m: 0.0860, theta_rad: 0.0 },
        );
        let r = client
            .call::<MoveObject>(&MoveObjectSkillGoal { hand: None, start: from, end: to }, opts())
            .await
            .unwrap_or_else(|e| panic!("move from {from:?} to {to:?}: {e}"));
        assert!(r.steps_sent >= 10, "{r:?}");

        let r = client.call::<Release>(&HandGoal { hand: None }, opts()).await.unwrap();
        assert!(r.object.is_none());
        bus.close().await.ok();
    });
    drop(node);
}

#[test]
fn a_missing_synergy_library_is_an_error_before_joining_the_bus() {
    let (code, _, err) =
        run("an2", port(), &["node", "adaptive", "--hand", "t42_pp", "--primitives", "no/such/file.yaml"]);
    assert_ne!(code, 0);
    assert!(err.contains("no/such/file.yaml"), "{err}");
    let (code, _, err) = run("an2", port(), &["node", "adaptive", "--hand", "no_such_hand"]);
    assert_ne!(code, 0);
    assert!(err.contains("no_such_hand"), "{err}");
}

#[test]
fn the_shipped_chart_grasps_runs_primitives_and_releases() {
    let dir = TempDir::new("adaptive-chart");
    let db = trials_db(&dir);
    let port = port();
    let _node = spawn("ac", port, &["node", "adaptive", "--hand", "t42_pp", "--db", &db, "--period-ms", "2"]);
    let (code, _, err) = run(
        "ac",
        port,
        &["bus", "call", "adaptive.release", r#"{"hand": "t42_pp"}"#, "--discover-ms", "30000"],
    );
    // Release before a grasp: the node answers (it is there), with a clear failure.
    assert_ne!(code, 0);
    assert!(err.contains("grasp"), "{err}");
    let trace = dir.0.join("trace.jsonl");
    let (code, out, err) = run(
        "ac",
        port,
        &[
            "node",
            "hsm",
            "--chart",
            "statecharts/adaptive_primitives.yaml",
            "--skills",
            "skills/catalogue.yaml",
            "--trace",
            trace.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("\"final\":\"done\""), "{out}");
    let text = std::fs::read_to_string(&trace).unwrap();
    for state in ["left", "right", "pull", "move_object", "release"] {
        assert!(text.contains(&format!("\"{state}\"")), "never entered {state}:\n{text}");
    }
    assert!(text.contains("done.invoke.move"), "move_object did not succeed:\n{text}");
}
