//! Speech: the `speech.say` skill, spoken with espeak-ng to the sound device or to WAV files.
//!
//! - [`espeak`]: synthesis with espeak-ng; [`wav`]: measuring and cutting WAV files.
//! - [`queue`]: the order of utterances (interrupt, priority, arrival).
//! - [`node`]: the node that serves the skill (its goal, feedback and result are wire types,
//!   `crate::wire::speech`).

pub mod espeak;
pub mod node;
pub mod queue;
pub mod wav;

pub use node::{Output, SpeechConfig, SpeechNode};
