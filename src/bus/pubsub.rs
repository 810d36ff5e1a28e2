//! Typed publish/subscribe. A payload that does not decode is logged and counted, never a panic.

use std::marker::PhantomData;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use zenoh::handlers::{RingChannel, RingChannelHandler};
use zenoh::sample::Sample;

use super::codec::{self, CodecError, Message};
use super::fragment::{self, Reassembler};
use super::session::{Bus, BusError};

/// How a publisher treats a congested link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Delivery {
    /// Latest state matters: each message goes out at once (express) and is dropped rather
    /// than delaying the publisher when the link is congested. Joint states, images.
    #[default]
    Latest,
    /// Every message matters: batched for throughput, and the publisher waits for room.
    Every,
}

/// Publishes messages of one type on one key.
pub struct Publisher<T: Message> {
    inner: zenoh::pubsub::Publisher<'static>,
    key: String,
    _token: Option<zenoh::liveliness::LivelinessToken>,
    _t: PhantomData<fn(T)>,
}

impl<T: Message> Publisher<T> {
    pub(crate) async fn declare(
        bus: &Bus,
        key: String,
        token: Option<zenoh::liveliness::LivelinessToken>,
        delivery: Delivery,
    ) -> Result<Self, BusError> {
        let (express, congestion) = match delivery {
            Delivery::Latest => (true, zenoh::qos::CongestionControl::Drop),
            Delivery::Every => (false, zenoh::qos::CongestionControl::Block),
        };
        let inner = bus
            .session()
            .declare_publisher(key.clone())
            .express(express)
            .congestion_control(congestion)
            .await
            .map_err(BusError::zenoh)?;
        Ok(Publisher { inner, key, _token: token, _t: PhantomData })
    }

    /// The key this publisher puts on.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// Publishes one message (in fragments when it is larger than [`fragment::MAX_PAYLOAD`]).
    pub async fn put(&self, msg: &T) -> Result<(), BusError> {
        let bytes = codec::encode(msg);
        if bytes.len() <= fragment::MAX_PAYLOAD {
            // The common case, without the list of fragments.
            return self.inner.put(bytes).await.map_err(BusError::zenoh);
        }
        for part in fragment::split(bytes) {
            self.inner.put(part).await.map_err(BusError::zenoh)?;
        }
        Ok(())
    }

    /// Publishes one message from a thread outside the async runtime.
    pub fn put_blocking(&self, msg: &T) -> Result<(), BusError> {
        use zenoh::Wait;
        let bytes = codec::encode(msg);
        if bytes.len() <= fragment::MAX_PAYLOAD {
            return self.inner.put(bytes).wait().map_err(BusError::zenoh);
        }
        for part in fragment::split(bytes) {
            self.inner.put(part).wait().map_err(BusError::zenoh)?;
        }
        Ok(())
    }

    /// Publishes raw bytes (for tests of how subscribers cope with corrupt payloads).
    pub async fn put_raw(&self, bytes: Vec<u8>) -> Result<(), BusError> {
        self.inner.put(bytes).await.map_err(BusError::zenoh)
    }
}

/// A decoded sample with its key.
#[derive(Debug, Clone)]
pub struct Received<T> {
    pub key: String,
    pub msg: T,
}

/// Samples a subscriber keeps for its reader before it drops the oldest.
pub const SUBSCRIBER_QUEUE: usize = 4096;

/// Receives messages of one type from a key expression.
pub struct Subscriber<T: Message> {
    inner: zenoh::pubsub::Subscriber<RingChannelHandler<Sample>>,
    errors: Arc<AtomicU64>,
    last_error: std::sync::Mutex<Option<CodecError>>,
    fragments: std::sync::Mutex<Reassembler>,
    _t: PhantomData<fn() -> T>,
}

impl<T: Message> Subscriber<T> {
    pub(crate) async fn declare(bus: &Bus, key_expr: &str) -> Result<Self, BusError> {
        // A ring, not a FIFO: a subscriber that is not read (or read too slowly) loses its
        // oldest samples instead of blocking Zenoh's receive thread, which would stall every
        // other subscription and skill reply of the process.
        let inner = bus
            .session()
            .declare_subscriber(key_expr.to_string())
            .with(RingChannel::new(SUBSCRIBER_QUEUE))
            .await
            .map_err(BusError::zenoh)?;
        Ok(Subscriber {
            inner,
            errors: Arc::default(),
            last_error: Default::default(),
            fragments: Default::default(),
            _t: PhantomData,
        })
    }

    /// The next message that decodes; undecodable ones are logged and skipped. `None` when the
    /// subscriber was closed.
    pub async fn recv(&self) -> Option<Received<T>> {
        loop {
            let sample = self.inner.recv_async().await.ok()?;
            let key = sample.key_expr().as_str();
            let payload = sample.payload().to_bytes();
            let decoded = {
                let mut fragments = self.fragments.lock().unwrap_or_else(|p| p.into_inner());
                match fragments.push(key, &payload) {
                    Ok(None) => continue,
                    Ok(Some(whole)) => codec::decode::<T>(&whole),
                    Err(e) => Err(e),
                }
            };
            match decoded {
                Ok(msg) => return Some(Received { key: key.to_string(), msg }),
                Err(e) => {
                    self.errors.fetch_add(1, Ordering::Relaxed);
                    tracing::error!(key = %sample.key_expr(), error = %e, "dropped an undecodable sample");
                    if let Ok(mut last) = self.last_error.lock() {
                        *last = Some(e);
                    }
                }
            }
        }
    }

    /// How many samples were dropped because they did not decode.
    pub fn decode_errors(&self) -> u64 {
        self.errors.load(Ordering::Relaxed)
    }

    /// The last decoding error, if any.
    pub fn last_error(&self) -> Option<CodecError> {
        self.last_error.lock().ok().and_then(|e| e.clone())
    }
}
