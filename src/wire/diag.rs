//! The diagnostic skills every cell can serve (`ambidex node diag`): `bus.echo`, `bus.count`
//! and `bus.stream`, which `ambidex bus bench` and the tests use to measure and check the bus.

use serde::{Deserialize, Serialize};

use crate::bus::registry::Registry;

crate::wire_messages! { family "ambidex";
    /// `bus.echo` goal.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct EchoGoal {
        pub seq: u64,
    }
    /// `bus.echo` feedback (none is sent).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct EchoFeedback {}
    /// `bus.echo` result: the goal's sequence number.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct EchoResult {
        pub seq: u64,
    }

    /// `bus.count` goal: count from 1 to `to`, one feedback per `period_ms`.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct CountGoal {
        pub to: u32,
        pub period_ms: u64,
    }
    /// `bus.count` feedback: the count so far.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct CountFeedback {
        pub n: u32,
    }
    /// `bus.count` result.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct CountResult {
        pub counted: u32,
    }

    /// `bus.stream` goal: publish `count` joint states of `joints` joints at `hz`
    /// (0 = as fast as possible).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct StreamGoal {
        pub hz: f64,
        pub count: u32,
        #[serde(default = "default_joints")]
        pub joints: u32,
        /// Every message delivered, batched, the publisher waiting for room (a throughput
        /// test); default: latest-state delivery, which drops under congestion.
        #[serde(default)]
        pub every: bool,
    }
    /// `bus.stream` feedback (none is sent).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct StreamFeedback {}
    /// `bus.stream` result: what was sent, where, in how long.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct StreamResult {
        pub sent: u32,
        pub key: String,
        pub elapsed_s: f64,
    }
}

fn default_joints() -> u32 {
    7
}

crate::wire_skill!(
    /// `bus.echo`: answers at once with the goal's sequence number (the bare skill round trip).
    Echo = "bus.echo", EchoGoal, EchoFeedback, EchoResult
);
crate::wire_skill!(
    /// `bus.count`: counts from 1 to `to`, one feedback per `period_ms`, then returns the
    /// count. A long-running, cancellable skill for checking feedback, cancel and timeouts.
    Count = "bus.count", CountGoal, CountFeedback, CountResult
);
crate::wire_skill!(
    /// `bus.stream`: publishes joint states on the serving node's `stream` topic, then reports
    /// what it sent (stream jitter and throughput of `ambidex bus bench`).
    Stream = "bus.stream", StreamGoal, StreamFeedback, StreamResult
);

pub(super) fn register(r: &mut Registry) {
    r.add_skill::<Echo>(r#"{"seq": 1}"#)
        .add_skill::<Count>(r#"{"to": 5, "period_ms": 100}"#)
        .add_skill::<Stream>(r#"{"hz": 1000.0, "count": 1000, "joints": 7}"#);
}
