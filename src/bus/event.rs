//! The envelope of an event for the statechart: what [`super::Node::emit_event`] publishes.

use serde::{Deserialize, Serialize};

use super::codec::Message;

/// An event for the statechart, published on `ambidex/<cell>/events/<source>/<name>` (or on a
/// node's `inbox`).
///
/// `data_json` is the event's data as JSON text (statechart `event.data`); the envelope stays
/// binary while the data can take any shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BusEvent {
    pub name: String,
    pub source: String,
    pub t_unix_ns: u64,
    pub data_json: String,
}
impl Message for BusEvent {
    const TYPE_NAME: &'static str = "ambidex.BusEvent";
}
