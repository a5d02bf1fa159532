//! Typed publishers and subscribers over a zenoh session.

use crate::clock::mono_now_ns;
use crate::counters::TopicCounter;
use crate::reliable_sender::ReliableSender;
use anyhow::{anyhow, Result};
use rigsim_schemas::{codec, Delivery, Message};
use std::marker::PhantomData;
use std::sync::atomic::Ordering::Relaxed;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use zenoh::qos::{CongestionControl, Priority, Reliability};
use zenoh::Wait;

/// Publishes one message type on one key. `put` stamps the header's `seq` and `sent_mono_ns`.
///
/// `put` never waits on the bus, so a real-time loop can call it: a RealTime topic is dropped by
/// zenoh on congestion (after at most zenoh's `wait_before_drop`, 1 ms, once per congestion);
/// a Reliable topic is handed to its own sending thread through a bounded queue that drops its
/// oldest message, counted, when full (see [`crate::reliable_sender`]).
pub struct Publisher<T: Message> {
    sink: Sink,
    key: String,
    counter: Arc<TopicCounter>,
    seq: Mutex<(u64, Vec<u8>)>,
    _t: PhantomData<fn(T)>,
}

impl<T: Message> Publisher<T> {
    pub(crate) fn declare(
        session: &zenoh::Session,
        key: String,
        counter: Arc<TopicCounter>,
    ) -> Result<Self> {
        // A declared key expression travels as a numeric id and gives every receiver a resource
        // whose data route it computes once; an undeclared one is sent as a string suffix that
        // each receiver re-matches against its subscriptions for every message.
        let declared = session
            .declare_keyexpr(key.clone())
            .wait()
            .map_err(|e| anyhow!("declaring key expression {key}: {e}"))?;
        let builder = session.declare_publisher(declared);
        let builder = match T::DELIVERY {
            // A late 1 kHz sample is worth less than the next one: the publisher never waits more
            // than zenoh's `wait_before_drop` (1 ms) for queue space, then drops.
            //
            // Not `express`: an express message takes a whole tx batch of its own, so when the
            // link's tx task is held up for a few ms (a loaded VM) the 16-batch real-time queue
            // is full after 16 messages (4 ms at the rig's 4 kHz) and zenoh drops everything
            // after it — 2.7 % of the rig's messages in a 60 s load test on a loaded 2-core VM.
            // Without express, zenoh batches adaptively: an idle link still sends each message at
            // once (the tx task takes the current batch when it wakes), and a held-up one packs
            // the messages into 64 KB batches, so the same queue holds about 1 s of rig traffic
            // (0 lost in the same test). Median latency measured the same (`rigsim bench bus`).
            Delivery::RealTime => builder
                .congestion_control(CongestionControl::Drop)
                .priority(Priority::RealTime)
                .express(false)
                .reliability(Reliability::BestEffort),
            Delivery::Reliable => builder
                .congestion_control(CongestionControl::Block)
                .priority(Priority::InteractiveHigh)
                .reliability(Reliability::Reliable),
        };
        let inner = builder
            .wait()
            .map_err(|e| anyhow!("declaring publisher on {key}: {e}"))?;
        let sink = match T::DELIVERY {
            Delivery::RealTime => Sink::Direct(inner),
            Delivery::Reliable => Sink::Queued(
                ReliableSender::start(inner, key.clone(), counter.clone())
                    .map_err(|e| anyhow!("starting the sending thread of {key}: {e}"))?,
            ),
        };
        Ok(Self {
            sink,
            key,
            counter,
            seq: Mutex::new((0, Vec::with_capacity(512))),
            _t: PhantomData,
        })
    }

    /// Stamps `msg.header().seq` and `sent_mono_ns`, encodes and publishes.
    pub fn put(&self, msg: &mut T) -> Result<()> {
        let mut guard = self.seq.lock().expect("publisher poisoned");
        let (seq, buf) = &mut *guard;
        let h = msg.header_mut();
        h.seq = *seq;
        h.sent_mono_ns = mono_now_ns();
        *seq += 1;
        codec::encode_into(msg, buf);
        self.sink
            .put(buf, &self.counter)
            .map_err(|e| anyhow!("publishing {} on {}: {e}", T::NAME, self.key))
    }

    /// Publishes raw bytes as they are (tests of the decoder's error path, replay).
    pub fn put_raw(&self, bytes: &[u8]) -> Result<()> {
        self.sink
            .put(bytes, &self.counter)
            .map_err(|e| anyhow!("publishing raw bytes on {}: {e}", self.key))
    }

    pub fn key(&self) -> String {
        self.key.clone()
    }

    /// Messages of a Reliable topic waiting for its sending thread (0 for RealTime topics).
    pub fn queued(&self) -> usize {
        match &self.sink {
            Sink::Direct(_) => 0,
            Sink::Queued(q) => q.queued(),
        }
    }
}

