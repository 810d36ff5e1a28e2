//! `ambidex node sim --lockstep`: steps on request over the bus, publishes joint states and
//! camera frames, and reports a bad joint command without stopping.

use crate::common;

use std::time::Duration;

use ambidex::bus::presence::{NodeWatcher, PresenceKind};
use ambidex::bus::BusEvent;
use ambidex::bus::Node;
use ambidex::wire::sim::Step as SimStep;
use ambidex::wire::{GrayFrame, JointState};
use common::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lockstep_world_on_the_bus() {
    let port = port();
    let bus = bus("ts", port).await;
    let watcher = NodeWatcher::new(&bus).await.unwrap();
    let me = Node::join(&bus, "tester").await.unwrap();
    let joints = me.subscribe_key::<JointState>("ambidex/ts/sim/joints/right_arm").await.unwrap();
    let frames = me.subscribe_key::<GrayFrame>("ambidex/ts/sim/camera").await.unwrap();
    let events = me.subscribe_key::<BusEvent>("ambidex/ts/events/sim/**").await.unwrap();
    let _sim =
        spawn("ts", port, &["node", "sim", "--lockstep", "--scenario", "config/scenarios/handover.yaml"]);
    let up = tokio::time::timeout(Duration::from_secs(60), async {
        while let Some(ev) = watcher.next().await {
            if ev.node == "sim" && ev.event == PresenceKind::Appear {
                return true;
            }
        }
        false
    })
    .await
    .unwrap_or(false);
    assert!(up, "the sim node did not come up");
    bus.settle(Duration::from_secs(1)).await;
    // Nothing moves until asked.
    assert!(tokio::time::timeout(Duration::from_millis(300), joints.recv()).await.is_err());
    let session = bus.session().clone();
    session.put("ambidex/ts/sim/step", ambidex::bus::codec::encode(&SimStep { n: 50 })).await.unwrap();
    let mut seqs = Vec::new();
    while seqs.len() < 50 {
        let js = tokio::time::timeout(Duration::from_secs(30), joints.recv())
            .await
            .expect("joint states")
            .unwrap();
        assert_eq!(js.msg.position_rad.len(), 7);
        seqs.push(js.msg.seq);
    }
    assert_eq!(seqs, (1..=50).collect::<Vec<u64>>());
    let frame = tokio::time::timeout(Duration::from_secs(30), frames.recv()).await.expect("a frame").unwrap();
    assert_eq!((frame.msg.width, frame.msg.height), (1280, 720));
    assert_eq!(frame.msg.data.len(), 1280 * 720);
    // A command of the wrong length is reported and the world goes on.
    let bad = JointState { position_rad: vec![0.0; 3], ..Default::default() };
    session.put("ambidex/ts/sim/cmd/right_arm", ambidex::bus::codec::encode(&bad)).await.unwrap();
    session.put("ambidex/ts/sim/step", ambidex::bus::codec::encode(&SimStep { n: 5 })).await.unwrap();
    let ev =
        tokio::time::timeout(Duration::from_secs(30), events.recv()).await.expect("a rejection").unwrap();
    assert_eq!(ev.msg.name, "command.rejected");
    assert!(ev.msg.data_json.contains("right_arm"), "{}", ev.msg.data_json);
    let more =
        tokio::time::timeout(Duration::from_secs(30), joints.recv()).await.expect("still stepping").unwrap();
    assert_eq!(more.msg.seq, 51);
}
