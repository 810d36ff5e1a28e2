//! `ambidex node hand`: the Shadow hand server as a real process, called over the bus.

use crate::common;

use std::time::{Duration, Instant};

use ambidex::bus::{CallOptions, FailureKind, GoalEvent, SkillClient, SkillError};
use ambidex::wire::hand::{Grasp, GraspGoal, Open, OpenGoal, UkrCycle, UkrCycleGoal};
use ambidex::wire::JointState;
use common::*;

fn failed_kind(e: &SkillError) -> Option<FailureKind> {
    match e {
        SkillError::Failed { failure, .. } => Some(failure.kind),
        _ => None,
    }
}

fn on(node: &str) -> CallOptions {
    CallOptions::timeout(Duration::from_secs(30)).on_node(node)
}

#[test]
fn grasp_open_cycle_and_cancel_over_the_bus() {
    let port = port();
    let right = spawn_with(
        "hn",
        port,
        &["node", "hand", "--side", "right", "--hold", "power"],
        &[("RUST_LOG", "ambidex=debug")],
    );
    let _left = spawn("hn", port, &["node", "hand", "--side", "left"]);
    let rt = tokio::runtime::Runtime::new().unwrap();
    rt.block_on(async {
        let bus = bus("hn", port).await;
        wait_skill(&bus, "hand.ukr_cycle").await;
        let deadline = Instant::now() + Duration::from_secs(30);
        while ambidex::bus::presence::list_nodes(&bus, Duration::from_millis(300))
            .await
            .unwrap()
            .iter()
            .filter(|n| n.node.starts_with("hand/") && n.skills.iter().any(|s| s == "hand.grasp"))
            .count()
            < 2
        {
            assert!(Instant::now() < deadline, "both hand nodes did not come up");
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        let me = ambidex::bus::Node::join(&bus, "test").await.unwrap();
        let joints = me.subscribe_key::<JointState>("ambidex/hn/hand/right/joints").await.unwrap();
        let client = SkillClient::new(&bus, "test");

        // The right hand holds the power prototype's object: three or more fingers touch.
        let power = GraspGoal { prototype: "power".into() };
        let r = client.call::<Grasp>(&power, on("hand/right")).await.unwrap();
        assert!(r.touching.len() >= 3, "{r:?}");
        // The left hand holds nothing: the grasp closes fully and fails, saying why.
        let e = client.call::<Grasp>(&power, on("hand/left")).await.unwrap_err();
        assert_eq!(failed_kind(&e), Some(FailureKind::Aborted), "{e}");
        assert!(
            e.to_string().contains("grasp `power` does not hold") && e.to_string().contains("touched"),
            "{e}"
        );
        // An unknown prototype is a clear error naming it.
        let e = client
            .call::<Grasp>(&GraspGoal { prototype: "claw".into() }, on("hand/right"))
            .await
            .unwrap_err();
        assert!(e.to_string().contains("claw"), "{e}");

        let r = client.call::<Open>(&OpenGoal { prototype: None }, on("hand/right")).await.unwrap();
        assert!(r.posture.q_rad.iter().all(|q| q.abs() < 1e-6), "{r:?}");

        // The posture is published while the hand moves.
        let js = tokio::time::timeout(Duration::from_secs(5), joints.recv())
            .await
            .ok()
            .flatten()
            .expect("a joint state")
            .msg;
        assert_eq!(js.names.len(), 24);
        assert_eq!(js.names[0], "WRJ2");

        // A cycle with feedback, then one cancelled soon after it starts.
        let goal = UkrCycleGoal { radius_m: 0.025, speed: 0.25, cycles: 1, squeeze_m: None };
        let mut g = client.start::<UkrCycle>(&goal, on("hand/right")).await.unwrap();
        let mut feedback = 0;
        let done = loop {
            match g.next().await.expect("a result") {
                Ok(GoalEvent::Feedback(f)) => {
                    eprintln!("feedback {f:?}");
                    feedback += 1
                }
                Ok(GoalEvent::Done(r)) => break r,
                Err(e) => {
                    while let Some(l) = right.line(Duration::from_millis(200)) {
                        eprintln!("node: {l}");
                    }
                    panic!("{e}")
                }
            }
        };
        assert_eq!(done.cycles_done, 1);
        assert_eq!(feedback, 1);
        let long = UkrCycleGoal { cycles: 20, ..goal.clone() };
        let g = client.start::<UkrCycle>(&long, on("hand/right")).await.unwrap();
        tokio::time::sleep(Duration::from_millis(300)).await;
        let t0 = Instant::now();
        g.cancel().await;
        let e = g.result().await.unwrap_err();
        assert!(
            matches!(&e, SkillError::Failed { failure, .. } if failure.kind == FailureKind::Cancelled),
            "{e}"
        );
        assert!(t0.elapsed() < Duration::from_secs(2), "cancel took {:?}", t0.elapsed());
        // Too fast a cycle is refused with the reason.
        let e = client
            .call::<UkrCycle>(&UkrCycleGoal { speed: 5.0, ..goal }, on("hand/right"))
            .await
            .unwrap_err();
        assert!(
            matches!(&e, SkillError::Failed { failure, .. } if failure.kind == FailureKind::BadGoal),
            "{e}"
        );
        bus.close().await.ok();
    });
}

#[test]
fn a_bad_side_or_missing_manifold_is_an_error_before_joining_the_bus() {
    let (code, _, err) = run("hn2", port(), &["node", "hand", "--side", "middle"]);
    assert_ne!(code, 0);
    assert!(err.contains("--side"), "{err}");
    let (code, _, err) = run("hn2", port(), &["node", "hand", "--hold", "claw"]);
    assert_ne!(code, 0);
    assert!(err.contains("claw"), "{err}");
}

#[test]
fn the_hand_node_drives_the_simulated_worlds_hand_over_the_bus() {
    let port = port();
    // No camera: a debug build renders its frames slower than real time, and the hand keeps
    // the world's time.
    let _sim = spawn("hn3", port, &["node", "sim", "--camera-hz", "0"]);
    let _hand = spawn("hn3", port, &["node", "hand", "--side", "right", "--sim-world"]);
    let rt = tokio::runtime::Runtime::new().unwrap();
    rt.block_on(async {
        let bus = bus("hn3", port).await;
        wait_skill(&bus, "hand.grasp").await;
        let me = ambidex::bus::Node::join(&bus, "test").await.unwrap();
        let sim_joints = me.subscribe_key::<JointState>("ambidex/hn3/sim/joints/right_hand").await.unwrap();
        let open = tokio::time::timeout(Duration::from_secs(30), sim_joints.recv()).await.unwrap().unwrap();
        let ffj3 = open.msg.names.iter().position(|n| n == "FFJ3").unwrap();
        assert!(open.msg.position_rad[ffj3].abs() < 0.2, "{:?}", open.msg.position_rad);
        // Nothing is between the fingers of the simulated hand: the power grasp closes the
        // simulated fingers fully, feels nothing, and says so.
        let client = SkillClient::new(&bus, "test");
        let power = GraspGoal { prototype: "power".into() };
        let e = client.call::<Grasp>(&power, on("hand/right")).await.unwrap_err();
        assert_eq!(failed_kind(&e), Some(FailureKind::Aborted), "{e}");
        assert!(e.to_string().contains("0 of 3"), "{e}");
        // The simulator's hand closed: its index finger's middle joint is near the target.
        // (A debug build may simulate slower than real time: give the fingers time to arrive.)
        let mut closed = 0.0;
        for _ in 0..20 {
            closed = newest(&sim_joints).await.position_rad[ffj3];
            if closed > 1.2 {
                break;
            }
            tokio::time::sleep(Duration::from_millis(250)).await;
        }
        assert!(closed > 1.2, "FFJ3 at {closed} rad after the power grasp");
        let r = client.call::<Open>(&OpenGoal { prototype: None }, on("hand/right")).await.unwrap();
        let _ = r;
        let mut reopened = f64::NAN;
        for _ in 0..20 {
            reopened = newest(&sim_joints).await.position_rad[ffj3];
            if reopened < 0.3 {
                break;
            }
            tokio::time::sleep(Duration::from_millis(250)).await;
        }
        assert!(reopened < 0.3, "FFJ3 at {reopened} rad after hand.open");
    });
}

/// The newest joint state: what the subscriber queued is drained, then one more is awaited.
async fn newest(sub: &ambidex::bus::pubsub::Subscriber<JointState>) -> JointState {
    while let Ok(Some(_)) = tokio::time::timeout(Duration::from_millis(5), sub.recv()).await {}
    tokio::time::timeout(Duration::from_secs(10), sub.recv()).await.unwrap().unwrap().msg
}

#[test]
fn a_sim_world_hand_without_a_simulator_says_what_is_missing() {
    let (code, _, err) =
        run("hn4", port(), &["node", "hand", "--side", "left", "--sim-world", "--sim-wait-s", "1"]);
    assert_ne!(code, 0);
    assert!(err.contains("ambidex node sim") && err.contains("left_hand"), "{err}");
}

const TURN_CHART: &str = "statechart: turn_lid
states:
  grasp:
    invoke: { id: grasp, skill: hand.grasp, with: { prototype: power } }
    on_done: turn
    on_error: failed
  turn:
    invoke: { id: turn, skill: hand.ukr_cycle, with: { radius_m: 0.025, speed: 0.25, cycles: 1 } }
    on_done: release
    on_error: failed
  release:
    invoke: { id: open, skill: hand.open, with: { prototype: power } }
    on_done: done
    on_error: failed
  done: { final: success }
  failed: { final: failure }
";

/// A chart that grasps, turns and opens: on the simulated hand, which touches nothing, the
/// grasp fails, the chart ends in `failed` and `node hsm` exits 1; on the kinematic hand that
/// holds the power prototype's object it ends in `done` and exits 0.
#[test]
fn a_chart_that_grasps_fails_when_the_grasp_does_not_hold() {
    let dir = TempDir::new("hand-chart");
    let chart = dir.0.join("turn.yaml");
    std::fs::write(&chart, TURN_CHART).unwrap();
    let chart = chart.to_str().unwrap().to_string();
    let rt = tokio::runtime::Runtime::new().unwrap();

    let sim_port = port();
    let _sim = spawn("hn5", sim_port, &["node", "sim", "--camera-hz", "0"]);
    let _hand = spawn("hn5", sim_port, &["node", "hand", "--side", "right", "--sim-world"]);
    rt.block_on(async { wait_skill(&bus("hn5", sim_port).await, "hand.grasp").await });
    let (code, out, err) = run("hn5", sim_port, &["node", "hsm", "--chart", &chart]);
    assert_eq!(code, 1, "{out}\n{err}");
    assert!(out.contains("\"final\":\"failed\"") && out.contains("\"outcome\":\"failure\""), "{out}");

    let held_port = port();
    let _held = spawn("hn6", held_port, &["node", "hand", "--side", "right", "--hold", "power"]);
    rt.block_on(async { wait_skill(&bus("hn6", held_port).await, "hand.ukr_cycle").await });
    let (code, out, err) = run("hn6", held_port, &["node", "hsm", "--chart", &chart]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("\"final\":\"done\"") && out.contains("\"outcome\":\"success\""), "{out}");
}

/// `ambidex node hand --side left` in a cell with both hands runs the cell's `hand/left` entry
/// (before, the first hand entry was taken and the node ran as a second `hand/right`).
#[test]
fn the_side_flag_picks_that_sides_entry_of_the_cell_file() {
    let dir = common::tempdir::TempDir::new("two-hands");
    let file = dir.path().join("two_hands.yaml");
    std::fs::write(
        &file,
        "cell: hside\nnodes:\n  - kind: hand\n    name: hand/right\n    settings: {side: right}\n  - kind: hand\n    name: hand/left\n    settings: {side: left}\n",
    )
    .unwrap();
    let cell_file = file.to_str().unwrap();
    for (flags, want) in [(&["--side", "left"][..], "node hand/left up"), (&[][..], "node hand/right up")] {
        let mut args = vec!["--cell-config", cell_file, "node", "hand"];
        args.extend_from_slice(flags);
        let p = spawn("hside", port(), &args);
        let up = p.wait_for("up in cell", Duration::from_secs(30));
        assert!(up.as_deref().is_some_and(|l| l.contains(want)), "{flags:?}: {up:?}");
    }
}
