//! The rigsim vehicle model (pure library) and, later, the 1 kHz physics node.
//!
//! * [`channels`]: the standard-channels CSV (runs and measured data).
//! * [`robustfit`], [`metrics`]: MATLAB-compatible robust fit and the steering metrics.

pub mod channels;
pub mod metrics;
pub mod robustfit;
