//! The speech node: serves `speech.say`, speaking one utterance at a time in queue order.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use serde::Deserialize;
use tokio::sync::{mpsc, oneshot, watch, Notify};

use super::espeak::{self, Voice};
use super::queue::UtteranceQueue;
use super::wav;
use crate::bus::{BusError, GoalContext, Node, SkillFailure};
use crate::node_kind::{NodeEnv, NodeKind, Running, StopSignal};
use crate::wire::speech::{Say, SayFeedback, SayGoal, SayResult, SayState};

/// Where utterances go.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Output {
    /// The sound device when there is one, else WAV files.
    #[default]
    Auto,
    Device,
    Wav,
}

/// Settings of the speech node (its `settings:` in the cell file).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpeechConfig {
    pub output: Output,
    /// Folder for the WAV files (one per utterance).
    pub wav_dir: PathBuf,
    /// Default espeak-ng voice.
    pub voice: String,
    pub words_per_minute: u32,
    /// With WAV output, hold the speaker for the utterance's length as a device would, so
    /// that queueing and interrupting behave the same; off makes tests faster.
    pub realtime: bool,
}

impl Default for SpeechConfig {
    fn default() -> Self {
        SpeechConfig {
            output: Output::Auto,
            wav_dir: crate::assets::data_dir().join("speech"),
            voice: "en".into(),
            words_per_minute: 160,
            realtime: true,
        }
    }
}

struct Pending {
    goal: SayGoal,
    feedback: mpsc::UnboundedSender<SayFeedback>,
    done: oneshot::Sender<Result<SayResult, SkillFailure>>,
}

#[derive(Default)]
struct State {
    queue: UtteranceQueue<Pending>,
    /// The goal being spoken and the switch that stops it.
    current: Option<(u64, watch::Sender<bool>)>,
    counter: u64,
}

struct Speaker {
    config: SpeechConfig,
    device: bool,
    state: Mutex<State>,
    wake: Notify,
}

impl Speaker {
    fn stop_current(&self, only: Option<u64>) {
        if let Ok(state) = self.state.lock() {
            if let Some((id, stop)) = &state.current {
                if only.is_none_or(|o| o == *id) {
                    let _ = stop.send(true);
                }
            }
        }
    }

    async fn speak_loop(self: Arc<Self>) {
        loop {
            let next = {
                let mut state = match self.state.lock() {
                    Ok(s) => s,
                    Err(_) => return,
                };
                match state.queue.pop() {
                    Some((id, p)) => {
                        let (tx, rx) = watch::channel(false);
                        state.current = Some((id, tx));
                        Some((id, p, rx, state.counter))
                    }
                    None => None,
                }
            };
            let Some((id, pending, stop, counter)) = next else {
                self.wake.notified().await;
                continue;
            };
            let result = self.speak(&pending, stop, counter).await;
            if let Ok(mut state) = self.state.lock() {
                state.current = None;
                state.counter += 1;
            }
            let _ = pending.done.send(result);
            tracing::debug!(goal_id = id, "utterance finished");
        }
    }

    async fn speak(
        &self,
        pending: &Pending,
        mut stop: watch::Receiver<bool>,
        counter: u64,
    ) -> Result<SayResult, SkillFailure> {
        let goal = &pending.goal;
        let voice = Voice {
            name: goal.voice.clone().unwrap_or_else(|| self.config.voice.clone()),
            words_per_minute: self.config.words_per_minute,
        };
        let file = self.config.wav_dir.join(format!(
            "{:05}-{}-{}.wav",
            counter,
            std::process::id(),
            slug(&goal.text)
        ));
        let info = espeak::synthesize(&goal.text, &voice, &file).await.map_err(|e| match e {
            espeak::SpeakError::EmptyText => SkillFailure::bad_goal(e.to_string()),
            _ => SkillFailure::aborted(e.to_string()),
        })?;
        let utterance_s = info.duration_s();
        // Speaking starts with the sound, after synthesis.
        let _ = pending.feedback.send(SayFeedback { state: SayState::Speaking, ahead: 0 });
        let started = Instant::now();
        let stopped = |stop: &mut watch::Receiver<bool>| {
            let mut stop = stop.clone();
            async move {
                loop {
                    if *stop.borrow() {
                        return;
                    }
                    if stop.changed().await.is_err() {
                        std::future::pending::<()>().await;
                    }
                }
            }
        };
        let interrupted = if self.device {
            let mut child = espeak::play(&file).map_err(|e| SkillFailure::aborted(e.to_string()))?;
            tokio::select! {
                _ = child.wait() => false,
                _ = stopped(&mut stop) => { let _ = child.kill().await; true }
            }
        } else if self.config.realtime {
            tokio::select! {
                _ = tokio::time::sleep(std::time::Duration::from_secs_f64(utterance_s)) => false,
                _ = stopped(&mut stop) => true,
            }
        } else {
            *stop.borrow()
        };
        let spoken_s =
            if interrupted { started.elapsed().as_secs_f64().min(utterance_s) } else { utterance_s };
        if interrupted && !self.device {
            // What a listener would have heard: the WAV ends where the speaker was cut.
            wav::truncate(&file, spoken_s).map_err(|e| SkillFailure::aborted(e.to_string()))?;
        }
        if interrupted {
            // Not all of it was said: a failure, not a result with a flag.
            return Err(SkillFailure::aborted(format!(
                "interrupted after {spoken_s:.2} of {utterance_s:.2} s by a more urgent utterance{}",
                if self.device { String::new() } else { format!(" (what was said: {})", file.display()) }
            )));
        }
        Ok(SayResult {
            utterance_s,
            output: if self.device { "device".into() } else { "wav".into() },
            wav: Some(file.display().to_string()),
        })
    }
}

