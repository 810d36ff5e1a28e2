//! Embedded mode: several nodes and their clients on one session in one process, with the
//! same node code as in distributed mode.

use crate::common;

use std::time::Duration;

use ambidex::bus::presence::{list_nodes, NodeWatcher, PresenceKind};
use ambidex::bus::{CallOptions, SkillClient};
use ambidex::cell::{CellConfig, NodeEnv, NodeSpec};
use ambidex::wire::diag::{Count, CountGoal, Echo, EchoGoal};
use common::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn nodes_and_clients_share_one_session() {
    let port = port();
    let bus = bus("emb", port).await;
    let watcher = NodeWatcher::new(&bus).await.unwrap();
    let mut cell =
        CellConfig::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/cell.yaml")).unwrap();
    cell.nodes = vec![
        NodeSpec { name: Some("diag/a".into()), ..NodeSpec::of_kind("diag").unwrap() },
        NodeSpec { name: Some("diag/b".into()), ..NodeSpec::of_kind("diag").unwrap() },
    ];
    let nodes = ambidex::cell::start_all(&bus, &cell, &NodeEnv::from_process()).await.unwrap();
    let mut appeared = Vec::new();
    while appeared.len() < 2 {
        let ev = tokio::time::timeout(Duration::from_secs(10), watcher.next()).await.unwrap().unwrap();
        assert_eq!(ev.event, PresenceKind::Appear);
        appeared.push(ev.node);
    }
    appeared.sort();
    assert_eq!(appeared, vec!["diag/a", "diag/b"]);
    // A query window long enough for a loaded machine; both nodes are known to be up.
    let listed = list_nodes(&bus, Duration::from_secs(2)).await.unwrap();
    assert_eq!(listed.len(), 2);
    let client = SkillClient::new(&bus, "test");
    assert_eq!(client.call::<Echo>(&EchoGoal { seq: 7 }, CallOptions::default()).await.unwrap().seq, 7);
    let r = client
        .call::<Count>(&CountGoal { to: 3, period_ms: 5 }, CallOptions::timeout(Duration::from_secs(5)))
        .await;
    assert_eq!(r.unwrap().counted, 3);
    // Both nodes serve bus.count: one runs the goal; a named node runs it when asked.
    let mut goal = client
        .start::<Count>(&CountGoal { to: 3, period_ms: 20 }, CallOptions::timeout(Duration::from_secs(5)))
        .await
        .unwrap();
    let mut feedback = Vec::new();
    while let Some(ev) = goal.next().await {
        match ev.unwrap() {
            ambidex::bus::skill::GoalEvent::Feedback(f) => feedback.push(f.n),
            ambidex::bus::skill::GoalEvent::Done(r) => assert_eq!(r.counted, 3),
        }
    }
    assert_eq!(feedback, vec![1, 2, 3], "feedback of one server only");
    let mut goal = client
        .start::<Count>(
            &CountGoal { to: 2, period_ms: 20 },
            CallOptions::timeout(Duration::from_secs(5)).on_node("diag/b"),
        )
        .await
        .unwrap();
    while let Some(ev) = goal.next().await {
        ev.unwrap();
    }
    assert_eq!(goal.node(), Some("diag/b"));
    let mut nodes = nodes.into_iter();
    let first = nodes.next().unwrap();
    assert_eq!(first.stop().await.unwrap(), ambidex::cell::NodeExit::Stopped);
    let ev = tokio::time::timeout(Duration::from_secs(5), watcher.next()).await.unwrap().unwrap();
    assert_eq!((ev.event, ev.node.as_str()), (PresenceKind::Vanish, "diag/a"));
    // The other node still serves.
    assert_eq!(client.call::<Echo>(&EchoGoal { seq: 8 }, CallOptions::default()).await.unwrap().seq, 8);
    ambidex::cell::stop_all(nodes.collect()).await;
}

/// The shipped cell files and launch files load, each node with its settings checked.
#[test]
fn shipped_cell_and_launch_files_load() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let jar = CellConfig::load(&root.join("config/cells/jar.yaml")).unwrap();
    let names: Vec<String> = jar.nodes.iter().map(|n| n.name()).collect();
    for want in ["sim", "vision", "arm", "hand/right", "hand/left", "speech", "hsm"] {
        assert!(names.iter().any(|n| n == want), "{want} not in {names:?}");
    }
    CellConfig::load(&root.join("config/cell.yaml")).unwrap();
    for launch in ["config/launch/cell.yaml", "config/launch/jar.yaml"] {
        ambidex::launch::LaunchFile::load(&root.join(launch)).unwrap_or_else(|e| panic!("{launch}: {e}"));
    }
}
