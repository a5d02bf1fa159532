//! The rigsim vehicle model (pure library) and, later, the 1 kHz physics node.
//!
//! * [`setup`]: [`Setup::load`] reads and validates a vehicle directory (rigsim-vehicle data and
//!   K&C tables, rigsim-tyre .tir files, `powertrain.toml`, `brakes.toml`, `options.toml`).
//! * [`model`]: the 14-DOF model, [`Model::new`], [`Model::step`] (1 ms), [`Model::state`].
//! * [`steering`]: steering torque through the kingpin, split into its contributions.
//! * [`powertrain`], [`brakes`]: engine, sequential gearbox, LSD; brake torque from line pressure.
//! * [`channels`]: the standard-channels CSV (runs and measured data).
//! * [`robustfit`], [`metrics`]: MATLAB-compatible robust fit and the steering metrics.

pub mod brakes;
pub mod channels;
pub mod cli;
mod datafile;
pub mod inputs;
pub mod manoeuvre;
pub mod messages;
pub mod metrics;
pub mod model;
pub mod powertrain;
pub mod road;
pub mod robustfit;
pub mod setup;
pub mod steering;

pub use datafile::DataError;
pub use inputs::{Drive, DriverControls, Inputs, PrescribedMotion};
pub use model::{Model, ModelError, ModelState, DT};
pub use road::{FlatRoad, Road};
pub use setup::{Options, Setup, SetupError};
