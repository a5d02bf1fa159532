//! Pure signal processing of the pedals: no device, no clock (times are passed in).

pub mod curve;
pub mod fallback;
pub mod fault;
pub mod filter;
pub mod pedals;
pub mod pressure;
pub mod shaping;
pub mod transfer;

pub use pedals::{Binding, PedalOutput, PedalProcessor, PedalReading};
