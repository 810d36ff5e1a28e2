//! The speech node over the bus, and `ambidex say`.

use crate::common;

use std::path::Path;
use std::time::Duration;

use ambidex::bus::skill::GoalEvent;
use ambidex::bus::{CallOptions, SkillClient};
use ambidex::speech::wav;
use ambidex::wire::speech::{Say, SayGoal, SayState};
use common::*;

fn cell_file(dir: &Path, realtime: bool) -> String {
    let path = dir.join("cell.yaml");
    std::fs::write(
        &path,
        format!(
            "cell: speechtest\nnodes:\n  - kind: speech\n    settings:\n      output: wav\n      wav_dir: {}\n      realtime: {realtime}\n",
            dir.join("wav").display()
        ),
    )
    .unwrap();
    path.display().to_string()
}

/// Length of a WAV as sox measures it.
fn soxi_seconds(path: &str) -> f64 {
    let out = std::process::Command::new("soxi").args(["-D", path]).output().expect("soxi (package sox)");
    String::from_utf8_lossy(&out.stdout).trim().parse().unwrap()
}

fn goal(text: &str, priority: i32, interrupt: bool) -> SayGoal {
    SayGoal { text: text.into(), voice: None, priority, interrupt }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn say_writes_a_wav_whose_length_fits_the_text() {
    let dir = TempDir::new("speech1");
    let cfg = cell_file(&dir.0, false);
    let port = port();
    let _node = spawn("speechtest", port, &["--cell-config", &cfg, "node", "speech"]);
    let bus = bus("speechtest", port).await;
    wait_skill(&bus, "speech.say").await;
    let client = SkillClient::new(&bus, "test");
    let short = client
        .call::<Say>(
            &goal("Please hand me the jar.", 0, false),
            CallOptions::timeout(Duration::from_secs(30)),
        )
        .await
        .unwrap();
    let long_text = "I cannot see the jar. Please hold it in front of the camera, a little higher, so that I can find the marker on its lid.";
    let long = client
        .call::<Say>(&goal(long_text, 0, false), CallOptions::timeout(Duration::from_secs(30)))
        .await
        .unwrap();
    for (r, words) in [(&short, 5.0), (&long, 26.0)] {
        let file = r.wav.as_deref().unwrap();
        assert!(Path::new(file).exists());
        assert_eq!(r.output, "wav");
        // 160 words per minute: 0.375 s a word, give or take pauses and short words.
        let expected = words * 60.0 / 160.0;
        assert!(
            r.utterance_s > 0.5 * expected && r.utterance_s < 2.0 * expected,
            "{} s for {words} words",
            r.utterance_s
        );
        assert!((soxi_seconds(file) - r.utterance_s).abs() < 0.01, "sox and the node disagree");
    }
    assert!(long.utterance_s > 3.0 * short.utterance_s);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_interrupting_utterance_cuts_the_current_one() {
    let dir = TempDir::new("speech2");
    let cfg = cell_file(&dir.0, true);
    let port = port();
    let _node = spawn("speechtest", port, &["--cell-config", &cfg, "node", "speech"]);
    let bus = bus("speechtest", port).await;
    wait_skill(&bus, "speech.say").await;
    let client = SkillClient::new(&bus, "test");
    let opts = CallOptions::timeout(Duration::from_secs(60));
    let mut first = client
        .start::<Say>(&goal("This is a long sentence that the robot will not finish, because something more urgent comes up.", 0, false), opts.clone())
        .await
        .unwrap();
    // Wait until it is being spoken.
    loop {
        match first.next().await.unwrap().unwrap() {
            GoalEvent::Feedback(f) if f.state == SayState::Speaking => break,
            _ => continue,
        }
    }
    tokio::time::sleep(Duration::from_millis(700)).await;
    let urgent = client.call::<Say>(&goal("Stop.", -5, true), opts.clone()).await.unwrap();
    // The cut utterance is a failure that says how much was spoken, and the WAV holds that much.
    let cut = first.result().await.unwrap_err();
    assert_eq!(cut.kind(), "aborted", "{cut}");
    let msg = cut.to_string();
    let after = msg.split("interrupted after ").nth(1).unwrap_or_else(|| panic!("{msg}"));
    let nums: Vec<f64> = after.split_whitespace().filter_map(|w| w.parse().ok()).take(2).collect();
    let (spoken_s, utterance_s) = (nums[0], nums[1]);
    assert!(spoken_s > 0.5 && spoken_s < utterance_s - 1.0, "{msg}");
    let wav_path =
        after.split("(what was said: ").nth(1).unwrap_or_else(|| panic!("{msg}")).trim_end_matches(')');
    let on_disk = wav::read_info(Path::new(wav_path)).unwrap().duration_s();
    assert!((on_disk - spoken_s).abs() < 0.06, "WAV {on_disk} s vs spoken {spoken_s}");
    assert!(urgent.utterance_s > 0.1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn utterances_queue_by_priority() {
    let dir = TempDir::new("speech3");
    let cfg = cell_file(&dir.0, true);
    let port = port();
    let _node = spawn("speechtest", port, &["--cell-config", &cfg, "node", "speech"]);
    let bus = bus("speechtest", port).await;
    wait_skill(&bus, "speech.say").await;
    let client = SkillClient::new(&bus, "test");
    let opts = CallOptions::timeout(Duration::from_secs(60));
    let mut busy =
        client.start::<Say>(&goal("One moment please, I am busy.", 0, false), opts.clone()).await.unwrap();
    loop {
        if let GoalEvent::Feedback(f) = busy.next().await.unwrap().unwrap() {
            if f.state == SayState::Speaking {
                break;
            }
        }
    }
    let finished = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let mut handles = Vec::new();
    for (name, prio) in [("low", 0), ("high", 5)] {
        let client = client.clone();
        let finished = finished.clone();
        let opts = opts.clone();
        handles.push(tokio::spawn(async move {
            let r = client.call::<Say>(&goal(name, prio, false), opts.clone()).await.unwrap();
            finished.lock().unwrap().push(name);
            r
        }));
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    busy.result().await.unwrap();
    for h in handles {
        h.await.unwrap();
    }
    assert_eq!(*finished.lock().unwrap(), vec!["high", "low"]);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_goals_are_refused_with_a_reason() {
    let dir = TempDir::new("speech4");
    let cfg = cell_file(&dir.0, false);
    let port = port();
    let _node = spawn("speechtest", port, &["--cell-config", &cfg, "node", "speech"]);
    let bus = bus("speechtest", port).await;
    wait_skill(&bus, "speech.say").await;
    let client = SkillClient::new(&bus, "test");
    let err = client.call::<Say>(&goal("   ", 0, false), CallOptions::default()).await.unwrap_err();
    assert!(err.to_string().contains("nothing to say"), "{err}");
    let mut g = goal("hello", 0, false);
    g.voice = Some("klingon-xx".into());
    let err = client.call::<Say>(&g, CallOptions::default()).await.unwrap_err();
    assert!(err.to_string().contains("espeak-ng failed for voice `klingon-xx`"), "{err}");
    // The node still speaks after refusing.
    let ok = client.call::<Say>(&goal("still here", 0, false), CallOptions::default()).await.unwrap();
    assert!(ok.utterance_s > 0.2);
}

/// A flag of `ambidex node speech` overrides its cell-file setting; the other settings stay.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn flags_override_the_cell_files_settings() {
    let dir = TempDir::new("speech5");
    let cfg = cell_file(&dir.0, false);
    let other = dir.0.join("other-wav");
    let port = port();
    let _node = spawn(
        "speechtest",
        port,
        &["--cell-config", &cfg, "node", "speech", "--wav-dir", other.to_str().unwrap()],
    );
    let bus = bus("speechtest", port).await;
    wait_skill(&bus, "speech.say").await;
    let client = SkillClient::new(&bus, "test");
    let r =
        client.call::<Say>(&goal("over here", 0, false), CallOptions::timeout(Duration::from_secs(30))).await;
    let r = r.unwrap();
    // WAV output (the cell file's) into the flag's folder.
    assert_eq!(r.output, "wav");
    let wav = r.wav.unwrap();
    assert!(Path::new(&wav).starts_with(&other), "{wav} not in {}", other.display());
    assert!(!dir.0.join("wav").exists(), "the cell file's folder was used");
}

#[test]
fn say_once_without_a_bus() {
    let dir = TempDir::new("say");
    let file = dir.0.join("hello.wav");
    let (code, out, err) =
        run("x", port(), &["say", "Please hand me the jar.", "--wav", file.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains(" s, 22050 Hz"), "{out}");
    let secs = soxi_seconds(file.to_str().unwrap());
    assert!(secs > 0.8 && secs < 4.0, "{secs}");
}
