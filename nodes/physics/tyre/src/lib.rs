//! Tyre models for rigsim: Magic Formula 5.2 / 6.1 / 6.2 from TNO .tir files (checked against
//! MFeval 4.0), first-order transient slip relaxation, the rFactor TBC tyre model and the
//! MF → TBC conversion of the thesis (App. B).
//!
//! Pure library: no bus, no clock; evaluation is allocation-free and deterministic.
//! Axes: ISO-W (TYDEX W) contact-patch axes, as MFeval; SI units.

pub mod analysis;
pub mod cli;
pub mod mf;
pub mod params;
pub mod plot;
pub mod reference;
pub mod relax;
pub mod tbc;
pub mod tir;
pub mod tir_writer;

pub use mf::{Mode, TyreForces, TyreInput, TyreOutput};
pub use params::MfCoefficients;
pub use tir::{MfVersion, TirError, Tyre};
