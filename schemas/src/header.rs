//! The header every message starts with.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Stamped on every message. `seq` and `sent_mono_ns` are filled by the bus publisher;
/// `tick` and `sim_time_ns` by the node that knows the simulation clock (0 where there is none).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct Header {
    /// Per-publisher sequence number, starting at 0 and increasing by one per message sent on
    /// that topic, so a receiver can count gaps.
    pub seq: u64,
    /// Simulation tick (1 tick = 1 ms of simulation time) the message belongs to.
    pub tick: u64,
    /// Simulation time [ns].
    pub sim_time_ns: i64,
    /// Sender's CLOCK_MONOTONIC at publication [ns]. Comparable between processes on one PC
    /// (latency measurement), not between PCs.
    pub sent_mono_ns: i64,
}
