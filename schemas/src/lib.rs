//! # rigsim-schemas — the only contract between rigsim processes
//!
//! Every message that crosses the bus is defined here, with its unit in each field's doc comment
//! (SI; vehicle axes ISO 8855: x forward, y left, z up). The crate also defines the topic key scheme
//! ([`topics`]) and the wire codec ([`codec`]). It has no zenoh dependency: a tool that only reads
//! logs, or a unit test, can use it without a bus.
//!
//! ## Adding a message
//! 1. Add a file under `src/messages/` with the struct (`Serialize`, `Deserialize`, `JsonSchema`),
//!    a [`Header`] as its first field, and an `impl Message` giving a new, never reused
//!    [`Message::SCHEMA_ID`], version 1, a topic suffix and a delivery class.
//! 2. Add it to [`for_each_message!`] so tools (`rigsim tap`, the logger) can decode it.
//! 3. When a field changes later, bump [`Message::SCHEMA_VERSION`]: old senders are then rejected
//!    and counted instead of being mis-decoded.

pub mod codec;
pub mod header;
pub mod messages;
pub mod registry;
pub mod topics;

pub use codec::{decode, encode, encode_into, peek_schema, DecodeError, EnvelopeInfo};
pub use header::Header;
pub use messages::*;
pub use topics::Topics;

use serde::{de::DeserializeOwned, Serialize};

/// How a message type is delivered on the bus.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delivery {
    /// 1 kHz data plane: real-time priority, batched only while a link is held up (not express),
    /// dropped (never waited for) on congestion — a late sample is worth less than the next one.
    RealTime,
    /// Control and status: reliable, waiting on congestion — a lost "stop" is not acceptable. The
    /// wait happens on the publisher's own sending thread, never in the caller (a real-time
    /// loop): its bounded queue drops the oldest message, counted, if the link stays blocked
    /// (`rigsim_bus::reliable_sender`).
    Reliable,
}

/// A message type that can travel on the bus.
pub trait Message:
    Serialize
    + DeserializeOwned
    + schemars::JsonSchema
    + Clone
    + Send
    + Sync
    + std::fmt::Debug
    + 'static
{
    /// Stable numeric id written into every envelope. Never reuse an id for another type.
    const SCHEMA_ID: u16;
    /// Bumped whenever the fields change; a message of another version is rejected.
    const SCHEMA_VERSION: u16;
    /// Qualified name, also the JSON-Schema title used by the MCAP logger (e.g. `rigsim.VehicleState`).
    const NAME: &'static str;
    /// Topic suffix after `rigsim/<rig-id>/` (see [`Topics`]).
    const TOPIC: &'static str;
    /// Delivery class on the bus.
    const DELIVERY: Delivery;

    fn header(&self) -> &Header;
    fn header_mut(&mut self) -> &mut Header;
}

/// Calls `$m!(Type)` once for every message type, so that a list of all types is written once.
#[macro_export]
macro_rules! for_each_message {
    ($m:ident) => {
        $m!($crate::DriverInputs);
        $m!($crate::WheelState);
        $m!($crate::VehicleState);
        $m!($crate::SteeringTorque);
        $m!($crate::FfbStatus);
        $m!($crate::SimControl);
        $m!($crate::NodeHealth);
        $m!($crate::BenchProbe);
        $m!($crate::SweepJob);
        $m!($crate::SweepResult);
    };
}
