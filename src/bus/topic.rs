//! A typed topic: a key under the cell (`<node>/<topic>`) and the message type it carries.
//!
//! The constructors of every topic of ambidex live with the wire types
//! (`crate::wire::topics`); a [`Topic`] may also be a selector (`sim/cmd/*`, `events/**`).

use std::fmt;
use std::marker::PhantomData;

use super::codec::Message;
use super::keys;

/// `ambidex/<cell>/<node>/<topic>` carrying messages of type `T`.
pub struct Topic<T: Message> {
    node: String,
    topic: String,
    _t: PhantomData<fn() -> T>,
}

impl<T: Message> Topic<T> {
    /// The topic `topic` of node `node` (either may hold `*` or `**` chunks for a selector).
    pub fn new(node: impl Into<String>, topic: impl Into<String>) -> Self {
        Topic { node: node.into(), topic: topic.into(), _t: PhantomData }
    }

    /// The node part of the key (`sim`, `hand/right`).
    pub fn node(&self) -> &str {
        &self.node
    }

    /// The topic part of the key (`joints/right_arm`).
    pub fn topic(&self) -> &str {
        &self.topic
    }

    /// The whole key expression in `cell`.
    pub fn key(&self, cell: &str) -> String {
        keys::topic(cell, &self.node, &self.topic)
    }
}

impl<T: Message> Clone for Topic<T> {
    fn clone(&self) -> Self {
        Topic::new(self.node.clone(), self.topic.clone())
    }
}

impl<T: Message> fmt::Debug for Topic<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{} ({})", self.node, self.topic, T::TYPE_NAME)
    }
}

impl<T: Message> fmt::Display for Topic<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.node, self.topic)
    }
}