/// Where a publisher's encoded messages go.
enum Sink {
    /// RealTime: straight to zenoh, which drops instead of waiting.
    Direct(zenoh::pubsub::Publisher<'static>),
    /// Reliable: to the topic's sending thread (zenoh would block the caller).
    Queued(ReliableSender),
}

impl Sink {
    fn put(&self, bytes: &[u8], counter: &TopicCounter) -> zenoh::Result<()> {
        match self {
            Sink::Direct(p) => {
                p.put(bytes).wait()?;
                counter.sent.fetch_add(1, Relaxed);
            }
            // Counted as sent by the thread once zenoh took it, as dropped if it never did.
            Sink::Queued(q) => q.send(bytes.to_vec()),
        }
        Ok(())
    }
}

/// A decoded message and the receiver's monotonic time when it arrived [ns].
#[derive(Debug, Clone)]
pub struct Received<T> {
    pub msg: T,
    pub received_mono_ns: i64,
}

/// Decodes a payload, counting the outcome; logs the first undecodable payload of a topic and
/// then every 1000th, so a flood of garbage cannot flood the log.
fn decode_counted<T: Message>(bytes: &[u8], key: &str, counter: &TopicCounter) -> Option<T> {
    match codec::decode::<T>(bytes) {
        Ok(msg) => {
            counter.received.fetch_add(1, Relaxed);
            counter.note_seq(msg.header().seq);
            Some(msg)
        }
        Err(e) => {
            let n = counter.undecodable.fetch_add(1, Relaxed);
            if n.is_multiple_of(1000) {
                tracing::warn!("{key}: dropped undecodable payload ({} so far): {e}", n + 1);
            }
            None
        }
    }
}

/// Keeps only the newest message of a topic: what a control loop wants from its inputs.
pub struct Latest<T: Message> {
    slot: Arc<Mutex<(Option<Received<T>>, bool)>>,
    _sub: zenoh::pubsub::Subscriber<()>,
}

impl<T: Message> Latest<T> {
    pub(crate) fn declare(
        session: &zenoh::Session,
        key: String,
        counter: Arc<TopicCounter>,
    ) -> Result<Self> {
        let slot: Arc<Mutex<(Option<Received<T>>, bool)>> = Arc::new(Mutex::new((None, false)));
        let s = slot.clone();
        let k = key.clone();
        let sub = session
            .declare_subscriber(key.clone())
            .callback(move |sample| {
                let bytes = sample.payload().to_bytes();
                if let Some(msg) = decode_counted::<T>(&bytes, &k, &counter) {
                    let r = Received {
                        msg,
                        received_mono_ns: mono_now_ns(),
                    };
                    *s.lock().expect("latest slot poisoned") = (Some(r), true);
                }
            })
            .wait()
            .map_err(|e| anyhow!("subscribing to {key}: {e}"))?;
        Ok(Self { slot, _sub: sub })
    }

    /// The newest message, even if returned before.
    pub fn get(&self) -> Option<Received<T>> {
        self.slot.lock().expect("latest slot poisoned").0.clone()
    }

    /// The newest message, only if it was not returned by `take_new` before.
    pub fn take_new(&self) -> Option<Received<T>> {
        let mut g = self.slot.lock().expect("latest slot poisoned");
        if g.1 {
            g.1 = false;
            g.0.clone()
        } else {
            None
        }
    }
}

/// A bounded FIFO of one topic. When it is full, new messages are dropped and counted; the
/// zenoh callback never blocks.
pub struct Queue<T: Message> {
    rx: flume::Receiver<Received<T>>,
    _sub: zenoh::pubsub::Subscriber<()>,
}

impl<T: Message> Queue<T> {
    pub(crate) fn declare(
        session: &zenoh::Session,
        key: String,
        capacity: usize,
        counter: Arc<TopicCounter>,
    ) -> Result<Self> {
        let (tx, rx) = flume::bounded(capacity.max(1));
        let k = key.clone();
        let sub = session
            .declare_subscriber(key.clone())
            .callback(move |sample| {
                let bytes = sample.payload().to_bytes();
                if let Some(msg) = decode_counted::<T>(&bytes, &k, &counter) {
                    if tx
                        .try_send(Received {
                            msg,
                            received_mono_ns: mono_now_ns(),
                        })
                        .is_err()
                    {
                        counter.dropped.fetch_add(1, Relaxed);
                    }
                }
            })
            .wait()
            .map_err(|e| anyhow!("subscribing to {key}: {e}"))?;
        Ok(Self { rx, _sub: sub })
    }

    pub fn try_recv(&self) -> Option<Received<T>> {
        self.rx.try_recv().ok()
    }

    pub fn recv_timeout(&self, d: Duration) -> Option<Received<T>> {
        self.rx.recv_timeout(d).ok()
    }

