//! The `speech.say` skill: its goal, feedback and result.

use serde::{Deserialize, Serialize};

use crate::bus::{Message, Skill};

/// `speech.say`: speak a text.
pub struct Say;

/// Goal of `speech.say`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SayGoal {
    pub text: String,
    /// espeak-ng voice; the node's default when absent.
    #[serde(default)]
    pub voice: Option<String>,
    /// Higher speaks first; equal priorities speak in arrival order.
    #[serde(default)]
    pub priority: i32,
    /// Cut the utterance being spoken and speak this one next.
    #[serde(default)]
    pub interrupt: bool,
}

/// Where an utterance is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SayState {
    Queued,
    Speaking,
}

/// Feedback of `speech.say`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SayFeedback {
    pub state: SayState,
    /// Utterances ahead of this one (0 when speaking).
    pub ahead: u32,
}

/// Result of `speech.say`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SayResult {
    /// How long it spoke, seconds (less than `utterance_s` when interrupted).
    pub spoken_s: f64,
    /// Length of the whole utterance, seconds.
    pub utterance_s: f64,
    pub interrupted: bool,
    /// `device` or `wav`.
    pub output: String,
    /// The WAV file (cut to what was spoken when interrupted).
    pub wav: Option<String>,
}

impl Message for SayGoal {
    const TYPE_NAME: &'static str = "speech.SayGoal";
}
impl Message for SayFeedback {
    const TYPE_NAME: &'static str = "speech.SayFeedback";
}
impl Message for SayResult {
    const TYPE_NAME: &'static str = "speech.SayResult";
}
impl Skill for Say {
    const NAME: &'static str = "speech.say";
    type Goal = SayGoal;
    type Feedback = SayFeedback;
    type Result = SayResult;
}
