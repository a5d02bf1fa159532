//! The rig's telemetry for the tools of an engineer (issue 21 §3), without the bus: which keys
//! a bridge reads ([`sources`]), the per-topic decimation ([`Decimator`]), the JSON mirror's
//! keys and text ([`mirror`]) and the Foxglove bridge's channel table ([`foxglove`]).
//!
//! `rigsim node mirror` and `rigsim bridge foxglove` (the `rigsim` CLI, `src/cli/`) wire these
//! to zenoh and, for Foxglove, to the `foxglove` crate's WebSocket server. Both only read: they
//! subscribe to telemetry and publish nothing on the rig's own keys.

mod decimate;
pub mod foxglove;
pub mod mirror;
mod telemetry;

pub use decimate::{check_rate, Decimator, MAX_RATE_HZ, MAX_TOPICS};
pub use telemetry::sources;
