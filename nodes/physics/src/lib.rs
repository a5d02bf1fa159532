//! The rigsim vehicle model (pure library: no bus, no clock) and, later, the 1 kHz physics node.
//!
//! # Use (what the real-time node calls)
//! ```no_run
//! use rigsim_physics::{Inputs, Model, Setup};
//! let setup = Setup::load("vehicles/f312".as_ref())?;   // validates every file first
//! let mut model = Model::new(setup)?;                     // standstill at the origin, 1st gear
//! model.reset_at(50.0, 4);                                // or: running at 50 m/s in 4th
//! model.step(&Inputs::closed(0.05, 0.8, 0.0));            // one 1 ms tick: wheel rad, throttle 0..1, brake bar
//! let vs = model.to_vehicle_state();                      // rigsim_schemas::VehicleState
//! let st = model.steering_torque();                       // rigsim_schemas::SteeringTorque
//! # let _ = (vs, st); Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Modules
//! * [`setup`]: [`Setup::load`] reads and validates a vehicle directory (rigsim-vehicle data and
//!   K&C tables, rigsim-tyre .tir files, `powertrain.toml`, `brakes.toml`, `options.toml`).
//! * [`model`]: the 14-DOF model; [`inputs`]: closed-loop and prescribed-motion inputs;
//!   [`road`]: the road-height trait.
//! * [`steering`]: steering torque through the kingpin, split into its contributions.
//! * [`powertrain`], [`brakes`]: engine, sequential gearbox, LSD; brake torque from line pressure.
//! * [`channels`]: the standard-channels CSV (runs and measured data).
//! * [`robustfit`], [`metrics`]: MATLAB-compatible robust fit and the steering metrics.
//! * [`manoeuvre`], [`cli`]: scripted manoeuvres and the `rigsim sim` / `rigsim metrics` commands.
//! * `driver_knowledge`, `lap_drive` (feature `driver`, in `node`): what the autonomous driver
//!   knows of the car, and the driver lapping a track offline (the lockstep nodes' stepping).

pub mod bore_torque;
pub mod brakes;
pub mod channels;
pub mod cli;
mod datafile;
#[cfg(feature = "driver")]
pub mod driver_knowledge;
pub mod inputs;
#[cfg(feature = "driver")]
pub mod lap_drive;
pub mod manoeuvre;
pub mod measurement;
pub mod messages;
pub mod metrics;
pub mod model;
pub mod model_tyres;
#[cfg(feature = "node")]
pub mod node;
pub mod powertrain;
pub mod road;
pub mod robustfit;
pub mod rt;
pub mod setup;
pub mod steering;

pub use datafile::DataError;
pub use inputs::{Drive, DriverControls, Inputs, PrescribedMotion};
pub use model::{Model, ModelError, ModelState, DT};
pub use road::{FlatRoad, Road};
pub use setup::{Options, Setup, SetupError};
