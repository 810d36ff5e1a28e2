//! Throughput benchmarks of the interpreter (`ambidex chart bench`, `benches/hsm.rs`), and the
//! same chart shapes as hand-written `statig` machines for comparison.
//!
//! Shapes: `flat` (a ring of 10 atomic states, one transition per event), `nested` (two
//! 3-level branches with entry and exit `assign` actions on every level; each event exits 3
//! and enters 3 states), `parallel` (4 regions of 2 states; each event takes 4 transitions).
//! statig has no orthogonal regions, so its `parallel` is 4 machines fed the same event.

use super::interpreter::{Interpreter, NoSkills};
use super::load::{load_str, SourceFormat};
use super::trace::Event;
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;

pub fn flat_chart_yaml() -> String {
    let mut s = String::from("statechart: bench_flat\nstates:\n");
    for i in 0..10 {
        s.push_str(&format!("  s{i}: {{ on: {{ next: s{} }} }}\n", (i + 1) % 10));
    }
    s
}

pub fn nested_chart_yaml() -> String {
    let mut s = String::from("statechart: bench_nested\ndata: { n: 0 }\nstates:\n");
    for (b, other) in [("a", "b"), ("b", "a")] {
        let act = "{ entry: [ { assign: { n: \"n + 1\" } } ], exit: [ { assign: { n: \"n + 1\" } } ]";
        s.push_str(&format!("  {b}:\n    entry: [ {{ assign: {{ n: \"n + 1\" }} }} ]\n    exit: [ {{ assign: {{ n: \"n + 1\" }} }} ]\n    states:\n      {b}1:\n        entry: [ {{ assign: {{ n: \"n + 1\" }} }} ]\n        exit: [ {{ assign: {{ n: \"n + 1\" }} }} ]\n        states:\n          {b}11: {act}, on: {{ next: {other}11 }} }}\n"));
    }
    s
}

pub fn parallel_chart_yaml() -> String {
    let mut s = String::from("statechart: bench_parallel\nstates:\n  p:\n    parallel: true\n    states:\n");
    for r in 0..4 {
        s.push_str(&format!("      r{r}:\n        states:\n          r{r}a: {{ on: {{ next: r{r}b }} }}\n          r{r}b: {{ on: {{ next: r{r}a }} }}\n"));
    }
    s
}

fn interpreter_for(yaml: &str) -> Interpreter {
    let loaded = match load_str(yaml, "bench.yaml", SourceFormat::Yaml, None) {
        Ok(l) => l,
        Err(e) => panic!("benchmark chart does not load: {e}"),
    };
    let mut it = match Interpreter::new(Arc::new(loaded.chart)) {
        Ok(i) => i,
        Err(e) => panic!("{e}"),
    };
    it.set_tracing(false);
    it.start(&mut NoSkills);
    it
}

/// Sends `events` events to the chart; returns transitions per second.
pub fn interpreter_rate(yaml: &str, events: u64) -> f64 {
    let mut it = interpreter_for(yaml);
    let before = it.transitions_taken();
    let ev = Event::new("next");
    let t0 = Instant::now();
    for _ in 0..events {
        it.push_event(ev.clone());
        std::hint::black_box(it.step(&mut NoSkills));
    }
    let dt = t0.elapsed().as_secs_f64();
    (it.transitions_taken() - before) as f64 / dt
}

pub mod statig_machines {
    //! Hand-written statig machines of the benchmark shapes.

    /// Two variants, so that the optimiser cannot assume which one arrives.
    pub enum Ev {
        Next,
        Other,
    }

    pub mod flat {
        use super::Ev;
        use statig::prelude::*;

        #[derive(Default)]
        pub struct Flat {
            pub transitions: u64,
        }

        #[state_machine(initial = "State::s0()")]
        impl Flat {
            #[state]
            fn s0(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::s1())
                    }
                    Ev::Other => Handled,
                }
            }
            #[state]
            fn s1(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::s2())
                    }
                    Ev::Other => Handled,
                }
            }
            #[state]
            fn s2(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::s3())
                    }
                    Ev::Other => Handled,
                }
            }
            #[state]
            fn s3(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::s4())
                    }
                    Ev::Other => Handled,
                }
            }
            #[state]
            fn s4(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::s5())
                    }
                    Ev::Other => Handled,
                }
            }
            #[state]
            fn s5(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::s6())
                    }
                    Ev::Other => Handled,
                }
            }
            #[state]
            fn s6(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::s7())
                    }
                    Ev::Other => Handled,
                }
            }
            #[state]
            fn s7(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::s8())
                    }
                    Ev::Other => Handled,
                }
            }
            #[state]
            fn s8(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::s9())
                    }
                    Ev::Other => Handled,
                }
            }
            #[state]
            fn s9(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::s0())
                    }
                    Ev::Other => Handled,
                }
            }
        }
    }

    pub mod nested {
        use super::Ev;
        use statig::prelude::*;

        #[derive(Default)]
        pub struct Nested {
            pub n: i64,
            pub transitions: u64,
        }

        #[state_machine(initial = "State::a11()")]
        impl Nested {
            #[state(superstate = "a1", entry_action = "bump", exit_action = "bump")]
            fn a11(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::b11())
                    }
                    Ev::Other => Handled,
                }
            }
            #[superstate(superstate = "a", entry_action = "bump", exit_action = "bump")]
            fn a1(&mut self) -> Outcome<State> {
                Super
            }
            #[superstate(entry_action = "bump", exit_action = "bump")]
            fn a(&mut self) -> Outcome<State> {
                Super
            }
            #[state(superstate = "b1", entry_action = "bump", exit_action = "bump")]
            fn b11(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::a11())
                    }
                    Ev::Other => Handled,
                }
            }
            #[superstate(superstate = "b", entry_action = "bump", exit_action = "bump")]
            fn b1(&mut self) -> Outcome<State> {
                Super
            }
            #[superstate(entry_action = "bump", exit_action = "bump")]
            fn b(&mut self) -> Outcome<State> {
                Super
            }
            #[action]
            fn bump(&mut self) {
                self.n += 1;
            }
        }
    }

    pub mod toggle {
        use super::Ev;
        use statig::prelude::*;

        #[derive(Default)]
        pub struct Toggle {
            pub transitions: u64,
        }

        #[state_machine(initial = "State::on()")]
        impl Toggle {
            #[state]
            fn on(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::off())
                    }
                    Ev::Other => Handled,
                }
            }
            #[state]
            fn off(&mut self, event: &Ev) -> Outcome<State> {
                match event {
                    Ev::Next => {
                        self.transitions += 1;
                        Transition(State::on())
                    }
                    Ev::Other => Handled,
                }
            }
        }
    }
}

