//! A node on the bus: a name, a liveliness token, typed topics and served skills.

use std::future::Future;
use std::sync::{Arc, Mutex};

use super::codec::Message;
use super::event::BusEvent;
use super::keys;
use super::presence::unix_ns;
use super::pubsub::{Delivery, Publisher, Subscriber};
use super::session::{Bus, BusError};
use super::skill::{self, GoalContext, GoalTable, Skill, SkillClient, SkillFailure, SkillServer};
use super::topic::Topic;

/// One node's presence on the bus. The node is alive for the others while this value lives;
/// [`Node::shutdown`] (or dropping it) makes it vanish.
pub struct Node {
    bus: Bus,
    name: String,
    goals: Arc<GoalTable>,
    parts: Mutex<Parts>,
}

#[derive(Default)]
struct Parts {
    alive: Option<zenoh::liveliness::LivelinessToken>,
    cancel: Option<zenoh::query::Queryable<()>>,
    skills: Vec<SkillServer>,
}

impl Node {
    /// Joins the cell as `name` (e.g. `speech`, `arm/right`).
    pub async fn join(bus: &Bus, name: &str) -> Result<Arc<Node>, BusError> {
        keys::check_node(name)?;
        let goals = Arc::new(GoalTable::default());
        let cancel = skill::serve_cancel(bus, name, goals.clone()).await?;
        let node = Arc::new(Node {
            bus: bus.clone(),
            name: name.to_string(),
            goals,
            parts: Mutex::new(Parts { cancel: Some(cancel), ..Default::default() }),
        });
        Ok(node)
    }

    /// Declares the node alive. Call it once the node's skills and topics are declared, so that
    /// a watcher that sees it appear can use them at once.
    pub async fn announce(&self) -> Result<(), BusError> {
        let token = self
            .bus
            .session()
            .liveliness()
            .declare_token(keys::alive(self.bus.cell(), &self.name))
            .await
            .map_err(BusError::zenoh)?;
        if let Ok(mut parts) = self.parts.lock() {
            parts.alive = Some(token);
        }
        Ok(())
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn bus(&self) -> &Bus {
        &self.bus
    }
    pub fn cell(&self) -> &str {
        self.bus.cell()
    }

    /// A publisher on this node's `topic` (`ambidex/<cell>/<node>/<topic>`), announced to
    /// `ambidex bus list`.
    pub async fn publisher<T: Message>(&self, topic: &str) -> Result<Publisher<T>, BusError> {
        self.publisher_with(topic, Delivery::Latest).await
    }

    /// A publisher with the given delivery policy.
    pub async fn publisher_with<T: Message>(
        &self,
        topic: &str,
        delivery: Delivery,
    ) -> Result<Publisher<T>, BusError> {
        keys::check_topic(topic)?;
        let token = self
            .bus
            .session()
            .liveliness()
            .declare_token(keys::topic_token(self.cell(), &self.name, topic))
            .await
            .map_err(BusError::zenoh)?;
        Publisher::declare(&self.bus, keys::topic(self.cell(), &self.name, topic), Some(token), delivery)
            .await
    }

    /// A publisher on a typed topic. A topic of this node is announced to `ambidex bus list`;
    /// one of another node (a command topic such as `sim/cmd/right_arm`) is not.
    pub async fn publisher_on<T: Message>(
        &self,
        topic: &Topic<T>,
        delivery: Delivery,
    ) -> Result<Publisher<T>, BusError> {
        if topic.node() == self.name {
            return self.publisher_with(topic.topic(), delivery).await;
        }
        Publisher::declare(&self.bus, topic.key(self.cell()), None, delivery).await
    }

    /// A subscriber on a typed topic of this cell (a selector such as `sim/cmd/*` too).
    pub async fn subscribe<T: Message>(&self, topic: &Topic<T>) -> Result<Subscriber<T>, BusError> {
        Subscriber::declare(&self.bus, &topic.key(self.cell())).await
    }

    /// A subscriber on any key expression, e.g. `ambidex/lab/arm/*/state` (tools and tests;
    /// nodes use [`Node::subscribe`] with a typed topic).
    pub async fn subscribe_key<T: Message>(&self, key_expr: &str) -> Result<Subscriber<T>, BusError> {
        Subscriber::declare(&self.bus, key_expr).await
    }

    /// Serves skill `S` with `handler` until the node shuts down.
    pub async fn serve<S, F, Fut>(&self, handler: F) -> Result<(), BusError>
    where
        S: Skill,
        F: Fn(S::Goal, GoalContext<S>) -> Fut + Send + Sync + 'static,
        Fut: Future<Output = Result<S::Result, SkillFailure>> + Send + 'static,
    {
        let server = skill::serve::<S, F, Fut>(&self.bus, &self.name, self.goals.clone(), handler).await?;
        if let Ok(mut parts) = self.parts.lock() {
            parts.skills.push(server);
        }
        Ok(())
    }

    /// A client for calling skills of other nodes.
    pub fn client(&self) -> SkillClient {
        SkillClient::new(&self.bus, &self.name)
    }

    /// Publishes an event for the statechart on `ambidex/<cell>/events/<node>/<name>`.
    pub async fn emit_event(&self, name: &str, data: &serde_json::Value) -> Result<(), BusError> {
        keys::check_topic(name)?;
        let event = BusEvent {
            name: name.to_string(),
            source: self.name.clone(),
            t_unix_ns: unix_ns(),
            data_json: data.to_string(),
        };
        let key = keys::event(self.cell(), &self.name, name);
        self.bus.session().put(key, super::codec::encode(&event)).await.map_err(BusError::zenoh)
    }

    /// Stops serving, cancels running goals and vanishes from the cell.
    pub fn shutdown(&self) {
        self.goals.cancel_all();
        if let Ok(mut parts) = self.parts.lock() {
            parts.alive = None;
            parts.skills.clear();
            parts.cancel = None;
        }
    }
}

impl Drop for Node {
    fn drop(&mut self) {
        self.goals.cancel_all();
    }
}
