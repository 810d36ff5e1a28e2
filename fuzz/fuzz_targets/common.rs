// Shared by the fuzz targets: load, and if the chart is valid, run it a little.
use ambidex::hsm::interpreter::{Interpreter, NoSkills};
use ambidex::hsm::load::{load_str, SourceFormat};
use ambidex::hsm::trace::Event;
use std::sync::Arc;

pub fn exercise(data: &[u8], format: SourceFormat) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(loaded) = load_str(text, "fuzz", format, None) else { return };
    // A checked chart must always build and run without panicking.
    let mut it = Interpreter::new(Arc::new(loaded.chart)).expect("checked chart builds");
    it.start(&mut NoSkills);
    for name in ["go", "next", "done.invoke.a", "error.execution", "x.y"] {
        it.push_event(Event::new(name));
        it.run_pending(&mut NoSkills);
    }
    it.advance_to(10_000, &mut NoSkills);
}