    pub fn len(&self) -> usize {
        self.rx.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rx.is_empty()
    }
}

/// How many distinct keys one [`RawQueue`] declares to zenoh at most.
pub const RAW_QUEUE_MAX_DECLARED_KEYS: usize = 4096;

/// One undecoded payload and where it came from.
#[derive(Debug, Clone)]
pub struct RawSample {
    /// Full key of the sample.
    pub key: String,
    /// The payload (a rigsim envelope, or whatever a foreign publisher sent).
    pub payload: Vec<u8>,
    /// Receiver's monotonic time at arrival [ns].
    pub received_mono_ns: i64,
}

/// Every payload on a key expression, undecoded, in a bounded FIFO (logger, tap). Overflow is
/// dropped and counted per topic; the zenoh callback never blocks.
///
/// Each key seen for the first time is declared to zenoh as a key expression (from the thread
/// that takes the samples out, never from the callback). A wildcard subscription matches keys
/// that exist nowhere in the session's own routing tables, and for such a key zenoh computes the
/// message's route and matches it against every subscriber again for every message; a declared
/// key has a resource whose route and subscriber list zenoh computes once. Measured at the rig's
/// load (`rigsim bench logger`, perf): that per-message work was 28 % of the logger's receive
/// thread.
pub struct RawQueue {
    /// Samples, each with whether it is the first of its key to get through (its key is then
    /// declared by the taking thread; the others need no look-up there).
    rx: flume::Receiver<(RawSample, bool)>,
    dropped: Arc<std::sync::atomic::AtomicU64>,
    session: zenoh::Session,
    declared: Mutex<std::collections::HashMap<String, zenoh::key_expr::KeyExpr<'static>>>,
    _sub: zenoh::pubsub::Subscriber<()>,
}

impl RawQueue {
    pub(crate) fn declare(
        session: &zenoh::Session,
        key_expr: String,
        capacity: usize,
        counters: crate::CounterRegistry,
    ) -> Result<Self> {
        let (tx, rx) = flume::bounded(capacity.max(1));
        let dropped = Arc::new(std::sync::atomic::AtomicU64::new(0));
        let d = dropped.clone();
        // Per key: its counter, and whether a sample of it has got through to the queue yet.
        // A fast hash: this look-up runs for every message.
        let seen: Mutex<rustc_hash::FxHashMap<String, (Arc<TopicCounter>, bool)>> =
            Mutex::default();
        let sub = session
            .declare_subscriber(key_expr.clone())
            .callback(move |sample| {
                let key = sample.key_expr().as_str();
                let mut seen = seen.lock().unwrap_or_else(|p| p.into_inner());
                let (counter, first) = match seen.get(key) {
                    Some((c, got_through)) => (c.clone(), !got_through),
                    None => {
                        let c = counters.topic(key);
                        seen.insert(key.to_string(), (c.clone(), false));
                        (c, true)
                    }
                };
                let sample = RawSample {
                    key: key.to_string(),
                    payload: sample.payload().to_bytes().into_owned(),
                    received_mono_ns: mono_now_ns(),
                };
                if tx.try_send((sample, first)).is_err() {
                    counter.dropped.fetch_add(1, Relaxed);
                    d.fetch_add(1, Relaxed);
                } else {
                    counter.received.fetch_add(1, Relaxed);
                    if first {
                        seen.get_mut(key).expect("inserted above").1 = true;
                    }
                }
            })
            .wait()
            .map_err(|e| anyhow!("subscribing to {key_expr}: {e}"))?;
        Ok(Self {
            rx,
            dropped,
            session: session.clone(),
            declared: Mutex::new(Default::default()),
            _sub: sub,
        })
    }

    pub fn try_recv(&self) -> Option<RawSample> {
        self.rx.try_recv().ok().map(|s| self.taken(s))
    }

    pub fn recv_timeout(&self, d: Duration) -> Option<RawSample> {
        self.rx.recv_timeout(d).ok().map(|s| self.taken(s))
    }

    fn taken(&self, (sample, first_of_key): (RawSample, bool)) -> RawSample {
        if first_of_key {
            self.declare_key(&sample.key);
        }
        sample
    }

    /// Keys declared so far (see the type's documentation).
    pub fn declared_keys(&self) -> usize {
        self.declared.lock().expect("declared keys poisoned").len()
    }

    /// Declares `key` once, up to [`RAW_QUEUE_MAX_DECLARED_KEYS`] keys: a publisher of endless
    /// distinct keys then costs zenoh's slow path, not unbounded memory. A failed declaration only
    /// loses the speed-up, so it is logged, not returned.
    fn declare_key(&self, key: &str) {
        let mut declared = self.declared.lock().expect("declared keys poisoned");
        if declared.contains_key(key) || declared.len() >= RAW_QUEUE_MAX_DECLARED_KEYS {
            return;
        }
        match self.session.declare_keyexpr(key.to_string()).wait() {
            Ok(k) => {
                declared.insert(key.to_string(), k);
            }
            Err(e) => tracing::debug!("declaring key expression {key}: {e}"),
        }
    }

    /// Samples dropped because the queue was full, over all topics.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Relaxed)
    }

    pub fn len(&self) -> usize {
        self.rx.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rx.is_empty()
    }
}