fn slug(text: &str) -> String {
    let s: String =
        text.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' }).collect();
    let s = s.split('-').filter(|p| !p.is_empty()).take(6).collect::<Vec<_>>().join("-");
    if s.is_empty() {
        "utterance".into()
    } else {
        s
    }
}

async fn handle(
    speaker: Arc<Speaker>,
    goal: SayGoal,
    ctx: GoalContext<Say>,
) -> Result<SayResult, SkillFailure> {
    if goal.text.trim().is_empty() {
        return Err(SkillFailure::bad_goal("nothing to say: the text is empty"));
    }
    let id = ctx.goal_id();
    let (fb_tx, mut fb_rx) = mpsc::unbounded_channel();
    let (done_tx, mut done_rx) = oneshot::channel();
    let ahead = {
        let mut state =
            speaker.state.lock().map_err(|_| SkillFailure::aborted("speech node state poisoned"))?;
        state.queue.push(
            id,
            goal.priority,
            goal.interrupt,
            Pending { goal: goal.clone(), feedback: fb_tx, done: done_tx },
        );
        state.queue.ahead_of(id).unwrap_or(0) + state.current.is_some() as usize
    };
    if goal.interrupt {
        speaker.stop_current(None);
    }
    speaker.wake.notify_one();
    ctx.feedback(&SayFeedback { state: SayState::Queued, ahead: ahead as u32 }).await;
    loop {
        tokio::select! {
            Some(fb) = fb_rx.recv() => ctx.feedback(&fb).await,
            done = &mut done_rx => {
                return done.unwrap_or_else(|_| Err(SkillFailure::aborted("the speaker stopped")));
            }
            _ = ctx.cancelled() => {
                let removed = speaker.state.lock().ok().and_then(|mut s| s.queue.remove(id)).is_some();
                if !removed {
                    speaker.stop_current(Some(id));
                    let _ = (&mut done_rx).await;
                }
                return Err(SkillFailure::cancelled());
            }
        }
    }
}

/// Serves `speech.say` on `node` until the node shuts down.
pub async fn serve(node: &Node, config: SpeechConfig) -> Result<(), BusError> {
    let device = match config.output {
        Output::Auto => espeak::sound_device_available(),
        Output::Device => true,
        Output::Wav => false,
    };
    tracing::info!(
        output = if device { "device" } else { "wav" },
        wav_dir = %config.wav_dir.display(),
        "speech node ready"
    );
    let speaker =
        Arc::new(Speaker { config, device, state: Mutex::new(State::default()), wake: Notify::new() });
    tokio::spawn(speaker.clone().speak_loop());
    node.serve::<Say, _, _>(move |goal, ctx| handle(speaker.clone(), goal, ctx)).await
}

/// The speech node kind.
pub struct SpeechNode;

/// `ambidex node speech` flags (override the cell file's settings).
#[derive(clap::Args, Debug, Clone)]
pub struct SpeechArgs {
    /// Where utterances go: auto (the sound card when there is one, else WAV files), device, wav.
    #[arg(long, value_enum)]
    pub output: Option<Output>,
    /// Folder for the WAV files (default: `speech` in the data directory, AMBIDEX_DATA or
    /// ~/.local/share/ambidex).
    #[arg(long)]
    pub wav_dir: Option<PathBuf>,
    /// Default espeak-ng voice.
    #[arg(long)]
    pub voice: Option<String>,
    /// Words per minute.
    #[arg(long)]
    pub words_per_minute: Option<u32>,
}

impl NodeKind for SpeechNode {
    const KIND: &'static str = "speech";
    const ABOUT: &'static str =
        "Text to speech: serves speech.say (espeak-ng, to the sound card or WAV files).";
    type Settings = SpeechConfig;
    type Args = SpeechArgs;
    type Loaded = SpeechConfig;

    fn apply_args(args: SpeechArgs, s: &mut SpeechConfig) {
        if let Some(o) = args.output {
            s.output = o;
        }
        if let Some(d) = args.wav_dir {
            s.wav_dir = d;
        }
        if let Some(v) = args.voice {
            s.voice = v;
        }
        if let Some(w) = args.words_per_minute {
            s.words_per_minute = w;
        }
    }

    fn load(settings: &SpeechConfig, env: &NodeEnv) -> anyhow::Result<SpeechConfig> {
        let mut config = settings.clone();
        config.wav_dir = env.resolve(&config.wav_dir);
        Ok(config)
    }

    async fn start(node: Arc<Node>, config: SpeechConfig, stop: StopSignal) -> anyhow::Result<Running> {
        serve(&node, config).await?;
        Ok(Running::until_stopped(stop))
    }
}

#[cfg(test)]
mod tests {
    use super::slug;

    #[test]
    fn slugs_are_file_names() {
        assert_eq!(slug("Please hand me the jar."), "please-hand-me-the-jar");
        assert_eq!(slug("!!!"), "utterance");
    }
}
