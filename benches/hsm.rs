//! Criterion benchmarks of the statechart interpreter next to hand-written statig machines.
//! Each iteration sends one `next` event (flat/nested: 1 transition, parallel: 4).

use ambidex::hsm::bench::{flat_chart_yaml, nested_chart_yaml, parallel_chart_yaml, statig_machines as sm};
use ambidex::hsm::interpreter::{Interpreter, NoSkills};
use ambidex::hsm::load::{load_str, SourceFormat};
use ambidex::hsm::trace::Event;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use statig::blocking::IntoStateMachineExt;
use std::sync::Arc;

fn interp(yaml: &str) -> Interpreter {
    let chart = load_str(yaml, "bench.yaml", SourceFormat::Yaml, None).expect("bench chart").chart;
    let mut it = Interpreter::new(Arc::new(chart)).expect("interpreter");
    it.set_tracing(false);
    it.start(&mut NoSkills);
    it
}

fn shapes(c: &mut Criterion) {
    let ev = Event::new("next");
    for (name, yaml, per_event) in [
        ("flat", flat_chart_yaml(), 1),
        ("nested", nested_chart_yaml(), 1),
        ("parallel", parallel_chart_yaml(), 4),
    ] {
        let mut g = c.benchmark_group(name);
        g.throughput(Throughput::Elements(per_event));
        let mut it = interp(&yaml);
        g.bench_function("ambidex", |b| {
            b.iter(|| {
                it.push_event(ev.clone());
                it.step(&mut NoSkills)
            })
        });
        match name {
            "flat" => {
                let mut m = sm::flat::Flat::default().state_machine();
                g.bench_function("statig", |b| b.iter(|| m.handle(&sm::Ev::Next)));
            }
            "nested" => {
                let mut m = sm::nested::Nested::default().state_machine();
                g.bench_function("statig", |b| b.iter(|| m.handle(&sm::Ev::Next)));
            }
            _ => {
                let mut ms: Vec<_> = (0..4).map(|_| sm::toggle::Toggle::default().state_machine()).collect();
                g.bench_function("statig", |b| {
                    b.iter(|| {
                        for m in ms.iter_mut() {
                            m.handle(&sm::Ev::Next)
                        }
                    })
                });
            }
        }
        g.finish();
    }
}

criterion_group!(benches, shapes);
criterion_main!(benches);
