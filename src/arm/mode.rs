//! The operating mode of one arm as a fixed, compile-time `statig` machine:
//!
//! ```text
//! idle ──start──▶ moving ──reached──▶ idle
//!                   │ cancel            │ fault (a collision predicted on the way, the deadman)
//!                   ▼                   ▼
//!               stopping ──halted──▶ holding        stopping (fault) ──halted──▶ protective_stop
//! holding ──start──▶ moving                         protective_stop ──recover──▶ recovering
//!                                                   recovering ──recovered──▶ idle
//!                                                   recovering ──still unclear──▶ protective_stop
//! ```
//!
//! A protective stop latches: the arm takes no motion until `arm.recover` finds its posture
//! clear. A cancel, `arm.stop` or a commander that vanished is no fault: the arm holds where
//! it stopped and takes the next goal.

use statig::prelude::*;

#[derive(Debug, Clone, PartialEq)]
pub enum ModeEvent {
    Start,
    Reached,
    /// A stop asked for (cancel, `arm.stop`, the commander gone).
    Cancel,
    /// A stop for a fault, with why.
    Fault(String),
    /// At rest after a stop.
    Halted,
    Recover,
    Recovered,
    /// The posture is still not clear, with why.
    StillUnclear(String),
}

/// Shared storage: the fault of the latest protective stop.
#[derive(Debug, Default)]
pub struct ArmMode {
    pub fault: Option<String>,
}

#[state_machine(initial = "State::idle()", state(derive(Debug, Clone, PartialEq)))]
impl ArmMode {
    #[state(superstate = "at_rest")]
    fn idle(event: &ModeEvent) -> Outcome<State> {
        let _ = event;
        Super
    }

    #[state(superstate = "at_rest")]
    fn holding(event: &ModeEvent) -> Outcome<State> {
        let _ = event;
        Super
    }

    /// Idle or holding: a motion may start.
    #[superstate]
    fn at_rest(event: &ModeEvent) -> Outcome<State> {
        match event {
            ModeEvent::Start => Transition(State::moving()),
            _ => Handled,
        }
    }

    #[state]
    fn moving(&mut self, event: &ModeEvent) -> Outcome<State> {
        match event {
            ModeEvent::Reached => Transition(State::idle()),
            ModeEvent::Cancel => Transition(State::stopping()),
            ModeEvent::Fault(why) => {
                self.fault = Some(why.clone());
                Transition(State::stopping_for_fault())
            }
            _ => Handled,
        }
    }

    #[state]
    fn stopping(&mut self, event: &ModeEvent) -> Outcome<State> {
        match event {
            ModeEvent::Halted => Transition(State::holding()),
            ModeEvent::Fault(why) => {
                self.fault = Some(why.clone());
                Transition(State::stopping_for_fault())
            }
            _ => Handled,
        }
    }

    #[state]
    fn stopping_for_fault(event: &ModeEvent) -> Outcome<State> {
        match event {
            ModeEvent::Halted => Transition(State::protective_stop()),
            _ => Handled,
        }
    }

    #[state]
    fn protective_stop(event: &ModeEvent) -> Outcome<State> {
        match event {
            ModeEvent::Recover => Transition(State::recovering()),
            _ => Handled,
        }
    }

    #[state]
    fn recovering(&mut self, event: &ModeEvent) -> Outcome<State> {
        match event {
            ModeEvent::Recovered => {
                self.fault = None;
                Transition(State::idle())
            }
            ModeEvent::StillUnclear(why) => {
                self.fault = Some(why.clone());
                Transition(State::protective_stop())
            }
            _ => Handled,
        }
    }
}

impl State {
    /// The mode's name, as `arm.recover` and the logs say it.
    pub fn name(&self) -> &'static str {
        match self {
            State::Idle {} => "idle",
            State::Holding {} => "holding",
            State::Moving {} => "moving",
            State::Stopping {} => "stopping",
            State::StoppingForFault {} => "stopping_for_fault",
            State::ProtectiveStop {} => "protective_stop",
            State::Recovering {} => "recovering",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use statig::blocking::IntoStateMachineExt;

    #[test]
    fn a_cancel_holds_and_a_fault_latches_until_recovered() {
        let mut m = ArmMode::default().state_machine();
        m.handle(&ModeEvent::Start);
        assert_eq!(m.state(), &State::moving());
        m.handle(&ModeEvent::Cancel);
        m.handle(&ModeEvent::Halted);
        assert_eq!(m.state(), &State::holding());
        m.handle(&ModeEvent::Start);
        m.handle(&ModeEvent::Reached);
        assert_eq!(m.state(), &State::idle());
        m.handle(&ModeEvent::Start);
        m.handle(&ModeEvent::Fault("deadman".into()));
        m.handle(&ModeEvent::Halted);
        assert_eq!(m.state(), &State::protective_stop());
        // Latched: a start does nothing until recovered.
        m.handle(&ModeEvent::Start);
        assert_eq!(m.state(), &State::protective_stop());
        assert_eq!(m.inner().fault.as_deref(), Some("deadman"));
        m.handle(&ModeEvent::Recover);
        m.handle(&ModeEvent::StillUnclear("link x near y".into()));
        assert_eq!(m.state(), &State::protective_stop());
        m.handle(&ModeEvent::Recover);
        m.handle(&ModeEvent::Recovered);
        assert_eq!((m.state(), m.inner().fault.as_ref()), (&State::idle(), None));
        // A fault while stopping for a cancel still latches.
        m.handle(&ModeEvent::Start);
        m.handle(&ModeEvent::Cancel);
        m.handle(&ModeEvent::Fault("collision_predicted".into()));
        m.handle(&ModeEvent::Halted);
        assert_eq!(m.state().name(), "protective_stop");
    }
}
