//! The statechart engine: YAML/SCXML charts with W3C SCXML 1.0 semantics.
//!
//! - [`yaml_tree`] parses YAML keeping every node's line and column; [`yaml_loader`] and
//!   [`scxml`] turn documents into the [`model`]; [`checker`] reports what is wrong with a
//!   chart; [`load`] ties these together.
//! - [`interpreter`] runs a chart by the SCXML Appendix D algorithm, purely: events in,
//!   per-macrostep [`trace`] records and effects out; time and skills are behind
//!   [`interpreter::Clock`] and [`interpreter::SkillRunner`].
//! - [`sim`] runs a chart headless on simulated time; [`render`] draws it; [`cli`] is
//!   `ambidex chart ...`.
//!
//! A node on real time drives the interpreter like this (the bus adapter is the node's):
//!
//! ```text
//! let loaded = load::load_file(path, Some(&catalogue))?;           // errors: LoadError
//! let mut it = interpreter::Interpreter::new(Arc::new(loaded.chart))?;
//! let mut clock = interpreter::SystemClock::default();
//! publish(it.start(&mut bus_skills));                               // MacrostepTrace
//! loop {
//!     // wait for a bus event, a skill result, or until it.next_timer_ms()
//!     it.push_event(trace::Event::with_data("done.invoke.reach_lid", result_json));
//!     for t in it.advance_to(clock.now_ms(), &mut bus_skills) { publish(t) }
//!     if !it.is_running() { break }                                 // it.final_state()
//! }
//! ```
//! Each [`trace::MacrostepTrace`] (serde) holds the event, transitions, exited and entered
//! states and the executed content; its `actions` carry the effects the node must perform:
//! `Say` (speech skill), `Send` with a target (to another node), `Log`; skill starts and
//! cancels also go through the [`interpreter::SkillRunner`] the node passes in.

pub mod bench;
pub mod checker;
pub mod cli;
pub mod diagnostic;
pub mod duration;
pub mod expr;
pub mod interpreter;
pub mod load;
pub mod model;
pub mod node;
pub mod render;
pub mod schema;
pub mod scxml;
pub mod sim;
pub mod skill_catalogue;
pub mod skill_run;
pub mod trace;
pub mod yaml_loader;
pub mod yaml_tree;
pub mod yaml_writer;
