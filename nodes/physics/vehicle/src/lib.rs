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
//! `rigsim vehicle info|export-pm` commands ([`cli::VehicleCommand`], [`cli::run`], [`cli::run_to`]).
//!
//! # Public API at a glance (all SI, vehicle axes)
//! * [`Vehicle::load`]`(dir) -> Result<Vehicle, LoadError>`; fields `setup` (files, static setup:
//!   camber/toe/ride heights/brake split, K&C travel range), `hardpoints` (App. C, table frame, mm),
//!   `masses` ([`data::masses::Masses`]: total, front fraction, CG height, wheelbase, chassis inertia,
//!   corner parts, `unsprung_kg(front)`, `sprung_kg()`), `springs` ([`Spring`] per axle), `dampers`,
//!   `anti_roll_bars` (N*m/rad per axle), `aero` ([`data::aero::Aero::loads`]`(speed, rh_f, rh_r)`),
//!   `steering` (`pinion_radius_m()`, `rack_travel_max_m`).
//! * Per corner: [`Vehicle::corner_geometry`], [`Vehicle::corner_sample`],
//!   [`Vehicle::spring_rate_si`] (N*m/rad front torsion spring, N/m rear coil),
//!   [`Vehicle::damper_coefficient_n_s_per_m`], [`Vehicle::arb_roll_stiffness_n_m_per_rad`],
//!   [`Vehicle::static_wheel_load_n`], [`Vehicle::frame_refs`].
//! * Tables: [`Vehicle::build_kc_tables`]` -> KcTables` (1 804 grid nodes, 2 mm x 2.5 mm; 8-20 ms
//!   in release on the 2-core VM, printed by `rigsim vehicle info`), [`KcTables::corner_kc`]`(Corner, wheel_travel_m, rack_travel_m) -> KcSample`.
//! * [`KcSample`] fields: `camber_rad`, `toe_in_rad`, `steer_rad`, `caster_rad`, `kpi_rad`,
//!   `wheel_centre_m`, `contact_point_m`, `spin_axis`, `kingpin_axis`, `kingpin_ground_point_m`,
//!   `mechanical_trail_m`, `scrub_radius_m`, `kingpin_offset_at_wheel_centre_m`,
//!   `kingpin_lead_at_wheel_centre_m`, `rocker_rad`, `strut_compression_m`, `spring_ratio`,
//!   `damper_ratio`, `arb_ratio_rad_per_m`, `steer_per_rack_rad_per_m`, `steering_arm_lever_m`,
//!   `bump_steer_rad_per_m`, `camber_gain_rad_per_m`, `contact_lateral_per_travel`,
//!   `contact_forward_per_travel`, `centre_forward_per_travel`, `wheel_travel_m`, `rack_travel_m`.
//! * Axle figures: [`kinematics::axle`] (`roll_centre_height_m`, `anti_dive_percent`,
//!   `anti_squat_percent`, `ackermann_percent`); vehicle summary: [`summary::Summary::compute`].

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
