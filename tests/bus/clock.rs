//! The world's clock over the bus (`ambidex::bus::clock`): a leader that steps only as far as
//! its followers let it, followers that wait for its time, the lease that leaves a silent
//! follower out, and a follower that never comes.

use crate::common;

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

use ambidex::bus::clock::{ClockError, ClockFollower, ClockLeader};
use ambidex::bus::Node;
use common::*;

/// A leader at 1 ms steps on its own thread: steps as its followers allow, publishes its time
/// after each batch; returns the times it stepped to.
fn lead(mut leader: ClockLeader, stop: Arc<AtomicBool>) -> std::thread::JoinHandle<Vec<f64>> {
    std::thread::spawn(move || {
        let mut t = 0.0;
        let mut batches = Vec::new();
        leader.publish_blocking(t);
        while let Some(until) = leader.step_until(t, &stop) {
            // No one waits: a millisecond at a time.
            t = if until.is_finite() { until } else { t + 0.001 };
            batches.push(t);
            leader.publish_blocking(t);
            if t > 10.0 {
                break;
            }
        }
        batches
    })
}

/// Waits (up to 5 s) until the leader has a first wait from each expected follower, then
/// starts it with [`lead`]; its thread and its stop flag.
async fn lead_once_joined(leader: ClockLeader) -> (std::thread::JoinHandle<Vec<f64>>, Arc<AtomicBool>) {
    let mut leader = leader;
    let deadline = std::time::Instant::now() + Duration::from_secs(5);
    while leader.joined(Duration::ZERO, Duration::from_secs(1)) != Ok(true) {
        assert!(std::time::Instant::now() < deadline, "the followers' first waits never arrived");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let stop = Arc::new(AtomicBool::new(false));
    (lead(leader, stop.clone()), stop)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_leader_steps_no_further_than_its_followers_wait_for() {
    let bus = bus("clk", port()).await;
    let world = Node::join(&bus, "sim").await.unwrap();
    let a = ClockFollower::join(&Node::join(&bus, "a").await.unwrap(), "a").await.unwrap();
    let b = ClockFollower::join(&Node::join(&bus, "b").await.unwrap(), "b").await.unwrap();
    let mut leader =
        ClockLeader::new(&world, vec!["a".into(), "b".into()], Duration::from_secs(5)).await.unwrap();
    // Neither has said what it waits for yet.
    assert_eq!(leader.joined(Duration::ZERO, Duration::from_secs(1)), Ok(false));
    // `a` waits for 0.1 s steps, `b` for 0.25 s steps, each until 1 s: the leader's batches end
    // exactly where one of them waits (while they wait), and never pass a wait not yet reached.
    let (ta, tb) = (a.clone(), b.clone());
    let fa = tokio::spawn(async move {
        for k in 1..=10 {
            ta.sleep_until(0.1 * k as f64).await.unwrap();
            assert!(ta.now_s().unwrap() >= 0.1 * k as f64 - 1e-9);
        }
        ta.idle().await.unwrap();
    });
    let fb = tokio::spawn(async move {
        for k in 1..=4 {
            tb.sleep_until(0.25 * k as f64).await.unwrap();
        }
        tb.idle().await.unwrap();
    });
    // The leader starts once both have said what they wait for first.
    let (run, stop) = lead_once_joined(leader).await;
    fa.await.unwrap();
    fb.await.unwrap();
    // Both idle: the leader runs on by itself (once their idles have reached it).
    let idle_since = std::time::Instant::now();
    while a.now_s().unwrap() <= 1.0 + 1e-9 {
        assert!(
            idle_since.elapsed() < Duration::from_secs(5),
            "the leader did not run on once both were idle"
        );
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    stop.store(true, std::sync::atomic::Ordering::SeqCst);
    let batches = run.join().unwrap();
    let waits: Vec<f64> = (1..=10).map(|k| 0.1 * k as f64).chain((1..=4).map(|k| 0.25 * k as f64)).collect();
    let on_a_wait = |t: f64| waits.iter().any(|w| (w - t).abs() < 1e-6);
    let until_1s: Vec<f64> = batches.iter().copied().filter(|t| *t <= 1.0 + 1e-9).collect();
    assert!(until_1s.iter().all(|t| on_a_wait(*t)), "a batch ended where no one waited: {until_1s:?}");
    for w in &waits {
        assert!(
            until_1s.iter().any(|t| (t - w).abs() < 1e-6),
            "the leader stepped past the wait at {w}: {until_1s:?}"
        );
    }
    assert!(batches.last().unwrap() > &1.0, "{:?}", batches.last());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_follower_that_goes_silent_is_left_out_after_the_lease() {
    let bus = bus("clk2", port()).await;
    let world = Node::join(&bus, "sim").await.unwrap();
    let a = ClockFollower::join(&Node::join(&bus, "a").await.unwrap(), "a").await.unwrap();
    let leader = ClockLeader::new(&world, vec!["a".into()], Duration::from_millis(200)).await.unwrap();
    // `a` waits for 0.5 s, then says nothing more: the leader holds there for the lease (200
    // ms of wall time), then goes on without it. The leader starts once it has the wait.
    let ta = a.clone();
    let waited = tokio::spawn(async move { ta.sleep_until(0.5).await });
    let (run, stop) = lead_once_joined(leader).await;
    tokio::time::timeout(Duration::from_secs(5), waited).await.unwrap().unwrap().unwrap();
    let held = std::time::Instant::now();
    loop {
        if a.now_s().unwrap() > 0.6 {
            break;
        }
        assert!(held.elapsed() < Duration::from_secs(5), "the leader still waits for the silent follower");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    assert!(
        held.elapsed() >= Duration::from_millis(150),
        "went on after {:?}, before the lease",
        held.elapsed()
    );
    stop.store(true, std::sync::atomic::Ordering::SeqCst);
    run.join().unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_follower_that_never_comes_is_named() {
    let bus = bus("clk3", port()).await;
    let world = Node::join(&bus, "sim").await.unwrap();
    let mut leader = ClockLeader::new(&world, vec!["arm".into()], Duration::from_millis(200)).await.unwrap();
    let e = leader.joined(Duration::from_secs(61), Duration::from_secs(60)).unwrap_err();
    assert!(
        matches!(&e, ClockError::NotJoined { missing, .. } if missing == &vec!["arm".to_string()]),
        "{e}"
    );
    assert!(e.to_string().contains("no wait from [\"arm\"] within 60s"), "{e}");
}

/// A chart on the world's clock (`node hsm --clock world`) counts its `after` in the world's
/// seconds: with the world at a tenth of wall pace its 1 s timer has not fired after 3 s of
/// wall time; once the world's time passes 1 s, it fires.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_chart_on_the_worlds_clock_counts_the_worlds_seconds() {
    let dir = TempDir::new("worldclock");
    let chart = dir.0.join("wait.yaml");
    std::fs::write(
        &chart,
        "statechart: wait_a_second\nstates:\n  waiting:\n    after:\n      1s: done\n  done: { final: true }\n",
    )
    .unwrap();
    let port = port();
    let bus = bus("clk4", port).await;
    let world = Node::join(&bus, "sim").await.unwrap();
    let leader = ClockLeader::new(&world, Vec::new(), Duration::from_millis(200)).await.unwrap();
    // The world at a tenth of wall pace, until told to jump past 1 s.
    let jump = Arc::new(AtomicBool::new(false));
    let stop = Arc::new(AtomicBool::new(false));
    let (j, s) = (jump.clone(), stop.clone());
    let pace = std::thread::spawn(move || {
        let mut leader = leader;
        let mut t: f64 = 0.0;
        while !s.load(std::sync::atomic::Ordering::SeqCst) {
            t = if j.load(std::sync::atomic::Ordering::SeqCst) { t.max(1.5) + 0.01 } else { t + 0.005 };
            leader.publish_blocking(t);
            std::thread::sleep(Duration::from_millis(50));
        }
    });
    let hsm = spawn("clk4", port, &["node", "hsm", "--chart", chart.to_str().unwrap(), "--clock", "world"]);
    assert!(
        hsm.wait_for("\"final\"", Duration::from_secs(5)).is_none(),
        "the timer fired on wall time (the world was at about 0.5 s)"
    );
    jump.store(true, std::sync::atomic::Ordering::SeqCst);
    let out = hsm
        .wait_for("\"final\"", Duration::from_secs(10))
        .expect("the timer fires once the world passes 1 s");
    assert!(out.contains("\"done\""), "{out}");
    stop.store(true, std::sync::atomic::Ordering::SeqCst);
    pace.join().unwrap();
}
