//! The thread that sends a Reliable topic's messages, so that no caller ever waits on the bus.
//!
//! Why: a Reliable publisher uses zenoh's blocking congestion control (a lost "stop" is not
//! acceptable), and zenoh then blocks the *putting* thread while the link's queue is full — for
//! up to `wait_before_close` (5 s) when a subscriber stops reading (a SIGSTOPped `rigsim tap`, a
//! frozen logger). The FFB node publishes its status from its 1 kHz loop, so its loop froze for
//! seconds while the wheel held its torque. Here `put` only hands the encoded message to this
//! thread through a bounded queue and returns at once; the thread does zenoh's blocking put.
//!
//! Overflow policy: **drop the oldest**. For status and health the newest message is the one that
//! matters; for control, a queue of [`RELIABLE_QUEUE_LEN`] messages only fills while the link has
//! been blocked for a long time, and then the newest command is the one to deliver. Every message
//! dropped is counted in the topic's `dropped` counter (`NodeHealth.topics`, `rigsim nodes`) and
//! logged (the first, then every 1000th), so a drop is never silent.
//!
//! Messages still queued when the publisher is dropped are sent before the thread ends, waiting
//! at most [`FLUSH_TIMEOUT`] (a tool that sends one `SimControl` and exits still sends it).

use crate::counters::TopicCounter;
use std::sync::atomic::Ordering::Relaxed;
use std::sync::Arc;
use std::time::Duration;
use zenoh::Wait;

/// Messages a Reliable topic holds while its link is blocked: 10 s of 100 Hz status.
pub const RELIABLE_QUEUE_LEN: usize = 1024;

/// Longest wait for queued messages to go out when a publisher is dropped.
pub const FLUSH_TIMEOUT: Duration = Duration::from_secs(2);

/// The sending end held by a Reliable [`crate::Publisher`].
pub(crate) struct ReliableSender {
    tx: Option<flume::Sender<Vec<u8>>>,
    /// The queue's own receiver, to take out the oldest message when the queue is full.
    oldest: flume::Receiver<Vec<u8>>,
    done: flume::Receiver<()>,
    counter: Arc<TopicCounter>,
    key: String,
}

impl ReliableSender {
    /// Starts the sending thread; it owns the zenoh publisher from now on.
    pub(crate) fn start(
        publisher: zenoh::pubsub::Publisher<'static>,
        key: String,
        counter: Arc<TopicCounter>,
    ) -> std::io::Result<Self> {
        let (tx, rx) = flume::bounded::<Vec<u8>>(RELIABLE_QUEUE_LEN);
        let (done_tx, done) = flume::bounded(1);
        let oldest = rx.clone();
        let c = counter.clone();
        let k = key.clone();
        std::thread::Builder::new()
            .name("rigsim-reliable-tx".into())
            .spawn(move || {
                // Ends when the publisher is dropped and the queue is empty.
                while let Ok(bytes) = rx.recv() {
                    match publisher.put(bytes).wait() {
                        Ok(()) => {
                            c.sent.fetch_add(1, Relaxed);
                        }
                        Err(e) => tracing::warn!("publishing on {k}: {e}"),
                    }
                }
                let _ = done_tx.send(());
            })?;
        Ok(Self {
            tx: Some(tx),
            oldest,
            done,
            counter,
            key,
        })
    }

    /// Queues one encoded message; never blocks. When the queue is full the oldest queued message
    /// is dropped (and counted) to make room.
    pub(crate) fn send(&self, mut bytes: Vec<u8>) {
        let tx = self.tx.as_ref().expect("sender present until drop");
        loop {
            match tx.try_send(bytes) {
                Ok(()) => return,
                Err(flume::TrySendError::Full(b)) => {
                    bytes = b;
                    if self.oldest.try_recv().is_ok() {
                        let n = self.counter.dropped.fetch_add(1, Relaxed);
                        if n.is_multiple_of(1000) {
                            tracing::warn!(
                                "{}: link blocked, dropped the oldest queued message ({} so far)",
                                self.key,
                                n + 1
                            );
                        }
                    }
                }
                // The thread is gone (it cannot be while `tx` lives, but never panic a loop).
                Err(flume::TrySendError::Disconnected(_)) => {
                    self.counter.dropped.fetch_add(1, Relaxed);
                    return;
                }
            }
        }
    }

    /// Messages waiting for the sending thread.
    pub(crate) fn queued(&self) -> usize {
        self.oldest.len()
    }
}

impl Drop for ReliableSender {
    fn drop(&mut self) {
        self.tx = None; // the thread ends after sending what is queued
        if self.done.recv_timeout(FLUSH_TIMEOUT).is_err() && !self.oldest.is_empty() {
            tracing::warn!(
                "{}: {} queued messages not sent within {:?} (link blocked)",
                self.key,
                self.oldest.len(),
                FLUSH_TIMEOUT
            );
        }
    }
}
