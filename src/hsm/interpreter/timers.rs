//! Delayed events (`send` with a delay, `after:` transitions) and invoke timeouts, due in order
//! of due time, then of scheduling ([`Interpreter::advance_to`] fires them).

use super::super::trace::Event;
use super::Interpreter;
use std::cmp::Reverse;

pub(super) enum TimerKind {
    Event(Event),
    Timeout(usize),
}

pub(super) struct Timer {
    pub(super) kind: TimerKind,
    pub(super) send_id: Option<String>,
}

impl Interpreter {
    pub(super) fn schedule(&mut self, delay_ms: u64, kind: TimerKind, send_id: Option<String>) -> u64 {
        let seq = self.next_seq;
        self.next_seq += 1;
        self.heap.push(Reverse((self.now_ms.saturating_add(delay_ms), seq)));
        self.timers.insert(seq, Timer { kind, send_id });
        seq
    }
}
