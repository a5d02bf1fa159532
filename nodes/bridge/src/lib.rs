//! The rig's telemetry for the tools of an engineer (issue 21 §3), without the bus: which keys
//! a bridge reads ([`sources`]), the per-topic decimation ([`Decimator`]), the JSON mirror's
//! keys and text ([`mirror`]) and the Foxglove bridge's channel table ([`foxglove`]).
//!
//! `rigsim node mirror` and `rigsim bridge foxglove` (the `rigsim` CLI, `src/cli/`) wire these
//! to zenoh and, for Foxglove, to the `foxglove` crate's WebSocket server. Neither writes onto the
//! rig's topics: the mirror publishes only under `json/`, the Foxglove bridge only to its
//! WebSocket clients (and both, like every node, their own health and liveliness).

mod decimate;
pub mod foxglove;
pub mod mirror;
mod telemetry;

pub use decimate::{check_rate, Decimator, MAX_RATE_HZ, MAX_TOPICS};
pub use telemetry::sources;

/// Messages the tests of both bridges encode.
#[cfg(test)]
mod test_messages {
    use rigsim_schemas::{codec, Message, VehicleState};

    pub fn encoded<T: Message>(msg: &T) -> Vec<u8> {
        let mut bytes = Vec::new();
        codec::encode_into(msg, &mut bytes);
        bytes
    }

    /// A vehicle state with a few fields set, to find again in the JSON.
    pub fn state() -> VehicleState {
        let mut v = VehicleState::default();
        v.header.seq = 7;
        v.header.tick = 1234;
        v.speed_mps = 41.5;
        v.gear = 3;
        v.corners[2].fz_n = 1812.25;
        v
    }
}
