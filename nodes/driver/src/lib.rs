//! Autonomous driver: path following on a track, and scripted manoeuvres.
//!
//! A pure library (no bus, no clock, no RNG): [`Driver::step`] maps a
//! [`DriverObservation`] (pose, speed, yaw rate, lateral acceleration, gear, rpm, sim time)
//! and the [`rigsim_track::Track`] to a [`DriverCommand`] (steering-wheel angle, throttle,
//! brake pressure, gear requests). Same inputs, same outputs, bit for bit.
//!
//! - Steering: pure pursuit on the line ([`steering`]), with understeer compensation and an
//!   offset integral; steering ratio and wheelbase are parameters set from the vehicle.
//! - Speed: a profile from curvature and a friction estimate with braking/acceleration passes
//!   ([`speed_profile`]), tracked with feed-forward + proportional control.
//! - Gears: rpm thresholds ([`gears`]).
//! - Manoeuvres ([`DriverMode`]): weave, constant radius, step steer.
//!
//! [`wire`] converts the bus messages (`VehicleState` in, `DriverInputs` out) without the bus;
//! [`node`] (feature `node`, on by default) is the driver on the bus. Without the feature the
//! crate builds without zenoh (the physics crate's `driver` feature, the sweep crate).

mod driver;
pub mod gears;
pub mod io;
pub mod modes;
#[cfg(feature = "node")]
pub mod node;
pub mod params;
pub mod speed_profile;
pub mod steering;
pub mod wire;

pub use driver::{Driver, DriverError};
pub use io::{DriverCommand, DriverObservation, DriverStatus};
pub use modes::{DriverMode, ModeError};
pub use params::{DriverParams, ParamError, VehicleKnowledge};
pub use speed_profile::SpeedProfile;
