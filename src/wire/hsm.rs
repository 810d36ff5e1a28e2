//! The statechart node's output: every macrostep on `ambidex/<cell>/hsm/trace`.

use serde::{Deserialize, Serialize};

use crate::bus::registry::Registry;

crate::wire_messages! { family "hsm";
    /// One macrostep: the trace record as JSON text (the statechart trace's serde form).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct TraceRecord {
        pub chart: String,
        pub json: String,
    }
}

pub(super) fn register(r: &mut Registry) {
    r.add_type::<TraceRecord>();
}
