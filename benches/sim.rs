//! Criterion benches of the headline figures: one physics step of the full cell and one
//! 1280x720 camera frame. `ambidex sim bench --json` prints the same as realtime factor and
//! render_ms.

use ambidex::sim::{Scenario, World};
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut w = World::from_scenario(&Scenario::default(), root).unwrap();
    c.bench_function("sim_step_full_cell_500hz", |b| b.iter(|| w.step()));
    c.bench_function("sim_render_1280x720", |b| b.iter(|| std::hint::black_box(w.render_camera())));
}

criterion_group!(benches, bench);
criterion_main!(benches);