/// statig rates (transitions per second) for flat, nested and parallel.
pub fn statig_rates(events: u64) -> (f64, f64, f64) {
    use statig::blocking::IntoStateMachineExt;
    use statig_machines::{flat::Flat, nested::Nested, toggle::Toggle, Ev};
    let mut m = Flat::default().state_machine();
    let t0 = Instant::now();
    for _ in 0..events {
        std::hint::black_box(&mut m).handle(std::hint::black_box(&Ev::Next));
    }
    let flat = m.inner().transitions as f64 / t0.elapsed().as_secs_f64();
    let mut m = Nested::default().state_machine();
    let t0 = Instant::now();
    for _ in 0..events {
        std::hint::black_box(&mut m).handle(std::hint::black_box(&Ev::Next));
    }
    let nested = m.inner().transitions as f64 / t0.elapsed().as_secs_f64();
    assert_eq!(m.inner().n as u64, 6 * events + 3, "nested statig machine ran its actions");
    let mut ms: Vec<_> = (0..4).map(|_| Toggle::default().state_machine()).collect();
    let t0 = Instant::now();
    for _ in 0..events {
        for m in ms.iter_mut() {
            std::hint::black_box(&mut *m).handle(std::hint::black_box(&Ev::Next));
        }
    }
    let par = ms.iter().map(|m| m.inner().transitions).sum::<u64>() as f64 / t0.elapsed().as_secs_f64();
    (flat, nested, par)
}

#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    pub flat_transitions_per_s: f64,
    pub nested_transitions_per_s: f64,
    pub parallel_transitions_per_s: f64,
    pub statig_flat_transitions_per_s: f64,
    pub statig_nested_transitions_per_s: f64,
    pub statig_parallel_transitions_per_s: f64,
    pub events_per_shape: u64,
    pub build: &'static str,
}

/// Best of `repeats` runs of `events` events per shape.
pub fn run_bench(events: u64, repeats: u32) -> BenchReport {
    let (f, n, p) = (flat_chart_yaml(), nested_chart_yaml(), parallel_chart_yaml());
    let best = |g: &dyn Fn() -> f64| (0..repeats.max(1)).map(|_| g()).fold(0.0, f64::max);
    let sf = best(&|| statig_rates(events).0);
    let sn = best(&|| statig_rates(events).1);
    let sp = best(&|| statig_rates(events).2);
    BenchReport {
        flat_transitions_per_s: best(&|| interpreter_rate(&f, events)),
        nested_transitions_per_s: best(&|| interpreter_rate(&n, events)),
        parallel_transitions_per_s: best(&|| interpreter_rate(&p, events)),
        statig_flat_transitions_per_s: sf,
        statig_nested_transitions_per_s: sn,
        statig_parallel_transitions_per_s: sp,
        events_per_shape: events,
        build: if cfg!(debug_assertions) { "debug" } else { "release" },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn bench_charts_take_the_expected_transitions() {
        for (y, per_event) in [(flat_chart_yaml(), 1), (nested_chart_yaml(), 1), (parallel_chart_yaml(), 4)] {
            let mut it = interpreter_for(&y);
            for _ in 0..10 {
                it.push_event(Event::new("next"));
                it.step(&mut NoSkills);
            }
            assert_eq!(it.transitions_taken(), 10 * per_event, "{y}");
        }
        let mut it = interpreter_for(&nested_chart_yaml());
        it.push_event(Event::new("next"));
        it.step(&mut NoSkills);
        assert_eq!(it.data_json()["n"], serde_json::json!(9), "3 entries, then 3 exits and 3 entries");
        let (f, n, p) = statig_rates(100);
        assert!(f > 0.0 && n > 0.0 && p > 0.0);
    }
}
