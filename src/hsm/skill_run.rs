//! The lifecycle of one skill run as a fixed, compile-time `statig` machine:
//! `configured → active ⇄ paused → finished`. A run that has finished ignores everything
//! afterwards, so a late result of a cancelled skill cannot be reported twice; the simulated
//! runner uses it, and a bus runner can use the same machine per goal.

use statig::prelude::*;

#[derive(Debug, Clone, PartialEq)]
pub enum RunEvent {
    Start,
    Pause,
    Resume,
    Succeed,
    Fail,
    Cancel,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunOutcome {
    Succeeded,
    Failed,
    Cancelled,
}

/// Shared storage of the machine: how the run ended, once it has.
#[derive(Debug, Default)]
pub struct SkillRun {
    pub outcome: Option<RunOutcome>,
}

#[state_machine(initial = "State::configured()", state(derive(Debug, Clone, PartialEq)))]
impl SkillRun {
    #[state]
    fn configured(event: &RunEvent) -> Outcome<State> {
        match event {
            RunEvent::Start => Transition(State::active()),
            RunEvent::Cancel => Transition(State::finished()),
            _ => Handled,
        }
    }

    #[state(superstate = "running")]
    fn active(event: &RunEvent) -> Outcome<State> {
        match event {
            RunEvent::Pause => Transition(State::paused()),
            _ => Super,
        }
    }

    #[state(superstate = "running")]
    fn paused(event: &RunEvent) -> Outcome<State> {
        match event {
            RunEvent::Resume => Transition(State::active()),
            _ => Super,
        }
    }

    /// Both active and paused runs can end.
    #[superstate]
    fn running(&mut self, event: &RunEvent) -> Outcome<State> {
        let outcome = match event {
            RunEvent::Succeed => RunOutcome::Succeeded,
            RunEvent::Fail => RunOutcome::Failed,
            RunEvent::Cancel => RunOutcome::Cancelled,
            _ => return Handled,
        };
        self.outcome = Some(outcome);
        Transition(State::finished())
    }

    #[state(entry_action = "enter_finished")]
    fn finished() -> Outcome<State> {
        Handled
    }

    /// Cancelled before it started: no outcome was set on the way in.
    #[action]
    fn enter_finished(&mut self) {
        if self.outcome.is_none() {
            self.outcome = Some(RunOutcome::Cancelled);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use statig::blocking::IntoStateMachineExt;

    #[test]
    fn lifecycle_ends_once() {
        let mut m = SkillRun::default().state_machine();
        m.handle(&RunEvent::Start);
        m.handle(&RunEvent::Pause);
        assert_eq!(m.state(), &State::paused());
        m.handle(&RunEvent::Resume);
        m.handle(&RunEvent::Cancel);
        assert_eq!(m.state(), &State::finished());
        m.handle(&RunEvent::Succeed);
        assert_eq!(m.inner().outcome, Some(RunOutcome::Cancelled));
    }

    #[test]
    fn cancel_before_start_finishes() {
        let mut m = SkillRun::default().state_machine();
        m.handle(&RunEvent::Cancel);
        assert_eq!(m.inner().outcome, Some(RunOutcome::Cancelled));
        m.handle(&RunEvent::Start);
        assert_eq!(m.state(), &State::finished());
        assert_eq!(m.inner().outcome, Some(RunOutcome::Cancelled));
    }
}
