//! The physics node's run-time logic, kept pure (no bus; times are passed in) so it can be unit
//! tested and so the lockstep node and an offline run share every line that shapes the result.
//!
//! * [`inputs`]: which steering-wheel angle to use, and the stale-input policy.
//! * [`lockstep`]: when a lockstep node may advance one tick.
//! * [`road`]: the track as the model's [`crate::Road`], in the model's frame, with per-wheel hints.
//! * [`setup_request`]: which setups a load-setup request may name.
//! * [`sim`]: model + track + lap timer = one tick of the node, producing the bus messages.
//! * [`stats`]: loop statistics for `NodeHealth`.
//! * [`bench`]: the loop benchmark behind `rigsim bench loop` (uses the wall clock).

#[cfg(feature = "node")]
pub mod bench;
pub mod inputs;
pub mod lockstep;
pub mod road;
pub mod setup_request;
pub mod sim;
#[cfg(feature = "node")]
pub mod stats;
