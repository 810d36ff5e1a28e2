//! `speech.say`: its goal, feedback and result.

use serde::{Deserialize, Serialize};

use crate::bus::registry::Registry;

/// Where an utterance is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum SayState {
    Queued,
    Speaking,
}

crate::wire_messages! { family "speech";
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

    /// Feedback of `speech.say`.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct SayFeedback {
        pub state: SayState,
        /// Utterances ahead of this one (0 when speaking).
        pub ahead: u32,
    }

    /// Result of `speech.say`: all of it was said. (An utterance cut by a more urgent one is
    /// a failure of the skill, kind `aborted`, saying how much was spoken.)
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    [schema_version = 2]
    pub struct SayResult {
        /// Length of the utterance, seconds.
        pub utterance_s: f64,
        /// `device` or `wav`.
        pub output: String,
        /// The WAV file (cut to what was spoken when interrupted).
        pub wav: Option<String>,
    }
}

crate::wire_skill!(
    /// `speech.say`: speak a text.
    Say = "speech.say", SayGoal, SayFeedback, SayResult
);

pub(super) fn register(r: &mut Registry) {
    r.add_skill::<Say>(r#"{"text": "Please hand me the jar.", "priority": 0, "interrupt": false}"#);
}
