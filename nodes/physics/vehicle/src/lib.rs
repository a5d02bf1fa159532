//! Dallara F312 vehicle data and suspension kinematics solved from the hardpoints.
//!
//! # Data
//! A vehicle directory (`vehicles/f312/`) holds TOML files whose every value is
//! `{ value, unit, source }`; `setup.toml` names the others and the tyre `.tir` files.
//! [`Vehicle::load`] reads and validates them, converts to SI and returns a [`Vehicle`]; a bad value
//! gives a [`LoadError`] naming the file, the key and the line.
//!
//! # Frames
//! All conversions live in [`frames`]: table frame of the Dallara manual (App. C) -> ISO 8855 vehicle
//! axes (x forward, y left, z up; origin on the ground plane at the front axle's centre, rear axle at
//! x = -wheelbase) -> rFactor PM axes (+x left, +y up, +z rear, from the CG).
//!
//! # Kinematics
//! [`Vehicle::corner_geometry`] gives each corner's linkage; [`kinematics::geometry::CornerGeometry::solve`]
//! solves it by Newton iteration for a wheel travel (m, + = bump, wheel-centre rise relative to the
//! body) and a rack travel (m, + = rack to the left = steer left); `sample` derives camber, toe,
//! caster, KPI, trail, scrub, motion ratios, bump steer, ... ([`KcSample`]).
//!
//! For the real-time model, [`Vehicle::build_kc_tables`] solves every corner on a grid and returns
//! [`KcTables`]; [`KcTables::corner_kc`]`(corner, wheel_travel_m, rack_travel_m) -> KcSample` is an
//! allocation-free bilinear lookup (inputs clamped to the grid). Everything is in vehicle axes, SI,
//! radians; sign conventions are documented on [`KcSample`].
//!
//! ```no_run
//! use rigsim_vehicle::{Corner, Vehicle};
//! let car = Vehicle::load("vehicles/f312".as_ref()).unwrap();
//! let kc = car.build_kc_tables().unwrap();
//! let s = kc.corner_kc(Corner::FL, 0.010, 0.005); // 10 mm bump, 5 mm rack to the left
//! let wheel_rate_n_per_m = car.spring_rate_si(Corner::FL) * s.spring_ratio * s.spring_ratio;
//! # let _ = wheel_rate_n_per_m;
//! ```
//!
//! # Export and commands
//! [`rfactor_pm::export_pm`] writes the rFactor suspension (.pm) file; [`cli`] holds the
//! `rigsim vehicle info|export-pm` commands.

pub mod cli;
pub mod data;
pub mod error;
pub mod frames;
pub mod kinematics;
pub mod rfactor_pm;
pub mod summary;
pub mod units;
mod vehicle;

pub use data::hardpoints::{PointRole, StrutKind};
pub use data::springs::Spring;
pub use error::LoadError;
pub use frames::{Axle, Corner, FrameRefs, Side};
pub use kinematics::geometry::CornerGeometry;
pub use kinematics::sample::KcSample;
pub use kinematics::solver::{CornerPose, SolveError};
pub use kinematics::table::{KcTable, KcTables};
pub use vehicle::Vehicle;
