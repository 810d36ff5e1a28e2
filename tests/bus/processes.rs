//! The bus between real processes: skills, cancel, timeout, unknown skills, corrupt payloads,
//! presence and SIGKILL.

use crate::common;

use std::time::{Duration, Instant};

use ambidex::bus::presence::{NodeWatcher, PresenceKind};
use ambidex::bus::skill::{GoalEvent, SkillError};
use ambidex::bus::{CallOptions, Node, SkillClient};
use ambidex::wire::diag::{Count, CountGoal, Echo, EchoGoal};
use ambidex::wire::JointState;
use common::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn skill_call_across_processes_streams_feedback() {
    let port = port();
    let _server = spawn("t1", port, &["node", "diag"]);
    let bus = bus("t1", port).await;
    wait_skill(&bus, "bus.count").await;
    let client = SkillClient::new(&bus, "test");
    let mut goal = client
        .start::<Count>(&CountGoal { to: 3, period_ms: 20 }, CallOptions::timeout(Duration::from_secs(10)))
        .await
        .unwrap();
    let mut feedback = Vec::new();
    let result = loop {
        match goal.next().await.expect("a result") {
            Ok(GoalEvent::Feedback(f)) => feedback.push(f.n),
            Ok(GoalEvent::Done(r)) => break r,
            Err(e) => panic!("{e}"),
        }
    };
    assert_eq!(feedback, vec![1, 2, 3]);
    assert_eq!(result.counted, 3);
    assert_eq!(goal.node(), Some("diag"));
    let echo = client.call::<Echo>(&EchoGoal { seq: 42 }, CallOptions::default()).await.unwrap();
    assert_eq!(echo.seq, 42);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn several_goals_run_at_once() {
    let port = port();
    let _server = spawn("t2", port, &["node", "diag"]);
    let bus = bus("t2", port).await;
    wait_skill(&bus, "bus.count").await;
    let client = SkillClient::new(&bus, "test");
    // Four goals at once; each reports its events in the order they arrive. Run one after the
    // other, the first to run would finish before the others sent a feedback; run together,
    // every goal has sent one before any finishes (an order of events, not a time).
    let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<(u32, bool)>();
    let mut goals = Vec::new();
    for k in 1..=4u32 {
        let g = client
            .start::<Count>(
                &CountGoal { to: 5 * k, period_ms: 40 },
                CallOptions::timeout(Duration::from_secs(60)),
            )
            .await
            .unwrap();
        goals.push((k, g));
    }
    let handles: Vec<_> = goals
        .into_iter()
        .map(|(k, mut g)| {
            let tx = tx.clone();
            tokio::spawn(async move {
                loop {
                    match g.next().await.expect("an end").unwrap() {
                        GoalEvent::Feedback(_) => tx.send((k, false)).unwrap(),
                        GoalEvent::Done(r) => {
                            tx.send((k, true)).unwrap();
                            return r.counted;
                        }
                    }
                }
            })
        })
        .collect();
    drop(tx);
    for (k, h) in handles.into_iter().enumerate() {
        assert_eq!(h.await.unwrap(), 5 * (k as u32 + 1));
    }
    let mut events = Vec::new();
    while let Some(e) = rx.recv().await {
        events.push(e);
    }
    let first_done = events.iter().position(|(_, done)| *done).expect("a goal finished");
    for k in 1..=4u32 {
        assert!(
            events[..first_done].iter().any(|(g, done)| *g == k && !done),
            "goal {k} sent no feedback before the first goal finished: the goals did not run at once ({events:?})"
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_reaches_the_running_skill() {
    let port = port();
    let _server = spawn("t3", port, &["node", "diag"]);
    let bus = bus("t3", port).await;
    wait_skill(&bus, "bus.count").await;
    let client = SkillClient::new(&bus, "test");
    let mut goal =
        client.start::<Count>(&CountGoal { to: 1000, period_ms: 20 }, CallOptions::default()).await.unwrap();
    let mut seen = 0;
    while seen < 3 {
        if let Ok(GoalEvent::Feedback(_)) = goal.next().await.unwrap() {
            seen += 1;
        }
    }
    let t0 = Instant::now();
    goal.cancel().await;
    let mut after_cancel = 0;
    let end = loop {
        match goal.next().await.expect("an end") {
            Ok(GoalEvent::Feedback(_)) => after_cancel += 1,
            Ok(GoalEvent::Done(r)) => panic!("finished despite cancel: {r:?}"),
            Err(e) => break e,
        }
    };
    assert!(end.is_cancelled(), "{end}");
    // The server's own clock: at most two more counts (20 ms apart) ran after the cancel. The
    // wall-clock bound only tells a cancel from the goal running out (20 s).
    assert!(after_cancel <= 2, "{after_cancel} feedbacks after cancel");
    assert!(t0.elapsed() < Duration::from_secs(5), "cancel took {:?}", t0.elapsed());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn timeout_fails_and_cancels() {
    let port = port();
    let _server = spawn("t4", port, &["node", "diag"]);
    let bus = bus("t4", port).await;
    wait_skill(&bus, "bus.count").await;
    let client = SkillClient::new(&bus, "test");
    let t0 = Instant::now();
    let err = client
        .call::<Count>(
            &CountGoal { to: 1000, period_ms: 10 },
            CallOptions::timeout(Duration::from_millis(300)),
        )
        .await
        .unwrap_err();
    assert!(matches!(err, SkillError::Timeout { .. }), "{err}");
    // The call ends at its timeout, not when the goal would have (10 s).
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
    // The server is still healthy and the timed-out goal is gone.
    let r = client
        .call::<Count>(&CountGoal { to: 2, period_ms: 1 }, CallOptions::timeout(Duration::from_secs(5)))
        .await;
    assert_eq!(r.unwrap().counted, 2);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn unknown_skill_fails_fast() {
    let port = port();
    let _server = spawn("t5", port, &["node", "diag"]);
    let bus = bus("t5", port).await;
    wait_skill(&bus, "bus.count").await;
    let client = SkillClient::new(&bus, "test");
    let t0 = Instant::now();
    let goal = client.start_raw("arm.fly", vec![1, 2, 3], CallOptions::default()).await.unwrap();
    let err = goal.result().await.unwrap_err();
    assert_eq!(err, SkillError::NoServer { cell: "t5".into(), skill: "arm.fly".into() });
    // Failed, not left waiting (the call has no timeout).
    assert!(t0.elapsed() < Duration::from_secs(5), "took {:?}", t0.elapsed());
    assert_eq!(err.to_string(), "no node of cell `t5` serves the skill `arm.fly`");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_goal_of_the_wrong_type_is_rejected_with_its_reason() {
    let port = port();
    let _server = spawn("t6", port, &["node", "diag"]);
    let bus = bus("t6", port).await;
    wait_skill(&bus, "bus.echo").await;
    let client = SkillClient::new(&bus, "test");
    let wrong = ambidex::bus::codec::encode(&CountGoal { to: 1, period_ms: 1 });
    let err = client
        .start_raw("bus.echo", wrong, CallOptions::default())
        .await
        .unwrap()
        .result()
        .await
        .unwrap_err();
    let text = err.to_string();
    assert!(text.contains("BadGoal") && text.contains("expected a `ambidex.EchoGoal` message"), "{text}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn corrupt_payloads_are_logged_not_fatal() {
    let port = port();
    let bus = bus("t7", port).await;
    let node = Node::join(&bus, "listener").await.unwrap();
    let sub = node.subscribe_key::<JointState>("ambidex/t7/src/joints").await.unwrap();
    // Another process publishes garbage, then a real message.
    let (code, _, err) =
        run("t7", port, &["bus", "pub", "ambidex/t7/src/joints", "--raw", "{\"json\": true}"]);
    assert_eq!(code, 0, "{err}");
    let js = r#"{"stamp_ns":5,"seq":9,"names":["a"],"position_rad":[0.5],"velocity_rad_s":[0.0],"effort_nm":[0.0]}"#;
    let (code, _, err) =
        run("t7", port, &["bus", "pub", "ambidex/t7/src/joints", "--type", "ambidex.JointState", js]);
    assert_eq!(code, 0, "{err}");
    let got =
        tokio::time::timeout(Duration::from_secs(10), sub.recv()).await.expect("the valid sample").unwrap();
    assert_eq!(got.msg.seq, 9);
    assert_eq!(got.msg.position_rad, vec![0.5]);
    assert_eq!(sub.decode_errors(), 1);
    assert!(sub.last_error().unwrap().to_string().contains("not an ambidex payload"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn echo_tool_survives_a_foreign_payload() {
    let port = port();
    let echo = spawn("t8", port, &["bus", "echo", "ambidex/t8/**", "--count", "2", "--json"]);
    echo.wait_for("listening on", Duration::from_secs(20)).expect("echo started");
    let (code, _, err) = run("t8", port, &["bus", "pub", "ambidex/t8/x/y", "--raw", "garbage"]);
    assert_eq!(code, 0, "{err}");
    let js = r#"{"stamp_ns":1,"seq":2,"names":[],"position_rad":[],"velocity_rad_s":[],"effort_nm":[]}"#;
    let (code, _, err) =
        run("t8", port, &["bus", "pub", "ambidex/t8/x/y", "--type", "ambidex.JointState", js]);
    assert_eq!(code, 0, "{err}");
    let first = echo.wait_for("\"key\"", Duration::from_secs(10)).unwrap();
    assert!(first.contains("\"error\"") && first.contains("not an ambidex payload"), "{first}");
    let second = echo.wait_for("\"key\"", Duration::from_secs(10)).unwrap();
    let v: serde_json::Value = serde_json::from_str(&second).unwrap();
    assert_eq!(v["type"], "ambidex.JointState");
    assert_eq!(v["data"]["seq"], 2);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkill_is_seen_as_vanish() {
    let port = port();
    let bus = bus("t9", port).await;
    let watcher = NodeWatcher::new(&bus).await.unwrap();
    let victim = spawn("t9", port, &["node", "diag", "--name", "victim"]);
    let appear = tokio::time::timeout(Duration::from_secs(30), watcher.next()).await.unwrap().unwrap();
    assert_eq!((appear.event, appear.node.as_str()), (PresenceKind::Appear, "victim"));
    let t0 = Instant::now();
    victim.signal(libc::SIGKILL);
    let vanish = tokio::time::timeout(Duration::from_secs(10), watcher.next())
        .await
        .expect("vanish reported")
        .unwrap();
    assert_eq!((vanish.event, vanish.node.as_str()), (PresenceKind::Vanish, "victim"));
    assert!(t0.elapsed() < Duration::from_secs(3), "{:?}", t0.elapsed());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_server_killed_mid_goal_is_reported() {
    let port = port();
    let server = spawn("t10", port, &["node", "diag"]);
    let bus = bus("t10", port).await;
    wait_skill(&bus, "bus.count").await;
    let client = SkillClient::new(&bus, "test");
    let mut goal =
        client.start::<Count>(&CountGoal { to: 1000, period_ms: 20 }, CallOptions::default()).await.unwrap();
    assert!(matches!(goal.next().await, Some(Ok(GoalEvent::Feedback(_)))));
    server.signal(libc::SIGKILL);
    let end = tokio::time::timeout(Duration::from_secs(10), async {
        loop {
            match goal.next().await {
                Some(Ok(GoalEvent::Feedback(_))) => continue,
                other => return other,
            }
        }
    })
    .await
    .expect("the client learns that the server died");
    match end {
        Some(Err(SkillError::ServerVanished { node, .. })) => assert_eq!(node, "diag"),
        other => panic!("expected ServerVanished, got {other:?}"),
    }
}

#[test]
fn cli_watch_nodes_and_list() {
    let port = port();
    let watch = spawn("t11", port, &["bus", "watch-nodes", "--json", "--count", "2"]);
    std::thread::sleep(Duration::from_millis(500));
    let node = spawn("t11", port, &["node", "diag", "--name", "arm/right"]);
    let line = watch.wait_for("appear", Duration::from_secs(30)).expect("appear line");
    let v: serde_json::Value = serde_json::from_str(&line).unwrap();
    assert_eq!(v["event"], "appear");
    assert_eq!(v["node"], "arm/right");
    assert!(v["t_unix_ns"].as_u64().unwrap() > 1_600_000_000_000_000_000);
    let (code, out, err) = run("t11", port, &["bus", "list", "--json"]);
    assert_eq!(code, 0, "{err}");
    let nodes: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let arm = nodes.as_array().unwrap().iter().find(|n| n["node"] == "arm/right").expect("listed");
    assert_eq!(arm["skills"], serde_json::json!(["bus.count", "bus.echo", "bus.stream"]));
    assert_eq!(arm["topics"], serde_json::json!(["stream"]));
    node.signal(libc::SIGTERM);
    let line = watch.wait_for("vanish", Duration::from_secs(10)).expect("vanish line");
    assert!(line.contains("\"node\":\"arm/right\""), "{line}");
}

#[test]
fn cli_call_prints_feedback_and_result_and_names_unknown_skills() {
    let port = port();
    let _node = spawn("t12", port, &["node", "diag"]);
    let (code, out, err) = run(
        "t12",
        port,
        &["bus", "call", "bus.count", r#"{"to": 2, "period_ms": 10}"#, "--json", "--discover-ms", "30000"],
    );
    assert_eq!(code, 0, "{err}");
    let lines: Vec<serde_json::Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 3, "{out}");
    assert_eq!(lines[0]["feedback"]["n"], 1);
    assert_eq!(lines[2]["result"]["counted"], 2);
    assert_eq!(lines[2]["node"], "diag");

    let (code, _, err) = run("t12", port, &["bus", "call", "bus.cuont", "{}"]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown skill `bus.cuont`; did you mean `bus.count`?"), "{err}");

    let (code, _, err) = run("t12", port, &["bus", "call", "bus.count", r#"{"to": "many"}"#]);
    assert_eq!(code, 2);
    assert!(err.contains("not a valid goal for `bus.count`"), "{err}");

    let t0 = Instant::now();
    let (code, _, err) =
        run("t12", port, &["bus", "call", "speech.say", r#"{"text": "hi"}"#, "--discover-ms", "500"]);
    assert_eq!(code, 1);
    assert!(err.contains("no node of cell `t12` serves `speech.say`"), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(10));

    let (code, out, err) = run(
        "t12",
        port,
        &[
            "bus",
            "call",
            "bus.count",
            r#"{"to": 100, "period_ms": 20}"#,
            "--cancel-after",
            "0.2",
            "--json",
            "--discover-ms",
            "30000",
        ],
    );
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("\"kind\":\"cancelled\""), "{out}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_subscriber_nobody_reads_does_not_stall_the_process() {
    use ambidex::wire::diag::{Stream, StreamGoal};
    let port = port();
    let _server = spawn("t9", port, &["node", "diag"]);
    let bus = bus("t9", port).await;
    wait_skill(&bus, "bus.stream").await;
    let me = Node::join(&bus, "reader").await.unwrap();
    // Subscribed, never read: its queue fills up.
    let _unread = me.subscribe_key::<JointState>("ambidex/t9/diag/stream").await.unwrap();
    let client = SkillClient::new(&bus, "test");
    let flood = StreamGoal { hz: 0.0, count: 20_000, joints: 7, every: true };
    let r = client.call::<Stream>(&flood, CallOptions::timeout(Duration::from_secs(60))).await.unwrap();
    assert_eq!(r.sent, 20_000);
    // Skill replies still get through.
    let t0 = Instant::now();
    let echo = client
        .call::<Echo>(&EchoGoal { seq: 7 }, CallOptions::timeout(Duration::from_secs(5)))
        .await
        .unwrap();
    assert_eq!(echo.seq, 7);
    assert!(t0.elapsed() < Duration::from_secs(2), "{:?}", t0.elapsed());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_frame_larger_than_one_batch_crosses_in_fragments() {
    // 1280x720 grayscale: 900 KiB, thirty-one fragments of at most 30 KiB.
    let port = port();
    let echo = spawn("t12", port, &["bus", "echo", "ambidex/t12/**", "--count", "3", "--json"]);
    echo.wait_for("listening on", Duration::from_secs(20)).expect("echo started");
    let bus = bus("t12", port).await;
    let node = Node::join(&bus, "cam").await.unwrap();
    let camera = node.publisher::<ambidex::wire::GrayFrame>("camera").await.unwrap();
    let joints = node.publisher::<JointState>("joints").await.unwrap();
    // Until the echo process hears us, small messages.
    let heard = async {
        loop {
            joints.put(&JointState { seq: 1, ..Default::default() }).await.unwrap();
            if let Some(line) = echo.line(Duration::from_millis(200)) {
                if line.contains("\"key\"") {
                    return line;
                }
            }
        }
    };
    let line = tokio::time::timeout(Duration::from_secs(20), heard).await.expect("echo hears the cell");
    assert!(line.contains("\"seq\":1"), "{line}");
    let (w, h) = (1280u32, 720u32);
    let data: Vec<u8> = (0..w * h).map(|i| (i % 251) as u8).collect();
    let frame = ambidex::wire::GrayFrame { t_s: 1.5, width: w, height: h, stride_bytes: w, data };
    camera.put(&frame).await.unwrap();
    // The link survives the big message: a small one still arrives after it.
    joints.put(&JointState { seq: 7, ..Default::default() }).await.unwrap();
    let first = echo.wait_for("\"key\"", Duration::from_secs(20)).expect("the frame arrives");
    let v: serde_json::Value = serde_json::from_str(&first).unwrap();
    assert_eq!(v["type"], "ambidex.GrayFrame", "{}", &first[..first.len().min(300)]);
    let pixels = v["data"]["data"].as_array().unwrap();
    assert_eq!(pixels.len(), (w * h) as usize);
    assert_eq!(pixels[1000].as_u64(), Some(1000 % 251));
    let second = echo.wait_for("\"key\"", Duration::from_secs(10)).expect("the joint state arrives");
    assert!(second.contains("ambidex.JointState") && second.contains("\"seq\":7"), "{second}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_goal_larger_than_one_message_is_refused_by_name() {
    let port = port();
    let _server = spawn("t13", port, &["node", "diag"]);
    let bus = bus("t13", port).await;
    wait_skill(&bus, "bus.echo").await;
    let client = SkillClient::new(&bus, "test");
    let Err(err) = client.start_raw("bus.echo", vec![0u8; 100_000], CallOptions::default()).await else {
        panic!("a 100 kB goal was sent")
    };
    let text = err.to_string();
    assert!(text.contains("bus.echo") && text.contains("100000 bytes") && text.contains("at most"), "{text}");
    // The refusal sent nothing; the server still answers.
    let echo = client.call::<Echo>(&EchoGoal { seq: 3 }, CallOptions::timeout(Duration::from_secs(10))).await;
    assert_eq!(echo.unwrap().seq, 3);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_call_finds_the_new_server_after_the_last_one_died() {
    // The client remembers which node served a skill and asks it directly next time; when that
    // node is gone, the call goes to whichever node serves the skill now.
    let port = port();
    let bus = bus("t14", port).await;
    let client = SkillClient::new(&bus, "test");
    let first = spawn("t14", port, &["node", "diag", "--name", "diag/a"]);
    wait_skill(&bus, "bus.echo").await;
    let mut goal = client
        .start::<Echo>(&EchoGoal { seq: 1 }, CallOptions::timeout(Duration::from_secs(10)))
        .await
        .unwrap();
    assert!(matches!(goal.next().await, Some(Ok(GoalEvent::Done(_)))));
    assert_eq!(goal.node(), Some("diag/a"));
    first.signal(libc::SIGKILL);
    let watcher = NodeWatcher::new(&bus).await.unwrap();
    let _second = spawn("t14", port, &["node", "diag", "--name", "diag/b"]);
    let t0 = Instant::now();
    loop {
        let event = tokio::time::timeout(Duration::from_secs(30), watcher.next()).await.unwrap().unwrap();
        if (event.event, event.node.as_str()) == (PresenceKind::Appear, "diag/b") {
            break;
        }
    }
    let mut goal = client
        .start::<Echo>(&EchoGoal { seq: 2 }, CallOptions::timeout(Duration::from_secs(10)))
        .await
        .unwrap();
    match goal.next().await {
        Some(Ok(GoalEvent::Done(r))) => assert_eq!(r.seq, 2),
        other => panic!("expected the echo from diag/b, got {other:?} after {:?}", t0.elapsed()),
    }
    assert_eq!(goal.node(), Some("diag/b"));
}

/// A server hears its caller vanish when the caller's session closes mid-goal, and not while
/// the caller waits.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_server_hears_its_caller_vanish() {
    use ambidex::wire::diag::CountResult;
    let port = port();
    let server_bus = bus("cv", port).await;
    let node = Node::join(&server_bus, "waiter").await.unwrap();
    let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<(u64, String)>();
    node.serve::<Count, _, _>(move |goal: CountGoal, ctx| {
        let tx = tx.clone();
        async move {
            let wait = Duration::from_millis(goal.period_ms);
            tokio::select! {
                _ = ctx.caller_vanished() => {
                    let _ = tx.send((ctx.goal_id(), ctx.client().to_string()));
                    Err(ambidex::bus::SkillFailure::aborted("the caller vanished"))
                }
                _ = tokio::time::sleep(wait) => Ok(CountResult { counted: goal.to }),
            }
        }
    })
    .await
    .unwrap();
    let client_bus = bus("cv", port).await;
    wait_skill(&client_bus, "bus.count").await;
    let client = SkillClient::new(&client_bus, "short-lived");
    // Waiting longer than the server gives a caller token to appear: not vanished.
    let r =
        client.call::<Count>(&CountGoal { to: 3, period_ms: 3000 }, CallOptions::default()).await.unwrap();
    assert_eq!(r.counted, 3);
    assert!(rx.try_recv().is_err(), "a waiting caller was taken for gone");
    // The caller's session closes mid-goal: the server hears it at once.
    let goal =
        client.start::<Count>(&CountGoal { to: 1, period_ms: 60_000 }, CallOptions::default()).await.unwrap();
    let id = goal.goal_id();
    tokio::time::sleep(Duration::from_millis(300)).await;
    let closed = Instant::now();
    client_bus.close().await.unwrap();
    let (vanished, who) =
        tokio::time::timeout(Duration::from_secs(5), rx.recv()).await.expect("vanish heard").unwrap();
    assert_eq!((vanished, who.as_str()), (id, "short-lived"));
    assert!(closed.elapsed() < Duration::from_secs(1), "{:?}", closed.elapsed());
}
