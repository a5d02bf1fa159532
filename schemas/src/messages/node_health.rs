use super::impl_message;
use crate::Header;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Message counts of one topic in one node, since the node started.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct TopicCounters {
    /// Full key expression of the topic.
    pub topic: String,
    /// Messages published.
    pub sent: u64,
    /// Messages received and decoded.
    pub received: u64,
    /// Messages lost: queue full, or gaps in the sender's sequence numbers.
    pub dropped: u64,
    /// Payloads refused by the decoder (foreign, wrong schema or version, malformed).
    pub undecodable: u64,
}

/// Timing of a node's periodic loop (the 1 kHz physics loop, the FFB loop).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LoopStats {
    /// Nominal loop period [µs].
    pub period_us: f64,
    /// Median |actual − nominal| wake-up time over the last window [µs].
    pub period_error_p50_us: f64,
    /// 99th percentile of the same [µs].
    pub period_error_p99_us: f64,
    /// Largest of the same [µs].
    pub period_error_max_us: f64,
    /// Median compute time of one iteration [µs].
    pub step_cost_p50_us: f64,
    /// 99th percentile compute time [µs].
    pub step_cost_p99_us: f64,
    /// Ticks skipped after stalls since start (simulation time slipped by this many ms).
    pub missed_ticks: u64,
    /// Ticks that started later than half a period since start.
    pub late_ticks: u64,
    /// Age of the newest input at the last tick [ms]; `None` while no input has arrived yet.
    /// (It used to be NaN or infinity then, which JSON can only write as `null` and which then
    /// failed this schema's `number`.)
    pub input_age_ms: Option<f64>,
}

/// Periodic (1 Hz) health report of a node.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct NodeHealth {
    pub header: Header,
    /// Node name, e.g. `physics`.
    pub node: String,
    /// Process id.
    pub pid: u32,
    /// Time since the node started [s].
    pub uptime_s: f64,
    /// Loop timing, for nodes with a periodic loop.
    pub loop_stats: Option<LoopStats>,
    /// Counters of every topic the node publishes or subscribes to.
    pub topics: Vec<TopicCounters>,
    /// Current warnings (stale inputs, device disconnected, ...), empty when all is well.
    pub warnings: Vec<String>,
}
impl_message!(
    NodeHealth,
    id = 7,
    version = 2,
    name = "rigsim.NodeHealth",
    topic = "health",
    delivery = Reliable
);
