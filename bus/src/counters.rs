//! Per-topic message counters, shared between a node's publishers/subscribers and its health
//! report.

use rigsim_schemas::TopicCounters;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::sync::{Arc, Mutex};

/// Counters of one topic. Lock-free: updated from zenoh callbacks and real-time loops.
#[derive(Debug, Default)]
pub struct TopicCounter {
    pub sent: AtomicU64,
    pub received: AtomicU64,
    pub dropped: AtomicU64,
    pub undecodable: AtomicU64,
    /// Last sequence number seen + 1 (0 = none yet), for gap counting.
    next_seq: AtomicU64,
}

impl TopicCounter {
    /// Records a received sequence number; a forward jump counts the skipped ones as dropped.
    /// A backward jump (a publisher restarted) just resynchronises.
    pub fn note_seq(&self, seq: u64) {
        let expected = self.next_seq.swap(seq + 1, Relaxed);
        if expected != 0 && seq > expected {
            self.dropped.fetch_add(seq - expected, Relaxed);
        }
    }

    pub fn snapshot(&self, topic: &str) -> TopicCounters {
        TopicCounters {
            topic: topic.to_string(),
            sent: self.sent.load(Relaxed),
            received: self.received.load(Relaxed),
            dropped: self.dropped.load(Relaxed),
            undecodable: self.undecodable.load(Relaxed),
        }
    }
}

/// All counters of one node, by full topic key.
#[derive(Debug, Default, Clone)]
pub struct CounterRegistry {
    inner: Arc<Mutex<BTreeMap<String, Arc<TopicCounter>>>>,
}

impl CounterRegistry {
    /// The counter of `topic`, created on first use. Called for every message of a raw
    /// subscription, so a known topic costs a lookup, not a key allocation.
    pub fn topic(&self, topic: &str) -> Arc<TopicCounter> {
        let mut map = self.inner.lock().expect("counter registry poisoned");
        if let Some(c) = map.get(topic) {
            return c.clone();
        }
        map.entry(topic.to_string()).or_default().clone()
    }

    pub fn snapshot(&self) -> Vec<TopicCounters> {
        let map = self.inner.lock().expect("counter registry poisoned");
        map.iter().map(|(k, c)| c.snapshot(k)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequence_gaps_count_as_drops() {
        let c = TopicCounter::default();
        for s in [0, 1, 2, 5, 6, 10] {
            c.note_seq(s);
        }
        // 3, 4 and 7, 8, 9 were never seen.
        assert_eq!(c.dropped.load(Relaxed), 5);
        c.note_seq(0); // publisher restarted: no drop counted
        c.note_seq(1);
        assert_eq!(c.dropped.load(Relaxed), 5);
    }
}
