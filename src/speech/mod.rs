//! Speech: the `speech.say` skill, spoken with espeak-ng to the sound device or to WAV files.
//!
//! - [`skill`]: goal, feedback and result of `speech.say`.
//! - [`espeak`]: synthesis with espeak-ng; [`wav`]: measuring and cutting WAV files.
//! - [`queue`]: the order of utterances (interrupt, priority, arrival).
//! - [`node`]: the node that serves the skill.

pub mod espeak;
pub mod node;
pub mod queue;
pub mod skill;
pub mod wav;

pub use node::{Output, SpeechConfig};
pub use skill::{Say, SayGoal, SayResult};
