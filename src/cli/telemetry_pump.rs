//! The input side of a bridge of the rig's telemetry (`rigsim node mirror`, `rigsim bridge
//! foxglove`): bounded queues on the telemetry keys ([`rigsim_bridge::sources`]) and each
//! topic's newest payload handed on at most `--rate` times a second ([`Decimator`]).
//!
//! It never holds the rig up: the queues drop when full (the zenoh callback never waits) and
//! older payloads of a topic are replaced, not queued.

use anyhow::Result;
use rigsim_bridge::Decimator;
use rigsim_bus::{Node, RawQueue};
use std::time::Duration;

/// Samples a subscription holds between two passes of the loop (about one period); beyond them
/// it drops. 1 kHz topics bring about 20 per pass at 50 Hz.
const QUEUE_CAPACITY: usize = 4096;

pub struct TelemetryPump {
    queues: Vec<RawQueue>,
    decimator: Decimator,
}

impl TelemetryPump {
    /// Subscribes `node` to the telemetry keys of its rig.
    pub fn subscribe(node: &Node, decimator: Decimator) -> Result<Self> {
        let topics = node.topics();
        let queues = rigsim_bridge::sources()
            .into_iter()
            .map(|s| node.raw_queue(&topics.key(s), QUEUE_CAPACITY))
            .collect::<Result<_>>()?;
        Ok(Self { queues, decimator })
    }

    /// Until the node stops: each due topic's newest payload to `out(key, payload)`; an error
    /// of `out` ends the loop with it.
    pub fn run(
        &mut self,
        node: &Node,
        mut out: impl FnMut(&str, Vec<u8>) -> Result<()>,
    ) -> Result<()> {
        let period = Duration::from_nanos(self.decimator.period_ns() as u64);
        while node.running() {
            for q in &self.queues {
                while let Some(s) = q.try_recv() {
                    self.decimator.offer(&s.key, s.payload);
                }
            }
            for (key, payload) in self.decimator.take_due(rigsim_bus::mono_now_ns()) {
                out(&key, payload)?;
            }
            // Until the next held payload is due; with none held, one period (new arrivals
            // wait at most that long).
            let wait = self
                .decimator
                .next_due_ns()
                .map_or(period, |t| {
                    let left = t.saturating_sub(rigsim_bus::mono_now_ns()).max(0);
                    Duration::from_nanos(left as u64)
                })
                .clamp(Duration::from_millis(1), period);
            std::thread::sleep(wait);
        }
        Ok(())
    }

    /// Samples dropped because a queue was full.
    pub fn dropped(&self) -> u64 {
        self.queues.iter().map(RawQueue::dropped).sum()
    }

    /// Payloads refused because [`rigsim_bridge::MAX_TOPICS`] topics were passed on already.
    pub fn refused(&self) -> u64 {
        self.decimator.refused()
    }
}
